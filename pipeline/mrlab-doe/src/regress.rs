//! Least squares by Householder QR with inference and case diagnostics.

use nalgebra::{DMatrix, DVector};
use serde::{Deserialize, Serialize};

use crate::model::Term;
use crate::{DoeError, Result, t_p, t_q};

/// One estimated coefficient.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Coef {
    /// Term name (`A`, `AB`, `A²`, `Block 2`).
    pub name: String,
    /// Estimate.
    pub estimate: f64,
    /// Standard error.
    pub std_error: f64,
    /// t statistic.
    pub t: f64,
    /// Two-sided p-value.
    pub p: f64,
    /// Confidence interval at the fit's level.
    pub ci: (f64, f64),
    /// Variance inflation factor (NaN for the intercept).
    pub vif: f64,
}

/// Case diagnostics of one run.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CaseDiagnostics {
    /// Observed response.
    pub observed: f64,
    /// Fitted value.
    pub fitted: f64,
    /// Residual `y - ŷ`.
    pub residual: f64,
    /// Leverage `h_ii`.
    pub leverage: f64,
    /// Internally studentized residual.
    pub studentized: f64,
    /// Externally studentized residual (R-student).
    pub ext_studentized: f64,
    /// Cook's distance.
    pub cooks_d: f64,
    /// DFFITS.
    pub dffits: f64,
}

/// Family-wise level of the outlier rule ([`Fit::outlier_limit`]).
pub const OUTLIER_ALPHA: f64 = 0.05;
/// Cook's distance above which a run is flagged as influential ([`Fit::outlier_runs`]).
pub const COOKS_D_LIMIT: f64 = 1.0;

/// A fitted linear model.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Fit {
    /// Terms in model order.
    pub terms: Vec<Term>,
    /// Column names (one per model-matrix column).
    pub column_names: Vec<String>,
    /// Column range of each term.
    pub ranges: Vec<std::ops::Range<usize>>,
    /// Coefficients, one per column.
    pub coefficients: Vec<Coef>,
    /// `(XᵀX)⁻¹`, row-major.
    pub xtx_inv: Vec<Vec<f64>>,
    /// Observations.
    pub n: usize,
    /// Model-matrix columns.
    pub p: usize,
    /// Residual degrees of freedom.
    pub df_resid: usize,
    /// Residual sum of squares.
    pub sse: f64,
    /// Total sum of squares (about the mean with an intercept, about zero without).
    pub sst: f64,
    /// Residual mean square.
    pub mse: f64,
    /// R².
    pub r2: f64,
    /// Adjusted R².
    pub adj_r2: f64,
    /// Whether the model has an intercept.
    pub intercept: bool,
    /// Responses.
    pub y: Vec<f64>,
    /// Case diagnostics.
    pub cases: Vec<CaseDiagnostics>,
    /// PRESS (sum of squared deleted residuals).
    pub press: f64,
    /// Confidence level of the intervals.
    pub confidence: f64,
}

impl Fit {
    /// The outlier limit of the externally studentized residuals (R-student): the Bonferroni
    /// corrected quantile t(1 − [`OUTLIER_ALPHA`]/n two-sided, n − p − 1), Design-Expert's
    /// run-chart limits. The one outlier rule of mrlab (chapter 4's diagnostics and `doe fit`).
    pub fn outlier_limit(&self) -> f64 {
        crate::t_q(1.0 - OUTLIER_ALPHA / self.n as f64, self.df_resid.saturating_sub(1) as f64)
    }

    /// The runs (indices into [`Fit::cases`]) whose R-student exceeds [`Fit::outlier_limit`]
    /// or whose Cook's distance exceeds [`COOKS_D_LIMIT`].
    pub fn outlier_runs(&self) -> Vec<usize> {
        let lim = self.outlier_limit();
        self.cases
            .iter()
            .enumerate()
            .filter(|(_, c)| c.ext_studentized.abs() > lim || c.cooks_d > COOKS_D_LIMIT)
            .map(|(i, _)| i)
            .collect()
    }

    /// Predicted R² = 1 − PRESS / SST.
    pub fn pred_r2(&self) -> f64 {
        1.0 - self.press / self.sst
    }

    /// Residual standard deviation.
    pub fn std_dev(&self) -> f64 {
        self.mse.sqrt()
    }

