//! Fully developed axial flow of a generalised Newtonian fluid in an annular gap (or between
//! parallel plates), with both walls moving and a pressure gradient: the exact solution.
//!
//! The axial momentum balance of fully developed flow, (1/r) d(r τ)/dr = dp/dz = −G, fixes the
//! shear stress up to one constant: τ(r) = −G r/2 + C/r in the annulus, τ(y) = −G y + C between
//! plates. The velocity is the integral of the inverse constitutive law, u(x) = u_in + ∫ γ̇(τ) dx,
//! and C follows from the outer wall's velocity (a monotone scalar equation, solved by Brent's
//! method). Where |τ| ≤ τ_y the fluid is a rigid plug; the plug edges are the roots of a
//! quadratic. For the piecewise-linear laws every integral is in closed form (the exact
//! plug-flow solution of the thesis's Appendix A, and its annular generalisation); a
//! Herschel-Bulkley branch is integrated by adaptive Gauss-Kronrod quadrature.

use crate::fluid::{Law, Piece};
use crate::quad::integrate_edge;
use crate::roots::solve_monotone;
use crate::{FlowError, Result};

/// The gap cross-section. `x` runs across the gap from the inner wall (r_in, or y = 0) to the
/// outer wall.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Geometry {
    /// r_in ≤ r ≤ r_out.
    Annulus {
        /// Inner radius [m].
        r_in_m: f64,
        /// Outer radius [m].
        r_out_m: f64,
    },
    /// 0 ≤ y ≤ gap, of the given width (the narrow-gap approximation of an annulus: width
    /// 2π r_mean).
    Plates {
        /// Plate spacing [m].
        gap_m: f64,
        /// Width [m].
        width_m: f64,
    },
}

impl Geometry {
    /// The annulus r_in..r_in + gap.
    pub fn annulus(r_in_m: f64, gap_m: f64) -> Self {
        Geometry::Annulus { r_in_m, r_out_m: r_in_m + gap_m }
    }

    /// The lower and upper end of x.
    pub fn span(&self) -> (f64, f64) {
        match *self {
            Geometry::Annulus { r_in_m, r_out_m } => (r_in_m, r_out_m),
            Geometry::Plates { gap_m, .. } => (0.0, gap_m),
        }
    }

    /// Gap height [m].
    pub fn gap_m(&self) -> f64 {
        let (a, b) = self.span();
        b - a
    }

    /// Flow cross-section [m²].
    pub fn area_m2(&self) -> f64 {
        match *self {
            Geometry::Annulus { r_in_m, r_out_m } => std::f64::consts::PI * (r_out_m * r_out_m - r_in_m * r_in_m),
            Geometry::Plates { gap_m, width_m } => gap_m * width_m,
        }
    }

    /// Wetted perimeter of the inner and outer wall [m].
    pub fn wall_perimeters_m(&self) -> (f64, f64) {
        match *self {
            Geometry::Annulus { r_in_m, r_out_m } => {
                (2.0 * std::f64::consts::PI * r_in_m, 2.0 * std::f64::consts::PI * r_out_m)
            }
            Geometry::Plates { width_m, .. } => (width_m, width_m),
        }
    }

    /// τ(x) for pressure gradient G = −dp/dz and constant C.
    pub fn stress(&self, x: f64, g: f64, c: f64) -> f64 {
        match self {
            Geometry::Annulus { .. } => -g * x / 2.0 + c / x,
            Geometry::Plates { .. } => -g * x + c,
        }
    }

    /// Points strictly inside the gap where τ(x) = level.
    fn roots(&self, level: f64, g: f64, c: f64) -> Vec<f64> {
        let (lo, hi) = self.span();
        let mut out = Vec::new();
        match self {
            Geometry::Annulus { .. } => {
                // −G r/2 + C/r = s  ⇔  G r² + 2 s r − 2 C = 0
                if g.abs() < 1e-300 {
                    if level != 0.0 {
                        out.push(c / level);
                    }
                } else {
                    let disc = level * level + 2.0 * g * c;
                    if disc >= 0.0 {
                        let sq = disc.sqrt();
                        // numerically stable pair: q = −(s + sgn(s) √(s² + 2GC)), r₁ = q/G, r₂ = −2C/q
                        let sg = if level >= 0.0 { 1.0 } else { -1.0 };
                        let q = -(level + sg * sq);
                        let r1 = q / g;
                        let r2 = if q != 0.0 { -2.0 * c / q } else { f64::NAN };
                        out.push(r1);
                        out.push(r2);
                    }
                }
            }
            Geometry::Plates { .. } => {
                if g.abs() > 1e-300 {
                    out.push((c - level) / g);
                }
            }
        }
        out.retain(|x| x.is_finite() && *x > lo && *x < hi);
        out
    }

