//! CLI conventions: help with examples, exit codes, JSON output.

use mrlab_e2e::{TempDir, mrlab};

#[test]
fn help_shows_examples_for_every_subcommand() {
    let top = mrlab(&["--help"]);
    assert_eq!(top.status.code(), Some(0));
    let text = String::from_utf8_lossy(&top.stdout);
    let subcommands: Vec<&str> = text
        .lines()
        .skip_while(|l| !l.starts_with("Commands:"))
        .skip(1)
        .take_while(|l| l.starts_with("  "))
        .filter_map(|l| l.split_whitespace().next())
        .filter(|c| *c != "help")
        .collect();
    assert!(subcommands.contains(&"ingest") && subcommands.contains(&"report"), "{text}");
    let mut queue: Vec<Vec<String>> = subcommands.iter().map(|c| vec![(*c).to_owned()]).collect();
    let mut checked = 0;
    while let Some(path) = queue.pop() {
        let mut args: Vec<&str> = path.iter().map(String::as_str).collect();
        args.push("--help");
        let o = mrlab(&args);
        let h = String::from_utf8_lossy(&o.stdout).into_owned();
        assert_eq!(o.status.code(), Some(0), "{path:?} --help");
        assert!(h.contains("Example"), "`mrlab {} --help` shows an example:\n{h}", path.join(" "));
        assert!(h.contains("--json"), "`mrlab {} --help` documents --json", path.join(" "));
        checked += 1;
        // nested subcommands
        for l in h.lines().skip_while(|l| !l.starts_with("Commands:")).skip(1).take_while(|l| l.starts_with("  ")) {
            if let Some(c) = l.split_whitespace().next().filter(|c| *c != "help") {
                let mut p = path.clone();
                p.push(c.to_owned());
                queue.push(p);
            }
        }
    }
    assert!(checked >= 12, "checked {checked} commands");
}

#[test]
fn usage_errors_exit_2_and_io_errors_exit_1() {
    let o = mrlab(&["ingest"]);
    assert_eq!(o.status.code(), Some(2), "missing arguments are a usage error");
    let o = mrlab(&["no-such-command"]);
    assert_eq!(o.status.code(), Some(2));
    let o = mrlab(&["report", "ch99", "--out", "/tmp/mrlab-nowhere"]);
    assert_eq!(o.status.code(), Some(2), "unknown chapter is bad input");
    // an input that does not exist is bad input, as in every other command (issue 23: one rule)
    let t = TempDir::new("io");
    let o = mrlab(&["ingest", "/nonexistent/file.csv", "--out", t.path().to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(String::from_utf8_lossy(&o.stderr).contains("/nonexistent/file.csv"));
}

#[test]
fn ingest_json_lists_tests_with_conditions() {
    let t = TempDir::new("json");
    let o =
        mrlab(&["ingest", "tests/corpus/good/rheocompass_en_utf16.txt", "--out", t.path().to_str().unwrap(), "--json"]);
    assert_eq!(o.status.code(), Some(0), "{}", String::from_utf8_lossy(&o.stderr));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).expect("stdout is JSON");
    let tests = v["tests"].as_array().unwrap();
    assert_eq!(tests.len(), 2);
    assert_eq!(tests[0]["kind"], "current_sweep");
    assert_eq!(tests[0]["conditions"]["gap_m"], 0.0005);
    assert_eq!(tests[1]["conditions"]["current_a"], 0.5);
    assert!(o.stderr.is_empty(), "no progress output when stderr is not a terminal");
}
