//! The quasi-steady MR damper of chapter 7: a piston driven as x = X cos ωt (eq. 7.7), the fluid
//! it displaces through a magnetised gap, and the force on the rod.
//!
//! Three modes (Table 7.1), each in the piston's frame (where the gap is fully developed and
//! quasi-steady):
//!
//! * **flow**: the gap is an annular channel through the piston head (inner radius = the core,
//!   both walls part of the piston: no relative wall motion, chapter 4's description); the
//!   piston is sealed against the bore and the displaced volume (bore minus rod area times
//!   velocity) passes through the channel: pressure-driven (Poiseuille) flow.
//! * **mixed**: the gap lies between the piston and the cylinder (the cylinder wall moves at −v
//!   relative to the piston) and the displaced volume passes through it: Couette + Poiseuille.
//!   This is the rig damper of chapter 5: a sealed piston in a 32 mm bore.
//! * **shear**: the same piston-to-cylinder gap, but the displaced volume bypasses it through
//!   ports in the piston of negligible resistance (the textbook shear mode): no pressure
//!   difference, the gap carries Couette flow only.
//!
//! Along the piston the gap has an active (magnetised) length with τ_y(B(I)) and an inactive
//! length with the off-state fluid, in series. The pressure difference across the piston adds
//! the gap fluid's inertia (ρ L dŪ/dt, the plug-flow approximation valid at Womersley numbers
//! below 1) and entry/exit losses K ρ Ū|Ū|/2. The compression chamber is held by a gas-charged
//! accumulator (polytropic), whose pressure on the rod area makes the compression stroke's force
//! larger than the rebound stroke's (the asymmetry of section 7.3.6).
//!
//! Force sign: positive resists extension (rebound, v > 0). Energy per cycle E = ∮ F dx and
//! C_eq = E / (π ω X²) (eq. 7.8).

use crate::fluid::{FieldYield, Law};
use crate::gap::{Geometry, Profile, Walls, solve, solve_for_flow};
use crate::{FlowError, Result};

const PI: f64 = std::f64::consts::PI;

/// The damper type of Table 7.1.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Mode {
    /// Couette flow only (ports bypass the gap).
    Shear,
    /// Pressure-driven flow through a channel in the piston.
    Flow,
    /// Both: the displaced fluid passes the gap between the moving piston and the cylinder.
    Mixed,
}

impl Mode {
    /// All three, in Table 7.1's order.
    pub const ALL: [Mode; 3] = [Mode::Shear, Mode::Flow, Mode::Mixed];

    /// `shear`, `flow`, `mixed`.
    pub fn name(self) -> &'static str {
        match self {
            Mode::Shear => "shear",
            Mode::Flow => "flow",
            Mode::Mixed => "mixed",
        }
    }
}

impl std::str::FromStr for Mode {
    type Err = String;
    fn from_str(s: &str) -> std::result::Result<Self, Self::Err> {
        match s {
            "shear" => Ok(Mode::Shear),
            "flow" => Ok(Mode::Flow),
            "mixed" => Ok(Mode::Mixed),
            _ => Err(format!("unknown damper mode '{s}' (expected shear, flow or mixed)")),
        }
    }
}

/// Geometry in SI.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DamperGeometry {
    /// Cylinder bore radius [m].
    pub bore_radius_m: f64,
    /// Inner radius of the gap: the piston radius (shear, mixed) or the channel's core radius
    /// (flow) [m].
    pub gap_inner_radius_m: f64,
    /// Radial gap [m].
    pub gap_m: f64,
    /// Gap length along the piston [m].
    pub gap_length_m: f64,
    /// Magnetised (active) part of the gap length [m].
    pub active_length_m: f64,
    /// Piston rod radius [m].
    pub rod_radius_m: f64,
}

/// Fluid: density, the law (its yield stress is set from the field) and τ_y(B(I)).
#[derive(Debug, Clone, PartialEq)]
pub struct Fluid {
    /// Name (e.g. MRF-132DG).
    pub name: String,
    /// Density [kg/m³].
    pub density_kg_m3: f64,
    /// The law at field; its yield stress is replaced by τ_y(B(I)).
    pub law: Law,
    /// The field-dependent yield stress.
    pub field: FieldYield,
}

/// The gas-charged accumulator on the compression side.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Accumulator {
    /// Absolute gas pressure at mid-stroke [Pa].
    pub precharge_pa: f64,
    /// Gas volume at mid-stroke [m³].
    pub gas_volume_m3: f64,
    /// Polytropic index (1.4 adiabatic, 1 isothermal).
    pub polytropic_index: f64,
}

