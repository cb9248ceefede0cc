//! The good fixtures: the same physical sweep written in three locales and two encodings must
//! give the same SI values.

use mrlab_ingest::{Encoding, Format, Quantity, TestKind, parse_file};

use crate::root;

fn sweep(name: &str) -> (mrlab_ingest::ParsedFile, mrlab_ingest::Test) {
    let p = root().join("tests/corpus/good").join(name);
    let f = parse_file(&p, None, None, None).unwrap_or_else(|e| panic!("{name}: {e}"));
    let t = f.tests[0].clone();
    (f, t)
}

#[test]
fn locales_and_encodings_agree() {
    let (en, a) = sweep("rheocompass_en_utf16.txt");
    let (de, b) = sweep("rheocompass_de_utf8.txt");
    let (fr, c) = sweep("rheocompass_fr_utf16.txt");
    assert_eq!((en.format, de.format, fr.format), (Format::Rheocompass, Format::Rheocompass, Format::Rheocompass));
    assert_eq!((en.encoding, de.encoding, fr.encoding), (Encoding::Utf16Le, Encoding::Utf8, Encoding::Utf16Le));
    assert_eq!(en.tests.len(), 2, "two measuring intervals");
    for t in [&a, &b, &c] {
        assert_eq!(t.kind, TestKind::CurrentSweep);
        assert_eq!(t.conditions.gap_m, Some(0.0005), "gap 0.5 mm -> m");
        assert_eq!(t.conditions.shear_rate_1_s, Some(1.0));
        assert_eq!(t.conditions.temperature_k, Some(298.15), "25 °C -> K");
        assert_eq!(t.text_columns.len(), 1, "Status column kept as text");
    }
    // the last point of every sweep: I = 2 A, tau = 3200 tanh(2.2) + 50 + 0.8 = 3173.178 Pa
    // (written as 3,173.178 / 3.173,178 / 3 173,178)
    for t in [&a, &b, &c] {
        let tau = t.column(Quantity::ShearStress).unwrap();
        let i = t.column(Quantity::Current).unwrap();
        assert_eq!(*i.values.last().unwrap(), 2.0);
        assert!((tau.values.last().unwrap() - 3173.178).abs() < 1e-9, "{}", tau.values.last().unwrap());
        let torque = t.column(Quantity::Torque).unwrap();
        assert_eq!(torque.unit, "N·m");
        assert_eq!(torque.scale, 1e-6, "µN·m -> N·m");
    }
    let n = c.n_rows();
    let b_tau = &b.column(Quantity::ShearStress).unwrap().values;
    let a_tau = &a.column(Quantity::ShearStress).unwrap().values;
    assert_eq!(&a_tau[..], &b_tau[..], "English and German exports give identical values");
    assert_eq!(n, 11);
    // the flow curve interval of the English file
    let flow = &en.tests[1];
    assert_eq!(flow.kind, TestKind::FlowCurve);
    assert_eq!(flow.conditions.current_a, Some(0.5));
    assert_eq!(flow.conditions.sample.as_deref(), Some("S1 CIP 25 vol% silicone oil"));
}

#[test]
fn semicolon_decimal_comma_csv_splits_by_current() {
    let p = root().join("tests/corpus/good/flowcurve_semicolon_decimal_comma.csv");
    let f = parse_file(&p, None, None, None).unwrap();
    assert_eq!(f.tests.len(), 2);
    assert_eq!(f.tests[0].conditions.current_a, Some(0.0));
    assert_eq!(f.tests[1].conditions.current_a, Some(1.0));
    let tau = &f.tests[1].column(Quantity::ShearStress).unwrap().values;
    // 3200 tanh(1.1) + 25 + 0.9*100 = 2676.60 (written 2676,60)
    assert!((tau[3] - 2676.60).abs() < 1e-9);
}

/// One continuous rig record (its time increases over every row) whose voltage returns to a
/// level it left is a record with a time-varying command: it stays one test with its voltage
/// column. Levels recorded one after another without returning (0.1, 0.2, 0.3 A, time running
/// on) are three tests, as before.
#[test]
fn a_switching_command_is_a_signal_and_stepped_levels_are_tests() {
    let rows = |level: &dyn Fn(usize) -> &'static str, unit: &str| {
        let mut s = format!("time (s),displacement (mm),force (N),{unit}\n");
        for k in 0..600 {
            let t = k as f64 * 1e-3;
            s.push_str(&format!("{t},{},{},{}\n", (5.0 * t).sin(), 100.0 * (5.0 * t).cos(), level(k)));
        }
        s
    };
    let switching = rows(&|k| if (k / 100).is_multiple_of(2) { "0" } else { "2.25" }, "voltage (V)");
    let tests =
        mrlab_ingest::parse_bytes(std::path::Path::new("switching.csv"), switching.as_bytes(), Some(Format::Csv))
            .expect("parse");
    assert_eq!(tests.len(), 1);
    let v = tests[0].column(Quantity::Voltage).expect("the voltage stays a column");
    assert_eq!(v.values.iter().filter(|x| **x == 2.25).count(), 300);
    let stepped = rows(&|k| ["0.1", "0.2", "0.3"][k / 200], "current (A)");
    let tests = mrlab_ingest::parse_bytes(std::path::Path::new("stepped.csv"), stepped.as_bytes(), Some(Format::Csv))
        .expect("parse");
    assert_eq!(tests.len(), 3);
    assert_eq!(tests.iter().map(|t| t.conditions.current_a).collect::<Vec<_>>(), vec![Some(0.1), Some(0.2), Some(0.3)]);
}
