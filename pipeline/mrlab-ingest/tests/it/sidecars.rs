//! Where a file's sidecar comes from when none is given: beside the file, its folder's, the
//! dataset catalog's (in that order, the first found used whole).

use mrlab_core::catalog::Catalog;
use mrlab_ingest::{Quantity, SOURCE_FILTER_KEY, Sidecar, SidecarDefaults, SidecarFrom};

use crate::{root, tmp};

/// A headerless rig file: t [s], x, F (three columns; the default layout has four).
fn three_columns(path: &std::path::Path) {
    std::fs::write(path, "0.000 1.0 10.0\n0.001 2.0 20.0\n0.002 3.0 30.0\n0.003 4.0 40.0\n").expect("write");
}

fn parse(path: &std::path::Path, d: &SidecarDefaults) -> mrlab_ingest::Test {
    let sc = d.read_for(path).expect("sidecar reads");
    let f = mrlab_ingest::parse_file(path, None, sc.as_ref(), None).expect("parses");
    f.tests.into_iter().next().expect("one test")
}

#[test]
fn a_folder_sidecar_applies_to_each_file_and_a_files_own_wins() {
    let d = tmp("folder-sidecar");
    let folder = d.join("rig");
    std::fs::create_dir_all(&folder).expect("mkdir");
    let (a, b) = (folder.join("a.txt"), folder.join("b.txt"));
    three_columns(&a);
    three_columns(&b);
    // the folder's: displacement in mm, a filter the source applied
    std::fs::write(
        d.join("rig.toml"),
        "columns = [\"time:s\", \"displacement:mm\", \"force:N\"]\nsource_filter = \"moving-average:20ms\"\n",
    )
    .expect("write");
    // b's own: displacement in cm, no filter
    std::fs::write(folder.join("b.toml"), "columns = [\"time:s\", \"displacement:cm\", \"force:kN\"]\n")
        .expect("write");
    let none = SidecarDefaults::default();
    assert_eq!(none.locate(&a), Some((d.join("rig.toml"), SidecarFrom::Folder)));
    assert_eq!(none.locate(&b), Some((folder.join("b.toml"), SidecarFrom::Beside)));
    let ta = parse(&a, &none);
    // 2.0 mm = 0.002 m; 20 N as read
    assert_eq!(ta.column(Quantity::Displacement).expect("x").values[1], 0.002);
    assert_eq!(ta.column(Quantity::Force).expect("F").values[1], 20.0);
    assert!(ta.metadata.iter().any(|(k, v)| k == SOURCE_FILTER_KEY && v == "moving-average:20ms"), "{:?}", ta.metadata);
    let tb = parse(&b, &none);
    // 2.0 cm = 0.02 m; 20 kN = 20 000 N: b's own sidecar, whole (no filter from the folder's)
    assert!((tb.column(Quantity::Displacement).expect("x").values[1] - 0.02).abs() < 1e-15);
    assert_eq!(tb.column(Quantity::Force).expect("F").values[1], 20_000.0);
    assert!(!tb.metadata.iter().any(|(k, _)| k == SOURCE_FILTER_KEY), "{:?}", tb.metadata);
    // parse_file without defaults finds the same (beside, then the folder's)
    let f = mrlab_ingest::parse_file(&a, None, None, None).expect("parses");
    assert_eq!(f.tests[0].column(Quantity::Displacement).expect("x").values[1], 0.002);
}

