//! Per-parameter command laws and their choice by cross-validation, on records whose
//! parameters follow known laws of the current.

use mrlab_damper::analysis::{AnalysisSettings, TestAnalysis, analyze};
use mrlab_damper::identify::{Identified, IdentifySettings, identify};
use mrlab_damper::model::{Layout, ModelKind, ParamLaw};
use mrlab_damper::rig::GroupKey;
use mrlab_damper::saved::{Fitted, SavedModel};
use mrlab_damper::select::{SelectSettings, select_laws};

use super::synthetic::{noisy, record, sine};

#[test]
fn an_exponential_law_evaluates_and_reads_back() {
    // Spencer: alpha exponential, c0 linear, c1 quadratic, the rest constant
    let mut laws = vec![ParamLaw::Constant; 9];
    laws[0] = ParamLaw::Exponential;
    laws[1] = ParamLaw::Linear;
    laws[2] = ParamLaw::Quadratic;
    let layout = Layout::with_laws(ModelKind::Spencer, &laws, true, "A");
    let names: Vec<&str> = layout.slots.iter().map(|s| s.name.as_str()).collect();
    assert_eq!(
        names,
        ["alpha", "alpha·λ", "c0", "c0·u", "c1", "c1·u", "c1·u²", "k0", "k1", "A", "r", "n", "f0", "m_e"]
    );
    assert_eq!(layout.laws().unwrap(), laws);
    let theta = [200.0, 1.5, 10.0, 4.0, 100.0, 20.0, -5.0, 3.0, 2.0, 300.0, 0.1, 2.0, 1.0, 7.0];
    let mut p = vec![0.0; 9];
    let u = 0.6;
    layout.params_at(&theta, u, None, &mut p);
    // the laws by hand
    let expect =
        [200.0 * (1.5f64 * u).exp(), 10.0 + 4.0 * u, 100.0 + 20.0 * u - 5.0 * u * u, 3.0, 2.0, 300.0, 0.1, 2.0, 1.0];
    for (k, (a, b)) in p.iter().zip(expect).enumerate() {
        assert!((a - b).abs() <= 1e-12 * b.abs().max(1.0), "parameter {k}: {a} vs {b}");
    }
    assert_eq!(layout.rig_mass(&theta), 7.0);
    // the default global layout is the law-per-parameter layout of its laws
    let quad = Layout::global(ModelKind::Spencer, mrlab_damper::model::CommandLaw::Quadratic, None, true, "A");
    assert_eq!(Layout::with_laws(ModelKind::Spencer, &quad.laws().unwrap(), true, "A"), quad);
}

/// The tanh model's force, written out (Kwok et al. 2006): an independent reference.
fn tanh_force(c: f64, k: f64, alpha: f64, beta: f64, x: &[f64], v: &[f64]) -> Vec<f64> {
    x.iter().zip(v).map(|(x, v)| c * v + k * x + alpha * (beta * v).tanh()).collect()
}

#[test]
fn cross_validation_chooses_the_laws_the_records_follow() {
    // alpha(I) = 100 exp(2 I) N, c(I) = 500 + 1500 I N·s/m: an exponential and a line, at five
    // currents and two strokes, with 0.3 % noise
    let currents = [0.0, 0.25, 0.5, 0.75, 1.0];
    let mut recs = Vec::new();
    for (xa, f_hz) in [(0.01, 1.0), (0.005, 2.5)] {
        for &i in &currents {
            let (t, x, v, _) = sine(xa, f_hz, 500.0, 5.0);
            let f = tanh_force(500.0 + 1500.0 * i, 0.0, 100.0 * (2.0 * i).exp(), 60.0, &x, &v);
            let fmax = f.iter().fold(0.0f64, |m, v| m.max(v.abs()));
            let seed = (i * 1000.0) as u64 + (f_hz * 10.0) as u64;
            recs.push(record(&format!("{}mm{f_hz}Hz{i}A", xa * 1e3), t, x, Some(v), noisy(&f, 3e-3 * fmax, seed), i));
        }
    }
    let an: Vec<TestAnalysis> = recs.iter().map(|r| analyze(r, &AnalysisSettings::default()).unwrap()).collect();
    let pairs: Vec<_> = recs.iter().zip(&an).map(|(r, a)| (r, Some(a))).collect();
    let s = IdentifySettings { rig_mass: false, ..IdentifySettings::default() };
    let per: Vec<Identified> = pairs
        .iter()
        .map(|p| identify(ModelKind::Tanh, Layout::per_test(ModelKind::Tanh), &[*p], &s, None, &mut ()).unwrap())
        .collect();
    let per_refs: Vec<&Identified> = per.iter().collect();
    let sel = SelectSettings {
        key: GroupKey::Record,
        candidates: vec!["alpha".into(), "c".into()],
        laws: ParamLaw::ALL.to_vec(),
        min_gain: 0.01,
    };
    let out = select_laws(ModelKind::Tanh, &pairs, &per_refs, &s, &sel, "A", &mut mrlab_core::NullProgress).unwrap();
    assert_eq!(
        out.laws,
        vec![("alpha".to_owned(), ParamLaw::Exponential), ("c".to_owned(), ParamLaw::Linear)],
        "trials: {:#?}",
        out.trials
    );
    // one starting trial and three alternatives per candidate
    assert_eq!(out.trials.len(), 7);
    assert_eq!(out.folds.len(), recs.len());
    // the chosen laws predict held-out records at the noise floor (0.3 % of the peak force is
    // an NRMSE of 0.003; the quadratic start does worse at the end currents)
    let chosen = out.trials.iter().rfind(|t| t.kept).unwrap();
    assert!(chosen.worst.1 < 0.006, "worst held-out NRMSE {:?}", chosen.worst);
    assert!(out.trials[0].mean_nrmse > chosen.mean_nrmse);
    // refitted on every record with the chosen laws, the laws' coefficients are the truth
    let ss = out.settings(&s);
    let layout = ss.global_layout(ModelKind::Tanh, "A");
    let id = mrlab_damper::identify::identify_global(ModelKind::Tanh, layout, &pairs, &per_refs, &ss, &mut ()).unwrap();
    let get = |n: &str| id.estimates.iter().find(|e| e.name == n).unwrap();
    for (n, truth, tol) in [("alpha", 100.0, 0.02), ("alpha·λ", 2.0, 0.02), ("c", 500.0, 0.05), ("c·u", 1500.0, 0.02)]
    {
        let e = get(n);
        assert!((e.value - truth).abs() <= tol * truth, "{n} = {} against {truth}", e.value);
    }
    // a model file with an exponential law reads back (the layout check knows the law) and
    // predicts as the model in memory
    let refs: Vec<_> = recs.iter().collect();
    let m = SavedModel::new("global", &refs, id.per_record.clone(), Fitted::Parametric(Box::new(id)), &ss);
    let p = std::env::temp_dir().join(format!("mrlab-laws-{}.json", std::process::id()));
    m.save(&p).unwrap();
    let back = SavedModel::load(&p).unwrap();
    let _ = std::fs::remove_file(&p);
    let (a, b) = (m.predict(&recs[3], None).unwrap().2.nrmse, back.predict(&recs[3], None).unwrap().2.nrmse);
    assert!((a - b).abs() <= 1e-12 && a < 0.006, "in memory {a}, read back {b}");
}

