//! The chapter-5 analysis on a real MR damper (Quiroz et al. 2022, 30 tests) and the raw DAQ
//! record checked against the authors' preprocessing.

use mrlab_core::NullProgress;
use mrlab_damper::analysis::{AnalysisSettings, TestAnalysis};
use mrlab_damper::law::{Law, fit_laws};
use mrlab_damper::metrics::median;
use mrlab_damper::{Preprocess, RigRecord};
use mrlab_ingest::IngestSettings;
use mrlab_report::plot::{Band, Style, XyPlot};
use mrlab_report::{Cell, Inline, Section, Table, fmt_sig};

use super::Ch5;
use super::thesis::{law_params, law_params_or_degenerate};
use crate::{ReproError, Result};
use mrlab_damper::rig::{GroupKey, analyze_all, cycle_tables, groups, load_records};

/// The real records and their analyses (for the model sections).
pub(super) struct RealData {
    pub recs: Vec<RigRecord>,
    pub analyses: Vec<TestAnalysis>,
    /// The raw DAQ record's levels, when the checkout has it.
    pub raw: Option<RawLevels>,
}

/// The raw DAQ record's five levels (as read) beside the authors' files of the same tests, and
/// the moving-average window the amplitude attenuation implies.
pub(super) struct RawLevels {
    /// (current [A], raw level as read, the authors' file as read).
    pub levels: Vec<(f64, RigRecord, RigRecord)>,
    /// The window in whole samples of the raw record's rate [s].
    pub window_s: f64,
    /// The window as estimated [samples].
    pub window_samples: f64,
}

