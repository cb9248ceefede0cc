//! Fuzzy inference, damper model and controller laws against hand-derived values.

use mrlab_vehicle::control::{ControlParams, Controller, ControllerKind, Measurement};
use mrlab_vehicle::damper::{BinghamDamper, DamperModel, PolyDamper, ViscousDamper, YieldSplit};
use mrlab_vehicle::fuzzy::Mamdani;

use crate::common::{PID, RULES, SHEAR};

#[test]
fn fuzzy_single_rule_outputs_are_clipped_triangle_centroids() {
    let m = Mamdani::table_8_3(RULES);
    // both inputs at a term centre fire exactly one rule with strength 1. The output set is
    // that term's triangle (half-width 0.25 A) cut to the universe [-0.5, 0.5]:
    // interior terms have their centre as centroid; PL cut at 0.5 is the left half-triangle
    // from 0.25 to 0.5, whose continuous centroid is 0.5 - 0.25/3. The centroid is the
    // discrete sum Σ y μ / Σ μ over 201 points (as MATLAB's `defuzz`, which the thesis used):
    // with μ_k = k/50, y_k = 0.25 + 0.005 k (k = 0..50) that is
    // 0.25 + 0.005 (Σk²/50) / (Σk/50) = 0.25 + 0.005 · 101/3.
    let pl: f64 = 0.25 + 0.005 * 101.0 / 3.0;
    assert!((pl - (0.5 - 0.25 / 3.0)).abs() < 0.005 / 2.0, "within h/2 of the continuous centroid");
    let tol = 1e-12;
    assert!((m.eval(-3.0, -1.0) - pl).abs() < tol, "NL,NL → PL: {}", m.eval(-3.0, -1.0));
    assert!((m.eval(3.0, 1.0) + pl).abs() < tol, "PL,PL → NL");
    assert!(m.eval(0.0, 0.0).abs() < 1e-12, "S,S → S");
    assert!((m.eval(-1.5, 0.5) - 0.0).abs() < 1e-12, "NM,PM → S");
    assert!((m.eval(-1.5, 0.0) - 0.25).abs() < tol, "NM,S → PM: {}", m.eval(-1.5, 0.0));
    // saturation outside the ranges
    assert_eq!(m.eval(-30.0, -10.0), m.eval(-3.0, -1.0));
}

#[test]
fn fuzzy_rule_base_is_odd_symmetric() {
    // Table 8.3 satisfies rule[i][j] = 4 - rule[4-i][4-j], so u(-x1, -x2) = -u(x1, x2)
    let m = Mamdani::table_8_3(RULES);
    for &(a, b) in &[(0.3, 0.1), (-1.1, 0.7), (2.2, -0.4), (0.05, 0.95)] {
        assert!((m.eval(a, b) + m.eval(-a, -b)).abs() < 1e-12, "{a},{b}");
    }
}

#[test]
fn mr_damper_is_dissipative_and_saturates() {
    let d = PolyDamper::table_8_1(SHEAR);
    // F(0) = C4, F(0.5) = C1/8 + C2/4 + C3/2 + C4
    assert!((d.yield_force(0.0) - 336.2).abs() < 1e-12);
    let f_half = 150.0 / 8.0 - 225.0 / 4.0 + 407.15 / 2.0 + 336.2;
    assert!((d.yield_force(0.5) - f_half).abs() < 1e-9);
    assert_eq!(d.yield_force(2.0), d.yield_force(0.5), "current clamped to I_max");
    assert_eq!(d.yield_force(-1.0), d.yield_force(0.0), "no negative current");
    for v in [-1.0, -0.1, -1e-4, 1e-4, 0.02, 0.3] {
        for i in [0.0, 0.2, 0.5] {
            assert!(d.force(v, i) * v > 0.0, "force opposes motion at v={v}, i={i}");
        }
    }
    assert!((d.current_for(d.yield_force(0.3)) - 0.3).abs() < 1e-12);
}

