//! The damper study: what every front end (`mrlab fit damper`, `mrlab lab`, chapter 5) runs on a
//! set of rig records, in one place.
//!
//! 1. per test: every model of [`StudySettings::per_test`] identified on each record alone;
//! 2. global: one command-dependent model per kind of [`StudySettings::global`], over the
//!    records of the most common command kind, started from their per-test fits (or refined
//!    from a warm start the [`StudyCache`] keeps from an earlier run);
//! 3. cross-validation: each global model of [`StudySettings::cross_validated`] refitted
//!    without each group of records ([`GroupKey`]) and scored on the group;
//! 4. the data-driven regressor ([`crate::ml`]) trained on the same records, scored in sample
//!    and on the same groups.
//!
//! Every fit is an independent, seeded unit of work: the study runs the units of each stage on
//! every core ([`mrlab_core::par::par_map`]) and the results do not depend on the number of
//! cores or on which units a cache supplied. The study computes; saving a model file, printing
//! and reporting are the callers'.

use serde::{Deserialize, Serialize};

use crate::analysis::TestAnalysis;
use crate::identify::{
    Fold, Identified, IdentifySettings, cross_validate, identify, identify_global, refine_global, window,
};
use crate::metrics::{Metrics, median};
use crate::ml::{SvrModel, SvrSettings, train};
use crate::model::{Layout, ModelKind};
use crate::rig::{GroupKey, groups};
use crate::{Command, DamperError, Result, RigRecord};

/// What a study runs.
#[derive(Debug, Clone, PartialEq)]
pub struct StudySettings {
    /// Identification settings shared by every fit.
    pub identify: IdentifySettings,
    /// Models fitted per test.
    pub per_test: Vec<ModelKind>,
    /// Models fitted globally (each must be among [`Self::per_test`]: the per-test fits start it).
    pub global: Vec<ModelKind>,
    /// Global models that are cross-validated.
    pub cross_validated: Vec<ModelKind>,
    /// How records are grouped for cross-validation: each key gives its own set of folds.
    pub cv: Vec<GroupKey>,
    /// Train the data-driven regressor on the training records (scored on the same folds).
    pub svr: Option<SvrSettings>,
    /// Fewest records of one command kind for a global model.
    pub min_global_records: usize,
    /// Any fit that fails is an error (otherwise a warning, and the model's global fit is skipped).
    pub strict: bool,
    /// Prefix of the progress labels (`chapter 5: `, `lab: `).
    pub progress_prefix: String,
}

impl Default for StudySettings {
    fn default() -> Self {
        Self {
            identify: IdentifySettings::default(),
            per_test: Vec::new(),
            global: Vec::new(),
            cross_validated: Vec::new(),
            cv: Vec::new(),
            svr: None,
            min_global_records: 1,
            strict: true,
            progress_prefix: String::new(),
        }
    }
}

impl StudySettings {
    /// Checks that the stages fit together.
    ///
    /// # Errors
    /// [`DamperError::Settings`] for a global model without its per-test fits, a cross-validated
    /// model that is not fitted globally, or cross-validation without a grouping key.
    pub fn check(&self) -> Result<()> {
        for m in &self.global {
            if !self.per_test.contains(m) {
                return Err(DamperError::Settings(format!(
                    "a global {} model starts from its per-test fits: add it to the per-test models",
                    m.name()
                )));
            }
        }
        for m in &self.cross_validated {
            if !self.global.contains(m) {
                return Err(DamperError::Settings(format!(
                    "cross-validating {} needs it among the global models",
                    m.name()
                )));
            }
        }
        if !self.cross_validated.is_empty() && self.cv.is_empty() {
            return Err(DamperError::Settings(
                "cross-validation needs a grouping key (condition, frequency, amplitude or current)".into(),
            ));
        }
        Ok(())
    }
}

/// How a global model was obtained.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum How {
    /// Searched from the per-test fits.
    Search,
    /// Refined from an earlier run's model (the cache's warm start).
    Refined,
    /// Taken whole from the cache.
    Reused,
}

impl How {
    /// `search`, `refined`, `reused`.
    pub fn name(self) -> &'static str {
        match self {
            Self::Search => "search",
            Self::Refined => "refined",
            Self::Reused => "reused",
        }
    }
}

/// The folds of one grouping key.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct KeyedFolds<T> {
    /// The grouping key.
    pub key: GroupKey,
    /// One fold per group, in order of the group's first record.
    pub folds: Vec<T>,
}

