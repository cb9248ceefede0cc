//! Sections 4.8.1-4.8.2 and Table 4.5: yield stress against current; real flow curves.

use std::collections::BTreeMap;

use mrlab_core::NullProgress;
use mrlab_fit::rheology::{FlowFitSettings, FlowModel, Residuals, fit_flow_curve, fit_global};
use mrlab_fit::yield_law::{YieldLaw, select_by_aicc};
use mrlab_ingest::{IngestSettings, Quantity, TestKind, read_test};
use mrlab_report::plot::{Band, Style, XyPlot};
use mrlab_report::{Block, Cell, Inline, Section, Table, fmt_sig};

use super::Ch4;
use crate::Result;
use mrlab_ingest::synth::{PolyRow, reconstruction_rows, table_4_5};

/// Field-strength codes of the Saberi data and the field they stand for (SOURCE: 0, 34, 68,
/// 102, 137 kA/m).
const SABERI_FIELD_KA_M: [(f64, f64); 5] = [(0.0, 0.0), (200.0, 34.0), (400.0, 68.0), (600.0, 102.0), (800.0, 137.0)];

fn label(r: &PolyRow) -> String {
    format!("{} % / {} mm", r.sample_pct, r.gap_mm)
}

pub(super) fn reconstructed(ch: &mut Ch4<'_>) -> Result<()> {
    let t45 = ch.dataset("thesis.table_4_5_tau_polynomials")?;
    let printed = table_4_5(&t45).map_err(|m| ch.ctx.missing("thesis.table_4_5_tau_polynomials", m))?;
    let rows = reconstruction_rows(&printed);
    // the reconstructed exports shipped under datasets/reconstructed/
    let mut inputs = Vec::new();
    for r in &rows {
        let id = format!("reconstructed.{}", mrlab_ingest::synth::file_name(r).trim_end_matches(".txt"));
        inputs.push(ch.dataset(&id)?);
    }
    let out = ch.ctx.work_dir.join("ingest/reconstructed");
    let outcome = mrlab_ingest::ingest(&IngestSettings::new(inputs, out.clone()), &mut NullProgress)?;
    ch.param("reconstruction noise", "sd = 0.5 Pa + 1.5 % of tau, seeds 4501..4509 (mrlab synth rheometer)");
    let mut sec = Section::new("yield-current", "Yield stress against current (Table 4.5, Figure 4.4)");
    sec.rich(vec![Inline::Text(
        "The thesis measured current sweeps 0-2 A at a shear rate of 1 s⁻¹ for each sample and plate gap and published \
            only the 4th-order polynomials fitted to them (Table 4.5):".into(),
    )]);
    sec.equation("τ_y(I) = a₄ I⁴ + a₃ I³ + a₂ I² + a₁ I + a₀     (τ_y in Pa, I in A, 0 ≤ I ≤ 2 A)", "(Table 4.5)");
    sec.rich(vec![
        Inline::Strong("Reconstructed data. ".into()),
        Inline::Text(
            "The raw sweeps are not published, so mrlab regenerates RheoCompass-format exports from the \
            published polynomials ("
                .into(),
        ),
        Inline::Code("mrlab synth rheometer".into()),
        Inline::Text(
            ", 21 currents, noise σ = 0.5 Pa + 1.5 % of τ, seeded), ingests them through the same RheoCompass \
            parser as real instrument files and refits. These points are labelled 'reconstructed from published fits' \
            everywhere: they test the pipeline and show how well Table 4.5 is recoverable, they are not measurements."
                .into(),
        ),
    ]);
    let mut coef_table = Table::new(
        "Table 4.5 as printed vs refitted from the reconstructed sweeps (4th-order polynomial, 95 % intervals)",
        &[
            "sample / gap",
            "coefficient",
            "printed",
            "refit",
            "95 % interval",
            "printed value within interval",
            "AICc-preferred law",
            "Akaike weight",
        ],
    );
    // (points, printed-polynomial refit, AICc-preferred law) per (sample, gap)
    type Refit = (Vec<(f64, f64)>, mrlab_fit::yield_law::YieldFit, mrlab_fit::yield_law::YieldFit);
    let mut fits: BTreeMap<(i64, i64), Refit> = BTreeMap::new();
    let mut covered = 0;
    let mut total = 0;
    for e in &outcome.written {
        let t = read_test(&out.join(&e.file))?.test;
        if t.kind != TestKind::CurrentSweep {
            continue;
        }
        let (Some(vf), Some(gap)) = (t.conditions.volume_fraction, t.conditions.gap_m) else { continue };
        let pct = (vf * 100.0).round();
        let gap_mm = (gap * 1e3 * 100.0).round() / 100.0;
        let Some(gen_row) = rows.iter().find(|r| r.sample_pct == pct && r.gap_mm == gap_mm) else { continue };
        let Some(pr) = printed.iter().find(|r| r.sample_pct == pct && r.gap_mm == gap_mm) else { continue };
        let i = t.column(Quantity::Current).map(|c| c.values.clone()).unwrap_or_default();
        let tau = t.column(Quantity::ShearStress).map(|c| c.values.clone()).unwrap_or_default();
        let ranked = select_by_aicc(&i, &tau, &YieldLaw::CURRENT_SWEEP);
        let Some(poly) = ranked.iter().find(|r| r.0.law == YieldLaw::Polynomial(4)).map(|r| r.0.clone()) else {
            continue;
        };
        let tanh = ranked
            .iter()
            .find(|r| r.0.law == YieldLaw::TanhLinear)
            .map(|r| r.0.clone())
            .unwrap_or_else(|| poly.clone());
        let best = &ranked[0];
        for k in 0..5 {
            let p = &poly.params[k];
            // coverage of the generating value (pipeline check); the table compares the printed one
            covered += usize::from(gen_row.a[k] >= p.ci95.0 && gen_row.a[k] <= p.ci95.1);
            total += 1;
            let inside = pr.a[k] >= p.ci95.0 && pr.a[k] <= p.ci95.1;
            let id = format!("t4.5.{pct}pct.{}mm.a{k}", format!("{gap_mm}").replace('.', "p"));
            let tol = ((p.ci95.1 - p.value).abs() / pr.a[k].abs().max(1e-12)).max(1e-9);
            let reason = if pr.note.is_empty() && gen_row.note.is_empty() {
                format!(
                    "refit of a sweep that mrlab reconstructed from this printed polynomial (a consistency check, not \
                        a confirmation); the printed value lies {} the refit's 95 % interval ({:.4}…{:.4})",
                    if inside { "inside" } else { "outside" },
                    p.ci95.0,
                    p.ci95.1
                )
            } else {
                format!("printed row is inconsistent: {}", gen_row.note)
            };
            ch.cell_as(
                mrlab_core::results::Agreement::Consistent,
                &id,
                "Table 4.5",
                &format!("a{k}, {}", label(pr)),
                &coef_unit(k),
                &label(pr),
                &format!("{}", pr.a[k]),
                p.value,
                tol,
                reason,
                "yield-current",
            );
            coef_table.row(vec![
                Cell::text(label(pr)),
                Cell::text(format!("a{k}")),
                Cell::num(pr.a[k]),
                Cell::num(p.value),
                Cell::text(format!("{} … {}", fmt_sig(p.ci95.0, 5), fmt_sig(p.ci95.1, 5))),
                Cell::class(if inside { "yes" } else { "no" }, if inside { "good" } else { "bad" }),
                Cell::text(if k == 0 { best.0.law.name() } else { String::new() }),
                Cell::text(if k == 0 { format!("{:.2}", best.1) } else { String::new() }),
            ]);
        }
        fits.insert(
            (pct as i64, (gap_mm * 100.0) as i64),
            (i.iter().copied().zip(tau.iter().copied()).collect(), poly, tanh),
        );
    }
    sec.table(coef_table);
    sec.rich(vec![Inline::Text(format!(
        "{covered} of {total} generating coefficients lie inside the 95 % interval of the refit (expected about 95 % \
            for an unbiased fit with correct intervals; the coefficients of one polynomial are strongly correlated, so \
            misses come in groups). The AICc column shows which law the data of each sweep support best among the 4th- \
            and 3rd-order polynomials and the saturating laws τ₀ + τ_s tanh(I/I_s) (+ c I): on data generated from a \
            4th-order polynomial the polynomial is expected to win; on real MR fluids the saturating law is the \
            physical choice because a polynomial extrapolates and can turn down inside the range."
    ))]);
    ch.findings.push(format!(
        "Table 4.5 is recoverable from reconstructed sweeps: {covered}/{total} generating \
        coefficients fall inside the 95 % intervals of the refit; the 30 % / 0.5 mm row is misprinted (a4 = 36830.635 \
        gives {:.0} kPa at 2 A).",
        printed.iter().find(|r| r.sample_pct == 30.0 && r.gap_mm == 0.5).map_or(f64::NAN, |r| r.eval(2.0) / 1e3)
    ));
    // Figure 4.4 per sample
    let grid: Vec<f64> = (0..=100).map(|k| k as f64 * 0.02).collect();
    for pct in [25i64, 30, 35] {
        let mut p = XyPlot::new(
            format!("Figure 4.4 (reconstructed): τ_y vs current, {pct} vol%"),
            "current I [A]",
            "shear stress at 1 1/s [Pa]",
        );
        for (ci, gap100) in [25i64, 50, 100].iter().enumerate() {
            let Some((pts, poly, _)) = fits.get(&(pct, *gap100)) else { continue };
            let gmm = *gap100 as f64 / 100.0;
            p.add(format!("{gmm} mm reconstructed data"), pts.clone(), Style::Points, ci);
            let band = poly.band(&grid);
            p.bands.push(Band {
                name: String::new(),
                points: grid.iter().zip(&band).map(|(x, b)| (*x, b.1, b.2)).collect(),
                color: ci,
            });
            p.add(
                format!("{gmm} mm refit (95 % band)"),
                grid.iter().zip(&band).map(|(x, b)| (*x, b.0)).collect(),
                Style::Line,
                ci,
            );
            if let Some(pr) = printed.iter().find(|r| r.sample_pct == pct as f64 && r.gap_mm == gmm)
                && pr.eval(2.0) < 50_000.0
            {
                p.add(
                    format!("{gmm} mm Table 4.5 as printed"),
                    grid.iter().map(|&x| (x, pr.eval(x))).collect(),
                    Style::Dashed,
                    ci,
                );
            }
        }
        sec.figure(
            &format!("fig-4-4-{pct}"),
            p.render()?,
            format!(
                "Shear stress vs current at 1 1/s for the {pct} \
            vol% sample and three gaps: reconstructed sweeps (points, from the published polynomials + noise), \
            refitted 4th-order polynomial with its 95 % confidence band, and the printed Table 4.5 polynomial \
            (dashed)."
            ),
        );
    }
    // claims: maximum shear stress at 0.25 mm, 2 A; gap ratio
    let tol_fit: f64 = 0.02;
    ch.param(
        "tolerance for numbers read from fitted curves",
        "2 % (misfit of a 4th-order polynomial to a measured \
        sweep) or half a unit of the last printed digit, whichever is larger",
    );
    for (pct, id) in [(25.0, "c4.max_tau_25"), (30.0, "c4.max_tau_30"), (35.0, "c4.max_tau_35")] {
        let Some(pr) = printed.iter().find(|r| r.sample_pct == pct && r.gap_mm == 0.25) else { continue };
        let v = pr.eval(2.0);
        let refit = fits.get(&(pct as i64, 25)).map_or(f64::NAN, |f| f.1.eval(2.0));
        let half = 50.0 / ch.claim(id).value.parse::<f64>().unwrap_or(1.0);
        ch.claim_row(
            id,
            v,
            tol_fit.max(half),
            format!(
                "Table 4.5 polynomial ({pct} %, 0.25 mm) at I = 2 A; refit of the reconstructed sweep gives \
                {v2:.0} Pa; the maximum printed in the text is read from Figure 4.4 (measured), the polynomial is the \
                published fit of it",
                v2 = refit
            ),
            "yield-current",
        );
    }
    if let (Some(a), Some(b)) = (
        printed.iter().find(|r| r.sample_pct == 35.0 && r.gap_mm == 0.25),
        printed.iter().find(|r| r.sample_pct == 35.0 && r.gap_mm == 1.0),
    ) {
        let ratio = a.eval(2.0) / b.eval(2.0);
        let tol = mrlab_core::results::printed_precision_rel("1.92").unwrap_or(0.0);
        ch.claim_row(
            "c4.gap_ratio_35",
            ratio,
            tol,
            format!(
                "τ_y(0.25 mm) / τ_y(1.0 mm) of the 35 % polynomials at 2 A = {:.0} / {:.0} Pa; tolerance half a unit \
                    of the printed last digit (a ratio of two printed polynomials is exact)",
                a.eval(2.0),
                b.eval(2.0)
            ),
            "yield-current",
        );
    }
    // Table 4.5 problem
    if let Some(bad) = printed.iter().find(|r| r.sample_pct == 30.0 && r.gap_mm == 0.5) {
        sec.push(Block::Note(vec![Inline::Text(format!(
            "Table 4.5 problem: the 30 % / 0.5 mm row prints a4 = {} (OCR '36830.6351⁴'), which gives τ_y(2 A) = {:.0} \
                Pa, a hundred times the other rows; every other coefficient repeats the 25 % / 0.5 mm row. The \
                reconstruction uses the 25 % / 0.5 mm polynomial for this condition; its printed a4 is reported as \
                deviating.",
            bad.a[4],
            bad.eval(2.0)
        ))]));
    }
    ch.sections.push(sec);
    Ok(())
}

