//! Every real rheometer and rig file in ../shared/data ingests, with values checked against the
//! raw text and the raw DAQ record's segmentation checked against the authors' preprocessing.

use mrlab_core::NullProgress;
use mrlab_ingest::{IngestSettings, Quantity, Sidecar, TestKind, parse_file, read_test};

use crate::{root, shared, tmp};

#[test]
fn saberi_flow_curves_split_into_samples_and_field_levels() {
    let Some(data) = shared("saberi") else { return };
    let f = parse_file(&data.join("saberi-mr-flowcurves/flowcurves.csv"), None, None, None).unwrap();
    // 10 samples x 5 levels; the file has 2463 data rows (sam.32 at level 800 holds 13 points)
    assert_eq!(f.tests.len(), 50);
    assert_eq!(f.tests.iter().map(mrlab_ingest::Test::n_rows).sum::<usize>(), 2463);
    assert!(f.tests.iter().all(|t| t.kind == TestKind::FlowCurve));
    let first = &f.tests[0];
    assert_eq!(first.conditions.sample.as_deref(), Some("sam.31"));
    assert_eq!(first.conditions.field, Some(0.0));
    assert_eq!(first.conditions.volume_fraction, Some(0.02));
    // first data row of the file: 1,2,100,0,0.01,0.71,...
    assert_eq!(first.column(Quantity::ShearRate).unwrap().values[0], 0.01);
    assert_eq!(first.column(Quantity::ShearStress).unwrap().values[0], 0.71);
    let short = f
        .tests
        .iter()
        .find(|t| t.conditions.sample.as_deref() == Some("sam.32") && t.conditions.field == Some(800.0))
        .unwrap();
    assert_eq!(short.n_rows(), 13);
}

#[test]
fn all_preprocessed_rig_files_ingest_with_conditions_from_names() {
    let Some(data) = shared("quiroz-pre") else { return };
    let dir = data.join("quiroz-mr-damper/preprocessed");
    let mut files: Vec<_> = std::fs::read_dir(&dir).unwrap().flatten().map(|e| e.path()).collect();
    files.sort();
    assert_eq!(files.len(), 30);
    for p in &files {
        let f = parse_file(p, None, None, None).unwrap_or_else(|e| panic!("{e}"));
        let t = &f.tests[0];
        let text = std::fs::read_to_string(p).unwrap();
        assert_eq!(t.n_rows(), text.lines().filter(|l| !l.trim().is_empty()).count());
        let c = &t.conditions;
        assert!(c.amplitude_m.is_some() && c.frequency_hz.is_some() && c.current_a.is_some(), "{}", p.display());
        // first row, displacement column: mm -> m exactly as written
        let x0: f64 = text.split_whitespace().nth(1).unwrap().parse().unwrap();
        assert_eq!(t.column(Quantity::Displacement).unwrap().values[0], x0 * 1e-3);
    }
}

fn correlation(a: &[f64], b: &[f64]) -> f64 {
    let ma = a.iter().sum::<f64>() / a.len() as f64;
    let mb = b.iter().sum::<f64>() / b.len() as f64;
    let (mut sab, mut saa, mut sbb) = (0.0, 0.0, 0.0);
    for (x, y) in a.iter().zip(b) {
        sab += (x - ma) * (y - mb);
        saa += (x - ma) * (x - ma);
        sbb += (y - mb) * (y - mb);
    }
    sab / (saa * sbb).sqrt()
}

/// The raw five-level record split by rest detection must contain, level by level, the
/// authors' preprocessed record (which was cut from the same raw data, mean-removed and
/// smoothed): aligned force correlation >= 0.99, the preprocessed window inside the segment, the
/// segment at most 5 % longer, and a raw peak-to-peak force between 1.00 and 1.06 times the
/// smoothed one (a moving average can only lower peaks; 6 % covers the noisier 0 A level).
#[test]
fn raw_daq_record_segments_match_the_preprocessed_files() {
    let Some(data) = shared("quiroz-raw") else { return };
    let raw = data.join("quiroz-mr-damper/raw/ME5mm3Hz.txt");
    let sidecar = Sidecar::read(&root().join("datasets/rig/ME5mm3Hz.toml")).unwrap();
    let out = tmp("raw-daq");
    let mut s = IngestSettings::new(vec![raw], out.clone());
    s.sidecar = Some(sidecar);
    let outcome = mrlab_ingest::ingest(&s, &mut NullProgress).unwrap();
    assert_eq!(outcome.written.len(), 5);
    let names = ["0A", "0x25A", "0x5A", "0x75A", "1A"];
    let currents = [0.0, 0.25, 0.5, 0.75, 1.0];
    for ((e, name), cur) in outcome.written.iter().zip(names).zip(currents) {
        assert_eq!(e.conditions.current_a, Some(cur));
        assert_eq!(e.conditions.frequency_hz, Some(3.0));
        let t = read_test(&out.join(&e.file)).unwrap().test;
        let f = &t.column(Quantity::Force).unwrap().values;
        let pre =
            std::fs::read_to_string(data.join(format!("quiroz-mr-damper/preprocessed/5mm3Hz{name}.txt"))).unwrap();
        let g: Vec<f64> = pre.lines().filter_map(|l| l.split_whitespace().nth(3)?.parse().ok()).collect();
        assert!(
            f.len() >= g.len() && f.len() as f64 <= 1.05 * g.len() as f64,
            "{name}: segment {} vs preprocessed {}",
            f.len(),
            g.len()
        );
        let (best, lag) = (0..=f.len() - g.len())
            .map(|lag| (correlation(&f[lag..lag + g.len()], &g), lag))
            .fold((-1.0, 0), |a, b| if b.0 > a.0 { b } else { a });
        assert!(best >= 0.99, "{name}: correlation {best}");
        let seg = &f[lag..lag + g.len()];
        let p2p = |v: &[f64]| {
            v.iter().copied().fold(f64::NEG_INFINITY, f64::max) - v.iter().copied().fold(f64::INFINITY, f64::min)
        };
        let ratio = p2p(seg) / p2p(&g);
        assert!((1.0..=1.06).contains(&ratio), "{name}: p2p ratio {ratio}");
    }
    std::fs::remove_dir_all(&out).unwrap();
}
