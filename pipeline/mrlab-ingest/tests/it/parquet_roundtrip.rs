//! Parquet output: values, SI units in field metadata, provenance, zstd and statistics.

use mrlab_core::NullProgress;
use mrlab_ingest::{IngestSettings, Quantity, read_test};
use parquet::file::reader::{FileReader, SerializedFileReader};

use crate::{root, tmp};

#[test]
fn roundtrip_keeps_values_units_and_provenance() {
    let out = tmp("roundtrip");
    let input = root().join("tests/corpus/good/rheocompass_de_utf8.txt");
    let s = IngestSettings::new(vec![input.clone()], out.clone());
    let outcome = mrlab_ingest::ingest(&s, &mut NullProgress).expect("ingest");
    assert_eq!(outcome.written.len(), 1);
    let e = &outcome.written[0];
    let stored = read_test(&out.join(&e.file)).expect("read back");
    let parsed = mrlab_ingest::parse_file(&input, None, None, None).unwrap();
    assert_eq!(stored.test.columns, parsed.tests[0].columns, "columns survive the roundtrip bit for bit");
    assert_eq!(stored.provenance.source_sha256, mrlab_core::sha256_file(&input).unwrap());
    assert_eq!(stored.provenance.parser, "rheocompass");
    assert_eq!(stored.provenance.conditions.gap_m, Some(0.0005));
    let tau = stored.test.column(Quantity::ShearStress).unwrap();
    assert_eq!(tau.unit, "Pa");
    // file-level: zstd and statistics on every column chunk
    let r = SerializedFileReader::new(std::fs::File::open(out.join(&e.file)).unwrap()).unwrap();
    let md = r.metadata();
    for rg in md.row_groups() {
        for c in rg.columns() {
            assert!(matches!(c.compression(), parquet::basic::Compression::ZSTD(_)), "{:?}", c.compression());
            assert!(c.statistics().is_some(), "statistics for {}", c.column_path());
        }
    }
    // index.json lists it with conditions; re-ingesting replaces, not duplicates
    let again = mrlab_ingest::ingest(&s, &mut NullProgress).unwrap();
    assert_eq!(again.written.len(), 1);
    let idx = mrlab_ingest::DatasetIndex::load(&out).unwrap();
    assert_eq!(idx.tests.len(), 1);
    assert_eq!(idx.tests[0].conditions.shear_rate_1_s, Some(1.0));
    std::fs::remove_dir_all(&out).unwrap();
}

#[test]
fn output_is_deterministic() {
    let a = tmp("det-a");
    let b = tmp("det-b");
    let input = root().join("tests/corpus/good/rheocompass_en_utf16.txt");
    for d in [&a, &b] {
        mrlab_ingest::ingest(&IngestSettings::new(vec![input.clone()], d.clone()), &mut NullProgress).unwrap();
    }
    for f in [
        "rheocompass_en_utf16.CS_25_vol_0.5_mm.i1.parquet",
        "rheocompass_en_utf16.Flow_curve_0.5_A.i2.parquet",
        "index.json",
    ] {
        assert_eq!(std::fs::read(a.join(f)).unwrap(), std::fs::read(b.join(f)).unwrap(), "{f} differs between runs");
    }
    std::fs::remove_dir_all(&a).unwrap();
    std::fs::remove_dir_all(&b).unwrap();
}
