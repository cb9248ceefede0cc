//! NSGA-II (Deb, Pratap, Agarwal, Meyarivan 2002): fast non-dominated sorting, crowding
//! distance, binary tournaments on the crowded comparison, simulated binary crossover (SBX)
//! and polynomial mutation bounded to the box (Deb & Agrawal 1995; Deb 2001), and Deb's
//! constrained domination (a feasible point beats an infeasible one; of two infeasible points
//! the smaller total violation wins).

use rand::{Rng as _, SeedableRng as _};
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

use crate::mopso::{ParetoPoint, crowding, dominates};
use crate::{Bounds, OptimError, Result};

/// NSGA-II settings.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Nsga2Settings {
    /// Population size (even).
    pub population: usize,
    /// Generations after the initial population (evaluations = population × (generations + 1)).
    pub generations: usize,
    /// Probability that a pair of parents is crossed.
    pub crossover_probability: f64,
    /// SBX distribution index η_c (larger: children closer to the parents).
    pub eta_c: f64,
    /// Per-variable mutation probability (`None`: 1/n).
    pub mutation_probability: Option<f64>,
    /// Polynomial-mutation distribution index η_m.
    pub eta_m: f64,
    /// RNG seed.
    pub seed: u64,
}

impl Nsga2Settings {
    /// The settings of the original paper: crossover 0.9, η_c = 20, mutation 1/n, η_m = 20.
    pub fn new(population: usize, generations: usize, seed: u64) -> Self {
        Self {
            population,
            generations,
            crossover_probability: 0.9,
            eta_c: 20.0,
            mutation_probability: None,
            eta_m: 20.0,
            seed,
        }
    }

    /// The generations that spend `evaluations` function evaluations with this population.
    pub fn with_evaluations(population: usize, evaluations: usize, seed: u64) -> Self {
        Self::new(population, (evaluations / population.max(1)).saturating_sub(1), seed)
    }
}

#[derive(Debug, Clone)]
struct Member {
    x: Vec<f64>,
    f: Vec<f64>,
    violation: f64,
    rank: usize,
    crowd: f64,
}

/// Deb's constrained domination.
fn c_dominates(a: &Member, b: &Member) -> bool {
    match (a.violation > 0.0, b.violation > 0.0) {
        (false, true) => true,
        (true, false) => false,
        (true, true) => a.violation < b.violation,
        (false, false) => dominates(&a.f, &b.f),
    }
}

/// Fast non-dominated sort: fronts of indices, best first.
fn sort_fronts(pop: &[Member]) -> Vec<Vec<usize>> {
    let n = pop.len();
    let mut dominated: Vec<Vec<usize>> = vec![Vec::new(); n];
    let mut count = vec![0usize; n];
    let mut fronts: Vec<Vec<usize>> = vec![Vec::new()];
    for p in 0..n {
        for q in 0..n {
            if p == q {
                continue;
            }
            if c_dominates(&pop[p], &pop[q]) {
                dominated[p].push(q);
            } else if c_dominates(&pop[q], &pop[p]) {
                count[p] += 1;
            }
        }
        if count[p] == 0 {
            fronts[0].push(p);
        }
    }
    let mut i = 0;
    while !fronts[i].is_empty() {
        let mut next = Vec::new();
        for &p in &fronts[i] {
            for &q in &dominated[p] {
                count[q] -= 1;
                if count[q] == 0 {
                    next.push(q);
                }
            }
        }
        i += 1;
        fronts.push(next);
    }
    fronts.pop();
    fronts
}

fn assign(pop: &mut [Member]) -> Vec<Vec<usize>> {
    let fronts = sort_fronts(pop);
    for (r, fr) in fronts.iter().enumerate() {
        let cd = crowding(&fr.iter().map(|&i| pop[i].f.clone()).collect::<Vec<_>>());
        for (&i, c) in fr.iter().zip(cd) {
            pop[i].rank = r;
            pop[i].crowd = c;
        }
    }
    fronts
}

/// The crowded comparison: lower rank, then larger crowding distance.
fn better(a: &Member, b: &Member) -> bool {
    a.rank < b.rank || (a.rank == b.rank && a.crowd > b.crowd)
}

