//! Signal processing helpers: Welch power spectral density, detrending, peaks, interpolation.

use rustfft::FftPlanner;
use rustfft::num_complex::Complex;

/// One-sided power spectral density estimated by Welch's method (Hann window, 50 % overlap,
/// mean of each segment removed), scaled so that `Σ G(f_k) Δf` equals the variance.
///
/// `fs` is the sample rate (per second, or per metre for spatial signals). Returns
/// `(frequencies, psd)` for `f_k = k fs / nseg`, `k = 0 … nseg/2`.
pub fn welch(x: &[f64], fs: f64, nseg: usize) -> (Vec<f64>, Vec<f64>) {
    let nseg = nseg.min(x.len()).max(8);
    let step = nseg / 2;
    let window: Vec<f64> =
        (0..nseg).map(|i| 0.5 - 0.5 * (2.0 * std::f64::consts::PI * i as f64 / nseg as f64).cos()).collect();
    let u: f64 = window.iter().map(|w| w * w).sum();
    let mut planner = FftPlanner::<f64>::new();
    let fft = planner.plan_fft_forward(nseg);
    let nf = nseg / 2 + 1;
    let mut acc = vec![0.0; nf];
    let mut count = 0;
    let mut start = 0;
    let mut buf = vec![Complex::new(0.0, 0.0); nseg];
    while start + nseg <= x.len() {
        let seg = &x[start..start + nseg];
        let mean = seg.iter().sum::<f64>() / nseg as f64;
        for i in 0..nseg {
            buf[i] = Complex::new((seg[i] - mean) * window[i], 0.0);
        }
        fft.process(&mut buf);
        for k in 0..nf {
            let p = buf[k].norm_sqr() / (fs * u);
            acc[k] += if k == 0 || (nseg.is_multiple_of(2) && k == nseg / 2) { p } else { 2.0 * p };
        }
        count += 1;
        start += step;
    }
    let freqs = (0..nf).map(|k| k as f64 * fs / nseg as f64).collect();
    (freqs, acc.iter().map(|a| a / count.max(1) as f64).collect())
}

/// Removes the least-squares straight line from `y` sampled at unit spacing.
pub fn detrend(y: &[f64]) -> Vec<f64> {
    let n = y.len() as f64;
    if y.len() < 2 {
        return y.to_vec();
    }
    let mx = (n - 1.0) / 2.0;
    let my = y.iter().sum::<f64>() / n;
    let (mut sxy, mut sxx) = (0.0, 0.0);
    for (i, v) in y.iter().enumerate() {
        let dx = i as f64 - mx;
        sxy += dx * (v - my);
        sxx += dx * dx;
    }
    let b = sxy / sxx;
    y.iter().enumerate().map(|(i, v)| v - (my + b * (i as f64 - mx))).collect()
}

/// Frequency of the largest PSD value within `[lo, hi]`.
pub fn peak_frequency(f: &[f64], psd: &[f64], lo: f64, hi: f64) -> Option<(f64, f64)> {
    f.iter().zip(psd).filter(|(x, _)| **x >= lo && **x <= hi).max_by(|a, b| a.1.total_cmp(b.1)).map(|(x, p)| (*x, *p))
}

/// Root mean square.
pub fn rms(x: &[f64]) -> f64 {
    (x.iter().map(|v| v * v).sum::<f64>() / x.len().max(1) as f64).sqrt()
}

/// Linear interpolation of samples `y` spaced `dx` apart at position `x` (clamped to the ends).
pub fn interp(y: &[f64], dx: f64, x: f64) -> f64 {
    if y.is_empty() {
        return 0.0;
    }
    let p = (x / dx).max(0.0);
    let i = p.floor() as usize;
    if i + 1 >= y.len() {
        return y[y.len() - 1];
    }
    let t = p - i as f64;
    y[i] * (1.0 - t) + y[i + 1] * t
}

/// Least-squares slope of `log10 y` against `log10 x` over `[lo, hi]`, and the fitted value at
/// `x_ref`: `(slope, y_at_ref)`.
pub fn loglog_fit(x: &[f64], y: &[f64], lo: f64, hi: f64, x_ref: f64) -> Option<(f64, f64)> {
    let pts: Vec<(f64, f64)> = x
        .iter()
        .zip(y)
        .filter(|(a, b)| **a >= lo && **a <= hi && **b > 0.0)
        .map(|(a, b)| (a.log10(), b.log10()))
        .collect();
    if pts.len() < 3 {
        return None;
    }
    let n = pts.len() as f64;
    let mx = pts.iter().map(|p| p.0).sum::<f64>() / n;
    let my = pts.iter().map(|p| p.1).sum::<f64>() / n;
    let sxy: f64 = pts.iter().map(|p| (p.0 - mx) * (p.1 - my)).sum();
    let sxx: f64 = pts.iter().map(|p| (p.0 - mx).powi(2)).sum();
    let b = sxy / sxx;
    Some((b, 10f64.powf(my + b * (x_ref.log10() - mx))))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn welch_preserves_variance_and_finds_a_sine() {
        let fs = 100.0;
        let x: Vec<f64> = (0..20000).map(|i| 2.0 * (2.0 * std::f64::consts::PI * 5.0 * i as f64 / fs).sin()).collect();
        let (f, p) = welch(&x, fs, 1024);
        let df = f[1] - f[0];
        let var: f64 = p.iter().sum::<f64>() * df;
        assert!((var / 2.0 - 1.0).abs() < 0.02, "Parseval: variance {var} vs 2");
        let (fp, _) = peak_frequency(&f, &p, 1.0, 20.0).expect("a peak");
        assert!((fp - 5.0).abs() <= df);
    }
}
