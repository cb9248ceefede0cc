//! Preprocessing of rig signals: offset and drift removal, zero-phase Savitzky-Golay smoothing
//! and differentiation, excitation frequency and amplitude, and cycle splitting.
//!
//! The Savitzky-Golay filter fits a polynomial of order `p` to a window of `2m + 1` samples by
//! least squares and evaluates it (or its derivative) at the window centre: symmetric, so zero
//! phase, and exact for polynomials up to order `p` (tests). At the record ends the same fit is
//! evaluated off-centre over the first / last full window instead of padding. Its -3 dB cut-off
//! is about `f_c ≈ (p + 1) / (3.2 m − 4.6) · f_s / 2` (Schafer 2011), which [`sg_half_width`]
//! inverts.

use nalgebra::{DMatrix, DVector};
use rustfft::FftPlanner;
use rustfft::num_complex::Complex;
use serde::{Deserialize, Serialize};

use crate::{DamperError, Result};

/// Least-squares polynomial weights: `out[j]` multiplies sample `j - half` (j = 0..2 half) to give
/// the `deriv`-th derivative, in units of samples, of the order-`order` fit evaluated at offset
/// `at` (in samples, `0` = centre).
fn sg_weights(half: usize, order: usize, deriv: usize, at: f64) -> Vec<f64> {
    let n = 2 * half + 1;
    let p = order.min(n - 1);
    // abscissae scaled to [-1, 1] for conditioning
    let s = half.max(1) as f64;
    let a = DMatrix::from_fn(n, p + 1, |i, k| ((i as f64 - half as f64) / s).powi(k as i32));
    // weights = e_deriv-row of (AᵀA)⁻¹Aᵀ evaluated at `at`: w = Aᵀ(AᵀA)⁻¹ c with c_k = d^deriv/dt^deriv (t/s)^k at t = at
    let ata = a.transpose() * &a;
    let Some(inv) = ata.try_inverse() else { return vec![0.0; n] };
    let u = at / s;
    let c = DVector::from_fn(p + 1, |k, _| {
        if k < deriv {
            0.0
        } else {
            let mut f = 1.0;
            for q in 0..deriv {
                f *= (k - q) as f64;
            }
            f * u.powi((k - deriv) as i32) / s.powi(deriv as i32)
        }
    });
    let w = a * (inv * c);
    w.iter().copied().collect()
}

/// Half-width `m` of a Savitzky-Golay window of order `order` whose -3 dB cut-off is about
/// `cutoff_hz` at sample rate `fs_hz` (at least `order / 2 + 1`).
pub fn sg_half_width(fs_hz: f64, cutoff_hz: f64, order: usize) -> usize {
    let m = ((order as f64 + 1.0) * fs_hz / (2.0 * cutoff_hz) + 4.6) / 3.2;
    let min = order / 2 + 1;
    if m.is_finite() { (m.round() as usize).max(min) } else { min }
}

/// Savitzky-Golay filter: the `deriv`-th derivative (0 = smoothing) of `y` sampled at `dt`,
/// window `2 half + 1`, polynomial order `order`. Zero phase; ends use off-centre fits.
pub fn savgol(y: &[f64], dt: f64, half: usize, order: usize, deriv: usize) -> Vec<f64> {
    let n = y.len();
    if n == 0 {
        return Vec::new();
    }
    // a window longer than the record shrinks to fit
    let half = half.min((n - 1) / 2);
    if half == 0 || order == 0 && deriv > 0 {
        return if deriv == 0 { y.to_vec() } else { central_difference(y, dt, deriv) };
    }
    let order = order.min(2 * half);
    let scale = dt.powi(deriv as i32);
    let centre = sg_weights(half, order, deriv, 0.0);
    let w = 2 * half + 1;
    let mut out = vec![0.0; n];
    for i in half..n - half {
        let mut acc = 0.0;
        for j in 0..w {
            acc += centre[j] * y[i + j - half];
        }
        out[i] = acc / scale;
    }
    for i in 0..half {
        // first window, evaluated at offset i - half; last window, evaluated at the mirror
        let wl = sg_weights(half, order, deriv, i as f64 - half as f64);
        out[i] = (0..w).map(|j| wl[j] * y[j]).sum::<f64>() / scale;
        let wr = sg_weights(half, order, deriv, half as f64 - i as f64);
        let k = n - 1 - i;
        out[k] = (0..w).map(|j| wr[j] * y[n - w + j]).sum::<f64>() / scale;
    }
    out
}