    /// Closed-form primitives of an affine piece γ̇ = a τ + b at x: (∫γ̇, ∫w γ̇, ∫τ γ̇ m) with
    /// w = r², m = r (annulus) or w = y, m = 1 (plates).
    fn affine_primitives(&self, a: f64, b: f64, g: f64, c: f64, x: f64) -> [f64; 3] {
        match self {
            Geometry::Annulus { .. } => {
                let (x2, ln) = (x * x, x.ln());
                let f0 = a * (-g * x2 / 4.0 + c * ln) + b * x;
                let fw = a * (-g * x2 * x2 / 8.0 + c * x2 / 2.0) + b * x2 * x / 3.0;
                let fd = a * (g * g * x2 * x2 / 16.0 - g * c * x2 / 2.0 + c * c * ln) + b * (-g * x2 * x / 6.0 + c * x);
                [f0, fw, fd]
            }
            Geometry::Plates { .. } => {
                let x2 = x * x;
                let f0 = a * (-g * x2 / 2.0 + c * x) + b * x;
                let fw = a * (-g * x2 * x / 3.0 + c * x2 / 2.0) + b * x2 / 2.0;
                let fd = a * (g * g * x2 * x / 3.0 - g * c * x2 + c * c * x) + b * (-g * x2 / 2.0 + c * x);
                [f0, fw, fd]
            }
        }
    }

    fn weights(&self, x: f64) -> (f64, f64) {
        match self {
            Geometry::Annulus { .. } => (x * x, x),
            Geometry::Plates { .. } => (x, 1.0),
        }
    }
}

/// Velocities of the inner and outer wall along the gap axis [m/s].
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Walls {
    /// Inner wall (r_in or y = 0).
    pub inner_m_s: f64,
    /// Outer wall.
    pub outer_m_s: f64,
}

#[derive(Debug, Clone, Copy)]
struct Seg {
    x0: f64,
    x1: f64,
    piece: Piece,
    /// u at x0
    u0: f64,
    /// ∫ over the segment of γ̇, w γ̇, τ γ̇ m
    ints: [f64; 3],
}

/// An exact fully developed flow: stress, velocity, flow rate, wall stresses, plugs and
/// dissipation.
#[derive(Debug, Clone)]
pub struct Profile {
    /// The gap.
    pub geometry: Geometry,
    /// The fluid law.
    pub law: Law,
    /// G = −dp/dz [Pa/m] (positive drives flow in +z).
    pub pressure_gradient_pa_m: f64,
    /// The wall velocities.
    pub walls: Walls,
    /// The stress constant C.
    pub c: f64,
    segs: Vec<Seg>,
}

fn segments(geom: &Geometry, law: &Law, g: f64, c: f64, u_in: f64, full: bool) -> Vec<Seg> {
    let (lo, hi) = geom.span();
    let mut cuts = vec![lo, hi];
    // where τ changes sign (each segment then has one sign), and the yield surfaces
    cuts.extend(geom.roots(0.0, g, c));
    for tb in law.breakpoints() {
        cuts.extend(geom.roots(tb, g, c));
        cuts.extend(geom.roots(-tb, g, c));
    }
    cuts.sort_by(f64::total_cmp);
    cuts.dedup_by(|a, b| (*a - *b).abs() <= 1e-15 * (hi.abs() + 1.0));
    let mut out = Vec::with_capacity(cuts.len());
    let mut u = u_in;
    for w in cuts.windows(2) {
        let (x0, x1) = (w[0], w[1]);
        if x1 <= x0 {
            continue;
        }
        let tm = geom.stress(0.5 * (x0 + x1), g, c);
        let piece = law.piece(tm);
        let ints = match piece {
            Piece::Affine { a, b } => {
                if a == 0.0 && b == 0.0 {
                    [0.0; 3]
                } else {
                    let p1 = geom.affine_primitives(a, b, g, c, x1);
                    let p0 = geom.affine_primitives(a, b, g, c, x0);
                    [p1[0] - p0[0], p1[1] - p0[1], p1[2] - p0[2]]
                }
            }
            Piece::Power { .. } => {
                let scale =
                    piece.rate(geom.stress(x0, g, c)).abs().max(piece.rate(geom.stress(x1, g, c)).abs()).max(1e-300)
                        * (x1 - x0);
                let tol = 1e-10 * scale;
                // the yield surface is the end where the rate vanishes
                let edge_a = piece.rate(geom.stress(x0, g, c)).abs() <= piece.rate(geom.stress(x1, g, c)).abs();
                let i0 = integrate_edge(&mut |x| piece.rate(geom.stress(x, g, c)), x0, x1, tol, edge_a);
                let (wmax, mmax) = geom.weights(x1.abs().max(x0.abs()));
                if !full {
                    out.push(Seg { x0, x1, piece, u0: u, ints: [i0, 0.0, 0.0] });
                    u += i0;
                    continue;
                }
                let iw = integrate_edge(
                    &mut |x| geom.weights(x).0 * piece.rate(geom.stress(x, g, c)),
                    x0,
                    x1,
                    tol * wmax.max(1e-300),
                    edge_a,
                );
                let tmax = geom.stress(x0, g, c).abs().max(geom.stress(x1, g, c).abs());
                let id = integrate_edge(
                    &mut |x| geom.stress(x, g, c) * geom.weights(x).1 * piece.rate(geom.stress(x, g, c)),
                    x0,
                    x1,
                    tol * (tmax * mmax).max(1e-300),
                    edge_a,
                );
                [i0, iw, id]
            }
        };
        out.push(Seg { x0, x1, piece, u0: u, ints });
        u += ints[0];
    }
    out
}

