//! A DAQ record larger than the streaming buffers (three 32 MiB steps): the reader thread, the
//! hash beside the parser and the partial lines carried across buffers, checked against values
//! known from the generator, the SHA-256 of the whole bytes and the line of a defect.

use mrlab_ingest::{Quantity, parse_file};

/// A DAQ export of `n` samples; CHANNEL0 = (k mod 2000) / 1000 − 1, CHANNEL1 = k mod 7 (4 decimals).
fn daq(n: usize) -> String {
    let mut s = format!(
        "Header Size:  7\nVersion:  2\nSampling Interval:  0.001\nSampling Rate:  1000\nSample Count:  {n}\nDevice \
            Serial Number:  0\nSample Number, Date/Time, CHANNEL0, CHANNEL1, Events\n"
    );
    for k in 1..=n {
        let c0 = (k % 2000) as f64 / 1000.0 - 1.0;
        let c1 = (k % 7) as f64;
        s.push_str(&format!("{k:>10},   05/13/2022 05:04:23.000 PM, {c0:.4}, {c1:.4}\n"));
    }
    s
}

#[test]
fn a_record_over_several_buffers_parses_hashes_and_reports_its_defects_by_line() {
    let dir = crate::tmp("daq-stream");
    let n = 1_900_000; // 57.5 bytes a line: ~109 MB, three buffers and a partial fourth
    let text = daq(n);
    assert!(text.len() > 3 * (32 << 20), "{} bytes", text.len());
    let path = dir.join("big.txt");
    std::fs::write(&path, &text).unwrap();
    let f = parse_file(&path, None, None, None).unwrap();
    assert_eq!(f.sha256, mrlab_core::sha256_hex(text.as_bytes()), "the hash covers every byte once, in order");
    let t = &f.tests[0];
    assert_eq!(t.n_rows(), n);
    let time = &t.column(Quantity::Time).unwrap().values;
    let c0 = &t.columns[1].values;
    let c1 = &t.columns[2].values;
    for k in [1usize, 2, 583_000, 583_001, 1_166_000, n] {
        assert!((time[k - 1] - (k - 1) as f64 * 0.001).abs() < 1e-9, "time at {k}");
        assert_eq!(c0[k - 1], ((k % 2000) as f64 / 1000.0 - 1.0).round_to(4), "CHANNEL0 at sample {k}");
        assert_eq!(c1[k - 1], (k % 7) as f64, "CHANNEL1 at sample {k}");
    }
    // every value, not just spot checks: the sums match the generator's
    let s0: f64 = c0.iter().sum();
    let e0: f64 = (1..=n).map(|k| ((k % 2000) as f64 / 1000.0 - 1.0).round_to(4)).sum();
    assert!((s0 - e0).abs() < 1e-6, "{s0} vs {e0}");
    // `ingest` of this one record streams it (row groups encoded while later buffers are
    // parsed): the same Parquet bytes and index entry as parsing first and writing after
    let mut s1 = mrlab_ingest::IngestSettings::new(vec![path.clone()], dir.join("streamed"));
    s1.row_group_rows = 300_000;
    let streamed = mrlab_ingest::ingest(&s1, &mut mrlab_core::NullProgress).unwrap();
    let mut parsed = vec![f.clone()];
    std::fs::create_dir_all(dir.join("assembled")).unwrap();
    let assembled =
        mrlab_ingest::write_parsed(&mut parsed, &dir.join("assembled"), 3, 300_000, &mut mrlab_core::NullProgress)
            .unwrap();
    assert_eq!(streamed.written, assembled);
    let a = std::fs::read(dir.join("streamed/big.parquet")).unwrap();
    let b = std::fs::read(dir.join("assembled/big.parquet")).unwrap();
    assert!(a == b, "streamed and assembled files differ ({} vs {} bytes)", a.len(), b.len());
    let back = mrlab_ingest::read_test(&dir.join("streamed/big.parquet")).unwrap();
    assert_eq!(back.test.columns[1].values, *c0);
    assert_eq!(back.provenance.source_sha256, f.sha256);
    // a defect deep in the third buffer is reported at its line (7 header lines)
    let k_bad = 1_500_003;
    let bad = text.replacen(
        &format!("{k_bad:>10},   05/13/2022 05:04:23.000 PM, "),
        &format!("{k_bad:>10},   05/13/2022 05:04:23.000 PM, x"),
        1,
    );
    let pb = dir.join("bad.txt");
    std::fs::write(&pb, &bad).unwrap();
    let e = parse_file(&pb, None, None, None).unwrap_err().to_string();
    assert!(e.contains(&format!(":{}:3", 7 + k_bad)), "{e}");
    // the streaming ingest reports it the same way and leaves nothing behind
    let out = dir.join("bad-out");
    let e2 = mrlab_ingest::ingest(
        &mrlab_ingest::IngestSettings::new(vec![pb.clone()], out.clone()),
        &mut mrlab_core::NullProgress,
    )
    .unwrap_err()
    .to_string();
    assert_eq!(e2, e);
    let left: Vec<_> = std::fs::read_dir(&out)
        .map(|d| d.filter_map(std::result::Result::ok).map(|e| e.file_name()).collect())
        .unwrap_or_default();
    assert!(left.is_empty(), "{left:?}");
    // a gap in the sample numbers in the second buffer, found while streaming
    let k_gap = 700_001;
    let gap = text.replacen(&format!("\n{k_gap:>10},"), &format!("\n{:>10},", k_gap + 1), 1);
    let pg = dir.join("gap.txt");
    std::fs::write(&pg, &gap).unwrap();
    let e = mrlab_ingest::ingest(
        &mrlab_ingest::IngestSettings::new(vec![pg.clone()], dir.join("gap-out")),
        &mut mrlab_core::NullProgress,
    )
    .unwrap_err()
    .to_string();
    assert!(e.contains(&format!(":{}:1", 7 + k_gap)) && e.contains("a gap in the sample numbers"), "{e}");
    assert_eq!(e, parse_file(&pg, None, None, None).unwrap_err().to_string(), "the same error as parsing first");
    // a line longer than a buffer after the first buffer
    let mut long = text[..40 << 20].to_owned();
    long.truncate(long.rfind('\n').unwrap() + 1);
    let lines = long.matches('\n').count();
    long.push_str(&"7".repeat(33 << 20));
    let pl = dir.join("long.txt");
    std::fs::write(&pl, &long).unwrap();
    let e = parse_file(&pl, None, None, None).unwrap_err().to_string();
    assert!(e.contains(&format!(":{}:1", lines + 1)) && e.contains("a line longer than"), "{e}");
    std::fs::remove_dir_all(&dir).ok();
}

trait Round {
    fn round_to(self, d: i32) -> f64;
}
impl Round for f64 {
    /// The value a 4-decimal text field denotes, parsed back (what the file holds).
    fn round_to(self, d: i32) -> f64 {
        format!("{:.*}", d as usize, self).parse().unwrap()
    }
}
