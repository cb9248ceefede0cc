//! Synthetic records with known answers.

use mrlab_damper::integrate::{ParamMap, Scheme, SimInput, forces};
use mrlab_damper::model::{Layout, ModelKind};
use mrlab_damper::{Command, CommandKind, RawRig, RigRecord};

/// `x = X sin(ω t)` sampled at `fs` for `cycles` cycles, with exact velocity and acceleration.
pub fn sine(xa: f64, f_hz: f64, fs: f64, cycles: f64) -> (Vec<f64>, Vec<f64>, Vec<f64>, Vec<f64>) {
    let w = 2.0 * std::f64::consts::PI * f_hz;
    let n = (cycles * fs / f_hz).round() as usize + 1;
    let t: Vec<f64> = (0..n).map(|k| k as f64 / fs).collect();
    let x = t.iter().map(|t| xa * (w * t).sin()).collect();
    let v = t.iter().map(|t| xa * w * (w * t).cos()).collect();
    let a = t.iter().map(|t| -xa * w * w * (w * t).sin()).collect();
    (t, x, v, a)
}

/// A validated record from columns (velocity given).
pub fn record(id: &str, t: Vec<f64>, x: Vec<f64>, v: Option<Vec<f64>>, f: Vec<f64>, current: f64) -> RigRecord {
    RigRecord::new(RawRig {
        id: id.into(),
        source: format!("synthetic {id}"),
        t_s: Some(t),
        x_m: Some(x),
        v_m_s: v,
        f_n: Some(f),
        command: Some(Command::Constant { value: current, kind: CommandKind::Current }),
        ..RawRig::default()
    })
    .expect("valid synthetic record")
}

/// The force of a model with parameters `theta` (per-test layout) on a sine.
pub fn model_force(
    model: ModelKind,
    theta: &[f64],
    x: &[f64],
    v: &[f64],
    a: &[f64],
    dt: f64,
    scheme: Scheme,
) -> Vec<f64> {
    let layout = Layout::per_test(model);
    let ranges = vec![(f64::NEG_INFINITY, f64::INFINITY); layout.n_params];
    let pm = ParamMap { layout: &layout, theta, ranges: &ranges };
    let dynamics = model.dynamics();
    forces(dynamics.as_ref(), &pm, &SimInput { dt, x, v, a, u: &[0.5] }, scheme).0
}

/// Adds Gaussian-like deterministic noise of standard deviation `sd` to `f`: a sum of 12 uniform
/// draws of a fixed LCG started at `seed` (reproducible without an RNG dependency).
pub fn noisy(f: &[f64], sd: f64, seed: u64) -> Vec<f64> {
    let mut s = seed;
    f.iter()
        .map(|v| {
            let mut acc = 0.0;
            for _ in 0..12 {
                s = s.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
                acc += (s >> 11) as f64 / (1u64 << 53) as f64;
            }
            v + sd * (acc - 6.0)
        })
        .collect()
}
