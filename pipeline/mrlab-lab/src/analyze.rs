//! What runs on each kind of test.

use std::collections::BTreeMap;

use mrlab_core::Progress;
use mrlab_damper::RigRecord;
use mrlab_damper::analysis::{AnalysisSettings, TestAnalysis};
use mrlab_damper::identify::Identified;
use mrlab_damper::law::fit_laws;
use mrlab_damper::model::ModelKind;
use mrlab_damper::rig::{GroupKey, groups, record_from_test};
use mrlab_damper::saved::{Fitted, SavedModel};
use mrlab_damper::study::{GlobalFit, StudyCache, run_study};
use mrlab_fit::rheology::{
    FlowFitSettings, FlowModel, GlobalFlowFit, Residuals, fit_global, fit_ranked, usable_points,
};
use mrlab_fit::stats::akaike_weights;
use mrlab_fit::yield_law::{YieldLaw, select_by_aicc};
use mrlab_ingest::{Conditions, ParsedFile, Quantity, Test, TestKind};

use crate::cache::Cache;
use crate::results::{
    CeqLaws, CurrentSweep, DamperGlobal, Estimate, FitWarning, FlowCurve, FlowGlobal, FoundTest, InputFile, LabResults,
    ModelResult, Reuse, RigTest, opt,
};
use crate::{LabSettings, MODELS_DIR, Result};

fn kind_name(k: TestKind) -> String {
    serde_json::to_value(k).ok().and_then(|v| v.as_str().map(str::to_owned)).unwrap_or_default()
}

/// Up to 4 significant digits without trailing zeros (`1 Hz`, `0.25 A`, `12.5 mm`).
fn sig(v: f64) -> String {
    let s = mrlab_report::fmt_sig(v, 4);
    if s.contains('.') && !s.contains('e') { s.trim_end_matches('0').trim_end_matches('.').to_owned() } else { s }
}

/// Conditions as a compact, stable text (also the key that matches tests across runs).
pub fn conditions_text(c: &Conditions) -> String {
    let mut p = Vec::new();
    if let Some(s) = &c.sample {
        p.push(format!("sample {s}"));
    }
    let mut num = |name: &str, v: Option<f64>, scale: f64, unit: &str| {
        if let Some(v) = v {
            p.push(format!("{name} {}{unit}", sig(v * scale)));
        }
    };
    num("I", c.current_a, 1.0, " A");
    num("f", c.frequency_hz, 1.0, " Hz");
    num("X", c.amplitude_m, 1e3, " mm");
    num("gap", c.gap_m, 1e3, " mm");
    num("H", c.field, 1.0, "");
    num("rate", c.shear_rate_1_s, 1.0, " 1/s");
    num("T", c.temperature_k.map(|k| k - 273.15), 1.0, " °C");
    num("phi", c.volume_fraction, 100.0, " %");
    for (k, v) in &c.other {
        p.push(format!("{k} {v}"));
    }
    p.join(", ")
}

/// Keys that identify a unit of data across runs: its conditions, or the test id when it has
/// none; repeated keys get `#2`, `#3`...
struct Keys(BTreeMap<String, usize>);

impl Keys {
    fn key(&mut self, stage: &str, t: &Test) -> String {
        let c = conditions_text(&t.conditions);
        let base = format!("{stage}: {}", if c.is_empty() { t.id.clone() } else { c });
        let n = self.0.entry(base.clone()).or_insert(0);
        *n += 1;
        if *n == 1 { base } else { format!("{base} #{n}") }
    }
}

fn est(name: &str, unit: &str, value: f64, se: f64, ci: (f64, f64)) -> Estimate {
    Estimate { name: name.to_owned(), unit: unit.to_owned(), value, std_error: opt(se), lo: opt(ci.0), hi: opt(ci.1) }
}

fn with_weights(mut fits: Vec<ModelResult>) -> Vec<ModelResult> {
    fits.sort_by(|a, b| a.aicc.unwrap_or(f64::INFINITY).total_cmp(&b.aicc.unwrap_or(f64::INFINITY)));
    let a: Vec<f64> = fits.iter().map(|f| f.aicc.unwrap_or(f64::INFINITY)).collect();
    if a.iter().all(|v| v.is_finite()) {
        for (f, w) in fits.iter_mut().zip(akaike_weights(&a)) {
            f.weight = opt(w);
        }
    }
    fits
}

