//! Equivalent damping against current: the thesis's exponential law `Ceq(I) = a exp(b I)`
//! (eq. 5.8) and the alternatives a user would try, since real dampers saturate as the
//! magnetic circuit does. Each is fitted by Levenberg-Marquardt (weighted by the cycle-to-cycle
//! spread when given) and ranked by AICc.

use serde::{Deserialize, Serialize};

use crate::{DamperError, Result};
use mrlab_fit::{FitReport, LmSettings, Problem, levenberg_marquardt};

/// A law `y(I)`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, PartialOrd, Ord)]
#[serde(rename_all = "snake_case")]
pub enum Law {
    /// `a exp(b I)` (eq. 5.8).
    Exponential,
    /// `a + b I`.
    Linear,
    /// `a + b (1 − exp(−I / I_s))`: saturates at `a + b`.
    SaturatingExponential,
    /// `a + b tanh(I / I_s)`: saturates at `a + b`.
    Tanh,
}

impl Law {
    /// Every law, in report order.
    pub const ALL: [Self; 4] = [Self::Exponential, Self::Linear, Self::SaturatingExponential, Self::Tanh];

    /// Formula text.
    pub fn formula(self) -> &'static str {
        match self {
            Self::Exponential => "a·exp(b·I)",
            Self::Linear => "a + b·I",
            Self::SaturatingExponential => "a + b·(1 − exp(−I/I_s))",
            Self::Tanh => "a + b·tanh(I/I_s)",
        }
    }
    /// Parameter names.
    pub fn param_names(self) -> &'static [&'static str] {
        match self {
            Self::Exponential | Self::Linear => &["a", "b"],
            Self::SaturatingExponential | Self::Tanh => &["a", "b", "I_s"],
        }
    }
    /// `y(I)`.
    pub fn eval(self, p: &[f64], i: f64) -> f64 {
        match self {
            Self::Exponential => p[0] * (p[1] * i).exp(),
            Self::Linear => p[0] + p[1] * i,
            Self::SaturatingExponential => p[0] + p[1] * (1.0 - (-i / p[2]).exp()),
            Self::Tanh => p[0] + p[1] * (i / p[2]).tanh(),
        }
    }
}

struct LawProblem<'a> {
    law: Law,
    i: &'a [f64],
    y: &'a [f64],
    w: &'a [f64],
}

impl Problem for LawProblem<'_> {
    fn n_params(&self) -> usize {
        self.law.param_names().len()
    }
    fn n_residuals(&self) -> usize {
        self.y.len()
    }
    fn residuals(&self, p: &[f64], r: &mut [f64]) {
        for k in 0..self.y.len() {
            r[k] = self.w[k] * (self.law.eval(p, self.i[k]) - self.y[k]);
        }
    }
}

/// One fitted law.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct LawFit {
    /// The law.
    pub law: Law,
    /// The fit (parameters, 95 % intervals, covariance).
    pub fit: FitReport,
    /// Corrected Akaike information criterion (`+inf` when `n ≤ k + 2`, the correction is then
    /// undefined).
    pub aicc: f64,
    /// Akaike information criterion (ranks the laws when AICc is undefined for some of them).
    pub aic: f64,
    /// RMS of the (unweighted) residuals.
    pub rmse: f64,
}

