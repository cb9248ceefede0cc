//! Comparing a run with a baseline run: parameters of the same model on the same conditions,
//! with their uncertainty; tests added and removed; rankings whose winner changed.

use std::collections::{BTreeMap, BTreeSet};

use crate::results::{Comparison, LabResults, ModelResult, ParamChange};

/// Units of a run that carry fitted models: key -> (ranked?, models).
fn units(r: &LabResults) -> BTreeMap<String, (bool, Vec<ModelResult>)> {
    let mut u = BTreeMap::new();
    for c in &r.flow_curves {
        u.insert(c.key.clone(), (true, c.fits.clone()));
    }
    for c in &r.current_sweeps {
        u.insert(c.key.clone(), (true, c.fits.clone()));
    }
    for t in &r.rig_tests {
        u.insert(t.key.clone(), (false, t.models.clone()));
    }
    for l in &r.ceq_laws {
        u.insert(format!("Ceq law: {}", l.group), (true, l.fits.clone()));
    }
    for g in &r.damper_global {
        u.insert(format!("global damper model: {}", g.model), (false, vec![g.fit.clone()]));
    }
    for d in &r.doe {
        u.insert(d.key.clone(), (false, vec![d.fit.clone()]));
    }
    for g in &r.flow_global {
        let mut m = ModelResult {
            model: g.model.clone(),
            params: g.shared.clone(),
            n: 0,
            rmse: g.rmse,
            r2: None,
            aicc: g.aicc,
            weight: None,
            nrmse: None,
        };
        for (test, field, e) in &g.yield_stress {
            let mut e = e.clone();
            e.name = format!(
                "{} ({})",
                e.name,
                field.map_or_else(|| test.clone(), |f| format!("H {}", mrlab_report::fmt_sig(f, 4)))
            );
            m.params.push(e);
        }
        u.insert(format!("global flow fit: {}", g.group), (false, vec![m]));
    }
    u
}

fn tests(r: &LabResults) -> BTreeSet<String> {
    r.flow_curves
        .iter()
        .map(|c| c.key.clone())
        .chain(r.current_sweeps.iter().map(|c| c.key.clone()))
        .chain(r.rig_tests.iter().map(|t| t.key.clone()))
        .collect()
}

/// The best model of a unit: first by AICc where ranked, else lowest NRMSE.
fn best(ranked: bool, fits: &[ModelResult]) -> Option<String> {
    if ranked {
        return fits.first().map(|f| f.model.clone());
    }
    fits.iter()
        .filter(|f| f.nrmse.is_some())
        .min_by(|a, b| a.nrmse.unwrap_or(f64::INFINITY).total_cmp(&b.nrmse.unwrap_or(f64::INFINITY)))
        .map(|f| f.model.clone())
}

/// Compares `new` with `old`. A parameter "changed beyond its uncertainty" when the difference
/// exceeds 1.96 combined standard errors (independent estimates: √(se_old² + se_new²)).
pub(crate) fn compare(old: &LabResults, new: &LabResults, baseline: &str) -> Comparison {
    let (to, tn) = (tests(old), tests(new));
    let (uo, un) = (units(old), units(new));
    let mut params = Vec::new();
    let mut rankings = Vec::new();
    for (key, (ranked, fits_n)) in &un {
        let Some((_, fits_o)) = uo.get(key) else { continue };
        if let (Some(a), Some(b)) = (best(*ranked, fits_o), best(*ranked, fits_n))
            && a != b
        {
            rankings.push((key.clone(), a, b));
        }
        for fnw in fits_n {
            let Some(fo) = fits_o.iter().find(|f| f.model == fnw.model) else { continue };
            for pn in &fnw.params {
                let Some(po) = fo.params.iter().find(|p| p.name == pn.name) else { continue };
                let z = match (po.std_error, pn.std_error) {
                    (Some(a), Some(b)) if a > 0.0 || b > 0.0 => Some((pn.value - po.value) / (a * a + b * b).sqrt()),
                    _ => None,
                };
                let verdict = match z {
                    Some(z) if z.abs() > 1.96 => "changed beyond its uncertainty",
                    Some(_) => "within its uncertainty",
                    None if pn.value == po.value => "unchanged",
                    None => "no interval",
                };
                params.push(ParamChange {
                    unit: key.clone(),
                    model: fnw.model.clone(),
                    param: pn.name.clone(),
                    param_unit: pn.unit.clone(),
                    old: po.value,
                    new: pn.value,
                    z,
                    verdict: verdict.into(),
                });
            }
        }
    }
    Comparison {
        baseline: baseline.to_owned(),
        added: tn.difference(&to).cloned().collect(),
        removed: to.difference(&tn).cloned().collect(),
        params,
        rankings,
    }
}