/// A damper fit as a model result.
pub(crate) fn damper_result(id: &Identified) -> ModelResult {
    let m = id.per_record.first().map(|p| &p.1);
    let params = id
        .estimates
        .iter()
        .map(|e| {
            if e.fixed {
                Estimate {
                    name: e.name.clone(),
                    unit: e.unit.clone(),
                    value: e.value,
                    std_error: None,
                    lo: None,
                    hi: None,
                }
            } else {
                est(&e.name, &e.unit, e.value, e.std_error, e.interval)
            }
        })
        .collect();
    let median = mrlab_damper::metrics::median(id.per_record.iter().map(|p| p.1.nrmse));
    ModelResult {
        model: id.model.name().to_owned(),
        params,
        n: id.per_record.iter().map(|p| p.1.samples).sum(),
        rmse: if id.per_record.len() == 1 { m.and_then(|m| opt(m.rmse_n)) } else { None },
        r2: if id.per_record.len() == 1 { m.and_then(|m| opt(m.r2)) } else { None },
        aicc: None,
        weight: None,
        nrmse: opt(median),
    }
}

fn log_grid(lo: f64, hi: f64, n: usize) -> Vec<f64> {
    if !(lo > 0.0 && hi > lo) {
        return vec![lo, hi];
    }
    (0..n).map(|k| lo * (hi / lo).powf(k as f64 / (n - 1) as f64)).collect()
}

/// A rig test ready for fitting.
struct Rig<'a> {
    test: &'a Test,
    source: String,
    record: RigRecord,
    analysis: Option<TestAnalysis>,
    key: String,
}

