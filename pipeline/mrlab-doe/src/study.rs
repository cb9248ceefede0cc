//! One response-surface study of a run table: coding, model matrix, fit, ANOVA, Box-Cox,
//! stationary point and optional backward elimination, as `mrlab doe fit|anova` and the lab
//! run perform it.

use nalgebra::DMatrix;
use serde::Serialize;

use crate::anova::{AnovaTable, SsType, anova, backward_elimination};
use crate::model::{ModelSpec, Term, column_names, model_matrix};
use crate::regress::{Canonical, Fit, FittedModel, canonical, fit};
use crate::transform::{BoxCox, Transform, box_cox};
use crate::{DoeError, Result};

/// How the factors are coded before the fit.
#[derive(Debug, Clone, PartialEq)]
pub enum Coding {
    /// Actual units (coefficients in the factors' units, as Design-Expert's "actual" equation).
    Actual,
    /// From each column's range to ±1, unless the column is already coded (levels symmetric
    /// about 0 with a centre and ±1, such as a CCD with axial points at ±α): then it is kept.
    Data,
    /// Given (low, high) per factor mapped to ±1.
    Ranges(Vec<(f64, f64)>),
}

impl std::fmt::Display for Coding {
    /// As [`Coding`]'s `FromStr` reads it: `actual`, `data` or `LO:HI,LO:HI,...`.
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Self::Actual => f.write_str("actual"),
            Self::Data => f.write_str("data"),
            Self::Ranges(r) => {
                f.write_str(&r.iter().map(|(lo, hi)| format!("{lo}:{hi}")).collect::<Vec<_>>().join(","))
            }
        }
    }
}

impl std::str::FromStr for Coding {
    type Err = String;

    /// Parses `actual`, `data` or `LO:HI,LO:HI,...` (one range per factor, LO below HI).
    fn from_str(s: &str) -> std::result::Result<Self, String> {
        match s.trim().to_ascii_lowercase().as_str() {
            "actual" => Ok(Self::Actual),
            "data" => Ok(Self::Data),
            spec => spec
                .split(',')
                .map(|r| {
                    let (lo, hi) = r
                        .split_once(':')
                        .ok_or_else(|| format!("coding '{}': expected actual, data or LO:HI per factor", r.trim()))?;
                    let num = |x: &str, what: &str| {
                        x.trim().parse::<f64>().ok().filter(|v| v.is_finite()).ok_or_else(|| {
                            format!("coding '{}': {what} '{}' is not a finite number", r.trim(), x.trim())
                        })
                    };
                    let (lo, hi) = (num(lo, "LO")?, num(hi, "HI")?);
                    if lo < hi { Ok((lo, hi)) } else { Err(format!("coding '{}': LO must be below HI", r.trim())) }
                })
                .collect::<std::result::Result<_, String>>()
                .map(Self::Ranges),
        }
    }
}

/// What to fit.
#[derive(Debug, Clone)]
pub struct StudySettings {
    /// Factor names (columns).
    pub factors: Vec<String>,
    /// Response name.
    pub response: String,
    /// Model.
    pub model: ModelSpec,
    /// Coding of the factors.
    pub coding: Coding,
    /// Response transform.
    pub transform: Transform,
    /// ANOVA sums of squares (none: no ANOVA).
    pub anova: Option<SsType>,
    /// Backward elimination at this p-value (hierarchical).
    pub eliminate: Option<f64>,
}

/// The result of a study.
#[derive(Debug, Clone, Serialize)]
pub struct Study {
    /// (centre, half-range) per factor.
    pub coding: Vec<(f64, f64)>,
    /// Per factor, how it was coded.
    pub coding_notes: Vec<String>,
    /// Names the model uses for the factors (letters when coded).
    pub letters: Vec<String>,
    /// Terms of the final model.
    #[serde(skip)]
    pub terms: Vec<Term>,
    /// The regression.
    pub fit: Fit,
    /// ANOVA, when asked for.
    pub anova: Option<AnovaTable>,
    /// Box-Cox profile (positive responses).
    pub box_cox: Option<BoxCox>,
    /// Stationary point of a quadratic model.
    pub canonical: Option<Canonical>,
    /// Terms removed by elimination, with their p-values.
    pub eliminated: Vec<(String, f64)>,
    /// The prediction equation (designs without blocks).
    pub model: Option<FittedModel>,
}

