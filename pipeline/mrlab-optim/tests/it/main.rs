//! Optimisers on problems with known optima.
#![allow(clippy::unwrap_used)] // tests may unwrap: a panic is the failure report

use mrlab_optim::Bounds;
use mrlab_optim::mopso::{MopsoSettings, dominates, igd, knee, mopso};
use mrlab_optim::pso::{Boundary, PsoSettings, pso};
use mrlab_optim::verify::{nelder_mead, verify_minimum};
use mrlab_refdata::functions::{rastrigin, rosenbrock, sphere, zdt1};

#[test]
fn pso_finds_known_minima_and_is_reproducible() {
    let b = Bounds::new(vec![-5.0; 3], vec![5.0; 3]).unwrap();
    let s = PsoSettings::appendix_b(7);
    let r = pso(&sphere, &b, &s, &mut ()).unwrap();
    // Appendix B's coefficients (c1 + c2 = 5) contract stochastically; 1e-8 is |x| ~ 1e-4
    assert!(r.f < 1e-8, "sphere minimum 0, got {}", r.f);
    let again = pso(&sphere, &b, &s, &mut ()).unwrap();
    assert_eq!(r, again, "same seed, same run");
    // Rosenbrock's curved valley needs the constriction coefficients of Clerc & Kennedy (2002)
    let clerc = PsoSettings {
        w: 0.729_843_8,
        w_damp: 1.0,
        c1: 1.496_18,
        c2: 1.496_18,
        iterations: 3000,
        velocity_clamp: Some(0.2),
        ..s.clone()
    };
    let r = pso(&rosenbrock, &b, &clerc, &mut ()).unwrap();
    assert!(
        r.f < 1e-6 && r.x.iter().all(|v| (v - 1.0).abs() < 1e-2),
        "Rosenbrock minimum at (1,1,1): {:?} {}",
        r.x,
        r.f
    );
    let rb = Bounds::new(vec![-5.12; 2], vec![5.12; 2]).unwrap();
    let r = pso(&rastrigin, &rb, &PsoSettings { boundary: Boundary::Reflect, ..s.clone() }, &mut ()).unwrap();
    assert!(r.f < 1e-9, "Rastrigin global minimum 0, got {}", r.f);
    // history is monotone non-increasing and has one entry per iteration
    assert_eq!(r.history.len(), 1000);
    assert!(r.history.windows(2).all(|w| w[1] <= w[0]));
}

#[test]
fn swarm_settings_that_would_panic_or_exhaust_the_machine_are_errors() {
    let f = |x: &[f64]| x[0] * x[0];
    let b = Bounds::new(vec![-1.0], vec![1.0]).unwrap();
    // a velocity clamp of −0.5 made `clamp(0.5·range, −0.5·range)` panic (min > max)
    for c in [-0.5, 0.0, f64::NAN, f64::INFINITY] {
        let s = PsoSettings { velocity_clamp: Some(c), ..PsoSettings::appendix_b(1) };
        let e = pso(&f, &b, &s, &mut ()).unwrap_err().to_string();
        assert!(e.contains("velocity clamp"), "{c}: {e}");
    }
    let s = PsoSettings { w: f64::NAN, ..PsoSettings::appendix_b(1) };
    assert!(pso(&f, &b, &s, &mut ()).is_err());
    // 10¹¹ particles asked for 2.4 TB and aborted; refused before allocating, with the estimate
    let s = PsoSettings { particles: 100_000_000_000, ..PsoSettings::appendix_b(1) };
    let e = pso(&f, &b, &s, &mut ()).unwrap_err().to_string();
    assert!(e.contains("100000000000 particles: at most 1000000"), "{e}");
    let s = PsoSettings { particles: 1000, iterations: 10_000_000, ..PsoSettings::appendix_b(1) };
    let e = pso(&f, &b, &s, &mut ()).unwrap_err().to_string();
    assert!(e.contains("1.000e10 objective evaluations"), "{e}");
    let mut m = MopsoSettings::new(1);
    m.iterations = usize::MAX;
    let two = |x: &[f64]| vec![x[0], 1.0 - x[0]];
    assert!(mopso(&two, &b, &m, &mut ()).unwrap_err().to_string().contains("objective evaluations"));
    let big = mrlab_optim::nsga2::Nsga2Settings::with_evaluations(100, usize::MAX, 1);
    let e = mrlab_optim::nsga2::nsga2(&two, None, &b, &big, &mut ()).unwrap_err().to_string();
    assert!(e.contains("100 population ×") && e.contains("objective evaluations"), "{e}");
    // the limits leave the thesis's runs alone: Appendix B's 100 × 1000 runs
    assert!(pso(&f, &b, &PsoSettings::appendix_b(1), &mut ()).is_ok());
}

