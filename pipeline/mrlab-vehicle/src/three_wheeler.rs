//! Six-degree-of-freedom three-wheeler (thesis eqs. 8.13-8.19, Table 8.6): body bounce U,
//! pitch β and roll α, and the hop of the front wheel (a) and the rear left (b) and rear right
//! (c) wheels.
//!
//! Corner displacements of the body (small angles, eqs. 8.13a-c):
//! `z_a = U − l3 β`, `z_b = U + l4 β + l1 α`, `z_c = U + l4 β − l2 α`.
//! With the corner force `F_j = K_j1 (z_j − U_tj) + F_dj` (spring plus damper):
//! ```text
//! Ms Ü   = −(F_a + F_b + F_c)
//! Iy β̈   = l3 F_a − l4 (F_b + F_c)          (pitch: Iy = 170 kg·m²)
//! Ix α̈   = −l1 F_b + l2 F_c                 (roll:  Ix = 182.2 kg·m²)
//! M_j Ü_tj = F_j − K_j2 (U_tj − Z_j) − C_j (U̇_tj − Ż_j)
//! ```
//! The printed thesis equations mix up the two rotations: eq. 8.15, headed "pitch", is the
//! roll balance (lateral arms l1, l2 and the roll inertia Ix) written with β̈, and eq. 8.16,
//! headed "roll", is the pitch balance (arms l3, l4 and the pitch inertia Iy) written with α̈.
//! mrlab keeps the kinematics of eq. 8.13 (β pitch, α roll) throughout. Eq. 8.19 also uses
//! U̇_tb in the rear-right tyre damping where U̇_tc is meant. C_a, C_b, C_c of Table 8.6 are the
//! tyre damping of eqs. 8.17-8.19.

use serde::{Deserialize, Serialize};

use crate::Result;
use crate::control::{Controller, ControllerKind, Measurement};
use crate::integrate::{dopri45, rk4_step, rk4_work};
use crate::quarter::{Integrator, RideMetrics, RoadInput, RunSettings, ride_metrics};
use mrlab_core::trace::{Series, TraceObserver, TraceSet};

/// Wheel names in model order.
pub const WHEELS: [&str; 3] = ["front", "rear_left", "rear_right"];

/// Three-wheeler parameters (Table 8.6).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct ThreeWheeler {
    /// Sprung mass Ms [kg].
    pub m_s_kg: f64,
    /// Pitch inertia Iy [kg·m²].
    pub i_pitch_kg_m2: f64,
    /// Roll inertia Ix [kg·m²].
    pub i_roll_kg_m2: f64,
    /// Wheel masses Ma, Mb, Mc [kg].
    pub m_u_kg: [f64; 3],
    /// Suspension springs Ka1, Kb1, Kc1 [N/m].
    pub k_s_n_m: [f64; 3],
    /// Tyre stiffness Ka2, Kb2, Kc2 [N/m].
    pub k_t_n_m: [f64; 3],
    /// Tyre damping Ca, Cb, Cc [N·s/m].
    pub c_t_n_s_m: [f64; 3],
    /// Passive suspension damping per corner [N·s/m] (not in Table 8.6; see [`Self::table_8_6`]).
    pub c_s_n_s_m: [f64; 3],
    /// Lateral distances of the rear left and rear right wheels from the CG, l1, l2 [m].
    pub l_lat_m: [f64; 2],
    /// Longitudinal distances of the front wheel and the rear axle from the CG, l3, l4 [m].
    pub l_long_m: [f64; 2],
}

impl ThreeWheeler {
    /// Table 8.6 (Gawade et al. 2005). The table gives no suspension damping for the passive
    /// vehicle; mrlab gives each corner the damping ratio of the Table 8.5 quarter car,
    /// ζ = C1 / (2 √(K1 M1)) = 0.209, at that corner's static sprung load.
    pub fn table_8_6() -> Self {
        let (l3, l4) = (1.496, 0.504);
        let ms = 492.0;
        let corner_mass: [f64; 3] = [ms * l4 / (l3 + l4), ms * l3 / (l3 + l4) / 2.0, ms * l3 / (l3 + l4) / 2.0];
        let k_s: [f64; 3] = [32700.0, 50400.0, 50400.0];
        let q = crate::quarter::QuarterCar::TABLE_8_5;
        let zeta = q.c_s_n_s_m / (2.0 * (q.k_s_n_m * q.m_s_kg).sqrt());
        let c_s = [0, 1, 2].map(|j| 2.0 * zeta * (k_s[j] * corner_mass[j]).sqrt());
        Self {
            m_s_kg: ms,
            i_pitch_kg_m2: 170.0,
            i_roll_kg_m2: 182.2,
            m_u_kg: [8.5, 9.0, 9.0],
            k_s_n_m: k_s,
            k_t_n_m: [238260.0, 250490.0, 250490.0],
            c_t_n_s_m: [557.0, 436.0, 436.0],
            c_s_n_s_m: c_s,
            l_lat_m: [0.575, 0.575],
            l_long_m: [l3, l4],
        }
    }

