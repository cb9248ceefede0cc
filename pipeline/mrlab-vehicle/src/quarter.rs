//! Two-degree-of-freedom quarter car (thesis eqs. 8.8-8.12, Table 8.5), passive or with the
//! MR damper under any controller.
//!
//! ```text
//! M1 ẍ1 = −K1 (x1 − x2) − F_d
//! M2 ẍ2 =  K1 (x1 − x2) + F_d − K2 (x2 − z_r) − C2 (ẋ2 − ż_r)
//! F_d   =  C1 (ẋ1 − ẋ2)                       (passive)
//! F_d   =  F_d(x1 − x2, ẋ1 − ẋ2, i, s),  ṡ = g(x1 − x2, ẋ1 − ẋ2, i, s),
//!          di/dt = (sat(i_cmd) − i)/τ                                                   (MR)
//! ```
//! `F_d` is any [`DamperModel`] (Bingham, tanh-viscous, viscous, or a model identified on rig
//! records with internal states `s`, integrated with the car). Displacements are measured from
//! static equilibrium; the road is piecewise linear between its samples, so `ż_r` is exact
//! within each step. Damper models with fast internal states are sub-stepped (RK4 at
//! `rate · h ≤ 0.5`) within the control interval.

use serde::{Deserialize, Serialize};

use crate::control::{ControlParams, Controller, ControllerKind, Measurement};
use crate::damper::DamperModel;
use crate::integrate::{dopri45, rk4_step, rk4_work};
use crate::{Result, VehicleError};
use mrlab_core::trace::{Series, TraceObserver, TraceSet};

/// Quarter-car parameters.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct QuarterCar {
    /// Sprung mass M1 [kg].
    pub m_s_kg: f64,
    /// Unsprung mass M2 [kg].
    pub m_u_kg: f64,
    /// Suspension spring K1 [N/m].
    pub k_s_n_m: f64,
    /// Tyre stiffness K2 [N/m].
    pub k_t_n_m: f64,
    /// Passive suspension damping C1 [N·s/m].
    pub c_s_n_s_m: f64,
    /// Tyre damping C2 [N·s/m].
    pub c_t_n_s_m: f64,
}

impl QuarterCar {
    /// Table 8.5 (Ansar et al. 2014).
    pub const TABLE_8_5: Self =
        Self { m_s_kg: 535.0, m_u_kg: 40.0, k_s_n_m: 96000.0, k_t_n_m: 350000.0, c_s_n_s_m: 3002.3, c_t_n_s_m: 300.0 };

    /// Undamped body-bounce frequency of the two springs in series [Hz].
    pub fn body_frequency_hz(&self) -> f64 {
        let k = self.k_s_n_m * self.k_t_n_m / (self.k_s_n_m + self.k_t_n_m);
        (k / self.m_s_kg).sqrt() / std::f64::consts::TAU
    }

    /// Undamped wheel-hop frequency [Hz].
    pub fn wheel_frequency_hz(&self) -> f64 {
        ((self.k_s_n_m + self.k_t_n_m) / self.m_u_kg).sqrt() / std::f64::consts::TAU
    }

    /// Damping ratio of the passive suspension on the sprung mass, C1 / (2 √(K1 M1)).
    pub fn damping_ratio(&self) -> f64 {
        self.c_s_n_s_m / (2.0 * (self.k_s_n_m * self.m_s_kg).sqrt())
    }

    /// Static tyre load [N].
    pub fn static_load_n(&self) -> f64 {
        (self.m_s_kg + self.m_u_kg) * 9.80665
    }
}

/// Time integrator.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Integrator {
    /// Classical RK4 with one step per road/control sample.
    Rk4,
    /// Adaptive Dormand-Prince 5(4) within each control interval.
    Dopri45 {
        /// Relative tolerance.
        rtol: f64,
        /// Absolute tolerance.
        atol: f64,
    },
}

/// How the tyre meets the road.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum TyreContact {
    /// The tyre only pushes: when `K2 δ + C2 δ̇` exceeds the static load the wheel leaves the
    /// road and the contact force is zero (the dynamic tyre force is then the static load).
    #[default]
    Unilateral,
    /// A linear spring-damper that can pull the wheel down (the textbook linear model; the
    /// reference for the exact linear results).
    Bilateral,
}

