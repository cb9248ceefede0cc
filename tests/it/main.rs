//! End-to-end tests of the `mrlab` binary (one test binary, topic modules).

mod analysis;
mod cli;
mod damper;
mod hardening;
mod lab;
mod corpus;
mod real_data;
mod reports;
mod vehicle;
