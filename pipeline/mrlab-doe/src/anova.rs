//! Analysis of variance for fitted linear models, and one-way ANOVA.

use nalgebra::{DMatrix, DVector};
use serde::{Deserialize, Serialize};

use crate::model::Term;
use crate::regress::Fit;
use crate::{DoeError, Result, f_sf};

/// Sum-of-squares type.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum SsType {
    /// Sequential: each term adjusted for the terms before it.
    Sequential,
    /// Partial: each term adjusted for all others (Design-Expert's default, on coded factors).
    Partial,
}

impl mrlab_core::Choice for SsType {
    const ALL: &'static [Self] = &[Self::Partial, Self::Sequential];
    fn name(self) -> &'static str {
        match self {
            Self::Partial => "partial",
            Self::Sequential => "sequential",
        }
    }
    fn about(self) -> &'static str {
        match self {
            Self::Partial => "each term adjusted for all others (type III)",
            Self::Sequential => "each term adjusted for the terms before it (type I)",
        }
    }
}

mrlab_core::choice_display_from_str!(SsType);

/// One row of an ANOVA table.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct AnovaRow {
    /// Source (`Model`, `A`, `Residual`, `Lack of Fit`, `Pure Error`, `Cor Total`, `Block`).
    pub source: String,
    /// Sum of squares.
    pub ss: f64,
    /// Degrees of freedom.
    pub df: f64,
    /// Mean square.
    pub ms: f64,
    /// F value (NaN where not applicable).
    pub f: f64,
    /// p-value (NaN where not applicable).
    pub p: f64,
}

/// An ANOVA table with the fit statistics Design-Expert prints beside it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct AnovaTable {
    /// SS type used for the term rows.
    pub ss_type: SsType,
    /// Rows in display order.
    pub rows: Vec<AnovaRow>,
    /// Residual standard deviation.
    pub std_dev: f64,
    /// Mean response.
    pub mean: f64,
    /// CV %.
    pub cv_percent: f64,
    /// R².
    pub r2: f64,
    /// Adjusted R².
    pub adj_r2: f64,
    /// Predicted R².
    pub pred_r2: f64,
    /// Adequate precision.
    pub adeq_precision: f64,
    /// PRESS.
    pub press: f64,
}

impl AnovaTable {
    /// The row with a given source.
    pub fn row(&self, source: &str) -> Option<&AnovaRow> {
        self.rows.iter().find(|r| r.source == source)
    }
}

fn sse_of(x: &DMatrix<f64>, cols: &[usize], y: &DVector<f64>) -> f64 {
    if cols.is_empty() {
        return y.norm_squared();
    }
    let n = x.nrows();
    let mut sub = DMatrix::zeros(n, cols.len());
    for (k, &c) in cols.iter().enumerate() {
        let s = x.column(c).norm().max(f64::MIN_POSITIVE);
        for i in 0..n {
            sub[(i, k)] = x[(i, c)] / s;
        }
    }
    let q = sub.qr().q();
    let proj = &q * (q.transpose() * y);
    (y - proj).norm_squared()
}

/// Groups of runs with identical settings (pure-error groups): indices per group.
pub fn replicate_groups(settings: &[Vec<f64>]) -> Vec<Vec<usize>> {
    let mut groups: Vec<(Vec<u64>, Vec<usize>)> = Vec::new();
    for (i, r) in settings.iter().enumerate() {
        let key: Vec<u64> = r.iter().map(|v| (v + 0.0).to_bits()).collect();
        match groups.iter_mut().find(|g| g.0 == key) {
            Some(g) => g.1.push(i),
            None => groups.push((key, vec![i])),
        }
    }
    groups.into_iter().map(|g| g.1).collect()
}

