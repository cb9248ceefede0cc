//! Known-parameter recovery and the inverse model.

use mrlab_damper::analysis::{AnalysisSettings, analyze};
use mrlab_damper::identify::{IdentifySettings, identify, predict};
use mrlab_damper::integrate::Scheme;
use mrlab_damper::inverse::{Clamp, InverseModel};
use mrlab_damper::model::{CommandLaw, Layout, ModelKind};

use super::synthetic::{model_force, record, sine};

/// Deterministic noise of standard deviation `sd` (the seed every identification test uses).
fn noisy(f: &[f64], sd: f64) -> Vec<f64> {
    super::synthetic::noisy(f, sd, 12345)
}

#[test]
fn bouc_wen_parameters_are_recovered() {
    // c0, k0, alpha, A, r, n, f0
    let truth = [800.0, 2000.0, 150.0, 3000.0, 0.5, 1.5, 5.0];
    let (t, x, v, a) = sine(0.01, 1.0, 1000.0, 6.0);
    let f = model_force(ModelKind::BoucWen, &truth, &x, &v, &a, 1e-3, Scheme::Rk4 { substeps: 8 });
    let rec = record("bw-known", t, x, Some(v), noisy(&f, 0.05), 0.5);
    let an = analyze(&rec, &AnalysisSettings::default()).expect("analysis");
    let id = identify(
        ModelKind::BoucWen,
        Layout::per_test(ModelKind::BoucWen),
        &[(&rec, Some(&an))],
        &IdentifySettings { fit_samples_per_cycle: 0, ..IdentifySettings::default() },
        None,
        &mut (),
    )
    .expect("fit");
    // noise 0.05 N on a ~210 N loop: NRMSE at the noise floor (2.4e-4)
    assert!(id.median_nrmse() < 5e-4, "NRMSE {}", id.median_nrmse());
    for (k, (e, t)) in id.estimates.iter().zip(truth).enumerate() {
        let tol = if k == 6 { 0.2 } else { 0.02 };
        assert!((e.value - t).abs() <= tol * t.abs(), "{} = {} vs {t}", e.name, e.value);
        if k < 6 {
            assert!(e.interval.0 <= t && t <= e.interval.1, "{} interval {:?} misses {t}", e.name, e.interval);
        }
    }
}

#[test]
fn spencer_fit_on_one_record_predicts_another() {
    // Spencer's physics at 1 Hz / 10 mm must carry over to 2 Hz / 5 mm; parameters of the
    // modified Bouc-Wen trade off (correlated), so the check is on the forces
    // alpha, c0, c1, k0, k1, A, r, n, f0
    let truth = [700.0, 4000.0, 40000.0, 20000.0, 500.0, 3000.0, 0.2, 2.0, 0.0];
    let (t, x, v, a) = sine(0.01, 1.0, 1000.0, 6.0);
    let f = model_force(ModelKind::Spencer, &truth, &x, &v, &a, 1e-3, Scheme::Rk4 { substeps: 8 });
    let fmax = f.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    let rec = record("sp-train", t, x, Some(v), noisy(&f, 1e-3 * fmax), 0.5);
    let an = analyze(&rec, &AnalysisSettings::default()).expect("analysis");
    let s = IdentifySettings::default();
    let id =
        identify(ModelKind::Spencer, Layout::per_test(ModelKind::Spencer), &[(&rec, Some(&an))], &s, None, &mut ())
            .expect("fit");
    assert!(id.median_nrmse() < 0.004, "training NRMSE {}", id.median_nrmse());
    let (t2, x2, v2, a2) = sine(0.005, 2.0, 1000.0, 6.0);
    let f2 = model_force(ModelKind::Spencer, &truth, &x2, &v2, &a2, 1e-3, Scheme::Rk4 { substeps: 8 });
    let rec2 = record("sp-test", t2, x2, Some(v2), f2, 0.5);
    let an2 = analyze(&rec2, &AnalysisSettings::default()).expect("analysis");
    let (_, _, m) = predict(&id, &rec2, Some(&an2), &s);
    assert!(m.nrmse < 0.03, "held-out NRMSE {}", m.nrmse);
}

#[test]
fn inverse_gives_the_requested_force_and_clamps_outside_the_band() {
    // a command-dependent Spencer model (linear law): alpha, alpha·u, c0, c0·u, c1, c1·u, k0,
    // k1, A, r, n, f0
    let layout = Layout::global(ModelKind::Spencer, CommandLaw::Linear, None, false, "A");
    let theta = vec![50.0, 600.0, 500.0, 3000.0, 5000.0, 30000.0, 2000.0, 500.0, 2000.0, 0.5, 2.0, 0.0];
    assert_eq!(layout.len(), theta.len());
    let ranges = vec![(1e-9, f64::INFINITY); layout.n_params];
    let id = mrlab_damper::identify::Identified {
        model: ModelKind::Spencer,
        layout,
        theta,
        eta_1_s: None,
        estimates: Vec::new(),
        per_record: Vec::new(),
        ranges,
        scales: mrlab_damper::model::DataScales { force_n: 1.0, velocity_m_s: 1.0, displacement_m: 1.0 },
        scheme: Scheme::Auto,
        step_check: mrlab_damper::integrate::StepCheck {
            scheme: Scheme::Auto,
            refined: Scheme::Auto,
            change_nrmse: 0.0,
        },
        warnings: Vec::new(),
        evaluations: 0,
        residual_lag1: 0.0,
        correlation: Vec::new(),
    };
    let mut inv = InverseModel::new(&id, (0.0, 1.0));
    let mut checked = 0;
    for &(z, y, x, v) in
        &[(0.5, 0.001, 0.004, 0.05), (-0.9, -0.002, -0.003, -0.08), (0.99, 0.0, 0.01, 0.0), (0.2, 0.0005, 0.0, 0.12)]
    {
        let st = [z, y];
        let f0 = inv.force_at(0.0, &st, x, v, 0.0);
        let f1 = inv.force_at(1.0, &st, x, v, 0.0);
        for frac in [0.0, 0.1, 0.37, 0.8, 1.0] {
            let target = f0 + frac * (f1 - f0);
            let r = inv.command(target, &st, x, v, 0.0);
            assert_eq!(r.clamp, Clamp::None);
            let back = inv.force_at(r.command, &st, x, v, 0.0);
            assert!((back - target).abs() <= 1e-9 * (f1 - f0).abs().max(1.0), "forward(inverse({target})) = {back}");
            checked += 1;
        }
        let (lo, hi) = (f0.min(f1), f0.max(f1));
        let below = inv.command(lo - 10.0, &st, x, v, 0.0);
        let above = inv.command(hi + 10.0, &st, x, v, 0.0);
        assert_eq!((below.clamp, above.clamp), (Clamp::Low, Clamp::High));
        assert!((below.force_n - lo).abs() < 1e-9 && (above.force_n - hi).abs() < 1e-9);
    }
    assert_eq!(checked, 20);
}