#[test]
fn the_catalog_names_the_sidecar_of_the_files_of_its_datasets() {
    let d = tmp("catalog-sidecar");
    std::fs::create_dir_all(d.join("data")).expect("mkdir");
    let (inside, other, outside) = (d.join("data/r1.txt"), d.join("data/notes.dat"), d.join("r2.txt"));
    for p in [&inside, &other, &outside] {
        three_columns(p);
    }
    std::fs::write(d.join("sc.toml"), "columns = [\"time:s\", \"displacement:mm\", \"force:N\"]\n").expect("write");
    let entry = |sidecar: &str| {
        format!(
            "[[dataset]]\nid = \"lab.rig\"\nkind = \"damper_rig_record\"\nfile = \"data\"\npattern = \"*.txt\"\n\
             origin = \"real_external\"\nsource = \"a test\"\nlicence = \"MIT\"\nsidecar = \"{sidecar}\"\n"
        )
    };
    std::fs::write(d.join("catalog.toml"), entry("sc.toml")).expect("write");
    let cat = Catalog::load(&d.join("catalog.toml")).expect("catalog");
    let defaults = SidecarDefaults::from_catalog(cat);
    assert_eq!(defaults.locate(&inside), Some((d.join("sc.toml"), SidecarFrom::Catalog("lab.rig".into()))));
    // the same file named by another path (`..`) is the same file
    let roundabout = d.join("data/../data/r1.txt");
    assert_eq!(defaults.locate(&roundabout).map(|l| l.1), Some(SidecarFrom::Catalog("lab.rig".into())));
    // not matching the pattern, or not in the dataset's folder: none
    assert_eq!(defaults.locate(&other), None);
    assert_eq!(defaults.locate(&outside), None);
    assert_eq!(parse(&inside, &defaults).column(Quantity::Displacement).expect("x").values[3], 0.004);
    // a file's own sidecar still wins over the catalog's
    std::fs::write(d.join("data/r1.toml"), "columns = [\"time:s\", \"displacement:m\", \"force:N\"]\n").expect("write");
    assert_eq!(defaults.locate(&inside).map(|l| l.1), Some(SidecarFrom::Beside));
    assert_eq!(parse(&inside, &defaults).column(Quantity::Displacement).expect("x").values[3], 4.0);
    // a sidecar the catalog names must be shipped
    std::fs::write(d.join("catalog.toml"), entry("missing.toml")).expect("write");
    let e = Catalog::load(&d.join("catalog.toml")).expect_err("missing sidecar").to_string();
    assert!(e.contains("lab.rig") && e.contains("missing.toml"), "{e}");
}

#[test]
fn every_sidecar_the_repository_catalog_names_reads() {
    let cat = Catalog::load(&root().join("datasets/catalog.toml")).expect("the repository's catalog");
    let named: Vec<_> = cat.datasets.iter().filter_map(|d| cat.sidecar(d).map(|p| (d.id.clone(), p))).collect();
    assert!(named.len() >= 2, "{named:?}");
    for (id, p) in &named {
        let s = Sidecar::read(p).unwrap_or_else(|e| panic!("{id}: {e}"));
        if id == "real.quiroz.preprocessed" {
            assert_eq!(s.source_filter.as_deref(), Some("moving-average:34ms"));
        }
    }
}

/// The hashes the repository's catalog lists are those of the files present (computed here), so
/// that a copy is recognised; a malformed hash is refused where it is written.
#[test]
fn the_catalogs_hashes_are_those_of_its_files() {
    let cat = Catalog::load(&root().join("datasets/catalog.toml")).expect("the repository's catalog");
    let mut checked = 0;
    for d in cat.datasets.iter().filter(|d| !d.sha256.is_empty()) {
        let files = cat.files(d);
        if files.is_empty() {
            assert!(
                !std::env::var("MRLAB_REQUIRE_SHARED").is_ok_and(|v| !v.is_empty() && v != "0"),
                "{}: files missing and MRLAB_REQUIRE_SHARED is set",
                d.id
            );
            continue;
        }
        let mut found: Vec<String> =
            files.iter().map(|f| mrlab_core::sha256_hex(&std::fs::read(f).expect("read"))).collect();
        let mut listed = d.sha256.clone();
        found.sort();
        listed.sort();
        assert_eq!(found, listed, "{}", d.id);
        checked += 1;
    }
    if std::env::var("MRLAB_REQUIRE_SHARED").is_ok_and(|v| !v.is_empty() && v != "0") {
        assert_eq!(checked, 2);
    }
    let d = tmp("catalog-hash");
    std::fs::write(d.join("f.txt"), "1 2\n").expect("write");
    std::fs::write(
        d.join("catalog.toml"),
        "[[dataset]]\nid = \"x\"\nkind = \"damper_rig_record\"\nfile = \"f.txt\"\norigin = \"real_external\"\n\
         source = \"t\"\nlicence = \"MIT\"\nsha256 = [\"abc\"]\n",
    )
    .expect("write");
    let e = Catalog::load(&d.join("catalog.toml")).expect_err("short hash").to_string();
    assert!(e.contains("sha256 'abc'"), "{e}");
}
