//! Genuine Anton Paar exports (../shared/data/rheocompass-exports, README there: sources,
//! commits, licences): every file ingests with its result type, conditions and values as
//! written in the file (checked against the raw text, quoted below).

use mrlab_ingest::{Format, Quantity, TestKind, parse_file};

use crate::shared;

fn file(name: &str) -> Option<mrlab_ingest::ParsedFile> {
    let dir = shared(name)?.join("rheocompass-exports");
    Some(parse_file(&dir.join(name), None, None, None).unwrap_or_else(|e| panic!("{name}: {e}")))
}

fn first(t: &mrlab_ingest::Test, q: Quantity) -> f64 {
    t.column(q).unwrap_or_else(|| panic!("{}: no {q:?} column", t.id)).values[0]
}

fn celsius(t: &mrlab_ingest::Test) -> Option<f64> {
    t.conditions.temperature_k.map(|k| ((k - 273.15) * 1e6).round() / 1e6)
}

#[test]
fn rheocompass_viscosity_curves_twelve_tests_in_one_file() {
    let Some(f) = file("desdelgado__Steady_State_Viscosity_Curve-35C.csv") else { return };
    assert_eq!(f.format, Format::Rheocompass);
    assert_eq!(f.tests.len(), 12, "12 tests of one project");
    assert!(f.tests.iter().all(|t| t.kind == TestKind::FlowCurve && t.n_rows() == 25));
    let mut ids: Vec<&str> = f.tests.iter().map(|t| t.id.as_str()).collect();
    ids.dedup();
    assert_eq!(ids.len(), 12, "distinct ids");
    // `<TAB>1<TAB>10.000<TAB>0.01<TAB>-0.00022404<TAB>-22.4<TAB>-0.0073426<TAB>Dy_auto`
    let t = &f.tests[0];
    assert_eq!(t.id, "desdelgado_Steady_State_Viscosity_Curve-35C.Steady_State_Viscosity_Curve-LO80C");
    assert_eq!(first(t, Quantity::ShearRate), 0.01);
    assert_eq!(first(t, Quantity::ShearStress), -0.00022404);
    assert!((first(t, Quantity::Viscosity) + 0.0224).abs() < 1e-15, "mPa·s -> Pa·s");
    assert!((first(t, Quantity::Torque) + 0.0073426e-6).abs() < 1e-20, "µN·m -> N·m");
    assert_eq!(t.text_columns[0].1[0], "Dy_auto");
    assert_eq!(celsius(t), Some(80.0), "temperature from the test name LO80C");
    assert_eq!(celsius(&f.tests[9]), Some(35.0));
    assert_eq!(celsius(&f.tests[11]), None, "the last test names no temperature");
    assert!(t.metadata.iter().any(|(k, v)| k == "Header line 2" && v == "Constant component"));
}

#[test]
fn rheocompass_oscillation_and_relaxation_results() {
    let Some(f) = file("desdelgado__amplitudesweep.csv") else { return };
    let t = &f.tests[0];
    assert_eq!((t.kind, t.n_rows()), (TestKind::AmplitudeSweep, 25));
    // `<TAB>1<TAB>0.000101<TAB>8.1569E-05<TAB>4.0557E-05<TAB>0.81114<TAB>20000.000<TAB>0.0026733`
    assert_eq!(first(t, Quantity::Strain), 0.000101, "[1]: as written");
    assert_eq!(first(t, Quantity::StorageModulus), 4.0557e-5);
    assert_eq!(first(t, Quantity::LossModulus), 0.81114);
    assert_eq!(t.text_columns[0].1[0], "ME-,taD,TruStrain™");
    let Some(f) = file("desdelgado__freqsweep.csv") else { return };
    let t = &f.tests[0];
    assert_eq!((t.kind, t.n_rows()), (TestKind::FrequencySweep, 11));
    assert_eq!(first(t, Quantity::AngularFrequency), 50.0);
    assert_eq!(first(t, Quantity::Strain), 0.502, "50.2 % -> 0.502");
    let Some(f) = file("desdelgado__multiple_relaxation.csv") else { return };
    assert_eq!(f.tests.len(), 2);
    assert_eq!(
        f.tests.iter().map(|t| (t.kind, t.n_rows())).collect::<Vec<_>>(),
        vec![(TestKind::Relaxation, 451), (TestKind::Relaxation, 155)]
    );
    assert_eq!(first(&f.tests[0], Quantity::RelaxationModulus), 2513.5);
    let Some(f) = file("desdelgado__shear_test.csv") else { return };
    let t = &f.tests[0];
    assert_eq!(t.n_rows(), 20);
    assert_eq!(first(t, Quantity::ShearRate), 50.0);
    assert!(t.metadata.iter().any(|(k, v)| k == "Result" && v.starts_with("Averaging")));
}