/// Bounded SBX of two parents (the NSGA-II reference implementation's form).
fn sbx(p1: &[f64], p2: &[f64], b: &Bounds, eta: f64, rng: &mut ChaCha8Rng) -> (Vec<f64>, Vec<f64>) {
    let mut c1 = p1.to_vec();
    let mut c2 = p2.to_vec();
    for k in 0..p1.len() {
        if rng.random::<f64>() > 0.5 || (p1[k] - p2[k]).abs() <= 1e-14 {
            continue;
        }
        let (y1, y2) = (p1[k].min(p2[k]), p1[k].max(p2[k]));
        let (lo, hi) = (b.lo[k], b.hi[k]);
        let u: f64 = rng.random();
        let child = |beta: f64| -> f64 {
            let alpha = 2.0 - beta.powf(-(eta + 1.0));
            if u <= 1.0 / alpha {
                (u * alpha).powf(1.0 / (eta + 1.0))
            } else {
                (1.0 / (2.0 - u * alpha)).powf(1.0 / (eta + 1.0))
            }
        };
        let bq1 = child(1.0 + 2.0 * (y1 - lo) / (y2 - y1));
        let bq2 = child(1.0 + 2.0 * (hi - y2) / (y2 - y1));
        let a = (0.5 * ((y1 + y2) - bq1 * (y2 - y1))).clamp(lo, hi);
        let z = (0.5 * ((y1 + y2) + bq2 * (y2 - y1))).clamp(lo, hi);
        if rng.random::<f64>() <= 0.5 {
            c1[k] = z;
            c2[k] = a;
        } else {
            c1[k] = a;
            c2[k] = z;
        }
    }
    (c1, c2)
}

/// Bounded polynomial mutation (Deb 2001, with the boundary-aware δ).
fn mutate(x: &mut [f64], b: &Bounds, pm: f64, eta: f64, rng: &mut ChaCha8Rng) {
    for k in 0..x.len() {
        if rng.random::<f64>() >= pm {
            continue;
        }
        let (lo, hi) = (b.lo[k], b.hi[k]);
        if hi <= lo {
            continue;
        }
        let y = x[k];
        let (d1, d2) = ((y - lo) / (hi - lo), (hi - y) / (hi - lo));
        let u: f64 = rng.random();
        let m = 1.0 / (eta + 1.0);
        let dq = if u < 0.5 {
            let v = 2.0 * u + (1.0 - 2.0 * u) * (1.0 - d1).powf(eta + 1.0);
            v.powf(m) - 1.0
        } else {
            let v = 2.0 * (1.0 - u) + 2.0 * (u - 0.5) * (1.0 - d2).powf(eta + 1.0);
            1.0 - v.powf(m)
        };
        x[k] = (y + dq * (hi - lo)).clamp(lo, hi);
    }
}

/// Total violation of constraints written as `g_j(x) ≤ 0`.
fn violation(g: &[f64]) -> f64 {
    g.iter().map(|v| if v.is_nan() { f64::INFINITY } else { v.max(0.0) }).sum()
}

/// Constraints `g(x) ≤ 0`, one value per constraint.
pub type Constraints<'a> = dyn mrlab_core::MultiCost + 'a;

/// What NSGA-II found.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Nsga2Result {
    /// Feasible non-dominated members of the final population, sorted by the first objective.
    pub front: Vec<ParetoPoint>,
    /// The non-dominated set of every feasible point evaluated during the run (the offline
    /// Pareto set), sorted by the first objective: at least as good as `front`, and denser.
    pub archive: Vec<ParetoPoint>,
    /// Function evaluations.
    pub evaluations: usize,
}

/// Adds a feasible point to a non-dominated archive.
fn archive_insert(archive: &mut Vec<ParetoPoint>, m: &Member) {
    if m.violation > 0.0 || archive.iter().any(|a| dominates(&a.f, &m.f) || a.f == m.f) {
        return;
    }
    archive.retain(|a| !dominates(&m.f, &a.f));
    archive.push(ParetoPoint { x: m.x.clone(), f: m.f.clone() });
}

fn sorted(mut v: Vec<ParetoPoint>) -> Vec<ParetoPoint> {
    v.sort_by(|a, b| {
        a.f[0].total_cmp(&b.f[0]).then(a.f[1..].partial_cmp(&b.f[1..]).unwrap_or(std::cmp::Ordering::Equal))
    });
    v.dedup_by(|a, b| a.f == b.f);
    v
}

