//! `mrlab road`, `mrlab comfort`, `mrlab simulate`, `mrlab view`.

use anyhow::Context as _;
use mrlab_core::Progress as _;
use mrlab_core::trace::{NullTrace, TraceObserver, path_segment};
use mrlab_vehicle::comfort;
use mrlab_vehicle::control::{ControlParams, ControllerKind};
use mrlab_vehicle::damper::{DamperModel, FittedDamper};
use mrlab_vehicle::montecarlo::{self, RoadModel, SweepResult, SweepSpec, Vehicle};
use mrlab_vehicle::quarter::{self, Integrator, QuarterCar, RoadInput, RunSettings, TyreContact};
use mrlab_vehicle::road::{self, Profile, RoadClass};
use mrlab_vehicle::three_wheeler::{self, ThreeWheeler};
use mrlab_vehicle::{signal, thesis};

use super::Global;
use crate::cli::{
    ComfortArgs, MergeArgs, RoadCommand, RoadGenerateArgs, RoadModelArg, SimulateArgs, SimulateCommand, ViewArgs,
};
use crate::output::{BadInput, Failure, print_json};

fn bad(m: impl Into<String>) -> Failure {
    Failure::bad_input(BadInput(m.into()))
}

// ------------------------------------------------------------------------------------------ road

pub fn road(c: RoadCommand, g: &mut Global) -> Result<(), Failure> {
    match c {
        RoadCommand::Generate(a) => road_generate(a, g),
    }
}

fn road_generate(a: RoadGenerateArgs, g: &mut Global) -> Result<(), Failure> {
    let class = a.class;
    if !(a.length > 0.0 && a.length.is_finite() && a.speed > 0.0 && a.dx > 0.0 && a.dt > 0.0) {
        return Err(bad("--length, --speed, --dx and --dt must be positive"));
    }
    if a.length / a.dx.min(a.speed * a.dt) > 5e7 {
        return Err(bad("the profile would have more than 50 million samples: increase --dx/--dt or shorten --length"));
    }
    let tracks: Vec<(String, Profile)> = match a.model {
        RoadModelArg::Harmonic => {
            let ps = road::correlated_tracks(
                class,
                a.length,
                a.dx,
                road::N00,
                (0.5 / a.dx).min(8.0),
                &a.tracks,
                a.rho,
                a.seed,
            );
            a.tracks.iter().zip(ps).map(|(y, p)| (format!("z_y{y:+}"), p)).collect()
        }
        RoadModelArg::Eq84 => {
            let n = (a.length / (a.speed * a.dt)).round() as usize + 1;
            let (z, _) = road::filtered_white_noise(class, a.speed, a.dt, n, a.seed);
            vec![("z".to_owned(), Profile { dx_m: a.speed * a.dt, z_m: z })]
        }
    };
    let mut summary = Vec::new();
    for (name, p) in &tracks {
        let fs = 1.0 / p.dx_m;
        let seg = (p.z_m.len() / 8).clamp(64, 4096).next_power_of_two().min(p.z_m.len());
        let (n, psd) = signal::welch(&p.z_m, fs, seg);
        let fit = signal::loglog_fit(&n, &psd, 0.05, (fs / 4.0).min(2.0), road::N0);
        summary.push(serde_json::json!({
            "track": name, "samples": p.z_m.len(), "dx_m": p.dx_m, "rms_m": signal::rms(&p.z_m),
            "gd_n0_estimated_m3": fit.map(|f| f.1), "psd_slope": fit.map(|f| f.0), "gd_n0_class_m3": class.gd_n0(),
        }));
    }
    if let Some(out) = &a.out {
        road::write_profile_csv(out, &tracks)?;
    }
    let res = serde_json::json!({"class": class.letter().to_string(), "model": format!("{:?}", a.model).to_lowercase(), "length_m": a.length, "seed": a.seed, "speed_m_s": a.speed, "file": a.out, "tracks": summary});
    if g.json {
        print_json(&res)?;
    } else {
        for s in &summary {
            println!(
                "class {} track {}: {} samples, RMS {:.2} mm, Welch Gd(n0) {:.1}e-6 m³ (class {:.0}e-6), slope {:.2}",
                class.letter(),
                s["track"].as_str().unwrap_or(""),
                s["samples"],
                s["rms_m"].as_f64().unwrap_or(f64::NAN) * 1e3,
                s["gd_n0_estimated_m3"].as_f64().unwrap_or(f64::NAN) * 1e6,
                class.gd_n0() * 1e6,
                s["psd_slope"].as_f64().unwrap_or(f64::NAN)
            );
        }
        if let Some(o) = &a.out {
            println!("wrote {}", o.display());
        }
    }
    Ok(())
}

