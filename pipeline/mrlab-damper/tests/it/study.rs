//! The damper study on records of a known command-dependent damper: every stage recovers the
//! generating model to the noise floor, the parallel folds equal the sequential ones, and a
//! cache that holds every unit replays the study without fitting anything.

use std::collections::BTreeMap;

use mrlab_damper::RigRecord;
use mrlab_damper::analysis::{AnalysisSettings, TestAnalysis, analyze};
use mrlab_damper::identify::{Identified, IdentifySettings, cross_validate};
use mrlab_damper::integrate::Scheme;
use mrlab_damper::model::ModelKind;
use mrlab_damper::rig::{GroupKey, groups};
use mrlab_damper::study::{CacheError, GlobalFit, How, NoCache, StudyCache, StudySettings, run_study};

use super::synthetic::{model_force, noisy, record, sine};

/// Force noise [N] (the deterministic LCG sum of the identification tests).
const NOISE_N: f64 = 0.5;

/// Bingham damper whose yield force and viscous coefficient grow linearly with the current
/// (`f_c = 100 + 300 I` N, `c0 = 800 + 1500 I` N·s/m, no offset), at 1 and 2 Hz, ±10 mm, and
/// 0, 0.5 and 1 A: six records.
fn records() -> (Vec<RigRecord>, Vec<f64>) {
    let mut out = Vec::new();
    let mut peaks = Vec::new();
    for (k, f_hz) in [1.0, 2.0].into_iter().enumerate() {
        for (j, i_a) in [0.0, 0.5, 1.0].into_iter().enumerate() {
            let (t, x, v, a) = sine(0.01, f_hz, 500.0, 6.0);
            let theta = [100.0 + 300.0 * i_a, 800.0 + 1500.0 * i_a, 0.0];
            let f = model_force(ModelKind::Bingham, &theta, &x, &v, &a, 2e-3, Scheme::Rk4 { substeps: 1 });
            peaks.push(f.iter().fold(0.0f64, |m, v| m.max(v.abs())));
            let mut rec = record(
                &format!("b{f_hz}Hz{i_a}A"),
                t,
                x,
                Some(v),
                noisy(&f, NOISE_N, 77 + 10 * k as u64 + j as u64),
                i_a,
            );
            rec.nominal_frequency_hz = Some(f_hz);
            rec.nominal_amplitude_m = Some(0.01);
            out.push(rec);
        }
    }
    (out, peaks)
}

fn settings() -> StudySettings {
    StudySettings {
        per_test: vec![ModelKind::Bingham],
        global: vec![ModelKind::Bingham],
        cross_validated: vec![ModelKind::Bingham],
        cv: vec![GroupKey::Frequency],
        min_global_records: 2,
        ..StudySettings::default()
    }
}

/// A cache that keeps everything in memory and counts what it stores.
#[derive(Default)]
struct Memory {
    per_test: BTreeMap<String, Identified>,
    global: BTreeMap<String, GlobalFit>,
    stored: usize,
}

impl StudyCache for Memory {
    fn per_test(&mut self, model: ModelKind, rec: &RigRecord) -> Option<Identified> {
        self.per_test.get(&format!("{}|{}", model.name(), rec.id)).cloned()
    }
    fn put_per_test(&mut self, model: ModelKind, rec: &RigRecord, fit: &Identified) -> Result<(), CacheError> {
        self.stored += 1;
        self.per_test.insert(format!("{}|{}", model.name(), rec.id), fit.clone());
        Ok(())
    }
    fn global(&mut self, model: ModelKind, unit: &str, cv: bool, training: &[&RigRecord]) -> Option<GlobalFit> {
        self.global.get(&format!("{}|{unit}|{cv}|{}", model.name(), training.len())).cloned()
    }
    fn put_global(
        &mut self,
        model: ModelKind,
        unit: &str,
        cv: bool,
        training: &[&RigRecord],
        fit: &GlobalFit,
    ) -> Result<(), CacheError> {
        self.stored += 1;
        self.global.insert(format!("{}|{unit}|{cv}|{}", model.name(), training.len()), fit.clone());
        Ok(())
    }
}

