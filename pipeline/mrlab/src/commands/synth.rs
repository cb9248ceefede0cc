use anyhow::Context as _;

use super::Global;
use crate::cli::SynthArgs;
use crate::output::{BadInput, Failure, print_json};

pub fn run(a: SynthArgs, g: &mut Global) -> Result<(), Failure> {
    if a.what == "rig" {
        return rig(&a, g);
    }
    if a.what != "rheometer" {
        return Err(Failure::bad_input(BadInput(format!(
            "unknown synth target '{}': expected rheometer or rig",
            a.what
        ))));
    }
    let printed = mrlab_ingest::synth::table_4_5(&a.table).map_err(|m| Failure::bad_input(BadInput(m)))?;
    let rows = mrlab_ingest::synth::reconstruction_rows(&printed);
    let written = write_all(&a.out, &mrlab_ingest::synth::all_exports(&rows, a.seed))?;
    if g.json {
        print_json(&serde_json::json!({"files": written, "seed": a.seed}))?;
    } else {
        for p in &written {
            println!("{}", p.display());
        }
        println!(
            "{} reconstructed RheoCompass exports (seeds {}..{}); labelled 'reconstructed from published fits'",
            written.len(),
            a.seed,
            a.seed + written.len() as u64 - 1
        );
    }
    Ok(())
}

/// `mrlab synth rig`: the thesis's chapter-5 rig tests, reconstructed.
fn rig(a: &SynthArgs, g: &mut Global) -> Result<(), Failure> {
    let targets = mrlab_damper::synth::ThesisTargets::section_5_4();
    let cal = mrlab_damper::synth::calibrate(targets, !a.unconstrained).context("calibrating the reconstruction")?;
    // the default --seed belongs to the rheometer exports; the rig records use their own
    let seed = if a.seed == 4501 { mrlab_damper::synth::RigNoise::default().seed } else { a.seed };
    let noise = mrlab_damper::synth::RigNoise { seed, ..Default::default() };
    let written = write_all(&a.out, &mrlab_damper::synth::rig_exports(&cal, &noise))?;
    if g.json {
        print_json(&serde_json::json!({"files": written, "seed": seed, "calibration": cal, "misses": cal.misses()}))?;
    } else {
        for p in &written {
            println!("{}", p.display());
        }
        let m = cal.misses();
        println!(
            "{} reconstructed rig records (seed {seed}); alpha(I) = {:.2} + {:.2} I N, c(I) = {:.1} + {:.1} I N s/m; \
                misses of the printed numbers: peak 0.1 A {:+.2} %, peak 0.4 A {:+.2} %, 2/1 Hz ratio {:+.2} %, energy \
                ratio {:+.2} %",
            written.len(),
            cal.alpha.0,
            cal.alpha.1,
            cal.c.0,
            cal.c.1,
            m[0] * 100.0,
            m[1] * 100.0,
            m[2] * 100.0,
            m[3] * 100.0
        );
    }
    Ok(())
}

/// Writes generated files into `dir`, each atomically; returns their paths.
fn write_all(dir: &std::path::Path, files: &[(String, Vec<u8>)]) -> anyhow::Result<Vec<std::path::PathBuf>> {
    let mut written = Vec::new();
    for (name, bytes) in files {
        let p = dir.join(name);
        mrlab_core::write_atomic(&p, bytes).with_context(|| format!("writing {}", p.display()))?;
        written.push(p);
    }
    Ok(written)
}
