use anyhow::Context as _;
use mrlab_repro::Context;

use super::Global;
use crate::cli::ReportArgs;
use crate::output::{BadInput, Failure, print_json};

pub fn run(a: ReportArgs, g: &mut Global) -> Result<(), Failure> {
    let ctx = Context::new(&a.root, &a.out, &a.work).context("reading the dataset catalog")?;
    let targets: Vec<String> = if a.target == "all" {
        mrlab_repro::BUILT_CHAPTERS
            .iter()
            .map(|n| format!("ch{n}"))
            .chain(std::iter::once("index".to_owned()))
            .collect()
    } else {
        vec![a.target.clone()]
    };
    let mut summary = Vec::new();
    for t in targets {
        if t == "index" {
            mrlab_repro::write_index(&ctx).context("building index.html")?;
            summary.push(serde_json::json!({"target": "index", "file": ctx.out_dir.join("index.html")}));
            continue;
        }
        let n: u32 = t.strip_prefix("ch").and_then(|s| s.parse().ok()).ok_or_else(|| {
            Failure::bad_input(BadInput(format!("unknown report target '{t}': expected index, all or chN")))
        })?;
        let out = if n == 8 && !a.no_rrd {
            let rrd = ctx.out_dir.join("ch8.rrd");
            std::fs::create_dir_all(&ctx.out_dir).with_context(|| format!("creating {}", ctx.out_dir.display()))?;
            let mut w = mrlab_trace::RrdWriter::create(&rrd, "mrlab_ch8", 1).context("creating the rerun recording")?;
            let out = mrlab_repro::build_chapter_with_traces(&ctx, n, &mut g.progress, &mut w)
                .with_context(|| format!("building chapter {n}"))?;
            w.finish().context("writing the rerun recording")?;
            out
        } else {
            mrlab_repro::build_chapter(&ctx, n, &mut g.progress).with_context(|| format!("building chapter {n}"))?
        };
        mrlab_repro::write_chapter(&ctx, n, &out).with_context(|| format!("writing chapter {n}"))?;
        let tally = out.results.tally();
        summary.push(serde_json::json!({"target": t, "file": ctx.out_dir.join(format!("ch{n}.html")), "rows": out.results.rows.len(), "verdicts": mrlab_core::results::Verdict::ALL.iter().map(|v| (v.label().replace(' ', "_"), serde_json::Value::from(tally.get(*v)))).collect::<serde_json::Map<String, serde_json::Value>>()}));
    }
    if g.json {
        print_json(&summary)?;
    } else {
        for s in &summary {
            println!("{}", s);
        }
    }
    Ok(())
}
