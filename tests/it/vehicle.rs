//! Vehicle commands end to end: road generation, comfort metrics, simulations with rerun
//! recordings read back by rerun's decoder, Monte Carlo shards, and the chapter 8 report.

use mrlab_e2e::{TempDir, mrlab};

fn json(o: &std::process::Output) -> serde_json::Value {
    assert_eq!(o.status.code(), Some(0), "stderr: {}", String::from_utf8_lossy(&o.stderr));
    serde_json::from_slice(&o.stdout)
        .unwrap_or_else(|e| panic!("stdout is not JSON ({e}): {}", String::from_utf8_lossy(&o.stdout)))
}

#[test]
fn road_generate_writes_a_profile_with_the_class_level() {
    let t = TempDir::new("road");
    let csv = t.path().join("road.csv");
    let v = json(&mrlab(&[
        "road",
        "generate",
        "--class",
        "C",
        "--length",
        "2000",
        "--seed",
        "4",
        "--tracks=0,1.5",
        "--out",
        csv.to_str().unwrap(),
        "--json",
    ]));
    let tracks = v["tracks"].as_array().unwrap();
    assert_eq!(tracks.len(), 2);
    for tr in tracks {
        // Welch estimate of a 2 km road: ±20 % of the class level, slope −2 ± 0.15
        let g = tr["gd_n0_estimated_m3"].as_f64().unwrap();
        assert!((g / 256e-6 - 1.0).abs() < 0.2, "{g}");
        assert!((tr["psd_slope"].as_f64().unwrap() + 2.0).abs() < 0.15);
    }
    let text = std::fs::read_to_string(&csv).unwrap();
    assert!(text.starts_with("distance (m),z_y+0 (m),z_y+1.5 (m)\n"), "{}", &text[..60]);
    assert_eq!(text.lines().count(), 40_002, "header + 2000 m / 5 cm + 1 rows");
    let o = mrlab(&["road", "generate", "--class", "Q", "--length", "10"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("[possible values: A, B, C, D, E, F, G, H]"));
}

#[test]
fn comfort_of_a_sine_matches_the_weighting_and_bad_files_name_the_line() {
    let t = TempDir::new("comfort");
    // a 4 Hz, 1 m/s² sine sampled at 1 kHz for 20 s: a_w = |Wk(4 Hz)| / √2 with |Wk(4)| = 0.967
    // (ISO 2631-1 Table 3); the filter's start-up transient over 20 s changes it by < 0.5 %
    let mut s = String::from("time (s),az (m/s²),ax (g)\n");
    for k in 0..20_000 {
        let tt = k as f64 / 1000.0;
        s.push_str(&format!("{tt},{},{}\n", (std::f64::consts::TAU * 4.0 * tt).sin(), 0.0));
    }
    let f = t.path().join("seat.csv");
    std::fs::write(&f, s).unwrap();
    let v = json(&mrlab(&["comfort", "--input", f.to_str().unwrap(), "--weighting", "wk", "--json"]));
    let aw = v["metrics"]["aw_rms"].as_f64().unwrap();
    assert!((aw / (0.967 / 2f64.sqrt()) - 1.0).abs() < 0.005, "{aw}");
    assert_eq!(v["column"], "az");
    assert!((v["sample_rate_hz"].as_f64().unwrap() - 1000.0).abs() < 1e-6);
    let bad = t.path().join("bad.csv");
    std::fs::write(&bad, "time (s),az (m/s²)\n0,1\n0.001,2\n0.002,x\n").unwrap();
    let o = mrlab(&["comfort", "--input", bad.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2));
    let e = String::from_utf8_lossy(&o.stderr);
    assert!(e.contains("bad.csv") && e.contains("line 4") && e.contains("column 2"), "{e}");
    let o = mrlab(&["comfort", "--input", f.to_str().unwrap(), "--column", "nope"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("no column 'nope'"));
}

#[test]
fn simulate_streams_a_recording_rerun_can_decode() {
    let t = TempDir::new("sim");
    let rrd = t.path().join("qc.rrd");
    let v = json(&mrlab(&[
        "simulate",
        "quarter-car",
        "--controller",
        "passive,fuzzy",
        "--class",
        "D",
        "--speed",
        "20",
        "--duration",
        "5",
        "--rrd",
        rrd.to_str().unwrap(),
        "--json",
    ]));
    assert_eq!(v["runs"].as_array().unwrap().len(), 2);
    let s = mrlab_trace::read_summary(&rrd).expect("rerun decodes the recording");
    assert!(s.has_blueprint && s.blueprint_first, "the blueprint comes first in the file");
    for c in ["passive", "fuzzy"] {
        for q in [
            "road/height",
            "body/acceleration",
            "wheel/displacement",
            "suspension/travel",
            "tyre/force",
            "damper/force",
            "damper/current",
            "damper/current_command",
        ] {
            let path = format!("quarter_car/D_20ms/{c}/{q}");
            assert_eq!(s.samples.get(&path), Some(&5001), "{path}: {:?}", s.samples.keys().collect::<Vec<_>>());
        }
    }
    // the three-wheeler records every wheel
    let rrd3 = t.path().join("tw.rrd");
    json(&mrlab(&[
        "simulate",
        "three-wheeler",
        "--controller",
        "fuzzy",
        "--class",
        "B",
        "--speed",
        "15",
        "--duration",
        "4",
        "--rrd",
        rrd3.to_str().unwrap(),
        "--json",
    ]));
    let s3 = mrlab_trace::read_summary(&rrd3).expect("decodes");
    for w in ["front", "rear_left", "rear_right"] {
        assert_eq!(s3.samples.get(&format!("three_wheeler/B_15ms/fuzzy/{w}/tyre/force")), Some(&4001));
    }
    assert_eq!(s3.samples.get("three_wheeler/B_15ms/fuzzy/body/pitch"), Some(&4001));
    // view without a viewer on PATH says how to install one (exit 1) and never hangs
    let o = std::process::Command::new(mrlab_e2e::mrlab_bin())
        .args(["view", rrd.to_str().unwrap()])
        .env("PATH", "/nonexistent")
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&o.stderr).contains("pip install rerun-sdk==0.36.3"));
    let o = mrlab(&["view", t.path().join("missing.rrd").to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2));
}

