//! One command-dependent model over many records, started from their per-test fits.

use nalgebra::{DMatrix, DVector};

use mrlab_core::Observe;

use super::Identified;
use super::pipeline::identify;
use super::problem::IdProblem;
use super::settings::IdentifySettings;
use super::window::prepare;
use crate::analysis::TestAnalysis;
use crate::metrics::median;
use crate::model::{Layout, ModelKind, SlotParam};
use crate::{DamperError, Result, RigRecord};

/// Starting fit vector of a global model from per-test fits: command-dependent slots by a
/// least-squares polynomial of the per-test values against the command, shared slots by their
/// median.
pub fn global_start(layout: &Layout, per_test: &[(f64, &Identified)]) -> Vec<f64> {
    let mut out = vec![0.0; layout.len()];
    for (j, slot) in layout.slots.iter().enumerate() {
        if slot.param == SlotParam::RigMass {
            continue;
        }
        let pts: Vec<(f64, f64)> = per_test
            .iter()
            .filter_map(|(u, id)| {
                let v =
                    id.layout.slots.iter().position(|s| s.param == slot.param && s.power == 0).map(|k| id.theta[k])?;
                v.is_finite().then_some((*u, v))
            })
            .collect();
        if pts.is_empty() {
            continue;
        }
        if layout.slots.iter().any(|s| s.param == slot.param && s.rate) {
            // a exp(λ u): log-linear regression of positive per-test values, else constant
            let (a, lam) = if pts.iter().all(|p| p.1 > 0.0) && pts.len() >= 2 {
                let ln: Vec<(f64, f64)> = pts.iter().map(|p| (p.0, p.1.ln())).collect();
                let (slope, icpt) = line_fit(&ln);
                (icpt.exp(), slope)
            } else {
                (median(pts.iter().map(|p| p.1)), 0.0)
            };
            out[j] = if slot.rate { lam } else { a };
            continue;
        }
        let degree = layout.slots.iter().filter(|s| s.param == slot.param).map(|s| s.power).max().unwrap_or(0) as usize;
        if degree == 0 {
            out[j] = median(pts.iter().map(|p| p.1));
        } else {
            let deg = degree.min(pts.len().saturating_sub(1));
            let a = DMatrix::from_fn(pts.len(), deg + 1, |i, q| pts[i].0.powi(q as i32));
            let b = DVector::from_iterator(pts.len(), pts.iter().map(|p| p.1));
            let sol = a.svd(true, true).solve(&b, 1e-12).ok();
            out[j] = sol.and_then(|s| s.get(slot.power as usize).copied()).unwrap_or(0.0);
        }
    }
    out
}

/// Identifies one command-dependent model over many records, started from their per-test fits:
/// candidate starts are the regression of the per-test parameters on the command
/// ([`global_start`]) and, for each per-test fit, the same with that fit's shared (shape)
/// parameters; the two best on the short search window are refined by Levenberg-Marquardt and
/// the better result kept. Global fits use at most [`GLOBAL_CYCLES`] steady cycles per record at
/// [`GLOBAL_SAMPLES_PER_CYCLE`] samples per cycle.
///
/// # Errors
/// Settings errors, or fitter failures.
pub fn identify_global(
    model: ModelKind,
    layout: Layout,
    recs: &[(&RigRecord, Option<&TestAnalysis>)],
    per_test: &[&Identified],
    s: &IdentifySettings,
    obs: &mut dyn Observe,
) -> Result<Identified> {
    identify_global_from(model, layout, recs, per_test, s, 2, obs)
}

/// The local-fit settings of a global model (fewer cycles and samples than a per-test fit).
fn global_settings(s: &IdentifySettings) -> IdentifySettings {
    IdentifySettings {
        max_cycles: s.max_cycles.min(GLOBAL_CYCLES),
        fit_samples_per_cycle: if s.fit_samples_per_cycle == 0 {
            GLOBAL_SAMPLES_PER_CYCLE
        } else {
            s.fit_samples_per_cycle.min(GLOBAL_SAMPLES_PER_CYCLE)
        },
        tolerance: s.tolerance.max(GLOBAL_TOLERANCE),
        ..s.clone()
    }
}

/// Refits a global model from a known parameter vector (a previous global fit of the same
/// layout, for example on last week's records): the local fit of [`identify_global`] without
/// its candidate search. Used by incremental lab runs when tests were added or removed.
///
/// # Errors
/// As [`identify_global`]; a start whose length differs from the layout's.
pub fn refine_global(
    model: ModelKind,
    layout: Layout,
    recs: &[(&RigRecord, Option<&TestAnalysis>)],
    start: &[f64],
    s: &IdentifySettings,
    obs: &mut dyn Observe,
) -> Result<Identified> {
    if start.len() != layout.len() || recs.is_empty() {
        return Err(DamperError::Settings(format!(
            "a start of {} values for a layout of {} parameters over {} records",
            start.len(),
            layout.len(),
            recs.len()
        )));
    }
    identify(model, layout, recs, &global_settings(s), Some(start), obs)
}

