//! `mrlab rig analyze`, `mrlab fit damper`, `mrlab damper predict` and `mrlab synth rig` through
//! the binary: real records, saved models, and the bad-record corpus.

use mrlab_e2e::{TempDir, files_under, mrlab, repo_root, shared_file};

fn ok(o: &std::process::Output) -> serde_json::Value {
    assert_eq!(o.status.code(), Some(0), "stderr: {}", String::from_utf8_lossy(&o.stderr));
    serde_json::from_slice(&o.stdout)
        .unwrap_or_else(|e| panic!("JSON on stdout: {e}: {}", String::from_utf8_lossy(&o.stdout)))
}

#[test]
fn rig_analyze_selects_by_condition_and_writes_condition_tables() {
    let Some(dir) = shared_file("quiroz-mr-damper/preprocessed", "rig_analyze") else { return };
    let t = TempDir::new("rig-analyze");
    let out = t.path().join("out");
    let v = ok(&mrlab(&[
        "rig",
        "analyze",
        "--input",
        dir.to_str().unwrap(),
        "--where",
        "amplitude_mm == 10 && current_a >= 0.5",
        "--out",
        out.to_str().unwrap(),
        "--json",
    ]));
    let analyses = v["analyses"].as_array().expect("analyses");
    assert_eq!(analyses.len(), 3, "10 mm tests at 0.5, 0.75 and 1 A");
    for f in ["cycles.parquet", "tests.parquet", "analysis.json"] {
        assert!(out.join(f).exists(), "{f} written");
    }
    // the per-test table: one row per test, the metrics of the cycles it aggregates
    let tests = mrlab_ingest::read_test(&out.join("tests.parquet")).expect("tests.parquet").test;
    assert_eq!(tests.n_rows(), 3);
    let cycles = mrlab_ingest::read_test(&out.join("cycles.parquet")).expect("cycles.parquet").test;
    let n: f64 = tests.columns.iter().find(|c| c.name == "n").expect("n").values.iter().sum();
    assert_eq!(n as usize, cycles.n_rows(), "every kept cycle is in one test's mean");
    let unit = tests.columns.iter().find(|c| c.name == "energy_j_mean").expect("energy").unit.clone();
    assert_eq!(unit, "J");
    // no 0 A test selected: no off-state partner, no dynamic range
    assert!(tests.columns.iter().find(|c| c.name == "dynamic_range").expect("D").values.iter().all(|v| v.is_nan()));
    // with the 0 A test in the selection, D(0 A) = 1 exactly
    let v =
        ok(&mrlab(&["rig", "analyze", "--input", dir.to_str().unwrap(), "--where", "amplitude_mm == 10", "--json"]));
    let rows = v["by_test"].as_array().expect("by_test");
    let off = rows.iter().find(|r| r["test"] == "10mm1Hz0A").expect("0 A row");
    assert_eq!(off["dynamic_range"].as_f64(), Some(1.0));
    let full = rows.iter().find(|r| r["test"] == "10mm1Hz1A").expect("1 A row");
    assert!(full["dynamic_range"].as_f64().expect("D") > 5.0);
}

