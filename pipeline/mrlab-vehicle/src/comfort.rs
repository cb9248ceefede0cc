//! ISO 2631-1 frequency weightings and whole-body vibration metrics.
//!
//! Each weighting is the product of analog sections (ISO 2631-1:1997, Annex A):
//! band limiting `H_h = s²/(s² + ω1 s/Q1 + ω1²)` and `H_l = ω2²/(s² + ω2 s/Q2 + ω2²)`
//! (Q1 = Q2 = 1/√2), the acceleration-velocity transition `H_t = (1 + s/ω3)/(1 + s/(Q4 ω4) + s²/ω4²)`
//! and the upward step `H_s = (s² + ω5 s/Q5 + ω5²)/(s² + ω6 s/Q6 + ω6²)`. Each section is realised
//! digitally by the bilinear transform, pre-warped at its own corner frequency, for any sample
//! rate.

use serde::{Deserialize, Serialize};

use crate::{Result, VehicleError};

/// A frequency weighting.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Weighting {
    /// Vertical whole-body vibration (seated, z).
    Wk,
    /// Horizontal whole-body vibration (x, y).
    Wd,
    /// Motion sickness (vertical, 0.1-0.5 Hz).
    Wf,
}

impl mrlab_core::Choice for Weighting {
    const ALL: &'static [Self] = &[Self::Wk, Self::Wd, Self::Wf];
    fn name(self) -> &'static str {
        match self {
            Self::Wk => "wk",
            Self::Wd => "wd",
            Self::Wf => "wf",
        }
    }
    fn about(self) -> &'static str {
        match self {
            Self::Wk => "vertical whole-body vibration",
            Self::Wd => "horizontal whole-body vibration",
            Self::Wf => "motion sickness",
        }
    }
}

mrlab_core::choice_display_from_str!(Weighting);

impl Weighting {
    /// Parses `wk`, `wd`, `wf`.
    ///
    /// # Errors
    /// Any other name.
    pub fn parse(s: &str) -> Result<Self> {
        <Self as mrlab_core::Choice>::from_name(s)
            .ok_or_else(|| VehicleError::Settings(format!("weighting '{s}': expected wk, wd or wf")))
    }

    /// (f1, f2, f3, f4, Q4, upward step (f5, Q5, f6, Q6)) [Hz] from ISO 2631-1 Table A.2.
    fn params(self) -> (f64, f64, Option<f64>, f64, f64, Option<(f64, f64, f64, f64)>) {
        match self {
            Self::Wk => (0.4, 100.0, Some(12.5), 12.5, 0.63, Some((2.37, 0.91, 3.35, 0.91))),
            Self::Wd => (0.4, 100.0, Some(2.0), 2.0, 0.63, None),
            Self::Wf => (0.08, 0.63, None, 0.25, 0.86, Some((0.0625, 0.80, 0.1, 0.80))),
        }
    }

    /// Analog second-order sections `(b2, b1, b0, a2, a1, a0, corner ω)` in s.
    fn sections(self) -> Vec<[f64; 7]> {
        let (f1, f2, f3, f4, q4, step) = self.params();
        let w = |f: f64| std::f64::consts::TAU * f;
        let q = std::f64::consts::FRAC_1_SQRT_2;
        let (w1, w2, w4) = (w(f1), w(f2), w(f4));
        let mut s = vec![[1.0, 0.0, 0.0, 1.0, w1 / q, w1 * w1, w1], [0.0, 0.0, w2 * w2, 1.0, w2 / q, w2 * w2, w2]];
        // H_t multiplied through by ω4²
        match f3 {
            Some(f3) => s.push([0.0, w4 * w4 / w(f3), w4 * w4, 1.0, w4 / q4, w4 * w4, w4]),
            None => s.push([0.0, 0.0, w4 * w4, 1.0, w4 / q4, w4 * w4, w4]),
        }
        if let Some((f5, q5, f6, q6)) = step {
            let (w5, w6) = (w(f5), w(f6));
            s.push([1.0, w5 / q5, w5 * w5, 1.0, w6 / q6, w6 * w6, w6]);
        }
        s
    }

    /// |H(j 2π f)| of the analog weighting.
    pub fn magnitude(self, f: f64) -> f64 {
        let w = std::f64::consts::TAU * f;
        self.sections()
            .iter()
            .map(|c| {
                let num = ((c[2] - c[0] * w * w).powi(2) + (c[1] * w).powi(2)).sqrt();
                let den = ((c[5] - c[3] * w * w).powi(2) + (c[4] * w).powi(2)).sqrt();
                num / den
            })
            .product()
    }
}

/// A digital biquad (direct form II transposed).
#[derive(Debug, Clone, Copy, PartialEq)]
struct Biquad {
    b: [f64; 3],
    a: [f64; 2],
    z: [f64; 2],
}

impl Biquad {
    fn bilinear(c: &[f64; 7], fs: f64) -> Self {
        // pre-warp at the section's corner: s = K (1 - z⁻¹)/(1 + z⁻¹), K = ω / tan(ω / 2fs)
        let wc = c[6];
        let k = if wc / (2.0 * fs) < 1.5 { wc / (wc / (2.0 * fs)).tan() } else { 2.0 * fs };
        let (b2, b1, b0, a2, a1, a0) = (c[0], c[1], c[2], c[3], c[4], c[5]);
        let k2 = k * k;
        let d0 = a2 * k2 + a1 * k + a0;
        let nb = [(b2 * k2 + b1 * k + b0) / d0, (2.0 * b0 - 2.0 * b2 * k2) / d0, (b2 * k2 - b1 * k + b0) / d0];
        let na = [(2.0 * a0 - 2.0 * a2 * k2) / d0, (a2 * k2 - a1 * k + a0) / d0];
        Self { b: nb, a: na, z: [0.0; 2] }
    }

