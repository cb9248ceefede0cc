//! The integrators against the exact solution of the viscous Dahl evolution.
//!
//! `ż = σ (v − |v| z)` depends on the displacement path only: with the velocity linear between
//! samples (as the simulator interpolates it), over a step where v keeps its sign
//! `z₁ = s − (s − z₀) exp(−σ |Δx|)` with `s = sgn v` and `Δx = (v₀ + v₁) Δt / 2`; a step where v
//! changes sign splits at the zero crossing. Everything else about the simulation is then exact,
//! so the error is the scheme's alone.

use mrlab_damper::integrate::Scheme;
use mrlab_damper::model::ModelKind;

use super::synthetic::{model_force, sine};

fn exact_dahl_z(v: &[f64], dt: f64, sigma: f64) -> Vec<f64> {
    let mut z = 0.0f64;
    let mut out = vec![0.0; v.len()];
    let step = |z: f64, dx: f64, s: f64| s - (s - z) * (-sigma * dx.abs()).exp();
    for i in 0..v.len() {
        out[i] = z;
        if i + 1 == v.len() {
            break;
        }
        let (v0, v1) = (v[i], v[i + 1]);
        if v0 * v1 >= 0.0 {
            let s = if v0 + v1 >= 0.0 { 1.0 } else { -1.0 };
            z = step(z, 0.5 * (v0 + v1) * dt, s);
        } else {
            let tau = v0 / (v0 - v1) * dt;
            z = step(z, 0.5 * v0 * tau, v0.signum());
            z = step(z, 0.5 * v1 * (dt - tau), v1.signum());
        }
    }
    out
}

#[test]
fn rk4_and_sdirk2_converge_to_the_exact_dahl_solution_at_their_orders() {
    // 10 mm at 2 Hz sampled at 200 Hz (100 samples per cycle, as the coarse real records);
    // σ = 2000 1/m: a yield over 0.5 mm, stiff against the sample interval (σ v_max Δt = 0.63)
    let (_, x, v, a) = sine(0.01, 2.0, 200.0, 3.0);
    let dt = 1.0 / 200.0;
    let sigma = 2000.0;
    // F = F_d z with F_d = 1: the force is the state
    let theta = [0.0, 0.0, 1.0, sigma, 0.0];
    let z = exact_dahl_z(&v, dt, sigma);
    let err = |scheme: Scheme| {
        let f = model_force(ModelKind::Dahl, &theta, &x, &v, &a, dt, scheme);
        f.iter().zip(&z).map(|(p, q)| (p - q).abs()).fold(0.0f64, f64::max)
    };
    let rk: Vec<f64> = [2, 4, 8, 16].iter().map(|&m| err(Scheme::Rk4 { substeps: m })).collect();
    let sd: Vec<f64> = [2, 4, 8, 16].iter().map(|&m| err(Scheme::Sdirk2 { substeps: m })).collect();
    // fourth order away from the two velocity kinks per cycle, where the right-hand side is only
    // continuous: observed ratios per halving above 2^2.5; the second-order SDIRK above 2^1.5
    for k in 1..4 {
        assert!(rk[k] < rk[k - 1] / 5.6, "RK4 errors {rk:?}");
        assert!(sd[k] < sd[k - 1] / 2.8, "SDIRK2 errors {sd:?}");
    }
    assert!(rk[3] < 1e-6 && sd[3] < 2e-4, "RK4 {rk:?} SDIRK2 {sd:?}");
    // the automatic choice is converged well below a typical fit error
    let auto = err(Scheme::Auto);
    assert!(auto < 1e-3, "auto scheme error {auto}");
}

#[test]
fn sdirk2_stays_stable_where_rk4_with_one_step_blows_up() {
    // a sharp yield (σ = 2e5 1/m, 5 µm) at 200 Hz: σ v_max Δt = 63, far outside RK4's stability
    let (_, x, v, a) = sine(0.01, 2.0, 200.0, 2.0);
    let dt = 1.0 / 200.0;
    let theta = [0.0, 0.0, 1.0, 2e5, 0.0];
    let z = exact_dahl_z(&v, dt, 2e5);
    let rk = model_force(ModelKind::Dahl, &theta, &x, &v, &a, dt, Scheme::Rk4 { substeps: 1 });
    assert!(rk.iter().any(|f| !f.is_finite() || f.abs() > 10.0), "explicit RK4 should fail here");
    let sd = model_force(ModelKind::Dahl, &theta, &x, &v, &a, dt, Scheme::Sdirk2 { substeps: 4 });
    let err = sd.iter().zip(&z).map(|(p, q)| (p - q).abs()).fold(0.0f64, f64::max);
    assert!(err < 0.05, "L-stable SDIRK2 keeps |z| <= 1 and tracks the exact solution: {err}");
}

#[test]
fn an_oversampled_record_is_stepped_over_several_samples_and_stays_accurate() {
    // 10 kHz record of a 2 Hz test: the automatic scheme steps over several samples and
    // interpolates the states between them (cubic Hermite)
    use mrlab_damper::integrate::{ParamMap, SimInput, resolve};
    use mrlab_damper::model::Layout;
    let (_, x, v, a) = sine(0.01, 2.0, 10_000.0, 2.0);
    let dt = 1e-4;
    let sigma = 300.0;
    let theta = [0.0, 0.0, 1.0, sigma, 0.0];
    let layout = Layout::per_test(ModelKind::Dahl);
    let ranges = vec![(f64::NEG_INFINITY, f64::INFINITY); layout.n_params];
    let pm = ParamMap { layout: &layout, theta: &theta, ranges: &ranges };
    let dynamics = ModelKind::Dahl.dynamics();
    let scheme = resolve(dynamics.as_ref(), &pm, &SimInput { dt, x: &x, v: &v, a: &a, u: &[0.5] }, Scheme::Auto);
    assert!(matches!(scheme, Scheme::Rk4Span { samples } if samples >= 4), "{scheme:?}");
    let z = exact_dahl_z(&v, dt, sigma);
    let f = model_force(ModelKind::Dahl, &theta, &x, &v, &a, dt, Scheme::Auto);
    let err = f.iter().zip(&z).map(|(p, q)| (p - q).abs()).fold(0.0f64, f64::max);
    assert!(err < 1e-4, "span stepping error {err}");
}