/// Δu across the gap for (G, C).
fn delta_u(geom: &Geometry, law: &Law, g: f64, c: f64) -> f64 {
    segments(geom, law, g, c, 0.0, false).iter().map(|s| s.ints[0]).sum()
}

fn stress_scale(geom: &Geometry, law: &Law, g: f64, walls: Walls) -> f64 {
    let (lo, hi) = geom.span();
    let h = hi - lo;
    let mu = match *law {
        Law::Newtonian { viscosity_pa_s } => viscosity_pa_s,
        Law::Bingham { plastic_viscosity_pa_s, .. } | Law::BiViscous { plastic_viscosity_pa_s, .. } => {
            plastic_viscosity_pa_s
        }
        Law::HerschelBulkley { consistency_pa_sn, .. } => consistency_pa_sn,
    };
    g.abs() * hi.max(h) + law.critical_stress_pa() + mu * (walls.outer_m_s - walls.inner_m_s).abs() / h + 1e-6
}

/// Solves the flow for a given pressure gradient G = −dp/dz [Pa/m] and wall velocities.
///
/// # Errors
/// [`FlowError::Solve`] when the geometry is degenerate or no stress constant matches the wall
/// velocities (cannot happen for a valid law).
pub fn solve(geometry: Geometry, law: Law, pressure_gradient_pa_m: f64, walls: Walls) -> Result<Profile> {
    let (lo, hi) = geometry.span();
    if !(lo.is_finite() && hi.is_finite() && hi > lo && lo >= 0.0) {
        return Err(FlowError::Solve(format!("degenerate gap {lo}..{hi} m")));
    }
    let g = pressure_gradient_pa_m;
    if !g.is_finite() || !walls.inner_m_s.is_finite() || !walls.outer_m_s.is_finite() {
        return Err(FlowError::Solve("non-finite pressure gradient or wall velocity".into()));
    }
    let target = walls.outer_m_s - walls.inner_m_s;
    let c0 = match geometry {
        Geometry::Annulus { .. } => g * (0.5 * (lo + hi)).powi(2) / 2.0,
        Geometry::Plates { .. } => g * 0.5 * (lo + hi),
    };
    let scale = stress_scale(&geometry, &law, g, walls) * hi.max(1.0);
    let xtol = 1e-15 * (c0.abs() + scale);
    let c = solve_monotone(|c| delta_u(&geometry, &law, g, c) - target, c0, scale, xtol).ok_or_else(|| {
        FlowError::Solve(format!("no stress constant for G = {g} Pa/m and wall velocities {walls:?}"))
    })?;
    let segs = segments(&geometry, &law, g, c, walls.inner_m_s, true);
    Ok(Profile { geometry, law, pressure_gradient_pa_m: g, walls, c, segs })
}

/// Solves for the pressure gradient that carries the flow rate `q_m3_s` (per unit width for
/// plates times the width) between the given walls.
///
/// # Errors
/// [`FlowError::Solve`] when no gradient carries the flow (cannot happen for a valid law).
pub fn solve_for_flow(geometry: Geometry, law: Law, q_m3_s: f64, walls: Walls) -> Result<Profile> {
    if !q_m3_s.is_finite() {
        return Err(FlowError::Solve("non-finite flow rate".into()));
    }
    let h = geometry.gap_m();
    let area = geometry.area_m2();
    let mu = match law {
        Law::Newtonian { viscosity_pa_s } => viscosity_pa_s,
        Law::Bingham { plastic_viscosity_pa_s, .. } | Law::BiViscous { plastic_viscosity_pa_s, .. } => {
            plastic_viscosity_pa_s
        }
        Law::HerschelBulkley { consistency_pa_sn, .. } => consistency_pa_sn,
    };
    // plane-Poiseuille scale of the gradient plus the yield gradient
    let mean_u = q_m3_s / area;
    let w0 = 12.0 * mu * (mean_u.abs() + walls.inner_m_s.abs() + walls.outer_m_s.abs()) / (h * h)
        + 4.0 * law.critical_stress_pa() / h
        + 1e-9;
    let flow = |g: f64| solve(geometry, law, g, walls).map(|p| p.flow_rate_m3_s()).unwrap_or(f64::NAN);
    // xtol: relative to the gradient scale
    let g = solve_monotone(|g| flow(g) - q_m3_s, 0.0, w0, 1e-13 * w0)
        .ok_or_else(|| FlowError::Solve(format!("no pressure gradient carries {q_m3_s} m³/s")))?;
    solve(geometry, law, g, walls)
}

