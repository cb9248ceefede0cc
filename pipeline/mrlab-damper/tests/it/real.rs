//! The real Quiroz et al. (2022) records: per-test Spencer targets, and a cross-validated global
//! model. Skips without ../shared/data (fails in CI).

use mrlab_damper::RigRecord;
use mrlab_damper::analysis::{AnalysisSettings, TestAnalysis, analyze};
use mrlab_damper::identify::{Identified, IdentifySettings, cross_validate, identify};
use mrlab_damper::metrics::median;
use mrlab_damper::model::{Layout, ModelKind};

fn parallel<T: Send>(n: usize, f: impl Fn(usize) -> T + Sync) -> Vec<T> {
    let next = std::sync::atomic::AtomicUsize::new(0);
    let out = std::sync::Mutex::new((0..n).map(|_| None).collect::<Vec<Option<T>>>());
    std::thread::scope(|s| {
        for _ in 0..std::thread::available_parallelism().map_or(1, |p| p.get()) {
            s.spawn(|| {
                loop {
                    let i = next.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
                    if i >= n {
                        break;
                    }
                    let v = f(i);
                    out.lock().expect("lock")[i] = Some(v);
                }
            });
        }
    });
    out.into_inner().expect("lock").into_iter().flatten().collect()
}

#[test]
fn spencer_meets_the_per_test_and_held_out_targets() {
    let stems = super::data::quiroz_stems();
    if stems.is_empty() {
        return;
    }
    let recs: Vec<RigRecord> = stems.iter().filter_map(|s| super::data::quiroz(s)).collect();
    assert_eq!(recs.len(), 30, "the 30 Quiroz tests");
    let ans: Vec<TestAnalysis> =
        recs.iter().map(|r| analyze(r, &AnalysisSettings::default()).expect("analysis")).collect();
    let pairs: Vec<(&RigRecord, Option<&TestAnalysis>)> = recs.iter().zip(&ans).map(|(r, a)| (r, Some(a))).collect();
    let s = IdentifySettings::default();
    let per: Vec<Identified> = parallel(pairs.len(), |i| {
        identify(ModelKind::Spencer, Layout::per_test(ModelKind::Spencer), &[pairs[i]], &s, None, &mut ()).expect("fit")
    });
    let nrmse: Vec<f64> = per.iter().map(|p| p.per_record[0].1.nrmse).collect();
    let (med, worst) = (median(nrmse.iter().copied()), nrmse.iter().copied().fold(0.0f64, f64::max));
    // targets of issue 14 (the data's authors: median 0.062, worst 0.100)
    assert!(med <= 0.06 && worst <= 0.10, "Spencer per test: median {med}, worst {worst}");
    // 200 Hz records are converged in the step
    for (p, r) in per.iter().zip(&recs) {
        assert!(
            p.step_check.change_nrmse <= mrlab_damper::identify::STEP_TOLERANCE * p.per_record[0].1.nrmse,
            "{}: step change {} against NRMSE {}",
            r.id,
            p.step_check.change_nrmse,
            p.per_record[0].1.nrmse
        );
    }
    // a global model trained without the 10 mm / 1 Hz tests predicts them (inside the training
    // range of velocity and amplitude)
    let held: Vec<usize> =
        recs.iter().enumerate().filter(|(_, r)| r.id.starts_with("10mm1Hz")).map(|(i, _)| i).collect();
    let per_refs: Vec<&Identified> = per.iter().collect();
    let folds =
        cross_validate(ModelKind::Spencer, &pairs, &per_refs, &[("10 mm at 1 Hz".into(), held)], &s, "A", &mut ())
            .expect("cv");
    assert!(folds[0].median_nrmse <= 0.12, "held-out 10 mm / 1 Hz: {}", folds[0].median_nrmse);
}
