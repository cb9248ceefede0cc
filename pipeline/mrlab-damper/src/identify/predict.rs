//! A fitted model on a record: over its window (with metrics) or whole.

use super::Identified;
use super::pipeline::MAX_STEP_DOUBLINGS;
use super::settings::IdentifySettings;
use super::window::{Window, command_series, sim_input, window};
use crate::RigRecord;
use crate::analysis::TestAnalysis;
use crate::integrate::{ParamMap, Scheme, SimInput, forces};
use crate::metrics::{Metrics, compare};
use crate::model::Dynamics;

/// Predicts a record with a fitted model over its window; returns (model force over the
/// simulated samples, the window, metrics).
pub fn predict(
    id: &Identified,
    rec: &RigRecord,
    analysis: Option<&TestAnalysis>,
    s: &IdentifySettings,
) -> (Vec<f64>, Window, Metrics) {
    let w = window(rec, analysis, s.max_cycles, s.warmup_cycles);
    let model = id.model.dynamics();
    let sim = w.sim.clone();
    let u = command_series(rec, id.eta_1_s, sim.clone());
    let inp = sim_input(rec, sim.clone(), &u);
    let pm = ParamMap { layout: &id.layout, theta: &id.theta, ranges: &id.ranges };
    let f = forces_on_new_record(model.as_ref(), &pm, &inp, id.scheme);
    let fit = w.fit.start - sim.start..w.fit.end - sim.start;
    let m = compare(&rec.f_n[sim.clone()], &f, &rec.x_m[sim], fit);
    (f, w, m)
}

/// The model force over a whole record (from rest at its first sample), with the model's scheme.
pub fn simulate_record(id: &Identified, rec: &RigRecord) -> Vec<f64> {
    let scheme = id.scheme;
    let model = id.model.dynamics();
    let u = command_series(rec, id.eta_1_s, 0..rec.len());
    let inp = SimInput { dt: rec.dt_s, x: &rec.x_m, v: &rec.v_m_s, a: &rec.a_m_s2, u: &u };
    let pm = ParamMap { layout: &id.layout, theta: &id.theta, ranges: &id.ranges };
    forces_on_new_record(model.as_ref(), &pm, &inp, scheme)
}

/// The model force on a record it was not fitted on. An automatic scheme chooses its sub-steps
/// from this record's rates; where that still diverges (a non-finite force: the implicit
/// stage's iteration can fail on a stiff hysteresis whose asymmetry `r` is not 0), the sub-steps
/// are doubled, up to `MAX_STEP_DOUBLINGS + 2` times, as the fit refines its own step. A fixed
/// scheme is used as given.
fn forces_on_new_record(model: &dyn Dynamics, pm: &ParamMap<'_>, inp: &SimInput<'_>, scheme: Scheme) -> Vec<f64> {
    let (mut f, _) = forces(model, pm, inp, scheme);
    let mut d = match scheme {
        Scheme::Auto => 0,
        Scheme::AutoRefined { doublings } => doublings,
        _ => return f,
    };
    while f.iter().any(|v| !v.is_finite()) && d < MAX_STEP_DOUBLINGS + 2 {
        d += 1;
        f = forces(model, pm, inp, Scheme::AutoRefined { doublings: d }).0;
    }
    f
}