#[test]
fn sharded_sweep_merges_to_the_full_sweep() {
    let t = TempDir::new("shards");
    let common = [
        "simulate",
        "quarter-car",
        "--controller",
        "passive,skyhook-on-off",
        "--class",
        "B",
        "--speed",
        "15,25",
        "--realisations",
        "3",
        "--duration",
        "5",
        "--json",
    ];
    let full = t.path().join("full.json");
    let mut a: Vec<&str> = common.to_vec();
    a.extend(["--out", full.to_str().unwrap()]);
    json(&mrlab(&a));
    let mut parts = Vec::new();
    for i in 1..=3 {
        let p = t.path().join(format!("p{i}.json"));
        let shard = format!("{i}/3");
        let mut a: Vec<&str> = common.to_vec();
        a.extend(["--shard", &shard, "--out", p.to_str().unwrap()]);
        let v = json(&mrlab(&a));
        assert_eq!(v["complete"], false);
        parts.push(p);
    }
    let merged = t.path().join("merged.json");
    let mut a: Vec<&str> = vec!["simulate", "merge"];
    a.extend(parts.iter().map(|p| p.to_str().unwrap()));
    a.extend(["--out", merged.to_str().unwrap(), "--json"]);
    let v = json(&mrlab(&a));
    assert_eq!(v["complete"], true);
    let f: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&full).unwrap()).unwrap();
    let m: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&merged).unwrap()).unwrap();
    assert_eq!(f["records"], m["records"], "merged shards equal the unsharded sweep record for record");
    let o = mrlab(&["simulate", "merge", parts[0].to_str().unwrap(), parts[0].to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2));
}

