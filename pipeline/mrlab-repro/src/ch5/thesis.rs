//! Sections 5.2-5.4: the thesis's damper, its rig tests (reconstructed), Figures 5.3-5.6 and the
//! chapter's printed numbers.

use mrlab_core::NullProgress;
use mrlab_core::results::{Agreement, printed_precision_rel};
use mrlab_damper::analysis::{AnalysisSettings, TestAnalysis, analyze};
use mrlab_damper::law::{LawFit, fit_laws};
use mrlab_damper::synth::{Calibration, SHAPE, ThesisTargets, calibrate};
use mrlab_ingest::IngestSettings;
use mrlab_report::plot::{Band, Style, XyPlot};
use mrlab_report::{Cell, Inline, Section, Table, fmt_sig};

use super::Ch5;
use crate::Result;
use mrlab_core::table::CsvTable;
use mrlab_damper::rig::load_records;
use mrlab_damper::synth::{RIG_CURRENTS_A, RIG_FREQUENCIES_HZ};

/// One reconstructed test with its analysis.
struct Test {
    f_hz: f64,
    i_a: f64,
    rec: mrlab_damper::RigRecord,
    an: TestAnalysis,
}

fn find(tests: &[Test], f: f64, i: f64) -> Option<&Test> {
    tests.iter().find(|t| (t.f_hz - f).abs() < 1e-9 && (t.i_a - i).abs() < 1e-9)
}

fn mean(t: &Test, metric: &str) -> f64 {
    t.an.metric(metric).map_or(f64::NAN, |s| s.mean)
}

fn cal_row(t: &mut Table, name: &str, c: &Calibration) {
    let m = c.misses();
    t.row(vec![
        Cell::text(name),
        Cell::text(format!("{} + {} I", fmt_sig(c.alpha.0, 4), fmt_sig(c.alpha.1, 4))),
        Cell::text(format!("{} + {} I", fmt_sig(c.c.0, 4), fmt_sig(c.c.1, 4))),
        Cell::text(format!("{} → {}", fmt_sig(c.alpha_at(0.1), 4), fmt_sig(c.alpha_at(0.4), 4))),
        Cell::class(format!("{:+.2} %", m[0] * 100.0), "num"),
        Cell::class(format!("{:+.2} %", m[1] * 100.0), "num"),
        Cell::class(format!("{:+.2} %", m[2] * 100.0), "num"),
        Cell::class(format!("{:+.2} %", m[3] * 100.0), "num"),
    ]);
}

