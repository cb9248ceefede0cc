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

/// The names of a library's option, as clap lists them (`a, b, c`).
fn names<T: mrlab_core::Choice>() -> String {
    T::ALL.iter().map(|c| c.name()).collect::<Vec<_>>().join(", ")
}

#[test]
fn enumerated_options_list_the_libraries_names_and_defaults() {
    use mrlab_core::Choice;
    use mrlab_damper::identify::{IdentifySettings, ParamRanges};
    use mrlab_damper::model::CommandLaw;
    use mrlab_damper::rig::GroupKey;
    // --help lists every value with its line of help, and the defaults are the library's
    let o = mrlab(&["fit", "damper", "--help"]);
    let h = String::from_utf8_lossy(&o.stdout).into_owned();
    assert_eq!(o.status.code(), Some(0));
    for n in GroupKey::ALL.iter().map(|k| k.name()).chain(ParamRanges::ALL.iter().map(|r| r.name())) {
        assert!(h.contains(&format!("- {n}:")), "`fit damper --help` lists {n}:\n{h}");
    }
    let d = IdentifySettings::default();
    let default_of = |opt: &str| {
        let at = h.find(&format!("{opt} <")).unwrap_or_else(|| panic!("{opt} in\n{h}"));
        let rest = &h[at..];
        let s = rest.find("[default: ").expect("a default") + "[default: ".len();
        rest[s..s + rest[s..].find(']').unwrap()].to_owned()
    };
    assert_eq!(default_of("--cycles"), d.max_cycles.to_string());
    assert_eq!(default_of("--seed"), d.seed.to_string());
    assert_eq!(default_of("--law"), d.law.to_string());
    assert_eq!(default_of("--ranges"), d.ranges.to_string());
    assert_eq!(default_of("--search-iterations"), d.iterations.to_string());
    // an unknown name exits 2 naming the option and listing the names, for the fit and the lab alike
    let bad = |args: &[&str], needle: &str| {
        let o = mrlab(args);
        let e = String::from_utf8_lossy(&o.stderr).into_owned();
        assert_eq!(o.status.code(), Some(2), "{args:?}: {e}");
        assert!(e.contains(needle), "{args:?}: expected '{needle}' in {e}");
    };
    let cv_names = format!("[possible values: {}]", names::<GroupKey>());
    bad(&["fit", "damper", "--input", "x.csv", "--cv", "sideways"], "invalid value 'sideways' for '--cv <KEY>'");
    bad(&["fit", "damper", "--input", "x.csv", "--cv", "sideways"], &cv_names);
    bad(&["lab", "datasets", "--out", "o", "--cv", "sideways"], &cv_names);
    bad(
        &["fit", "damper", "--input", "x.csv", "--law", "cubic"],
        &format!("[possible values: {}]", names::<CommandLaw>()),
    );
    // one model-list reader: none names nothing, the lab says it fits no SVR, unknown names list all
    bad(&["fit", "damper", "--model", "none", "--input", "x.csv"], "--model: no model named");
    bad(&["lab", "datasets", "--out", "o", "--global-models", "svr"], "the lab fits no support-vector model");
    bad(&["lab", "datasets", "--out", "o", "--damper-models", "spencer,bouc"], "unknown damper model 'bouc'");
    bad(&["fit", "damper", "--model", "spencer,bouc", "--input", "x.csv"], "unknown damper model 'bouc'");
    // vehicle and DOE options
    let sim = ["simulate", "quarter-car", "--duration", "3"];
    let with = |extra: &[&'static str]| [&sim[..], extra].concat();
    bad(
        &with(&["--integrator", "rk5"]),
        &format!("[possible values: {}]", names::<mrlab_vehicle::quarter::Integrator>()),
    );
    bad(
        &with(&["--controller", "fuzzy,skyhok"]),
        &format!("[possible values: {}, all]", names::<mrlab_vehicle::control::ControllerKind>()),
    );
    bad(&with(&["--tyre", "rigid"]), "[possible values: unilateral, bilateral]");
    // a misspelt name gets the closest one as a hint
    bad(&with(&["--controller", "fuzzy,skyhok"]), "a similar value exists: 'skyhook'");
    bad(&["fit", "damper", "--input", "x.csv", "--param-law", "A=expnential"], "(did you mean 'exponential'?)");
    bad(&["doe", "design", "--type", "ccd", "--alpha", "nan", "--factors", "A:-:0:1,B:-:0:1"], "positive number");
    bad(&["doe", "design", "--type", "ccd", "--alpha=-1.4", "--factors", "A:-:0:1,B:-:0:1"], "positive number");
}
