//! Chapter 5: fabrication and characterisation of the monotube MR damper, and the damper
//! models a lab fits on its own rig records.
//!
//! The thesis's rig records are not published: its printed numbers are re-derived from records
//! reconstructed from them (a consistency check of the printed numbers, labelled as such), and
//! the whole chain (rig analysis, eq. 5.8, the model zoo, global models, cross-validation, the
//! inverse model) runs on the 30 real tests of Quiroz et al. (2022).

mod laws;
mod models;
mod real;
mod thesis;

use mrlab_core::Progress;

use crate::{ChapterOutput, Context, Result};

pub(crate) use crate::chapter::Chapter as Ch5;

/// Builds chapter 5.
///
/// # Errors
/// Missing or malformed shipped datasets, or stage failures.
pub(crate) fn build(ctx: &Context, progress: &mut dyn Progress) -> Result<ChapterOutput> {
    let claims = crate::chapter_claims(ctx, 5)?;
    let mut ch = Ch5::new(ctx, 5, claims);
    progress.start("chapter 5: reconstructed rig tests", None);
    thesis::section(&mut ch)?;
    progress.finish();
    progress.start("chapter 5: real damper analysis", None);
    let real = real::section(&mut ch)?;
    progress.finish();
    if let Some(data) = real {
        models::sections(&mut ch, &data, progress)?;
    }
    Ok(ch.finish(
        "Fabrication and characterisation of a monotube MR damper",
        "Chapter 5: the MR damper on the rig, and damper models fitted on real records",
        "Reproduction of thesis sections 5.2-5.4 (reconstructed records), the same analysis on 30 real damper tests, \
            and the damper model zoo",
        "Chapter 5 builds a shear-mode monotube MR damper (Table 5.2), strokes it sinusoidally at 1, 1.5 and 2 Hz with \
            0.1-0.4 A in its coil, and reports peak forces, energy per cycle and an exponential law for the equivalent \
            damping (eq. 5.8). Its records are not published: mrlab re-derives the printed numbers from records \
            reconstructed from them, which tests whether those numbers are consistent with each other, and runs the \
            same analysis, and the damper models a lab fits, on 30 real tests of another MR damper.",
        "Every compared number of chapter 5 beyond the headline claims.",
    ))
}
