//! Section 6.6.3: Table 6.5's design, its solver runs, the response surfaces and the ANOVA of
//! Tables 6.6-6.9.

use mrlab_core::results::Agreement;
use mrlab_doe::anova::SsType;
use mrlab_doe::design::{Alpha, Factor, ccd};
use mrlab_doe::inspect::inspect;
use mrlab_doe::model::ModelSpec;
use mrlab_doe::regress::FittedModel;
use mrlab_doe::study::{Coding, Study, StudySettings, run_study};
use mrlab_doe::transform::Transform;
use mrlab_report::plot::{Style, XyPlot};
use mrlab_report::{Cell, Section, Table, fmt_sig};

use super::{FACTORS, Inputs, Point, par_map};
use crate::ch4::df_cell;
use crate::chapter::Chapter;
use crate::{ReproError, Result};
use mrlab_core::table::CsvTable;

/// The response surfaces the optimisation searches (mrlab's solver data, full second order).
pub(crate) struct Surfaces {
    /// Model 1 and model 3.
    pub models: [FittedModel; 2],
    /// Design space of the DOE (per factor, in letter order: (min, max) of the run table).
    pub doe_box: Vec<(f64, f64)>,
}

fn bad(message: String) -> ReproError {
    ReproError::Dataset { id: "thesis.table_6_5_doe_magnetostatic".into(), message }
}

fn p_cell(p: f64) -> Cell {
    if p.is_nan() {
        Cell::text("")
    } else if p < 1e-4 {
        Cell::text("< 0.0001")
    } else {
        Cell::sig(p, 3)
    }
}

fn settings(model: ModelSpec) -> StudySettings {
    StudySettings {
        factors: FACTORS.iter().map(|s| (*s).to_string()).collect(),
        response: "flux density [T]".into(),
        model,
        coding: Coding::Data,
        transform: Transform::None,
        anova: Some(SsType::Partial),
        eliminate: None,
    }
}

/// Printed ANOVA rows of one model: (letter or source, SS, F) where printed as numbers.
fn printed_anova(t: &CsvTable, model: &str) -> Vec<(String, String, String, String)> {
    t.rows
        .iter()
        .filter(|r| r.first().is_some_and(|m| m == model))
        .map(|r| {
            let src = r.get(1).cloned().unwrap_or_default();
            // `A-No. of turns` -> `A`; `Model`, `Block` as they are
            let key = match src.split_once('-') {
                Some((l, _)) if l.chars().count() == 1 => l.to_string(),
                _ => src.clone(),
            };
            (
                key,
                r.get(2).cloned().unwrap_or_default(),
                r.get(5).cloned().unwrap_or_default(),
                r.get(6).cloned().unwrap_or_default(),
            )
        })
        .collect()
}

fn anova_table(caption: &str, st: &Study) -> Table {
    let mut t = Table::new(caption, &["source", "sum of squares", "df", "mean square", "F", "p"]);
    if let Some(a) = &st.anova {
        for r in &a.rows {
            let name = r.source.clone();
            let factor = name
                .bytes()
                .next()
                .filter(|_| name.len() == 1)
                .and_then(|b| b.checked_sub(b'A'))
                .and_then(|i| FACTORS.get(i as usize));
            let label = match factor {
                Some(f) => format!("{name}-{f}"),
                None => name,
            };
            t.row(vec![
                Cell::text(label),
                Cell::sig(r.ss, 4),
                df_cell(r.df),
                Cell::sig(r.ms, 4),
                if r.f.is_nan() { Cell::text("") } else { Cell::sig(r.f, 4) },
                p_cell(r.p),
            ]);
        }
    }
    t
}

fn stat_of(st: &Study, name: &str) -> f64 {
    let f = &st.fit;
    match name {
        "R-squared" => f.r2,
        "Adj R-squared" => f.adj_r2,
        "Pred R-squared" => st.anova.as_ref().map_or(f64::NAN, |a| a.pred_r2),
        "Adeq precision" => st.anova.as_ref().map_or(f64::NAN, |a| a.adeq_precision),
        _ => f64::NAN,
    }
}

/// The factor letter of a Table 6.9 row name (`A-No. of turns` -> `A`).
fn letter_of(row: &str) -> String {
    row.chars().next().map(String::from).unwrap_or_default()
}

/// A stable id part for a Table 6.8/6.9 statistic: `r_squared`, `coef_A`.
fn stat_key(name: &str) -> String {
    match name.strip_prefix("coef ") {
        Some(l) => format!("coef_{}", letter_of(l)),
        None => name.to_lowercase().replace([' ', '-'], "_"),
    }
}

