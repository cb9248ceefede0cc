//! mrlab-vehicle: semi-active vehicle suspension (thesis chapter 8).
//!
//! Road inputs ([`road`]: ISO 8608 random roads, correlated tracks, OpenCRG and CSV measured
//! roads), ISO 2631-1 comfort weighting ([`comfort`]), the MR damper in the loop ([`damper`]),
//! controllers ([`control`], [`fuzzy`]), integrators ([`integrate`]), the quarter car
//! ([`quarter`]) and the six-DOF three-wheeler ([`three_wheeler`]), exact linear references
//! ([`linear`]) and Monte Carlo sweeps over road seeds ([`montecarlo`]).
//!
//! Simulators never print or log: they return typed results and stream traces to a
//! [`mrlab_core::trace::TraceObserver`] (the rerun writer in `mrlab-trace` is one; tests use
//! [`mrlab_core::trace::NullTrace`]).

#![allow(clippy::type_complexity, clippy::neg_cmp_op_on_partial_ord, clippy::needless_range_loop)]

pub mod comfort;
pub mod control;
mod csvin;
pub mod damper;
pub mod fuzzy;
pub mod integrate;
pub mod linear;
pub mod montecarlo;
pub mod quarter;
pub mod road;
pub mod signal;
pub mod thesis;
pub mod three_wheeler;

/// Errors of the vehicle stage.
#[derive(Debug, thiserror::Error)]
pub enum VehicleError {
    /// Inconsistent or out-of-range settings.
    #[error("{0}")]
    Settings(String),
    /// A file could not be read or written.
    #[error("{path}: {source}")]
    Io {
        /// The file.
        path: String,
        /// The cause.
        source: std::io::Error,
    },
    /// A file's content is not what was expected.
    #[error("{path}: {message}")]
    Format {
        /// The file.
        path: String,
        /// What was wrong, with line/column or byte offset.
        message: String,
    },
}

/// Result alias.
pub type Result<T> = std::result::Result<T, VehicleError>;
