//! The six-DOF three-wheeler against an independently assembled linear model (mass,
//! damping and stiffness matrices from the corner kinematics of eq. 8.13), and its symmetry.

use mrlab_core::trace::NullTrace;
use mrlab_vehicle::control::ControllerKind;
use mrlab_vehicle::quarter::{Integrator, RoadInput};
use mrlab_vehicle::three_wheeler::{self, ThreeWheeler};
use nalgebra::{DMatrix, DVector};

use crate::common::settings;

/// A complex amplitude (re, im) of the reference solve.
#[derive(Clone, Copy, Debug, PartialEq)]
struct C(f64, f64);

impl C {
    fn norm(self) -> f64 {
        self.0.hypot(self.1)
    }
}

/// Solves (K − ω²M + iωC) X = F by the real 12×12 block form.
fn solve_harmonic(
    m: &DMatrix<f64>,
    c: &DMatrix<f64>,
    k: &DMatrix<f64>,
    f_re: &DVector<f64>,
    f_im: &DVector<f64>,
    w: f64,
) -> Vec<C> {
    let n = m.nrows();
    let a = k - m * (w * w);
    let b = c * w;
    let mut big = DMatrix::<f64>::zeros(2 * n, 2 * n);
    big.view_mut((0, 0), (n, n)).copy_from(&a);
    big.view_mut((0, n), (n, n)).copy_from(&(-&b));
    big.view_mut((n, 0), (n, n)).copy_from(&b);
    big.view_mut((n, n), (n, n)).copy_from(&a);
    let mut rhs = DVector::<f64>::zeros(2 * n);
    rhs.rows_mut(0, n).copy_from(f_re);
    rhs.rows_mut(n, n).copy_from(f_im);
    let x = big.lu().solve(&rhs).expect("regular");
    (0..n).map(|i| C(x[i], x[n + i])).collect()
}

#[test]
fn passive_response_matches_the_assembled_linear_model() {
    let car = ThreeWheeler::table_8_6();
    let [l1, l2] = car.l_lat_m;
    let [l3, l4] = car.l_long_m;
    let g = [[1.0, -l3, 0.0], [1.0, l4, l1], [1.0, l4, -l2]];
    let n = 6;
    let mut m = DMatrix::<f64>::zeros(n, n);
    m[(0, 0)] = car.m_s_kg;
    m[(1, 1)] = car.i_pitch_kg_m2;
    m[(2, 2)] = car.i_roll_kg_m2;
    for j in 0..3 {
        m[(3 + j, 3 + j)] = car.m_u_kg[j];
    }
    let mut k = DMatrix::<f64>::zeros(n, n);
    let mut c = DMatrix::<f64>::zeros(n, n);
    for j in 0..3 {
        // suspension element: elongation e·q with e = [G_j, −1 at wheel j]
        let mut e = DVector::<f64>::zeros(n);
        for i in 0..3 {
            e[i] = g[j][i];
        }
        e[3 + j] = -1.0;
        k += &e * e.transpose() * car.k_s_n_m[j];
        c += &e * e.transpose() * car.c_s_n_s_m[j];
        k[(3 + j, 3 + j)] += car.k_t_n_m[j];
        c[(3 + j, 3 + j)] += car.c_t_n_s_m[j];
    }
    // different amplitudes and phases per wheel excite bounce, pitch and roll together
    let amps: [f64; 3] = [0.010, 0.006, 0.004];
    let phases: [f64; 3] = [0.0, 0.7, -1.3];
    let dt = 2e-4;
    for f in [1.0, 1.8, 2.6, 6.0, 14.0] {
        let w = std::f64::consts::TAU * f;
        let mut f_re = DVector::<f64>::zeros(n);
        let mut f_im = DVector::<f64>::zeros(n);
        for j in 0..3 {
            // (k_t + iω c_t) Z e^{iφ}
            let (zr, zi) = (amps[j] * phases[j].cos(), amps[j] * phases[j].sin());
            f_re[3 + j] = car.k_t_n_m[j] * zr - w * car.c_t_n_s_m[j] * zi;
            f_im[3 + j] = car.k_t_n_m[j] * zi + w * car.c_t_n_s_m[j] * zr;
        }
        let x = solve_harmonic(&m, &c, &k, &f_re, &f_im, w);
        let t_end = (30.0f64).max(40.0 / f);
        let ns = (t_end / dt) as usize;
        // the road is Z sin(ωt + φ); the phasor above is for cos, so compare amplitudes only
        let z_m = (0..3).map(|j| (0..ns).map(|i| amps[j] * (w * i as f64 * dt + phases[j]).sin()).collect()).collect();
        let r = three_wheeler::simulate(
            &car,
            &RoadInput { dt_s: dt, z_m },
            &settings(ControllerKind::Passive, Integrator::Rk4, 0.0),
            "",
            &mut NullTrace,
        )
        .expect("runs");
        let names = [
            "body/bounce",
            "body/pitch",
            "body/roll",
            "front/wheel/displacement",
            "rear_left/wheel/displacement",
            "rear_right/wheel/displacement",
        ];
        for (i, name) in names.iter().enumerate() {
            let s = r.trace.get(name).expect("series");
            let tail = &s[3 * ns / 4..];
            let peak = tail.iter().fold(0.0f64, |a, v| a.max(v.abs()));
            // sampled peaks and the piecewise-linear road: 0.3 % (see the quarter-car test)
            assert!((peak / x[i].norm() - 1.0).abs() < 3e-3, "{f} Hz {name}: {peak} vs {}", x[i].norm());
        }
    }
}

