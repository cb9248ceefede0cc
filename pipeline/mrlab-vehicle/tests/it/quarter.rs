//! The quarter car against exact linear results: frequency response, stationary response to
//! white-noise road velocity (Lyapunov), integrator agreement and the energy balance.

use mrlab_core::trace::NullTrace;
use mrlab_vehicle::control::ControllerKind;
use mrlab_vehicle::linear;
use mrlab_vehicle::quarter::{self, Integrator, QuarterCar, RoadInput, TyreContact};
use rand::SeedableRng as _;
use rand_distr::{Distribution as _, StandardNormal};

use crate::common::settings;

const CAR: QuarterCar = QuarterCar::TABLE_8_5;

#[test]
fn harmonic_response_matches_the_exact_transmissibility() {
    let dt = 2e-4;
    for f in [0.5, 1.0, 1.9, 4.0, 9.0, 15.0, 25.0] {
        let periods = (f * 12.0f64).max(24.0);
        let t_end = periods / f;
        let n = (t_end / dt) as usize;
        let amp = 0.01;
        let z: Vec<f64> = (0..n).map(|k| amp * (std::f64::consts::TAU * f * k as f64 * dt).sin()).collect();
        let r = quarter::simulate(
            &CAR,
            &RoadInput { dt_s: dt, z_m: vec![z] },
            &settings(ControllerKind::Passive, Integrator::Rk4, 0.0),
            "",
            &mut NullTrace,
        )
        .expect("runs");
        // steady state: the slowest mode decays with ζω ≈ 2.5 1/s, so the last quarter is
        // free of the start-up transient to < 1e-6
        let tail = &r.trace.body_m[3 * n / 4..];
        let peak = tail.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        let (x1, x2) = linear::transmissibility(&CAR, f);
        // sampled peaks miss the true maximum by < (π f dt)²/2 ≈ 1.2e-4 at 25 Hz; the
        // piecewise-linear road adds (2π f dt)²/24 — 0.2 % covers both
        assert!((peak / amp / x1.norm() - 1.0).abs() < 2e-3, "{f} Hz body: {} vs {}", peak / amp, x1.norm());
        let tail2 = &r.trace.wheel_m[3 * n / 4..];
        let peak2 = tail2.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        assert!((peak2 / amp / x2.norm() - 1.0).abs() < 2e-3, "{f} Hz wheel: {} vs {}", peak2 / amp, x2.norm());
    }
    // the body resonance lies below 2 Hz (c8.resonance_freq) and the wheel hop near 16.8 Hz
    assert!(CAR.body_frequency_hz() < 2.0 && CAR.body_frequency_hz() > 1.8);
    assert!((CAR.wheel_frequency_hz() - 16.8).abs() < 0.1);
}

#[test]
fn white_noise_velocity_response_matches_the_lyapunov_solution() {
    // road velocity white noise of intensity q: piecewise-constant samples of variance q/dt
    let q: f64 = 1e-4; // m²/s
    let dt = 1e-3;
    let t_total = 3000.0;
    let n = (t_total / dt) as usize;
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(42);
    let mut z = Vec::with_capacity(n);
    let mut zk = 0.0;
    let sd = (q / dt).sqrt();
    for _ in 0..n {
        z.push(zk);
        let e: f64 = StandardNormal.sample(&mut rng);
        zk += sd * e * dt;
    }
    let r = quarter::simulate(
        &CAR,
        &RoadInput { dt_s: dt, z_m: vec![z] },
        &settings(ControllerKind::Passive, Integrator::Rk4, 5.0),
        "",
        &mut NullTrace,
    )
    .expect("runs");
    let exact = linear::white_noise_rms(&CAR, q).expect("stable");
    // the slowest correlation time is ~0.4 s, so 3000 s holds ~3500 independent samples:
    // the RMS estimates scatter by ~1.2 % (1σ); ±5 % is about 4σ
    for (name, got, want) in [
        ("travel", r.metrics.rms_travel_m, exact.travel_m),
        ("road holding", r.metrics.rms_road_holding_m, exact.road_holding_m),
        ("body acceleration", r.metrics.rms_acc_m_s2, exact.body_acc_m_s2),
    ] {
        assert!((got / want - 1.0).abs() < 0.05, "{name}: simulated {got} vs Lyapunov {want}");
    }
}

