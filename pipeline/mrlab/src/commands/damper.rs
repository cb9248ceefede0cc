//! `mrlab rig analyze`, `mrlab fit damper`, `mrlab damper predict`.

use std::path::Path;

use anyhow::Context as _;
use mrlab_core::Progress as _;
use mrlab_damper::RigRecord;
use mrlab_damper::analysis::{AnalysisSettings, TestAnalysis};
use mrlab_damper::identify::{Identified, IdentifySettings};
use mrlab_damper::law::fit_laws;
use mrlab_damper::ml::SvrSettings;
use mrlab_damper::model::{ModelKind, ModelSelection, ParamLaw};
use mrlab_damper::rig::{
    GroupKey, LoadedRecord, analyze_all, analyze_all_for_fit, cycle_tables, fit_per_test, groups, load_records_with,
    onto_common_filter, write_tables,
};
use mrlab_damper::saved::{Fitted, SavedModel};
use mrlab_damper::study::{NoCache, StudySettings, run_study};
use mrlab_ingest::select::Filter;

use super::Global;
use crate::cli::{DamperPredictArgs, FitDamperArgs, FitModeArg, RigAnalyzeArgs, RigInputs};
use crate::output::{BadInput, Failure, print_json};

fn bad(msg: impl Into<String>) -> Failure {
    Failure::bad_input(BadInput(msg.into()))
}

fn load(inputs: &RigInputs, sidecars: &mrlab_ingest::SidecarDefaults) -> Result<Vec<LoadedRecord>, Failure> {
    let filter = inputs.filter.as_deref().map(Filter::parse).transpose().map_err(Failure::bad_input)?;
    for p in &inputs.inputs {
        if !p.exists() {
            return Err(bad(format!("{}: no such file or directory", p.display())));
        }
    }
    let recs = load_records_with(&inputs.inputs, filter.as_ref(), sidecars).map_err(anyhow::Error::from)?;
    if recs.is_empty() {
        return Err(bad(match &inputs.filter {
            Some(f) => format!("no damper-rig test matches --where '{f}'"),
            None => "no damper-rig tests in the inputs".to_owned(),
        }));
    }
    Ok(recs)
}

fn fmt(v: f64, digits: usize) -> String {
    mrlab_report::fmt_sig(v, digits)
}