    /// Mean response.
    pub fn mean(&self) -> f64 {
        self.y.iter().sum::<f64>() / self.n as f64
    }

    /// Coefficient of variation, % (std dev / mean).
    pub fn cv_percent(&self) -> f64 {
        100.0 * self.std_dev() / self.mean().abs()
    }

    /// Design-Expert's adequate precision: range of the fitted values over the mean
    /// prediction standard deviation, `(max ŷ − min ŷ) / sqrt(p σ̂² / n)`; above 4 is adequate.
    pub fn adequate_precision(&self) -> f64 {
        let f: Vec<f64> = self.cases.iter().map(|c| c.fitted).collect();
        let (lo, hi) = f.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |a, v| (a.0.min(*v), a.1.max(*v)));
        (hi - lo) / (self.p as f64 * self.mse / self.n as f64).sqrt()
    }

    /// Prediction at a model-matrix row.
    pub fn predict_row(&self, x: &[f64]) -> f64 {
        x.iter().zip(&self.coefficients).map(|(a, c)| a * c.estimate).sum()
    }

    /// Estimates as a vector.
    pub fn beta(&self) -> Vec<f64> {
        self.coefficients.iter().map(|c| c.estimate).collect()
    }
}

/// Least squares `min ‖Xβ − y‖` by column-equilibrated Householder QR with one step of iterative
/// refinement. Returns β and the scaled `R` factor.
/// β, Q, the scaled R and the column scales of a QR solve.
type QrSolution = (DVector<f64>, DMatrix<f64>, DMatrix<f64>, Vec<f64>);

fn qr_solve(x: &DMatrix<f64>, y: &DVector<f64>, names: &[String]) -> Result<QrSolution> {
    let (n, p) = x.shape();
    let scale: Vec<f64> = (0..p)
        .map(|j| {
            let s = x.column(j).norm();
            if s > 0.0 { s } else { 1.0 }
        })
        .collect();
    let mut xs = x.clone();
    for j in 0..p {
        xs.column_mut(j).scale_mut(1.0 / scale[j]);
    }
    let qr = xs.clone().qr();
    let q = qr.q();
    let r = qr.r();
    let rmax = (0..p).map(|k| r[(k, k)].abs()).fold(0.0, f64::max);
    for k in 0..p {
        if r[(k, k)].abs() <= rmax * 1e-12 {
            return Err(DoeError::RankDeficient { term: names.get(k).cloned().unwrap_or_default() });
        }
    }
    let solve = |rhs: &DVector<f64>| -> Option<DVector<f64>> { r.solve_upper_triangular(&(q.transpose() * rhs)) };
    let mut bs = solve(y).ok_or_else(|| DoeError::RankDeficient { term: String::new() })?;
    // one step of iterative refinement on the residual
    let resid = y - &xs * &bs;
    if let Some(d) = solve(&resid) {
        bs += d;
    }
    let beta = DVector::from_iterator(p, (0..p).map(|j| bs[j] / scale[j]));
    let _ = n;
    Ok((beta, q, r, scale))
}

