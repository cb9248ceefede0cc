//! Section 7.3.3: the model against the chapter-5 rig records at 1.5 and 2 Hz (Figures 7.9,
//! 7.10). The thesis's rig records are not published: the comparison uses the records
//! reconstructed from chapter 5's printed numbers, so it is a consistency check.

use mrlab_core::NullProgress;
use mrlab_core::results::Agreement;
use mrlab_damper::analysis::{AnalysisSettings, analyze};
use mrlab_damper::metrics::compare;
use mrlab_flow::damper::{Damper, Mode};
use mrlab_ingest::IngestSettings;
use mrlab_report::plot::{Style, XyPlot};
use mrlab_report::{Cell, Section, Table, fmt_sig};

use super::flow_err;
use crate::Result;
use crate::chapter::Chapter;
use mrlab_damper::rig::load_records;

pub(super) fn section(ch: &mut Chapter<'_>, ds: &[Damper]) -> Result<()> {
    let mixed =
        ds.iter().find(|d| d.mode == Mode::Mixed).ok_or_else(|| ch.ctx.missing("params.ch7", "no mixed damper"))?;
    let mut sec = Section::new("validation", "Against the rig at 1.5 and 2 Hz (section 7.3.3, Figures 7.9-7.10)");
    sec.para(
        "The model is evaluated at the recorded displacement, velocity and acceleration of each reconstructed \
        chapter-5 record (one steady cycle, its second), with the mean force removed from both, as the rig analysis \
        does. The records are reconstructed from chapter 5's printed numbers (a Bouc-Wen damper calibrated to them), \
        not measured: agreement is consistency between the thesis's chapters, not a validation.",
    );
    let files = ch.dataset_files("reconstructed.rig")?;
    let out = ch.ctx.work_dir.join("ingest/ch7-reconstructed");
    let _ = std::fs::remove_dir_all(&out);
    mrlab_ingest::ingest(&IngestSettings::new(files, out.clone()), &mut NullProgress)?;
    let loaded = load_records(&[out], None)?;
    let mut t = Table::new(
        "Model (mixed mode, Table 7.6 field) against the reconstructed rig records",
        &["frequency [Hz]", "current [A]", "record peak [N]", "model peak [N]", "peak error", "NRMSE", "energy error"],
    );
    let mut tests: Vec<_> = loaded
        .into_iter()
        .filter_map(|l| Some((l.conditions.frequency_hz?, l.conditions.current_a?, l.record)))
        .filter(|(f, _, _)| (*f - 1.5).abs() < 1e-9 || (*f - 2.0).abs() < 1e-9)
        .collect();
    tests.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.total_cmp(&b.1)));
    let mut plots = [
        XyPlot::new("Figure 7.9 (mrlab): force against displacement at 1.5 Hz", "displacement [mm]", "force [N]"),
        XyPlot::new("Figure 7.10 (mrlab): force against displacement at 2 Hz", "displacement [mm]", "force [N]"),
    ];
    let mut nrmses = Vec::new();
    for (f, i, rec) in &tests {
        let an = analyze(rec, &AnalysisSettings::default())?;
        let Some(&(a, b)) = an.cycle_bounds.get(1).or_else(|| an.cycle_bounds.first()) else { continue };
        let (i0, i1) = (a.ceil() as usize, (b.floor() as usize).min(rec.len() - 1));
        let xm = rec.x_m[i0..=i1].iter().sum::<f64>() / (i1 - i0 + 1) as f64;
        let mut model = Vec::with_capacity(i1 - i0 + 1);
        for j in i0..=i1 {
            model.push(mixed.instant(*i, rec.x_m[j] - xm, rec.v_m_s[j], rec.a_m_s2[j]).map_err(flow_err)?.force_n);
        }
        let mm = model.iter().sum::<f64>() / model.len() as f64;
        let model: Vec<f64> = model.iter().map(|v| v - mm).collect();
        let meas: Vec<f64> = rec.f_n[i0..=i1].iter().map(|v| v - an.force_offset_n).collect();
        let me = meas.iter().sum::<f64>() / meas.len() as f64;
        let meas: Vec<f64> = meas.iter().map(|v| v - me).collect();
        let x: Vec<f64> = rec.x_m[i0..=i1].iter().map(|v| v - xm).collect();
        let m = compare(&meas, &model, &x, 0..meas.len());
        let pk = |v: &[f64]| {
            0.5 * (v.iter().copied().fold(f64::NEG_INFINITY, f64::max)
                - v.iter().copied().fold(f64::INFINITY, f64::min))
        };
        let (pm, pp) = (pk(&meas), pk(&model));
        nrmses.push(m.nrmse);
        t.row(vec![
            Cell::sig(*f, 2),
            Cell::sig(*i, 2),
            Cell::sig(pm, 4),
            Cell::sig(pp, 4),
            Cell::text(format!("{:+.1} %", (pp / pm - 1.0) * 100.0)),
            Cell::sig(m.nrmse, 3),
            Cell::text(format!("{:+.1} %", m.energy_error_rel * 100.0)),
        ]);
        let k = usize::from((*f - 2.0).abs() < 1e-9);
        let ci = ((i * 10.0).round() as usize).saturating_sub(1);
        plots[k].add(
            format!("{i} A record"),
            x.iter().zip(&meas).map(|(a, b)| (a * 1e3, *b)).collect(),
            Style::Line,
            ci,
        );
        plots[k].add(
            format!("{i} A model"),
            x.iter().zip(&model).map(|(a, b)| (a * 1e3, *b)).collect(),
            Style::Dashed,
            ci,
        );
        if (*f - 2.0).abs() < 1e-9 && ((*i - 0.1).abs() < 1e-9 || (*i - 0.4).abs() < 1e-9) {
            let printed = if *i < 0.2 { "92.6" } else { "161.2" };
            ch.cell_as(
                Agreement::Consistent,
                &format!("t7.rig.peak_2hz_{}A", if *i < 0.2 { "01" } else { "04" }),
                "7.3.3",
                "peak force, model against the chapter-5 rig (printed in section 5.4)",
                "N",
                &format!("2 Hz; {i} A"),
                printed,
                pp,
                0.05,
                "mixed-mode model with Table 7.6's field (300 turns) against chapter 5's printed peak (900-turn rig \
                    damper): consistency between chapters 5 and 7 (tolerance 5 %, as the other chapter-7 comparisons)",
                "validation",
            );
        }
    }
    sec.table(t);
    for (k, p) in plots.into_iter().enumerate() {
        sec.figure(
            if k == 0 { "fig-7-9" } else { "fig-7-10" },
            p.render()?,
            format!(
                "{} Hz: reconstructed chapter-5 records (solid) and the mixed-mode model at the same kinematics \
                (dashed), 0.1-0.4 A, mean force removed.",
                if k == 0 { "1.5" } else { "2" }
            ),
        );
    }
    let med = mrlab_damper::metrics::median(nrmses.iter().copied());
    sec.para(format!(
        "Median NRMSE {} over the {} records. The model's force rises with current faster than the records' (Table \
            7.6's yield stress doubles from 0.1 to 0.4 A, while chapter 5's printed peaks rise 1.74-fold and imply a \
            falling yield force, see chapter 5), and its loop is the sharp-cornered Bingham loop where the records \
            have the rounded Bouc-Wen shape of their reconstruction.",
        fmt_sig(med, 3),
        nrmses.len()
    ));
    ch.findings.push(format!(
        "Against the reconstructed chapter-5 rig records at 1.5 and 2 Hz the mixed-mode model's median NRMSE is {} (a \
            consistency check: the records are reconstructed from printed numbers).",
        fmt_sig(med, 3)
    ));
    ch.sections.push(sec);
    Ok(())
}