pub(crate) fn analyze(
    s: &LabSettings,
    files: &[ParsedFile],
    cache: &mut Cache,
    progress: &mut dyn Progress,
) -> Result<LabResults> {
    let mut keys = Keys(BTreeMap::new());
    let mut warnings: Vec<String> =
        files.iter().flat_map(|f| f.warnings.iter().map(move |w| format!("{}: {w}", f.path.display()))).collect();
    let mut found = Vec::new();
    let mut flow_curves = Vec::new();
    let mut current_sweeps = Vec::new();
    let mut rigs: Vec<Rig<'_>> = Vec::new();
    let total: usize = files.iter().map(|f| f.tests.len()).sum();
    // rig records without a filter beside records that carry one are low-passed to match
    let common = mrlab_damper::rig::common_filter(
        files.iter().flat_map(|f| &f.tests).filter(|t| t.kind == TestKind::DamperRig).map(|t| {
            t.metadata
                .iter()
                .find(|(k, _)| k == mrlab_ingest::SOURCE_FILTER_KEY)
                .and_then(|(_, v)| mrlab_damper::LowPass::parse(v).ok())
        }),
    );
    let mut brought: Vec<String> = Vec::new();
    progress.start("lab: flow curves, sweeps, rig analysis", Some(total as u64));
    for f in files {
        let source = f.path.to_string_lossy().into_owned();
        for t in &f.tests {
            let analysis = match t.kind {
                TestKind::FlowCurve => {
                    let key = keys.key("flow curve", t);
                    let ck = format!("flow|{}|{}", f.sha256, t.id);
                    let fc = match cache.get::<FlowCurve>("flow curves", &ck) {
                        Some(mut fc) => {
                            fc.key = key;
                            fc.source.clone_from(&source);
                            Some(fc)
                        }
                        None => {
                            let fc = flow_curve(t, &source, key);
                            if let Some(fc) = &fc {
                                cache.put(&ck, fc)?;
                            }
                            fc
                        }
                    };
                    match fc {
                        Some(fc) => {
                            for m in &fc.failed {
                                warnings.push(format!("{}: {m}", t.id));
                            }
                            flow_curves.push(fc);
                            "flow-curve models ranked by AICc, global fit per sample".to_owned()
                        }
                        None => "not analysed: fewer than 3 points with positive stress".to_owned(),
                    }
                }
                TestKind::CurrentSweep => {
                    let key = keys.key("current sweep", t);
                    match current_sweep(t, &source, key) {
                        Some(cs) => {
                            current_sweeps.push(cs);
                            "yield-stress laws of the current ranked by AICc".to_owned()
                        }
                        None => "not analysed: fewer than 5 points".to_owned(),
                    }
                }
                TestKind::DamperRig => match record_from_test(t, &source, &f.sha256)
                    .and_then(|r| match common {
                        // onto the footing of the records that carry a filter (as a model
                        // trained on them would predict this one)
                        Some(lp) if r.low_pass.is_none() => {
                            brought.push(t.id.clone());
                            r.low_passed(lp)
                        }
                        _ => Ok(r),
                    })
                    .map(|r| r.preprocessed(s.preprocess))
                {
                    Ok(record) => {
                        let analysis = mrlab_damper::analysis::analyze_for_fit(&record, &AnalysisSettings::default());
                        let key = keys.key("rig test", t);
                        match analysis {
                            Ok(a) => {
                                rigs.push(Rig { test: t, source: source.clone(), record, analysis: a, key });
                                "rig analysis, Ceq(I), damper models per test and global".to_owned()
                            }
                            Err(e) => {
                                warnings.push(format!("{}: rig analysis failed: {e}", t.id));
                                format!("not analysed: {e}")
                            }
                        }
                    }
                    Err(e) => {
                        warnings.push(format!("{}: {e}", t.id));
                        format!("not analysed: {e}")
                    }
                },
                TestKind::Table => {
                    "not analysed: a generic table (DOE run tables are fitted with `mrlab doe fit`; the \
                    data are in tables/)"
                        .to_owned()
                }
                k => format!(
                    "not analysed: the lab run has no model for {} tests yet (the data are in tables/)",
                    kind_name(k).replace('_', " ")
                ),
            };
            found.push(FoundTest {
                id: t.id.clone(),
                kind: kind_name(t.kind),
                source: source.clone(),
                rows: t.n_rows(),
                conditions: conditions_text(&t.conditions),
                analysis,
            });
            progress.advance(1);
        }
    }
    progress.finish();
    if let (Some(lp), false) = (common, brought.is_empty()) {
        warnings.push(format!(
            "{} rig records carry no filter and were low-passed by mrlab with {}, the filter the other rig records \
                carry (declared by their sidecar), so that one model describes them all: {}",
            brought.len(),
            lp.name(),
            brought.join(", ")
        ));
    }
    let flow_global = flow_globals(&flow_curves, files, cache, &mut warnings)?;
    let mut fit_warnings = Vec::new();
    let (rig_tests, ceq_laws, damper_global) = damper(s, &rigs, cache, &mut warnings, &mut fit_warnings, progress)?;
    // flow curves: the best model's estimates without an interval, or with one of zero width
    for c in &flow_curves {
        if let Some(best) = c.fits.first() {
            for p in &best.params {
                let w = match (p.lo, p.hi) {
                    (Some(lo), Some(hi)) if hi - lo <= 1e-12 * p.value.abs().max(1e-300) => {
                        Some(format!("{} = {} {} has an interval of zero width", p.name, p.value, p.unit))
                    }
                    (None, _) | (_, None) => Some(format!(
                        "{} = {} {} has no interval (the fit does not determine it; a yield stress at 0 is on its \
                            bound)",
                        p.name, p.value, p.unit
                    )),
                    _ => None,
                };
                if let Some(w) = w {
                    fit_warnings.push(FitWarning {
                        test: c.test.clone(),
                        fit: format!("flow curve {} (best by AICc)", best.model),
                        warning: w,
                    });
                }
            }
        }
        for f in &c.failed {
            fit_warnings.push(FitWarning { test: c.test.clone(), fit: "flow curve".into(), warning: f.clone() });
        }
    }
    fit_warnings.sort();
    Ok(LabResults {
        format_version: crate::results::FORMAT_VERSION,
        mrlab_version: env!("CARGO_PKG_VERSION").into(),
        settings_fingerprint: String::new(),
        files: files
            .iter()
            .map(|f| InputFile {
                path: f.path.to_string_lossy().into_owned(),
                sha256: f.sha256.clone(),
                format: f.format.parser_name().to_owned(),
                tests: f.tests.len(),
                warnings: f.warnings.clone(),
            })
            .collect(),
        skipped: Vec::new(),
        ignored: Vec::new(),
        tests: found,
        flow_curves,
        flow_global,
        current_sweeps,
        rig_tests,
        ceq_laws,
        damper_global,
        doe: Vec::new(),
        warnings,
        fit_warnings,
        reuse: Reuse::default(),
        comparison: None,
    })
}

