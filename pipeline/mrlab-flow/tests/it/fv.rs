//! The finite-volume solver converging to the exact solutions, with the observed order.

use mrlab_flow::fluid::Law;
use mrlab_flow::fv::{FvSettings, solve as fv_solve};
use mrlab_flow::gap::{Geometry, Walls, solve};

fn order(errors: &[f64]) -> Vec<f64> {
    errors.windows(2).map(|w| (w[0] / w[1]).log2()).collect()
}

/// Bi-viscous (eq. 7.6) mixed-mode flow in the damper annulus: the FV solver solves the same
/// law as the exact one, so its error is pure discretisation; it converges at second order
/// (observed order between 1.8 and 2.2 over four mesh doublings; the kinks at the yield
/// surfaces cost at most a fraction of an order).
#[test]
fn biviscous_converges_second_order() {
    let law = Law::BiViscous { yield_stress_pa: 3528.0, plastic_viscosity_pa_s: 0.112, pre_yield_viscosity_pa_s: 11.2 };
    let geom = Geometry::annulus(0.015, 0.001);
    let walls = Walls { inner_m_s: 0.0, outer_m_s: -0.12 };
    let g = -4.0e7;
    let exact = solve(geom, law, g, walls).unwrap();
    let q = exact.flow_rate_m3_s();
    let mut errs = Vec::new();
    for n in [25, 50, 100, 200, 400] {
        let fv = fv_solve(geom, law, g, walls, &FvSettings { cells: n, ..FvSettings::default() }).unwrap();
        errs.push(((fv.flow_rate_m3_s - q) / q).abs());
    }
    let ord = order(&errs);
    for o in &ord {
        assert!((1.8..2.2).contains(o), "observed orders {ord:?}, errors {errs:?}");
    }
    assert!(errs[4] < 1e-4);
}

/// Bingham flow through the channel: the regularised FV solution approaches the exact plug
/// flow as the mesh is refined and the regularisation parameter m grows (Papanastasiou's error
/// falls like 1/(m γ̇)).
#[test]
fn regularised_bingham_approaches_exact() {
    let law = Law::Bingham { yield_stress_pa: 3528.0, plastic_viscosity_pa_s: 0.112 };
    let geom = Geometry::annulus(0.010, 0.001);
    let g = 2.5e7;
    let exact = solve(geom, law, g, Walls::default()).unwrap();
    let q = exact.flow_rate_m3_s();
    let mut last = f64::INFINITY;
    for m in [0.01, 0.1, 1.0] {
        let fv = fv_solve(
            geom,
            law,
            g,
            Walls::default(),
            &FvSettings { cells: 800, regularisation_s: m, ..FvSettings::default() },
        )
        .unwrap();
        let e = ((fv.flow_rate_m3_s - q) / q).abs();
        assert!(e < last, "m = {m}: error {e} did not fall from {last}");
        last = e;
    }
    // tolerance 0.2 %: m = 1 s is m·τ_y/μ ≈ 3·10⁴ times the yield time scale
    assert!(last < 2e-3, "{last}");
    // wall stress too
    let fv = fv_solve(
        geom,
        law,
        g,
        Walls::default(),
        &FvSettings { cells: 800, regularisation_s: 1.0, ..FvSettings::default() },
    )
    .unwrap();
    let (ti, _) = exact.wall_stresses_pa();
    assert!(((fv.wall_stresses_pa.0 - ti) / ti).abs() < 1e-2);
}

/// Herschel-Bulkley (shear-thinning) Couette-Poiseuille flow: FV against the quadrature-based
/// exact solution, refining to below 0.5 %.
#[test]
fn herschel_bulkley_fv_matches_exact() {
    let law = Law::HerschelBulkley { yield_stress_pa: 2000.0, consistency_pa_sn: 0.4, flow_index: 0.8 };
    let geom = Geometry::annulus(0.015, 0.001);
    let walls = Walls { inner_m_s: 0.0, outer_m_s: -0.1 };
    let g = -3.0e7;
    let exact = solve(geom, law, g, walls).unwrap();
    let fv = fv_solve(geom, law, g, walls, &FvSettings { cells: 800, regularisation_s: 3.0, ..FvSettings::default() })
        .unwrap();
    let e = ((fv.flow_rate_m3_s - exact.flow_rate_m3_s()) / exact.flow_rate_m3_s()).abs();
    assert!(e < 5e-3, "{e}");
}