#[test]
fn unknown_law_parameters_are_refused() {
    let s = IdentifySettings { laws: vec![("gamma".into(), ParamLaw::Linear)], ..IdentifySettings::default() };
    let e = s.check_laws(ModelKind::Spencer).unwrap_err().to_string();
    assert!(e.contains("gamma") && e.contains("alpha"), "{e}");
    let sel = SelectSettings {
        key: GroupKey::Record,
        candidates: vec!["zeta".into()],
        laws: ParamLaw::ALL.to_vec(),
        min_gain: 0.01,
    };
    assert!(sel.check(ModelKind::Tanh).unwrap_err().to_string().contains("zeta"));
    let sel = SelectSettings { min_gain: 0.9, candidates: Vec::new(), ..sel };
    assert!(sel.check(ModelKind::Tanh).is_err());
}

#[test]
fn physical_ranges_keep_a_stiffness_non_negative_and_warn_at_the_bound() {
    // a tanh damper plus a moving mass of 2 kg on a 2 Hz sinusoid: m a = −m ω² x, so a per-test
    // fit with free stiffness finds k = −m ω² exactly (analytic), and the physical one holds k
    // at 0 and says so
    use mrlab_damper::identify::ParamRanges;
    let (t, x, v, a) = sine(0.01, 2.0, 500.0, 6.0);
    let m = 2.0;
    let f: Vec<f64> = tanh_force(800.0, 0.0, 300.0, 40.0, &x, &v).iter().zip(&a).map(|(f, a)| f + m * a).collect();
    let rec = record("mass", t, x, Some(v), f, 0.5);
    let an = analyze(&rec, &AnalysisSettings::default()).unwrap();
    let fit = |ranges| {
        identify(
            ModelKind::Tanh,
            Layout::per_test(ModelKind::Tanh),
            &[(&rec, Some(&an))],
            &IdentifySettings { ranges, ..IdentifySettings::default() },
            None,
            &mut (),
        )
        .unwrap()
    };
    let k_of = |id: &Identified| id.estimates.iter().find(|e| e.name == "k").unwrap().clone();
    let wide = fit(ParamRanges::Wide);
    let k_expect = -m * (2.0 * std::f64::consts::PI * 2.0f64).powi(2);
    assert!(
        (k_of(&wide).value - k_expect).abs() <= 0.01 * k_expect.abs(),
        "wide k = {} against −m ω² = {k_expect}",
        k_of(&wide).value
    );
    let phys = fit(ParamRanges::Physical);
    let k = k_of(&phys);
    assert!(
        k.value.abs() <= 1e-6 * k_expect.abs() && k.at_bound,
        "physical k = {} (at bound: {})",
        k.value,
        k.at_bound
    );
    assert!(phys.warnings.iter().any(|w| w.starts_with("k ended on a bound")), "{:?}", phys.warnings);
    // the physical fit is worse in sample: the inertia is not in the tanh model
    assert!(phys.median_nrmse() > wide.median_nrmse());
}