/// ANOVA of a fit. `x` is the fit's model matrix; `settings` the factor settings (and block)
/// of each run, used to find replicates for the lack-of-fit test.
///
/// # Errors
/// Inconsistent sizes.
pub fn anova(fit: &Fit, x: &DMatrix<f64>, settings: &[Vec<f64>], ss_type: SsType) -> Result<AnovaTable> {
    if x.nrows() != fit.n || settings.len() != fit.n {
        return Err(DoeError::Data("model matrix, settings and fit disagree in size".into()));
    }
    let y = DVector::from_column_slice(&fit.y);
    let all: Vec<usize> = (0..fit.p).collect();
    let sse_full = fit.sse;
    let mse = fit.mse;
    let dfe = fit.df_resid as f64;
    let term_cols = |ti: usize| -> Vec<usize> { fit.ranges[ti].clone().collect() };
    let base_terms: Vec<usize> = fit
        .terms
        .iter()
        .enumerate()
        .filter(|(_, t)| matches!(t, Term::Intercept | Term::Block))
        .map(|(i, _)| i)
        .collect();
    let model_terms: Vec<usize> = (0..fit.terms.len()).filter(|i| !base_terms.contains(i)).collect();
    let mut rows = Vec::new();
    let row = |source: String, ss: f64, df: f64| {
        let ms = ss / df;
        let f = ms / mse;
        AnovaRow { source, ss, df, ms, f, p: f_sf(f, df, dfe) }
    };
    // block row: blocks adjusted for the intercept only (entered first, as Design-Expert does)
    let icols: Vec<usize> =
        fit.terms.iter().enumerate().filter(|(_, t)| **t == Term::Intercept).flat_map(|(i, _)| term_cols(i)).collect();
    let base_cols: Vec<usize> = base_terms.iter().flat_map(|&i| term_cols(i)).collect();
    let sse_base = sse_of(x, &base_cols, &y);
    if let Some(bi) = fit.terms.iter().position(|t| *t == Term::Block).filter(|&bi| !fit.ranges[bi].is_empty()) {
        let ss = sse_of(x, &icols, &y) - sse_base;
        let df = fit.ranges[bi].len() as f64;
        rows.push(AnovaRow { source: "Block".into(), ss, df, ms: ss / df, f: f64::NAN, p: f64::NAN });
    }
    let df_model: usize = model_terms.iter().map(|&i| fit.ranges[i].len()).sum();
    rows.push(row("Model".into(), sse_base - sse_full, df_model as f64));
    let names: Vec<String> = (0..fit.terms.len()).map(|i| term_label(fit, i)).collect();
    match ss_type {
        SsType::Partial => {
            for &ti in &model_terms {
                let cols: Vec<usize> = all.iter().copied().filter(|c| !fit.ranges[ti].contains(c)).collect();
                let ss = sse_of(x, &cols, &y) - sse_full;
                rows.push(row(names[ti].clone(), ss, fit.ranges[ti].len() as f64));
            }
        }
        SsType::Sequential => {
            let mut cols = base_cols.clone();
            let mut prev = sse_base;
            for &ti in &model_terms {
                cols.extend(term_cols(ti));
                let s = sse_of(x, &cols, &y);
                rows.push(row(names[ti].clone(), prev - s, fit.ranges[ti].len() as f64));
                prev = s;
            }
        }
    }
    rows.push(AnovaRow { source: "Residual".into(), ss: sse_full, df: dfe, ms: mse, f: f64::NAN, p: f64::NAN });
    // lack of fit against pure error
    let groups = replicate_groups(settings);
    let pe: f64 = groups
        .iter()
        .map(|g| {
            let m = g.iter().map(|&i| fit.y[i]).sum::<f64>() / g.len() as f64;
            g.iter().map(|&i| (fit.y[i] - m).powi(2)).sum::<f64>()
        })
        .sum();
    let df_pe: usize = groups.iter().map(|g| g.len() - 1).sum();
    let df_lof = fit.df_resid as i64 - df_pe as i64;
    if df_pe > 0 && df_lof > 0 {
        let lof = sse_full - pe;
        let ms_lof = lof / df_lof as f64;
        let ms_pe = pe / df_pe as f64;
        let f = ms_lof / ms_pe;
        rows.push(AnovaRow {
            source: "Lack of Fit".into(),
            ss: lof,
            df: df_lof as f64,
            ms: ms_lof,
            f,
            p: f_sf(f, df_lof as f64, df_pe as f64),
        });
        rows.push(AnovaRow {
            source: "Pure Error".into(),
            ss: pe,
            df: df_pe as f64,
            ms: ms_pe,
            f: f64::NAN,
            p: f64::NAN,
        });
    }
    let cor_total_df = if fit.intercept { fit.n - 1 } else { fit.n } as f64;
    rows.push(AnovaRow {
        source: "Cor Total".into(),
        ss: fit.sst,
        df: cor_total_df,
        ms: f64::NAN,
        f: f64::NAN,
        p: f64::NAN,
    });
    Ok(AnovaTable {
        ss_type,
        rows,
        std_dev: fit.std_dev(),
        mean: fit.mean(),
        cv_percent: fit.cv_percent(),
        r2: fit.r2,
        adj_r2: fit.adj_r2,
        pred_r2: fit.pred_r2(),
        adeq_precision: fit.adequate_precision(),
        press: fit.press,
    })
}

/// Certified-quality one-way ANOVA.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct OneWay {
    /// Between-groups sum of squares.
    pub ss_between: f64,
    /// Within-groups sum of squares.
    pub ss_within: f64,
    /// Between df.
    pub df_between: f64,
    /// Within df.
    pub df_within: f64,
    /// F statistic.
    pub f: f64,
    /// p-value.
    pub p: f64,
    /// R² = SS_between / SS_total.
    pub r2: f64,
    /// Residual standard deviation √MS_within.
    pub residual_sd: f64,
}