#[test]
fn lyapunov_solver_matches_a_scalar_case() {
    // ẋ = -a x + w, E[w w] = q δ  →  P = q / (2a)
    let a = nalgebra::DMatrix::from_element(1, 1, -3.0);
    let qm = nalgebra::DMatrix::from_element(1, 1, 0.6);
    let p = linear::lyapunov(&a, &qm).expect("stable");
    assert!((p[(0, 0)] - 0.1).abs() < 1e-15);
    let unstable = nalgebra::DMatrix::from_element(1, 1, 0.0);
    assert!(linear::lyapunov(&unstable, &qm).is_err());
}

#[test]
fn rk4_and_dormand_prince_agree_on_the_semi_active_car() {
    let dt = 1e-3;
    let (z, _) = mrlab_vehicle::road::filtered_white_noise(mrlab_vehicle::road::RoadClass::D, 25.0, dt, 10_000, 9);
    let road = RoadInput { dt_s: dt, z_m: vec![z] };
    for c in [ControllerKind::Fuzzy, ControllerKind::SkyhookOnOff, ControllerKind::Pid] {
        let a = quarter::simulate(&CAR, &road, &settings(c, Integrator::Rk4, 1.0), "", &mut NullTrace).expect("rk4");
        let b = quarter::simulate(
            &CAR,
            &road,
            &settings(c, Integrator::Dopri45 { rtol: 1e-9, atol: 1e-12 }, 1.0),
            "",
            &mut NullTrace,
        )
        .expect("dopri");
        // both see the same zero-order-hold commands; RK4 at 1 ms has a local error of
        // (ω dt)^5 with ω up to 2π·16 Hz and the 10 ms coil lag: agreement to 0.5 %
        let rel = (a.metrics.rms_acc_m_s2 / b.metrics.rms_acc_m_s2 - 1.0).abs();
        assert!(rel < 5e-3, "{c:?}: rk4 {} vs dopri {}", a.metrics.rms_acc_m_s2, b.metrics.rms_acc_m_s2);
    }
}

#[test]
fn energy_balance_closes() {
    // work done by the tyre on the wheel = damper + tyre-damper dissipation + change of
    // stored energy; checked for the passive car on a class-C road by trapezoidal sums
    let dt = 5e-4;
    let (z, _) = mrlab_vehicle::road::filtered_white_noise(mrlab_vehicle::road::RoadClass::C, 20.0, dt, 40_000, 2);
    let road = RoadInput { dt_s: dt, z_m: vec![z.clone()] };
    let r =
        quarter::simulate(&CAR, &road, &settings(ControllerKind::Passive, Integrator::Rk4, 0.0), "", &mut NullTrace)
            .expect("runs");
    let t = &r.trace;
    let n = t.body_m.len();
    let v = |x: &[f64], k: usize| {
        if k == 0 {
            (x[1] - x[0]) / dt
        } else if k + 1 == n {
            (x[k] - x[k - 1]) / dt
        } else {
            (x[k + 1] - x[k - 1]) / (2.0 * dt)
        }
    };
    let energy = |k: usize| {
        let v1 = v(&t.body_m, k);
        let v2 = v(&t.wheel_m, k);
        0.5 * CAR.m_s_kg * v1 * v1
            + 0.5 * CAR.m_u_kg * v2 * v2
            + 0.5 * CAR.k_s_n_m * t.travel_m[k].powi(2)
            + 0.5 * CAR.k_t_n_m * (t.wheel_m[k] - t.road_m[k]).powi(2)
    };
    // power into the system through the road: −F_tyre ż_r (the tyre pulls the road up when extended); out: damper F_d v_rel and tyre damper C2 (v2 - ż_r)²
    let mut net = 0.0;
    let mut dissipated = 0.0;
    for k in 1..n - 1 {
        let zr_dot = v(&t.road_m, k);
        let vrel = v(&t.body_m, k) - v(&t.wheel_m, k);
        let p_in = -t.tyre_force_n[k] * zr_dot;
        let p_d = t.damper_force_n[k] * vrel + CAR.c_t_n_s_m * (v(&t.wheel_m, k) - zr_dot).powi(2);
        net += (p_in - p_d) * dt;
        dissipated += p_d * dt;
    }
    let stored = energy(n - 2) - energy(1);
    // central differences of the sampled trace: O(dt²) errors, ~1 % of the dissipated energy
    assert!(
        (net - stored).abs() < 0.02 * dissipated,
        "balance: net input {net} J, stored {stored} J, dissipated {dissipated} J"
    );
    assert!(dissipated > 0.0);
}