/// Plain central differences (fallback for very short records).
fn central_difference(y: &[f64], dt: f64, deriv: usize) -> Vec<f64> {
    let mut d = y.to_vec();
    for _ in 0..deriv {
        let n = d.len();
        let mut e = vec![0.0; n];
        for i in 0..n {
            let (a, b) = (i.saturating_sub(1), (i + 1).min(n - 1));
            e[i] = if b > a { (d[b] - d[a]) / ((b - a) as f64 * dt) } else { 0.0 };
        }
        d = e;
    }
    d
}

/// How a slowly varying offset is removed.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Detrend {
    /// Keep the signal as recorded.
    None,
    /// Subtract the mean.
    Mean,
    /// Subtract the least-squares straight line (offset and drift).
    Linear,
}

/// Removes `a + b i` fitted by least squares together with `c sin + d cos` at `f_hz` (a line
/// fitted to a sinusoid alone tilts it: a whole number of cycles is not orthogonal to t);
/// returns `(a, b)` (offset at the first sample, drift per sample).
pub fn remove_line_with_sine(x: &mut [f64], dt: f64, f_hz: f64) -> (f64, f64) {
    let n = x.len();
    let w = 2.0 * std::f64::consts::PI * f_hz * dt;
    let a = DMatrix::from_fn(n, 4, |i, k| match k {
        0 => 1.0,
        1 => i as f64,
        2 => (w * i as f64).sin(),
        _ => (w * i as f64).cos(),
    });
    let b = DVector::from_column_slice(x);
    let Ok(sol) = a.svd(true, true).solve(&b, 1e-12) else { return detrend(x, Detrend::Linear) };
    let (c0, c1) = (sol[0], sol[1]);
    for (i, v) in x.iter_mut().enumerate() {
        *v -= c0 + c1 * i as f64;
    }
    (c0, c1)
}

/// Removes the offset (and drift) of `y` in place; returns `(offset at t = 0, drift per sample)`.
pub fn detrend(y: &mut [f64], how: Detrend) -> (f64, f64) {
    let n = y.len();
    if n == 0 {
        return (0.0, 0.0);
    }
    match how {
        Detrend::None => (0.0, 0.0),
        Detrend::Mean => {
            let m = y.iter().sum::<f64>() / n as f64;
            y.iter_mut().for_each(|v| *v -= m);
            (m, 0.0)
        }
        Detrend::Linear => {
            let nf = n as f64;
            let tm = (nf - 1.0) / 2.0;
            let ym = y.iter().sum::<f64>() / nf;
            let (mut sxy, mut sxx) = (0.0, 0.0);
            for (i, v) in y.iter().enumerate() {
                let d = i as f64 - tm;
                sxy += d * (v - ym);
                sxx += d * d;
            }
            let slope = if sxx > 0.0 { sxy / sxx } else { 0.0 };
            let a = ym - slope * tm;
            for (i, v) in y.iter_mut().enumerate() {
                *v -= a + slope * i as f64;
            }
            (a, slope)
        }
    }
}

/// The dominant frequency of `x` [Hz]: peak of the Hann-windowed, zero-padded spectrum (DC and
/// the mean excluded) refined by parabolic interpolation of the log magnitude. `None` for a
/// constant or too short signal.
pub fn dominant_frequency(x: &[f64], dt: f64) -> Option<f64> {
    let n = x.len();
    if n < 8 || !(dt > 0.0) {
        return None;
    }
    let mean = x.iter().sum::<f64>() / n as f64;
    let nfft = (4 * n).next_power_of_two();
    let mut buf: Vec<Complex<f64>> = vec![Complex::new(0.0, 0.0); nfft];
    for (i, v) in x.iter().enumerate() {
        let w = 0.5 - 0.5 * (2.0 * std::f64::consts::PI * i as f64 / (n - 1) as f64).cos();
        buf[i] = Complex::new((v - mean) * w, 0.0);
    }
    FftPlanner::new().plan_fft_forward(nfft).process(&mut buf);
    let mag: Vec<f64> = buf[..nfft / 2].iter().map(|c| c.norm()).collect();
    // skip the first bins (DC leakage of the window: one original bin = 4 padded bins)
    let start = 4;
    let (k, &m) = mag.iter().enumerate().skip(start).max_by(|a, b| a.1.total_cmp(b.1))?;
    if !(m > 0.0) || k + 1 >= mag.len() {
        return None;
    }
    let (a, b, c) = (mag[k - 1].max(1e-300).ln(), m.ln(), mag[k + 1].max(1e-300).ln());
    let denom = a - 2.0 * b + c;
    let delta = if denom.abs() > 1e-300 { 0.5 * (a - c) / denom } else { 0.0 };
    Some((k as f64 + delta.clamp(-0.5, 0.5)) / (nfft as f64 * dt))
}