pub fn analyze(a: RigAnalyzeArgs, g: &mut Global) -> Result<(), Failure> {
    let recs = load(&a.inputs, &g.sidecars)?;
    let settings = AnalysisSettings {
        smoothing_cutoff_factor: (a.smooth > 0.0).then_some(a.smooth),
        transient_cycles: a.transient_cycles,
        remove_force_offset: !a.keep_force_offset,
        ..AnalysisSettings::default()
    };
    let refs: Vec<&RigRecord> = recs.iter().map(|r| &r.record).collect();
    let results = analyze_all(&refs, &settings).map_err(anyhow::Error::from)?;
    let mut analyses = Vec::new();
    for (r, res) in refs.iter().zip(results) {
        match res {
            Ok(an) => analyses.push((*r, an)),
            Err(e) => return Err(Failure::bad_input(anyhow::Error::from(e).context(format!("analysing {}", r.id)))),
        }
    }
    let pairs: Vec<(&RigRecord, Option<&TestAnalysis>)> = analyses.iter().map(|(r, an)| (*r, Some(an))).collect();
    let tables = cycle_tables(&pairs).map_err(anyhow::Error::from)?;
    // Ceq(I) laws per amplitude and frequency, where a group has at least three commands
    let mut laws = Vec::new();
    for (label, idx) in groups(&pairs, GroupKey::Condition) {
        let pts: Vec<(f64, f64, f64)> = idx
            .iter()
            .filter_map(|&i| {
                let an = &analyses[i].1;
                let c = an.metric("ceq_n_s_m")?;
                Some((an.command?, c.mean, c.sd))
            })
            .collect();
        if pts.len() < 3 {
            continue;
        }
        let (i, c): (Vec<f64>, Vec<f64>) = pts.iter().map(|p| (p.0, p.1)).unzip();
        let sd: Vec<f64> = pts.iter().map(|p| p.2).collect();
        if let Ok(fits) = fit_laws(&i, &c, Some(&sd)) {
            laws.push((label, fits));
        }
    }
    if let Some(out) = &a.out {
        std::fs::create_dir_all(out).with_context(|| format!("creating {}", out.display()))?;
        write_tables(out, &tables).map_err(anyhow::Error::from)?;
        let json =
            serde_json::json!({"analyses": analyses.iter().map(|(_, an)| an).collect::<Vec<_>>(), "ceq_laws": laws});
        mrlab_core::write_atomic(
            out.join("analysis.json"),
            format!("{}\n", serde_json::to_string_pretty(&json).map_err(anyhow::Error::from)?).as_bytes(),
        )
        .with_context(|| format!("writing {}", out.display()))?;
    }
    if g.json {
        print_json(
            &serde_json::json!({"analyses": analyses.iter().map(|(_, an)| an).collect::<Vec<_>>(), "by_test": tables.by_test_json(), "ceq_laws": laws}),
        )?;
        return Ok(());
    }
    println!(
        "{:<22} {:>8} {:>7} {:>7} {:>6} {:>16} {:>16} {:>14} {:>16} {:>14}",
        "test",
        "command",
        "f [Hz]",
        "X [mm]",
        "cycles",
        "F_max+ [N]",
        "F_max- [N]",
        "E [J]",
        "Ceq [N·s/m]",
        "K_dyn [N/m]"
    );
    for (r, an) in &analyses {
        let m = |n: &str| an.metric(n).map_or("–".to_owned(), |s| format!("{}±{}", fmt(s.mean, 4), fmt(s.sd, 2)));
        let cmd = an.command.map_or("series".to_owned(), |c| format!("{} {}", fmt(c, 3), an.command_unit));
        println!(
            "{:<22} {:>8} {:>7} {:>7} {:>6} {:>16} {:>16} {:>14} {:>16} {:>14}",
            r.id,
            cmd,
            fmt(an.excitation.frequency_hz, 4),
            fmt(an.excitation.amplitude * 1e3, 4),
            format!("{}/{}", an.cycles.len(), an.cycles_found),
            m("peak_tension_n"),
            m("peak_compression_n"),
            m("energy_j"),
            m("ceq_n_s_m"),
            m("dynamic_stiffness_n_m")
        );
    }
    if !tables.dynamic_range.is_empty() {
        println!("\ndynamic range against the off-state test of the same amplitude and frequency (eqs. 5.1-5.3):");
        for d in &tables.dynamic_range {
            println!("  {:<22} controllable force {:>9} N, dynamic range {:>7}", d.0, fmt(d.1, 4), fmt(d.2, 4));
        }
    }
    for (label, fits) in &laws {
        let crit = if fits.iter().all(|f| f.aicc.is_finite()) { "AICc" } else { "AIC (too few currents for AICc)" };
        println!("\nCeq(I) at {label}, ranked by {crit}:");
        for f in fits {
            let p: Vec<String> = f
                .law
                .param_names()
                .iter()
                .zip(&f.fit.params)
                .zip(&f.fit.intervals)
                .map(|((n, v), iv)| format!("{n} = {} [{}, {}]", fmt(*v, 4), fmt(iv.0, 3), fmt(iv.1, 3)))
                .collect();
            println!(
                "  {:<26} AIC {:>8} AICc {:>8}  RMSE {:>8}  {}",
                f.law.formula(),
                fmt(f.aic, 4),
                fmt(f.aicc, 4),
                fmt(f.rmse, 3),
                p.join(", ")
            );
        }
    }
    Ok(())
}

/// Cycle analyses for fitting: sinusoid tests are analysed (and must have at least two cycles),
/// records without a sinusoidal excitation are fitted whole.
fn fit_analyses(refs: &[&RigRecord]) -> Result<Vec<Option<TestAnalysis>>, Failure> {
    let s = AnalysisSettings::default();
    let out = analyze_all_for_fit(refs, &s).map_err(anyhow::Error::from)?;
    out.into_iter()
        .zip(refs)
        .map(|(r, rec)| {
            r.map_err(|e| Failure::bad_input(anyhow::Error::from(e).context(format!("analysing {}", rec.id))))
        })
        .collect()
}

