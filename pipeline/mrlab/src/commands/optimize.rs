use anyhow::Context as _;
use mrlab_core::table::CsvTable;
use mrlab_doe::regress::FittedModel;
use mrlab_optim::Bounds;
use mrlab_optim::mopso::{MopsoSettings, compromise, knee, mopso};
use mrlab_optim::pso::{Boundary, PsoSettings, pso};
use mrlab_optim::verify::verify_minimum;

use super::Global;
use crate::cli::{MopsoArgs, Nsga2Args, OptimizeCommand, PsoArgs};
use crate::output::{BadInput, Failure, print_json};

pub fn run(c: OptimizeCommand, g: &mut Global) -> Result<(), Failure> {
    match c {
        OptimizeCommand::Pso(a) => run_pso(a, g),
        OptimizeCommand::Mopso(a) => run_mopso(a, g),
        OptimizeCommand::Nsga2(a) => run_nsga2(a, g),
    }
}

/// Hypervolume reference point of the ZDT problems (the usual (1.1, 1.1)).
const ZDT_REF: [f64; 2] = [1.1, 1.1];

fn run_nsga2(a: Nsga2Args, g: &mut Global) -> Result<(), Failure> {
    use mrlab_optim::nsga2::{Nsga2Settings, hypervolume_2d, nsga2};
    use mrlab_refdata::functions::zdt_front;
    let (which, f) = (a.problem.number(), a.problem.objectives());
    if !(2..=mrlab_optim::MAX_VARIABLES).contains(&a.variables) {
        return Err(Failure::bad_input(BadInput(format!(
            "--variables {}: ZDT problems need 2 to {}",
            a.variables,
            mrlab_optim::MAX_VARIABLES
        ))));
    }
    if a.evaluations < 2 * a.population {
        return Err(Failure::bad_input(BadInput(format!(
            "--evaluations {} is less than two populations of {}",
            a.evaluations, a.population
        ))));
    }
    let b = Bounds::new(vec![0.0; a.variables], vec![1.0; a.variables]).map_err(Failure::bad_input)?;
    let s = Nsga2Settings::with_evaluations(a.population, a.evaluations, a.seed);
    let obj = move |x: &[f64]| f(x).to_vec();
    let r = nsga2(&obj, None, &b, &s, &mut ()).map_err(Failure::bad_input)?;
    let hv = |pts: &[mrlab_optim::mopso::ParetoPoint]| {
        hypervolume_2d(&pts.iter().map(|p| p.f.clone()).collect::<Vec<_>>(), ZDT_REF)
    };
    let (hv_pop, hv_arch) = (hv(&r.front).map_err(Failure::bad_input)?, hv(&r.archive).map_err(Failure::bad_input)?);
    let exact = hypervolume_2d(&zdt_front(which, 200_001).iter().map(|p| p.to_vec()).collect::<Vec<_>>(), ZDT_REF)
        .map_err(Failure::bad_input)?;
    if let Some(p) = &a.out {
        let mut csv: String = (1..=a.variables).map(|k| format!("x{k},")).collect();
        csv.push_str("f1,f2\n");
        for q in &r.archive {
            csv.push_str(&q.x.iter().chain(&q.f).map(|v| format!("{v}")).collect::<Vec<_>>().join(","));
            csv.push('\n');
        }
        mrlab_core::write_atomic(p, csv.as_bytes()).with_context(|| format!("writing {}", p.display()))?;
    }
    if g.json {
        print_json(&serde_json::json!({
            "problem": a.problem.to_string(), "variables": a.variables, "evaluations": r.evaluations, "population": a.population, "generations": s.generations, "seed": a.seed,
            "reference_point": ZDT_REF, "hypervolume": hv_pop, "hypervolume_archive": hv_arch, "hypervolume_exact": exact,
            "front": r.front.iter().map(|p| &p.f).collect::<Vec<_>>(), "archive": r.archive.iter().map(|p| &p.f).collect::<Vec<_>>(),
        }))?;
        return Ok(());
    }
    println!(
        "NSGA-II on {} ({} variables): {} evaluations, population {}, {} generations, seed {}",
        a.problem.to_string().to_uppercase(),
        a.variables,
        r.evaluations,
        a.population,
        s.generations,
        a.seed
    );
    println!(
        "hypervolume (reference {ZDT_REF:?}): final population {hv_pop:.6} ({} points), all evaluated points \
            {hv_arch:.6} ({} points); exact front {exact:.6}",
        r.front.len(),
        r.archive.len()
    );
    println!(
        "  shortfall: population {:.3} %, archive {:.3} %",
        (exact - hv_pop) / exact * 100.0,
        (exact - hv_arch) / exact * 100.0
    );
    println!("{:>10} {:>10}", "f1", "f2");
    for p in &r.front {
        println!("{:>10.5} {:>10.5}", p.f[0], p.f[1]);
    }
    Ok(())
}