/// The shortest decimal that reads back within 1e-12 of `v` (relative): `12.4`, not
/// `12.399999999999999`, for a centre computed as (lo + hi) / 2.
pub fn short_decimal(v: f64) -> String {
    if !v.is_finite() {
        return v.to_string();
    }
    for p in 0..17 {
        let s = format!("{v:.p$}");
        if s.parse::<f64>().is_ok_and(|r| (r - v).abs() <= 1e-12 * v.abs().max(1e-300)) {
            return s;
        }
    }
    v.to_string()
}

/// A central composite design in actual units: every run is a cube point (each factor at
/// centre ± h), an axial point (one factor at centre ± α h, the others at the centre) or a
/// centre point, with α > 1 the same for every factor. Returns (centre, h) per factor and α;
/// coding the cube to ±1 puts the axial points at ±α, as R's `rsm::coded.data` and
/// Design-Expert do. `None` when the runs are not of that shape.
pub fn detect_ccd(actual: &[Vec<f64>]) -> Option<(Vec<(f64, f64)>, f64)> {
    let k = actual.first()?.len();
    if k < 2 || actual.len() < 2 * k + 1 {
        return None;
    }
    let mut coding = Vec::with_capacity(k);
    let mut alpha = None::<f64>;
    for j in 0..k {
        let mut lv: Vec<f64> = actual.iter().map(|r| r[j]).collect();
        lv.sort_by(f64::total_cmp);
        let (lo, hi) = (lv[0], lv[lv.len() - 1]);
        let tol = 1e-9 * (hi - lo).abs().max(1e-300);
        lv.dedup_by(|a, b| (*a - *b).abs() <= tol);
        if lv.len() != 5 {
            return None;
        }
        let c = lv[2];
        let (h, ah) = (lv[3] - c, lv[4] - c);
        let symmetric = (c - lv[1] - h).abs() <= 1e-6 * h && (c - lv[0] - ah).abs() <= 1e-6 * ah;
        if !(symmetric && h > 0.0 && ah > h * (1.0 + 1e-6)) {
            return None;
        }
        let a = ah / h;
        if alpha.is_some_and(|a0| (a0 - a).abs() > 1e-6 * a0) {
            return None;
        }
        alpha = Some(a);
        coding.push((c, h));
    }
    let alpha = alpha?;
    let (mut cube, mut axial) = (0usize, 0usize);
    for r in actual {
        let z: Vec<f64> = r.iter().zip(&coding).map(|(x, (c, h))| (x - c) / h).collect();
        let near = |a: f64, b: f64| (a - b).abs() <= 1e-6 * b.abs().max(1.0);
        if z.iter().all(|&v| near(v.abs(), 1.0)) {
            cube += 1;
        } else if z.iter().filter(|&&v| near(v.abs(), alpha)).count() == 1
            && z.iter().filter(|&&v| near(v, 0.0)).count() == k - 1
        {
            axial += 1;
        } else if !z.iter().all(|&v| near(v, 0.0)) {
            return None;
        }
    }
    (cube >= 2 && axial >= 2 * k).then_some((coding, alpha))
}

/// Levels symmetric about 0 that include the centre and ±1: a column already in coded units.
pub fn already_coded(col: &[f64]) -> bool {
    let has = |v: f64| col.iter().any(|x| (x - v).abs() < 1e-9);
    let lo = col.iter().copied().fold(f64::INFINITY, f64::min);
    let hi = col.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    has(0.0) && has(1.0) && has(-1.0) && (lo + hi).abs() < 1e-9 && col.iter().all(|x| has(-x))
}

