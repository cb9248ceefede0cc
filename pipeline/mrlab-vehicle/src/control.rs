//! Semi-active controllers: they turn measured corner motion into a coil-current command.

use serde::{Deserialize, Serialize};

use crate::damper::DamperModel;
use crate::fuzzy::Mamdani;

/// What a controller sees at one corner each control step.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Measurement {
    /// Sprung-mass displacement at the corner [m].
    pub x_s: f64,
    /// Sprung-mass velocity at the corner [m/s].
    pub v_s: f64,
    /// Unsprung-mass displacement [m].
    pub x_u: f64,
    /// Unsprung-mass velocity [m/s].
    pub v_u: f64,
    /// Control step [s].
    pub dt: f64,
}

/// The controllers.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum ControllerKind {
    /// The linear passive damper of Table 8.5 (no MR damper).
    Passive,
    /// MR damper at 0 A.
    PassiveSoft,
    /// MR damper at I_max.
    PassiveHard,
    /// The thesis's 25-rule Mamdani controller (Table 8.3); negative output currents are
    /// clipped to 0 (a coil current cannot be negative).
    Fuzzy,
    /// The same rule base read as a desired force on the body (positive up: `(S, NL) → PL`
    /// pushes a falling body up): |output| is applied when the damper can produce that force,
    /// i.e. when it has the sign of the damper's force on the body −F_d (u · v_rel < 0), else 0.
    FuzzyClipped,
    /// PID on the relative displacement (Table 8.4), output = current.
    Pid,
    /// On-off skyhook: I_max when v_s (v_s − v_u) > 0.
    SkyhookOnOff,
    /// Continuous skyhook: the current that makes the damper force c_sky |v_s| when
    /// v_s (v_s − v_u) > 0.
    Skyhook,
    /// On-off groundhook: I_max when −v_u (v_s − v_u) > 0.
    Groundhook,
    /// Hybrid: average of on-off skyhook and groundhook currents.
    Hybrid,
    /// The ideal active skyhook (no MR damper): an actuator force `F_d = C1 v_rel + c_sky v_s`,
    /// the passive damper plus a damper to the sky. Linear, so its stationary RMS is exact
    /// (Lyapunov); the envelope no semi-active damper can exceed in comfort.
    ActiveSkyhook,
}

impl ControllerKind {
    /// All controllers in report order.
    pub const ALL: [Self; 11] = [
        Self::Passive,
        Self::PassiveSoft,
        Self::PassiveHard,
        Self::Fuzzy,
        Self::FuzzyClipped,
        Self::Pid,
        Self::SkyhookOnOff,
        Self::Skyhook,
        Self::Groundhook,
        Self::Hybrid,
        Self::ActiveSkyhook,
    ];

    /// True for the controllers that use no MR damper (a linear passive or active force).
    pub fn is_linear(self) -> bool {
        matches!(self, Self::Passive | Self::ActiveSkyhook)
    }

    /// CLI name.
    pub fn name(self) -> &'static str {
        match self {
            Self::Passive => "passive",
            Self::PassiveSoft => "passive-soft",
            Self::PassiveHard => "passive-hard",
            Self::Fuzzy => "fuzzy",
            Self::FuzzyClipped => "fuzzy-clipped",
            Self::Pid => "pid",
            Self::SkyhookOnOff => "skyhook-on-off",
            Self::Skyhook => "skyhook",
            Self::Groundhook => "groundhook",
            Self::Hybrid => "hybrid",
            Self::ActiveSkyhook => "active-skyhook",
        }
    }

    /// Parses a CLI name.
    pub fn parse(s: &str) -> Option<Self> {
        <Self as mrlab_core::Choice>::from_name(s)
    }
}

impl mrlab_core::Choice for ControllerKind {
    const ALL: &'static [Self] = &ControllerKind::ALL;
    fn name(self) -> &'static str {
        ControllerKind::name(self)
    }
}

mrlab_core::choice_display_from_str!(ControllerKind);

