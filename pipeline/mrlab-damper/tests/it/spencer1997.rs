//! Issue 22's reference problem: the damper of Spencer, Dyke, Sain and Carlson (1997) with its
//! published parameters (mrlab-refdata simulates the paper's own equations), driven by a
//! band-limited random displacement (0.5-50 Hz, ±1.5 cm) and a voltage switching between 0 and
//! 2.25 V, sampled at 3 kHz.

use mrlab_damper::identify::{Eta, IdentifySettings, identify};
use mrlab_damper::model::{CommandLaw, Layout, ModelKind};
use mrlab_damper::{Command, CommandKind, RawRig, RigRecord};
use mrlab_refdata::spencer1997::{Excitation, Spencer1997};

const FS_HZ: f64 = 3000.0;

/// A rig record of the paper's damper under `e`, with Gaussian-like noise of `noise_n` rms on
/// the force (a sum of 12 uniforms from a seeded generator).
fn rig(e: &Excitation, noise_n: f64, seed: u64) -> RigRecord {
    let r = Spencer1997::published().record(e, noise_n, seed);
    RigRecord::new(RawRig {
        id: format!("spencer1997-{seed}"),
        source: format!("Spencer et al. 1997, seed {seed}"),
        dt_s: Some(r.dt_s),
        x_m: Some(r.x_m),
        v_m_s: Some(r.v_m_s),
        f_n: Some(r.f_n),
        command: Some(Command::Series { values: r.command_v, kind: CommandKind::Voltage }),
        ..RawRig::default()
    })
    .expect("a valid record")
}

/// The paper's parameters in mrlab's slot names (the normalised Bouc-Wen form, SI units).
fn published_slots() -> Vec<(String, f64)> {
    Spencer1997::published().normalised_slots().into_iter().map(|(n, v)| (n.to_owned(), v)).collect()
}

/// The identification of the paper's damper: η fitted, linear command laws, n fixed at 2 as the
/// paper fixes it, no rig mass.
fn identification_settings() -> IdentifySettings {
    IdentifySettings {
        eta: Eta::Fit,
        rig_mass: false,
        law: CommandLaw::Linear,
        fixed: vec![("n".into(), 2.0)],
        ..IdentifySettings::default()
    }
}

fn layout() -> Layout {
    Layout::global(ModelKind::Spencer, CommandLaw::Linear, None, false, "V")
}

/// mrlab's Spencer model, its command filter (exact zero-order hold) and its normalised
/// parameterisation reproduce the paper's equations: every parameter fixed at the published
/// values, the model's force equals the reference simulation (RK4, 20 sub-steps) to 0.2 % of the
/// peak force (NRMSE; the two integrate the displacement between samples differently).
#[test]
fn mrlab_spencer_with_the_published_parameters_is_the_papers_damper() {
    let e = Excitation::random(FS_HZ, 2.0, 50.0, 0.015, 2.25, 7);
    let rec = rig(&e, 0.0, 7);
    let peak_v = rec.v_m_s.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    assert!(peak_v > 0.1 && peak_v < 2.0, "peak velocity {peak_v} m/s");
    let s = IdentifySettings {
        fixed: published_slots(),
        eta: Eta::Fixed { eta_1_s: 190.0 },
        rig_mass: false,
        ..IdentifySettings::default()
    };
    let id = identify(ModelKind::Spencer, layout(), &[(&rec, None)], &s, None, &mut ()).expect("evaluate");
    let m = &id.per_record[0].1;
    assert!(m.nrmse < 2e-3, "NRMSE {} of mrlab's model against the paper's equations", m.nrmse);
    // the reference itself is converged in its step: 10 against 20 sub-steps differ by 2e-5 of
    // the peak force, so the 20-step solution (fourth order: 1/15 of that difference) is within
    // 2e-6 of the exact one
    let d = Spencer1997::published();
    let (a, b) = (d.force(&e, 10), d.force(&e, 20));
    let peak = b.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    let diff = a.iter().zip(&b).map(|(x, y)| (x - y).abs()).fold(0.0f64, f64::max);
    assert!(diff < 1e-4 * peak, "reference step change {diff} N of {peak} N");
    // and the command matters: the same force read as if the voltage were 0 V throughout
    let mut off = rec.clone();
    off.command = Command::Constant { value: 0.0, kind: CommandKind::Voltage };
    let id0 = identify(
        ModelKind::Spencer,
        layout(),
        &[(&off, None)],
        &IdentifySettings { eta: Eta::None, ..s.clone() },
        None,
        &mut (),
    )
    .expect("evaluate");
    assert!(id0.per_record[0].1.nrmse > 0.1, "at 0 V: NRMSE {}", id0.per_record[0].1.nrmse);
    let z = d.normalised();
    assert!((z.z_scale_m - 6.439e-3).abs() < 1e-6 && (z.a_1_m - 46_745.0).abs() < 5.0 && z.r == 0.0, "{z:?}");
}