/// A sinusoid `x(t) = offset + amplitude sin(2π f t + phase)` fitted by least squares.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct SineFit {
    /// Frequency [Hz].
    pub frequency_hz: f64,
    /// Amplitude (same unit as the signal).
    pub amplitude: f64,
    /// Phase [rad].
    pub phase_rad: f64,
    /// Offset.
    pub offset: f64,
    /// Coefficient of determination of the fit.
    pub r2: f64,
}

struct SineProblem<'a> {
    x: &'a [f64],
    dt: f64,
}

impl mrlab_fit::Problem for SineProblem<'_> {
    fn n_params(&self) -> usize {
        4
    }
    fn n_residuals(&self) -> usize {
        self.x.len()
    }
    fn residuals(&self, p: &[f64], r: &mut [f64]) {
        let w = 2.0 * std::f64::consts::PI * p[3];
        for (i, v) in self.x.iter().enumerate() {
            let t = i as f64 * self.dt;
            r[i] = p[0] * (w * t).sin() + p[1] * (w * t).cos() + p[2] - v;
        }
    }
    fn jacobian(&self, p: &[f64], j: &mut DMatrix<f64>) {
        let w = 2.0 * std::f64::consts::PI * p[3];
        for i in 0..self.x.len() {
            let t = i as f64 * self.dt;
            let (s, c) = (w * t).sin_cos();
            j[(i, 0)] = s;
            j[(i, 1)] = c;
            j[(i, 2)] = 1.0;
            j[(i, 3)] = 2.0 * std::f64::consts::PI * t * (p[0] * c - p[1] * s);
        }
    }
}

/// Fits a sinusoid to `x` sampled at `dt` (time measured from the first sample), starting from
/// the spectral peak.
///
/// # Errors
/// [`DamperError::Record`] when the signal has no dominant frequency (constant or too short).
pub fn fit_sine(x: &[f64], dt: f64, source_name: &str, column: &str) -> Result<SineFit> {
    let f0 = dominant_frequency(x, dt).ok_or_else(|| {
        DamperError::record(source_name, column, "expected an oscillating signal, found a constant or too short one")
    })?;
    let n = x.len();
    let mean = x.iter().sum::<f64>() / n as f64;
    // linear least squares at f0 for the start values
    let w = 2.0 * std::f64::consts::PI * f0;
    let a = DMatrix::from_fn(n, 3, |i, k| {
        let t = i as f64 * dt;
        match k {
            0 => (w * t).sin(),
            1 => (w * t).cos(),
            _ => 1.0,
        }
    });
    let b = DVector::from_iterator(n, x.iter().copied());
    let p0 = a
        .clone()
        .svd(true, true)
        .solve(&b, 1e-12)
        .map(|s| vec![s[0], s[1], s[2], f0])
        .unwrap_or_else(|_| vec![0.0, 0.0, mean, f0]);
    let prob = SineProblem { x, dt };
    let mut settings = mrlab_fit::LmSettings::new(4);
    settings.max_iter = 200;
    settings.ftol = 1e-12;
    settings.xtol = 1e-12;
    settings.lower[3] = 0.5 * f0;
    settings.upper[3] = 2.0 * f0;
    let p = match mrlab_fit::levenberg_marquardt(&prob, &p0, &settings, &mut ()) {
        Ok(rep) => rep.params,
        Err(_) => p0,
    };
    let amp = p[0].hypot(p[1]);
    let phase = p[1].atan2(p[0]);
    let mut r = vec![0.0; n];
    mrlab_fit::Problem::residuals(&prob, &p, &mut r);
    let ssr: f64 = r.iter().map(|v| v * v).sum();
    let sst: f64 = x.iter().map(|v| (v - mean).powi(2)).sum();
    Ok(SineFit {
        frequency_hz: p[3],
        amplitude: amp,
        phase_rad: phase,
        offset: p[2],
        r2: if sst > 0.0 { 1.0 - ssr / sst } else { 0.0 },
    })
}

