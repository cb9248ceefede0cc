use std::path::Path;

use anyhow::Context as _;
use mrlab_doe::design::{
    DesignKind, Factor, RunTable, box_behnken, ccd, fractional_factorial, full_factorial, three_level_factorial,
};
use mrlab_doe::inspect::inspect;
use mrlab_doe::study::{Coding, StudySettings, block_numbers, run_study};

use super::Global;
use crate::cli::{DoeCommand, DoeDesignArgs, DoeFitArgs, DoeInspectArgs};
use crate::output::{BadInput, Failure, print_json};

pub fn run(c: DoeCommand, g: &mut Global) -> Result<(), Failure> {
    match c {
        DoeCommand::Design(a) => design(a, g),
        DoeCommand::Inspect(a) => do_inspect(a, g),
        DoeCommand::Fit(a) => fit_or_anova(a, g, false),
        DoeCommand::Anova(a) => fit_or_anova(a, g, true),
    }
}

fn bad(m: String) -> Failure {
    Failure::bad_input(BadInput(m))
}

fn parse_factors(specs: &[String]) -> Result<Vec<Factor>, Failure> {
    specs
        .iter()
        .map(|s| {
            let p: Vec<&str> = s.split(':').collect();
            if p.len() != 4 {
                return Err(bad(format!("factor '{s}': expected NAME:UNIT:LOW:HIGH")));
            }
            let lo = p[2].parse::<f64>().map_err(|_| bad(format!("factor '{s}': LOW is not a number")))?;
            let hi = p[3].parse::<f64>().map_err(|_| bad(format!("factor '{s}': HIGH is not a number")))?;
            Ok(Factor::new(p[0], p[1], lo, hi))
        })
        .collect()
}

fn design(a: DoeDesignArgs, g: &mut Global) -> Result<(), Failure> {
    let f = parse_factors(&a.factors)?;
    let gens: Vec<&str> = a.generators.iter().map(String::as_str).collect();
    let alpha = a.alpha;
    let c0 = a.center.first().copied().unwrap_or(0);
    let c1 = a.center.get(1).copied().unwrap_or(0);
    let d: RunTable = match a.kind {
        DesignKind::Full => full_factorial(&f),
        DesignKind::Fractional => fractional_factorial(&f, &gens),
        DesignKind::ThreeLevel => three_level_factorial(&f),
        DesignKind::Ccd => ccd(&f, alpha, c0, c1, &gens, a.blocks),
        DesignKind::BoxBehnken => box_behnken(&f, c0),
    }
    .map_err(Failure::bad_input)?;
    if let Some(p) = &a.out {
        mrlab_core::write_atomic(p, d.to_csv().as_bytes()).with_context(|| format!("writing {}", p.display()))?;
    }
    if g.json {
        print_json(&d)?;
    } else {
        println!("{}", d.name);
        if !d.defining_relation.is_empty() {
            println!("defining relation: I = {}", d.defining_relation.join(" = "));
        }
        print!("{}", d.to_csv());
    }
    Ok(())
}

fn read_columns(path: &Path, names: &[String]) -> Result<Vec<Vec<f64>>, Failure> {
    let t = mrlab_ingest::read_raw_table(path).map_err(Failure::bad_input)?;
    let cols: Vec<Vec<f64>> =
        names.iter().map(|n| t.column(path, n)).collect::<Result<_, _>>().map_err(Failure::bad_input)?;
    let n = cols.first().map_or(0, Vec::len);
    Ok((0..n).map(|i| cols.iter().map(|c| c[i]).collect()).collect())
}

fn do_inspect(a: DoeInspectArgs, g: &mut Global) -> Result<(), Failure> {
    if a.factors.is_empty() {
        return Err(bad("--factors: give the factor columns".into()));
    }
    let rows = read_columns(&a.input, &a.factors)?;
    let r = inspect(&a.factors, &rows);
    if g.json {
        print_json(&r)?;
    } else {
        println!("{} runs: {}", r.runs, r.design_type);
        for f in &r.factors {
            println!(
                "  {}: levels {:?}, coded {:?}{}",
                f.name,
                f.levels,
                f.coded.iter().map(|c| (c * 1e4).round() / 1e4).collect::<Vec<_>>(),
                if f.equally_spaced { "" } else { " (unequally spaced)" }
            );
        }
        if let Some(al) = r.alpha {
            println!("  alpha {al:.4}");
        }
        println!("  centre points {}, replicated settings {}", r.center_points, r.replicated_settings);
        println!(
            "  main effects orthogonal: {}; max |correlation| of quadratic-model columns {:.3}",
            r.main_effects_orthogonal, r.max_abs_correlation
        );
        for (n, v) in &r.vif {
            println!("  VIF {n}: {v:.3}");
        }
        for n in &r.notes {
            println!("  note: {n}");
        }
    }
    Ok(())
}