// --------------------------------------------------------------------------------------- comfort

pub fn comfort(a: ComfortArgs, g: &mut Global) -> Result<(), Failure> {
    let w = a.weighting;
    let rec = comfort::read_acceleration_csv(&a.input, a.column.as_deref())?;
    let fs = 1.0 / rec.dt_s;
    let aw = comfort::weight(&rec.values, fs, w)?;
    let m = comfort::metrics(&aw, fs);
    let unweighted = signal::rms(&rec.values);
    let res = serde_json::json!({"file": a.input, "column": rec.name, "weighting": w.to_string(), "samples": rec.values.len(), "sample_rate_hz": fs, "duration_s": rec.dt_s * rec.values.len() as f64, "rms_unweighted_m_s2": unweighted, "assumed_units": rec.assumed_units, "metrics": m});
    for u in &rec.assumed_units {
        eprintln!("warning: {}: no unit in the header, assumed {u}", a.input.display());
    }
    if g.json {
        print_json(&res)?;
    } else {
        println!(
            "{} [{}], {} samples at {:.1} Hz, weighting {:?}",
            a.input.display(),
            rec.name,
            rec.values.len(),
            fs,
            w
        );
        println!("  a_w (weighted RMS)  {:.4} m/s²   (unweighted RMS {:.4} m/s²)", m.aw_rms, unweighted);
        println!("  VDV                 {:.4} m/s^1.75", m.vdv);
        println!("  crest factor        {:.3}", m.crest_factor);
        println!("  MTVV (1 s)          {:.4} m/s²", m.mtvv);
    }
    Ok(())
}

// -------------------------------------------------------------------------------------- simulate

/// Most integration steps one run may take (`--duration / --dt`): 5e7 steps hold about 1.6 GB
/// of road and states.
const MAX_SAMPLES_PER_RUN: f64 = 5e7;
/// Fastest vehicle speed accepted [m/s] (720 km/h: beyond any road vehicle).
const MAX_SPEED_M_S: f64 = 200.0;
/// Most runs (road realisations × speeds × classes) one sweep may list unless `--max-runs`
/// raises it (the CLI's default).
pub(crate) const DEFAULT_MAX_RUNS: f64 = 1e7;

struct Setup {
    controllers: Vec<ControllerKind>,
    classes: Vec<RoadClass>,
    damper: DamperModel,
    control: ControlParams,
    integrator: Integrator,
    tyre: TyreContact,
}