/// Fits every law to `(current, value)` points (`sd`: per-point standard deviations for
/// weighting, e.g. the cycle-to-cycle spread; zeros or `None` mean equal weights) and returns
/// them ranked by AICc (best first; by AIC when there are too few points for AICc, e.g. four
/// currents and a three-parameter law). Laws that fail to converge are left out.
///
/// # Errors
/// [`DamperError::Settings`] with fewer than three points or non-positive values (the
/// exponential law needs `y > 0`).
pub fn fit_laws(current: &[f64], value: &[f64], sd: Option<&[f64]>) -> Result<Vec<LawFit>> {
    let n = current.len();
    if n < 3 || value.len() != n {
        return Err(DamperError::Settings(format!("a law of Ceq against current needs at least 3 points, found {n}")));
    }
    if value.iter().any(|v| !(*v > 0.0)) {
        return Err(DamperError::Settings("Ceq values must be positive".into()));
    }
    let w: Vec<f64> = match sd {
        Some(s) if s.iter().all(|v| *v > 0.0) => s.iter().map(|v| 1.0 / v).collect(),
        _ => vec![1.0; n],
    };
    // start values: log-linear regression for the exponential, line through the ends otherwise
    let (i0, i1) = current.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| (a.min(*v), b.max(*v)));
    let lny: Vec<f64> = value.iter().map(|v| v.ln()).collect();
    let (b_exp, a_exp) = line(current, &lny);
    let (slope, icpt) = line(current, value);
    let ymax = value.iter().fold(0.0f64, |m, v| m.max(*v));
    let span = (i1 - i0).max(1e-12);
    let mut out = Vec::new();
    for law in Law::ALL {
        let (p0, lo, hi): (Vec<f64>, Vec<f64>, Vec<f64>) = match law {
            Law::Exponential => (vec![a_exp.exp(), b_exp], vec![0.0, -1e3], vec![f64::INFINITY, 1e3]),
            Law::Linear => (vec![icpt, slope], vec![f64::NEG_INFINITY; 2], vec![f64::INFINITY; 2]),
            Law::SaturatingExponential | Law::Tanh => (
                vec![icpt + slope * i0, 1.5 * (ymax - (icpt + slope * i0)).max(1e-9), span],
                vec![f64::NEG_INFINITY, f64::NEG_INFINITY, span * 1e-3],
                vec![f64::INFINITY, f64::INFINITY, span * 1e3],
            ),
        };
        let prob = LawProblem { law, i: current, y: value, w: &w };
        let k = p0.len();
        if n <= k {
            continue;
        }
        let settings = LmSettings::new(k).with_bounds(lo, hi);
        let Ok(fit) = levenberg_marquardt(&prob, &p0, &settings, &mut ()) else { continue };
        if !fit.params.iter().all(|v| v.is_finite()) {
            continue;
        }
        let rss: f64 = current.iter().zip(value).map(|(i, y)| (law.eval(&fit.params, *i) - y).powi(2)).sum();
        let wrss = fit.ssr;
        let (nf, kf) = (n as f64, k as f64 + 1.0);
        let aic = nf * (wrss / nf).max(1e-300).ln() + 2.0 * kf;
        let aicc = if nf > kf + 1.0 { aic + 2.0 * kf * (kf + 1.0) / (nf - kf - 1.0) } else { f64::INFINITY };
        out.push(LawFit { law, fit, aicc, aic, rmse: (rss / nf).sqrt() });
    }
    // AICc where it is defined for every law, AIC otherwise (few points)
    if out.iter().all(|f| f.aicc.is_finite()) {
        out.sort_by(|a, b| a.aicc.total_cmp(&b.aicc).then(a.law.cmp(&b.law)));
    } else {
        out.sort_by(|a, b| a.aic.total_cmp(&b.aic).then(a.law.cmp(&b.law)));
    }
    Ok(out)
}

/// Least-squares line `y = a x + b`: returns `(a, b)`.
fn line(x: &[f64], y: &[f64]) -> (f64, f64) {
    let n = x.len() as f64;
    let (mx, my) = (x.iter().sum::<f64>() / n, y.iter().sum::<f64>() / n);
    let sxy: f64 = x.iter().zip(y).map(|(a, b)| (a - mx) * (b - my)).sum();
    let sxx: f64 = x.iter().map(|a| (a - mx).powi(2)).sum();
    let a = if sxx > 0.0 { sxy / sxx } else { 0.0 };
    (a, my - a * mx)
}

impl LawFit {
    /// Value and 95 % confidence band of the law at current `i` (delta method with the fit's
    /// covariance, Student's t with the fit's degrees of freedom). A NaN band where the
    /// covariance is undetermined.
    pub fn band(&self, i: f64) -> (f64, f64, f64) {
        use statrs::distribution::{ContinuousCDF as _, StudentsT};
        let p = &self.fit.params;
        let k = p.len();
        let y = self.law.eval(p, i);
        let mut g = vec![0.0; k];
        for j in 0..k {
            let h = 1e-6 * p[j].abs().max(1e-8);
            let mut q = p.clone();
            q[j] += h;
            let yp = self.law.eval(&q, i);
            q[j] -= 2.0 * h;
            let ym = self.law.eval(&q, i);
            g[j] = (yp - ym) / (2.0 * h);
        }
        let mut var = 0.0;
        for a in 0..k {
            for b in 0..k {
                var += g[a] * self.fit.covariance[a][b] * g[b];
            }
        }
        let t = if self.fit.dof > 0 {
            StudentsT::new(0.0, 1.0, self.fit.dof as f64).map(|d| d.inverse_cdf(0.975)).unwrap_or(f64::NAN)
        } else {
            f64::NAN
        };
        let half = t * var.max(0.0).sqrt();
        (y, y - half, y + half)
    }
}