/// A global model with its cross-validation.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct GlobalFit {
    /// The fitted model.
    pub identified: Identified,
    /// Folds for each key of [`StudySettings::cv`] (empty when not cross-validated).
    pub folds: Vec<KeyedFolds<Fold>>,
    /// How it was obtained.
    pub how: How,
}

impl GlobalFit {
    /// The folds of one key (empty when that key was not run).
    pub fn folds_by(&self, key: GroupKey) -> &[Fold] {
        self.folds.iter().find(|f| f.key == key).map_or(&[], |f| f.folds.as_slice())
    }
}

/// A held-out group scored by the regressor.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SvrFold {
    /// The group's label.
    pub label: String,
    /// Median NRMSE over the group's records.
    pub median_nrmse: f64,
}

/// The data-driven regressor of a study.
#[derive(Debug, Clone, PartialEq)]
pub struct SvrFit {
    /// The model trained on every training record.
    pub model: SvrModel,
    /// Its metrics on each training record (in sample), over the identification window.
    pub metrics: Vec<(String, Metrics)>,
    /// Folds for each key of [`StudySettings::cv`].
    pub folds: Vec<KeyedFolds<SvrFold>>,
}

impl SvrFit {
    /// The folds of one key.
    pub fn folds_by(&self, key: GroupKey) -> &[SvrFold] {
        self.folds.iter().find(|f| f.key == key).map_or(&[], |f| f.folds.as_slice())
    }
}

/// The per-test fits of one model, one per record (`None` where the fit failed and the study
/// is not strict).
#[derive(Debug, Clone, PartialEq)]
pub struct PerTest {
    /// The model.
    pub model: ModelKind,
    /// One fit per record, in record order.
    pub fits: Vec<Option<Identified>>,
}

impl PerTest {
    /// Every fit, when every record was fitted.
    pub fn complete(&self) -> Option<Vec<&Identified>> {
        self.fits.iter().map(Option::as_ref).collect()
    }
}

/// What a study found.
#[derive(Debug, Clone, PartialEq)]
pub struct Study {
    /// Per-test fits, in the order of [`StudySettings::per_test`].
    pub per_test: Vec<PerTest>,
    /// Indices of the records the global models and the regressor were trained on.
    pub training: Vec<usize>,
    /// Command unit of the training records (`A` or `V`).
    pub command_unit: &'static str,
    /// Global models, in the order of [`StudySettings::global`] (a model whose per-test fits
    /// are incomplete is missing, with a warning).
    pub global: Vec<(ModelKind, GlobalFit)>,
    /// The regressor, when asked for and there are training records.
    pub svr: Option<SvrFit>,
    /// What the study could not do (failed fits, skipped stages), in the order found.
    pub warnings: Vec<String>,
}

impl Study {
    /// The per-test fits of a model.
    pub fn per_test_of(&self, model: ModelKind) -> Option<&PerTest> {
        self.per_test.iter().find(|p| p.model == model)
    }

    /// The global fit of a model.
    pub fn global_of(&self, model: ModelKind) -> Option<&GlobalFit> {
        self.global.iter().find(|g| g.0 == model).map(|g| &g.1)
    }
}

/// An error a cache could not hide (a write that failed).
pub type CacheError = Box<dyn std::error::Error + Send + Sync>;

/// Work an incremental front end (the lab) keeps between runs. Every method has a default that
/// caches nothing; [`NoCache`] is that.
pub trait StudyCache {
    /// A per-test fit of `model` on `rec` from an earlier run.
    fn per_test(&mut self, _model: ModelKind, _rec: &RigRecord) -> Option<Identified> {
        None
    }
    /// Stores a per-test fit.
    ///
    /// # Errors
    /// The cache could not be written.
    fn put_per_test(
        &mut self,
        _model: ModelKind,
        _rec: &RigRecord,
        _fit: &Identified,
    ) -> std::result::Result<(), CacheError> {
        Ok(())
    }
    /// A global fit of `model` over exactly `training`, in `unit`, with or without its folds.
    fn global(
        &mut self,
        _model: ModelKind,
        _unit: &str,
        _cross_validated: bool,
        _training: &[&RigRecord],
    ) -> Option<GlobalFit> {
        None
    }
    /// Stores a global fit.
    ///
    /// # Errors
    /// The cache could not be written.
    fn put_global(
        &mut self,
        _model: ModelKind,
        _unit: &str,
        _cross_validated: bool,
        _training: &[&RigRecord],
        _fit: &GlobalFit,
    ) -> std::result::Result<(), CacheError> {
        Ok(())
    }
    /// The last global model of `model` in `unit` (whatever it was trained on): the start of a
    /// refinement.
    fn warm_start(&mut self, _model: ModelKind, _unit: &str) -> Option<Identified> {
        None
    }
    /// Keeps the last global model of `model` in `unit`.
    ///
    /// # Errors
    /// The cache could not be written.
    fn set_warm_start(
        &mut self,
        _model: ModelKind,
        _unit: &str,
        _fit: &Identified,
    ) -> std::result::Result<(), CacheError> {
        Ok(())
    }
}

