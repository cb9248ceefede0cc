//! Yield stress against coil current (or field): the thesis's 4th-order polynomial (Table 4.5)
//! and saturating laws that respect the magnetic saturation of the particles.
//!
//! | law | equation | parameters |
//! |---|---|---|
//! | polynomial of degree d | τ_y = Σ a_k I^k | a_0 … a_d |
//! | tanh | τ_y = τ_0 + τ_s tanh(I / I_s) | τ_0 [Pa], τ_s [Pa], I_s [A] |
//! | tanh + linear | τ_y = τ_0 + τ_s tanh(I / I_s) + c I | τ_0, τ_s, I_s, c [Pa/A] |
//!
//! The polynomial extrapolates badly and can turn down inside the measured range; the tanh
//! laws saturate. [`select_by_aicc`] picks the law with the lowest AICc and reports the Akaike
//! weights, so the choice is explicit.

use nalgebra::DMatrix;
use serde::{Deserialize, Serialize};

use crate::rheology::Param;
use crate::stats::{GoodnessOfFit, akaike_weights, confidence_band, t_quantile};
use crate::{FitError, FitReport, LmSettings, Problem, Result, levenberg_marquardt};

/// A yield-stress law.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum YieldLaw {
    /// Polynomial of the given degree.
    Polynomial(usize),
    /// τ_0 + τ_s tanh(I/I_s).
    Tanh,
    /// τ_0 + τ_s tanh(I/I_s) + c I.
    TanhLinear,
}

impl YieldLaw {
    /// The laws a current sweep is ranked among: the thesis's polynomials (eq. 4.3, 4th and 3rd
    /// order) and the saturating laws a real fluid follows.
    pub const CURRENT_SWEEP: [Self; 4] = [Self::Polynomial(4), Self::Polynomial(3), Self::Tanh, Self::TanhLinear];

    /// Display name.
    pub fn name(self) -> String {
        match self {
            Self::Polynomial(d) => format!("polynomial (degree {d})"),
            Self::Tanh => "saturating tanh".into(),
            Self::TanhLinear => "saturating tanh + linear".into(),
        }
    }

    /// Parameter names.
    pub fn param_names(self) -> Vec<String> {
        match self {
            Self::Polynomial(d) => (0..=d).map(|k| format!("a{k}")).collect(),
            Self::Tanh => vec!["tau_0".into(), "tau_s".into(), "I_s".into()],
            Self::TanhLinear => vec!["tau_0".into(), "tau_s".into(), "I_s".into(), "c".into()],
        }
    }

    /// Value at `x`.
    pub fn eval(self, p: &[f64], x: f64) -> f64 {
        match self {
            Self::Polynomial(_) => p.iter().rev().fold(0.0, |acc, c| acc * x + c),
            Self::Tanh => p[0] + p[1] * (x / p[2]).tanh(),
            Self::TanhLinear => p[0] + p[1] * (x / p[2]).tanh() + p[3] * x,
        }
    }

    fn n(self) -> usize {
        match self {
            Self::Polynomial(d) => d + 1,
            Self::Tanh => 3,
            Self::TanhLinear => 4,
        }
    }
}

/// A fitted yield law.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct YieldFit {
    /// Law.
    pub law: YieldLaw,
    /// Parameters with standard errors and 95 % intervals.
    pub params: Vec<Param>,
    /// Goodness of fit.
    pub gof: GoodnessOfFit,
    /// Solver report.
    pub report: FitReport,
}

impl YieldFit {
    /// Prediction at `x`.
    pub fn eval(&self, x: f64) -> f64 {
        self.law.eval(&self.report.params, x)
    }

    /// 95 % confidence band of the mean curve at `xs`: `(value, lo, hi)`.
    pub fn band(&self, xs: &[f64]) -> Vec<(f64, f64, f64)> {
        let t = t_quantile(0.95, self.report.dof);
        let law = self.law;
        confidence_band(move |x, p| law.eval(p, x), &self.report.params, &self.report.covariance, t, xs)
    }
}

struct LawProblem<'a> {
    law: YieldLaw,
    x: &'a [f64],
    y: &'a [f64],
}

