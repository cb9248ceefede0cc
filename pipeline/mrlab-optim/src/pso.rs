//! Particle swarm optimisation (thesis Appendix B).

use rand::{Rng as _, SeedableRng as _};
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

use mrlab_core::{Cost, IterState, Observe};

use crate::{Bounds, OptimError, Result};

/// What happens to a particle that leaves the box.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Boundary {
    /// Position clamped to the bound, velocity kept (Appendix B: `max(Loc, VarMin)`, `min(Loc, VarMax)`).
    Clamp,
    /// Position clamped and the velocity component zeroed.
    Absorb,
    /// Position mirrored back inside and the velocity component reversed.
    Reflect,
}

/// PSO settings.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PsoSettings {
    /// Swarm size (`nPop`).
    pub particles: usize,
    /// Iterations (`MaxIt`).
    pub iterations: usize,
    /// Initial inertia `w`.
    pub w: f64,
    /// Inertia damping per iteration (`wdamp`); 1 for constant inertia.
    pub w_damp: f64,
    /// Cognitive coefficient `c1`.
    pub c1: f64,
    /// Social coefficient `c2`.
    pub c2: f64,
    /// Velocity clamp as a fraction of each variable's range (`None`: no clamp, as in Appendix B).
    pub velocity_clamp: Option<f64>,
    /// Boundary handling.
    pub boundary: Boundary,
    /// RNG seed.
    pub seed: u64,
}

impl PsoSettings {
    /// Appendix B: 100 particles, 1000 iterations, `w = 1`, `wdamp = 0.99`, `c1 = 2`, `c2 = 3`,
    /// clamped positions, no velocity clamp.
    pub fn appendix_b(seed: u64) -> Self {
        Self {
            particles: 100,
            iterations: 1000,
            w: 1.0,
            w_damp: 0.99,
            c1: 2.0,
            c2: 3.0,
            velocity_clamp: None,
            boundary: Boundary::Clamp,
            seed,
        }
    }

    /// Table 4.3: 100 particles, 1000 iterations, `w = 1` (undamped), `c1 = 1.9`, `c2 = 2.5`.
    pub fn table_4_3(seed: u64) -> Self {
        Self { w_damp: 1.0, c1: 1.9, c2: 2.5, ..Self::appendix_b(seed) }
    }
}

/// Outcome of a PSO run.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PsoResult {
    /// Best position.
    pub x: Vec<f64>,
    /// Best value.
    pub f: f64,
    /// Best value after each iteration (`BObjts`).
    pub history: Vec<f64>,
    /// Objective evaluations.
    pub evaluations: usize,
}

/// Minimises `f` over `bounds`.
///
/// Per iteration and particle, as Appendix B: `v ← w v + c1 r1 ∘ (p − x) + c2 r2 ∘ (g − x)` with
/// `r1, r2 ~ U(0,1)ⁿ`, `x ← x + v`, bounds handling, evaluation, personal and global best
/// updated immediately (asynchronous); then `w ← w · wdamp`.
///
/// # Errors
/// Zero particles or iterations, a run beyond [`crate::MAX_PARTICLES`] or
/// [`crate::MAX_SWARM_EVALUATIONS`], a non-finite coefficient, or a velocity clamp that is not a
/// positive finite fraction.
pub fn pso(f: &dyn Cost, bounds: &Bounds, s: &PsoSettings, obs: &mut dyn Observe) -> Result<PsoResult> {
    if s.particles == 0 || s.iterations == 0 {
        return Err(OptimError::Settings("particles and iterations must be positive".into()));
    }
    if ![s.w, s.w_damp, s.c1, s.c2].iter().all(|v| v.is_finite()) {
        return Err(OptimError::Settings("w, w_damp, c1 and c2 must be finite".into()));
    }
    if let Some(c) = s.velocity_clamp
        && !(c > 0.0 && c.is_finite())
    {
        return Err(OptimError::Settings(format!(
            "velocity clamp {c}: expected a positive fraction of each variable's range"
        )));
    }
    let n = bounds.dim();
    crate::check_swarm(s.particles, "particles", s.iterations, n)?;
    let mut rng = ChaCha8Rng::seed_from_u64(s.seed);
    let range: Vec<f64> = (0..n).map(|k| bounds.hi[k] - bounds.lo[k]).collect();
    let vmax: Option<Vec<f64>> = s.velocity_clamp.map(|c| range.iter().map(|r| c * r).collect());
    let mut x: Vec<Vec<f64>> =
        (0..s.particles).map(|_| (0..n).map(|k| bounds.lo[k] + rng.random::<f64>() * range[k]).collect()).collect();
    let mut v = vec![vec![0.0; n]; s.particles];
    let mut fx: Vec<f64> = x.iter().map(|p| nan_last(f.cost(p))).collect();
    let mut evaluations = s.particles;
    let mut pbest = x.clone();
    let mut pbest_f = fx.clone();
    let mut g = 0;
    for i in 1..s.particles {
        if pbest_f[i] < pbest_f[g] {
            g = i;
        }
    }
    let mut gbest = pbest[g].clone();
    let mut gbest_f = pbest_f[g];
    let mut w = s.w;
    let mut history = Vec::with_capacity(s.iterations);
    for it in 1..=s.iterations {
        for i in 0..s.particles {
            for k in 0..n {
                let r1: f64 = rng.random();
                let r2: f64 = rng.random();
                let mut vk = w * v[i][k] + s.c1 * r1 * (pbest[i][k] - x[i][k]) + s.c2 * r2 * (gbest[k] - x[i][k]);
                if let Some(vm) = &vmax {
                    vk = vk.clamp(-vm[k], vm[k]);
                }
                let mut xk = x[i][k] + vk;
                match s.boundary {
                    Boundary::Clamp => xk = xk.clamp(bounds.lo[k], bounds.hi[k]),
                    Boundary::Absorb => {
                        if xk < bounds.lo[k] || xk > bounds.hi[k] {
                            xk = xk.clamp(bounds.lo[k], bounds.hi[k]);
                            vk = 0.0;
                        }
                    }
                    Boundary::Reflect => {
                        if xk < bounds.lo[k] {
                            xk = (2.0 * bounds.lo[k] - xk).min(bounds.hi[k]);
                            vk = -vk;
                        } else if xk > bounds.hi[k] {
                            xk = (2.0 * bounds.hi[k] - xk).max(bounds.lo[k]);
                            vk = -vk;
                        }
                    }
                }
                v[i][k] = vk;
                x[i][k] = xk;
            }
            fx[i] = nan_last(f.cost(&x[i]));
            evaluations += 1;
            if fx[i] < pbest_f[i] {
                pbest[i].copy_from_slice(&x[i]);
                pbest_f[i] = fx[i];
                if pbest_f[i] < gbest_f {
                    gbest.copy_from_slice(&x[i]);
                    gbest_f = fx[i];
                }
            }
        }
        history.push(gbest_f);
        obs.observe(&IterState {
            solver: "pso",
            iter: it,
            cost: gbest_f,
            best: &gbest,
            evaluations,
            detail: &[("inertia", w)],
        });
        w *= s.w_damp;
    }
    Ok(PsoResult { x: gbest, f: gbest_f, history, evaluations })
}

/// `NaN` costs (undefined objective) rank after every number.
fn nan_last(v: f64) -> f64 {
    if v.is_nan() { f64::INFINITY } else { v }
}