/// A study without memory.
#[derive(Debug, Clone, Copy, Default)]
pub struct NoCache;

impl StudyCache for NoCache {}

fn cache_err(e: CacheError) -> DamperError {
    DamperError::Cache(e.to_string())
}

/// Runs the study on `pairs` (each record with its cycle analysis, `None` for records fitted
/// whole).
///
/// # Errors
/// Inconsistent settings; with [`StudySettings::strict`], the first fit that fails (in record
/// order); a cache that cannot be written; a worker that panicked.
pub fn run_study(
    pairs: &[(&RigRecord, Option<&TestAnalysis>)],
    s: &StudySettings,
    cache: &mut dyn StudyCache,
    progress: &mut dyn mrlab_core::Progress,
) -> Result<Study> {
    s.check()?;
    let id_s = &s.identify;
    let pre = &s.progress_prefix;
    let mut warnings = Vec::new();
    // the training records: the most common command kind (the last of equally common ones)
    let mut by_kind: std::collections::BTreeMap<&'static str, Vec<usize>> = std::collections::BTreeMap::new();
    for (i, (r, _)) in pairs.iter().enumerate() {
        by_kind.entry(r.command.kind().unit()).or_default().push(i);
    }
    let (command_unit, training) = by_kind.into_iter().max_by_key(|(_, v)| v.len()).unwrap_or(("A", Vec::new()));
    // one model describes one kind of data: records that carry different filters (a raw DAQ
    // record beside its authors' moving-averaged files) cannot train it together
    if (!s.global.is_empty() || s.svr.is_some())
        && let Some((a, b)) = training
            .iter()
            .map(|&i| pairs[i].0)
            .collect::<Vec<_>>()
            .windows(2)
            .find(|w| w[0].low_pass.map(|l| l.filter) != w[1].low_pass.map(|l| l.filter))
            .map(|w| (w[0], w[1]))
    {
        let says = |r: &RigRecord| {
            r.low_pass.map_or_else(|| "carries no filter".to_owned(), |l| format!("is {}", l.describe()))
        };
        return Err(DamperError::Settings(format!(
            "the training records carry different low-pass filters: {} {}, {} {}; declare the same source filter for \
                all (sidecar source_filter, --source-filter) or train them apart",
            a.id,
            says(a),
            b.id,
            says(b)
        )));
    }
    // a record whose command varies in time has no per-test model (constant parameters would
    // ignore the command): the command-dependent global models fit it
    let varying: Vec<usize> =
        (0..pairs.len()).filter(|&i| matches!(pairs[i].0.command, Command::Series { .. })).collect();
    if let Some(&i) = varying.first()
        && !s.per_test.is_empty()
    {
        let r = pairs[i].0;
        let (lo, hi) = r.command.range();
        let what = format!(
            "{}: the command varies during the test ({lo}..{hi} {}); a per-test model has constant parameters and \
                would ignore it",
            r.id,
            r.command.kind().unit()
        );
        if s.global.is_empty() && s.strict {
            return Err(DamperError::Settings(format!(
                "{what}: fit a command-dependent model (--mode global, with --eta for the command filter)"
            )));
        }
        warnings.push(format!("{what}: {} such record(s) are fitted by the global models only", varying.len()));
    }
    // 1. per test
    let mut per_test = Vec::new();
    for &m in &s.per_test {
        let mut fits: Vec<Option<Identified>> = pairs.iter().map(|(r, _)| cache.per_test(m, r)).collect();
        let todo: Vec<usize> = (0..pairs.len()).filter(|&i| fits[i].is_none() && !varying.contains(&i)).collect();
        if !todo.is_empty() {
            progress.start(&format!("{pre}{} per test", m.name()), Some(todo.len() as u64));
            let layout = Layout::per_test(m);
            let fitted = mrlab_core::par::par_map(
                todo.len(),
                |k| identify(m, layout.clone(), &[pairs[todo[k]]], id_s, None, &mut ()),
                progress,
            )?;
            progress.finish();
            for (&i, r) in todo.iter().zip(fitted) {
                match r {
                    Ok(id) => {
                        cache.put_per_test(m, pairs[i].0, &id).map_err(cache_err)?;
                        fits[i] = Some(id);
                    }
                    Err(e) if s.strict => return Err(e),
                    Err(e) => warnings.push(format!("{}: {} fit failed: {e}", pairs[i].0.id, m.name())),
                }
            }
        }
        per_test.push(PerTest { model: m, fits });
    }
    let mut study = Study { per_test, training, command_unit, global: Vec::new(), svr: None, warnings };
    let wants_training = !s.global.is_empty() || s.svr.is_some();
    if !wants_training || pairs.is_empty() {
        return Ok(study);
    }
    if study.training.len() < s.min_global_records.max(1) {
        let n = s.min_global_records.max(1);
        let words = ["one", "two", "three", "four", "five"];
        let n = words.get(n - 1).map_or_else(|| n.to_string(), |w| (*w).to_owned());
        study.warnings.push(format!("fewer than {n} rig tests with the same kind of command: no global damper model"));
        return Ok(study);
    }
    if study.training.len() < pairs.len() {
        study.warnings.push(format!(
            "the global damper models use the {} tests commanded in {command_unit}; the others \
            are fitted per test only",
            study.training.len()
        ));
    }
    let tp: Vec<(&RigRecord, Option<&TestAnalysis>)> = study.training.iter().map(|&i| pairs[i]).collect();
    let refs: Vec<&RigRecord> = tp.iter().map(|p| p.0).collect();
    // 2-3. global models and their folds
    let any_varying = study.training.iter().any(|i| varying.contains(i));
    for &m in &s.global {
        if any_varying {
            // no per-test fits to start from: the global search over the command-dependent
            // layout itself (and no cross-validation, which refits from per-test fits)
            progress.start(&format!("{pre}{} global (command varying in time)", m.name()), None);
            let layout = id_s.global_layout(m, command_unit);
            let identified = identify(m, layout, &tp, id_s, None, &mut ())?;
            progress.finish();
            if s.cross_validated.contains(&m) {
                study.warnings.push(format!(
                    "{}: no cross-validation (it refits from per-test fits, which records with \
                    a varying command do not have)",
                    m.name()
                ));
            }
            study.global.push((m, GlobalFit { identified, folds: Vec::new(), how: How::Search }));
            continue;
        }
        let Some(per_all) = study.per_test_of(m).and_then(PerTest::complete) else {
            study.warnings.push(format!(
                "{}: not every rig test could be fitted, so no global {} model",
                m.name(),
                m.name()
            ));
            continue;
        };
        let per_m: Vec<&Identified> = study.training.iter().map(|&i| per_all[i]).collect();
        let cv = s.cross_validated.contains(&m);
        let fit = match cache.global(m, command_unit, cv, &refs) {
            Some(mut g) => {
                g.how = How::Reused;
                g
            }
            None => {
                progress
                    .start(&format!("{pre}{} global{}", m.name(), if cv { " + cross-validation" } else { "" }), None);
                let layout = id_s.global_layout(m, command_unit);
                let previous =
                    cache.warm_start(m, command_unit).filter(|p| p.theta.len() == layout.len() && p.layout == layout);
                let (identified, how) = match previous {
                    Some(p) => (refine_global(m, layout, &tp, &p.theta, id_s, &mut ())?, How::Refined),
                    None => (identify_global(m, layout, &tp, &per_m, id_s, &mut ())?, How::Search),
                };
                let folds = if cv { global_folds(m, &tp, &per_m, s, command_unit, progress)? } else { Vec::new() };
                progress.finish();
                let g = GlobalFit { identified, folds, how };
                cache.put_global(m, command_unit, cv, &refs, &g).map_err(cache_err)?;
                g
            }
        };
        cache.set_warm_start(m, command_unit, &fit.identified).map_err(cache_err)?;
        study.global.push((m, fit));
    }
    // 4. the regressor
    if let Some(svr_s) = &s.svr {
        progress.start(&format!("{pre}svr"), None);
        study.svr = Some(svr(&tp, svr_s, s)?);
        progress.finish();
    }
    Ok(study)
}