/// Fits `y` on the model matrix `x` whose columns belong to `terms` (`ranges`).
///
/// # Errors
/// [`DoeError::TooFewRuns`] when `n <= p`; [`DoeError::RankDeficient`] for aliased columns.
pub fn fit(
    x: &DMatrix<f64>,
    y: &[f64],
    terms: &[Term],
    ranges: &[std::ops::Range<usize>],
    column_names: &[String],
    confidence: f64,
) -> Result<Fit> {
    let (n, p) = x.shape();
    if y.len() != n {
        return Err(DoeError::Data(format!("{} responses for {n} runs", y.len())));
    }
    if n <= p {
        return Err(DoeError::TooFewRuns { runs: n, params: p });
    }
    let yv = DVector::from_column_slice(y);
    let (beta, q, r, scale) = qr_solve(x, &yv, column_names)?;
    let fitted = x * &beta;
    let resid = &yv - &fitted;
    let sse = resid.norm_squared();
    let intercept = terms.contains(&Term::Intercept);
    let mean = y.iter().sum::<f64>() / n as f64;
    let sst = if intercept { y.iter().map(|v| (v - mean).powi(2)).sum() } else { y.iter().map(|v| v * v).sum() };
    let df_resid = n - p;
    let mse = sse / df_resid as f64;
    let r2 = 1.0 - sse / sst;
    let df_tot = if intercept { n - 1 } else { n };
    let adj_r2 = 1.0 - (sse / df_resid as f64) / (sst / df_tot as f64);
    // (XᵀX)⁻¹ = D⁻¹ R⁻¹ R⁻ᵀ D⁻¹
    let rinv = r.clone().try_inverse().ok_or_else(|| DoeError::RankDeficient { term: String::new() })?;
    let mut xtx_inv = DMatrix::zeros(p, p);
    let rr = &rinv * rinv.transpose();
    for a in 0..p {
        for b in 0..p {
            xtx_inv[(a, b)] = rr[(a, b)] / (scale[a] * scale[b]);
        }
    }
    // VIF from the correlation matrix of the non-intercept columns
    let icol = ranges.iter().zip(terms).find(|(_, t)| **t == Term::Intercept).map(|(r, _)| r.start);
    let vifs = vif(x, icol);
    let t = t_q(confidence, df_resid as f64);
    let coefficients = (0..p)
        .map(|j| {
            let se = (mse * xtx_inv[(j, j)]).sqrt();
            let tv = beta[j] / se;
            Coef {
                name: column_names[j].clone(),
                estimate: beta[j],
                std_error: se,
                t: tv,
                p: t_p(tv, df_resid as f64),
                ci: (beta[j] - t * se, beta[j] + t * se),
                vif: vifs[j],
            }
        })
        .collect();
    // diagnostics: leverage from the thin Q
    let mut cases = Vec::with_capacity(n);
    let mut press = 0.0;
    for i in 0..n {
        let h: f64 = (0..p).map(|k| q[(i, k)].powi(2)).sum();
        let e = resid[i];
        let si = (mse * (1.0 - h)).sqrt();
        let stud = e / si;
        let s2_i = ((df_resid as f64) * mse - e * e / (1.0 - h)) / (df_resid as f64 - 1.0);
        let ext = e / (s2_i.max(0.0) * (1.0 - h)).sqrt();
        let cook = e * e * h / (p as f64 * mse * (1.0 - h).powi(2));
        press += (e / (1.0 - h)).powi(2);
        cases.push(CaseDiagnostics {
            observed: y[i],
            fitted: fitted[i],
            residual: e,
            leverage: h,
            studentized: stud,
            ext_studentized: ext,
            cooks_d: cook,
            dffits: ext * (h / (1.0 - h)).sqrt(),
        });
    }
    Ok(Fit {
        terms: terms.to_vec(),
        column_names: column_names.to_vec(),
        ranges: ranges.to_vec(),
        coefficients,
        xtx_inv: (0..p).map(|a| (0..p).map(|b| xtx_inv[(a, b)]).collect()).collect(),
        n,
        p,
        df_resid,
        sse,
        sst,
        mse,
        r2,
        adj_r2,
        intercept,
        y: y.to_vec(),
        cases,
        press,
        confidence,
    })
}

/// Variance inflation factors `1/(1 − R_j²)` of every column against the others (intercept
/// excluded; `NaN` for it).
fn vif(x: &DMatrix<f64>, intercept_col: Option<usize>) -> Vec<f64> {
    let (n, p) = x.shape();
    let cols: Vec<usize> = (0..p).filter(|j| Some(*j) != intercept_col).collect();
    let mut out = vec![f64::NAN; p];
    if cols.len() < 2 {
        for &c in &cols {
            out[c] = 1.0;
        }
        return out;
    }
    let k = cols.len();
    let mut z = DMatrix::zeros(n, k);
    for (a, &c) in cols.iter().enumerate() {
        let col = x.column(c);
        let m = if intercept_col.is_some() { col.mean() } else { 0.0 };
        let mut v: Vec<f64> = col.iter().map(|x| x - m).collect();
        let norm = v.iter().map(|x| x * x).sum::<f64>().sqrt();
        if norm > 0.0 {
            for x in &mut v {
                *x /= norm;
            }
        }
        for i in 0..n {
            z[(i, a)] = v[i];
        }
    }
    let c = z.transpose() * &z;
    if let Some(ci) = c.try_inverse() {
        for (a, &col) in cols.iter().enumerate() {
            out[col] = ci[(a, a)];
        }
    }
    out
}