impl Integrator {
    /// Dormand-Prince 5(4) with the tolerances the CLI uses (rtol 1e-6, atol 1e-9).
    pub const DOPRI45: Self = Self::Dopri45 { rtol: 1e-6, atol: 1e-9 };
}

impl mrlab_core::Choice for Integrator {
    const ALL: &'static [Self] = &[Self::Rk4, Self::DOPRI45];
    fn name(self) -> &'static str {
        match self {
            Self::Rk4 => "rk4",
            Self::Dopri45 { .. } => "dopri45",
        }
    }
    fn about(self) -> &'static str {
        match self {
            Self::Rk4 => "classical RK4, one step per road and control sample",
            Self::Dopri45 { .. } => "adaptive Dormand-Prince 5(4) in each control interval (rtol 1e-6, atol 1e-9)",
        }
    }
}

impl mrlab_core::Choice for TyreContact {
    const ALL: &'static [Self] = &[Self::Unilateral, Self::Bilateral];
    fn name(self) -> &'static str {
        match self {
            Self::Unilateral => "unilateral",
            Self::Bilateral => "bilateral",
        }
    }
    fn about(self) -> &'static str {
        match self {
            Self::Unilateral => "the wheel can leave the road",
            Self::Bilateral => "a linear spring that can pull (the textbook model)",
        }
    }
}

mrlab_core::choice_display_from_str!(Integrator, TyreContact);

impl TyreContact {
    /// The dynamic tyre force `K2 δ + C2 δ̇` limited by the contact, and whether the wheel is
    /// off the road.
    pub fn force(self, f: f64, static_load_n: f64) -> (f64, bool) {
        match self {
            Self::Unilateral if f > static_load_n => (static_load_n, true),
            _ => (f, false),
        }
    }
}

/// How a run is set up.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RunSettings {
    /// Controller.
    pub controller: ControllerKind,
    /// Controller gains and tables.
    pub control: ControlParams,
    /// MR damper (unused by [`ControllerKind::Passive`]).
    pub damper: DamperModel,
    /// Integrator.
    pub integrator: Integrator,
    /// Initial part of the record left out of the metrics [s] (start-up transient).
    pub warmup_s: f64,
    /// Tyre contact.
    #[serde(default)]
    pub tyre: TyreContact,
}

/// One road input per wheel, sampled every `dt_s` (which is also the control interval).
#[derive(Debug, Clone, PartialEq)]
pub struct RoadInput {
    /// Sample interval [s].
    pub dt_s: f64,
    /// Heights per wheel [m].
    pub z_m: Vec<Vec<f64>>,
}

impl RoadInput {
    /// Number of samples.
    pub fn len(&self) -> usize {
        self.z_m.iter().map(Vec::len).min().unwrap_or(0)
    }

    /// True when empty.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Checks the road for a model with `wheels` tracks and returns the number of warm-up
    /// samples for `warmup_s`.
    pub(crate) fn check_with_warmup(&self, wheels: usize, warmup_s: f64) -> Result<usize> {
        self.check(wheels)?;
        let warm = (warmup_s / self.dt_s).round() as usize;
        if warm + 16 > self.len() {
            return Err(VehicleError::Settings(format!(
                "warm-up of {warmup_s} s leaves fewer than 16 of {} samples",
                self.len()
            )));
        }
        Ok(warm)
    }

    fn check(&self, wheels: usize) -> Result<()> {
        if self.z_m.len() != wheels {
            return Err(VehicleError::Settings(format!(
                "road input has {} tracks, the model needs {wheels}",
                self.z_m.len()
            )));
        }
        if !(self.dt_s > 0.0) || self.len() < 3 {
            return Err(VehicleError::Settings("road input needs dt > 0 and at least 3 samples".into()));
        }
        if self.z_m.iter().flatten().any(|v| !v.is_finite()) {
            return Err(VehicleError::Settings("road input contains non-finite heights".into()));
        }
        Ok(())
    }
}

