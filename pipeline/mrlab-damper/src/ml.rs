//! A data-driven damper model: ε-support-vector regression (linfa-svm, Gaussian kernel) of the
//! force on the instantaneous state `(x, v, a, u)`.
//!
//! Features are standardised with the training means and standard deviations; the force is
//! divided by the training `max |F|`. Training points are drawn evenly from one steady cycle of
//! every record (the windows the caller passes; at most `max_train` points in all, since SMO
//! training grows with the square of the points or faster: 600 points train in about 1.5 s,
//! 1200 in 8 s). Spreading the same budget over four cycles per record leaves about five points
//! per cycle and an in-sample NRMSE of 0.2 on the real records; one cycle at ~20 points gives
//! 0.08. A
//! static map from `(x, v, a, u)` can represent a hysteresis loop that it has seen (for a
//! sinusoid, `(x, v)` fixes the phase); what it cannot do is extrapolate to currents,
//! amplitudes or frequencies outside its training set, which the cross-validation shows.

use linfa::prelude::*;
use linfa_svm::Svm;
use ndarray::{Array1, Array2};
use serde::{Deserialize, Serialize};

use crate::identify::Window;
use crate::metrics::{Metrics, compare};
use crate::{DamperError, Result, RigRecord};

/// Names of the regressor's features.
pub const FEATURES: [&str; 4] = ["x_m", "v_m_s", "a_m_s2", "command"];

/// Settings of the regressor.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct SvrSettings {
    /// Penalty `C`.
    pub c: f64,
    /// Insensitive tube half-width, in units of `max |F|`.
    pub epsilon: f64,
    /// Gaussian kernel width `ε` of linfa (`k(a, b) = exp(−‖a − b‖² / ε)`), in standardised
    /// feature units.
    pub kernel_width: f64,
    /// Most training points.
    pub max_train: usize,
    /// Steady cycles of each record the training points are drawn from (evenly over them).
    pub cycles: usize,
}

impl Default for SvrSettings {
    fn default() -> Self {
        Self { c: 10.0, epsilon: 0.01, kernel_width: 2.0, max_train: 600, cycles: 1 }
    }
}

/// A trained regressor.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SvrModel {
    /// Feature means.
    pub mean: Vec<f64>,
    /// Feature standard deviations.
    pub sd: Vec<f64>,
    /// Force scale [N].
    pub force_scale_n: f64,
    /// The support-vector machine.
    pub svm: Svm<f64, f64>,
    /// Settings used.
    pub settings: SvrSettings,
    /// Training points used.
    pub n_train: usize,
}

fn feature_row(rec: &RigRecord, i: usize) -> [f64; 4] {
    [rec.x_m[i], rec.v_m_s[i], rec.a_m_s2[i], rec.command.at(i)]
}

/// Trains on the fit windows of `recs`.
///
/// # Errors
/// [`DamperError::Learn`] when there are no training points or the solver fails.
pub fn train(recs: &[(&RigRecord, Window)], s: &SvrSettings) -> Result<SvrModel> {
    let total: usize = recs.iter().map(|(_, w)| w.fit.len()).sum();
    if total == 0 {
        return Err(DamperError::Learn("no training samples".into()));
    }
    let stride = total.div_ceil(s.max_train.max(1)).max(1);
    let mut rows: Vec<[f64; 4]> = Vec::new();
    let mut y = Vec::new();
    for (rec, w) in recs {
        for i in w.fit.clone().step_by(stride) {
            rows.push(feature_row(rec, i));
            y.push(rec.f_n[i]);
        }
    }
    let n = rows.len();
    let mut mean = vec![0.0; 4];
    let mut sd = [0.0; 4];
    for r in &rows {
        for k in 0..4 {
            mean[k] += r[k] / n as f64;
        }
    }
    for r in &rows {
        for k in 0..4 {
            sd[k] += (r[k] - mean[k]).powi(2) / n as f64;
        }
    }
    let sd: Vec<f64> = sd.iter().map(|v| if *v > 0.0 { v.sqrt() } else { 1.0 }).collect();
    let fscale = y.iter().fold(0.0f64, |m, v| m.max(v.abs())).max(1e-12);
    let x = Array2::from_shape_fn((n, 4), |(i, k)| (rows[i][k] - mean[k]) / sd[k]);
    let t = Array1::from_iter(y.iter().map(|v| v / fscale));
    let data = Dataset::new(x, t);
    let svm = Svm::<f64, f64>::params()
        .c_svr(s.c, Some(s.epsilon))
        .gaussian_kernel(s.kernel_width)
        .fit(&data)
        .map_err(|e| DamperError::Learn(e.to_string()))?;
    Ok(SvrModel { mean, sd, force_scale_n: fscale, svm, settings: *s, n_train: n })
}