/// Canonical analysis of a second-order model in `k` factors.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Canonical {
    /// Stationary point (coded units).
    pub xs: Vec<f64>,
    /// Predicted response at the stationary point (blocks at their reference level).
    pub y_at_xs: f64,
    /// Eigenvalues of B (ascending).
    pub eigenvalues: Vec<f64>,
    /// `maximum`, `minimum` or `saddle`.
    pub nature: String,
}

/// Stationary point and eigenanalysis of the fitted quadratic: `ŷ = b0 + xᵀb + xᵀBx`,
/// `x_s = −½ B⁻¹ b`.
///
/// # Errors
/// [`DoeError::Model`] when the fit lacks the full second-order terms, or B is singular.
pub fn canonical(fit: &Fit, k: usize) -> Result<Canonical> {
    let find = |t: &Term| fit.terms.iter().position(|x| x == t).map(|i| fit.coefficients[fit.ranges[i].start].estimate);
    let mut b = DVector::zeros(k);
    let mut bm = DMatrix::zeros(k, k);
    for i in 0..k {
        b[i] = find(&Term::var(i)).ok_or_else(|| DoeError::Model(format!("no linear term for factor {i}")))?;
        bm[(i, i)] =
            find(&Term::square(i)).ok_or_else(|| DoeError::Model(format!("no quadratic term for factor {i}")))?;
        for j in i + 1..k {
            let v = find(&Term::product(i, j)).unwrap_or(0.0) / 2.0;
            bm[(i, j)] = v;
            bm[(j, i)] = v;
        }
    }
    let inv =
        bm.clone().try_inverse().ok_or_else(|| DoeError::Model("B is singular: no unique stationary point".into()))?;
    let xs = -0.5 * &inv * &b;
    let b0 = find(&Term::Intercept).unwrap_or(0.0);
    let y_at_xs = b0 + 0.5 * b.dot(&xs);
    let eig = nalgebra::SymmetricEigen::new(bm);
    let mut ev: Vec<f64> = eig.eigenvalues.iter().copied().collect();
    ev.sort_by(f64::total_cmp);
    let nature = if ev.iter().all(|v| *v < 0.0) {
        "maximum"
    } else if ev.iter().all(|v| *v > 0.0) {
        "minimum"
    } else {
        "saddle"
    };
    Ok(Canonical { xs: xs.iter().copied().collect(), y_at_xs, eigenvalues: ev, nature: nature.into() })
}

/// A fitted model that can be saved (`--json`) and evaluated at actual factor settings, e.g. as
/// the objective of `mrlab optimize`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct FittedModel {
    /// Response name.
    pub response: String,
    /// Variable (factor) names, in model order.
    pub variables: Vec<String>,
    /// Coding of each variable `(centre, half range)`: coded = (x − centre) / half. `(0, 1)`
    /// means the model is in actual units.
    pub coding: Vec<(f64, f64)>,
    /// Terms.
    pub terms: Vec<Term>,
    /// Coefficients, one per model-matrix column (no block columns).
    pub coefficients: Vec<f64>,
    /// Response transform the model was fitted on.
    pub transform: crate::transform::Transform,
}

impl FittedModel {
    /// Builds a model from a fit without block terms.
    pub fn from_fit(
        response: &str,
        variables: &[String],
        coding: &[(f64, f64)],
        fit: &Fit,
        transform: crate::transform::Transform,
    ) -> Self {
        Self {
            response: response.into(),
            variables: variables.to_vec(),
            coding: coding.to_vec(),
            terms: fit.terms.clone(),
            coefficients: fit.beta(),
            transform,
        }
    }

    /// Prediction (back-transformed) at actual settings.
    pub fn predict(&self, actual: &[f64]) -> f64 {
        let coded: Vec<f64> = actual.iter().zip(&self.coding).map(|(x, (c, h))| (x - c) / h).collect();
        match crate::model::model_matrix(&self.terms, &[coded], None, &self.variables) {
            Ok((x, _)) => {
                let z: f64 = (0..x.ncols()).map(|j| x[(0, j)] * self.coefficients.get(j).copied().unwrap_or(0.0)).sum();
                self.transform.inverse(z)
            }
            Err(_) => f64::NAN,
        }
    }
}