#[test]
fn a_fitted_viscous_dahl_model_in_the_loop_is_the_passive_car() {
    // Dahl with F_d = 0 and k_x = 0 is c_x v + f0; the static force f0 is taken off, so with
    // c_x = C1 the car must be the passive one (the Dahl state is integrated but unused; σ = 1
    // keeps one RK4 step per interval, so the arithmetic is the same to rounding)
    use mrlab_damper::model::{Layout, ModelKind};
    let dt = 1e-3;
    let (z, _) = mrlab_vehicle::road::filtered_white_noise(mrlab_vehicle::road::RoadClass::D, 25.0, dt, 8000, 4);
    let road = RoadInput { dt_s: dt, z_m: vec![z] };
    let passive =
        quarter::simulate(&CAR, &road, &settings(ControllerKind::Passive, Integrator::Rk4, 0.0), "", &mut NullTrace)
            .expect("passive");
    let mut s = settings(ControllerKind::PassiveSoft, Integrator::Rk4, 0.0);
    s.damper =
        crate::common::fitted(Layout::per_test(ModelKind::Dahl), vec![0.0, CAR.c_s_n_s_m, 0.0, 1.0, 80.0], (0.0, 1.0));
    let fitted = quarter::simulate(&CAR, &road, &s, "", &mut NullTrace).expect("fitted");
    let scale = passive.trace.body_acc_m_s2.iter().fold(0.0f64, |m, a| m.max(a.abs()));
    for (k, (a, b)) in passive.trace.body_acc_m_s2.iter().zip(&fitted.trace.body_acc_m_s2).enumerate() {
        assert!((a - b).abs() < 1e-9 * scale, "sample {k}: {a} vs {b}");
    }
}

#[test]
fn a_fitted_hysteretic_model_is_sub_stepped_to_the_adaptive_reference() {
    // a command-dependent Dahl model (c_x, F_d linear in the current) with σ = 3000 1/m: its
    // state rate σ|v| reaches ~1500 1/s, beyond one RK4 step of 1 ms per interval; the
    // simulator sub-steps it, and the result must agree with Dormand-Prince at rtol 1e-9 as
    // closely as the linear car does (0.5 %), while dissipating energy on average
    use mrlab_damper::model::{CommandLaw, Layout, ModelKind};
    let dt = 1e-3;
    let (z, _) = mrlab_vehicle::road::filtered_white_noise(mrlab_vehicle::road::RoadClass::D, 25.0, dt, 10_000, 9);
    let road = RoadInput { dt_s: dt, z_m: vec![z] };
    let layout = Layout::global(ModelKind::Dahl, CommandLaw::Linear, None, false, "A");
    // k_x, c_x, c_x·u, F_d, F_d·u, σ, f0
    let damper = crate::common::fitted(layout, vec![0.0, 800.0, 2000.0, 150.0, 400.0, 3000.0, 40.0], (0.0, 1.0));
    assert!(damper.substeps(dt, 0.5) > 1, "the test needs a model beyond one step per interval");
    for c in [ControllerKind::SkyhookOnOff, ControllerKind::Skyhook, ControllerKind::Fuzzy] {
        let mut a = settings(c, Integrator::Rk4, 1.0);
        a.damper = damper.clone();
        let mut b = a.clone();
        b.integrator = Integrator::Dopri45 { rtol: 1e-9, atol: 1e-12 };
        let ra = quarter::simulate(&CAR, &road, &a, "", &mut NullTrace).expect("rk4");
        let rb = quarter::simulate(&CAR, &road, &b, "", &mut NullTrace).expect("dopri");
        let rel = (ra.metrics.rms_acc_m_s2 / rb.metrics.rms_acc_m_s2 - 1.0).abs();
        assert!(rel < 5e-3, "{c:?}: rk4 {} vs dopri {}", ra.metrics.rms_acc_m_s2, rb.metrics.rms_acc_m_s2);
        assert!(ra.metrics.damper_power_w > 0.0, "{c:?}: mean damper power {}", ra.metrics.damper_power_w);
        let peak = ra.trace.current_a.iter().fold(0.0f64, |m, i| m.max(*i));
        assert!(peak > 0.5 && peak <= 1.0, "{c:?}: the command uses the model's 0-1 A range: {peak}");
    }
}

