//! One identification: a seeded global search on a short window, the local fit on the full
//! window, the check that the integration step has converged, the joint refinement of every
//! free slot, and the inference (intervals, identifiability and bound warnings).

use mrlab_core::{Cost, Observe};
use mrlab_fit::{LmSettings, levenberg_marquardt};
use mrlab_optim::Bounds;
use mrlab_optim::pso::pso;

use super::Estimate;
use super::Identified;
use super::problem::{Full, IdProblem, SlotRole, VarPro};
use super::settings::{ETA_FIT_RANGE_1_S, ETA_FIT_START_1_S, Eta, IdentifySettings, default_particles, pso_settings};
use super::window::{command_series, prepare, sim_input, window};
use crate::analysis::TestAnalysis;
use crate::integrate::{ParamMap, Scheme, StepCheck, forces, step_convergence};
use crate::metrics::{Metrics, compare, median};
use crate::model::{Dynamics, Layout, ModelKind, SlotParam};
use crate::signal::lag1_autocorrelation;
use crate::{DamperError, Result, RigRecord};

/// Identifies `model` on the records (each with its analysis when it is a sinusoid test).
/// One record with a constant command: a per-test fit. Several records, or a varying command:
/// pass a global `layout` (see [`Layout::global`]).
///
/// # Errors
/// Settings errors, or fitter failures.
pub fn identify(
    model: ModelKind,
    layout: Layout,
    recs: &[(&RigRecord, Option<&TestAnalysis>)],
    s: &IdentifySettings,
    start: Option<&[f64]>,
    obs: &mut dyn Observe,
) -> Result<Identified> {
    if recs.is_empty() {
        return Err(DamperError::Settings("no records to fit".into()));
    }
    let fitrecs = prepare(recs, s.max_cycles, s.warmup_cycles, s.fit_samples_per_cycle);
    let prob = IdProblem::new(model, layout.clone(), fitrecs, s, start)?;
    let free = prob.free();
    let nf = prob.n_free();
    let mut evaluations = 0usize;
    let mut warnings = Vec::new();
    // bounds of the free vector
    let mut lo = Vec::with_capacity(nf);
    let mut hi = Vec::with_capacity(nf);
    let mut logs = Vec::with_capacity(nf);
    for &j in &free {
        let (a, b, l) = prob.slot_range(j);
        lo.push(a);
        hi.push(b);
        logs.push(l);
    }
    if prob.eta == Eta::Fit {
        lo.push(ETA_FIT_RANGE_1_S.0);
        hi.push(ETA_FIT_RANGE_1_S.1);
        logs.push(true);
    }
    let mut x0: Vec<f64> = free.iter().map(|&j| prob.template[j]).collect();
    if prob.eta == Eta::Fit {
        x0.push(prob.eta_value.unwrap_or(ETA_FIT_START_1_S));
    }
    if nf > 0 && start.is_none() {
        // global search on a short window, in the unit cube (log where the range spans decades)
        let short = prepare(recs, s.search_cycles, s.warmup_cycles, s.search_samples_per_cycle);
        let sp = IdProblem::new(model, layout.clone(), short, s, None)?;
        let to_nat = |u: &[f64]| -> Vec<f64> {
            (0..nf)
                .map(|k| {
                    if logs[k] {
                        (lo[k].ln() + u[k] * (hi[k].ln() - lo[k].ln())).exp()
                    } else {
                        lo[k] + u[k] * (hi[k] - lo[k])
                    }
                })
                .collect()
        };
        let vp = VarPro { prob: &sp };
        let cost = |u: &[f64]| mrlab_fit::SumOfSquares(&vp).cost(&to_nat(u));
        let particles = if s.particles > 0 { s.particles } else { default_particles(nf) };
        let ps = pso_settings(particles, s.iterations, s.seed);
        let bounds = Bounds::new(vec![0.0; nf], vec![1.0; nf])?;
        let best = pso(&cost, &bounds, &ps, obs)?;
        evaluations += sp.calls.load(std::sync::atomic::Ordering::Relaxed);
        x0 = to_nat(&best.x);
    }
    // local refinement of the free slots (variable projection), then convergence in the step:
    // while halving the step on the most demanding record changes the output by more than
    // STEP_TOLERANCE of the fit error, double the sub-steps and polish the fit again
    let mut prob = prob;
    let mut theta;
    let mut eta;
    let mut free_vals = x0.clone();
    let mut doublings = 0u32;
    loop {
        let vp = VarPro { prob: &prob };
        if nf > 0 {
            let mut ls = LmSettings::new(nf).with_bounds(lo.clone(), hi.clone());
            ls.max_iter = if doublings == 0 { s.lm_max_iter } else { 50 };
            ls.ftol = s.tolerance;
            ls.xtol = s.tolerance;
            ls.gtol = s.tolerance * 0.1;
            let rep = levenberg_marquardt(&vp, &free_vals, &ls, obs)?;
            if rep.termination == mrlab_fit::Termination::MaxIterations && doublings == 0 {
                warnings.push(format!(
                    "the local fit stopped at its iteration limit ({}; fit damper --lm-max-iter \
                    raises it) before converging",
                    s.lm_max_iter
                ));
            }
            free_vals = rep.params.clone();
            let (th, e) = prob.theta_from_free(&rep.params);
            let mut r = vec![0.0; prob.n_res];
            theta = prob.evaluate(&th, e, true, &mut r);
            eta = e;
        } else {
            let mut r = vec![0.0; prob.n_res];
            theta = prob.evaluate(&prob.template, prob.eta_value, true, &mut r);
            eta = prob.eta_value;
        }
        let refinable = matches!(prob.scheme, Scheme::Auto | Scheme::AutoRefined { .. }) && prob.model.n_states() > 0;
        if !refinable || doublings >= MAX_STEP_DOUBLINGS {
            break;
        }
        let (per, check) =
            full_rate_metrics(prob.model.as_ref(), &layout, &theta, &prob.ranges, eta, recs, s, prob.scheme);
        let med = median(per.iter().map(|(_, m)| m.nrmse));
        if !(check.change_nrmse > STEP_TOLERANCE * med) {
            break;
        }
        doublings += 1;
        let refined = IdentifySettings { scheme: Scheme::AutoRefined { doublings }, ..s.clone() };
        let start_theta = theta.clone();
        evaluations += prob.calls.load(std::sync::atomic::Ordering::Relaxed);
        prob = IdProblem::new(
            model,
            layout.clone(),
            prepare(recs, s.max_cycles, s.warmup_cycles, s.fit_samples_per_cycle),
            &refined,
            Some(&start_theta),
        )?;
    }
    let s_final = IdentifySettings { scheme: prob.scheme, ..s.clone() };
    let s = &s_final;
    // joint refinement of every non-fixed slot: covariance and intervals
    let slots: Vec<usize> = (0..prob.roles.len()).filter(|&j| prob.roles[j] != SlotRole::Fixed).collect();
    let fp = Full { prob: &prob, slots: slots.clone(), theta: theta.clone() };
    let mut p0: Vec<f64> = slots.iter().map(|&j| theta[j]).collect();
    let mut flo: Vec<f64> = Vec::new();
    let mut fhi: Vec<f64> = Vec::new();
    let dependent = layout.is_command_dependent();
    for &j in &slots {
        if prob.roles[j] == SlotRole::Free {
            let (a, b, _) = prob.slot_range(j);
            flo.push(a);
            fhi.push(b);
        } else {
            // sign-constrained linear parameters keep their sign in a per-test polish, and the
            // rig mass under physical ranges in any
            let sl = &layout.slots[j];
            let signed = match sl.param {
                SlotParam::RigMass => prob.physical,
                SlotParam::Model(k) => prob.specs[k].lo >= 0.0 && !dependent,
            };
            flo.push(if signed { 0.0 } else { f64::NEG_INFINITY });
            fhi.push(f64::INFINITY);
        }
    }
    if prob.eta == Eta::Fit {
        p0.push(eta.unwrap_or(ETA_FIT_START_1_S));
        flo.push(ETA_FIT_RANGE_1_S.0);
        fhi.push(ETA_FIT_RANGE_1_S.1);
    }
    // the variable-projection optimum is a stationary point of the joint problem: no
    // iterations, only the Jacobian there (and the fitter's Gauss-Newton polish)
    let mut ls = LmSettings::new(p0.len()).with_bounds(flo.clone(), fhi.clone());
    ls.max_iter = 0;
    let rep = levenberg_marquardt(&fp, &p0, &ls, obs)?;
    // keep the joint optimum only if it is at least as good
    let mut r_vp = vec![0.0; prob.n_res];
    let _ = prob.evaluate(&theta, eta, false, &mut r_vp);
    let ssr_vp: f64 = r_vp.iter().map(|v| v * v).sum();
    let (theta_final, eta_final, residuals) = if rep.ssr <= ssr_vp {
        let mut th = theta.clone();
        for (k, &j) in slots.iter().enumerate() {
            th[j] = rep.params[k];
        }
        let e = if prob.eta == Eta::Fit { rep.params.last().copied() } else { eta };
        let mut r = vec![0.0; prob.n_res];
        let _ = prob.evaluate(&th, e, false, &mut r);
        (th, e, r)
    } else {
        (theta.clone(), eta, r_vp)
    };
    theta = theta_final;
    evaluations += prob.calls.load(std::sync::atomic::Ordering::Relaxed);
    let rho = lag1_autocorrelation(&residuals).clamp(-0.99, 0.99);
    let inflate = ((1.0 + rho) / (1.0 - rho)).max(1.0).sqrt();
    let tq = student_t(rep.dof);
    let mut estimates = Vec::new();
    let mut k = 0;
    for (j, slot) in layout.slots.iter().enumerate() {
        let fixed = prob.roles[j] == SlotRole::Fixed;
        let (value, se, at_bound) = if fixed {
            (theta[j], f64::NAN, false)
        } else {
            let se = rep.std_errors.get(k).copied().unwrap_or(f64::NAN) * inflate;
            let ab = match prob.roles[j] {
                SlotRole::Free => {
                    let (a, b, _) = prob.slot_range(j);
                    let span = (b - a).abs();
                    (theta[j] - a).abs() <= 1e-6 * span || (b - theta[j]).abs() <= 1e-6 * span
                }
                // a sign-constrained linear parameter held at zero by its constraint
                SlotRole::Linear => prob.sign_constrained(j) && theta[j].abs() <= 1e-9 * prob.slot_scale(j),
                SlotRole::Fixed => false,
            };
            k += 1;
            (theta[j], se, ab)
        };
        estimates.push(Estimate {
            name: slot.name.clone(),
            unit: slot.unit.clone(),
            value,
            std_error: se,
            interval: (value - tq * se, value + tq * se),
            fixed,
            at_bound,
        });
    }
    if prob.eta == Eta::Fit {
        let v = eta_final.unwrap_or(f64::NAN);
        let se = rep.std_errors.last().copied().unwrap_or(f64::NAN) * inflate;
        estimates.push(Estimate {
            name: "eta".into(),
            unit: "1/s".into(),
            value: v,
            std_error: se,
            interval: (v - tq * se, v + tq * se),
            fixed: false,
            at_bound: false,
        });
    }
    // identifiability: correlations and relative widths
    let names: Vec<String> = estimates.iter().filter(|e| !e.fixed).map(|e| e.name.clone()).collect();
    let cov = &rep.covariance;
    let m = names.len().min(cov.len());
    let mut corr = vec![vec![f64::NAN; m]; m];
    for a in 0..m {
        for b in 0..m {
            let d = (cov[a][a] * cov[b][b]).sqrt();
            corr[a][b] = if d > 0.0 { cov[a][b] / d } else { f64::NAN };
        }
    }
    for a in 0..m {
        for b in a + 1..m {
            if corr[a][b].abs() > 0.99 {
                warnings.push(format!(
                    "{} and {} are correlated (ρ = {:.4}): not separately identifiable from these records",
                    names[a], names[b], corr[a][b]
                ));
            }
        }
    }
    for e in &estimates {
        if e.at_bound {
            warnings.push(format!("{} ended on a bound of its search range ({})", e.name, fmt_g(e.value)));
        } else if !e.fixed && e.std_error.is_finite() && e.value != 0.0 && (tq * e.std_error / e.value.abs()) > 1.0 {
            warnings.push(format!(
                "{} is poorly determined: 95 % interval ±{:.0} % of its value",
                e.name,
                100.0 * tq * e.std_error / e.value.abs()
            ));
        } else if !e.fixed && !e.std_error.is_finite() {
            warnings.push(format!("{} is not determined by these records (singular Jacobian)", e.name));
        } else if !e.fixed && e.value != 0.0 && e.std_error <= 1e-9 * e.value.abs() {
            warnings.push(format!(
                "{} = {} has an interval of zero width (standard error {:.1e}): the Jacobian does not see it move, \
                    which is a flat or degenerate spot of the fit, not a precise estimate",
                e.name,
                fmt_g(e.value),
                e.std_error
            ));
        }
        if !e.fixed && e.value < 0.0 {
            match e.name.as_str() {
                "m_e" => warnings.push(format!(
                    "m_e = {} kg: a negative rig mass is unphysical (inertia and stiffness trade off in these records)",
                    fmt_g(e.value)
                )),
                "k1" | "k0" | "k_x" => warnings.push(format!(
                    "{} = {} N/m: a negative stiffness (on a sinusoid it stands in for the moving mass, m ω² x)",
                    e.name,
                    fmt_g(e.value)
                )),
                _ => {}
            }
        }
    }
    if rho > 0.5 {
        warnings.push(format!(
            "residuals are strongly autocorrelated (lag-1 ρ = {rho:.3}): intervals are widened by \
            {inflate:.2}x for it, and the model misses systematic features of the loop"
        ));
    }
    // per-record metrics at the full rate, and the step check on the most demanding record
    let (per_record, step_check) =
        full_rate_metrics(prob.model.as_ref(), &layout, &theta, &prob.ranges, eta_final, recs, s, s.scheme);
    let med = median(per_record.iter().map(|(_, m)| m.nrmse));
    if step_check.change_nrmse > STEP_TOLERANCE * med {
        warnings.push(format!(
            "the output changes by {:.2e} (NRMSE) when the step is halved, against a fit NRMSE of \
            {med:.3}: use more sub-steps",
            step_check.change_nrmse
        ));
    }
    Ok(Identified {
        model,
        layout,
        theta,
        eta_1_s: eta_final,
        estimates,
        per_record,
        ranges: prob.ranges.clone(),
        scales: prob.scales,
        scheme: s.scheme,
        step_check,
        warnings,
        evaluations,
        residual_lag1: rho,
        correlation: corr,
    })
}

