//! Identification of damper models on rig records: global search, then local least squares.
//!
//! The residuals are `w_j (F_model − F_measured)` over each record's fit window (steady cycles),
//! with `w_j = 1 / max |F|` of record `j`, so a 0 A test counts as much as a 1 A test (the fit
//! minimises a sum of squared NRMSEs). The model is simulated from one cycle before the window
//! (warm-up of its internal states, which start at rest).
//!
//! Parameters in which the force is linear ([`crate::model::ParamSpec::linear`]) are solved by
//! weighted linear least squares at every evaluation (variable projection); the remaining shape
//! parameters are searched by a seeded PSO on a short window, then refined by the bounded
//! Levenberg-Marquardt of `mrlab-fit` on the full window. Both report to the same observer.
//! Finally every free parameter is refined together to give the covariance and 95 % intervals,
//! widened for the residuals' autocorrelation (AR(1) variance inflation `(1+ρ)/(1−ρ)`):
//! consecutive samples of a rig record are not independent.
//!
//! The stages live in one file each: [`settings`] (what an identification is asked to do),
//! [`window`] (which samples of a record are simulated and compared), [`problem`] (the weighted
//! least-squares problem over a set of records, with its variable-projection and full views),
//! [`pipeline`] (search -> refine -> step check -> joint refinement -> inference), [`global`]
//! (one command-dependent model over many records, started from per-test fits), [`predict`]
//! (a fitted model on a record) and [`cv`] (leave-group-out cross-validation).

use serde::{Deserialize, Serialize};

use crate::integrate::{Scheme, StepCheck};
use crate::metrics::{Metrics, median};
use crate::model::{DataScales, Layout, ModelKind};

pub mod cv;
pub mod global;
pub mod pipeline;
pub mod predict;
pub mod problem;
pub mod settings;
pub mod window;

pub use cv::{Fold, cross_validate};
pub use global::{
    GLOBAL_CYCLES, GLOBAL_SAMPLES_PER_CYCLE, GLOBAL_TOLERANCE, global_start, identify_global, identify_global_from,
    refine_global,
};
pub use pipeline::{MAX_STEP_DOUBLINGS, STEP_TOLERANCE, identify};
pub use predict::{predict, simulate_record};
pub use problem::{IdProblem, MAX_RATE_SPAN, SearchRange};
pub use settings::{
    ETA_FIT_RANGE_1_S, ETA_FIT_START_1_S, Eta, IdentifySettings, MAX_ETA_1_S, N_MAX_PHYSICAL, ParamRanges,
    default_particles,
};
pub use window::{FitRecord, Window, data_scales, prepare, window};

/// One estimated entry of the fit vector.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Estimate {
    /// Name (`alpha`, `alpha·u`).
    pub name: String,
    /// Unit.
    pub unit: String,
    /// Value (SI).
    #[serde(deserialize_with = "crate::serde_nan::f64")]
    pub value: f64,
    /// Standard error, widened for residual autocorrelation (`NaN` when fixed or undetermined).
    #[serde(deserialize_with = "crate::serde_nan::f64")]
    pub std_error: f64,
    /// 95 % interval.
    #[serde(deserialize_with = "crate::serde_nan::pair")]
    pub interval: (f64, f64),
    /// Held fixed.
    pub fixed: bool,
    /// Ended on a bound of its search range.
    pub at_bound: bool,
}

/// A fitted model.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Identified {
    /// The model.
    pub model: ModelKind,
    /// The fit vector layout.
    pub layout: Layout,
    /// The fit vector.
    pub theta: Vec<f64>,
    /// The command filter `η` [1/s], when used.
    pub eta_1_s: Option<f64>,
    /// Estimates with intervals, in layout order (`η` last when fitted).
    pub estimates: Vec<Estimate>,
    /// Metrics per training record (id, metrics over its fit window).
    pub per_record: Vec<(String, Metrics)>,
    /// Clamp ranges of the model parameters (`±inf`, read back from JSON as `NaN`, for none).
    #[serde(deserialize_with = "crate::serde_nan::vec_pair")]
    pub ranges: Vec<(f64, f64)>,
    /// Data scales of the training set.
    pub scales: DataScales,
    /// The integration scheme the model was identified with (and must be simulated with).
    pub scheme: Scheme,
    /// Its check by halving the step on the most demanding record.
    pub step_check: StepCheck,
    /// Identifiability and convergence warnings.
    pub warnings: Vec<String>,
    /// Objective evaluations.
    pub evaluations: usize,
    /// Lag-1 autocorrelation of the residuals.
    #[serde(deserialize_with = "crate::serde_nan::f64")]
    pub residual_lag1: f64,
    /// Parameter correlation matrix (layout order), for the identifiability report.
    #[serde(deserialize_with = "crate::serde_nan::vec_vec")]
    pub correlation: Vec<Vec<f64>>,
}

impl Identified {
    /// Median NRMSE over the training records.
    pub fn median_nrmse(&self) -> f64 {
        median(self.per_record.iter().map(|(_, m)| m.nrmse))
    }
}
