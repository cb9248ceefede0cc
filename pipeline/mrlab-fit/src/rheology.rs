//! Flow-curve models of MR fluids and their fitting.
//!
//! | model | equation | parameters |
//! |---|---|---|
//! | Bingham | τ = τ_y + η_p γ̇ | τ_y [Pa], η_p [Pa·s] |
//! | Herschel-Bulkley | τ = τ_y + K γ̇ⁿ | τ_y [Pa], K [Pa·sⁿ], n [-] |
//! | Casson | √τ = √τ_y + √(η_c γ̇) | τ_y [Pa], η_c [Pa·s] |
//! | bi-viscous (eq. 7.6) | τ = η_r γ̇ for γ̇ < γ̇_c; τ = τ_y + η_p γ̇ above, γ̇_c = τ_y/(η_r − η_p) | τ_y, η_p, η_r |
//!
//! Fits use [`levenberg_marquardt`](crate::levenberg_marquardt) with physical bounds (τ_y ≥ 0,
//! viscosities > 0, 0.05 ≤ n ≤ 3), absolute or relative residuals, and a shear-rate window.

use nalgebra::DMatrix;
use serde::{Deserialize, Serialize};

use crate::stats::GoodnessOfFit;
use crate::{FitError, FitReport, LmSettings, Problem, Result, levenberg_marquardt};

/// A flow-curve model.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize, PartialOrd, Ord)]
#[serde(rename_all = "kebab-case")]
pub enum FlowModel {
    /// τ = τ_y + η_p γ̇.
    Bingham,
    /// τ = τ_y + K γ̇ⁿ.
    HerschelBulkley,
    /// √τ = √τ_y + √(η_c γ̇).
    Casson,
    /// Bi-viscous (regularised Bingham of the thesis's eq. 7.6).
    Biviscous,
}

impl FlowModel {
    /// All models, in report order.
    pub const ALL: [Self; 4] = [Self::Bingham, Self::HerschelBulkley, Self::Casson, Self::Biviscous];

    /// Display name.
    pub fn name(self) -> &'static str {
        match self {
            Self::Bingham => "Bingham",
            Self::HerschelBulkley => "Herschel-Bulkley",
            Self::Casson => "Casson",
            Self::Biviscous => "bi-viscous",
        }
    }

    /// Parameter names and units.
    pub fn params(self) -> &'static [(&'static str, &'static str)] {
        match self {
            Self::Bingham => &[("tau_y", "Pa"), ("eta_p", "Pa·s")],
            Self::HerschelBulkley => &[("tau_y", "Pa"), ("K", "Pa·s^n"), ("n", "-")],
            Self::Casson => &[("tau_y", "Pa"), ("eta_c", "Pa·s")],
            Self::Biviscous => &[("tau_y", "Pa"), ("eta_p", "Pa·s"), ("eta_r", "Pa·s")],
        }
    }

    /// Shear stress [Pa] at shear rate `g` [1/s] (g ≥ 0).
    pub fn stress(self, p: &[f64], g: f64) -> f64 {
        match self {
            Self::Bingham => p[0] + p[1] * g,
            Self::HerschelBulkley => p[0] + p[1] * g.powf(p[2]),
            Self::Casson => (p[0].max(0.0).sqrt() + (p[1].max(0.0) * g).sqrt()).powi(2),
            Self::Biviscous => {
                let gc = p[0] / (p[2] - p[1]).max(1e-300);
                if g < gc { p[2] * g } else { p[0] + p[1] * g }
            }
        }
    }

    /// Gradient of the stress with respect to the parameters.
    fn grad(self, p: &[f64], g: f64, out: &mut [f64]) {
        match self {
            Self::Bingham => {
                out[0] = 1.0;
                out[1] = g;
            }
            Self::HerschelBulkley => {
                let gn = if g > 0.0 { g.powf(p[2]) } else { 0.0 };
                out[0] = 1.0;
                out[1] = gn;
                out[2] = if g > 0.0 { p[1] * gn * g.ln() } else { 0.0 };
            }
            Self::Casson => {
                let a = p[0].max(1e-300).sqrt();
                let b = (p[1].max(1e-300) * g).sqrt();
                let s = a + b;
                out[0] = s / a;
                out[1] = if g > 0.0 { s * g / b } else { 0.0 };
            }
            Self::Biviscous => {
                let gc = p[0] / (p[2] - p[1]).max(1e-300);
                if g < gc {
                    out[0] = 0.0;
                    out[1] = 0.0;
                    out[2] = g;
                } else {
                    out[0] = 1.0;
                    out[1] = g;
                    out[2] = 0.0;
                }
            }
        }
    }

    fn bounds(self) -> (Vec<f64>, Vec<f64>) {
        let inf = f64::INFINITY;
        match self {
            Self::Bingham | Self::Casson => (vec![0.0, 1e-9], vec![inf, inf]),
            Self::HerschelBulkley => (vec![0.0, 1e-12, 0.05], vec![inf, inf, 3.0]),
            Self::Biviscous => (vec![0.0, 1e-9, 1e-9], vec![inf, inf, inf]),
        }
    }
}

