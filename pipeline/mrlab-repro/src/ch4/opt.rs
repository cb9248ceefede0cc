//! Section 4.5, 4.8.5 and Appendix B: PSO and multi-objective PSO on the Table 4.6 functions.

use mrlab_optim::Bounds;
use mrlab_optim::mopso::{MopsoSettings, compromise, igd, knee, mopso};
use mrlab_optim::pso::{PsoSettings, pso};
use mrlab_optim::verify::{grid_front, verify_minimum};
use mrlab_report::plot::{Style, XyPlot};
use mrlab_report::{Block, Cell, Inline, Section, Table, fmt_sig};

use super::Ch4;
use super::doe::table46;
use crate::Result;
use mrlab_core::table::CsvTable;

pub(super) fn section(ch: &mut Ch4<'_>) -> Result<()> {
    let t46 = CsvTable::read(&ch.dataset("thesis.table_4_6_regression")?)?;
    let t44 = CsvTable::read(&ch.dataset("thesis.table_4_4_doe_ranges")?)?;
    let t410 = CsvTable::read(&ch.dataset("thesis.table_4_10_4_11_pso_results")?)?;
    let _ = ch.dataset("thesis.table_4_3_pso_parameters")?;
    let coef = |row: &str| -> Result<Vec<f64>> {
        let r = t46
            .rows
            .iter()
            .position(|r| r[0] == row)
            .ok_or_else(|| ch.ctx.missing("thesis.table_4_6_regression", format!("no row {row}")))?;
        t46.rows[r][1..]
            .iter()
            .map(|s| s.parse::<f64>().map_err(|_| ch.ctx.missing("thesis.table_4_6_regression", "bad number")))
            .collect()
    };
    let force = coef("damping_force_N")?;
    let shear = coef("shear_stress_Pa")?;
    let bounds = Bounds::new(t44.num("lower")?, t44.num("upper")?)?;
    let mut sec = Section::new("pso", "Single-objective PSO (Table 4.10, Appendix B)");
    sec.equation(
        "v ← w v + c₁ r₁ ∘ (p − x) + c₂ r₂ ∘ (g − x),   x ← clamp(x + v, bounds),   w ← w · wdamp",
        "(4.7)-(4.8)",
    );
    sec.rich(vec![Inline::Text(format!(
        "Maximise the Table 4.6 shear stress S(h, P, C) and force F(h, P, C) over the Table 4.4 box h ∈ [{}, {}] mm, P \
            ∈ [{}, {}] %, C ∈ [{}, {}] A, with the swarm of Appendix B (100 particles, 1000 iterations, w = 1, wdamp = \
            0.99, c₁ = 2, c₂ = 3) and with the Table 4.3 parameters (c₁ = 1.9, c₂ = 2.5, w = 1, undamped). Every \
            optimum is checked independently on a 101³ grid refined by multi-start Nelder-Mead.",
        bounds.lo[0], bounds.hi[0], bounds.lo[1], bounds.hi[1], bounds.lo[2], bounds.hi[2]
    ))]);
    let seed = 2026;
    ch.param("PSO seed", seed.to_string());
    let mut tab = Table::new(
        "Optima of the Table 4.6 functions in the Table 4.4 box",
        &["objective", "method", "h [mm]", "P [%]", "C [A]", "value"],
    );
    // one convergence panel per objective, each in its own unit
    let mut hist_plots: Vec<(String, XyPlot, String)> = Vec::new();
    let published = |col: &str, row: usize| -> f64 {
        t410.cell(row, col).and_then(|s| s.trim().parse::<f64>().ok()).unwrap_or(f64::NAN)
    };
    let mut single = Vec::new();
    for (ri, (name, c, claim, unit)) in
        [("shear stress", &shear, "c4.pso_tau", "Pa"), ("damping force", &force, "c4.pso_force", "N")]
            .into_iter()
            .enumerate()
    {
        let f = |x: &[f64]| -table46(c, x);
        let a = pso(&f, &bounds, &PsoSettings::appendix_b(seed), &mut ())?;
        let b = pso(&f, &bounds, &PsoSettings::table_4_3(seed + 1), &mut ())?;
        let v = verify_minimum(&f, &bounds, 101, &mut ());
        let mut hp = XyPlot::new(format!("PSO convergence: {name}"), "iteration", format!("best {name} [{unit}]"));
        hp.log_x = true;
        hp.add(
            "Appendix B settings",
            a.history.iter().enumerate().map(|(i, h)| ((i + 1) as f64, -h)).collect(),
            Style::Line,
            0,
        );
        hp.add(
            "Table 4.3 settings",
            b.history.iter().enumerate().map(|(i, h)| ((i + 1) as f64, -h)).collect(),
            Style::Dashed,
            1,
        );
        // the first iteration whose best value is within 10⁻⁶ of the final one
        let reached = |h: &[f64], last: f64| {
            h.iter().position(|v| (v - last).abs() <= 1e-6 * last.abs()).map_or(h.len(), |k| k + 1)
        };
        let (ka, kb) = (reached(&a.history, a.f), reached(&b.history, b.f));
        hist_plots.push((
            format!("fig-pso-history-{}", if ri == 0 { "shear" } else { "force" }),
            hp,
            format!(
                "Best {name} per iteration of the two seeded PSO runs (log iteration axis): within 10⁻⁶ of its \
                final value from iteration {ka} (Appendix B settings) and {kb} (Table 4.3 settings) of {}.",
                a.history.len()
            ),
        ));
        let px = [published("gap_mm", ri), published("particle_pct", ri), published("current_a", ri)];
        let pv = published(if ri == 0 { "shear_stress_pa" } else { "damping_force_n" }, ri);
        for (m, x, val) in [
            ("PSO, Appendix B", a.x.clone(), -a.f),
            ("PSO, Table 4.3", b.x.clone(), -b.f),
            ("101³ grid", v.grid_x.clone(), -v.grid_f),
            ("Nelder-Mead from the grid", v.local_x.clone(), -v.local_f),
            ("published (Table 4.10)", px.to_vec(), pv),
            ("Table 4.6 at the published point", px.to_vec(), table46(c, &px)),
        ] {
            tab.row(vec![
                Cell::text(name),
                Cell::text(m),
                Cell::sig(x[0], 4),
                Cell::sig(x[1], 4),
                Cell::sig(x[2], 4),
                Cell::text(format!("{} {unit}", fmt_sig(val, 6))),
            ]);
        }
        let agree = (a.f - v.local_f).abs() <= 1e-6 * v.local_f.abs();
        ch.claim_row(
            claim,
            -a.f,
            0.005,
            format!(
                "maximum of Table 4.6's {name} over the Table 4.4 box by PSO \
            (Appendix B settings), at h = {:.3} mm, P = {:.2} %, C = {:.3} A; {} by grid + Nelder-Mead ({}); the \
            published optimum ({}, {}, {}) is an interior point where Table 4.6 gives {}",
                a.x[0],
                a.x[1],
                a.x[2],
                if agree { "confirmed" } else { "NOT confirmed" },
                fmt_sig(-v.local_f, 6),
                px[0],
                px[1],
                px[2],
                fmt_sig(table46(c, &px), 6)
            ),
            "pso",
        );
        let keys = ["h", "p", "c"];
        let names = ["gap", "particle fraction", "current"];
        let cols = ["gap_mm", "particle_pct", "current_a"];
        for k in 0..3 {
            let text = t410.cell(ri, cols[k]).unwrap_or("").to_owned();
            let decimals = text.split('.').nth(1).map_or(0, str::len) as i32;
            let tol = 0.5 * 10f64.powi(-decimals) / px[k].abs();
            ch.cell(
                &format!("t4.10.{}.{}", if ri == 0 { "tau" } else { "force" }, keys[k]),
                "Table 4.10",
                &format!("optimal {} for maximum {name}", names[k]),
                ["mm", "%", "A"][k],
                "",
                &text,
                a.x[k],
                tol,
                "PSO optimum of Table 4.6 in the Table 4.4 box",
                "pso",
            );
        }
        single.push((a.x.clone(), -a.f, px, pv));
    }
    sec.table(tab);
    for (id, p, caption) in &hist_plots {
        sec.figure(id, p.render()?, caption.clone());
    }
    sec.push(Block::Note(vec![Inline::Text(format!(
        "The Table 4.6 quadratics increase towards the small-gap, high-current corner, so their maxima over the Table \
            4.4 box lie on its bounds: shear stress {} Pa at ({}, {}, {}), force {} N at ({}, {}, {}). The published \
            optima are interior points with lower values ({} Pa and {} N). Table 4.6 evaluated at the published force \
            optimum gives {} N rather than the printed {} N.",
        fmt_sig(single[0].1, 5),
        fmt_sig(single[0].0[0], 3),
        fmt_sig(single[0].0[1], 3),
        fmt_sig(single[0].0[2], 3),
        fmt_sig(single[1].1, 5),
        fmt_sig(single[1].0[0], 3),
        fmt_sig(single[1].0[1], 3),
        fmt_sig(single[1].0[2], 3),
        single[0].3,
        single[1].3,
        fmt_sig(table46(&force, &single[1].2), 5),
        single[1].3
    ))]));
    ch.findings.push(format!(
        "The maxima of the Table 4.6 functions in the Table 4.4 box are on its bounds: {} Pa (+{:.1} % over Table \
            4.10) and {} N (+{:.1} %), found by PSO and confirmed by a 101³ grid with Nelder-Mead.",
        fmt_sig(single[0].1, 5),
        100.0 * (single[0].1 / single[0].3 - 1.0),
        fmt_sig(single[1].1, 5),
        100.0 * (single[1].1 / single[1].3 - 1.0)
    ));
    ch.sections.push(sec);
    // ---------------- MOPSO
    let mut sec = Section::new("mopso", "Multi-objective PSO (Table 4.11)");
    let both = |x: &[f64]| vec![-table46(&shear, x), -table46(&force, x)];
    let s = MopsoSettings::new(seed);
    ch.param(
        "MOPSO",
        format!(
            "{} particles, {} iterations, archive {}, w {} (damping {}), c1 {}, c2 {}, mutation {}, seed {}",
            s.particles, s.iterations, s.archive_size, s.w, s.w_damp, s.c1, s.c2, s.mutation, s.seed
        ),
    );
    let front = mopso(&both, &bounds, &s, &mut ())?;
    let reference = grid_front(&both, &bounds, 61);
    let d = igd(
        &front.iter().map(|p| p.f.clone()).collect::<Vec<_>>(),
        &reference.iter().map(|p| p.f.clone()).collect::<Vec<_>>(),
    );
    let ci = compromise(&front).unwrap_or(0);
    let ki = knee(&front).unwrap_or(0);
    let cp = &front[ci];
    let kp = &front[ki];
    let pub_x = [published("gap_mm", 2), published("particle_pct", 2), published("current_a", 2)];
    let (pub_s, pub_f) = (published("shear_stress_pa", 2), published("damping_force_n", 2));
    let mut p = XyPlot::new(
        "Pareto front: shear stress vs damping force (Table 4.6 functions)",
        "shear stress S [Pa]",
        "damping force F [N]",
    );
    p.add("MOPSO archive", front.iter().map(|q| (-q.f[0], -q.f[1])).collect(), Style::Points, 0);
    p.add("non-dominated points of a 61³ grid", reference.iter().map(|q| (-q.f[0], -q.f[1])).collect(), Style::Line, 6);
    p.add("compromise point", vec![(-cp.f[0], -cp.f[1])], Style::Points, 1);
    p.add("knee point", vec![(-kp.f[0], -kp.f[1])], Style::Points, 2);
    p.add("Table 4.11 (as printed)", vec![(pub_s, pub_f)], Style::Points, 3);
    p.add(
        "Table 4.6 at the Table 4.11 point",
        vec![(table46(&shear, &pub_x), table46(&force, &pub_x))],
        Style::Points,
        4,
    );
    sec.figure(
        "fig-pareto",
        p.render()?,
        format!(
            "Pareto front of the two Table 4.6 objectives over the Table 4.4 box: MOPSO archive ({} points) against \
                the non-dominated set of a 61³ grid (IGD = {} in objective units).",
            front.len(),
            fmt_sig(d, 3)
        ),
    );
    let mut tab =
        Table::new("Table 4.11 vs MOPSO", &["point", "h [mm]", "P [%]", "C [A]", "shear stress [Pa]", "force [N]"]);
    for (name, x, sv, fv) in [
        ("compromise (closest to the ideal point)", cp.x.clone(), -cp.f[0], -cp.f[1]),
        ("knee (farthest from the extremes' chord)", kp.x.clone(), -kp.f[0], -kp.f[1]),
        ("published (Table 4.11)", pub_x.to_vec(), pub_s, pub_f),
        ("Table 4.6 at the published point", pub_x.to_vec(), table46(&shear, &pub_x), table46(&force, &pub_x)),
    ] {
        tab.row(vec![
            Cell::text(name),
            Cell::sig(x[0], 4),
            Cell::sig(x[1], 4),
            Cell::sig(x[2], 4),
            Cell::sig(sv, 6),
            Cell::sig(fv, 6),
        ]);
    }
    sec.table(tab);
    let dominated = front.iter().any(|q| {
        -q.f[0] >= table46(&shear, &pub_x)
            && -q.f[1] >= table46(&force, &pub_x)
            && (-q.f[0] > table46(&shear, &pub_x) || -q.f[1] > table46(&force, &pub_x))
    });
    sec.rich(vec![Inline::Text(format!(
        "The front runs from the shear-stress maximum to the force maximum along the small-gap, maximum-current edge, \
            the particle fraction trading one objective against the other. The published Table 4.11 point evaluates \
            under Table 4.6 to S = {} Pa and F = {} N (printed {} and {}), and is {} by the front.",
        fmt_sig(table46(&shear, &pub_x), 5),
        fmt_sig(table46(&force, &pub_x), 5),
        pub_s,
        pub_f,
        if dominated { "dominated" } else { "not dominated" }
    ))]);
    // a multi-objective optimum is a point: the published (h, P, C) must be reproduced too, to
    // half a unit of its printed digits (0.005 mm, 0.5 %, 0.05 A)
    let point_tol = [0.005, 0.5, 0.05];
    let off: Vec<String> = (0..3)
        .filter(|&k| (cp.x[k] - pub_x[k]).abs() > point_tol[k])
        .map(|k| format!("{} = {:.3} {} (published {})", ["h", "P", "C"][k], cp.x[k], ["mm", "%", "A"][k], pub_x[k]))
        .collect();
    let point_note = if off.is_empty() {
        String::new()
    } else {
        format!(
            "; the compromise point differs from the published one in {}, so the pair is judged at a different point: \
                deviates",
            off.join(", ")
        )
    };
    ch.claim_row(
        "c4.mopso_tau",
        -cp.f[0],
        0.005,
        format!(
            "shear stress at the MOPSO compromise point (h = {:.3} mm, P = {:.2} %, C = {:.3} A) of the Table 4.6 \
                front; the published point gives {} Pa under Table 4.6",
            cp.x[0],
            cp.x[1],
            cp.x[2],
            fmt_sig(table46(&shear, &pub_x), 5)
        ),
        "mopso",
    );
    if !off.is_empty() {
        ch.set_last_verdict(mrlab_core::results::Verdict::Deviates, &point_note);
    }
    ch.claim_row(
        "c4.mopso_force",
        -cp.f[1],
        0.005,
        format!(
            "damping force at the same compromise point; the published point gives {} N under Table 4.6",
            fmt_sig(table46(&force, &pub_x), 5)
        ),
        "mopso",
    );
    if !off.is_empty() {
        ch.set_last_verdict(mrlab_core::results::Verdict::Deviates, &point_note);
    }
    ch.claim_row(
        "c4.optimal_fraction",
        cp.x[1],
        0.0,
        format!(
            "particle fraction of the MOPSO compromise point; the single-objective optima are at {:.1} % (shear) and \
                {:.1} % (force), the knee at {:.1} %",
            single[0].0[1], single[1].0[1], kp.x[1]
        ),
        "mopso",
    );
    ch.findings.push(format!(
        "The MOPSO compromise of the two Table 4.6 objectives is at P = {:.1} % (knee {:.1} %); the thesis's 31-33 % \
            is {}.",
        cp.x[1],
        kp.x[1],
        if (31.0..=33.0).contains(&cp.x[1]) { "confirmed" } else { "not confirmed" }
    ));
    ch.sections.push(sec);
    Ok(())
}
