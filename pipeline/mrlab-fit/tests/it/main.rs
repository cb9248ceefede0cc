//! Integration tests of the fitters against certified and analytic references.
#![allow(clippy::unwrap_used)] // tests may unwrap: a panic is the failure report

mod linear;
mod nist;
mod observer;
mod rheology;