/// Identification recovers the paper's damper from one noisy record (4 s, force noise 10 N rms,
/// about 1 % of the peak force; n fixed at 2 as the paper fixes it): every one of the other 11
/// parameters and η within three of its
/// standard errors of the published value (95 % intervals widened for the residuals'
/// autocorrelation; three standard errors so that 12 estimates pass together with 97 %
/// probability), and a second record with another excitation and switching is predicted at the
/// noise floor (RMSE within 10 % of the noise's 10 N).
#[test]
fn identification_recovers_the_papers_damper_from_a_random_test() {
    let noise = 10.0;
    let train = rig(&Excitation::random(FS_HZ, 4.0, 50.0, 0.015, 2.25, 11), noise, 11);
    let other = rig(&Excitation::random(FS_HZ, 4.0, 50.0, 0.015, 2.25, 12), noise, 12);
    let s = identification_settings();
    let t0 = std::time::Instant::now();
    let id = identify(ModelKind::Spencer, layout(), &[(&train, None)], &s, None, &mut ()).expect("identify");
    eprintln!("identification: {:.1} s, {} evaluations", t0.elapsed().as_secs_f64(), id.evaluations);
    let mut truth: Vec<(String, f64)> = published_slots().into_iter().filter(|(n, _)| n != "n").collect();
    truth.push(("eta".into(), 190.0));
    for (name, value) in &truth {
        let e = id.estimates.iter().find(|e| &e.name == name).unwrap_or_else(|| panic!("no estimate {name}"));
        eprintln!("{name}: {} ± {} (published {value})", e.value, e.std_error);
        assert!(
            (e.value - value).abs() <= 3.0 * e.std_error,
            "{name}: {} ± {} against the published {value}",
            e.value,
            e.std_error
        );
    }
    let (_, _, m) = mrlab_damper::identify::predict(&id, &other, None, &s);
    assert!(m.rmse_n <= 1.1 * noise, "second record: RMSE {} N against noise {noise} N", m.rmse_n);
}

/// The box an identification searches (the one `make bench` hands its scipy peer) holds the
/// paper's damper: every published parameter and η inside its range, the linear slots marked
/// as solved by variable projection, the fixed `n` absent.
#[test]
fn the_search_box_holds_the_published_parameters() {
    use mrlab_damper::identify::{IdProblem, prepare};
    let rec = rig(&Excitation::random(FS_HZ, 2.0, 50.0, 0.015, 2.25, 11), 10.0, 11);
    let s = identification_settings();
    let recs = [(&rec, None)];
    let prob = IdProblem::new(
        ModelKind::Spencer,
        layout(),
        prepare(&recs, s.max_cycles, s.warmup_cycles, s.fit_samples_per_cycle),
        &s,
        None,
    )
    .expect("problem");
    let bx = prob.search_box();
    let mut truth: Vec<(String, f64)> = published_slots().into_iter().filter(|(n, _)| n != "n").collect();
    truth.push(("eta".into(), 190.0));
    let names: Vec<&str> = bx.iter().map(|b| b.name.as_str()).collect();
    let want: Vec<&str> = truth.iter().map(|(n, _)| n.as_str()).collect();
    assert_eq!(names, want);
    for (b, (_, v)) in bx.iter().zip(&truth) {
        assert!(b.lo < b.hi && b.lo <= *v && *v <= b.hi, "{}: {v} outside [{}, {}]", b.name, b.lo, b.hi);
        assert!(!b.log || b.lo > 0.0, "{}: log range from {}", b.name, b.lo);
        assert_eq!(b.linear, matches!(b.name.as_str(), "k1" | "f0"), "{}", b.name);
    }
}

