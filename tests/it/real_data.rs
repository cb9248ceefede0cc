//! Every rheometer and rig file in ../shared/data ingests through the binary.

use mrlab_e2e::{TempDir, mrlab, shared_data, skip_without_shared};

#[test]
fn every_shared_rheometer_and_rig_file_ingests() {
    if skip_without_shared("every_shared_rheometer_and_rig_file_ingests") {
        return;
    }
    let data = shared_data().unwrap();
    let t = TempDir::new("shared");
    let mut pre: Vec<String> = std::fs::read_dir(data.join("quiroz-mr-damper/preprocessed"))
        .unwrap()
        .flatten()
        .map(|e| e.path().to_string_lossy().into_owned())
        .collect();
    pre.sort();
    let out = t.path().join("pre");
    let mut args = vec!["ingest", "--json", "--out", out.to_str().unwrap()];
    args.extend(pre.iter().map(String::as_str));
    let o = mrlab(&args);
    assert_eq!(o.status.code(), Some(0), "{}", String::from_utf8_lossy(&o.stderr));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(v["tests"].as_array().unwrap().len(), 30);

    let flow = data.join("saberi-mr-flowcurves/flowcurves.csv");
    let out = t.path().join("saberi");
    let o = mrlab(&["ingest", "--json", flow.to_str().unwrap(), "--out", out.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(0), "{}", String::from_utf8_lossy(&o.stderr));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(v["tests"].as_array().unwrap().len(), 50);

    // the raw DAQ record with scaling and level labels from the command line
    let raw = data.join("quiroz-mr-damper/raw/ME5mm3Hz.txt");
    let out = t.path().join("raw");
    let o = mrlab(&[
        "ingest",
        "--json",
        raw.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--channel",
        "CHANNEL0=displacement:mm:10",
        "--channel",
        "CHANNEL1=force:N:980.665",
        "--levels",
        "current=0,0.25,0.5,0.75,1",
        "--condition",
        "frequency_hz=3",
    ]);
    assert_eq!(o.status.code(), Some(0), "{}", String::from_utf8_lossy(&o.stderr));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let tests = v["tests"].as_array().unwrap();
    assert_eq!(tests.len(), 5);
    assert_eq!(tests[4]["conditions"]["current_a"], 1.0);
    assert_eq!(tests[4]["conditions"]["amplitude_m"], 0.005, "amplitude from the file name ME5mm3Hz");
    // wrong number of labels: exit 2 naming what the detector found
    let o = mrlab(&[
        "ingest",
        raw.to_str().unwrap(),
        "--out",
        t.path().join("bad").to_str().unwrap(),
        "--channel",
        "CHANNEL0=displacement:mm:10",
        "--levels",
        "current=0,1",
    ]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("found 5 active segments"));
}
