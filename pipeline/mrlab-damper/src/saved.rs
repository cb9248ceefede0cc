//! Saved damper models (`--save MODEL.json`): the fitted model with its training data ids
//! (sha256 of each source file), settings and metrics, so that a prediction months later says
//! what it was trained on. Written atomically; read back with format and version checks.

use std::path::Path;

use serde::{Deserialize, Serialize};

use crate::analysis::TestAnalysis;
use crate::identify::{Identified, IdentifySettings, Window, predict, window};
use crate::metrics::Metrics;
use crate::ml::SvrModel;
use crate::validate::Invalid;
use crate::{CommandKind, DamperError, LowPass, Preprocess, Result, RigRecord};

/// `format` field of a saved model.
pub const FORMAT: &str = "mrlab-damper-model";
/// Current format version (2: the training records' preprocessing is recorded; a version-1
/// file was trained on records as read).
pub const FORMAT_VERSION: u32 = 2;

/// One training record.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TrainingRef {
    /// Record id.
    pub id: String,
    /// Source file.
    pub source: String,
    /// SHA-256 of the source file.
    pub sha256: String,
    /// Command range of the record.
    pub command: (f64, f64),
    /// Nominal frequency [Hz].
    pub frequency_hz: Option<f64>,
    /// Nominal amplitude [m].
    pub amplitude_m: Option<f64>,
}

impl TrainingRef {
    /// The reference of a record.
    pub fn of(rec: &RigRecord) -> Self {
        Self {
            id: rec.id.clone(),
            source: rec.source.clone(),
            sha256: rec.sha256.clone(),
            command: rec.command.range(),
            frequency_hz: rec.nominal_frequency_hz,
            amplitude_m: rec.nominal_amplitude_m,
        }
    }
}

/// The fitted model itself.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "type", rename_all = "snake_case")]
pub enum Fitted {
    /// A parametric model.
    Parametric(Box<Identified>),
    /// The support-vector regressor.
    Svr(Box<SvrModel>),
}

/// A saved model file.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SavedModel {
    /// Always [`FORMAT`].
    pub format: String,
    /// Format version.
    pub format_version: u32,
    /// mrlab version that wrote it.
    pub mrlab_version: String,
    /// `per-test` or `global`.
    pub mode: String,
    /// Current or voltage.
    pub command_kind: CommandKind,
    /// Command range of the training data (the model's validity range).
    pub command_range: (f64, f64),
    /// The model.
    pub fitted: Fitted,
    /// Identification settings.
    pub settings: IdentifySettings,
    /// Training records.
    pub training: Vec<TrainingRef>,
    /// How the training records were preprocessed (a record to predict gets the same).
    #[serde(default = "as_read")]
    pub preprocessing: Preprocess,
    /// The low-pass filter the training records carried (their source's, declared at the fit, or
    /// mrlab's): a record to predict gets it unless it carries it ([`SavedModel::prepare`]).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub low_pass: Option<LowPass>,
    /// Metrics on each training record.
    pub metrics: Vec<(String, Metrics)>,
}

/// Version-1 files predate preprocessing: their records were used as read.
fn as_read() -> Preprocess {
    Preprocess::None
}

