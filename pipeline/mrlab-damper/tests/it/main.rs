//! Integration tests of mrlab-damper against independent references: analytic loops (energy,
//! peak, C_eq, dynamic stiffness of a Bingham loop), the exact solution of the Dahl evolution
//! (integrator order), known-parameter recovery, the inverse model, saved-model round trips,
//! and the real Quiroz et al. (2022) records (per-test and cross-validated targets).
#![allow(clippy::unwrap_used)] // tests may unwrap: a panic is the failure report

mod analysis;
mod data;
mod identify;
mod integrate;
mod laws;
mod lowpass;
mod names;
mod real;
mod saved;
mod spencer1997;
mod study;
mod synthetic;
