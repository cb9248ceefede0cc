//! The axisymmetric magnetostatic problem in the flux function ψ = r A_φ.
//!
//! B_r = −(1/r) ∂ψ/∂z, B_z = (1/r) ∂ψ/∂r; the flux through the circle of radius r at height z is
//! 2π ψ(r, z). The energy functional Π(ψ) = ∫ w(|B|) r dA − ∫ J ψ dA (w(B) = ∫₀^B H db; the
//! common factor 2π dropped) is convex for monotone B-H curves; its stationarity is the weak
//! form ∫ ν/r ∇ψ·∇v dA = ∫ J v dA. First-order triangles, the 1/r weight at the element
//! centroid; ψ = 0 on the axis and on the outer boundary (or a natural condition at the two
//! ends, for the test problems). Newton's method with the consistent tangent and backtracking
//! on Π; Picard (frozen reluctivity) when Newton stalls.

use crate::material::Material;
use crate::mesh::Mesh;
use crate::{MU0, MagError, Result};

/// Boundary condition at the two z ends of the domain.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Ends {
    /// ψ = 0 (flux parallel to the boundary).
    Dirichlet,
    /// ∂ψ/∂n = 0 (flux normal to the boundary: an infinitely long device).
    Neumann,
}

/// A problem: the mesh, a material and an azimuthal current density [A/m²] per region.
#[derive(Debug, Clone)]
pub struct Problem {
    /// The mesh.
    pub mesh: Mesh,
    /// Material of each region.
    pub materials: Vec<Material>,
    /// Current density of each region.
    pub current_density_a_m2: Vec<f64>,
    /// Condition at the z ends.
    pub ends: Ends,
}

/// Solver settings.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SolveSettings {
    /// Relative residual tolerance (against the source vector's norm).
    pub tolerance: f64,
    /// Newton iterations at most.
    pub max_iterations: usize,
}

impl Default for SolveSettings {
    fn default() -> Self {
        Self { tolerance: 1e-9, max_iterations: 60 }
    }
}

/// A solution.
#[derive(Debug, Clone)]
pub struct Solution {
    /// ψ at the nodes [Wb/rad].
    pub psi: Vec<f64>,
    /// (B_r, B_z) per triangle [T].
    pub b: Vec<(f64, f64)>,
    /// Newton iterations (0 for a linear problem: one solve).
    pub iterations: usize,
    /// Magnetic energy 2π ∫ w(B) r dA [J].
    pub energy_j: f64,
    /// Work of the sources ½ 2π ∫ J ψ dA [J] (equals the energy for linear materials).
    pub source_work_j: f64,
}

struct Geo {
    area: f64,
    rc: f64,
    grad: [(f64, f64); 3],
}

fn geometry(mesh: &Mesh) -> Vec<Geo> {
    mesh.tris
        .iter()
        .map(|t| {
            let p: Vec<(f64, f64)> = t.iter().map(|&n| mesh.coords(n)).collect();
            let area2 = (p[1].0 - p[0].0) * (p[2].1 - p[0].1) - (p[2].0 - p[0].0) * (p[1].1 - p[0].1);
            let mut grad = [(0.0, 0.0); 3];
            for k in 0..3 {
                let (j, l) = ((k + 1) % 3, (k + 2) % 3);
                grad[k] = ((p[j].1 - p[l].1) / area2, (p[l].0 - p[j].0) / area2);
            }
            Geo { area: 0.5 * area2.abs(), rc: (p[0].0 + p[1].0 + p[2].0) / 3.0, grad }
        })
        .collect()
}

/// Banded symmetric positive definite matrix (lower band).
struct Band {
    n: usize,
    bw: usize,
    a: Vec<f64>,
}

impl Band {
    fn new(n: usize, bw: usize) -> Self {
        Self { n, bw, a: vec![0.0; n * (bw + 1)] }
    }
    fn add(&mut self, i: usize, j: usize, v: f64) {
        let (i, j) = if i >= j { (i, j) } else { (j, i) };
        debug_assert!(i - j <= self.bw);
        self.a[i * (self.bw + 1) + (i - j)] += v;
    }
    /// In-place Cholesky, then solves for `b`.
    fn solve(mut self, b: &mut [f64]) -> Result<()> {
        let (n, w) = (self.n, self.bw);
        let at = |i: usize, k: usize| i * (w + 1) + k; // element (i, i − k)
        for j in 0..n {
            let lo = j.saturating_sub(w);
            let mut s = self.a[at(j, 0)];
            for k in lo..j {
                let l = self.a[at(j, j - k)];
                s -= l * l;
            }
            if !(s > 0.0) {
                return Err(MagError::Solve(format!("matrix not positive definite at row {j}")));
            }
            let d = s.sqrt();
            self.a[at(j, 0)] = d;
            for i in j + 1..(j + w + 1).min(n) {
                let lo2 = i.saturating_sub(w).max(lo);
                let mut s = self.a[at(i, i - j)];
                for k in lo2..j {
                    s -= self.a[at(i, i - k)] * self.a[at(j, j - k)];
                }
                self.a[at(i, i - j)] = s / d;
            }
        }
        for i in 0..n {
            let mut s = b[i];
            for k in i.saturating_sub(w)..i {
                s -= self.a[at(i, i - k)] * b[k];
            }
            b[i] = s / self.a[at(i, 0)];
        }
        for i in (0..n).rev() {
            let mut s = b[i];
            for k in i + 1..(i + w + 1).min(n) {
                s -= self.a[at(k, k - i)] * b[k];
            }
            b[i] = s / self.a[at(i, 0)];
        }
        Ok(())
    }
}