fn parse_models(names: &[String]) -> Result<(Vec<ModelKind>, bool), Failure> {
    let sel = ModelSelection::parse(names).map_err(|e| bad(format!("--model: {e}")))?;
    if sel.is_empty() {
        return Err(bad("--model: no model named (none names no model)"));
    }
    Ok((sel.models, sel.svr))
}

/// Most evaluations one global search may take (the default is about 1 700; a million is hours
/// on a 40 000-sample record at the 19 ms an evaluation of 12 000 samples takes).
const MAX_SEARCH_EVALUATIONS: usize = 1_000_000;

fn settings(a: &FitDamperArgs) -> Result<IdentifySettings, Failure> {
    if a.cycles == 0 {
        return Err(bad("--cycles must be at least 1"));
    }
    // budgets: a zero search is no search, and a run beyond these limits is a mistyped number
    if !(1..=100_000).contains(&a.search_iterations) {
        return Err(bad(format!("--search-iterations {}: expected 1 to 100000", a.search_iterations)));
    }
    if a.particles > 10_000 || a.particles == 1 {
        return Err(bad(format!("--particles {}: expected 0 (10 + 3 per free parameter) or 2 to 10000", a.particles)));
    }
    // the search's cost up front: particles × iterations evaluations of the model
    // with the default particle count, at least the count for one free parameter
    let particles = if a.particles == 0 { mrlab_damper::identify::default_particles(1) } else { a.particles };
    if particles.saturating_mul(a.search_iterations) > MAX_SEARCH_EVALUATIONS {
        return Err(bad(format!(
            "--particles {} × --search-iterations {} is about {} model evaluations per fit (at least {particles} \
                particles each iteration), more than the {MAX_SEARCH_EVALUATIONS} a run is allowed: hours to days on a \
                rig record",
            a.particles,
            a.search_iterations,
            particles.saturating_mul(a.search_iterations)
        )));
    }
    if !(1..=100_000).contains(&a.lm_max_iter) {
        return Err(bad(format!("--lm-max-iter {}: expected 1 to 100000", a.lm_max_iter)));
    }
    Ok(IdentifySettings {
        law: a.law,
        laws: a.param_law.clone(),
        ranges: a.ranges,
        fixed: a.fix.clone(),
        rig_mass: !a.no_rig_mass,
        max_cycles: a.cycles,
        seed: a.seed,
        eta: a.eta,
        iterations: a.search_iterations,
        particles: a.particles,
        lm_max_iter: a.lm_max_iter,
        ..IdentifySettings::default()
    })
}

fn print_estimates(id: &Identified) {
    for e in &id.estimates {
        let iv =
            if e.fixed { "fixed".to_owned() } else { format!("[{}, {}]", fmt(e.interval.0, 4), fmt(e.interval.1, 4)) };
        println!("    {:<12} {:>12} {:<12} {}", e.name, fmt(e.value, 5), e.unit, iv);
    }
    for w in &id.warnings {
        println!("    warning: {w}");
    }
}

