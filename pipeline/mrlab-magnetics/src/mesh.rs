//! An interface-fitted, graded tensor-product triangulation of the (r, z) half-plane.
//!
//! Every edge of every rectangle becomes a grid line, so no element straddles two materials;
//! inside the fine box the spacing is at most `h_fine`, outside it grows geometrically (ratio
//! 1.3) up to `h_coarse`. Each grid cell is split into two triangles. Second-order elements add
//! a node at the middle of every edge: on this grid the edge midpoints are exactly the points of
//! the grid with every cell halved (a cell's diagonal has its midpoint at the cell centre), so
//! the nodes of either order are the points of a tensor grid, numbered the same way.

use crate::{MagError, Result};

/// The largest mesh [`Mesh::build`] accepts, in nodes.
pub const MAX_NODES: usize = 1_500_000;

/// The largest cell aspect ratio [`Mesh::build`] accepts (a cell's triangles then have a
/// smallest angle of atan(1/1000) ≈ 0.06°). The graded meshes of a damper reach about 100
/// (fine radial lines beside 5 mm axial cells in the chambers); a sliver beyond this bound comes
/// from two interfaces almost on top of each other, e.g. a cylinder layer of a micrometre.
pub const MAX_ASPECT: f64 = 1000.0;

/// An axis-aligned rectangle of one region, in m.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Rect {
    /// Inner radius.
    pub r0: f64,
    /// Outer radius.
    pub r1: f64,
    /// Lower end.
    pub z0: f64,
    /// Upper end.
    pub z1: f64,
    /// Region index (materials and current densities are given per region).
    pub region: usize,
}

impl Rect {
    fn contains(&self, r: f64, z: f64) -> bool {
        r > self.r0 && r < self.r1 && z > self.z0 && z < self.z1
    }
}

/// Mesh settings.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MeshSettings {
    /// Largest spacing inside the fine box [m].
    pub h_fine_m: f64,
    /// Largest spacing anywhere [m].
    pub h_coarse_m: f64,
    /// The fine box: r ≤ r_max, z_min ≤ z ≤ z_max [m].
    pub fine_box: (f64, f64, f64),
    /// Element order: 1 (linear, 3-node triangles) or 2 (quadratic, 6-node triangles).
    pub order: usize,
}

/// The mesh.
#[derive(Debug, Clone)]
pub struct Mesh {
    /// Grid lines in r (ascending, from 0).
    pub r: Vec<f64>,
    /// Grid lines in z (ascending).
    pub z: Vec<f64>,
    /// Triangles (node indices of the three vertices, counter-clockwise or not).
    pub tris: Vec<[usize; 3]>,
    /// Second order: node indices of the midpoints of edges (0,1), (1,2), (2,0) of each
    /// triangle; empty for first order.
    pub mids: Vec<[usize; 3]>,
    /// Region of each triangle.
    pub region: Vec<usize>,
    /// Element order (1 or 2).
    pub order: usize,
    /// Node grid lines (the vertex lines for first order; with every interval halved for second).
    node_r: Vec<f64>,
    node_z: Vec<f64>,
    /// Node numbering: true when r is the fast index (node = j·n_r + i).
    r_fast: bool,
}

fn halved(x: &[f64]) -> Vec<f64> {
    let mut out = Vec::with_capacity(2 * x.len());
    for w in x.windows(2) {
        out.push(w[0]);
        out.push(0.5 * (w[0] + w[1]));
    }
    out.extend(x.last());
    out
}

/// An upper bound on the number of grid lines [`lines`] makes, without making them: the fine
/// intervals at `h_fine`, the graded ones with their ramp from `h_fine` to `h_coarse` (×1.3 per
/// step) and the rest at `h_coarse`.
fn line_count(breaks: &[f64], h_fine: f64, h_coarse: f64, fine: (f64, f64)) -> f64 {
    let ramp = ((h_coarse / h_fine).ln() / 1.3f64.ln()).ceil().max(0.0) + 1.0;
    let mut n = 1.0;
    for w in breaks.windows(2) {
        let (a, b) = (w[0], w[1]);
        let inside = a >= fine.0 - 1e-15 && b <= fine.1 + 1e-15;
        n += if inside { ((b - a) / h_fine).ceil().max(1.0) } else { ramp + ((b - a) / h_coarse).ceil() + 1.0 };
    }
    n
}