pub(super) fn section(ch: &mut Ch5<'_>) -> Result<Option<RealData>> {
    let mut sec = Section::new("real-damper", "The same analysis on a real MR damper (Quiroz et al. 2022)");
    if !ch.ctx.has_external("real.quiroz.preprocessed") {
        sec.para(
            "The real damper records (../shared/data/quiroz-mr-damper) are not present in this checkout, so this \
            section and the model sections are empty. A development checkout with ../shared/data regenerates them.",
        );
        ch.sections.push(sec);
        return Ok(None);
    }
    let files = ch.dataset_files("real.quiroz.preprocessed")?;
    let loaded = load_records(&files, None)?;
    // the one preprocessing every fitted record gets (on these zero-mean, filtered files: the
    // mean force over whole cycles, the displacement's drift, a light smoothing)
    let recs: Vec<RigRecord> = loaded.into_iter().map(|l| l.record.preprocessed(Preprocess::Rig)).collect();
    let refs: Vec<&RigRecord> = recs.iter().collect();
    let analyses: Vec<TestAnalysis> =
        analyze_all(&refs, &AnalysisSettings::default())?.into_iter().collect::<std::result::Result<_, _>>()?;
    sec.rich(vec![
        Inline::Text(
            "30 tests of a commercial-size MR damper measured on an MTS press at UTFSM (Chile, 2022; MIT \
            licence): amplitudes 2, 5, 10 and 25 mm at 0.1-5 Hz, each at 0, 0.25, 0.5, 0.75 and 1 A, preprocessed by \
            the authors (scaled, moving-average filtered, mean removed, velocity by finite differences). Read with "
                .into(),
        ),
        Inline::Code("mrlab rig analyze".into()),
        Inline::Text(
            "'s chain: conditions from the file names, offsets removed as for every record mrlab fits \
            (displacement offset and drift, mean force over whole cycles: at most "
                .into(),
        ),
        Inline::Text(format!(
            "{} mm and {} N on these zero-mean files), first cycle dropped, cycles whose amplitude or period is off \
                the median dropped, zero-phase smoothing at 30x the excitation frequency.",
            fmt_sig(
                recs.iter()
                    .filter_map(|r| r.preprocessing)
                    .map(|p| p.displacement_offset_m.abs() * 1e3)
                    .fold(0.0f64, f64::max),
                2
            ),
            fmt_sig(
                recs.iter().filter_map(|r| r.preprocessing).map(|p| p.force_offset_n.abs()).fold(0.0f64, f64::max),
                2
            )
        )),
    ]);
    let pairs: Vec<(&RigRecord, Option<&TestAnalysis>)> =
        recs.iter().zip(&analyses).map(|(r, a)| (r, Some(a))).collect();
    let tables = cycle_tables(&pairs)?;
    let mut t = Table::new(
        "Per-test results (mean ± cycle-to-cycle sd over the kept cycles); controllable force and dynamic range \
            against the 0 A test of the same amplitude and frequency (eqs. 5.1-5.3, measured form: D = F(I) / F(0 A))",
        &[
            "test",
            "I [A]",
            "f [Hz]",
            "X [mm]",
            "cycles",
            "peak force [N]",
            "energy [J]",
            "C_eq [N·s/m]",
            "K_dyn [N/m]",
            "F_c [N]",
            "D",
        ],
    );
    let ids = tables.tests.text("test")?;
    let fc = tables.tests.num("controllable_force_n")?;
    let dr = tables.tests.num("dynamic_range")?;
    for (r, a) in recs.iter().zip(&analyses) {
        let k = ids.iter().position(|i| i == &r.id);
        let ms = |n: &str| {
            a.metric(n).map_or("–".to_owned(), |s| format!("{} ± {}", fmt_sig(s.mean, 4), fmt_sig(s.sd, 2)))
        };
        t.row(vec![
            Cell::text(&r.id),
            Cell::sig(a.command.unwrap_or(f64::NAN), 3),
            Cell::sig(a.excitation.frequency_hz, 4),
            Cell::sig(a.excitation.amplitude * 1e3, 4),
            Cell::text(format!("{}/{}", a.cycles.len(), a.cycles_found)),
            Cell::class(ms("peak_force_n"), "num"),
            Cell::class(ms("energy_j"), "num"),
            Cell::class(ms("ceq_n_s_m"), "num"),
            Cell::class(ms("dynamic_stiffness_n_m"), "num"),
            k.map_or(Cell::class("–", "muted"), |k| Cell::sig(fc[k], 4)),
            k.map_or(Cell::class("–", "muted"), |k| Cell::sig(dr[k], 3)),
        ]);
    }
    sec.table(t);
    let d_max = dr.iter().copied().filter(|v| v.is_finite()).fold(0.0f64, f64::max);
    sec.para(format!(
        "The per-cycle table (every kept cycle with its test conditions) and the per-test table are built \
        and aggregated with polars (group by test and condition, join with the off-state test of the same amplitude \
        and frequency) and written as Parquet by `mrlab rig analyze --out`. At 1 A this damper reaches a dynamic range \
        of up to {d_max:.1}."
    ));
    // Ceq(I): eq. 5.8 against the saturating laws
    let mut lt = Table::new(
        "C_eq(I) per amplitude and frequency: eq. 5.8 against the alternatives (five currents, weighted by the \
            cycle-to-cycle spread; ranked by AIC)",
        &["condition", "best law", "eq. 5.8 a·exp(b·I)", "eq. 5.8 RMSE / best RMSE", "ΔAIC of eq. 5.8"],
    );
    let mut plot = XyPlot::new(
        "C_eq against current, real damper: eq. 5.8 (dashed) and the best law (solid)",
        "current I [A]",
        "C_eq [kN·s/m]",
    );
    plot.log_y = true;
    let grid: Vec<f64> = (0..=50).map(|k| k as f64 / 50.0).collect();
    let mut exp_best = 0usize;
    let mut n_groups = 0usize;
    let mut best_laws: Vec<Law> = Vec::new();
    for (ci, (label, idx)) in groups(&pairs, GroupKey::Condition).into_iter().enumerate() {
        let pts: Vec<(f64, f64, f64)> = idx
            .iter()
            .filter_map(|&i| {
                let a = &analyses[i];
                let c = a.metric("ceq_n_s_m")?;
                Some((a.command?, c.mean, c.sd))
            })
            .collect();
        if pts.len() < 3 {
            continue;
        }
        let i: Vec<f64> = pts.iter().map(|p| p.0).collect();
        let c: Vec<f64> = pts.iter().map(|p| p.1).collect();
        let sd: Vec<f64> = pts.iter().map(|p| p.2).collect();
        let Ok(fits) = fit_laws(&i, &c, Some(&sd)) else { continue };
        let Some(best) = fits.first() else { continue };
        let Some(exp) = fits.iter().find(|f| f.law == Law::Exponential) else { continue };
        n_groups += 1;
        exp_best += usize::from(best.law == Law::Exponential);
        best_laws.push(best.law);
        lt.row(vec![
            Cell::text(&label),
            Cell::text(format!("{}: {}", best.law.formula(), law_params_or_degenerate(best))),
            Cell::text(law_params(exp)),
            Cell::sig(exp.rmse / best.rmse, 3),
            Cell::sig(exp.aic - best.aic, 3),
        ]);
        plot.add(label.clone(), i.iter().zip(&c).map(|(x, y)| (*x, y / 1e3)).collect(), Style::Points, ci % 8);
        plot.add(
            String::new(),
            grid.iter().map(|&x| (x, exp.law.eval(&exp.fit.params, x) / 1e3)).collect(),
            Style::Dashed,
            ci % 8,
        );
        let band: Vec<(f64, f64, f64)> = grid.iter().map(|&x| best.band(x)).collect();
        plot.bands.push(Band {
            name: String::new(),
            points: grid.iter().zip(&band).map(|(x, b)| (*x, b.1 / 1e3, b.2 / 1e3)).collect(),
            color: ci % 8,
        });
        plot.add(String::new(), grid.iter().zip(&band).map(|(x, b)| (*x, b.0 / 1e3)).collect(), Style::Line, ci % 8);
    }
    sec.table(lt);
    sec.figure(
        "fig-real-ceq",
        plot.render()?,
        "Equivalent damping of the real damper against current for each \
        amplitude and frequency (points: mean over steady cycles), eq. 5.8 fitted to each (dashed) and the AIC-best \
        law with its 95 % band (solid, shaded).",
    );
    let count = |l: Law| best_laws.iter().filter(|b| **b == l).count();
    let tally: Vec<String> =
        Law::ALL.iter().filter(|l| count(**l) > 0).map(|l| format!("{} for {}", l.formula(), count(*l))).collect();
    sec.para(format!(
        "AIC-best law per condition: {}. Eq. 5.8 is the best law for {exp_best} of {n_groups} conditions: \
        its curvature is fixed by the exponential (the increments of C_eq grow with current), while this damper's C_eq \
        grows about linearly up to 1 A with the increments shrinking at the top, where the coil begins to saturate. In \
        the thesis eq. 5.8 is fitted to four currents per frequency; the real data say it is a choice of curve, not a \
        law of MR dampers.",
        tally.join(", ")
    ));
    ch.findings.push(format!(
        "On a real MR damper (30 tests, 0-1 A) the thesis's exponential law C_eq = a·exp(b·I) (eq. 5.8) is the \
            AIC-best law for {exp_best} of {n_groups} amplitude/frequency conditions ({}).",
        tally.join(", ")
    ));
    ch.sections.push(sec);
    let raw = raw_daq(ch)?;
    // the authors state a moving average but not its width: the files are declared as carrying
    // the window their attenuation implies (a label, the data are unchanged), so that the saved
    // global model applies it to a raw record (section raw-prediction)
    let recs = match &raw {
        Some(r) => {
            let f = mrlab_damper::LowPass::MovingAverage { window_s: r.window_s };
            ch.param(
                "ch5 source filter of the Quiroz files",
                format!("{} (declared; width estimated from the raw record's amplitude attenuation)", f.name()),
            );
            recs.into_iter().map(|x| x.declared_low_pass(f)).collect::<std::result::Result<Vec<_>, _>>()?
        }
        None => recs,
    };
    Ok(Some(RealData { recs, analyses, raw }))
}

