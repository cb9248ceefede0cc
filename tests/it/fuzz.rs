//! Mutation fuzzing of every file mrlab reads back or takes as a setting, besides the
//! instrument formats (those are in mrlab-ingest's `no_panic` property tests): sidecar TOML,
//! saved damper models, shard parts, piston geometry TOML, damper TOML and B-H tables, plus the
//! CLI's numeric options. Each mutated file goes through the command that reads it, under a
//! 3 GiB address-space limit and a time bound, and must end with exit 0 or 2: never a panic, an
//! abort (134), an out-of-memory kill (137) or a hang; on exit 2 nothing is written.
//!
//! The mutations are seeded (the same cases on every run); `MRLAB_FUZZ_CASES` raises the count
//! per reader for an exploration run, `MRLAB_FUZZ_SEED` changes the seed.

use std::path::Path;
use std::process::{Command, Output};
use std::time::{Duration, Instant};

use mrlab_e2e::{TempDir, files_under, mrlab, mrlab_bin, repo_root};

/// xorshift64*: small, seeded, reproducible.
struct Rng(u64);

impl Rng {
    fn next(&mut self) -> u64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        self.0.wrapping_mul(0x2545_f491_4f6c_dd1d)
    }
    fn below(&mut self, n: usize) -> usize {
        (self.next() % n.max(1) as u64) as usize
    }
}

/// Values that break readers: signs, zeros, extremes, non-numbers, wrong types.
const EXTREMES: [&str; 16] = [
    "-1",
    "0",
    "-0",
    "1e308",
    "-1e308",
    "1e-300",
    "nan",
    "inf",
    "-inf",
    "99999999999999999999",
    "\"x\"",
    "[]",
    "{}",
    "1e6",
    "0.5",
    "true",
];

/// Byte ranges of the numbers in a text (a run of digits with its sign, point and exponent).
fn numbers(text: &str) -> Vec<(usize, usize)> {
    let b = text.as_bytes();
    let mut out = Vec::new();
    let mut i = 0;
    while i < b.len() {
        let starts = b[i].is_ascii_digit() || (b[i] == b'-' && b.get(i + 1).is_some_and(u8::is_ascii_digit));
        let after_word = i > 0 && (b[i - 1].is_ascii_alphabetic() || b[i - 1] == b'_');
        if starts && !after_word {
            let s = i;
            i += 1;
            while i < b.len() && (b[i].is_ascii_digit() || matches!(b[i], b'.' | b'e' | b'E' | b'+' | b'-')) {
                i += 1;
            }
            out.push((s, i));
        } else {
            i += 1;
        }
    }
    out
}

/// One to three mutations: a number replaced by an extreme, a line dropped or doubled, the
/// text cut short, two lines swapped.
fn mutate(text: &str, rng: &mut Rng) -> String {
    let mut t = text.to_owned();
    for _ in 0..1 + rng.below(3) {
        match rng.below(8) {
            0..=3 => {
                let nums = numbers(&t);
                if !nums.is_empty() {
                    let (s, e) = nums[rng.below(nums.len())];
                    t.replace_range(s..e, EXTREMES[rng.below(EXTREMES.len())]);
                }
            }
            4 => {
                let mut lines: Vec<&str> = t.lines().collect();
                if !lines.is_empty() {
                    lines.remove(rng.below(lines.len()));
                }
                t = lines.join("\n");
            }
            5 => {
                let mut lines: Vec<String> = t.lines().map(str::to_owned).collect();
                if !lines.is_empty() {
                    let k = rng.below(lines.len());
                    let l = lines[k].clone();
                    lines.insert(k, l);
                }
                t = lines.join("\n");
            }
            6 => {
                let mut cut = rng.below(t.len() + 1);
                while !t.is_char_boundary(cut) {
                    cut -= 1;
                }
                t.truncate(cut);
            }
            _ => {
                let mut lines: Vec<&str> = t.lines().collect();
                if lines.len() > 1 {
                    let (a, b) = (rng.below(lines.len()), rng.below(lines.len()));
                    lines.swap(a, b);
                }
                t = lines.join("\n");
            }
        }
    }
    t
}

fn cases() -> usize {
    std::env::var("MRLAB_FUZZ_CASES").ok().and_then(|v| v.parse().ok()).unwrap_or(24)
}