#[test]
fn controller_laws() {
    let d: DamperModel = PolyDamper::table_8_1(SHEAR).into();
    let p = ControlParams::thesis(RULES, PID);
    let m = |v_s: f64, v_u: f64| Measurement { x_s: 0.0, v_s, x_u: 0.0, v_u, dt: 1e-3 };
    let mut sky = Controller::new(ControllerKind::SkyhookOnOff, p.clone());
    assert_eq!(sky.command(&m(0.2, 0.1), &d, &[]), 0.5);
    assert_eq!(sky.command(&m(0.2, 0.3), &d, &[]), 0.0);
    let mut gh = Controller::new(ControllerKind::Groundhook, p.clone());
    assert_eq!(gh.command(&m(0.1, -0.2), &d, &[]), 0.5);
    assert_eq!(gh.command(&m(0.3, 0.2), &d, &[]), 0.0);
    // PID on x_s - x_u: Kp e + Ki ∫e + Kd de/dt with a step from e = 0 to e = 0.01 m
    let mut pid = Controller::new(ControllerKind::Pid, p.clone());
    let _ = pid.command(&Measurement { x_s: 0.0, v_s: 0.0, x_u: 0.0, v_u: 0.0, dt: 1e-3 }, &d, &[]);
    let u = pid.command(&Measurement { x_s: 0.01, v_s: 0.0, x_u: 0.0, v_u: 0.0, dt: 1e-3 }, &d, &[]);
    let expect = 10.0 * 0.01 + 0.05 * 0.01 * 1e-3 + 15.0 * 0.01 / 1e-3;
    assert!((u - expect).abs() < 1e-9, "{u} vs {expect}");
    // fuzzy-clipped: the rule output is a desired body force (positive up), applied only when
    // the damper's force on the body (−F_d, sign of −v_rel) has that sign
    let mut fc = Controller::new(ControllerKind::FuzzyClipped, p.clone());
    let fz = Mamdani::table_8_3(RULES);
    let at = |v_rel: f64, v_s: f64| Measurement { x_s: 0.0, v_s, x_u: 0.0, v_u: v_s - v_rel, dt: 1e-3 };
    // (PM, PM) → NL: push down while extending, the damper can: |u| = 0.25 A
    assert!((fc.command(&at(1.5, 0.5), &d, &[]) - fz.eval(1.5, 0.5).abs()).abs() < 1e-12);
    assert!(fz.eval(1.5, 0.5) < -0.2);
    // (PM, NL) → PM: push up while extending, the damper cannot
    assert!(fz.eval(1.5, -1.0) > 0.2);
    assert_eq!(fc.command(&at(1.5, -1.0), &d, &[]), 0.0);
    // (NM, NM) → PL: push up while compressing, the damper can
    assert!((fc.command(&at(-1.5, -0.5), &d, &[]) - fz.eval(-1.5, -0.5)).abs() < 1e-12);
    // continuous skyhook asks for the total force c_sky |v_s|
    let mut cs = Controller::new(ControllerKind::Skyhook, p);
    // v_rel = 0.1 m/s: the damper spans F(0) + c_v v = 436 N to F(0.5) + c_v v = 602 N, and
    // c_sky v_s = 510 N lies inside
    let i = cs.command(&m(0.17, 0.07), &d, &[]);
    let f = d.force(0.0, 0.1, i, &[]);
    assert!(i > 0.0 && i < d.i_max(), "the request lies inside the band: {i}");
    assert!((f - 3000.0 * 0.17).abs() < 1e-9, "force {f} for current {i}");
}

#[test]
fn bingham_split_recovers_an_exactly_linear_yield_relation() {
    // yield stresses built so that F(I) = 250 N + 0.06 N/Pa · τ_y(I) holds exactly: the
    // regression must return that intercept and slope with zero residual
    let f = |i: f64| ((SHEAR[0] * i + SHEAR[1]) * i + SHEAR[2]) * i + SHEAR[3];
    let tau: Vec<(f64, f64)> = [0.1, 0.2, 0.3, 0.4, 0.5].iter().map(|&i| (i, (f(i) - 250.0) / 0.06)).collect();
    let s = BinghamDamper::split(SHEAR, &tau).expect("split");
    assert!(
        (s.viscous_n - 250.0).abs() < 1e-9 && (s.slope_n_pa - 0.06).abs() < 1e-12 && s.rms_residual_n < 1e-9,
        "{s:?}"
    );
    assert!(BinghamDamper::split(SHEAR, &tau[..1]).is_none(), "one current cannot split");
    // the damper built from it gives F(I) at the reference velocity (tanh(v_ref/v_s) = 1 − 2e-11)
    let v_ref = 0.12;
    let d = BinghamDamper::from_split(SHEAR, &s, v_ref, 0.01, 0.5, 0.01);
    assert!((d.c_po_n_s_m - 250.0 / v_ref).abs() < 1e-9);
    for i in [0.0, 0.1, 0.25, 0.5] {
        assert!((d.force(v_ref, i) - f(i)).abs() < 1e-6, "peak force at {i} A: {} vs {}", d.force(v_ref, i), f(i));
        assert!((d.force(-v_ref, i) + f(i)).abs() < 1e-6, "odd in v");
        assert!((d.yield_force(i) - (f(i) - 250.0)).abs() < 1e-9);
    }
    for v in [-1.0, -0.05, -1e-4, 1e-4, 0.3] {
        assert!(d.force(v, 0.3) * v > 0.0, "dissipative at {v}");
    }
    // a split whose viscous part exceeds F(I) leaves no negative yield force
    let big = YieldSplit { viscous_n: 1000.0, ..s };
    let d = BinghamDamper::from_split(SHEAR, &big, v_ref, 0.01, 0.5, 0.01);
    assert_eq!(d.yield_force(0.0), 0.0);
}

