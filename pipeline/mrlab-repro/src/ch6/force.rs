//! Section 6.6.2 and Figure 6.17: damping force against piston velocity.
//!
//! The thesis's eqs. 6.6-6.11 (controllable and viscous force of a flow-mode damper, Xu et al.
//! 2013) did not survive in its text. mrlab computes the force with chapter 7's exact, fully
//! developed Bingham solution in the annular gap: the sealed piston forces the displaced fluid
//! through the gap (mixed mode), τ_y from eq. 6.5 at the solver's flux density over the two
//! poles, the off-state viscosity over the coil length.

use mrlab_flow::damper::{Accumulator, Damper, DamperGeometry, Effects, Mode};
use mrlab_flow::fluid::{EQ_7_2_PA, FieldYield, Law};
use mrlab_magnetics::piston::Piston;
use mrlab_report::plot::{Style, XyPlot};
use mrlab_report::{Cell, Section, Table, fmt_sig};

use super::optim::Best;
use super::variants::Base;
use super::{CURRENTS_A, Inputs, Point, par_map};
use crate::chapter::Chapter;
use crate::{ReproError, Result};

fn damper(inp: &Inputs, p: &Piston, currents: &[f64], flux_t: &[f64]) -> Damper {
    let f = &inp.study.force;
    Damper {
        name: "chapter-6 piston".into(),
        mode: Mode::Mixed,
        geometry: DamperGeometry {
            bore_radius_m: p.piston_radius_m + p.gap_m,
            gap_inner_radius_m: p.piston_radius_m,
            gap_m: p.gap_m,
            gap_length_m: p.piston_length_m,
            active_length_m: p.piston_length_m - p.coil_length_m,
            rod_radius_m: f.rod_diameter_mm * 0.5e-3,
        },
        fluid: mrlab_flow::damper::Fluid {
            name: "MRF-132DG".into(),
            density_kg_m3: f.density_kg_m3,
            law: Law::Bingham { yield_stress_pa: 0.0, plastic_viscosity_pa_s: f.viscosity_pa_s },
            field: FieldYield {
                current_a: currents.to_vec(),
                flux_density_t: flux_t.to_vec(),
                yield_poly_pa: EQ_7_2_PA.to_vec(),
            },
        },
        // constant velocity: no accumulator, inertia or entry-loss force enters the gap force
        accumulator: Accumulator { precharge_pa: 1.0e6, gas_volume_m3: 20e-6, polytropic_index: 1.4 },
        effects: Effects { inertia: false, minor_loss_coefficient: 0.0 },
        ambient_pa: 101_325.0,
    }
}

/// The gap force [N] at piston velocity `v` and current `i` (the field table interpolated).
fn force_n(d: &Damper, i: f64, v: f64) -> Result<f64> {
    Ok(d.instant(i, 0.0, v, 0.0).map_err(ReproError::Flow)?.gap_force_n.abs())
}

