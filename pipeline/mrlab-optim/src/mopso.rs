//! Multi-objective particle swarm optimisation with a Pareto archive.

use rand::{Rng as _, SeedableRng as _};
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

use crate::{Bounds, OptimError, Result};

/// MOPSO settings.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct MopsoSettings {
    /// Swarm size.
    pub particles: usize,
    /// Iterations.
    pub iterations: usize,
    /// Maximum archive size (pruned by crowding distance).
    pub archive_size: usize,
    /// Inertia.
    pub w: f64,
    /// Inertia damping per iteration.
    pub w_damp: f64,
    /// Cognitive coefficient.
    pub c1: f64,
    /// Social coefficient (towards the archive leader).
    pub c2: f64,
    /// Initial mutation probability (decays linearly to zero), Coello et al. (2004).
    pub mutation: f64,
    /// RNG seed.
    pub seed: u64,
}

impl MopsoSettings {
    /// Defaults: 100 particles, 500 iterations, archive 100, w 0.5 (damping 0.99), c1 1, c2 2,
    /// mutation 0.1.
    pub fn new(seed: u64) -> Self {
        Self {
            particles: 100,
            iterations: 500,
            archive_size: 100,
            w: 0.5,
            w_damp: 0.99,
            c1: 1.0,
            c2: 2.0,
            mutation: 0.1,
            seed,
        }
    }
}

/// A member of the Pareto archive.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ParetoPoint {
    /// Decision variables.
    pub x: Vec<f64>,
    /// Objectives (minimised).
    pub f: Vec<f64>,
}

/// `a` dominates `b` (all ≤, one <).
pub fn dominates(a: &[f64], b: &[f64]) -> bool {
    a.iter().zip(b).all(|(x, y)| x <= y) && a.iter().zip(b).any(|(x, y)| x < y)
}

/// Crowding distances of a set of objective vectors (NSGA-II definition; extremes infinite).
pub fn crowding(points: &[Vec<f64>]) -> Vec<f64> {
    let n = points.len();
    let mut d = vec![0.0; n];
    if n == 0 {
        return d;
    }
    let m = points[0].len();
    for k in 0..m {
        let mut idx: Vec<usize> = (0..n).collect();
        idx.sort_by(|&a, &b| points[a][k].total_cmp(&points[b][k]));
        let (lo, hi) = (points[idx[0]][k], points[idx[n - 1]][k]);
        d[idx[0]] = f64::INFINITY;
        d[idx[n - 1]] = f64::INFINITY;
        if hi > lo {
            for w in 1..n.saturating_sub(1) {
                d[idx[w]] += (points[idx[w + 1]][k] - points[idx[w - 1]][k]) / (hi - lo);
            }
        }
    }
    d
}

fn insert(archive: &mut Vec<ParetoPoint>, p: ParetoPoint, max: usize) {
    if archive.iter().any(|a| dominates(&a.f, &p.f) || a.f == p.f) {
        return;
    }
    archive.retain(|a| !dominates(&p.f, &a.f));
    archive.push(p);
    while archive.len() > max {
        let c = crowding(&archive.iter().map(|a| a.f.clone()).collect::<Vec<_>>());
        let (worst, _) = c.iter().enumerate().min_by(|a, b| a.1.total_cmp(b.1)).unwrap_or((0, &0.0));
        archive.remove(worst);
    }
}

