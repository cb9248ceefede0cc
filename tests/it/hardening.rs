//! A CLI that never gives wrong numbers silently: blocked designs against statsmodels, coded
//! designs kept, sweeps that would do nothing refused, partial merges refused, ranges checked,
//! errors printed once, regressions on ingested Parquet with friction terms.

use mrlab_e2e::{TempDir, mrlab, repo_root};

fn ok(o: &std::process::Output) -> serde_json::Value {
    assert_eq!(o.status.code(), Some(0), "stderr: {}", String::from_utf8_lossy(&o.stderr));
    serde_json::from_slice(&o.stdout)
        .unwrap_or_else(|e| panic!("stdout is not JSON ({e}): {}", String::from_utf8_lossy(&o.stdout)))
}

fn fails(o: &std::process::Output, code: i32, needle: &str) -> String {
    let e = String::from_utf8_lossy(&o.stderr).into_owned();
    assert_eq!(o.status.code(), Some(code), "stderr: {e}");
    assert!(e.contains(needle), "expected '{needle}' in: {e}");
    e
}

#[test]
fn a_ccd_in_three_blocks_matches_statsmodels() {
    // tests/corpus/good/ccd_three_blocks.py prints these (statsmodels 0.15 OLS, treatment-coded
    // blocks): estimate and standard error of every coefficient, 6 residual df
    let want = mrlab_e2e::CCD_THREE_BLOCKS_STATSMODELS;
    let input = repo_root().join("tests/corpus/good/ccd_three_blocks.csv");
    let input = input.to_str().expect("path");
    // the design is already coded (axial points at ±1.414): the default coding keeps it
    let v = ok(&mrlab(&[
        "doe",
        "anova",
        "--input",
        input,
        "--factors",
        "x1,x2",
        "--response",
        "y",
        "--block",
        "block",
        "--json",
    ]));
    let coefs = v["coefficients"].as_array().expect("coefficients");
    assert_eq!(coefs.len(), want.len());
    for (name, est, se) in want {
        let c = coefs.iter().find(|c| c["name"] == name).unwrap_or_else(|| panic!("no coefficient {name}: {coefs:?}"));
        // both solve the same least-squares problem: agreement to 1e-8 relative
        assert!(
            (c["estimate"].as_f64().expect("estimate") - est).abs() <= 1e-8 * est.abs().max(1.0),
            "{name}: {}",
            c["estimate"]
        );
        assert!((c["std_error"].as_f64().expect("se") - se).abs() <= 1e-8 * se, "{name}: {}", c["std_error"]);
    }
    assert_eq!(v["coding"][0], serde_json::json!([0.0, 1.0]), "coded levels kept");
    let rows = v["anova"]["rows"].as_array().expect("anova");
    let resid = rows.iter().find(|r| r["source"] == "Residual").expect("residual row");
    assert_eq!(resid["df"].as_f64(), Some(6.0));
    let block = rows.iter().find(|r| r["source"] == "Block").expect("block row");
    assert_eq!(block["df"].as_f64(), Some(2.0));
    // the text table leaves cells that do not apply empty instead of printing NaN
    let o = mrlab(&["doe", "anova", "--input", input, "--factors", "x1,x2", "--response", "y", "--block", "block"]);
    let text = String::from_utf8_lossy(&o.stdout);
    assert_eq!(o.status.code(), Some(0));
    assert!(!text.contains("NaN"), "{text}");
    assert!(text.contains("already coded, kept"), "{text}");
}

#[test]
fn sweeps_that_would_do_nothing_and_partial_merges_are_refused() {
    let t = TempDir::new("mc-hardening");
    fails(
        &mrlab(&["simulate", "quarter-car", "--controller", "passive", "--realisations", "0", "--duration", "5"]),
        2,
        "--realisations must be at least 1",
    );
    let common = [
        "simulate",
        "quarter-car",
        "--controller",
        "passive,skyhook-on-off",
        "--class",
        "B",
        "--speed",
        "20",
        "--realisations",
        "2",
        "--duration",
        "5",
    ];
    let mut a: Vec<&str> = common.to_vec();
    a.extend(["--shard", "3/4"]);
    fails(&mrlab(&a), 2, "holds no jobs");
    let p1 = t.path().join("p1.json");
    let mut a: Vec<&str> = common.to_vec();
    a.extend(["--shard", "1/2", "--out", p1.to_str().expect("path"), "--json"]);
    ok(&mrlab(&a));
    fails(&mrlab(&["simulate", "merge", p1.to_str().expect("path")]), 2, "missing 2/2");
    let v = ok(&mrlab(&["simulate", "merge", p1.to_str().expect("path"), "--allow-partial", "--json"]));
    assert_eq!(v["complete"], false);
    let row = &v["summary"][0];
    assert!(
        row.get("rms_acc_m_s2").is_some() && row.get("rms_road_holding_m").is_some(),
        "metric names keep their units: {row}"
    );
    fails(&mrlab(&["road", "generate", "--class", "C", "--length", "-5"]), 2, "length");
}

#[test]
fn a_missing_file_is_reported_once() {
    let e = fails(&mrlab(&["comfort", "--input", "/nonexistent/seat.csv"]), 2, "/nonexistent/seat.csv");
    let os = "No such file or directory";
    assert_eq!(e.matches(os).count(), 1, "{e}");
}

