//! `mrlab magnetics solve`: the thesis piston, a user's geometry, and bad input (exit 2, no map
//! written).

use mrlab_e2e::{TempDir, mrlab, repo_root};

#[test]
fn solves_the_piston_and_writes_a_field_map() {
    let t = TempDir::new("mag");
    let map = t.path().join("b.png");
    let geo = repo_root().join("datasets/params/ch7/piston.toml");
    let o = mrlab(&[
        "magnetics",
        "solve",
        "--geometry",
        geo.to_str().unwrap(),
        "--current",
        "0.2,0.4",
        "--h-mm",
        "0.4",
        "--map",
        map.to_str().unwrap(),
        "--json",
    ]);
    assert_eq!(o.status.code(), Some(0), "{}", String::from_utf8_lossy(&o.stderr));
    let j: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let r = j["results"].as_array().unwrap();
    let (b1, b2) = (r[0]["gap_b_poles_t"].as_f64().unwrap(), r[1]["gap_b_poles_t"].as_f64().unwrap());
    assert!(b2 > b1 && b1 > 0.0, "{b1} {b2}");
    // the yield stress printed beside it is eq. 7.2 (the thesis's published law) at that field
    let ty = r[1]["yield_stress_poles_pa"].as_f64().unwrap();
    let eq = 100.0 + 10300.0 * b2 + 119100.0 * b2 * b2 - 132400.0 * b2.powi(3) + 39700.0 * b2.powi(4);
    assert!((ty - eq).abs() < 1e-6 * eq);
    assert!(std::fs::read(&map).unwrap().starts_with(b"\x89PNG"));
}