fn lines(breaks: &[f64], h_fine: f64, h_coarse: f64, fine: (f64, f64)) -> Vec<f64> {
    let mut out = vec![breaks[0]];
    for w in breaks.windows(2) {
        let (a, b) = (w[0], w[1]);
        let inside = a >= fine.0 - 1e-15 && b <= fine.1 + 1e-15;
        if inside {
            let n = ((b - a) / h_fine - 1e-9).ceil().max(1.0) as usize;
            out.extend((1..=n).map(|k| a + (b - a) * k as f64 / n as f64));
        } else {
            // grade away from the fine box: start at h_fine at the end nearest the box
            let grow_up = a >= fine.1 - 1e-15; // interval above the box: fine at a
            let len = b - a;
            let mut steps = Vec::new();
            let mut h = h_fine;
            let mut s = 0.0;
            while s + h < len * (1.0 - 1e-9) {
                steps.push(h);
                s += h;
                h = (h * 1.3).min(h_coarse);
            }
            let rest = len - s;
            if let Some(last) = steps.last_mut()
                && rest < 0.5 * *last
            {
                *last += rest;
            } else {
                steps.push(rest);
            }
            if !grow_up {
                steps.reverse();
            }
            let mut x = a;
            for st in steps {
                x += st;
                out.push(x);
            }
            if let Some(l) = out.last_mut() {
                *l = b;
            }
        }
    }
    out
}