#[test]
fn comfort_says_which_units_it_assumed() {
    let t = TempDir::new("comfort-units");
    let f = t.path().join("seat.csv");
    let mut s = String::from("time,az\n");
    for k in 0..2000 {
        s.push_str(&format!("{},{}\n", k as f64 / 1000.0, (k as f64 * 0.02).sin()));
    }
    std::fs::write(&f, s).expect("write");
    let o = mrlab(&["comfort", "--input", f.to_str().expect("path"), "--json"]);
    let v = ok(&o);
    assert_eq!(v["assumed_units"], serde_json::json!(["time: s", "az: m/s²"]));
    assert!(String::from_utf8_lossy(&o.stderr).contains("no unit in the header, assumed az: m/s²"));
}

#[test]
fn regress_reads_ingested_parquet_with_friction_terms() {
    // F = 40 sign(v) + 900 v + 5000 x exactly: the regression recovers the three coefficients
    let t = TempDir::new("regress-parquet");
    let csv = t.path().join("rig.csv");
    let mut s = String::from("time (s),displacement (mm),velocity (m/s),force (N)\n");
    for k in 0..200 {
        let tt = k as f64 * 0.005;
        let x = 0.01 * (std::f64::consts::TAU * tt).sin();
        let v = 0.01 * std::f64::consts::TAU * (std::f64::consts::TAU * tt).cos();
        let f = 40.0 * v.signum() + 900.0 * v + 5000.0 * x;
        s.push_str(&format!("{tt},{},{v},{f}\n", x * 1e3));
    }
    std::fs::write(&csv, s).expect("write");
    let out = t.path().join("ing");
    ok(&mrlab(&["ingest", csv.to_str().expect("path"), "--out", out.to_str().expect("path"), "--json"]));
    let pq = out.join("rig.parquet");
    let v = ok(&mrlab(&[
        "regress",
        "--input",
        pq.to_str().expect("path"),
        "--response",
        "force_N",
        "--terms",
        "sign(velocity_m_s) + velocity_m_s + displacement_m",
        "--no-intercept",
        "--json",
    ]));
    let c = v["coefficients"].as_array().expect("coefficients");
    let est = |n: &str| {
        c.iter().find(|x| x["name"] == n).unwrap_or_else(|| panic!("{n}: {c:?}"))["estimate"]
            .as_f64()
            .expect("estimate")
    };
    // exact data: agreement to rounding of the CSV's shortest round-trip decimals
    assert!((est("sign(velocity_m_s)") - 40.0).abs() < 1e-6);
    assert!((est("velocity_m_s") - 900.0).abs() < 1e-6);
    assert!((est("displacement_m") - 5000.0).abs() < 1e-4);
}

#[test]
fn every_genuine_flow_curve_export_ingests_and_fits() {
    let Some(file) = mrlab_e2e::shared_file(
        "rheocompass-exports/desdelgado__Steady_State_Viscosity_Curve-35C.csv",
        "flow_curve_exports_fit",
    ) else {
        return;
    };
    let t = TempDir::new("rc-fit");
    let out = t.path().join("ing");
    let dir = file.parent().expect("dir");
    let mut files: Vec<String> = std::fs::read_dir(dir)
        .expect("dir")
        .flatten()
        .map(|e| e.path())
        .filter(|p| !p.file_name().is_some_and(|n| n.to_string_lossy().starts_with("LICENSE") || n == "README.md"))
        .map(|p| p.to_string_lossy().into_owned())
        .collect();
    files.sort();
    assert_eq!(files.len(), 10, "8 RheoCompass and 2 RHEOPLUS/32 exports");
    let mut args: Vec<&str> = vec!["ingest"];
    args.extend(files.iter().map(String::as_str));
    args.extend(["--out", out.to_str().expect("path"), "--json"]);
    let v = ok(&mrlab(&args));
    let tests = v["tests"].as_array().expect("tests");
    let kinds = |k: &str| tests.iter().filter(|t| t["kind"] == k).count();
    assert_eq!(
        (kinds("flow_curve"), kinds("amplitude_sweep"), kinds("frequency_sweep"), kinds("relaxation")),
        (12, 14, 3, 9),
        "{:?}",
        tests.iter().map(|t| (&t["id"], &t["kind"])).collect::<Vec<_>>()
    );
    assert_eq!(v["warnings"].as_array().map(Vec::len), Some(1), "the empty interval");
    // every flow curve fits (Bingham: τ = τ_y + η γ̇); the 35 °C curve of a viscous fluid
    let f = ok(&mrlab(&["fit", "rheology", "--model", "bingham", "--input", &file.to_string_lossy(), "--json"]));
    let curves = f["curves"].as_array().expect("curves");
    assert_eq!(curves.len(), 12, "{f}");
    // physics as the reference: the plastic viscosity of an oil-based fluid falls as the
    // temperature rises (Andrade). Compared over the curves whose 25 points all fit (the others
    // lose low-rate points below the torque resolution, negative readings).
    let mut by_t: Vec<(f64, f64)> = curves
        .iter()
        .filter(|c| c["fits"][0]["gof"]["n"] == 25)
        .filter_map(|c| {
            Some((c["conditions"]["temperature_k"].as_f64()?, c["fits"][0]["params"][1]["value"].as_f64()?))
        })
        .collect();
    by_t.sort_by(|a, b| a.0.total_cmp(&b.0));
    assert!(by_t.len() >= 5, "{by_t:?}");
    assert!(by_t.windows(2).all(|w| w[1].1 < w[0].1), "viscosity falls with temperature: {by_t:?}");
}

