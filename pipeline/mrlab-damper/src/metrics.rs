//! How well a model reproduces a record.

use serde::{Deserialize, Serialize};

/// Fit metrics over a compared window.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Metrics {
    /// `RMSE / max |F_measured|` (the normalised RMS error used in the MR damper literature).
    #[serde(deserialize_with = "crate::serde_nan::f64")]
    pub nrmse: f64,
    /// Coefficient of determination `1 − SSE / SST`.
    #[serde(deserialize_with = "crate::serde_nan::f64")]
    pub r2: f64,
    /// RMS error [N].
    #[serde(deserialize_with = "crate::serde_nan::f64")]
    pub rmse_n: f64,
    /// Relative error of the work `∫ F dx` over the window (the energy dissipated when the
    /// window holds whole cycles).
    #[serde(deserialize_with = "crate::serde_nan::f64")]
    pub energy_error_rel: f64,
    /// Relative error of the peak force `max |F|`.
    #[serde(deserialize_with = "crate::serde_nan::f64")]
    pub peak_error_rel: f64,
    /// Samples compared.
    pub samples: usize,
}

impl Metrics {
    /// Metrics that mark a failed prediction.
    pub fn failed(samples: usize) -> Self {
        Self {
            nrmse: f64::NAN,
            r2: f64::NAN,
            rmse_n: f64::NAN,
            energy_error_rel: f64::NAN,
            peak_error_rel: f64::NAN,
            samples,
        }
    }
}

/// Work `∫ F dx` by the trapezoidal rule.
pub fn work_j(f: &[f64], x: &[f64]) -> f64 {
    f.windows(2).zip(x.windows(2)).map(|(fw, xw)| 0.5 * (fw[0] + fw[1]) * (xw[1] - xw[0])).sum()
}

/// Compares `model` with `measured` over the samples `range` (displacement `x` for the work).
pub fn compare(measured: &[f64], model: &[f64], x: &[f64], range: std::ops::Range<usize>) -> Metrics {
    let r = range.start.min(measured.len())..range.end.min(measured.len()).min(model.len());
    let n = r.len();
    if n < 2 || model[r.clone()].iter().any(|v| !v.is_finite()) {
        return Metrics::failed(n);
    }
    let fm = &measured[r.clone()];
    let fp = &model[r.clone()];
    let sse: f64 = fm.iter().zip(fp).map(|(a, b)| (a - b).powi(2)).sum();
    let mean = fm.iter().sum::<f64>() / n as f64;
    let sst: f64 = fm.iter().map(|a| (a - mean).powi(2)).sum();
    let peak_m = fm.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    let peak_p = fp.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    let rmse = (sse / n as f64).sqrt();
    let wm = work_j(fm, &x[r.clone()]);
    let wp = work_j(fp, &x[r]);
    Metrics {
        nrmse: if peak_m > 0.0 { rmse / peak_m } else { f64::NAN },
        r2: if sst > 0.0 { 1.0 - sse / sst } else { f64::NAN },
        rmse_n: rmse,
        energy_error_rel: if wm != 0.0 { (wp - wm) / wm.abs() } else { f64::NAN },
        peak_error_rel: if peak_m > 0.0 { (peak_p - peak_m) / peak_m } else { f64::NAN },
        samples: n,
    }
}

/// Median of finite values (`NaN` when none).
pub fn median(values: impl IntoIterator<Item = f64>) -> f64 {
    let mut v: Vec<f64> = values.into_iter().filter(|x| x.is_finite()).collect();
    if v.is_empty() {
        return f64::NAN;
    }
    v.sort_by(f64::total_cmp);
    let k = v.len();
    if k % 2 == 1 { v[k / 2] } else { 0.5 * (v[k / 2 - 1] + v[k / 2]) }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn work_of_a_viscous_loop_is_pi_c_omega_x_squared() {
        // F = c v over one cycle of x = X sin(ωt): E = π c ω X² (analytic)
        let (c, w, xa, n) = (1500.0, 2.0 * std::f64::consts::PI * 1.5, 0.01, 20_000);
        let dt = 2.0 * std::f64::consts::PI / w / n as f64;
        let x: Vec<f64> = (0..=n).map(|i| xa * (w * i as f64 * dt).sin()).collect();
        let f: Vec<f64> = (0..=n).map(|i| c * xa * w * (w * i as f64 * dt).cos()).collect();
        let e = work_j(&f, &x);
        let exact = std::f64::consts::PI * c * w * xa * xa;
        assert!((e - exact).abs() / exact < 1e-6, "{e} vs {exact}");
    }
}