#[test]
fn every_damper_model_is_inverted_by_current_for() {
    let f_of = |d: &DamperModel, i: f64| d.force(0.0, 0.08, i, &[]);
    let s = BinghamDamper::split(SHEAR, &[(0.1, 2012.0), (0.3, 3033.0), (0.5, 4087.0)]).expect("split");
    let models: Vec<DamperModel> = vec![
        PolyDamper::table_8_1(SHEAR).into(),
        DamperModel::Bingham(BinghamDamper::from_split(SHEAR, &s, 0.126, 0.01, 0.5, 0.01)),
        DamperModel::Viscous(ViscousDamper { c_min_n_s_m: 500.0, c_max_n_s_m: 4000.0, i_max_a: 0.5, tau_s: 0.01 }),
    ];
    for d in &models {
        let (lo, hi) = (f_of(d, 0.0), f_of(d, d.i_max()));
        assert!(hi > lo, "{}: force grows with current", d.name());
        for frac in [0.0, 0.3, 0.9, 1.0] {
            let want = lo + frac * (hi - lo);
            let i = d.current_for(want, 0.0, 0.08, &[]);
            assert!((f_of(d, i) - want).abs() < 1e-6 * hi, "{}: {want} N at {i} A gives {}", d.name(), f_of(d, i));
        }
        assert_eq!(d.current_for(lo * 0.5, 0.0, 0.08, &[]), 0.0, "{}: below the band → 0 A", d.name());
        assert_eq!(d.current_for(hi * 2.0, 0.0, 0.08, &[]), d.i_max(), "{}: above the band → I_max", d.name());
    }
}

#[test]
fn sinusoid_response_of_a_fitted_dahl_model_follows_the_closed_form() {
    // Dahl at constant |v| sign: ż = σ (v − |v| z) gives z = 1 − 2 exp(−σ (x_start − x)) on the
    // stroke down from x = X (z(X) = −1 after the previous up-stroke saturates); at the middle
    // of the down-stroke the force is c_x v − F_d z + f0 − f0 (static force taken off)
    use mrlab_damper::model::{Layout, ModelKind};
    let (c_x, f_d, sigma) = (1500.0, 200.0, 800.0);
    let d = crate::common::fitted(Layout::per_test(ModelKind::Dahl), vec![0.0, c_x, f_d, sigma, 30.0], (0.0, 1.0));
    let (amp, f) = (0.01, 2.0);
    let r = mrlab_vehicle::damper::sinusoid_response(&d, amp, f, 0.5, 4, 4000);
    // sample at x = 0 on the down-stroke (v < 0): the stroke has travelled X from the top,
    // where z started from +1 (saturated by the preceding up-stroke): z = −1 + 2 exp(−σ X)
    let (k, _) = r
        .iter()
        .enumerate()
        .filter(|(_, p)| p.1 < 0.0)
        .min_by(|a, b| a.1.0.abs().total_cmp(&b.1.0.abs()))
        .expect("down-stroke");
    let (x, v, force) = r[k];
    let z = -1.0 + 2.0 * (-sigma * (amp - x)).exp();
    let want = c_x * v + f_d * z;
    assert!((force - want).abs() < 1e-6 * f_d, "force {force} vs closed form {want} at x = {x}");
    // an algebraic model: the Bingham reading at v_ref returns F(I)
    let s = BinghamDamper::split(SHEAR, &[(0.1, 2012.0), (0.3, 3033.0), (0.5, 4087.0)]).expect("split");
    let b =
        DamperModel::Bingham(BinghamDamper::from_split(SHEAR, &s, std::f64::consts::TAU * f * amp, 0.002, 0.5, 0.01));
    let peak =
        mrlab_vehicle::damper::sinusoid_response(&b, amp, f, 0.4, 1, 4000).iter().fold(0.0f64, |m, p| m.max(p.2.abs()));
    let poly = ((SHEAR[0] * 0.4 + SHEAR[1]) * 0.4 + SHEAR[2]) * 0.4 + SHEAR[3];
    assert!((peak / poly - 1.0).abs() < 1e-6, "peak over the stroke {peak} vs F(0.4) {poly}");
}
