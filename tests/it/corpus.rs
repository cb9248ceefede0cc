//! The bad-input corpus: every file must fail with exit code 2, a located message, and no
//! output left behind.

use mrlab_e2e::{TempDir, files_under, mrlab, repo_root};

#[derive(serde::Deserialize)]
struct Expected {
    case: Vec<Case>,
}

#[derive(serde::Deserialize)]
struct Case {
    file: String,
    line: usize,
    column: usize,
    expected: String,
    found: String,
}

fn location(file: &str, line: usize, column: usize) -> String {
    match (line, column) {
        (0, _) => format!("{file}: "),
        (l, 0) => format!("{file}:{l}: "),
        (l, c) => format!("{file}:{l}:{c}: "),
    }
}

#[test]
fn every_bad_file_fails_with_located_message_and_no_output() {
    let dir = repo_root().join("tests/corpus/bad");
    let text = std::fs::read_to_string(dir.join("expected.toml")).expect("expected.toml");
    let exp: Expected = toml::from_str(&text).expect("valid expected.toml");
    assert!(exp.case.len() >= 25, "the corpus holds at least 25 cases, found {}", exp.case.len());
    // every corpus file has an expectation and vice versa
    let mut files: Vec<String> = std::fs::read_dir(&dir)
        .unwrap()
        .flatten()
        .map(|e| e.file_name().to_string_lossy().into_owned())
        .filter(|n| n != "expected.toml")
        .collect();
    files.sort();
    let mut listed: Vec<String> = exp.case.iter().map(|c| c.file.clone()).collect();
    listed.sort();
    assert_eq!(files, listed, "corpus files and expected.toml disagree");
    let mut failures = Vec::new();
    for c in &exp.case {
        let out = TempDir::new(&format!("bad-{}", c.file.replace('.', "_")));
        let rel = format!("tests/corpus/bad/{}", c.file);
        let o = mrlab(&["ingest", &rel, "--out", out.path().to_str().unwrap()]);
        let stderr = String::from_utf8_lossy(&o.stderr);
        let want_loc = location(&rel, c.line, c.column);
        let ok = o.status.code() == Some(2)
            && stderr.contains(&want_loc)
            && stderr.contains(&format!("expected {}", c.expected))
            && stderr.contains(&format!("found {}", c.found))
            && files_under(out.path()).is_empty();
        if !ok {
            failures.push(format!(
                "{}: exit {:?}, stderr: {stderr}, outputs: {:?} (wanted location '{want_loc}')",
                c.file,
                o.status.code(),
                files_under(out.path())
            ));
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

#[test]
fn a_10_mb_single_line_is_rejected_without_output() {
    let tmp = TempDir::new("longline");
    let file = tmp.path().join("one_line.csv");
    let mut s = String::from("Shear Rate (1/s),Shear Stress (Pa)\n");
    while s.len() < 10 << 20 {
        s.push_str("1.0,2.0,");
    }
    std::fs::write(&file, &s).unwrap();
    let out = tmp.path().join("out");
    let o = mrlab(&["ingest", file.to_str().unwrap(), "--out", out.to_str().unwrap()]);
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{stderr}");
    assert!(stderr.contains(":2:1: expected lines shorter than 1048576 bytes, found a line of"), "{stderr}");
    assert!(files_under(&out).is_empty());
}

#[test]
fn one_bad_file_among_good_ones_writes_nothing() {
    let tmp = TempDir::new("mixed");
    let good = repo_root().join("tests/corpus/good/rheocompass_en_utf16.txt");
    let bad = repo_root().join("tests/corpus/bad/nan_cell.csv");
    let o = mrlab(&["ingest", good.to_str().unwrap(), bad.to_str().unwrap(), "--out", tmp.path().to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2));
    assert!(files_under(tmp.path()).is_empty(), "no partial outputs: {:?}", files_under(tmp.path()));
}