    /// Recomputes the passive suspension damping of every corner for damping ratio `zeta`
    /// at that corner's static sprung load (see [`Self::table_8_6`]).
    pub fn with_damping_ratio(mut self, zeta: f64) -> Self {
        let [l3, l4] = self.l_long_m;
        let ms = self.m_s_kg;
        let corner_mass = [ms * l4 / (l3 + l4), ms * l3 / (l3 + l4) / 2.0, ms * l3 / (l3 + l4) / 2.0];
        self.c_s_n_s_m = [0, 1, 2].map(|j| 2.0 * zeta * (self.k_s_n_m[j] * corner_mass[j]).sqrt());
        self
    }

    /// Wheelbase l3 + l4 [m].
    pub fn wheelbase_m(&self) -> f64 {
        self.l_long_m[0] + self.l_long_m[1]
    }

    /// Lateral positions of the wheel tracks (front on the centre line) [m].
    pub fn track_y_m(&self) -> [f64; 3] {
        [0.0, self.l_lat_m[0], -self.l_lat_m[1]]
    }

    /// Body corner displacement coefficients: `z_j = U + g[j][1] β + g[j][2] α`.
    fn geometry(&self) -> [[f64; 3]; 3] {
        let [l1, l2] = self.l_lat_m;
        let [l3, l4] = self.l_long_m;
        [[1.0, -l3, 0.0], [1.0, l4, l1], [1.0, l4, -l2]]
    }

    /// Undamped natural frequencies [Hz] of the six modes (ascending), each with the degree of
    /// freedom that dominates its kinetic energy (`bounce`, `pitch`, `roll`, `front`,
    /// `rear_left`, `rear_right`), from the generalised eigenproblem K φ = ω² M φ.
    pub fn modes(&self) -> Vec<(f64, &'static str)> {
        use nalgebra::{DMatrix, DVector};
        let g = self.geometry();
        let masses =
            [self.m_s_kg, self.i_pitch_kg_m2, self.i_roll_kg_m2, self.m_u_kg[0], self.m_u_kg[1], self.m_u_kg[2]];
        let mut k = DMatrix::<f64>::zeros(6, 6);
        for j in 0..3 {
            let mut e = DVector::<f64>::zeros(6);
            for i in 0..3 {
                e[i] = g[j][i];
            }
            e[3 + j] = -1.0;
            k += &e * e.transpose() * self.k_s_n_m[j];
            k[(3 + j, 3 + j)] += self.k_t_n_m[j];
        }
        // M^-1/2 K M^-1/2 is symmetric with the same eigenvalues ω²
        let s = DVector::from_iterator(6, masses.iter().map(|m| 1.0 / m.sqrt()));
        let a = DMatrix::from_fn(6, 6, |r, c| s[r] * k[(r, c)] * s[c]);
        let eig = a.symmetric_eigen();
        let names = ["bounce", "pitch", "roll", "front", "rear_left", "rear_right"];
        let mut out: Vec<(f64, &'static str)> = (0..6)
            .map(|m| {
                let v = eig.eigenvectors.column(m);
                let dom = (0..6).max_by(|&x, &y| v[x].abs().total_cmp(&v[y].abs())).unwrap_or(0);
                (eig.eigenvalues[m].max(0.0).sqrt() / std::f64::consts::TAU, names[dom])
            })
            .collect();
        out.sort_by(|a, b| a.0.total_cmp(&b.0));
        out
    }

    /// Static load on each tyre [N].
    pub fn static_loads_n(&self) -> [f64; 3] {
        let [l3, l4] = self.l_long_m;
        let g = 9.80665;
        let ms = self.m_s_kg;
        [
            (ms * l4 / (l3 + l4) + self.m_u_kg[0]) * g,
            (ms * l3 / (l3 + l4) / 2.0 + self.m_u_kg[1]) * g,
            (ms * l3 / (l3 + l4) / 2.0 + self.m_u_kg[2]) * g,
        ]
    }
}

/// Per-wheel metrics of a three-wheeler run.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct WheelMetrics {
    /// RMS road holding U_tj − Z_j [m].
    pub rms_road_holding_m: f64,
    /// RMS dynamic tyre force [N].
    pub rms_tyre_force_n: f64,
    /// RMS suspension travel [m].
    pub rms_travel_m: f64,
    /// RMS wheel acceleration [m/s²].
    pub rms_wheel_acc_m_s2: f64,
}