/// The raw DAQ export split into its five levels, against the authors' preprocessed files.
fn raw_daq(ch: &mut Ch5<'_>) -> Result<Option<RawLevels>> {
    let mut sec = Section::new("raw-daq", "Raw DAQ record against the authors' preprocessing");
    if !ch.ctx.has_external("real.quiroz.raw_me5mm3hz") {
        sec.para("The raw DAQ record is not present in this checkout.");
        ch.sections.push(sec);
        return Ok(None);
    }
    let raw = ch.dataset("real.quiroz.raw_me5mm3hz")?;
    let sidecar_path = catalog_sidecar(ch, "real.quiroz.raw_me5mm3hz")?;
    let sidecar = mrlab_ingest::Sidecar::read(&sidecar_path)?;
    let out = ch.ctx.work_dir.join("ingest/ch5-raw");
    let _ = std::fs::remove_dir_all(&out);
    let mut s = IngestSettings::new(vec![raw], out.clone());
    s.sidecar = Some(sidecar);
    mrlab_ingest::ingest(&s, &mut NullProgress)?;
    let raw_recs = load_records(&[out], None)?;
    let prep_files = ch.dataset_files("real.quiroz.preprocessed")?;
    let settings = AnalysisSettings::default();
    sec.rich(vec![
        Inline::Text(
            "The authors also publish one raw DAQ export (1 kHz, channels in volts) holding the five current \
            levels of the 5 mm / 3 Hz tests one after another. mrlab ingests it with its sidecar (channel scaling 10 \
            mm/V and 980.665 N/V), splits it at the rests into its levels, removes offset and drift, differentiates \
            the displacement with a Savitzky-Golay filter (no raw difference) and runs the same cycle analysis as on \
            the authors' preprocessed files "
                .into(),
        ),
        Inline::Code("5mm3Hz*A.txt".into()),
        Inline::Text(" (moving average, mean removed, finite-difference velocity).".into()),
    ]);
    let mut t = Table::new(
        "Raw record (mrlab preprocessing) against the authors' preprocessed files, per current: means over the kept \
            cycles",
        &[
            "current",
            "cycles raw / authors",
            "amplitude raw [mm]",
            "authors [mm]",
            "Δ amplitude",
            "peak force raw [N]",
            "authors [N]",
            "Δ peak",
            "energy raw [J]",
            "authors [J]",
            "Δ energy",
        ],
    );
    let mut d_amp = Vec::new();
    let mut max_peak = 0.0f64;
    let mut levels = Vec::new();
    for l in &raw_recs {
        let Some(i) = l.conditions.current_a else { continue };
        let stem = format!(
            "5mm3Hz{}A.txt",
            if i == 0.0 {
                "0".to_owned()
            } else if i == 1.0 {
                "1".to_owned()
            } else {
                format!("{i}").replace('.', "x")
            }
        );
        let Some(pf) = prep_files.iter().find(|p| p.file_name().is_some_and(|n| n.to_string_lossy() == stem)) else {
            continue;
        };
        let prep = load_records(std::slice::from_ref(pf), None)?;
        let Some(pr) = prep.first() else { continue };
        levels.push((i, l.record.clone(), pr.record.clone()));
        let ar = mrlab_damper::analysis::analyze(&l.record, &settings)?;
        let ap = mrlab_damper::analysis::analyze(&pr.record, &settings)?;
        let m = |a: &TestAnalysis, n: &str| a.metric(n).map_or(f64::NAN, |s| s.mean);
        // cycle by cycle: both records hold the same steady stroke; compare in order from the
        // first kept cycle of each
        let da = m(&ar, "amplitude_m") / m(&ap, "amplitude_m") - 1.0;
        d_amp.push(da);
        let dp = m(&ar, "peak_force_n") / m(&ap, "peak_force_n") - 1.0;
        let de = m(&ar, "energy_j") / m(&ap, "energy_j") - 1.0;
        max_peak = max_peak.max(dp.abs());
        let _ = de;
        t.row(vec![
            Cell::text(format!("{i} A")),
            Cell::text(format!("{} / {}", ar.cycles.len(), ap.cycles.len())),
            Cell::sig(m(&ar, "amplitude_m") * 1e3, 5),
            Cell::sig(m(&ap, "amplitude_m") * 1e3, 5),
            Cell::class(format!("{:+.2} %", da * 100.0), "num"),
            Cell::sig(m(&ar, "peak_force_n"), 5),
            Cell::sig(m(&ap, "peak_force_n"), 5),
            Cell::class(format!("{:+.2} %", dp * 100.0), "num"),
            Cell::sig(m(&ar, "energy_j"), 5),
            Cell::sig(m(&ap, "energy_j"), 5),
            Cell::class(format!("{:+.2} %", de * 100.0), "num"),
        ]);
    }
    sec.table(t);
    let amp = median(d_amp.iter().copied());
    // the moving-average window that attenuates a 3 Hz sinusoid at 1 kHz by this much
    let gain = |w: f64| {
        let a = std::f64::consts::PI * 3.0 / 1000.0;
        (a * w).sin() / (w * a.sin())
    };
    let target = 1.0 / (1.0 + amp);
    let (mut lo, mut hi) = (1.0f64, 300.0f64);
    for _ in 0..100 {
        let mid = 0.5 * (lo + hi);
        if gain(mid) > target { lo = mid } else { hi = mid }
    }
    let window = 0.5 * (lo + hi);
    sec.para(format!(
        "Peak forces agree to within {:.2} %. The energy per cycle of the raw record is systematically \
        higher, by about as much as its displacement amplitude ({:+.2} % median): the authors' moving average \
        attenuates the displacement sinusoid (a moving average of w samples scales a sinusoid by sin(π f w / f_s) / (w \
        sin(π f / f_s)); this attenuation at 3 Hz and 1 kHz is a window of about {window:.0} samples), while a \
        zero-phase Savitzky-Golay filter of the same smoothing leaves the fundamental unchanged. The rig analysis of \
        mrlab reads amplitudes, energies and C_eq from the raw channels without that bias.",
        max_peak * 100.0,
        amp * 100.0
    ));
    ch.findings.push(format!(
        "The raw DAQ record, split at its rests and preprocessed by mrlab (drift removal, \
        zero-phase smoothing, Savitzky-Golay velocity), matches the authors' preprocessed files in peak force to \
        within {:.2} % at all five currents; their moving average shrinks the displacement amplitude by {:.1} % and \
        the energy per cycle with it.",
        max_peak * 100.0,
        -amp * 100.0
    ));
    // the declaration every command reading the authors' files applies (the catalog's sidecar)
    let estimate = mrlab_damper::LowPass::MovingAverage { window_s: window.round() / 1000.0 }.name();
    let sidecar_path = catalog_sidecar(ch, "real.quiroz.preprocessed")?;
    let declared = mrlab_ingest::Sidecar::read(&sidecar_path)?
        .source_filter
        .map(|f| mrlab_damper::LowPass::parse(&f).map(|l| l.name()))
        .transpose()
        .map_err(|m| ReproError::Dataset { id: "real.quiroz.preprocessed".into(), message: m })?;
    let file = sidecar_path.strip_prefix(&ch.ctx.root).unwrap_or(&sidecar_path).display().to_string();
    sec.para(match declared {
        Some(d) if d == estimate => format!(
            "The catalog's sidecar for the authors' files ({file}) declares {d}, the width this attenuation implies \
            (verified self-check): mrlab fit damper, damper predict and the lab read the files with it, so that a \
            model trained on them applies the same moving average to a raw record."
        ),
        Some(d) => format!(
            "The catalog's sidecar for the authors' files ({file}) declares {d}, while this attenuation implies \
            {estimate} (deviates): the commands that read the files apply the declaration, this chapter the estimate."
        ),
        None => format!(
            "The catalog's sidecar for the authors' files ({file}) declares no filter, while this attenuation \
            implies {estimate}: a model trained on them by mrlab fit damper does not filter a raw record."
        ),
    });
    ch.sections.push(sec);
    // whole samples at the record's 1 kHz (the rate the attenuation above is computed at)
    Ok(Some(RawLevels { levels, window_s: window.round() / 1000.0, window_samples: window }))
}

/// The sidecar the catalog names for a dataset.
fn catalog_sidecar(ch: &Ch5<'_>, id: &str) -> Result<std::path::PathBuf> {
    let cat = &ch.ctx.catalog;
    cat.datasets.iter().find(|d| d.id == id).and_then(|d| cat.sidecar(d)).ok_or_else(|| ReproError::Dataset {
        id: id.to_owned(),
        message: "the catalog names no sidecar for this dataset".into(),
    })
}