/// [`identify_global`] refining the `starts_kept` best candidate starts (cross-validation uses
/// one).
///
/// # Errors
/// As [`identify_global`].
pub fn identify_global_from(
    model: ModelKind,
    layout: Layout,
    recs: &[(&RigRecord, Option<&TestAnalysis>)],
    per_test: &[&Identified],
    s: &IdentifySettings,
    starts_kept: usize,
    obs: &mut dyn Observe,
) -> Result<Identified> {
    if recs.len() != per_test.len() || recs.is_empty() {
        return Err(DamperError::Settings(format!("{} records but {} per-test fits", recs.len(), per_test.len())));
    }
    let gs = global_settings(s);
    let starts: Vec<(f64, &Identified)> = recs
        .iter()
        .zip(per_test)
        .map(|((r, _), id)| {
            let (a, b) = r.command.range();
            (0.5 * (a + b), *id)
        })
        .collect();
    let base = global_start(&layout, &starts);
    let shared_slot = |j: usize| {
        let sl = &layout.slots[j];
        sl.param != SlotParam::RigMass
            && sl.power == 0
            && !layout.slots.iter().any(|t| t.param == sl.param && t.power > 0)
    };
    let mut candidates = vec![base.clone()];
    for id in per_test {
        let mut c = base.clone();
        for j in 0..layout.len() {
            if shared_slot(j)
                && let Some(k) = id.layout.slots.iter().position(|t| t.param == layout.slots[j].param && t.power == 0)
            {
                c[j] = id.theta[k];
            }
        }
        candidates.push(c);
    }
    let short = prepare(recs, gs.search_cycles, gs.warmup_cycles, gs.search_samples_per_cycle);
    let sp = IdProblem::new(model, layout.clone(), short, &gs, None)?;
    let mut r = vec![0.0; sp.n_res];
    let mut ranked: Vec<(f64, usize)> = candidates
        .iter()
        .enumerate()
        .map(|(k, c)| {
            // clamp the free slots into their ranges before evaluating
            let mut th = c.clone();
            for j in sp.free() {
                let (a, b, _) = sp.slot_range(j);
                th[j] = th[j].clamp(a.min(b), a.max(b));
            }
            sp.evaluate(&th, sp.eta_value, true, &mut r);
            (r.iter().map(|v| v * v).sum::<f64>(), k)
        })
        .collect();
    ranked.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
    let mut best: Option<(f64, Identified)> = None;
    for &(_, k) in ranked.iter().take(starts_kept.max(1)) {
        let mut st = candidates[k].clone();
        for j in sp.free() {
            let (a, b, _) = sp.slot_range(j);
            st[j] = st[j].clamp(a.min(b), a.max(b));
        }
        let fitted = identify(model, layout.clone(), recs, &gs, Some(&st), obs)?;
        let cost: f64 =
            fitted.per_record.iter().map(|(_, m)| if m.nrmse.is_finite() { m.nrmse * m.nrmse } else { 1e6 }).sum();
        if best.as_ref().is_none_or(|(c, _)| cost < *c) {
            best = Some((cost, fitted));
        }
    }
    best.map(|b| b.1).ok_or_else(|| DamperError::Settings("no global start".into()))
}

/// Least-squares line through `(x, y)` points: `(slope, intercept)` (slope 0 when every `x` is
/// equal).
fn line_fit(pts: &[(f64, f64)]) -> (f64, f64) {
    let n = pts.len() as f64;
    let (mx, my) = (pts.iter().map(|p| p.0).sum::<f64>() / n, pts.iter().map(|p| p.1).sum::<f64>() / n);
    let sxy: f64 = pts.iter().map(|p| (p.0 - mx) * (p.1 - my)).sum();
    let sxx: f64 = pts.iter().map(|p| (p.0 - mx).powi(2)).sum();
    let slope = if sxx > 0.0 { sxy / sxx } else { 0.0 };
    (slope, my - slope * mx)
}

/// Steady cycles per record used by global fits (many records: two cycles each suffice).
pub const GLOBAL_CYCLES: usize = 2;
/// Samples per cycle of global fits (metrics are computed at the full rate).
pub const GLOBAL_SAMPLES_PER_CYCLE: usize = 100;
/// Relative tolerance of global fits.
pub const GLOBAL_TOLERANCE: f64 = 1e-7;
