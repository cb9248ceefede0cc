//! # mrlab-refdata
//!
//! Brief overview: reference problems with known answers, shared by the tests and benchmarks of
//! every stage.
//!
//! * [`nist`] reads NIST Statistical Reference Datasets (`.dat` files with certified values in
//!   their headers): linear regression, one-way ANOVA and nonlinear regression.
//! * [`shared`] locates the real external datasets of `../shared/data` for tests, skipping
//!   on a user's clone and failing in CI (`MRLAB_REQUIRE_SHARED=1`).
//! * [`functions`] holds analytic test problems: the ZDT bi-objective suite with known Pareto
//!   fronts and classic single-objective functions with known minima.
//! * [`spencer1997`] is the MR damper of Spencer, Dyke, Sain and Carlson (1997) with its
//!   published parameters, simulated from the paper's equations under a random excitation and a
//!   switching voltage: a damper identification problem with known answers.

pub mod functions;
pub mod nist;
pub mod shared;
pub mod spencer1997;

/// Errors reading reference data.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum RefError {
    /// The file could not be read.
    #[error("reading {path}: {source}")]
    Io {
        /// The file.
        path: String,
        /// Underlying error.
        #[source]
        source: std::io::Error,
    },
    /// The file is not a NIST StRD file as expected.
    #[error("{path}: {message}")]
    Format {
        /// The file.
        path: String,
        /// What is missing.
        message: String,
    },
}