type Objective = Box<dyn Fn(&[f64]) -> f64>;

/// Thesis Table 4.6 (the regression functions of chapter 4) as shipped in `datasets/thesis/`.
const TABLE_4_6: &str = include_str!("../../../../datasets/thesis/table_4_6_regression.csv");
/// Thesis Table 4.4 (the factor ranges of chapter 4's design).
const TABLE_4_4: &str = include_str!("../../../../datasets/thesis/table_4_4_doe_ranges.csv");

/// A built-in thesis function or a model JSON; returns the function, its variables and default bounds.
fn objective(spec: &str) -> Result<(Objective, Vec<String>, Option<Bounds>), Failure> {
    if let Some(name) = spec.strip_prefix("thesis-") {
        let row = match name {
            "shear" => "shear_stress_Pa",
            "force" => "damping_force_N",
            _ => {
                return Err(Failure::bad_input(BadInput(format!(
                    "unknown built-in objective '{spec}': expected thesis-shear or thesis-force"
                ))));
            }
        };
        // the thesis's tables, compiled in: the built-in objectives work from any folder
        let t = CsvTable::parse(TABLE_4_6, "datasets/thesis/table_4_6_regression.csv").map_err(Failure::bad_input)?;
        let c = t.row_numbers(row).map_err(Failure::bad_input)?;
        let t44 = CsvTable::parse(TABLE_4_4, "datasets/thesis/table_4_4_doe_ranges.csv").map_err(Failure::bad_input)?;
        let b =
            Bounds::new(t44.num("lower").map_err(Failure::bad_input)?, t44.num("upper").map_err(Failure::bad_input)?)
                .map_err(Failure::bad_input)?;
        let f = move |x: &[f64]| mrlab_doe::model::quadratic_3(&c, x);
        return Ok((Box::new(f), vec!["h_mm".into(), "P_pct".into(), "C_A".into()], Some(b)));
    }
    let text = std::fs::read_to_string(spec).with_context(|| format!("reading model {spec}"))?;
    let v: serde_json::Value =
        serde_json::from_str(&text).map_err(|e| Failure::bad_input(BadInput(format!("{spec}: not JSON: {e}"))))?;
    let m: FittedModel = serde_json::from_value(v.get("model").cloned().unwrap_or(v)).map_err(|e| {
        Failure::bad_input(BadInput(format!(
            "{spec}: not a model written by mrlab doe fit --json / mrlab regress --json: {e}"
        )))
    })?;
    let vars = m.variables.clone();
    Ok((Box::new(move |x: &[f64]| m.predict(x)), vars, None))
}

fn parse_bounds(specs: &[String], default: Option<Bounds>, n: usize) -> Result<Bounds, Failure> {
    if specs.is_empty() {
        return default.ok_or_else(|| {
            Failure::bad_input(BadInput(format!("--bounds: give LO:HI for each of the {n} variables")))
        });
    }
    let mut lo = Vec::new();
    let mut hi = Vec::new();
    for s in specs {
        let (a, b) =
            s.split_once(':').ok_or_else(|| Failure::bad_input(BadInput(format!("bound '{s}': expected LO:HI"))))?;
        let finite = |x: &str| {
            x.trim()
                .parse::<f64>()
                .ok()
                .filter(|v| v.is_finite())
                .ok_or_else(|| Failure::bad_input(BadInput(format!("bound '{s}': expected finite LO:HI"))))
        };
        lo.push(finite(a)?);
        hi.push(finite(b)?);
    }
    if lo.len() != n {
        return Err(Failure::bad_input(BadInput(format!("{} bounds for {n} variables", lo.len()))));
    }
    Bounds::new(lo, hi).map_err(Failure::bad_input)
}

