//! Chapter 4 against the published tables (the reference) and analytic values.

use mrlab_core::results::{ResultRow, Verdict};
use mrlab_repro::{Context, build_chapter, write_chapter};

use crate::{root, tmp};

fn build(tag: &str) -> (Vec<ResultRow>, std::path::PathBuf) {
    let out = tmp(&format!("ch4-{tag}"));
    let ctx = Context::new(&root(), &out, &out.join("work")).unwrap();
    let o = build_chapter(&ctx, 4, &mut mrlab_core::NullProgress).unwrap();
    write_chapter(&ctx, 4, &o).unwrap();
    (o.results.rows, out)
}

fn row<'a>(rows: &'a [ResultRow], id: &str) -> &'a ResultRow {
    rows.iter().find(|r| r.id == id).unwrap_or_else(|| panic!("no row {id}"))
}

#[test]
fn chapter_4_reproduces_what_the_tables_support() {
    let (rows, out) = build("a");
    // every chapter-4 claim of published_claims.csv has a row
    let claims = mrlab_core::results::read_claims(&root().join("datasets/thesis/published_claims.csv")).unwrap();
    for c in claims.iter().filter(|c| c.chapter == 4) {
        row(&rows, &c.id);
    }
    // Table 4.6 (published) is reproduced by OLS of Table 4.7, every coefficient to its printed digit
    let t46: Vec<&ResultRow> = rows.iter().filter(|r| r.id.starts_with("t4.6.")).collect();
    assert_eq!(t46.len(), 20);
    assert!(
        t46.iter().all(|r| r.verdict == Verdict::Reproduced),
        "{:?}",
        t46.iter().filter(|r| r.verdict != Verdict::Reproduced).map(|r| &r.id).collect::<Vec<_>>()
    );
    // Table 4.8 F values within 1 % (log10, Table 4.4 coding, partial SS)
    for src in ["model", "a", "b", "c", "ab", "ac", "bc"] {
        let r = row(&rows, &format!("t4.8.{src}.f"));
        assert_eq!(r.verdict, Verdict::Reproduced, "{} {:?} {:?}", r.id, r.reproduced, r.deviation_rel);
    }
    // Table 4.9 deviates with the printed run 14; with run 14 solved for from the printed table
    // it matches, which is the table agreeing with itself (consistent), not a reproduction
    assert_eq!(row(&rows, "t4.9.model.f").verdict, Verdict::Deviates);
    assert_eq!(row(&rows, "t4.9c.model.f").verdict, Verdict::Consistent);
    // refits of the reconstructed sweeps and the η·u-fitted force column are consistency checks
    assert!(
        rows.iter()
            .filter(|r| r.id.starts_with("t4.5.") || r.id.starts_with("t4.7."))
            .all(|r| matches!(r.verdict, Verdict::Consistent | Verdict::Deviates))
    );
    // the 1.92 gap ratio is judged at its printed precision: 1.887 deviates
    assert_eq!(row(&rows, "c4.gap_ratio_35").verdict, Verdict::Deviates);
    // PSO maximum of the Table 4.6 shear stress: the corner (0.25 mm, 35 %, 2 A), evaluated by hand
    let s = 44468.49 + 2561.72 * 0.25 - 3026.73 * 35.0 + 108.92 * 2.0 - 116.71 * 0.25 * 35.0 - 1634.89 * 0.25 * 2.0
        + 81.46 * 35.0 * 2.0
        + 934.58 * 0.0625
        + 51.41 * 1225.0
        + 217.35 * 4.0;
    let pso = row(&rows, "c4.pso_tau");
    assert!((pso.reproduced.unwrap() - s).abs() < 1e-6, "{:?} vs {s}", pso.reproduced);
    assert_eq!(pso.verdict, Verdict::Deviates);
    // the 30 % / 0.25 mm polynomial at 2 A (Table 4.5) against the printed 5600 Pa
    let p30: f64 = 283.43 * 16.0 - 1728.4 * 8.0 + 3013.2 * 4.0 + 1433.6 * 2.0 - 33.918;
    let m30 = row(&rows, "c4.max_tau_30");
    assert!((m30.reproduced.unwrap() - p30).abs() < 1e-9);
    assert_eq!(m30.verdict, Verdict::Reproduced);
    // the misprinted Table 4.5 coefficient is reported as deviating
    assert_eq!(row(&rows, "t4.5.30pct.0p5mm.a4").verdict, Verdict::Deviates);
    // claims without published data are not reproducible, with a reason
    let g = row(&rows, "c4.gp_ratio_current");
    assert_eq!(g.verdict, Verdict::NotReproducible);
    assert!(!g.reason.is_empty());
    let html = std::fs::read_to_string(out.join("ch4.html")).unwrap();
    assert!(html.contains("3^3 full factorial"));
    assert!(!html.contains("http://") && !html.contains("https://"));
}

#[test]
fn chapter_4_is_deterministic() {
    let (_, a) = build("det1");
    let (_, b) = build("det2");
    for f in ["ch4.html", "results/ch4.json"] {
        assert!(
            std::fs::read(a.join(f)).unwrap() == std::fs::read(b.join(f)).unwrap(),
            "{f} differs between two builds"
        );
    }
}