fn fit_or_anova(a: DoeFitArgs, g: &mut Global, with_anova: bool) -> Result<(), Failure> {
    if a.factors.is_empty() {
        return Err(bad("--factors: give the factor columns".into()));
    }
    let actual = read_columns(&a.input, &a.factors)?;
    let y_raw =
        read_columns(&a.input, std::slice::from_ref(&a.response))?.into_iter().map(|r| r[0]).collect::<Vec<_>>();
    let blocks: Option<Vec<usize>> = match &a.block {
        Some(b) => {
            let t = mrlab_ingest::read_raw_table(&a.input).map_err(Failure::bad_input)?;
            let c = t.names.iter().position(|n| n == b).ok_or_else(|| bad(format!("no block column '{b}'")))?;
            let labels: Vec<String> = t.text.iter().map(|r| r[c].clone()).collect();
            Some(block_numbers(&labels))
        }
        None => None,
    };
    let transform = a.transform;
    let coding = a.coding.clone();
    if let Coding::Ranges(r) = &coding
        && r.len() != a.factors.len()
    {
        return Err(bad(format!("--coding gives {} ranges for {} factors", r.len(), a.factors.len())));
    }
    let spec = a.model;
    let ss = a.ss_type;
    let settings = StudySettings {
        factors: a.factors.clone(),
        response: a.response.clone(),
        model: spec,
        coding,
        transform,
        anova: with_anova.then_some(ss),
        eliminate: a.eliminate,
    };
    let st = run_study(&actual, &y_raw, blocks.as_deref(), &settings).map_err(Failure::bad_input)?;
    let (f, table, bc, stationary, model, coding, letters) =
        (&st.fit, &st.anova, &st.box_cox, &st.canonical, &st.model, &st.coding, &st.letters);
    let removed: Vec<serde_json::Value> =
        st.eliminated.iter().map(|(t, p)| serde_json::json!({"term": t, "p": p})).collect();
    if g.json {
        print_json(&serde_json::json!({
            "response": a.response, "factors": a.factors, "coding": coding, "coding_notes": st.coding_notes, "letters": letters,
            "transform": transform,
            "coefficients": f.coefficients, "r2": f.r2, "adj_r2": f.adj_r2, "pred_r2": f.pred_r2(), "std_dev": f.std_dev(),
            "cases": f.cases, "anova": table, "box_cox": bc, "canonical": stationary, "eliminated": removed, "model": model,
        }))?;
        return Ok(());
    }
    println!(
        "{} on {} ({}), transform {}, coding {}",
        a.response,
        a.factors.join(", "),
        letters.join(", "),
        transform.name(),
        a.coding
    );
    if a.coding == Coding::Data {
        println!("coding applied: {}", st.coding_notes.join("; "));
    }
    println!(
        "{:<14} {:>14} {:>12} {:>9} {:>10} {:>24} {:>8}",
        "term", "estimate", "std error", "t", "p", "95 % interval", "VIF"
    );
    for c in &f.coefficients {
        println!(
            "{:<14} {:>14.6} {:>12.5} {:>9.3} {:>10.4} {:>24} {:>8}",
            c.name,
            c.estimate,
            c.std_error,
            c.t,
            c.p,
            format!("[{:.4}, {:.4}]", c.ci.0, c.ci.1),
            crate::output::cell(c.vif, 3)
        );
    }
    println!(
        "R² {:.5}  adj R² {:.5}  pred R² {:.5}  std dev {:.5}  CV {:.2} %  adeq precision {:.2}",
        f.r2,
        f.adj_r2,
        f.pred_r2(),
        f.std_dev(),
        f.cv_percent(),
        f.adequate_precision()
    );
    if let Some(t) = table {
        println!("\nANOVA ({:?} SS)", t.ss_type);
        println!("{:<14} {:>14} {:>5} {:>14} {:>12} {:>10}", "source", "SS", "df", "MS", "F", "p");
        for r in &t.rows {
            println!(
                "{:<14} {:>14.6} {:>5} {:>14} {:>12} {:>10}",
                r.source,
                r.ss,
                r.df,
                crate::output::cell(r.ms, 6),
                crate::output::cell(r.f, 4),
                crate::output::cell(r.p, 4)
            );
        }
    }
    if let Some(b) = bc {
        match b.suggestion() {
            Some(sug) => {
                println!("Box-Cox: lambda {:.2} (95 % {:.2} .. {:.2}), suggested {}", b.best, b.ci95.0, b.ci95.1, sug)
            }
            None => eprintln!("warning: {}", b.warning.as_deref().unwrap_or("Box-Cox: no transform suggested")),
        }
    }
    if let Some(s) = stationary {
        println!(
            "stationary point (model units) {:?}: {} , predicted {:.5}, eigenvalues {:?}",
            s.xs, s.nature, s.y_at_xs, s.eigenvalues
        );
    }
    let flagged: Vec<String> = f
        .outlier_runs()
        .into_iter()
        .map(|i| {
            let c = &f.cases[i];
            format!("run {} (R-student {:.2}, Cook's D {:.2})", i + 1, c.ext_studentized, c.cooks_d)
        })
        .collect();
    if !flagged.is_empty() {
        println!(
            "possible outliers (|R-student| above the Bonferroni limit {:.2} or Cook's D above 1): {}",
            f.outlier_limit(),
            flagged.join(", ")
        );
    }
    for r in removed {
        println!("eliminated {r}");
    }
    Ok(())
}
