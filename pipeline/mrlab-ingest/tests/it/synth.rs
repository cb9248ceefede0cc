//! The committed reconstructed exports are exactly what `mrlab synth rheometer` generates, and
//! they parse back to the generating polynomials within the stated noise.

use mrlab_ingest::synth::{all_exports, noise_sd, reconstruction_rows, table_4_5};

use crate::root;

#[test]
fn committed_exports_are_regenerated_bit_for_bit() {
    let printed = table_4_5(&root().join("datasets/thesis/table_4_5_tau_polynomials.csv")).unwrap();
    let rows = reconstruction_rows(&printed);
    let files = all_exports(&rows, 4501);
    assert_eq!(files.len(), 9);
    for (name, bytes) in &files {
        let committed =
            std::fs::read(root().join("datasets/reconstructed").join(name)).unwrap_or_else(|e| panic!("{name}: {e}"));
        assert_eq!(&committed, bytes, "{name} differs from the generator (seeded, deterministic)");
    }
}

#[test]
fn exports_parse_back_within_the_noise_model() {
    let printed = table_4_5(&root().join("datasets/thesis/table_4_5_tau_polynomials.csv")).unwrap();
    let rows = reconstruction_rows(&printed);
    // the misprinted row is repaired and flagged, the others are as printed
    assert_eq!(rows.iter().filter(|r| !r.note.is_empty()).count(), 1);
    for (r, (name, _)) in rows.iter().zip(all_exports(&rows, 4501)) {
        let f = mrlab_ingest::parse_file(&root().join("datasets/reconstructed").join(&name), None, None, None).unwrap();
        let t = &f.tests[0];
        assert_eq!(t.conditions.volume_fraction, Some(r.sample_pct / 100.0));
        assert_eq!(t.conditions.gap_m, Some(r.gap_mm * 1e-3));
        let i = &t.column(mrlab_ingest::Quantity::Current).unwrap().values;
        let tau = &t.column(mrlab_ingest::Quantity::ShearStress).unwrap().values;
        // every point within 5 noise standard deviations of the generating polynomial
        for (x, y) in i.iter().zip(tau) {
            let z = (y - r.eval(*x)) / noise_sd(r.eval(*x));
            assert!(z.abs() < 5.0, "{name}: I = {x}: z = {z}");
        }
    }
}