/// Body-mode metrics.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct ModeMetrics {
    /// RMS displacement [m or rad].
    pub rms_disp: f64,
    /// RMS acceleration [m/s² or rad/s²].
    pub rms_acc: f64,
    /// Frequency of the displacement PSD's largest local maximum in 0.5-5 Hz [Hz].
    pub disp_peak_hz: f64,
    /// Frequency of the acceleration PSD maximum in 0.5-5 Hz [Hz].
    pub acc_peak_hz: f64,
}

/// Metrics of a three-wheeler run.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ThreeWheelerMetrics {
    /// Bounce-acceleration ride metrics at the CG (Wk, VDV, ...; tyre and travel fields refer
    /// to the front wheel).
    pub ride: RideMetrics,
    /// Bounce, pitch, roll.
    pub modes: [ModeMetrics; 3],
    /// Front, rear left, rear right.
    pub wheels: [WheelMetrics; 3],
}

/// Result of a three-wheeler run: the trace set (always assembled; it is the run's record)
/// and the metrics.
#[derive(Debug, Clone, PartialEq)]
pub struct ThreeWheelerRun {
    /// Traces: `body/{bounce,pitch,roll}`, `body/{bounce,pitch,roll}_acceleration`,
    /// `<wheel>/{road,displacement,travel,tyre_force,damper_force,current}`.
    pub trace: TraceSet,
    /// Metrics.
    pub metrics: ThreeWheelerMetrics,
}

/// Largest local maximum of a PSD within `[lo, hi]` (a bin higher than both neighbours);
/// falls back to the band maximum.
pub fn local_peak(f: &[f64], p: &[f64], lo: f64, hi: f64) -> f64 {
    let mut best: Option<(f64, f64)> = None;
    for k in 1..f.len().saturating_sub(1) {
        if f[k] < lo || f[k] > hi {
            continue;
        }
        if p[k] > p[k - 1] && p[k] >= p[k + 1] && best.is_none_or(|b| p[k] > b.1) {
            best = Some((f[k], p[k]));
        }
    }
    best.or_else(|| crate::signal::peak_frequency(f, p, lo, hi)).map_or(f64::NAN, |b| b.0)
}

