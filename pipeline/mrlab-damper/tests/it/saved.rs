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
    let id =
        identify(ModelKind::BoucWen, Layout::per_test(ModelKind::BoucWen), &[(&rec, Some(&an))], &s, None, &mut ())
            .expect("fit");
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
        preprocessing: mrlab_damper::Preprocess::None,
        low_pass: None,
    };
    let dir = tmp("rt");
    let p = dir.join("model.json");
    m.save(&p).expect("save");
    let back = SavedModel::load(&p).expect("load");
    // undetermined intervals (NaN) and unbounded ranges (inf) are null in JSON: compare the
    // serialised forms
    assert_eq!(serde_json::to_string(&back).expect("json"), serde_json::to_string(&m).expect("json"));
    let (_, _, m1, w1) = m.predict(&rec, Some(&an)).expect("finite");
    let (_, _, m2, _) = back.predict(&rec, Some(&an)).expect("finite");
    assert_eq!(m1, m2);
    assert!(w1.is_empty());
    // a record at another current is flagged as extrapolation
    let rec2 = record(
        "other",
        rec.x_m.iter().enumerate().map(|(i, _)| i as f64 * rec.dt_s).collect(),
        rec.x_m.clone(),
        Some(rec.v_m_s.clone()),
        rec.f_n.clone(),
        1.0,
    );
    let (_, _, _, w) = back.predict(&rec2, Some(&an)).expect("finite");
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

/// A global Spencer model (quadratic law, rig mass) fitted on two records, saved: the file every
/// edit below starts from.
fn spencer_file(dir: &std::path::Path) -> (serde_json::Value, Vec<mrlab_damper::RigRecord>) {
    use mrlab_damper::identify::identify_global;
    let truth = [700.0, 4000.0, 40000.0, 20000.0, 500.0, 3000.0, 0.2, 2.0, 0.0];
    let mut recs = Vec::new();
    for i_a in [0.2, 0.8] {
        let (t, x, v, a) = sine(0.01, 1.0, 500.0, 5.0);
        let th: Vec<f64> = truth.iter().enumerate().map(|(k, p)| if k < 3 { p * (1.0 + i_a) } else { *p }).collect();
        let f = model_force(ModelKind::Spencer, &th, &x, &v, &a, 2e-3, Scheme::Rk4 { substeps: 8 });
        recs.push(record(&format!("sp{i_a}"), t, x, Some(v), f, i_a));
    }
    let ans: Vec<_> = recs.iter().map(|r| analyze(r, &AnalysisSettings::default()).expect("analysis")).collect();
    let pairs: Vec<_> = recs.iter().zip(&ans).map(|(r, a)| (r, Some(a))).collect();
    let s = IdentifySettings::default();
    let per: Vec<_> = pairs
        .iter()
        .map(|p| {
            identify(ModelKind::Spencer, Layout::per_test(ModelKind::Spencer), &[*p], &s, None, &mut ()).expect("fit")
        })
        .collect();
    let layout = Layout::global(ModelKind::Spencer, s.law, None, true, "A");
    let g = identify_global(ModelKind::Spencer, layout, &pairs, &per.iter().collect::<Vec<_>>(), &s, &mut ())
        .expect("global");
    let refs: Vec<_> = recs.iter().collect();
    let m = SavedModel::new("global", &refs, g.per_record.clone(), Fitted::Parametric(Box::new(g)), &s);
    let p = dir.join("spencer.json");
    m.save(&p).expect("save");
    (serde_json::from_str(&std::fs::read_to_string(&p).expect("read")).expect("json"), recs)
}

