//! Chapter 7: the shipped dampers are Table 7.1 and Table 7.6 as printed, and the built chapter
//! carries the independent code's check, the thesis-against-itself check of Table 7.6 and every
//! claim.

use mrlab_core::results::Verdict;
use mrlab_core::table::CsvTable;
use mrlab_flow::damper::Mode;
use mrlab_repro::{Context, build_chapter};

use crate::{root, tmp};

#[test]
fn shipped_dampers_are_the_printed_tables() {
    let t71 = CsvTable::read(&root().join("datasets/thesis/table_7_1_damper_geometry.csv")).unwrap();
    let t76 = CsvTable::read(&root().join("datasets/thesis/table_7_6_flux_yield.csv")).unwrap();
    let row = |name: &str| t71.rows.iter().find(|r| r[0] == name).unwrap().clone();
    let (px, len, gap) = (row("piston diameter"), row("piston length"), row("annular gap"));
    let mut b: Vec<(f64, f64)> =
        t76.num("current_a").unwrap().into_iter().zip(t76.num("flux_density_t").unwrap()).collect();
    b.sort_by(|x, y| x.0.total_cmp(&y.0));
    for (k, m) in [Mode::Shear, Mode::Flow, Mode::Mixed].into_iter().enumerate() {
        let d = mrlab_flow::config::read(&root().join(format!("datasets/params/ch7/{}.toml", m.name()))).unwrap();
        let mm = |v: &str| v.parse::<f64>().unwrap() * 1e-3;
        assert!((2.0 * d.geometry.gap_inner_radius_m - mm(&px[2 + k])).abs() < 1e-12, "{m:?} piston/core diameter");
        assert!((d.geometry.gap_length_m - mm(&len[2 + k])).abs() < 1e-12);
        assert!((d.geometry.gap_m - mm(&gap[2 + k])).abs() < 1e-12);
        let from_toml: Vec<(f64, f64)> =
            d.fluid.field.current_a.iter().copied().zip(d.fluid.field.flux_density_t.iter().copied()).collect();
        assert_eq!(from_toml, b, "{m:?}: Table 7.6's flux densities");
        assert_eq!(d.fluid.field.yield_poly_pa, mrlab_flow::fluid::EQ_7_2_PA.to_vec(), "eq. 7.2");
    }
}

#[test]
fn chapter_7_builds_with_its_checks() {
    let out = tmp("ch7");
    let ctx = Context::new(&root(), &out, &out.join("work")).unwrap();
    let o = build_chapter(&ctx, 7, &mut mrlab_core::NullProgress).unwrap();
    let rows = &o.results.rows;
    let get = |id: &str| rows.iter().find(|r| r.id == id).unwrap_or_else(|| panic!("row {id}"));
    // every chapter-7 claim has a row with a number
    let claims = std::fs::read_to_string(root().join("datasets/thesis/published_claims.csv")).unwrap();
    for id in claims.lines().filter(|l| l.starts_with("c7.")).filter_map(|l| l.split(',').next()) {
        assert!(get(id).reproduced.is_some_and(f64::is_finite), "{id}");
    }
    // the independent code (FreeFEM, recorded) agrees with the exact solver within 0.3 %
    for id in ["t7.peer.freefem.flow", "t7.peer.freefem.mixed"] {
        assert_eq!(get(id).verdict, Verdict::Verified, "{id}: {}", get(id).reason);
    }
    // Table 7.6's yield stresses are eq. 7.2 at its flux densities
    for i in ["0p10", "0p20", "0p30", "0p40", "0p50"] {
        assert_eq!(get(&format!("t7.6.tau_y_{i}A")).verdict, Verdict::Consistent);
    }
    // the rig comparison is labelled a consistency check, whatever its outcome
    let r = get("t7.rig.peak_2hz_04A");
    assert!(matches!(r.verdict, Verdict::Consistent | Verdict::Deviates), "{:?}", r.verdict);
    assert!(r.reason.contains("consistency"));
}