pub fn fit(a: FitDamperArgs, g: &mut Global) -> Result<(), Failure> {
    let (models, svr) = parse_models(&a.model)?;
    let s = settings(&a)?;
    let cv_key = a.cv;
    if !s.laws.is_empty() {
        if a.mode != FitModeArg::Global {
            return Err(bad("--param-law needs --mode global (a per-test model has no command law)"));
        }
        for &m in &models {
            s.check_laws(m).map_err(|e| bad(format!("--param-law: {e}")))?;
        }
    }
    if cv_key.is_some() && a.mode != FitModeArg::Global {
        return Err(bad("--cv needs --mode global"));
    }
    if a.save.is_some() && models.len() + usize::from(svr) != 1 {
        return Err(bad("--save takes one model: give a single --model"));
    }
    let recs: Vec<RigRecord> = load(&a.inputs, &g.sidecars)?
        .into_iter()
        .map(|l| {
            Ok(match (a.source_filter, a.low_pass) {
                (Some(f), _) => l.record.declared_low_pass(f).map_err(Failure::bad_input)?,
                (None, Some(f)) => l.record.low_passed(f).map_err(Failure::bad_input)?,
                (None, None) => l.record,
            })
        })
        .collect::<Result<_, Failure>>()?;
    // records without a filter beside records that carry one: brought onto their footing, as
    // the saved model does for a record it predicts
    let (recs, matched) = onto_common_filter(recs).map_err(Failure::bad_input)?;
    if let Some((f, ids)) = &matched {
        g.progress.warn(mrlab_core::Warning {
            stage: "damper".into(),
            message: format!(
                "{} of the records carry no filter and were low-passed by mrlab with {}, the filter the others \
                    carry: {} (--low-pass or --source-filter to choose otherwise)",
                ids.len(),
                f.name(),
                ids.join(", ")
            ),
        });
    }
    let recs: Vec<RigRecord> = recs.into_iter().map(|r| r.preprocessed(a.preprocess)).collect();
    let refs: Vec<&RigRecord> = recs.iter().collect();
    if a.save.is_some() && a.mode == FitModeArg::PerTest && refs.len() != 1 {
        return Err(bad(format!(
            "--save with --mode per-test needs exactly one test, found {}; select one with --where or save a --mode \
                global model",
            refs.len()
        )));
    }
    let kinds: Vec<_> = refs.iter().map(|r| r.command.kind()).collect();
    if kinds.windows(2).any(|w| w[0] != w[1]) {
        return Err(bad("the records mix current and voltage commands; select one kind with --where"));
    }
    let unit = kinds[0].unit();
    let analyses = fit_analyses(&refs)?;
    let pairs: Vec<(&RigRecord, Option<&TestAnalysis>)> =
        refs.iter().zip(&analyses).map(|(r, an)| (*r, an.as_ref())).collect();
    if a.shard.is_some() || a.out.is_some() {
        return fit_sharded(&a, &models, svr, &pairs, &s, g);
    }
    let global = a.mode == FitModeArg::Global;
    let study_settings = StudySettings {
        identify: s.clone(),
        per_test: models.clone(),
        global: if global { models.clone() } else { Vec::new() },
        cross_validated: if global && cv_key.is_some() { models.clone() } else { Vec::new() },
        cv: cv_key.into_iter().collect(),
        svr: svr.then(SvrSettings::default),
        ..StudySettings::default()
    };
    let study = run_study(&pairs, &study_settings, &mut NoCache, &mut g.progress).map_err(anyhow::Error::from)?;
    let mut report = Vec::new();
    let mut saved: Option<SavedModel> = None;
    let mode_name = if global { "global" } else { "per-test" };
    for per in &study.per_test {
        let m = per.model;
        let fits: Vec<&Identified> = per.fits.iter().flatten().collect();
        if !global {
            if !g.json {
                println!("{} ({}), per test:", m.title(), m.name());
                println!("  {:<22} {:>8} {:>8} {:>10} {:>10}  scheme", "test", "NRMSE", "R²", "energy", "peak");
            }
            for (id, r) in fits.iter().zip(&refs) {
                let (_, mt) = &id.per_record[0];
                if !g.json {
                    println!(
                        "  {:<22} {:>8} {:>8} {:>+9.1}% {:>+9.1}%  {}",
                        r.id,
                        fmt(mt.nrmse, 3),
                        fmt(mt.r2, 4),
                        mt.energy_error_rel * 100.0,
                        mt.peak_error_rel * 100.0,
                        id.step_check.scheme.describe()
                    );
                    if refs.len() == 1 {
                        print_estimates(id);
                    }
                }
            }
            report.push(serde_json::json!({"model": m.name(), "mode": "per-test", "fits": fits}));
            if a.save.is_some()
                && let Some(first) = fits.first()
            {
                saved = Some(SavedModel::new(
                    mode_name,
                    &refs,
                    first.per_record.clone(),
                    Fitted::Parametric(Box::new((*first).clone())),
                    &s,
                ));
            }
            continue;
        }
        let Some(gf) = study.global_of(m) else { continue };
        let (global_fit, folds) = (&gf.identified, cv_key.map_or(&[][..], |k| gf.folds_by(k)));
        if !g.json {
            let specs = m.dynamics().params();
            let laws: Vec<String> = specs
                .iter()
                .zip(s.param_laws(m))
                .filter(|(_, l)| *l != ParamLaw::Constant)
                .map(|(p, l)| format!("{} {}", p.name, l.name()))
                .collect();
            let laws = if laws.is_empty() { "no parameter".to_owned() } else { laws.join(", ") };
            println!(
                "{} ({}), one model over {} tests, laws in the {} ({laws}; the others shared):",
                m.title(),
                m.name(),
                refs.len(),
                if unit == "A" { "current" } else { "voltage" }
            );
            println!("  median NRMSE {} over the training tests", fmt(global_fit.median_nrmse(), 3));
            print_estimates(global_fit);
            for f in folds {
                println!("  held out {:<24} median NRMSE {}", f.label, fmt(f.median_nrmse, 3));
            }
        }
        report.push(
            serde_json::json!({"model": m.name(), "mode": "global", "fit": global_fit, "cross_validation": folds}),
        );
        if a.save.is_some() {
            saved = Some(SavedModel::new(
                mode_name,
                &refs,
                global_fit.per_record.clone(),
                Fitted::Parametric(Box::new(global_fit.clone())),
                &s,
            ));
        }
    }
    if let Some(fit) = &study.svr {
        let folds: Vec<(String, f64)> =
            cv_key.map_or(&[][..], |k| fit.folds_by(k)).iter().map(|f| (f.label.clone(), f.median_nrmse)).collect();
        if !g.json {
            println!(
                "support-vector regression (linfa, Gaussian kernel) on (x, v, a, command), trained on {} points of {} \
                    tests:",
                fit.model.n_train,
                refs.len()
            );
            println!(
                "  median NRMSE {} on the training tests",
                fmt(mrlab_damper::metrics::median(fit.metrics.iter().map(|m| m.1.nrmse)), 3)
            );
            for (label, m) in &folds {
                println!("  held out {label:<24} median NRMSE {}", fmt(*m, 3));
            }
        }
        report.push(
            serde_json::json!({"model": "svr", "mode": mode_name, "metrics": fit.metrics, "cross_validation": folds}),
        );
        if a.save.is_some() {
            saved = Some(SavedModel::new(
                mode_name,
                &refs,
                fit.metrics.clone(),
                Fitted::Svr(Box::new(fit.model.clone())),
                &s,
            ));
        }
    }
    if let (Some(path), Some(m)) = (&a.save, &saved) {
        m.save(path).map_err(anyhow::Error::from).with_context(|| format!("saving {}", path.display()))?;
        if !g.json {
            println!("saved {} ({} model, trained on {} tests)", path.display(), m.model_name(), m.training.len());
        }
    }
    if g.json {
        print_json(&report)?;
    }
    Ok(())
}

