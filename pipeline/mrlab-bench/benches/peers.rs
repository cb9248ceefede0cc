//! `cargo bench -p mrlab-bench`: the Rust side of the peer benchmarks. Each case runs a fixed
//! workload repeatedly and prints one JSON line `{"case": ..., "median_s": ..., ...}`; the
//! Python peers (`peers/*.py`) run the same workloads and `run.sh` prints both side by side.
//!
//! Inputs are generated deterministically here and by the peers from the same formulas, or read
//! from `datasets/` (Table 4.7).

use std::hint::black_box;
use std::time::Instant;

use mrlab_doe::anova::{SsType, anova};
use mrlab_doe::model::{ModelSpec, model_matrix};
use mrlab_doe::regress::fit;
use mrlab_fit::rheology::{FlowFitSettings, FlowModel, Residuals, fit_flow_curve};
use mrlab_optim::Bounds;
use mrlab_optim::pso::{PsoSettings, pso};

/// Median wall time of `reps` calls after `warm` warm-up calls.
fn time(warm: usize, reps: usize, mut f: impl FnMut()) -> f64 {
    for _ in 0..warm {
        f();
    }
    let mut t: Vec<f64> = (0..reps)
        .map(|_| {
            let s = Instant::now();
            f();
            s.elapsed().as_secs_f64()
        })
        .collect();
    t.sort_by(f64::total_cmp);
    t[t.len() / 2]
}

fn main() {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    // --- quadratic fit + ANOVA of the 27-run Table 4.7 design
    let t = mrlab_ingest::read_raw_table(&root.join("datasets/thesis/table_4_7_doe_fluid.csv")).expect("Table 4.7");
    let p = root.join("datasets/thesis/table_4_7_doe_fluid.csv");
    let cols: Vec<Vec<f64>> =
        ["gap_mm", "particle_pct", "current_a"].iter().map(|c| t.column(&p, c).expect("column")).collect();
    let y = t.column(&p, "shear_stress_pa").expect("response");
    let rows: Vec<Vec<f64>> = (0..y.len()).map(|i| cols.iter().map(|c| c[i]).collect()).collect();
    let names: Vec<String> = vec!["h".into(), "P".into(), "C".into()];
    let terms = ModelSpec::Quadratic.terms(3);
    let mut last_f = 0.0;
    let med = time(50, 2000, || {
        let (x, r) = model_matrix(&terms, &rows, None, &names).expect("matrix");
        let cn: Vec<String> = terms.iter().map(|t| t.name(&names)).collect();
        let f = fit(&x, &y, &terms, &r, &cn, 0.95).expect("fit");
        let a = anova(&f, &x, &rows, SsType::Partial).expect("anova");
        last_f = black_box(a.rows[0].f);
    });
    println!("{}", serde_json::json!({"case": "doe_quadratic_anova_27", "median_s": med, "model_f": last_f}));
    // --- Bingham and Herschel-Bulkley fits of a 50-point flow curve (same formula as the peer)
    let g: Vec<f64> = (0..50).map(|i| 10f64.powf(-2.0 + 4.0 * i as f64 / 49.0)).collect();
    let tau: Vec<f64> = g
        .iter()
        .enumerate()
        .map(|(i, x)| (1200.0 + 4.0 * x.powf(0.8)) * (1.0 + 0.01 * ((i * 7919 % 13) as f64 - 6.0) / 6.0))
        .collect();
    for (case, model) in [("flow_bingham_50", FlowModel::Bingham), ("flow_hb_50", FlowModel::HerschelBulkley)] {
        let s = FlowFitSettings { model, residuals: Residuals::Absolute, rate_window: (0.0, f64::INFINITY) };
        let mut p0 = 0.0;
        let med = time(50, 2000, || {
            let f = fit_flow_curve(&g, &tau, &s).expect("fit");
            p0 = black_box(f.report.params[0]);
        });
        println!("{}", serde_json::json!({"case": case, "median_s": med, "tau_y": p0}));
    }
    // --- PSO 100 particles x 1000 iterations on the Table 4.6 shear stress (maximised)
    let c = [44468.49, 2561.72, -3026.73, 108.92, -116.71, -1634.89, 81.46, 934.58, 51.41, 217.35];
    let f = |x: &[f64]| -mrlab_doe::model::quadratic_3(&c, x);
    let b = Bounds::new(vec![0.25, 25.0, 0.5], vec![1.0, 35.0, 2.0]).expect("bounds");
    let mut best = 0.0;
    let med = time(2, 15, || {
        let r = pso(&f, &b, &PsoSettings::appendix_b(7), &mut ()).expect("pso");
        best = black_box(-r.f);
    });
    println!("{}", serde_json::json!({"case": "pso_100x1000_table46", "median_s": med, "best": best}));
    vehicle(&root);
    damper(&root);
}