/// Every (key, group) fold of a global model, fitted in parallel (each fold is an independent
/// fit with its own search).
fn global_folds(
    m: ModelKind,
    tp: &[(&RigRecord, Option<&TestAnalysis>)],
    per_m: &[&Identified],
    s: &StudySettings,
    unit: &str,
    progress: &mut dyn mrlab_core::Progress,
) -> Result<Vec<KeyedFolds<Fold>>> {
    let all: Vec<(usize, (String, Vec<usize>))> =
        s.cv.iter().enumerate().flat_map(|(k, &key)| groups(tp, key).into_iter().map(move |g| (k, g))).collect();
    let results = mrlab_core::par::par_map(
        all.len(),
        |j| cross_validate(m, tp, per_m, std::slice::from_ref(&all[j].1), &s.identify, unit, &mut ()),
        progress,
    )?;
    let mut out: Vec<KeyedFolds<Fold>> = s.cv.iter().map(|&key| KeyedFolds { key, folds: Vec::new() }).collect();
    for ((k, _), r) in all.iter().zip(results) {
        out[*k].folds.extend(r?);
    }
    Ok(out)
}

/// The regressor on the training records: in-sample metrics over the identification window,
/// and leave-group-out folds for every key (a group that leaves nothing to train on is skipped).
fn svr(tp: &[(&RigRecord, Option<&TestAnalysis>)], svr_s: &SvrSettings, s: &StudySettings) -> Result<SvrFit> {
    let id_s = &s.identify;
    let windows: Vec<(&RigRecord, crate::identify::Window)> =
        tp.iter().map(|(r, a)| (*r, window(r, *a, id_s.max_cycles, id_s.warmup_cycles))).collect();
    let train_windows: Vec<(&RigRecord, crate::identify::Window)> =
        tp.iter().map(|(r, a)| (*r, window(r, *a, svr_s.cycles, id_s.warmup_cycles))).collect();
    let model = train(&train_windows, svr_s)?;
    let metrics: Vec<(String, Metrics)> = windows.iter().map(|(r, w)| (r.id.clone(), model.evaluate(r, w).1)).collect();
    let all: Vec<(usize, (String, Vec<usize>))> =
        s.cv.iter().enumerate().flat_map(|(k, &key)| groups(tp, key).into_iter().map(move |g| (k, g))).collect();
    let results = mrlab_core::par::par_map(
        all.len(),
        |j| {
            let idx = &all[j].1.1;
            let tr: Vec<_> =
                train_windows.iter().enumerate().filter(|(i, _)| !idx.contains(i)).map(|(_, w)| w.clone()).collect();
            if tr.is_empty() {
                return Ok(None);
            }
            train(&tr, svr_s)
                .map(|m| Some(median(idx.iter().map(|&i| m.evaluate(windows[i].0, &windows[i].1).1.nrmse))))
        },
        &mut mrlab_core::NullProgress,
    )?;
    let mut folds: Vec<KeyedFolds<SvrFold>> = s.cv.iter().map(|&key| KeyedFolds { key, folds: Vec::new() }).collect();
    for ((k, (label, _)), r) in all.iter().zip(results) {
        if let Some(median_nrmse) = r? {
            folds[*k].folds.push(SvrFold { label: label.clone(), median_nrmse });
        }
    }
    Ok(SvrFit { model, metrics, folds })
}