impl SavedModel {
    /// A model file for a fit on `refs` (non-empty) in `mode` (`per-test` or `global`).
    pub fn new(
        mode: &str,
        refs: &[&RigRecord],
        metrics: Vec<(String, Metrics)>,
        fitted: Fitted,
        settings: &IdentifySettings,
    ) -> Self {
        let command_range = refs
            .iter()
            .map(|r| r.command.range())
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), (c, d)| (a.min(c), b.max(d)));
        Self {
            format: FORMAT.into(),
            format_version: FORMAT_VERSION,
            mrlab_version: env!("CARGO_PKG_VERSION").into(),
            mode: mode.into(),
            command_kind: refs.first().map_or(CommandKind::Current, |r| r.command.kind()),
            command_range,
            metrics,
            fitted,
            settings: settings.clone(),
            training: refs.iter().map(|r| TrainingRef::of(r)).collect(),
            preprocessing: refs.first().and_then(|r| r.preprocessing).map_or(Preprocess::None, |p| p.how),
            low_pass: refs.first().and_then(|r| r.low_pass).map(|l| l.filter),
        }
    }

    /// A record made ready for this model as its training records were: the model's low-pass
    /// filter applied unless the record carries it already, then the model's preprocessing.
    ///
    /// # Errors
    /// [`DamperError::Record`] when the record carries another filter than the training records
    /// (no filter can be undone), or is too short for the model's filter.
    pub fn prepare(&self, rec: RigRecord) -> Result<RigRecord> {
        let rec = match (self.low_pass, rec.low_pass) {
            (Some(f), None) => rec.low_passed(f)?,
            (Some(f), Some(had)) if had.filter != f => {
                return Err(DamperError::record(
                    &rec.source,
                    "force",
                    format!(
                        "the record is {}, the model's training records carried {}: the record cannot be brought onto \
                            the model's footing",
                        had.describe(),
                        f.name()
                    ),
                ));
            }
            _ => rec,
        };
        Ok(rec.preprocessed(self.preprocessing))
    }

    /// Name of the model (`spencer`, `svr`).
    pub fn model_name(&self) -> &'static str {
        match &self.fitted {
            Fitted::Parametric(id) => id.model.name(),
            Fitted::Svr(_) => "svr",
        }
    }

    /// Writes the model as pretty JSON, atomically, after the checks [`Self::load`] makes: a
    /// model that would not read back (a non-finite or absurd fitted value) is not written.
    ///
    /// # Errors
    /// [`DamperError::ModelFile`]: the model fails [`Self::validate`], or I/O failures.
    pub fn save(&self, path: &Path) -> Result<()> {
        self.validate().map_err(|e| DamperError::ModelFile {
            path: path.display().to_string(),
            message: format!("not written: the fitted model would not read back ({e})"),
        })?;
        let mut s = serde_json::to_string_pretty(self)
            .map_err(|e| DamperError::ModelFile { path: path.display().to_string(), message: e.to_string() })?;
        s.push('\n');
        mrlab_core::write_atomic(path, s.as_bytes())
            .map_err(|e| DamperError::ModelFile { path: path.display().to_string(), message: e.to_string() })
    }

    /// Reads a model file.
    ///
    /// # Errors
    /// [`DamperError::ModelFile`] for unreadable files, malformed JSON (with line and column),
    /// another format or a newer version.
    pub fn load(path: &Path) -> Result<Self> {
        let p = path.display().to_string();
        let text = std::fs::read_to_string(path)
            .map_err(|e| DamperError::ModelFile { path: p.clone(), message: format!("cannot read: {e}") })?;
        let head: serde_json::Value = serde_json::from_str(&text).map_err(|e| DamperError::ModelFile {
            path: p.clone(),
            message: format!("line {}, column {}: {e}", e.line(), e.column()),
        })?;
        match head.get("format").and_then(|v| v.as_str()) {
            Some(FORMAT) => {}
            other => {
                return Err(DamperError::ModelFile {
                    path: p,
                    message: format!(
                        "expected \"format\": \"{FORMAT}\", found {}",
                        other.map_or("nothing".to_owned(), |s| format!("\"{s}\""))
                    ),
                });
            }
        }
        let version = head.get("format_version").and_then(serde_json::Value::as_u64).unwrap_or(0);
        if version == 0 || version > u64::from(FORMAT_VERSION) {
            return Err(DamperError::ModelFile {
                path: p,
                message: format!("format_version {version} is not supported (this mrlab reads 1..={FORMAT_VERSION})"),
            });
        }
        let model: Self = serde_json::from_str(&text).map_err(|e| DamperError::ModelFile {
            path: p.clone(),
            message: format!("line {}, column {}: {e}", e.line(), e.column()),
        })?;
        model.validate().map_err(|e| DamperError::ModelFile { path: p, message: e.to_string() })?;
        Ok(model)
    }

    /// Checks a model read back from a file (see [`crate::validate`]): mode, command range,
    /// training records, settings, and the fitted model itself.
    ///
    /// # Errors
    /// The first field that fails.
    pub fn validate(&self) -> std::result::Result<(), Invalid> {
        let bad = |field: &str, message: String| Err(Invalid { field: field.to_owned(), message });
        if self.mode != "per-test" && self.mode != "global" {
            return bad("mode", format!("expected \"per-test\" or \"global\", found \"{}\"", self.mode));
        }
        let (lo, hi) = self.command_range;
        if !(lo.is_finite() && hi.is_finite() && lo <= hi) {
            return bad("command_range", format!("expected two finite numbers, low ≤ high, found [{lo}, {hi}]"));
        }
        if let Some(f) = &self.low_pass
            && let Err(m) = f.check()
        {
            return bad("low_pass", m);
        }
        if self.training.is_empty() {
            return bad("training", "expected the records the model was trained on, found none".into());
        }
        let s = &self.settings;
        if !(1..=10_000).contains(&s.max_cycles) || s.warmup_cycles > 10_000 {
            return bad(
                "settings",
                format!(
                    "expected 1..=10000 cycles and at most 10000 warm-up cycles, found max_cycles {} and warmup_cycles \
                        {}",
                    s.max_cycles, s.warmup_cycles
                ),
            );
        }
        match &self.fitted {
            Fitted::Parametric(id) => {
                crate::validate::check_identified(id, self.command_range, "fitted.")?;
                if id.layout.is_command_dependent() && id.layout.command_unit != self.command_kind.unit() {
                    return bad(
                        "fitted.layout.command_unit",
                        format!(
                            "expected \"{}\" (command_kind), found \"{}\"",
                            self.command_kind.unit(),
                            id.layout.command_unit
                        ),
                    );
                }
                Ok(())
            }
            Fitted::Svr(m) => m.check("fitted."),
        }
    }

    /// Predicts a record over its fit window; warns (fourth value) when the record's command is
    /// outside the training range or of another kind, or when it was not preprocessed as the
    /// training records were (load records with [`SavedModel::preprocessing`]).
    ///
    /// # Errors
    /// [`DamperError::Diverged`] when the predicted force is not finite, naming the first such
    /// sample and its time.
    pub fn predict(
        &self,
        rec: &RigRecord,
        analysis: Option<&TestAnalysis>,
    ) -> Result<(Vec<f64>, Window, Metrics, Vec<String>)> {
        let out = self.predict_unchecked(rec, analysis);
        let (f, w) = (&out.0, &out.1);
        let offset = w.fit.start - w.sim.start;
        if let Some(k) = f.get(offset..offset + w.fit.len()).and_then(|s| s.iter().position(|v| !v.is_finite())) {
            let i = w.fit.start + k;
            return Err(DamperError::Diverged {
                source_name: rec.source.clone(),
                model: self.model_name().to_owned(),
                sample: i + 1,
                time_s: rec.t0_s + i as f64 * rec.dt_s,
                force_n: f[offset + k],
            });
        }
        Ok(out)
    }

    fn predict_unchecked(
        &self,
        rec: &RigRecord,
        analysis: Option<&TestAnalysis>,
    ) -> (Vec<f64>, Window, Metrics, Vec<String>) {
        let mut warnings = Vec::new();
        let (lo, hi) = rec.command.range();
        // 1 % of the training span (of the training command itself for a per-test model): a
        // command read from a file with other rounding is not an extrapolation
        let (a, b) = self.command_range;
        let span = (b - a).abs();
        let tol = 0.01 * if span > 0.0 { span } else { a.abs().max(b.abs()) } + 1e-12;
        if lo < self.command_range.0 - tol || hi > self.command_range.1 + tol {
            warnings.push(format!(
                "{}: command {}..{} {} is outside the training range {}..{} {}: the model extrapolates",
                rec.id,
                lo,
                hi,
                rec.command.kind().unit(),
                self.command_range.0,
                self.command_range.1,
                self.command_kind.unit()
            ));
        }
        if rec.command.kind() != self.command_kind {
            warnings.push(format!(
                "{}: the record's command is a {} but the model was trained on {}",
                rec.id,
                rec.command.kind().unit(),
                self.command_kind.unit()
            ));
        }
        let how = rec.preprocessing.map_or(Preprocess::None, |p| p.how);
        if how != self.preprocessing {
            warnings.push(format!(
                "{}: preprocessed as '{}' but the model's training records were '{}' ({})",
                rec.id,
                how.name(),
                self.preprocessing.name(),
                self.preprocessing.describe()
            ));
        }
        let carried = rec.low_pass.map(|l| l.filter);
        if carried != self.low_pass {
            warnings.push(format!(
                "{}: the record {} but the model's training records carried {} (prepare records with \
                    SavedModel::prepare)",
                rec.id,
                rec.low_pass.map_or_else(|| "carries no filter".to_owned(), |l| format!("is {}", l.describe())),
                self.low_pass.map_or_else(|| "none".to_owned(), |f| f.name())
            ));
        }
        match &self.fitted {
            Fitted::Parametric(id) => {
                let (f, w, m) = predict(id, rec, analysis, &self.settings);
                (f, w, m, warnings)
            }
            Fitted::Svr(svr) => {
                let w = window(rec, analysis, self.settings.max_cycles, self.settings.warmup_cycles);
                let (f, m) = svr.evaluate(rec, &w);
                // report forces over the simulated range for a uniform interface
                let mut full = vec![f64::NAN; w.sim.len()];
                for (k, v) in f.iter().enumerate() {
                    full[w.fit.start - w.sim.start + k] = *v;
                }
                (full, w, m, warnings)
            }
        }
    }
}