#[test]
fn study_recovers_a_known_command_dependent_damper_to_the_noise_floor() {
    let (recs, peaks) = records();
    let analyses: Vec<TestAnalysis> =
        recs.iter().map(|r| analyze(r, &AnalysisSettings::default()).expect("analysis")).collect();
    let pairs: Vec<(&RigRecord, Option<&TestAnalysis>)> =
        recs.iter().zip(&analyses).map(|(r, a)| (r, Some(a))).collect();
    let s = settings();
    let study = run_study(&pairs, &s, &mut NoCache, &mut mrlab_core::NullProgress).expect("study");
    // the noise floor of each record in NRMSE units (NRMSE = RMSE / max|F|): 0.5 N on loops
    // of 150-540 N, 9e-4 to 3.3e-3; every stage's model family contains the truth, so each
    // must sit at the floor (bound: 1.5x; medians against the largest floor)
    let floors: Vec<f64> = peaks.iter().map(|p| NOISE_N / p).collect();
    let floor = floors.iter().copied().fold(0.0f64, f64::max);
    let bound = 1.5 * floor;
    let per = study.per_test_of(ModelKind::Bingham).and_then(|p| p.complete()).expect("every record fitted");
    assert_eq!(per.len(), 6);
    for ((fit, r), fl) in per.iter().zip(&recs).zip(&floors) {
        assert!(fit.median_nrmse() < 1.5 * fl, "{}: per-test NRMSE {} (floor {fl})", r.id, fit.median_nrmse());
    }
    assert_eq!(study.training, (0..6).collect::<Vec<_>>());
    assert_eq!(study.command_unit, "A");
    assert!(study.warnings.is_empty(), "{:?}", study.warnings);
    let g = study.global_of(ModelKind::Bingham).expect("global model");
    assert_eq!(g.how, How::Search);
    assert!(g.identified.median_nrmse() < bound, "global NRMSE {} (floor {floor})", g.identified.median_nrmse());
    let folds = g.folds_by(GroupKey::Frequency);
    assert_eq!(folds.iter().map(|f| f.label.as_str()).collect::<Vec<_>>(), ["1 Hz", "2 Hz"]);
    for f in folds {
        // the Bingham force does not depend on frequency: a held-out frequency is predicted
        // at the noise floor by a model trained on the other
        assert!(f.median_nrmse < bound, "held out {}: {} (floor {floor})", f.label, f.median_nrmse);
    }
    // the folds, run in parallel one group each, equal the sequential run over all groups
    let per_refs: Vec<&Identified> = per.clone();
    let sequential = cross_validate(
        ModelKind::Bingham,
        &pairs,
        &per_refs,
        &groups(&pairs, GroupKey::Frequency),
        &IdentifySettings::default(),
        "A",
        &mut (),
    )
    .expect("folds");
    assert_eq!(serde_json::to_string(&sequential).unwrap(), serde_json::to_string(folds).unwrap());
}

#[test]
fn a_cache_that_holds_every_unit_replays_the_study_without_fitting() {
    let (recs, _) = records();
    let pairs: Vec<(&RigRecord, Option<&TestAnalysis>)> = recs.iter().map(|r| (r, None)).collect();
    let s = StudySettings { cross_validated: Vec::new(), cv: Vec::new(), ..settings() };
    let mut cache = Memory::default();
    let first = run_study(&pairs, &s, &mut cache, &mut mrlab_core::NullProgress).expect("study");
    // six per-test fits and one global model were stored
    assert_eq!(cache.stored, 7);
    let second = run_study(&pairs, &s, &mut cache, &mut mrlab_core::NullProgress).expect("study");
    assert_eq!(cache.stored, 7, "the second run fitted something");
    let json = |st: &mrlab_damper::study::Study| {
        let per: Vec<_> = st.per_test.iter().map(|p| serde_json::to_string(&p.fits).unwrap()).collect();
        let glob: Vec<_> = st.global.iter().map(|g| serde_json::to_string(&g.1.identified).unwrap()).collect();
        (per, glob)
    };
    assert_eq!(json(&first), json(&second));
    assert_eq!(second.global[0].1.how, How::Reused);
}