pub fn predict(a: DamperPredictArgs, g: &mut Global) -> Result<(), Failure> {
    let model = SavedModel::load(Path::new(&a.model)).map_err(Failure::bad_input)?;
    // every record preprocessed as the model's training records were
    let recs: Vec<RigRecord> = load(&a.inputs, &g.sidecars)?
        .into_iter()
        .map(|l| {
            let r = match a.source_filter {
                Some(f) => l.record.declared_low_pass(f).map_err(Failure::bad_input)?,
                None => l.record,
            };
            model.prepare(r).map_err(Failure::bad_input)
        })
        .collect::<Result<_, Failure>>()?;
    let refs: Vec<&RigRecord> = recs.iter().collect();
    let analyses = fit_analyses(&refs)?;
    let commands: std::collections::BTreeMap<&str, (f64, f64)> =
        refs.iter().map(|r| (r.id.as_str(), r.command.range())).collect();
    if let Some(out) = &a.out
        && !out.extension().is_some_and(|e| e.eq_ignore_ascii_case("csv"))
    {
        return Err(bad(format!(
            "--out {}: expected a .csv file (the predicted force beside the measured one)",
            out.display()
        )));
    }
    let mut rows = Vec::new();
    let mut table = String::from(
        "test,sample,time_s,displacement_m,velocity_m_s,command,force_measured_n,force_predicted_n,scored\n",
    );
    for (r, an) in refs.iter().zip(&analyses) {
        let (f, w, m, warnings) = model.predict(r, an.as_ref()).map_err(anyhow::Error::from)?;
        if a.out.is_some() {
            use std::fmt::Write as _;
            // the simulated window: its first samples warm the model up, the scored ones follow
            for (k, fp) in f.iter().enumerate().take(w.sim.len()) {
                let i = w.sim.start + k;
                if i >= r.len() {
                    break;
                }
                let scored = u8::from(w.fit.contains(&i));
                let _ = writeln!(
                    table,
                    "{},{},{},{},{},{},{},{},{scored}",
                    r.id,
                    i + 1,
                    r.t0_s + i as f64 * r.dt_s,
                    r.x_m[i],
                    r.v_m_s[i],
                    r.command.at(i),
                    r.f_n[i],
                    fp
                );
            }
        }
        for w in &warnings {
            g.progress.warn(mrlab_core::Warning { stage: "damper".into(), message: w.clone() });
        }
        let scored = format!(
            "samples {}-{} of {} scored ({})",
            w.fit.start + 1,
            w.fit.end,
            r.len(),
            if an.is_some() { "steady cycles after the warm-up" } else { "the whole record after the warm-up" }
        );
        let mut prep = r.preprocessing.map_or_else(|| model.preprocessing.describe().to_owned(), |p| p.describe());
        if let Some(l) = &r.low_pass {
            prep = format!("{}; {prep}", l.describe());
        }
        rows.push((r.id.clone(), m, warnings, prep, scored));
    }
    if let Some(out) = &a.out {
        mrlab_core::write_atomic(out, table.as_bytes()).map_err(anyhow::Error::from)?;
    }
    if g.json {
        print_json(
            &serde_json::json!({"model": a.model, "model_name": model.model_name(), "mode": model.mode, "trained_on": model.training.iter().map(|t| &t.id).collect::<Vec<_>>(), "preprocessing": model.preprocessing, "predictions": rows.iter().map(|(id, m, w, p, sc)| serde_json::json!({"test": id, "metrics": m, "warnings": w, "preprocessing": p, "scored": sc, "command": commands.get(id.as_str())})).collect::<Vec<_>>()}),
        )?;
        return Ok(());
    }
    println!("{} ({} model trained on {} tests)", a.model.display(), model.model_name(), model.training.len());
    println!("  preprocessing as the training records: {}", model.preprocessing.describe());
    if let Some(f) = &model.low_pass {
        println!(
            "  the training records carried {}: applied to every record that does not (--source-filter declares one \
                that does)",
            f.name()
        );
    }
    println!("  {:<22} {:>8} {:>8} {:>10} {:>10}", "test", "NRMSE", "R²", "energy", "peak");
    for (id, m, ..) in &rows {
        println!(
            "  {:<22} {:>8} {:>8} {:>+9.1}% {:>+9.1}%",
            id,
            fmt(m.nrmse, 3),
            fmt(m.r2, 4),
            m.energy_error_rel * 100.0,
            m.peak_error_rel * 100.0
        );
    }
    for (id, _, _, p, sc) in &rows {
        println!("  {id}: {sc}; {p}");
    }
    if let Some(out) = &a.out {
        println!("  predicted and measured force per sample → {}", out.display());
    }
    Ok(())
}

