//! Sections 4.6-4.8.5: the design of Table 4.7, the regressions of Table 4.6 and the ANOVA of
//! Tables 4.8-4.9.

use mrlab_doe::anova::{SsType, anova, backward_elimination};
use mrlab_doe::inspect::inspect;
use mrlab_doe::model::{ModelSpec, Term, model_matrix};
use mrlab_doe::regress::{Fit, fit};
use mrlab_doe::transform::{Transform, box_cox};
use mrlab_report::plot::{Heatmap, Style, XyPlot};
use mrlab_report::{Block, Cell, Inline, Section, Table, fmt_sig};
use nalgebra::DMatrix;

use super::Ch4;
use crate::Result;
use mrlab_core::table::CsvTable;
use mrlab_ingest::synth::table_4_5;

/// Table 4.6 term order (actual units): intercept, h, P, C, hP, hC, PC, h², P², C².
pub(super) fn quad_terms() -> Vec<Term> {
    ModelSpec::Quadratic.terms(3)
}

/// Evaluates a Table 4.6 function (coefficients in that order) at (h [mm], P [%], C [A]).
pub(super) use mrlab_doe::model::quadratic_3 as table46;

pub(super) struct Design {
    pub runs: Vec<f64>,
    pub actual: Vec<Vec<f64>>,
    pub shear: Vec<f64>,
    pub force: Vec<f64>,
}

pub(super) fn load(ch: &mut Ch4<'_>) -> Result<Design> {
    let t = CsvTable::read(&ch.dataset("thesis.table_4_7_doe_fluid")?)?;
    let (h, p, c) = (t.num("gap_mm")?, t.num("particle_pct")?, t.num("current_a")?);
    Ok(Design {
        runs: t.num("run")?,
        actual: (0..h.len()).map(|i| vec![h[i], p[i], c[i]]).collect(),
        shear: t.num("shear_stress_pa")?,
        force: t.num("damping_force_n")?,
    })
}

fn names() -> Vec<String> {
    vec!["A".into(), "B".into(), "C".into()]
}

/// Codes (h, P, C) on given ranges.
fn code(actual: &[Vec<f64>], ranges: &[(f64, f64); 3]) -> Vec<Vec<f64>> {
    actual
        .iter()
        .map(|r| {
            (0..3).map(|k| (r[k] - 0.5 * (ranges[k].0 + ranges[k].1)) / (0.5 * (ranges[k].1 - ranges[k].0))).collect()
        })
        .collect()
}

fn quad_fit(rows: &[Vec<f64>], y: &[f64], vars: &[String]) -> Result<(Fit, DMatrix<f64>)> {
    let terms = quad_terms();
    let (x, ranges) = model_matrix(&terms, rows, None, vars)?;
    let cn: Vec<String> = terms.iter().map(|t| t.name(vars)).collect();
    Ok((fit(&x, y, &terms, &ranges, &cn, 0.95)?, x))
}

fn printed_anova(ch: &mut Ch4<'_>, id: &str) -> Result<Vec<(String, f64, f64)>> {
    let t = CsvTable::read(&ch.dataset(id)?)?;
    let src = t.col("source")?;
    let ss = t.num("sum_of_squares")?;
    let f = t.num("F")?;
    Ok(t.rows.iter().enumerate().map(|(i, r)| (r[src].clone(), ss[i], f[i])).collect())
}

/// Maps a printed ANOVA source to mrlab's row name.
fn source_name(s: &str) -> &'static str {
    match s {
        "Model" => "Model",
        s if s.starts_with("A-") => "A",
        s if s.starts_with("B-") => "B",
        s if s.starts_with("C-") => "C",
        "AB" => "AB",
        "AC" => "AC",
        "BC" => "BC",
        _ => "",
    }
}