#[test]
fn inconsistent_stages_are_refused() {
    let (recs, _) = records();
    let pairs: Vec<(&RigRecord, Option<&TestAnalysis>)> = recs.iter().map(|r| (r, None)).collect();
    let no_per_test = StudySettings { per_test: Vec::new(), ..settings() };
    let e = run_study(&pairs, &no_per_test, &mut NoCache, &mut mrlab_core::NullProgress).unwrap_err().to_string();
    assert!(e.contains("starts from its per-test fits"), "{e}");
    let no_key = StudySettings { cv: Vec::new(), ..settings() };
    let e = run_study(&pairs, &no_key, &mut NoCache, &mut mrlab_core::NullProgress).unwrap_err().to_string();
    assert!(e.contains("needs a grouping key"), "{e}");
}

/// The per-test fits as data (issue 22 §5): one row per model, test and parameter, holding the
/// same numbers as the fits; the Parquet copy reads back equal to the JSON one, and the Bingham
/// yield forces are the generating ones (100 + 300 I N).
#[test]
fn the_per_test_fit_table_holds_the_fits_as_data() {
    let (recs, _) = records();
    let pairs: Vec<_> =
        recs.iter().map(|r| (r, Some(analyze(r, &AnalysisSettings::default()).expect("analysis")))).collect();
    let pairs: Vec<_> = pairs.iter().map(|(r, a)| (*r, a.as_ref())).collect();
    let s = StudySettings { global: Vec::new(), cross_validated: Vec::new(), cv: Vec::new(), ..settings() };
    let study = run_study(&pairs, &s, &mut NoCache, &mut mrlab_core::NullProgress).expect("study");
    let refs: Vec<&RigRecord> = recs.iter().collect();
    let rows = mrlab_damper::study::fit_rows(&study, &refs);
    assert_eq!(rows.len(), 6 * 3, "six tests, three Bingham parameters");
    for (r, rec) in rows.iter().filter(|r| r.parameter == "f_c").zip(&recs) {
        assert_eq!(r.test, rec.id);
        let i_a = rec.command.constant().expect("constant");
        // within 0.5 % of the generating value: the sign switch sampled at 2 ms biases f_c by
        // about 0.1 N, more than its noise-only interval (±0.05 N)
        let (v, truth) = (r.value.expect("value"), 100.0 + 300.0 * i_a);
        assert!(
            (v - truth).abs() <= 5e-3 * truth && r.lo.zip(r.hi).is_some_and(|(lo, hi)| lo < v && v < hi),
            "{}: f_c {v} against {truth}",
            r.test
        );
        assert!(r.nrmse.is_some_and(|n| n < 0.05) && r.unit == "N" && !r.fixed);
    }
    let dir = std::env::temp_dir().join(format!("mrlab-damper-it-fit-rows-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    mrlab_damper::study::write_fit_rows(&dir.join("fits"), &rows).expect("write");
    let back: Vec<mrlab_damper::study::FitRow> =
        serde_json::from_str(&std::fs::read_to_string(dir.join("fits.json")).expect("json")).expect("parse");
    assert_eq!(back, rows);
    let stored = mrlab_ingest::read_test(&dir.join("fits.parquet")).expect("parquet");
    let col = stored.test.columns.iter().find(|c| c.name.starts_with("value")).expect("value column");
    assert_eq!(col.unit, mrlab_damper::study::PER_ROW_UNIT, "the parameters' units differ by row");
    let value = &col.values;
    assert_eq!(value.len(), rows.len());
    for (v, r) in value.iter().zip(&rows) {
        assert_eq!(Some(*v), r.value, "{} {}", r.test, r.parameter);
    }
    let _ = std::fs::remove_dir_all(&dir);
}
