//! Command laws chosen by cross-validation over whole records.
//!
//! A global model's parameters follow the command by a [`ParamLaw`] each (constant, linear,
//! quadratic, exponential). Which law a parameter needs is a question of prediction, not of the
//! training error (a quadratic always fits the training records at least as well as a line):
//! [`select_laws`] refits the global model without each group of records ([`GroupKey`]; one
//! record at a time for [`GroupKey::Record`]) and scores every held-out record, then changes one
//! parameter's law at a time (coordinate descent over the candidate parameters, in order).
//! A law with more coefficients than the parameter's law so far is kept only when it lowers the
//! mean held-out NRMSE by more than [`SelectSettings::min_gain`] (relative); one with fewer is
//! kept unless it raises it by more than that: the simpler law wins a tie (parsimony, as the
//! one-standard-error rule of cross-validation).
//!
//! Every trial is a set of independent, seeded global fits: they run on every core and the
//! outcome does not depend on the number of cores.

use serde::{Deserialize, Serialize};

use crate::analysis::TestAnalysis;
use crate::identify::{Fold, Identified, IdentifySettings, cross_validate};
use crate::metrics::median;
use crate::model::{ModelKind, ParamLaw};
use crate::rig::{GroupKey, groups};
use crate::{DamperError, Result, RigRecord};

/// What [`select_laws`] tries.
#[derive(Debug, Clone, PartialEq)]
pub struct SelectSettings {
    /// Records held out together.
    pub key: GroupKey,
    /// Parameters whose law is chosen, in the order they are visited (the others keep the law
    /// the identification settings give them).
    pub candidates: Vec<String>,
    /// Laws tried for each candidate.
    pub laws: Vec<ParamLaw>,
    /// Relative tie margin of the mean held-out NRMSE: a more complex law must gain more, a
    /// simpler one may lose up to it.
    pub min_gain: f64,
}

impl SelectSettings {
    /// Checks the settings against `model`.
    ///
    /// # Errors
    /// [`DamperError::Settings`] for an unknown parameter, no laws, or a gain outside [0, 0.5].
    pub fn check(&self, model: ModelKind) -> Result<()> {
        let specs = model.dynamics().params();
        for c in &self.candidates {
            if !specs.iter().any(|p| p.name == c) {
                let names: Vec<&str> = specs.iter().map(|p| p.name).collect();
                return Err(DamperError::Settings(format!(
                    "no parameter '{c}' to choose a command law for: {} has {}",
                    model.name(),
                    names.join(", ")
                )));
            }
        }
        if self.laws.is_empty() {
            return Err(DamperError::Settings("no command laws to choose from".into()));
        }
        if !(0.0..=0.5).contains(&self.min_gain) {
            return Err(DamperError::Settings(format!(
                "the least gain of a law change must lie in [0, 0.5], found {}",
                self.min_gain
            )));
        }
        Ok(())
    }
}

/// One set of laws, cross-validated.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct LawTrial {
    /// The law of every candidate parameter in this trial.
    pub laws: Vec<(String, ParamLaw)>,
    /// The change against the laws kept so far (`None` for the starting set).
    pub change: Option<(String, ParamLaw)>,
    /// Mean held-out NRMSE over every record (the score).
    pub mean_nrmse: f64,
    /// Median held-out NRMSE.
    pub median_nrmse: f64,
    /// Worst held-out NRMSE and its record.
    pub worst: (String, f64),
    /// Kept (the starting set counts as kept).
    pub kept: bool,
}

/// The outcome of [`select_laws`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct LawSelection {
    /// The chosen law of every candidate parameter.
    pub laws: Vec<(String, ParamLaw)>,
    /// Every trial, in the order run.
    pub trials: Vec<LawTrial>,
    /// The folds of the chosen laws (one per group).
    pub folds: Vec<Fold>,
}

impl LawSelection {
    /// The identification settings with the chosen laws.
    pub fn settings(&self, s: &IdentifySettings) -> IdentifySettings {
        with_laws(s, &self.laws)
    }
}

fn with_laws(s: &IdentifySettings, laws: &[(String, ParamLaw)]) -> IdentifySettings {
    let mut out = s.clone();
    for (n, l) in laws {
        match out.laws.iter_mut().find(|(m, _)| m == n) {
            Some(e) => e.1 = *l,
            None => out.laws.push((n.clone(), *l)),
        }
    }
    out
}

/// The held-out folds of a global model under `s` over the groups of `key`, fitted in parallel.
///
/// # Errors
/// Fitter failures.
pub fn held_out_folds(
    model: ModelKind,
    recs: &[(&RigRecord, Option<&TestAnalysis>)],
    per_test: &[&Identified],
    key: GroupKey,
    s: &IdentifySettings,
    command_unit: &str,
    progress: &mut dyn mrlab_core::Progress,
) -> Result<Vec<Fold>> {
    let gs = groups(recs, key);
    folds_of(model, recs, per_test, &gs, std::slice::from_ref(s), command_unit, progress)
        .map(|mut v| v.pop().unwrap_or_default())
}