fn run_pso(a: PsoArgs, g: &mut Global) -> Result<(), Failure> {
    let spec = a
        .objective
        .clone()
        .or_else(|| a.model.as_ref().map(|p| p.display().to_string()))
        .ok_or_else(|| Failure::bad_input(BadInput("give --objective or --model".into())))?;
    let (f, vars, def) = objective(&spec)?;
    let bounds = parse_bounds(&a.bounds, def, vars.len())?;
    let sign = if a.maximize { -1.0 } else { 1.0 };
    let obj = |x: &[f64]| sign * f(x);
    let s = PsoSettings {
        particles: a.particles,
        iterations: a.iterations,
        w: a.w,
        w_damp: a.w_damp,
        c1: a.c1,
        c2: a.c2,
        velocity_clamp: a.velocity_clamp,
        boundary: Boundary::Clamp,
        seed: a.seed,
    };
    mrlab_core::Progress::start(&mut g.progress, "PSO", Some(a.iterations as u64));
    let r = pso(&obj, &bounds, &s, &mut g.progress).map_err(Failure::bad_input)?;
    mrlab_core::Progress::finish(&mut g.progress);
    let m = if vars.len() <= 3 {
        101
    } else if vars.len() <= 5 {
        21
    } else {
        5
    };
    let v = verify_minimum(&obj, &bounds, m, &mut ());
    let confirmed = (r.f - v.local_f).abs() <= 1e-6 * v.local_f.abs().max(1e-12);
    if g.json {
        print_json(
            &serde_json::json!({"variables": vars, "x": r.x, "value": sign * r.f, "evaluations": r.evaluations, "verification": {"grid_points": m, "grid_x": v.grid_x, "grid_value": sign * v.grid_f, "local_x": v.local_x, "local_value": sign * v.local_f, "confirmed": confirmed}, "settings": s}),
        )?;
    } else {
        println!(
            "PSO optimum {}: {}",
            vars.iter().zip(&r.x).map(|(n, x)| format!("{n} = {x:.6}")).collect::<Vec<_>>().join(", "),
            format_args!("value {:.6}", sign * r.f)
        );
        println!(
            "check: {m}-point grid {:.6}, Nelder-Mead {:.6} at {:?} -> {}",
            sign * v.grid_f,
            sign * v.local_f,
            v.local_x,
            if confirmed { "confirmed" } else { "PSO did NOT reach the verified optimum" }
        );
    }
    Ok(())
}

fn run_mopso(a: MopsoArgs, g: &mut Global) -> Result<(), Failure> {
    if a.objective.len() != 2 {
        return Err(Failure::bad_input(BadInput(format!(
            "give exactly two --objective flags, got {}",
            a.objective.len()
        ))));
    }
    let (f1, vars, def) = objective(&a.objective[0])?;
    let (f2, vars2, _) = objective(&a.objective[1])?;
    if vars != vars2 {
        return Err(Failure::bad_input(BadInput("the two objectives have different variables".into())));
    }
    let bounds = parse_bounds(&a.bounds, def, vars.len())?;
    let sign = if a.maximize { -1.0 } else { 1.0 };
    let both = |x: &[f64]| vec![sign * f1(x), sign * f2(x)];
    let mut s = MopsoSettings::new(a.seed);
    s.iterations = a.iterations;
    let front = mopso(&both, &bounds, &s, &mut ()).map_err(Failure::bad_input)?;
    let ci = compromise(&front).unwrap_or(0);
    let ki = knee(&front).unwrap_or(0);
    if let Some(p) = &a.out {
        let mut csv = format!("{},f1,f2\n", vars.join(","));
        for q in &front {
            csv.push_str(&format!(
                "{},{},{}\n",
                q.x.iter().map(|v| format!("{v}")).collect::<Vec<_>>().join(","),
                sign * q.f[0],
                sign * q.f[1]
            ));
        }
        mrlab_core::write_atomic(p, csv.as_bytes()).with_context(|| format!("writing {}", p.display()))?;
    }
    if g.json {
        print_json(
            &serde_json::json!({"variables": vars, "front": front.iter().map(|q| serde_json::json!({"x": q.x, "f": [sign * q.f[0], sign * q.f[1]]})).collect::<Vec<_>>(), "compromise": ci, "knee": ki}),
        )?;
    } else {
        println!("{} Pareto points", front.len());
        for (name, i) in [("compromise", ci), ("knee", ki)] {
            let q = &front[i];
            println!(
                "{name}: {} -> f1 {:.6}, f2 {:.6}",
                vars.iter().zip(&q.x).map(|(n, x)| format!("{n} = {x:.5}")).collect::<Vec<_>>().join(", "),
                sign * q.f[0],
                sign * q.f[1]
            );
        }
    }
    Ok(())
}