pub(super) fn real_flow_curves(ch: &mut Ch4<'_>, progress: &mut dyn mrlab_core::Progress) -> Result<()> {
    let id = "real.saberi.flowcurves";
    let mut sec =
        Section::new("real-flow-curves", "Real data: flow curves of magnetite MR fluids (Saberi et al. 2021)");
    if !ch.ctx.has_external(id) {
        sec.note(
            "The real flow-curve dataset (../shared/data/saberi-mr-flowcurves) is not present on this machine; this \
                section is skipped. Run from a checkout next to the shared data to regenerate it.",
        );
        ch.sections.push(sec);
        return Ok(());
    }
    let path = ch.dataset(id)?;
    let out = ch.ctx.work_dir.join("ingest/saberi");
    let outcome = mrlab_ingest::ingest(&IngestSettings::new(vec![path], out.clone()), &mut NullProgress)?;
    sec.rich(vec![Inline::Text(format!(
        "The same fitting stage runs on {} measured flow curves (10 magnetite samples × 5 field levels, 50 log-spaced \
            shear rates 0.01-100 s⁻¹; field codes 0/200/400/600/800 stand for 0, 34, 68, 102 and 137 kA/m per the \
            data's source). Each curve is fitted with the four flow models using relative residuals (equal weight per \
            decade of a log-spaced curve); parameters carry 95 % intervals from the Jacobian, and AICc ranks the \
            models per curve.",
        outcome.written.len()
    ))]);
    sec.equation(
        "Bingham τ = τ_y + η_p γ̇;   Herschel-Bulkley τ = τ_y + K γ̇ⁿ;   Casson √τ = √τ_y + √(η_c γ̇);   \
        bi-viscous τ = η_r γ̇ (γ̇ < γ̇_c), τ_y + η_p γ̇ (γ̇ ≥ γ̇_c)",
        "(2.1)-(2.3), (7.6)",
    );
    // group by sample
    // (field, shear rates, stresses) of every curve of a sample
    type Curve = (f64, Vec<f64>, Vec<f64>);
    let mut by_sample: BTreeMap<String, Vec<Curve>> = BTreeMap::new();
    for e in &outcome.written {
        let t = read_test(&out.join(&e.file))?.test;
        let (Some(s), Some(f)) = (t.conditions.sample.clone(), t.conditions.field) else { continue };
        let g0 = t.column(Quantity::ShearRate).map(|c| c.values.clone()).unwrap_or_default();
        let tau0 = t.column(Quantity::ShearStress).map(|c| c.values.clone()).unwrap_or_default();
        // relative residuals need τ > 0: drop non-positive readings, and say so
        let (g, tau): (Vec<f64>, Vec<f64>) =
            g0.iter().zip(&tau0).filter(|(_, t)| **t > 0.0).map(|(a, b)| (*a, *b)).unzip();
        if g.len() < g0.len() {
            ch.warnings.push(format!(
                "real flow curve {s} at field code {f}: {} point(s) with τ ≤ 0 dropped before \
                fitting with relative residuals",
                g0.len() - g.len()
            ));
        }
        by_sample.entry(s).or_default().push((f, g, tau));
    }
    let field_ka = |code: f64| SABERI_FIELD_KA_M.iter().find(|(c, _)| *c == code).map_or(code, |x| x.1);
    let mut wins: BTreeMap<FlowModel, usize> = BTreeMap::new();
    let mut cmp = Table::new(
        "Model comparison per sample: models ranked by AICc at each field (relative residuals); τ_y of the AICc-best \
            model",
        &[
            "sample",
            "field [kA/m]",
            "points",
            "best model",
            "ΔAICc to 2nd",
            "τ_y best [Pa]",
            "τ_y HB [Pa] (95 % CI)",
            "n (HB)",
            "RMSE HB [Pa]",
            "R² HB",
        ],
    );
    let mut yield_plot = XyPlot::new(
        "Yield stress vs field (Herschel-Bulkley, 95 % intervals as bands)",
        "field strength H [kA/m]",
        "τ_y [Pa]",
    );
    let mut global_table = Table::new(
        "All field levels of a sample fitted together (Herschel-Bulkley with shared K, n) vs one by one",
        &["sample", "K shared [Pa·sⁿ]", "n shared", "AICc global", "AICc individual (sum of levels)", "preferred"],
    );
    let mut n_fits = 0;
    let mut omitted: Vec<String> = Vec::new();
    let total_samples = by_sample.len().max(1);
    progress.start("fitting real flow curves", Some(total_samples as u64));
    for (si, (sample, curves)) in by_sample.iter().enumerate() {
        let mut curves = curves.clone();
        curves.sort_by(|a, b| a.0.total_cmp(&b.0));
        let mut yl = Vec::new();
        let mut ind_aicc_sum = 0.0;
        let mut ind_ok = true;
        for (field, g, tau) in &curves {
            let mut res = Vec::new();
            for m in FlowModel::ALL {
                let s = FlowFitSettings { model: m, residuals: Residuals::Relative, rate_window: (0.0, f64::INFINITY) };
                match fit_flow_curve(g, tau, &s) {
                    Ok(f) => {
                        res.push(f);
                        n_fits += 1;
                    }
                    Err(e) => ch.warnings.push(format!(
                        "real flow curve {sample} at field {} kA/m, {}: {e}",
                        field_ka(*field),
                        m.name()
                    )),
                }
            }
            res.sort_by(|a, b| a.gof.aicc.total_cmp(&b.gof.aicc));
            let Some(best) = res.first() else { continue };
            *wins.entry(best.settings.model).or_default() += 1;
            let hb = res.iter().find(|f| f.settings.model == FlowModel::HerschelBulkley);
            if let Some(h) = hb {
                // a yield stress at its lower bound (0) under a field is a failed fit, not a
                // measurement: listed below the figure instead of plotted as τ_y = 0
                if *field > 0.0 && !(h.params[0].value > 1e-9) {
                    omitted.push(format!("{sample} at {} kA/m", field_ka(*field)));
                } else {
                    yl.push((field_ka(*field), h.params[0].value, h.params[0].ci95));
                }
                ind_aicc_sum += h.gof.aicc;
            } else {
                ind_ok = false;
            }
            cmp.row(vec![
                Cell::text(sample),
                Cell::num(field_ka(*field)),
                Cell::int(g.len()),
                Cell::text(best.settings.model.name()),
                res.get(1).map_or(Cell::text("–"), |s2| Cell::sig(s2.gof.aicc - best.gof.aicc, 3)),
                Cell::num(best.params[0].value),
                hb.map_or(Cell::text("–"), |h| {
                    Cell::text(format!(
                        "{} ({} … {})",
                        fmt_sig(h.params[0].value, 4),
                        fmt_sig(h.params[0].ci95.0, 4),
                        fmt_sig(h.params[0].ci95.1, 4)
                    ))
                }),
                hb.map_or(Cell::text("–"), |h| Cell::sig(h.params[2].value, 3)),
                hb.map_or(Cell::text("–"), |h| Cell::sig(h.gof.rmse, 3)),
                hb.map_or(Cell::text("–"), |h| Cell::sig(h.gof.r2, 4)),
            ]);
        }
        if si < 5 {
            let ci = si;
            yield_plot.add(sample.clone(), yl.iter().map(|p| (p.0, p.1)).collect(), Style::LinePoints, ci);
            yield_plot.bands.push(Band {
                name: String::new(),
                points: yl.iter().map(|p| (p.0, p.2.0, p.2.1)).collect(),
                color: ci,
            });
        }
        // global fit
        let cv: Vec<(Vec<f64>, Vec<f64>)> = curves.iter().map(|c| (c.1.clone(), c.2.clone())).collect();
        let s = FlowFitSettings {
            model: FlowModel::HerschelBulkley,
            residuals: Residuals::Relative,
            rate_window: (0.0, f64::INFINITY),
        };
        if let (Ok(gf), true) = (fit_global(&cv, &s), ind_ok) {
            global_table.row(vec![
                Cell::text(sample),
                Cell::sig(gf.shared[0].value, 4),
                Cell::sig(gf.shared[1].value, 3),
                Cell::sig(gf.gof.aicc, 5),
                Cell::sig(ind_aicc_sum, 5),
                Cell::text(if gf.gof.aicc < ind_aicc_sum { "global (shared K, n)" } else { "individual levels" }),
            ]);
        }
        progress.advance(1);
    }
    progress.finish();
    let total: usize = wins.values().sum();
    let summary: Vec<String> = wins.iter().map(|(m, n)| format!("{} {n}", m.name())).collect();
    sec.rich(vec![Inline::Text(format!(
        "{n_fits} fits; AICc-best model over {total} curves: {}.",
        summary.join(", ")
    ))]);
    ch.findings.push(format!(
        "On the real magnetite flow curves the AICc-best flow model is: {} (of {total} curves); \
        the thesis fits only Bingham-type models.",
        summary.join(", ")
    ));
    sec.figure(
        "fig-real-yield-field",
        yield_plot.render()?,
        "Herschel-Bulkley yield stress against field for the \
        first five samples of the real dataset, with 95 % confidence intervals from each fit; fits whose yield stress \
        ran to its bound (0) under a field are left out and listed below.",
    );
    if omitted.is_empty() {
        sec.para("Every Herschel-Bulkley fit under a field found a positive yield stress.");
    } else {
        sec.para(format!(
            "Left out of the figure (the Herschel-Bulkley yield stress ran to its bound, 0, under a field: the curve \
                does not resolve a yield stress, see the model comparison table): {}.",
            omitted.join(", ")
        ));
    }
    // one flow-curve figure
    if let Some((sample, curves)) = by_sample.iter().next() {
        let mut p = XyPlot::new(
            format!("Flow curves of {sample} with Herschel-Bulkley fits"),
            "shear rate γ̇ [1/s]",
            "shear stress τ [Pa]",
        );
        p.log_x = true;
        p.log_y = true;
        let mut curves = curves.clone();
        curves.sort_by(|a, b| a.0.total_cmp(&b.0));
        for (ci, (field, g, tau)) in curves.iter().enumerate() {
            p.add(
                format!("{} kA/m", field_ka(*field)),
                g.iter().copied().zip(tau.iter().copied()).collect(),
                Style::Points,
                ci,
            );
            let s = FlowFitSettings {
                model: FlowModel::HerschelBulkley,
                residuals: Residuals::Relative,
                rate_window: (0.0, f64::INFINITY),
            };
            if let Ok(f) = fit_flow_curve(g, tau, &s) {
                p.add("", g.iter().map(|&x| (x, f.predict(x))).collect(), Style::Line, ci);
            }
        }
        sec.figure(
            "fig-real-flow-curves",
            p.render()?,
            format!(
                "Measured flow curves of sample {sample} at five field \
            levels (points) and Herschel-Bulkley fits (lines)."
            ),
        );
    }
    sec.table(cmp);
    sec.table(global_table);
    ch.sections.push(sec);
    Ok(())
}