impl Mesh {
    /// Builds the mesh of the domain 0 ≤ r ≤ r_max, z_min ≤ z ≤ z_max; the background is region
    /// 0 and the rectangles are painted over it in order (a later rectangle wins).
    ///
    /// # Errors
    /// A degenerate domain or spacing.
    pub fn build(r_max: f64, z_min: f64, z_max: f64, rects: &[Rect], s: &MeshSettings) -> Result<Mesh> {
        if !(s.order == 1 || s.order == 2) {
            return Err(MagError::Config {
                file: "<mesh>".into(),
                field: "order".into(),
                message: format!("expected element order 1 or 2, found {}", s.order),
            });
        }
        if !(r_max > 0.0 && z_max > z_min && s.h_fine_m > 0.0 && s.h_coarse_m >= s.h_fine_m) {
            return Err(MagError::Solve(format!(
                "degenerate mesh request: r ≤ {r_max} m, z {z_min}..{z_max} m, spacing {} / {} m",
                s.h_fine_m, s.h_coarse_m
            )));
        }
        let mut rb = vec![0.0, r_max];
        let mut zb = vec![z_min, z_max];
        for q in rects {
            rb.extend([q.r0.clamp(0.0, r_max), q.r1.clamp(0.0, r_max)]);
            zb.extend([q.z0.clamp(z_min, z_max), q.z1.clamp(z_min, z_max)]);
        }
        rb.extend([s.fine_box.0.clamp(0.0, r_max)]);
        zb.extend([s.fine_box.1.clamp(z_min, z_max), s.fine_box.2.clamp(z_min, z_max)]);
        // the plane z = 0 is always a grid line, so that fluxes can be read on it exactly (the
        // midplane of a piston)
        if z_min < 0.0 && z_max > 0.0 {
            zb.push(0.0);
        }
        let dedup = |v: &mut Vec<f64>| {
            v.sort_by(f64::total_cmp);
            v.dedup_by(|a, b| (*a - *b).abs() < 1e-12);
        };
        dedup(&mut rb);
        dedup(&mut zb);
        // refuse meshes beyond what a workstation solves in reasonable time and memory (the
        // sparse factor of a 2-D problem grows like n log n)
        let k = s.order as f64;
        let est_r = k * (s.fine_box.0 / s.h_fine_m + rb.len() as f64 + 60.0);
        let est_z = k * ((s.fine_box.2 - s.fine_box.1) / s.h_fine_m + zb.len() as f64 + 60.0);
        // the graded region outside the fine box too: a chamber of 1e308 mm is not "60 lines"
        let all_r = k * line_count(&rb, s.h_fine_m, s.h_coarse_m, (0.0, s.fine_box.0));
        let all_z = k * line_count(&zb, s.h_fine_m, s.h_coarse_m, (s.fine_box.1, s.fine_box.2));
        if est_r * est_z > MAX_NODES as f64 || !(all_r * all_z <= MAX_NODES as f64) {
            return Err(MagError::Config {
                file: "<mesh>".into(),
                field: "h_mm".into(),
                message: {
                    let n = (est_r * est_z).max(all_r * all_z);
                    let count = if n.is_finite() {
                        format!("about {:.1} million nodes", n / 1e6)
                    } else {
                        "more nodes than can be counted".to_owned()
                    };
                    format!(
                        "a refined region of {} mm × {} mm at an element size of {:.4} mm gives {count} (at most {:.1} million): \
                         use a coarser mesh, or check the geometry's dimensions (millimetres)",
                        crate::mesh::short_mm(s.fine_box.0),
                        crate::mesh::short_mm(s.fine_box.2 - s.fine_box.1),
                        s.h_fine_m * 1e3,
                        MAX_NODES as f64 / 1e6
                    )
                },
            });
        }
        let r = lines(&rb, s.h_fine_m, s.h_coarse_m, (0.0, s.fine_box.0));
        let z = lines(&zb, s.h_fine_m, s.h_coarse_m, (s.fine_box.1, s.fine_box.2));
        let (nr, nz) = (r.len(), z.len());
        // quality: on a tensor grid every radial spacing meets every axial one, so the worst
        // cell pairs the thinnest spacing of one direction with the longest of the other.
        // (thinnest, where it starts, longest) of a set of lines
        let spacing = |x: &[f64]| {
            let d = |k: usize| x[k + 1] - x[k];
            let thin = (0..x.len() - 1).min_by(|&a, &b| d(a).total_cmp(&d(b))).unwrap_or(0);
            let long = (0..x.len() - 1).map(d).fold(0.0, f64::max);
            (d(thin), x[thin], long)
        };
        let (dr_min, r_at, dr_max) = spacing(&r);
        let (dz_min, z_at, dz_max) = spacing(&z);
        let aspect = (dr_max / dz_min).max(dz_max / dr_min);
        if !(aspect <= MAX_ASPECT) {
            let (thin, at, long) = if dz_max / dr_min >= dr_max / dz_min {
                (dr_min, format!("r = {:.4} mm", r_at * 1e3), dz_max)
            } else {
                (dz_min, format!("z = {:.4} mm", z_at * 1e3), dr_max)
            };
            return Err(MagError::Config {
                file: "<mesh>".into(),
                field: "mesh quality".into(),
                message: format!(
                    "cells {:.4} mm thin (at {at}) beside cells {:.3} mm long give an aspect ratio of {aspect:.0} (at \
                        most {MAX_ASPECT:.0}): two material interfaces {:.4} mm apart; thicken that layer or merge it",
                    thin * 1e3,
                    long * 1e3,
                    thin * 1e3
                ),
            });
        }
        let (node_r, node_z) = if s.order == 2 { (halved(&r), halved(&z)) } else { (r.clone(), z.clone()) };
        let (nnr, nnz) = (node_r.len(), node_z.len());
        let r_fast = nnr <= nnz;
        let k = s.order;
        // node of grid point (i, j) of the node grid
        let nid = |i: usize, j: usize| if r_fast { j * nnr + i } else { i * nnz + j };
        // vertex (i, j) of the element grid
        let id = |i: usize, j: usize| nid(k * i, k * j);
        let mut tris = Vec::with_capacity(2 * (nr - 1) * (nz - 1));
        let mut mids = Vec::with_capacity(if k == 2 { tris.capacity() } else { 0 });
        let mut region = Vec::with_capacity(tris.capacity());
        for j in 0..nz - 1 {
            for i in 0..nr - 1 {
                let (rc, zc) = (0.5 * (r[i] + r[i + 1]), 0.5 * (z[j] + z[j + 1]));
                let reg = rects.iter().rev().find(|q| q.contains(rc, zc)).map_or(0, |q| q.region);
                let (a, b, c, d) = (id(i, j), id(i + 1, j), id(i + 1, j + 1), id(i, j + 1));
                // alternate the diagonal (a union-jack-like pattern keeps the mesh symmetric
                // about the midplane when the grid is)
                if (i + j) % 2 == 0 {
                    tris.push([a, b, c]);
                    tris.push([a, c, d]);
                } else {
                    tris.push([a, b, d]);
                    tris.push([b, c, d]);
                }
                if k == 2 {
                    // midpoints on the halved grid: bottom, right, top, left edges, centre
                    let (i2, j2) = (2 * i, 2 * j);
                    let (bot, right, top, left, ctr) = (
                        nid(i2 + 1, j2),
                        nid(i2 + 2, j2 + 1),
                        nid(i2 + 1, j2 + 2),
                        nid(i2, j2 + 1),
                        nid(i2 + 1, j2 + 1),
                    );
                    if (i + j) % 2 == 0 {
                        mids.push([bot, right, ctr]); // a-b, b-c, c-a
                        mids.push([ctr, top, left]); // a-c, c-d, d-a
                    } else {
                        mids.push([bot, ctr, left]); // a-b, b-d, d-a
                        mids.push([right, top, ctr]); // b-c, c-d, d-b
                    }
                }
                region.push(reg);
                region.push(reg);
            }
        }
        Ok(Mesh { r, z, tris, mids, region, order: k, node_r, node_z, r_fast })
    }

