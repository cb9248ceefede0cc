//! Leave-group-out cross-validation of a global model.

use serde::{Deserialize, Serialize};

use mrlab_core::Observe;

use super::Identified;
use super::global::identify_global_from;
use super::predict::predict;
use super::settings::IdentifySettings;
use crate::analysis::TestAnalysis;
use crate::metrics::{Metrics, median};
use crate::model::ModelKind;
use crate::{Result, RigRecord};

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Fold {
    /// What is held out (`frequency 0.5 Hz`).
    pub label: String,
    /// Held-out record ids.
    pub held_out: Vec<String>,
    /// Metrics of each held-out record.
    pub metrics: Vec<(String, Metrics)>,
    /// Median NRMSE over the held-out records.
    pub median_nrmse: f64,
}

/// Leave-group-out cross-validation of a global model: for each group (records sharing a
/// key), fit on the others (started from their per-test fits) and predict the group.
///
/// # Errors
/// Fitter failures.
#[allow(clippy::too_many_arguments)]
pub fn cross_validate(
    model: ModelKind,
    recs: &[(&RigRecord, Option<&TestAnalysis>)],
    per_test: &[&Identified],
    groups: &[(String, Vec<usize>)],
    s: &IdentifySettings,
    command_unit: &str,
    obs: &mut dyn Observe,
) -> Result<Vec<Fold>> {
    let mut out = Vec::new();
    for (label, idx) in groups {
        let train: Vec<usize> = (0..recs.len()).filter(|i| !idx.contains(i)).collect();
        if train.is_empty() {
            continue;
        }
        let layout = s.global_layout(model, command_unit);
        let tr: Vec<(&RigRecord, Option<&TestAnalysis>)> = train.iter().map(|&i| recs[i]).collect();
        let tp: Vec<&Identified> = train.iter().map(|&i| per_test[i]).collect();
        let fitted = identify_global_from(model, layout, &tr, &tp, s, 1, obs)?;
        let metrics: Vec<(String, Metrics)> =
            idx.iter().map(|&i| (recs[i].0.id.clone(), predict(&fitted, recs[i].0, recs[i].1, s).2)).collect();
        let median_nrmse = median(metrics.iter().map(|(_, m)| m.nrmse));
        out.push(Fold {
            label: label.clone(),
            held_out: idx.iter().map(|&i| recs[i].0.id.clone()).collect(),
            metrics,
            median_nrmse,
        });
    }
    Ok(out)
}