/// The per-test fits as a sweep of (model, test) units, unit `k` = model `k / tests` on test
/// `k % tests`: a shard fits the units it holds and writes them for `mrlab merge`. Each fit
/// depends only on its test and the settings, so any split merges to the single-machine result.
fn fit_sharded(
    a: &FitDamperArgs,
    models: &[ModelKind],
    svr: bool,
    pairs: &[(&RigRecord, Option<&TestAnalysis>)],
    s: &IdentifySettings,
    g: &mut Global,
) -> Result<(), Failure> {
    use mrlab_core::shard::{ShardFile, ShardRecord};
    if a.mode != FitModeArg::PerTest {
        return Err(bad(
            "--shard/--out split the per-test fits; a global model is one unit of work (drop --shard/--out or use \
                --mode per-test)",
        ));
    }
    if svr {
        return Err(bad(
            "svr trains one model over all tests: it is not a per-test unit of work; drop it from --model for \
                --shard/--out",
        ));
    }
    if a.save.is_some() {
        return Err(bad("--save writes one model; with --shard/--out every fit is in the shard file"));
    }
    let Some(out) = &a.out else { return Err(bad("--shard needs --out FILE (the shard file for mrlab merge)")) };
    if let Some((r, _)) = pairs.iter().find(|(r, _)| matches!(r.command, mrlab_damper::Command::Series { .. })) {
        let (lo, hi) = r.command.range();
        return Err(bad(format!(
            "{}: the command varies during the test ({lo}..{hi} {}); per-test fits would ignore it: fit it with --mode \
                global",
            r.id,
            r.command.kind().unit()
        )));
    }
    let shard = super::shard_arg(a.shard.as_deref())?;
    let n = pairs.len();
    let units = shard.units(models.len() * n).map_err(anyhow::Error::from)?;
    let spec = serde_json::json!({
        "models": models.iter().map(|m| m.name()).collect::<Vec<_>>(),
        "tests": pairs.iter().map(|(r, _)| serde_json::json!({"id": r.id, "source": r.source, "sha256": r.sha256})).collect::<Vec<_>>(),
        "settings": s,
        // records preprocessed otherwise are other data: their shards must not merge
        "preprocess": a.preprocess,
    });
    let mut spec = spec;
    if let Some(f) = a.source_filter.or(a.low_pass) {
        // a filter is other data too (kept out of the spec when there is none: older shards merge)
        spec["low_pass"] =
            serde_json::json!({"filter": f, "by": if a.source_filter.is_some() { "source" } else { "mrlab" }});
    }
    let columns =
        ["model", "test", "nrmse", "r2", "rmse_n", "energy_error_rel", "peak_error_rel", "scheme", "evaluations"]
            .map(String::from)
            .to_vec();
    let mut file = ShardFile::new("fit-damper-per-test", spec, models.len() * n, shard, columns);
    for (mi, &m) in models.iter().enumerate() {
        let mine: Vec<usize> = units.iter().filter(|&&u| u / n == mi).map(|&u| u % n).collect();
        if mine.is_empty() {
            continue;
        }
        let subset: Vec<(&RigRecord, Option<&TestAnalysis>)> = mine.iter().map(|&t| pairs[t]).collect();
        g.progress.start(
            &format!("{} per test (shard {}/{})", m.name(), shard.index, shard.count),
            Some(subset.len() as u64),
        );
        let fits = fit_per_test(m, &subset, s, &mut g.progress).map_err(anyhow::Error::from)?;
        g.progress.finish();
        for (&t, id) in mine.iter().zip(fits) {
            let (_, mt) = &id.per_record[0];
            let mut row: std::collections::BTreeMap<String, serde_json::Value> = [
                ("model", serde_json::json!(m.name())),
                ("test", serde_json::json!(pairs[t].0.id)),
                ("nrmse", serde_json::json!(mt.nrmse)),
                ("r2", serde_json::json!(mt.r2)),
                ("rmse_n", serde_json::json!(mt.rmse_n)),
                ("energy_error_rel", serde_json::json!(mt.energy_error_rel)),
                ("peak_error_rel", serde_json::json!(mt.peak_error_rel)),
                ("scheme", serde_json::json!(id.step_check.scheme.describe())),
                ("evaluations", serde_json::json!(id.evaluations)),
            ]
            .into_iter()
            .map(|(k, v)| (k.to_owned(), v))
            .collect();
            for e in &id.estimates {
                row.insert(format!("{}.{} [{}]", m.name(), e.name, e.unit), serde_json::json!(e.value));
            }
            let detail = serde_json::to_value(&id).map_err(anyhow::Error::from)?;
            file.records.push(ShardRecord { unit: mi * n + t, row, detail });
        }
    }
    file.records.sort_by_key(|r| r.unit);
    super::merge::write(&file, out, None)?;
    if g.json {
        print_json(
            &serde_json::json!({"out": out, "kind": file.kind, "shard": [shard.index, shard.count], "units": units, "records": file.records.len()}),
        )?;
    } else {
        println!(
            "shard {}/{}: {} of {} fits ({} models × {} tests) → {}",
            shard.index,
            shard.count,
            file.records.len(),
            file.units,
            models.len(),
            n,
            out.display()
        );
        for r in &file.records {
            let f = |k: &str| {
                r.row.get(k).and_then(serde_json::Value::as_f64).map_or_else(|| "-".to_owned(), |v| fmt(v, 3))
            };
            let text = |k: &str| r.row.get(k).and_then(serde_json::Value::as_str).unwrap_or("");
            println!("  {:<10} {:<22} NRMSE {}", text("model"), text("test"), f("nrmse"));
        }
    }
    Ok(())
}
