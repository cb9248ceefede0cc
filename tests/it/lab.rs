//! The lab run (`mrlab lab`) on real files, and the selection commands (`mrlab datasets`).
//!
//! References: the dissipated energy per cycle against the loop area ∮F dx integrated here
//! from the raw file (trapezoid rule); the Bingham fit against the closed-form weighted least
//! squares of the relative residuals; the saved global model against `damper predict`; cache
//! reuse against the files that did not change.

use std::path::Path;

use mrlab_e2e::{TempDir, mrlab, repo_root};

fn json(o: &std::process::Output, code: i32) -> serde_json::Value {
    assert_eq!(o.status.code(), Some(code), "stderr: {}", String::from_utf8_lossy(&o.stderr));
    serde_json::from_slice(&o.stdout)
        .unwrap_or_else(|e| panic!("stdout is not JSON ({e}): {}", String::from_utf8_lossy(&o.stdout)))
}

fn results(out: &Path) -> serde_json::Value {
    serde_json::from_slice(&std::fs::read(out.join("results.json")).expect("results.json")).expect("JSON")
}

/// Columns t [s], x [mm], v [mm/s], F [N] of a preprocessed Quiroz record.
fn columns(p: &Path) -> Vec<[f64; 4]> {
    std::fs::read_to_string(p)
        .expect("record")
        .lines()
        .filter_map(|l| {
            let v: Vec<f64> = l.split_whitespace().filter_map(|s| s.parse().ok()).collect();
            (v.len() == 4).then(|| [v[0], v[1], v[2], v[3]])
        })
        .collect()
}