fn seed(salt: u64) -> Rng {
    let s = std::env::var("MRLAB_FUZZ_SEED").ok().and_then(|v| v.parse().ok()).unwrap_or(0x6d72_6c61_625f_667a_u64);
    Rng((s ^ salt.wrapping_mul(0x9e37_79b9_7f4a_7c15)) | 1)
}

/// Runs mrlab from the repository root with its address space limited to 3 GiB (an attempt
/// to allocate more fails inside the process instead of taking the machine) and a wall-clock
/// bound (`timeout` kills a hang with 124).
fn limited(args: &[&str], limit_s: u32) -> (Output, Duration) {
    let t0 = Instant::now();
    let o = Command::new("sh")
        .arg("-c")
        .arg(format!("ulimit -v 3145728; exec timeout {limit_s} \"$0\" \"$@\""))
        .arg(mrlab_bin())
        .args(args)
        // glibc reserves a 64 MiB arena per thread up to 8 × cores: on a many-core CI host
        // that address space alone would exceed the limit, so the arenas are capped
        .env("MALLOC_ARENA_MAX", "2")
        .current_dir(repo_root())
        .output()
        .unwrap_or_else(|e| panic!("running mrlab: {e}"));
    (o, t0.elapsed())
}

/// Exit 0 or 2, no panic message, nothing under `out` on 2; the failure names the case.
fn judge(what: &str, input: &str, o: &Output, out: Option<&Path>, failures: &mut Vec<String>) {
    let stderr = String::from_utf8_lossy(&o.stderr);
    let code = o.status.code();
    let written = out.map(files_under).unwrap_or_default();
    let bad = match code {
        Some(0) => stderr.contains("panicked"),
        Some(2) => stderr.contains("panicked") || !written.is_empty() || !stderr.contains("error"),
        _ => true,
    };
    if bad {
        let shown: String = input.chars().take(1500).collect();
        failures.push(format!("{what}: exit {code:?}, outputs {written:?}\nstderr: {stderr}\ninput:\n{shown}\n"));
    }
}

/// Fuzzes one reader: `base` mutated `cases()` times, written to `file`, read by `args` (which
/// name `file` and write under `out`).
fn campaign(what: &str, salt: u64, base: &str, file: &Path, out: &Path, args: &[&str], limit_s: u32) -> Vec<String> {
    let mut rng = seed(salt);
    let mut failures = Vec::new();
    // the unmutated file must work: otherwise every case would fail for the same reason
    std::fs::write(file, base).unwrap();
    let (o, _) = limited(args, limit_s);
    assert_eq!(o.status.code(), Some(0), "{what}: the base case fails: {}", String::from_utf8_lossy(&o.stderr));
    for _ in 0..cases() {
        let _ = std::fs::remove_dir_all(out);
        let m = mutate(base, &mut rng);
        std::fs::write(file, &m).unwrap();
        let (o, _) = limited(args, limit_s);
        judge(what, &m, &o, Some(out), &mut failures);
    }
    failures
}

/// A small DAQ record (the Quiroz rig's export layout): 2 s at 1 kHz of a 2 Hz stroke.
fn daq_record() -> String {
    let mut s = String::from(
        "Header Size:  7\nVersion:  2\nSampling Interval:  0.001\nSampling Rate:  1000\nSample Count:  2000\nDevice Serial Number:  0\n\
         Sample Number, Date/Time, CHANNEL0, CHANNEL1, Events\n",
    );
    for k in 0..2000u32 {
        let t = f64::from(k) * 1e-3;
        let x = 0.5 * (2.0 * std::f64::consts::PI * 2.0 * t).sin();
        let f = 0.3 * (2.0 * std::f64::consts::PI * 2.0 * t).cos();
        let ms = 1 + k;
        s.push_str(&format!(
            "{:>10},   05/13/2022 05:04:{:02}.{:03} PM, {x:.5}, {f:.5}\n",
            k + 1,
            23 + ms / 1000,
            ms % 1000
        ));
    }
    s
}

