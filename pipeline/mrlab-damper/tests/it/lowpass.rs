//! Low-pass filters a record carries (issue 22): the moving average against its analytical
//! response, its bookkeeping, and a model that brings a raw record onto its training records'
//! footing.

use mrlab_damper::identify::{IdentifySettings, identify};
use mrlab_damper::integrate::Scheme;
use mrlab_damper::model::{Layout, ModelKind};
use mrlab_damper::saved::{Fitted, SavedModel};
use mrlab_damper::{LowPass, LowPassBy, Preprocess, VelocitySource};

use super::synthetic::{model_force, record, sine};

#[test]
fn filters_parse_with_their_unit_and_refuse_what_is_not_one() {
    assert_eq!(LowPass::parse("moving-average:34ms"), Ok(LowPass::MovingAverage { window_s: 0.034 }));
    assert_eq!(LowPass::parse(" MA:0.5s "), Ok(LowPass::MovingAverage { window_s: 0.5 }));
    assert_eq!(LowPass::MovingAverage { window_s: 0.034 }.name(), "moving-average:34ms");
    assert_eq!(
        LowPass::parse(&LowPass::MovingAverage { window_s: 1.0 / 3.0 }.name()).map(|f| f.samples(1e-3)),
        Ok(333)
    );
    for (bad, why) in [
        ("moving-average:34", "has no unit"),
        ("moving-average", "expected moving-average:WINDOW"),
        ("butterworth:4", "unknown filter 'butterworth'"),
        ("ma:-3ms", "above 0"),
        ("ma:0s", "above 0"),
        ("ma:11s", "at most 10 s"),
        ("ma:NaNs", "above 0"),
        ("ma:abcms", "'abc' is not a number"),
    ] {
        let e = LowPass::parse(bad).expect_err(bad);
        assert!(e.contains(why), "{bad}: {e}");
    }
}

/// A centred moving average of w samples scales a sinusoid of frequency f by
/// sin(π f w Δt) / (w sin(π f Δt)) and, with the record's time moved by (w − 1)/2 samples,
/// leaves its phase alone: checked on the displacement and force of a 3 Hz record at 1 kHz (the
/// Quiroz raw record's rate), w = 34 (gain 0.9830), to 1e-9 of the amplitude.
#[test]
fn a_moving_average_has_its_analytical_gain_and_no_delay() {
    let (t, x, v, _) = sine(0.005, 3.0, 1000.0, 6.0);
    let f: Vec<f64> = t.iter().map(|t| 400.0 * (2.0 * std::f64::consts::PI * 3.0 * t + 0.3).sin()).collect();
    let rec = record("ma", t.clone(), x, None, f, 0.5);
    let n = rec.len();
    let filt = LowPass::MovingAverage { window_s: 0.034 };
    let out = rec.low_passed(filt).expect("long enough");
    let w = 34usize;
    assert_eq!(out.len(), n - w + 1);
    assert!((out.t0_s - 0.0165).abs() < 1e-12, "t0 {}", out.t0_s);
    let a = std::f64::consts::PI * 3.0 * 1e-3;
    let gain = (a * w as f64).sin() / (w as f64 * a.sin());
    assert!((gain - 0.9830).abs() < 1e-4, "{gain}");
    for k in 0..out.len() {
        let tk = out.t(k);
        let x_ref = gain * 0.005 * (2.0 * std::f64::consts::PI * 3.0 * tk).sin();
        let f_ref = gain * 400.0 * (2.0 * std::f64::consts::PI * 3.0 * tk + 0.3).sin();
        assert!((out.x_m[k] - x_ref).abs() < 1e-9 * 0.005, "x at {k}: {} against {x_ref}", out.x_m[k]);
        assert!((out.f_n[k] - f_ref).abs() < 1e-9 * 400.0, "F at {k}: {} against {f_ref}", out.f_n[k]);
    }
    // the derived velocity is derived again from the filtered displacement: the filtered
    // sinusoid's derivative, within the Savitzky-Golay filter's end effects (interior only)
    assert!(matches!(out.velocity, VelocitySource::Derived { .. }));
    let wv = 2.0 * std::f64::consts::PI * 3.0;
    for k in 100..out.len() - 100 {
        let v_ref = gain * 0.005 * wv * (wv * out.t(k)).cos();
        assert!((out.v_m_s[k] - v_ref).abs() < 1e-4 * 0.005 * wv, "v at {k}");
    }
    let l = out.low_pass.expect("recorded");
    assert_eq!((l.filter, l.by, l.samples), (filt, LowPassBy::Mrlab, 34));
    // filtering twice is another filter: refused, naming what the record carries
    let e = out.clone().low_passed(filt).expect_err("twice").to_string();
    assert!(e.contains("already low-passed by mrlab"), "{e}");
    // a record shorter than the window and 16 samples is refused
    let short = record("short", t[..40].to_vec(), v[..40].to_vec(), None, v[..40].to_vec(), 0.5);
    let e = short.low_passed(filt).expect_err("short").to_string();
    assert!(e.contains("fewer than 16"), "{e}");
}