fn setup(a: &SimulateArgs) -> Result<Setup, Failure> {
    if !(a.dt > 0.0) || !(a.duration > a.warmup + 16.0 * a.dt) || a.warmup < 0.0 || !a.duration.is_finite() {
        return Err(bad("need --dt > 0 and a finite --duration longer than --warmup"));
    }
    // the work is estimated before anything is allocated: each run holds its road and its
    // states at every step
    let samples = a.duration / a.dt;
    if samples > MAX_SAMPLES_PER_RUN {
        return Err(bad(format!(
            "--duration {} s at --dt {} s: {samples:.3e} steps per run, limit {MAX_SAMPLES_PER_RUN:e}; shorten \
                --duration or raise --dt",
            a.duration, a.dt
        )));
    }
    if a.speed.iter().any(|v| !(*v > 0.0 && *v <= MAX_SPEED_M_S)) {
        return Err(bad(format!("--speed: expected speeds in (0, {MAX_SPEED_M_S}] m/s, found {:?}", a.speed)));
    }
    let runs = a.realisations as f64 * a.speed.len() as f64 * a.class.len().max(1) as f64;
    if !(a.max_runs >= 1.0) {
        return Err(bad(format!("--max-runs {}: expected at least 1", a.max_runs)));
    }
    if runs > a.max_runs {
        return Err(bad(format!(
            "{runs:.3e} runs (classes × speeds × realisations), limit {:e} (--max-runs, default {DEFAULT_MAX_RUNS:e}): run the sweep in parts with --seed \
             (each part's first road seed) and fewer --realisations, or raise --max-runs on a machine with about {:.1} GB for the job list",
            a.max_runs,
            runs * 64.0 / 1e9
        )));
    }
    if a.realisations == 0 {
        return Err(bad("--realisations must be at least 1"));
    }
    if !(a.i_max > 0.0) || !(a.tau > 0.0) || a.viscous < 0.0 || !(a.stroke_frequency > 0.0) {
        return Err(bad("--i-max, --tau and --stroke-frequency must be positive and --viscous non-negative"));
    }
    let damper = if let Some(path) = &a.damper_model {
        let saved = mrlab_damper::saved::SavedModel::load(path).map_err(Failure::bad_input)?;
        match saved.fitted {
            mrlab_damper::saved::Fitted::Parametric(id) => {
                let label = format!("{} ({})", id.model.name(), path.display());
                DamperModel::Fitted(Box::new(
                    FittedDamper::new(*id, saved.command_range, 1.0, a.tau, label)
                        .map_err(|e| bad(format!("{}: {e}", path.display())))?,
                ))
            }
            mrlab_damper::saved::Fitted::Svr(_) => {
                return Err(bad(format!(
                    "{}: a support-vector model has no states to simulate in a vehicle; save a parametric model \
                        (spencer, bouc-wen, ...)",
                    path.display()
                )));
            }
        }
    } else {
        thesis::InLoopDamper {
            kind: a.damper,
            mode: a.damper_mode,
            stroke_frequency_hz: a.stroke_frequency,
            viscous_n_s_m: a.viscous,
            i_max_a: a.i_max,
            tau_s: a.tau,
        }
        .build()
    };
    Ok(Setup {
        tyre: a.tyre,
        controllers: crate::cli::OneOrAll::resolve(&a.controller),
        classes: a.class.clone(),
        damper,
        control: ControlParams::thesis(thesis::RULES_8_3, thesis::PID_8_4),
        integrator: a.integrator,
    })
}

pub fn simulate(c: SimulateCommand, g: &mut Global) -> Result<(), Failure> {
    match c {
        SimulateCommand::QuarterCar(a) => run_sim(a, false, g),
        SimulateCommand::ThreeWheeler(a) => run_sim(a, true, g),
        SimulateCommand::Merge(a) => merge(a, g),
    }
}

/// A measured road as per-wheel time series at `speed`.
fn measured_road(a: &SimulateArgs, three: bool, speed: f64) -> Result<Option<(String, RoadInput)>, Failure> {
    let tw = ThreeWheeler::table_8_6();
    let delay = if three { tw.wheelbase_m() } else { 0.0 };
    let (name, profiles): (String, Vec<Profile>) = if let Some(p) = &a.road_csv {
        let cols = road::read_profile_csv(p)?;
        let prof: Vec<Profile> = cols.into_iter().map(|(_, p)| road::detrended(&p)).collect();
        let prof = if three && prof.len() >= 3 {
            prof[..3].to_vec()
        } else if three {
            vec![prof[0].clone(); 3]
        } else {
            vec![prof[0].clone()]
        };
        (path_segment(&p.file_stem().map(|s| s.to_string_lossy().into_owned()).unwrap_or_default()), prof)
    } else if let Some(p) = &a.road_crg {
        let crg = road::read_crg(p)?;
        let ys: Vec<f64> = if three { tw.track_y_m().to_vec() } else { vec![0.0] };
        let prof = ys.iter().map(|y| crg.track(*y).map(|t| road::detrended(&t))).collect::<Result<Vec<_>, _>>()?;
        (path_segment(&p.file_stem().map(|s| s.to_string_lossy().into_owned()).unwrap_or_default()), prof)
    } else {
        return Ok(None);
    };
    let len = profiles.iter().map(Profile::length_m).fold(f64::INFINITY, f64::min) - delay;
    if len <= 0.0 {
        return Err(bad("the measured road is shorter than the wheelbase"));
    }
    let n = (len / speed / a.dt) as usize;
    if n < 32 {
        return Err(bad(format!("the measured road gives only {n} samples at {speed} m/s and dt {} s", a.dt)));
    }
    let z_m = profiles
        .iter()
        .enumerate()
        .map(|(j, p)| p.to_time(speed, a.dt, n, if three && j == 0 { delay } else { 0.0 }).0)
        .collect();
    Ok(Some((format!("{name}_{}ms", speed), RoadInput { dt_s: a.dt, z_m })))
}