#[test]
fn mutated_sidecars_never_crash_ingest() {
    let t = TempDir::new("fuzz-sidecar");
    let rec = t.path().join("rec.txt");
    std::fs::write(&rec, daq_record()).unwrap();
    let base = "[channels.CHANNEL0]\nquantity = \"displacement\"\nunit = \"mm\"\nscale = 10.0\n\n[channels.CHANNEL1]\nquantity = \"force\"\nunit = \"N\"\n\
                scale = 980.665\noffset = 0.0\n\n[conditions]\nfrequency_hz = 2.0\namplitude_mm = 5.0\ncurrent_a = 0.5\n";
    let sc = t.path().join("rec.toml");
    let out = t.path().join("out");
    let f = campaign(
        "sidecar",
        1,
        base,
        &sc,
        &out,
        &["ingest", rec.to_str().unwrap(), "--sidecar", sc.to_str().unwrap(), "--out", out.to_str().unwrap()],
        60,
    );
    assert!(f.is_empty(), "{}", f.join("\n"));
}

#[test]
fn mutated_damper_models_never_crash_predict() {
    let t = TempDir::new("fuzz-model");
    let rec = repo_root().join("datasets/reconstructed/rig/thesis_10mm1Hz0x3A.csv");
    let model = t.path().join("model.json");
    let o = mrlab(&[
        "fit",
        "damper",
        "--model",
        "bingham",
        "--input",
        rec.to_str().unwrap(),
        "--save",
        model.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(0), "{}", String::from_utf8_lossy(&o.stderr));
    let base = std::fs::read_to_string(&model).unwrap();
    let m = t.path().join("mutated.json");
    let out = t.path().join("none");
    let f = campaign(
        "saved model",
        2,
        &base,
        &m,
        &out,
        &["damper", "predict", "--model", m.to_str().unwrap(), "--input", rec.to_str().unwrap()],
        120,
    );
    assert!(f.is_empty(), "{}", f.join("\n"));
}

#[test]
fn mutated_shard_parts_never_crash_merge() {
    let t = TempDir::new("fuzz-shard");
    let (p1, p2) = (t.path().join("p1.json"), t.path().join("p2.json"));
    for (s, p) in [("1/2", &p1), ("2/2", &p2)] {
        let o = mrlab(&[
            "simulate",
            "quarter-car",
            "--controller",
            "passive",
            "--class",
            "C",
            "--speed",
            "10",
            "--realisations",
            "2",
            "--duration",
            "4",
            "--shard",
            s,
            "--out",
            p.to_str().unwrap(),
        ]);
        assert_eq!(o.status.code(), Some(0), "{}", String::from_utf8_lossy(&o.stderr));
    }
    let base = std::fs::read_to_string(&p1).unwrap();
    let m = t.path().join("m1.json");
    let out = t.path().join("merged");
    let merged = out.join("sweep.json");
    let f = campaign(
        "shard part",
        3,
        &base,
        &m,
        &out,
        &["simulate", "merge", m.to_str().unwrap(), p2.to_str().unwrap(), "--out", merged.to_str().unwrap()],
        60,
    );
    assert!(f.is_empty(), "{}", f.join("\n"));
}

#[test]
fn mutated_piston_geometries_never_crash_the_solver() {
    let t = TempDir::new("fuzz-geometry");
    let base = std::fs::read_to_string(repo_root().join("datasets/params/ch7/piston.toml")).unwrap();
    let g = t.path().join("piston.toml");
    let out = t.path().join("maps");
    let map = out.join("b.png");
    let f = campaign(
        "piston geometry",
        4,
        &base,
        &g,
        &out,
        &[
            "magnetics",
            "solve",
            "--geometry",
            g.to_str().unwrap(),
            "--current",
            "0.5",
            "--h-mm",
            "1",
            "--map",
            map.to_str().unwrap(),
        ],
        120,
    );
    assert!(f.is_empty(), "{}", f.join("\n"));
}

#[test]
fn mutated_damper_files_never_crash_the_gap_flow() {
    let t = TempDir::new("fuzz-damper");
    let mut failures = Vec::new();
    for (k, name) in ["shear", "flow", "mixed"].iter().enumerate() {
        let base = std::fs::read_to_string(repo_root().join(format!("datasets/params/ch7/{name}.toml"))).unwrap();
        let d = t.path().join(format!("{name}.toml"));
        let out = t.path().join("trace");
        let trace = out.join("trace.csv");
        failures.extend(campaign(
            &format!("damper {name}"),
            5 + k as u64,
            &base,
            &d,
            &out,
            &[
                "flow",
                "simulate",
                "--damper",
                d.to_str().unwrap(),
                "--current",
                "0.3",
                "--frequency",
                "2",
                "--cycles",
                "1",
                "--steps",
                "16",
                "--out",
                trace.to_str().unwrap(),
            ],
            60,
        ));
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

#[test]
fn mutated_bh_tables_never_crash_the_material_reader() {
    let t = TempDir::new("fuzz-bh");
    let base = std::fs::read_to_string(repo_root().join("datasets/materials/sae1018_femm.csv")).unwrap();
    let bh = t.path().join("steel.csv");
    let out = t.path().join("table");
    let table = out.join("dense.csv");
    let f = campaign(
        "B-H table",
        8,
        &base,
        &bh,
        &out,
        &[
            "magnetics",
            "bh-table",
            "--material",
            bh.to_str().unwrap(),
            "--b-max",
            "2.5",
            "--points",
            "200",
            "--out",
            table.to_str().unwrap(),
        ],
        60,
    );
    assert!(f.is_empty(), "{}", f.join("\n"));
}

#[test]
fn extreme_numeric_options_never_crash_a_command() {
    // every f64 option of the cheap commands, set to each extreme that clap lets through
    let t = TempDir::new("fuzz-options");
    let out = t.path().join("out");
    let o = out.to_str().unwrap();
    let road = format!("{o}/road.csv");
    let commands: Vec<(Vec<&str>, &str)> = vec![
        (vec!["road", "generate", "--class", "C", "--length", "50", "--out", &road], "--length"),
        (vec!["road", "generate", "--class", "C", "--length", "50", "--out", &road], "--dx"),
        (vec!["road", "generate", "--class", "C", "--length", "50", "--out", &road], "--speed"),
        (vec!["road", "generate", "--class", "C", "--length", "50", "--out", &road], "--rho"),
        (vec!["flow", "simulate", "--damper", "mixed", "--cycles", "1", "--steps", "16"], "--current"),
        (vec!["flow", "simulate", "--damper", "mixed", "--cycles", "1", "--steps", "16"], "--frequency"),
        (vec!["flow", "simulate", "--damper", "mixed", "--cycles", "1", "--steps", "16"], "--amplitude-mm"),
        (vec!["simulate", "quarter-car", "--controller", "passive", "--duration", "4"], "--speed"),
        (vec!["simulate", "quarter-car", "--controller", "passive", "--duration", "4"], "--dt"),
        (vec!["simulate", "quarter-car", "--controller", "passive"], "--duration"),
        (vec!["simulate", "quarter-car", "--controller", "passive", "--duration", "4"], "--warmup"),
        (vec!["magnetics", "solve", "--geometry", "datasets/params/ch7/piston.toml", "--h-mm", "1"], "--current"),
        (vec!["magnetics", "solve", "--geometry", "datasets/params/ch7/piston.toml", "--current", "0.5"], "--h-mm"),
        (vec!["magnetics", "bh-table", "--material", "sae1018", "--points", "100"], "--b-max"),
        (vec!["fit", "rheology", "--input", "tests/corpus/good/flowcurve_semicolon_decimal_comma.csv"], "--rate-min"),
        (vec!["fit", "rheology", "--input", "tests/corpus/good/flowcurve_semicolon_decimal_comma.csv"], "--rate-max"),
        (vec!["rig", "analyze", "--input", "datasets/reconstructed/rig/thesis_10mm1Hz0x3A.csv"], "--smooth"),
    ];
    let values = ["-1", "0", "-0", "1e308", "-1e308", "1e-300", "nan", "inf", "-inf", "1e12"];
    let mut failures = Vec::new();
    for (base, opt) in &commands {
        for v in values {
            let _ = std::fs::remove_dir_all(&out);
            let arg = format!("{opt}={v}");
            let mut a = base.clone();
            a.push(&arg);
            let (r, took) = limited(&a, 120);
            judge(&a.join(" "), "", &r, Some(&out), &mut failures);
            // a refusal is immediate: a value that makes the work unbounded must not be tried
            if r.status.code() == Some(2) && took > Duration::from_secs(20) {
                failures.push(format!("{}: refused only after {took:?}", a.join(" ")));
            }
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}