impl SvrModel {
    /// Predicted force at the samples `range` of `rec`.
    pub fn predict_range(&self, rec: &RigRecord, range: std::ops::Range<usize>) -> Vec<f64> {
        let n = range.len();
        let x =
            Array2::from_shape_fn((n, 4), |(i, k)| (feature_row(rec, range.start + i)[k] - self.mean[k]) / self.sd[k]);
        let p: Array1<f64> = self.svm.predict(&x);
        p.iter().map(|v| v * self.force_scale_n).collect()
    }

    /// Checks a regressor read back from a file: four standardised features with positive
    /// finite spreads, a positive force scale, and a finite prediction at the training mean.
    ///
    /// # Errors
    /// The first field that fails; `prefix` is the regressor's path in the file.
    pub fn check(&self, prefix: &str) -> std::result::Result<(), crate::validate::Invalid> {
        let bad =
            |field: &str, message: String| Err(crate::validate::Invalid { field: format!("{prefix}{field}"), message });
        if self.mean.len() != FEATURES.len() || self.sd.len() != FEATURES.len() {
            return bad(
                "mean",
                format!(
                    "expected {} feature means and spreads ({}), found {} and {}",
                    FEATURES.len(),
                    FEATURES.join(", "),
                    self.mean.len(),
                    self.sd.len()
                ),
            );
        }
        if let Some(k) =
            (0..FEATURES.len()).find(|&k| !(self.mean[k].is_finite() && self.sd[k].is_finite() && self.sd[k] > 0.0))
        {
            return bad(
                "sd",
                format!(
                    "{}: expected a finite mean and a positive finite spread, found {} and {}",
                    FEATURES[k], self.mean[k], self.sd[k]
                ),
            );
        }
        if !(self.force_scale_n.is_finite() && self.force_scale_n > 0.0) {
            return bad("force_scale_n", format!("expected a positive finite force, found {}", self.force_scale_n));
        }
        // the support vectors (or the linear hyperplane) must have one entry per feature, or the
        // prediction's inner products do not line up
        let svm = serde_json::to_value(&self.svm).unwrap_or_default();
        let plane = &svm["sep_hyperplane"];
        let dim = plane
            .get("WeightedCombination")
            .or_else(|| plane.get("Linear"))
            .and_then(|m| m.get("dim"))
            .and_then(serde_json::Value::as_array);
        if dim.and_then(|d| d.last()).and_then(serde_json::Value::as_u64) != Some(FEATURES.len() as u64) {
            return bad(
                "svm.sep_hyperplane",
                format!(
                    "expected support vectors of {} features, found dimensions {}",
                    FEATURES.len(),
                    dim.map_or("none".to_owned(), |d| format!("{d:?}"))
                ),
            );
        }
        let origin = Array2::zeros((1, FEATURES.len()));
        let p: Array1<f64> = self.svm.predict(&origin);
        if !p.iter().all(|v| v.is_finite()) {
            return bad("svm", "the support vectors predict a non-finite force at the training mean".into());
        }
        Ok(())
    }

    /// Prediction and metrics over a record's window.
    pub fn evaluate(&self, rec: &RigRecord, w: &Window) -> (Vec<f64>, Metrics) {
        let f = self.predict_range(rec, w.fit.clone());
        let m = compare(&rec.f_n[w.fit.clone()], &f, &rec.x_m[w.fit.clone()], 0..w.fit.len());
        (f, m)
    }
}