/// Every edit of the bad-input campaign (issue 23) to a saved model is refused at load, naming
/// the file and the field; the unedited file loads and predicts.
#[test]
fn edited_model_files_are_refused_naming_the_field() {
    let dir = tmp("edited");
    let (v, recs) = spencer_file(&dir);
    let ok = dir.join("ok.json");
    std::fs::write(&ok, serde_json::to_string(&v).expect("json")).expect("write");
    let loaded = SavedModel::load(&ok).expect("the unedited file loads");
    assert!(loaded.predict(&recs[0], None).expect("finite").2.nrmse < 0.05);
    // the rig mass's slot is written with the marker index of files written before it was a
    // type of its own, and reads back as the rig mass
    let last = v["fitted"]["layout"]["slots"].as_array().and_then(|s| s.last()).expect("slots").clone();
    assert_eq!((last["name"].as_str(), last["param"].as_u64()), (Some("m_e"), Some(u64::MAX)), "{last}");
    let Fitted::Parametric(id) = &loaded.fitted else { panic!("a parametric model") };
    assert_eq!(id.layout.slots.last().map(|s| s.param), Some(mrlab_damper::model::SlotParam::RigMass));
    type Edit = fn(&mut serde_json::Value);
    let cases: [(&str, Edit, &str); 13] = [
        (
            "n_params 9 -> 10",
            |v| v["fitted"]["layout"]["n_params"] = 10.into(),
            "fitted.layout.n_params': expected 9 for spencer, found 10",
        ),
        ("n_params 0", |v| v["fitted"]["layout"]["n_params"] = 0.into(), "fitted.layout.n_params"),
        ("n_params 1e9", |v| v["fitted"]["layout"]["n_params"] = 1_000_000_000u64.into(), "fitted.layout.n_params"),
        (
            "theta shorter",
            |v| _ = v["fitted"]["theta"].as_array_mut().expect("theta").pop(),
            "fitted.theta': expected 16 values",
        ),
        ("theta empty", |v| v["fitted"]["theta"] = serde_json::json!([]), "fitted.theta': expected 16 values"),
        (
            "slot beyond the parameters",
            |v| v["fitted"]["layout"]["slots"][3]["param"] = 12.into(),
            "fitted.layout.slots[3].param': expected a parameter index below 9",
        ),
        (
            "slot moved to another parameter",
            |v| v["fitted"]["layout"]["slots"][3]["param"] = 0.into(),
            "fitted.layout.slots': not a layout mrlab writes for spencer",
        ),
        (
            "command unit furlong",
            |v| v["fitted"]["layout"]["command_unit"] = "furlong".into(),
            "fitted.layout.command_unit': expected \"A\" or \"V\", found \"furlong\"",
        ),
        ("k1 = 1e308", |v| v["fitted"]["theta"][10] = 1e308.into(), "k1 = 1.000e308 N/m"),
        ("alpha = 1e15", |v| v["fitted"]["theta"][0] = 1e15.into(), "alpha = 1.000e15 N"),
        ("f0 = null", |v| v["fitted"]["theta"][14] = serde_json::Value::Null, "invalid type: null, expected f64"),
        ("rig mass 1e12 kg", |v| v["fitted"]["theta"][15] = 1e12.into(), "m_e = 1.000e12 kg"),
        (
            "sub-steps 1e9",
            |v| v["fitted"]["scheme"] = serde_json::json!({"scheme": "rk4", "substeps": 1_000_000_000u64}),
            "fitted.scheme'",
        ),
    ];
    for (name, edit, expect) in cases {
        let mut e = v.clone();
        edit(&mut e);
        let p = dir.join("edited.json");
        std::fs::write(&p, serde_json::to_string(&e).expect("json")).expect("write");
        let err = SavedModel::load(&p).expect_err(name);
        assert!(matches!(err, DamperError::ModelFile { .. }), "{name}: {err}");
        let text = err.to_string();
        assert!(text.contains("edited.json") && text.contains(expect), "{name}: {text}");
    }
    // the top level: mode, command range, training records, settings
    let top: [(&str, Edit, &str); 7] = [
        ("mode", |v| v["mode"] = "weekly".into(), "field 'mode'"),
        (
            "negative filter window",
            |v| v["low_pass"] = serde_json::json!({"kind": "moving_average", "window_s": -0.034}),
            "field 'low_pass'",
        ),
        (
            "filter window 1e9 s",
            |v| v["low_pass"] = serde_json::json!({"kind": "moving_average", "window_s": 1e9}),
            "at most 10 s",
        ),
        (
            "unknown filter",
            |v| v["low_pass"] = serde_json::json!({"kind": "butterworth", "window_s": 0.01}),
            "unknown variant `butterworth`",
        ),
        ("range", |v| v["command_range"] = serde_json::json!([1.0, 0.0]), "field 'command_range'"),
        ("training", |v| v["training"] = serde_json::json!([]), "field 'training'"),
        ("cycles", |v| v["settings"]["max_cycles"] = 0.into(), "field 'settings'"),
    ];
    for (name, edit, expect) in top {
        let mut e = v.clone();
        edit(&mut e);
        let p = dir.join("top.json");
        std::fs::write(&p, serde_json::to_string(&e).expect("json")).expect("write");
        let err = SavedModel::load(&p).expect_err(name).to_string();
        assert!(err.contains(expect), "{name}: {err}");
    }
}

