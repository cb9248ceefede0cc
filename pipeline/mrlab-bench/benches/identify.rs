//! `cargo bench -p mrlab-bench --bench identify`: a hard identification (issue 22 §4), the
//! command-dependent Spencer model of Spencer, Dyke, Sain and Carlson (1997) on a
//! 37 000-sample random-excitation record at 3 kHz (band-limited displacement, ±1.5 cm, a
//! voltage switching between 0 and 2.25 V, force noise 10 N rms), beside a scipy peer
//! (`peers/spencer1997_identify.py`: differential evolution + `least_squares` on the same
//! parameterisation and the same box, the model compiled with numba, one core).
//!
//! The records and the box mrlab searches are written to `target/bench/` so that the peer fits
//! the same samples in the same box; each side prints one JSON line. The workload is long (tens
//! of seconds), so it runs once: the figure is one wall time, not a median.

use std::time::Instant;

use mrlab_damper::identify::{Eta, IdProblem, IdentifySettings, identify, predict, prepare, simulate_record};
use mrlab_damper::model::{CommandLaw, Layout, ModelKind};
use mrlab_damper::{Command, CommandKind, RawRig, RigRecord};
use mrlab_refdata::spencer1997::{Excitation, Spencer1997};

const FS_HZ: f64 = 3000.0;
const SAMPLES: usize = 37_000;
const NOISE_N: f64 = 10.0;