/// A model predicts a record it was not fitted on even where its automatic scheme, chosen from
/// that record's rates, diverges: the paper's damper with a slight hysteresis asymmetry
/// (r = 0.018, as an identification at the noise floor ended) makes the implicit stage fail at the
/// third sample of this record, and the prediction doubles the sub-steps instead of returning
/// NaN. Reference: the same model with eight RK4 sub-steps per sample (explicit, λh inside its
/// stability region), which the prediction must equal within the fit's own step criterion (an RMS
/// difference of 5 % of the noise floor's NRMSE, relative to the peak force).
#[test]
fn a_prediction_refines_its_step_where_the_automatic_scheme_diverges() {
    use mrlab_damper::identify::{predict, simulate_record};
    use mrlab_damper::integrate::Scheme;
    let e = Excitation::random(FS_HZ, (37_000 - 1) as f64 / FS_HZ, 50.0, 0.015, 2.25, 32);
    let rec = rig(&e, 10.0, 32);
    let mut fixed: Vec<(String, f64)> = published_slots().into_iter().filter(|(n, _)| n != "r").collect();
    fixed.push(("r".into(), 0.018));
    let s = IdentifySettings {
        fixed,
        eta: Eta::Fixed { eta_1_s: 190.0 },
        rig_mass: false,
        law: CommandLaw::Linear,
        ..IdentifySettings::default()
    };
    let short = rig(&Excitation::random(FS_HZ, 1.0, 50.0, 0.015, 2.25, 31), 10.0, 31);
    let id = identify(ModelKind::Spencer, layout(), &[(&short, None)], &s, None, &mut ()).expect("evaluate");
    // the case the retry is for: the scheme the fit chose, run once on this record, diverges
    {
        use mrlab_damper::integrate::{ParamMap, SimInput, forces};
        let Command::Series { values, .. } = &rec.command else { panic!("a varying command") };
        // the command filter du/dt = -η (u - c), exact for a command held over each step
        let g = (-190.0 * rec.dt_s).exp();
        let mut u = values[0];
        let filtered: Vec<f64> = values
            .iter()
            .map(|c| {
                let out = u;
                u = c + (u - c) * g;
                out
            })
            .collect();
        let inp = SimInput { dt: rec.dt_s, x: &rec.x_m, v: &rec.v_m_s, a: &rec.a_m_s2, u: &filtered };
        let pm = ParamMap { layout: &id.layout, theta: &id.theta, ranges: &id.ranges };
        let (once, _) = forces(ModelKind::Spencer.dynamics().as_ref(), &pm, &inp, id.scheme);
        let first_bad = once.iter().position(|v| !v.is_finite());
        assert!(first_bad.is_some(), "{:?} does not diverge on this record: the retry is not exercised", id.scheme);
    }
    let mut explicit = id.clone();
    explicit.scheme = Scheme::Rk4 { substeps: 8 };
    let reference = simulate_record(&explicit, &rec);
    assert!(reference.iter().all(|v| v.is_finite()));
    let f = simulate_record(&id, &rec);
    let peak = reference.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    let rms = (f.iter().zip(&reference).map(|(a, b)| (a - b).powi(2)).sum::<f64>() / f.len() as f64).sqrt();
    // the fit's own step criterion: 5 % (STEP_TOLERANCE) of the noise floor's NRMSE, 0.0035
    assert!(rms / peak <= 0.05 * 0.0035, "RMS difference {rms} N of a peak {peak} N");
    let (_, _, m) = predict(&id, &rec, None, &s);
    assert!(m.nrmse.is_finite() && m.rmse_n < 2.0 * 10.0, "NRMSE {}, RMSE {} N", m.nrmse, m.rmse_n);
}