pub(super) fn not_reproducible(ch: &mut Ch4<'_>) {
    let mut sec = Section::new("not-reproducible", "Claims that cannot be recomputed");
    let reason_normal = "normal stress vs current is shown only as Figure 4.5 (curves); no table, fit or data of the \
        normal force is published, so the ratio cannot be recomputed";
    let reason_osc = "the oscillatory frequency sweeps (G', G'', complex viscosity) appear only in Figure 4.6 and the \
        summary; no values or data are published";
    for id in ["c4.normal_ratio_gap", "c4.normal_ratio_conc"] {
        ch.claim_not_reproducible(id, reason_normal, "not-reproducible");
    }
    for id in ["c4.gp_ratio_current", "c4.gp_ratio_conc", "c4.gp_ratio_2A", "c4.gpp_ratio_2A"] {
        ch.claim_not_reproducible(id, reason_osc, "not-reproducible");
    }
    sec.push(Block::List(vec![
        vec![Inline::Text(format!(
            "Normal-stress ratios (c4.normal_ratio_gap, c4.normal_ratio_conc): {reason_normal}."
        ))],
        vec![Inline::Text(format!(
            "Storage and loss modulus ratios (c4.gp_ratio_current, c4.gp_ratio_conc, \
            c4.gp_ratio_2A, c4.gpp_ratio_2A): {reason_osc}."
        ))],
        vec![Inline::Text(
            "Figure 4.3 (a flow curve at 1 A and the MRD flux density against current) has no published \
            data either; the MRD calibration B(I) is needed to express the yield stress against flux density."
                .into(),
        )],
    ]));
    ch.sections.push(sec);
}

/// The unit of the coefficient a_k of τ(I) = Σ a_k I^k: Pa, Pa/A, Pa/A², ...
fn coef_unit(k: usize) -> String {
    const SUP: [&str; 10] = ["⁰", "¹", "²", "³", "⁴", "⁵", "⁶", "⁷", "⁸", "⁹"];
    match k {
        0 => "Pa".into(),
        1 => "Pa/A".into(),
        _ => format!(
            "Pa/A{}",
            k.to_string().chars().map(|c| SUP[c.to_digit(10).unwrap_or(0) as usize]).collect::<String>()
        ),
    }
}
