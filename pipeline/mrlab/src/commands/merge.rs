//! `mrlab merge`: the shard files of one sweep into one file (and a CSV table).

use mrlab_core::shard::{ShardFile, merge};

use super::Global;
use crate::cli::ShardMergeArgs;
use crate::output::{Failure, print_json};

pub fn run(a: ShardMergeArgs, g: &mut Global) -> Result<(), Failure> {
    // the merged file (or its table) must not replace one of the parts it is made of
    let same = |x: &std::path::Path, y: &std::path::Path| match (std::fs::canonicalize(x), std::fs::canonicalize(y)) {
        (Ok(a), Ok(b)) => a == b,
        _ => false,
    };
    for out in std::iter::once(a.out.as_path()).chain(a.csv.as_deref()) {
        if let Some(p) = a.parts.iter().find(|p| same(p, out)) {
            return Err(Failure::bad_input(crate::output::BadInput(format!(
                "{}: is one of the parts being merged; write the merged sweep to another file",
                p.display()
            ))));
        }
    }
    // an unreadable or missing part is bad input (exit 2), as for every other input file
    let parts: Vec<ShardFile> =
        a.parts.iter().map(|p| ShardFile::read(p)).collect::<Result<_, _>>().map_err(Failure::bad_input)?;
    let m = merge(&parts, a.allow_partial).map_err(anyhow::Error::from)?;
    write(&m, &a.out, a.csv.as_deref())?;
    if g.json {
        print_json(
            &serde_json::json!({"kind": m.kind, "units": m.units, "records": m.records.len(), "shards": m.shards, "shard_count": m.shard_count, "complete": m.is_complete(), "out": a.out, "csv": a.csv}),
        )?;
    } else {
        println!(
            "{}: {} of {} units from shards {:?} of {}{} → {}",
            m.kind,
            m.records.len(),
            m.units,
            m.shards,
            m.shard_count,
            if m.is_complete() { "" } else { " (partial)" },
            a.out.display()
        );
    }
    Ok(())
}

/// Writes a shard file (and its CSV table), each atomically.
pub fn write(f: &ShardFile, out: &std::path::Path, csv: Option<&std::path::Path>) -> Result<(), Failure> {
    let text = serde_json::to_string_pretty(f).map_err(anyhow::Error::from)?;
    mrlab_core::write_atomic(out, format!("{text}\n").as_bytes()).map_err(anyhow::Error::from)?;
    if let Some(c) = csv {
        mrlab_core::write_atomic(c, f.to_csv().as_bytes()).map_err(anyhow::Error::from)?;
    }
    Ok(())
}
