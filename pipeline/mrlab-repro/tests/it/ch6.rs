//! Chapter 6: the shipped pistons are Table 5.2's damper with Table 6.1's cylinders, Table 6.5
//! is the CCD its levels say it is, and the built chapter carries every claim.

use mrlab_core::results::Verdict;
use mrlab_core::table::CsvTable;
use mrlab_doe::inspect::inspect;
use mrlab_magnetics::piston::MaterialSpec;
use mrlab_repro::{Context, build_chapter};

use crate::{root, tmp};

#[test]
fn shipped_pistons_are_table_5_2_with_table_6_1s_cylinders() {
    let t52 = CsvTable::read(&root().join("datasets/thesis/table_5_2_shear_mode_damper.csv")).unwrap();
    let mm = |name: &str| t52.rows.iter().find(|r| r[0] == name).unwrap()[1].parse::<f64>().unwrap() * 1e-3;
    let walls = [vec!["aluminium"], vec!["sae1018"], vec!["sae1018", "aluminium"]];
    for (k, wall) in walls.iter().enumerate() {
        let p =
            mrlab_magnetics::piston::read(&root().join(format!("datasets/params/ch6/model{}.toml", k + 1))).unwrap();
        assert!((p.piston_radius_m - mm("piston radius")).abs() < 1e-12);
        assert!((p.piston_radius_m - p.core_radius_m - mm("core depth")).abs() < 1e-12);
        assert!((p.piston_length_m - mm("piston length")).abs() < 1e-12);
        assert!((p.coil_length_m - mm("coil housing length")).abs() < 1e-12);
        assert!(((p.piston_length_m - p.coil_length_m) / 2.0 - mm("flange thickness")).abs() < 1e-12);
        assert!((p.gap_m - mm("annular gap")).abs() < 1e-12);
        // the cylinder's outer radius is Table 5.2's for every model (model 3 splits the wall)
        assert!((p.outer_radius_m() - mm("cylinder outer radius")).abs() < 1e-12, "model {}", k + 1);
        assert_eq!(p.turns, 900.0, "section 6.3: 900 turns");
        let names: Vec<&str> =
            p.cylinder.iter().map(|(_, m)| if let MaterialSpec::Named(n) = m { n.as_str() } else { "?" }).collect();
        assert_eq!(&names, wall, "Table 6.1, model {}", k + 1);
    }
}

#[test]
fn table_6_5_is_a_ccd_on_a_resolution_v_half_fraction() {
    // the printed levels (independent of mrlab): 16 cube points satisfy E = ABCD in the thesis's
    // letters, 10 axial points at α ≈ 3.5 (e.g. current: (1.0 − 0.55) / (0.68 − 0.55) = 3.46)
    let t = CsvTable::read(&root().join("datasets/thesis/table_6_5_doe_magnetostatic.csv")).unwrap();
    let cols = ["turns", "coil_height_mm", "coil_width_mm", "gap_mm", "current_a"].map(|c| t.num(c).unwrap());
    let rows: Vec<Vec<f64>> = (0..t.rows.len()).map(|i| cols.iter().map(|c| c[i]).collect()).collect();
    let names: Vec<String> = ["A", "B", "C", "D", "E"].iter().map(|s| (*s).to_string()).collect();
    let r = inspect(&names, &rows);
    let f = r.fraction.expect("a regular fraction");
    assert_eq!((f.k, f.p, f.cube_runs, f.resolution), (5, 1, 16, 5));
    assert_eq!(f.generators, vec!["E = ABCD".to_string()]);
    assert_eq!(r.center_points, 1);
    let a = r.alpha.unwrap();
    // per factor from two-decimal levels: 3.46 (current) to 3.57 (gap)
    assert!((3.45..3.6).contains(&a), "{a}");
    assert_eq!(r.alpha_per_factor.len(), 5);
}

#[test]
fn chapter_6_builds_with_every_claim() {
    let out = tmp("ch6");
    let ctx = Context::new(&root(), &out, &out.join("work")).unwrap();
    let o = build_chapter(&ctx, 6, &mut mrlab_core::NullProgress).unwrap();
    let rows = &o.results.rows;
    let get = |id: &str| rows.iter().find(|r| r.id == id).unwrap_or_else(|| panic!("row {id}"));
    let claims = std::fs::read_to_string(root().join("datasets/thesis/published_claims.csv")).unwrap();
    for id in claims.lines().filter(|l| l.starts_with("c6.")).filter_map(|l| l.split(',').next()) {
        let r = get(id);
        assert!(r.reproduced.is_some_and(f64::is_finite), "{id}");
        assert_ne!(r.verdict, Verdict::NotReproducible, "{id}");
    }
    // the independent code (GetDP, recorded) agrees with second-order elements: the linear
    // piston's gap field within 0.1 %, its pole flux and energy within 0.2 %; the non-linear
    // piston's gap field within 0.2 % at 0.4 and 2 A; and the first-order gap fields at 2 A
    // within the two codes' own first-order errors
    assert!(
        rows.iter().filter(|r| r.id.starts_with("t6.peer.getdp")).count() >= 18,
        "both cases, both orders, three quantities"
    );
    for id in [
        "t6.peer.getdp.p2.400ma.gap_b",
        "t6.peer.getdp.p2.400ma.pole_flux",
        "t6.peer.getdp.p2.400ma.energy",
        "t6.peer.getdp_nl.p2.400ma.gap_b",
        "t6.peer.getdp_nl.p2.2000ma.gap_b",
        "t6.peer.getdp_nl.p1.2000ma.gap_b",
    ] {
        assert_eq!(get(id).verdict, Verdict::Verified, "{id}: {}", get(id).reason);
    }
    // the CCD's α is a self-check (the rebuilt design matches the printed runs)
    assert_eq!(get("t6.5.alpha").verdict, Verdict::Verified);
    // the refit of the thesis's own printed flux is a consistency check, never a reproduction
    let r = get("t6.8.m1.r_squared");
    assert!(matches!(r.verdict, Verdict::Consistent | Verdict::Deviates), "{:?}", r.verdict);
    // every one of Table 6.5's 27 runs is compared
    assert_eq!(rows.iter().filter(|r| r.id.starts_with("t6.5.run")).count(), 27);
    // an aluminium cylinder returns its flux outside, a steel one does not (physics, not a
    // tolerance): model 2 carries more gap flux than model 1
    assert!(get("c6.flux_model2_vs_1").reproduced.unwrap() > 0.0);
}