/// The unit recorded for the fit table's number columns: each row's own, in its `unit` column.
pub const PER_ROW_UNIT: &str = "per row (column unit)";

/// One row of the per-test fit table: one parameter of one model on one test.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct FitRow {
    /// Model (`spencer`).
    pub model: String,
    /// Test id.
    pub test: String,
    /// Parameter (`alpha`).
    pub parameter: String,
    /// Its SI unit.
    pub unit: String,
    /// Estimate.
    pub value: Option<f64>,
    /// Standard error (widened for residual autocorrelation); none when fixed or undetermined.
    pub std_error: Option<f64>,
    /// 95 % interval, low end.
    pub lo: Option<f64>,
    /// 95 % interval, high end.
    pub hi: Option<f64>,
    /// Held fixed.
    pub fixed: bool,
    /// Ended on a bound of its search range.
    pub at_bound: bool,
    /// NRMSE of the fit on the test.
    pub nrmse: Option<f64>,
    /// The fit's warnings, joined by ` | `.
    pub warnings: String,
}

/// The per-test fits of a study as a long table (one row per model, test and parameter, in
/// model, then record, then parameter order): the table a report shows, as data.
pub fn fit_rows(study: &Study, recs: &[&RigRecord]) -> Vec<FitRow> {
    let fin = |v: f64| v.is_finite().then_some(v);
    let mut rows = Vec::new();
    for p in &study.per_test {
        for (fit, rec) in p.fits.iter().zip(recs) {
            let Some(id) = fit else { continue };
            let nrmse = id.per_record.first().and_then(|m| fin(m.1.nrmse));
            let warnings = id.warnings.join(" | ");
            for e in &id.estimates {
                rows.push(FitRow {
                    model: p.model.name().to_owned(),
                    test: rec.id.clone(),
                    parameter: e.name.clone(),
                    unit: e.unit.clone(),
                    value: fin(e.value),
                    std_error: if e.fixed { None } else { fin(e.std_error) },
                    lo: if e.fixed { None } else { fin(e.interval.0) },
                    hi: if e.fixed { None } else { fin(e.interval.1) },
                    fixed: e.fixed,
                    at_bound: e.at_bound,
                    nrmse,
                    warnings: warnings.clone(),
                });
            }
        }
    }
    rows
}

