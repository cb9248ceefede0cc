//! # mrlab-optim
//!
//! Brief overview: the optimisers of chapter 4 and the means to trust their answers.
//!
//! * [`pso`]: particle swarm optimisation exactly as the thesis's Appendix B codes it (inertia
//!   `w` damped by `wdamp` each iteration, cognitive and social coefficients `c1`, `c2`,
//!   positions clamped to the bounds), with an optional velocity clamp and other boundary
//!   handlers; seeded (ChaCha8) so every run is reproducible.
//! * [`mopso`]: multi-objective PSO with an external Pareto archive pruned by crowding
//!   distance, leaders drawn from the least crowded members, and knee / compromise selection.
//! * [`nsga2`]: NSGA-II with SBX crossover, polynomial mutation, crowding distance and
//!   constrained domination; two-objective hypervolume.
//! * [`verify`]: independent checks of an optimum: a dense grid over the box and multi-start
//!   bounded Nelder-Mead; and the non-dominated set of a dense grid for Pareto fronts.
//!
//! All optimisers minimise; maximise `f` by minimising `-f`. Progress goes to an observer.

pub mod mopso;
pub mod nsga2;
pub mod pso;
pub mod verify;

/// Errors raised by the optimisers.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum OptimError {
    /// Bounds of different lengths, or lower above upper.
    #[error("bounds: {0}")]
    Bounds(String),
    /// Invalid settings.
    #[error("settings: {0}")]
    Settings(String),
}

/// Result alias.
pub type Result<T> = std::result::Result<T, OptimError>;

/// Most objective evaluations (particles × iterations, population × generations) one run of a
/// population-based optimiser may ask for: 10⁹, about
/// 20 s of a cheap polynomial objective and hours of a model simulation; more is a mistyped
/// number.
pub const MAX_SWARM_EVALUATIONS: f64 = 1e9;
/// Most members a swarm or population may hold: each keeps a position, a velocity and a best
/// position (or a parent and a child).
pub const MAX_PARTICLES: usize = 1_000_000;

/// Most decision variables a problem may have.
pub const MAX_VARIABLES: usize = 1_000_000;

/// Checks the size of a population-based run (`members` particles or individuals, `iterations`
/// iterations or generations) before anything is allocated.
pub(crate) fn check_swarm(members: usize, what: &str, iterations: usize, dim: usize) -> Result<()> {
    if members > MAX_PARTICLES {
        return Err(OptimError::Settings(format!(
            "{members} {what}: at most {MAX_PARTICLES} (about {:.1} GB for {dim} variables)",
            members as f64 * dim.max(1) as f64 * 24.0 / 1e9
        )));
    }
    if dim > MAX_VARIABLES {
        return Err(OptimError::Settings(format!("{dim} variables: at most {MAX_VARIABLES}")));
    }
    let evaluations = members as f64 * iterations as f64;
    if evaluations > MAX_SWARM_EVALUATIONS {
        return Err(OptimError::Settings(format!(
            "{members} {what} × {iterations} iterations is {evaluations:.3e} objective evaluations, more than the \
                {MAX_SWARM_EVALUATIONS:e} a run is allowed"
        )));
    }
    Ok(())
}

/// A box `[lo, hi]` in `n` dimensions.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Bounds {
    /// Lower bounds.
    pub lo: Vec<f64>,
    /// Upper bounds.
    pub hi: Vec<f64>,
}

impl Bounds {
    /// Checks and builds bounds.
    ///
    /// # Errors
    /// Different lengths, empty, non-finite or `lo > hi`.
    pub fn new(lo: Vec<f64>, hi: Vec<f64>) -> Result<Self> {
        if lo.len() != hi.len() || lo.is_empty() {
            return Err(OptimError::Bounds(format!("{} lower and {} upper bounds", lo.len(), hi.len())));
        }
        if lo.iter().zip(&hi).any(|(a, b)| !(a.is_finite() && b.is_finite() && a <= b)) {
            return Err(OptimError::Bounds(format!("need finite lo <= hi, got {lo:?} .. {hi:?}")));
        }
        Ok(Self { lo, hi })
    }
    /// Dimension.
    pub fn dim(&self) -> usize {
        self.lo.len()
    }
    /// Clamps a point into the box.
    pub fn clamp(&self, x: &mut [f64]) {
        for k in 0..x.len() {
            x[k] = x[k].clamp(self.lo[k], self.hi[k]);
        }
    }
}
