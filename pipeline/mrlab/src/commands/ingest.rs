use anyhow::Context as _;
use mrlab_ingest::{ChannelScaling, IngestSettings, Segmentation, Sidecar};

use super::Global;
use crate::cli::IngestArgs;
use crate::output::{BadInput, Failure, print_json};

/// Resolves CLI flags and the optional sidecar into ingest settings.
fn resolve(a: IngestArgs, sidecars: mrlab_ingest::SidecarDefaults) -> Result<IngestSettings, Failure> {
    if a.out.exists() && !a.out.is_dir() {
        return Err(Failure::bad_input(BadInput(format!(
            "--out {}: is a file; expected a folder for the Parquet files and index.json",
            a.out.display()
        ))));
    }
    let mut s = IngestSettings::new(a.files, a.out);
    s.zstd_level = a.zstd_level;
    s.group_by = a.group_by;
    s.format = a.format;
    let flags_given = !a.channels.is_empty()
        || a.levels.is_some()
        || !a.conditions.is_empty()
        || a.rate.is_some()
        || a.source_filter.is_some();
    let mut sidecar = match &a.sidecar {
        Some(p) => Some(Sidecar::read(p).map_err(Failure::bad_input)?),
        None if flags_given => Some(Sidecar::default()),
        None => None,
    };
    if let Some(sc) = sidecar.as_mut() {
        let mut named: Vec<&str> = Vec::new();
        for spec in &a.channels {
            let (name, rest) = spec.split_once('=').ok_or_else(|| {
                Failure::bad_input(BadInput(format!("--channel '{spec}': expected NAME=QUANTITY:UNIT:SCALE")))
            })?;
            if named.contains(&name) {
                return Err(Failure::bad_input(BadInput(format!(
                    "--channel {name} is given twice ('{spec}'): one scaling per channel"
                ))));
            }
            named.push(name);
            sc.channels.insert(name.to_owned(), ChannelScaling::parse_spec(rest).map_err(Failure::bad_input)?);
        }
        if let Some(l) = &a.levels {
            sc.segments = Some(Segmentation::parse_spec(l).map_err(Failure::bad_input)?);
        }
        for c in &a.conditions {
            let (k, v) = c
                .split_once('=')
                .ok_or_else(|| Failure::bad_input(BadInput(format!("--condition '{c}': expected NAME=VALUE"))))?;
            let value = match v.parse::<f64>() {
                Ok(x) if k != "sample" => toml::Value::Float(x),
                _ => toml::Value::String(v.to_owned()),
            };
            mrlab_ingest::check_condition(k, &value)
                .map_err(|m| Failure::bad_input(BadInput(format!("--condition '{c}': {m}"))))?;
            if a.conditions.iter().filter(|o| o.split_once('=').is_some_and(|(ok, _)| ok == k)).count() > 1 {
                return Err(Failure::bad_input(BadInput(format!(
                    "--condition {k} is given more than once: one value per condition"
                ))));
            }
            sc.conditions.insert(k.to_owned(), value);
        }
    }
    if let (Some(sc), Some(r)) = (sidecar.as_mut(), a.rate) {
        mrlab_ingest::check_rate(r).map_err(|m| Failure::bad_input(BadInput(format!("--rate {r}: {m}"))))?;
        sc.rate_hz = Some(r);
    }
    if let (Some(sc), Some(f)) = (sidecar.as_mut(), &a.source_filter) {
        mrlab_core::filter::LowPass::parse(f)
            .map_err(|m| Failure::bad_input(BadInput(format!("--source-filter {f}: {m}"))))?;
        sc.source_filter = Some(f.clone());
    }
    s.sidecar = sidecar;
    s.sidecars = sidecars;
    Ok(s)
}

pub fn run(a: IngestArgs, g: &mut Global) -> Result<(), Failure> {
    let settings = resolve(a, g.sidecars.clone())?;
    let t0 = std::time::Instant::now();
    let outcome = mrlab_ingest::ingest(&settings, &mut g.progress).context("ingest failed")?;
    let elapsed = t0.elapsed().as_secs_f64();
    for w in &outcome.warnings {
        eprintln!("warning: {w}");
    }
    if g.json {
        let v = serde_json::json!({
            "index": outcome.index_path,
            "tests": outcome.written,
            "sidecars": outcome.sidecars,
            "warnings": outcome.warnings,
            "elapsed_s": elapsed,
        });
        print_json(&v)?;
    } else {
        for s in &outcome.sidecars {
            println!("{s}");
        }
        for e in &outcome.written {
            println!("{:<40} {:>9} rows  {:?}  {}", e.id, e.n_rows, e.kind, e.file);
        }
        println!("{} tests written to {} ({:.2} s)", outcome.written.len(), settings.out_dir.display(), elapsed);
    }
    Ok(())
}