#[test]
fn bad_geometry_exits_2_and_writes_nothing() {
    let t = TempDir::new("mag-bad");
    let map = t.path().join("b.png");
    let base = std::fs::read_to_string(repo_root().join("datasets/params/ch7/piston.toml")).unwrap();
    for (name, text, needle) in [
        ("core", base.replace("core_diameter_mm = 16", "core_diameter_mm = 31"), "piston.core_diameter_mm"),
        ("material", base.replace("piston = \"sae1018\"", "piston = \"unobtainium\""), "materials.piston"),
        ("negative", base.replace("gap_mm = 1", "gap_mm = -1"), "piston.gap_mm"),
        ("unknown", base.replace("turns = 300", "turns = 300\nwire = 30"), "wire"),
    ] {
        let f = t.path().join(format!("{name}.toml"));
        std::fs::write(&f, text).unwrap();
        let o = mrlab(&[
            "magnetics",
            "solve",
            "--geometry",
            f.to_str().unwrap(),
            "--current",
            "0.2",
            "--map",
            map.to_str().unwrap(),
        ]);
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{name}: {err}");
        assert!(err.contains(f.to_str().unwrap()) && err.contains(needle), "{name}: {err}");
        assert!(!map.exists(), "{name}: nothing written");
    }
    let o = mrlab(&["magnetics", "solve", "--geometry", "thesis-ch7", "--current", "0.2", "--h-mm", "3"]);
    assert_eq!(o.status.code(), Some(2), "an element larger than the gap is refused");
    // a gap so thin that its default mesh would need tens of millions of nodes
    let f = t.path().join("thin.toml");
    std::fs::write(&f, base.replace("gap_mm = 1", "gap_mm = 0.01")).unwrap();
    let o = mrlab(&["magnetics", "solve", "--geometry", f.to_str().unwrap(), "--current", "0.2"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("coarser mesh"), "{}", String::from_utf8_lossy(&o.stderr));
    // a cylinder layer of a micrometre: slivers beside the 5 mm air cells fail the quality bound
    let f = t.path().join("sliver.toml");
    std::fs::write(
        &f,
        base.replace(
            "layers = [{ thickness_mm = 1, material = 2000 }]",
            "layers = [{ thickness_mm = 1, material = 2000 }, { thickness_mm = 0.001, material = \"aluminium\" }]",
        ),
    )
    .unwrap();
    assert!(std::fs::read_to_string(&f).unwrap().contains("0.001"), "the test geometry has the thin layer");
    let o = mrlab(&[
        "magnetics",
        "solve",
        "--geometry",
        f.to_str().unwrap(),
        "--current",
        "0.2",
        "--map",
        map.to_str().unwrap(),
    ]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(err.contains(f.to_str().unwrap()) && err.contains("mesh quality") && err.contains("aspect ratio"), "{err}");
    assert!(!map.exists());
}

/// `mrlab magnetics bh-table` writes the dense table both codes of the GetDP comparison read:
/// the shipped tables are exactly what the command writes from the built-in curves (so the
/// comparison's inputs can be regenerated), a geometry naming the table by `bh_csv` solves at
/// second order, and bad input exits 2 without writing.
#[test]
fn bh_tables_and_second_order_solves() {
    let t = TempDir::new("mag-bh");
    let root = repo_root();
    for (mat, b_max, n, shipped) in
        [("sae1018", "3.0", "3000", "sae1018_dense.csv"), ("mrf132dg", "2.0", "2000", "mrf132dg_dense.csv")]
    {
        let out = t.path().join(shipped);
        let o = mrlab(&[
            "magnetics",
            "bh-table",
            "--material",
            mat,
            "--b-max",
            b_max,
            "--points",
            n,
            "--out",
            out.to_str().unwrap(),
        ]);
        assert_eq!(o.status.code(), Some(0), "{}", String::from_utf8_lossy(&o.stderr));
        let want = std::fs::read(root.join("datasets/peers/ch6/bh").join(shipped)).unwrap();
        assert!(std::fs::read(&out).unwrap() == want, "{shipped} differs from what bh-table writes");
    }
    // a geometry naming the tables, solved with 6-node triangles
    let geo = root.join("datasets/params/ch6/getdp_nonlinear.toml");
    let o = mrlab(&[
        "magnetics",
        "solve",
        "--geometry",
        geo.to_str().unwrap(),
        "--current",
        "0.4",
        "--h-mm",
        "0.4",
        "--order",
        "2",
        "--json",
    ]);
    assert_eq!(o.status.code(), Some(0), "{}", String::from_utf8_lossy(&o.stderr));
    let j: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let b = j["results"][0]["gap_b_poles_t"].as_f64().unwrap();
    // against GetDP's second-order field on this case at 0.4 A (the independent code's recorded
    // result at 0.1 mm): a 0.4 mm mesh is within 0.5 % of it (mrlab's own change from 0.4 to
    // 0.1 mm is 0.14 %; the two codes agree to 0.014 % at 0.1 mm)
    let peer = std::fs::read_to_string(root.join("datasets/peers/ch6/getdp_nonlinear.csv")).unwrap();
    let getdp: f64 = peer
        .lines()
        .find(|l| l.starts_with("nonlinear,2,0.4,"))
        .and_then(|l| l.split(',').nth(4))
        .and_then(|v| v.parse().ok())
        .expect("GetDP's second-order 0.4 A row");
    assert!((b / getdp - 1.0).abs() < 0.005, "{b} vs GetDP {getdp}");
    // bad input: an unknown material, a table that decreases, an order that does not exist
    let bad = t.path().join("bad.csv");
    std::fs::write(&bad, "B_T,H_A_per_m\n0.5,100\n0.4,200\n").unwrap();
    let out = t.path().join("x.csv");
    for (args, needle) in [
        (
            vec!["magnetics", "bh-table", "--material", "unobtainium", "--out", out.to_str().unwrap()],
            "sae1018, mrf132dg or a B-H table",
        ),
        (
            vec!["magnetics", "bh-table", "--material", bad.to_str().unwrap(), "--out", out.to_str().unwrap()],
            "bad.csv:3:1",
        ),
        (
            vec!["magnetics", "bh-table", "--material", "sae1018", "--b-max=-1", "--out", out.to_str().unwrap()],
            "--b-max",
        ),
        (vec!["magnetics", "solve", "--geometry", "thesis-ch7", "--current", "0.4", "--order", "3"], "order"),
    ] {
        let o = mrlab(&args);
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {err}");
        assert!(err.contains(needle), "{args:?}: {err}");
        assert!(!out.exists(), "{args:?}: nothing written");
    }
}