/// Issue 23, section 3: paths and recursion. A `--where` nested 10 000 deep is bad input, not a
/// stack overflow; a lab folder with symbolic-link loops is walked once and the links are
/// listed; an output folder inside the input folder is refused; `merge` never overwrites one of
/// its own parts.
#[test]
fn deep_selections_link_loops_and_outputs_over_inputs_are_refused() {
    let t = TempDir::new("paths");
    let rig = repo_root().join("datasets/reconstructed/rig/thesis_10mm1Hz0x1A.csv");
    let deep = format!("{}current_a > 0{}", "(".repeat(10_000), ")".repeat(10_000));
    fails(
        &mrlab(&["rig", "analyze", "--input", rig.to_str().unwrap(), "--where", &deep]),
        2,
        "expected at most 4096 tokens",
    );
    let nots = format!("{}current_a > 0", "!".repeat(100_000));
    fails(
        &mrlab(&["rig", "analyze", "--input", rig.to_str().unwrap(), "--where", &nots]),
        2,
        "expected at most 4096 tokens",
    );
    let nested = format!("{}current_a > 0{}", "!(".repeat(40), ")".repeat(40));
    fails(
        &mrlab(&["rig", "analyze", "--input", rig.to_str().unwrap(), "--where", &nested]),
        2,
        "expected at most 64 nested",
    );
    // a folder with two link loops (the campaign's `ln -s . a/self; ln -s .. a/up`)
    let input = t.path().join("in");
    std::fs::create_dir_all(input.join("a")).unwrap();
    std::fs::copy(repo_root().join("datasets/reconstructed/cs_25pct_0p25mm.txt"), input.join("a/cs.txt")).unwrap();
    std::os::unix::fs::symlink(".", input.join("a/self")).unwrap();
    std::os::unix::fs::symlink("..", input.join("a/up")).unwrap();
    let out = t.path().join("out");
    let o = mrlab(&["lab", input.to_str().unwrap(), "--out", out.to_str().unwrap(), "--json"]);
    assert!(matches!(o.status.code(), Some(0 | 3)), "stderr: {}", String::from_utf8_lossy(&o.stderr));
    let r: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("results.json")).unwrap()).unwrap();
    assert_eq!(r["files"].as_array().unwrap().len(), 1, "the one export, read once: {}", r["files"]);
    let ignored: Vec<&str> = r["ignored"].as_array().unwrap().iter().filter_map(|v| v.as_str()).collect();
    assert!(ignored.contains(&"a/self") && ignored.contains(&"a/up"), "loop links listed: {ignored:?}");
    // the output inside the input: refused before anything is written
    let inner = input.join("out");
    fails(
        &mrlab(&["lab", input.to_str().unwrap(), "--out", inner.to_str().unwrap()]),
        2,
        "lies inside the input folder",
    );
    assert!(!inner.exists());
    // merge into one of its parts
    let rig2 = repo_root().join("datasets/reconstructed/rig/thesis_10mm1Hz0x2A.csv");
    let parts: Vec<String> =
        (1..=2).map(|i| t.path().join(format!("p{i}.json")).to_string_lossy().into_owned()).collect();
    for (i, p) in parts.iter().enumerate() {
        let shard = format!("{}/2", i + 1);
        ok(&mrlab(&[
            "fit",
            "damper",
            "--model",
            "bingham",
            "--input",
            rig.to_str().unwrap(),
            rig2.to_str().unwrap(),
            "--shard",
            &shard,
            "--out",
            p,
            "--json",
        ]));
    }
    let before = std::fs::read(&parts[0]).unwrap();
    fails(&mrlab(&["merge", &parts[0], &parts[1], "--out", &parts[0]]), 2, "is one of the parts being merged");
    assert_eq!(std::fs::read(&parts[0]).unwrap(), before, "the part is unchanged");
}

/// Issue 23, section 2: work too large for the machine is refused up front with its estimate
/// (each of these allocated tens of gigabytes or aborted), in well under a second.
#[test]
fn work_beyond_the_machine_is_refused_with_its_estimate() {
    // a swarm of 10¹¹ particles aborted on a 2.4 TB allocation, a negative velocity clamp panicked
    let pso = ["optimize", "pso", "--objective", "thesis-shear"];
    fails(&mrlab(&[&pso[..], &["--particles", "100000000000"]].concat()), 2, "particles: at most 1000000");
    fails(&mrlab(&[&pso[..], &["--velocity-clamp=-0.5"]].concat()), 2, "velocity clamp -0.5");
    fails(
        &mrlab(&[
            "optimize",
            "mopso",
            "--objective",
            "thesis-shear",
            "--objective",
            "thesis-force",
            "--iterations",
            "100000000000",
        ]),
        2,
        "objective evaluations",
    );
    fails(
        &mrlab(&["optimize", "nsga2", "--problem", "zdt1", "--evaluations", "100000000000000"]),
        2,
        "objective evaluations",
    );
    fails(
        &mrlab(&["optimize", "nsga2", "--problem", "zdt1", "--variables", "1000000000000"]),
        2,
        "--variables 1000000000000: ZDT problems need 2 to 1000000",
    );
    let t = TempDir::new("limits");
    let factors: Vec<String> = (0..30).map(|i| format!("x{i}:1:0:1")).collect();
    let out = t.path().join("d.csv");
    let start = std::time::Instant::now();
    fails(
        &mrlab(&["doe", "design", "--type", "full", "--factors", &factors.join(","), "--out", out.to_str().unwrap()]),
        2,
        "30 factors full factorial: 1.074e9 runs, limit 1e6",
    );
    fails(
        &mrlab(&[
            "doe",
            "design",
            "--type",
            "three-level",
            "--factors",
            &factors.join(","),
            "--out",
            out.to_str().unwrap(),
        ]),
        2,
        "2.059e14 runs",
    );
    assert!(!out.exists(), "nothing written");
    let sim = ["simulate", "quarter-car", "--controller", "passive", "--class", "B", "--speed", "20"];
    let with = |extra: &[&str]| {
        let mut a = sim.to_vec();
        a.extend_from_slice(extra);
        mrlab(&a)
    };
    fails(&with(&["--duration", "1e9"]), 2, "steps per run, limit 5e7");
    fails(&with(&["--duration", "5", "--dt", "1e-12"]), 2, "steps per run, limit 5e7");
    fails(&with(&["--realisations", "1000000000000", "--shard", "1/1000000", "--duration", "5"]), 2, "1.000e12 runs");
    // the limit is the user's to raise (a cluster node with the memory), and says what it costs
    fails(
        &with(&["--realisations", "20000000", "--duration", "5"]),
        2,
        "raise --max-runs on a machine with about 1.3 GB",
    );
    fails(
        &with(&["--realisations", "3", "--duration", "5", "--max-runs", "2"]),
        2,
        "3.000e0 runs (classes × speeds × realisations), limit 2e0",
    );
    fails(
        &mrlab(&[
            "simulate",
            "three-wheeler",
            "--controller",
            "passive",
            "--class",
            "B",
            "--speed",
            "1e12",
            "--duration",
            "5",
        ]),
        2,
        "expected speeds in (0, 200] m/s",
    );
    assert!(start.elapsed().as_secs_f64() < 20.0, "refused up front, not after the work: {:?}", start.elapsed());
}