    /// Number of nodes (vertices, and edge midpoints for second order).
    pub fn nodes(&self) -> usize {
        self.node_r.len() * self.node_z.len()
    }

    /// Node index of the vertex at grid point (i along r, j along z).
    pub fn node(&self, i: usize, j: usize) -> usize {
        let (i, j) = (self.order * i, self.order * j);
        if self.r_fast { j * self.node_r.len() + i } else { i * self.node_z.len() + j }
    }

    /// (r, z) of a node.
    pub fn coords(&self, n: usize) -> (f64, f64) {
        let (nr, nz) = (self.node_r.len(), self.node_z.len());
        let (i, j) = if self.r_fast { (n % nr, n / nr) } else { (n / nz, n % nz) };
        (self.node_r[i], self.node_z[j])
    }

    /// The nodes of element `e`: 3 vertices, then (second order) the midpoints of edges (0,1),
    /// (1,2), (2,0).
    pub fn element_nodes(&self, e: usize) -> Vec<usize> {
        let mut v = self.tris[e].to_vec();
        if self.order == 2 {
            v.extend(self.mids[e]);
        }
        v
    }

    /// True for nodes on the domain boundary other than the axis: (outer radius, bottom, top).
    pub fn boundary(&self, n: usize) -> (bool, bool, bool) {
        let (r, z) = self.coords(n);
        (r == self.r[self.r.len() - 1], z == self.z[0], z == self.z[self.z.len() - 1])
    }
}

/// A length in metres printed in millimetres to 4 significant digits (`1.000e+309` for a
/// runaway dimension).
fn short_mm(m: f64) -> String {
    let mm = m * 1e3;
    if mm.is_finite() && mm.abs() < 1e6 {
        format!("{:.4}", mm).trim_end_matches('0').trim_end_matches('.').to_owned()
    } else {
        format!("{mm:.3e}")
    }
}