#[test]
fn rheocompass_short_layout_with_decimal_commas_and_an_empty_interval() {
    let Some(f) = file("pyRheo__HC1_stressrelaxation_20C_10.csv") else { return };
    let t = &f.tests[0];
    assert_eq!((t.kind, t.n_rows()), (TestKind::Relaxation, 264));
    // `1<TAB>0,010<TAB>0,0195<TAB>5,2395<TAB>26884<TAB>0,02406<TAB>20,00<TAB>Dy_auto`
    assert_eq!(first(t, Quantity::Time), 0.010);
    assert_eq!(first(t, Quantity::Strain), 0.000195, "0,0195 % -> 1.95e-4");
    assert_eq!(first(t, Quantity::ShearStress), 5.2395);
    assert_eq!(celsius(t), Some(20.0), "constant temperature column");
    let Some(f) = file("pyRheo__cnf_0-3_mc1-2_zn1-2_10c.csv") else { return };
    let t = &f.tests[0];
    assert_eq!((t.kind, t.n_rows()), (TestKind::FrequencySweep, 21));
    assert_eq!(first(t, Quantity::StorageModulus), 311.76);
    assert_eq!(celsius(t), Some(10.0), "from the result name 'Frequency sweep 10C-cooling'");
    let Some(f) = file("pyRheo__cnf_0-3_mc1-2_zn1-2_60h.csv") else { return };
    assert_eq!(f.tests.len(), 1, "interval 2 has only empty rows");
    assert_eq!(f.tests[0].n_rows(), 21);
    assert_eq!(first(&f.tests[0], Quantity::StorageModulus), 2328.4);
    assert_eq!(f.warnings.len(), 1);
    assert!(f.warnings[0].contains("interval 2") && f.warnings[0].contains("no values"), "{}", f.warnings[0]);
}

#[test]
fn rheoplus_data_series() {
    let Some(f) = file("bulkrheogui__testdatasw_diff_lenghts.txt") else { return };
    assert_eq!(f.format, Format::Rheoplus);
    assert_eq!(f.tests.len(), 13);
    assert_eq!(
        f.tests.iter().map(mrlab_ingest::Test::n_rows).sum::<usize>(),
        164,
        "the declared points of every series"
    );
    let t = &f.tests[0];
    assert_eq!(t.kind, TestKind::AmplitudeSweep);
    assert_eq!(t.n_rows(), 13);
    // `1<TAB>0.01<TAB>8.7E-2<TAB>10<TAB>8.44E+2<TAB>2.12E+2<TAB>0.251<TAB>0.0162<TAB>0.00875<TAB>DSO<TAB>10.3<TAB>0.087`
    assert_eq!(first(t, Quantity::Strain), 0.0001);
    assert_eq!(first(t, Quantity::ShearStress), 0.087);
    assert_eq!(first(t, Quantity::StorageModulus), 844.0);
    assert!((first(t, Quantity::Torque) - 0.00875e-6).abs() < 1e-20, "µNm -> N·m");
    assert!(t.columns.iter().any(|c| c.name == "shear_stress_Pa_2"), "the repeated Shear Stress column is kept");
    assert!(t.metadata.iter().any(|(k, v)| k == "Test" && v == "lm3_s1_sw1 2"));
    assert!(t.metadata.iter().any(|(k, v)| k == "Measuring System" && v.starts_with("PP08")));
    let Some(f) = file("bulkrheogui__testdata_stress_relaxation.txt") else { return };
    assert_eq!(f.tests.len(), 6);
    assert_eq!(f.tests.iter().map(mrlab_ingest::Test::n_rows).sum::<usize>(), 599);
    let t = &f.tests[0];
    assert_eq!(t.kind, TestKind::Relaxation);
    // `1<TAB>******<TAB>...<TAB>-2.61E+6`: not computed by the instrument -> NaN
    assert!(first(t, Quantity::StorageModulus).is_nan());
    assert_eq!(first(t, Quantity::RelaxationModulus), -2.61e6);
}
