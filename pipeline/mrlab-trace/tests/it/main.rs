//! Recordings written by mrlab-trace, read back with rerun's own decoder.
#![allow(clippy::unwrap_used)] // tests may unwrap: a panic is the failure report

use mrlab_trace::{RrdWriter, read_summary};
use mrlab_vehicle::trace::{Series, TraceSet};

fn run(entity: &str, n: usize) -> TraceSet {
    TraceSet {
        entity: entity.to_owned(),
        t0_s: 0.0,
        dt_s: 1e-3,
        series: vec![
            Series { name: "body/acceleration".into(), unit: "m/s²", values: (0..n).map(|k| (k as f64 * 0.01).sin()).collect() },
            Series { name: "damper/current".into(), unit: "A", values: vec![0.25; n] },
        ],
    }
}

#[test]
fn recording_round_trips_entity_paths_and_sample_counts() {
    let dir = std::env::temp_dir().join(format!("mrlab-trace-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("dir");
    let dest = dir.join("t.rrd");
    let mut w = RrdWriter::create(&dest, "mrlab_test", 2).expect("create");
    w.write(&run("quarter_car/B_25ms/fuzzy", 1000)).expect("write");
    w.write(&run("quarter_car/B_25ms/passive", 501)).expect("write");
    assert!(!dest.exists(), "nothing at the destination before finish");
    w.finish().expect("finish");
    let s = read_summary(&dest).expect("decodes");
    // decimated by 2: 1000 → 500 samples, 501 → 251
    assert_eq!(s.samples.get("quarter_car/B_25ms/fuzzy/body/acceleration"), Some(&500), "{:?}", s.samples);
    assert_eq!(s.samples.get("quarter_car/B_25ms/fuzzy/damper/current"), Some(&500));
    assert_eq!(s.samples.get("quarter_car/B_25ms/passive/body/acceleration"), Some(&251));
    assert_eq!(s.samples.len(), 4);
    assert!(s.has_blueprint);
    // an unfinished writer leaves nothing behind
    let dest2 = dir.join("u.rrd");
    {
        let mut w = RrdWriter::create(&dest2, "mrlab_test", 1).expect("create");
        w.write(&run("x/y/z", 10)).expect("write");
    }
    assert!(!dest2.exists());
    let leftovers: Vec<_> = std::fs::read_dir(&dir).expect("ls").filter_map(|e| e.ok()).map(|e| e.file_name()).filter(|n| n.to_string_lossy().contains(".tmp-")).collect();
    assert!(leftovers.is_empty(), "{leftovers:?}");
    // garbage is refused with the file named
    let bad = dir.join("bad.rrd");
    std::fs::write(&bad, b"not a recording").expect("w");
    let e = read_summary(&bad).expect_err("garbage").to_string();
    assert!(e.contains("bad.rrd"), "{e}");
    std::fs::remove_dir_all(&dir).ok();
}