    fn step(&mut self, x: f64) -> f64 {
        let y = self.b[0] * x + self.z[0];
        self.z[0] = self.b[1] * x - self.a[0] * y + self.z[1];
        self.z[1] = self.b[2] * x - self.a[1] * y;
        y
    }
}

/// Applies a weighting to an acceleration record sampled at `fs` [Hz].
///
/// # Errors
/// A sample rate below 2.5 x the upper band-limiting corner (250 Hz for Wk and Wd, 1.6 Hz for
/// Wf) is refused: the band limit could not be realised.
pub fn weight(a: &[f64], fs: f64, w: Weighting) -> Result<Vec<f64>> {
    let (_, f2, ..) = w.params();
    if fs < 2.5 * f2 {
        return Err(VehicleError::Settings(format!(
            "sample rate {fs} Hz is too low for {w:?} (needs at least {} Hz for its {f2} Hz band limit)",
            2.5 * f2
        )));
    }
    let mut secs: Vec<Biquad> = w.sections().iter().map(|c| Biquad::bilinear(c, fs)).collect();
    Ok(a.iter().map(|&x| secs.iter_mut().fold(x, |v, s| s.step(v))).collect())
}

/// ISO 2631-1 metrics of a weighted acceleration.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct ComfortMetrics {
    /// Weighted RMS a_w [m/s²].
    pub aw_rms: f64,
    /// Vibration dose value (∫a_w⁴ dt)^(1/4) [m/s^1.75].
    pub vdv: f64,
    /// Crest factor max|a_w| / a_w.
    pub crest_factor: f64,
    /// Maximum transient vibration value: max of the 1 s running RMS [m/s²].
    pub mtvv: f64,
}

/// Metrics of a weighted record (`aw` from [`weight`]) sampled at `fs`.
pub fn metrics(aw: &[f64], fs: f64) -> ComfortMetrics {
    let n = aw.len().max(1) as f64;
    let rms = (aw.iter().map(|v| v * v).sum::<f64>() / n).sqrt();
    let vdv = (aw.iter().map(|v| v.powi(4)).sum::<f64>() / fs).powf(0.25);
    let peak = aw.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    // running RMS with a 1 s rectangular window
    let w = (fs.round() as usize).max(1).min(aw.len().max(1));
    let mut acc = 0.0;
    let mut mtvv: f64 = 0.0;
    for i in 0..aw.len() {
        acc += aw[i] * aw[i];
        if i >= w {
            acc -= aw[i - w] * aw[i - w];
        }
        if i + 1 >= w {
            mtvv = mtvv.max((acc.max(0.0) / w as f64).sqrt());
        }
    }
    ComfortMetrics { aw_rms: rms, vdv, crest_factor: if rms > 0.0 { peak / rms } else { f64::NAN }, mtvv }
}

/// An acceleration record read from CSV.
#[derive(Debug, Clone, PartialEq)]
pub struct AccelerationRecord {
    /// Column name (unit removed).
    pub name: String,
    /// Sample interval [s].
    pub dt_s: f64,
    /// Samples [m/s²].
    pub values: Vec<f64>,
    /// Units assumed for header cells without one (`time` → `s`, the column → `m/s²`).
    pub assumed_units: Vec<String>,
}

/// Reads an acceleration record: a header row, the first column time (unit `s` or `ms` in
/// brackets; seconds when absent), and the column `column` (default: the second) in `m/s²`
/// (default) or `g`. Samples must be uniformly spaced in time.
///
/// # Errors
/// Unreadable file, unknown column, a unit of the wrong kind, a row with the wrong number of
/// cells, a non-numeric or non-finite cell, fewer than 8 rows, or non-uniform / non-increasing
/// time (each named by line and column).
pub fn read_acceleration_csv(path: &std::path::Path, column: Option<&str>) -> Result<AccelerationRecord> {
    let mut t = crate::csvin::read(path, &|c| if c == 0 { "s" } else { "m/s²" }, "time (s),acceleration (m/s²)", 8)?;
    let idx = match column {
        Some(c) => t
            .names
            .iter()
            .position(|n| n == c)
            .ok_or_else(|| t.err_at(t.header_line, format!("no column '{c}' (columns: {})", t.names.join(", "))))?,
        None => 1,
    };
    t.require_unit(0, "s", "a time unit (s, ms)")?;
    t.require_unit(idx, "m/s²", "an acceleration unit (m/s², g)")?;
    let dt_s = t.uniform_step(0, 1e-3)?;
    let assumed_units = t
        .assumed
        .iter()
        .filter(|(n, _)| *n == t.names[0] || *n == t.names[idx])
        .map(|(n, u)| format!("{n}: {u}"))
        .collect();
    Ok(AccelerationRecord { name: t.names[idx].clone(), dt_s, values: std::mem::take(&mut t.cols[idx]), assumed_units })
}
