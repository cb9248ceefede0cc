//! The exact solver against closed-form solutions.

use mrlab_flow::fluid::Law;
use mrlab_flow::gap::{Geometry, Walls, solve, solve_for_flow};

const PI: f64 = std::f64::consts::PI;

fn rel(a: f64, b: f64) -> f64 {
    ((a - b) / b).abs()
}

/// Newtonian annular Poiseuille flow (Bird, Stewart & Lightfoot eq. 2.4-17):
/// Q = π G / (8 μ) [R⁴ − r⁴ − (R² − r²)² / ln(R/r)].
#[test]
fn newtonian_annular_poiseuille() {
    let (ri, ro, mu, g) = (0.015, 0.016, 0.112, 1.0e7);
    let p = solve(
        Geometry::Annulus { r_in_m: ri, r_out_m: ro },
        Law::Newtonian { viscosity_pa_s: mu },
        g,
        Walls::default(),
    )
    .unwrap();
    let q = PI * g / (8.0 * mu) * (ro.powi(4) - ri.powi(4) - (ro * ro - ri * ri).powi(2) / (ro / ri).ln());
    // tolerance 1e-9: closed forms on both sides; the subtraction loses ~6 digits
    assert!(rel(p.flow_rate_m3_s(), q) < 1e-9, "{} vs {q}", p.flow_rate_m3_s());
    // velocity profile u(r) = G/(4μ) [R² − r² + (R² − r²_in) ln(r/R)/ln(R/r_in)]
    let r = 0.0153;
    let u = g / (4.0 * mu) * (ro * ro - r * r - (ro * ro - ri * ri) * (ro / r).ln() / (ro / ri).ln());
    assert!(rel(p.velocity_m_s(r), u) < 1e-9);
    // the inverse problem gives back the gradient
    let back = solve_for_flow(p.geometry, p.law, q, Walls::default()).unwrap();
    assert!(rel(back.pressure_gradient_pa_m, g) < 1e-9);
}

/// Newtonian annular Couette flow: u = U ln(r/R) / ln(r_in/R), τ = μ du/dr.
#[test]
fn newtonian_annular_couette() {
    let (ri, ro, mu, u0) = (0.015, 0.016, 0.112, 0.2);
    let p = solve(
        Geometry::Annulus { r_in_m: ri, r_out_m: ro },
        Law::Newtonian { viscosity_pa_s: mu },
        0.0,
        Walls { inner_m_s: u0, outer_m_s: 0.0 },
    )
    .unwrap();
    let r = 0.0155;
    assert!(rel(p.velocity_m_s(r), u0 * (r / ro).ln() / (ri / ro).ln()) < 1e-10);
    let tau_in = mu * u0 / (ri * (ri / ro).ln());
    assert!(rel(p.wall_stresses_pa().0, tau_in) < 1e-10);
    // dissipation = wall force × wall speed (energy conservation)
    let d = p.dissipation_w_m();
    let work = -p.wall_stresses_pa().0 * 2.0 * PI * ri * u0;
    assert!(rel(d, work) < 1e-10, "{d} vs {work}");
}

/// Bingham plane Poiseuille flow (Buckingham's slot formula):
/// q = G h³/(12 μ) (1 − 3φ/2 + φ³/2), φ = 2 τ_y / (G h); plug half-width τ_y / G.
#[test]
fn bingham_slot_buckingham() {
    let (h, w, mu, ty) = (1e-3, 0.1, 0.112, 3528.0);
    for g in [8.0e6, 2.0e7, 1.0e8] {
        let law = Law::Bingham { yield_stress_pa: ty, plastic_viscosity_pa_s: mu };
        let p = solve(Geometry::Plates { gap_m: h, width_m: w }, law, g, Walls::default()).unwrap();
        let phi: f64 = 2.0 * ty / (g * h);
        let q = w * g * h.powi(3) / (12.0 * mu) * (1.0 - 1.5 * phi + 0.5 * phi.powi(3));
        assert!(rel(p.flow_rate_m3_s(), q) < 1e-9, "G = {g}: {} vs {q}", p.flow_rate_m3_s());
        let plugs = p.plugs();
        assert_eq!(plugs.len(), 1);
        let half = 0.5 * (plugs[0].1 - plugs[0].0);
        assert!(rel(half, ty / g) < 1e-9);
    }
    // below the yield gradient 2 τ_y / h nothing flows
    let law = Law::Bingham { yield_stress_pa: ty, plastic_viscosity_pa_s: mu };
    let p = solve(Geometry::Plates { gap_m: h, width_m: w }, law, 0.9 * 2.0 * ty / h, Walls::default()).unwrap();
    assert!(p.flow_rate_m3_s().abs() < 1e-15);
}

