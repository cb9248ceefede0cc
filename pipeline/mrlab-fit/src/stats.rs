//! Goodness-of-fit and information criteria.

use serde::{Deserialize, Serialize};

/// Goodness of fit of a model to `n` observations with `k` fitted parameters.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct GoodnessOfFit {
    /// Observations.
    pub n: usize,
    /// Fitted parameters.
    pub k: usize,
    /// Residual sum of squares (of the residuals the fit minimised).
    pub ssr: f64,
    /// Root mean square of the *absolute* residuals `y - ŷ` (in the response's unit).
    pub rmse: f64,
    /// Coefficient of determination `1 - SS_res / SS_tot` on the absolute residuals.
    pub r2: f64,
    /// Small-sample corrected Akaike criterion (Gaussian likelihood, `k + 1` parameters
    /// counting the residual variance).
    pub aicc: f64,
    /// Bayesian information criterion (same likelihood).
    pub bic: f64,
}

impl GoodnessOfFit {
    /// Computes the statistics from observations, predictions and the minimised SSR.
    ///
    /// `ssr` is the objective the fit minimised (absolute or relative residuals); AICc and BIC
    /// are computed from it, so they compare models fitted with the same residual definition
    /// to the same data.
    pub fn new(y: &[f64], yhat: &[f64], ssr: f64, k: usize) -> Self {
        let n = y.len();
        let mean = y.iter().sum::<f64>() / n as f64;
        let ss_tot: f64 = y.iter().map(|v| (v - mean).powi(2)).sum();
        let ss_res: f64 = y.iter().zip(yhat).map(|(a, b)| (a - b).powi(2)).sum();
        let nf = n as f64;
        let kk = (k + 1) as f64;
        let ll_term = nf * (ssr / nf).max(f64::MIN_POSITIVE).ln();
        let aicc = if nf - kk - 1.0 > 0.0 {
            ll_term + 2.0 * kk + 2.0 * kk * (kk + 1.0) / (nf - kk - 1.0)
        } else {
            f64::INFINITY
        };
        Self { n, k, ssr, rmse: (ss_res / nf).sqrt(), r2: 1.0 - ss_res / ss_tot, aicc, bic: ll_term + kk * nf.ln() }
    }
}

/// Akaike weights `exp(-Δ/2) / Σ exp(-Δ/2)` of a set of AICc values.
pub fn akaike_weights(aicc: &[f64]) -> Vec<f64> {
    let best = aicc.iter().copied().fold(f64::INFINITY, f64::min);
    let w: Vec<f64> = aicc.iter().map(|a| (-(a - best) / 2.0).exp()).collect();
    let s: f64 = w.iter().sum();
    w.iter().map(|v| v / s).collect()
}

/// Two-sided Student-t quantile for a confidence level (e.g. 0.95) and `dof` degrees of freedom.
pub fn t_quantile(confidence: f64, dof: usize) -> f64 {
    use statrs::distribution::{ContinuousCDF as _, StudentsT};
    StudentsT::new(0.0, 1.0, dof.max(1) as f64).map(|d| d.inverse_cdf(0.5 + confidence / 2.0)).unwrap_or(f64::NAN)
}

/// Confidence band of a fitted curve `f(x; p)` by the delta method: `f ± t sqrt(gᵀ C g)` with
/// `g = ∂f/∂p` by central differences. Returns `(f, lo, hi)` at each `x`.
pub fn confidence_band(
    f: impl Fn(f64, &[f64]) -> f64,
    p: &[f64],
    cov: &[Vec<f64>],
    t: f64,
    xs: &[f64],
) -> Vec<(f64, f64, f64)> {
    let n = p.len();
    xs.iter()
        .map(|&x| {
            let y = f(x, p);
            let mut g = vec![0.0; n];
            let mut pp = p.to_vec();
            for k in 0..n {
                let h = f64::EPSILON.cbrt() * p[k].abs().max(1e-6);
                pp[k] = p[k] + h;
                let a = f(x, &pp);
                pp[k] = p[k] - h;
                let b = f(x, &pp);
                pp[k] = p[k];
                g[k] = (a - b) / (2.0 * h);
            }
            let mut var = 0.0;
            for a in 0..n {
                for b in 0..n {
                    let c = cov[a][b];
                    if c.is_finite() {
                        var += g[a] * c * g[b];
                    }
                }
            }
            let hw = t * var.max(0.0).sqrt();
            (y, y - hw, y + hw)
        })
        .collect()
}