impl Problem for LawProblem<'_> {
    fn n_params(&self) -> usize {
        self.law.n()
    }
    fn n_residuals(&self) -> usize {
        self.x.len()
    }
    fn residuals(&self, p: &[f64], r: &mut [f64]) {
        for i in 0..self.x.len() {
            r[i] = self.law.eval(p, self.x[i]) - self.y[i];
        }
    }
    fn jacobian(&self, p: &[f64], j: &mut DMatrix<f64>) {
        for i in 0..self.x.len() {
            let x = self.x[i];
            match self.law {
                YieldLaw::Polynomial(d) => {
                    let mut v = 1.0;
                    for k in 0..=d {
                        j[(i, k)] = v;
                        v *= x;
                    }
                }
                YieldLaw::Tanh | YieldLaw::TanhLinear => {
                    let th = (x / p[2]).tanh();
                    j[(i, 0)] = 1.0;
                    j[(i, 1)] = th;
                    j[(i, 2)] = -p[1] * (1.0 - th * th) * x / (p[2] * p[2]);
                    if self.law == YieldLaw::TanhLinear {
                        j[(i, 3)] = x;
                    }
                }
            }
        }
    }
}

/// Fits a law to `(x, y)` (x: current [A] or field [A/m], y: yield stress [Pa]).
///
/// # Errors
/// [`FitError::TooFewPoints`] when there are not more points than parameters.
pub fn fit_yield_law(x: &[f64], y: &[f64], law: YieldLaw) -> Result<YieldFit> {
    if x.len() != y.len() {
        return Err(FitError::Dimensions(format!("{} x, {} y", x.len(), y.len())));
    }
    let n = law.n();
    let xmax = x.iter().copied().fold(0.0, f64::max).max(1e-12);
    let ymax = y.iter().copied().fold(0.0, f64::max);
    let ymin = y.iter().copied().fold(f64::INFINITY, f64::min);
    let prob = LawProblem { law, x, y };
    let inf = f64::INFINITY;
    let (p0s, lo, hi): (Vec<Vec<f64>>, Vec<f64>, Vec<f64>) = match law {
        YieldLaw::Polynomial(_) => (vec![vec![0.0; n]], vec![-inf; n], vec![inf; n]),
        YieldLaw::Tanh => (
            [0.25, 0.5, 1.0, 2.0].iter().map(|f| vec![ymin, (ymax - ymin).max(1e-9), f * xmax]).collect(),
            vec![-inf, 0.0, 1e-6 * xmax],
            vec![inf, inf, 100.0 * xmax],
        ),
        YieldLaw::TanhLinear => (
            [0.25, 0.5, 1.0, 2.0].iter().map(|f| vec![ymin, (ymax - ymin).max(1e-9), f * xmax, 0.0]).collect(),
            vec![-inf, 0.0, 1e-6 * xmax, -inf],
            vec![inf, inf, 100.0 * xmax, inf],
        ),
    };
    let settings = LmSettings::new(n).with_bounds(lo, hi);
    let mut best: Option<FitReport> = None;
    let mut last_err = None;
    for p0 in p0s {
        match levenberg_marquardt(&prob, &p0, &settings, &mut ()) {
            Ok(r) => {
                if best.as_ref().is_none_or(|b| r.ssr < b.ssr) {
                    best = Some(r);
                }
            }
            Err(e) => last_err = Some(e),
        }
    }
    let report = match (best, last_err) {
        (Some(b), _) => b,
        (None, Some(e)) => return Err(e),
        (None, None) => return Err(FitError::Data("no start".into())),
    };
    let yhat: Vec<f64> = x.iter().map(|&v| law.eval(&report.params, v)).collect();
    let gof = GoodnessOfFit::new(y, &yhat, report.ssr, n);
    let unit = |k: usize| -> String {
        match law {
            YieldLaw::Polynomial(_) => {
                if k == 0 {
                    "Pa".into()
                } else {
                    format!("Pa/A^{k}")
                }
            }
            _ => ["Pa", "Pa", "A", "Pa/A"][k].into(),
        }
    };
    let params = law
        .param_names()
        .into_iter()
        .enumerate()
        .map(|(k, name)| Param {
            name,
            unit: unit(k),
            value: report.params[k],
            std_error: report.std_errors[k],
            ci95: report.intervals[k],
        })
        .collect();
    Ok(YieldFit { law, params, gof, report })
}

/// Fits every law in `laws` and returns them with their Akaike weights, best (lowest AICc)
/// first. Laws that fail to fit are skipped.
pub fn select_by_aicc(x: &[f64], y: &[f64], laws: &[YieldLaw]) -> Vec<(YieldFit, f64)> {
    let mut fits: Vec<YieldFit> = laws.iter().filter_map(|&l| fit_yield_law(x, y, l).ok()).collect();
    fits.sort_by(|a, b| a.gof.aicc.total_cmp(&b.gof.aicc));
    let w = akaike_weights(&fits.iter().map(|f| f.gof.aicc).collect::<Vec<_>>());
    fits.into_iter().zip(w).collect()
}
