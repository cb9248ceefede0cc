//! Damper TOML: the shipped presets parse, and every kind of bad input is an error naming the
//! field (and, for syntax errors, the line and column).

use mrlab_flow::FlowError;
use mrlab_flow::config::{parse, preset, preset_text};
use mrlab_flow::damper::Mode;

fn field_of(text: &str) -> (String, String) {
    match parse(text, "d.toml") {
        Err(FlowError::Config { field, message, file }) => (field, format!("{file}: {message}")),
        other => panic!("expected a config error, got {other:?}"),
    }
}

#[test]
fn presets_parse() {
    for m in Mode::ALL {
        let d = preset(m).unwrap();
        assert_eq!(d.mode, m);
        assert!((d.geometry.gap_m - 1e-3).abs() < 1e-15);
    }
}

#[test]
fn bad_inputs_name_the_field() {
    let base = preset_text(Mode::Flow);
    // a channel wider than the annulus
    let (f, m) = field_of(&base.replace("piston_diameter_mm = 20", "piston_diameter_mm = 30.5"));
    assert_eq!(f, "geometry.gap_mm", "{m}");
    assert!(m.contains("wider than the annulus"), "{m}");
    // shear/mixed: the gap must close the annulus
    let (f, _) = field_of(&preset_text(Mode::Mixed).replace("gap_mm = 1", "gap_mm = 1.5"));
    assert_eq!(f, "geometry.gap_mm");
    // negative length
    let (f, m) = field_of(&base.replace("gap_length_mm = 30", "gap_length_mm = -5"));
    assert!(f == "geometry.gap_length_mm" || f == "geometry.active_length_mm", "{f}: {m}");
    let (f, _) = field_of(&base.replace("active_length_mm = 30", "active_length_mm = -5"));
    assert_eq!(f, "geometry.active_length_mm");
    // a fluid without a yield law
    let (f, _) = field_of(&base.replace("law = \"bingham\"\n", ""));
    assert_eq!(f, "fluid.law");
    let no_field: String =
        base.split("[fluid.field]").next().unwrap().to_owned() + &base[base.find("[accumulator]").unwrap()..];
    let (f, _) = field_of(&no_field);
    assert_eq!(f, "fluid.field");
    // unknown law and unknown field
    let (f, _) = field_of(&base.replace("law = \"bingham\"", "law = \"casson\""));
    assert_eq!(f, "fluid.law");
    let (f, m) = field_of(&base.replace("gap_mm = 1\n", "gap_mm = 1\ngap_inches = 2\n"));
    assert_eq!(f, "(toml)");
    assert!(m.starts_with("d.toml:") && m.contains("gap_inches"), "{m}");
    // mismatched table
    let (f, _) =
        field_of(&base.replace("flux_density_t = [0.094, 0.11, 0.126, 0.14, 0.155]", "flux_density_t = [0.094, 0.11]"));
    assert_eq!(f, "fluid.field.flux_density_t");
    // a negative ambient pressure
    let (f, _) = field_of(&format!("ambient_mpa = -0.1\n{base}"));
    assert_eq!(f, "ambient_mpa");
    // syntax error: line and column
    let (_, m) = field_of(&base.replace("gap_mm = 1\n", "gap_mm = = 1\n"));
    let line = base.lines().position(|l| l.starts_with("gap_mm")).unwrap() + 1;
    assert!(m.starts_with(&format!("d.toml:{line}:")), "{m}");
}
