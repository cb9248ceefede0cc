//! ISO 2631-1 weightings against the standard's nominal magnitudes (Table 3 of
//! ISO 2631-1:1997, printed to 3 significant figures), and the digital realisation against the
//! analog response.

use mrlab_vehicle::comfort::{Weighting, metrics, weight};

/// (frequency Hz, nominal weighting factor) from ISO 2631-1:1997 Table 3.
const WK: [(f64, f64); 12] = [
    (0.1, 0.0312),
    (0.5, 0.418),
    (1.0, 0.482),
    (2.0, 0.531),
    (4.0, 0.967),
    (6.3, 1.054),
    (8.0, 1.036),
    (10.0, 0.988),
    (16.0, 0.768),
    (31.5, 0.405),
    (63.0, 0.186),
    (100.0, 0.0887),
];
const WD: [(f64, f64); 10] = [
    (0.1, 0.0624),
    (0.5, 0.853),
    (1.0, 1.011),
    (2.0, 0.890),
    (4.0, 0.512),
    (6.3, 0.323),
    (8.0, 0.253),
    (16.0, 0.125),
    (31.5, 0.0632),
    (100.0, 0.0141),
];
const WF: [(f64, f64); 8] = [
    (0.02, 0.0242),
    (0.05, 0.157),
    (0.1, 0.695),
    (0.16, 1.006),
    (0.2, 0.992),
    (0.315, 0.619),
    (0.5, 0.224),
    (1.0, 0.0235),
];

#[test]
fn analog_weightings_match_the_iso_table() {
    // the table is rounded to 3 significant figures: ±0.5 % plus half a unit of the last digit
    for (w, table) in [(Weighting::Wk, &WK[..]), (Weighting::Wd, &WD[..]), (Weighting::Wf, &WF[..])] {
        for &(f, nominal) in table {
            let got = w.magnitude(f);
            let tol = 0.005 * nominal + 0.5 * 10f64.powf(nominal.log10().floor() - 2.0);
            assert!((got - nominal).abs() <= tol, "{w:?} at {f} Hz: {got} vs ISO {nominal}");
        }
    }
}

fn steady_gain(w: Weighting, f: f64, fs: f64) -> f64 {
    let n = (fs * (20.0 / f).max(20.0)) as usize;
    let x: Vec<f64> = (0..n).map(|k| (std::f64::consts::TAU * f * k as f64 / fs).sin()).collect();
    let y = weight(&x, fs, w).expect("rate ok");
    let tail = &y[n / 2..];
    (2.0 * tail.iter().map(|v| v * v).sum::<f64>() / tail.len() as f64).sqrt()
}

#[test]
fn digital_filters_follow_the_analog_response() {
    // bilinear sections pre-warped at their corners: within 2 % of the analog magnitude up to
    // fs/30 (the warping error grows as (πf/fs)²)
    for fs in [500.0, 1000.0, 4096.0] {
        for &(f, _) in WK.iter().filter(|(f, _)| *f >= 0.5 && *f <= fs / 30.0) {
            let g = steady_gain(Weighting::Wk, f, fs);
            let a = Weighting::Wk.magnitude(f);
            assert!((g / a - 1.0).abs() < 0.02, "fs {fs}, {f} Hz: digital {g} vs analog {a}");
        }
    }
    for &(f, _) in WF.iter().filter(|(f, _)| *f >= 0.05) {
        let g = steady_gain(Weighting::Wf, f, 50.0);
        let a = Weighting::Wf.magnitude(f);
        assert!((g / a - 1.0).abs() < 0.02, "Wf {f} Hz: digital {g} vs analog {a}");
    }
}

#[test]
fn too_low_a_sample_rate_is_refused() {
    let e = weight(&[0.0; 100], 200.0, Weighting::Wk).expect_err("200 Hz cannot realise the 100 Hz band limit");
    assert!(e.to_string().contains("250"), "{e}");
}

#[test]
fn metrics_of_a_sine_are_exact() {
    // a 4 m/s² amplitude sine: RMS 4/√2, crest √2, MTVV = RMS for whole periods,
    // VDV = (∫a⁴dt)^¼ = (T · 3A⁴/8)^¼
    let fs = 1000.0;
    let t_total = 10.0;
    let a: Vec<f64> =
        (0..(fs * t_total) as usize).map(|k| 4.0 * (std::f64::consts::TAU * 5.0 * k as f64 / fs).sin()).collect();
    let m = metrics(&a, fs);
    assert!((m.aw_rms - 4.0 / 2f64.sqrt()).abs() < 1e-9);
    assert!((m.crest_factor - 2f64.sqrt()).abs() < 1e-6);
    assert!((m.mtvv - m.aw_rms).abs() < 1e-6);
    let vdv = (t_total * 3.0 * 4f64.powi(4) / 8.0).powf(0.25);
    assert!((m.vdv / vdv - 1.0).abs() < 1e-6, "{} vs {vdv}", m.vdv);
}