pub(super) fn section(ch: &mut Ch4<'_>) -> Result<()> {
    let d = load(ch)?;
    let vars_actual: Vec<String> = vec!["h".into(), "P".into(), "C".into()];
    // ---------------- design inspection
    let mut sec = Section::new("design", "The design of Table 4.7");
    let rep = inspect(&vars_actual, &d.actual);
    sec.rich(vec![Inline::Text(
        "The thesis calls its 27-run design a central composite design (section 4.6). Inspecting the run table gives:"
            .into(),
    )]);
    let mut t = Table::new("Structure of Table 4.7 (mrlab doe inspect)", &["property", "value"]);
    t.row(vec![Cell::text("design type"), Cell::text(&rep.design_type)]);
    for f in &rep.factors {
        t.row(vec![
            Cell::text(format!("levels of {}", f.name)),
            Cell::text(format!(
                "{:?} (coded {:?}), {}",
                f.levels,
                f.coded.iter().map(|c| (c * 1e4).round() / 1e4).collect::<Vec<_>>(),
                if f.equally_spaced { "equally spaced" } else { "unequally spaced" }
            )),
        ]);
    }
    t.row(vec![Cell::text("centre points"), Cell::int(rep.center_points)]);
    t.row(vec![Cell::text("replicated settings"), Cell::int(rep.replicated_settings)]);
    t.row(vec![
        Cell::text("main effects orthogonal"),
        Cell::text(if rep.main_effects_orthogonal { "yes" } else { "no" }),
    ]);
    t.row(vec![
        Cell::text("largest |correlation| between quadratic-model columns (coded)"),
        Cell::sig(rep.max_abs_correlation, 3),
    ]);
    for (n, v) in &rep.vif {
        t.row(vec![Cell::text(format!("VIF {n}")), Cell::sig(*v, 4)]);
    }
    sec.table(t);
    for n in &rep.notes {
        sec.note(n.clone());
    }
    sec.rich(vec![Inline::Text(format!(
        "So Table 4.7 is a {}: every combination of three gaps, three fractions and \
        three currents once, with no replicated runs. It is not a CCD (no axial points at ±α, no replicated centre). \
        With no replicates there is no pure error, so no lack-of-fit test is possible. Current and gap levels are \
        unequally spaced, and the current levels (0.25, 1, 2 A) extend below the Table 4.4 range (0.5-2 A).",
        rep.design_type
    ))]);
    ch.findings.push(format!(
        "Table 4.7 is a {} with unequally spaced gap and current levels and no replicates, not \
        the central composite design the text describes.",
        rep.design_type
    ));
    ch.sections.push(sec);
    // ---------------- shear stress column vs Table 4.5
    let printed = table_4_5(&ch.dataset("thesis.table_4_5_tau_polynomials")?)
        .map_err(|m| ch.ctx.missing("thesis.table_4_5_tau_polynomials", m))?;
    let mut sec = Section::new("shear-column", "Table 4.7's shear-stress column against the Table 4.5 polynomials");
    let mut t = Table::new(
        "Each run's shear stress against the polynomial of its labelled sample and gap, and the polynomial it actually \
            equals",
        &[
            "run",
            "h [mm]",
            "P [%]",
            "C [A]",
            "printed τ [Pa]",
            "Table 4.5 at the labels [Pa]",
            "equals the polynomial of",
            "finding",
        ],
    );
    let (mut exact, mut swapped, mut unmatched) = (0, 0, 0);
    for i in 0..d.runs.len() {
        let (h, p, c) = (d.actual[i][0], d.actual[i][1], d.actual[i][2]);
        let own = printed.iter().find(|r| r.sample_pct == p && r.gap_mm == h).map_or(f64::NAN, |r| r.eval(c));
        let matching = printed.iter().find(|r| (r.eval(c) - d.shear[i]).abs() < 0.05);
        let finding = match matching {
            Some(m) if m.sample_pct == p && m.gap_mm == h => {
                exact += 1;
                "equals its own polynomial".to_owned()
            }
            Some(m) => {
                swapped += 1;
                format!("value belongs to {} % / {} mm", m.sample_pct, m.gap_mm)
            }
            None => {
                unmatched += 1;
                "no polynomial gives this value".to_owned()
            }
        };
        ch.cell_as(
            mrlab_core::results::Agreement::Consistent,
            &format!("t4.7.shear.run{}", d.runs[i]),
            "Table 4.7",
            &format!("shear stress, run {}", d.runs[i]),
            "Pa",
            &format!("h = {h} mm, P = {p} %, C = {c} A"),
            &format!("{}", d.shear[i]),
            own,
            0.01,
            format!("Table 4.5 polynomial at the run's labelled sample, gap and current: {finding}"),
            "shear-column",
        );
        t.row(vec![
            Cell::int(d.runs[i] as usize),
            Cell::num(h),
            Cell::num(p),
            Cell::num(c),
            Cell::num(d.shear[i]),
            Cell::num(own),
            Cell::text(matching.map_or("–".into(), |m| format!("{} % / {} mm", m.sample_pct, m.gap_mm))),
            Cell::class(finding.clone(), if finding.starts_with("equals") { "good" } else { "warn" }),
        ]);
    }
    sec.rich(vec![Inline::Text(format!(
        "{exact} runs equal the polynomial of their own sample and gap to printed \
        precision, {swapped} equal the polynomial of another sample (at 1 and 2 A the 25 % and 30 % labels are \
        swapped; at 0.5 mm the 30 %-labelled runs carry the 25 % values), and {unmatched} match no polynomial (all \
        0.25 A runs, where the polynomials give 290-620 Pa but the table 660-1510 Pa; presumably measured values)."
    ))]);
    sec.table(t);
    ch.findings.push(format!(
        "Table 4.7's shear stresses: {exact} runs equal their own Table 4.5 polynomial, {swapped} \
        carry another sample's polynomial (25 % and 30 % labels swapped), {unmatched} (all at 0.25 A) match none."
    ));
    ch.sections.push(sec);
    // ---------------- Table 4.6 regressions
    let t46 = CsvTable::read(&ch.dataset("thesis.table_4_6_regression")?)?;
    let coef_cols = ["intercept", "h", "P", "C", "hP", "hC", "PC", "h2", "P2", "C2"];
    let mut sec = Section::new("regression", "Regression functions (Table 4.6)");
    sec.equation(
        "y = β₀ + β₁h + β₂P + β₃C + β₁₂hP + β₁₃hC + β₂₃PC + β₁₁h² + β₂₂P² + β₃₃C²   (h in mm, P in %, C in A)",
        "(Table 4.6)",
    );
    sec.rich(vec![Inline::Text(
        "Fitted by Householder QR on the 27 runs of Table 4.7, raw responses, actual units:".into(),
    )]);
    let mut fits46 = Vec::new();
    let mut truncated = 0;
    for (resp, y, row_name, id) in [
        ("damping force", &d.force, "damping_force_N", "force"),
        ("shear stress", &d.shear, "shear_stress_Pa", "shear"),
    ] {
        let (f, _) = quad_fit(&d.actual, y, &vars_actual)?;
        let r = t46
            .rows
            .iter()
            .position(|r| r[0] == row_name)
            .ok_or_else(|| ch.ctx.missing("thesis.table_4_6_regression", format!("no row {row_name}")))?;
        let mut tab = Table::new(
            format!("Table 4.6, {resp}: published vs reproduced coefficients"),
            &["term", "published", "reproduced", "std error", "t", "p", "VIF (actual units)"],
        );
        for (k, cname) in coef_cols.iter().enumerate() {
            let text = t46.rows[r][t46.col(cname)?].clone();
            let decimals = text.split('.').nth(1).map_or(0, str::len) as i32;
            let unit = 10f64.powi(-decimals);
            let est = f.coefficients[k].estimate;
            let tol = unit / text.parse::<f64>().unwrap_or(1.0).abs();
            let printed: f64 = text.parse().unwrap_or(f64::NAN);
            let rounded = (est / unit).round() * unit;
            let how = if (rounded - printed).abs() < unit * 1e-6 {
                "rounded"
            } else if ((est / unit).trunc() * unit - printed).abs() < unit * 1e-6 {
                "truncated (not rounded)"
            } else {
                "neither rounded nor truncated"
            };
            if how.starts_with("truncated") {
                truncated += 1;
            }
            ch.cell(
                &format!("t4.6.{id}.{cname}"),
                "Table 4.6",
                &format!("{resp} coefficient {cname}"),
                "",
                "actual \
                units",
                &text,
                est,
                tol,
                format!(
                    "OLS of the raw Table 4.7 response on the full quadratic in actual \
                    units; the printed value is the estimate {how}; tolerance one unit of the last printed digit \
                    (printed values may be truncated)"
                ),
                "regression",
            );
            tab.row(vec![
                Cell::text(&f.coefficients[k].name),
                Cell::text(text),
                Cell::sig(est, 7),
                Cell::sig(f.coefficients[k].std_error, 4),
                Cell::sig(f.coefficients[k].t, 3),
                Cell::sig(f.coefficients[k].p, 3),
                Cell::sig(f.coefficients[k].vif, 4),
            ]);
        }
        sec.table(tab);
        sec.rich(vec![Inline::Text(format!(
            "{resp}: R² = {:.4}, adjusted R² = {:.4}, predicted R² = {:.4}, residual sd = {} (mean {}).",
            f.r2,
            f.adj_r2,
            f.pred_r2(),
            fmt_sig(f.std_dev(), 4),
            fmt_sig(f.mean(), 4)
        ))]);
        // Box-Cox on the raw response
        let terms = quad_terms();
        let (x, ranges) = model_matrix(&terms, &d.actual, None, &vars_actual)?;
        let cn: Vec<String> = terms.iter().map(|t| t.name(&vars_actual)).collect();
        let bc = box_cox(y, f.df_resid, |z| Ok(fit(&x, z, &terms, &ranges, &cn, 0.95)?.sse))?;
        let advice = match bc.suggestion() {
            Some(l) => format!(
                "suggested transform λ = {l} ({})",
                if l == 0.0 {
                    "log"
                } else if l == 1.0 {
                    "none"
                } else {
                    "power"
                }
            ),
            None => bc.warning.clone().unwrap_or_default(),
        };
        sec.rich(vec![Inline::Text(format!(
            "Box-Cox for {resp}: λ̂ = {:.2}, 95 % interval {:.2} … {:.2}; {advice}.",
            bc.best, bc.ci95.0, bc.ci95.1
        ))]);
        let mut p = XyPlot::new(format!("Box-Cox plot, {resp}"), "λ", "ln(SSE)");
        p.add("ln SSE(λ)", bc.lambdas.iter().copied().zip(bc.ln_sse.iter().copied()).collect(), Style::Line, 0);
        let lim = bc.ln_sse.iter().copied().fold(f64::INFINITY, f64::min)
            + (1.0 + mrlab_fit::stats::t_quantile(0.95, f.df_resid).powi(2) / f.df_resid as f64).ln();
        p.hlines.push((lim, 1));
        sec.figure(
            &format!("fig-boxcox-{id}"),
            p.render()?,
            format!("Box-Cox plot for the {resp} model: the dashed line is the 95 % limit; λ̂ = {:.2}.", bc.best),
        );
        ch.param(&format!("Box-Cox λ ({resp})"), format!("{:.2} ({:.2}…{:.2})", bc.best, bc.ci95.0, bc.ci95.1));
        fits46.push(f);
    }
    sec.push(Block::Note(vec![Inline::Text(format!(
        "Table 4.6 is reproduced by a plain least-squares fit of the \
        untransformed responses (force R² = {:.3}, shear stress R² = {:.3}), including run 14's misprinted force. The \
        ANOVA tables that follow in the thesis, however, are those of log10-transformed responses (next section): the \
        functions optimised in Tables 4.10-4.11 are not the models whose ANOVA is reported.",
        fits46[0].r2, fits46[1].r2
    ))]));
    ch.findings.push(format!(
        "Table 4.6 is reproduced to every printed digit by least squares of the raw Table 4.7 \
        responses in actual units (force R² = {:.3}, shear stress R² = {:.3}); {truncated} of the 20 printed \
        coefficients are truncated rather than rounded.",
        fits46[0].r2, fits46[1].r2
    ));
    ch.sections.push(sec);
    anova_section(ch, &d)?;
    surfaces(ch, &d, &t46)?;
    Ok(())
}