/// A model whose force is not finite on a record is an error naming the sample and its time,
/// never a row of NaN metrics (a model built in memory, so no file check stands in the way).
#[test]
fn a_diverging_prediction_names_the_sample_and_time() {
    let (t, x, v, a) = sine(0.01, 1.0, 500.0, 5.0);
    let f = model_force(ModelKind::Bingham, &[100.0, 800.0, 0.0], &x, &v, &a, 2e-3, Scheme::Rk4 { substeps: 1 });
    let rec = record("div", t, x, Some(v), f, 0.5);
    let s = IdentifySettings::default();
    let mut id = identify(ModelKind::Bingham, Layout::per_test(ModelKind::Bingham), &[(&rec, None)], &s, None, &mut ())
        .expect("fit");
    id.ranges = vec![(f64::NAN, f64::NAN); 3];
    id.theta = vec![100.0, f64::MAX, f64::MAX];
    let m = SavedModel::new("per-test", &[&rec], id.per_record.clone(), Fitted::Parametric(Box::new(id)), &s);
    let e = m.predict(&rec, None).expect_err("diverges").to_string();
    assert!(e.contains("synthetic div") && e.contains("diverges at sample") && e.contains("(t = "), "{e}");
    assert!(m.validate().expect_err("the file check refuses it too").to_string().contains("fitted.theta"));
    // and such a model is never written: save refuses it, leaving no file
    let p = tmp("diverging").join("m.json");
    let e = m.save(&p).expect_err("not written").to_string();
    assert!(e.contains("not written") && e.contains("fitted.theta"), "{e}");
    assert!(!p.exists());
}

/// The extrapolation warning's tolerance is 1 % of the training command's span (0.2-0.8 A here:
/// 0.006 A): a command read with other rounding is not an extrapolation, one beyond it is.
#[test]
fn extrapolation_is_judged_against_the_training_span() {
    let dir = tmp("span");
    let (v, recs) = spencer_file(&dir);
    let p = dir.join("m.json");
    std::fs::write(&p, serde_json::to_string(&v).expect("json")).expect("write");
    let m = SavedModel::load(&p).expect("load");
    let at = |i_a: f64| {
        let mut r = recs[1].clone();
        r.command = mrlab_damper::Command::Constant { value: i_a, kind: CommandKind::Current };
        m.predict(&r, None).expect("finite").3
    };
    assert!(at(0.8).is_empty() && at(0.805).is_empty(), "{:?}", at(0.805));
    assert!(at(0.81).iter().any(|w| w.contains("outside the training range")), "{:?}", at(0.81));
    assert!(at(0.19).iter().any(|w| w.contains("outside the training range")), "{:?}", at(0.19));
}