/// Gains and tables the controllers need.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ControlParams {
    /// Fuzzy controller.
    pub fuzzy: Mamdani,
    /// PID gains (Kp, Ki, Kd).
    pub pid: (f64, f64, f64),
    /// Skyhook gain [N·s/m].
    pub c_sky: f64,
}

impl ControlParams {
    /// Default skyhook gain [N·s/m]: the passive damping C1 of Table 8.5 (ζ_sky ≈ 0.2 on the
    /// body mode). The thesis has no skyhook controller; this is mrlab's baseline setting (also
    /// the sky damper of [`ControllerKind::ActiveSkyhook`]).
    pub const DEFAULT_C_SKY: f64 = 3000.0;

    /// The thesis's controllers: the Table 8.3 fuzzy rule base and the Table 8.4 PID gains,
    /// with the default skyhook gain.
    pub fn thesis(rules: [[usize; 5]; 5], pid: (f64, f64, f64)) -> Self {
        Self { fuzzy: Mamdani::table_8_3(rules), pid, c_sky: Self::DEFAULT_C_SKY }
    }
}

/// A controller's state for one corner.
#[derive(Debug, Clone, PartialEq)]
pub struct Controller {
    /// Kind.
    pub kind: ControllerKind,
    params: ControlParams,
    integral: f64,
    prev_error: Option<f64>,
}

impl Controller {
    /// A fresh controller.
    pub fn new(kind: ControllerKind, params: ControlParams) -> Self {
        Self { kind, params, integral: 0.0, prev_error: None }
    }

    /// Current command [A] (before saturation and the coil lag) for damper `d` whose internal
    /// states are `st`.
    ///
    /// The fuzzy and PID outputs are currents on the 0-0.5 A scale of Table 8.3 (the fuzzy
    /// output universe); for a damper with another command range they are scaled by
    /// `I_max / 0.5 A`, so full output means full command on any damper.
    pub fn command(&mut self, m: &Measurement, d: &DamperModel, st: &[f64]) -> f64 {
        let v_rel = m.v_s - m.v_u;
        let imax = d.i_max();
        let imin = d.i_off();
        let scale = imax / self.params.fuzzy.out_range;
        match self.kind {
            ControllerKind::Passive | ControllerKind::PassiveSoft | ControllerKind::ActiveSkyhook => imin,
            ControllerKind::PassiveHard => imax,
            ControllerKind::Fuzzy => scale * self.params.fuzzy.eval(v_rel, m.v_s),
            ControllerKind::FuzzyClipped => {
                let u = self.params.fuzzy.eval(v_rel, m.v_s);
                // u > 0 read as "push the body up"; the damper's force on the body is −F_d, which
                // is positive only while v_rel < 0
                if u * v_rel < 0.0 { scale * u.abs() } else { imin }
            }
            ControllerKind::Pid => {
                let e = m.x_s - m.x_u;
                self.integral += e * m.dt;
                let de = self.prev_error.map_or(0.0, |p| (e - p) / m.dt);
                self.prev_error = Some(e);
                let (kp, ki, kd) = self.params.pid;
                scale * (kp * e + ki * self.integral + kd * de)
            }
            ControllerKind::SkyhookOnOff => {
                if m.v_s * v_rel > 0.0 {
                    imax
                } else {
                    imin
                }
            }
            // the current whose force magnitude at this state is c_sky |v_s|
            ControllerKind::Skyhook => {
                if m.v_s * v_rel > 0.0 {
                    d.current_for(self.params.c_sky * m.v_s.abs(), m.x_s - m.x_u, v_rel, st)
                } else {
                    imin
                }
            }
            ControllerKind::Groundhook => {
                if -m.v_u * v_rel > 0.0 {
                    imax
                } else {
                    imin
                }
            }
            ControllerKind::Hybrid => {
                let sky = if m.v_s * v_rel > 0.0 { imax } else { imin };
                let gnd = if -m.v_u * v_rel > 0.0 { imax } else { imin };
                0.5 * (sky + gnd)
            }
        }
    }
}