#[test]
fn a_bound_constrained_minimum_is_found_on_the_boundary() {
    // min (x - 3)² + (y + 1)² on [0,1]x[0,1]: at (1, 0), value 5
    let f = |x: &[f64]| (x[0] - 3.0).powi(2) + (x[1] + 1.0).powi(2);
    let b = Bounds::new(vec![0.0, 0.0], vec![1.0, 1.0]).unwrap();
    let r = pso(&f, &b, &PsoSettings::appendix_b(1), &mut ()).unwrap();
    assert_eq!(r.x, vec![1.0, 0.0]);
    let v = verify_minimum(&f, &b, 51, &mut ());
    assert!((v.grid_f - 5.0).abs() < 1e-12 && (v.local_f - 5.0).abs() < 1e-12);
}

#[test]
fn nelder_mead_reaches_the_rosenbrock_minimum_and_reports_each_iteration() {
    // Rosenbrock's minimum is 0 at (1, 1); from (-1.2, 1), the classic start, the simplex
    // follows the curved valley. 1e-8 on the value is |x - 1| ~ 1e-4, far above the 1e-14
    // stopping tolerance's spread.
    let b = Bounds::new(vec![-5.0; 2], vec![5.0; 2]).unwrap();
    let mut seen = mrlab_core::CostHistory::default();
    let (x, f) = nelder_mead(&rosenbrock, &b, &[-1.2, 1.0], 20_000, 1e-14, &mut seen);
    assert!(f < 1e-8 && x.iter().all(|v| (v - 1.0).abs() < 1e-3), "{x:?} {f}");
    // one entry per iteration, all from this solver, best value never rising, ending at f
    assert!(seen.entries.len() > 10 && seen.entries.iter().all(|e| e.0 == "nelder-mead"));
    assert!(seen.entries.windows(2).all(|w| w[1].2 <= w[0].2 && w[1].1 == w[0].1 + 1));
    assert!(seen.entries.last().unwrap().2 >= f);
}

#[test]
fn mopso_approximates_the_zdt1_front() {
    let b = Bounds::new(vec![0.0; 5], vec![1.0; 5]).unwrap();
    let f = |x: &[f64]| zdt1(x).to_vec();
    let mut s = MopsoSettings::new(3);
    s.iterations = 300;
    let front = mopso(&f, &b, &s, &mut ()).unwrap();
    assert!(front.len() >= 50);
    for (i, p) in front.iter().enumerate() {
        for q in &front[i + 1..] {
            assert!(!dominates(&p.f, &q.f) && !dominates(&q.f, &p.f), "archive is mutually non-dominated");
        }
    }
    // reference front f2 = 1 - sqrt(f1)
    let reference: Vec<Vec<f64>> = (0..=100)
        .map(|i| {
            let f1 = i as f64 / 100.0;
            vec![f1, 1.0 - f1.sqrt()]
        })
        .collect();
    let d = igd(&front.iter().map(|p| p.f.clone()).collect::<Vec<_>>(), &reference);
    assert!(d < 0.02, "IGD to the true ZDT1 front {d}");
    let k = knee(&front).unwrap();
    assert!(front[k].f[0] > 0.1 && front[k].f[0] < 0.5, "ZDT1 knee near f1 = 0.25: {:?}", front[k].f);
}

mod nsga2 {
    use mrlab_optim::Bounds;
    use mrlab_optim::nsga2::{Nsga2Settings, hypervolume_2d, nsga2};
    use mrlab_refdata::functions::{zdt_front, zdt1, zdt2, zdt3};

    const REF: [f64; 2] = [1.1, 1.1];

    fn hv(points: &[[f64; 2]]) -> f64 {
        hypervolume_2d(&points.iter().map(|p| p.to_vec()).collect::<Vec<_>>(), REF).unwrap()
    }

    #[test]
    fn the_hypervolume_of_a_dense_zdt_front_equals_the_integral() {
        // ZDT1: 1.1² − ∫₀¹ (1 − √f1) df1 = 1.21 − 1/3; ZDT2: 1.21 − ∫₀¹ (1 − f1²) = 1.21 − 2/3.
        // A staircase under-estimates by at most the grid step times the f2 range (1e-5).
        assert!((hv(&zdt_front(1, 100_001)) - (1.21 - 1.0 / 3.0)).abs() < 2e-5);
        assert!((hv(&zdt_front(2, 100_001)) - (1.21 - 2.0 / 3.0)).abs() < 2e-5);
        // one point, and a dominated point that adds nothing
        assert!((hypervolume_2d(&[vec![0.5, 0.5], vec![0.6, 0.7]], [1.0, 1.0]).unwrap() - 0.25).abs() < 1e-15);
        assert_eq!(hypervolume_2d(&[vec![2.0, 0.0]], [1.0, 1.0]).unwrap(), 0.0);
    }