fn anova_section(ch: &mut Ch4<'_>, d: &Design) -> Result<()> {
    let mut sec = Section::new("anova", "Analysis of variance (Tables 4.8 and 4.9)");
    let t44 = CsvTable::read(&ch.dataset("thesis.table_4_4_doe_ranges")?)?;
    let lo = t44.num("lower")?;
    let hi = t44.num("upper")?;
    let ranges44 = [(lo[0], hi[0]), (lo[1], hi[1]), (lo[2], hi[2])];
    let ranges_data = [(0.25, 1.0), (25.0, 35.0), (0.25, 2.0)];
    sec.rich(vec![Inline::Text(
        "The printed sums of squares (model 2.27 and 11.83 with 9 df) cannot come from the raw \
        responses (their total sums of squares are ~10⁸ Pa² and ~10⁸ N²). mrlab searched the analyses Design-Expert \
        offers: response transform (none, ln, log10, Box-Cox), coding of the factors (on the data range or on the \
        Table 4.4 range), and sum-of-squares type (sequential or partial). The analysis that reproduces Table 4.8 is: \
        log10 response, factors coded on the Table 4.4 ranges (current 0.5-2 A, although the runs go down to 0.25 A), \
        partial (type III) sums of squares."
            .into(),
    )]);
    let vars = names();
    let coded44 = code(&d.actual, &ranges44);
    let coded_data = code(&d.actual, &ranges_data);
    let log_s = Transform::Log10.apply(&d.shear)?;
    let log_f = Transform::Log10.apply(&d.force)?;
    // search table: for shear stress, model F and C's F under the variants
    let mut search = Table::new(
        "Analyses tried for Table 4.8 (shear stress): model F and the F of each main effect",
        &["transform", "coding", "SS type", "model F", "F(A)", "F(B)", "F(C)", "F(AB)", "matches?"],
    );
    let printed48 = printed_anova(ch, "thesis.table_4_8_anova_shear")?;
    let pf = |src: &str| printed48.iter().find(|r| source_name(&r.0) == src).map_or(f64::NAN, |r| r.2);
    for (tname, y) in [("none", d.shear.clone()), ("ln", Transform::Ln.apply(&d.shear)?), ("log10", log_s.clone())] {
        for (cname, rows) in [("data range", &coded_data), ("Table 4.4 range", &coded44)] {
            for st in [SsType::Sequential, SsType::Partial] {
                let (f, x) = quad_fit(rows, &y, &vars)?;
                let a = anova(&f, &x, rows, st)?;
                let g = |s: &str| a.row(s).map_or(f64::NAN, |r| r.f);
                let ok = ["Model", "A", "B", "C", "AB", "AC", "BC"].iter().all(|s| (g(s) / pf(s) - 1.0).abs() < 0.01);
                search.row(vec![
                    Cell::text(tname),
                    Cell::text(cname),
                    Cell::text(format!("{st:?}")),
                    Cell::sig(g("Model"), 5),
                    Cell::sig(g("A"), 5),
                    Cell::sig(g("B"), 5),
                    Cell::sig(g("C"), 5),
                    Cell::sig(g("AB"), 5),
                    Cell::class(if ok { "yes" } else { "no" }, if ok { "good" } else { "muted" }),
                ]);
            }
        }
    }
    search.row(vec![
        Cell::text("printed (Table 4.8)"),
        Cell::text(""),
        Cell::text(""),
        Cell::num(pf("Model")),
        Cell::num(pf("A")),
        Cell::num(pf("B")),
        Cell::num(pf("C")),
        Cell::num(pf("AB")),
        Cell::text(""),
    ]);
    sec.table(search);
    ch.param(
        "ANOVA coding (as the thesis)",
        format!("h {:?}, P {:?}, C {:?} (Table 4.4)", ranges44[0], ranges44[1], ranges44[2]),
    );
    // Table 4.8
    let (fs, xs) = quad_fit(&coded44, &log_s, &vars)?;
    let a48 = anova(&fs, &xs, &coded44, SsType::Partial)?;
    anova_cells(
        ch,
        &mut sec,
        "t4.8",
        "Table 4.8",
        "shear stress",
        &printed48,
        &a48,
        "log10 shear stress, factors coded on Table 4.4 ranges, partial SS",
    );
    // Table 4.9: as printed, then with run 14 solved for
    let printed49 = printed_anova(ch, "thesis.table_4_9_anova_force")?;
    let (ff, xf) = quad_fit(&coded44, &log_f, &vars)?;
    let a49 = anova(&ff, &xf, &coded44, SsType::Partial)?;
    anova_cells(
        ch,
        &mut sec,
        "t4.9",
        "Table 4.9",
        "damping force",
        &printed49,
        &a49,
        "log10 damping force with Table 4.7 as printed (run 14 = 122.45 N), coded on Table 4.4 ranges, partial SS",
    );
    // which run-14 force reproduces the printed F values? 1-D search over 1000..8000 N
    let run14 = d.runs.iter().position(|r| *r == 14.0).unwrap_or(13);
    let mismatch = |v: f64| -> f64 {
        let mut y = d.force.clone();
        y[run14] = v;
        let Ok(ly) = Transform::Log10.apply(&y) else { return f64::INFINITY };
        let Ok((f, x)) = quad_fit(&coded44, &ly, &vars) else { return f64::INFINITY };
        let Ok(a) = anova(&f, &x, &coded44, SsType::Partial) else { return f64::INFINITY };
        printed49
            .iter()
            .filter(|r| !source_name(&r.0).is_empty())
            .map(|r| a.row(source_name(&r.0)).map_or(1e3, |x| (x.f / r.2).ln().powi(2)))
            .sum()
    };
    let mut best = (f64::INFINITY, 0.0);
    for k in 0..=700 {
        let v = 1000.0 + 10.0 * k as f64;
        let m = mismatch(v);
        if m < best.0 {
            best = (m, v);
        }
    }
    // refine by golden section in ±10 N
    let (mut a, mut b) = (best.1 - 10.0, best.1 + 10.0);
    for _ in 0..60 {
        let m1 = a + 0.382 * (b - a);
        let m2 = a + 0.618 * (b - a);
        if mismatch(m1) < mismatch(m2) {
            b = m2;
        } else {
            a = m1;
        }
    }
    let v14 = 0.5 * (a + b);
    let mut yc = d.force.clone();
    yc[run14] = v14;
    let (fc, xc) = quad_fit(&coded44, &Transform::Log10.apply(&yc)?, &vars)?;
    let a49c = anova(&fc, &xc, &coded44, SsType::Partial)?;
    sec.rich(vec![Inline::Text(format!(
        "With Table 4.7 as printed the force model is poor (R² = {:.3}, model F = {:.1} against the printed 1199.4). \
            Run 14's force (122.45 N at 0.25 mm) is a copy of run 9's (1.0 mm); the printed Table 4.9 is reproduced \
            when run 14's force is {:.0} N, the value found by minimising the mismatch of the printed F values (R² \
            then {:.4}, model F {:.1}). Both analyses are shown.",
        ff.r2,
        a49.row("Model").map_or(f64::NAN, |r| r.f),
        v14,
        fc.r2,
        a49c.row("Model").map_or(f64::NAN, |r| r.f)
    ))]);
    anova_cells(
        ch,
        &mut sec,
        "t4.9c",
        "Table 4.9",
        "damping force (run 14 corrected)",
        &printed49,
        &a49c,
        &format!("log10 damping force with run 14 = {v14:.0} N (solved for), coded on Table 4.4 ranges, partial SS"),
    );
    ch.param("Table 4.9: run-14 force that reproduces the printed ANOVA", format!("{v14:.1} N (printed 122.4525 N)"));
    ch.findings.push(format!(
        "Tables 4.8-4.9 are ANOVAs of log10 responses with factors coded on the Table 4.4 range \
        (current 0.5-2 A) and partial sums of squares; Table 4.9 also needs run 14's force = {v14:.0} N, not the \
        printed 122.45 N (a copy of run 9's value)."
    ));
    // fit statistics
    let mut st = Table::new(
        "Fit statistics of the ANOVA models (Design-Expert style)",
        &["model", "std dev", "mean", "CV %", "R²", "adj R²", "pred R²", "adeq precision", "PRESS"],
    );
    for (name, a) in
        [("log10 shear stress", &a48), ("log10 force, as printed", &a49), ("log10 force, run 14 corrected", &a49c)]
    {
        st.row(vec![
            Cell::text(name),
            Cell::sig(a.std_dev, 4),
            Cell::sig(a.mean, 4),
            Cell::sig(a.cv_percent, 3),
            Cell::sig(a.r2, 4),
            Cell::sig(a.adj_r2, 4),
            Cell::sig(a.pred_r2, 4),
            Cell::sig(a.adeq_precision, 4),
            Cell::sig(a.press, 4),
        ]);
    }
    sec.table(st);
    // backward elimination
    let elim = |y: &[f64]| -> Result<Vec<String>> {
        let (terms, removed) = backward_elimination(
            &quad_terms(),
            0.1,
            true,
            |t: &[Term]| {
                let (x, r) = model_matrix(t, &coded44, None, &vars)?;
                let cn: Vec<String> = t.iter().map(|q| q.name(&vars)).collect();
                Ok((fit(&x, y, t, &r, &cn, 0.95)?, x))
            },
            &coded44,
        )?;
        let _ = terms;
        Ok(removed.iter().map(|(t, p)| format!("{} (p = {:.3})", t.name(&vars), p)).collect())
    };
    let rs = elim(&log_s)?;
    let rf = elim(&Transform::Log10.apply(&yc)?)?;
    sec.rich(vec![Inline::Text(format!(
        "Backward elimination (partial p > 0.10 removed, hierarchy kept) drops {} from the shear-stress model and {} \
            from the corrected force model; the thesis keeps all ten terms.",
        if rs.is_empty() { "nothing".into() } else { rs.join(", ") },
        if rf.is_empty() { "nothing".into() } else { rf.join(", ") }
    ))]);
    // diagnostics figures (Figures 4.7-4.9)
    diagnostics(
        ch,
        &mut sec,
        &[("log10 shear stress", &fs), ("log10 force (run 14 corrected)", &fc), ("log10 force (as printed)", &ff)],
        &d.runs,
    )?;
    ch.sections.push(sec);
    Ok(())
}

