//! Saved models: round trip, and clear errors for files that are not models.

use mrlab_damper::analysis::{AnalysisSettings, analyze};
use mrlab_damper::identify::{IdentifySettings, identify};
use mrlab_damper::integrate::Scheme;
use mrlab_damper::model::{Layout, ModelKind};
use mrlab_damper::saved::{FORMAT, FORMAT_VERSION, Fitted, SavedModel, TrainingRef};
use mrlab_damper::{CommandKind, DamperError};

use super::synthetic::{model_force, record, sine};

fn tmp(name: &str) -> std::path::PathBuf {
    let d = std::env::temp_dir().join(format!("mrlab-damper-it-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).expect("tmp");
    d
}

#[test]
fn saved_model_round_trips_and_predicts_the_same() {
    let truth = [800.0, 0.0, 150.0, 3000.0, 0.5, 2.0, 0.0];
    let (t, x, v, a) = sine(0.01, 1.0, 500.0, 5.0);
    let f = model_force(ModelKind::BoucWen, &truth, &x, &v, &a, 2e-3, Scheme::Rk4 { substeps: 8 });
    let rec = record("rt", t, x, Some(v), f, 0.5);
    let an = analyze(&rec, &AnalysisSettings::default()).expect("analysis");
    let s = IdentifySettings::default();
    let id = identify(ModelKind::BoucWen, Layout::per_test(ModelKind::BoucWen), &[(&rec, Some(&an))], &s, None, &mut ()).expect("fit");
    let m = SavedModel {
        format: FORMAT.into(),
        format_version: FORMAT_VERSION,
        mrlab_version: "test".into(),
        mode: "per-test".into(),
        command_kind: CommandKind::Current,
        command_range: (0.5, 0.5),
        metrics: id.per_record.clone(),
        fitted: Fitted::Parametric(Box::new(id.clone())),
        settings: s,
        training: vec![TrainingRef::of(&rec)],
    };
    let dir = tmp("rt");
    let p = dir.join("model.json");
    m.save(&p).expect("save");
    let back = SavedModel::load(&p).expect("load");
    // undetermined intervals (NaN) and unbounded ranges (inf) are null in JSON: compare the
    // serialised forms
    assert_eq!(serde_json::to_string(&back).expect("json"), serde_json::to_string(&m).expect("json"));
    let (_, _, m1, w1) = m.predict(&rec, Some(&an));
    let (_, _, m2, _) = back.predict(&rec, Some(&an));
    assert_eq!(m1, m2);
    assert!(w1.is_empty());
    // a record at another current is flagged as extrapolation
    let rec2 = record("other", rec.x_m.iter().enumerate().map(|(i, _)| i as f64 * rec.dt_s).collect(), rec.x_m.clone(), Some(rec.v_m_s.clone()), rec.f_n.clone(), 1.0);
    let (_, _, _, w) = back.predict(&rec2, Some(&an));
    assert!(w.iter().any(|w| w.contains("outside the training range")), "{w:?}");
}

#[test]
fn files_that_are_not_models_are_rejected_with_a_location() {
    let dir = tmp("bad");
    let cases = [
        ("syntax.json", "{\n  \"format\": \"mrlab-damper-model\",\n  oops\n}", "line 3"),
        ("other.json", "{\"format\": \"something-else\"}", "expected \"format\": \"mrlab-damper-model\""),
        ("newer.json", "{\"format\": \"mrlab-damper-model\", \"format_version\": 99}", "format_version 99"),
    ];
    for (name, text, expect) in cases {
        let p = dir.join(name);
        std::fs::write(&p, text).expect("write");
        let e = SavedModel::load(&p).expect_err(name);
        assert!(matches!(e, DamperError::ModelFile { .. }), "{e}");
        assert!(e.to_string().contains(expect) && e.to_string().contains(name), "{name}: {e}");
    }
    let e = SavedModel::load(&dir.join("missing.json")).expect_err("missing");
    assert!(e.to_string().contains("cannot read"), "{e}");
}
