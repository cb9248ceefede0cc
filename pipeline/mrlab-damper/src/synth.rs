//! Reconstructed rig records: the thesis's damper (chapter 5) as a Bouc-Wen model calibrated to
//! the printed chapter-5 numbers, driven like its cam rig, with rig-like noise.
//!
//! The thesis prints four independent numbers about its rig tests (section 5.4, at ±10 mm):
//! the peak force at 2 Hz for 0.1 A (92.6 N) and 0.4 A (161.2 N), the 2 Hz / 1 Hz peak-force
//! ratio at 0.4 A (1.5) and the 0.4 A / 0.1 A energy ratio at 2 Hz (1.5). The model is
//! `F = c(I) v + α(I) z` with `α(I) = α₀ + α₁ I`, `c(I) = c₀ + c₁ I` and a fixed Bouc-Wen shape
//! (yield displacement 0.5 mm, `r = 0.5`, `n = 2`); its four coefficients are calibrated by
//! least squares on the four numbers, either constrained to a physical damper (yield force and
//! viscous coefficient non-decreasing in current, all non-negative) or unconstrained.

use rand::SeedableRng as _;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution as _, StandardNormal};
use serde::{Deserialize, Serialize};

use crate::integrate::{ParamMap, Scheme, SimInput, forces};
use crate::metrics::work_j;
use crate::model::{Layout, ModelKind};
use crate::{DamperError, Result};
use mrlab_fit::{LmSettings, Problem, levenberg_marquardt};

/// The printed numbers the calibration matches.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct ThesisTargets {
    /// Peak force at 2 Hz, 0.1 A [N].
    pub peak_2hz_01a_n: f64,
    /// Peak force at 2 Hz, 0.4 A [N].
    pub peak_2hz_04a_n: f64,
    /// Peak-force ratio 2 Hz over 1 Hz at 0.4 A.
    pub ratio_freq: f64,
    /// Energy ratio 0.4 A over 0.1 A at 2 Hz.
    pub energy_ratio: f64,
    /// Displacement amplitude of the tests [m] ("±10 mm stroke").
    pub amplitude_m: f64,
}

impl ThesisTargets {
    /// Section 5.4 of the thesis.
    pub fn section_5_4() -> Self {
        Self { peak_2hz_01a_n: 92.6, peak_2hz_04a_n: 161.2, ratio_freq: 1.5, energy_ratio: 1.5, amplitude_m: 0.010 }
    }
}

/// Bouc-Wen shape of the reconstruction: `A` (inverse yield displacement) [1/m], `r`, `n`.
pub const SHAPE: (f64, f64, f64) = (2000.0, 0.5, 2.0);

/// A calibrated reconstruction.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Calibration {
    /// Constrained to a physical damper.
    pub constrained: bool,
    /// `α₀, α₁` [N, N/A].
    pub alpha: (f64, f64),
    /// `c₀, c₁` [N·s/m, N·s/(m·A)].
    pub c: (f64, f64),
    /// The targets.
    pub targets: ThesisTargets,
    /// What the model gives for each target, in [`ThesisTargets`] order
    /// (peak 0.1 A, peak 0.4 A, frequency ratio, energy ratio).
    pub achieved: [f64; 4],
}

impl Calibration {
    /// Yield force at current `i` [N].
    pub fn alpha_at(&self, i: f64) -> f64 {
        self.alpha.0 + self.alpha.1 * i
    }
    /// Viscous coefficient at current `i` [N·s/m].
    pub fn c_at(&self, i: f64) -> f64 {
        self.c.0 + self.c.1 * i
    }
    /// Relative misses of the four targets.
    pub fn misses(&self) -> [f64; 4] {
        let t = [
            self.targets.peak_2hz_01a_n,
            self.targets.peak_2hz_04a_n,
            self.targets.ratio_freq,
            self.targets.energy_ratio,
        ];
        [0, 1, 2, 3].map(|k| self.achieved[k] / t[k] - 1.0)
    }
}

/// Noise-free steady response of the reconstruction: peak |F| and energy per cycle at
/// frequency `f_hz` and current `i`.
pub fn steady_response(alpha: f64, c: f64, f_hz: f64, amplitude_m: f64) -> (f64, f64) {
    let fs = 2000.0;
    let cycles = 4usize;
    let w = 2.0 * std::f64::consts::PI * f_hz;
    let n = (cycles as f64 * fs / f_hz).round() as usize;
    let dt = 1.0 / fs;
    let x: Vec<f64> = (0..=n).map(|k| amplitude_m * (w * k as f64 * dt).sin()).collect();
    let v: Vec<f64> = (0..=n).map(|k| amplitude_m * w * (w * k as f64 * dt).cos()).collect();
    let a = vec![0.0; n + 1];
    let f = bw_force(alpha, c, &x, &v, &a, dt);
    let start = (2.0 * fs / f_hz).round() as usize;
    let peak = f[start..].iter().fold(0.0f64, |m, q| m.max(q.abs()));
    let e = work_j(&f[start..], &x[start..]) / (cycles - 2) as f64;
    (peak, e)
}