impl Profile {
    fn seg_at(&self, x: f64) -> Option<&Seg> {
        self.segs.iter().find(|s| x >= s.x0 && x <= s.x1)
    }

    /// τ(x) [Pa].
    pub fn stress_pa(&self, x: f64) -> f64 {
        self.geometry.stress(x, self.pressure_gradient_pa_m, self.c)
    }

    /// u(x) [m/s].
    pub fn velocity_m_s(&self, x: f64) -> f64 {
        let (lo, hi) = self.geometry.span();
        let x = x.clamp(lo, hi);
        let Some(s) = self.seg_at(x) else { return f64::NAN };
        let (g, c) = (self.pressure_gradient_pa_m, self.c);
        let d = match s.piece {
            Piece::Affine { a, b } => {
                if a == 0.0 && b == 0.0 {
                    0.0
                } else {
                    self.geometry.affine_primitives(a, b, g, c, x)[0]
                        - self.geometry.affine_primitives(a, b, g, c, s.x0)[0]
                }
            }
            Piece::Power { .. } => {
                let p = s.piece;
                let edge_a =
                    p.rate(self.geometry.stress(s.x0, g, c)).abs() <= p.rate(self.geometry.stress(s.x1, g, c)).abs();
                integrate_edge(
                    &mut |y| p.rate(self.geometry.stress(y, g, c)),
                    s.x0,
                    x,
                    1e-12 * (s.ints[0].abs() + 1e-300),
                    edge_a,
                )
            }
        };
        s.u0 + d
    }

    /// Volumetric flow rate [m³/s] in +z.
    pub fn flow_rate_m3_s(&self) -> f64 {
        let iw: f64 = self.segs.iter().map(|s| s.ints[1]).sum();
        let (ui, uo) = (self.walls.inner_m_s, self.walls.outer_m_s);
        match self.geometry {
            Geometry::Annulus { r_in_m, r_out_m } => {
                std::f64::consts::PI * (r_out_m * r_out_m * uo - r_in_m * r_in_m * ui - iw)
            }
            Geometry::Plates { gap_m, width_m } => width_m * (gap_m * uo - iw),
        }
    }

    /// Mean velocity over the cross-section [m/s].
    pub fn mean_velocity_m_s(&self) -> f64 {
        self.flow_rate_m3_s() / self.geometry.area_m2()
    }

    /// The shear stress τ_rz at the inner and outer wall [Pa]. The axial force the fluid exerts
    /// per unit length on the inner wall is +τ(r_in)·2π r_in, on the outer wall −τ(r_out)·2π r_out.
    pub fn wall_stresses_pa(&self) -> (f64, f64) {
        let (lo, hi) = self.geometry.span();
        (self.stress_pa(lo), self.stress_pa(hi))
    }

    /// Viscous dissipation per unit gap length [W/m]: ∫ τ γ̇ dA.
    pub fn dissipation_w_m(&self) -> f64 {
        let id: f64 = self.segs.iter().map(|s| s.ints[2]).sum();
        match self.geometry {
            Geometry::Annulus { .. } => 2.0 * std::f64::consts::PI * id,
            Geometry::Plates { width_m, .. } => width_m * id,
        }
    }

    /// Rigid plug regions (x ranges where |τ| ≤ τ_y; bi-viscous: the pre-yield regions).
    pub fn plugs(&self) -> Vec<(f64, f64)> {
        let rigid = |p: &Piece| match (p, self.law) {
            (_, Law::BiViscous { pre_yield_viscosity_pa_s, .. }) => {
                matches!(p, Piece::Affine { a, .. } if (*a - 1.0 / pre_yield_viscosity_pa_s).abs() < 1e-12 / pre_yield_viscosity_pa_s)
            }
            (Piece::Affine { a, b }, _) => *a == 0.0 && *b == 0.0,
            _ => false,
        };
        let mut out: Vec<(f64, f64)> = Vec::new();
        for s in self.segs.iter().filter(|s| rigid(&s.piece)) {
            if let Some(last) = out.last_mut()
                && (last.1 - s.x0).abs() < 1e-15
            {
                last.1 = s.x1;
                continue;
            }
            out.push((s.x0, s.x1));
        }
        out
    }
}