#[test]
fn a_saved_model_predicts_what_it_was_fitted_to() {
    let Some(file) = shared_file("quiroz-mr-damper/preprocessed/5mm3Hz0x5A.txt", "saved_model") else { return };
    let t = TempDir::new("fit-save");
    let model = t.path().join("bw.json");
    let fit = ok(&mrlab(&[
        "fit",
        "damper",
        "--model",
        "bouc-wen",
        "--input",
        file.to_str().unwrap(),
        "--save",
        model.to_str().unwrap(),
        "--json",
    ]));
    let nrmse = fit[0]["fits"][0]["per_record"][0][1]["nrmse"].as_f64().expect("nrmse");
    assert!(nrmse < 0.1, "Bouc-Wen on 5 mm / 3 Hz: {nrmse}");
    let saved: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&model).expect("model file")).expect("json");
    assert_eq!(saved["format"], "mrlab-damper-model");
    assert_eq!(saved["training"][0]["id"], "5mm3Hz0x5A");
    assert_eq!(
        saved["training"][0]["sha256"].as_str().map(str::len),
        Some(64),
        "training data id is the file's sha256"
    );
    let pred = ok(&mrlab(&[
        "damper",
        "predict",
        "--model",
        model.to_str().unwrap(),
        "--input",
        file.to_str().unwrap(),
        "--json",
    ]));
    let again = pred["predictions"][0]["metrics"]["nrmse"].as_f64().expect("nrmse");
    assert!((again - nrmse).abs() <= 1e-12 * nrmse, "{again} vs {nrmse}");
    // --out writes the force per sample: recomputing NRMSE = RMSE / max |F| over the rows it
    // marks scored gives the printed value (the CSV holds shortest round-trip decimals)
    let csv = t.path().join("pred.csv");
    ok(&mrlab(&[
        "damper",
        "predict",
        "--model",
        model.to_str().unwrap(),
        "--input",
        file.to_str().unwrap(),
        "--out",
        csv.to_str().unwrap(),
        "--json",
    ]));
    let text = std::fs::read_to_string(&csv).unwrap();
    let mut lines = text.lines();
    assert_eq!(
        lines.next(),
        Some("test,sample,time_s,displacement_m,velocity_m_s,command,force_measured_n,force_predicted_n,scored")
    );
    let (mut sse, mut n, mut peak, mut rows) = (0.0, 0usize, 0.0f64, 0usize);
    for l in lines {
        let c: Vec<&str> = l.split(',').collect();
        rows += 1;
        if c[8] == "1" {
            let (fm, fp): (f64, f64) = (c[6].parse().unwrap(), c[7].parse().unwrap());
            sse += (fm - fp).powi(2);
            n += 1;
            peak = peak.max(fm.abs());
        }
    }
    assert!(n > 100 && rows > n, "{n} scored of {rows} written (the warm-up precedes the scored cycles)");
    let recomputed = (sse / n as f64).sqrt() / peak;
    assert!((recomputed - again).abs() <= 1e-9 * again, "{recomputed} vs {again}");
    let bad_out = t.path().join("pred.parquet");
    let o = mrlab(&[
        "damper",
        "predict",
        "--model",
        model.to_str().unwrap(),
        "--input",
        file.to_str().unwrap(),
        "--out",
        bad_out.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(2));
    assert!(!bad_out.exists());
    // another current: predicted, and flagged as outside the training range
    let other = file.with_file_name("5mm3Hz1A.txt");
    let pred = ok(&mrlab(&[
        "damper",
        "predict",
        "--model",
        model.to_str().unwrap(),
        "--input",
        other.to_str().unwrap(),
        "--json",
    ]));
    assert!(pred["predictions"][0]["warnings"][0].as_str().unwrap_or("").contains("outside the training range"));
}

#[derive(serde::Deserialize)]
struct Cases {
    case: Vec<Case>,
}

#[derive(serde::Deserialize)]
struct Case {
    file: String,
    column: String,
    message: String,
}

