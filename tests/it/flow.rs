//! `mrlab flow simulate`: the thesis's dampers, a user's damper file, and bad input (exit 2,
//! nothing written).

use mrlab_e2e::{TempDir, mrlab, repo_root};

#[test]
fn simulate_writes_a_trace_and_consistent_numbers() {
    let t = TempDir::new("flow");
    let out = t.path().join("trace.csv");
    let o = mrlab(&[
        "flow",
        "simulate",
        "--damper",
        "mixed",
        "--current",
        "0.3",
        "--frequency",
        "2",
        "--cycles",
        "2",
        "--steps",
        "200",
        "--out",
        out.to_str().unwrap(),
        "--json",
    ]);
    assert_eq!(o.status.code(), Some(0), "{}", String::from_utf8_lossy(&o.stderr));
    let j: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let csv = std::fs::read_to_string(&out).unwrap();
    assert_eq!(csv.lines().count(), 1 + 2 * 200 + 1, "header + cycles × steps + 1 samples");
    // eq. 7.8: C_eq = E / (π ω X²), and E = ∮ F dx recomputed from the written trace (the
    // trapezoid over the last cycle; tolerance 1e-9, the CSV carries full precision)
    let rows: Vec<Vec<f64>> = csv.lines().skip(1).map(|l| l.split(',').map(|v| v.parse().unwrap()).collect()).collect();
    let last = &rows[200..];
    let e: f64 = last.windows(2).map(|w| 0.5 * (w[0][3] + w[1][3]) * (w[1][1] - w[0][1])).sum();
    let ej = j["energy_per_cycle_j"].as_f64().unwrap();
    // ∮F dx by displacement and ∫F v dt by time differ at second order in the step
    assert!((e - ej).abs() < 2e-3 * ej, "{e} vs {ej}");
    let w = 2.0 * std::f64::consts::PI * 2.0;
    assert!((j["ceq_n_s_m"].as_f64().unwrap() - ej / (std::f64::consts::PI * w * 0.01 * 0.01)).abs() < 1e-9 * ej);
    // Table 7.6 at 0.3 A and eq. 7.2
    assert!((j["flux_density_t"].as_f64().unwrap() - 0.126).abs() < 1e-12);
    assert!((j["yield_stress_pa"].as_f64().unwrap() - 3033.788).abs() < 0.01);
}

#[test]
fn a_user_damper_file_and_out_of_range_warnings() {
    let t = TempDir::new("flow-user");
    let text = std::fs::read_to_string(repo_root().join("datasets/params/ch7/flow.toml"))
        .unwrap()
        .replace("gap_length_mm = 30", "gap_length_mm = 40")
        .replace("active_length_mm = 30", "active_length_mm = 25");
    let f = t.path().join("mine.toml");
    std::fs::write(&f, text).unwrap();
    let o =
        mrlab(&["flow", "simulate", "--damper", f.to_str().unwrap(), "--current", "0.8", "--frequency", "2", "--json"]);
    assert_eq!(o.status.code(), Some(0), "{}", String::from_utf8_lossy(&o.stderr));
    let j: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let w = j["warnings"].as_array().unwrap();
    assert!(w.iter().any(|x| x.as_str().unwrap().contains("outside the B(I) table")), "{w:?}");
    assert!(String::from_utf8_lossy(&o.stderr).contains("warning: current 0.8 A"));
}

