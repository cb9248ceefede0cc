//! B-H curves: monotone interpolation (no overshoot between points), exact energy density,
//! saturation at μ₀.

use mrlab_magnetics::MU0;
use mrlab_magnetics::material::BhCurve;
use mrlab_magnetics::piston::sae1018;

#[test]
fn interpolation_is_monotone_and_exact_at_the_points() {
    let c = sae1018().unwrap();
    let (b, h) = c.points();
    for k in 0..b.len() {
        assert!((c.h_and_slope(b[k]).0 - h[k]).abs() < 1e-9 * h[k].max(1.0), "point {k}");
    }
    // no overshoot: between two points H stays between their values, and dH/dB > 0
    for k in 0..b.len() - 1 {
        for s in 1..50 {
            let x = b[k] + (b[k + 1] - b[k]) * f64::from(s) / 50.0;
            let (hx, d) = c.h_and_slope(x);
            assert!(hx >= h[k] && hx <= h[k + 1] && d > 0.0, "segment {k} at {x} T: H = {hx}");
        }
    }
    // saturated beyond the table: dB/dH = μ₀
    let (h1, d1) = c.h_and_slope(3.0);
    assert!((d1 - 1.0 / MU0).abs() < 1e-6 / MU0 && h1 > h[h.len() - 1]);
    // the energy density is the integral of H dB (Simpson with 2000 panels as the reference)
    for bb in [0.5, 1.6, 2.3, 2.6] {
        let n = 2000;
        let dx = bb / f64::from(n);
        let simpson: f64 = (0..n)
            .map(|k| {
                let a = f64::from(k) * dx;
                (c.h_and_slope(a).0 + 4.0 * c.h_and_slope(a + dx / 2.0).0 + c.h_and_slope(a + dx).0) * dx / 6.0
            })
            .sum();
        assert!((c.energy_density(bb) - simpson).abs() < 1e-6 * simpson, "{bb} T");
    }
    // inversion
    assert!((c.b_of_h(7957.75) - 1.71).abs() < 1e-9);
}

#[test]
fn carlson_law_for_mrf132dg() {
    // B = 1.91 φ^1.133 (1 − e^(−10.97 μ₀ H)) + μ₀ H at φ = 0.32: about 1.53 T at 800 kA/m
    let c = BhCurve::carlson(0.32, 2.0e6, 60).unwrap();
    let b = c.b_of_h(800e3);
    let exact = 1.91 * 0.32f64.powf(1.133) * (1.0 - (-10.97 * MU0 * 800e3).exp()) + MU0 * 800e3;
    // tolerance 0.2 %: the monotone cubic between 60 tabulated points
    assert!((b - exact).abs() < 2e-3 * exact, "{b} vs {exact}");
    assert!(BhCurve::carlson(0.7, 1e6, 10).is_err());
    assert!(BhCurve::new(&[0.0, 1.0, 0.9], &[0.0, 10.0, 20.0], "t").is_err(), "B must increase");
}

/// A user's B-H table: the FEMM table read as CSV is the built-in curve point for point; the
/// dense table `sample` writes, read back, reproduces the curve between its points (the
/// Fritsch-Carlson interpolant through 1 mT steps of a smooth monotone curve: its error is
/// O(Δ⁴ H'''') ≈ 1e-6 relative away from the knee; 1e-4 allows for the knee of 1018 steel).
#[test]
fn csv_tables_read_back_the_curve() {
    let text = include_str!("../../../../datasets/materials/sae1018_femm.csv");
    let c = BhCurve::parse_csv(text, "sae1018_femm.csv").unwrap();
    assert_eq!(c, sae1018().unwrap());
    let (b, h) = c.sample(3.0, 3000);
    assert_eq!((b.len(), b[0], h[0]), (3001, 0.0, 0.0));
    let csv: String = std::iter::once("B_T,H_A_per_m\n".to_owned())
        .chain(b.iter().zip(&h).map(|(x, y)| format!("{x:.9e},{y:.12e}\n")))
        .collect();
    let d = BhCurve::parse_csv(&csv, "dense.csv").unwrap();
    for k in 1..600 {
        let x = 0.005 * f64::from(k) + 0.00037;
        let (h0, h1) = (c.h_and_slope(x).0, d.h_and_slope(x).0);
        assert!((h1 - h0).abs() <= 1e-4 * h0, "{x} T: {h1} vs {h0}");
        assert!((d.energy_density(x) - c.energy_density(x)).abs() <= 1e-5 * c.energy_density(x), "energy at {x} T");
    }
}

#[test]
fn bad_tables_name_the_line_and_what_was_expected() {
    let err = |t: &str| BhCurve::parse_csv(t, "t.csv").unwrap_err().to_string();
    // a cell that is not a number: line and column
    let e = err("# steel\nB_T,H_A_per_m\n0.5,100\n1.0,2x0\n");
    assert!(e.contains("t.csv:4:5") && e.contains("H in A/m") && e.contains("'2x0'"), "{e}");
    // B decreasing
    let e = err("B,H\n0.5,100\n1.2,300\n1.1,400\n");
    assert!(e.contains("t.csv:4:1") && e.contains("increase") && e.contains("line 3"), "{e}");
    // μ_r < 1: B = 0.1 T at 100 kA/m is below μ₀H = 0.126 T
    let e = err("B,H\n0.05,100\n0.1,100000\n");
    assert!(e.contains("t.csv:3:1") && e.contains("μ_r = 0.79") && e.contains("< 1"), "{e}");
    // a missing column, negative values, too few points
    assert!(err("B,H\n0.5\n").contains("t.csv:2:1"));
    assert!(err("B,H\n-0.5,10\n").contains("B ≥ 0"));
    assert!(err("B,H\n0.5,10\n").contains("at least two points"));
    // a point-list curve is held to the same physics
    let e = BhCurve::new(&[0.1, 0.2], &[100.0, 200_000.0], "pts").unwrap_err().to_string();
    assert!(e.contains("μ_r") && e.contains("point 2"), "{e}");
}