/// A held-out group predicted worse than this (median NRMSE) is a warning: at 0.5 the model's
/// error is half the peak force.
const HELD_OUT_NRMSE_WARN: f64 = 0.5;

fn flow_points(t: &Test) -> Option<(Vec<f64>, Vec<f64>)> {
    let (rate, tau) = (t.column(Quantity::ShearRate)?, t.column(Quantity::ShearStress)?);
    let (g, ta) = usable_points(&rate.values, &tau.values, Residuals::Relative);
    (g.len() >= 3).then_some((g, ta))
}

fn group_of(t: &Test, source: &str) -> String {
    t.conditions.sample.clone().unwrap_or_else(|| source.to_owned())
}

fn flow_curve(t: &Test, source: &str, key: String) -> Option<FlowCurve> {
    let (g, ta) = flow_points(t)?;
    let (ranked, errors) = fit_ranked(&g, &ta, &FlowModel::ALL, &FlowFitSettings::new(FlowModel::Bingham));
    let failed: Vec<String> = errors.iter().map(|(m, e)| format!("{} fit failed: {e}", m.name())).collect();
    let fits: Vec<ModelResult> = ranked
        .iter()
        .map(|f| ModelResult {
            model: f.settings.model.name().to_owned(),
            params: f.params.iter().map(|p| est(&p.name, &p.unit, p.value, p.std_error, p.ci95)).collect(),
            n: f.gof.n,
            rmse: opt(f.gof.rmse),
            r2: opt(f.gof.r2),
            aicc: opt(f.gof.aicc),
            weight: None,
            nrmse: None,
        })
        .collect();
    let best = ranked.first();
    let (lo, hi) = g.iter().fold((f64::INFINITY, 0.0f64), |(a, b), v| (a.min(*v), b.max(*v)));
    let best_curve =
        best.map(|f| log_grid(lo, hi, 40).into_iter().map(|x| (x, f.predict(x))).collect()).unwrap_or_default();
    Some(FlowCurve {
        test: t.id.clone(),
        key,
        source: source.to_owned(),
        group: group_of(t, source),
        field: t.conditions.field,
        temperature_k: t.conditions.temperature_k,
        points: g.len(),
        fits: with_weights(fits),
        failed,
        data: g.into_iter().zip(ta).collect(),
        best_curve,
    })
}

fn current_sweep(t: &Test, source: &str, key: String) -> Option<CurrentSweep> {
    let (i, tau) = (t.column(Quantity::Current)?, t.column(Quantity::ShearStress)?);
    let (x, y): (Vec<f64>, Vec<f64>) =
        i.values.iter().zip(&tau.values).filter(|(a, b)| a.is_finite() && b.is_finite()).map(|(a, b)| (*a, *b)).unzip();
    if x.len() < 5 {
        return None;
    }
    let ranked = select_by_aicc(&x, &y, &YieldLaw::CURRENT_SWEEP);
    let fits = ranked
        .iter()
        .map(|(f, w)| ModelResult {
            model: f.law.name(),
            params: f.params.iter().map(|p| est(&p.name, &p.unit, p.value, p.std_error, p.ci95)).collect(),
            n: f.gof.n,
            rmse: opt(f.gof.rmse),
            r2: opt(f.gof.r2),
            aicc: opt(f.gof.aicc),
            weight: opt(*w),
            nrmse: None,
        })
        .collect();
    Some(CurrentSweep {
        test: t.id.clone(),
        key,
        source: source.to_owned(),
        fits,
        data: x.into_iter().zip(y).collect(),
    })
}