/// The sweep the arguments describe (random roads; the three-wheeler on correlated tracks).
fn sweep_spec(a: &SimulateArgs, s: &Setup, three: bool) -> SweepSpec {
    SweepSpec {
        vehicle: if three {
            Vehicle::ThreeWheeler(ThreeWheeler::table_8_6())
        } else {
            Vehicle::QuarterCar(QuarterCar::TABLE_8_5)
        },
        road: if three { RoadModel::Harmonic { rho: 2.0 } } else { RoadModel::FilteredWhiteNoise },
        classes: s.classes.clone(),
        speeds_m_s: a.speed.clone(),
        controllers: s.controllers.clone(),
        first_seed: a.seed,
        realisations: a.realisations,
        duration_s: a.duration,
        dt_s: a.dt,
        warmup_s: a.warmup,
        control: s.control.clone(),
        damper: s.damper.clone(),
        integrator: s.integrator,
        tyre: s.tyre,
    }
}

fn run_sim(a: SimulateArgs, three: bool, g: &mut Global) -> Result<(), Failure> {
    let s = setup(&a)?;
    let sweep = a.realisations > 1 || a.shard.is_some() || a.out.is_some();
    if sweep {
        if a.road_csv.is_some() || a.road_crg.is_some() {
            return Err(bad(
                "Monte Carlo sweeps run on random roads; drop --road-csv/--road-crg or --realisations/--shard/--out",
            ));
        }
        if a.rrd.is_some() || a.connect.is_some() || a.spawn {
            return Err(bad("--rrd, --connect and --spawn record single runs; drop them for sweeps"));
        }
        let shard = super::shard_arg(a.shard.as_deref())?;
        let spec = sweep_spec(&a, &s, three);
        let n_jobs = spec.jobs().iter().filter(|j| shard.holds(j.index)).count();
        if n_jobs == 0 {
            return Err(bad(format!(
                "shard {}/{} holds no jobs: the sweep has {} (classes × speeds × realisations); use at most that many \
                    shards",
                shard.index,
                shard.count,
                spec.jobs().len()
            )));
        }
        g.progress.start("simulating", Some(n_jobs as u64));
        let mut last = 0;
        let r = montecarlo::run(&spec, shard, a.threads, &mut |d, _| {
            g.progress.advance((d - last) as u64);
            last = d;
        })?;
        g.progress.finish();
        if let Some(out) = &a.out {
            let text = serde_json::to_string_pretty(&r).context("serialising results")?;
            mrlab_core::write_atomic(out, text.as_bytes()).with_context(|| format!("writing {}", out.display()))?;
        }
        return report_sweep(&r, a.out.as_deref(), g);
    }
    // single runs: every controller on the same road
    let car = QuarterCar::TABLE_8_5;
    let tw = ThreeWheeler::table_8_6();
    let speed = a.speed[0];
    let class = s.classes[0];
    let (road_name, road) = match measured_road(&a, three, speed)? {
        Some(r) => r,
        None => {
            let spec = SweepSpec {
                classes: vec![class],
                speeds_m_s: vec![speed],
                realisations: 1,
                ..sweep_spec(&a, &s, three)
            };
            (
                format!("{}_{}ms", class.letter(), speed),
                spec.road_input(&montecarlo::Job { index: 0, class, speed_m_s: speed, seed: a.seed }),
            )
        }
    };
    let warmup = if a.road_csv.is_some() || a.road_crg.is_some() { 0.0 } else { a.warmup };
    let live = match (&a.connect, a.spawn) {
        (Some(u), _) => Some(mrlab_trace::Live::Connect(u.clone())),
        (None, true) => Some(mrlab_trace::Live::Spawn),
        (None, false) => None,
    };
    if live.is_some() && a.rrd.is_none() {
        return Err(bad("--connect and --spawn stream the recording that --rrd FILE writes: give --rrd too"));
    }
    let mut writer = match &a.rrd {
        Some(p) => Some(
            mrlab_trace::RrdWriter::create_live(p, "mrlab_simulate", 1, live.as_ref())
                .map_err(|e| bad(e.to_string()))?,
        ),
        None => None,
    };
    let mut results = Vec::new();
    for k in &s.controllers {
        let rs = RunSettings {
            controller: *k,
            control: s.control.clone(),
            damper: s.damper.clone(),
            integrator: s.integrator,
            warmup_s: warmup,
            tyre: s.tyre,
        };
        let obs: &mut dyn TraceObserver = match writer.as_mut() {
            Some(w) => w,
            None => &mut NullTrace,
        };
        let vehicle = if three { "three_wheeler" } else { "quarter_car" };
        let entity = format!("{vehicle}/{road_name}/{}", k.name());
        let m = if three {
            serde_json::to_value(three_wheeler::simulate(&tw, &road, &rs, &entity, obs)?.metrics)
        } else {
            serde_json::to_value(quarter::simulate(&car, &road, &rs, &entity, obs)?.metrics)
        }
        .context("serialising metrics")?;
        results.push(serde_json::json!({"controller": k.name(), "entity": entity, "metrics": m}));
    }
    if let Some(w) = writer {
        w.finish().context("writing the recording")?;
    }
    let res = serde_json::json!({"vehicle": if three { "three-wheeler" } else { "quarter-car" }, "road": road_name, "speed_m_s": speed, "samples": road.len(), "dt_s": a.dt, "damper": s.damper.name(), "damper_i_max": s.damper.i_max(), "runs": results, "rrd": a.rrd});
    if g.json {
        print_json(&res)?;
    } else {
        println!(
            "{} on {road_name}, {} samples at dt {} s",
            if three { "three-wheeler" } else { "quarter car" },
            road.len(),
            a.dt
        );
        println!(
            "{:<16} {:>12} {:>12} {:>14} {:>14} {:>10}",
            "controller", "RMS acc", "Wk a_w", "RMS travel mm", "road hold. mm", "peak Hz"
        );
        for r in &results {
            let m = if three { &r["metrics"]["ride"] } else { &r["metrics"] };
            let f = |k: &str| m[k].as_f64().unwrap_or(f64::NAN);
            println!(
                "{:<16} {:>12.4} {:>12.4} {:>14.3} {:>14.3} {:>10.2}",
                r["controller"].as_str().unwrap_or(""),
                f("rms_acc_m_s2"),
                f("aw_rms_m_s2"),
                f("rms_travel_m") * 1e3,
                f("rms_road_holding_m") * 1e3,
                f("acc_peak_hz")
            );
        }
        if let Some(p) = &a.rrd {
            println!("traces: {} (open with `mrlab view {}`)", p.display(), p.display());
        }
    }
    Ok(())
}

