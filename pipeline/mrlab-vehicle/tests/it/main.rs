//! Integration tests of mrlab-vehicle against analytical solutions, the ISO standards'
//! tables and conservation laws.
#![allow(clippy::unwrap_used)] // tests may unwrap: a panic is the failure report

mod comfort;
mod common;
mod control;
mod montecarlo;
mod quarter;
mod road;
mod three_wheeler;
