//! `mrlab lab` and `mrlab datasets list|select`.

use anyhow::Context as _;
use mrlab_damper::model::{ModelKind, ModelSelection};
use mrlab_ingest::select::Filter;
use mrlab_ingest::{DatasetIndex, Manifest};
use mrlab_lab::LabSettings;

use super::Global;
use crate::cli::{DatasetsArgs, DatasetsCommand, LabArgs};
use crate::output::{BadInput, Failure, print_json};

fn bad(msg: impl Into<String>) -> Failure {
    Failure::bad_input(BadInput(msg.into()))
}

/// The models a lab list names (as `fit damper --model` reads them); the lab fits no
/// support-vector model, so `svr` is refused unless it came with `all`.
fn models(names: &[String], what: &str) -> Result<Vec<ModelKind>, Failure> {
    let sel = ModelSelection::parse(names).map_err(|e| bad(format!("{what}: {e}")))?;
    if sel.svr && !sel.all {
        return Err(bad(format!(
            "{what}: the lab fits no support-vector model (svr); `mrlab fit damper --model svr` trains one"
        )));
    }
    Ok(sel.models)
}

/// Exit code of a completed run that skipped files.
const SKIPPED_EXIT: u8 = 3;

pub fn lab(a: LabArgs, g: &mut Global) -> Result<(), Failure> {
    let mut s = LabSettings::new(a.input.clone(), a.out.clone());
    s.sidecars = g.sidecars.clone();
    s.baseline = a.baseline.clone();
    s.strict = a.strict;
    s.damper_per_test = models(&a.damper_models, "--damper-models")?;
    s.damper_global = models(&a.global_models, "--global-models")?;
    s.cross_validated = models(&a.cv_models, "--cv-models")?;
    s.cv_key = a.cv;
    let t0 = std::time::Instant::now();
    let out = match mrlab_lab::run(&s, &mut g.progress) {
        Ok(o) => o,
        Err(e) if e.is_input_error() => return Err(Failure::bad_input(anyhow::Error::from(e))),
        Err(e) => return Err(anyhow::Error::from(e).into()),
    };
    let r = &out.results;
    let secs = t0.elapsed().as_secs_f64();
    if g.json {
        print_json(&serde_json::json!({
            "report": out.report, "results": out.results_file, "files": r.files.len(), "skipped": r.skipped, "tests": r.tests.len(),
            "flow_curves": r.flow_curves.len(), "rig_tests": r.rig_tests.len(), "damper_global": r.damper_global.iter().map(|g| serde_json::json!({"model": g.model, "median_nrmse": g.fit.nrmse, "file": a.out.join(&g.model_file), "how": g.how})).collect::<Vec<_>>(),
            "reuse": r.reuse, "comparison": r.comparison.as_ref().map(|c| serde_json::json!({"added": c.added, "removed": c.removed, "changed_beyond_uncertainty": c.params.iter().filter(|p| p.verdict == "changed beyond its uncertainty").count(), "rankings_changed": c.rankings.len()})),
            "seconds": secs
        }))?;
    } else {
        println!(
            "{} files, {} tests ({} flow curves, {} current sweeps, {} rig tests) in {:.1} s",
            r.files.len(),
            r.tests.len(),
            r.flow_curves.len(),
            r.current_sweeps.len(),
            r.rig_tests.len(),
            secs
        );
        println!(
            "work units: {} computed, {} reused from {}",
            r.reuse.computed,
            r.reuse.reused,
            a.out.join(mrlab_lab::CACHE_DIR).display()
        );
        for gm in &r.damper_global {
            println!(
                "global {} model: median NRMSE {} over {} tests ({}), saved as {}",
                gm.model,
                gm.fit.nrmse.map_or("–".into(), |v| mrlab_report::fmt_sig(v, 3)),
                gm.training.len(),
                gm.how,
                a.out.join(&gm.model_file).display()
            );
        }
        if let Some(c) = &r.comparison {
            println!(
                "against {}: {} tests added, {} removed, {} parameters changed beyond their uncertainty, {} rankings \
                    changed",
                c.baseline,
                c.added.len(),
                c.removed.len(),
                c.params.iter().filter(|p| p.verdict == "changed beyond its uncertainty").count(),
                c.rankings.len()
            );
        }
        for k in &r.skipped {
            eprintln!("skipped {}: {}", k.path, k.reason);
        }
        println!("report: {}", out.report.display());
    }
    if r.skipped.is_empty() {
        Ok(())
    } else {
        Err(Failure {
            code: SKIPPED_EXIT,
            error: anyhow::anyhow!(
                "{} of {} files could not be read and were skipped (listed in {}); --strict makes this an error",
                r.skipped.len(),
                r.skipped.len() + r.files.len(),
                out.report.display()
            ),
        })
    }
}

pub fn datasets(c: DatasetsCommand, g: &mut Global) -> Result<(), Failure> {
    let (a, manifest) = match c {
        DatasetsCommand::List(a) => (a, None),
        DatasetsCommand::Select(s) => (s.common, s.manifest),
    };
    let DatasetsArgs { dir, filter } = a;
    if !dir.join(DatasetIndex::FILE).is_file() {
        return Err(bad(format!(
            "{}: no {} (expected an `mrlab ingest --out` directory, or the tables/ folder of a lab run)",
            dir.display(),
            DatasetIndex::FILE
        )));
    }
    let filter = filter.as_deref().map(Filter::parse).transpose().map_err(Failure::bad_input)?;
    let index = DatasetIndex::load(&dir).map_err(Failure::bad_input)?;
    let sel = mrlab_ingest::manifest::select(&index, filter.as_ref());
    if let Some(m) = &manifest {
        if sel.is_empty() {
            return Err(bad(format!(
                "no test matches --where '{}': nothing written",
                filter.as_ref().map_or("", |f| f.text())
            )));
        }
        Manifest::build(&dir, filter.as_ref())
            .and_then(|mf| mf.save(m))
            .with_context(|| format!("writing {}", m.display()))
            .map_err(Failure::bad_input)?;
    }
    if g.json {
        print_json(
            &serde_json::json!({"dir": dir, "where": filter.as_ref().map(Filter::text), "manifest": manifest, "tests": sel}),
        )?;
        return Ok(());
    }
    println!("{:<40} {:<16} {:>8}  conditions", "test", "kind", "rows");
    for e in &sel {
        let kind = serde_json::to_value(e.kind).ok().and_then(|v| v.as_str().map(str::to_owned)).unwrap_or_default();
        println!("{:<40} {:<16} {:>8}  {}", e.id, kind, e.n_rows, mrlab_lab::conditions_text(&e.conditions));
    }
    println!(
        "{} of {} tests{}",
        sel.len(),
        index.tests.len(),
        manifest.map_or(String::new(), |m| format!("; selection saved to {}", m.display()))
    );
    Ok(())
}
