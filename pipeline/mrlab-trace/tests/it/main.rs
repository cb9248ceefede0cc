//! Recordings written by mrlab-trace, read back with rerun's own decoder.
#![allow(clippy::unwrap_used)] // tests may unwrap: a panic is the failure report

use mrlab_core::trace::{Series, TraceSet};
use mrlab_trace::{RrdWriter, read_layout, read_summary, unit_of_label};

fn run(entity: &str, n: usize) -> TraceSet {
    TraceSet {
        entity: entity.to_owned(),
        t0_s: 0.0,
        dt_s: 1e-3,
        series: vec![
            Series {
                name: "body/acceleration".into(),
                unit: "m/s²",
                values: (0..n).map(|k| (k as f64 * 0.01).sin()).collect(),
            },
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
    assert!(s.blueprint_first, "the blueprint precedes the data, so a viewer opens on the tabs");
    // an unfinished writer leaves nothing behind
    let dest2 = dir.join("u.rrd");
    {
        let mut w = RrdWriter::create(&dest2, "mrlab_test", 1).expect("create");
        w.write(&run("x/y/z", 10)).expect("write");
    }
    assert!(!dest2.exists());
    let leftovers: Vec<_> = std::fs::read_dir(&dir)
        .expect("ls")
        .filter_map(|e| e.ok())
        .map(|e| e.file_name())
        .filter(|n| n.to_string_lossy().ends_with(".tmp"))
        .collect();
    assert!(leftovers.is_empty(), "{leftovers:?}");
    // garbage is refused with the file named
    let bad = dir.join("bad.rrd");
    std::fs::write(&bad, b"not a recording").expect("w");
    let e = read_summary(&bad).expect_err("garbage").to_string();
    assert!(e.contains("bad.rrd"), "{e}");
    std::fs::remove_dir_all(&dir).ok();
}

/// A quarter-car-like run: body acceleration and displacement (two units in one group), damper
/// force and current (two more).
fn mixed_units(entity: &str, n: usize) -> TraceSet {
    let v = |a: f64| (0..n).map(|k| a * (k as f64 * 0.01).sin()).collect::<Vec<f64>>();
    TraceSet {
        entity: entity.to_owned(),
        t0_s: 0.0,
        dt_s: 1e-3,
        series: vec![
            Series { name: "body/acceleration".into(), unit: "m/s²", values: v(2.0) },
            Series { name: "body/displacement".into(), unit: "m", values: v(0.01) },
            Series { name: "body/acceleration_weighted".into(), unit: "m/s²", values: v(1.0) },
            Series { name: "damper/force".into(), unit: "N", values: v(800.0) },
            Series { name: "damper/current".into(), unit: "A", values: vec![0.25; n] },
        ],
    }
}

#[test]
fn blueprint_names_every_tab_and_keeps_one_unit_per_view() {
    let dir = std::env::temp_dir().join(format!("mrlab-trace-bp-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("dir");
    let dest = dir.join("runs.rrd");
    let mut w = RrdWriter::create(&dest, "mrlab_test", 1).expect("create");
    let runs = ["quarter_car/B_25ms/passive", "quarter_car/B_25ms/fuzzy"];
    for r in runs {
        w.write(&mixed_units(r, 200)).expect("write");
    }
    w.finish().expect("finish");
    let l = read_layout(&dest).expect("decodes");
    assert_eq!(l.application_id, "mrlab_test");
    assert_eq!(l.recording_name.as_deref(), Some("runs"), "the recording is named after its file, not <unknown>");
    // one tab per run, named after it (not "Grid container")
    let names: Vec<Option<&str>> = l.tabs.iter().map(|t| t.name.as_deref()).collect();
    assert_eq!(names, runs.iter().map(|r| Some(*r)).collect::<Vec<_>>());
    for tab in &l.tabs {
        // body [m/s²], body [m], damper [N], damper [A]
        assert_eq!(tab.views.len(), 4, "{tab:?}");
        for v in &tab.views {
            assert_eq!(v.class, "TimeSeries");
            let title = v.name.as_deref().expect("titled view");
            let unit = unit_of_label(title).expect("unit in the title");
            let inc = v.included();
            assert!(!inc.is_empty(), "{v:?}");
            for p in inc {
                let label = l.series_labels.get(p).unwrap_or_else(|| panic!("{p} has no label: {:?}", l.series_labels));
                assert_eq!(unit_of_label(label), Some(unit), "view {title} shows {p} labelled {label}");
                assert!(p.starts_with(&v.origin), "{p} under the origin {}", v.origin);
            }
        }
        let acc = tab.views.iter().find(|v| v.name.as_deref() == Some("body [m/s²]")).expect("acceleration view");
        assert_eq!(acc.included().len(), 2, "both accelerations in one view");
    }
    std::fs::remove_dir_all(&dir).ok();
}