/// Issue 23, section 4: NaN, infinite and impossible option values are refused at parsing,
/// naming the option (they flowed into outputs with exit 0).
#[test]
fn non_finite_and_impossible_option_values_are_refused_naming_the_option() {
    let t = TempDir::new("values");
    let rig = repo_root().join("datasets/reconstructed/rig/thesis_10mm1Hz0x1A.csv");
    let rig = rig.to_str().unwrap();
    let out = t.path().join("o");
    let out = out.to_str().unwrap();
    fails(
        &mrlab(&["fit", "damper", "--model", "bingham", "--input", rig, "--fix", "c0=NaN"]),
        2,
        "invalid value 'c0=NaN' for '--fix <NAME=VALUE>': expected a finite value",
    );
    fails(
        &mrlab(&["fit", "damper", "--model", "bingham", "--input", rig, "--fix", "c0=inf"]),
        2,
        "expected a finite value, found inf",
    );
    // command laws and ranges: unknown names and laws are refused naming the option
    let rig2 = repo_root().join("datasets/reconstructed/rig/thesis_10mm1Hz0x4A.csv");
    let rig2 = rig2.to_str().unwrap();
    let global = |extra: &[&str]| {
        let mut a = vec!["fit", "damper", "--model", "bingham", "--mode", "global", "--input", rig, rig2];
        a.extend_from_slice(extra);
        mrlab(&a)
    };
    fails(
        &global(&["--param-law", "c0=cubic"]),
        2,
        "invalid value 'c0=cubic' for '--param-law <NAME=LAW>': 'cubic' is not a law: expected constant, linear, \
            quadratic or exponential",
    );
    fails(&global(&["--param-law", "zeta=linear"]), 2, "no parameter 'zeta' for a command law");
    fails(&global(&["--param-law", "c0"]), 2, "expected NAME=LAW");
    fails(
        &mrlab(&["fit", "damper", "--model", "bingham", "--input", rig, "--param-law", "c0=linear"]),
        2,
        "--param-law needs --mode global",
    );
    // an unknown name is refused naming the option and listing the library's names
    let e = fails(&global(&["--ranges", "loose"]), 2, "invalid value 'loose' for '--ranges <RANGES>'");
    assert!(e.contains("[possible values: physical, wide]"), "{e}");
    fails(
        &mrlab(&["road", "generate", "--class", "C", "--length", "100", "--rho", "NaN", "--out", out]),
        2,
        "expected a finite number, found NaN",
    );
    fails(&mrlab(&["rig", "analyze", "--input", rig, "--smooth", "NaN"]), 2, "'--smooth");
    fails(
        &mrlab(&["ingest", rig, "--out", out, "--condition", "current_a=nan"]),
        2,
        "--condition 'current_a=nan': expected a finite number",
    );
    fails(&mrlab(&["ingest", rig, "--out", out, "--levels", "current=nan,0.5"]), 2, "levels 'current=nan,0.5'");
    fails(&mrlab(&["ingest", rig, "--out", out, "--channel", "CHANNEL1=force:N:0"]), 2, "a scale of 0");
    let design = repo_root().join("tests/corpus/good/ccd_three_blocks.csv");
    fails(
        &mrlab(&[
            "doe",
            "fit",
            "--input",
            design.to_str().unwrap(),
            "--factors",
            "x1,x2",
            "--response",
            "y",
            "--transform",
            "power:NaN",
        ]),
        2,
        "expected a finite number after ':'",
    );
    assert!(!std::path::Path::new(out).exists(), "nothing written");
}

/// Issue 23, section 3: one exit-code rule: a path the user gave that cannot be read as asked is
/// bad input (2) in ingest too (it returned 1 for these).
#[test]
fn ingest_paths_that_cannot_be_read_are_bad_input() {
    let t = TempDir::new("ingest-paths");
    let out = t.path().join("out");
    let out = out.to_str().unwrap();
    let o = mrlab(&["ingest", t.path().join("missing.csv").to_str().unwrap(), "--out", out]);
    assert_eq!(o.status.code(), Some(2), "missing file: {}", String::from_utf8_lossy(&o.stderr));
    let o = mrlab(&["ingest", t.path().to_str().unwrap(), "--out", out]);
    assert_eq!(o.status.code(), Some(2), "a folder given as a file: {}", String::from_utf8_lossy(&o.stderr));
    let lp = t.path().join("loop.csv");
    std::os::unix::fs::symlink(&lp, &lp).unwrap();
    let o = mrlab(&["ingest", lp.to_str().unwrap(), "--out", out]);
    assert_eq!(o.status.code(), Some(2), "a symlink loop: {}", String::from_utf8_lossy(&o.stderr));
    let file = t.path().join("file.txt");
    std::fs::write(&file, "x").unwrap();
    let rig = repo_root().join("datasets/reconstructed/rig/thesis_10mm1Hz0x1A.csv");
    fails(
        &mrlab(&["ingest", rig.to_str().unwrap(), "--out", file.to_str().unwrap()]),
        2,
        "is a file; expected a folder",
    );
}