#[test]
fn identical_rear_tracks_excite_no_roll() {
    // l1 = l2 and equal rear corners: the same road under both rear wheels leaves roll
    // exactly unexcited, for any controller
    let car = ThreeWheeler::table_8_6();
    let dt = 1e-3;
    let (z, _) = mrlab_vehicle::road::filtered_white_noise(mrlab_vehicle::road::RoadClass::D, 20.0, dt, 8000, 1);
    let front: Vec<f64> = z.iter().skip(100).copied().chain(std::iter::repeat_n(z[z.len() - 1], 100)).collect();
    for ctl in [ControllerKind::Passive, ControllerKind::Fuzzy, ControllerKind::SkyhookOnOff] {
        let r = three_wheeler::simulate(
            &car,
            &RoadInput { dt_s: dt, z_m: vec![front.clone(), z.clone(), z.clone()] },
            &settings(ctl, Integrator::Rk4, 1.0),
            "",
            &mut NullTrace,
        )
        .expect("runs");
        let roll = r.trace.get("body/roll").expect("roll");
        assert!(
            roll.iter().all(|a| a.abs() < 1e-12),
            "{ctl:?}: roll {}",
            roll.iter().fold(0.0f64, |m, v| m.max(v.abs()))
        );
        assert!(r.metrics.modes[0].rms_disp > 1e-4, "bounce is excited");
        assert!(r.metrics.modes[1].rms_disp > 1e-5, "pitch is excited");
    }
}

#[test]
fn modal_frequencies_bracket_the_corner_estimates() {
    // each body mode lies between the softest and stiffest corner's series-spring frequency
    // for its effective mass; here the simple check: the bounce mode is within 20 % of
    // sqrt(Σ k_eff / Ms) and the three wheel-hop modes near sqrt((K1 + K2)/M_u)
    let car = ThreeWheeler::table_8_6();
    let modes = car.modes();
    assert_eq!(modes.len(), 6);
    let keff: f64 = (0..3).map(|j| car.k_s_n_m[j] * car.k_t_n_m[j] / (car.k_s_n_m[j] + car.k_t_n_m[j])).sum();
    let f_bounce = (keff / car.m_s_kg).sqrt() / std::f64::consts::TAU;
    let b = modes.iter().find(|m| m.1 == "bounce").expect("a bounce mode");
    assert!((b.0 / f_bounce - 1.0).abs() < 0.2, "{} vs {f_bounce}", b.0);
    for j in 0..3 {
        let f_hop = ((car.k_s_n_m[j] + car.k_t_n_m[j]) / car.m_u_kg[j]).sqrt() / std::f64::consts::TAU;
        assert!(modes.iter().any(|m| (m.0 / f_hop - 1.0).abs() < 0.05), "a wheel-hop mode near {f_hop} Hz");
    }
}
