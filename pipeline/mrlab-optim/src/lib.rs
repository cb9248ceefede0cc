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
