//! Chapter 7: the MR fluid flow in the gap of shear, flow and mixed-mode dampers.
//!
//! The thesis ran a 3-D transient CFD (ANSYS CFX, 212 000 elements, SST k-ω turbulence, a
//! regularised Bingham fluid in the gap). The gap is 1 mm wide and 30 mm long, the flow
//! laminar (Re below 100) and quasi-steady (Womersley number below 0.4 at 3 Hz), so the fully
//! developed gap flow solved exactly (`mrlab-flow`) carries the physics; what it neglects (end
//! effects over h/L ≈ 3 %, compressibility) is estimated on the page.

mod field;
mod modes;
mod solver;
mod validation;

use mrlab_core::Progress;
use mrlab_flow::damper::{Damper, Excitation, Mode, SimSettings, Simulation};

use crate::chapter::Chapter;
use crate::{ChapterOutput, Context, ReproError, Result};

/// Currents of the chapter's figures [A].
pub(crate) const CURRENTS_A: [f64; 4] = [0.1, 0.2, 0.3, 0.4];
/// Frequencies of section 7.3.4 [Hz].
pub(crate) const FREQUENCIES_HZ: [f64; 5] = [1.0, 1.5, 2.0, 2.5, 3.0];
/// mrlab's reading of the drive amplitude: ±10 mm, as chapter 5's rig tests (Table 7.3's
/// "stroke length 10 mm" read as the amplitude X of eq. 7.7; 5 mm is shown beside it).
pub(crate) const AMPLITUDE_M: f64 = 0.010;
/// The alternative reading (stroke = peak to peak).
pub(crate) const AMPLITUDE_ALT_M: f64 = 0.005;
/// Cycles per report simulation: the model is quasi-steady, every cycle is the same.
pub(crate) const SETTINGS: SimSettings = SimSettings { cycles: 2, steps_per_cycle: 400 };

pub(crate) fn flow_err(e: mrlab_flow::FlowError) -> ReproError {
    ReproError::Flow(e)
}

pub(crate) fn sim(d: &Damper, f_hz: f64, i_a: f64, x_m: f64) -> Result<Simulation> {
    d.simulate(&Excitation { amplitude_m: x_m, frequency_hz: f_hz, current_a: i_a }, &SETTINGS).map_err(flow_err)
}

/// The three dampers, read from the shipped TOML files (recorded for provenance).
pub(crate) fn dampers(ch: &mut Chapter<'_>) -> Result<Vec<Damper>> {
    let files = ch.dataset_files("params.ch7")?;
    let mut out = Vec::new();
    for m in Mode::ALL {
        let f = files
            .iter()
            .find(|p| p.file_name().is_some_and(|n| n.to_string_lossy() == format!("{}.toml", m.name())))
            .ok_or_else(|| ch.ctx.missing("params.ch7", format!("no {}.toml", m.name())))?;
        let d = mrlab_flow::config::read(f).map_err(flow_err)?;
        out.push(d);
    }
    Ok(out)
}

/// Builds chapter 7.
///
/// # Errors
/// Missing or malformed shipped datasets, or solver failures.
pub(crate) fn build(ctx: &Context, progress: &mut dyn Progress) -> Result<ChapterOutput> {
    let claims = crate::chapter_claims(ctx, 7)?;
    let mut ch = Chapter::new(ctx, 7, claims);
    let ds = dampers(&mut ch)?;
    progress.start("chapter 7: dampers and the gap-flow solver", None);
    modes::damper_section(&mut ch, &ds)?;
    progress.finish();
    progress.start("chapter 7: magnetostatics of the piston", None);
    field::section(&mut ch, &ds)?;
    progress.finish();
    progress.start("chapter 7: the gap-flow solver", None);
    solver::section(&mut ch, &ds)?;
    progress.finish();
    progress.start("chapter 7: rig validation", None);
    validation::section(&mut ch, &ds)?;
    progress.finish();
    progress.start("chapter 7: frequency, gap length and modes", None);
    modes::results_sections(&mut ch, &ds)?;
    progress.finish();
    Ok(ch.finish(
        "Computational fluid dynamic analysis of MR dampers",
        "Chapter 7: MR fluid flow in the gap of shear, flow and mixed-mode dampers",
        "Reproduction of thesis sections 7.2-7.3 with an exact fully developed gap-flow solver instead of 3-D CFD",
        "Chapter 7 couples a magnetostatic model (the flux density in the gap, Table 7.6) with a CFD model of the \
            fluid in the damper (ANSYS CFX) to predict force against displacement and time, validates it against the \
            chapter-5 rig at 1.5 and 2 Hz, and compares shear, flow and mixed-mode dampers (Table 7.1). mrlab solves \
            the fully developed, quasi-steady gap flow exactly (Bingham plug flow in the annulus, with moving walls), \
            checks its own finite-volume solver and an independent code against it, and recomputes every printed \
            number from the thesis's inputs.",
        "Every compared number of chapter 7 beyond the headline claims.",
    ))
}
