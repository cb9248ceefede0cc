//! Units in column names and headers follow one grammar, exported-CSV quirks are accepted,
//! typos are errors with a location, and sidecars and channel scalings are checked.

use std::path::Path;

use mrlab_ingest::{ChannelScaling, Format, IngestError, Quantity, Sidecar, parse_bytes};

use crate::tmp;

fn table(text: &str) -> mrlab_ingest::Test {
    parse_bytes(Path::new("t.csv"), text.as_bytes(), Some(Format::Table)).unwrap_or_else(|e| panic!("{e}")).remove(0)
}

#[test]
fn unit_suffixes_in_names_use_the_header_grammar() {
    let t = table(
        "displacement_cm,velocity_cm_s,voltage_v,force_kn,shear_rate_1_s,viscosity_pa_s,permeability_H_per_m,particle_pct,label_id\n2,3,1.5,2,10,0.2,1e-6,25,7\n4,6,2.5,3,20,0.3,2e-6,30,8\n",
    );
    let col = |n: &str| {
        t.columns
            .iter()
            .find(|c| c.name == n)
            .unwrap_or_else(|| panic!("no column {n}: {:?}", t.columns.iter().map(|c| &c.name).collect::<Vec<_>>()))
    };
    // each value as written times the unit's factor to SI
    assert_eq!((col("displacement_m").values[0], col("displacement_m").quantity), (0.02, Quantity::Displacement));
    assert_eq!(col("velocity_m_s").values[1], 0.06, "cm/s, not seconds");
    assert_eq!(col("voltage_V").values[0], 1.5);
    assert_eq!(col("force_N").values[0], 2000.0);
    assert_eq!(col("shear_rate_1_s").values[0], 10.0);
    assert_eq!(col("viscosity_Pa_s").values[0], 0.2);
    assert_eq!(col("permeability_h_per_m_H_m").unit, "H/m");
    assert!((col("particle_frac").values[1] - 0.30).abs() < 1e-15);
    // no unit in `label_id`: a plain number, never a guessed unit
    assert_eq!(col("label_id").unit, "1");
    // the same units in a header
    let f =
        parse_bytes(Path::new("h.csv"), b"Time (s),Velocity (cm/s),Force (kN)\n0,1,2\n0.1,2,3\n", Some(Format::Csv))
            .expect("header units");
    let t = &f[0];
    assert_eq!(t.column(Quantity::Velocity).expect("v").values, vec![0.01, 0.02]);
    assert_eq!(t.column(Quantity::Force).expect("F").values, vec![2000.0, 3000.0]);
}

#[test]
fn a_trailing_delimiter_is_no_column_and_a_stray_word_is_an_error() {
    let t = table("t,x,v,F,\n0,1,2,3,\n1,2,3,4,\n");
    assert_eq!(t.columns.len(), 4);
    let text = "t,x,v,F\n0,1,2,3\n1,2,3,4\n2,3,abc,5\n3,4,5,6\n";
    let e = parse_bytes(Path::new("typo.csv"), text.as_bytes(), Some(Format::Table)).expect_err("a word among numbers");
    let IngestError::Parse { line, column, expected, found, .. } = e else { panic!("{e}") };
    assert_eq!((line, column), (4, 3));
    assert!(expected.contains("a number in column 'v'") && found == "'abc'", "{expected} / {found}");
    // a column that is text says so
    let t = table("t,note (text)\n0,1\n1,2\n2,3\n3,ok\n");
    assert_eq!(t.text_columns.len(), 1);
}