#[test]
fn chapter_8_report_has_every_claim_and_the_recording() {
    let t = TempDir::new("ch8");
    let o = mrlab(&[
        "report",
        "ch8",
        "--out",
        t.path().to_str().unwrap(),
        "--work",
        t.path().join("w").to_str().unwrap(),
        "--json",
    ]);
    json(&o);
    let r: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(t.path().join("results/ch8.json")).unwrap()).unwrap();
    let rows = r["rows"].as_array().unwrap();
    for id in [
        "c8.acc_red_B",
        "c8.hold_red_B",
        "c8.acc_red_D",
        "c8.hold_red_D",
        "c8.resonance_red_B",
        "c8.resonance_red_D",
        "c8.resonance_freq",
        "c8.tw_bounce_acc_peak",
        "c8.tw_bounce_disp_peak",
    ] {
        let row = rows.iter().find(|x| x["id"] == id).unwrap_or_else(|| panic!("row {id}"));
        assert!(row["reproduced"].as_f64().is_some_and(f64::is_finite), "{id} has a number");
        assert!(!row["reason"].as_str().unwrap().is_empty());
    }
    // the quarter car's body mode lies below 2 Hz on average, but the 95 % interval over the
    // roads reaches above 2 Hz: the data cannot decide the published "< 2 Hz"
    let f = rows.iter().find(|x| x["id"] == "c8.resonance_freq").unwrap();
    let (lo, hi) = (f["interval"][0].as_f64().unwrap(), f["interval"][1].as_f64().unwrap());
    assert!(f["reproduced"].as_f64().unwrap() < 2.0 && lo < 2.0, "{f}");
    assert_eq!(f["verdict"], if hi > 2.0 { "inconclusive" } else { "reproduced" }, "{f}");
    let s = mrlab_trace::read_summary(&t.path().join("ch8.rrd")).expect("decodes");
    // 20 s at 1 kHz kept every 4th sample: 5001 per series
    assert_eq!(s.samples.get("quarter_car/B_25ms/fuzzy/body/acceleration"), Some(&5001));
    assert_eq!(s.samples.get("three_wheeler/D_25ms/passive/rear_left/tyre/force"), Some(&5001));
    assert!(
        s.has_blueprint && s.blueprint_first,
        "ch8.rrd opens on its tabs: the blueprint precedes the 1281 data chunks"
    );
    // what the viewer shows: the recording named, every tab named after its run, and no view
    // mixing units (acceleration beside displacement, current beside force)
    let l = mrlab_trace::read_layout(&t.path().join("ch8.rrd")).expect("blueprint decodes");
    assert_eq!(l.recording_name.as_deref(), Some("ch8"));
    assert!(l.tabs.len() >= 10, "{} tabs", l.tabs.len());
    let runs: std::collections::BTreeSet<String> =
        s.samples.keys().map(|p| p.split('/').take(3).collect::<Vec<_>>().join("/")).collect();
    for tab in &l.tabs {
        let name = tab.name.as_deref().expect("every tab is named (not \"Grid container\")");
        assert!(runs.contains(name), "tab {name} is one of the runs {runs:?}");
        for v in &tab.views {
            let title = v.name.as_deref().expect("view title");
            let unit = mrlab_trace::unit_of_label(title).expect("unit in the view title");
            for p in v.included() {
                assert!(p.starts_with(name), "{p} in tab {name}");
                assert_eq!(
                    l.series_labels.get(p).and_then(|x| mrlab_trace::unit_of_label(x)),
                    Some(unit),
                    "{title}: {p}"
                );
            }
        }
    }
    let html = std::fs::read_to_string(t.path().join("ch8.html")).unwrap();
    for fig in ["fig-8-2a", "fig-8-7a", "fig-8-8b", "fig-8-9", "fig-8-10", "fig-8-12a", "fig-8-13-bounce"] {
        assert!(html.contains(&format!("id=\"{fig}\"")), "figure {fig}");
    }
}