/// Wall time and iterations per solver (the search, then the local fits), for the breakdown.
struct Phases {
    t0: Instant,
    rows: Vec<(&'static str, usize, f64)>,
}

impl mrlab_core::Observe for Phases {
    fn observe(&mut self, s: &mrlab_core::IterState<'_>) {
        let t = self.t0.elapsed().as_secs_f64();
        match self.rows.last_mut() {
            Some(last) if last.0 == s.solver && s.iter > last.1 => *last = (s.solver, s.iter, t),
            _ => self.rows.push((s.solver, s.iter, t)),
        }
    }
}

/// The paper's damper under a random test `seed`, with force noise of `NOISE_N` rms.
fn record(seed: u64) -> RigRecord {
    let e = Excitation::random(FS_HZ, (SAMPLES - 1) as f64 / FS_HZ, 50.0, 0.015, 2.25, seed);
    let r = Spencer1997::published().record(&e, NOISE_N, seed);
    let id = format!("spencer1997-{seed}");
    let raw =
        RawRig { source: format!("Spencer et al. 1997, seed {seed}"), id, dt_s: Some(r.dt_s), ..RawRig::default() };
    let command = Command::Series { values: r.command_v, kind: CommandKind::Voltage };
    RigRecord::new(RawRig { x_m: Some(r.x_m), v_m_s: Some(r.v_m_s), f_n: Some(r.f_n), command: Some(command), ..raw })
        .expect("a valid record")
}

fn write_csv(rec: &RigRecord, path: &std::path::Path) {
    let Command::Series { values, .. } = &rec.command else { panic!("a command series") };
    let mut csv = String::from("t,x,v,u,F\n");
    for i in 0..rec.len() {
        csv.push_str(&format!(
            "{:e},{:e},{:e},{:e},{:e}\n",
            i as f64 * rec.dt_s,
            rec.x_m[i],
            rec.v_m_s[i],
            values[i],
            rec.f_n[i]
        ));
    }
    std::fs::write(path, csv).expect("write the record");
}

fn main() {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../target/bench");
    std::fs::create_dir_all(&dir).expect("bench dir");
    // MRLAB_BENCH_SEED picks another pair of records (seed, seed + 1) for a check on records the
    // defaults were not chosen on; the README's figures use 21 and 22
    let seed = std::env::var("MRLAB_BENCH_SEED").ok().and_then(|v| v.parse::<u64>().ok()).unwrap_or(21);
    let (train, other) = (record(seed), record(seed + 1));
    assert_eq!(train.len(), SAMPLES);
    write_csv(&train, &dir.join("spencer1997_train.csv"));
    write_csv(&other, &dir.join("spencer1997_test.csv"));
    let layout = Layout::global(ModelKind::Spencer, CommandLaw::Linear, None, false, "V");
    let s = IdentifySettings {
        eta: Eta::Fit,
        rig_mass: false,
        law: CommandLaw::Linear,
        fixed: vec![("n".into(), 2.0)],
        ..IdentifySettings::default()
    };
    // the search budget, for experiments (MRLAB_BENCH_PARTICLES, MRLAB_BENCH_ITERATIONS; the
    // figures in the README use the defaults)
    let knob =
        |name: &str, default: usize| std::env::var(name).ok().and_then(|v| v.parse::<usize>().ok()).unwrap_or(default);
    let s = IdentifySettings {
        particles: knob("MRLAB_BENCH_PARTICLES", s.particles),
        iterations: knob("MRLAB_BENCH_ITERATIONS", s.iterations),
        ..s
    };
    let recs = [(&train, None)];
    let prob = IdProblem::new(
        ModelKind::Spencer,
        layout.clone(),
        prepare(&recs, s.max_cycles, s.warmup_cycles, s.fit_samples_per_cycle),
        &s,
        None,
    )
    .expect("problem");
    let window = mrlab_damper::identify::window(&train, None, s.max_cycles, s.warmup_cycles);
    let spec = serde_json::json!({
        "box": prob.search_box(),
        "fixed": {"n": 2.0},
        "fit_start": window.fit.start,
        "noise_n": NOISE_N,
        "published": Spencer1997::published().normalised_slots(),
    });
    std::fs::write(dir.join("spencer1997_box.json"), serde_json::to_string_pretty(&spec).expect("json"))
        .expect("write the box");
    // the published model on the noisy record: the noise floor, and the cost of one simulation
    let published = IdentifySettings {
        fixed: Spencer1997::published().normalised_slots().into_iter().map(|(n, v)| (n.to_owned(), v)).collect(),
        eta: Eta::Fixed { eta_1_s: Spencer1997::published().eta_1_s },
        ..s.clone()
    };
    let id_pub = identify(ModelKind::Spencer, layout.clone(), &recs, &published, None, &mut ()).expect("evaluate");
    let mut sims = Vec::new();
    for _ in 0..5 {
        let t = Instant::now();
        std::hint::black_box(simulate_record(&id_pub, &train));
        sims.push(t.elapsed().as_secs_f64());
    }
    sims.sort_by(f64::total_cmp);
    if std::env::var_os("MRLAB_BENCH_SIMULATE_ONLY").is_some() {
        println!(
            "{}",
            serde_json::json!({"simulate_s": sims[2], "published_nrmse": id_pub.median_nrmse(),
            "scheme": id_pub.scheme.describe()})
        );
        return;
    }
    let t0 = Instant::now();
    let mut phases = Phases { t0, rows: Vec::new() };
    let id = identify(ModelKind::Spencer, layout, &recs, &s, None, &mut phases).expect("identify");
    let wall = t0.elapsed().as_secs_f64();
    let mut prev = 0.0;
    let breakdown: Vec<String> = phases
        .rows
        .iter()
        .map(|(solver, iters, t)| {
            let d = t - prev;
            prev = *t;
            format!("{solver} {iters} it {d:.1} s")
        })
        .collect();
    let (_, _, m) = predict(&id, &other, None, &s);
    let (_, _, m_pub) = predict(&id_pub, &other, None, &published);
    println!(
        "{}",
        serde_json::json!({
            "case": "spencer1997_identify_37k",
            "median_s": wall,
            "nrmse": id.median_nrmse(),
            "test_nrmse": m.nrmse,
            "test_rmse_over_noise": m.rmse_n / NOISE_N,
            "published_nrmse": id_pub.median_nrmse(),
            "published_test_nrmse": m_pub.nrmse,
            "simulate_s": sims[2],
            "simulate_scheme": id_pub.scheme.describe(),
            "evaluations": id.evaluations,
            "scheme": id.scheme.describe(),
            "particles": s.particles,
            "iterations": s.iterations,
            "warnings": id.warnings,
            "phases": breakdown,
        })
    );
}