/// Bingham plane Couette flow: τ = τ_y + μ U/h everywhere, linear profile.
#[test]
fn bingham_plane_couette() {
    let (h, mu, ty, u) = (1e-3, 0.112, 2012.0, 0.1);
    let p = solve(
        Geometry::Plates { gap_m: h, width_m: 1.0 },
        Law::Bingham { yield_stress_pa: ty, plastic_viscosity_pa_s: mu },
        0.0,
        Walls { inner_m_s: 0.0, outer_m_s: u },
    )
    .unwrap();
    assert!(rel(p.wall_stresses_pa().1, ty + mu * u / h) < 1e-12);
    assert!(rel(p.velocity_m_s(0.3 * h), 0.3 * u) < 1e-10);
}

/// Herschel-Bulkley slot flow: q = 2 w (G/K)^(1/n) n/(n+1) ℓ^((n+1)/n) [H − n ℓ/(2n+1)],
/// H = h/2, ℓ = H − τ_y/G (derived by integrating the law from the wall; n = 1 gives
/// Buckingham's formula).
#[test]
fn herschel_bulkley_slot() {
    let (h, w, k, ty) = (1e-3, 0.05, 0.5, 1500.0);
    for n in [0.5, 0.8, 1.3] {
        let g = 1.0e7;
        let p = solve(
            Geometry::Plates { gap_m: h, width_m: w },
            Law::HerschelBulkley { yield_stress_pa: ty, consistency_pa_sn: k, flow_index: n },
            g,
            Walls::default(),
        )
        .unwrap();
        let hh = h / 2.0;
        let l = hh - ty / g;
        let q =
            2.0 * w * (g / k).powf(1.0 / n) * n / (n + 1.0) * l.powf((n + 1.0) / n) * (hh - n * l / (2.0 * n + 1.0));
        // tolerance 1e-9: adaptive Gauss-Kronrod at 1e-13 relative per panel
        assert!(rel(p.flow_rate_m3_s(), q) < 1e-9, "n = {n}: {} vs {q}", p.flow_rate_m3_s());
    }
}

/// Bingham annulus: the narrow-gap limit is the slot (error O(h/R)), and the profile satisfies
/// the wall velocities and the momentum balance (pressure force = wall shear force).
#[test]
fn bingham_annulus_consistency() {
    let (h, mu, ty, g) = (1e-3, 0.112, 3528.0, 2.0e7);
    let law = Law::Bingham { yield_stress_pa: ty, plastic_viscosity_pa_s: mu };
    let mut last = f64::INFINITY;
    for ri in [0.002, 0.006, 0.02] {
        let a = solve(Geometry::annulus(ri, h), law, g, Walls::default()).unwrap();
        let s =
            solve(Geometry::Plates { gap_m: h, width_m: 2.0 * PI * (ri + h / 2.0) }, law, g, Walls::default()).unwrap();
        let e = rel(a.flow_rate_m3_s(), s.flow_rate_m3_s());
        assert!(e < last, "the slot limit should be approached as R grows: {e} after {last}");
        last = e;
        let (ti, to) = a.wall_stresses_pa();
        let balance = g * a.geometry.area_m2() + (to * 2.0 * PI * (ri + h) - ti * 2.0 * PI * ri);
        assert!(balance.abs() < 1e-9 * g * a.geometry.area_m2());
    }
    // R/h = 20: the slot of the mean circumference is within 10⁻⁴ (the first-order curvature
    // term cancels; beyond R/h ≈ 100 round-off in both closed forms dominates the difference)
    assert!(last < 1e-4, "{last}");
    // moving inner wall, pressure opposing: both wall velocities hold
    let p = solve(Geometry::annulus(0.015, h), law, -3.0e7, Walls { inner_m_s: 0.15, outer_m_s: 0.0 }).unwrap();
    assert!((p.velocity_m_s(0.015) - 0.15).abs() < 1e-12);
    assert!(p.velocity_m_s(0.016).abs() < 1e-9);
}

/// A Bingham fluid without yield stress is Newtonian (the stress changes sign inside the gap
/// of a channel: each side is integrated with its own sign).
#[test]
fn bingham_without_yield_is_newtonian() {
    let geom = Geometry::annulus(0.01, 0.001);
    let b = Law::Bingham { yield_stress_pa: 0.0, plastic_viscosity_pa_s: 0.112 };
    let n = Law::Newtonian { viscosity_pa_s: 0.112 };
    for g in [-1e7, 3e5, 2e8] {
        let qb = solve(geom, b, g, Walls::default()).unwrap().flow_rate_m3_s();
        let qn = solve(geom, n, g, Walls::default()).unwrap().flow_rate_m3_s();
        assert!(rel(qb, qn) < 1e-12, "{qb} vs {qn}");
    }
}