/// Block numbers 1, 2, ... from block labels (sorted label order).
pub fn block_numbers(labels: &[String]) -> Vec<usize> {
    let mut uniq = labels.to_vec();
    uniq.sort();
    uniq.dedup();
    labels.iter().map(|l| uniq.iter().position(|u| u == l).map_or(1, |p| p + 1)).collect()
}

/// Runs a study on the run table `actual` (one row per run, one value per factor), the raw
/// response and optional block numbers.
///
/// # Errors
/// Inconsistent sizes, a transform the response does not allow, a singular model.
pub fn run_study(actual: &[Vec<f64>], y_raw: &[f64], blocks: Option<&[usize]>, s: &StudySettings) -> Result<Study> {
    let k = s.factors.len();
    if k == 0 {
        return Err(DoeError::Model("no factors given".into()));
    }
    if actual.len() != y_raw.len()
        || actual.iter().any(|r| r.len() != k)
        || blocks.is_some_and(|b| b.len() != y_raw.len())
    {
        return Err(DoeError::Data(format!(
            "{} runs of factors, {} responses{}",
            actual.len(),
            y_raw.len(),
            blocks.map_or(String::new(), |b| format!(", {} block labels", b.len()))
        )));
    }
    let y = s.transform.apply(y_raw)?;
    let col = |j: usize| -> Vec<f64> { actual.iter().map(|r| r[j]).collect() };
    let mut notes = Vec::new();
    let ccd =
        if s.coding == Coding::Data && !(0..k).all(|j| already_coded(&col(j))) { detect_ccd(actual) } else { None };
    let coding: Vec<(f64, f64)> = match &s.coding {
        Coding::Actual => vec![(0.0, 1.0); k],
        Coding::Data if ccd.is_some() => {
            let (c, alpha) = ccd.clone().unwrap_or_default();
            for (j, (m, h)) in c.iter().enumerate() {
                let f = &s.factors[j];
                notes.push(format!(
                    "{f}: ({f} − {}) / {} (central composite design: cube at ±1, axial points at ±{})",
                    short_decimal(*m),
                    short_decimal(*h),
                    short_decimal(alpha)
                ));
            }
            c
        }
        Coding::Data => (0..k)
            .map(|j| {
                let c = col(j);
                if already_coded(&c) {
                    notes.push(format!("{}: already coded, kept", s.factors[j]));
                    return (0.0, 1.0);
                }
                let lo = c.iter().copied().fold(f64::INFINITY, f64::min);
                let hi = c.iter().copied().fold(f64::NEG_INFINITY, f64::max);
                let (m, h) = (0.5 * (lo + hi), 0.5 * (hi - lo));
                notes.push(format!(
                    "{}: ({} − {}) / {}",
                    s.factors[j],
                    s.factors[j],
                    short_decimal(m),
                    short_decimal(h)
                ));
                (m, h)
            })
            .collect(),
        Coding::Ranges(r) => {
            if r.len() != k {
                return Err(DoeError::Model(format!("{} coding ranges for {k} factors", r.len())));
            }
            r.iter().map(|(lo, hi)| (0.5 * (lo + hi), 0.5 * (hi - lo))).collect()
        }
    };
    if coding.iter().any(|(_, h)| !(h.abs() > 0.0) || !h.is_finite()) {
        return Err(DoeError::Data("a factor has a single level: it cannot be coded".into()));
    }
    let coded: Vec<Vec<f64>> =
        actual.iter().map(|r| r.iter().zip(&coding).map(|(x, (c, h))| (x - c) / h).collect()).collect();
    // coded factors are lettered A, B, C ... as Design-Expert does, unless a factor is itself
    // called by a letter (a column `A` that is not the first factor would read as another
    // factor): then every term is labelled by the factor names
    let lettered: Vec<String> = (0..k).map(|i| char::from(b'A' + (i % 26) as u8).to_string()).collect();
    let clash = k > 26
        || s.factors.iter().any(|f| f.len() == 1 && f.chars().all(|c| c.is_ascii_uppercase())) && s.factors != lettered;
    let letters: Vec<String> = if s.coding == Coding::Actual || clash { s.factors.clone() } else { lettered };
    let mut terms = s.model.terms(k);
    if blocks.is_some() {
        terms.insert(1, Term::Block);
    }
    let build = |t: &[Term], yv: &[f64]| -> Result<(Fit, DMatrix<f64>)> {
        let (x, r) = model_matrix(t, &coded, blocks, &letters)?;
        let cn = column_names(t, &r, &letters);
        Ok((fit(&x, yv, t, &r, &cn, 0.95)?, x))
    };
    let settings: Vec<Vec<f64>> = coded
        .iter()
        .enumerate()
        .map(|(i, r)| {
            let mut v = r.clone();
            v.push(blocks.map_or(0.0, |b| b[i] as f64));
            v
        })
        .collect();
    let mut eliminated = Vec::new();
    if let Some(alpha) = s.eliminate {
        let (t2, rem) = backward_elimination(&terms, alpha, true, |t| build(t, &y), &settings)?;
        terms = t2;
        eliminated = rem.iter().map(|(t, p)| (t.name(&letters), *p)).collect();
    }
    let (f, x) = build(&terms, &y)?;
    let table = s.anova.map(|ss| anova(&f, &x, &settings, ss)).transpose()?;
    let bc = if y_raw.iter().all(|v| *v > 0.0) {
        let (xr, rr) = model_matrix(&terms, &coded, blocks, &letters)?;
        let cn = column_names(&terms, &rr, &letters);
        box_cox(y_raw, f.df_resid, |z| Ok(fit(&xr, z, &terms, &rr, &cn, 0.95)?.sse)).ok()
    } else {
        None
    };
    let stationary = if s.model == ModelSpec::Quadratic { canonical(&f, k).ok() } else { None };
    let model = if blocks.is_none() {
        Some(FittedModel::from_fit(&s.response, &letters, &coding, &f, s.transform))
    } else {
        None
    };
    Ok(Study {
        coding,
        coding_notes: notes,
        letters,
        terms,
        fit: f,
        anova: table,
        box_cox: bc,
        canonical: stationary,
        eliminated,
        model,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shortest_decimals_read_back_exactly() {
        assert_eq!(short_decimal(0.5 * (11.2 + 13.6)), "12.4");
        assert_eq!(short_decimal(0.5 * (13.6 - 11.2)), "1.2");
        // a repeating decimal stops at the 1e-12 agreement: 12 digits
        assert_eq!(short_decimal(1.0 / 3.0), "0.333333333333");
        assert_eq!(short_decimal(-0.0), "-0");
        assert_eq!(short_decimal(250.0), "250");
    }

    #[test]
    fn a_ccd_is_told_from_a_five_level_grid() {
        // rotatable CCD, 2 factors: 4 cube, 4 axial, 2 centre runs
        let a = std::f64::consts::SQRT_2;
        let mut ccd: Vec<Vec<f64>> = vec![
            vec![-1.0, -1.0],
            vec![1.0, -1.0],
            vec![-1.0, 1.0],
            vec![1.0, 1.0],
            vec![-a, 0.0],
            vec![a, 0.0],
            vec![0.0, -a],
            vec![0.0, a],
            vec![0.0, 0.0],
            vec![0.0, 0.0],
        ];
        for r in &mut ccd {
            r[0] = 10.0 + 2.0 * r[0];
            r[1] = 300.0 + 50.0 * r[1];
        }
        let (c, alpha) = detect_ccd(&ccd).expect("a CCD");
        assert!(
            (alpha - a).abs() < 1e-12 && (c[0].0 - 10.0).abs() < 1e-12 && (c[1].1 - 50.0).abs() < 1e-9,
            "{c:?} {alpha}"
        );
        // a 5 x 5 full grid has five levels too, but its runs are not cube/axial/centre points
        let grid: Vec<Vec<f64>> = (0..25).map(|i| vec![f64::from(i % 5), f64::from(i / 5)]).collect();
        assert!(detect_ccd(&grid).is_none());
    }
}