#[test]
fn bad_rig_records_fail_with_file_column_and_nothing_written() {
    let dir = repo_root().join("tests/corpus/bad_rig");
    let cases: Cases =
        toml::from_str(&std::fs::read_to_string(dir.join("expected.toml")).expect("expected.toml")).expect("toml");
    assert_eq!(cases.case.len(), 5);
    let mut failures = Vec::new();
    for c in &cases.case {
        let rel = format!("tests/corpus/bad_rig/{}", c.file);
        let t = TempDir::new(&format!("badrig-{}", c.file.replace('.', "_")));
        let out = t.path().join("analysis");
        let model = t.path().join("m.json");
        for args in [
            vec!["rig", "analyze", "--input", &rel, "--out", out.to_str().unwrap()],
            vec!["fit", "damper", "--model", "bingham", "--input", &rel, "--save", model.to_str().unwrap()],
        ] {
            let o = mrlab(&args);
            let err = String::from_utf8_lossy(&o.stderr);
            let want = format!("column '{}'", c.column);
            if o.status.code() != Some(2)
                || !err.contains(&c.file)
                || !err.contains(&want)
                || !err.contains(&c.message)
                || !files_under(t.path()).is_empty()
            {
                failures.push(format!(
                    "{} ({}): exit {:?}, stderr: {err}, outputs {:?}",
                    c.file,
                    args[0],
                    o.status.code(),
                    files_under(t.path())
                ));
            }
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

#[test]
fn synth_rig_regenerates_the_shipped_records_byte_for_byte() {
    let t = TempDir::new("synth-rig");
    let o = mrlab(&["synth", "rig", "--out", t.path().to_str().unwrap(), "--json"]);
    let v = ok(&o);
    let files = v["files"].as_array().expect("files");
    assert_eq!(files.len(), 12);
    for f in files {
        let p = std::path::PathBuf::from(f.as_str().expect("path"));
        let name = p.file_name().expect("name");
        let shipped = repo_root().join("datasets/reconstructed/rig").join(name);
        assert_eq!(
            std::fs::read(&p).expect("new"),
            std::fs::read(&shipped).unwrap_or_default(),
            "{} differs from the shipped file",
            name.to_string_lossy()
        );
    }
}

#[test]
fn where_expressions_with_errors_are_usage_errors() {
    let o = mrlab(&["rig", "analyze", "--input", "datasets/reconstructed/rig", "--where", "curent_a > 1"]);
    assert_eq!(o.status.code(), Some(2));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("unknown field 'curent_a'") && err.contains("current_a"), "{err}");
    let o = mrlab(&["rig", "analyze", "--input", "datasets/reconstructed/rig", "--where", "current_a > 9"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("no damper-rig test matches"));
}

/// Issue 22's raw-record test: a global model trained without the 5 mm / 3 Hz tests predicts
/// the raw DAQ record of those tests (its own channel scaling, a displacement mean of about
/// −30 mm, a force offset of 33-50 N) as it predicts the authors' preprocessed files of the same
/// tests, with the commands a user would type (no flag naming a filter or a sidecar).
///
/// - The dataset catalog names a sidecar for each of the two datasets: the raw export's channel
///   scaling (datasets/rig/ME5mm3Hz.toml), and for the authors' files the moving average their
///   1.6 % amplitude attenuation at 3 Hz implies (34 samples, chapter 5's raw-DAQ section) and
///   their velocity column read as what it is (a one-sided difference, half a sample late, so the
///   velocity is derived as for the raw record). The model records the filter, and `damper
///   predict` applies it to the raw record.
/// - mrlab's preprocessing (offsets removed, the rig analysis's smoothing) brings the raw levels
///   onto the training records' footing: far better than the record as read.
/// - The raw levels then predict as the authors' files do, level by level, within the issue's
///   0.005 in NRMSE, for Spencer and tanh alike, and as an independent moving average written
///   here does; without the catalog's declarations (`--catalog none`) the two differ by more
///   than 0.02 (0.048 measured for tanh).
#[test]
fn a_raw_daq_record_predicts_like_the_authors_preprocessed_files() {
    let Some(pre) = shared_file("quiroz-mr-damper/preprocessed", "raw_record_prediction") else { return };
    let Some(raw) = shared_file("quiroz-mr-damper/raw/ME5mm3Hz.txt", "raw_record_prediction") else { return };
    let t = TempDir::new("raw-vs-pre");
    let model = t.path().join("spencer.json");
    let (pre_s, model_s) = (pre.to_str().unwrap(), model.to_str().unwrap());
    let train = "!(amplitude_mm == 5 && frequency_hz == 3)";
    let held_out = "amplitude_mm == 5 && frequency_hz == 3";
    let ma34 = "moving-average:34ms";
    let fit = |model: &str, out: &std::path::Path, extra: &[&str]| {
        let out = out.to_str().unwrap();
        let mut args = vec!["fit", "damper", "--model", model, "--mode", "global", "--input", pre_s, "--where", train];
        args.extend_from_slice(extra);
        args.extend_from_slice(&["--save", out, "--json"]);
        ok(&mrlab(&args))
    };
    fit("spencer", &model, &[]);
    let saved: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&model).unwrap()).unwrap();
    assert_eq!(saved["preprocessing"], "rig", "the model records its training records' preprocessing");
    assert_eq!(
        saved["low_pass"],
        serde_json::json!({"kind": "moving_average", "window_s": 0.034}),
        "and the filter the catalog's sidecar declares for them"
    );
    assert_eq!(saved["training"].as_array().unwrap().len(), 25);
    let levels = t.path().join("raw");
    let ingested = ok(&mrlab(&["ingest", raw.to_str().unwrap(), "--out", levels.to_str().unwrap(), "--json"]));
    let said = ingested["sidecars"].to_string();
    assert!(said.contains("ME5mm3Hz.toml") && said.contains("real.quiroz.raw_me5mm3hz"), "{said}");
    let by_current = |v: &serde_json::Value| -> Vec<(f64, f64, String)> {
        let mut rows: Vec<(f64, f64, String)> = v["predictions"]
            .as_array()
            .unwrap()
            .iter()
            .map(|p| {
                (
                    p["command"][0].as_f64().unwrap(),
                    p["metrics"]["nrmse"].as_f64().unwrap(),
                    p["preprocessing"].as_str().unwrap().to_owned(),
                )
            })
            .collect();
        rows.sort_by(|a, b| a.0.total_cmp(&b.0));
        rows
    };
    let predict_with = |m: &str, input: &str, extra: &[&str]| {
        let mut args = vec!["damper", "predict", "--model", m, "--input", input, "--json"];
        args.extend_from_slice(extra);
        by_current(&ok(&mrlab(&args)))
    };
    let r = predict_with(model_s, levels.to_str().unwrap(), &[]);
    assert_eq!(r.len(), 5);
    for (i, _, prep) in &r {
        assert!(
            prep.contains("displacement offset -") && prep.contains("mean force") && prep.contains("smoothed"),
            "{i} A: {prep}"
        );
        assert!(prep.contains("low-passed by mrlab (moving-average:34ms: 34 samples"), "{i} A: {prep}");
    }
    // the same records as read, by a model trained as read
    let asread = t.path().join("asread.json");
    fit("spencer", &asread, &["--preprocess", "none"]);
    let n = predict_with(asread.to_str().unwrap(), levels.to_str().unwrap(), &[]);
    let worst = |v: &[(f64, f64, String)]| v.iter().map(|x| x.1).fold(0.0f64, f64::max);
    assert!(worst(&n) > worst(&r) + 0.05, "as read: worst {} against {} preprocessed", worst(&n), worst(&r));
    // the authors' moving average on the raw levels, written independently here, as CSV
    // (time, displacement, force, current): declared as filtered, it is not filtered again
    let w = 34usize;
    let ma_dir = t.path().join("ma");
    std::fs::create_dir_all(&ma_dir).unwrap();
    for e in
        std::fs::read_dir(&levels).unwrap().flatten().filter(|e| e.path().extension().is_some_and(|x| x == "parquet"))
    {
        let st = mrlab_ingest::read_test(&e.path()).unwrap();
        let col = |q| st.test.column(q).unwrap().values.clone();
        let (tt, x, f) = (
            col(mrlab_ingest::Quantity::Time),
            col(mrlab_ingest::Quantity::Displacement),
            col(mrlab_ingest::Quantity::Force),
        );
        let ma =
            |v: &[f64]| -> Vec<f64> { (0..v.len() - w).map(|k| v[k..k + w].iter().sum::<f64>() / w as f64).collect() };
        let (xm, fm) = (ma(&x), ma(&f));
        let mut s = String::from("time (s),displacement (mm),force (N),current (A)\n");
        for k in 0..xm.len() {
            s.push_str(&format!(
                "{},{},{},{}\n",
                tt[w / 2 + k],
                xm[k] * 1e3,
                fm[k],
                st.test.conditions.current_a.unwrap()
            ));
        }
        std::fs::write(ma_dir.join(format!("{}.csv", st.test.id)), s).unwrap();
    }
    let tanh = t.path().join("tanh.json");
    fit("tanh", &tanh, &[]);
    for m_path in [model_s, tanh.to_str().unwrap()] {
        let raw_levels = predict_with(m_path, levels.to_str().unwrap(), &[]);
        let p = predict_with(m_path, pre_s, &["--where", held_out]);
        let m = predict_with(m_path, ma_dir.to_str().unwrap(), &["--source-filter", ma34]);
        assert_eq!((raw_levels.len(), p.len(), m.len()), (5, 5, 5));
        for (((ir, nr, _), (ip, np, _)), (im, nm, _)) in raw_levels.iter().zip(&p).zip(&m) {
            assert_eq!((ir, ir), (ip, im));
            assert!(
                (nr - np).abs() <= 0.005,
                "{m_path}, {ir} A: the raw record {nr}, the authors' file {np} (tolerance 0.005)"
            );
            // the same filter written independently here (it trims one sample more): the
            // windows scored differ by a sample, so the NRMSE by a few 1e-4
            assert!((nr - nm).abs() <= 0.002, "{m_path}, {ir} A: mrlab's moving average {nr}, this test's {nm}");
        }
    }
    // trained together, the raw levels (no filter) are low-passed with the filter the authors'
    // files carry, and the fit says so (it was an error: records with different filters)
    let both = t.path().join("tanh-both.json");
    let o = mrlab(&[
        "fit",
        "damper",
        "--model",
        "tanh",
        "--mode",
        "global",
        "--input",
        pre_s,
        levels.to_str().unwrap(),
        "--save",
        both.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(0), "{}", String::from_utf8_lossy(&o.stderr));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("5 of the records carry no filter and were low-passed by mrlab with moving-average:34ms")
            && err.contains("ME5mm3Hz.current1"),
        "{err}"
    );
    let saved: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&both).unwrap()).unwrap();
    assert_eq!(saved["training"].as_array().unwrap().len(), 35);
    assert_eq!(saved["low_pass"], serde_json::json!({"kind": "moving_average", "window_s": 0.034}));
    // the catalog's declarations are what close the gap: without them the model carries no
    // filter and learns the authors' lagging velocity column
    let bare = t.path().join("tanh-bare.json");
    fit("tanh", &bare, &["--catalog", "none"]);
    let bare_s = bare.to_str().unwrap();
    let saved: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&bare).unwrap()).unwrap();
    assert!(saved["low_pass"].is_null(), "{}", saved["low_pass"]);
    let raw_levels = predict_with(bare_s, levels.to_str().unwrap(), &["--catalog", "none"]);
    let p = predict_with(bare_s, pre_s, &["--where", held_out, "--catalog", "none"]);
    let gap = raw_levels.iter().zip(&p).map(|(u, q)| (u.1 - q.1).abs()).fold(0.0f64, f64::max);
    assert!(gap > 0.02, "without the catalog the raw levels differ from the authors' files by only {gap}");
    // a record that carries another filter cannot be brought onto the model's footing
    let o = mrlab(&[
        "damper",
        "predict",
        "--model",
        model_s,
        "--input",
        pre_s,
        "--catalog",
        "none",
        "--source-filter",
        "moving-average:20ms",
    ]);
    assert_eq!(o.status.code(), Some(2), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(
        String::from_utf8_lossy(&o.stderr).contains("carried moving-average:34ms"),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
}

/// A filter the source applied, declared once at ingest (a sidecar's `source_filter`, or
/// `--source-filter`), travels with the records into the model; records that carry different
/// filters cannot train one model, and a malformed filter is refused where it is written.
#[test]
fn a_source_filter_travels_from_ingest_to_the_model() {
    let t = TempDir::new("source-filter");
    let rig = repo_root().join("datasets/reconstructed/rig");
    let (a, b) = (rig.join("thesis_10mm1Hz0x1A.csv"), rig.join("thesis_10mm1Hz0x4A.csv"));
    let (fa, fb) = (t.path().join("a"), t.path().join("b"));
    ok(&mrlab(&[
        "ingest",
        a.to_str().unwrap(),
        "--source-filter",
        "moving-average:20ms",
        "--out",
        fa.to_str().unwrap(),
        "--json",
    ]));
    ok(&mrlab(&["ingest", b.to_str().unwrap(), "--out", fb.to_str().unwrap(), "--json"]));
    // one filtered, one not: the record without a filter is low-passed with the other's (as the
    // saved model would do when predicting it), and the fit names it
    let global_with_a = |other: &std::path::Path| {
        mrlab(&[
            "fit",
            "damper",
            "--model",
            "bingham",
            "--mode",
            "global",
            "--input",
            fa.to_str().unwrap(),
            other.to_str().unwrap(),
        ])
    };
    let o = global_with_a(&fb);
    assert_eq!(o.status.code(), Some(0), "{}", String::from_utf8_lossy(&o.stderr));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("1 of the records carry no filter and were low-passed by mrlab with moving-average:20ms")
            && err.contains("0x4A"),
        "{err}"
    );
    // two different filters: refused before any fit, naming both records and what each carries
    let fc = t.path().join("c10");
    ok(&mrlab(&[
        "ingest",
        b.to_str().unwrap(),
        "--source-filter",
        "moving-average:10ms",
        "--out",
        fc.to_str().unwrap(),
        "--json",
    ]));
    let o = global_with_a(&fc);
    assert_eq!(o.status.code(), Some(2));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("different low-pass filters")
            && err.contains("moving-average:20ms, declared")
            && err.contains("moving-average:10ms, declared"),
        "{err}"
    );
    // the same filter for both (a sidecar this time): one model, which records it
    let sidecar = t.path().join("filtered.toml");
    std::fs::write(&sidecar, "source_filter = \"ma:0.02s\"\n").unwrap();
    let fb2 = t.path().join("b2");
    ok(&mrlab(&[
        "ingest",
        b.to_str().unwrap(),
        "--sidecar",
        sidecar.to_str().unwrap(),
        "--out",
        fb2.to_str().unwrap(),
        "--json",
    ]));
    let model = t.path().join("m.json");
    ok(&mrlab(&[
        "fit",
        "damper",
        "--model",
        "bingham",
        "--mode",
        "global",
        "--input",
        fa.to_str().unwrap(),
        fb2.to_str().unwrap(),
        "--save",
        model.to_str().unwrap(),
        "--json",
    ]));
    let saved: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&model).unwrap()).unwrap();
    assert_eq!(saved["low_pass"], serde_json::json!({"kind": "moving_average", "window_s": 0.02}));
    // predicting the unfiltered csv applies the model's filter, and says so
    let p = ok(&mrlab(&[
        "damper",
        "predict",
        "--model",
        model.to_str().unwrap(),
        "--input",
        a.to_str().unwrap(),
        "--json",
    ]));
    let prep = p["predictions"][0]["preprocessing"].as_str().unwrap();
    assert!(prep.starts_with("low-passed by mrlab (moving-average:20ms: "), "{prep}");
    // a malformed filter, in a sidecar and as a flag
    std::fs::write(&sidecar, "source_filter = \"moving-average:20\"\n").unwrap();
    let o = mrlab(&[
        "ingest",
        b.to_str().unwrap(),
        "--sidecar",
        sidecar.to_str().unwrap(),
        "--out",
        t.path().join("c").to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(2));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("filtered.toml: source_filter") && err.contains("has no unit"), "{err}");
    assert!(!t.path().join("c").exists(), "nothing written");
    for bad in ["ma:-1ms", "savitzky:3ms"] {
        let o = mrlab(&["fit", "damper", "--model", "bingham", "--input", a.to_str().unwrap(), "--low-pass", bad]);
        assert_eq!(o.status.code(), Some(2), "{bad}");
    }
}