#[test]
fn bad_input_exits_2_and_writes_nothing() {
    let t = TempDir::new("flow-bad");
    let out = t.path().join("trace.csv");
    let base = std::fs::read_to_string(repo_root().join("datasets/params/ch7/flow.toml")).unwrap();
    let cases: Vec<(&str, String, &str)> = vec![
        ("wide", base.replace("piston_diameter_mm = 20", "piston_diameter_mm = 31"), "geometry.gap_mm"),
        ("negative", base.replace("gap_length_mm = 30", "gap_length_mm = -30"), "geometry.gap_length_mm"),
        ("nolaw", base.replace("law = \"bingham\"\n", ""), "fluid.law"),
        ("syntax", base.replace("gap_mm = 1\n", "gap_mm = [1\n"), ":"),
    ];
    for (name, text, needle) in cases {
        let f = t.path().join(format!("{name}.toml"));
        std::fs::write(&f, text).unwrap();
        let o = mrlab(&[
            "flow",
            "simulate",
            "--damper",
            f.to_str().unwrap(),
            "--current",
            "0.2",
            "--frequency",
            "1",
            "--out",
            out.to_str().unwrap(),
        ]);
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{name}: {err}");
        assert!(
            err.contains(f.to_str().unwrap()) && err.contains(needle),
            "{name}: the error names the file and {needle}: {err}"
        );
        assert!(!out.exists(), "{name}: nothing written");
    }
    for args in [["--current", "-0.1", "--frequency", "1"], ["--current", "0.1", "--frequency", "0"]] {
        let mut a = vec!["flow", "simulate", "--damper", "shear"];
        a.extend(args);
        let o = mrlab(&a);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {}", String::from_utf8_lossy(&o.stderr));
    }
    let o = mrlab(&["flow", "simulate", "--damper", "nonsense", "--current", "0.1", "--frequency", "1"]);
    assert_eq!(o.status.code(), Some(2));
    // a run too long to be meant is refused up front
    let o = mrlab(&[
        "flow",
        "simulate",
        "--damper",
        "mixed",
        "--current",
        "0.1",
        "--frequency",
        "1",
        "--cycles",
        "1000",
        "--steps",
        "100000",
    ]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("at most 1 000 000"));
}

/// A shear-thinning Herschel-Bulkley fluid takes the quadrature path at every instant; a short
/// run finishes and dissipates energy.
#[test]
fn herschel_bulkley_runs() {
    let o = mrlab(&[
        "flow",
        "simulate",
        "--damper",
        "mixed",
        "--current",
        "0.3",
        "--frequency",
        "2",
        "--law",
        "herschel-bulkley",
        "--flow-index",
        "0.5",
        "--cycles",
        "1",
        "--steps",
        "16",
        "--json",
    ]);
    assert_eq!(o.status.code(), Some(0), "{}", String::from_utf8_lossy(&o.stderr));
    let j: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert!(j["energy_per_cycle_j"].as_f64().unwrap() > 0.0);
}

/// `--field-from` couples the damper to the magnetostatic solver: the gap field at the current
/// is the solver's pole-mean field (the same number `mrlab magnetics solve` prints), and the
/// active length becomes the two 2 mm poles.
#[test]
fn field_from_the_magnetostatic_solver() {
    let o = mrlab(&[
        "flow",
        "simulate",
        "--damper",
        "mixed",
        "--current",
        "0.4",
        "--frequency",
        "2",
        "--cycles",
        "1",
        "--steps",
        "40",
        "--field-from",
        "thesis-ch7",
        "--json",
    ]);
    assert_eq!(o.status.code(), Some(0), "{}", String::from_utf8_lossy(&o.stderr));
    let j: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert!(j["field_source"].as_str().unwrap().contains("magnetostatic solver"));
    assert!((j["active_length_m"].as_f64().unwrap() - 0.004).abs() < 1e-12);
    let m = mrlab(&["magnetics", "solve", "--geometry", "thesis-ch7", "--current", "0.4", "--json"]);
    assert_eq!(m.status.code(), Some(0));
    let mj: serde_json::Value = serde_json::from_slice(&m.stdout).unwrap();
    let b = mj["results"][0]["gap_b_poles_t"].as_f64().unwrap();
    assert!((j["flux_density_t"].as_f64().unwrap() - b).abs() < 1e-12, "{} vs {b}", j["flux_density_t"]);
    let o = mrlab(&[
        "flow",
        "simulate",
        "--damper",
        "mixed",
        "--current",
        "0.4",
        "--frequency",
        "2",
        "--field-from",
        "/nonexistent.toml",
    ]);
    assert_eq!(o.status.code(), Some(2));
}