/// w(B) = ∫₀^B H db for a material.
fn energy_density(m: &Material, b: f64) -> f64 {
    match m {
        Material::Linear { relative_permeability } => b * b / (2.0 * MU0 * relative_permeability),
        Material::Nonlinear(c) => c.energy_density(b),
    }
}

impl Problem {
    fn fixed(&self) -> Vec<bool> {
        let m = &self.mesh;
        (0..m.nodes())
            .map(|n| {
                let (r, _) = m.coords(n);
                let (outer, bottom, top) = m.boundary(n);
                r == 0.0 || outer || (self.ends == Ends::Dirichlet && (bottom || top))
            })
            .collect()
    }

    fn check(&self) -> Result<()> {
        let nreg = self.mesh.region.iter().copied().max().unwrap_or(0) + 1;
        if self.materials.len() < nreg || self.current_density_a_m2.len() < nreg {
            return Err(MagError::Solve(format!("{} regions in the mesh, {} materials, {} current densities", nreg, self.materials.len(), self.current_density_a_m2.len())));
        }
        Ok(())
    }

    /// Solves the problem.
    ///
    /// # Errors
    /// Inconsistent regions, a singular matrix, or no convergence.
    pub fn solve(&self, s: &SolveSettings) -> Result<Solution> {
        self.solve_from(s, None)
    }

