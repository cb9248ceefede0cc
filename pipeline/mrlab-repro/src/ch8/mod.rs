//! Chapter 8: semi-active suspension with the MR damper — quarter car and three-wheeler on
//! random (ISO 8608) and measured roads.
//!
//! The thesis's simulation settings (time, step, seeds, off-state damping) are not printed;
//! mrlab's choices live in `datasets/params/ch8.toml` and are listed in the report. Every
//! headline number is recomputed by Monte Carlo over road realisations with paired
//! comparisons (all controllers on the same roads) and confidence intervals.

mod inputs;
mod sections;

use mrlab_core::Progress;
use mrlab_core::trace::TraceObserver;

use crate::chapter::Chapter;
use crate::{ChapterOutput, Context, Result};

pub(crate) use inputs::{Inputs, Params};

/// Builds chapter 8; simulation traces of the showcase runs go to `traces` (the rerun
/// recording in `make`).
///
/// # Errors
/// Missing or malformed shipped datasets or settings, or simulation failures.
pub(crate) fn build(
    ctx: &Context,
    progress: &mut dyn Progress,
    traces: &mut dyn TraceObserver,
) -> Result<ChapterOutput> {
    let claims = crate::chapter_claims(ctx, 8)?;
    let mut ch = Chapter::new(ctx, 8, claims);
    let (inp, p) = inputs::read(&mut ch)?;
    sections::damper(&mut ch, &inp, &p)?;
    sections::roads(&mut ch, &inp, &p)?;
    sections::comfort(&mut ch)?;
    sections::models(&mut ch, &inp)?;
    sections::controllers(&mut ch, &inp)?;
    let sweep = sections::quarter_sweep(&mut ch, &inp, &p, progress)?;
    sections::resonance(&mut ch, &inp, &p, &sweep)?;
    sections::damper_readings(&mut ch, &inp, &p, progress)?;
    sections::three_wheeler(&mut ch, &inp, &p, progress)?;
    progress.start("chapter 8: measured road and sensitivity", None);
    sections::belgian_block(&mut ch, &inp, &p)?;
    sections::sensitivity(&mut ch, &inp, &p)?;
    progress.finish();
    progress.start("chapter 8: rerun traces", None);
    sections::traces(&mut ch, &inp, &p, traces)?;
    progress.finish();
    Ok(ch.finish(
        "Semi-active vehicle suspension with the MR damper",
        "Chapter 8: semi-active suspension — quarter car and three-wheeler on random and measured roads",
        "Reproduction of thesis sections 8.2-8.3 (Tables 8.1-8.6, Figures 8.2 and 8.7-8.13), with Monte Carlo \
            confidence intervals, standard baselines and a measured road",
        "Chapter 8 puts the MR damper (Table 8.1 force polynomial) into a quarter-car (Table 8.5) and a \
            six-degree-of-freedom three-wheeler (Table 8.6) model, controls it with a 25-rule Mamdani fuzzy controller \
            (Table 8.3) or PID (Table 8.4), and compares ride comfort and road holding with the passive suspension on \
            ISO 8608 class B and D roads. mrlab rebuilds every model, makes the damper force dissipative, runs every \
            controller on the same road realisations, and reports each headline number with its 95 % confidence \
            interval.",
        "Every reproduced table value of chapter 8 (road classes of Table 8.2) with its published value, the \
            reproduced value, the deviation and the verdict.",
    ))
}
