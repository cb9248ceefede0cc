//! Rig-record analysis (thesis section 5.2.1): excitation, cycles, and per-cycle metrics.
//!
//! Per steady cycle: peak tension and compression force, the force where the velocity changes
//! sign (the two intercepts of the F-v loop), the energy dissipated `E = ∮ F dx` (eq. 5.5), the
//! equivalent damping `Ceq = E / (π ω X²)` of a linear damper dissipating the same energy
//! (eq. 5.7 as the thesis describes it; its printed form is garbled in the OCR text), and the
//! dynamic stiffness `K = (F_max − F_min)/(x_max − x_min)` (eq. 5.4). Start-up cycles (the first
//! `transient_cycles`, and any cycle whose amplitude or period is off the record's median, as in
//! a ramp-up or ramp-down) are dropped and listed.

use serde::{Deserialize, Serialize};

use crate::metrics::work_j;
use crate::signal::{
    Detrend, SineFit, detrend, fit_sine, interp, remove_line_with_sine, savgol, sg_half_width, up_crossings,
};
use crate::{DamperError, Result, RigRecord};

/// Settings of [`analyze`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct AnalysisSettings {
    /// Offset/drift removal of the displacement.
    pub detrend_displacement: Detrend,
    /// Remove the mean force over the kept cycles (static gas force, load-cell zero).
    pub remove_force_offset: bool,
    /// Zero-phase Savitzky-Golay smoothing of force and displacement, cut-off at this multiple of
    /// the excitation frequency (`None`: no smoothing).
    pub smoothing_cutoff_factor: Option<f64>,
    /// Complete cycles dropped at the start (start-up transient).
    pub transient_cycles: usize,
    /// A cycle is kept when its amplitude is within this fraction of the median amplitude.
    pub amplitude_tolerance: f64,
    /// ... and its period within this fraction of the median period.
    pub period_tolerance: f64,
    /// Lowest R² of the sine fit to the displacement for a record to count as a sinusoid test.
    pub min_sine_r2: f64,
}

/// Lowest R² of the sine fit to the displacement for a record to count as a sinusoid test.
pub const MIN_SINE_R2: f64 = 0.9;

/// Default smoothing cut-off, in multiples of the excitation frequency: keeps the harmonics of a
/// loop's yield corners (about the 20th for these dampers) and removes most of the load-cell
/// noise, which would otherwise bias every peak force upwards (the largest of hundreds of noisy
/// samples lies two to three standard deviations above the true peak).
pub const DEFAULT_SMOOTHING: f64 = 30.0;

impl Default for AnalysisSettings {
    fn default() -> Self {
        Self {
            detrend_displacement: Detrend::Linear,
            remove_force_offset: true,
            smoothing_cutoff_factor: Some(DEFAULT_SMOOTHING),
            transient_cycles: 1,
            amplitude_tolerance: 0.03,
            period_tolerance: 0.05,
            min_sine_r2: MIN_SINE_R2,
        }
    }
}

/// Metrics of one cycle (SI).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct CycleMetrics {
    /// Cycle number within the record (0-based, counting every complete cycle).
    pub index: usize,
    /// Start time [s].
    pub t_start_s: f64,
    /// Period [s].
    pub period_s: f64,
    /// `1 / period` [Hz].
    pub frequency_hz: f64,
    /// Displacement amplitude `(x_max − x_min) / 2` [m].
    pub amplitude_m: f64,
    /// Largest `|v|` [m/s].
    pub peak_velocity_m_s: f64,
    /// Largest force [N] (positive direction).
    pub peak_tension_n: f64,
    /// Magnitude of the most negative force [N].
    pub peak_compression_n: f64,
    /// Largest `|F|` [N].
    pub peak_force_n: f64,
    /// Force where the velocity changes from positive to negative (x at its maximum) [N].
    pub force_v0_at_xmax_n: f64,
    /// Force where the velocity changes from negative to positive (x at its minimum) [N].
    pub force_v0_at_xmin_n: f64,
    /// Energy dissipated `∮ F dx` [J] (eq. 5.5).
    pub energy_j: f64,
    /// Equivalent damping `E / (π ω X²)` [N·s/m] (eq. 5.7).
    pub ceq_n_s_m: f64,
    /// Dynamic stiffness `(F_max − F_min)/(x_max − x_min)` [N/m] (eq. 5.4).
    pub dynamic_stiffness_n_m: f64,
}