/// A fit counts as converged in the step when halving the step changes the model output by
/// less than this fraction of the fit's median NRMSE.
pub const STEP_TOLERANCE: f64 = 0.05;
/// Most doublings of the sub-steps an identification tries.
pub const MAX_STEP_DOUBLINGS: u32 = 4;

/// Metrics of every record at the full rate over its window, and the step check on the record
/// that moves fastest per sample.
#[allow(clippy::too_many_arguments)]
fn full_rate_metrics(
    model: &dyn Dynamics,
    layout: &Layout,
    theta: &[f64],
    ranges: &[(f64, f64)],
    eta: Option<f64>,
    recs: &[(&RigRecord, Option<&TestAnalysis>)],
    s: &IdentifySettings,
    scheme: Scheme,
) -> (Vec<(String, Metrics)>, StepCheck) {
    let mut per_record = Vec::new();
    let mut worst = (0usize, 0.0f64);
    for (r, (rec, a)) in recs.iter().enumerate() {
        let w = window(rec, *a, s.max_cycles, s.warmup_cycles);
        let sim = w.sim.clone();
        let u = command_series(rec, eta, sim.clone());
        let inp = sim_input(rec, sim.clone(), &u);
        let pm = ParamMap { layout, theta, ranges };
        let (f, _) = forces(model, &pm, &inp, scheme);
        let fit = w.fit.start - sim.start..w.fit.end - sim.start;
        per_record.push((rec.id.clone(), compare(&rec.f_n[sim.clone()], &f, &rec.x_m[sim.clone()], fit)));
        let demand = rec.v_m_s[sim].iter().fold(0.0f64, |m, v| m.max(v.abs())) * rec.dt_s;
        if demand > worst.1 {
            worst = (r, demand);
        }
    }
    let (wrec, wa) = recs[worst.0];
    let sim = window(wrec, wa, s.max_cycles, s.warmup_cycles).sim;
    let u = command_series(wrec, eta, sim.clone());
    let inp = sim_input(wrec, sim.clone(), &u);
    let pm = ParamMap { layout, theta, ranges };
    (per_record, step_convergence(model, &pm, &inp, scheme))
}

/// Two-sided 97.5 % quantile of Student's t.
fn student_t(dof: usize) -> f64 {
    use statrs::distribution::{ContinuousCDF as _, StudentsT};
    if dof == 0 {
        return f64::NAN;
    }
    StudentsT::new(0.0, 1.0, dof as f64).map(|d| d.inverse_cdf(0.975)).unwrap_or(1.96)
}

fn fmt_g(v: f64) -> String {
    if v != 0.0 && (v.abs() >= 1e5 || v.abs() < 1e-3) { format!("{v:.3e}") } else { format!("{v:.4}") }
}
