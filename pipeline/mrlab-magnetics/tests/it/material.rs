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