/// Names and units of the per-cycle metrics (table columns), in [`CycleMetrics::values`] order.
pub const CYCLE_COLUMNS: [(&str, &str); 12] = [
    ("period_s", "s"),
    ("frequency_hz", "Hz"),
    ("amplitude_m", "m"),
    ("peak_velocity_m_s", "m/s"),
    ("peak_tension_n", "N"),
    ("peak_compression_n", "N"),
    ("peak_force_n", "N"),
    ("force_v0_at_xmax_n", "N"),
    ("force_v0_at_xmin_n", "N"),
    ("energy_j", "J"),
    ("ceq_n_s_m", "N·s/m"),
    ("dynamic_stiffness_n_m", "N/m"),
];

impl CycleMetrics {
    /// The metrics in [`CYCLE_COLUMNS`] order.
    pub fn values(&self) -> [f64; 12] {
        [
            self.period_s,
            self.frequency_hz,
            self.amplitude_m,
            self.peak_velocity_m_s,
            self.peak_tension_n,
            self.peak_compression_n,
            self.peak_force_n,
            self.force_v0_at_xmax_n,
            self.force_v0_at_xmin_n,
            self.energy_j,
            self.ceq_n_s_m,
            self.dynamic_stiffness_n_m,
        ]
    }
}

/// Mean and cycle-to-cycle standard deviation of a metric.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Spread {
    /// Mean over the kept cycles.
    pub mean: f64,
    /// Sample standard deviation over the kept cycles (0 for one cycle).
    pub sd: f64,
}

impl Spread {
    fn of(v: impl Iterator<Item = f64>) -> Self {
        let v: Vec<f64> = v.collect();
        let n = v.len() as f64;
        if v.is_empty() {
            return Self { mean: f64::NAN, sd: f64::NAN };
        }
        let mean = v.iter().sum::<f64>() / n;
        let sd = if v.len() > 1 { (v.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (n - 1.0)).sqrt() } else { 0.0 };
        Self { mean, sd }
    }
}

/// The analysis of one record.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TestAnalysis {
    /// Record id.
    pub id: String,
    /// The command (constant value), if constant.
    pub command: Option<f64>,
    /// Command unit (`A`, `V`).
    pub command_unit: String,
    /// Sine fit of the displacement.
    pub excitation: SineFit,
    /// Complete cycles found.
    pub cycles_found: usize,
    /// Kept (steady) cycles.
    pub cycles: Vec<CycleMetrics>,
    /// Dropped cycles with the reason.
    pub dropped: Vec<(usize, String)>,
    /// Sample ranges of the kept cycles (fractional start and end positions).
    pub cycle_bounds: Vec<(f64, f64)>,
    /// Mean force removed [N] (0 when not removed).
    pub force_offset_n: f64,
    /// Displacement offset removed at the start of the record [m].
    pub displacement_offset_m: f64,
    /// Displacement drift removed [m/s].
    pub displacement_drift_m_s: f64,
    /// Mean ± sd of every metric over the kept cycles, in [`CYCLE_COLUMNS`] order.
    pub summary: Vec<(String, Spread)>,
    /// Preprocessing applied, in words.
    pub preprocessing: Vec<String>,
}

impl TestAnalysis {
    /// Mean ± sd of a metric by column name.
    pub fn metric(&self, name: &str) -> Option<Spread> {
        self.summary.iter().find(|(n, _)| n == name).map(|(_, s)| *s)
    }
}

