use std::collections::BTreeMap;
use std::path::Path;

use anyhow::Context as _;
use mrlab_fit::rheology::{FlowFitSettings, FlowModel, fit_global, fit_ranked, usable_points};
use mrlab_fit::yield_law::{YieldLaw, select_by_aicc};
use mrlab_ingest::select::{Filter, Subject};
use mrlab_ingest::{DatasetIndex, Manifest, Quantity, Test, TestKind};

use super::Global;
use crate::cli::{FitCommand, FitRheologyArgs, FitYieldArgs};
use crate::output::{BadInput, Failure, print_json};

/// Tests of an input: an ingest directory, a selection manifest, a Parquet test, or any
/// instrument file; with a filter, only the tests it accepts.
pub fn load_tests(input: &Path, filter: Option<&str>) -> anyhow::Result<Vec<Test>> {
    let filter = filter.map(Filter::parse).transpose()?;
    let keep = |t: &Test| {
        filter.as_ref().is_none_or(|f| f.matches(&Subject { id: &t.id, kind: t.kind, conditions: &t.conditions }))
    };
    if input.is_dir() {
        let idx = DatasetIndex::load(input)?;
        if idx.tests.is_empty() {
            return Err(
                BadInput(format!("{}: no index.json with tests (run mrlab ingest first)", input.display())).into()
            );
        }
        let sel = mrlab_ingest::manifest::select(&idx, filter.as_ref());
        return sel.iter().map(|e| Ok(mrlab_ingest::read_test(&input.join(&e.file))?.test)).collect();
    }
    if Manifest::sniff(input) {
        let files = Manifest::load(input)?.files(input)?;
        let mut out = Vec::new();
        for f in files {
            let t = mrlab_ingest::read_test(&f)?.test;
            if keep(&t) {
                out.push(t);
            }
        }
        return Ok(out);
    }
    if input.extension().is_some_and(|e| e == "parquet") {
        return Ok(std::iter::once(mrlab_ingest::read_test(input)?.test).filter(keep).collect());
    }
    Ok(mrlab_ingest::parse_file(input, None, None, None)?.tests.into_iter().filter(keep).collect())
}

/// What a set of tests holds instead, and how to make ingest read a file otherwise.
fn kinds_found(tests: &[Test]) -> String {
    if tests.is_empty() {
        return "the input holds no tests (check --where)".into();
    }
    let mut kinds: BTreeMap<String, usize> = BTreeMap::new();
    for t in tests {
        *kinds.entry(format!("{:?}", t.kind)).or_default() += 1;
    }
    let list: Vec<String> = kinds.iter().map(|(k, n)| format!("{n} {k}")).collect();
    format!(
        "found {} (kind as classified at ingest from the columns a test holds; a test needs shear rate and shear stress \
         columns to be a flow curve: check the column names and units)",
        list.join(", ")
    )
}

fn label(t: &Test) -> String {
    let c = &t.conditions;
    let mut parts = vec![t.id.clone()];
    if let Some(s) = &c.sample {
        parts.push(format!("sample {s}"));
    }
    if let Some(i) = c.current_a {
        parts.push(format!("{i} A"));
    }
    if let Some(f) = c.field {
        parts.push(format!("field {f}"));
    }
    if let Some(g) = c.gap_m {
        parts.push(format!("gap {} mm", g * 1e3));
    }
    parts.join(", ")
}

pub fn run(c: FitCommand, g: &mut Global) -> Result<(), Failure> {
    match c {
        FitCommand::Rheology(a) => rheology(a, g),
        FitCommand::YieldCurrent(a) => yield_current(a, g),
        FitCommand::Damper(a) => super::damper::fit(*a, g),
    }
}