/// The folds of every settings in `each` (one fit per settings and group, all in parallel).
fn folds_of(
    model: ModelKind,
    recs: &[(&RigRecord, Option<&TestAnalysis>)],
    per_test: &[&Identified],
    gs: &[(String, Vec<usize>)],
    each: &[IdentifySettings],
    command_unit: &str,
    progress: &mut dyn mrlab_core::Progress,
) -> Result<Vec<Vec<Fold>>> {
    let jobs: Vec<(usize, usize)> = (0..each.len()).flat_map(|t| (0..gs.len()).map(move |g| (t, g))).collect();
    let results = mrlab_core::par::par_map(
        jobs.len(),
        |j| {
            let (t, g) = jobs[j];
            cross_validate(model, recs, per_test, std::slice::from_ref(&gs[g]), &each[t], command_unit, &mut ())
        },
        progress,
    )?;
    let mut out: Vec<Vec<Fold>> = vec![Vec::new(); each.len()];
    for (&(t, _), r) in jobs.iter().zip(results) {
        out[t].extend(r?);
    }
    Ok(out)
}

/// Scores of a set of folds: (mean, median, worst record and its NRMSE). A non-finite held-out
/// NRMSE (a diverged prediction) scores as infinitely bad.
pub fn fold_scores(folds: &[Fold]) -> (f64, f64, (String, f64)) {
    let all: Vec<(&str, f64)> = folds
        .iter()
        .flat_map(|f| {
            f.metrics.iter().map(|(id, m)| (id.as_str(), if m.nrmse.is_finite() { m.nrmse } else { f64::INFINITY }))
        })
        .collect();
    if all.is_empty() {
        return (f64::INFINITY, f64::INFINITY, (String::new(), f64::INFINITY));
    }
    let mean = all.iter().map(|a| a.1).sum::<f64>() / all.len() as f64;
    let worst = all.iter().fold(("", f64::NEG_INFINITY), |w, a| if a.1 > w.1 { *a } else { w });
    (mean, median(all.iter().map(|a| a.1)), (worst.0.to_owned(), worst.1))
}

/// Chooses the law of each candidate parameter of a global `model` by cross-validation over
/// whole records (see the module documentation). `per_test` are the records' per-test fits
/// (the global fits start from them).
///
/// # Errors
/// Settings errors ([`SelectSettings::check`]), fewer than two groups, fitter failures.
#[allow(clippy::too_many_arguments)]
pub fn select_laws(
    model: ModelKind,
    recs: &[(&RigRecord, Option<&TestAnalysis>)],
    per_test: &[&Identified],
    s: &IdentifySettings,
    sel: &SelectSettings,
    command_unit: &str,
    progress: &mut dyn mrlab_core::Progress,
) -> Result<LawSelection> {
    sel.check(model)?;
    s.check_laws(model)?;
    let gs = groups(recs, sel.key);
    if gs.len() < 2 {
        return Err(DamperError::Settings(format!(
            "choosing command laws by cross-validation needs at least two groups of records, found {}",
            gs.len()
        )));
    }
    let specs = model.dynamics().params();
    let start = s.param_laws(model);
    let mut current: Vec<(String, ParamLaw)> = sel
        .candidates
        .iter()
        .map(|c| (c.clone(), specs.iter().position(|p| p.name == c).map_or(ParamLaw::Constant, |k| start[k])))
        .collect();
    let trial = |laws: &[(String, ParamLaw)], change: Option<(String, ParamLaw)>, folds: &[Fold]| {
        let (mean_nrmse, median_nrmse, worst) = fold_scores(folds);
        LawTrial { laws: laws.to_vec(), change, mean_nrmse, median_nrmse, worst, kept: false }
    };
    let mut first = folds_of(model, recs, per_test, &gs, &[with_laws(s, &current)], command_unit, progress)?;
    let mut best_folds = first.pop().unwrap_or_default();
    let mut t0 = trial(&current, None, &best_folds);
    t0.kept = true;
    let mut best = t0.mean_nrmse;
    let mut trials = vec![t0];
    for k in 0..current.len() {
        let alternatives: Vec<ParamLaw> = sel.laws.iter().copied().filter(|l| *l != current[k].1).collect();
        let sets: Vec<Vec<(String, ParamLaw)>> = alternatives
            .iter()
            .map(|&l| {
                let mut c = current.clone();
                c[k].1 = l;
                c
            })
            .collect();
        let each: Vec<IdentifySettings> = sets.iter().map(|c| with_laws(s, c)).collect();
        let folds = folds_of(model, recs, per_test, &gs, &each, command_unit, progress)?;
        let first_new = trials.len();
        for ((c, &l), f) in sets.iter().zip(&alternatives).zip(&folds) {
            trials.push(trial(c, Some((current[k].0.clone(), l)), f));
        }
        // an alternative with more coefficients must beat the laws so far by the least gain, one
        // with fewer may lose up to it (parsimony); of those, the best is kept
        let n_now = current[k].1.n_coefficients();
        let acceptable = |t: &LawTrial, l: ParamLaw| {
            if l.n_coefficients() < n_now {
                t.mean_nrmse <= best * (1.0 + sel.min_gain)
            } else {
                t.mean_nrmse < best * (1.0 - sel.min_gain)
            }
        };
        let pick = (first_new..trials.len())
            .filter(|&p| acceptable(&trials[p], alternatives[p - first_new]))
            .min_by(|&a, &b| trials[a].mean_nrmse.total_cmp(&trials[b].mean_nrmse).then(a.cmp(&b)));
        if let Some(p) = pick {
            trials[p].kept = true;
            best = trials[p].mean_nrmse;
            current.clone_from(&trials[p].laws);
            best_folds = folds[p - first_new].clone();
        }
    }
    Ok(LawSelection { laws: current, trials, folds: best_folds })
}