/// Which second-order effects are included.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Effects {
    /// Gap fluid inertia ρ L dŪ/dt.
    pub inertia: bool,
    /// Entry + exit loss coefficient K (0 switches the losses off).
    pub minor_loss_coefficient: f64,
}

/// A damper.
#[derive(Debug, Clone, PartialEq)]
pub struct Damper {
    /// Name for reports.
    pub name: String,
    /// The mode.
    pub mode: Mode,
    /// Geometry.
    pub geometry: DamperGeometry,
    /// Fluid.
    pub fluid: Fluid,
    /// Accumulator.
    pub accumulator: Accumulator,
    /// Effects.
    pub effects: Effects,
    /// Ambient pressure on the rod's outer end [Pa].
    pub ambient_pa: f64,
}

/// The sinusoidal drive and the coil current.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Excitation {
    /// X in x = X cos ωt [m].
    pub amplitude_m: f64,
    /// f [Hz].
    pub frequency_hz: f64,
    /// Coil current [A].
    pub current_a: f64,
}

/// Time discretisation.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SimSettings {
    /// Cycles simulated.
    pub cycles: usize,
    /// Samples per cycle.
    pub steps_per_cycle: usize,
}

impl Default for SimSettings {
    fn default() -> Self {
        Self { cycles: 5, steps_per_cycle: 400 }
    }
}

/// One instant of a simulation.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct Sample {
    /// Time [s].
    pub t_s: f64,
    /// Displacement [m].
    pub x_m: f64,
    /// Velocity [m/s].
    pub v_m_s: f64,
    /// Force on the rod [N] (positive resists extension).
    pub force_n: f64,
    /// p_rebound − p_compression [Pa].
    pub dp_pa: f64,
    /// Compression-chamber (accumulator) pressure [Pa, absolute].
    pub p_compression_pa: f64,
    /// Rebound-chamber pressure [Pa, absolute].
    pub p_rebound_pa: f64,
    /// Mean gap velocity relative to the piston [m/s].
    pub gap_velocity_m_s: f64,
    /// Part of the force from the field-dependent and viscous gap flow [N].
    pub gap_force_n: f64,
    /// Part from fluid inertia [N].
    pub inertia_force_n: f64,
    /// Part from entry/exit losses [N].
    pub minor_loss_force_n: f64,
    /// Part from the gas pressure on the rod [N].
    pub gas_force_n: f64,
    /// Viscous dissipation in the gap [W].
    pub dissipation_w: f64,
}

/// A simulated run.
#[derive(Debug, Clone, serde::Serialize)]
pub struct Simulation {
    /// The mode.
    pub mode: Mode,
    /// Drive amplitude [m].
    pub amplitude_m: f64,
    /// Frequency [Hz].
    pub frequency_hz: f64,
    /// Current [A].
    pub current_a: f64,
    /// Flux density in the active gap [T].
    pub flux_density_t: f64,
    /// Yield stress in the active gap [Pa].
    pub yield_stress_pa: f64,
    /// Samples, `cycles × steps_per_cycle + 1`.
    pub samples: Vec<Sample>,
    /// Energy dissipated in the last cycle, ∮ F dx [J].
    pub energy_per_cycle_j: f64,
    /// Energy dissipated by the gap flow over the last cycle, ∫ D dt [J] (equals E without
    /// minor losses and inertia: the conservation check).
    pub dissipated_per_cycle_j: f64,
    /// C_eq = E / (π ω X²) [N·s/m].
    pub ceq_n_s_m: f64,
    /// Largest rebound (positive) force [N].
    pub peak_rebound_n: f64,
    /// Largest compression force magnitude [N].
    pub peak_compression_n: f64,
    /// Lowest absolute pressure in either chamber [Pa].
    pub min_pressure_pa: f64,
    /// Largest gap Reynolds number ρ |Ū| 2h / μ.
    pub reynolds_max: f64,
    /// Womersley number of the gap (h/2) √(ω ρ / μ).
    pub womersley: f64,
    /// Warnings (assumptions stretched, data extrapolated).
    pub warnings: Vec<String>,
}

impl Simulation {
    /// max(|F|) over the run [N].
    pub fn peak_force_n(&self) -> f64 {
        self.peak_rebound_n.max(self.peak_compression_n)
    }

