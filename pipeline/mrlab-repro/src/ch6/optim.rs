//! Section 6.6.3.5: screening and multi-objective optimisation on the response surfaces
//! (Tables 6.10-6.15), every candidate re-checked on the solver.

use mrlab_core::results::Agreement;
use mrlab_optim::Bounds;
use mrlab_optim::nsga2::{Nsga2Settings, hypervolume_2d, nsga2};
use mrlab_report::plot::{Style, XyPlot};
use mrlab_report::{Cell, Section, Table, fmt_sig};
use rand::SeedableRng as _;
use rand_chacha::ChaCha8Rng;

use super::doe::Surfaces;
use super::{FACTORS, Inputs, Point, par_map};
use crate::chapter::Chapter;
use crate::{ReproError, Result};
use mrlab_core::table::CsvTable;

/// The best design of each model (models 1 and 3) by the solver, and the thesis's best
/// (Tables 6.14/6.15, screening row).
pub(crate) struct Best {
    /// mrlab's best screening candidate and its solver flux density [T].
    pub mrlab: [(Point, f64); 2],
    /// The thesis's best (screening) design and, when it is also one of the re-checked
    /// candidates, its solver flux density.
    pub thesis: [Option<(Point, Option<f64>)>; 2],
}

fn bad(id: &str, message: String) -> ReproError {
    ReproError::Dataset { id: id.into(), message }
}

/// Table 6.4's ranges in letter order (turns, coil height, coil width, gap, current).
fn ranges(t: &CsvTable) -> Result<Bounds> {
    let find = |key: &str| -> Result<(f64, f64)> {
        let r = t
            .rows
            .iter()
            .find(|r| r.first().is_some_and(|f| f.contains(key)))
            .ok_or_else(|| bad("thesis.table_6_4_design_ranges", format!("no factor containing '{key}'")))?;
        let p = |i: usize| {
            r.get(i)
                .and_then(|s| s.trim().parse::<f64>().ok())
                .ok_or_else(|| bad("thesis.table_6_4_design_ranges", format!("{key}: bound {i} is not a number")))
        };
        Ok((p(1)?, p(2)?))
    };
    let v = [find("turns")?, find("coil height")?, find("coil width")?, find("gap")?, find("current")?];
    Ok(Bounds { lo: v.iter().map(|x| x.0).collect(), hi: v.iter().map(|x| x.1).collect() })
}

struct Candidate {
    source: String,
    /// Stable id of a thesis candidate's compared row (`t6.10.screening_1`).
    row_id: Option<String>,
    model: usize,
    x: [f64; 5],
    predicted_t: f64,
    printed: Option<String>,
}

