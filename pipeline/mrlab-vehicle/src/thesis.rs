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

/// The Bingham reading of a Table 8.1 column (see [`crate::damper::BinghamDamper`]) with
/// v_s = 0.01 m/s, I_max = 0.5 A and τ = 10 ms, at the stroke frequency `f_hz`.
pub fn bingham(c: [f64; 4], f_hz: f64) -> crate::damper::BinghamDamper {
    let split = crate::damper::BinghamDamper::split(c, &YIELD_7_6).expect("Table 7.6 has five distinct yield stresses");
    crate::damper::BinghamDamper::from_split(c, &split, std::f64::consts::TAU * f_hz * STROKE_7_3.0, 0.01, 0.5, 0.010)
}