/// Sampled responses of a quarter-car run (index k ↔ t = k dt).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct QuarterTrace {
    /// Road height z_r [m].
    pub road_m: Vec<f64>,
    /// Sprung displacement x1 [m].
    pub body_m: Vec<f64>,
    /// Unsprung displacement x2 [m].
    pub wheel_m: Vec<f64>,
    /// Sprung acceleration [m/s²].
    pub body_acc_m_s2: Vec<f64>,
    /// Unsprung acceleration [m/s²].
    pub wheel_acc_m_s2: Vec<f64>,
    /// Suspension travel x1 − x2 [m].
    pub travel_m: Vec<f64>,
    /// Dynamic tyre force K2 (x2 − z_r) + C2 (ẋ2 − ż_r) [N] (compression negative), limited to
    /// the static load when the tyre is unilateral (the wheel is then off the road).
    pub tyre_force_n: Vec<f64>,
    /// Damper force F_d [N].
    pub damper_force_n: Vec<f64>,
    /// Commanded current (after saturation) [A].
    pub current_cmd_a: Vec<f64>,
    /// Coil current [A].
    pub current_a: Vec<f64>,
}

/// Ride and handling metrics of one run (after the warm-up).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct RideMetrics {
    /// RMS sprung acceleration [m/s²].
    pub rms_acc_m_s2: f64,
    /// ISO 2631-1 Wk-weighted RMS sprung acceleration [m/s²].
    pub aw_rms_m_s2: f64,
    /// Vibration dose value of the Wk-weighted acceleration [m/s^1.75].
    pub vdv_m_s175: f64,
    /// RMS suspension travel [m].
    pub rms_travel_m: f64,
    /// RMS dynamic tyre force [N].
    pub rms_tyre_force_n: f64,
    /// RMS road holding: RMS(x2 − z_r) [m] (the thesis's "road holding").
    pub rms_road_holding_m: f64,
    /// RMS dynamic tyre load over static load.
    pub dtl_ratio: f64,
    /// Frequency of the sprung-acceleration PSD maximum below 5 Hz [Hz].
    pub acc_peak_hz: f64,
    /// Amplitude spectrum sqrt(PSD) of the sprung acceleration at that peak [m/s²/√Hz].
    pub acc_peak_amp: f64,
    /// Mean power dissipated by the damper [W] (negative: the force element feeds energy in).
    pub damper_power_w: f64,
    /// Fraction of the time the wheel is off the road (unilateral tyre).
    #[serde(default)]
    pub airborne_fraction: f64,
}

/// Result of one quarter-car run.
#[derive(Debug, Clone, PartialEq)]
pub struct QuarterRun {
    /// Sample interval [s].
    pub dt_s: f64,
    /// Traces.
    pub trace: QuarterTrace,
    /// Metrics.
    pub metrics: RideMetrics,
}

/// Welch segment length for a record of `n` samples at `fs`: the power of two nearest above
/// 10 s (≈ 0.1 Hz resolution), halved (down to 256) until the record holds at least four
/// segment lengths, i.e. at least 7 half-overlapping segments.
pub(crate) fn psd_segment(n: usize, fs: f64) -> usize {
    let want = (fs * 10.0) as usize;
    let mut seg = want.next_power_of_two();
    while seg > 256 && seg * 4 > n {
        seg /= 2;
    }
    seg.min(n.max(8))
}

