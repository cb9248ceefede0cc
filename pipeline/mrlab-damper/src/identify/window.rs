//! Which samples of a record an identification simulates and compares, decimation, and the
//! simulation input of a window.

use std::ops::Range;

use crate::analysis::TestAnalysis;
use crate::integrate::SimInput;
use crate::model::DataScales;
use crate::{Command, RigRecord};

/// A record with the samples to simulate and to compare.
#[derive(Debug, Clone, PartialEq)]
pub struct Window {
    /// Samples simulated (warm-up and fit).
    pub sim: Range<usize>,
    /// Samples compared (inside `sim`).
    pub fit: Range<usize>,
}

/// The fit window of a record: up to `max_cycles` consecutive steady cycles of its analysis,
/// simulated from `warmup_cycles` earlier; for records without an analysis (random excitation),
/// everything after the first 5 %.
pub fn window(rec: &RigRecord, analysis: Option<&TestAnalysis>, max_cycles: usize, warmup_cycles: usize) -> Window {
    let n = rec.len();
    let Some(a) = analysis.filter(|a| !a.cycle_bounds.is_empty()) else {
        let start = n / 20;
        return Window { sim: 0..n, fit: start..n };
    };
    let b = &a.cycle_bounds;
    let mut last = 0;
    while last + 1 < b.len() && last + 1 < max_cycles.max(1) && (b[last + 1].0 - b[last].1).abs() < 1.0 {
        last += 1;
    }
    let fit_start = b[0].0.ceil() as usize;
    let fit_end = ((b[last].1.floor() as usize) + 1).min(n);
    let period = (b[0].1 - b[0].0).max(1.0);
    let sim_start = (b[0].0 - warmup_cycles as f64 * period).floor().max(0.0) as usize;
    Window { sim: sim_start..fit_end, fit: fit_start..fit_end }
}

/// One record prepared for a fit (decimated when its cycles are long).
#[derive(Debug, Clone)]
pub struct FitRecord<'a> {
    /// The record.
    pub rec: std::borrow::Cow<'a, RigRecord>,
    /// Its window.
    pub window: Window,
}

/// Windows of `recs`, each record decimated to about `samples_per_cycle` (0: full rate).
pub fn prepare<'a>(
    recs: &[(&'a RigRecord, Option<&TestAnalysis>)],
    max_cycles: usize,
    warmup_cycles: usize,
    samples_per_cycle: usize,
) -> Vec<FitRecord<'a>> {
    recs.iter()
        .map(|(r, a)| {
            let w = window(r, *a, max_cycles, warmup_cycles);
            let period = a.and_then(|a| a.cycle_bounds.first()).map(|b| b.1 - b.0);
            let k = match (period, samples_per_cycle) {
                (Some(p), spc) if spc > 0 => ((p / spc as f64).floor() as usize).max(1),
                _ => 1,
            };
            if k == 1 {
                FitRecord { rec: std::borrow::Cow::Borrowed(*r), window: w }
            } else {
                let d = r.decimate(k);
                let n = d.len();
                let sc = |i: usize| i.div_ceil(k).min(n);
                FitRecord {
                    rec: std::borrow::Cow::Owned(d),
                    window: Window { sim: sc(w.sim.start)..sc(w.sim.end), fit: sc(w.fit.start)..sc(w.fit.end) },
                }
            }
        })
        .collect()
}

/// Characteristic magnitudes over the fit windows.
pub fn data_scales(recs: &[FitRecord<'_>]) -> DataScales {
    let (mut f, mut v, mut x) = (0.0f64, 0.0f64, 0.0f64);
    for r in recs {
        let w = r.window.fit.clone();
        let mean_x = r.rec.x_m[w.clone()].iter().sum::<f64>() / w.len().max(1) as f64;
        for i in w {
            f = f.max(r.rec.f_n[i].abs());
            v = v.max(r.rec.v_m_s[i].abs());
            x = x.max((r.rec.x_m[i] - mean_x).abs());
        }
    }
    DataScales { force_n: f.max(1e-9), velocity_m_s: v.max(1e-12), displacement_m: x.max(1e-12) }
}

/// The filtered command of a record (`η = None`: as recorded).
pub(super) fn command_series(rec: &RigRecord, eta: Option<f64>, range: Range<usize>) -> Vec<f64> {
    match &rec.command {
        Command::Constant { value, .. } => vec![*value],
        Command::Series { values, .. } => {
            let v = &values[range];
            match eta {
                None => v.to_vec(),
                Some(eta) => {
                    // exact response of du/dt = -eta (u - c) to a command held over each step,
                    // starting settled at the first value
                    let g = (-eta * rec.dt_s).exp();
                    let mut u = v.first().copied().unwrap_or(0.0);
                    v.iter()
                        .map(|c| {
                            let out = u;
                            u = c + (u - c) * g;
                            out
                        })
                        .collect()
                }
            }
        }
    }
}

/// The simulation input of the samples `sim` of a record.
pub(super) fn sim_input<'a>(rec: &'a RigRecord, sim: Range<usize>, u: &'a [f64]) -> SimInput<'a> {
    SimInput { dt: rec.dt_s, x: &rec.x_m[sim.clone()], v: &rec.v_m_s[sim.clone()], a: &rec.a_m_s2[sim], u }
}