fn bw_force(alpha: f64, c: f64, x: &[f64], v: &[f64], a: &[f64], dt: f64) -> Vec<f64> {
    let layout = Layout::per_test(ModelKind::BoucWen);
    let theta = [c, 0.0, alpha, SHAPE.0, SHAPE.1, SHAPE.2, 0.0];
    let model = ModelKind::BoucWen.dynamics();
    let ranges = vec![(f64::NEG_INFINITY, f64::INFINITY); model.params().len()];
    let pm = ParamMap { layout: &layout, theta: &theta, ranges: &ranges };
    let inp = SimInput { dt, x, v, a, u: &[0.0] };
    forces(model.as_ref(), &pm, &inp, Scheme::Rk4 { substeps: 4 }).0
}

fn achieved(p: &[f64], t: &ThesisTargets) -> [f64; 4] {
    let (p1, e1) = steady_response(p[0] + 0.1 * p[1], p[2] + 0.1 * p[3], 2.0, t.amplitude_m);
    let (p4, e4) = steady_response(p[0] + 0.4 * p[1], p[2] + 0.4 * p[3], 2.0, t.amplitude_m);
    let (p4_1hz, _) = steady_response(p[0] + 0.4 * p[1], p[2] + 0.4 * p[3], 1.0, t.amplitude_m);
    [p1, p4, p4 / p4_1hz, e4 / e1]
}

struct CalProblem {
    t: ThesisTargets,
}

impl Problem for CalProblem {
    fn n_params(&self) -> usize {
        4
    }
    fn n_residuals(&self) -> usize {
        // the four targets, and one zero residual: the fitter needs more residuals than parameters
        5
    }
    fn residuals(&self, p: &[f64], r: &mut [f64]) {
        let a = achieved(p, &self.t);
        let t = [self.t.peak_2hz_01a_n, self.t.peak_2hz_04a_n, self.t.ratio_freq, self.t.energy_ratio];
        for k in 0..4 {
            r[k] = a[k] / t[k] - 1.0;
        }
        r[4] = 0.0;
    }
}

/// Calibrates the reconstruction to `t`. `constrained`: `α₀, α₁, c₀, c₁ ≥ 0` (a physical damper
/// whose yield force and viscosity do not fall as the current rises).
///
/// # Errors
/// Fitter failure.
pub fn calibrate(t: ThesisTargets, constrained: bool) -> Result<Calibration> {
    let prob = CalProblem { t };
    let lo =
        if constrained { vec![0.0; 4] } else { vec![f64::NEG_INFINITY, f64::NEG_INFINITY, 0.0, f64::NEG_INFINITY] };
    let mut s = LmSettings::new(4).with_bounds(lo, vec![f64::INFINITY; 4]);
    s.max_iter = 300;
    s.ftol = 1e-14;
    s.xtol = 1e-14;
    let rep = levenberg_marquardt(&prob, &[60.0, 10.0, 200.0, 1500.0], &s, &mut ()).map_err(DamperError::from)?;
    let p = rep.params;
    Ok(Calibration { constrained, alpha: (p[0], p[1]), c: (p[2], p[3]), targets: t, achieved: achieved(&p, &t) })
}

/// Settings of a reconstructed record.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct RigNoise {
    /// Sample rate [Hz].
    pub sample_rate_hz: f64,
    /// Steady cycles after the first one.
    pub cycles: usize,
    /// Load-cell noise (standard deviation) [N].
    pub force_sd_n: f64,
    /// LVDT noise (standard deviation) [m].
    pub displacement_sd_m: f64,
    /// Seed.
    pub seed: u64,
}

impl Default for RigNoise {
    fn default() -> Self {
        Self { sample_rate_hz: 1000.0, cycles: 8, force_sd_n: 0.8, displacement_sd_m: 1e-5, seed: 5 }
    }
}

/// A reconstructed record: time [s], displacement [m] and force [N] (the rig measures no
/// velocity).
#[derive(Debug, Clone, PartialEq)]
pub struct SynthRecord {
    /// Frequency [Hz].
    pub frequency_hz: f64,
    /// Current [A].
    pub current_a: f64,
    /// Time [s].
    pub t_s: Vec<f64>,
    /// Displacement [m].
    pub x_m: Vec<f64>,
    /// Force [N].
    pub f_n: Vec<f64>,
}