/// Metrics of a sprung acceleration record plus travel, tyre force and road holding.
// one argument per recorded signal and normalisation, shared by both vehicles
#[allow(clippy::too_many_arguments)]
pub(crate) fn ride_metrics(
    acc: &[f64],
    travel: &[f64],
    tyre: &[f64],
    holding: &[f64],
    power: f64,
    static_load: f64,
    fs: f64,
    airborne: f64,
) -> RideMetrics {
    // below 250 Hz the Wk band limit cannot be realised: the weighted metrics are then NaN,
    // never silently unweighted
    let cm = match crate::comfort::weight(acc, fs, crate::comfort::Weighting::Wk) {
        Ok(aw) => crate::comfort::metrics(&aw, fs),
        Err(_) => {
            crate::comfort::ComfortMetrics { aw_rms: f64::NAN, vdv: f64::NAN, crest_factor: f64::NAN, mtvv: f64::NAN }
        }
    };
    let (f, p) = crate::signal::welch(acc, fs, psd_segment(acc.len(), fs));
    let (pk_f, pk_p) = crate::signal::peak_frequency(&f, &p, 0.3, 5.0).unwrap_or((f64::NAN, f64::NAN));
    let rms_tyre = crate::signal::rms(tyre);
    RideMetrics {
        rms_acc_m_s2: crate::signal::rms(acc),
        aw_rms_m_s2: cm.aw_rms,
        vdv_m_s175: cm.vdv,
        rms_travel_m: crate::signal::rms(travel),
        rms_tyre_force_n: rms_tyre,
        rms_road_holding_m: crate::signal::rms(holding),
        dtl_ratio: rms_tyre / static_load,
        acc_peak_hz: pk_f,
        acc_peak_amp: pk_p.sqrt(),
        damper_power_w: power,
        airborne_fraction: airborne,
    }
}

/// Simulates the quarter car over `road` (one track).
///
/// # Errors
/// A road of the wrong shape or non-finite samples, or a warm-up longer than the record.
pub fn simulate(
    car: &QuarterCar,
    road: &RoadInput,
    s: &RunSettings,
    entity: &str,
    obs: &mut dyn TraceObserver,
) -> Result<QuarterRun> {
    let warm = road.check_with_warmup(1, s.warmup_s)?;
    let n = road.len();
    let dt = road.dt_s;
    let z = &road.z_m[0];
    let passive = s.controller.is_linear();
    let c_sky = if s.controller == ControllerKind::ActiveSkyhook { s.control.c_sky } else { 0.0 };
    let d = &s.damper;
    let car = *car;
    let w = car.static_load_n();
    let tyre = s.tyre;
    let mut airborne = 0usize;
    let mut ctl = Controller::new(s.controller, s.control.clone());
    // state: x1, x2, v1, v2, i, damper states
    let ns = if passive { 0 } else { d.n_states() };
    let z0 = z[0];
    let mut y = vec![0.0; 5 + ns];
    y[0] = z0;
    y[1] = z0;
    y[4] = if matches!(s.controller, ControllerKind::PassiveHard) { d.i_max() } else { d.i_min() };
    if ns > 0 {
        d.init(0.0, &mut y[5..]);
    }
    let (i_lo, i_hi) = (d.i_min(), d.i_max());
    let tau = d.tau_s();
    let mut tr = QuarterTrace::default();
    for v in [
        &mut tr.road_m,
        &mut tr.body_m,
        &mut tr.wheel_m,
        &mut tr.body_acc_m_s2,
        &mut tr.wheel_acc_m_s2,
        &mut tr.travel_m,
        &mut tr.tyre_force_n,
        &mut tr.damper_force_n,
        &mut tr.current_cmd_a,
        &mut tr.current_a,
    ] {
        v.reserve(n);
    }
    let mut work = rk4_work(5 + ns);
    let mut power = 0.0;
    let mut icmd = y[4];
    for k in 0..n {
        // command at the start of the interval (zero-order hold)
        let m = Measurement { x_s: y[0], v_s: y[2], x_u: y[1], v_u: y[3], dt };
        if !passive {
            icmd = ctl.command(&m, d, &y[5..]).clamp(i_lo, i_hi);
        }
        let zk = z[k];
        let zdot = if k + 1 < n { (z[k + 1] - zk) / dt } else { (zk - z[k - 1]) / dt };
        // outputs at t_k
        let fd = if passive {
            car.c_s_n_s_m * (y[2] - y[3]) + c_sky * y[2]
        } else {
            d.force(y[0] - y[1], y[2] - y[3], y[4], &y[5..])
        };
        let (ft, off) = tyre.force(car.k_t_n_m * (y[1] - zk) + car.c_t_n_s_m * (y[3] - zdot), w);
        let fs_ = car.k_s_n_m * (y[0] - y[1]) + fd;
        tr.road_m.push(zk);
        tr.body_m.push(y[0]);
        tr.wheel_m.push(y[1]);
        tr.body_acc_m_s2.push(-fs_ / car.m_s_kg);
        tr.wheel_acc_m_s2.push((fs_ - ft) / car.m_u_kg);
        tr.travel_m.push(y[0] - y[1]);
        tr.tyre_force_n.push(ft);
        tr.damper_force_n.push(fd);
        tr.current_cmd_a.push(icmd);
        tr.current_a.push(y[4]);
        if k >= warm {
            power += fd * (y[2] - y[3]);
            airborne += usize::from(off);
        }
        if k + 1 == n {
            break;
        }
        let t0 = k as f64 * dt;
        let mut f = |t: f64, x: &[f64], dx: &mut [f64]| {
            let zr = zk + zdot * (t - t0);
            let (xrel, vrel) = (x[0] - x[1], x[2] - x[3]);
            let fd = if passive { car.c_s_n_s_m * vrel + c_sky * x[2] } else { d.force(xrel, vrel, x[4], &x[5..]) };
            let fs_ = car.k_s_n_m * xrel + fd;
            let ft = tyre.force(car.k_t_n_m * (x[1] - zr) + car.c_t_n_s_m * (x[3] - zdot), w).0;
            dx[0] = x[2];
            dx[1] = x[3];
            dx[2] = -fs_ / car.m_s_kg;
            dx[3] = (fs_ - ft) / car.m_u_kg;
            dx[4] = if passive { 0.0 } else { (icmd - x[4]) / tau };
            if ns > 0 {
                d.rhs(xrel, vrel, x[4], &x[5..], &mut dx[5..]);
            }
        };
        match s.integrator {
            Integrator::Rk4 => {
                let sub = if ns > 0 { d.substeps(dt, y[2] - y[3]) } else { 1 };
                let h = dt / sub as f64;
                for j in 0..sub {
                    rk4_step(&mut f, t0 + j as f64 * h, &mut y, h, &mut work);
                }
            }
            Integrator::Dopri45 { rtol, atol } => {
                dopri45(&mut f, t0, t0 + dt, &mut y, rtol, atol, dt);
            }
        }
    }
    let fs = 1.0 / dt;
    let holding: Vec<f64> = tr.wheel_m[warm..].iter().zip(&tr.road_m[warm..]).map(|(a, b)| a - b).collect();
    let metrics = ride_metrics(
        &tr.body_acc_m_s2[warm..],
        &tr.travel_m[warm..],
        &tr.tyre_force_n[warm..],
        &holding,
        power / (n - warm) as f64,
        car.static_load_n(),
        fs,
        airborne as f64 / (n - warm) as f64,
    );
    if obs.wants_traces() {
        obs.on_trace(&quarter_trace_set(entity, dt, &tr));
    }
    Ok(QuarterRun { dt_s: dt, trace: tr, metrics })
}