/// A model trained on records their source had low-passed, declared at the fit, applies the
/// filter to a raw record of the same test: the raw record then predicts exactly as the
/// filtered one does (the same samples, so the same NRMSE to 1e-12); declared as filtered, the
/// raw record meets a force the model never saw and predicts worse.
#[test]
fn a_model_brings_a_raw_record_onto_its_training_records_footing() {
    let truth = [800.0, 0.0, 150.0, 3000.0, 0.5, 2.0, 0.0];
    let (t, x, v, a) = sine(0.01, 2.0, 1000.0, 6.0);
    let f = model_force(ModelKind::BoucWen, &truth, &x, &v, &a, 1e-3, Scheme::Rk4 { substeps: 8 });
    let raw = record("raw", t, x, None, f, 0.5);
    let filt = LowPass::MovingAverage { window_s: 0.06 };
    let source_filtered = raw.clone().low_passed(filt).expect("filter").preprocessed(Preprocess::Rig);
    // the "authors' file": the filtered record, with its filter declared (as a file would be)
    let mut as_file = source_filtered.clone();
    as_file.low_pass = None;
    let as_file = as_file.declared_low_pass(filt).expect("no filter yet");
    let s = IdentifySettings::default();
    let id = identify(ModelKind::BoucWen, Layout::per_test(ModelKind::BoucWen), &[(&as_file, None)], &s, None, &mut ())
        .expect("fit");
    let m = SavedModel::new("per-test", &[&as_file], id.per_record.clone(), Fitted::Parametric(Box::new(id)), &s);
    assert_eq!(m.low_pass, Some(filt));
    let prepared = m.prepare(raw.clone()).expect("prepare");
    let (_, _, m_raw, w_raw) = m.predict(&prepared, None).expect("finite");
    let (_, _, m_file, w_file) = m.predict(&as_file, None).expect("finite");
    assert!(w_raw.is_empty() && w_file.is_empty(), "{w_raw:?} {w_file:?}");
    assert!((m_raw.nrmse - m_file.nrmse).abs() < 1e-12, "raw {} file {}", m_raw.nrmse, m_file.nrmse);
    // the raw record claimed to be filtered: not filtered, a warning-free but worse prediction
    let lied = m.prepare(raw.clone().declared_low_pass(filt).expect("none")).expect("prepare");
    let (_, _, m_lied, _) = m.predict(&lied, None).expect("finite");
    assert!(m_lied.nrmse > m_file.nrmse + 0.01, "unfiltered {} filtered {}", m_lied.nrmse, m_file.nrmse);
    // a record that carries another filter cannot be prepared; one prepared otherwise warns
    let e = m
        .prepare(raw.clone().declared_low_pass(LowPass::MovingAverage { window_s: 0.02 }).expect("none"))
        .expect_err("other filter")
        .to_string();
    assert!(e.contains("carried moving-average:60ms"), "{e}");
    let (_, _, _, w) = m.predict(&raw.preprocessed(Preprocess::Rig), None).expect("finite");
    assert!(w.iter().any(|w| w.contains("carried moving-average:60ms")), "{w:?}");
}

/// A measured velocity replaced by one derived from the displacement: the analytic derivative
/// of the sinusoid (1e-4 of its amplitude away from the filter's ends); a derived one stays.
#[test]
fn a_measured_velocity_can_be_derived_instead() {
    let (t, x, _, _) = sine(0.005, 3.0, 1000.0, 4.0);
    let wrong: Vec<f64> = t.iter().map(|_| 1.0).collect();
    let zeros = vec![0.0; t.len()];
    let rec = record("v", t, x, Some(wrong), zeros, 0.5);
    assert_eq!(rec.velocity, VelocitySource::Measured);
    let d = rec.with_derived_velocity();
    assert!(matches!(d.velocity, VelocitySource::Derived { .. }));
    let w = 2.0 * std::f64::consts::PI * 3.0;
    for k in 100..d.len() - 100 {
        assert!((d.v_m_s[k] - 0.005 * w * (w * d.t(k)).cos()).abs() < 1e-4 * 0.005 * w, "v at {k}");
    }
    assert_eq!(d.clone().with_derived_velocity(), d);
}

/// Records without a filter beside records that carry one are brought onto it; records that
/// carry different filters, or none at all, are left as they are.
#[test]
fn the_common_filter_is_the_one_the_others_carry() {
    use mrlab_damper::rig::common_filter;
    let (a, b) = (LowPass::MovingAverage { window_s: 0.034 }, LowPass::MovingAverage { window_s: 0.020 });
    assert_eq!(common_filter([Some(a), None, Some(a)]), Some(a));
    assert_eq!(common_filter([None, Some(a)]), Some(a));
    assert_eq!(common_filter([Some(a), Some(a)]), None, "all carry it: nothing to bring");
    assert_eq!(common_filter([None, None]), None, "none carries one: nothing is added");
    assert_eq!(common_filter([Some(a), None, Some(b)]), None, "two filters cannot be reconciled");
    assert_eq!(common_filter(std::iter::empty()), None);
}