impl mrlab_core::Choice for FlowModel {
    const ALL: &'static [Self] = &FlowModel::ALL;
    /// The name a user types (`herschel-bulkley`); [`FlowModel::name`] is the one reports print.
    fn name(self) -> &'static str {
        match self {
            Self::Bingham => "bingham",
            Self::HerschelBulkley => "herschel-bulkley",
            Self::Casson => "casson",
            Self::Biviscous => "biviscous",
        }
    }
    fn aliases(self) -> &'static [&'static str] {
        match self {
            Self::HerschelBulkley => &["hb"],
            Self::Biviscous => &["bi-viscous"],
            _ => &[],
        }
    }
}

/// Residual definition.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Residuals {
    /// `τ_model − τ` [Pa]: weights large stresses.
    Absolute,
    /// `(τ_model − τ)/τ` [-]: equal weight per decade, the usual choice for log-spaced flow curves.
    Relative,
}

impl mrlab_core::Choice for Residuals {
    const ALL: &'static [Self] = &[Self::Relative, Self::Absolute];
    fn name(self) -> &'static str {
        match self {
            Self::Relative => "relative",
            Self::Absolute => "absolute",
        }
    }
    fn about(self) -> &'static str {
        match self {
            Self::Relative => "(τ_model − τ)/τ: equal weight per decade",
            Self::Absolute => "τ_model − τ [Pa]: weights large stresses",
        }
    }
}

mrlab_core::choice_display_from_str!(Residuals);

/// Settings of a flow-curve fit.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct FlowFitSettings {
    /// Model.
    pub model: FlowModel,
    /// Residual definition.
    pub residuals: Residuals,
    /// Shear-rate window `[lo, hi]` [1/s]; points outside are ignored.
    pub rate_window: (f64, f64),
}

impl FlowFitSettings {
    /// Whole range, relative residuals.
    pub fn new(model: FlowModel) -> Self {
        Self { model, residuals: Residuals::Relative, rate_window: (0.0, f64::INFINITY) }
    }
}

/// A fitted parameter with uncertainty.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Param {
    /// Name.
    pub name: String,
    /// Unit.
    pub unit: String,
    /// Estimate.
    pub value: f64,
    /// Standard error.
    pub std_error: f64,
    /// 95 % confidence interval.
    pub ci95: (f64, f64),
}

/// A fitted flow curve.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct FlowFit {
    /// The settings used.
    pub settings: FlowFitSettings,
    /// Parameters with standard errors and intervals.
    pub params: Vec<Param>,
    /// Goodness of fit.
    pub gof: GoodnessOfFit,
    /// The solver report.
    pub report: FitReport,
}

impl FlowFit {
    /// The fitted yield stress [Pa].
    pub fn yield_stress(&self) -> &Param {
        &self.params[0]
    }
    /// Model stress at `g`.
    pub fn predict(&self, g: f64) -> f64 {
        self.settings.model.stress(&self.report.params, g)
    }
}

struct FlowProblem<'a> {
    model: FlowModel,
    rate: &'a [f64],
    stress: &'a [f64],
    relative: bool,
}