/// Fractional sample positions where `x` crosses `level` upwards, with hysteresis: after a
/// crossing, `x` must fall below `level - guard` before the next one counts (noise near the
/// level never splits a cycle).
pub fn up_crossings(x: &[f64], level: f64, guard: f64) -> Vec<f64> {
    let mut out = Vec::new();
    let mut armed = x.first().is_some_and(|v| *v < level - guard);
    for i in 1..x.len() {
        if x[i - 1] < level - guard || x[i] < level - guard {
            armed = true;
        }
        if armed && x[i - 1] < level && x[i] >= level {
            let frac = (level - x[i - 1]) / (x[i] - x[i - 1]);
            out.push((i - 1) as f64 + frac);
            armed = false;
        }
    }
    out
}

/// Linear interpolation of `y` at fractional sample position `pos`.
pub fn interp(y: &[f64], pos: f64) -> f64 {
    let n = y.len();
    if n == 0 {
        return f64::NAN;
    }
    let p = pos.clamp(0.0, (n - 1) as f64);
    let i = (p.floor() as usize).min(n - 1);
    if i + 1 >= n {
        return y[n - 1];
    }
    let f = p - i as f64;
    y[i] * (1.0 - f) + y[i + 1] * f
}

/// Lag-1 autocorrelation of `r` (residual whiteness; 0 for white noise).
pub fn lag1_autocorrelation(r: &[f64]) -> f64 {
    let n = r.len();
    if n < 3 {
        return 0.0;
    }
    let m = r.iter().sum::<f64>() / n as f64;
    let var: f64 = r.iter().map(|v| (v - m).powi(2)).sum();
    if var <= 0.0 {
        return 0.0;
    }
    let cov: f64 = r.windows(2).map(|w| (w[0] - m) * (w[1] - m)).sum();
    cov / var
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn savgol_is_exact_for_cubics_including_ends() {
        let dt = 0.01;
        let y: Vec<f64> = (0..60)
            .map(|i| {
                let t = i as f64 * dt;
                1.0 + 2.0 * t - 3.0 * t * t + 0.5 * t * t * t
            })
            .collect();
        let s = savgol(&y, dt, 5, 3, 0);
        let d = savgol(&y, dt, 5, 3, 1);
        let dd = savgol(&y, dt, 5, 3, 2);
        for i in 0..60 {
            let t = i as f64 * dt;
            assert!((s[i] - y[i]).abs() < 1e-9, "smooth {i}");
            assert!((d[i] - (2.0 - 6.0 * t + 1.5 * t * t)).abs() < 1e-7, "d1 {i}: {}", d[i]);
            assert!((dd[i] - (-6.0 + 3.0 * t)).abs() < 1e-5, "d2 {i}: {}", dd[i]);
        }
    }

    #[test]
    fn sine_fit_recovers_frequency_amplitude_offset() {
        let dt = 1e-3;
        let x: Vec<f64> =
            (0..3000).map(|i| 0.3 + 2.5 * (2.0 * std::f64::consts::PI * 1.7 * i as f64 * dt + 0.4).sin()).collect();
        let f = fit_sine(&x, dt, "t", "x").expect("fit");
        assert!((f.frequency_hz - 1.7).abs() < 1e-9);
        assert!((f.amplitude - 2.5).abs() < 1e-9);
        assert!((f.offset - 0.3).abs() < 1e-9);
        assert!((f.phase_rad - 0.4).abs() < 1e-9);
    }

    #[test]
    fn crossings_ignore_noise_at_the_level() {
        let x = [-1.0, -0.5, 0.01, -0.01, 0.02, 0.5, 1.0, 0.0, -1.0, 0.0, 1.0];
        let c = up_crossings(&x, 0.0, 0.2);
        assert_eq!(c.len(), 2, "{c:?}");
    }
}