    /// (peak rebound + peak compression)/2: the peak force with the gas offset removed [N].
    pub fn peak_force_symmetric_n(&self) -> f64 {
        0.5 * (self.peak_rebound_n + self.peak_compression_n)
    }
}

/// The gap of one segment in the piston frame.
struct GapSetup {
    geometry: Geometry,
    walls: Walls,
    /// fluid flux relative to the piston through the gap [m³/s]
    q_rel: f64,
    /// walls that belong to the piston: inner, outer
    piston_walls: (bool, bool),
    pressure_driven: bool,
}

impl Damper {
    /// Checks geometry, fluid and accumulator (the config reader reports errors by field first).
    ///
    /// # Errors
    /// [`FlowError::Config`] naming the field.
    pub fn validate(&self, file: &str) -> Result<()> {
        let g = &self.geometry;
        let bad = |f: &str, m: String| Err(FlowError::Config { file: file.into(), field: f.into(), message: m });
        for (f, v) in [
            ("geometry.bore_diameter_mm", g.bore_radius_m),
            ("geometry.piston_diameter_mm", g.gap_inner_radius_m),
            ("geometry.gap_mm", g.gap_m),
            ("geometry.gap_length_mm", g.gap_length_m),
            ("geometry.active_length_mm", g.active_length_m),
        ] {
            if !(v.is_finite() && v > 0.0 && v <= 10.0) {
                return bad(
                    f,
                    format!(
                        "expected a positive length of at most 10 m, found {} mm",
                        v * 1e3 * if f.contains("diameter") { 2.0 } else { 1.0 }
                    ),
                );
            }
        }
        if !(g.rod_radius_m.is_finite() && g.rod_radius_m >= 0.0) {
            return bad(
                "geometry.rod_diameter_mm",
                format!("expected a non-negative length, found {} mm", g.rod_radius_m * 2e3),
            );
        }
        let outer = g.gap_inner_radius_m + g.gap_m;
        match self.mode {
            Mode::Shear | Mode::Mixed => {
                if (outer - g.bore_radius_m).abs() > 1e-9 {
                    return bad(
                        "geometry.gap_mm",
                        format!(
                            "the gap between piston and cylinder must close the annulus: piston {} mm + 2 × gap {} mm \
                                = {} mm, bore {} mm",
                            g.gap_inner_radius_m * 2e3,
                            g.gap_m * 1e3,
                            outer * 2e3,
                            g.bore_radius_m * 2e3
                        ),
                    );
                }
                if g.rod_radius_m >= g.gap_inner_radius_m {
                    return bad(
                        "geometry.rod_diameter_mm",
                        format!(
                            "the rod ({} mm) must be thinner than the piston ({} mm)",
                            g.rod_radius_m * 2e3,
                            g.gap_inner_radius_m * 2e3
                        ),
                    );
                }
            }
            Mode::Flow => {
                if outer >= g.bore_radius_m {
                    return bad(
                        "geometry.gap_mm",
                        format!(
                            "the channel is wider than the annulus: core {} mm + 2 × gap {} mm = {} mm, not inside the \
                                {} mm bore",
                            g.gap_inner_radius_m * 2e3,
                            g.gap_m * 1e3,
                            outer * 2e3,
                            g.bore_radius_m * 2e3
                        ),
                    );
                }
                if g.rod_radius_m >= g.bore_radius_m {
                    return bad("geometry.rod_diameter_mm", "the rod must be thinner than the bore".into());
                }
            }
        }
        if g.active_length_m > g.gap_length_m * (1.0 + 1e-12) {
            return bad(
                "geometry.active_length_mm",
                format!(
                    "the active length ({} mm) exceeds the gap length ({} mm)",
                    g.active_length_m * 1e3,
                    g.gap_length_m * 1e3
                ),
            );
        }
        if !(self.fluid.density_kg_m3.is_finite() && self.fluid.density_kg_m3 > 0.0 && self.fluid.density_kg_m3 <= 1e5)
        {
            return bad(
                "fluid.density_kg_m3",
                format!("expected a positive density of at most 1e5 kg/m³, found {}", self.fluid.density_kg_m3),
            );
        }
        self.fluid.law.validate(file, "fluid")?;
        self.fluid.field.validate(file)?;
        let a = &self.accumulator;
        if !(a.precharge_pa.is_finite() && a.precharge_pa > 0.0) {
            return bad("accumulator.precharge_mpa", "expected a positive absolute pressure".into());
        }
        if !(a.gas_volume_m3.is_finite() && a.gas_volume_m3 > 0.0) {
            return bad("accumulator.gas_volume_cm3", "expected a positive volume".into());
        }
        if !(a.polytropic_index.is_finite() && (1.0..=1.7).contains(&a.polytropic_index)) {
            return bad("accumulator.polytropic_index", "expected 1 (isothermal) to 1.67".into());
        }
        if !(self.ambient_pa.is_finite() && self.ambient_pa >= 0.0) {
            return bad("ambient_mpa", "expected a non-negative absolute pressure".into());
        }
        if !(self.effects.minor_loss_coefficient.is_finite() && self.effects.minor_loss_coefficient >= 0.0) {
            return bad("effects.minor_loss_coefficient", "expected a non-negative coefficient".into());
        }
        Ok(())
    }