#[test]
fn garbage_streams_fail_at_their_first_bad_byte() {
    let t = TempDir::new("garbage-streams");
    let out = t.path().join("out");
    let out = out.to_str().unwrap();
    // an endless stream of NULs: refused at line 1 column 1 after its first chunk, not after
    // reading gigabytes (the run would otherwise take the machine's memory)
    fails(
        &mrlab(&["ingest", "/dev/zero", "--out", out]),
        2,
        "/dev/zero:1:1: expected text (UTF-8 or UTF-16 with BOM), found a NUL byte",
    );
    // a sparse file (all NUL, no disk used): over the limit it is refused by its size, under it
    // at its first byte
    let big = t.path().join("sparse_big.csv");
    std::fs::File::create(&big).unwrap().set_len(2 << 30).unwrap();
    fails(&mrlab(&["ingest", big.to_str().unwrap(), "--out", out]), 2, "expected a text export of at most 1024 MiB");
    let small = t.path().join("sparse_small.csv");
    let f = std::fs::File::create(&small).unwrap();
    f.set_len(512 << 20).unwrap();
    drop(f);
    fails(&mrlab(&["ingest", small.to_str().unwrap(), "--out", out]), 2, "sparse_small.csv:1:1: expected text");
    // a NUL after valid text is located on its line
    let late = t.path().join("late_nul.csv");
    std::fs::write(&late, b"Shear Rate (1/s),Shear Stress (Pa)\n1.0,2.0\n3.0,\x004.0\n").unwrap();
    fails(&mrlab(&["ingest", late.to_str().unwrap(), "--out", out]), 2, "late_nul.csv:3:5: expected text");
    assert!(mrlab_e2e::files_under(std::path::Path::new(out)).is_empty());
}

