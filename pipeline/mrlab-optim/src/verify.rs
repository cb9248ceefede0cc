//! Independent verification of optima: dense grids and multi-start bounded Nelder-Mead.

use serde::{Deserialize, Serialize};

use mrlab_core::{Cost, IterState, MultiCost, Observe};

use crate::Bounds;
use crate::mopso::{ParetoPoint, dominates};

/// A verified minimum.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Verified {
    /// Best point found by the grid.
    pub grid_x: Vec<f64>,
    /// Its value.
    pub grid_f: f64,
    /// Grid points per dimension.
    pub grid_points: usize,
    /// Best point found by multi-start Nelder-Mead (started from the best grid points).
    pub local_x: Vec<f64>,
    /// Its value.
    pub local_f: f64,
}

/// Evaluates `f` on a regular grid of `m` points per dimension (bounds included).
fn grid_points(bounds: &Bounds, m: usize) -> impl Iterator<Item = Vec<f64>> + '_ {
    let n = bounds.dim();
    let total = m.pow(n as u32);
    (0..total).map(move |mut idx| {
        (0..n)
            .map(|k| {
                let i = idx % m;
                idx /= m;
                bounds.lo[k] + (bounds.hi[k] - bounds.lo[k]) * i as f64 / (m - 1).max(1) as f64
            })
            .collect()
    })
}

/// Nelder-Mead on the box (points clamped into it), standard coefficients (1, 2, 0.5, 0.5); the
/// best vertex after every iteration goes to `obs` (solver `nelder-mead`).
pub fn nelder_mead(
    f: &dyn Cost,
    bounds: &Bounds,
    x0: &[f64],
    max_evals: usize,
    tol: f64,
    obs: &mut dyn Observe,
) -> (Vec<f64>, f64) {
    let n = x0.len();
    let clampv = |mut x: Vec<f64>| {
        bounds.clamp(&mut x);
        x
    };
    let mut simplex: Vec<Vec<f64>> = vec![clampv(x0.to_vec())];
    for k in 0..n {
        let mut p = x0.to_vec();
        let step = 0.05 * (bounds.hi[k] - bounds.lo[k]);
        p[k] = if p[k] + step <= bounds.hi[k] { p[k] + step } else { p[k] - step };
        simplex.push(clampv(p));
    }
    let mut fs: Vec<f64> = simplex.iter().map(|p| f.cost(p)).collect();
    let mut evals = n + 1;
    let mut iter = 0;
    while evals < max_evals {
        let mut idx: Vec<usize> = (0..=n).collect();
        idx.sort_by(|&a, &b| fs[a].total_cmp(&fs[b]));
        simplex = idx.iter().map(|&i| simplex[i].clone()).collect();
        fs = idx.iter().map(|&i| fs[i]).collect();
        if iter > 0 {
            let state = IterState {
                solver: "nelder-mead",
                iter,
                cost: fs[0],
                best: &simplex[0],
                evaluations: evals,
                detail: &[],
            };
            obs.observe(&state);
        }
        iter += 1;
        if (fs[n] - fs[0]).abs() <= tol * (fs[0].abs() + tol) {
            break;
        }
        let centroid: Vec<f64> = (0..n).map(|k| simplex[..n].iter().map(|p| p[k]).sum::<f64>() / n as f64).collect();
        let along = |t: f64| clampv((0..n).map(|k| centroid[k] + t * (simplex[n][k] - centroid[k])).collect());
        let xr = along(-1.0);
        let fr = f.cost(&xr);
        evals += 1;
        if fr < fs[0] {
            let xe = along(-2.0);
            let fe = f.cost(&xe);
            evals += 1;
            if fe < fr {
                simplex[n] = xe;
                fs[n] = fe;
            } else {
                simplex[n] = xr;
                fs[n] = fr;
            }
        } else if fr < fs[n - 1] {
            simplex[n] = xr;
            fs[n] = fr;
        } else {
            let xc = if fr < fs[n] { along(-0.5) } else { along(0.5) };
            let fc = f.cost(&xc);
            evals += 1;
            if fc < fs[n].min(fr) {
                simplex[n] = xc;
                fs[n] = fc;
            } else {
                for i in 1..=n {
                    simplex[i] =
                        clampv((0..n).map(|k| simplex[0][k] + 0.5 * (simplex[i][k] - simplex[0][k])).collect());
                    fs[i] = f.cost(&simplex[i]);
                    evals += 1;
                }
            }
        }
    }
    let best = (0..=n).min_by(|&a, &b| fs[a].total_cmp(&fs[b])).unwrap_or(0);
    (simplex[best].clone(), fs[best])
}

/// Verifies a minimum with an `m`-point-per-dimension grid and Nelder-Mead from the 10 best
/// grid points (each Nelder-Mead run reports to `obs`).
pub fn verify_minimum(f: &dyn Cost, bounds: &Bounds, m: usize, obs: &mut dyn Observe) -> Verified {
    let mut best: Vec<(f64, Vec<f64>)> = Vec::new();
    for p in grid_points(bounds, m) {
        let v = f.cost(&p);
        if best.len() < 10 || v < best[best.len() - 1].0 {
            best.push((v, p));
            best.sort_by(|a, b| a.0.total_cmp(&b.0));
            best.truncate(10);
        }
    }
    let (grid_f, grid_x) = best[0].clone();
    let mut local = (grid_x.clone(), grid_f);
    for (_, p) in &best {
        let r = nelder_mead(f, bounds, p, 20_000, 1e-14, obs);
        if r.1 < local.1 {
            local = r;
        }
    }
    Verified { grid_x, grid_f, grid_points: m, local_x: local.0, local_f: local.1 }
}

/// The non-dominated subset of objective vectors evaluated on an `m`-per-dimension grid: a
/// reference Pareto front independent of any optimiser.
pub fn grid_front(f: &dyn MultiCost, bounds: &Bounds, m: usize) -> Vec<ParetoPoint> {
    let mut pts: Vec<ParetoPoint> = grid_points(bounds, m)
        .map(|x| {
            let fx = f.costs(&x);
            ParetoPoint { x, f: fx }
        })
        .collect();
    pts.sort_by(|a, b| a.f[0].total_cmp(&b.f[0]).then(a.f[1].total_cmp(&b.f[1])));
    let mut front: Vec<ParetoPoint> = Vec::new();
    for p in pts {
        if !front.iter().any(|q| dominates(&q.f, &p.f) || q.f == p.f) {
            front.retain(|q| !dominates(&p.f, &q.f));
            front.push(p);
        }
    }
    front
}