#[allow(clippy::too_many_lines)]
pub(super) fn section(ch: &mut Chapter<'_>, inp: &Inputs, base: &Base, best: &Best) -> Result<()> {
    let fs = &inp.study.force;
    let mut sec = Section::new("force", "Damping force against velocity (section 6.6.2, Figures 6.7, 6.8 and 6.17)");
    sec.para(format!(
        "The thesis's force equations (6.6-6.11, a flow-mode damper's controllable and viscous force after Xu et al. \
            2013) did not survive in its text. mrlab takes chapter 7's exact solution instead: fully developed Bingham \
            flow in the annular gap, the sealed piston (rod {} mm) forcing the displaced fluid through it, τ_y from \
            eq. 6.5 at the solver's mean flux density over the two poles, the off-state viscosity ({} Pa s, Table 6.3) \
            along the coil. The force is the gap's (pressure on the piston faces and wall shear); at constant velocity \
            nothing else acts.",
        fs.rod_diameter_mm, fs.viscosity_pa_s
    ));
    let mut fig = XyPlot::new(
        "Figures 6.7 and 6.8 (mrlab): damping force against velocity",
        "piston velocity [mm/s]",
        "damping force [N]",
    );
    let mut header = vec!["model".to_string(), "current [A]".into(), "B over the poles [T]".into(), "τ_y [kPa]".into()];
    header.extend(fs.velocities_mm_s.iter().map(|v| format!("{v} mm/s")));
    let hdr: Vec<&str> = header.iter().map(String::as_str).collect();
    let mut t = Table::new("Damping force [N] of models 1 and 3 (Table 5.2's piston, 900 turns)", &hdr);
    let mut at = [f64::NAN; 2];
    let vmax = fs.velocities_mm_s.iter().copied().fold(0.0, f64::max);
    for (k, m) in [0usize, 2].iter().enumerate() {
        let b: Vec<f64> = base.fields[*m].iter().map(|f| f.gap_b_poles_t).collect();
        let d = damper(inp, &inp.models[*m], &CURRENTS_A, &b);
        for (ci, i) in fs.currents_a.iter().enumerate() {
            let (_, bt, ty) = d.active_law(*i);
            let mut row = vec![Cell::int(m + 1), Cell::sig(*i, 2), Cell::sig(bt, 4), Cell::sig(ty / 1e3, 4)];
            let mut pts = Vec::new();
            for v in &fs.velocities_mm_s {
                let f = force_n(&d, *i, v * 1e-3)?;
                row.push(Cell::sig(f, 4));
                pts.push((*v, f));
                if (*i - 0.4).abs() < 1e-9 && (*v - vmax).abs() < 1e-9 {
                    at[k] = f;
                }
            }
            t.row(row);
            fig.add(format!("model {}, {i} A", m + 1), pts, if k == 0 { Style::Dashed } else { Style::LinePoints }, ci);
        }
    }
    sec.table(t);
    sec.figure(
        "fig-6-7",
        fig.render()?,
        "Damping force against piston velocity at 0.1-0.4 A: model 1 (aluminium \
        cylinder, dashed) and model 3 (composite cylinder, lines with points). The yield force dominates: velocity \
        adds little, current a lot, as section 6.6.2 observes.",
    );
    let why = "mrlab's exact Bingham gap flow (mixed mode) with the FEM flux density; the thesis's force equations are \
        lost, so the tolerance is 15 %";
    ch.claim_row("c6.force_model1", at[0], 0.15, format!("model 1 at 20 mm/s and 0.4 A: {why}"), "force");
    ch.claim_row("c6.force_model3", at[1], 0.15, format!("model 3 at 20 mm/s and 0.4 A: {why}"), "force");
    ch.claim_row(
        "c6.force_ratio_composite",
        at[1] / at[0],
        0.10,
        format!(
            "model 3 over model 1 at 20 mm/s and 0.4 A ({} N / {} N); the thesis's own 191 N / 75 N is 2.547",
            fmt_sig(at[1], 4),
            fmt_sig(at[0], 4)
        ),
        "force",
    );
    // the optimised designs: the thesis's (Tables 6.14/6.15, screening) and mrlab's
    let mut designs: Vec<(String, usize, Point, Option<f64>)> = Vec::new();
    for (k, m) in [0usize, 2].iter().enumerate() {
        if let Some((p, b)) = best.thesis[k] {
            designs.push((format!("thesis best, model {}", m + 1), *m, p, b));
        }
        designs.push((format!("mrlab best, model {}", m + 1), *m, best.mrlab[k].0, Some(best.mrlab[k].1)));
    }
    // solved already in the optimisation section, unless a thesis best is not a candidate
    let fields: Vec<f64> = par_map(&designs, |(_, m, p, b)| match b {
        Some(b) => Ok(*b),
        None => inp.solve(*m, p).map(|f| f.gap_b_poles_t),
    })?;
    let mut ot = Table::new(
        "Optimised designs (Figure 6.17): force at the design's own current",
        &[
            "design",
            "gap [mm]",
            "turns",
            "current [A]",
            "coil height × width [mm]",
            "B over the poles [T]",
            "force at 20 mm/s [N]",
        ],
    );
    let mut ofig = XyPlot::new(
        "Figure 6.17 (mrlab): force against velocity of the optimised designs",
        "piston velocity [mm/s]",
        "damping force [N]",
    );
    let mut f20 = Vec::new();
    for (k, ((name, m, p, _), b)) in designs.iter().zip(&fields).enumerate() {
        let pis = inp.piston_at(*m, p);
        let d = damper(inp, &pis, &[0.0, p.current_a], &[0.0, *b]);
        let pts: Vec<(f64, f64)> = fs
            .velocities_mm_s
            .iter()
            .map(|v| force_n(&d, p.current_a, v * 1e-3).map(|f| (*v, f)))
            .collect::<Result<_>>()?;
        let f = pts.last().map_or(f64::NAN, |q| q.1);
        f20.push(f);
        ot.row(vec![
            Cell::text(name),
            Cell::sig(p.gap_m * 1e3, 3),
            Cell::int(p.turns.round() as usize),
            Cell::sig(p.current_a, 3),
            Cell::text(format!("{} × {}", fmt_sig(p.coil_height_m * 1e3, 4), fmt_sig(p.coil_width_m * 1e3, 3))),
            Cell::sig(*b, 4),
            Cell::sig(f, 4),
        ]);
        ofig.add(name.clone(), pts, if *m == 0 { Style::Dashed } else { Style::LinePoints }, k);
    }
    sec.table(ot);
    sec.figure(
        "fig-6-17",
        ofig.render()?,
        "Force against velocity of the optimised designs of models 1 (dashed) and \
        3, the thesis's (Tables 6.14/6.15, screening row) and mrlab's (best screening candidate on the solver), each \
        at its own current.",
    );
    let ratio = |a: usize, b: usize| f20.get(b).zip(f20.get(a)).map_or(f64::NAN, |(x, y)| x / y);
    let thesis_pair = best.thesis.iter().all(Option::is_some);
    let (r_thesis, r_mrlab) = if thesis_pair { (ratio(0, 2), ratio(1, 3)) } else { (f64::NAN, ratio(0, 1)) };
    let value = if r_thesis.is_finite() { r_thesis } else { r_mrlab };
    ch.claim_row(
        "c6.force_ratio_opt",
        value,
        0.10,
        format!(
            "force at 20 mm/s of the optimised model 3 over the optimised model 1: {} with the thesis's best designs \
                (Tables 6.14/6.15, screening) solved by mrlab, {} with mrlab's own best designs (the interval spans \
                both)",
            fmt_sig(r_thesis, 3),
            fmt_sig(r_mrlab, 3)
        ),
        "force",
    );
    if r_thesis.is_finite() && r_mrlab.is_finite() {
        ch.with_interval(r_thesis.min(r_mrlab), r_thesis.max(r_mrlab));
    }
    ch.findings.push(format!(
        "At 20 mm/s and 0.4 A mrlab's exact gap flow gives {} N for model 1 and {} N for model 3 \
        (thesis: 75 N and 191 N).",
        fmt_sig(at[0], 3),
        fmt_sig(at[1], 3)
    ));
    ch.sections.push(sec);
    Ok(())
}