fn flow_globals(
    curves: &[FlowCurve],
    files: &[ParsedFile],
    cache: &mut Cache,
    warnings: &mut Vec<String>,
) -> Result<Vec<FlowGlobal>> {
    // the measured points of every curve, by test id (from the parsed files, not the summaries)
    let by_id: BTreeMap<&str, &Test> = files.iter().flat_map(|f| f.tests.iter()).map(|t| (t.id.as_str(), t)).collect();
    let sha_of: BTreeMap<&str, &str> =
        files.iter().flat_map(|f| f.tests.iter().map(move |t| (t.id.as_str(), f.sha256.as_str()))).collect();
    let mut groups: BTreeMap<&str, Vec<&FlowCurve>> = BTreeMap::new();
    for c in curves {
        groups.entry(c.group.as_str()).or_default().push(c);
    }
    let mut out = Vec::new();
    for (group, cs) in groups {
        if cs.len() < 2 {
            continue;
        }
        let members: Vec<String> =
            cs.iter().map(|c| format!("{}:{}", sha_of.get(c.test.as_str()).copied().unwrap_or(""), c.test)).collect();
        let ck = format!("flow-global|{group}|{}", members.join(","));
        if let Some(g) = cache.get::<Option<FlowGlobal>>("global flow fits", &ck) {
            out.extend(g);
            continue;
        }
        let data: Vec<(Vec<f64>, Vec<f64>)> =
            cs.iter().filter_map(|c| by_id.get(c.test.as_str()).and_then(|t| flow_points(t))).collect();
        let mut best: Option<(String, GlobalFlowFit)> = None;
        for m in FlowModel::ALL {
            match fit_global(&data, &FlowFitSettings::new(m)) {
                Ok(g) => {
                    if best.as_ref().is_none_or(|b| g.gof.aicc < b.1.gof.aicc) {
                        best = Some((m.name().to_owned(), g));
                    }
                }
                Err(e) => warnings.push(format!("global {} fit of {group} failed: {e}", m.name())),
            }
        }
        let g = best.map(|(model, g)| FlowGlobal {
            group: group.to_owned(),
            model,
            shared: g.shared.iter().map(|p| est(&p.name, &p.unit, p.value, p.std_error, p.ci95)).collect(),
            yield_stress: g
                .yield_stress
                .iter()
                .zip(&cs)
                .map(|(p, c)| (c.test.clone(), c.field, est(&p.name, &p.unit, p.value, p.std_error, p.ci95)))
                .collect(),
            aicc: opt(g.gof.aicc),
            rmse: opt(g.gof.rmse),
        });
        cache.put(&ck, &g)?;
        out.extend(g);
    }
    Ok(out)
}

type DamperOut = (Vec<RigTest>, Vec<CeqLaws>, Vec<DamperGlobal>);

/// The lab's cache behind the damper study: per-test fits by source sha256 and test id, global
/// models by their training set, the last global model of each kind as the next one's start.
struct LabStudyCache<'a>(&'a mut Cache);

fn cache_error(e: crate::LabError) -> mrlab_damper::study::CacheError {
    Box::new(e)
}

/// A cached fit is used only when it passes the checks of a saved model (a cache file edited or
/// truncated by hand is a miss, recomputed).
fn valid(id: &Identified, recs: &[&RigRecord]) -> bool {
    let range = recs
        .iter()
        .map(|r| r.command.range())
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), (c, d)| (a.min(c), b.max(d)));
    mrlab_damper::validate::check_identified(id, range, "").is_ok()
}

/// A record in a cache key: its source and id, and the filter it carries (a record low-passed to
/// match the others is another record than the one read).
fn record_key(r: &RigRecord, sep: char) -> String {
    match r.low_pass {
        Some(l) => format!("{}{sep}{}{sep}{} {:?}", r.sha256, r.id, l.filter.name(), l.by),
        None => format!("{}{sep}{}", r.sha256, r.id),
    }
}

fn members(training: &[&RigRecord]) -> String {
    training.iter().map(|r| record_key(r, ':')).collect::<Vec<_>>().join(",")
}

