use std::sync::Mutex;

/// A non-fatal problem found while processing input (dropped rows, clipped values, a fit that
/// did not converge). Warnings travel up to the report's "Warnings" section.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Warning {
    /// The stage that raised it (`ingest`, `fit`, ...).
    pub stage: String,
    /// Human-readable message.
    pub message: String,
}

/// The observer a long-running stage reports to. Stages never print; they call these methods.
///
/// All methods have empty defaults so implementers override only what they display.
pub trait Progress {
    /// A unit of work named `label` begins, with `total` steps when known.
    fn start(&mut self, _label: &str, _total: Option<u64>) {}
    /// `delta` more steps of the current unit are done.
    fn advance(&mut self, _delta: u64) {}
    /// The current unit of work is finished.
    fn finish(&mut self) {}
    /// A non-fatal problem.
    fn warn(&mut self, _warning: Warning) {}
}

/// Observer that ignores everything (tests, `--quiet`).
#[derive(Debug, Default, Clone, Copy)]
pub struct NullProgress;

impl Progress for NullProgress {}

/// Thread-safe collector of warnings (the "warning reporter" pattern): pass `&WarningLog`
/// down a call stack, read everything back at the end.
#[derive(Debug, Default)]
pub struct WarningLog {
    inner: Mutex<Vec<Warning>>,
}

impl WarningLog {
    /// Records a warning.
    pub fn push(&self, stage: &str, message: impl Into<String>) {
        if let Ok(mut v) = self.inner.lock() {
            v.push(Warning { stage: stage.to_owned(), message: message.into() });
        }
    }

    /// All warnings recorded so far, in order.
    pub fn take(&self) -> Vec<Warning> {
        self.inner.lock().map(|mut v| std::mem::take(&mut *v)).unwrap_or_default()
    }
}

/// The state of one iteration of any fitter or optimiser (Levenberg-Marquardt, PSO, MOPSO,
/// differential evolution, ...): one vocabulary, so that a global search followed by a local
/// fit reports to the same observer (argmin's `Observe`).
#[derive(Debug, Clone, Copy)]
pub struct IterState<'a> {
    /// The solver (`lm`, `pso`, `mopso`, ...).
    pub solver: &'static str,
    /// Iteration number (1-based).
    pub iter: usize,
    /// Best cost so far (sum of squares for least squares; `NaN` for multi-objective runs).
    pub cost: f64,
    /// Best parameters so far (empty where the solver has no single best point).
    pub best: &'a [f64],
    /// Objective evaluations so far.
    pub evaluations: usize,
    /// Solver-specific extras (`("lambda", 1e-3)`, `("archive", 42.0)`).
    pub detail: &'a [(&'static str, f64)],
}

/// Observer of fitters and optimisers. Algorithms emit, observers consume (progress bars,
/// traces, report collection); tests pass `&mut ()`.
pub trait Observe {
    /// Called after every iteration.
    fn observe(&mut self, _state: &IterState<'_>) {}
}

impl Observe for () {}

/// Records every iteration's cost (convergence plots, tests).
#[derive(Debug, Default, Clone, PartialEq)]
pub struct CostHistory {
    /// `(solver, iteration, cost)` in call order.
    pub entries: Vec<(&'static str, usize, f64)>,
}

impl Observe for CostHistory {
    fn observe(&mut self, s: &IterState<'_>) {
        self.entries.push((s.solver, s.iter, s.cost));
    }
}

/// A scalar objective to minimise. Closures implement it; least-squares problems implement it
/// as their sum of squares, so a global optimiser can search the same problem a local fitter
/// refines.
pub trait Cost {
    /// The objective at `p` (`+inf` or `NaN` where undefined).
    fn cost(&self, p: &[f64]) -> f64;
}

impl<F: Fn(&[f64]) -> f64 + ?Sized> Cost for F {
    fn cost(&self, p: &[f64]) -> f64 {
        self(p)
    }
}

/// Several objectives to minimise together (multi-objective optimisers), or the values `g(x) ≤ 0`
/// of constraints. Closures returning a vector implement it.
pub trait MultiCost {
    /// The objectives (or constraint values) at `p`.
    fn costs(&self, p: &[f64]) -> Vec<f64>;
}

impl<F: Fn(&[f64]) -> Vec<f64> + ?Sized> MultiCost for F {
    fn costs(&self, p: &[f64]) -> Vec<f64> {
        self(p)
    }
}