#[allow(clippy::too_many_lines)]
pub(super) fn section(ch: &mut Chapter<'_>, inp: &Inputs, surf: &Surfaces) -> Result<Best> {
    let t64 = CsvTable::read(&ch.dataset("thesis.table_6_4_design_ranges")?)?;
    let tc = CsvTable::read(&ch.dataset("thesis.table_6_10_6_15_candidates")?)?;
    let bounds = ranges(&t64)?;
    let o = &inp.study.optimisation;
    let mut sec = Section::new(
        "optimisation",
        "Screening and multi-objective optimisation on the response surfaces (Tables 6.10-6.15)",
    );
    sec.para(format!(
        "Both searches run on mrlab's full second-order response surfaces (fitted to its solver at Table 6.5's 27 \
            points) over Table 6.4's ranges, as the thesis's did; every candidate is then solved again with the FEM. \
            Note that Table 6.4's coil width range (4-6 mm) reaches below the DOE's (5.4-6.6 mm), and its coil height \
            range (22-27 mm) below the DOE's lowest level ({} mm): candidates at those bounds are extrapolations of \
            the surface, which the re-check exposes. Screening: a Latin hypercube of {} points sorted by the predicted \
            flux density (the thesis's 'sampling and sorting'). NSGA-II: two objectives, the predicted flux density \
            (maximised) and the coil's electrical power I²R (minimised; the thesis names no second objective, mrlab's \
            choice), with the constraint that the turns fit the coil window ({} mm heavy-build 30 AWG, square packing; \
            Deb's constrained domination), population {}, {} evaluations, seed {}.",
        fmt_sig(surf.doe_box[1].0, 3),
        o.screening_samples,
        inp.study.coil.wire_outer_diameter_mm,
        o.nsga2_population,
        o.nsga2_evaluations,
        o.seed
    ));
    let mut rng = ChaCha8Rng::seed_from_u64(o.seed);
    let samples = mrlab_doe::design::latin_hypercube(&bounds.lo, &bounds.hi, o.screening_samples.max(10), &mut rng);
    let mut cands: Vec<Candidate> = Vec::new();
    let mut fronts = Vec::new();
    for (mi, model) in [0usize, 2].iter().enumerate() {
        let rsm = &surf.models[mi];
        // screening: sorted by predicted B, three candidates at least 0.1 of the range apart
        let mut scored: Vec<(f64, &Vec<f64>)> = samples
            .iter()
            .filter(|x| inp.window_fill(&Point::from_lettered(x)) <= 1.0)
            .map(|x| (rsm.predict(x), x))
            .collect();
        scored.sort_by(|a, b| b.0.total_cmp(&a.0));
        let mut picked: Vec<&Vec<f64>> = Vec::new();
        for (b, x) in &scored {
            let far = picked.iter().all(|p| {
                p.iter()
                    .zip(x.iter())
                    .enumerate()
                    .any(|(j, (a, c))| ((a - c) / (bounds.hi[j] - bounds.lo[j])).abs() > 0.1)
            });
            if far {
                picked.push(x);
                cands.push(Candidate {
                    source: format!("mrlab screening {}", picked.len()),
                    row_id: None,
                    model: *model,
                    x: [x[0], x[1], x[2], x[3], x[4]],
                    predicted_t: *b,
                    printed: None,
                });
            }
            if picked.len() == 3 {
                break;
            }
        }
        // NSGA-II: (−B, P)
        let f = |x: &[f64]| {
            let p = Point::from_lettered(x);
            vec![-rsm.predict(x), p.current_a * p.current_a * inp.coil_resistance_ohm(&p)]
        };
        let g = |x: &[f64]| vec![inp.window_fill(&Point::from_lettered(x)) - 1.0];
        let res = nsga2(
            &f,
            Some(&g),
            &bounds,
            &Nsga2Settings::with_evaluations(o.nsga2_population, o.nsga2_evaluations, o.seed + *model as u64),
            &mut (),
        )?;
        let pmax = f(&bounds.hi.clone())[1]
            .max(f(&[bounds.hi[0], bounds.lo[1], bounds.lo[2], bounds.hi[3], bounds.hi[4]])[1])
            * 1.1;
        let pts: Vec<Vec<f64>> = res.archive.iter().map(|p| p.f.clone()).collect();
        let hv = hypervolume_2d(&pts, [0.0, pmax])?;
        // three candidates: the largest flux, the knee (farthest from the chord in normalised
        // objectives), and the flux at a quarter of the largest power
        let arch = &res.archive;
        if arch.is_empty() {
            return Err(bad("params.ch6", format!("NSGA-II found no feasible design for model {}", model + 1)));
        }
        let (f1lo, f1hi) = (arch[0].f[0], arch[arch.len() - 1].f[0]);
        let (f2lo, f2hi) =
            arch.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |a, p| (a.0.min(p.f[1]), a.1.max(p.f[1])));
        let norm = |p: &[f64]| ((p[0] - f1lo) / (f1hi - f1lo).max(1e-30), (p[1] - f2lo) / (f2hi - f2lo).max(1e-30));
        let knee = arch.iter().max_by(|a, b| {
            let d = |p: &[f64]| {
                let (u, v) = norm(p);
                (1.0 - u - v).abs()
            };
            d(&a.f).total_cmp(&d(&b.f))
        });
        let quarter = arch.iter().min_by(|a, b| (a.f[1] - 0.25 * f2hi).abs().total_cmp(&(b.f[1] - 0.25 * f2hi).abs()));
        for (name, p) in
            [("NSGA-II largest flux", Some(&arch[0])), ("NSGA-II knee", knee), ("NSGA-II quarter power", quarter)]
        {
            if let Some(p) = p {
                cands.push(Candidate {
                    source: name.into(),
                    row_id: None,
                    model: *model,
                    x: [p.x[0], p.x[1], p.x[2], p.x[3], p.x[4]],
                    predicted_t: -p.f[0],
                    printed: None,
                });
            }
        }
        fronts.push((*model, res, hv, pmax));
    }
    // the thesis's candidates (Tables 6.10-6.13)
    let num = |r: &Vec<String>, name: &str| -> Result<f64> {
        let c = tc.col(name)?;
        r.get(c)
            .and_then(|s| s.trim().parse::<f64>().ok())
            .ok_or_else(|| bad("thesis.table_6_10_6_15_candidates", format!("column {name} is not a number")))
    };
    let mut thesis_best: [Option<(Point, Option<f64>)>; 2] = [None, None];
    for r in &tc.rows {
        let method = r.get(tc.col("method")?).cloned().unwrap_or_default();
        let model: usize = r.first().and_then(|m| m.trim().parse::<usize>().ok()).unwrap_or(0);
        let mi = match model {
            1 => 0,
            3 => 1,
            _ => continue,
        };
        let x = [
            num(r, "turns")?,
            num(r, "coil_height_mm")?,
            num(r, "coil_width_mm")?,
            num(r, "gap_mm")?,
            num(r, "current_a")?,
        ];
        if method == "best screening" {
            thesis_best[mi] = Some((Point::from_lettered(&x), None));
        }
        if method.starts_with("best") {
            continue;
        }
        let cand = r.get(tc.col("candidate")?).cloned().unwrap_or_default();
        let table = match (model, method.as_str()) {
            (1, "screening") => "6.10",
            (3, "screening") => "6.11",
            (1, _) => "6.12",
            _ => "6.13",
        };
        let flux = r.get(tc.col("flux_t")?).cloned().unwrap_or_default();
        cands.push(Candidate {
            source: format!("thesis Table {table}, {method} {cand}"),
            row_id: Some(format!("t{table}.{}_{cand}", method.to_lowercase())),
            model: model - 1,
            x,
            predicted_t: surf.models[mi].predict(&x),
            printed: Some(flux),
        });
    }
    // re-check every candidate on the solver
    let solved = par_map(&cands, |c| inp.solve(c.model, &Point::from_lettered(&c.x)))?;
    let mut t = Table::new(
        "Candidates re-checked on the solver: mrlab's (screening and NSGA-II on its response surfaces) and the \
            thesis's (Tables 6.10-6.13)",
        &[
            "model",
            "source",
            "gap [mm]",
            "turns",
            "current [A]",
            "coil height [mm]",
            "coil width [mm]",
            "surface [T]",
            "solver [T]",
            "printed [T]",
            "coil power [W]",
            "window fill",
        ],
    );
    let mut best_mrlab: [Option<(f64, Point)>; 2] = [None, None];
    for (c, f) in cands.iter().zip(&solved) {
        let p = Point::from_lettered(&c.x);
        let power = p.current_a * p.current_a * inp.coil_resistance_ohm(&p);
        t.row(vec![
            Cell::int(c.model + 1),
            Cell::text(&c.source),
            Cell::sig(c.x[3], 3),
            Cell::int(c.x[0].round() as usize),
            Cell::sig(c.x[4], 3),
            Cell::sig(c.x[1], 4),
            Cell::sig(c.x[2], 3),
            Cell::sig(c.predicted_t, 4),
            Cell::sig(f.gap_b_poles_t, 4),
            Cell::text(c.printed.clone().unwrap_or_default()),
            Cell::sig(power, 3),
            Cell::sig(inp.window_fill(&p), 3),
        ]);
        let mi = usize::from(c.model == 2);
        if c.printed.is_none()
            && c.source.starts_with("mrlab screening")
            && best_mrlab[mi].as_ref().is_none_or(|b| f.gap_b_poles_t > b.0)
        {
            best_mrlab[mi] = Some((f.gap_b_poles_t, p));
        }
        if let Some(pr) = &c.printed {
            ch.cell_as(
                Agreement::Reproduced,
                c.row_id.as_deref().unwrap_or("t6.1x"),
                "6.6.3.5",
                &format!("flux density of the thesis's candidate ({}), model {}", c.source, c.model + 1),
                "T",
                &format!("gap {} mm, {} turns, {} A, coil {}×{} mm", c.x[3], c.x[0], c.x[4], c.x[1], c.x[2]),
                pr,
                f.gap_b_poles_t,
                0.10,
                "mrlab's FEM at the thesis's candidate (tolerance 10 %, as for Table 6.5)",
                "optimisation",
            );
        }
    }
    sec.table(t);
    // the surfaces' own error at the candidates
    let errs: Vec<f64> =
        cands.iter().zip(&solved).map(|(c, f)| (c.predicted_t / f.gap_b_poles_t - 1.0).abs() * 100.0).collect();
    let worst = errs.iter().copied().fold(0.0, f64::max);
    let describe = |p: &Point| {
        format!(
            "gap {} mm, {} turns, {} A, coil {} × {} mm",
            fmt_sig(p.gap_m * 1e3, 3),
            p.turns.round(),
            fmt_sig(p.current_a, 3),
            fmt_sig(p.coil_height_m * 1e3, 4),
            fmt_sig(p.coil_width_m * 1e3, 3)
        )
    };
    let mine: Vec<String> = best_mrlab
        .iter()
        .enumerate()
        .filter_map(|(k, b)| {
            b.map(|(bt, p)| {
                format!("model {}: {} ({} T on the solver)", if k == 0 { 1 } else { 3 }, describe(&p), fmt_sig(bt, 3))
            })
        })
        .collect();
    let theirs: Vec<String> = thesis_best
        .iter()
        .enumerate()
        .filter_map(|(k, b)| b.map(|(p, _)| format!("model {}: {}", if k == 0 { 1 } else { 3 }, describe(&p))))
        .collect();
    sec.para(format!(
        "The response surfaces miss the solver by up to {} % at these candidates (most at the bounds, where they \
            extrapolate): a candidate from a surface must be re-checked. mrlab's best screening candidates are {}; the \
            thesis's best (Tables 6.14/6.15, screening) are {}.",
        fmt_sig(worst, 3),
        mine.join("; "),
        theirs.join("; ")
    ));
    for (model, res, hv, pmax) in &fronts {
        let mut p = XyPlot::new(
            format!("NSGA-II on the model {} surface: flux density against coil power", model + 1),
            "coil power I²R [W]",
            "predicted mean |B| over the poles [T]",
        );
        p.add("offline Pareto set", res.archive.iter().map(|q| (q.f[1], -q.f[0])).collect(), Style::Points, 0);
        p.add("final population front", res.front.iter().map(|q| (q.f[1], -q.f[0])).collect(), Style::Points, 1);
        sec.figure(
            &format!("fig-6-pareto-{}", model + 1),
            p.render()?,
            format!(
                "Pareto front of model {} (NSGA-II, {} evaluations): {} non-dominated designs; hypervolume {} T·W \
                    against the reference (0 T, {} W).",
                model + 1,
                res.evaluations,
                res.archive.len(),
                fmt_sig(*hv, 4),
                fmt_sig(*pmax, 3)
            ),
        );
    }
    let mut ft = Table::new("Factor names", &["letter", "factor", "Table 6.4 range"]);
    for (j, n) in FACTORS.iter().enumerate() {
        ft.row(vec![
            Cell::text(((b'A' + j as u8) as char).to_string()),
            Cell::text(*n),
            Cell::text(format!("{} - {}", bounds.lo[j], bounds.hi[j])),
        ]);
    }
    sec.table(ft);
    // the thesis's best designs are among its candidates: reuse their solves
    for (k, tb) in thesis_best.iter_mut().enumerate() {
        if let Some((p, b)) = tb {
            let model = if k == 0 { 0 } else { 2 };
            *b = cands
                .iter()
                .zip(&solved)
                .find(|(c, _)| c.model == model && c.printed.is_some() && Point::from_lettered(&c.x) == *p)
                .map(|(_, f)| f.gap_b_poles_t);
        }
    }
    let pick =
        |k: usize| best_mrlab[k].map(|b| (b.1, b.0)).ok_or_else(|| bad("params.ch6", "no screening candidate".into()));
    let best = Best { mrlab: [pick(0)?, pick(1)?], thesis: thesis_best };
    ch.sections.push(sec);
    Ok(best)
}
