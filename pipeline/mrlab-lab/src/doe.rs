//! DOE run tables in a lab folder: `lab.toml` at the folder's root says which columns are the
//! factors and which the response (a run table does not say it itself).
//!
//! ```toml
//! [[doe]]
//! file = "doe/ccd.csv"      # relative to the lab folder
//! factors = ["x1", "x2"]
//! response = "y"
//! block = "block"           # optional
//! model = "quadratic"       # linear | 2fi | quadratic (default)
//! coding = "data"           # data (default) | actual
//! transform = "none"        # none | log10 | ln | sqrt | inverse
//! ```

use std::path::Path;

use mrlab_doe::anova::SsType;
use mrlab_doe::model::ModelSpec;
use mrlab_doe::study::{Coding, StudySettings, block_numbers, run_study};
use mrlab_doe::transform::Transform;
use serde::Deserialize;

use crate::results::{DoeStudy, Estimate, ModelResult, opt};
use crate::{LabError, Result};

/// The lab folder's settings file.
pub const LAB_TOML: &str = "lab.toml";

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct LabToml {
    #[serde(default)]
    doe: Vec<DoeEntry>,
}

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct DoeEntry {
    pub file: String,
    pub factors: Vec<String>,
    pub response: String,
    #[serde(default)]
    pub block: Option<String>,
    #[serde(default = "quadratic")]
    pub model: String,
    #[serde(default = "data")]
    pub coding: String,
    #[serde(default = "none")]
    pub transform: String,
}

fn quadratic() -> String {
    "quadratic".into()
}
fn data() -> String {
    "data".into()
}
fn none() -> String {
    "none".into()
}

/// Reads `lab.toml` (none: no DOE studies).
///
/// # Errors
/// Malformed TOML or unknown keys, naming the file, line and column.
pub(crate) fn read(dir: &Path) -> Result<Vec<DoeEntry>> {
    let p = dir.join(LAB_TOML);
    let Ok(text) = std::fs::read_to_string(&p) else { return Ok(Vec::new()) };
    let t: LabToml = toml::from_str(&text).map_err(|e| {
        let (line, col) = e.span().map_or((1, 1), |s| {
            let before = &text[..s.start.min(text.len())];
            (before.matches('\n').count() + 1, before.rsplit('\n').next().map_or(0, str::len) + 1)
        });
        LabError::Settings(format!("{}:{line}:{col}: {}", p.display(), e.message()))
    })?;
    for d in &t.doe {
        if d.factors.is_empty() {
            return Err(LabError::Settings(format!("{}: [[doe]] for {}: factors is empty", p.display(), d.file)));
        }
        if !matches!(d.model.as_str(), "linear" | "2fi" | "quadratic") {
            return Err(LabError::Settings(format!(
                "{}: [[doe]] for {}: model '{}' (expected linear, 2fi or quadratic)",
                p.display(),
                d.file,
                d.model
            )));
        }
        if !matches!(d.coding.as_str(), "data" | "actual") {
            return Err(LabError::Settings(format!(
                "{}: [[doe]] for {}: coding '{}' (expected data or actual)",
                p.display(),
                d.file,
                d.coding
            )));
        }
    }
    Ok(t.doe)
}

/// Fits one study; a failure is the study's error text (the run goes on).
pub(crate) fn study(dir: &Path, d: &DoeEntry) -> std::result::Result<DoeStudy, String> {
    let path = dir.join(&d.file);
    let t = mrlab_ingest::read_raw_table(&path).map_err(|e| e.to_string())?;
    let cols: Vec<Vec<f64>> = d
        .factors
        .iter()
        .map(|n| t.column(&path, n))
        .collect::<std::result::Result<_, _>>()
        .map_err(|e| e.to_string())?;
    let y = t.column(&path, &d.response).map_err(|e| e.to_string())?;
    let actual: Vec<Vec<f64>> = (0..y.len()).map(|i| cols.iter().map(|c| c[i]).collect()).collect();
    let blocks = match &d.block {
        Some(b) => {
            let c = t.names.iter().position(|n| n == b).ok_or_else(|| {
                format!("{}: no block column '{b}' (columns: {})", path.display(), t.names.join(", "))
            })?;
            Some(block_numbers(&t.text.iter().map(|r| r[c].clone()).collect::<Vec<_>>()))
        }
        None => None,
    };
    let transform = match d.transform.as_str() {
        "none" => Transform::None,
        "log10" => Transform::Log10,
        "ln" => Transform::Ln,
        "sqrt" => Transform::Sqrt,
        "inverse" => Transform::Inverse,
        o => return Err(format!("transform '{o}' (expected none, log10, ln, sqrt or inverse)")),
    };
    let model = match d.model.as_str() {
        "linear" => ModelSpec::Linear,
        "2fi" => ModelSpec::TwoFactorInteraction,
        _ => ModelSpec::Quadratic,
    };
    let s = StudySettings {
        factors: d.factors.clone(),
        response: d.response.clone(),
        model,
        coding: if d.coding == "actual" { Coding::Actual } else { Coding::Data },
        transform,
        anova: Some(SsType::Partial),
        eliminate: None,
    };
    let st = run_study(&actual, &y, blocks.as_deref(), &s).map_err(|e| format!("{}: {e}", path.display()))?;
    let f = &st.fit;
    let params = f
        .coefficients
        .iter()
        .map(|c| Estimate {
            name: c.name.clone(),
            unit: String::new(),
            value: c.estimate,
            std_error: opt(c.std_error),
            lo: opt(c.ci.0),
            hi: opt(c.ci.1),
        })
        .collect();
    Ok(DoeStudy {
        file: d.file.clone(),
        key: format!("DOE: {} ~ {}", d.response, d.file),
        response: d.response.clone(),
        factors: d.factors.iter().zip(&st.letters).map(|(f, l)| format!("{l} = {f}")).collect(),
        coding: st.coding_notes.clone(),
        fit: ModelResult {
            model: d.model.clone(),
            params,
            n: f.coefficients.len(),
            rmse: opt(f.std_dev()),
            r2: opt(f.r2),
            aicc: None,
            weight: None,
            nrmse: None,
        },
        p_values: f.coefficients.iter().map(|c| (c.name.clone(), c.p)).collect(),
        adj_r2: opt(f.adj_r2),
        pred_r2: opt(f.pred_r2()),
        df_resid: f.df_resid,
        anova: st
            .anova
            .as_ref()
            .map(|a| a.rows.iter().map(|r| (r.source.clone(), r.ss, r.df, opt(r.ms), opt(r.f), opt(r.p))).collect())
            .unwrap_or_default(),
    })
}