    /// Bore area minus rod area: the volume displaced per metre of stroke [m²].
    pub fn displaced_area_m2(&self) -> f64 {
        PI * (self.geometry.bore_radius_m.powi(2) - self.geometry.rod_radius_m.powi(2))
    }

    /// Rod area [m²].
    pub fn rod_area_m2(&self) -> f64 {
        PI * self.geometry.rod_radius_m.powi(2)
    }

    /// The gap cross-section.
    pub fn gap_geometry(&self) -> Geometry {
        Geometry::annulus(self.geometry.gap_inner_radius_m, self.geometry.gap_m)
    }

    /// Piston face areas (top = rebound side, bottom = compression side) on which the chamber
    /// pressures act [m²].
    fn face_areas_m2(&self) -> (f64, f64) {
        let g = &self.geometry;
        let (top, bottom) = match self.mode {
            Mode::Shear | Mode::Mixed => {
                (PI * (g.gap_inner_radius_m.powi(2) - g.rod_radius_m.powi(2)), PI * g.gap_inner_radius_m.powi(2))
            }
            Mode::Flow => {
                let bottom = PI * g.bore_radius_m.powi(2) - self.gap_geometry().area_m2();
                (bottom - self.rod_area_m2(), bottom)
            }
        };
        (top, bottom)
    }

    fn gap_setup(&self, v: f64) -> GapSetup {
        let geometry = self.gap_geometry();
        match self.mode {
            Mode::Flow => GapSetup {
                geometry,
                walls: Walls::default(),
                q_rel: -self.displaced_area_m2() * v,
                piston_walls: (true, true),
                pressure_driven: true,
            },
            Mode::Mixed => GapSetup {
                geometry,
                walls: Walls { inner_m_s: 0.0, outer_m_s: -v },
                q_rel: -self.displaced_area_m2() * v,
                piston_walls: (true, false),
                pressure_driven: true,
            },
            Mode::Shear => GapSetup {
                geometry,
                walls: Walls { inner_m_s: 0.0, outer_m_s: -v },
                q_rel: f64::NAN,
                piston_walls: (true, false),
                pressure_driven: false,
            },
        }
    }

    /// The law in the active gap at a current, and τ_y.
    pub fn active_law(&self, current_a: f64) -> (Law, f64, f64) {
        let b = self.fluid.field.flux_density_t(current_a);
        let ty = self.fluid.field.yield_of_flux_pa(b).max(0.0);
        (self.fluid.law.with_yield_stress(ty), b, ty)
    }

    /// Solves both gap segments at piston velocity `v` [m/s]: (active, inactive) profiles in
    /// the piston frame.
    ///
    /// # Errors
    /// Solver failures.
    pub fn gap_profiles(&self, current_a: f64, v: f64) -> Result<(Profile, Option<Profile>)> {
        let (law, _, _) = self.active_law(current_a);
        let off = self.fluid.law.off_state();
        let s = self.gap_setup(v);
        let seg = |l: Law| {
            if s.pressure_driven {
                solve_for_flow(s.geometry, l, s.q_rel, s.walls)
            } else {
                solve(s.geometry, l, 0.0, s.walls)
            }
        };
        let active = seg(law)?;
        let inactive_len = self.geometry.gap_length_m - self.geometry.active_length_m;
        let inactive = if inactive_len > 1e-12 { Some(seg(off)?) } else { None };
        Ok((active, inactive))
    }

