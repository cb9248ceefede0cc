//! # mrlab-fit
//!
//! Brief overview: model fitting for MR fluids and dampers (the flow-mode damper forces of
//! eq. 4.6 are physics, in `mrlab_flow::valve`).
//!
//! * [`levenberg_marquardt`] minimises a [`Problem`]'s sum of squares within bounds and returns a
//!   [`FitReport`] with standard errors, confidence intervals and covariance from the Jacobian.
//!   It reproduces the NIST StRD certified nonlinear results (tests).
//! * [`rheology`] fits flow-curve models (Bingham, Herschel-Bulkley, Casson, bi-viscous /
//!   regularised Bingham) to (shear rate, shear stress) data with absolute or relative residuals
//!   and a shear-rate window, and compares them by RMSE, R², AICc and BIC.
//! * [`linear`] solves weighted linear least squares with sign constraints `C θ ≥ 0` (normal
//!   equations on unit-norm columns, SVD with a cut-off, an active-set QP when a constraint binds).
//! * [`yield_law`] fits yield stress against coil current or field: 4th-order polynomial (as in
//!   the thesis) and saturating physical laws, chosen by AICc.
//!
//! All quantities are SI (Pa, 1/s, Pa·s, m, m/s, N).

pub mod linear;
mod lm;
pub mod rheology;
pub mod stats;
pub mod yield_law;

pub use linear::{active_set_qp, weighted_lstsq_signed};
pub use lm::{
    FitReport, LmSettings, Problem, SumOfSquares, Termination, levenberg_marquardt, numeric_jacobian,
    parallel_numeric_jacobian,
};

/// Errors raised by the fitters.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum FitError {
    /// Sizes do not match.
    #[error("dimension mismatch: {0}")]
    Dimensions(String),
    /// Fewer observations than parameters.
    #[error("{points} points cannot determine {params} parameters")]
    TooFewPoints {
        /// Observations.
        points: usize,
        /// Parameters.
        params: usize,
    },
    /// The residuals are not finite at the starting point.
    #[error("residuals are not finite at the starting point {at:?}")]
    NonFinite {
        /// The parameters.
        at: Vec<f64>,
    },
    /// The data are unsuitable (no points in the shear-rate window, non-positive stresses with
    /// relative residuals...).
    #[error("{0}")]
    Data(String),
}

/// Result alias.
pub type Result<T> = std::result::Result<T, FitError>;