#[test]
fn a_failed_write_leaves_no_temporary_and_stale_ones_are_cleaned() {
    let t = TempDir::new("temporaries");
    let factors = ["doe", "design", "--type", "full", "--factors", "A:-:1:2,B:-:1:2", "--out"];
    // an output written as a folder: refused before a temporary exists
    let dir_out = format!("{}/nodir/", t.path().display());
    let mut a = factors.to_vec();
    a.push(&dir_out);
    fails(&mrlab(&a), 2, "expected a file path, found a directory");
    let geometry = repo_root().join("datasets/params/ch6/model1.toml");
    let map_out = format!("{}/maps/", t.path().display());
    fails(
        &mrlab(&[
            "magnetics",
            "solve",
            "--geometry",
            geometry.to_str().unwrap(),
            "--current",
            "0.5",
            "--map",
            &map_out,
        ]),
        2,
        "expected a file path",
    );
    assert!(mrlab_e2e::files_under(t.path()).is_empty(), "{:?}", mrlab_e2e::files_under(t.path()));
    // a temporary left by a killed run (its pid no longer exists) is removed by the next run
    // into the same folder; a file of another name is left alone
    let stale = t.path().join(".design.csv.4294967295.tmp");
    let mine = t.path().join("notes.tmp");
    std::fs::write(&stale, "partial").unwrap();
    std::fs::write(&mine, "user's").unwrap();
    let dest = t.path().join("design.csv");
    let mut a = factors.to_vec();
    let d = dest.to_str().unwrap().to_owned();
    a.push(&d);
    let o = mrlab(&a);
    assert_eq!(o.status.code(), Some(0), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(dest.exists() && !stale.exists() && mine.exists());
}

#[test]
fn a_french_flow_curve_with_empty_oscillation_columns_and_invalid_points_is_a_flow_curve() {
    // generate.py: two intervals (300 -> 0.006 1/s and back), frequency and moduli columns
    // empty, accumulated strain in %, three points marked '(invalide)' with no values; the
    // stress is tau_y + eta_p * rate with tau_y = 1250 Pa, eta_p = 0.9 Pa s, printed to 6
    // significant digits
    let input = repo_root().join("tests/corpus/good/rheocompass_fr_flowcurve_utf16.txt");
    let t = TempDir::new("fr-flowcurve");
    let o = mrlab(&["ingest", input.to_str().unwrap(), "--out", t.path().to_str().unwrap(), "--json"]);
    let v = ok(&o);
    let tests = v["tests"].as_array().expect("tests");
    assert_eq!(tests.len(), 2, "{v}");
    for (x, rows) in tests.iter().zip([15, 15]) {
        assert_eq!(x["kind"], "flow_curve", "{x}");
        assert_eq!(x["n_rows"].as_u64(), Some(rows), "invalid points dropped: {x}");
        assert!(x["columns"].as_array().unwrap().iter().all(|c| c["name"] != "point_no" || c["unit"] != "text"), "{x}");
    }
    let warnings: Vec<&str> = v["warnings"].as_array().unwrap().iter().filter_map(|w| w.as_str()).collect();
    assert!(
        warnings.iter().any(|w| w.contains("1 point marked '(invalide)' by the instrument dropped")),
        "{warnings:?}"
    );
    assert!(warnings.iter().any(|w| w.contains("2 points marked '(invalide)'")), "{warnings:?}");
    let fit = ok(&mrlab(&[
        "fit",
        "rheology",
        "--model",
        "bingham",
        "--residuals",
        "absolute",
        "--input",
        input.to_str().unwrap(),
        "--json",
    ]));
    for c in fit["curves"].as_array().expect("curves") {
        let p = c["fits"][0]["params"].as_array().expect("params");
        // the printed values' rounding (6 digits of ~1300 Pa: 5e-3 Pa) bounds the error
        assert!((p[0]["value"].as_f64().unwrap() - 1250.0).abs() < 0.05, "{p:?}");
        assert!((p[1]["value"].as_f64().unwrap() - 0.9).abs() < 1e-3, "{p:?}");
    }
}

#[test]
fn fits_that_produce_nothing_and_inputs_of_another_kind_are_failures() {
    let input = repo_root().join("tests/corpus/good/flowcurve_semicolon_decimal_comma.csv");
    let i = input.to_str().unwrap();
    fails(
        &mrlab(&["fit", "rheology", "--input", i, "--rate-min", "100", "--rate-max", "1"]),
        2,
        "expected 0 <= rate-min < rate-max",
    );
    fails(
        &mrlab(&["fit", "rheology", "--input", i, "--rate-min", "1e6"]),
        2,
        "none of the 2 flow curves could be fitted",
    );
    let rig = repo_root().join("datasets/reconstructed/rig/thesis_10mm1Hz0x1A.csv");
    fails(&mrlab(&["fit", "rheology", "--input", rig.to_str().unwrap()]), 2, "found 1 DamperRig");
    // a test of another kind that holds stress and rate: named, with the way to fit it anyway
    let laos = repo_root().join("tests/corpus/good/rheocompass_fr_laos_utf16.txt");
    fails(
        &mrlab(&["fit", "rheology", "--input", laos.to_str().unwrap()]),
        2,
        "1 of them holds shear rate and shear stress (rheocompass_fr_laos_utf16 (AmplitudeSweep)): if they are flow \
            curves, fit them with --kind any",
    );
    let v = ok(&mrlab(&[
        "fit",
        "rheology",
        "--input",
        laos.to_str().unwrap(),
        "--kind",
        "any",
        "--model",
        "bingham",
        "--json",
    ]));
    assert_eq!(v["curves"].as_array().map(Vec::len), Some(1), "{v}");
}

#[test]
fn contradictory_or_impossible_ingest_settings_are_refused_naming_them() {
    let t = TempDir::new("ingest-settings");
    let out = t.path().join("out");
    let o = out.to_str().unwrap();
    let rig = repo_root().join("datasets/reconstructed/rig/thesis_10mm1Hz0x1A.csv");
    let r = rig.to_str().unwrap();
    fails(
        &mrlab(&["ingest", r, "--out", o, "--condition", "frequency_hz=-5"]),
        2,
        "--condition 'frequency_hz=-5': expected a positive number [Hz], found -5",
    );
    fails(
        &mrlab(&["ingest", r, "--out", o, "--condition", "current_a=0.1", "--condition", "current_a=0.2"]),
        2,
        "--condition current_a is given more than once",
    );
    fails(
        &mrlab(&["ingest", r, "--out", o, "--levels", "frequency=-1,0,1,2,3"]),
        2,
        "label 1 = -1 Hz: expected a positive number",
    );
    fails(
        &mrlab(&["ingest", r, "--out", o, "--channel", "CHANNEL1=force:N:1", "--channel", "CHANNEL1=force:kN:1"]),
        2,
        "--channel CHANNEL1 is given twice",
    );
    fails(&mrlab(&["ingest", r, r, "--out", o]), 2, "given twice (inputs 1 and 2)");
    assert!(mrlab_e2e::files_under(&out).is_empty());
    // a sidecar names itself in its errors
    let sc = t.path().join("bad.toml");
    std::fs::write(&sc, "[conditions]\nfrequency_hz = \"three\"\n").unwrap();
    fails(
        &mrlab(&["ingest", r, "--out", o, "--sidecar", sc.to_str().unwrap()]),
        2,
        "bad.toml: [conditions] frequency_hz: expected a positive number [Hz], found 'three'",
    );
    // a condition given for a CSV record applies to it; an unknown one is kept, with a warning
    let v =
        ok(&mrlab(&["ingest", r, "--out", o, "--condition", "current_a=0.4", "--condition", "colour=blue", "--json"]));
    assert_eq!(v["tests"][0]["conditions"]["current_a"].as_f64(), Some(0.4), "{v}");
    assert_eq!(v["tests"][0]["conditions"]["other"]["colour"], "blue", "{v}");
    let w = v["warnings"].to_string();
    assert!(w.contains("condition 'colour' is not one mrlab interprets"), "{w}");
    // a copy under another name is ingested, with a warning
    let copy = t.path().join("copy.csv");
    std::fs::copy(&rig, &copy).unwrap();
    let v = ok(&mrlab(&["ingest", r, copy.to_str().unwrap(), "--out", o, "--json"]));
    assert!(v["warnings"].to_string().contains("the same bytes as"), "{v}");
    // duplicate column names, a Sample Count that is not a count
    let dup = t.path().join("dup.csv");
    std::fs::write(&dup, "Shear Rate (1/s),Shear Stress (Pa),Shear Stress (Pa)\n1,2,3\n2,3,4\n").unwrap();
    fails(
        &mrlab(&["ingest", dup.to_str().unwrap(), "--out", o]),
        2,
        "dup.csv:1:3: expected a column name not used before (column 2 is already 'Shear Stress (Pa)'",
    );
    let daq = std::fs::read_to_string(repo_root().join("tests/corpus/bad/daq_truncated.txt")).unwrap();
    for bad in ["abc", "-5", "99999999999999999999999", "0"] {
        let f = t.path().join("count.txt");
        std::fs::write(&f, daq.replace("Sample Count:  10", &format!("Sample Count:  {bad}"))).unwrap();
        fails(
            &mrlab(&["ingest", f.to_str().unwrap(), "--out", o]),
            2,
            "count.txt:5:14: expected a 'Sample Count' of samples",
        );
    }
    // Herschel-Bulkley without its index
    fails(
        &mrlab(&[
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
            "--cycles",
            "1",
            "--steps",
            "16",
        ]),
        2,
        "needs --flow-index",
    );
    fails(&mrlab(&["rig", "analyze", "--input", r, "--smooth=-1"]), 2, "expected a number of at least 0");
    fails(
        &mrlab(&["road", "generate", "--class", "B", "--length", "100", "--rho=-1"]),
        2,
        "expected a number of at least 0",
    );
}

#[test]
fn a_ccd_in_actual_units_codes_as_rsm_and_letter_named_factors_keep_their_names() {
    // the coded three-block CCD of the statsmodels reference, written in actual units
    // (B = 12.4 + 1.2 x1, A = 150 + 25 x2): the default coding must find the cube and the
    // axial points at ±1.414 and give the coded estimates; the factors are called B and A,
    // so the terms carry those names rather than letters that would swap them
    let t = TempDir::new("ccd-actual");
    let src = std::fs::read_to_string(repo_root().join("tests/corpus/good/ccd_three_blocks.csv")).unwrap();
    let mut csv = String::from("run,block,B,A,y\n");
    for l in src.lines().skip(1) {
        let f: Vec<&str> = l.split(',').collect();
        let (x1, x2): (f64, f64) = (f[2].parse().unwrap(), f[3].parse().unwrap());
        csv.push_str(&format!("{},{},{},{},{}\n", f[0], f[1], 12.4 + 1.2 * x1, 150.0 + 25.0 * x2, f[4]));
    }
    let input = t.path().join("ccd_actual.csv");
    std::fs::write(&input, csv).unwrap();
    let o = mrlab(&[
        "doe",
        "anova",
        "--input",
        input.to_str().unwrap(),
        "--factors",
        "B,A",
        "--response",
        "y",
        "--block",
        "block",
        "--json",
    ]);
    let v = ok(&o);
    let names = [
        ("Intercept", "Intercept"),
        ("Block[2]", "Block[2]"),
        ("Block[3]", "Block[3]"),
        ("A", "B"),
        ("B", "A"),
        ("AB", "BA"),
        ("A²", "B²"),
        ("B²", "A²"),
    ];
    let coefs = v["coefficients"].as_array().expect("coefficients");
    for ((reference, ours), (_, est, se)) in names.iter().zip(mrlab_e2e::CCD_THREE_BLOCKS_STATSMODELS) {
        let c = coefs
            .iter()
            .find(|c| c["name"] == *ours)
            .unwrap_or_else(|| panic!("no term {ours} (statsmodels {reference}): {coefs:?}"));
        // the axial runs are printed as 12.4 ± 1.2·1.414: coding them back gives 1.414 to
        // 1e-12, so estimates agree with the coded fit to 1e-8 relative
        assert!(
            (c["estimate"].as_f64().unwrap() - est).abs() <= 1e-8 * est.abs().max(1.0),
            "{ours}: {}",
            c["estimate"]
        );
        assert!((c["std_error"].as_f64().unwrap() - se).abs() <= 1e-8 * se, "{ours}: {}", c["std_error"]);
    }
    let notes = v["coding_notes"].to_string();
    assert!(notes.contains("(B − 12.4) / 1.2 (central composite design"), "{notes}");
}

#[test]
fn messages_say_where_and_what_in_the_users_units() {
    let t = TempDir::new("messages");
    // JSON is not an instrument file
    let json = t.path().join("model.json");
    std::fs::write(&json, "{\"format\": 2, \"model\": \"spencer\"}\n").unwrap();
    fails(
        &mrlab(&["fit", "rheology", "--input", json.to_str().unwrap()]),
        2,
        "model.json:1:1: expected a rheometer export or a delimited table",
    );
    // lines ended by CR alone (Excel's "CSV (Macintosh)") are lines
    let cr = t.path().join("mac.csv");
    std::fs::write(&cr, "Shear Rate (1/s),Shear Stress (Pa)\r1,12\r2,14\r3,16\r4,18\r5,20\r").unwrap();
    let v = ok(&mrlab(&[
        "fit",
        "rheology",
        "--model",
        "bingham",
        "--residuals",
        "absolute",
        "--input",
        cr.to_str().unwrap(),
        "--json",
    ]));
    // tau = 10 + 2 rate exactly
    let p = &v["curves"][0]["fits"][0]["params"];
    assert!(
        (p[0]["value"].as_f64().unwrap() - 10.0).abs() < 1e-9 && (p[1]["value"].as_f64().unwrap() - 2.0).abs() < 1e-9,
        "{p}"
    );
    // a geometry error quotes the value as written, in the file's unit
    let src = std::fs::read_to_string(repo_root().join("datasets/params/ch7/piston.toml")).unwrap();
    let neg: String = src
        .lines()
        .map(|l| if l.starts_with("piston_diameter_mm") { "piston_diameter_mm = -30".to_owned() } else { l.to_owned() })
        .collect::<Vec<_>>()
        .join("\n");
    let g = t.path().join("neg.toml");
    std::fs::write(&g, neg).unwrap();
    fails(
        &mrlab(&["magnetics", "solve", "--geometry", g.to_str().unwrap(), "--current", "0.5"]),
        2,
        "field 'piston.piston_diameter_mm': expected a positive value, found -30 mm",
    );
    // a sidecar's level unit is checked when the sidecar is read, naming it
    let sc = t.path().join("levels.toml");
    std::fs::write(&sc, "[segments]\nby = \"current\"\nunit = \"furlong\"\nlabels = [0.0, 0.5]\n").unwrap();
    let rig = repo_root().join("datasets/reconstructed/rig/thesis_10mm1Hz0x1A.csv");
    fails(
        &mrlab(&[
            "ingest",
            rig.to_str().unwrap(),
            "--out",
            t.path().join("o").to_str().unwrap(),
            "--sidecar",
            sc.to_str().unwrap(),
        ]),
        2,
        "levels.toml: [segments] unit 'furlong'",
    );
    let sc = t.path().join("channels.toml");
    std::fs::write(&sc, "[channels.CHANNEL1]\nquantity = \"force\"\nunit = \"mm\"\nscale = 1\n").unwrap();
    fails(
        &mrlab(&[
            "ingest",
            rig.to_str().unwrap(),
            "--out",
            t.path().join("o").to_str().unwrap(),
            "--sidecar",
            sc.to_str().unwrap(),
        ]),
        2,
        "channels.toml [channels.CHANNEL1]': unit 'mm' is not a unit of force",
    );
}

#[test]
fn a_daq_record_without_scaling_says_how_to_scale_it() {
    let t = TempDir::new("unscaled");
    let daq = std::fs::read_to_string(repo_root().join("tests/corpus/bad/daq_truncated.txt"))
        .unwrap()
        .replace("Sample Count:  10", "Sample Count:  6");
    let rec = t.path().join("rig.txt");
    std::fs::write(&rec, daq).unwrap();
    let out = t.path().join("out");
    let v = ok(&mrlab(&["ingest", rec.to_str().unwrap(), "--out", out.to_str().unwrap(), "--json"]));
    let w = v["warnings"].to_string();
    assert!(
        w.contains("channels CHANNEL0, CHANNEL1 are unscaled")
            && w.contains("no force or displacement column")
            && w.contains("--channel CHANNEL0="),
        "{w}"
    );
    // scaled: no warning
    let v = ok(&mrlab(&[
        "ingest",
        rec.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--channel",
        "CHANNEL0=displacement:mm:10",
        "--channel",
        "CHANNEL1=force:N:980.665",
        "--json",
    ]));
    assert!(!v["warnings"].to_string().contains("unscaled"), "{v}");
}

#[test]
fn a_time_column_printed_with_too_few_digits_is_a_uniform_clock() {
    // 3004.8 Hz printed to 0.1 ms: steps of 0.3 and 0.4 ms, which the damper's record check
    // refuses as non-uniform sampling; ingest recognises the rounded clock and rebuilds it
    let t = TempDir::new("rounded-clock");
    let fs = 3004.8;
    let mut csv = String::from("time (s),displacement (mm),force (N)\n");
    for i in 0..9015 {
        let time = f64::from(i) / fs;
        let w = 2.0 * std::f64::consts::PI * 2.0;
        let (x, v) = (10.0 * (w * time).sin(), 10.0 * w * (w * time).cos());
        // a viscous damper of 2 N s/mm plus a friction of 50 N
        csv.push_str(&format!("{:.4},{x:.5},{:.4}\n", time, 2.0 * v + 50.0 * v.signum()));
    }
    let rec = t.path().join("rounded_10mm2Hz0x5A.csv");
    std::fs::write(&rec, csv).unwrap();
    let out = t.path().join("out");
    let v = ok(&mrlab(&["ingest", rec.to_str().unwrap(), "--out", out.to_str().unwrap(), "--json"]));
    let w = v["warnings"].to_string();
    assert!(w.contains("uniform clock of 3004.8") && w.contains("printed to 1.0e-4 s"), "{w}");
    // the record now analyses: 2 Hz found from the rebuilt clock, 3 s of 6 cycles
    let a = ok(&mrlab(&["rig", "analyze", "--input", rec.to_str().unwrap(), "--json"]));
    let cycles = a["analyses"][0]["cycles"].as_array().expect("cycles");
    // energy per cycle of F = c v + F0 sgn v under x = X sin ωt: π c ω X² + 4 F0 X
    // (c = 2000 N s/m, ω = 4π, X = 0.01 m, F0 = 50 N: 9.8957 J); the printed force's 4
    // decimals and the cycle quadrature bound the error well inside 0.5 %
    let want = std::f64::consts::PI * 2000.0 * 4.0 * std::f64::consts::PI * 1e-4 + 4.0 * 50.0 * 0.01;
    assert!(cycles.len() >= 3, "{a:.300}");
    for c in cycles {
        assert!((c["frequency_hz"].as_f64().unwrap() - 2.0).abs() < 1e-4, "{c}");
        assert!((c["energy_j"].as_f64().unwrap() / want - 1.0).abs() < 5e-3, "{c} vs {want}");
    }
    // a rate that the printed times contradict is refused with the row
    fails(
        &mrlab(&["ingest", rec.to_str().unwrap(), "--out", out.to_str().unwrap(), "--rate", "3000"]),
        2,
        "expected a time within half a step of the 3000 Hz clock",
    );
    let v =
        ok(&mrlab(&["ingest", rec.to_str().unwrap(), "--out", out.to_str().unwrap(), "--rate", "3004.8", "--json"]));
    assert!(v["warnings"].to_string().contains("the rate given"), "{v}");
}