    /// Solves the problem starting Newton from `initial` (ψ at the nodes, e.g. the solution at
    /// a nearby current on the same mesh); boundary values are kept at zero.
    ///
    /// # Errors
    /// As [`Problem::solve`]; an initial vector of the wrong length.
    pub fn solve_from(&self, s: &SolveSettings, initial: Option<&[f64]>) -> Result<Solution> {
        self.check()?;
        let mesh = &self.mesh;
        let geo = geometry(mesh);
        let fixed = self.fixed();
        let nn = mesh.nodes();
        // free-node numbering keeps the node order (bandwidth unchanged)
        let mut map = vec![usize::MAX; nn];
        let mut nf = 0;
        for n in 0..nn {
            if !fixed[n] {
                map[n] = nf;
                nf += 1;
            }
        }
        let bw = mesh.bandwidth();
        let mut f = vec![0.0; nf];
        for (e, t) in mesh.tris.iter().enumerate() {
            let j = self.current_density_a_m2[mesh.region[e]];
            if j != 0.0 {
                for &n in t {
                    if map[n] != usize::MAX {
                        f[map[n]] += j * geo[e].area / 3.0;
                    }
                }
            }
        }
        let fnorm = f.iter().fold(0.0f64, |a, v| a.max(v.abs())).max(1e-300);
        let nonlinear = self.materials.iter().any(Material::is_nonlinear);
        let mut psi = vec![0.0; nn];
        if let Some(init) = initial {
            if init.len() != nn {
                return Err(MagError::Solve(format!("initial solution has {} values for {nn} nodes", init.len())));
            }
            for n in 0..nn {
                if map[n] != usize::MAX {
                    psi[n] = init[n];
                }
            }
        }
        let grad_of = |psi: &[f64], e: usize| {
            let t = &mesh.tris[e];
            let g = &geo[e].grad;
            (0..3).fold((0.0, 0.0), |acc, k| (acc.0 + psi[t[k]] * g[k].0, acc.1 + psi[t[k]] * g[k].1))
        };
        let functional = |psi: &[f64]| {
            let mut p = 0.0;
            for (e, t) in mesh.tris.iter().enumerate() {
                let (gr, gz) = grad_of(psi, e);
                let b = (gr * gr + gz * gz).sqrt() / geo[e].rc;
                p += geo[e].area * geo[e].rc * energy_density(&self.materials[mesh.region[e]], b);
                let j = self.current_density_a_m2[mesh.region[e]];
                if j != 0.0 {
                    p -= j * geo[e].area / 3.0 * t.iter().map(|&n| psi[n]).sum::<f64>();
                }
            }
            p
        };
        // assemble residual and (tangent or secant) matrix at psi
        let assemble = |psi: &[f64], tangent: bool| -> (Band, Vec<f64>) {
            let mut k = Band::new(nf, bw);
            let mut r: Vec<f64> = f.iter().map(|v| -v).collect();
            for (e, t) in mesh.tris.iter().enumerate() {
                let ge = &geo[e];
                let (gr, gz) = grad_of(psi, e);
                let gn = (gr * gr + gz * gz).sqrt();
                let b = gn / ge.rc;
                let (nu, dnu) = self.materials[mesh.region[e]].nu(b);
                let c = ge.area / ge.rc;
                for a in 0..3 {
                    let ia = map[t[a]];
                    if ia == usize::MAX {
                        continue;
                    }
                    let ga = ge.grad[a];
                    r[ia] += c * nu * (ga.0 * gr + ga.1 * gz);
                    for bb in 0..3 {
                        let ib = map[t[bb]];
                        if ib == usize::MAX || ib > ia {
                            continue;
                        }
                        let gb = ge.grad[bb];
                        let mut v = c * nu * (ga.0 * gb.0 + ga.1 * gb.1);
                        if tangent && gn > 0.0 && dnu != 0.0 {
                            v += c * dnu / (gn * ge.rc) * (ga.0 * gr + ga.1 * gz) * (gb.0 * gr + gb.1 * gz);
                        }
                        k.add(ia, ib, v);
                    }
                }
            }
            (k, r)
        };
        let mut iterations = 0;
        let mut use_tangent = true;
        loop {
            let (k, r) = assemble(&psi, use_tangent);
            let rn = r.iter().fold(0.0f64, |a, v| a.max(v.abs()));
            if iterations > 0 && rn <= s.tolerance * fnorm {
                break;
            }
            if !nonlinear && iterations == 1 {
                break;
            }
            if iterations >= s.max_iterations {
                return Err(MagError::Solve(format!("Newton did not converge in {} iterations (residual {:.3e} of the source)", s.max_iterations, rn / fnorm)));
            }
            let mut d: Vec<f64> = r.iter().map(|v| -v).collect();
            k.solve(&mut d)?;
            iterations += 1;
            if !nonlinear {
                for n in 0..nn {
                    if map[n] != usize::MAX {
                        psi[n] += d[map[n]];
                    }
                }
                continue;
            }
            // backtracking on the convex functional
            let p0 = functional(&psi);
            let mut lam = 1.0;
            let mut accepted = false;
            for _ in 0..30 {
                let mut trial = psi.clone();
                for n in 0..nn {
                    if map[n] != usize::MAX {
                        trial[n] += lam * d[map[n]];
                    }
                }
                if functional(&trial) <= p0 + 1e-14 * p0.abs() {
                    psi = trial;
                    accepted = true;
                    break;
                }
                lam *= 0.5;
            }
            if !accepted {
                if use_tangent {
                    // Newton stalled: continue with Picard (frozen reluctivity), always a descent
                    use_tangent = false;
                    continue;
                }
                break;
            }
            let step = d.iter().fold(0.0f64, |a, v| a.max(v.abs())) * lam;
            let scale = psi.iter().fold(0.0f64, |a, v| a.max(v.abs())).max(1e-300);
            if step <= 1e-13 * scale {
                break;
            }
        }
        let mut b = Vec::with_capacity(mesh.tris.len());
        let mut energy = 0.0;
        let mut work = 0.0;
        for (e, t) in mesh.tris.iter().enumerate() {
            let (gr, gz) = grad_of(&psi, e);
            let rc = geo[e].rc;
            let (br, bz) = (-gz / rc, gr / rc);
            b.push((br, bz));
            energy += 2.0 * std::f64::consts::PI * geo[e].area * rc * energy_density(&self.materials[mesh.region[e]], (br * br + bz * bz).sqrt());
            let j = self.current_density_a_m2[mesh.region[e]];
            work += 0.5 * 2.0 * std::f64::consts::PI * j * geo[e].area / 3.0 * t.iter().map(|&n| psi[n]).sum::<f64>();
        }
        Ok(Solution { psi, b, iterations, energy_j: energy, source_work_j: work })
    }
}

impl Solution {
    /// |B| in triangle `e`.
    pub fn b_abs(&self, e: usize) -> f64 {
        let (a, b) = self.b[e];
        (a * a + b * b).sqrt()
    }
}
