//! Flow-mode (valve-mode) MR damper forces.
//!
//! Three models of the pressure drop across an MR valve of gap `h`, length `L` and mean
//! circumference `w` carrying a flow `Q = A_p u`:
//!
//! * [`eq46`]: the thesis's eq. (4.6) (Jolly et al. 1998; Xu et al. 2013): `ΔP = 12 η Q L /(w h³)
//!   + c τ_y L / h` with the Phillips/Wereley coefficient `c = 2.07 + 12 Q η / (12 Q η + 0.4 w τ_y h²)`.
//! * [`parallel_plate`]: the exact Bingham plug-flow solution between parallel plates:
//!   `Q/w = G h³/(12 η) (1 − δ)² (1 + δ/2)` with plug fraction `δ = 2 τ_y /(G h)`.
//! * [`annular`]: the exact Bingham solution in an annulus `R_1 < r < R_2` (Appendix A;
//!   Fredrickson & Bird 1958): plug `r_1 < r < r_2` with `r_2 − r_1 = 2 τ_y / G`.
//!
//! The two exact solutions are [`crate::gap`] with both walls at rest (the closed-form
//! plug-flow solver the chapter-7 damper also uses).
//!
//! The force is `F = ΔP A_p sgn(u)`. All inputs SI.

use serde::{Deserialize, Serialize};

use crate::fluid::Law;
use crate::gap::{Geometry, Walls, solve, solve_for_flow};
use crate::{FlowError, Result};

/// Geometry of the flow-mode damper of Table 4.2.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct FlowModeGeometry {
    /// Cylinder (bore) diameter D_c [m].
    pub cylinder_d_m: f64,
    /// Piston head diameter D_p [m].
    pub piston_d_m: f64,
    /// Fluid flow gap h [m].
    pub gap_m: f64,
    /// Effective valve length L [m].
    pub length_m: f64,
    /// Piston rod diameter d_o [m].
    pub rod_d_m: f64,
}

impl FlowModeGeometry {
    /// Effective piston area as legible in eq. (4.6): `A_p = π/4 [D_p² − ((D_c + h)² − D_c²) − d_o²]` [m²].
    pub fn piston_area_m2(&self) -> f64 {
        let (dp, dc, h, d0) = (self.piston_d_m, self.cylinder_d_m, self.gap_m, self.rod_d_m);
        std::f64::consts::FRAC_PI_4 * (dp * dp - ((dc + h).powi(2) - dc * dc) - d0 * d0)
    }

    /// Mean circumference of the annular gap `w = π (D_p + h)` [m].
    pub fn width_m(&self) -> f64 {
        std::f64::consts::PI * (self.piston_d_m + self.gap_m)
    }

    /// Inner and outer radii of the annular gap adjacent to the piston head [m].
    pub fn radii_m(&self) -> (f64, f64) {
        (self.piston_d_m / 2.0, self.piston_d_m / 2.0 + self.gap_m)
    }
}

/// Force of eq. (4.6) split into its parts.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Eq46 {
    /// Viscous force `F_η` [N].
    pub viscous_n: f64,
    /// Field-dependent force `F_τ` [N].
    pub yield_n: f64,
    /// Phillips/Wereley coefficient c [-].
    pub c: f64,
    /// Total `F_η + F_τ` [N].
    pub total_n: f64,
}

/// The thesis's eq. (4.6) at piston velocity `u` [m/s], yield stress `tau_y` [Pa] and plastic
/// viscosity `eta` [Pa·s].
pub fn eq46(g: &FlowModeGeometry, tau_y: f64, eta: f64, u: f64) -> Eq46 {
    let a = g.piston_area_m2();
    let w = g.width_m();
    let (h, l) = (g.gap_m, g.length_m);
    let q = a * u.abs();
    let c = 2.07 + 12.0 * q * eta / (12.0 * q * eta + 0.4 * w * tau_y * h * h);
    let viscous = 12.0 * eta * q * l / (w * h.powi(3)) * a * u.signum();
    let yield_ = c * tau_y * l / h * a * u.signum();
    Eq46 { viscous_n: viscous, yield_n: yield_, c, total_n: viscous + yield_ }
}