/// Runs NSGA-II on `f` (objectives, minimised) with optional constraints `g(x) ≤ 0`.
/// Deterministic for a seed.
///
/// # Errors
/// A population below 4 or odd, probabilities outside [0, 1], non-positive distribution indices.
pub fn nsga2(
    f: &dyn mrlab_core::MultiCost,
    constraints: Option<&Constraints<'_>>,
    bounds: &Bounds,
    s: &Nsga2Settings,
    obs: &mut dyn mrlab_core::Observe,
) -> Result<Nsga2Result> {
    if s.population < 4 || !s.population.is_multiple_of(2) {
        return Err(OptimError::Settings(format!(
            "population {}: expected an even number of at least 4",
            s.population
        )));
    }
    crate::check_swarm(s.population, "population", s.generations.saturating_add(1), bounds.dim())?;
    let pm = s.mutation_probability.unwrap_or(1.0 / bounds.dim() as f64);
    if !((0.0..=1.0).contains(&s.crossover_probability) && (0.0..=1.0).contains(&pm) && s.eta_c > 0.0 && s.eta_m > 0.0)
    {
        return Err(OptimError::Settings(
            "crossover and mutation probabilities in [0, 1], distribution indices > 0".into(),
        ));
    }
    let mut rng = ChaCha8Rng::seed_from_u64(s.seed);
    let eval = |x: Vec<f64>| -> Member {
        let fx = f.costs(&x);
        let v = constraints.map_or(0.0, |g| violation(&g.costs(&x)));
        // a non-finite objective makes the point infeasible rather than poisoning the sort
        let v = if fx.iter().all(|y| y.is_finite()) { v } else { f64::INFINITY };
        Member { x, f: fx, violation: v, rank: 0, crowd: 0.0 }
    };
    let n = bounds.dim();
    let mut pop: Vec<Member> = (0..s.population)
        .map(|_| eval((0..n).map(|k| bounds.lo[k] + rng.random::<f64>() * (bounds.hi[k] - bounds.lo[k])).collect()))
        .collect();
    assign(&mut pop);
    let mut archive: Vec<ParetoPoint> = Vec::new();
    for m in &pop {
        archive_insert(&mut archive, m);
    }
    let mut evaluations = s.population;
    for generation in 1..=s.generations {
        // offspring by binary tournaments on the crowded comparison
        let mut kids: Vec<Member> = Vec::with_capacity(s.population);
        while kids.len() < s.population {
            let mut pick = || {
                let (a, b) = (rng.random_range(0..pop.len()), rng.random_range(0..pop.len()));
                if better(&pop[a], &pop[b]) { a } else { b }
            };
            let (i, j) = (pick(), pick());
            let (mut c1, mut c2) = if rng.random::<f64>() < s.crossover_probability {
                sbx(&pop[i].x, &pop[j].x, bounds, s.eta_c, &mut rng)
            } else {
                (pop[i].x.clone(), pop[j].x.clone())
            };
            mutate(&mut c1, bounds, pm, s.eta_m, &mut rng);
            mutate(&mut c2, bounds, pm, s.eta_m, &mut rng);
            kids.push(eval(c1));
            kids.push(eval(c2));
        }
        evaluations += kids.len();
        for m in &kids {
            archive_insert(&mut archive, m);
        }
        // elitist replacement: best fronts of parents and children, the last by crowding
        pop.extend(kids);
        let fronts = assign(&mut pop);
        let mut next: Vec<Member> = Vec::with_capacity(s.population);
        for fr in fronts {
            if next.len() + fr.len() <= s.population {
                next.extend(fr.iter().map(|&i| pop[i].clone()));
            } else {
                let mut last: Vec<usize> = fr;
                last.sort_by(|&a, &b| pop[b].crowd.total_cmp(&pop[a].crowd).then(a.cmp(&b)));
                let room = s.population - next.len();
                next.extend(last.into_iter().take(room).map(|i| pop[i].clone()));
                break;
            }
        }
        pop = next;
        assign(&mut pop);
        let feasible = pop.iter().filter(|m| m.rank == 0 && m.violation == 0.0).count();
        obs.observe(&mrlab_core::IterState {
            solver: "nsga2",
            iter: generation,
            cost: f64::NAN,
            best: &[],
            evaluations,
            detail: &[("first_front", feasible as f64)],
        });
    }
    let front = sorted(
        pop.into_iter().filter(|m| m.rank == 0 && m.violation == 0.0).map(|m| ParetoPoint { x: m.x, f: m.f }).collect(),
    );
    Ok(Nsga2Result { front, archive: sorted(archive), evaluations })
}

/// Hypervolume of a two-objective front (minimised) against a reference point: the area
/// dominated by the front and bounded by the reference. Points that do not dominate the
/// reference contribute nothing.
///
/// # Errors
/// Points that do not have two objectives.
pub fn hypervolume_2d(front: &[Vec<f64>], reference: [f64; 2]) -> Result<f64> {
    if front.iter().any(|p| p.len() != 2) {
        return Err(OptimError::Settings("hypervolume_2d needs two objectives per point".into()));
    }
    let mut pts: Vec<(f64, f64)> =
        front.iter().filter(|p| p[0] < reference[0] && p[1] < reference[1]).map(|p| (p[0], p[1])).collect();
    pts.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.total_cmp(&b.1)));
    let mut hv = 0.0;
    let mut best_f2 = reference[1];
    for (i, &(f1, f2)) in pts.iter().enumerate() {
        if f2 >= best_f2 {
            continue; // dominated by an earlier point
        }
        // the strip from f1 to the next non-dominated point's f1 (or the reference)
        let next_f1 = pts[i + 1..].iter().find(|q| q.1 < f2).map_or(reference[0], |q| q.0);
        hv += (next_f1 - f1) * (reference[1] - f2);
        best_f2 = f2;
    }
    Ok(hv)
}