/// Spencer's model over a 10 s, 10 kHz record (vs scipy solve_ivp), and one per-test Bouc-Wen
/// identification, global search + local least squares (vs scipy differential_evolution +
/// least_squares), on a record written to CSV so the peer fits the same samples.
fn damper(root: &std::path::Path) {
    use mrlab_damper::analysis::{AnalysisSettings, analyze};
    use mrlab_damper::identify::{IdentifySettings, identify};
    use mrlab_damper::integrate::{ParamMap, Scheme, SimInput, forces};
    use mrlab_damper::model::{Layout, ModelKind};
    use mrlab_damper::{Command, CommandKind, RawRig, RigRecord};
    let dir = root.join("target/bench");
    std::fs::create_dir_all(&dir).expect("bench dir");
    // --- Spencer, 10 mm at 2 Hz, 10 s sampled at 10 kHz
    let (fs, f_hz, xa) = (10_000.0, 2.0, 0.01);
    let w = 2.0 * std::f64::consts::PI * f_hz;
    let n = (10.0 * fs) as usize + 1;
    let x: Vec<f64> = (0..n).map(|k| xa * (w * k as f64 / fs).sin()).collect();
    let v: Vec<f64> = (0..n).map(|k| xa * w * (w * k as f64 / fs).cos()).collect();
    let a = vec![0.0; n];
    // alpha, c0, c1, k0, k1, A, r, n, f0 (SI)
    let theta = [700.0, 4000.0, 40000.0, 20000.0, 500.0, 3000.0, 0.2, 2.0, 0.0];
    let layout = Layout::per_test(ModelKind::Spencer);
    let ranges = vec![(f64::NEG_INFINITY, f64::INFINITY); layout.n_params];
    let pm = ParamMap { layout: &layout, theta: &theta, ranges: &ranges };
    let model = ModelKind::Spencer.dynamics();
    let inp = SimInput { dt: 1.0 / fs, x: &x, v: &v, a: &a, u: &[0.5] };
    let mut out = Vec::new();
    let med = time(2, 10, || {
        out = black_box(forces(model.as_ref(), &pm, &inp, Scheme::Auto).0);
    });
    let rms = (out.iter().map(|f| f * f).sum::<f64>() / n as f64).sqrt();
    let mut csv = String::from("t,F\n");
    for (k, f) in out.iter().enumerate().step_by(10) {
        csv.push_str(&format!("{},{f:e}\n", k as f64 / fs));
    }
    std::fs::write(dir.join("spencer_bench.csv"), csv).expect("spencer csv");
    println!("{}", serde_json::json!({"case": "spencer_10s_10khz", "median_s": med, "rms_force": rms}));
    // --- Bouc-Wen identification on 6 cycles of 10 mm / 1 Hz at 1 kHz with 1 N noise
    let (fs, f_hz) = (1000.0, 1.0);
    let w = 2.0 * std::f64::consts::PI * f_hz;
    let n = (6.0 * fs) as usize + 1;
    let t: Vec<f64> = (0..n).map(|k| k as f64 / fs).collect();
    let x: Vec<f64> = t.iter().map(|t| xa * (w * t).sin()).collect();
    let v: Vec<f64> = t.iter().map(|t| xa * w * (w * t).cos()).collect();
    let a0 = vec![0.0; n];
    let truth = [800.0, 2000.0, 150.0, 3000.0, 0.5, 1.5, 5.0];
    let bl = Layout::per_test(ModelKind::BoucWen);
    let br = vec![(f64::NEG_INFINITY, f64::INFINITY); bl.n_params];
    let bpm = ParamMap { layout: &bl, theta: &truth, ranges: &br };
    let bw = ModelKind::BoucWen.dynamics();
    let clean = forces(
        bw.as_ref(),
        &bpm,
        &SimInput { dt: 1.0 / fs, x: &x, v: &v, a: &a0, u: &[0.5] },
        Scheme::Rk4 { substeps: 8 },
    )
    .0;
    // deterministic noise (same LCG in the peer is not needed: the peer reads the CSV)
    let mut s: u64 = 7;
    let f: Vec<f64> = clean
        .iter()
        .map(|c| {
            let mut acc = 0.0;
            for _ in 0..12 {
                s = s.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
                acc += (s >> 11) as f64 / (1u64 << 53) as f64;
            }
            c + (acc - 6.0)
        })
        .collect();
    let mut csv = String::from("t,x,v,F\n");
    for k in 0..n {
        csv.push_str(&format!("{},{:e},{:e},{:e}\n", t[k], x[k], v[k], f[k]));
    }
    std::fs::write(dir.join("bw_bench.csv"), csv).expect("bw csv");
    let rec = RigRecord::new(RawRig {
        id: "bench".into(),
        source: "bench".into(),
        t_s: Some(t),
        x_m: Some(x),
        v_m_s: Some(v),
        f_n: Some(f),
        command: Some(Command::Constant { value: 0.5, kind: CommandKind::Current }),
        ..RawRig::default()
    })
    .expect("record");
    let an = analyze(&rec, &AnalysisSettings::default()).expect("analysis");
    let mut nrmse = 0.0;
    let med = time(1, 5, || {
        let id = identify(
            ModelKind::BoucWen,
            Layout::per_test(ModelKind::BoucWen),
            &[(&rec, Some(&an))],
            &IdentifySettings::default(),
            None,
            &mut (),
        )
        .expect("fit");
        nrmse = black_box(id.median_nrmse());
    });
    println!("{}", serde_json::json!({"case": "bw_identify_per_test", "median_s": med, "nrmse": nrmse}));
}