/// Generates one record: the cam drives `x = −X cos(ω t)`, starting at rest at the bottom of
/// the stroke (the damper's states start at rest, so the first cycle is a start-up transient),
/// `cycles` more cycles follow; noise is
/// Gaussian, seeded per record from `noise.seed`, the frequency and the current.
pub fn record(cal: &Calibration, f_hz: f64, i_a: f64, noise: &RigNoise) -> SynthRecord {
    let fs = noise.sample_rate_hz;
    let dt = 1.0 / fs;
    let w = 2.0 * std::f64::consts::PI * f_hz;
    let xa = cal.targets.amplitude_m;
    let n = ((noise.cycles + 1) as f64 * fs / f_hz).round() as usize + 1;
    let t: Vec<f64> = (0..n).map(|k| k as f64 * dt).collect();
    // the cam starts at the bottom of its stroke, at rest: x = -X cos(ωt)
    let x: Vec<f64> = t.iter().map(|t| -xa * (w * t).cos()).collect();
    let v: Vec<f64> = t.iter().map(|t| xa * w * (w * t).sin()).collect();
    let a = vec![0.0; n];
    let f = bw_force(cal.alpha_at(i_a), cal.c_at(i_a), &x, &v, &a, dt);
    let seed = noise.seed ^ (((f_hz * 1000.0).round() as u64) << 16) ^ (((i_a * 1000.0).round() as u64) << 32);
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let (sx, sf) = (noise.displacement_sd_m.max(0.0), noise.force_sd_n.max(0.0));
    let x_noisy: Vec<f64> = x.iter().map(|v| v + sx * gauss(&mut rng)).collect();
    let f_noisy: Vec<f64> = f.iter().map(|v| v + sf * gauss(&mut rng)).collect();
    SynthRecord { frequency_hz: f_hz, current_a: i_a, t_s: t, x_m: x_noisy, f_n: f_noisy }
}

fn gauss(rng: &mut ChaCha8Rng) -> f64 {
    StandardNormal.sample(rng)
}

/// Frequencies of the thesis's rig tests [Hz] (section 5.3).
pub const RIG_FREQUENCIES_HZ: [f64; 3] = [1.0, 1.5, 2.0];
/// Currents of the thesis's rig tests [A] (section 5.3: 0.1-0.4 A).
pub const RIG_CURRENTS_A: [f64; 4] = [0.1, 0.2, 0.3, 0.4];

/// `10mm1x5Hz0x2A`: the rig naming the ingest reads conditions from (`x` = decimal point).
pub fn rig_file_stem(amplitude_m: f64, f_hz: f64, i_a: f64) -> String {
    let num = |v: f64| {
        let s = format!("{}", (v * 1e6).round() / 1e6);
        s.replace('.', "x")
    };
    format!("thesis_{}mm{}Hz{}A", num(amplitude_m * 1e3), num(f_hz), num(i_a))
}

/// Reconstructed rig records of the thesis's chapter-5 tests (`mrlab synth rig`): one CSV per
/// frequency and current, `time (s), displacement (mm), force (N), current (A)`, with comment
/// lines stating that the file is reconstructed, from what, and with which noise and seed.
pub fn rig_exports(cal: &Calibration, noise: &RigNoise) -> Vec<(String, Vec<u8>)> {
    use std::fmt::Write as _;
    let mut out = Vec::new();
    for &f in &RIG_FREQUENCIES_HZ {
        for &i in &RIG_CURRENTS_A {
            let r = record(cal, f, i, noise);
            let mut s = String::with_capacity(r.t_s.len() * 40 + 1024);
            let _ = writeln!(
                s,
                "# RECONSTRUCTED rig record (not measured): thesis chapter 5 damper, {f} Hz, {i} A, +-{} mm",
                cal.targets.amplitude_m * 1e3
            );
            let _ = writeln!(
                s,
                "# generated by `mrlab synth rig` from a Bouc-Wen model calibrated to the printed section 5.4 numbers \
                    ({}).",
                if cal.constrained { "physically constrained calibration" } else { "unconstrained calibration" }
            );
            let _ = writeln!(
                s,
                "# model: F = c(I) v + alpha(I) z, alpha(I) = {:.4} + {:.4} I N, c(I) = {:.3} + {:.3} I N s/m, \
                    Bouc-Wen A = {} 1/m, r = {}, n = {}",
                cal.alpha.0, cal.alpha.1, cal.c.0, cal.c.1, SHAPE.0, SHAPE.1, SHAPE.2
            );
            let _ = writeln!(
                s,
                "# rig: {} Hz sampling, noise sd {} N (load cell) and {} mm (LVDT), seed {}; the first cycle starts \
                    from rest",
                noise.sample_rate_hz,
                noise.force_sd_n,
                noise.displacement_sd_m * 1e3,
                noise.seed
            );
            s.push_str("time (s),displacement (mm),force (N),current (A)\n");
            for k in 0..r.t_s.len() {
                let _ = writeln!(s, "{:.4},{:.5},{:.3},{}", r.t_s[k], r.x_m[k] * 1e3, r.f_n[k], i);
            }
            out.push((format!("{}.csv", rig_file_stem(cal.targets.amplitude_m, f, i)), s.into_bytes()));
        }
    }
    out
}
