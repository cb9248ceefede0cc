//! Property tests: no input makes a parser panic. Random bytes, random text, and mutations of
//! the real fixtures (bytes flipped, truncated, lines duplicated) go through every format.

use std::path::Path;

use mrlab_ingest::{Format, parse_bytes};
use proptest::prelude::*;

use crate::root;

const FORMATS: [Option<Format>; 7] = [
    None,
    Some(Format::Rheocompass),
    Some(Format::Rheoplus),
    Some(Format::Csv),
    Some(Format::Table),
    Some(Format::Daq),
    Some(Format::RigColumns),
];

fn fixtures() -> Vec<Vec<u8>> {
    let dir = root().join("tests/corpus");
    let mut v = Vec::new();
    for sub in ["good", "bad"] {
        let mut files: Vec<_> = std::fs::read_dir(dir.join(sub)).unwrap().flatten().map(|e| e.path()).collect();
        files.sort();
        for f in files {
            v.push(std::fs::read(f).unwrap());
        }
    }
    // the genuine Anton Paar exports, when present, are mutated too
    if let Ok(rd) = std::fs::read_dir(root().join("../shared/data/rheocompass-exports")) {
        let mut files: Vec<_> = rd
            .flatten()
            .map(|e| e.path())
            .filter(|p| !p.file_name().is_some_and(|n| n.to_string_lossy().starts_with("LICENSE") || n == "README.md"))
            .collect();
        files.sort();
        v.extend(files.into_iter().filter_map(|f| std::fs::read(f).ok()));
    }
    v
}

fn all_formats(bytes: &[u8]) {
    for f in FORMATS {
        let _ = parse_bytes(Path::new("fuzz.txt"), bytes, f);
    }
}

const SEED: u64 = 0x6d72_6c61_625f_696e;

/// Fixed seed and case count, so that CI runs the same cases every time (a failure is
/// reproducible); `PROPTEST_RNG_SEED` and `PROPTEST_CASES` override both for exploration runs.
fn config(cases: u32) -> ProptestConfig {
    let mut c = ProptestConfig::default();
    if std::env::var_os("PROPTEST_CASES").is_none() {
        c.cases = cases;
    }
    if std::env::var_os("PROPTEST_RNG_SEED").is_none() {
        c.rng_seed = proptest::test_runner::RngSeed::Fixed(SEED);
    }
    c
}

proptest! {
    #![proptest_config(config(256))]

    #[test]
    fn random_bytes_never_panic(bytes in proptest::collection::vec(any::<u8>(), 0..2048)) {
        all_formats(&bytes);
    }

    #[test]
    fn random_tabular_text_never_panics(s in "[0-9a-zA-Z.,;:\t \\-\\[\\]()/%°µ·\n\r]{0,600}") {
        all_formats(s.as_bytes());
        let rc = format!("Interval and data points:\t1\t3\nInterval data:\tTime\tShear Stress\n{s}");
        all_formats(rc.as_bytes());
        let daq = format!("Header Size:  3\nSampling Interval:  0.001\nSample Number, Date/Time, CHANNEL0, Events\n{s}");
        all_formats(daq.as_bytes());
    }

    #[test]
    fn mutated_fixtures_never_panic(idx in 0usize..64, cut in 0.0f64..1.0, flips in proptest::collection::vec((0.0f64..1.0, any::<u8>()), 0..8), dup in 0.0f64..1.0) {
        let fx = fixtures();
        let mut b = fx[idx % fx.len()].clone();
        for (pos, val) in flips {
            if !b.is_empty() {
                let i = ((b.len() - 1) as f64 * pos) as usize;
                b[i] = val;
            }
        }
        if !b.is_empty() && dup > 0.5 {
            // duplicate a slice (repeated lines, shuffled time)
            let i = (b.len() as f64 * (dup - 0.5)) as usize;
            let j = (i + 80).min(b.len());
            let chunk = b[i..j].to_vec();
            b.splice(i..i, chunk);
        }
        let n = (b.len() as f64 * cut) as usize;
        all_formats(&b[..n]);
        all_formats(&b);
    }
}