#[test]
fn a_fitted_damper_model_drives_the_quarter_car() {
    // a Dahl model fitted on one real test, saved, and run in the loop: the command spans the
    // model's training range, the damper dissipates, and a stronger setting damps the body
    // motion more than the off state (c_x and F_d grow with the current, the law being fitted
    // per test here: a single current, so passive-soft and passive-hard are the same damper)
    let Some(file) =
        mrlab_e2e::shared_file("quiroz-mr-damper/preprocessed/10mm1Hz0x5A.txt", "fitted_damper_in_the_loop")
    else {
        return;
    };
    let t = TempDir::new("fitted-loop");
    let model = t.path().join("dahl.json");
    json(&mrlab(&[
        "fit",
        "damper",
        "--model",
        "dahl",
        "--input",
        file.to_str().unwrap(),
        "--save",
        model.to_str().unwrap(),
        "--json",
    ]));
    let v = json(&mrlab(&[
        "simulate",
        "quarter-car",
        "--damper-model",
        model.to_str().unwrap(),
        "--controller",
        "passive-soft,passive-hard,skyhook-on-off",
        "--class",
        "C",
        "--speed",
        "20",
        "--duration",
        "6",
        "--json",
    ]));
    assert_eq!(v["damper"], "fitted");
    assert_eq!(v["damper_i_max"].as_f64(), Some(0.5), "a single 0.5 A test: the range is that current");
    let runs = v["runs"].as_array().expect("runs");
    let acc = |k: usize| runs[k]["metrics"]["rms_acc_m_s2"].as_f64().expect("rms");
    for k in 0..3 {
        assert!(acc(k).is_finite() && acc(k) > 0.0);
        assert!(runs[k]["metrics"]["damper_power_w"].as_f64().expect("power") > 0.0, "the fitted damper dissipates");
    }
    assert!((acc(0) - acc(1)).abs() <= 1e-12 * acc(0), "one current: soft and hard are the same damper");
    // bad model files: exit 2 with the file named
    let bad = t.path().join("bad.json");
    std::fs::write(&bad, "{\"format\": \"mrlab-damper-model\", \"format_version\": 1,").unwrap();
    let o = mrlab(&["simulate", "quarter-car", "--damper-model", bad.to_str().unwrap(), "--duration", "5"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("bad.json"), "{}", String::from_utf8_lossy(&o.stderr));
    let o = mrlab(&["simulate", "quarter-car", "--damper", "coulomb", "--duration", "5"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("[possible values: bingham, tanh-viscous, viscous]"));
}

#[test]
fn the_slurm_array_scripts_merge_to_the_single_machine_sweep() {
    // the array tasks run as plain processes with Slurm's variables set (ids from 0, as
    // `sbatch --array=0-2` gives them), then the merge script; the result must equal the
    // unsharded run record for record, bit for bit
    let t = TempDir::new("slurm");
    let common =
        ["--controller", "passive,fuzzy", "--class", "C", "--speed", "10,20", "--realisations", "2", "--duration", "4"];
    let full = t.path().join("full.json");
    let mut a: Vec<&str> = vec!["simulate", "quarter-car"];
    a.extend(common);
    a.extend(["--out", full.to_str().unwrap(), "--json"]);
    json(&mrlab(&a));
    let out = t.path().join("array");
    let o = std::process::Command::new("bash")
        .arg(mrlab_e2e::repo_root().join("scripts/slurm/local-array.sh"))
        .arg("3")
        .arg(&out)
        .args(common)
        .env("MRLAB", mrlab_e2e::mrlab_bin())
        .env("MIN", "0")
        .output()
        .unwrap();
    assert!(o.status.success(), "{}{}", String::from_utf8_lossy(&o.stdout), String::from_utf8_lossy(&o.stderr));
    for i in 1..=3 {
        assert!(out.join(format!("part-{i}-of-3.json")).is_file(), "shard {i}");
    }
    let f: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&full).unwrap()).unwrap();
    let m: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(out.join("sweep.json")).unwrap()).unwrap();
    assert_eq!(f["records"], m["records"]);
    assert_eq!(m["shards"], serde_json::json!([1, 2, 3]));
    // outside an array `--shard slurm` says what is missing
    let o = std::process::Command::new(mrlab_e2e::mrlab_bin())
        .args(["simulate", "quarter-car", "--realisations", "2", "--shard", "slurm"])
        .env_remove("SLURM_ARRAY_TASK_ID")
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2));
    assert!(
        String::from_utf8_lossy(&o.stderr).contains("SLURM_ARRAY_TASK_ID is not set"),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
}