fn rheology(a: FitRheologyArgs, g: &mut Global) -> Result<(), Failure> {
    if !(a.rate_min >= 0.0 && a.rate_min < a.rate_max) {
        return Err(Failure::bad_input(BadInput(format!(
            "--rate-min {} --rate-max {}: expected 0 <= rate-min < rate-max (the window would hold no point)",
            a.rate_min, a.rate_max
        ))));
    }
    let tests = load_tests(&a.input, a.filter.as_deref()).with_context(|| format!("reading {}", a.input.display()))?;
    let has_both = |t: &Test| t.holds(Quantity::ShearRate) && t.holds(Quantity::ShearStress);
    let curves: Vec<&Test> = match a.kind {
        crate::cli::FlowKindArg::FlowCurve => tests.iter().filter(|t| t.kind == TestKind::FlowCurve).collect(),
        crate::cli::FlowKindArg::Any => tests.iter().filter(|t| has_both(t)).collect(),
    };
    if curves.is_empty() {
        let others: Vec<&Test> = tests.iter().filter(|t| has_both(t)).collect();
        let hint = if others.is_empty() {
            String::new()
        } else {
            format!(
                "; {} shear rate and shear stress ({}{}): if they are flow curves, fit them with --kind any",
                if others.len() == 1 { "1 of them holds".to_owned() } else { format!("{} of them hold", others.len()) },
                others.iter().take(3).map(|t| format!("{} ({:?})", t.id, t.kind)).collect::<Vec<_>>().join(", "),
                if others.len() > 3 { ", ..." } else { "" }
            )
        };
        return Err(Failure::bad_input(BadInput(format!(
            "{}: no flow curves (shear stress vs shear rate) found; {}{hint}",
            a.input.display(),
            kinds_found(&tests)
        ))));
    }
    let models: Vec<FlowModel> = crate::cli::OneOrAll::resolve(&[a.model]);
    let residuals = a.residuals;
    let mut out = Vec::new();
    // (shear rates, stresses, label) of every curve of a sample
    type Curve = (Vec<f64>, Vec<f64>, String);
    let mut by_sample: BTreeMap<String, Vec<Curve>> = BTreeMap::new();
    mrlab_core::Progress::start(&mut g.progress, "fitting flow curves", Some(curves.len() as u64));
    for t in &curves {
        let (Some(rate), Some(tau)) = (t.column(Quantity::ShearRate), t.column(Quantity::ShearStress)) else {
            continue;
        };
        let (gr, ta) = usable_points(&rate.values, &tau.values, residuals);
        let (fits, failed) = fit_ranked(
            &gr,
            &ta,
            &models,
            &FlowFitSettings { model: FlowModel::Bingham, residuals, rate_window: (a.rate_min, a.rate_max) },
        );
        for (m, e) in failed {
            mrlab_core::Progress::warn(
                &mut g.progress,
                mrlab_core::Warning {
                    stage: "fit".into(),
                    message: format!("{}: {} fit failed: {e}", label(t), m.name()),
                },
            );
        }
        by_sample.entry(t.conditions.sample.clone().unwrap_or_else(|| t.id.clone())).or_default().push((
            gr,
            ta,
            label(t),
        ));
        out.push(serde_json::json!({"test": t.id, "label": label(t), "conditions": t.conditions, "fits": fits}));
        if !g.json {
            println!("{}", label(t));
            for f in &fits {
                let ps: Vec<String> = f
                    .params
                    .iter()
                    .map(|p| format!("{} = {:.5} ± {:.2e} {}", p.name, p.value, p.std_error, p.unit))
                    .collect();
                println!(
                    "  {:<17} {}  RMSE {:.4} Pa  R² {:.5}  AICc {:.2}",
                    f.settings.model.name(),
                    ps.join(", "),
                    f.gof.rmse,
                    f.gof.r2,
                    f.gof.aicc
                );
            }
        }
        mrlab_core::Progress::advance(&mut g.progress, 1);
    }
    mrlab_core::Progress::finish(&mut g.progress);
    // a run that fitted nothing is a failure, not a list of warnings with exit 0
    if out.iter().all(|c| c["fits"].as_array().is_none_or(Vec::is_empty)) {
        return Err(Failure::bad_input(BadInput(format!(
            "{}: none of the {} flow curves could be fitted in the shear-rate window [{}, {}] 1/s (see the warnings \
                above)",
            a.input.display(),
            curves.len(),
            a.rate_min,
            a.rate_max
        ))));
    }
    let mut globals = Vec::new();
    if a.global {
        for (sample, cs) in &by_sample {
            if cs.len() < 2 {
                continue;
            }
            let cv: Vec<(Vec<f64>, Vec<f64>)> = cs.iter().map(|c| (c.0.clone(), c.1.clone())).collect();
            for &m in &models {
                let s = FlowFitSettings { model: m, residuals, rate_window: (a.rate_min, a.rate_max) };
                match fit_global(&cv, &s) {
                    Ok(gf) => {
                        if !g.json {
                            let ty: Vec<String> = gf
                                .yield_stress
                                .iter()
                                .zip(cs)
                                .map(|(p, c)| format!("{}: {:.3} Pa", c.2, p.value))
                                .collect();
                            println!(
                                "global {} fit of {sample}: shared {}; AICc {:.2}\n  yield stress: {}",
                                m.name(),
                                gf.shared
                                    .iter()
                                    .map(|p| format!("{} = {:.5}", p.name, p.value))
                                    .collect::<Vec<_>>()
                                    .join(", "),
                                gf.gof.aicc,
                                ty.join("; ")
                            );
                        }
                        globals.push(serde_json::json!({"sample": sample, "fit": gf}));
                    }
                    Err(e) => mrlab_core::Progress::warn(
                        &mut g.progress,
                        mrlab_core::Warning {
                            stage: "fit".into(),
                            message: format!("global {} fit of {sample} failed: {e}", m.name()),
                        },
                    ),
                }
            }
        }
    }
    if g.json {
        print_json(&serde_json::json!({"curves": out, "global": globals}))?;
    }
    Ok(())
}