/// A command that varies during a test (issue 22 §3): per-test fits refuse it instead of fitting
/// constant parameters and ignoring it; the command filter and the budgets are options whose
/// values are checked.
#[test]
fn a_command_that_varies_is_never_ignored() {
    let t = TempDir::new("varying");
    let src = std::fs::read_to_string(repo_root().join("datasets/reconstructed/rig/thesis_10mm1Hz0x1A.csv")).unwrap();
    // the same record with a voltage column switching every 1000 samples
    let mut out = String::new();
    let mut k = 0usize;
    for line in src.lines() {
        if line.starts_with('#') {
            continue;
        }
        // the current column replaced by the voltage
        let head = line.rsplit_once(',').map_or(line, |(h, _)| h);
        if out.is_empty() {
            out.push_str(&format!("{head},voltage (V)\n"));
            continue;
        }
        out.push_str(&format!("{head},{}\n", if (k / 1000).is_multiple_of(2) { "0" } else { "2.25" }));
        k += 1;
    }
    let csv = t.path().join("switching.csv");
    std::fs::write(&csv, out).unwrap();
    let c = csv.to_str().unwrap();
    let o = mrlab(&["fit", "damper", "--model", "bingham", "--input", c]);
    assert_eq!(o.status.code(), Some(2), "{}", String::from_utf8_lossy(&o.stdout));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("the command varies during the test (0..2.25 V)") && err.contains("--mode global"), "{err}");
    let o = mrlab(&[
        "fit",
        "damper",
        "--model",
        "bingham",
        "--input",
        c,
        "--shard",
        "1/2",
        "--out",
        t.path().join("s.json").to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("the command varies"));
    for (flag, value, why) in [
        ("--eta", "0", "above 0"),
        ("--eta", "fast", "expected none, fit or a rate"),
        ("--eta", "1e9", "at most"),
        ("--search-iterations", "0", "expected 1 to 100000"),
        ("--particles", "1", "expected 0"),
        ("--lm-max-iter", "0", "expected 1 to 100000"),
        ("--search-iterations", "100000", "model evaluations per fit"),
    ] {
        let o = mrlab(&["fit", "damper", "--model", "bingham", "--mode", "global", "--input", c, flag, value]);
        assert_eq!(o.status.code(), Some(2), "{flag} {value}");
        assert!(
            String::from_utf8_lossy(&o.stderr).contains(why),
            "{flag} {value}: {}",
            String::from_utf8_lossy(&o.stderr)
        );
    }
    // η fitted on records whose command never varies: refused (it is not identifiable)
    let steady = repo_root().join("datasets/reconstructed/rig/thesis_10mm1Hz0x4A.csv");
    let o = mrlab(&[
        "fit",
        "damper",
        "--model",
        "bingham",
        "--mode",
        "global",
        "--input",
        steady.to_str().unwrap(),
        repo_root().join("datasets/reconstructed/rig/thesis_10mm1Hz0x1A.csv").to_str().unwrap(),
        "--eta",
        "fit",
    ]);
    assert_eq!(o.status.code(), Some(2));
    assert!(
        String::from_utf8_lossy(&o.stderr).contains("only be fitted on records whose command varies"),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    // the global, command-dependent fit takes the switching record as one record (ingest no
    // longer splits a continuous record at its command's levels); the force of this record does
    // not depend on the voltage written beside it, and the fit says so: f_c·u within two
    // standard errors of 0
    let fit = ok(&mrlab(&[
        "fit",
        "damper",
        "--model",
        "bingham",
        "--mode",
        "global",
        "--law",
        "linear",
        "--no-rig-mass",
        "--input",
        c,
        "--json",
    ]));
    assert_eq!(fit[0]["fit"]["per_record"].as_array().map(Vec::len), Some(1), "{fit}");
    let est = fit[0]["fit"]["estimates"].as_array().unwrap().iter().find(|e| e["name"] == "f_c·u").cloned().unwrap();
    assert!(est["value"].as_f64().unwrap().abs() <= 2.0 * est["std_error"].as_f64().unwrap(), "{est}");
}

/// The reviewer's case: the same raw-record test on copies of the files in a folder of one's
/// own, run from that folder. The catalog (found beside the binary's checkout) recognises the
/// copies by their bytes, so the global tanh model predicts the raw levels as the authors' files
/// of the same tests within the 0.005 in NRMSE (0.0023 measured; 0.048 without the
/// catalog, as the test above shows for the files in place).
#[test]
fn copies_of_the_shipped_files_are_recognised_by_their_bytes() {
    let Some(pre) = shared_file("quiroz-mr-damper/preprocessed", "raw_record_copies") else { return };
    let Some(raw) = shared_file("quiroz-mr-damper/raw/ME5mm3Hz.txt", "raw_record_copies") else { return };
    let t = TempDir::new("raw-copies");
    std::fs::create_dir_all(t.path().join("pre")).unwrap();
    std::fs::create_dir_all(t.path().join("raw")).unwrap();
    for e in std::fs::read_dir(&pre).unwrap().flatten() {
        std::fs::copy(e.path(), t.path().join("pre").join(e.file_name())).unwrap();
    }
    std::fs::copy(&raw, t.path().join("raw/ME5mm3Hz.txt")).unwrap();
    let run = |args: &[&str]| {
        let bin = std::fs::canonicalize(repo_root().join(mrlab_e2e::mrlab_bin())).unwrap();
        let o = std::process::Command::new(bin).args(args).current_dir(t.path()).output().unwrap();
        ok(&o)
    };
    let said = run(&["ingest", "raw/ME5mm3Hz.txt", "--out", "lv", "--json"])["sidecars"].to_string();
    assert!(said.contains("real.quiroz.raw_me5mm3hz"), "{said}");
    let train = "!(amplitude_mm == 5 && frequency_hz == 3)";
    run(&[
        "fit", "damper", "--model", "tanh", "--mode", "global", "--input", "pre", "--where", train, "--save", "t.json",
        "--json",
    ]);
    let nrmse = |v: serde_json::Value| -> Vec<(f64, f64)> {
        let mut r: Vec<(f64, f64)> = v["predictions"]
            .as_array()
            .unwrap()
            .iter()
            .map(|p| (p["command"][0].as_f64().unwrap(), p["metrics"]["nrmse"].as_f64().unwrap()))
            .collect();
        r.sort_by(|a, b| a.0.total_cmp(&b.0));
        r
    };
    let r = nrmse(run(&["damper", "predict", "--model", "t.json", "--input", "lv", "--json"]));
    let held = "amplitude_mm == 5 && frequency_hz == 3";
    let p = nrmse(run(&["damper", "predict", "--model", "t.json", "--input", "pre", "--where", held, "--json"]));
    assert_eq!((r.len(), p.len()), (5, 5));
    for ((i, a), (_, b)) in r.iter().zip(&p) {
        assert!((a - b).abs() <= 0.005, "{i} A: the raw record {a}, the authors' file {b} (tolerance 0.005)");
    }
}