impl StudyCache for LabStudyCache<'_> {
    fn per_test(&mut self, model: ModelKind, rec: &RigRecord) -> Option<Identified> {
        self.0.get_checked("per-test damper fits", &format!("damper|{}|{}", model.name(), record_key(rec, '|')), |id| {
            valid(id, &[rec])
        })
    }
    fn put_per_test(
        &mut self,
        model: ModelKind,
        rec: &RigRecord,
        fit: &Identified,
    ) -> std::result::Result<(), mrlab_damper::study::CacheError> {
        self.0.put(&format!("damper|{}|{}", model.name(), record_key(rec, '|')), fit).map_err(cache_error)
    }
    fn global(&mut self, model: ModelKind, unit: &str, cv: bool, training: &[&RigRecord]) -> Option<GlobalFit> {
        self.0.get_checked(
            "global damper models",
            &format!("damper-global|{}|{unit}|cv {cv}|{}", model.name(), members(training)),
            |g: &GlobalFit| valid(&g.identified, training),
        )
    }
    fn put_global(
        &mut self,
        model: ModelKind,
        unit: &str,
        cv: bool,
        training: &[&RigRecord],
        fit: &GlobalFit,
    ) -> std::result::Result<(), mrlab_damper::study::CacheError> {
        self.0
            .put(&format!("damper-global|{}|{unit}|cv {cv}|{}", model.name(), members(training)), fit)
            .map_err(cache_error)
    }
    fn warm_start(&mut self, model: ModelKind, unit: &str) -> Option<Identified> {
        // a warm start is refined on this run's records, so its own range is not known: check
        // its structure and magnitudes over the command range it will meet here (unknown: 0)
        self.0
            .latest::<Identified>(&format!("global-{}-{unit}", model.name()))
            .filter(|id| mrlab_damper::validate::check_identified(id, (0.0, 0.0), "").is_ok())
    }
    fn set_warm_start(
        &mut self,
        model: ModelKind,
        unit: &str,
        fit: &Identified,
    ) -> std::result::Result<(), mrlab_damper::study::CacheError> {
        self.0.set_latest(&format!("global-{}-{unit}", model.name()), fit).map_err(cache_error)
    }
}