#[test]
fn active_skyhook_matches_its_lyapunov_solution() {
    // F_d = C1 v_rel + c_sky v1 is linear: the same exact stationary solution as the passive
    // car with the sky damper in A; same record and tolerance argument as the passive check
    let q: f64 = 1e-4;
    let dt = 1e-3;
    let n = (3000.0 / dt) as usize;
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(43);
    let mut z = Vec::with_capacity(n);
    let mut zk = 0.0;
    let sd = (q / dt).sqrt();
    for _ in 0..n {
        z.push(zk);
        let e: f64 = StandardNormal.sample(&mut rng);
        zk += sd * e * dt;
    }
    let s = settings(ControllerKind::ActiveSkyhook, Integrator::Rk4, 5.0);
    let r = quarter::simulate(&CAR, &RoadInput { dt_s: dt, z_m: vec![z] }, &s, "", &mut NullTrace).expect("runs");
    let exact = linear::white_noise_rms_sky(&CAR, s.control.c_sky, q).expect("stable");
    let passive = linear::white_noise_rms(&CAR, q).expect("stable");
    assert!(exact.body_acc_m_s2 < passive.body_acc_m_s2, "the sky damper improves comfort");
    for (name, got, want) in [
        ("travel", r.metrics.rms_travel_m, exact.travel_m),
        ("road holding", r.metrics.rms_road_holding_m, exact.road_holding_m),
        ("body acceleration", r.metrics.rms_acc_m_s2, exact.body_acc_m_s2),
    ] {
        assert!((got / want - 1.0).abs() < 0.05, "{name}: simulated {got} vs Lyapunov {want}");
    }
}

#[test]
fn a_wheel_off_the_road_falls_with_the_car_at_g() {
    // the road drops 0.15 m under a car at rest: the unilateral tyre lets the wheel leave the
    // road, and while it is off only gravity acts on the car, so its centre of mass accelerates
    // at exactly −g (internal suspension forces cancel; RK4 integrates constant acceleration
    // exactly). The bilateral tyre instead pulls the wheel down (tension beyond the static load).
    let dt = 1e-3;
    let n = 3000;
    let z: Vec<f64> = (0..n).map(|k| if k < 500 { 0.0 } else { -0.15 }).collect();
    let road = RoadInput { dt_s: dt, z_m: vec![z] };
    let mut s = settings(ControllerKind::Passive, Integrator::Rk4, 0.0);
    s.tyre = TyreContact::Unilateral;
    let r = quarter::simulate(&CAR, &road, &s, "", &mut NullTrace).expect("runs");
    let t = &r.trace;
    let m = CAR.m_s_kg + CAR.m_u_kg;
    let w = CAR.static_load_n();
    let off: Vec<bool> = t.tyre_force_n.iter().map(|f| *f >= w).collect();
    let first = off.iter().position(|o| *o).expect("the wheel leaves the road");
    let flight = off[first..].iter().position(|o| !*o).expect("and lands again");
    assert!(first <= 501 && flight > 50, "airborne from sample {first} for {flight} samples");
    let g = 9.80665;
    let x_cm: Vec<f64> = (0..n).map(|k| (CAR.m_s_kg * t.body_m[k] + CAR.m_u_kg * t.wheel_m[k]) / m).collect();
    for k in first + 1..first + flight - 1 {
        let a = (CAR.m_s_kg * t.body_acc_m_s2[k] + CAR.m_u_kg * t.wheel_acc_m_s2[k]) / m;
        assert!((a + g).abs() < 1e-9 * g, "sample {k}: centre-of-mass acceleration {a}");
        let dd = (x_cm[k + 1] - 2.0 * x_cm[k] + x_cm[k - 1]) / (dt * dt);
        assert!((dd + g).abs() < 1e-6 * g, "sample {k}: integrated centre of mass {dd}");
    }
    // the contact force W − F_t is never negative; the bilateral tyre's is
    assert!(t.tyre_force_n.iter().all(|f| w - f >= -1e-9 * w));
    assert!(r.metrics.airborne_fraction > 0.0);
    s.tyre = TyreContact::Bilateral;
    let b = quarter::simulate(&CAR, &road, &s, "", &mut NullTrace).expect("runs");
    assert!(b.trace.tyre_force_n.iter().any(|f| *f > 1.5 * w), "the linear tyre pulls the wheel down");
    assert_eq!(b.metrics.airborne_fraction, 0.0);
}