/// Analyses a sinusoid rig test.
///
/// # Errors
/// [`DamperError::Record`] when the displacement is not a sinusoid (R² of the sine fit below
/// `min_sine_r2`) or holds fewer than two complete cycles, or when no cycle is steady.
pub fn analyze(rec: &RigRecord, s: &AnalysisSettings) -> Result<TestAnalysis> {
    let n = rec.len();
    let dt = rec.dt_s;
    let mut x = rec.x_m.clone();
    let mut f = rec.f_n.clone();
    let mut pre = Vec::new();
    // the excitation from the middle 60 % of the record: start-up ramps and rests at the ends
    // (a level cut from a multi-level record) do not belong to the steady sinusoid
    let mid = &x[n / 5..(4 * n / 5).max(n / 5 + 1)];
    let mut sine = fit_sine(if mid.len() >= 16 { mid } else { &x }, dt, &rec.source, "displacement")?;
    if mid.len() >= 16 {
        // phase referred to the first sample of the record
        sine.phase_rad -= 2.0 * std::f64::consts::PI * sine.frequency_hz * (n / 5) as f64 * dt;
        sine.phase_rad = sine.phase_rad.rem_euclid(2.0 * std::f64::consts::PI);
    }
    // offset and drift: a straight line fitted together with the sinusoid (a line fitted to a
    // sinusoid alone tilts it: a whole number of cycles is not orthogonal to t)
    let (x_off, x_drift) = match s.detrend_displacement {
        Detrend::None => (0.0, 0.0),
        Detrend::Mean => detrend(&mut x, Detrend::Mean),
        Detrend::Linear => remove_line_with_sine(&mut x, dt, sine.frequency_hz),
    };
    match s.detrend_displacement {
        Detrend::None => {}
        Detrend::Mean => pre.push(format!("displacement mean {:.4} mm removed", x_off * 1e3)),
        Detrend::Linear => pre.push(format!(
            "displacement offset {:.4} mm and drift {:.4} mm/s removed (line fitted together with the sinusoid)",
            x_off * 1e3,
            x_drift / dt * 1e3
        )),
    }
    if sine.r2 < s.min_sine_r2 {
        return Err(DamperError::NotSinusoidal { source_name: rec.source.clone(), r2: sine.r2, min_r2: s.min_sine_r2 });
    }
    if let Some(k) = s.smoothing_cutoff_factor {
        let fs = 1.0 / dt;
        let fc = (k * sine.frequency_hz).min(0.4 * fs);
        let half = sg_half_width(fs, fc, 3);
        x = savgol(&x, dt, half, 3, 0);
        f = savgol(&f, dt, half, 3, 0);
        pre.push(format!(
            "force and displacement smoothed: zero-phase Savitzky-Golay, order 3, {} samples (-3 dB near {fc:.3} Hz)",
            2 * half + 1
        ));
    }
    let amp = sine.amplitude;
    let ups = up_crossings(&x, 0.0, 0.3 * amp);
    let found = ups.len().saturating_sub(1);
    if found < 2 {
        return Err(DamperError::record(
            &rec.source,
            "displacement",
            format!(
                "expected at least two complete cycles, found {found} ({:.2} s at {:.3} Hz)",
                rec.duration_s(),
                sine.frequency_hz
            ),
        ));
    }
    // raw per-cycle amplitude and period for the steadiness test
    let bounds: Vec<(f64, f64)> = ups.windows(2).map(|w| (w[0], w[1])).collect();
    let amp_of = |(a, b): (f64, f64)| {
        let (i0, i1) = (a.ceil() as usize, (b.floor() as usize).min(n - 1));
        let (lo, hi) =
            x[i0..=i1.max(i0)].iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), v| (l.min(*v), h.max(*v)));
        0.5 * (hi - lo)
    };
    let amps: Vec<f64> = bounds.iter().map(|b| amp_of(*b)).collect();
    let periods: Vec<f64> = bounds.iter().map(|(a, b)| (b - a) * dt).collect();
    let med = |v: &[f64]| crate::metrics::median(v.iter().copied());
    let (amp_med, per_med) = (med(&amps), med(&periods));
    let mut keep = Vec::new();
    let mut dropped = Vec::new();
    for (k, b) in bounds.iter().enumerate() {
        if k < s.transient_cycles {
            dropped.push((k, "start-up (first cycles of the record)".to_owned()));
        } else if ((amps[k] - amp_med) / amp_med).abs() > s.amplitude_tolerance {
            dropped.push((
                k,
                format!(
                    "amplitude {:.3} mm is {:+.1} % off the median {:.3} mm",
                    amps[k] * 1e3,
                    (amps[k] / amp_med - 1.0) * 100.0,
                    amp_med * 1e3
                ),
            ));
        } else if ((periods[k] - per_med) / per_med).abs() > s.period_tolerance {
            dropped.push((
                k,
                format!(
                    "period {:.4} s is {:+.1} % off the median {:.4} s",
                    periods[k],
                    (periods[k] / per_med - 1.0) * 100.0,
                    per_med
                ),
            ));
        } else {
            keep.push((k, *b));
        }
    }
    if keep.is_empty() {
        return Err(DamperError::record(
            &rec.source,
            "displacement",
            format!("no steady cycle: all {found} cycles are start-up or off the median amplitude/period"),
        ));
    }
    // force offset: mean over the kept (whole) cycles
    let mut offset = 0.0;
    if s.remove_force_offset {
        let (mut sum, mut cnt) = (0.0, 0usize);
        for (_, (a, b)) in &keep {
            for v in &f[a.ceil() as usize..=(b.floor() as usize).min(n - 1)] {
                sum += v;
                cnt += 1;
            }
        }
        offset = if cnt > 0 { sum / cnt as f64 } else { 0.0 };
        f.iter_mut().for_each(|v| *v -= offset);
        pre.push(format!("mean force {offset:.3} N over the kept cycles removed"));
    }
    let v = &rec.v_m_s;
    let mut cycles = Vec::new();
    for (k, (a, b)) in &keep {
        cycles.push(cycle_metrics(*k, *a, *b, rec, &x, v, &f));
    }
    let summary = CYCLE_COLUMNS
        .iter()
        .enumerate()
        .map(|(j, (name, _))| ((*name).to_owned(), Spread::of(cycles.iter().map(|c| c.values()[j]))))
        .collect();
    Ok(TestAnalysis {
        id: rec.id.clone(),
        command: rec.command.constant(),
        command_unit: rec.command.kind().unit().to_owned(),
        excitation: sine,
        cycles_found: found,
        cycles,
        dropped,
        cycle_bounds: keep.iter().map(|(_, b)| *b).collect(),
        force_offset_n: offset,
        displacement_offset_m: x_off,
        displacement_drift_m_s: x_drift / dt,
        summary,
        preprocessing: pre,
    })
}

