//! Road profiles: ISO 8608 PSD level and slope by Welch estimation, coherence of correlated
//! tracks, OpenCRG reading against the published cross-sections, CSV round trip and errors.

use std::path::PathBuf;

use mrlab_vehicle::road::{self, RoadClass};
use mrlab_vehicle::signal::{loglog_fit, welch};

fn shared(rel: &str) -> Option<PathBuf> {
    mrlab_refdata::shared::path(rel, "mrlab-vehicle road")
}

#[test]
fn iso_class_levels_follow_the_standard() {
    // ISO 8608: Gd(n0) of class A is 16e-6 m³ and each class is 4x the previous one
    assert_eq!(RoadClass::A.gd_n0(), 16e-6);
    assert!((RoadClass::D.gd_n0() - 1024e-6).abs() < 1e-18);
    assert!((RoadClass::H.gd_n0() - 262144e-6).abs() < 1e-15);
    assert!((RoadClass::B.psd(0.2) - 64e-6 / 4.0).abs() < 1e-18, "n^-2 law");
    assert!(RoadClass::parse("i").is_err());
}

#[test]
fn harmonic_road_has_the_class_psd_and_slope() {
    // 4 km at 5 cm: Welch with 2048-point segments gives ~78 averages, so the level of a
    // band-averaged fit is within a few per cent; ±10 % on Gd(n0) and ±0.1 on the slope
    for class in [RoadClass::B, RoadClass::D] {
        let p = road::harmonic(class, 4096.0, 0.05, 0.011, 8.0, 7);
        let (n, g) = welch(&p.z_m, 1.0 / p.dx_m, 2048);
        let (slope, g0) = loglog_fit(&n, &g, 0.05, 2.0, 0.1).expect("enough points");
        assert!((slope + 2.0).abs() < 0.1, "{class:?}: slope {slope}");
        assert!((g0 / class.gd_n0() - 1.0).abs() < 0.10, "{class:?}: Gd(n0) {g0} vs {}", class.gd_n0());
    }
}

#[test]
fn filtered_white_noise_has_the_class_psd() {
    // eq. 8.4 at 20 m/s and 1 kHz for 400 s: spatial PSD Gd n0²/(n00² + n²) → Gd(n0) (n0/n)²
    let u = 20.0;
    let dt = 1e-3;
    let (z, _) = road::filtered_white_noise(RoadClass::D, u, dt, 400_000, 3);
    let (f, g) = welch(&z, 1.0 / dt, 16384);
    // temporal → spatial: n = f/u, Gd(n) = G(f) u
    let n: Vec<f64> = f.iter().map(|f| f / u).collect();
    let gd: Vec<f64> = g.iter().map(|g| g * u).collect();
    let (slope, g0) = loglog_fit(&n, &gd, 0.1, 2.0, 0.1).expect("points");
    assert!((slope + 2.0).abs() < 0.1, "slope {slope}");
    assert!((g0 / RoadClass::D.gd_n0() - 1.0).abs() < 0.10, "Gd(n0) {g0}");
    // stationary variance b²/(4a) = π n0² Gd / (2 n00) (independent of speed)
    let var_exact = std::f64::consts::PI * road::N0 * road::N0 * RoadClass::D.gd_n0() / (2.0 * road::N00);
    let var = z.iter().map(|v| v * v).sum::<f64>() / z.len() as f64;
    // correlation time 1/(2π n00 u) = 0.72 s → ~550 independent samples: ±15 % (≈ 3σ)
    assert!((var / var_exact - 1.0).abs() < 0.15, "variance {var} vs {var_exact}");
}

#[test]
fn correlated_tracks_keep_the_psd_and_have_the_coherence() {
    let rho = 2.0;
    let dy = 1.5;
    let tracks = road::correlated_tracks(RoadClass::C, 4096.0, 0.05, 0.011, 8.0, &[0.0, dy], rho, 11);
    let (a, b) = (&tracks[0].z_m, &tracks[1].z_m);
    // cross-spectral coherence estimated over 1024-point segments, compared with
    // exp(-ρ n Δy) in bands where it is well above the estimator's bias floor (1/segments)
    let seg = 1024;
    let fs = 20.0;
    let mut sxy = vec![(0.0f64, 0.0f64); seg / 2 + 1];
    let (mut sxx, mut syy) = (vec![0.0; seg / 2 + 1], vec![0.0; seg / 2 + 1]);
    let mut start = 0;
    while start + seg <= a.len() {
        let fa = dft(&a[start..start + seg]);
        let fb = dft(&b[start..start + seg]);
        for k in 0..=seg / 2 {
            sxy[k] =
                (sxy[k].0 + fa[k].0 * fb[k].0 + fa[k].1 * fb[k].1, sxy[k].1 + fa[k].1 * fb[k].0 - fa[k].0 * fb[k].1);
            sxx[k] += fa[k].0 * fa[k].0 + fa[k].1 * fa[k].1;
            syy[k] += fb[k].0 * fb[k].0 + fb[k].1 * fb[k].1;
        }
        start += seg / 2;
    }
    for (lo, hi) in [(0.05, 0.15), (0.2, 0.3), (0.4, 0.6)] {
        let ks: Vec<usize> = (1..seg / 2)
            .filter(|&k| {
                let n = k as f64 * fs / seg as f64;
                n >= lo && n <= hi
            })
            .collect();
        let num: (f64, f64) = ks.iter().fold((0.0, 0.0), |s, &k| (s.0 + sxy[k].0, s.1 + sxy[k].1));
        let den = ks.iter().map(|&k| sxx[k]).sum::<f64>() * ks.iter().map(|&k| syy[k]).sum::<f64>();
        let coh = (num.0 * num.0 + num.1 * num.1).sqrt() / den.sqrt();
        // Σ S_xy / Σ S_xx over the band: the PSD-weighted mean of γ(n) = exp(-ρ n Δy), G ∝ n⁻²
        let ns: Vec<f64> = ks.iter().map(|&k| k as f64 * fs / seg as f64).collect();
        let expect = ns.iter().map(|n| (-rho * n * dy).exp() / (n * n)).sum::<f64>()
            / ns.iter().map(|n| 1.0 / (n * n)).sum::<f64>();
        eprintln!("coherence {lo}-{hi}: {coh:.3} vs {expect:.3}");
        // ~160 segments: the coherency estimate's spread is ~0.02 here; ±0.05 absolute
        assert!((coh - expect).abs() < 0.05, "band {lo}-{hi}: {coh} vs {expect}");
    }
    // both tracks keep the class level
    for t in &tracks {
        let (n, g) = welch(&t.z_m, fs, 2048);
        let (_, g0) = loglog_fit(&n, &g, 0.05, 2.0, 0.1).expect("points");
        assert!((g0 / RoadClass::C.gd_n0() - 1.0).abs() < 0.10, "{g0}");
    }
}