#[test]
fn mr_damper_settings_keep_their_order_under_a_second_integrator() {
    // the chapter-8 Bingham damper on a class-B road at 25 m/s: RK4 at 1 ms and Dormand-Prince
    // at rtol 1e-9 agree within 0.5 % for every setting, and the physics orders them: more
    // damping (passive-hard) travels less than the off state, and on-off skyhook rides better
    // than the off state (the report's sweep: +4.5 % vs −3.3 % against passive)
    let dt = 1e-3;
    let (z, _) = mrlab_vehicle::road::filtered_white_noise(mrlab_vehicle::road::RoadClass::B, 25.0, dt, 30_000, 8000);
    let road = RoadInput { dt_s: dt, z_m: vec![z] };
    let mut out = Vec::new();
    for c in [ControllerKind::PassiveSoft, ControllerKind::PassiveHard, ControllerKind::SkyhookOnOff] {
        let mut a = settings(c, Integrator::Rk4, 2.0);
        a.damper =
            mrlab_vehicle::damper::DamperModel::Bingham(mrlab_vehicle::thesis::bingham(crate::common::SHEAR, 2.0));
        a.tyre = TyreContact::Unilateral;
        let mut b = a.clone();
        b.integrator = Integrator::Dopri45 { rtol: 1e-9, atol: 1e-12 };
        let ra = quarter::simulate(&CAR, &road, &a, "", &mut NullTrace).expect("rk4").metrics;
        let rb = quarter::simulate(&CAR, &road, &b, "", &mut NullTrace).expect("dopri").metrics;
        for (what, x, y) in [("acc", ra.rms_acc_m_s2, rb.rms_acc_m_s2), ("travel", ra.rms_travel_m, rb.rms_travel_m)] {
            assert!((x / y - 1.0).abs() < 5e-3, "{c:?} {what}: rk4 {x} vs dopri {y}");
        }
        out.push(ra);
    }
    assert!(out[1].rms_travel_m < out[0].rms_travel_m, "hard {} < soft {}", out[1].rms_travel_m, out[0].rms_travel_m);
    assert!(
        out[2].rms_acc_m_s2 < out[0].rms_acc_m_s2,
        "skyhook {} < soft {}",
        out[2].rms_acc_m_s2,
        out[0].rms_acc_m_s2
    );
}

#[test]
fn the_literal_reading_is_a_signed_force_without_c1() {
    use mrlab_vehicle::damper::{DamperModel, LiteralForce};
    let d = DamperModel::Literal(LiteralForce { c: crate::common::SHEAR, i_max_a: 0.5, tau_s: 0.01 });
    let f = |i: f64| {
        ((crate::common::SHEAR[0] * i + crate::common::SHEAR[1]) * i + crate::common::SHEAR[2]) * i
            + crate::common::SHEAR[3]
    };
    assert_eq!(d.force(0.0, 0.3, 0.2, &[]), f(0.2));
    assert_eq!(d.force(0.0, 0.3, -0.2, &[]), -f(0.2), "a negative current pushes the other way, whatever the velocity");
    assert_eq!(d.force(0.0, 0.3, 0.0, &[]), 0.0);
    assert_eq!(d.i_min(), -0.5);
    let dt = 1e-3;
    let (z, _) = mrlab_vehicle::road::filtered_white_noise(mrlab_vehicle::road::RoadClass::B, 20.0, dt, 6000, 3);
    let mut s = settings(ControllerKind::Fuzzy, Integrator::Rk4, 1.0);
    s.damper = d;
    let r = quarter::simulate(&CAR, &RoadInput { dt_s: dt, z_m: vec![z] }, &s, "", &mut NullTrace).expect("runs");
    assert!(
        r.trace.current_a.iter().any(|i| *i < -0.05) && r.trace.current_a.iter().any(|i| *i > 0.05),
        "the signed fuzzy current is applied"
    );
    // the force element is not dissipative: it works against the relative motion at times
    let against = r
        .trace
        .damper_force_n
        .iter()
        .zip(r.trace.travel_m.windows(2))
        .filter(|(f, w)| **f * (w[1] - w[0]) < 0.0)
        .count();
    assert!(against > 100, "{against} samples feeding energy in");
}
