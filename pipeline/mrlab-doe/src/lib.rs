//! # mrlab-doe
//!
//! Brief overview: designed experiments from generation to ANOVA, the way Design-Expert and R
//! `rsm` present them, verified against NIST StRD certified values.
//!
//! * [`design`]: full and fractional two-level factorials (generators, resolution), three-level
//!   factorials, central composite designs (rotatable, spherical, orthogonal, face-centred,
//!   practical or given α; centre points; blocks) and Box-Behnken designs, as [`RunTable`]s in
//!   coded and actual units.
//! * [`inspect`]: what structure a given run table actually has (levels, design type, α, centre
//!   points, replicates, orthogonality, VIFs).
//! * [`model`]: model terms (`A`, `AB`, `A²`, blocks) and the formula parser of
//!   `mrlab regress --terms` (`x + x^2 + a*b + log(c) + poly(t,3)`).
//! * [`regress`]: least squares by Householder QR (never normal equations) with coefficients,
//!   standard errors, t, p, intervals, VIFs and case diagnostics (leverage, externally
//!   studentized residuals, Cook's distance, DFFITS).
//! * [`anova`]: sequential (type I) and partial (type III) ANOVA, lack of fit against pure
//!   error, R², adjusted and predicted R² (PRESS), adequate precision, CV %, backward
//!   elimination, and one-way ANOVA.
//! * [`transform`]: response transforms and the Box-Cox λ with its confidence interval.

pub mod anova;
pub mod design;
pub mod inspect;
pub mod model;
pub mod regress;
pub mod study;
pub mod transform;

pub use design::{Alpha, Factor, PointType, RunTable};
pub use model::{ModelSpec, Term};
pub use regress::{Fit, FittedModel, fit};

/// Errors raised by the DOE stage.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum DoeError {
    /// A design request that cannot be built.
    #[error("design: {0}")]
    Design(String),
    /// A model formula that cannot be parsed or applied.
    #[error("model: {0}")]
    Model(String),
    /// The model matrix is rank deficient (aliased terms).
    #[error("the model matrix is rank deficient: term '{term}' is aliased with earlier terms")]
    RankDeficient {
        /// The first aliased term.
        term: String,
    },
    /// Not enough runs.
    #[error("{runs} runs cannot estimate {params} coefficients")]
    TooFewRuns {
        /// Runs.
        runs: usize,
        /// Coefficients.
        params: usize,
    },
    /// Invalid data (non-positive response for a log transform...).
    #[error("data: {0}")]
    Data(String),
}

/// Result alias.
pub type Result<T> = std::result::Result<T, DoeError>;

/// Upper-tail probability of Fisher's F.
pub(crate) fn f_sf(f: f64, d1: f64, d2: f64) -> f64 {
    use statrs::distribution::{ContinuousCDF as _, FisherSnedecor};
    if !f.is_finite() {
        return if f > 0.0 { 0.0 } else { f64::NAN };
    }
    FisherSnedecor::new(d1, d2).map(|d| d.sf(f)).unwrap_or(f64::NAN)
}

/// Two-sided p-value of Student's t.
pub(crate) fn t_p(t: f64, dof: f64) -> f64 {
    use statrs::distribution::{ContinuousCDF as _, StudentsT};
    if !t.is_finite() {
        return 0.0;
    }
    StudentsT::new(0.0, 1.0, dof).map(|d| 2.0 * d.sf(t.abs())).unwrap_or(f64::NAN)
}

/// Two-sided Student-t quantile.
pub(crate) fn t_q(confidence: f64, dof: f64) -> f64 {
    use statrs::distribution::{ContinuousCDF as _, StudentsT};
    StudentsT::new(0.0, 1.0, dof.max(1.0)).map(|d| d.inverse_cdf(0.5 + confidence / 2.0)).unwrap_or(f64::NAN)
}
