//! Chapter 4: MR fluid rheology, design of experiments, regression/ANOVA and PSO.
//!
//! Every number the chapter states is recomputed from what the thesis publishes (Tables
//! 4.1-4.11) with mrlab's own stages, and compared row by row. Where the thesis cannot be
//! matched, the analysis that reproduces it is searched for and shown (transforms, coding,
//! excluded or corrected runs); where it still cannot, the reason is stated.

mod damper;
mod doe;
pub(crate) use doe::df_cell;
mod opt;
mod rheo;

use mrlab_core::Progress;

use crate::{ChapterOutput, Context, Result};

pub(crate) use crate::chapter::Chapter as Ch4;

/// Builds chapter 4.
///
/// # Errors
/// Missing or malformed shipped datasets, or stage failures.
pub(crate) fn build(ctx: &Context, progress: &mut dyn Progress) -> Result<ChapterOutput> {
    let claims = crate::chapter_claims(ctx, 4)?;
    let mut ch = Ch4::new(ctx, 4, claims);
    progress.start("chapter 4: rheology", None);
    rheo::reconstructed(&mut ch)?;
    rheo::real_flow_curves(&mut ch, progress)?;
    progress.finish();
    progress.start("chapter 4: damper force", None);
    damper::section(&mut ch)?;
    progress.finish();
    progress.start("chapter 4: DOE and ANOVA", None);
    doe::section(&mut ch)?;
    progress.finish();
    progress.start("chapter 4: PSO and MOPSO", None);
    opt::section(&mut ch)?;
    progress.finish();
    rheo::not_reproducible(&mut ch);
    Ok(ch.finish(
        "MR fluid rheology, design of experiments and PSO",
        "Chapter 4: MR fluid rheology, design of experiments, regression/ANOVA and PSO",
        "Reproduction of thesis sections 4.4-4.8 and Appendices A-B, and the same analysis on real flow curves",
        "Chapter 4 characterises three carbonyl-iron MR fluids (25, 30 and 35 vol%) in an MCR 302 rheometer with an \
            MRD cell, turns the yield stress into the force of a flow-mode damper, designs a 27-run experiment over \
            gap, particle fraction and current, fits quadratic response surfaces, and maximises them with PSO. mrlab \
            recomputes every step from the published tables.",
        "Every reproduced cell of Tables 4.5-4.11 with its published value, the reproduced value, the deviation and \
            the verdict.",
    ))
}
