//! Command laws per parameter chosen by cross-validation, and the global Spencer model scored
//! on records it was not trained on (leave one record out, and the raw DAQ record), beside the
//! data's authors' global model.

use mrlab_damper::analysis::{AnalysisSettings, TestAnalysis, analyze_for_fit};
use mrlab_damper::identify::{Fold, Identified, IdentifySettings, identify_global, predict};
use mrlab_damper::metrics::median;
use mrlab_damper::model::{ModelKind, ParamLaw};
use mrlab_damper::rig::GroupKey;
use mrlab_damper::select::{SelectSettings, held_out_folds, select_laws};
use mrlab_damper::{LowPass, Preprocess, RigRecord};
use mrlab_report::{Cell, Section, Table, fmt_sig};

use super::Ch5;
use super::real::RealData;
use crate::Result;

/// Parameters of Spencer's model whose command law is chosen (the three the thesis's sources
/// make current-dependent and the Bouc-Wen rate `A` that Quiroz's global
/// model makes exponential through `β = γ`).
const CANDIDATES: [&str; 4] = ["alpha", "c0", "c1", "A"];

/// Tie margin of the mean held-out NRMSE (relative) between a simpler and a more complex law.
const MIN_GAIN: f64 = 0.01;

/// The data's authors' global Spencer model as published with the records: median / worst
/// NRMSE over its 30 training tests, and over the five levels of the raw record it never saw.
const AUTHORS_TRAINING: (f64, f64) = (0.090, 0.176);
const AUTHORS_RAW: (f64, f64) = (0.097, 0.116);

/// Issue 22's targets on records the model was not trained on: median and worst NRMSE.
const TARGET: (f64, f64) = (0.09, 0.12);

/// The condition of the raw record (its levels are these tests, measured again).
const RAW_CONDITION: &str = "5mm3Hz";

fn laws_text(laws: &[(String, ParamLaw)]) -> String {
    laws.iter().map(|(n, l)| format!("{n} {}", l.name())).collect::<Vec<_>>().join(", ")
}

/// Per-record NRMSE of a set of folds, in the records' order.
fn by_record(folds: &[Fold], recs: &[RigRecord]) -> Vec<f64> {
    recs.iter()
        .map(|r| {
            folds.iter().flat_map(|f| f.metrics.iter()).find(|(id, _)| id == &r.id).map_or(f64::NAN, |(_, m)| m.nrmse)
        })
        .collect()
}

/// The raw levels predicted by a global model trained without the raw record's tests.
fn raw_scores(
    data: &RealData,
    pairs: &[(&RigRecord, Option<&TestAnalysis>)],
    per: &[&Identified],
    s: &IdentifySettings,
) -> Result<Option<Vec<(f64, f64)>>> {
    let Some(raw) = &data.raw else { return Ok(None) };
    let keep: Vec<usize> = (0..pairs.len()).filter(|&i| !pairs[i].0.id.starts_with(RAW_CONDITION)).collect();
    let tp: Vec<(&RigRecord, Option<&TestAnalysis>)> = keep.iter().map(|&i| pairs[i]).collect();
    let tper: Vec<&Identified> = keep.iter().map(|&i| per[i]).collect();
    let id = identify_global(ModelKind::Spencer, s.global_layout(ModelKind::Spencer, "A"), &tp, &tper, s, &mut ())?;
    let ma = LowPass::MovingAverage { window_s: raw.window_s };
    let mut out = Vec::new();
    for (i_a, raw_rec, _) in &raw.levels {
        let rec = raw_rec.clone().low_passed(ma)?.preprocessed(Preprocess::Rig);
        let an = analyze_for_fit(&rec, &AnalysisSettings::default())?;
        out.push((*i_a, predict(&id, &rec, an.as_ref(), s).2.nrmse));
    }
    Ok(Some(out))
}