/// Hann-windowed, mean-removed DFT computed directly (O(n²)), independent of the FFT used by
/// the code under test.
fn dft(x: &[f64]) -> Vec<(f64, f64)> {
    let n = x.len();
    let mean = x.iter().sum::<f64>() / n as f64;
    let w: Vec<f64> =
        (0..n).map(|i| (x[i] - mean) * (0.5 - 0.5 * (std::f64::consts::TAU * i as f64 / n as f64).cos())).collect();
    (0..=n / 2)
        .map(|k| {
            let (mut re, mut im) = (0.0, 0.0);
            for (i, v) in w.iter().enumerate() {
                let ph = -std::f64::consts::TAU * (k * i % n) as f64 / n as f64;
                re += v * ph.cos();
                im += v * ph.sin();
            }
            (re, im)
        })
        .collect()
}

#[test]
fn opencrg_belgian_block_matches_the_published_sections() {
    let (Some(crg), Some(csv)) =
        (shared("opencrg-belgian-block/belgian_block.crg"), shared("opencrg-belgian-block/tracks.csv"))
    else {
        return;
    };
    let road = road::read_crg(&crg).expect("reads");
    let text = std::fs::read_to_string(csv).expect("csv");
    let mut rows = 0;
    for line in text.lines().skip(1) {
        let c: Vec<f64> = line.split(',').map(|s| s.parse().expect("number")).collect();
        let k = ((c[0] - road.u0_m) / road.du_m).round() as usize;
        for (j, v) in [-0.75, 0.0, 0.75].into_iter().enumerate() {
            let iv = ((v - road.v0_m) / road.dv_m).round() as usize;
            let z = road.z_m[k][iv];
            // tracks.csv prints 6 decimals of the float32 heights
            assert!((z - c[j + 1]).abs() < 1.5e-6, "u {} v {v}: {z} vs {}", c[0], c[j + 1]);
        }
        rows += 1;
    }
    assert!(rows > 100, "{rows} rows compared");
    let t = road.track(0.0).expect("centre");
    let d = road::detrended(&t);
    assert!(d.z_m.iter().all(|v| v.is_finite()));
    assert!(mrlab_vehicle::signal::rms(&d.z_m) > 1e-3, "a Belgian block is rough");
}

#[test]
fn profile_csv_round_trips_and_reports_bad_lines() {
    let dir = std::env::temp_dir().join(format!("mrlab-road-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("dir");
    let tracks = road::correlated_tracks(RoadClass::B, 50.0, 0.1, 0.011, 4.0, &[-0.75, 0.75], 1.0, 5);
    let named = vec![("left".to_owned(), tracks[0].clone()), ("right".to_owned(), tracks[1].clone())];
    let p = dir.join("road.csv");
    road::write_profile_csv(&p, &named).expect("write");
    let back = road::read_profile_csv(&p).expect("read");
    assert_eq!(back.len(), 2);
    assert_eq!(back[0].0, "left");
    for ((_, a), (_, b)) in named.iter().zip(&back) {
        assert!((a.dx_m - b.dx_m).abs() < 1e-12);
        for (x, y) in a.z_m.iter().zip(&b.z_m) {
            assert!((x - y).abs() <= 1e-15 + 1e-15 * x.abs() * 10.0, "{x} vs {y}");
        }
    }
    std::fs::write(dir.join("mm.csv"), "distance (m),z (mm)\n0,1\n0.5,2\n1.0,3\n").expect("w");
    let mm = road::read_profile_csv(&dir.join("mm.csv")).expect("mm");
    assert!((mm[0].1.z_m[2] - 0.003).abs() < 1e-15);
    std::fs::write(dir.join("bad.csv"), "distance (m),z (m)\n0,1\n0.5,x\n1.0,3\n").expect("w");
    let e = road::read_profile_csv(&dir.join("bad.csv")).expect_err("bad cell").to_string();
    assert!(e.contains("line 3") && e.contains("column 2") && e.contains("'x'"), "{e}");
    std::fs::write(dir.join("unit.csv"), "distance (m),z (N)\n0,1\n0.5,2\n1.0,3\n").expect("w");
    let e = road::read_profile_csv(&dir.join("unit.csv")).expect_err("force unit").to_string();
    assert!(e.contains("line 1") && e.contains("length unit"), "{e}");
    std::fs::write(dir.join("gap.csv"), "distance (m),z (m)\n0,1\n0.5,2\n1.5,3\n").expect("w");
    let e = road::read_profile_csv(&dir.join("gap.csv")).expect_err("spacing").to_string();
    assert!(e.contains("uniformly"), "{e}");
    std::fs::remove_dir_all(&dir).ok();
}