impl Problem for FlowProblem<'_> {
    fn n_params(&self) -> usize {
        self.model.params().len()
    }
    fn n_residuals(&self) -> usize {
        self.rate.len()
    }
    fn residuals(&self, p: &[f64], r: &mut [f64]) {
        for i in 0..self.rate.len() {
            let d = self.model.stress(p, self.rate[i]) - self.stress[i];
            r[i] = if self.relative { d / self.stress[i] } else { d };
        }
    }
    fn jacobian(&self, p: &[f64], j: &mut DMatrix<f64>) {
        let mut g = vec![0.0; p.len()];
        for i in 0..self.rate.len() {
            self.model.grad(p, self.rate[i], &mut g);
            let w = if self.relative { 1.0 / self.stress[i] } else { 1.0 };
            for k in 0..p.len() {
                j[(i, k)] = g[k] * w;
            }
        }
    }
}

/// Ordinary least-squares line `y = a + b x`.
fn line(x: &[f64], y: &[f64]) -> (f64, f64) {
    let n = x.len() as f64;
    let mx = x.iter().sum::<f64>() / n;
    let my = y.iter().sum::<f64>() / n;
    let sxy: f64 = x.iter().zip(y).map(|(a, b)| (a - mx) * (b - my)).sum();
    let sxx: f64 = x.iter().map(|a| (a - mx).powi(2)).sum();
    let b = if sxx > 0.0 { sxy / sxx } else { 0.0 };
    (my - b * mx, b)
}

/// Starting values from linearisations (Bingham line, Casson √-line, log-log slope).
fn start(model: FlowModel, g: &[f64], t: &[f64]) -> Vec<f64> {
    let (a, b) = line(g, t);
    let tau0 = a.max(t.iter().copied().fold(f64::INFINITY, f64::min) * 0.5).max(1e-6);
    let eta0 = b.max(1e-6);
    match model {
        FlowModel::Bingham => vec![tau0, eta0],
        FlowModel::HerschelBulkley => vec![tau0, eta0, 1.0],
        FlowModel::Casson => {
            let sg: Vec<f64> = g.iter().map(|v| v.sqrt()).collect();
            let st: Vec<f64> = t.iter().map(|v| v.max(0.0).sqrt()).collect();
            let (ca, cb) = line(&sg, &st);
            vec![(ca.max(1e-3)).powi(2), (cb.max(1e-3)).powi(2)]
        }
        FlowModel::Biviscous => {
            let low = g.iter().zip(t).map(|(a, b)| b / a.max(1e-300)).fold(0.0, f64::max);
            vec![tau0, eta0, (low * 1.5).max(eta0 * 10.0)]
        }
    }
}

/// The points of a measured curve a fit with these residuals can use: finite rate and stress,
/// and a positive stress for relative residuals (readings below the torque resolution come out
/// zero or negative).
pub fn usable_points(rate: &[f64], stress: &[f64], residuals: Residuals) -> (Vec<f64>, Vec<f64>) {
    rate.iter()
        .zip(stress)
        .filter(|(g, t)| g.is_finite() && t.is_finite() && (residuals == Residuals::Absolute || **t > 0.0))
        .map(|(g, t)| (*g, *t))
        .unzip()
}

/// Fits each model to one curve and ranks the fits by AICc (best first); models whose fit
/// fails are returned with their error. `base` gives the residuals and the rate window.
pub fn fit_ranked(
    rate: &[f64],
    stress: &[f64],
    models: &[FlowModel],
    base: &FlowFitSettings,
) -> (Vec<FlowFit>, Vec<(FlowModel, FitError)>) {
    let mut fits = Vec::new();
    let mut failed = Vec::new();
    for &m in models {
        match fit_flow_curve(rate, stress, &FlowFitSettings { model: m, ..*base }) {
            Ok(f) => fits.push(f),
            Err(e) => failed.push((m, e)),
        }
    }
    fits.sort_by(|a, b| a.gof.aicc.total_cmp(&b.gof.aicc));
    (fits, failed)
}

