//! # mrlab-magnetics
//!
//! Brief overview: the magnetic field in an MR damper's piston and gap (thesis chapters 6 and
//! 7), solved with the finite element method instead of FEMM or ANSYS.
//!
//! * [`material`]: linear materials (relative permeability) and B-H curves interpolated
//!   monotonically (Fritsch-Carlson cubic Hermite of H(B): no overshoot), extended at μ₀ beyond
//!   the last point (saturation); the SAE 1018 curve of FEMM's library and Carlson's law for
//!   carbonyl-iron MR fluids; a user's B-H table from CSV (checked: B and H increasing, B ≥ μ₀H),
//!   and dense tables sampled from any curve (for another FEM code).
//! * [`mesh`]: a graded tensor-product triangulation of the (r, z) half-plane that fits every
//!   material interface of a geometry made of rectangles (a damper piston is one), with 3-node
//!   or 6-node triangles.
//! * [`solve`]: the flux function ψ = r A_φ (B_r = −∂ψ/∂z / r, B_z = ∂ψ/∂r / r, the flux through a
//!   circle is 2π ψ) on first- or second-order triangles; the weak form ∫ ν/r ∇ψ·∇v = ∫ J v is
//!   assembled into a sparse symmetric matrix and solved by faer's sparse Cholesky (AMD
//!   ordering, symbolic factor reused by every Newton step); non-linear materials by Newton's
//!   method with the consistent tangent and a line search on the magnetic energy (convex), with
//!   a Picard fallback.
//! * [`piston`]: the parametric damper geometry (core, coil window, flanges, gap, one- or
//!   two-layer cylinder, fluid chambers, air), its TOML, and the outputs: B along the gap
//!   centreline and its mean over the poles, gap flux, leakage, inductance and τ_y from eq. 7.2.
//!
//! SI units inside.

pub mod material;
pub mod mesh;
pub mod piston;
pub mod solve;

/// Errors of the magnetics stage.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum MagError {
    /// A geometry or material description is invalid.
    #[error("{file}: field '{field}': {message}")]
    Config {
        /// The file (or `<built-in>`).
        file: String,
        /// The field.
        field: String,
        /// What was expected.
        message: String,
    },
    /// The solver failed.
    #[error("magnetostatic solver: {0}")]
    Solve(String),
    /// I/O.
    #[error("{path}: {source}")]
    Io {
        /// The file.
        path: String,
        /// The OS error.
        source: std::io::Error,
    },
}

impl MagError {
    /// The error located in `file` when it names no file of its own (a mesh or geometry rule
    /// broken by a geometry read from that file).
    #[must_use]
    pub fn in_file(self, file: &str) -> Self {
        match self {
            MagError::Config { file: f, field, message } if f.starts_with('<') => {
                MagError::Config { file: file.into(), field, message }
            }
            other => other,
        }
    }
}

/// Result alias.
pub type Result<T> = std::result::Result<T, MagError>;

/// μ₀ [H/m] (the 2019 SI value, 4π × 10⁻⁷ to 10 digits).
pub const MU0: f64 = 1.256_637_062_12e-6;