    /// Force and its parts at one instant.
    ///
    /// # Errors
    /// Solver failures.
    pub fn instant(&self, current_a: f64, x: f64, v: f64, a: f64) -> Result<Sample> {
        let g = &self.geometry;
        let (act, inact) = self.gap_profiles(current_a, v)?;
        let s = self.gap_setup(v);
        let la = g.active_length_m;
        let ln = g.gap_length_m - la;
        let (top, _bottom) = self.face_areas_m2();
        // pressure difference across the piston from the gap flow: p_top − p_bottom = −Σ G L
        let mut dp_gap = -act.pressure_gradient_pa_m * la;
        let mut wall_force = 0.0; // axial force of the fluid on the piston's gap walls
        let mut dissipation = act.dissipation_w_m() * la;
        let (pi, po) = s.geometry.wall_perimeters_m();
        let wall = |p: &Profile, l: f64| {
            let (ti, to) = p.wall_stresses_pa();
            let mut f = 0.0;
            if s.piston_walls.0 {
                f += ti * pi * l;
            }
            if s.piston_walls.1 {
                f -= to * po * l;
            }
            f
        };
        wall_force += wall(&act, la);
        if let Some(p) = &inact {
            dp_gap -= p.pressure_gradient_pa_m * ln;
            wall_force += wall(p, ln);
            dissipation += p.dissipation_w_m() * ln;
        }
        let rho = self.fluid.density_kg_m3;
        let area_gap = s.geometry.area_m2();
        let (u_rel, dp_inertia, dp_minor) = if s.pressure_driven {
            let u_rel = s.q_rel / area_gap;
            // absolute mean gap velocity: U_rel + v (the gap walls move with the piston or
            // the gap moves with it); its rate: a (1 − A_disp / A_gap)
            let du_abs = a * (1.0 - self.displaced_area_m2() / area_gap);
            let dpi = if self.effects.inertia { -rho * g.gap_length_m * du_abs } else { 0.0 };
            let dpm = -self.effects.minor_loss_coefficient * rho * u_rel * u_rel.abs() / 2.0;
            (u_rel, dpi, dpm)
        } else {
            (act.mean_velocity_m_s(), 0.0, 0.0)
        };
        let dp = dp_gap + dp_inertia + dp_minor;
        // accumulator: the gas volume grows as the rod leaves (x > 0)
        let acc = &self.accumulator;
        let vg = (acc.gas_volume_m3 + self.rod_area_m2() * x).max(1e-3 * acc.gas_volume_m3);
        let p_c = acc.precharge_pa * (acc.gas_volume_m3 / vg).powf(acc.polytropic_index);
        let p_r = p_c + dp;
        let gas = -(p_c - self.ambient_pa) * self.rod_area_m2();
        let gap_force = dp_gap * top - wall_force;
        let force = dp * top + gas - wall_force;
        Ok(Sample {
            t_s: 0.0,
            x_m: x,
            v_m_s: v,
            force_n: force,
            dp_pa: dp,
            p_compression_pa: p_c,
            p_rebound_pa: p_r,
            gap_velocity_m_s: u_rel,
            gap_force_n: gap_force,
            inertia_force_n: dp_inertia * top,
            minor_loss_force_n: dp_minor * top,
            gas_force_n: gas,
            dissipation_w: dissipation,
        })
    }

    /// The plastic (or off-state) viscosity used for Reynolds and Womersley numbers [Pa·s].
    pub fn viscosity_pa_s(&self) -> f64 {
        match self.fluid.law {
            Law::Newtonian { viscosity_pa_s } => viscosity_pa_s,
            Law::Bingham { plastic_viscosity_pa_s, .. } | Law::BiViscous { plastic_viscosity_pa_s, .. } => {
                plastic_viscosity_pa_s
            }
            Law::HerschelBulkley { consistency_pa_sn, .. } => consistency_pa_sn,
        }
    }

    /// Womersley number of the gap at a frequency: (h/2) √(ω ρ / μ).
    pub fn womersley(&self, frequency_hz: f64) -> f64 {
        0.5 * self.geometry.gap_m * (2.0 * PI * frequency_hz * self.fluid.density_kg_m3 / self.viscosity_pa_s()).sqrt()
    }