/// Quarter car with the fuzzy controller, 100 s at 1 kHz on a class D road written to CSV (so
/// the scipy peer integrates the same road), and the Monte Carlo scaling from 1 to 2 threads.
fn vehicle(root: &std::path::Path) {
    use mrlab_vehicle::control::{ControlParams, ControllerKind};
    use mrlab_vehicle::damper::PolyDamper;
    use mrlab_vehicle::montecarlo::{self, RoadModel, Shard, SweepSpec, Vehicle};
    use mrlab_vehicle::quarter::{self, Integrator, QuarterCar, RoadInput, RunSettings};
    use mrlab_vehicle::road::{self, RoadClass};
    use mrlab_vehicle::thesis;
    let dt = 1e-3;
    let n = 100_001;
    let (z, _) = road::filtered_white_noise(RoadClass::D, 20.0, dt, n, 42);
    let dir = root.join("target/bench");
    std::fs::create_dir_all(&dir).expect("bench dir");
    let mut csv = String::from("t,z\n");
    for (k, v) in z.iter().enumerate() {
        csv.push_str(&format!("{},{v:e}\n", k as f64 * dt));
    }
    std::fs::write(dir.join("road_bench.csv"), csv).expect("road csv");
    let car = QuarterCar::TABLE_8_5;
    let control = ControlParams::thesis(thesis::RULES_8_3, thesis::PID_8_4);
    // the tanh-viscous reading: the scipy peer integrates the same force law
    let damper = PolyDamper::table_8_1(thesis::SHEAR_8_1);
    let s = RunSettings {
        controller: ControllerKind::Fuzzy,
        control: control.clone(),
        damper: damper.into(),
        integrator: Integrator::Rk4,
        warmup_s: 0.0,
        tyre: mrlab_vehicle::quarter::TyreContact::Bilateral,
    };
    let road_in = RoadInput { dt_s: dt, z_m: vec![z] };
    let mut rms = 0.0;
    let med = time(1, 7, || {
        let r = quarter::simulate(&car, &road_in, &s, "", &mut mrlab_core::trace::NullTrace).expect("sim");
        rms = black_box(r.metrics.rms_acc_m_s2);
    });
    println!("{}", serde_json::json!({"case": "quarter_fuzzy_100s_1khz", "median_s": med, "rms_acc": rms}));
    // Monte Carlo: 1000 realisations, fuzzy and passive, 10 s each
    let spec = SweepSpec {
        vehicle: Vehicle::QuarterCar(car),
        road: RoadModel::FilteredWhiteNoise,
        classes: vec![RoadClass::D],
        speeds_m_s: vec![20.0],
        controllers: vec![ControllerKind::Passive, ControllerKind::Fuzzy],
        first_seed: 1,
        realisations: 1000,
        duration_s: 10.0,
        dt_s: dt,
        tyre: mrlab_vehicle::quarter::TyreContact::Bilateral,
        warmup_s: 1.0,
        control,
        damper: damper.into(),
        integrator: Integrator::Rk4,
    };
    let mut t = [0.0; 2];
    for (i, threads) in [1usize, 2].into_iter().enumerate() {
        t[i] = time(0, 3, || {
            let r = montecarlo::run(&spec, Shard::ALL, threads, &mut |_, _| {}).expect("mc");
            black_box(r.records.len());
        });
    }
    println!(
        "{}",
        serde_json::json!({"case": "mc_1000x2_10s", "median_s": t[0], "median_2_threads_s": t[1], "scaling_1_to_2": t[0] / t[1], "cores": std::thread::available_parallelism().map_or(1, |n| n.get())})
    );
    // --- chapter 7: the full 0.1-0.5 A x 1-3 Hz sweep of the three damper types (75 cases,
    // 5 cycles of 400 samples each, exact gap-flow solution at every sample)
    let dampers: Vec<_> =
        mrlab_flow::damper::Mode::ALL.iter().map(|&m| mrlab_flow::config::preset(m).expect("preset")).collect();
    let settings = mrlab_flow::damper::SimSettings { cycles: 5, steps_per_cycle: 400 };
    let mut energy = 0.0;
    let med = time(0, 3, || {
        let mut e = 0.0;
        for d in &dampers {
            for i in [0.1, 0.2, 0.3, 0.4, 0.5] {
                for f in [1.0, 1.5, 2.0, 2.5, 3.0] {
                    let s = d
                        .simulate(
                            &mrlab_flow::damper::Excitation { amplitude_m: 0.01, frequency_hz: f, current_a: i },
                            &settings,
                        )
                        .expect("simulate");
                    e += s.energy_per_cycle_j;
                }
            }
        }
        energy = black_box(e);
    });
    println!(
        "{}",
        serde_json::json!({"case": "flow_sweep_75x5", "median_s": med, "cases": 75, "cycles": 5, "samples_per_cycle": 400, "total_energy_j": energy})
    );
    // --- chapter 6: one non-linear magnetostatic solve on about 20 000 triangles (the chapter-7
    // piston at 0.5 mm), and the full 27-point design of Table 6.5 on model 3 with the chapter's
    // geometry and mesh rule as datasets/params/ch6/study.toml states them, one thread
    let piston = mrlab_magnetics::piston::Piston::thesis_ch7();
    let mut mesh = piston.default_mesh();
    mesh.h_fine_m = 0.5e-3;
    let ss = mrlab_magnetics::solve::SolveSettings::default();
    let (mut elements, mut newton) = (0, 0);
    let med = time(1, 5, || {
        let f = piston.field(0.4, &mesh, &ss).expect("solve");
        elements = black_box(f.elements);
        newton = f.iterations;
    });
    println!(
        "{}",
        serde_json::json!({"case": "magnetostatic_solve_20k", "median_s": med, "elements": elements, "newton_iterations": newton})
    );
    let m3 = mrlab_magnetics::piston::read(&root.join("datasets/params/ch6/model3.toml")).expect("model 3");
    let study: toml::Value =
        toml::from_str(&std::fs::read_to_string(root.join("datasets/params/ch6/study.toml")).expect("study.toml"))
            .expect("study.toml parses");
    let geo = |k: &str| {
        study
            .get("geometry")
            .and_then(|g| g.get(k))
            .and_then(toml::Value::as_float)
            .unwrap_or_else(|| panic!("study.toml: geometry.{k}"))
    };
    let (flange_m, gap_fraction, mesh_max_m) =
        (geo("flange_mm") * 1e-3, geo("mesh_gap_fraction"), geo("mesh_max_mm") * 1e-3);
    let t65 = std::fs::read_to_string(root.join("datasets/thesis/table_6_5_doe_magnetostatic.csv")).expect("Table 6.5");
    let runs: Vec<Vec<f64>> = t65
        .lines()
        .skip(1)
        .filter(|l| !l.starts_with('#'))
        .map(|l| l.split(',').skip(1).take(5).map(|v| v.parse::<f64>().expect("number")).collect())
        .collect();
    let (mut total_b, mut total_newton) = (0.0, 0);
    let med = time(0, 1, || {
        let (mut b, mut it) = (0.0, 0);
        for r in &runs {
            // current, turns, coil height, coil width, gap (Table 6.5's column order)
            let p = m3.with_coil(r[1], r[2] * 1e-3, r[3] * 1e-3, r[4] * 1e-3, flange_m);
            let mut m = p.default_mesh();
            m.h_fine_m = (p.gap_m * gap_fraction).min(mesh_max_m);
            let f = p.field(r[0], &m, &ss).expect("solve");
            b += f.gap_b_poles_t;
            it += f.iterations;
        }
        total_b = black_box(b);
        total_newton = it;
    });
    println!(
        "{}",
        serde_json::json!({"case": "doe_27_points_model3", "median_s": med, "runs": runs.len(), "sum_gap_b_t": total_b, "newton_iterations": total_newton})
    );
}
