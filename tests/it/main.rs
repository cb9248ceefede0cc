//! End-to-end tests of the `mrlab` binary (one test binary, topic modules).
#![allow(clippy::unwrap_used)] // tests may unwrap: a panic is the failure report

mod analysis;
mod cli;
mod corpus;
mod damper;
mod flow;
mod fuzz;
mod hardening;
mod lab;
mod magnetics;
mod real_data;
mod reports;
mod vehicle;
