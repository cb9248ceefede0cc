//! # mrlab-flow
//!
//! Brief overview: the MR fluid in the gap of a damper (thesis chapter 7), solved at the fidelity
//! the physics needs instead of a 3-D transient CFD run.
//!
//! * [`fluid`]: the constitutive laws (Newtonian, Bingham, Herschel-Bulkley, bi-viscous eq. 7.6)
//!   written as shear rate against stress, and the field-dependent yield stress τ_y(B(I))
//!   (a B(I) table and the eq. 7.2 polynomial).
//! * [`gap`]: fully developed axial flow in an annulus (or between parallel plates) with moving
//!   walls and a pressure gradient. The momentum balance gives the stress exactly
//!   (τ = −G r/2 + C/r); the velocity follows by integrating the inverse constitutive law, in
//!   closed form for the piecewise-linear laws (Bingham, bi-viscous: the exact plug-flow
//!   solution of Appendix A, yield surfaces included) and by adaptive Gauss-Kronrod
//!   quadrature for Herschel-Bulkley.
//! * [`fv`]: a 1-D radial finite-volume solver with a regularised (Papanastasiou) viscosity and
//!   Newton iteration, for any generalised Newtonian fluid; its tests converge to the exact
//!   solutions at the observed order.
//! * [`damper`]: the damper (shear, flow or mixed mode, Table 7.1) under x = X cos ωt (eq. 7.7):
//!   displaced volume from piston and rod areas, pressure drop over the active and inactive gap
//!   lengths, fluid inertia and entry/exit losses, the gas-charged accumulator (the source of
//!   the stroke asymmetry of section 7.3.6), force, energy per cycle and C_eq (eq. 7.8).
//! * [`valve`]: flow-mode (valve) damper forces of chapter 4: the thesis's eq. 4.6
//!   (Phillips/Wereley coefficient) against the exact parallel-plate and annular plug flows.
//! * [`config`]: the damper TOML (lengths in mm at the edge, SI inside), validated field by
//!   field.
//!
//! All quantities are SI inside; units appear in names.

pub mod config;
pub mod damper;
pub mod fluid;
pub mod fv;
pub mod gap;
mod quad;
mod roots;
pub mod valve;

/// Errors of the flow stage. Configuration errors name the file and the field.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum FlowError {
    /// A damper or fluid description is invalid.
    #[error("{file}: field '{field}': {message}")]
    Config {
        /// The file (or `<preset>`).
        file: String,
        /// The TOML field, dotted (`geometry.gap_mm`).
        field: String,
        /// What was expected and what was found.
        message: String,
    },
    /// A solve failed to converge or was given an impossible problem.
    #[error("flow solver: {0}")]
    Solve(String),
    /// I/O while reading a configuration.
    #[error("{path}: {source}")]
    Io {
        /// The file.
        path: String,
        /// The OS error.
        source: std::io::Error,
    },
}

/// Result type of this crate.
pub type Result<T> = std::result::Result<T, FlowError>;
