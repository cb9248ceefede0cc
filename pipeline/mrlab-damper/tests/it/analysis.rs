//! Rig analysis against the closed-form Bingham loop, start-up detection and record errors.

use mrlab_damper::analysis::{AnalysisSettings, analyze};
use mrlab_damper::{Command, CommandKind, DamperError, RawRig, RigRecord};

use super::synthetic::{record, sine};

/// `F = f_c sgn(v) + c v` on `x = X sin(ωt)`: energy `4 f_c X + π c ω X²`, peak force
/// `f_c + c ω X` (at x = 0), C_eq `E / (π ω X²)` and dynamic stiffness `(f_c + c ω X) / X`.
#[test]
fn bingham_loop_matches_closed_form() {
    let (xa, f, fc, c) = (0.01, 1.5, 120.0, 900.0);
    let (t, x, v, _) = sine(xa, f, 4000.0, 6.0);
    let force: Vec<f64> = v.iter().map(|v| fc * v.signum() + c * v).collect();
    let rec = record("bingham", t, x, Some(v), force, 0.5);
    let an = analyze(&rec, &AnalysisSettings { smoothing_cutoff_factor: None, ..AnalysisSettings::default() })
        .expect("analysis");
    let w = 2.0 * std::f64::consts::PI * f;
    let e = 4.0 * fc * xa + std::f64::consts::PI * c * w * xa * xa;
    let m = |n: &str| an.metric(n).expect("metric").mean;
    // 2667 samples per cycle: the trapezoid closes the loop to better than 1e-4 of E; the
    // sampled peak (sgn jumps between samples) to the velocity step, 1e-5 relative
    assert!((m("energy_j") / e - 1.0).abs() < 2e-4, "energy {} vs {e}", m("energy_j"));
    assert!((m("ceq_n_s_m") / (e / (std::f64::consts::PI * w * xa * xa)) - 1.0).abs() < 2e-4);
    assert!((m("peak_force_n") / (fc + c * w * xa) - 1.0).abs() < 1e-4, "peak {}", m("peak_force_n"));
    assert!((m("dynamic_stiffness_n_m") / ((fc + c * w * xa) / xa) - 1.0).abs() < 1e-4);
    // cycle boundaries are interpolated up-crossings: the period to about 1e-5
    assert!((m("frequency_hz") / f - 1.0).abs() < 1e-4, "frequency {}", m("frequency_hz"));
    // the sampled extremes miss the true ones by at most X (1 - cos(ω Δt / 2)), 7e-7 here; the
    // drift removal (a line fitted with the sinusoid) adds a few 1e-5
    assert!((m("amplitude_m") / xa - 1.0).abs() < 5e-5, "amplitude {}", m("amplitude_m"));
    // six cycles, the first dropped as start-up
    assert_eq!(an.cycles.len(), an.cycles_found - 1);
}

#[test]
fn ramped_start_is_dropped_and_offsets_removed() {
    // amplitude ramps over the first 2 s of a 1 Hz test, then 6 steady cycles; 0.3 mm drift and a
    // 40 N gas force
    let fs = 1000.0;
    let n = (8.0 * fs) as usize;
    let t: Vec<f64> = (0..n).map(|k| k as f64 / fs).collect();
    let env = |t: f64| (t / 2.0).min(1.0);
    let x: Vec<f64> =
        t.iter().map(|t| 0.01 * env(*t) * (2.0 * std::f64::consts::PI * t).sin() + 3e-4 * t / 8.0).collect();
    let f: Vec<f64> = t.iter().map(|t| 40.0 + 500.0 * env(*t) * (2.0 * std::f64::consts::PI * t).cos()).collect();
    let rec = record("ramp", t, x, None, f, 0.0);
    let an = analyze(&rec, &AnalysisSettings::default()).expect("analysis");
    // the ramp's cycles are either not complete cycles or dropped; the kept ones are steady, and
    // at least five of the six steady cycles are kept
    assert!(
        an.cycles.iter().all(|c| (c.amplitude_m - 0.01).abs() < 1e-4),
        "steady cycles only: {:?}",
        an.cycles.iter().map(|c| c.amplitude_m).collect::<Vec<_>>()
    );
    assert!(an.cycles.len() >= 5, "{} kept, dropped {:?}", an.cycles.len(), an.dropped);
    assert!(an.cycles.iter().all(|c| c.t_start_s >= 1.9), "no ramp cycle kept");
    assert!((an.force_offset_n - 40.0).abs() < 1.0, "offset {}", an.force_offset_n);
}

fn raw(t: Vec<f64>, x: Vec<f64>, f: Option<Vec<f64>>) -> RawRig {
    RawRig {
        id: "bad".into(),
        source: "bad.csv".into(),
        t_s: Some(t),
        x_m: Some(x),
        f_n: f,
        command: Some(Command::Constant { value: 0.5, kind: CommandKind::Current }),
        ..RawRig::default()
    }
}

#[test]
fn bad_records_name_file_column_and_problem() {
    let (t, x, _, _) = sine(0.01, 1.0, 500.0, 3.0);
    let e = RigRecord::new(raw(t.clone(), x.clone(), None)).expect_err("no force");
    assert!(matches!(&e, DamperError::Record { column, .. } if column == "force"), "{e}");
    assert!(e.to_string().starts_with("bad.csv: column 'force'"), "{e}");
    // a gap in the time column
    let mut tg = t.clone();
    for v in tg.iter_mut().skip(700) {
        *v += 0.05;
    }
    let e = RigRecord::new(raw(tg, x.clone(), Some(vec![1.0; x.len()]))).expect_err("gap");
    assert!(e.to_string().contains("non-uniform sampling") && e.to_string().contains("row 701"), "{e}");
    // a NaN
    let mut xn = x.clone();
    xn[10] = f64::NAN;
    let e = RigRecord::new(raw(t.clone(), xn, Some(vec![1.0; x.len()]))).expect_err("nan");
    assert!(e.to_string().contains("row 11"), "{e}");
    // fewer than two cycles
    let (t1, x1, _, _) = sine(0.01, 1.0, 500.0, 1.5);
    let n1 = x1.len();
    let rec = RigRecord::new(raw(t1, x1, Some(vec![1.0; n1]))).expect("valid but short");
    let e = analyze(&rec, &AnalysisSettings::default()).expect_err("short");
    assert!(e.to_string().contains("at least two complete cycles"), "{e}");
}

#[test]
fn derived_velocity_is_a_differentiating_filter() {
    // no velocity column: Savitzky-Golay derivative of x; on a clean sine it matches ω X cos to
    // about 1e-4 of the peak velocity (smoothing at 20x the frequency)
    let (t, x, v, _) = sine(0.01, 2.0, 1000.0, 4.0);
    let n = x.len();
    let rec = record("dv", t, x, None, vec![1.0; n], 0.0);
    let vmax = 0.01 * 2.0 * std::f64::consts::PI * 2.0;
    let err = rec.v_m_s.iter().zip(&v).map(|(a, b)| (a - b).abs()).fold(0.0f64, f64::max);
    assert!(err < 1e-3 * vmax, "max velocity error {err} of {vmax}");
}
