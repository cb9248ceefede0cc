//! # mrlab-damper
//!
//! Brief overview: what a lab does with an MR damper on a test rig (thesis chapter 5), on real
//! records.
//!
//! * [`RigRecord`] is one validated rig test in SI units: time, displacement, velocity (measured
//!   or derived with a differentiating filter), force and the command (a constant coil current or
//!   voltage, or a command column that varies in time).
//! * [`signal`] holds the preprocessing: offset and drift removal, zero-phase Savitzky-Golay
//!   smoothing and differentiation, excitation frequency/amplitude detection and cycle splitting.
//! * [`analysis`] measures each steady cycle (peak forces, force at zero velocity, energy
//!   dissipated, equivalent damping `Ceq = E / (π ω X²)` (eq. 5.7), dynamic stiffness (eq. 5.4))
//!   and the controllable force and dynamic range (eqs. 5.1-5.3) against the off-state test.
//! * [`law`] fits `Ceq(I) = a exp(b I)` (eq. 5.8) and the saturating alternatives, ranked by AICc.
//! * [`model`] is the damper model zoo, each a forward model `F(x, v, u, t)` integrated over the
//!   record ([`integrate`]: RK4 with sub-steps chosen from the model's rates, an L-stable SDIRK
//!   where the model is stiff): Bingham, Bouc-Wen, Spencer's modified Bouc-Wen, viscous Dahl,
//!   LuGre, hyperbolic tangent and the non-parametric polynomial; [`ml`] adds a data-driven
//!   support-vector regressor (linfa).
//! * [`identify`] fits them: seeded global search (PSO) then local least squares (the
//!   Levenberg-Marquardt of `mrlab-fit`), per test or one command-dependent model over many
//!   tests, with parameter intervals, identifiability warnings and cross-validation by held-out
//!   frequency, amplitude or current.
//! * [`select`] chooses each parameter's command law (constant, linear, quadratic,
//!   exponential) by cross-validation over whole records.
//! * [`validate`] checks fitted models read back from files mrlab wrote (saved models, caches).
//! * [`inverse`] gives the command that yields a requested force; [`saved`] stores a fitted model
//!   with its training data ids (sha256), settings and metrics.
//! * [`rig`] loads rig records from what ingest reads (files, ingest folders, manifests), groups
//!   them for cross-validation and builds the condition tables of the rig analysis.
//! * [`study`] is the damper study every front end runs: per-test fits, one global model per
//!   kind, cross-validation, the data-driven regressor, with a cache hook for incremental runs.
//! * [`synth`] generates reconstructed rig records from a calibrated hysteretic model.
//!
//! All quantities are SI (m, m/s, N, s, A or V) inside; units appear in names.

pub mod analysis;
pub mod identify;
pub mod integrate;
pub mod inverse;
pub mod law;
pub mod metrics;
pub mod ml;
pub mod model;
mod record;
pub mod rig;
pub mod saved;
pub mod select;
mod serde_nan;
pub mod signal;
pub mod study;
pub mod synth;
pub mod validate;

pub use record::{
    Command, CommandKind, LowPass, LowPassBy, LowPassed, MAX_LOW_PASS_WINDOW_S, MAX_STEP_JITTER, MIN_SAMPLES,
    Preprocess, Preprocessed, RawRig, RigRecord, VelocitySource,
};

/// Errors of the damper stage. Input errors name the record (file), the column and what was
/// expected.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum DamperError {
    /// A record is unusable: missing force, non-uniform time, too short, bad command units.
    #[error("{source_name}: column '{column}': {message}")]
    Record {
        /// The record (file path or test id).
        source_name: String,
        /// The column concerned (`force`, `time`, ...).
        column: String,
        /// What was expected and what was found.
        message: String,
    },
    /// The displacement is not a sinusoid: the record has no cycles to analyse (random
    /// excitation), which model fits accept.
    #[error(
        "{source_name}: column 'displacement': expected a sinusoidal excitation (sine fit R² {r2:.3} < {min_r2} over \
            the middle 60 % of the record); records with random excitation can be fitted with `mrlab fit damper`, \
            which does not need cycles"
    )]
    NotSinusoidal {
        /// The record.
        source_name: String,
        /// R² of the sine fit.
        r2: f64,
        /// The threshold.
        min_r2: f64,
    },
    /// Inconsistent settings or a request the model cannot honour.
    #[error("{0}")]
    Settings(String),
    /// A saved model file is malformed.
    #[error("{path}: {message}")]
    ModelFile {
        /// The file.
        path: String,
        /// What was wrong.
        message: String,
    },
    /// A fit failed.
    #[error("fit: {0}")]
    Fit(#[from] mrlab_fit::FitError),
    /// An optimiser failed.
    #[error("optimiser: {0}")]
    Optim(#[from] mrlab_optim::OptimError),
    /// The data-driven regressor failed.
    #[error("regressor: {0}")]
    Learn(String),
    /// An input (file, folder, manifest) holds no usable rig record.
    #[error("dataset {id}: {message}")]
    Dataset {
        /// The input as given.
        id: String,
        /// What is wrong.
        message: String,
    },
    /// Reading an instrument file or an ingested test failed, or a condition table could not be
    /// built.
    #[error(transparent)]
    Ingest(#[from] mrlab_ingest::IngestError),
    /// A model's prediction of a record is not finite (a model outside its validity).
    #[error("{source_name}: the {model} model's force diverges at sample {sample} (t = {time_s} s): {force_n} N")]
    Diverged {
        /// The record.
        source_name: String,
        /// The model.
        model: String,
        /// The sample (1-based).
        sample: usize,
        /// Its time [s].
        time_s: f64,
        /// The force computed there.
        force_n: f64,
    },
    /// A study's cache could not be written.
    #[error("cache: {0}")]
    Cache(String),
    /// A shared utility failed (a parallel worker, an atomic write).
    #[error(transparent)]
    Core(#[from] mrlab_core::CoreError),
}

impl DamperError {
    /// True for errors caused by input the user gave (exit code 2).
    pub fn is_bad_input(&self) -> bool {
        match self {
            Self::Record { .. }
            | Self::NotSinusoidal { .. }
            | Self::Settings(_)
            | Self::ModelFile { .. }
            | Self::Dataset { .. }
            | Self::Diverged { .. } => true,
            Self::Ingest(e) => e.is_bad_input(),
            Self::Core(e) => e.is_bad_input(),
            _ => false,
        }
    }

    pub(crate) fn record(source_name: &str, column: &str, message: impl Into<String>) -> Self {
        Self::Record { source_name: source_name.to_owned(), column: column.to_owned(), message: message.into() }
    }
}

/// Result alias.
pub type Result<T> = std::result::Result<T, DamperError>;
