//! The thesis's chapter 8 tables as constants, the defaults of the `mrlab` vehicle commands.
//! `mrlab-repro` reads the same values from `datasets/thesis/` and a test checks that both agree.

/// Table 8.3 rule base: `RULES_8_3[i][j]` is the output term (0 = NL … 4 = PL) for relative
/// velocity term i and sprung velocity term j.
pub const RULES_8_3: [[usize; 5]; 5] =
    [[4, 4, 4, 3, 2], [4, 4, 3, 2, 1], [4, 3, 2, 1, 0], [3, 2, 1, 0, 0], [2, 1, 0, 0, 0]];

/// Table 8.1, shear mode: C1…C4 of eq. 8.2.
pub const SHEAR_8_1: [f64; 4] = [150.0, -225.0, 407.15, 336.2];

/// Table 8.1, mixed mode.
pub const MIXED_8_1: [f64; 4] = [175.3, -263.4, 277.3, 68.17];

/// Table 8.4: Kp, Ki, Kd.
pub const PID_8_4: (f64, f64, f64) = (10.0, 0.05, 15.0);

/// Table 7.6: coil current [A] and the yield stress of the fluid in the gap [Pa] (the split of
/// the Bingham reading of eq. 8.2).
pub const YIELD_7_6: [(f64, f64); 5] = [(0.5, 4087.0), (0.4, 3528.0), (0.3, 3033.0), (0.2, 2503.0), (0.1, 2012.0)];

/// The CFD stroke of section 7.3.2: amplitude X_m [m] and the default frequency [Hz] at
/// which eq. 8.2's forces are read as peak forces.
pub const STROKE_7_3: (f64, f64) = (0.010, 2.0);

/// The largest coil current of the chapter-8 dampers [A].
pub const I_MAX_A: f64 = 0.5;
/// The coil time constant of the chapter-8 dampers [s].
pub const COIL_TAU_S: f64 = 0.010;

/// The Bingham reading of a Table 8.1 column (see [`crate::damper::BinghamDamper`]) with
/// v_s = 0.01 m/s, I_max = [`I_MAX_A`] and τ = [`COIL_TAU_S`], at the stroke frequency `f_hz`.
pub fn bingham(c: [f64; 4], f_hz: f64) -> crate::damper::BinghamDamper {
    let split = crate::damper::BinghamDamper::split(c, &YIELD_7_6).expect("Table 7.6 has five distinct yield stresses");
    crate::damper::BinghamDamper::from_split(
        c,
        &split,
        std::f64::consts::TAU * f_hz * STROKE_7_3.0,
        0.01,
        I_MAX_A,
        COIL_TAU_S,
    )
}

/// The damper mode of Table 8.1 whose coefficients an in-loop damper takes.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum DamperMode {
    /// The shear-mode column.
    #[default]
    Shear,
    /// The mixed-mode column.
    Mixed,
}

impl DamperMode {
    /// C1…C4 of eq. 8.2 for this mode (Table 8.1).
    pub fn table_8_1(self) -> [f64; 4] {
        match self {
            Self::Shear => SHEAR_8_1,
            Self::Mixed => MIXED_8_1,
        }
    }
}

/// How eq. 8.2's force becomes a damper in the loop.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum DamperKind {
    /// Eq. 8.2 read as the peak force of the chapter-7 stroke, split into yield and viscous
    /// parts by Table 7.6 ([`crate::damper::BinghamDamper`]).
    #[default]
    Bingham,
    /// `F(I) tanh(v/v_s) + c_v v` ([`crate::damper::PolyDamper`]).
    TanhViscous,
    /// `c(I) = F(I)/v_ref`, no yield force ([`crate::damper::ViscousDamper`]).
    Viscous,
}

impl mrlab_core::Choice for DamperMode {
    const ALL: &'static [Self] = &[Self::Shear, Self::Mixed];
    fn name(self) -> &'static str {
        match self {
            Self::Shear => "shear",
            Self::Mixed => "mixed",
        }
    }
}

impl mrlab_core::Choice for DamperKind {
    const ALL: &'static [Self] = &[Self::Bingham, Self::TanhViscous, Self::Viscous];
    fn name(self) -> &'static str {
        match self {
            Self::Bingham => "bingham",
            Self::TanhViscous => "tanh-viscous",
            Self::Viscous => "viscous",
        }
    }
    fn about(self) -> &'static str {
        match self {
            Self::Bingham => "eq. 8.2 as the peak force of the chapter-7 stroke, split by Table 7.6",
            Self::TanhViscous => "F(I) tanh(v/v_s) + c_v v",
            Self::Viscous => "c(I) = F(I)/v_ref, no yield force",
        }
    }
}

mrlab_core::choice_display_from_str!(DamperMode, DamperKind);

/// An in-loop damper built from Table 8.1: what the simulate commands run without a fitted
/// model. The defaults are the thesis's (section 7.3.2's 2 Hz stroke, I_max = 0.5 A, τ = 10 ms).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct InLoopDamper {
    /// The reading of eq. 8.2.
    pub kind: DamperKind,
    /// The Table 8.1 column.
    pub mode: DamperMode,
    /// Stroke frequency at which eq. 8.2 gives the peak force (bingham, viscous) [Hz].
    pub stroke_frequency_hz: f64,
    /// Off-state viscous damping of the tanh-viscous damper [N·s/m].
    pub viscous_n_s_m: f64,
    /// Maximum coil current [A].
    pub i_max_a: f64,
    /// Coil time constant [s].
    pub tau_s: f64,
}

impl Default for InLoopDamper {
    fn default() -> Self {
        Self {
            kind: DamperKind::default(),
            mode: DamperMode::default(),
            stroke_frequency_hz: STROKE_7_3.1,
            viscous_n_s_m: 1000.0,
            i_max_a: I_MAX_A,
            tau_s: COIL_TAU_S,
        }
    }
}

impl InLoopDamper {
    /// The damper model.
    pub fn build(&self) -> crate::damper::DamperModel {
        use crate::damper::{DamperModel, PolyDamper, ViscousDamper};
        let c = self.mode.table_8_1();
        let mut b = bingham(c, self.stroke_frequency_hz);
        b.i_max_a = self.i_max_a;
        b.tau_s = self.tau_s;
        match self.kind {
            DamperKind::Bingham => DamperModel::Bingham(b),
            DamperKind::TanhViscous => DamperModel::TanhViscous(PolyDamper {
                viscous_n_s_m: self.viscous_n_s_m,
                i_max_a: self.i_max_a,
                tau_s: self.tau_s,
                ..PolyDamper::table_8_1(c)
            }),
            DamperKind::Viscous => DamperModel::Viscous(ViscousDamper {
                c_min_n_s_m: b.peak_force(0.0) / b.v_ref_m_s,
                c_max_n_s_m: b.peak_force(self.i_max_a) / b.v_ref_m_s,
                i_max_a: self.i_max_a,
                tau_s: self.tau_s,
            }),
        }
    }
}