/// One-way ANOVA of `values` grouped by `groups` (labels). Two-pass algorithm: group means
/// first, then squared deviations (the stable way the NIST StRD ANOVA sets require).
///
/// # Errors
/// Fewer than two groups or no within-group replication.
pub fn one_way(groups: &[f64], values: &[f64]) -> Result<OneWay> {
    let mut labels: Vec<f64> = groups.to_vec();
    labels.sort_by(f64::total_cmp);
    labels.dedup();
    if labels.len() < 2 || values.len() <= labels.len() {
        return Err(DoeError::Data("one-way ANOVA needs at least two groups with replication".into()));
    }
    let n = values.len() as f64;
    let grand = values.iter().sum::<f64>() / n;
    // refine the grand mean (second pass on the deviations)
    let grand = grand + values.iter().map(|v| v - grand).sum::<f64>() / n;
    let mut ss_between = 0.0;
    let mut ss_within = 0.0;
    for l in &labels {
        let g: Vec<f64> = groups.iter().zip(values).filter(|(a, _)| *a == l).map(|(_, v)| *v).collect();
        let m0 = g.iter().sum::<f64>() / g.len() as f64;
        let m = m0 + g.iter().map(|v| v - m0).sum::<f64>() / g.len() as f64;
        ss_between += g.len() as f64 * (m - grand).powi(2);
        ss_within += g.iter().map(|v| (v - m).powi(2)).sum::<f64>();
    }
    let df_between = (labels.len() - 1) as f64;
    let df_within = n - labels.len() as f64;
    let f = (ss_between / df_between) / (ss_within / df_within);
    Ok(OneWay {
        ss_between,
        ss_within,
        df_between,
        df_within,
        f,
        p: f_sf(f, df_between, df_within),
        r2: ss_between / (ss_between + ss_within),
        residual_sd: (ss_within / df_within).sqrt(),
    })
}

/// The terms kept by [`backward_elimination`] and the terms removed with their p-values.
pub type Elimination = (Vec<Term>, Vec<(Term, f64)>);

/// Backward elimination: repeatedly drop the model term with the largest partial p-value
/// above `alpha_out`, keeping the model hierarchical (a term is not dropped while a
/// higher-order term containing its factors remains) when `hierarchical`.
/// `refit` rebuilds the fit and model matrix for a list of terms.
///
/// Returns the final terms and the list of removed terms with their p-values.
///
/// # Errors
/// Errors of `refit`.
pub fn backward_elimination(
    terms: &[Term],
    alpha_out: f64,
    hierarchical: bool,
    mut refit: impl FnMut(&[Term]) -> Result<(Fit, DMatrix<f64>)>,
    settings: &[Vec<f64>],
) -> Result<Elimination> {
    let mut current = terms.to_vec();
    let mut removed = Vec::new();
    loop {
        let (fit, x) = refit(&current)?;
        let table = anova(&fit, &x, settings, SsType::Partial)?;
        let mut candidates: Vec<(usize, f64)> = Vec::new();
        for (ti, t) in current.iter().enumerate() {
            if matches!(t, Term::Intercept | Term::Block) {
                continue;
            }
            let name = term_label(&fit, ti);
            let Some(r) = table.row(&name) else { continue };
            if hierarchical && contained_in_higher(t, &current) {
                continue;
            }
            candidates.push((ti, r.p));
        }
        let Some(&(worst, p)) = candidates.iter().max_by(|a, b| a.1.total_cmp(&b.1)) else { break };
        if !(p > alpha_out) {
            break;
        }
        removed.push((current.remove(worst), p));
    }
    Ok((current, removed))
}

fn contained_in_higher(t: &Term, all: &[Term]) -> bool {
    let Term::Monomial(f) = t else { return false };
    all.iter().any(|o| {
        if o == t || o.order() <= t.order() {
            return false;
        }
        let Term::Monomial(g) = o else { return false };
        f.iter().all(|(v, tr, p)| g.iter().any(|(w, tw, q)| w == v && tw == tr && q >= p))
    })
}

/// The ANOVA row name of term `i`: `Block` for the block term (which has one column per block
/// after the first, possibly none), otherwise the term's column name.
fn term_label(fit: &Fit, i: usize) -> String {
    if fit.terms[i] == Term::Block {
        return "Block".into();
    }
    fit.ranges.get(i).and_then(|r| fit.column_names.get(r.start)).cloned().unwrap_or_default()
}