/// Writes `rows` as `BASE.json` (pretty, one object per row) and `BASE.parquet` (zstd; missing
/// numbers are NaN), each atomically.
///
/// # Errors
/// Table conversion or I/O failures.
pub fn write_fit_rows(base: &std::path::Path, rows: &[FitRow]) -> Result<()> {
    let mut json = serde_json::to_string_pretty(rows).map_err(|e| DamperError::Settings(format!("fit table: {e}")))?;
    json.push('\n');
    let with = |ext: &str| base.with_extension(ext);
    mrlab_core::write_atomic(with("json"), json.as_bytes())?;
    let text = |f: fn(&FitRow) -> String| rows.iter().map(f).collect::<Vec<String>>();
    let num = |f: fn(&FitRow) -> Option<f64>| rows.iter().map(|r| f(r).unwrap_or(f64::NAN)).collect::<Vec<f64>>();
    let frame = mrlab_ingest::frame::Frame::new(
        vec![
            ("model".into(), text(|r| r.model.clone())),
            ("test".into(), text(|r| r.test.clone())),
            ("parameter".into(), text(|r| r.parameter.clone())),
            ("unit".into(), text(|r| r.unit.clone())),
            ("fixed".into(), text(|r| r.fixed.to_string())),
            ("at_bound".into(), text(|r| r.at_bound.to_string())),
            ("warnings".into(), text(|r| r.warnings.clone())),
        ],
        vec![
            // each row carries its own SI unit (the `unit` column): the field metadata says so
            // instead of claiming one unit for parameters of many
            ("value".into(), PER_ROW_UNIT.into(), num(|r| r.value)),
            ("std_error".into(), PER_ROW_UNIT.into(), num(|r| r.std_error)),
            ("lo".into(), PER_ROW_UNIT.into(), num(|r| r.lo)),
            ("hi".into(), PER_ROW_UNIT.into(), num(|r| r.hi)),
            ("nrmse".into(), "1".into(), num(|r| r.nrmse)),
        ],
    )?;
    let name = base.file_stem().map_or_else(|| "fits".to_owned(), |s| s.to_string_lossy().into_owned());
    let test = frame.to_test(&name)?;
    let prov = mrlab_ingest::Provenance {
        test_id: name,
        kind: mrlab_ingest::TestKind::Table,
        source_path: "mrlab damper study".into(),
        source_sha256: String::new(),
        parser: "mrlab-damper study".into(),
        parser_version: mrlab_ingest::PARSER_VERSION.into(),
        scaling: Vec::new(),
        conditions: Default::default(),
        metadata: vec![(
            "description".into(),
            "one row per model, test and parameter of the per-test damper fits: estimate, standard error and 95 % \
                interval (SI, in the row's unit), NRMSE, warnings"
                .into(),
        )],
        source_lines: (1, rows.len()),
    };
    mrlab_ingest::write_test(&with("parquet"), &test, &prov, 3, 1 << 16)?;
    Ok(())
}
