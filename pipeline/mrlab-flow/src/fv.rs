//! A 1-D finite-volume solver for fully developed gap flow of any generalised Newtonian fluid,
//! with a regularised viscosity (the general case, where no exact solution exists, and the
//! independent check of the exact solver).
//!
//! The gap is split into N equal cells; the unknowns are the cell-centre velocities, the walls
//! are Dirichlet conditions half a cell away. The face flux is r_f τ(γ̇_f) with
//! γ̇_f = (u_{i+1} − u_i)/Δx and τ from the law's apparent viscosity (Papanastasiou's
//! regularisation τ_y (1 − e^{−m γ̇})/γ̇ for the yield term). The non-linear system is solved by
//! Newton's method (tridiagonal Jacobian from the tangent viscosity) with a backtracking line
//! search, continued in the regularisation parameter m from a Newtonian start. Second-order
//! accurate for smooth profiles; the kinks at yield surfaces limit the observed order (see the
//! tests).

use crate::fluid::Law;
use crate::gap::{Geometry, Walls};
use crate::{FlowError, Result};

/// Settings of the finite-volume solve.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FvSettings {
    /// Number of cells across the gap.
    pub cells: usize,
    /// Papanastasiou regularisation parameter m [s] (larger: closer to the ideal yield).
    pub regularisation_s: f64,
    /// Newton tolerance on the residual, relative to the pressure-force scale.
    pub tolerance: f64,
    /// Newton iterations at most (per continuation stage).
    pub max_iterations: usize,
}

impl Default for FvSettings {
    fn default() -> Self {
        Self { cells: 200, regularisation_s: 1.0, tolerance: 1e-10, max_iterations: 200 }
    }
}

/// A finite-volume solution.
#[derive(Debug, Clone)]
pub struct FvProfile {
    /// Cell centres.
    pub x: Vec<f64>,
    /// Velocities at the centres [m/s].
    pub u: Vec<f64>,
    /// Flow rate [m³/s].
    pub flow_rate_m3_s: f64,
    /// Wall shear stresses (inner, outer) [Pa] from the one-sided wall gradients.
    pub wall_stresses_pa: (f64, f64),
    /// Newton iterations used (all continuation stages).
    pub iterations: usize,
}

fn face_metric(geom: &Geometry, x: f64) -> f64 {
    match geom {
        Geometry::Annulus { .. } => x,
        Geometry::Plates { .. } => 1.0,
    }
}

struct Disc {
    n: usize,
    dx: f64,
    xc: Vec<f64>,
    /// metric at faces 0..=n (face 0 = inner wall, face n = outer wall)
    rf: Vec<f64>,
    /// metric × dx at centres (the source weight)
    vol: Vec<f64>,
}

fn discretise(geom: &Geometry, n: usize) -> Disc {
    let (lo, hi) = geom.span();
    let dx = (hi - lo) / n as f64;
    let xc: Vec<f64> = (0..n).map(|i| lo + (i as f64 + 0.5) * dx).collect();
    let rf: Vec<f64> = (0..=n).map(|i| face_metric(geom, lo + i as f64 * dx)).collect();
    let vol: Vec<f64> = xc.iter().map(|&x| face_metric(geom, x) * dx).collect();
    Disc { n, dx, xc, rf, vol }
}

/// Face gradients and fluxes for velocity u: (γ̇_f, flux_f = r_f τ(γ̇_f), dflux/dγ̇).
fn face_fluxes(d: &Disc, law: &Law, m: f64, u: &[f64], walls: Walls) -> (Vec<f64>, Vec<f64>, Vec<f64>) {
    let n = d.n;
    let mut gr = vec![0.0; n + 1];
    gr[0] = (u[0] - walls.inner_m_s) / (0.5 * d.dx);
    gr[n] = (walls.outer_m_s - u[n - 1]) / (0.5 * d.dx);
    for i in 1..n {
        gr[i] = (u[i] - u[i - 1]) / d.dx;
    }
    let mut flux = vec![0.0; n + 1];
    let mut dflux = vec![0.0; n + 1];
    for i in 0..=n {
        let g = gr[i].abs();
        flux[i] = d.rf[i] * law.apparent_viscosity(g, m) * gr[i];
        dflux[i] = d.rf[i] * law.tangent_viscosity(g, m);
    }
    (gr, flux, dflux)
}

/// Residual R_i = flux_{i+1/2} − flux_{i−1/2} + G vol_i (zero at the solution).
fn residual(d: &Disc, flux: &[f64], g: f64) -> Vec<f64> {
    (0..d.n).map(|i| flux[i + 1] - flux[i] + g * d.vol[i]).collect()
}

fn thomas(sub: &[f64], diag: &[f64], sup: &[f64], rhs: &[f64]) -> Option<Vec<f64>> {
    let n = diag.len();
    let mut c = vec![0.0; n];
    let mut dd = vec![0.0; n];
    let mut beta = diag[0];
    if beta == 0.0 {
        return None;
    }
    c[0] = sup[0] / beta;
    dd[0] = rhs[0] / beta;
    for i in 1..n {
        beta = diag[i] - sub[i] * c[i - 1];
        if beta == 0.0 || !beta.is_finite() {
            return None;
        }
        c[i] = if i + 1 < n { sup[i] / beta } else { 0.0 };
        dd[i] = (rhs[i] - sub[i] * dd[i - 1]) / beta;
    }
    let mut x = vec![0.0; n];
    x[n - 1] = dd[n - 1];
    for i in (0..n - 1).rev() {
        x[i] = dd[i] - c[i] * x[i + 1];
    }
    Some(x)
}