#[allow(clippy::too_many_arguments)]
fn anova_cells(
    ch: &mut Ch4<'_>,
    sec: &mut Section,
    prefix: &str,
    table: &str,
    resp: &str,
    printed: &[(String, f64, f64)],
    a: &mrlab_doe::anova::AnovaTable,
    how: &str,
) {
    let mut t = Table::new(
        format!("{table} ({resp}): published vs reproduced ({how})"),
        &["source", "SS published", "SS reproduced", "df", "F published", "F reproduced", "p reproduced"],
    );
    for (src, ss, f) in printed {
        let key = source_name(src);
        let Some(r) = a.row(key) else { continue };
        let ss_text = format!("{ss}");
        let decimals = ss_text.split('.').nth(1).map_or(0, str::len) as i32;
        let ss_tol = (0.5 * 10f64.powi(-decimals) / ss.abs()).max(1e-6);
        // the corrected run-14 force is solved for by minimising the mismatch to these very
        // printed values: a match is the thesis agreeing with itself
        let agreement = if prefix == "t4.9c" {
            mrlab_core::results::Agreement::Consistent
        } else {
            mrlab_core::results::Agreement::Reproduced
        };
        ch.cell_as(
            agreement,
            &format!("{prefix}.{}.ss", key.to_lowercase()),
            table,
            &format!("{resp}: SS {src}"),
            "",
            "",
            &ss_text,
            r.ss,
            ss_tol,
            format!("{how}; tolerance half a unit of the printed last digit"),
            "anova",
        );
        ch.cell_as(
            agreement,
            &format!("{prefix}.{}.f", key.to_lowercase()),
            table,
            &format!("{resp}: F {src}"),
            "",
            "",
            &format!("{f}"),
            r.f,
            0.01,
            format!("{how}; tolerance 1 % for the printed precision of the inputs"),
            "anova",
        );
        t.row(vec![
            Cell::text(src),
            Cell::num(*ss),
            Cell::sig(r.ss, 5),
            df_cell(r.df),
            Cell::num(*f),
            Cell::sig(r.f, 6),
            Cell::sig(r.p, 3),
        ]);
    }
    for extra in ["Residual", "Cor Total"] {
        if let Some(r) = a.row(extra) {
            t.row(vec![
                Cell::text(extra),
                Cell::text("–"),
                Cell::sig(r.ss, 5),
                df_cell(r.df),
                Cell::text("–"),
                Cell::text("–"),
                Cell::text("–"),
            ]);
        }
    }
    sec.table(t);
}