fn yield_current(a: FitYieldArgs, g: &mut Global) -> Result<(), Failure> {
    let tests = load_tests(&a.input, a.filter.as_deref()).with_context(|| format!("reading {}", a.input.display()))?;
    let sweeps: Vec<&Test> = tests.iter().filter(|t| t.kind == TestKind::CurrentSweep).collect();
    if sweeps.is_empty() {
        return Err(Failure::bad_input(BadInput(format!(
            "{}: no current sweeps (shear stress vs current) found",
            a.input.display()
        ))));
    }
    let mut out = Vec::new();
    for t in sweeps {
        let (Some(i), Some(tau)) = (t.column(Quantity::Current), t.column(Quantity::ShearStress)) else { continue };
        let ranked = select_by_aicc(&i.values, &tau.values, &YieldLaw::CURRENT_SWEEP);
        if !g.json {
            println!("{}", label(t));
            for (f, w) in &ranked {
                let ps: Vec<String> = f
                    .params
                    .iter()
                    .map(|p| format!("{} = {:.4} [{:.4}, {:.4}]", p.name, p.value, p.ci95.0, p.ci95.1))
                    .collect();
                println!(
                    "  {:<26} AICc {:>9.2}  weight {:.3}  RMSE {:.2} Pa  {}",
                    f.law.name(),
                    f.gof.aicc,
                    w,
                    f.gof.rmse,
                    ps.join(", ")
                );
            }
            if let Some((best, _)) = ranked.first() {
                println!("  chosen by AICc: {}", best.law.name());
            }
        }
        out.push(serde_json::json!({"test": t.id, "label": label(t), "ranked": ranked.iter().map(|(f, w)| serde_json::json!({"fit": f, "akaike_weight": w})).collect::<Vec<_>>()}));
    }
    if g.json {
        print_json(&out)?;
    }
    Ok(())
}