/// Solves the flow for pressure gradient G = −dp/dz [Pa/m].
///
/// # Errors
/// [`FlowError::Solve`] for fewer than 2 cells, a degenerate gap or a Newton failure.
pub fn solve(
    geometry: Geometry,
    law: Law,
    pressure_gradient_pa_m: f64,
    walls: Walls,
    settings: &FvSettings,
) -> Result<FvProfile> {
    let n = settings.cells;
    if n < 2 {
        return Err(FlowError::Solve("the finite-volume solver needs at least 2 cells".into()));
    }
    let (lo, hi) = geometry.span();
    if !(hi > lo && lo >= 0.0) {
        return Err(FlowError::Solve(format!("degenerate gap {lo}..{hi} m")));
    }
    let d = discretise(&geometry, n);
    let g = pressure_gradient_pa_m;
    let mut u: Vec<f64> =
        d.xc.iter().map(|&x| walls.inner_m_s + (walls.outer_m_s - walls.inner_m_s) * (x - lo) / (hi - lo)).collect();
    // continuation in m: Newtonian-like start (m small), up to the target
    let target_m = settings.regularisation_s;
    let mut stages = Vec::new();
    if matches!(law, Law::Bingham { .. } | Law::HerschelBulkley { .. }) && law.yield_stress_pa() > 0.0 {
        let mut m = target_m.min(1e-6);
        while m < target_m {
            stages.push(m);
            m *= 10.0;
        }
    }
    stages.push(target_m);
    let scale = g.abs() * d.vol.iter().sum::<f64>() + law.critical_stress_pa() * d.rf[n] + 1e-12;
    let mut iterations = 0;
    for &m in &stages {
        let mut converged = false;
        for _ in 0..settings.max_iterations {
            iterations += 1;
            let (_, flux, dflux) = face_fluxes(&d, &law, m, &u, walls);
            let r = residual(&d, &flux, g);
            let rn = r.iter().fold(0.0f64, |a, v| a.max(v.abs()));
            if rn <= settings.tolerance * scale {
                converged = true;
                break;
            }
            // Jacobian: dR_i/du_{i-1} = dflux_i / dx (face i), dR_i/du_{i+1} = dflux_{i+1}/dx
            let mut sub = vec![0.0; n];
            let mut diag = vec![0.0; n];
            let mut sup = vec![0.0; n];
            for i in 0..n {
                let wl = if i == 0 { dflux[0] / (0.5 * d.dx) } else { dflux[i] / d.dx };
                let wr = if i == n - 1 { dflux[n] / (0.5 * d.dx) } else { dflux[i + 1] / d.dx };
                diag[i] = -(wl + wr);
                if i > 0 {
                    sub[i] = wl;
                }
                if i + 1 < n {
                    sup[i] = wr;
                }
            }
            let neg: Vec<f64> = r.iter().map(|v| -v).collect();
            let du = thomas(&sub, &diag, &sup, &neg)
                .ok_or_else(|| FlowError::Solve("singular finite-volume Jacobian".into()))?;
            // a step at round-off level: converged to machine precision
            let umax = u.iter().chain([&walls.inner_m_s, &walls.outer_m_s]).fold(0.0f64, |a, v| a.max(v.abs()));
            if du.iter().fold(0.0f64, |a, v| a.max(v.abs())) <= 1e-13 * umax.max(1e-300) {
                converged = true;
                break;
            }
            // backtracking line search on the max-norm of the residual
            let mut lambda = 1.0;
            let mut accepted = false;
            for _ in 0..30 {
                let trial: Vec<f64> = u.iter().zip(&du).map(|(a, b)| a + lambda * b).collect();
                let (_, f2, _) = face_fluxes(&d, &law, m, &trial, walls);
                let r2 = residual(&d, &f2, g);
                let rn2 = r2.iter().fold(0.0f64, |a, v| a.max(v.abs()));
                if rn2 < rn || rn2 <= settings.tolerance * scale {
                    u = trial;
                    accepted = true;
                    break;
                }
                lambda *= 0.5;
            }
            if !accepted {
                // no decrease: take a small step anyway (the residual is flat near a plug)
                u = u.iter().zip(&du).map(|(a, b)| a + lambda * b).collect();
            }
        }
        if !converged {
            return Err(FlowError::Solve(format!(
                "Newton did not converge in {} iterations (m = {m} s, {n} cells)",
                settings.max_iterations
            )));
        }
    }
    // flow rate: midpoint rule on the cells (second order)
    let q = match geometry {
        Geometry::Annulus { .. } => {
            2.0 * std::f64::consts::PI * d.xc.iter().zip(&u).map(|(x, v)| x * v * d.dx).sum::<f64>()
        }
        Geometry::Plates { width_m, .. } => width_m * u.iter().map(|v| v * d.dx).sum::<f64>(),
    };
    let (gr, _, _) = face_fluxes(&d, &law, target_m, &u, walls);
    let wi = law.apparent_viscosity(gr[0].abs(), target_m) * gr[0];
    let wo = law.apparent_viscosity(gr[n].abs(), target_m) * gr[n];
    Ok(FvProfile { x: d.xc, u, flow_rate_m3_s: q, wall_stresses_pa: (wi, wo), iterations })
}