fn normal_quantile(p: f64) -> f64 {
    use statrs::distribution::{ContinuousCDF as _, Normal};
    Normal::new(0.0, 1.0).map(|d| d.inverse_cdf(p)).unwrap_or(f64::NAN)
}

fn diagnostics(ch: &mut Ch4<'_>, sec: &mut Section, fits: &[(&str, &Fit)], runs: &[f64]) -> Result<()> {
    let mut npp = XyPlot::new(
        "Figure 4.7: normal probability plot of externally studentized residuals",
        "externally studentized residual",
        "normal quantile",
    );
    let mut run =
        XyPlot::new("Figure 4.8: externally studentized residuals by run", "run", "externally studentized residual");
    let mut rvp = XyPlot::new(
        "Figure 4.9: externally studentized residuals vs predicted",
        "predicted (log10 units)",
        "externally studentized residual",
    );
    for p in [&mut npp, &mut run, &mut rvp] {
        p.clip_outliers = true;
    }
    let mut flagged = Vec::new();
    for (ci, (name, f)) in fits.iter().enumerate() {
        let n = f.n as f64;
        let mut r: Vec<f64> = f.cases.iter().map(|c| c.ext_studentized).collect();
        r.sort_by(f64::total_cmp);
        npp.add(
            *name,
            r.iter().enumerate().map(|(i, v)| (*v, normal_quantile((i as f64 + 0.625) / (n + 0.25)))).collect(),
            Style::Points,
            ci,
        );
        run.add(*name, f.cases.iter().zip(runs).map(|(c, k)| (*k, c.ext_studentized)).collect(), Style::LinePoints, ci);
        rvp.add(*name, f.cases.iter().map(|c| (c.fitted, c.ext_studentized)).collect(), Style::Points, ci);
        // outliers: Bonferroni-corrected t limit (Design-Expert's run-chart limits)
        let lim = f.outlier_limit();
        if ci == 0 {
            run.hlines.push((lim, 6));
            run.hlines.push((-lim, 6));
            rvp.hlines.push((lim, 6));
            rvp.hlines.push((-lim, 6));
        }
        for i in f.outlier_runs() {
            let (c, k) = (&f.cases[i], runs[i]);
            flagged.push(format!(
                "{name}: run {k} (R-student {:.2}, Cook's D {:.2}, leverage {:.2})",
                c.ext_studentized, c.cooks_d, c.leverage
            ));
        }
    }
    sec.figure(
        "fig-4-7",
        npp.render()?,
        "Normal probability plot of the externally studentized residuals (Figure \
        4.7). The axes fit the bulk of the residuals; a point beyond them is drawn at the edge as a triangle labelled \
        with its coordinates.",
    );
    sec.figure(
        "fig-4-8",
        run.render()?,
        "Run chart of externally studentized residuals with Bonferroni limits t(1 − \
        0.05/n, n − p − 1) (Figure 4.8). A point beyond the axis is drawn at its edge as a triangle labelled with its \
        coordinates.",
    );
    sec.figure(
        "fig-4-9",
        rvp.render()?,
        "Externally studentized residuals against predicted values (Figure 4.9). A point beyond the axis is drawn at \
            its edge as a triangle labelled with its coordinates.",
    );
    if flagged.is_empty() {
        sec.para("No run exceeds the Bonferroni limit or Cook's distance 1.");
    } else {
        sec.push(Block::Note(vec![Inline::Text(format!("Flagged runs: {}.", flagged.join("; ")))]));
        for f in &flagged {
            ch.warnings.push(format!("ANOVA diagnostics: {f}"));
        }
    }
    Ok(())
}

