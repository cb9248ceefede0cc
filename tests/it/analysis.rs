//! The analysis commands on inputs with known answers.

use mrlab_e2e::{TempDir, mrlab};

fn json(args: &[&str]) -> serde_json::Value {
    let o = mrlab(args);
    assert_eq!(o.status.code(), Some(0), "{args:?}: {}", String::from_utf8_lossy(&o.stderr));
    serde_json::from_slice(&o.stdout).unwrap_or_else(|e| panic!("{args:?}: stdout is not JSON: {e}"))
}

/// `mrlab regress` on Table 4.7 reproduces the published Table 4.6 shear-stress coefficients to
/// one unit of their last printed digit (the thesis truncates some of them).
#[test]
fn regress_reproduces_table_4_6() {
    let v = json(&[
        "regress",
        "--json",
        "--input",
        "datasets/thesis/table_4_7_doe_fluid.csv",
        "--response",
        "shear_stress_pa",
        "--terms",
        "gap_mm + particle_pct + current_a + gap_mm:particle_pct + gap_mm:current_a + particle_pct:current_a + \
            gap_mm^2 + particle_pct^2 + current_a^2",
    ]);
    let published = [44468.49, 2561.72, -3026.73, 108.92, -116.71, -1634.89, 81.46, 934.58, 51.41, 217.35];
    let c = v["coefficients"].as_array().unwrap();
    assert_eq!(c.len(), 10);
    for (k, p) in published.iter().enumerate() {
        let e = c[k]["estimate"].as_f64().unwrap();
        assert!((e - p).abs() <= 0.01, "coefficient {k}: {e} vs published {p}");
    }
}

/// Flow-curve fit of a fixture generated as τ = 3200 tanh(1.1) + 25 + 0.9 γ̇ (exact Bingham).
#[test]
fn fit_rheology_recovers_a_bingham_fixture() {
    let v = json(&[
        "fit",
        "rheology",
        "--json",
        "--model",
        "bingham",
        "--residuals",
        "absolute",
        "--input",
        "tests/corpus/good/flowcurve_semicolon_decimal_comma.csv",
    ]);
    let curves = v["curves"].as_array().unwrap();
    assert_eq!(curves.len(), 2);
    let f = &curves[1]["fits"][0];
    let tau_y = f["params"][0]["value"].as_f64().unwrap();
    let eta = f["params"][1]["value"].as_f64().unwrap();
    let want = 3200.0 * 1.1f64.tanh() + 25.0;
    // the fixture's stresses are printed to 0.01 Pa
    assert!((tau_y - want).abs() < 0.02, "{tau_y} vs {want}");
    assert!((eta - 0.9).abs() < 1e-3, "{eta}");
}

#[test]
fn yield_current_ranks_laws_by_aicc() {
    let v = json(&["fit", "yield-current", "--json", "--input", "datasets/reconstructed/cs_35pct_1mm.txt"]);
    let ranked = v[0]["ranked"].as_array().unwrap();
    assert_eq!(ranked.len(), 4);
    let aicc: Vec<f64> = ranked.iter().map(|r| r["fit"]["gof"]["aicc"].as_f64().unwrap()).collect();
    assert!(aicc.windows(2).all(|w| w[0] <= w[1]), "sorted by AICc");
    let w: f64 = ranked.iter().map(|r| r["akaike_weight"].as_f64().unwrap()).sum();
    assert!((w - 1.0).abs() < 1e-9);
}

#[test]
fn doe_design_and_inspect_round_trip() {
    let t = TempDir::new("doe");
    let csv = t.path().join("ccd.csv");
    let v = json(&[
        "doe",
        "design",
        "--json",
        "--type",
        "ccd",
        "--alpha",
        "rotatable",
        "--factors",
        "gap:mm:0.25:1,P:pct:25:35,C:A:0.5:2",
        "--center",
        "4,2",
        "--out",
        csv.to_str().unwrap(),
    ]);
    let alpha = v["alpha"].as_f64().unwrap();
    assert!((alpha - 8f64.powf(0.25)).abs() < 1e-12);
    assert_eq!(v["coded"].as_array().unwrap().len(), 20);
    let r = json(&["doe", "inspect", "--json", "--input", csv.to_str().unwrap(), "--factors", "gap_mm,P_pct,C_A"]);
    assert!((r["alpha"].as_f64().unwrap() - alpha).abs() < 1e-6, "inspection recovers α from the written table");
    assert_eq!(r["center_points"], 6);
}

/// PSO of the Table 4.6 force within Table 4.4 is confirmed by the grid check.
#[test]
fn optimize_pso_is_verified() {
    let v = json(&["optimize", "pso", "--json", "--objective", "thesis-force", "--maximize"]);
    assert_eq!(v["verification"]["confirmed"], true);
    let x = v["x"].as_array().unwrap();
    assert_eq!(x[0].as_f64().unwrap(), 0.25);
    assert_eq!(x[2].as_f64().unwrap(), 2.0);
}

#[test]
fn analysis_commands_reject_bad_input_with_exit_2() {
    let o = mrlab(&[
        "doe",
        "fit",
        "--input",
        "datasets/thesis/table_4_7_doe_fluid.csv",
        "--factors",
        "gap_mm,nope",
        "--response",
        "shear_stress_pa",
    ]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("no column 'nope'"));
    let o = mrlab(&[
        "doe",
        "fit",
        "--input",
        "datasets/thesis/table_4_8_anova_shear.csv",
        "--factors",
        "sum_of_squares",
        "--response",
        "p",
    ]);
    assert_eq!(o.status.code(), Some(2), "non-numeric cell is bad input");
    assert!(String::from_utf8_lossy(&o.stderr).contains("expected a number in column 'p'"));
    let o = mrlab(&["optimize", "pso", "--objective", "thesis-nothing"]);
    assert_eq!(o.status.code(), Some(2));
}

#[test]
fn nsga2_from_the_cli_prints_the_zdt_front_and_its_hypervolume() {
    let o = mrlab_e2e::mrlab(&[
        "optimize",
        "nsga2",
        "--problem",
        "zdt3",
        "--evaluations",
        "25000",
        "--seed",
        "4",
        "--json",
    ]);
    assert_eq!(o.status.code(), Some(0), "{}", String::from_utf8_lossy(&o.stderr));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let (hv, exact) = (v["hypervolume_archive"].as_f64().unwrap(), v["hypervolume_exact"].as_f64().unwrap());
    // the exact value is the staircase of 200 001 points of the analytic front (1.3318 for
    // the reference (1.1, 1.1)); the run's offline Pareto set within 1 % of it
    assert!((exact - 1.33176).abs() < 1e-4, "{exact}");
    assert!((exact - hv) / exact < 0.01 && hv <= exact, "{hv} vs {exact}");
    // every point of the front lies on one of ZDT3's five arcs: f2 = 1 − √f1 − f1 sin(10π f1)
    for p in v["front"].as_array().unwrap() {
        let (f1, f2) = (p[0].as_f64().unwrap(), p[1].as_f64().unwrap());
        let on = 1.0 - f1.sqrt() - f1 * (10.0 * std::f64::consts::PI * f1).sin();
        assert!(f2 >= on - 1e-12 && f2 - on < 0.05, "({f1}, {f2}) vs the front's {on}");
    }
    let o = mrlab_e2e::mrlab(&["optimize", "nsga2", "--problem", "zdt9"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("[possible values: zdt1, zdt2, zdt3]"));
}