/// Exact parallel-plate Bingham pressure drop [Pa] for flow `q` [m³/s] through a slot of width
/// `w`, gap `h`, length `l`; also returns the plug fraction δ = plug thickness / h. The plug-flow
/// solution is `mrlab_flow::gap` (the one exact gap-flow solver of the workspace), with both
/// walls at rest.
///
/// # Errors
/// [`FlowError::Solve`] for non-positive geometry or viscosity.
pub fn parallel_plate(q: f64, w: f64, h: f64, l: f64, tau_y: f64, eta: f64) -> Result<(f64, f64)> {
    if !(w > 0.0 && h > 0.0 && l > 0.0 && eta > 0.0 && tau_y >= 0.0) {
        return Err(FlowError::Solve("parallel plate: geometry and viscosity must be positive".into()));
    }
    let q = q.abs();
    if q == 0.0 {
        // static: the pressure that just starts flow
        return Ok((2.0 * tau_y * l / h, if tau_y > 0.0 { 1.0 } else { 0.0 }));
    }
    let p = gap_flow(Geometry::Plates { gap_m: h, width_m: w }, q, tau_y, eta)?;
    let g = p.pressure_gradient_pa_m;
    // the plug is |τ| ≤ τ_y around the centre plane, τ = G (h/2 − y): thickness 2 τ_y / G
    Ok((g * l, (2.0 * tau_y / (g * h)).min(1.0)))
}

fn gap_flow(geometry: Geometry, q: f64, tau_y: f64, eta: f64) -> Result<crate::gap::Profile> {
    let law = if tau_y > 0.0 {
        Law::Bingham { yield_stress_pa: tau_y, plastic_viscosity_pa_s: eta }
    } else {
        Law::Newtonian { viscosity_pa_s: eta }
    };
    solve_for_flow(geometry, law, q, Walls::default())
}

/// Flow rate [m³/s] of Bingham flow through an annulus for pressure gradient `g` [Pa/m] (0 when
/// the gradient does not overcome the yield stress).
pub fn annular_flow_rate(g: f64, r_in: f64, r_out: f64, tau_y: f64, eta: f64) -> f64 {
    if !(g > 0.0 && r_out > r_in && r_in > 0.0 && eta > 0.0 && tau_y >= 0.0) {
        return 0.0;
    }
    let law = if tau_y > 0.0 {
        Law::Bingham { yield_stress_pa: tau_y, plastic_viscosity_pa_s: eta }
    } else {
        Law::Newtonian { viscosity_pa_s: eta }
    };
    solve(Geometry::Annulus { r_in_m: r_in, r_out_m: r_out }, law, g, Walls::default())
        .map_or(0.0, |p| p.flow_rate_m3_s().max(0.0))
}

/// Exact annular Bingham pressure drop [Pa] for flow `q` [m³/s] over length `l`, and the plug
/// boundaries `(r1, r2)` [m] (`mrlab_flow::gap`, both walls at rest; with τ_y = 0 both are the
/// radius of zero shear stress).
///
/// # Errors
/// [`FlowError::Solve`] for invalid geometry.
pub fn annular(q: f64, r_in: f64, r_out: f64, l: f64, tau_y: f64, eta: f64) -> Result<(f64, (f64, f64))> {
    if !(r_out > r_in && r_in > 0.0 && eta > 0.0 && l > 0.0 && tau_y >= 0.0) {
        return Err(FlowError::Solve("annulus: need 0 < r_in < r_out, eta > 0, l > 0".into()));
    }
    let q = q.abs();
    if q == 0.0 {
        return Ok((2.0 * tau_y / (r_out - r_in) * l, (r_in, r_out)));
    }
    let p = gap_flow(Geometry::Annulus { r_in_m: r_in, r_out_m: r_out }, q, tau_y, eta)?;
    let g = p.pressure_gradient_pa_m;
    let plug = p.plugs().first().copied().unwrap_or_else(|| {
        // no yield stress: the "plug" shrinks to the radius where τ = −G r/2 + C/r = 0
        let r0 = (2.0 * p.c / g).max(0.0).sqrt();
        (r0, r0)
    });
    Ok((g * l, plug))
}

/// Damper force [N] from the exact parallel-plate solution.
///
/// # Errors
/// As [`parallel_plate`].
pub fn force_parallel_plate(geom: &FlowModeGeometry, tau_y: f64, eta: f64, u: f64) -> Result<f64> {
    let a = geom.piston_area_m2();
    let (dp, _) = parallel_plate(a * u, geom.width_m(), geom.gap_m, geom.length_m, tau_y, eta)?;
    Ok(dp * a * u.signum())
}

/// Damper force [N] from the exact annular solution.
///
/// # Errors
/// As [`annular`].
pub fn force_annular(geom: &FlowModeGeometry, tau_y: f64, eta: f64, u: f64) -> Result<f64> {
    let a = geom.piston_area_m2();
    let (r1, r2) = geom.radii_m();
    let (dp, _) = annular(a * u, r1, r2, geom.length_m, tau_y, eta)?;
    Ok(dp * a * u.signum())
}