    /// Simulates `settings.cycles` cycles of x = X cos ωt.
    ///
    /// # Errors
    /// [`FlowError::Config`] for a non-positive amplitude or frequency or a negative current;
    /// solver failures.
    pub fn simulate(&self, exc: &Excitation, settings: &SimSettings) -> Result<Simulation> {
        let bad = |f: &str, m: &str| {
            Err(FlowError::Config { file: "<excitation>".into(), field: f.into(), message: m.into() })
        };
        if !(exc.amplitude_m.is_finite() && exc.amplitude_m > 0.0) {
            return bad("amplitude", "expected a positive amplitude");
        }
        if !(exc.frequency_hz.is_finite() && exc.frequency_hz > 0.0) {
            return bad("frequency", "expected a positive frequency");
        }
        if !(exc.current_a.is_finite() && exc.current_a >= 0.0) {
            return bad("current", "expected a non-negative current");
        }
        if settings.cycles == 0 || settings.steps_per_cycle < 8 {
            return bad("steps", "expected at least one cycle of at least 8 steps");
        }
        let mut warnings = Vec::new();
        let (ilo, ihi) = self.fluid.field.current_range_a();
        if exc.current_a < ilo - 1e-12 || exc.current_a > ihi + 1e-12 {
            warnings.push(format!(
                "current {} A is outside the B(I) table ({ilo}-{ihi} A): the flux density is extrapolated ({} T)",
                exc.current_a,
                fmt3(self.fluid.field.flux_density_t(exc.current_a))
            ));
        }
        let w = 2.0 * PI * exc.frequency_hz;
        let wo = self.womersley(exc.frequency_hz);
        if wo > 1.0 {
            warnings.push(format!(
                "Womersley number {} > 1 at {} Hz: the gap flow is no longer quasi-steady and this \
                model underestimates inertia",
                fmt3(wo),
                exc.frequency_hz
            ));
        }
        let (_, b, ty) = self.active_law(exc.current_a);
        let n = settings.cycles * settings.steps_per_cycle;
        let dt = 1.0 / (exc.frequency_hz * settings.steps_per_cycle as f64);
        let mut samples = Vec::with_capacity(n + 1);
        for k in 0..=n {
            let t = k as f64 * dt;
            let ph = w * t;
            let x = exc.amplitude_m * ph.cos();
            let v = -exc.amplitude_m * w * ph.sin();
            let a = -exc.amplitude_m * w * w * ph.cos();
            let mut s = self.instant(exc.current_a, x, v, a)?;
            s.t_s = t;
            samples.push(s);
        }
        let last = &samples[n - settings.steps_per_cycle..=n];
        let mut e = 0.0;
        let mut d = 0.0;
        for p in last.windows(2) {
            e += 0.5 * (p[0].force_n * p[0].v_m_s + p[1].force_n * p[1].v_m_s) * dt;
            d += 0.5 * (p[0].dissipation_w + p[1].dissipation_w) * dt;
        }
        let peak_rebound_n = last.iter().map(|s| s.force_n).fold(f64::NEG_INFINITY, f64::max);
        let peak_compression_n = -last.iter().map(|s| s.force_n).fold(f64::INFINITY, f64::min);
        let min_pressure_pa =
            samples.iter().map(|s| s.p_compression_pa.min(s.p_rebound_pa)).fold(f64::INFINITY, f64::min);
        if min_pressure_pa < 0.0 {
            warnings.push(format!(
                "a chamber would need {} kPa absolute: the fluid cavitates there (raise the accumulator precharge \
                    above the largest pressure drop); forces are computed as if it did not",
                fmt3(min_pressure_pa / 1e3)
            ));
        }
        let mu = self.viscosity_pa_s();
        let reynolds_max = samples
            .iter()
            .map(|s| self.fluid.density_kg_m3 * s.gap_velocity_m_s.abs() * 2.0 * self.geometry.gap_m / mu)
            .fold(0.0, f64::max);
        if reynolds_max > 2000.0 {
            warnings.push(format!(
                "gap Reynolds number up to {reynolds_max:.0}: beyond laminar flow, which this model assumes"
            ));
        }
        Ok(Simulation {
            mode: self.mode,
            amplitude_m: exc.amplitude_m,
            frequency_hz: exc.frequency_hz,
            current_a: exc.current_a,
            flux_density_t: b,
            yield_stress_pa: ty,
            energy_per_cycle_j: e,
            dissipated_per_cycle_j: d,
            ceq_n_s_m: e / (PI * w * exc.amplitude_m * exc.amplitude_m),
            peak_rebound_n,
            peak_compression_n,
            min_pressure_pa,
            reynolds_max,
            womersley: wo,
            warnings,
            samples,
        })
    }
}

fn fmt3(v: f64) -> String {
    if v == 0.0 || !v.is_finite() {
        return format!("{v}");
    }
    let d = (3 - 1 - v.abs().log10().floor() as i32).max(0) as usize;
    format!("{v:.d$}")
}