fn report_sweep(r: &SweepResult, file: Option<&std::path::Path>, g: &mut Global) -> Result<(), Failure> {
    let reference = if r.spec.controllers.contains(&ControllerKind::Passive) {
        ControllerKind::Passive
    } else {
        r.spec.controllers[0]
    };
    let sums = montecarlo::summarize(r, reference);
    if g.json {
        print_json(
            &serde_json::json!({"complete": r.is_complete(), "shards": r.shards, "shard_count": r.shard_count, "records": r.records.len(), "reference": reference.name(), "file": file, "summary": sums}),
        )?;
    } else {
        println!(
            "{} records from shard(s) {:?} of {}{}",
            r.records.len(),
            r.shards,
            r.shard_count,
            if r.is_complete() { "" } else { " (incomplete: merge the other shards for the full sweep)" }
        );
        println!(
            "{:<6} {:>6} {:<16} {:>20} {:>22} {:>20}",
            "class", "speed", "controller", "RMS acc [m/s²]", "acc. red. vs ref [%]", "road-hold. red. [%]"
        );
        for s in &sums {
            println!(
                "{:<6} {:>6} {:<16} {:>20} {:>22} {:>20}",
                s.class.letter(),
                s.speed_m_s,
                s.controller.name(),
                pm(s.rms_acc.mean, s.rms_acc.ci95, 4),
                pm(s.acc_reduction_pct.mean, s.acc_reduction_pct.ci95, 1),
                pm(s.holding_reduction_pct.mean, s.holding_reduction_pct.ci95, 1)
            );
        }
    }
    Ok(())
}