/// Simulates the three-wheeler over three road tracks (front, rear left, rear right, already
/// delayed for the wheelbase).
///
/// # Errors
/// A road of the wrong shape, or a warm-up longer than the record.
pub fn simulate(
    car: &ThreeWheeler,
    road: &RoadInput,
    s: &RunSettings,
    entity: &str,
    obs: &mut dyn TraceObserver,
) -> Result<ThreeWheelerRun> {
    let warm = road.check_with_warmup(3, s.warmup_s)?;
    let n = road.len();
    let dt = road.dt_s;
    let passive = s.controller.is_linear();
    let c_sky = if s.controller == ControllerKind::ActiveSkyhook { s.control.c_sky } else { 0.0 };
    let loads = car.static_loads_n();
    let tyre = s.tyre;
    let mut airborne = 0usize;
    let d = &s.damper;
    let ns = if passive { 0 } else { d.n_states() };
    let (i_lo, i_hi) = (d.i_min(), d.i_max());
    let tau = d.tau_s();
    let car = *car;
    let g = car.geometry();
    let mut ctl: Vec<Controller> = (0..3).map(|_| Controller::new(s.controller, s.control.clone())).collect();
    // state: U β α Ua Ub Uc | U' β' α' Ua' Ub' Uc' | ia ib ic | damper states a, b, c
    let dim = 15 + 3 * ns;
    let mut y = vec![0.0f64; dim];
    for j in 0..3 {
        y[3 + j] = road.z_m[j][0];
    }
    y[0] = (road.z_m[0][0] + 0.5 * (road.z_m[1][0] + road.z_m[2][0])) / 2.0;
    for j in 0..3 {
        y[12 + j] = if s.controller == ControllerKind::PassiveHard { i_hi } else { i_lo };
        if ns > 0 {
            d.init(0.0, &mut y[15 + j * ns..15 + (j + 1) * ns]);
        }
    }
    let names = ["bounce", "pitch", "roll"];
    let mut body: [Vec<f64>; 3] = Default::default();
    let mut body_acc: [Vec<f64>; 3] = Default::default();
    let mut w_road: [Vec<f64>; 3] = Default::default();
    let mut w_disp: [Vec<f64>; 3] = Default::default();
    let mut w_acc: [Vec<f64>; 3] = Default::default();
    let mut w_travel: [Vec<f64>; 3] = Default::default();
    let mut w_tyre: [Vec<f64>; 3] = Default::default();
    let mut w_fd: [Vec<f64>; 3] = Default::default();
    let mut w_i: [Vec<f64>; 3] = Default::default();
    let mut work = rk4_work(dim);
    let mut icmd = [y[12], y[13], y[14]];
    let mut power = 0.0;
    let corner = |x: &[f64], j: usize| -> (f64, f64) {
        let gj = g[j];
        (gj[0] * x[0] + gj[1] * x[1] + gj[2] * x[2], gj[0] * x[6] + gj[1] * x[7] + gj[2] * x[8])
    };
    let rhs =
        |x: &[f64], zr: &[f64; 3], zd: &[f64; 3], icmd: &[f64; 3], dx: &mut [f64], out: Option<&mut [[f64; 5]; 3]>| {
            let mut fj = [0.0; 3];
            let mut rec = [[0.0; 5]; 3];
            for j in 0..3 {
                let (zc, vc) = corner(x, j);
                let vrel = vc - x[9 + j];
                let xrel = zc - x[3 + j];
                let sj = 15 + j * ns;
                let fd = if passive {
                    car.c_s_n_s_m[j] * vrel + c_sky * vc
                } else {
                    d.force(xrel, vrel, x[12 + j], &x[sj..sj + ns])
                };
                if ns > 0 {
                    d.rhs(xrel, vrel, x[12 + j], &x[sj..sj + ns], &mut dx[sj..sj + ns]);
                }
                fj[j] = car.k_s_n_m[j] * (zc - x[3 + j]) + fd;
                let (ft, off) =
                    tyre.force(car.k_t_n_m[j] * (x[3 + j] - zr[j]) + car.c_t_n_s_m[j] * (x[9 + j] - zd[j]), loads[j]);
                dx[3 + j] = x[9 + j];
                dx[9 + j] = (fj[j] - ft) / car.m_u_kg[j];
                dx[12 + j] = if passive { 0.0 } else { (icmd[j] - x[12 + j]) / tau };
                rec[j] = [fd, ft, zc - x[3 + j], fd * vrel, if off { 1.0 } else { 0.0 }];
            }
            let [l1, l2] = car.l_lat_m;
            let [l3, l4] = car.l_long_m;
            dx[0] = x[6];
            dx[1] = x[7];
            dx[2] = x[8];
            dx[6] = -(fj[0] + fj[1] + fj[2]) / car.m_s_kg;
            dx[7] = (l3 * fj[0] - l4 * (fj[1] + fj[2])) / car.i_pitch_kg_m2;
            dx[8] = (-l1 * fj[1] + l2 * fj[2]) / car.i_roll_kg_m2;
            if let Some(o) = out {
                *o = rec;
            }
        };
    let mut dx = vec![0.0f64; dim];
    for k in 0..n {
        let mut zr = [0.0; 3];
        let mut zd = [0.0; 3];
        for j in 0..3 {
            let z = &road.z_m[j];
            zr[j] = z[k];
            zd[j] = if k + 1 < n { (z[k + 1] - z[k]) / dt } else { (z[k] - z[k - 1]) / dt };
        }
        if !passive {
            for j in 0..3 {
                let (zc, vc) = corner(&y, j);
                let m = Measurement { x_s: zc, v_s: vc, x_u: y[3 + j], v_u: y[9 + j], dt };
                icmd[j] = ctl[j].command(&m, d, &y[15 + j * ns..15 + (j + 1) * ns]).clamp(i_lo, i_hi);
            }
        }
        let mut rec = [[0.0; 5]; 3];
        rhs(&y, &zr, &zd, &icmd, &mut dx, Some(&mut rec));
        for m in 0..3 {
            body[m].push(y[m]);
            body_acc[m].push(dx[6 + m]);
        }
        for j in 0..3 {
            w_road[j].push(zr[j]);
            w_disp[j].push(y[3 + j]);
            w_acc[j].push(dx[9 + j]);
            w_travel[j].push(rec[j][2]);
            w_tyre[j].push(rec[j][1]);
            w_fd[j].push(rec[j][0]);
            w_i[j].push(y[12 + j]);
            if k >= warm {
                power += rec[j][3];
                if rec[j][4] > 0.0 {
                    airborne += 1;
                }
            }
        }
        if k + 1 == n {
            break;
        }
        let t0 = k as f64 * dt;
        let mut f = |t: f64, x: &[f64], out: &mut [f64]| {
            let tau = t - t0;
            let z = [zr[0] + zd[0] * tau, zr[1] + zd[1] * tau, zr[2] + zd[2] * tau];
            rhs(x, &z, &zd, &icmd, out, None);
        };
        match s.integrator {
            Integrator::Rk4 => {
                let sub = if ns > 0 {
                    (0..3).map(|j| d.substeps(dt, corner(&y, j).1 - y[9 + j])).max().unwrap_or(1)
                } else {
                    1
                };
                let h = dt / sub as f64;
                for q in 0..sub {
                    rk4_step(&mut f, t0 + q as f64 * h, &mut y, h, &mut work);
                }
            }
            Integrator::Dopri45 { rtol, atol } => {
                dopri45(&mut f, t0, t0 + dt, &mut y, rtol, atol, dt);
            }
        }
    }
    let fs = 1.0 / dt;
    let holding: Vec<Vec<f64>> =
        (0..3).map(|j| w_disp[j][warm..].iter().zip(&w_road[j][warm..]).map(|(a, b)| a - b).collect()).collect();
    let ride = ride_metrics(
        &body_acc[0][warm..],
        &w_travel[0][warm..],
        &w_tyre[0][warm..],
        &holding[0],
        power / (n - warm) as f64,
        loads[0],
        fs,
        airborne as f64 / (3 * (n - warm)) as f64,
    );
    let seg = crate::quarter::psd_segment(n - warm, fs);
    let modes = [0, 1, 2].map(|m| {
        let (f, pd) = crate::signal::welch(&body[m][warm..], fs, seg);
        let (_, pa) = crate::signal::welch(&body_acc[m][warm..], fs, seg);
        ModeMetrics {
            rms_disp: crate::signal::rms(&crate::signal::detrend(&body[m][warm..])),
            rms_acc: crate::signal::rms(&body_acc[m][warm..]),
            disp_peak_hz: local_peak(&f, &pd, 0.5, 5.0),
            acc_peak_hz: crate::signal::peak_frequency(&f, &pa, 0.5, 5.0).map_or(f64::NAN, |p| p.0),
        }
    });
    let wheels = [0, 1, 2].map(|j| WheelMetrics {
        rms_road_holding_m: crate::signal::rms(&holding[j]),
        rms_tyre_force_n: crate::signal::rms(&w_tyre[j][warm..]),
        rms_travel_m: crate::signal::rms(&w_travel[j][warm..]),
        rms_wheel_acc_m_s2: crate::signal::rms(&w_acc[j][warm..]),
    });
    let mut series = Vec::new();
    let units_d = ["m", "rad", "rad"];
    let units_a = ["m/s²", "rad/s²", "rad/s²"];
    let [b0, b1, b2] = body;
    let [a0, a1, a2] = body_acc;
    for (m, (v, a)) in [(b0, a0), (b1, a1), (b2, a2)].into_iter().enumerate() {
        series.push(Series { name: format!("body/{}", names[m]), unit: units_d[m], values: v });
        series.push(Series { name: format!("body/{}_acceleration", names[m]), unit: units_a[m], values: a });
    }
    let cols = [
        (w_road, "road/height", "m"),
        (w_disp, "wheel/displacement", "m"),
        (w_acc, "wheel/acceleration", "m/s²"),
        (w_travel, "suspension/travel", "m"),
        (w_tyre, "tyre/force", "N"),
        (w_fd, "damper/force", "N"),
        (w_i, "damper/current", "A"),
    ];
    for (vals, name, unit) in cols {
        for (j, v) in vals.into_iter().enumerate() {
            series.push(Series { name: format!("{}/{name}", WHEELS[j]), unit, values: v });
        }
    }
    let trace = TraceSet { entity: entity.to_owned(), t0_s: 0.0, dt_s: dt, series };
    if obs.wants_traces() {
        obs.on_trace(&trace);
    }
    Ok(ThreeWheelerRun { trace, metrics: ThreeWheelerMetrics { ride, modes, wheels } })
}
