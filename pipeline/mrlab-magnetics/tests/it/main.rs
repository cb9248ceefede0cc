//! Integration tests of mrlab-magnetics against closed forms: the infinitely long solenoid
//! (field and flux function, with the observed convergence order), the centre field of a thick
//! finite solenoid, a pot core with an air gap against its reluctance model, energy and flux
//! consistency, monotone B-H interpolation and Newton on saturating steel.
#![allow(clippy::unwrap_used)] // tests may unwrap: a panic is the failure report

mod circuits;
mod material;
mod solenoid;