#[test]
fn simulate_connect_streams_the_run_to_a_viewer_and_still_writes_the_file() {
    use std::io::Read as _;
    // a stand-in viewer: a TCP listener that records what the client sends. rerun's gRPC
    // client speaks HTTP/2, whose first bytes on a connection are the fixed client preface
    // "PRI * HTTP/2.0\r\n\r\nSM\r\n\r\n" (RFC 9113 §3.4): receiving it proves the run was
    // streamed to the URL, not only written to the file. The listener never answers, so the
    // run must also finish within its bounded flush.
    let listener = std::net::TcpListener::bind("127.0.0.1:0").unwrap();
    let port = listener.local_addr().unwrap().port();
    let got = std::thread::spawn(move || {
        let (mut s, _) = listener.accept().unwrap();
        s.set_read_timeout(Some(std::time::Duration::from_secs(20))).unwrap();
        let mut buf = vec![0u8; 24];
        let mut n = 0;
        while n < buf.len() {
            match s.read(&mut buf[n..]) {
                Ok(0) | Err(_) => break,
                Ok(k) => n += k,
            }
        }
        buf.truncate(n);
        buf
    });
    let t = TempDir::new("live");
    let rrd = t.path().join("live.rrd");
    let url = format!("rerun+http://127.0.0.1:{port}/proxy");
    let start = std::time::Instant::now();
    let v = json(&mrlab(&[
        "simulate",
        "quarter-car",
        "--controller",
        "passive",
        "--class",
        "C",
        "--speed",
        "20",
        "--duration",
        "4",
        "--rrd",
        rrd.to_str().unwrap(),
        "--connect",
        &url,
        "--json",
    ]));
    assert!(start.elapsed() < std::time::Duration::from_secs(60), "bounded flush");
    assert_eq!(v["runs"].as_array().unwrap().len(), 1);
    let preface = got.join().unwrap();
    assert_eq!(preface, b"PRI * HTTP/2.0\r\n\r\nSM\r\n\r\n", "HTTP/2 client preface on the viewer's port");
    let s = mrlab_trace::read_summary(&rrd).expect("the file is complete too");
    assert_eq!(s.samples.get("quarter_car/C_20ms/passive/body/acceleration"), Some(&4001));
    // a URL that is not a rerun proxy URL, or --connect without --rrd: exit 2, nothing written
    let bad = t.path().join("bad.rrd");
    let o = mrlab(&[
        "simulate",
        "quarter-car",
        "--controller",
        "passive",
        "--duration",
        "4",
        "--rrd",
        bad.to_str().unwrap(),
        "--connect",
        "ftp://example",
    ]);
    assert_eq!(o.status.code(), Some(2), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(
        String::from_utf8_lossy(&o.stderr).contains("not a rerun viewer URL"),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    assert!(!bad.exists());
    let o = mrlab(&["simulate", "quarter-car", "--controller", "passive", "--duration", "4", "--connect"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("give --rrd too"));
}

/// Runs scripts/slurm/local-array.sh (the array tasks as plain processes, ids from 0) for a
/// sweep kind and returns the merged file and its CSV.
fn local_array(t: &TempDir, name: &str, shards: usize, args: &[&str]) -> (serde_json::Value, String) {
    let out = t.path().join(name);
    let o = std::process::Command::new("bash")
        .arg(mrlab_e2e::repo_root().join("scripts/slurm/local-array.sh"))
        .arg(shards.to_string())
        .arg(&out)
        .args(args)
        .env("MRLAB", mrlab_e2e::mrlab_bin())
        .env("MIN", "0")
        .output()
        .unwrap();
    assert!(o.status.success(), "{}{}", String::from_utf8_lossy(&o.stdout), String::from_utf8_lossy(&o.stderr));
    for i in 1..=shards {
        assert!(out.join(format!("part-{i}-of-{shards}.json")).is_file(), "shard {i}");
    }
    let m = serde_json::from_str(&std::fs::read_to_string(out.join("sweep.json")).unwrap()).unwrap();
    (m, std::fs::read_to_string(out.join("sweep.csv")).unwrap())
}

#[test]
fn per_test_damper_fits_and_design_points_shard_on_a_job_array_and_merge_bit_identical() {
    let t = TempDir::new("shards");
    let root = mrlab_e2e::repo_root();
    // the per-test fits of two models on the shipped (reconstructed) chapter-5 rig records:
    // 2 models x 12 tests = 24 units over 5 array tasks
    let rig = root.join("datasets/reconstructed/rig");
    let fit = ["--model", "bingham,tanh", "--input", rig.to_str().unwrap()];
    let full = t.path().join("fits.json");
    let mut a = vec!["fit", "damper"];
    a.extend(fit);
    a.extend(["--out", full.to_str().unwrap()]);
    let o = mrlab(&a);
    assert_eq!(o.status.code(), Some(0), "{}", String::from_utf8_lossy(&o.stderr));
    let mut args = vec!["fit-damper"];
    args.extend(fit);
    let (m, csv) = local_array(&t, "fits", 5, &args);
    let f: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&full).unwrap()).unwrap();
    assert_eq!(m["kind"], "fit-damper-per-test");
    assert_eq!(m["records"].as_array().unwrap().len(), 24);
    assert_eq!(f["records"], m["records"], "merged shards = one machine, record for record");
    assert_eq!(m["shards"], serde_json::json!([1, 2, 3, 4, 5]));
    assert!(csv.starts_with("unit,model,test,nrmse,"), "{}", &csv[..80]);
    assert_eq!(csv.lines().count(), 25);
    // a design-point sweep of the magnetostatic solver: 4 runs on the chapter-7 piston over 3 tasks
    let design = t.path().join("design.csv");
    std::fs::write(&design, "run,gap_mm,turns,current_a\nA,1.0,300,0.2\nB,0.8,300,0.4\nC,1.2,250,0.4\nD,1.0,350,0.1\n")
        .unwrap();
    let mag = ["--geometry", "thesis-ch7", "--design", design.to_str().unwrap(), "--mesh-max-mm", "0.4"];
    let full = t.path().join("field.json");
    let full_csv = t.path().join("field.csv");
    let mut a = vec!["magnetics", "sweep"];
    a.extend(mag);
    a.extend(["--out", full.to_str().unwrap(), "--csv", full_csv.to_str().unwrap()]);
    let o = mrlab(&a);
    assert_eq!(o.status.code(), Some(0), "{}", String::from_utf8_lossy(&o.stderr));
    let mut args = vec!["magnetics-sweep"];
    args.extend(mag);
    let (m, csv) = local_array(&t, "field", 3, &args);
    let f: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&full).unwrap()).unwrap();
    assert_eq!(f["records"], m["records"]);
    assert_eq!(csv, std::fs::read_to_string(&full_csv).unwrap(), "the CSV tables are byte-identical");
    // the field grows with ampere-turns at a fixed gap (run D: 35 A-turns < A: 60 < B, C)
    let b: Vec<f64> =
        m["records"].as_array().unwrap().iter().map(|r| r["row"]["gap_b_poles_t"].as_f64().unwrap()).collect();
    assert!(b[3] < b[0] && b[0] < b[1], "{b:?}");
    // parts of different sweeps never merge; a missing shard is an error
    let other = t.path().join("other.json");
    let o = mrlab(&[
        "magnetics",
        "sweep",
        "--geometry",
        "thesis-ch7",
        "--design",
        design.to_str().unwrap(),
        "--shard",
        "2/3",
        "--out",
        other.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(0));
    let p1 = t.path().join("field/part-1-of-3.json");
    let o = mrlab(&[
        "merge",
        p1.to_str().unwrap(),
        other.to_str().unwrap(),
        "--out",
        t.path().join("x.json").to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("different sweeps"), "{}", String::from_utf8_lossy(&o.stderr));
    let o = mrlab(&["merge", p1.to_str().unwrap(), "--out", t.path().join("x.json").to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("missing"));
    assert!(!t.path().join("x.json").exists(), "nothing written on error");
    // a missing part or design, a file that is no shard, a bad design cell: exit 2 with the file named
    let missing = t.path().join("nope.json");
    let o = mrlab(&["merge", missing.to_str().unwrap(), "--out", t.path().join("x.json").to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("nope.json"));
    let o = mrlab(&["merge", design.to_str().unwrap(), "--out", t.path().join("x.json").to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2), "a CSV is no shard file");
    let o = mrlab(&[
        "magnetics",
        "sweep",
        "--geometry",
        "thesis-ch7",
        "--design",
        missing.to_str().unwrap(),
        "--out",
        t.path().join("x.json").to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(2));
    let bad = t.path().join("bad.csv");
    std::fs::write(&bad, "gap_mm,current_a\n1.0,abc\n").unwrap();
    let o = mrlab(&[
        "magnetics",
        "sweep",
        "--geometry",
        "thesis-ch7",
        "--design",
        bad.to_str().unwrap(),
        "--out",
        t.path().join("x.json").to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(2));
    assert!(
        String::from_utf8_lossy(&o.stderr).contains("bad.csv:2:2: current_a"),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    assert!(!t.path().join("x.json").exists());
}