/// The analysis a model fit needs: `Some` for a sinusoid test, `None` for a record without a
/// sinusoidal excitation (random excitation: fitted over the whole record).
///
/// # Errors
/// A sinusoid test that cannot be analysed (fewer than two cycles, no steady cycle).
pub fn analyze_for_fit(rec: &RigRecord, s: &AnalysisSettings) -> Result<Option<TestAnalysis>> {
    match analyze(rec, s) {
        Ok(a) => Ok(Some(a)),
        Err(DamperError::NotSinusoidal { .. }) => Ok(None),
        Err(e) => Err(e),
    }
}

/// Metrics of the cycle between fractional sample positions `a` and `b` (both up-crossings).
fn cycle_metrics(index: usize, a: f64, b: f64, rec: &RigRecord, x: &[f64], v: &[f64], f: &[f64]) -> CycleMetrics {
    let n = x.len();
    let (i0, i1) = (a.ceil() as usize, (b.floor() as usize).min(n - 1));
    // closed loop: interpolated end points at the crossings, then the samples in between
    let mut xs = vec![interp(x, a)];
    let mut fs = vec![interp(f, a)];
    xs.extend_from_slice(&x[i0..=i1]);
    fs.extend_from_slice(&f[i0..=i1]);
    xs.push(interp(x, b));
    fs.push(interp(f, b));
    let energy = work_j(&fs, &xs);
    let (xmin, xmax) = xs.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), v| (l.min(*v), h.max(*v)));
    let (fmin, fmax) = fs.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), v| (l.min(*v), h.max(*v)));
    let vmax = v[i0..=i1].iter().fold(0.0f64, |m, q| m.max(q.abs()));
    let period = (b - a) * rec.dt_s;
    let omega = 2.0 * std::f64::consts::PI / period;
    let amp = 0.5 * (xmax - xmin);
    // velocity sign changes inside the cycle: + -> - near x max, - -> + near x min
    let (mut f_top, mut f_bot) = (f64::NAN, f64::NAN);
    for i in i0..i1 {
        let (v0, v1) = (v[i], v[i + 1]);
        if v0 > 0.0 && v1 <= 0.0 && f_top.is_nan() {
            let fr = v0 / (v0 - v1);
            f_top = f[i] + (f[i + 1] - f[i]) * fr;
        } else if v0 < 0.0 && v1 >= 0.0 && f_bot.is_nan() {
            let fr = v0 / (v0 - v1);
            f_bot = f[i] + (f[i + 1] - f[i]) * fr;
        }
    }
    CycleMetrics {
        index,
        t_start_s: rec.t0_s + a * rec.dt_s,
        period_s: period,
        frequency_hz: 1.0 / period,
        amplitude_m: amp,
        peak_velocity_m_s: vmax,
        peak_tension_n: fmax,
        peak_compression_n: -fmin,
        peak_force_n: fmax.max(-fmin),
        force_v0_at_xmax_n: f_top,
        force_v0_at_xmin_n: f_bot,
        energy_j: energy,
        ceq_n_s_m: energy / (std::f64::consts::PI * omega * amp * amp),
        dynamic_stiffness_n_m: (fmax - fmin) / (xmax - xmin),
    }
}