#[test]
fn channel_scalings_and_sidecars_are_checked() {
    let e = ChannelScaling::parse_spec("displacment:mm:1").expect_err("misspelled quantity");
    assert!(
        e.to_string().contains("unknown quantity 'displacment'") && e.to_string().contains("displacement, force"),
        "{e}"
    );
    assert!(ChannelScaling::parse_spec("force:furlong:1").is_err());
    // a sidecar named like the record without its extension is found
    let d = tmp("sidecar");
    let rec = d.join("ME10mm2Hz.txt");
    std::fs::write(&rec, "x").expect("write");
    assert_eq!(Sidecar::beside(&rec), None);
    std::fs::write(d.join("ME10mm2Hz.toml"), "").expect("write");
    assert_eq!(Sidecar::beside(&rec), Some(d.join("ME10mm2Hz.toml")));
    std::fs::write(d.join("ME10mm2Hz.txt.toml"), "").expect("write");
    assert_eq!(Sidecar::beside(&rec), Some(d.join("ME10mm2Hz.txt.toml")), "the full name wins");
    // a scaling for a channel the record does not have
    let daq = d.join("rec.txt");
    let mut s = String::from(
        "Header Size:  7\nVersion:  2\nSampling Interval:  0.001\nSampling Rate:  1000\nSample Count:  4\nDevice \
            Serial Number:  0\nSample Number, Date/Time, CHANNEL0, CHANNEL1, Events\n",
    );
    for k in 1..=4 {
        s.push_str(&format!("{k}, 05/13/2022 05:04:23.00{k} PM, 0.{k}, 1.{k}\n"));
    }
    std::fs::write(&daq, s).expect("write");
    std::fs::write(d.join("rec.toml"), "[channels.CHANNEL3]\nquantity = \"force\"\nunit = \"N\"\nscale = 1.0\n")
        .expect("write");
    let e = mrlab_ingest::parse_file(&daq, None, None, None).expect_err("CHANNEL3 is not in the file");
    assert!(e.to_string().contains("CHANNEL3") && e.to_string().contains("CHANNEL0, CHANNEL1"), "{e}");
    std::fs::write(d.join("rec.toml"), "[channels.CHANNEL1]\nquantity = \"force\"\nunit = \"N\"\nscale = 2.0\n")
        .expect("write");
    let f = mrlab_ingest::parse_file(&daq, None, None, None).expect("sidecar beside the record");
    assert_eq!(f.tests[0].column(Quantity::Force).expect("scaled").values[0], 2.2);
}

#[test]
fn a_french_laos_export_reads_as_an_amplitude_sweep() {
    // reproduced from the French-locale failure report: UTF-16LE, decimal commas, the data
    // header's first cell `Interval données:`, a second header line (`Sinusoïdes`), localized
    // names (`Gradient de Cisaillement`, `Module de Stockage`, `Module de Perte`), and 16
    // waveform sub-rows under each of the 8 announced points
    let p = crate::root().join("tests/corpus/good/rheocompass_fr_laos_utf16.txt");
    let f = mrlab_ingest::parse_file(&p, None, None, None).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(f.format, Format::Rheocompass);
    assert_eq!(f.tests.len(), 1);
    let t = &f.tests[0];
    assert_eq!((t.kind, t.n_rows()), (mrlab_ingest::TestKind::AmplitudeSweep, 8));
    assert_eq!(t.conditions.current_a, Some(0.5));
    // the values the file prints, in SI: 0,01 % strain is 1e-4; 1,2e6 Pa; 3,4e5 Pa
    let g1 = t.column(Quantity::StorageModulus).expect("G'");
    assert_eq!(g1.values[0], 1.2e6);
    assert_eq!(t.column(Quantity::LossModulus).expect("G''").values[7], 3.4e5);
    assert!(t.column(Quantity::ShearRate).is_some(), "Gradient de Cisaillement is the shear rate");
    let strain = t.columns.iter().find(|c| c.source_name.starts_with("Déformation")).expect("strain");
    assert!((strain.values[0] - 1e-4).abs() < 1e-18, "{:?}", strain.values);
    assert_eq!(f.warnings.len(), 1);
    assert!(f.warnings[0].contains("128 rows without a point number"), "{:?}", f.warnings);
}

#[test]
fn spanish_and_italian_exports_read_as_current_sweeps() {
    // reproduced from the locales' labels (no genuine export is public): `Intervalo y puntos de
    // datos` / `Intervallo e punti dati`, `Velocidad de cizalla` / `Velocità di taglio`,
    // `Esfuerzo cortante` / `Sforzo di taglio`, `Corriente` / `Corrente`, decimal commas
    for f in ["rheocompass_es_utf16.txt", "rheocompass_it_utf8.txt"] {
        let p = crate::root().join("tests/corpus/good").join(f);
        let parsed = mrlab_ingest::parse_file(&p, None, None, None).unwrap_or_else(|e| panic!("{e}"));
        assert_eq!(parsed.format, Format::Rheocompass, "{f}");
        let t = &parsed.tests[0];
        assert_eq!((t.kind, t.n_rows()), (mrlab_ingest::TestKind::CurrentSweep, 6), "{f}");
        assert_eq!(t.column(Quantity::Current).expect("current").values, vec![0.0, 0.2, 0.4, 0.6, 0.8, 1.0], "{f}");
        assert_eq!(t.column(Quantity::ShearStress).expect("stress").values[1], 698.658, "{f}");
        assert_eq!(t.column(Quantity::ShearRate).expect("rate").values[0], 1.0, "{f}");
        assert_eq!(t.conditions.volume_fraction, Some(0.35), "{f}");
    }
}