/// `mean ± ci95`, or the mean alone where the interval does not exist (one realisation).
fn pm(mean: f64, ci95: f64, digits: usize) -> String {
    if ci95.is_finite() { format!("{mean:.digits$} ± {ci95:.digits$}") } else { format!("{mean:.digits$}") }
}

fn merge(a: MergeArgs, g: &mut Global) -> Result<(), Failure> {
    let mut parts = Vec::new();
    for p in &a.parts {
        let text = std::fs::read_to_string(p)
            .with_context(|| format!("reading {}", p.display()))
            .map_err(Failure::bad_input)?;
        let r: SweepResult = serde_json::from_str(&text).map_err(|e| {
            bad(format!(
                "{}: not a sweep result written by `mrlab simulate ... --out` (line {}, column {}: {e})",
                p.display(),
                e.line(),
                e.column()
            ))
        })?;
        parts.push(r);
    }
    let m = montecarlo::merge(&parts)?;
    if !m.is_complete() && !a.allow_partial {
        let missing: Vec<String> =
            (1..=m.shard_count).filter(|i| !m.shards.contains(i)).map(|i| format!("{i}/{}", m.shard_count)).collect();
        return Err(bad(format!(
            "the shards cover {} of {} parts of the sweep (missing {}); merge all of them, or pass --allow-partial",
            m.shards.len(),
            m.shard_count,
            missing.join(", ")
        )));
    }
    if let Some(out) = &a.out {
        let text = serde_json::to_string_pretty(&m).context("serialising")?;
        mrlab_core::write_atomic(out, text.as_bytes()).with_context(|| format!("writing {}", out.display()))?;
    }
    report_sweep(&m, a.out.as_deref(), g)
}

// ------------------------------------------------------------------------------------------ view

pub fn view(a: ViewArgs, g: &mut Global) -> Result<(), Failure> {
    if !a.file.is_file() {
        return Err(bad(format!("{}: no such recording", a.file.display())));
    }
    // check it is a recording before handing it to the viewer
    let summary = mrlab_trace::read_summary(&a.file)?;
    let viewer = std::env::var_os("PATH")
        .and_then(|paths| std::env::split_paths(&paths).map(|d| d.join("rerun")).find(|p| p.is_file()));
    match viewer {
        Some(bin) => {
            let status = std::process::Command::new(&bin)
                .arg(&a.file)
                .status()
                .with_context(|| format!("starting {}", bin.display()))?;
            if !status.success() {
                return Err(anyhow::anyhow!("the rerun viewer exited with {status}").into());
            }
            Ok(())
        }
        None => {
            if g.json {
                print_json(&serde_json::json!({"file": a.file, "entities": summary.samples, "viewer": null}))?;
            }
            Err(anyhow::anyhow!(
                "{} holds {} time series ({} samples); the rerun viewer is not installed. Install it with `pip install \
                    rerun-sdk==0.36.3` (or `cargo install rerun-cli --version 0.36.3 --locked`), then run `rerun {}` \
                    or `mrlab view {}` again.",
                a.file.display(),
                summary.samples.len(),
                summary.samples.values().sum::<usize>(),
                a.file.display(),
                a.file.display()
            )
            .into())
        }
    }
}