#[test]
fn a_lab_folder_is_refitted_reused_and_compared() {
    let Some(pre) = mrlab_e2e::shared_file("quiroz-mr-damper/preprocessed", "lab_run") else { return };
    let Some(saberi) = mrlab_e2e::shared_file("saberi-mr-flowcurves/flowcurves.csv", "lab_run") else { return };
    let t = TempDir::new("lab");
    let input = t.path().join("lab-data");
    std::fs::create_dir_all(input.join("rig")).expect("mkdir");
    std::fs::create_dir_all(input.join("rheometer")).expect("mkdir");
    std::fs::copy(&saberi, input.join("rheometer/flowcurves.csv")).expect("copy");
    // one amplitude and frequency, five currents: enough for Ceq(I) laws and global models
    for c in ["0", "0x25", "0x5", "0x75", "1"] {
        let f = format!("10mm1Hz{c}A.txt");
        std::fs::copy(pre.join(&f), input.join("rig").join(&f)).expect("copy");
    }
    std::fs::write(input.join("rig/broken.csv"), "time (s),force (N)\n0,1\n0.1,abc\n").expect("write");
    std::fs::write(input.join("README.md"), "notes of the week\n").expect("write");
    let out = t.path().join("out");
    let input_s = input.to_str().expect("path");
    let out_s = out.to_str().expect("path");
    let fast = ["--damper-models", "bingham,tanh,spencer", "--global-models", "tanh,spencer", "--cv-models", "tanh"];

    // --strict: the unreadable file is an error, and nothing is written
    let mut a = vec!["lab", input_s, "--out", out_s, "--strict"];
    a.extend(fast);
    let o = mrlab(&a);
    assert_eq!(o.status.code(), Some(2), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(String::from_utf8_lossy(&o.stderr).contains("broken.csv:3:2"), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(!out.exists(), "--strict failure wrote {}", out.display());

    // first run: the broken file is skipped (exit 3) and listed with its location
    let mut a = vec!["lab", input_s, "--out", out_s, "--json"];
    a.extend(fast);
    let v = json(&mrlab(&a), 3);
    assert_eq!(v["files"], 6, "{v}");
    assert_eq!(v["skipped"][0]["path"], "rig/broken.csv");
    assert!(v["skipped"][0]["reason"].as_str().is_some_and(|r| r.starts_with("rig/broken.csv:3:2:")), "{v}");
    let r1 = results(&out);
    assert_eq!(r1["ignored"], serde_json::json!(["README.md"]));
    assert!(r1["reuse"]["reused"] == 0 && r1["reuse"]["computed"].as_u64().is_some_and(|n| n > 0));
    assert!(out.join("report.html").is_file() && out.join("tables/index.json").is_file());
    // what the fits warned about reaches results.json and the report, grouped by test, and the
    // summary counts it (issue 22 §5: the lab report carried none of it)
    let fw = r1["fit_warnings"].as_array().expect("fit warnings");
    assert!(
        fw.iter()
            .any(|w| w["fit"] == "damper spencer per test"
                && w["test"].as_str().is_some_and(|t| t.starts_with("10mm1Hz"))),
        "{fw:?}"
    );
    let html = std::fs::read_to_string(out.join("report.html")).expect("report");
    let n_read = r1["warnings"].as_array().map_or(0, Vec::len);
    assert!(
        html.contains(&format!(
            "{} warnings: {n_read} from reading and analysing the files, {} from the fits",
            n_read + fw.len(),
            fw.len()
        )),
        "summary count"
    );
    assert!(html.contains("What the fits warned about, by test"));
    for w in fw {
        let text = w["warning"]
            .as_str()
            .expect("text")
            .replace('&', "&amp;")
            .replace('<', "&lt;")
            .replace('>', "&gt;")
            .replace('"', "&quot;")
            .replace('\'', "&#39;");
        assert!(html.contains(&text), "not in the report: {text}");
    }

    // energy per cycle against the loop area of the record itself
    let rig = r1["rig_tests"].as_array().expect("rig tests");
    assert_eq!(rig.len(), 5);
    let t05 = rig.iter().find(|x| x["test"] == "10mm1Hz0x5A").expect("10mm1Hz0x5A");
    let metric = |n: &str| {
        t05["metrics"].as_array().and_then(|m| m.iter().find(|x| x[0] == n)).and_then(|x| x[1].as_f64()).expect(n)
    };
    let f_hz = t05["frequency_hz"].as_f64().expect("f");
    let rows = columns(&pre.join("10mm1Hz0x5A.txt"));
    let (t0, cycles) = (1.0, 8.0);
    let t1 = t0 + cycles / f_hz;
    let mut w = 0.0;
    for p in rows.windows(2).filter(|p| p[0][0] >= t0 && p[1][0] <= t1) {
        w += 0.5 * (p[0][3] + p[1][3]) * (p[1][1] - p[0][1]) * 1e-3;
    }
    let e_loop = w.abs() / cycles;
    // 1 %: cycle-to-cycle spread is 0.2 % and the window ends within one sample of 8 periods
    assert!((metric("energy_j") - e_loop).abs() < 0.01 * e_loop, "E {} J vs loop area {e_loop} J", metric("energy_j"));

    // Bingham of one flow curve against the closed-form weighted least squares: minimising
    // Σ((a + b γ̇ − τ)/τ)² is linear in (a, b) with weights 1/τ²
    let curves = r1["flow_curves"].as_array().expect("flow curves");
    let mut checked = 0;
    for c in curves.iter().take(12) {
        let pts: Vec<(f64, f64)> = c["data"]
            .as_array()
            .expect("data")
            .iter()
            .map(|p| (p[0].as_f64().expect("x"), p[1].as_f64().expect("y")))
            .collect();
        let (mut s0, mut s1, mut s2, mut sy, mut sxy) = (0.0, 0.0, 0.0, 0.0, 0.0);
        for (x, y) in &pts {
            let w = 1.0 / (y * y);
            s0 += w;
            s1 += w * x;
            s2 += w * x * x;
            sy += w * y;
            sxy += w * x * y;
        }
        let det = s0 * s2 - s1 * s1;
        let (a, b) = ((sy * s2 - s1 * sxy) / det, (s0 * sxy - s1 * sy) / det);
        if a <= 0.0 {
            continue; // the fit sits at its τ_y ≥ 0 bound: not the unconstrained solution
        }
        let bingham =
            c["fits"].as_array().expect("fits").iter().find(|f| f["model"] == "Bingham").expect("Bingham fit");
        let p = |n: &str| {
            bingham["params"]
                .as_array()
                .and_then(|ps| ps.iter().find(|x| x["name"] == n))
                .and_then(|x| x["value"].as_f64())
                .expect(n)
        };
        assert!((p("tau_y") - a).abs() <= 1e-6 * a.abs().max(1.0), "{}: τ_y {} vs {a}", c["test"], p("tau_y"));
        assert!((p("eta_p") - b).abs() <= 1e-6 * b.abs(), "{}: η_p {} vs {b}", c["test"], p("eta_p"));
        checked += 1;
    }
    assert!(checked >= 5, "only {checked} curves had an unconstrained Bingham optimum");

    // the saved global model predicts its training tests as the lab run reported
    let sp = r1["damper_global"]
        .as_array()
        .and_then(|g| g.iter().find(|x| x["model"] == "spencer"))
        .expect("global spencer")
        .clone();
    let model_file = out.join(sp["model_file"].as_str().expect("file"));
    let p = json(
        &mrlab(&[
            "damper",
            "predict",
            "--model",
            model_file.to_str().expect("path"),
            "--input",
            input.join("rig/10mm1Hz0x5A.txt").to_str().expect("path"),
            "--json",
        ]),
        0,
    );
    let predicted = p["predictions"][0]["metrics"]["nrmse"].as_f64().expect("nrmse");
    let reported = sp["per_test_nrmse"]
        .as_array()
        .and_then(|v| v.iter().find(|x| x[0] == "10mm1Hz0x5A"))
        .and_then(|x| x[1].as_f64())
        .expect("reported");
    assert!((predicted - reported).abs() < 1e-9, "predict {predicted} vs lab {reported}");
    assert_eq!(sp["how"], "search");

    // re-run with one new record: only its units and the global models are recomputed; the
    // comparison names the new test and finds every unchanged fit unchanged
    let baseline = t.path().join("week1");
    std::fs::rename(&out, &baseline).expect("rename");
    copy_dir(&baseline, &out);
    std::fs::copy(pre.join("10mm1Hz0x5A.txt"), input.join("rig/10mm1Hz0x5A_repeat.txt")).expect("copy");
    let mut a = vec!["lab", input_s, "--out", out_s, "--baseline", baseline.to_str().expect("path"), "--json"];
    a.extend(fast);
    let v = json(&mrlab(&a), 3);
    let r2 = results(&out);
    assert!(r2["reuse"]["reused"].as_u64().is_some_and(|n| n >= 50 + 5 * 3), "{}", r2["reuse"]);
    // the new test: 3 per-test damper fits; the group's Ceq laws, and the two global models, are new
    assert_eq!(r2["reuse"]["computed"], 3 + 2, "{}", r2["reuse"]);
    let c = &r2["comparison"];
    assert_eq!(c["added"], serde_json::json!(["rig test: I 0.5 A, f 1 Hz, X 10 mm #2"]), "{c}");
    assert_eq!(c["removed"], serde_json::json!([]));
    for p in c["params"].as_array().expect("params") {
        if !p["unit"].as_str().is_some_and(|u| u.starts_with("global") || u.starts_with("Ceq")) {
            assert_eq!(p["old"], p["new"], "a reused fit changed: {p}");
        }
    }
    let how: Vec<&str> =
        v["damper_global"].as_array().expect("globals").iter().map(|g| g["how"].as_str().unwrap_or("")).collect();
    assert_eq!(how, ["refined", "refined"]);
    let page = std::fs::read_to_string(out.join("report.html")).expect("report");
    assert!(page.contains("Compared with the baseline") && page.contains("reused from the cache"));
    // every per-test fit shows all its parameters with their intervals, not only NRMSE
    let per_test: Vec<&str> =
        r2["rig_tests"][0]["models"].as_array().expect("models").iter().filter_map(|m| m["model"].as_str()).collect();
    for m in &per_test {
        assert!(page.contains(&format!("{m} per test: every parameter (95 % intervals")), "{m}");
    }
    let p0 = &r2["rig_tests"][0]["models"][0]["params"][0];
    assert!(p0["name"].is_string() && p0["value"].as_f64().is_some_and(f64::is_finite), "{p0}");

    // the README's weekly pattern: a new folder with last week's as the baseline reuses the
    // baseline's cache (issue 22 §5: it recomputed everything), leaves the baseline untouched,
    // and gives the same results as the run into a copy of it
    let fresh = t.path().join("week2-fresh");
    let before: Vec<_> =
        std::fs::read_dir(baseline.join("cache")).expect("cache").flatten().map(|e| e.file_name()).collect();
    let mut a = vec![
        "lab",
        input_s,
        "--out",
        fresh.to_str().expect("path"),
        "--baseline",
        baseline.to_str().expect("path"),
        "--json",
    ];
    a.extend(fast);
    json(&mrlab(&a), 3);
    let r3 = results(&fresh);
    assert_eq!(r3["reuse"], r2["reuse"], "a fresh folder seeded by the baseline reuses what a copy of it does");
    assert_eq!(r3["rig_tests"], r2["rig_tests"]);
    assert_eq!(r3["damper_global"].as_array().map(Vec::len), r2["damper_global"].as_array().map(Vec::len));
    let after: Vec<_> =
        std::fs::read_dir(baseline.join("cache")).expect("cache").flatten().map(|e| e.file_name()).collect();
    assert_eq!(before.len(), after.len(), "the baseline's cache is read, never written");

    // a sidecar changes what a file's bytes mean: a folder sidecar that reads the rig files'
    // force in kN (otherwise the catalog's sidecar these copies got by their bytes) recomputes
    // their fits (never a stale one from the cache), and Bingham's parameters, linear in the
    // force, scale by exactly 1000
    let catalogs = std::fs::read_to_string(repo_root().join("datasets/rig/quiroz-preprocessed.toml")).expect("read");
    assert!(catalogs.contains("\"force:N\""));
    std::fs::write(input.join("rig.toml"), catalogs.replace("\"force:N\"", "\"force:kN\"")).expect("write");
    let mut a = vec!["lab", input_s, "--out", out_s, "--json"];
    a.extend(fast);
    json(&mrlab(&a), 3);
    let r4 = results(&out);
    assert_ne!(r4["settings_fingerprint"], r2["settings_fingerprint"]);
    let bingham = |r: &serde_json::Value| -> Vec<(String, f64)> {
        r["rig_tests"][0]["models"]
            .as_array()
            .expect("models")
            .iter()
            .find(|m| m["model"] == "bingham")
            .expect("bingham")["params"]
            .as_array()
            .expect("params")
            .iter()
            .map(|p| (p["name"].as_str().unwrap_or("").to_owned(), p["value"].as_f64().expect("value")))
            .collect()
    };
    let (old, new) = (bingham(&r2), bingham(&r4));
    assert_eq!(old.len(), new.len());
    for ((n, o), (_, v)) in old.iter().zip(&new) {
        assert!((v - 1000.0 * o).abs() <= 1e-6 * v.abs().max(1e-9), "{n}: {o} N-based, {v} kN-based");
    }
}

fn copy_dir(from: &Path, to: &Path) {
    std::fs::create_dir_all(to).expect("mkdir");
    for e in std::fs::read_dir(from).expect("dir").flatten() {
        let p = e.path();
        if p.is_dir() {
            copy_dir(&p, &to.join(e.file_name()));
        } else {
            std::fs::copy(&p, to.join(e.file_name())).expect("copy");
        }
    }
}

#[test]
fn a_selection_is_made_once_and_feeds_the_fitters() {
    let t = TempDir::new("datasets");
    let ing = t.path().join("ing");
    let rig = mrlab_e2e::repo_root().join("datasets/reconstructed/rig");
    let mut files: Vec<String> = std::fs::read_dir(&rig)
        .expect("dir")
        .flatten()
        .map(|e| e.path())
        .filter(|p| {
            p.extension().is_some_and(|e| e == "csv")
                && p.file_name().is_some_and(|n| n.to_string_lossy().starts_with("thesis_10mm1Hz"))
        })
        .map(|p| p.to_string_lossy().into_owned())
        .collect();
    files.sort();
    assert_eq!(files.len(), 4, "{files:?}");
    let mut a = vec!["ingest"];
    a.extend(files.iter().map(String::as_str));
    a.extend(["--out", ing.to_str().expect("path")]);
    json(
        &{
            let mut a = a.clone();
            a.push("--json");
            mrlab(&a)
        },
        0,
    );
    let ing_s = ing.to_str().expect("path");
    let all = json(&mrlab(&["datasets", "list", ing_s, "--json"]), 0);
    assert_eq!(all["tests"].as_array().map(Vec::len), Some(4));
    // currents 0.1 ... 0.4 A from the file names: two at or above 0.3 A
    let manifest = t.path().join("sel.json");
    let v = json(
        &mrlab(&[
            "datasets",
            "select",
            ing_s,
            "--where",
            "current_a >= 0.3 && frequency_hz == 1",
            "--manifest",
            manifest.to_str().expect("path"),
            "--json",
        ]),
        0,
    );
    let ids: Vec<&str> = v["tests"].as_array().expect("tests").iter().map(|t| t["id"].as_str().unwrap_or("")).collect();
    assert_eq!(ids, ["thesis_10mm1Hz0x3A", "thesis_10mm1Hz0x4A"]);
    let an = json(&mrlab(&["rig", "analyze", "--input", manifest.to_str().expect("path"), "--json"]), 0);
    let currents: Vec<f64> =
        an["analyses"].as_array().expect("analyses").iter().map(|a| a["command"].as_f64().expect("command")).collect();
    assert_eq!(currents, [0.3, 0.4]);
    // a bad expression names its position; a selection that matches nothing writes nothing
    let o = mrlab(&["datasets", "select", ing_s, "--where", "current_a >> 1"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("at character"), "{}", String::from_utf8_lossy(&o.stderr));
    let empty = t.path().join("none.json");
    let o =
        mrlab(&["datasets", "select", ing_s, "--where", "current_a > 5", "--manifest", empty.to_str().expect("path")]);
    assert_eq!(o.status.code(), Some(2));
    assert!(!empty.exists());
    // re-ingesting a changed source makes the manifest stale: an error, not a silent mix
    let changed = t.path().join("thesis_10mm1Hz0x3A.csv");
    let text = std::fs::read_to_string(&files[2]).expect("read");
    std::fs::write(&changed, format!("{text}\n")).expect("write");
    json(&mrlab(&["ingest", changed.to_str().expect("path"), "--out", ing_s, "--json"]), 0);
    let o = mrlab(&["rig", "analyze", "--input", manifest.to_str().expect("path")]);
    assert_eq!(o.status.code(), Some(2), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(String::from_utf8_lossy(&o.stderr).contains("select again"), "{}", String::from_utf8_lossy(&o.stderr));
    // fit commands take --where as well
    let rheo = t.path().join("rheo");
    let dir = mrlab_e2e::repo_root().join("datasets/reconstructed");
    let mut cs: Vec<String> = std::fs::read_dir(&dir)
        .expect("dir")
        .flatten()
        .map(|e| e.path())
        .filter(|p| p.file_name().is_some_and(|n| n.to_string_lossy().starts_with("cs_")))
        .map(|p| p.to_string_lossy().into_owned())
        .collect();
    cs.sort();
    let mut a = vec!["ingest"];
    a.extend(cs.iter().map(String::as_str));
    a.extend(["--out", rheo.to_str().expect("path"), "--json"]);
    json(&mrlab(&a), 0);
    let o =
        mrlab(&["fit", "yield-current", "--input", rheo.to_str().expect("path"), "--where", "gap_mm == 0.5", "--json"]);
    let v = json(&o, 0);
    assert_eq!(v.as_array().map(Vec::len), Some(3), "three volume fractions at 0.5 mm: {v}");
}

#[test]
fn a_run_table_named_in_lab_toml_is_fitted_as_statsmodels_does() {
    let t = TempDir::new("lab-doe");
    let input = t.path().join("data");
    std::fs::create_dir_all(input.join("doe")).expect("mkdir");
    std::fs::copy(mrlab_e2e::repo_root().join("tests/corpus/good/ccd_three_blocks.csv"), input.join("doe/ccd.csv"))
        .expect("copy");
    let out = t.path().join("out");
    // an unknown key names the file, line and column; nothing is written
    std::fs::write(
        input.join("lab.toml"),
        "[[doe]]\nfile = \"doe/ccd.csv\"\nfactors = [\"x1\", \"x2\"]\nresponse = \"y\"\nblocks = \"block\"\n",
    )
    .expect("write");
    let o = mrlab(&["lab", input.to_str().expect("path"), "--out", out.to_str().expect("path")]);
    assert_eq!(o.status.code(), Some(2));
    let e = String::from_utf8_lossy(&o.stderr);
    assert!(e.contains("lab.toml:5:1") && e.contains("blocks"), "{e}");
    assert!(!out.exists());
    std::fs::write(
        input.join("lab.toml"),
        "[[doe]]\nfile = \"doe/ccd.csv\"\nfactors = [\"x1\", \"x2\"]\nresponse = \"y\"\nblock = \"block\"\n",
    )
    .expect("write");
    json(&mrlab(&["lab", input.to_str().expect("path"), "--out", out.to_str().expect("path"), "--json"]), 0);
    let r = results(&out);
    let d = &r["doe"][0];
    // statsmodels 0.15 OLS of the same model (tests/corpus/good/ccd_three_blocks.py)
    let want = mrlab_e2e::CCD_THREE_BLOCKS_STATSMODELS;
    let params = d["fit"]["params"].as_array().expect("params");
    assert_eq!(params.len(), want.len());
    for (name, est, se) in want {
        let p = params.iter().find(|p| p["name"] == name).unwrap_or_else(|| panic!("no {name}: {params:?}"));
        // 1e-8 relative: statsmodels printed 10 decimals
        assert!((p["value"].as_f64().expect("v") - est).abs() <= 1e-8 * est.abs().max(1.0), "{name}: {p}");
        assert!((p["std_error"].as_f64().expect("se") - se).abs() <= 1e-8 * se, "{name}: {p}");
    }
    assert_eq!(d["df_resid"], 6);
    let found = r["tests"].as_array().expect("tests");
    assert!(
        found.iter().any(|t| t["source"] == "doe/ccd.csv"
            && t["analysis"].as_str().is_some_and(|a| a.starts_with("response-surface study"))),
        "{found:?}"
    );
}

/// A raw DAQ record beside its authors' moving-averaged files, declared as such by a folder
/// sidecar: the lab low-passes the raw record with the declared filter (it says so), so that one
/// model describes them all, and the raw levels' per-test fits then match the authors' files of
/// the same tests (the same measurements: per-test tanh NRMSE within 0.002, 0.0006 measured).
#[test]
fn a_raw_record_beside_filtered_files_is_brought_onto_their_footing() {
    let Some(pre) = mrlab_e2e::shared_file("quiroz-mr-damper/preprocessed", "lab_raw_beside_filtered") else {
        return;
    };
    let Some(raw) = mrlab_e2e::shared_file("quiroz-mr-damper/raw/ME5mm3Hz.txt", "lab_raw_beside_filtered") else {
        return;
    };
    let t = TempDir::new("lab-footing");
    let input = t.path().join("in");
    std::fs::create_dir_all(input.join("rig/raw")).expect("mkdir");
    for c in ["0", "0x25", "0x5", "0x75", "1"] {
        for cond in ["5mm3Hz", "10mm1Hz"] {
            let f = format!("{cond}{c}A.txt");
            std::fs::copy(pre.join(&f), input.join("rig").join(&f)).expect("copy");
        }
    }
    // the folder's sidecar: the repository's declaration for these files
    std::fs::copy(repo_root().join("datasets/rig/quiroz-preprocessed.toml"), input.join("rig.toml")).expect("copy");
    std::fs::copy(&raw, input.join("rig/raw/ME5mm3Hz.txt")).expect("copy");
    std::fs::copy(repo_root().join("datasets/rig/ME5mm3Hz.toml"), input.join("rig/raw/ME5mm3Hz.toml")).expect("copy");
    let out = t.path().join("out");
    let o = mrlab(&[
        "lab",
        input.to_str().expect("path"),
        "--out",
        out.to_str().expect("path"),
        "--damper-models",
        "bingham,tanh",
        "--global-models",
        "tanh",
        "--cv-models",
        "tanh",
        "--json",
    ]);
    json(&o, 0);
    let r = results(&out);
    let said: Vec<&str> = r["warnings"].as_array().expect("warnings").iter().filter_map(|w| w.as_str()).collect();
    assert!(
        said.iter()
            .any(|w| w.contains("5 rig records carry no filter and were low-passed by mrlab with moving-average:34ms")
                && w.contains("ME5mm3Hz.current0p5")),
        "{said:?}"
    );
    let tanh = |key: &str| -> f64 {
        let t = r["rig_tests"].as_array().expect("rig tests").iter().find(|t| t["key"] == key).expect(key);
        t["models"].as_array().expect("models").iter().find(|m| m["model"] == "tanh").expect("tanh")["nrmse"]
            .as_f64()
            .expect("nrmse")
    };
    for i in ["0", "0.25", "0.5", "0.75", "1"] {
        let key = format!("rig test: I {i} A, f 3 Hz, X 5 mm");
        let (authors, raw) = (tanh(&key), tanh(&format!("{key} #2")));
        assert!((authors - raw).abs() <= 0.002, "{i} A: the authors' file {authors}, the raw record {raw}");
    }
    let page = std::fs::read_to_string(out.join("report.html")).expect("report");
    assert!(page.contains("low-passed by mrlab (moving-average:34ms"), "the report says what each record got");
}