/// Section `command-laws`.
pub(super) fn section(
    ch: &mut Ch5<'_>,
    data: &RealData,
    per_spencer: &[&Identified],
    s: &IdentifySettings,
    progress: &mut dyn mrlab_core::Progress,
) -> Result<()> {
    let pairs: Vec<(&RigRecord, Option<&TestAnalysis>)> =
        data.recs.iter().zip(&data.analyses).map(|(r, a)| (r, Some(a))).collect();
    let sel = SelectSettings {
        key: GroupKey::Condition,
        candidates: CANDIDATES.iter().map(|c| (*c).to_owned()).collect(),
        laws: ParamLaw::ALL.to_vec(),
        min_gain: MIN_GAIN,
    };
    ch.param(
        "ch5 command laws",
        format!(
            "Spencer's {} each constant, linear, quadratic or exponential in the current, chosen by \
                leave-one-condition-out cross-validation (mean held-out NRMSE; a law with more coefficients kept when \
                it gains more than {} %, one with fewer unless it loses more), one parameter at a time from the \
                quadratic default",
            CANDIDATES.join(", "),
            MIN_GAIN * 100.0
        ),
    );
    progress.start("chapter 5: Spencer command laws by cross-validation", None);
    let chosen = select_laws(ModelKind::Spencer, &pairs, per_spencer, s, &sel, "A", progress)?;
    progress.finish();
    progress.start("chapter 5: Spencer leave one record out", None);
    let s_chosen = chosen.settings(s);
    let loro_default = held_out_folds(ModelKind::Spencer, &pairs, per_spencer, GroupKey::Record, s, "A", progress)?;
    let loro_chosen =
        held_out_folds(ModelKind::Spencer, &pairs, per_spencer, GroupKey::Record, &s_chosen, "A", progress)?;
    let raw_default = raw_scores(data, &pairs, per_spencer, s)?;
    let raw_chosen = raw_scores(data, &pairs, per_spencer, &s_chosen)?;
    progress.finish();

    let mut sec = Section::new(
        "command-laws",
        "Command laws chosen by cross-validation, scored on records the model did not see",
    );
    sec.para(format!(
        "A global model needs a law for each parameter that follows the current. A quadratic fits the training records \
            at least as well as a line, so the training error cannot choose; prediction can. Each of Spencer's {} is \
            given, one at a time, each of the laws constant, linear, quadratic and exponential (a·exp(λ·I)); the \
            global model is refitted without each amplitude/frequency condition (five tests at once) and scored on the \
            held-out tests, and a law with more coefficients is kept when it lowers the mean held-out NRMSE by more \
            than {} %, one with fewer unless it raises it by more than that (the simpler law wins a tie). The data's \
            authors (Quiroz et al.) use α quadratic, β = γ exponential (in mrlab's normalised Bouc-Wen, an exponential \
            A with r = 0), c0 and c1 linear, with A = 300 and n = 2 fixed.",
        CANDIDATES.join(", "),
        MIN_GAIN * 100.0
    ));
    let mut t = Table::new(
        "Law trials, leave one condition out (30 tests, six conditions): held-out NRMSE over all tests",
        &["trial", "change", "laws (alpha, c0, c1, A)", "mean", "median", "worst (test)", "kept"],
    );
    for (k, tr) in chosen.trials.iter().enumerate() {
        t.row(vec![
            Cell::int(k),
            Cell::text(
                tr.change
                    .as_ref()
                    .map_or_else(|| "start (quadratic default)".to_owned(), |(n, l)| format!("{n} → {}", l.name())),
            ),
            Cell::text(tr.laws.iter().map(|(_, l)| l.name()).collect::<Vec<_>>().join(", ")),
            Cell::sig(tr.mean_nrmse, 3),
            Cell::sig(tr.median_nrmse, 3),
            Cell::text(format!("{} ({})", fmt_sig(tr.worst.1, 3), tr.worst.0)),
            if tr.kept { Cell::class("kept", "good") } else { Cell::class("–", "muted") },
        ]);
    }
    sec.table(t);
    let first = &chosen.trials[0];
    let last = chosen.trials.iter().rfind(|t| t.kept).unwrap_or(first);
    sec.para(format!(
        "Chosen: {}. Leave one condition out, the mean held-out NRMSE goes from {} (quadratic default) to {}, the \
            median from {} to {}.",
        laws_text(&chosen.laws),
        fmt_sig(first.mean_nrmse, 3),
        fmt_sig(last.mean_nrmse, 3),
        fmt_sig(first.median_nrmse, 3),
        fmt_sig(last.median_nrmse, 3)
    ));

    // leave one record out, and the raw record
    let dflt = by_record(&loro_default, &data.recs);
    let chos = by_record(&loro_chosen, &data.recs);
    let mut t = Table::new(
        "Leave one record out: NRMSE of the global Spencer model on each test it was not trained on (and on the raw \
            record, trained without the 5 mm / 3 Hz tests)",
        &["record", "quadratic default", "chosen laws"],
    );
    let cls = |v: f64| if v <= TARGET.1 { "good" } else { "warn" };
    for (r, (a, b)) in data.recs.iter().zip(dflt.iter().zip(&chos)) {
        t.row(vec![Cell::text(&r.id), Cell::class(fmt_sig(*a, 3), cls(*a)), Cell::class(fmt_sig(*b, 3), cls(*b))]);
    }
    let mut all_d = dflt.clone();
    let mut all_c = chos.clone();
    if let (Some(rd), Some(rc)) = (&raw_default, &raw_chosen) {
        for ((i_a, a), (_, b)) in rd.iter().zip(rc) {
            t.row(vec![
                Cell::text(format!("raw ME5mm3Hz, {i_a} A")),
                Cell::class(fmt_sig(*a, 3), cls(*a)),
                Cell::class(fmt_sig(*b, 3), cls(*b)),
            ]);
            all_d.push(*a);
            all_c.push(*b);
        }
    }
    let worst = |v: &[f64]| v.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    let (md, wd, mc, wc) = (median(all_d.iter().copied()), worst(&all_d), median(all_c.iter().copied()), worst(&all_c));
    t.row(vec![
        Cell::text("median / worst, every row"),
        Cell::text(format!("{} / {}", fmt_sig(md, 3), fmt_sig(wd, 3))),
        Cell::text(format!("{} / {}", fmt_sig(mc, 3), fmt_sig(wc, 3))),
    ]);
    sec.table(t);
    let mut a = Table::new(
        "Beside the data's authors' global model (their numbers; their per-record values are not published)",
        &["model", "scored on", "median NRMSE", "worst NRMSE"],
    );
    a.row(vec![
        Cell::text("Quiroz et al., 12 parameters (A = 300, n = 2)"),
        Cell::text("its 30 training tests (in sample)"),
        Cell::sig(AUTHORS_TRAINING.0, 3),
        Cell::sig(AUTHORS_TRAINING.1, 3),
    ]);
    a.row(vec![
        Cell::text("Quiroz et al."),
        Cell::text("the raw record's five levels (not trained on as such)"),
        Cell::sig(AUTHORS_RAW.0, 3),
        Cell::sig(AUTHORS_RAW.1, 3),
    ]);
    let n_held = all_c.len();
    a.row(vec![
        Cell::text("mrlab, quadratic default"),
        Cell::text(format!("{n_held} records, each held out")),
        Cell::sig(md, 3),
        Cell::sig(wd, 3),
    ]);
    a.row(vec![
        Cell::text(format!("mrlab, chosen laws ({})", laws_text(&chosen.laws))),
        Cell::text(format!("{n_held} records, each held out")),
        Cell::sig(mc, 3),
        Cell::sig(wc, 3),
    ]);
    sec.table(a);
    let met = |m: f64, w: f64, one: bool| match (m <= TARGET.0 && w <= TARGET.1, one) {
        (true, true) => "meets",
        (false, true) => "does not meet",
        (true, false) => "meet",
        (false, false) => "do not meet",
    };
    sec.para(format!(
        "Targets on records the model was not trained on: median ≤ {} and worst ≤ {}. The quadratic default {} them \
            ({} / {}), the chosen laws {} them ({} / {}). The authors' in-sample numbers are an easier test than a \
            held-out one; their raw-record numbers are the comparable pair. The laws were chosen on held-out \
            conditions of the same 30 tests, so the leave-one-record-out scores of the chosen laws are not free of \
            that choice (a nested cross-validation would be); the raw record's rows are the most independent check.",
        TARGET.0,
        TARGET.1,
        met(md, wd, true),
        fmt_sig(md, 3),
        fmt_sig(wd, 3),
        met(mc, wc, false),
        fmt_sig(mc, 3),
        fmt_sig(wc, 3)
    ));
    ch.findings.push(format!(
        "Command laws chosen by cross-validation for the global Spencer model: {}; on records it was not trained on \
            (leave one record out, plus the raw record) it reaches a median NRMSE of {} and a worst of {} (quadratic \
            default {} / {}; the authors' global model, in sample, 0.090 / 0.176, and 0.097 / 0.116 on the raw \
            record).",
        laws_text(&chosen.laws),
        fmt_sig(mc, 3),
        fmt_sig(wc, 3),
        fmt_sig(md, 3),
        fmt_sig(wd, 3)
    ));
    ch.sections.push(sec);
    Ok(())
}