/// Fits a flow curve.
///
/// # Errors
/// [`FitError::Data`] when fewer than `k + 2` points fall in the window or a stress is not
/// positive with relative residuals; solver errors otherwise.
pub fn fit_flow_curve(rate: &[f64], stress: &[f64], s: &FlowFitSettings) -> Result<FlowFit> {
    if rate.len() != stress.len() {
        return Err(FitError::Dimensions(format!("{} shear rates, {} stresses", rate.len(), stress.len())));
    }
    let (g, t): (Vec<f64>, Vec<f64>) = rate
        .iter()
        .zip(stress)
        .filter(|(g, t)| g.is_finite() && t.is_finite() && **g >= s.rate_window.0 && **g <= s.rate_window.1)
        .map(|(g, t)| (*g, *t))
        .unzip();
    let k = s.model.params().len();
    if g.len() < k + 2 {
        return Err(FitError::Data(format!(
            "{} points in the shear-rate window {:?}, need at least {}",
            g.len(),
            s.rate_window,
            k + 2
        )));
    }
    if s.residuals == Residuals::Relative && t.iter().any(|v| *v <= 0.0) {
        return Err(FitError::Data("relative residuals need positive shear stresses".into()));
    }
    let prob = FlowProblem { model: s.model, rate: &g, stress: &t, relative: s.residuals == Residuals::Relative };
    let (lo, hi) = s.model.bounds();
    let settings = LmSettings::new(k).with_bounds(lo, hi);
    // two starts: the linearisation and a Bingham-like start with zero yield stress; keep the best
    let mut best: Option<FitReport> = None;
    let p_a = start(s.model, &g, &t);
    let mut p_b = p_a.clone();
    p_b[0] = t.iter().copied().fold(f64::INFINITY, f64::min).max(1e-6) * 0.9;
    // the second start (yield stress near zero) is needed only when the first fails or ends
    // with the yield stress on its bound
    for (k, p0) in [p_a, p_b].into_iter().enumerate() {
        if k == 1 && best.as_ref().is_some_and(|b| !b.at_bound[0]) {
            break;
        }
        if let Ok(rep) = levenberg_marquardt(&prob, &p0, &settings, &mut ())
            && best.as_ref().is_none_or(|b| rep.ssr < b.ssr)
        {
            best = Some(rep);
        }
    }
    let report = best.ok_or_else(|| FitError::Data("the fit did not converge from any start".into()))?;
    let yhat: Vec<f64> = g.iter().map(|&x| s.model.stress(&report.params, x)).collect();
    let gof = GoodnessOfFit::new(&t, &yhat, report.ssr, k);
    let params = s
        .model
        .params()
        .iter()
        .enumerate()
        .map(|(i, (name, unit))| Param {
            name: (*name).into(),
            unit: (*unit).into(),
            value: report.params[i],
            std_error: report.std_errors[i],
            ci95: report.intervals[i],
        })
        .collect();
    Ok(FlowFit { settings: *s, params, gof, report })
}

/// A joint fit of several field levels of one sample: one yield stress per level, the viscous
/// parameters (η_p; K and n; η_c) shared by all levels.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct GlobalFlowFit {
    /// Model.
    pub model: FlowModel,
    /// Yield stress per level, in input order, with standard errors from the joint covariance.
    pub yield_stress: Vec<Param>,
    /// Shared parameters.
    pub shared: Vec<Param>,
    /// Goodness of fit over all points.
    pub gof: GoodnessOfFit,
    /// Solver report (parameter order: τ_y per level, then shared).
    pub report: FitReport,
}

struct GlobalProblem<'a> {
    model: FlowModel,
    curves: &'a [(Vec<f64>, Vec<f64>)],
    relative: bool,
    m: usize,
}

impl GlobalProblem<'_> {
    fn local(&self, p: &[f64], level: usize) -> Vec<f64> {
        let nl = self.curves.len();
        let mut v = vec![p[level]];
        v.extend_from_slice(&p[nl..]);
        v
    }
}