fn damper(
    s: &LabSettings,
    rigs: &[Rig<'_>],
    cache: &mut Cache,
    warnings: &mut Vec<String>,
    fit_warnings: &mut Vec<FitWarning>,
    progress: &mut dyn Progress,
) -> Result<DamperOut> {
    if rigs.is_empty() {
        return Ok((Vec::new(), Vec::new(), Vec::new()));
    }
    let pairs: Vec<(&RigRecord, Option<&TestAnalysis>)> =
        rigs.iter().map(|r| (&r.record, r.analysis.as_ref())).collect();
    let settings = s.study();
    let study = run_study(&pairs, &settings, &mut LabStudyCache(cache), progress)?;
    warnings.extend(study.warnings.iter().cloned());
    // the per-test table
    let mut rig_tests = Vec::new();
    for (k, r) in rigs.iter().enumerate() {
        let a = r.analysis.as_ref();
        let models = study.per_test.iter().filter_map(|p| p.fits[k].as_ref().map(damper_result)).collect();
        for p in &study.per_test {
            for w in p.fits[k].iter().flat_map(|id| id.warnings.iter()) {
                fit_warnings.push(FitWarning {
                    test: r.test.id.clone(),
                    fit: format!("damper {} per test", p.model.name()),
                    warning: w.clone(),
                });
            }
        }
        rig_tests.push(RigTest {
            test: r.test.id.clone(),
            key: r.key.clone(),
            source: r.source.clone(),
            command: a.and_then(|a| a.command).or(match &r.record.command {
                mrlab_damper::Command::Constant { value, .. } => Some(*value),
                mrlab_damper::Command::Series { .. } => None,
            }),
            command_unit: r.record.command.kind().unit().to_owned(),
            frequency_hz: a.map(|a| a.excitation.frequency_hz),
            amplitude_m: a.map(|a| a.excitation.amplitude),
            cycles: a.map_or((0, 0), |a| (a.cycles.len(), a.cycles_found)),
            metrics: a
                .map(|a| a.summary.iter().map(|(n, sp)| (n.clone(), sp.mean, sp.sd)).collect())
                .unwrap_or_default(),
            models,
            note: a.is_none().then(|| {
                "not a steady sinusoid (random or stepped excitation): no cycle metrics; models \
                are fitted over the whole record"
                    .to_owned()
            }),
            preprocessing: {
                let p = r
                    .record
                    .preprocessing
                    .map_or_else(|| mrlab_damper::Preprocess::None.describe().to_owned(), |p| p.describe());
                r.record.low_pass.map_or(p.clone(), |l| format!("{}; {p}", l.describe()))
            },
        });
    }
    // Ceq(I) per amplitude and frequency
    let mut ceq_laws = Vec::new();
    for (label, idx) in groups(&pairs, GroupKey::Condition) {
        let pts: Vec<(f64, f64, f64)> = idx
            .iter()
            .filter_map(|&i| {
                let a = rigs[i].analysis.as_ref()?;
                let c = a.metric("ceq_n_s_m")?;
                Some((a.command?, c.mean, c.sd))
            })
            .collect();
        if pts.len() < 3 {
            continue;
        }
        let (i, c): (Vec<f64>, Vec<f64>) = pts.iter().map(|p| (p.0, p.1)).unzip();
        let sd: Vec<f64> = pts.iter().map(|p| p.2).collect();
        let Ok(fits) = fit_laws(&i, &c, Some(&sd)) else { continue };
        let (lo, hi) = i.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| (a.min(*v), b.max(*v)));
        let best_curve = fits
            .first()
            .map(|f| {
                (0..30).map(|k| lo + (hi - lo) * k as f64 / 29.0).map(|x| (x, f.law.eval(&f.fit.params, x))).collect()
            })
            .unwrap_or_default();
        let results = fits
            .iter()
            .map(|f| ModelResult {
                model: f.law.formula().to_owned(),
                params: f
                    .law
                    .param_names()
                    .iter()
                    .enumerate()
                    .map(|(j, n)| {
                        est(
                            n,
                            "",
                            f.fit.params[j],
                            f.fit.std_errors.get(j).copied().unwrap_or(f64::NAN),
                            f.fit.intervals.get(j).copied().unwrap_or((f64::NAN, f64::NAN)),
                        )
                    })
                    .collect(),
                n: pts.len(),
                rmse: opt(f.rmse),
                r2: None,
                aicc: opt(f.aicc),
                weight: None,
                nrmse: None,
            })
            .collect();
        ceq_laws.push(CeqLaws { group: label, points: pts, fits: with_weights(results), best_curve });
    }
    // global models over the tests of the most common command kind
    let refs: Vec<&RigRecord> = study.training.iter().map(|&i| pairs[i].0).collect();
    let mut damper_global = Vec::new();
    if study.global.is_empty() {
        return Ok((rig_tests, ceq_laws, damper_global));
    }
    let models_dir = s.out_dir.join(MODELS_DIR);
    std::fs::create_dir_all(&models_dir).map_err(|e| crate::LabError::Io {
        op: "creating",
        path: models_dir.clone(),
        source: e,
    })?;
    for (m, g) in &study.global {
        let file = format!("{}/{}_global.json", MODELS_DIR, m.name());
        let saved = SavedModel::new(
            "global",
            &refs,
            g.identified.per_record.clone(),
            Fitted::Parametric(Box::new(g.identified.clone())),
            &s.identify,
        );
        saved.save(&s.out_dir.join(&file))?;
        // each training test predicted by the model as saved, over the same window as
        // `mrlab damper predict` (the fit itself works on fewer cycles)
        let per_test_nrmse: Vec<(String, f64)> = study
            .training
            .iter()
            .map(|&i| Ok((pairs[i].0.id.clone(), saved.predict(pairs[i].0, pairs[i].1)?.2.nrmse)))
            .collect::<Result<_>>()?;
        let scope = format!("global: {} tests", study.training.len());
        for w in &g.identified.warnings {
            fit_warnings.push(FitWarning {
                test: scope.clone(),
                fit: format!("damper {} global", m.name()),
                warning: w.clone(),
            });
        }
        for f in g.folds_by(s.cv_key) {
            if f.median_nrmse > HELD_OUT_NRMSE_WARN {
                fit_warnings.push(FitWarning {
                    test: scope.clone(),
                    fit: format!("damper {} global, cross-validation", m.name()),
                    warning: format!(
                        "held out {}: median NRMSE {:.3} (above {HELD_OUT_NRMSE_WARN}): the model does \
                        not carry to this group",
                        f.label, f.median_nrmse
                    ),
                });
            }
        }
        damper_global.push(DamperGlobal {
            model: m.name().to_owned(),
            training: study.training.iter().map(|&i| rigs[i].test.id.clone()).collect(),
            fit: ModelResult {
                nrmse: opt(mrlab_damper::metrics::median(per_test_nrmse.iter().map(|p| p.1))),
                ..damper_result(&g.identified)
            },
            per_test_nrmse,
            cross_validation: g.folds_by(s.cv_key).iter().map(|f| (f.label.clone(), f.median_nrmse)).collect(),
            model_file: file,
            how: g.how.name().to_owned(),
        });
    }
    Ok((rig_tests, ceq_laws, damper_global))
}