/// The traces of a quarter-car run as named series.
pub fn quarter_trace_set(entity: &str, dt_s: f64, tr: &QuarterTrace) -> TraceSet {
    let s = |name: &str, unit: &'static str, v: &Vec<f64>| Series { name: name.to_owned(), unit, values: v.clone() };
    TraceSet {
        entity: entity.to_owned(),
        t0_s: 0.0,
        dt_s,
        series: vec![
            s("road/height", "m", &tr.road_m),
            s("body/displacement", "m", &tr.body_m),
            s("body/acceleration", "m/s²", &tr.body_acc_m_s2),
            s("wheel/displacement", "m", &tr.wheel_m),
            s("wheel/acceleration", "m/s²", &tr.wheel_acc_m_s2),
            s("suspension/travel", "m", &tr.travel_m),
            s("tyre/force", "N", &tr.tyre_force_n),
            s("damper/force", "N", &tr.damper_force_n),
            s("damper/current_command", "A", &tr.current_cmd_a),
            s("damper/current", "A", &tr.current_a),
        ],
    }
}

/// Performance indices of eqs. 8.5-8.6: RMS sprung acceleration and RMS tyre force of a
/// semi-active run relative to the passive run (< 1: the semi-active suspension is better).
pub fn performance_indices(semi: &RideMetrics, passive: &RideMetrics) -> (f64, f64) {
    (semi.rms_acc_m_s2 / passive.rms_acc_m_s2, semi.rms_tyre_force_n / passive.rms_tyre_force_n)
}