/// Runs MOPSO and returns the archive sorted by the first objective.
///
/// # Errors
/// Invalid settings.
pub fn mopso(
    f: &dyn mrlab_core::MultiCost,
    bounds: &Bounds,
    s: &MopsoSettings,
    obs: &mut dyn mrlab_core::Observe,
) -> Result<Vec<ParetoPoint>> {
    if s.particles == 0 || s.iterations == 0 || s.archive_size == 0 {
        return Err(OptimError::Settings("particles, iterations and archive size must be positive".into()));
    }
    let n = bounds.dim();
    crate::check_swarm(s.particles, "particles", s.iterations, n)?;
    let mut rng = ChaCha8Rng::seed_from_u64(s.seed);
    let range: Vec<f64> = (0..n).map(|k| bounds.hi[k] - bounds.lo[k]).collect();
    let mut x: Vec<Vec<f64>> =
        (0..s.particles).map(|_| (0..n).map(|k| bounds.lo[k] + rng.random::<f64>() * range[k]).collect()).collect();
    let mut v = vec![vec![0.0; n]; s.particles];
    let mut fx: Vec<Vec<f64>> = x.iter().map(|p| f.costs(p)).collect();
    let mut pbest = x.clone();
    let mut pbest_f = fx.clone();
    let mut archive: Vec<ParetoPoint> = Vec::new();
    for (p, q) in x.iter().zip(&fx) {
        insert(&mut archive, ParetoPoint { x: p.clone(), f: q.clone() }, s.archive_size);
    }
    let mut w = s.w;
    for it in 1..=s.iterations {
        let mut cd = crowding(&archive.iter().map(|a| a.f.clone()).collect::<Vec<_>>());
        let pm = s.mutation * (1.0 - (it - 1) as f64 / s.iterations as f64);
        for i in 0..s.particles {
            // leader: binary tournament on crowding distance (less crowded wins)
            if cd.len() != archive.len() {
                cd = crowding(&archive.iter().map(|a| a.f.clone()).collect::<Vec<_>>());
            }
            let a = rng.random_range(0..archive.len());
            let b = rng.random_range(0..archive.len());
            let leader = if cd[a] >= cd[b] { a } else { b };
            for k in 0..n {
                let r1: f64 = rng.random();
                let r2: f64 = rng.random();
                v[i][k] =
                    w * v[i][k] + s.c1 * r1 * (pbest[i][k] - x[i][k]) + s.c2 * r2 * (archive[leader].x[k] - x[i][k]);
                x[i][k] += v[i][k];
                if x[i][k] < bounds.lo[k] || x[i][k] > bounds.hi[k] {
                    x[i][k] = x[i][k].clamp(bounds.lo[k], bounds.hi[k]);
                    v[i][k] = -v[i][k];
                }
            }
            if rng.random::<f64>() < pm {
                let k = rng.random_range(0..n);
                let span = range[k] * pm;
                let lo = (x[i][k] - span).max(bounds.lo[k]);
                let hi = (x[i][k] + span).min(bounds.hi[k]);
                x[i][k] = lo + rng.random::<f64>() * (hi - lo);
            }
            fx[i] = f.costs(&x[i]);
            if dominates(&fx[i], &pbest_f[i]) || (!dominates(&pbest_f[i], &fx[i]) && rng.random::<f64>() < 0.5) {
                pbest[i].copy_from_slice(&x[i]);
                pbest_f[i].clone_from(&fx[i]);
            }
            let before = archive.len();
            insert(&mut archive, ParetoPoint { x: x[i].clone(), f: fx[i].clone() }, s.archive_size);
            if archive.len() != before || archive.len() == s.archive_size {
                cd.clear();
            }
        }
        w *= s.w_damp;
        obs.observe(&mrlab_core::IterState {
            solver: "mopso",
            iter: it,
            cost: f64::NAN,
            best: &[],
            evaluations: s.particles * (it + 1),
            detail: &[("archive", archive.len() as f64)],
        });
    }
    archive.sort_by(|a, b| a.f[0].total_cmp(&b.f[0]));
    Ok(archive)
}

/// The compromise point of a front: minimum Euclidean distance to the ideal point in
/// objectives normalised to [0, 1] over the front.
pub fn compromise(front: &[ParetoPoint]) -> Option<usize> {
    let m = front.first()?.f.len();
    let lo: Vec<f64> = (0..m).map(|k| front.iter().map(|p| p.f[k]).fold(f64::INFINITY, f64::min)).collect();
    let hi: Vec<f64> = (0..m).map(|k| front.iter().map(|p| p.f[k]).fold(f64::NEG_INFINITY, f64::max)).collect();
    front
        .iter()
        .enumerate()
        .map(|(i, p)| {
            (
                i,
                (0..m)
                    .map(|k| if hi[k] > lo[k] { ((p.f[k] - lo[k]) / (hi[k] - lo[k])).powi(2) } else { 0.0 })
                    .sum::<f64>(),
            )
        })
        .min_by(|a, b| a.1.total_cmp(&b.1))
        .map(|x| x.0)
}

/// The knee of a two-objective front: the point farthest from the straight line joining the
/// two extreme points, in normalised objectives.
pub fn knee(front: &[ParetoPoint]) -> Option<usize> {
    if front.len() < 3 || front[0].f.len() != 2 {
        return compromise(front);
    }
    let (f0lo, f0hi) = front.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |a, p| (a.0.min(p.f[0]), a.1.max(p.f[0])));
    let (f1lo, f1hi) = front.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |a, p| (a.0.min(p.f[1]), a.1.max(p.f[1])));
    let norm =
        |p: &ParetoPoint| ((p.f[0] - f0lo) / (f0hi - f0lo).max(1e-300), (p.f[1] - f1lo) / (f1hi - f1lo).max(1e-300));
    let a = norm(&front[0]);
    let b = norm(&front[front.len() - 1]);
    let (dx, dy) = (b.0 - a.0, b.1 - a.1);
    let len = (dx * dx + dy * dy).sqrt().max(1e-300);
    front
        .iter()
        .enumerate()
        .map(|(i, p)| {
            let q = norm(p);
            (i, ((q.0 - a.0) * dy - (q.1 - a.1) * dx).abs() / len)
        })
        .max_by(|x, y| x.1.total_cmp(&y.1))
        .map(|x| x.0)
}

/// Inverted generational distance: mean distance from each reference-front point to the
/// nearest point of `front` (objective space, unnormalised).
pub fn igd(front: &[Vec<f64>], reference: &[Vec<f64>]) -> f64 {
    let d = |a: &[f64], b: &[f64]| a.iter().zip(b).map(|(x, y)| (x - y).powi(2)).sum::<f64>().sqrt();
    reference.iter().map(|r| front.iter().map(|p| d(p, r)).fold(f64::INFINITY, f64::min)).sum::<f64>()
        / reference.len() as f64
}