impl Problem for GlobalProblem<'_> {
    fn n_params(&self) -> usize {
        self.curves.len() + self.model.params().len() - 1
    }
    fn n_residuals(&self) -> usize {
        self.m
    }
    fn residuals(&self, p: &[f64], r: &mut [f64]) {
        let mut i = 0;
        for (l, (g, t)) in self.curves.iter().enumerate() {
            let q = self.local(p, l);
            for (x, y) in g.iter().zip(t) {
                let d = self.model.stress(&q, *x) - y;
                r[i] = if self.relative { d / y } else { d };
                i += 1;
            }
        }
    }
    fn jacobian(&self, p: &[f64], j: &mut DMatrix<f64>) {
        let nl = self.curves.len();
        let k = self.model.params().len();
        let mut gr = vec![0.0; k];
        j.fill(0.0);
        let mut i = 0;
        for (l, (g, t)) in self.curves.iter().enumerate() {
            let q = self.local(p, l);
            for (x, y) in g.iter().zip(t) {
                self.model.grad(&q, *x, &mut gr);
                let w = if self.relative { 1.0 / y } else { 1.0 };
                j[(i, l)] = gr[0] * w;
                for s in 1..k {
                    j[(i, nl + s - 1)] = gr[s] * w;
                }
                i += 1;
            }
        }
    }
}

/// Fits all levels of a sample together (shared viscous parameters).
///
/// # Errors
/// As [`fit_flow_curve`].
pub fn fit_global(curves: &[(Vec<f64>, Vec<f64>)], s: &FlowFitSettings) -> Result<GlobalFlowFit> {
    let filtered: Vec<(Vec<f64>, Vec<f64>)> = curves
        .iter()
        .map(|(g, t)| {
            g.iter()
                .zip(t)
                .filter(|(g, t)| {
                    g.is_finite()
                        && t.is_finite()
                        && **g >= s.rate_window.0
                        && **g <= s.rate_window.1
                        && (**t > 0.0 || s.residuals == Residuals::Absolute)
                })
                .map(|(g, t)| (*g, *t))
                .unzip()
        })
        .collect();
    let m: usize = filtered.iter().map(|c| c.0.len()).sum();
    let nl = filtered.len();
    let k = s.model.params().len();
    // starts: individual fits
    let mut p0 = vec![0.0; nl + k - 1];
    let mut shared_acc = vec![0.0; k - 1];
    let mut used = 0.0;
    for (l, (g, t)) in filtered.iter().enumerate() {
        let f = fit_flow_curve(g, t, s)?;
        p0[l] = f.report.params[0];
        for sidx in 1..k {
            shared_acc[sidx - 1] += f.report.params[sidx];
        }
        used += 1.0;
    }
    for sidx in 0..k - 1 {
        p0[nl + sidx] = shared_acc[sidx] / used;
    }
    if s.model == FlowModel::Biviscous {
        // η_r must exceed η_p
        p0[nl + 1] = p0[nl + 1].max(p0[nl] * 10.0);
    }
    let (lo1, hi1) = s.model.bounds();
    let mut lo = vec![lo1[0]; nl];
    let mut hi = vec![hi1[0]; nl];
    lo.extend_from_slice(&lo1[1..]);
    hi.extend_from_slice(&hi1[1..]);
    let prob = GlobalProblem { model: s.model, curves: &filtered, relative: s.residuals == Residuals::Relative, m };
    let report = levenberg_marquardt(&prob, &p0, &LmSettings::new(nl + k - 1).with_bounds(lo, hi), &mut ())?;
    let mut y = Vec::with_capacity(m);
    let mut yhat = Vec::with_capacity(m);
    for (l, (g, t)) in filtered.iter().enumerate() {
        let q = prob.local(&report.params, l);
        for (x, v) in g.iter().zip(t) {
            y.push(*v);
            yhat.push(s.model.stress(&q, *x));
        }
    }
    let gof = GoodnessOfFit::new(&y, &yhat, report.ssr, nl + k - 1);
    let mk = |i: usize, name: &str, unit: &str| Param {
        name: name.into(),
        unit: unit.into(),
        value: report.params[i],
        std_error: report.std_errors[i],
        ci95: report.intervals[i],
    };
    let yield_stress = (0..nl).map(|l| mk(l, "tau_y", "Pa")).collect();
    let shared = (1..k).map(|sidx| mk(nl + sidx - 1, s.model.params()[sidx].0, s.model.params()[sidx].1)).collect();
    Ok(GlobalFlowFit { model: s.model, yield_stress, shared, gof, report })
}