pub(super) fn section(ch: &mut Ch5<'_>) -> Result<()> {
    // --- the damper and the test plan (Tables 5.1, 5.2; section 5.3)
    let t52 = CsvTable::read(&ch.dataset("thesis.table_5_2_shear_mode_damper")?)?;
    let t51 = CsvTable::read(&ch.dataset("thesis.table_5_1_permeability")?)?;
    let mut dam =
        Section::new("damper", "The monotube shear-mode damper and its rig (sections 5.2-5.3, Tables 5.1-5.2)");
    dam.para(
        "The thesis builds a monotube MR damper whose piston head (SAE 1018 steel) carries a 900-turn coil of 24 \
        AWG wire; rod, cylinder and guide bush are non-magnetic steel. A cam-driven exciter (500 N, 0.1-10 Hz) strokes \
        it sinusoidally at 1, 1.5 and 2 Hz with 0.1-0.4 A in the coil; a load cell and an LVDT record force and \
        displacement.",
    );
    let mut g = Table::new("Table 5.2: dimensions of the damper (as printed)", &["parameter", "value [mm]"]);
    for r in &t52.rows {
        g.row(vec![
            Cell::text(r.first().cloned().unwrap_or_default()),
            Cell::text(r.get(1).cloned().unwrap_or_default()),
        ]);
    }
    dam.table(g);
    let mut p = Table::new(
        "Table 5.1: magnetic permeability of candidate core materials (as printed, Choi et al. 2012)",
        &["material", "permeability [H/m]", "relative permeability μ/μ₀"],
    );
    for r in &t51.rows {
        let v = r.get(1).cloned().unwrap_or_default();
        let rel = v.parse::<f64>().ok().map_or("–".to_owned(), |x| fmt_sig(x / (4e-7 * std::f64::consts::PI), 4));
        p.row(vec![Cell::text(r.first().cloned().unwrap_or_default()), Cell::text(v), Cell::class(rel, "num")]);
    }
    dam.table(p);
    dam.push(mrlab_report::Block::Note(vec![Inline::Text(
        "Stroke: section 5.3 gives the exciter a 15 mm peak-to-peak stroke but runs the tests with a '±10 mm stroke' \
            (20 mm peak to peak), and section 5.4 reads the forces 'at a constant displacement of 10 mm'. mrlab takes \
            the amplitude as 10 mm, as both test statements say; at the rig's 7.5 mm the velocities and, for the \
            viscous part, the forces would be 25 % lower. The printed 'Iron (99.95 % pure Fe annealed in H)' \
            permeability of 0.25 H/m is a relative permeability of about 200 000, the textbook value of such iron; \
            Table 5.1 is a materials list and is not used in a computation."
            .into(),
    )]));
    ch.sections.push(dam);

    // --- calibrated reconstruction
    let targets = ThesisTargets::section_5_4();
    let cons = calibrate(targets, true)?;
    let free = calibrate(targets, false)?;
    let mut rec_sec = Section::new("reconstruction", "Reconstructed rig records: what the printed numbers imply");
    rec_sec.rich(vec![Inline::Text(
        "The rig records are not published; section 5.4 prints four independent numbers about them: the \
            peak force at 2 Hz for 0.1 A (92.6 N) and 0.4 A (161.2 N), the 2 Hz / 1 Hz peak-force ratio at 0.4 A (1.5) \
            and the 0.4 A / 0.1 A energy ratio at 2 Hz (1.5). mrlab models the damper as"
            .into(),
    )]);
    rec_sec.equation(
        format!(
            "F = c(I) v + α(I) z,   ż = A v − β v |z|ⁿ − γ |v| z |z|ⁿ⁻¹,   α(I) = α₀ + α₁ I,   c(I) = c₀ + c₁ I   \
            (A = {} 1/m, r = (γ−β)/(γ+β) = {}, n = {})",
            SHAPE.0, SHAPE.1, SHAPE.2
        ),
        "(Bouc-Wen)",
    );
    rec_sec.para(
        "and calibrates α₀, α₁, c₀, c₁ by least squares on the four numbers, once constrained to a physical \
        damper (yield force and viscous coefficient non-negative and not falling as the current rises) and once \
        unconstrained. The records shipped in datasets/reconstructed/rig (mrlab synth rig, seed 5) come from the \
        constrained calibration, driven like the cam rig from rest at the bottom of its stroke, sampled at 1 kHz, with \
        0.8 N load-cell and 0.01 mm LVDT noise.",
    );
    let mut ct = Table::new(
        "Calibrations and how far each misses the printed numbers",
        &[
            "calibration",
            "α(I) [N]",
            "c(I) [N·s/m]",
            "α at 0.1 → 0.4 A [N]",
            "peak 2 Hz 0.1 A",
            "peak 2 Hz 0.4 A",
            "ratio 2 Hz / 1 Hz",
            "energy ratio",
        ],
    );
    cal_row(&mut ct, "physical (α, c non-decreasing in I)", &cons);
    cal_row(&mut ct, "unconstrained", &free);
    rec_sec.table(ct);
    // the bound behind the finding: a rigid-plastic loop F = α sgn(v) + c v (k = 0), whose
    // peak is α + c ω X and whose energy per cycle is 4 α X + π c ω X²
    let xa = targets.amplitude_m;
    let (v2, v1) = (2.0 * std::f64::consts::PI * 2.0 * xa, 2.0 * std::f64::consts::PI * xa);
    let p1_04 = targets.peak_2hz_04a_n / targets.ratio_freq;
    let c4 = (targets.peak_2hz_04a_n - p1_04) / (v2 - v1);
    let a4 = targets.peak_2hz_04a_n - c4 * v2;
    let wxx = std::f64::consts::PI * (2.0 * std::f64::consts::PI * 2.0) * xa * xa;
    let e1 = (4.0 * a4 * xa + c4 * wxx) / targets.energy_ratio;
    let c1 = (4.0 * xa * targets.peak_2hz_01a_n - e1) / (4.0 * xa * v2 - wxx);
    let a1 = targets.peak_2hz_01a_n - c1 * v2;
    rec_sec.rich(vec![
        Inline::Strong("Finding. ".into()),
        Inline::Text(format!(
            "The four printed numbers do not describe a damper whose yield force grows with current. With a \
                rigid-plastic loop (the sharpest yield, F = α sgn(v) + c v), the 2 Hz / 1 Hz ratio of 1.5 at 0.4 A \
                leaves a yield force of at most {a4:.1} N with c = {c4:.0} N·s/m; the energy ratio of 1.5 then needs \
                {a1:.1} N and c = {c1:.0} N·s/m at 0.1 A: a yield force that falls by {:.0} % as the current \
                quadruples, while the viscous coefficient grows {:.0}-fold. A smooth yield (any finite yield \
                displacement) makes it worse. The closest physical damper misses the printed numbers by up to {:.1} %; \
                the unconstrained calibration comes closer ({:.1} %) only with α falling from {:.1} to {:.1} N. The \
                records below come from the physical calibration, so the chapter's numbers re-derived from them \
                deviate by those amounts: that is a statement about the printed numbers, which cannot all hold, not \
                about the analysis.",
            (1.0 - a4 / a1) * 100.0,
            c4 / c1.max(1e-9),
            cons.misses().iter().fold(0.0f64, |m, v| m.max(v.abs())) * 100.0,
            free.misses().iter().fold(0.0f64, |m, v| m.max(v.abs())) * 100.0,
            free.alpha_at(0.1),
            free.alpha_at(0.4)
        )),
    ]);
    ch.findings.push(format!(
        "The chapter-5 numbers (92.6 N / 161.2 N peaks, ratios 1.5 and 1.5) imply a yield force that falls from about \
            {a1:.0} N to {a4:.0} N as the current rises from 0.1 to 0.4 A; no physical damper of the Bouc-Wen family \
            matches all four (closest: {:.1} % off).",
        cons.misses().iter().fold(0.0f64, |m, v| m.max(v.abs())) * 100.0
    ));
    ch.param(
        "ch5 reconstruction",
        format!(
            "Bouc-Wen A = {} 1/m, r = {}, n = {}; physical calibration alpha = {:.4} + {:.4} I N, c = {:.3} + {:.3} I \
                N s/m; noise 0.8 N, 0.01 mm, 1 kHz, seed 5",
            SHAPE.0, SHAPE.1, SHAPE.2, cons.alpha.0, cons.alpha.1, cons.c.0, cons.c.1
        ),
    );
    ch.sections.push(rec_sec);

    // --- the shipped records through ingest and the rig analysis
    let files = ch.dataset_files("reconstructed.rig")?;
    if files.is_empty() {
        return Err(ch.ctx.missing(
            "reconstructed.rig",
            "no thesis_*.csv records (regenerate with `mrlab synth rig --out datasets/reconstructed/rig`)",
        ));
    }
    let out = ch.ctx.work_dir.join("ingest/ch5-reconstructed");
    let _ = std::fs::remove_dir_all(&out);
    mrlab_ingest::ingest(&IngestSettings::new(files, out.clone()), &mut NullProgress)?;
    let loaded = load_records(&[out], None)?;
    let settings = AnalysisSettings::default();
    let mut tests = Vec::new();
    for l in loaded {
        let (Some(f), Some(i)) = (l.conditions.frequency_hz, l.conditions.current_a) else { continue };
        let an = analyze(&l.record, &settings)?;
        tests.push(Test { f_hz: f, i_a: i, rec: l.record, an });
    }
    tests.sort_by(|a, b| a.f_hz.total_cmp(&b.f_hz).then(a.i_a.total_cmp(&b.i_a)));
    ch.param(
        "ch5 rig analysis",
        format!(
            "Savitzky-Golay smoothing at {} x the excitation frequency, first cycle dropped, mean force removed, \
            displacement detrended",
            mrlab_damper::analysis::DEFAULT_SMOOTHING
        ),
    );

    // --- Figures 5.3-5.5: force vs displacement, one steady cycle per current
    let mut figs = Section::new(
        "figures-5-3-5-5",
        "Force against displacement at 1, 1.5 and 2 Hz (Figures 5.3-5.5, reconstructed)",
    );
    figs.para(
        "One steady cycle of each reconstructed record (its second steady cycle), read back through ingest from \
        the CSV exports, as recorded (rig noise included), with the mean force that the analysis removes subtracted \
        and the displacement centred.",
    );
    for (k, &f) in RIG_FREQUENCIES_HZ.iter().enumerate() {
        let mut plot = XyPlot::new(
            format!("Figure 5.{} (reconstructed): force vs displacement at {f} Hz", 3 + k),
            "displacement [mm]",
            "force [N]",
        );
        for (ci, &i) in RIG_CURRENTS_A.iter().enumerate() {
            let Some(t) = find(&tests, f, i) else { continue };
            let Some(&(a, b)) = t.an.cycle_bounds.get(1).or_else(|| t.an.cycle_bounds.first()) else { continue };
            let (i0, i1) = (a.ceil() as usize, (b.floor() as usize).min(t.rec.len() - 1));
            let xm = t.rec.x_m[i0..=i1].iter().sum::<f64>() / (i1 - i0 + 1) as f64;
            let pts: Vec<(f64, f64)> =
                (i0..=i1).map(|j| ((t.rec.x_m[j] - xm) * 1e3, t.rec.f_n[j] - t.an.force_offset_n)).collect();
            plot.add(format!("{i} A"), pts, Style::Line, ci);
        }
        figs.figure(
            &format!("fig-5-{}", 3 + k),
            plot.render()?,
            format!(
                "Force against displacement at {f} Hz for 0.1-0.4 A, one steady cycle each, from the reconstructed \
                records (not measurements)."
            ),
        );
    }
    ch.sections.push(figs);

    // --- Figure 5.6: energy and Ceq against current, eq. 5.8 fits
    let mut ec = Section::new("energy-ceq", "Energy per cycle and equivalent damping (Figure 5.6, eqs. 5.5-5.8)");
    ec.equation("E = ∮ F dx,    C_eq = E / (π ω X²)", "(5.5, 5.7)");
    ec.para(
        "C_eq is the coefficient of a linear damper that dissipates the same energy per cycle (the thesis's eq. \
        5.7 is garbled in the OCR text; this is the definition its section 5.2.1.4 describes). Each value is the mean \
        over the 7 steady cycles of a record; the cycle-to-cycle spread (from the rig noise) weights the fits of eq. \
        5.8.",
    );
    ec.equation("C_eq(I) = a exp(b I)", "(5.8)");
    let mut pe = XyPlot::new(
        "Figure 5.6(a) (reconstructed): energy dissipated per cycle",
        "current I [A]",
        "energy per cycle [J]",
    );
    let mut pc = XyPlot::new(
        "Figure 5.6(b) (reconstructed): equivalent damping with eq. 5.8 fits",
        "current I [A]",
        "C_eq [N·s/m]",
    );
    let mut lt = Table::new(
        "Eq. 5.8 and the alternatives fitted to C_eq(I) per frequency (95 % intervals; ranked by AIC: four currents \
            are too few for AICc)",
        &["frequency", "law", "parameters", "RMSE [N·s/m]", "AIC", "rank"],
    );
    let grid: Vec<f64> = (0..=60).map(|k| 0.1 + 0.3 * k as f64 / 60.0).collect();
    for (ci, &f) in RIG_FREQUENCIES_HZ.iter().enumerate() {
        let pts: Vec<&Test> = RIG_CURRENTS_A.iter().filter_map(|&i| find(&tests, f, i)).collect();
        pe.add(format!("{f} Hz"), pts.iter().map(|t| (t.i_a, mean(t, "energy_j"))).collect(), Style::LinePoints, ci);
        let i: Vec<f64> = pts.iter().map(|t| t.i_a).collect();
        let c: Vec<f64> = pts.iter().map(|t| mean(t, "ceq_n_s_m")).collect();
        let sd: Vec<f64> = pts.iter().map(|t| t.an.metric("ceq_n_s_m").map_or(0.0, |s| s.sd)).collect();
        pc.add(format!("{f} Hz records"), i.iter().copied().zip(c.iter().copied()).collect(), Style::Points, ci);
        let Ok(fits) = fit_laws(&i, &c, Some(&sd)) else { continue };
        if let Some(exp) = fits.iter().find(|l| l.law == mrlab_damper::law::Law::Exponential) {
            let band: Vec<(f64, f64, f64)> = grid.iter().map(|&x| exp.band(x)).collect();
            pc.bands.push(Band {
                name: String::new(),
                points: grid.iter().zip(&band).map(|(x, b)| (*x, b.1, b.2)).collect(),
                color: ci,
            });
            pc.add(
                format!("{f} Hz eq. 5.8 fit (95 % band)"),
                grid.iter().zip(&band).map(|(x, b)| (*x, b.0)).collect(),
                Style::Dashed,
                ci,
            );
        }
        for (rank, l) in fits.iter().enumerate() {
            lt.row(vec![
                Cell::text(format!("{f} Hz")),
                Cell::text(l.law.formula()),
                Cell::text(law_params_or_degenerate(l)),
                Cell::sig(l.rmse, 3),
                Cell::sig(l.aic, 4),
                Cell::int(rank + 1),
            ]);
        }
    }
    ec.figure(
        "fig-5-6a",
        pe.render()?,
        "Energy dissipated per cycle against current at 1, 1.5 and 2 Hz (reconstructed \
        records; mean over steady cycles).",
    );
    ec.figure(
        "fig-5-6b",
        pc.render()?,
        "Equivalent damping against current: reconstructed records (points) and the exponential law of eq. 5.8 fitted \
            per frequency (dashed) with its 95 % confidence band (shaded).",
    );
    ec.table(lt);
    ec.para(
        "The records come from a damper whose coefficients are linear in the current, so the straight line is the \
        better law here by construction: on reconstructed data the ranking says nothing about the thesis's damper. Eq. \
        5.8 is tested on a real damper in the next section, where the laws compete on measurements.",
    );
    ch.sections.push(ec);

    // --- the printed numbers re-derived from the reconstructed records
    let p2_1 = find(&tests, 2.0, 0.1).map_or(f64::NAN, |t| mean(t, "peak_force_n"));
    let p2_4 = find(&tests, 2.0, 0.4).map_or(f64::NAN, |t| mean(t, "peak_force_n"));
    let p1_4 = find(&tests, 1.0, 0.4).map_or(f64::NAN, |t| mean(t, "peak_force_n"));
    let e2_1 = find(&tests, 2.0, 0.1).map_or(f64::NAN, |t| mean(t, "energy_j"));
    let e2_4 = find(&tests, 2.0, 0.4).map_or(f64::NAN, |t| mean(t, "energy_j"));
    let why = "re-derived from the reconstructed records (ingest, rig analysis); the records come from the closest \
        physical damper, which cannot match all four printed numbers (see 'reconstructed rig records'): a consistency \
        check of the printed numbers, not a confirmation";
    let tol = |text: &str| printed_precision_rel(text).unwrap_or(0.0).max(0.01);
    let tol_reason = "tolerance: 1 % (the reconstruction's noise and smoothing move a re-derived peak by up to about \
        0.5 %; the printed precision is tighter)";
    for (id, v, text) in [
        ("c5.peak_2hz_01A", p2_1, "92.6"),
        ("c5.peak_2hz_04A", p2_4, "161.2"),
        ("c5.ratio_current", p2_4 / p2_1, "1.75"),
        ("c5.ratio_freq", p2_4 / p1_4, "1.5"),
        ("c5.energy_ratio", e2_4 / e2_1, "1.5"),
    ] {
        let dev = (v / text.parse::<f64>().unwrap_or(f64::NAN) - 1.0) * 100.0;
        ch.claim_row_as(
            Agreement::Consistent,
            id,
            v,
            tol(text),
            format!("{why}; {dev:+.1} % from the printed {text}; {tol_reason}"),
            "reconstruction",
        );
    }
    // the printed numbers against each other
    let ratio = 161.2 / 92.6;
    ch.cell_as(
        Agreement::Consistent,
        "t5.printed.ratio_current",
        "5.4",
        "force ratio 0.4 A over 0.1 A from the two printed peaks",
        "-",
        "2 Hz",
        "1.75",
        ratio,
        printed_precision_rel("1.75").unwrap_or(0.0),
        format!(
            "161.2 / 92.6 = {ratio:.4}: the text's '1.75 times' is {:+.2} % from the ratio of its own numbers \
            (tolerance: half a unit of the printed last digit)",
            (1.75 / ratio - 1.0) * 100.0
        ),
        "reconstruction",
    );
    let ceq1 = find(&tests, 1.0, 0.4).map_or(f64::NAN, |t| mean(t, "ceq_n_s_m"));
    let ceq2 = find(&tests, 2.0, 0.4).map_or(f64::NAN, |t| mean(t, "ceq_n_s_m"));
    ch.findings.push(format!(
        "Equivalent damping is larger at 1 Hz than at 2 Hz ({} vs {} N·s/m at 0.4 A in the \
        reconstruction), as section 5.4 states: the friction-like (yield) part of the force does not grow with \
        velocity.",
        fmt_sig(ceq1, 4),
        fmt_sig(ceq2, 4)
    ));
    Ok(())
}

/// [`law_params`], or a note when a saturating law ran to the end of its range (`I_s` at its
/// upper bound: it has become the straight line).
pub(super) fn law_params_or_degenerate(l: &LawFit) -> String {
    if l.fit.at_bound.get(2).copied().unwrap_or(false) {
        "reduces to the straight line (I_s ran to its upper bound: no saturation in range)".to_owned()
    } else {
        law_params(l)
    }
}

/// `a = 12.3 [11.9, 12.7], b = ...`
pub(super) fn law_params(l: &LawFit) -> String {
    l.law
        .param_names()
        .iter()
        .zip(&l.fit.params)
        .zip(&l.fit.intervals)
        .map(|((n, v), iv)| format!("{n} = {} [{}, {}]", fmt_sig(*v, 4), fmt_sig(iv.0, 3), fmt_sig(iv.1, 3)))
        .collect::<Vec<_>>()
        .join(", ")
}