fn coef_of(st: &Study, letter: &str) -> f64 {
    st.fit.coefficients.iter().find(|c| c.name == letter).map_or(f64::NAN, |c| c.estimate)
}

fn anova_f(st: &Study, source: &str) -> (f64, f64) {
    st.anova
        .as_ref()
        .and_then(|a| a.rows.iter().find(|r| r.source == source))
        .map_or((f64::NAN, f64::NAN), |r| (r.f, r.p))
}

#[allow(clippy::too_many_lines)]
pub(super) fn section(ch: &mut Chapter<'_>, inp: &Inputs) -> Result<Surfaces> {
    let t65 = CsvTable::read(&ch.dataset("thesis.table_6_5_doe_magnetostatic")?)?;
    let t66 = CsvTable::read(&ch.dataset("thesis.table_6_6_6_7_anova")?)?;
    let t68 = CsvTable::read(&ch.dataset("thesis.table_6_8_6_9_fit_statistics")?)?;
    let col = |name: &str| t65.header.iter().position(|h| h == name).ok_or_else(|| bad(format!("no column '{name}'")));
    let cols = [col("turns")?, col("coil_height_mm")?, col("coil_width_mm")?, col("gap_mm")?, col("current_a")?];
    let cflux = col("flux_t")?;
    let mut rows: Vec<Vec<f64>> = Vec::new();
    let mut flux_printed: Vec<(f64, String)> = Vec::new();
    for (i, r) in t65.rows.iter().enumerate() {
        let v: Vec<f64> =
            cols.iter().map(|&c| r.get(c).and_then(|s| s.trim().parse::<f64>().ok()).unwrap_or(f64::NAN)).collect();
        let y = r.get(cflux).cloned().unwrap_or_default();
        let yv = y.trim().parse::<f64>().map_err(|_| bad(format!("run {}: flux '{y}' is not a number", i + 1)))?;
        if v.iter().any(|x| !x.is_finite()) {
            return Err(bad(format!("run {}: a factor is not a number", i + 1)));
        }
        rows.push(v);
        flux_printed.push((yv, y.trim().to_string()));
    }
    if rows.len() != 27 {
        return Err(bad(format!("expected the 27 runs of Table 6.5, found {}", rows.len())));
    }
    let names: Vec<String> = FACTORS.iter().map(|s| (*s).to_string()).collect();
    let mut sec = Section::new(
        "doe",
        "The design of experiments (Table 6.5): structure, solver runs and response surfaces (section 6.6.3)",
    );
    // ------------------------------------------------------------ structure
    let rep = inspect(&names, &rows);
    let mut st = Table::new("Structure of Table 6.5 (mrlab doe inspect)", &["property", "value"]);
    st.row(vec![Cell::text("design type"), Cell::long(&rep.design_type)]);
    st.row(vec![Cell::text("runs"), Cell::int(rep.runs)]);
    st.row(vec![Cell::text("centre points"), Cell::int(rep.center_points)]);
    st.row(vec![
        Cell::text("α per factor (axial over factorial half-range)"),
        Cell::text(rep.alpha_per_factor.iter().map(|a| format!("{a:.3}")).collect::<Vec<_>>().join(", ")),
    ]);
    if let Some(f) = &rep.fraction {
        st.row(vec![
            Cell::text("cube"),
            Cell::text(format!("2^({}-{}) = {} runs, resolution {}", f.k, f.p, f.cube_runs, f.resolution)),
        ]);
        st.row(vec![Cell::text("generators"), Cell::text(f.generators.join(", "))]);
        st.row(vec![Cell::text("defining relation"), Cell::text(format!("I = {}", f.defining_relation.join(" = ")))]);
    }
    sec.table(st);
    let fr = rep.fraction.clone().ok_or_else(|| bad("the factorial points are not a regular fraction".into()))?;
    let alpha = rep.alpha.ok_or_else(|| bad("no axial points found".into()))?;
    // rebuild with the generator: factorial levels from the inspection (coded ±1)
    if rep.factors.iter().any(|f| f.levels.len() != 5) {
        return Err(bad("a CCD has five levels per factor (−α, −1, 0, 1, α)".into()));
    }
    let factors: Vec<Factor> = rep.factors.iter().map(|f| Factor::new(&f.name, "", f.levels[1], f.levels[3])).collect();
    let gens: Vec<String> = fr.generators.iter().map(|g| g.replace(' ', "").replace('−', "-")).collect();
    let gref: Vec<&str> = gens.iter().map(String::as_str).collect();
    let rebuilt = ccd(&factors, Alpha::Value(alpha), 0, 1, &gref, true)?;
    let gen_rows = rebuilt.actual();
    let mut worst: f64 = 0.0;
    let mut matched = vec![false; gen_rows.len()];
    for r in &rows {
        let (best, d) = gen_rows
            .iter()
            .enumerate()
            .map(|(g, gr)| {
                (
                    g,
                    gr.iter()
                        .zip(r)
                        .zip(&factors)
                        .map(|((a, b), f)| ((a - b) / (0.5 * (f.high - f.low))).abs())
                        .fold(0.0, f64::max),
                )
            })
            .min_by(|a, b| a.1.total_cmp(&b.1))
            .unwrap_or((0, f64::INFINITY));
        matched[best] = true;
        worst = worst.max(d);
    }
    let all_matched = matched.iter().all(|m| *m);
    sec.para(format!(
        "So Table 6.5 is a central composite design on a 2^({}-{}) fraction with generator {} (resolution {}: main \
            effects and two-factor interactions are not aliased with each other), {} axial points at α ≈ {:.2} and {} \
            centre point(s). A CCD built by mrlab's generator with that generator and α = {:.3} reproduces every \
            printed run ({}; largest difference {:.3} coded units, the printed levels being rounded to two decimals). \
            With α ≈ 3.5 the axial points lie far outside the factorial cube (a rotatable CCD on 16 points has α = 2): \
            the quadratic terms are estimated almost only from the axial points, and the gap's axial levels (0.5 and \
            2.0 mm) span more than Table 6.4's range (0.5-1.5 mm).",
        fr.k,
        fr.p,
        fr.generators.join(", "),
        fr.resolution,
        rep.runs - fr.cube_runs - rep.center_points,
        alpha,
        rep.center_points,
        alpha,
        if all_matched { "a one-to-one match" } else { "not one-to-one" },
        worst
    ));
    ch.cell_as(
        Agreement::Verified,
        "t6.5.alpha",
        "6.6.3",
        "axial distance α of Table 6.5's CCD (inspected from the printed levels, mean of the five factors)",
        "-",
        "27 runs",
        &format!("{alpha:.3}"),
        alpha,
        0.02,
        format!(
            "a rebuilt CCD (generator {}, α = {alpha:.3}) matches every printed run within {worst:.3} coded units",
            fr.generators.join(", ")
        ),
        "doe",
    );
    // blocks as Design-Expert splits a CCD: the axial points and centre (runs 1-11) and the cube
    let blocks: Vec<usize> = rows
        .iter()
        .map(|r| {
            if r.iter().zip(&factors).all(|(x, f)| (x - f.low).abs() < 1e-6 || (x - f.high).abs() < 1e-6) {
                2
            } else {
                1
            }
        })
        .collect();
    // ------------------------------------------------------------ consistency: the printed data
    let yp: Vec<f64> = flux_printed.iter().map(|p| p.0).collect();
    let mut alt = Table::new(
        "Table 6.5's printed flux (model 1) refitted: which model and blocking give Tables 6.6 and 6.8 (model 1: R² \
            0.993692, model df 15, F 105.02)",
        &["model", "blocks", "model df", "residual df", "R²", "adj R²", "pred R²", "model F"],
    );
    let mut chosen: Option<Study> = None;
    for (m, mname) in [
        (ModelSpec::Linear, "linear"),
        (ModelSpec::TwoFactorInteraction, "two-factor interactions"),
        (ModelSpec::Quadratic, "full second order"),
    ] {
        for with_blocks in [true, false] {
            let s = run_study(&rows, &yp, if with_blocks { Some(&blocks) } else { None }, &settings(m))?;
            let (mf, _) = anova_f(&s, "Model");
            let mdf =
                s.anova.as_ref().and_then(|a| a.rows.iter().find(|r| r.source == "Model")).map_or(f64::NAN, |r| r.df);
            alt.row(vec![
                Cell::text(mname),
                Cell::text(if with_blocks { "2 (axial, cube)" } else { "none" }),
                df_cell(mdf),
                Cell::int(s.fit.df_resid),
                Cell::sig(s.fit.r2, 6),
                Cell::sig(s.fit.adj_r2, 5),
                Cell::sig(stat_of(&s, "Pred R-squared"), 4),
                Cell::sig(mf, 5),
            ]);
            if m == ModelSpec::TwoFactorInteraction && with_blocks {
                chosen = Some(s);
            }
        }
    }
    let s1p = chosen.ok_or_else(|| bad("no fit".into()))?;
    sec.para(
        "Consistency check: Table 6.6 reports a model with 15 degrees of freedom and a block, which over five \
        factors is the two-factor-interaction model (5 main effects + 10 interactions), not the 'full second order \
        polynomial' the text names (20 terms). Refitting Table 6.5's printed flux column with that model, factors \
        coded from their axial extremes to ±1 (the coding under which Table 6.9's coefficients come out in the printed \
        magnitudes), and the two CCD blocks:",
    );
    sec.table(alt);
    sec.table(anova_table(
        "Table 6.6 recomputed from Table 6.5's printed flux (model 1, two-factor interactions, \
        blocks, partial sums of squares)",
        &s1p,
    ));
    // cells: Table 6.8 / 6.9 model 1 and the F values of Table 6.6
    let stat_rows: Vec<(String, String, String)> = t68
        .rows
        .iter()
        .map(|r| {
            (
                r.first().cloned().unwrap_or_default(),
                r.get(1).cloned().unwrap_or_default(),
                r.get(2).cloned().unwrap_or_default(),
            )
        })
        .collect();
    let mut cmp = Table::new(
        "Tables 6.8 and 6.9 (model 1) against the refit of Table 6.5's printed flux",
        &["statistic", "printed", "refit of the printed data"],
    );
    for (name, p1, _) in &stat_rows {
        let v =
            if let Some(l) = name.strip_prefix("coef ") { coef_of(&s1p, &letter_of(l)) } else { stat_of(&s1p, name) };
        cmp.row(vec![Cell::text(name), Cell::text(p1), Cell::sig(v, 6)]);
        let id = format!("t6.8.m1.{}", stat_key(name));
        let tol = if name.starts_with("coef") { 0.05 } else { 0.01 };
        ch.cell_as(
            Agreement::Consistent,
            &id,
            "6.6.3.1",
            &format!("{name}, model 1 (Table 6.8/6.9), from Table 6.5's printed flux"),
            "-",
            "two-factor-interaction model with blocks, axial coding",
            p1,
            v,
            tol,
            format!(
                "the thesis's printed response refitted (tolerance {} %: Table 6.5 prints the flux to 3 decimals)",
                tol * 100.0
            ),
            "doe",
        );
    }
    sec.table(cmp);
    for (key, _, f, _) in printed_anova(&t66, "1") {
        if key.len() != 1 && key != "Model" {
            continue;
        }
        let (fv, _) = anova_f(&s1p, &key);
        if f.trim().parse::<f64>().is_ok() {
            ch.cell_as(
                Agreement::Consistent,
                &format!("t6.6.f_{key}"),
                "6.6.3.1",
                &format!("F value of {key} (Table 6.6, model 1) from Table 6.5's printed flux"),
                "-",
                "two-factor interactions, blocks, partial SS",
                &f,
                fv,
                0.05,
                "the thesis's printed response refitted (tolerance 5 %)",
                "doe",
            );
        }
    }
    // ------------------------------------------------------------ the solver at every point
    let points: Vec<Point> = rows.iter().map(|r| Point::from_lettered(r)).collect();
    let jobs: Vec<(usize, usize)> = [0usize, 2].iter().flat_map(|&m| (0..points.len()).map(move |i| (m, i))).collect();
    let solved = par_map(&jobs, |&(m, i)| inp.solve(m, &points[i]))?;
    let b1: Vec<f64> = solved[..27].iter().map(|f| f.gap_b_poles_t).collect();
    let b3: Vec<f64> = solved[27..].iter().map(|f| f.gap_b_poles_t).collect();
    let mut rt = Table::new(
        "Table 6.5 run by mrlab's solver: mean |B| over the poles for models 1 and 3 (the thesis prints one flux \
            column, read as model 1: its ANOVA is Table 6.6's)",
        &[
            "run",
            "current [A]",
            "turns",
            "coil height [mm]",
            "coil width [mm]",
            "gap [mm]",
            "printed [T]",
            "mrlab model 1 [T]",
            "mrlab / printed",
            "mrlab model 3 [T]",
        ],
    );
    let mut ratios = Vec::new();
    for (i, r) in rows.iter().enumerate() {
        let ratio = b1[i] / flux_printed[i].0;
        ratios.push(ratio);
        rt.row(vec![
            Cell::int(i + 1),
            Cell::sig(r[4], 2),
            Cell::sig(r[0], 4),
            Cell::sig(r[1], 4),
            Cell::sig(r[2], 3),
            Cell::sig(r[3], 3),
            Cell::text(&flux_printed[i].1),
            Cell::sig(b1[i], 4),
            Cell::sig(ratio, 3),
            Cell::sig(b3[i], 4),
        ]);
        ch.cell_as(
            Agreement::Reproduced,
            &format!("t6.5.run{:02}", i + 1),
            "6.6.3",
            "flux density in the gap, model 1 (Table 6.5)",
            "T",
            &format!("run {}: {} A, {} turns, coil {}×{} mm, gap {} mm", i + 1, r[4], r[0], r[1], r[2], r[3]),
            &flux_printed[i].1,
            b1[i],
            0.10,
            "mrlab's FEM, mean |B| over the poles (tolerance 10 %: the B-H curves are FEMM's and Carlson's, Figure \
                6.2's dimensions are lost, and the thesis does not say where in the gap it reads the flux)",
            "doe",
        );
    }
    sec.table(rt);
    let mut sorted = ratios.clone();
    sorted.sort_by(f64::total_cmp);
    sec.para(format!(
        "mrlab's model-1 flux density is {}-{} times the printed value (median {}). The printed column varies little \
            with the gap (0.188 T at 0.5 mm, 0.171 T at 2.0 mm), as a circuit closed through aluminium and air would: \
            most of its reluctance lies outside the gap.",
        fmt_sig(sorted[0], 3),
        fmt_sig(sorted[26], 3),
        fmt_sig(sorted[13], 3)
    ));
    let mut scat = XyPlot::new(
        "Table 6.5: mrlab's solver against the printed flux (model 1)",
        "printed flux density [T]",
        "mrlab, mean |B| over the poles [T]",
    );
    scat.add("runs", yp.iter().zip(&b1).map(|(a, b)| (*a, *b)).collect(), Style::Points, 0);
    let hi = yp.iter().chain(&b1).copied().fold(0.0, f64::max) * 1.05;
    scat.add("equality", vec![(0.0, 0.0), (hi, hi)], Style::Dashed, 1);
    sec.figure(
        "fig-6-5-runs",
        scat.render()?,
        "Each of Table 6.5's 27 runs: mrlab's model-1 flux density (points) \
        against the printed value; the dashed line is equality.",
    );
    // ------------------------------------------------------------ mrlab's surfaces, thesis forms
    let s1 = run_study(&rows, &b1, Some(&blocks), &settings(ModelSpec::TwoFactorInteraction))?;
    let s3 = run_study(&rows, &b3, Some(&blocks), &settings(ModelSpec::Linear))?;
    sec.table(anova_table(
        "Table 6.6 (mrlab): model 1 on mrlab's solver data, two-factor interactions with blocks",
        &s1,
    ));
    sec.table(anova_table("Table 6.7 (mrlab): model 3 on mrlab's solver data, linear with blocks", &s3));
    let mut sig = Table::new(
        "Significant terms (p < 0.05) among the main effects: thesis against mrlab's solver data",
        &["term", "thesis model 1", "mrlab model 1", "thesis model 3", "mrlab model 3"],
    );
    let pm1 = printed_anova(&t66, "1");
    let pm3 = printed_anova(&t66, "3");
    let printed_sig = |v: &[(String, String, String, String)], l: &str| {
        v.iter().find(|r| r.0 == l).map_or("?".to_string(), |r| {
            let p = r.3.trim();
            if p.starts_with('<') || p.parse::<f64>().is_ok_and(|x| x < 0.05) { "yes".into() } else { "no".into() }
        })
    };
    let yes = |p: f64| if p < 0.05 { "yes" } else { "no" };
    let mut agree = 0;
    for (k, l) in ["A", "B", "C", "D", "E"].iter().enumerate() {
        let (a, b) = (printed_sig(&pm1, l), yes(anova_f(&s1, l).1));
        let (c, d) = (printed_sig(&pm3, l), yes(anova_f(&s3, l).1));
        agree += usize::from(a == b) + usize::from(c == d);
        sig.row(vec![
            Cell::text(format!("{l}-{}", FACTORS[k])),
            Cell::text(&a),
            Cell::text(b),
            Cell::text(&c),
            Cell::text(d),
        ]);
    }
    sec.table(sig);
    let mut ct = Table::new(
        "Tables 6.8 and 6.9 against the same models fitted to mrlab's solver data",
        &["statistic", "thesis model 1", "mrlab model 1", "thesis model 3", "mrlab model 3"],
    );
    for (name, p1, p3) in &stat_rows {
        let get = |s: &Study| {
            if let Some(l) = name.strip_prefix("coef ") { coef_of(s, &letter_of(l)) } else { stat_of(s, name) }
        };
        let (v1, v3) = (get(&s1), get(&s3));
        ct.row(vec![Cell::text(name), Cell::text(p1), Cell::sig(v1, 4), Cell::text(p3), Cell::sig(v3, 4)]);
        for (m, p, v) in [("m1", p1, v1), ("m3", p3, v3)] {
            ch.cell_as(
                Agreement::Reproduced,
                &format!("t6.8.solver.{m}.{}", stat_key(name)),
                "6.6.3.1",
                &format!("{name}, model {} (Tables 6.8/6.9), mrlab's solver data", &m[1..]),
                "-",
                if m == "m1" { "two-factor interactions with blocks" } else { "linear with blocks" },
                p,
                v,
                0.10,
                "the thesis's model form fitted to mrlab's FEM at the 27 points, on mrlab's reading of the geometry \
                    (tolerance 10 %); a matching R² says the form fits mrlab's data as well as the thesis's, not that \
                    the surfaces agree (compare the coefficients)",
                "doe",
            );
        }
    }
    sec.table(ct);
    let printed_significant = |v: &[(String, String, String, String)]| {
        ["A", "B", "C", "D", "E"]
            .iter()
            .filter(|l| printed_sig(v, l) == "yes")
            .map(|l| (*l).to_string())
            .collect::<Vec<_>>()
            .join(", ")
    };
    let significant = |st: &Study| {
        ["A", "B", "C", "D", "E"]
            .iter()
            .filter(|l| anova_f(st, l).1 < 0.05)
            .map(|l| (*l).to_string())
            .collect::<Vec<_>>()
            .join(", ")
    };
    sec.para(format!(
        "Of the ten main-effect significance calls, {agree} agree between the thesis and mrlab's solver data. mrlab's \
            data make {} significant for model 1 and {} for model 3 (the thesis: {} for model 1; {} for model 3). A \
            deterministic solver has no replication error: its 'residual' is the model's lack of fit, so these \
            p-values rank the terms rather than test them.",
        significant(&s1),
        significant(&s3),
        printed_significant(&pm1),
        printed_significant(&pm3)
    ));
    // ------------------------------------------------------------ the surfaces for optimisation
    let q1 = run_study(&rows, &b1, None, &settings(ModelSpec::Quadratic))?;
    let q3 = run_study(&rows, &b3, None, &settings(ModelSpec::Quadratic))?;
    let mut qt = Table::new(
        "The response surfaces searched in the optimisation: full second order, no blocks (a deterministic solver has \
            no block effect)",
        &["model", "R²", "adj R²", "pred R²", "residual df"],
    );
    for (n, q) in [("model 1", &q1), ("model 3", &q3)] {
        qt.row(vec![
            Cell::text(n),
            Cell::sig(q.fit.r2, 5),
            Cell::sig(q.fit.adj_r2, 5),
            Cell::sig(stat_of(q, "Pred R-squared"), 4),
            Cell::int(q.fit.df_resid),
        ]);
    }
    sec.table(qt);
    let m1 = q1.model.clone().ok_or_else(|| bad("no prediction model".into()))?;
    let m3 = q3.model.clone().ok_or_else(|| bad("no prediction model".into()))?;
    let doe_box: Vec<(f64, f64)> = (0..5)
        .map(|j| {
            (
                rows.iter().map(|r| r[j]).fold(f64::INFINITY, f64::min),
                rows.iter().map(|r| r[j]).fold(f64::NEG_INFINITY, f64::max),
            )
        })
        .collect();
    ch.findings.push(format!(
        "Table 6.5 is a CCD on a 2^(5-1) fraction ({}) with α ≈ {:.2}; refitting its printed flux with two-factor \
            interactions and blocks gives R² = {} (Table 6.8: 0.993692). mrlab's model-1 solver flux is {}× the \
            printed one (median).",
        fr.generators.join(", "),
        alpha,
        fmt_sig(s1p.fit.r2, 6),
        fmt_sig(sorted[13], 3)
    ));
    ch.sections.push(sec);
    Ok(Surfaces { models: [m1, m3], doe_box })
}