fn surfaces(ch: &mut Ch4<'_>, d: &Design, t46: &CsvTable) -> Result<()> {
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
    let mut sec = Section::new("surfaces", "Response surfaces (Figures 4.10-4.13)");
    // stationary P of the shear stress at the centre of the other factors: ∂S/∂P = 0
    let (hc, cc) = (0.625, 1.25);
    let p_star = -(shear[2] + shear[4] * hc + shear[6] * cc) / (2.0 * shear[8]);
    sec.para(format!(
        "The Table 4.6 functions over the Table 4.4 box for every factor pair, the third factor held at \
        the centre of its range; red points are the Table 4.7 runs. The shear-stress function has a positive P² \
        coefficient ({}), so at h = {hc} mm and C = {cc} A it has a minimum in P at {:.1} % inside the box: not \
        physical for a yield stress that grows with particle fraction.",
        shear[8], p_star
    ));
    let grid = |lo: f64, hi: f64| -> Vec<f64> { (0..=60).map(|k| lo + (hi - lo) * k as f64 / 60.0).collect() };
    // (figure id, caption, response coefficients, x factor, y factor, third factor's value, z label)
    type Case<'a> = (&'a str, &'a str, &'a Vec<f64>, usize, usize, f64, &'a str);
    let cases: [Case<'_>; 6] = [
        (
            "fig-4-10",
            "Figure 4.10: damping force vs gap and particle fraction (C = 1.25 A)",
            &force,
            0,
            1,
            1.25,
            "force [N]",
        ),
        ("fig-4-11", "Figure 4.11: damping force vs gap and current (P = 30 %)", &force, 0, 2, 30.0, "force [N]"),
        (
            "fig-force-pc",
            "Damping force vs particle fraction and current (h = 0.625 mm; not in the thesis)",
            &force,
            1,
            2,
            0.625,
            "force [N]",
        ),
        (
            "fig-4-12",
            "Figure 4.12: shear stress vs gap and particle fraction (C = 1.25 A)",
            &shear,
            0,
            1,
            1.25,
            "shear stress [Pa]",
        ),
        (
            "fig-4-13",
            "Figure 4.13: shear stress vs gap and current (P = 30 %)",
            &shear,
            0,
            2,
            30.0,
            "shear stress [Pa]",
        ),
        (
            "fig-shear-pc",
            "Shear stress vs particle fraction and current (h = 0.625 mm; not in the thesis)",
            &shear,
            1,
            2,
            0.625,
            "shear stress [Pa]",
        ),
    ];
    let ranges = [(0.25, 1.0), (25.0, 35.0), (0.5, 2.0)];
    let labels = ["gap h [mm]", "particle fraction P [%]", "current C [A]"];
    for (id, title, c, i, j, fixed, zl) in cases {
        let xs = grid(ranges[i].0, ranges[i].1);
        let ys = grid(ranges[j].0, ranges[j].1);
        let z: Vec<Vec<f64>> = ys
            .iter()
            .map(|&y| {
                xs.iter()
                    .map(|&x| {
                        let mut p = [0.0; 3];
                        p[i] = x;
                        p[j] = y;
                        let k = 3 - i - j;
                        p[k] = fixed;
                        table46(c, &p)
                    })
                    .collect()
            })
            .collect();
        let overlay = d.actual.iter().map(|r| (r[i], r[j])).collect();
        let hm = Heatmap {
            title: title.into(),
            x_label: labels[i].into(),
            y_label: labels[j].into(),
            z_label: zl.into(),
            xs,
            ys,
            z,
            overlay,
            levels: 9,
        };
        sec.figure(id, hm.render()?, title.to_owned());
    }
    ch.sections.push(sec);
    Ok(())
}

/// Degrees of freedom are counts: printed as integers.
/// Degrees of freedom as an integer cell (a fractional df, e.g. from a weighted fit, as a number).
pub(crate) fn df_cell(df: f64) -> Cell {
    if df.is_finite() && df >= 0.0 && (df - df.round()).abs() < 1e-9 {
        Cell::int(df.round() as usize)
    } else {
        Cell::num(df)
    }
}
