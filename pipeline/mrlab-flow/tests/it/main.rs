//! Integration tests of mrlab-flow against independent references: closed-form Newtonian,
//! Bingham and Herschel-Bulkley gap flows, the finite-volume solver's convergence to the exact
//! solutions (observed order), energy conservation of the damper cycle, and configuration errors.
#![allow(clippy::unwrap_used)] // tests may unwrap: a panic is the failure report

mod config;
mod damper;
mod exact;
mod fv;
mod valve;