    #[test]
    fn nsga2_reaches_the_zdt_fronts_in_25000_evaluations() {
        let b = Bounds::new(vec![0.0; 30], vec![1.0; 30]).unwrap();
        let s = Nsga2Settings::with_evaluations(100, 25_000, 1);
        assert_eq!(100 * (s.generations + 1), 25_000);
        for (which, f) in [(1u8, zdt1 as fn(&[f64]) -> [f64; 2]), (2, zdt2), (3, zdt3)] {
            let g = move |x: &[f64]| f(x).to_vec();
            let r = nsga2(&g, None, &b, &s, &mut ()).unwrap();
            let front = &r.archive;
            let got = hypervolume_2d(&front.iter().map(|p| p.f.clone()).collect::<Vec<_>>(), REF).unwrap();
            let got_pop = hypervolume_2d(&r.front.iter().map(|p| p.f.clone()).collect::<Vec<_>>(), REF).unwrap();
            let want = hv(&zdt_front(which, 200_001));
            // the target of the issue: the offline Pareto set within 1 % of the front's
            // hypervolume; the final population's 100 points within 2 % (100 points on the
            // concave ZDT2 front lose 0.9 % to the staircase alone)
            assert!((want - got) / want < 0.01, "ZDT{which}: hypervolume {got} vs {want} ({} points)", front.len());
            assert!((want - got_pop) / want < 0.02, "ZDT{which}: population front hypervolume {got_pop} vs {want}");
            assert!(got <= want + 1e-9, "ZDT{which}: above the true front's hypervolume");
        }
        // the same seed gives the same front
        let g = |x: &[f64]| zdt1(x).to_vec();
        let small = Nsga2Settings::with_evaluations(40, 2_000, 9);
        assert_eq!(nsga2(&g, None, &b, &small, &mut ()).unwrap(), nsga2(&g, None, &b, &small, &mut ()).unwrap());
    }

    #[test]
    fn constraints_are_respected_and_the_constrained_front_is_found() {
        // Deb's CONSTR: min (x1, (1 + x2)/x1) s.t. x2 + 9 x1 ≥ 6, −x2 + 9 x1 ≥ 1. The front is
        // x2 = 6 − 9 x1 (f2 = (7 − 9 x1)/x1) for x1 in [7/18, 2/3], then x2 = 0 (f2 = 1/x1).
        let f = |x: &[f64]| vec![x[0], (1.0 + x[1]) / x[0]];
        let g = |x: &[f64]| vec![6.0 - (x[1] + 9.0 * x[0]), 1.0 - (9.0 * x[0] - x[1])];
        let b = Bounds::new(vec![0.1, 0.0], vec![1.0, 5.0]).unwrap();
        let front = nsga2(&f, Some(&g), &b, &Nsga2Settings::with_evaluations(100, 20_000, 3), &mut ()).unwrap().front;
        assert!(front.len() > 50);
        // distance to the analytic front in objectives scaled by its ranges (f1 0.61, f2 ~8)
        let exact: Vec<(f64, f64)> = (0..=20_000)
            .map(|k| 7.0 / 18.0 + (1.0 - 7.0 / 18.0) * k as f64 / 20_000.0)
            .map(|x1| (x1, if x1 < 2.0 / 3.0 { (7.0 - 9.0 * x1) / x1 } else { 1.0 / x1 }))
            .collect();
        let mut dist = Vec::new();
        for p in &front {
            assert!(g(&p.x).iter().all(|v| *v <= 0.0), "infeasible {:?}", p.x);
            let d = exact
                .iter()
                .map(|(a, b)| (((p.f[0] - a) / 0.61).powi(2) + ((p.f[1] - b) / 8.0).powi(2)).sqrt())
                .fold(f64::INFINITY, f64::min);
            dist.push(d);
        }
        dist.sort_by(f64::total_cmp);
        // after 20 000 evaluations: the median point within 0.5 % of the front's extent, the
        // farthest within 2 % (a GA's residual convergence error, not a constraint violation)
        let (median, worst) = (dist[dist.len() / 2], dist[dist.len() - 1]);
        assert!(median < 0.005 && worst < 0.02, "distance to the constrained front: median {median}, worst {worst}");
        // the two arcs are both covered
        assert!(front.iter().any(|p| p.f[0] < 0.5) && front.iter().any(|p| p.f[0] > 0.9));
    }
}
