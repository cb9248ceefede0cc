//! Flow-mode damper models against analytic limits.

use mrlab_flow::valve::{FlowModeGeometry, annular, annular_flow_rate, eq46, parallel_plate};

/// Newtonian annulus (Bird, Stewart & Lightfoot eq. 2.4-17):
/// Q = π G /(8 η) [R2⁴ − R1⁴ − (R2² − R1²)² / ln(R2/R1)].
#[test]
fn newtonian_annulus_matches_the_analytic_flow_rate() {
    let (r1, r2, eta, g): (f64, f64, f64, f64) = (0.015, 0.016, 0.1, 2.0e6);
    let exact = std::f64::consts::PI * g / (8.0 * eta)
        * (r2.powi(4) - r1.powi(4) - (r2 * r2 - r1 * r1).powi(2) / (r2 / r1).ln());
    let q = annular_flow_rate(g, r1, r2, 0.0, eta);
    assert!((q / exact - 1.0).abs() < 1e-10, "{q} vs {exact}");
}

/// A thin Bingham annulus tends to the parallel-plate solution with w = π (R1 + R2): the
/// relative difference is O(h/R); at h/R = 1e-3 it must be below 0.2 %.
#[test]
fn thin_bingham_annulus_tends_to_parallel_plates() {
    let (r1, h, eta, tau, l): (f64, f64, f64, f64, f64) = (0.015, 1.5e-5, 0.2, 3000.0, 0.028);
    let r2 = r1 + h;
    let w = std::f64::consts::PI * (r1 + r2);
    for q in [1e-8, 1e-7, 1e-6] {
        let (dp_a, _) = annular(q, r1, r2, l, tau, eta).unwrap();
        let (dp_p, _) = parallel_plate(q, w, h, l, tau, eta).unwrap();
        assert!((dp_a / dp_p - 1.0).abs() < 2e-3, "q {q}: annulus {dp_a} plates {dp_p}");
    }
}

/// Parallel plates: the solved plug fraction reproduces the flow rate it was solved for
/// (conservation), Newtonian limit is 12 η Q L /(w h³), and high flow approaches
/// ΔP → 12 η Q L/(w h³) + 3 τ_y L / h (the c → 3 asymptote of Phillips' coefficient).
#[test]
fn parallel_plate_limits() {
    let (w, h, l, eta, tau): (f64, f64, f64, f64, f64) = (0.095, 5e-4, 0.028, 0.3, 2000.0);
    let (dp, d) = parallel_plate(1e-5, w, h, l, tau, eta).unwrap();
    let g = dp / l;
    let q_back = w * g * h.powi(3) / (12.0 * eta) * (1.0 - d).powi(2) * (1.0 + d / 2.0);
    assert!((q_back / 1e-5 - 1.0).abs() < 1e-12);
    let (dp0, _) = parallel_plate(1e-5, w, h, l, 0.0, eta).unwrap();
    assert!((dp0 - 12.0 * eta * 1e-5 * l / (w * h.powi(3))).abs() < 1e-9 * dp0);
    let q = 1e-1;
    let (dp_hi, _) = parallel_plate(q, w, h, l, tau, eta).unwrap();
    let asym = 12.0 * eta * q * l / (w * h.powi(3)) + 3.0 * tau * l / h;
    assert!((dp_hi / asym - 1.0).abs() < 1e-3, "{dp_hi} vs {asym}");
}

/// Eq. (4.6): c lies between 2.07 (yield dominated) and 3.07 (viscous dominated), and with
/// τ_y = 0 the force is the Newtonian one.
#[test]
fn eq46_coefficient_bounds() {
    let geom =
        FlowModeGeometry { cylinder_d_m: 0.032, piston_d_m: 0.030, gap_m: 0.0005, length_m: 0.028, rod_d_m: 0.005 };
    for (tau, u) in [(1e5, 1e-4), (10.0, 1.0), (3000.0, 0.1)] {
        let e = eq46(&geom, tau, 0.3, u);
        assert!(e.c > 2.07 && e.c < 3.07 + 1e-12, "{e:?}");
    }
    let e = eq46(&geom, 0.0, 0.3, 0.1);
    let a = geom.piston_area_m2();
    let newt = 12.0 * 0.3 * a * 0.1 * 0.028 / (geom.width_m() * 0.0005f64.powi(3)) * a;
    assert!((e.total_n - newt).abs() < 1e-9 * newt);
    assert_eq!(eq46(&geom, 2000.0, 0.3, -0.1).total_n, -eq46(&geom, 2000.0, 0.3, 0.1).total_n);
}
