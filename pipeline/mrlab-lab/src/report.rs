//! The lab run's notebook-style page.

use std::collections::BTreeMap;

use mrlab_core::results::DatasetRef;
use mrlab_report::plot::{Style, XyPlot};
use mrlab_report::{Block, Cell, Inline, Page, Section, Table, fmt_sig};

use crate::results::{Estimate, LabResults, ModelResult};
use crate::{LabSettings, Result};

fn interval(e: &Estimate) -> String {
    match (e.lo, e.hi) {
        (Some(a), Some(b)) => format!("{} … {}", fmt_sig(a, 4), fmt_sig(b, 4)),
        _ => "–".into(),
    }
}

fn est_text(e: &Estimate) -> String {
    let u = if e.unit.is_empty() || e.unit == "1" { String::new() } else { format!(" {}", e.unit) };
    match (e.lo, e.hi) {
        (Some(a), Some(b)) => format!("{} = {}{u} [{}, {}]", e.name, fmt_sig(e.value, 4), fmt_sig(a, 3), fmt_sig(b, 3)),
        _ => format!("{} = {}{u} (no interval)", e.name, fmt_sig(e.value, 4)),
    }
}

fn opt_cell(v: Option<f64>, digits: usize) -> Cell {
    v.map_or_else(|| Cell::text(""), |v| Cell::sig(v, digits))
}

/// `A (0.71) > B (0.29)`, models with an Akaike weight below 0.005 folded into "others".
fn ranking(fits: &[ModelResult]) -> String {
    let shown: Vec<String> = fits
        .iter()
        .filter(|f| f.weight.is_none_or(|w| w >= 0.005))
        .map(|f| format!("{}{}", f.model, f.weight.map_or(String::new(), |w| format!(" ({w:.2})"))))
        .collect();
    let rest = fits.len() - shown.len();
    if rest == 0 {
        shown.join(" > ")
    } else {
        format!("{}; {rest} other{} < 0.01", shown.join(" > "), if rest == 1 { "" } else { "s" })
    }
}

fn short(sha: &str) -> String {
    sha.chars().take(12).collect()
}

/// The first section: what was found and the headline results, before the detail.
fn summary(r: &LabResults) -> Section {
    let mut s = Section::new("summary", "Summary");
    let analysed = r.tests.iter().filter(|t| !t.analysis.starts_with("not analysed")).count();
    let mut items = vec![vec![Inline::Text(format!(
        "{} files read, {} tests ({} analysed): {} flow curves, {} current sweeps, {} rig tests. {} files skipped{}.",
        r.files.len(),
        r.tests.len(),
        analysed,
        r.flow_curves.len(),
        r.current_sweeps.len(),
        r.rig_tests.len(),
        r.skipped.len(),
        if r.skipped.is_empty() {
            String::new()
        } else {
            format!(" ({})", r.skipped.iter().map(|k| k.path.as_str()).collect::<Vec<_>>().join(", "))
        }
    ))]];
    items.push(vec![Inline::Text(format!(
        "Work units computed: {}; reused from the cache: {}.",
        r.reuse.computed, r.reuse.reused
    ))]);
    if !r.flow_curves.is_empty() {
        let mut wins: BTreeMap<&str, usize> = BTreeMap::new();
        for c in &r.flow_curves {
            if let Some(b) = c.fits.first() {
                *wins.entry(b.model.as_str()).or_default() += 1;
            }
        }
        items.push(vec![Inline::Text(format!(
            "Flow curves, best model by AICc: {}.",
            wins.iter().map(|(m, n)| format!("{m} on {n}")).collect::<Vec<_>>().join(", ")
        ))]);
    }
    for g in &r.damper_global {
        items.push(vec![Inline::Text(format!(
            "Global {} damper model over {} tests: median NRMSE {}{}; saved as {}.",
            g.model,
            g.training.len(),
            g.fit.nrmse.map_or("–".into(), |v| fmt_sig(v, 3)),
            if g.cross_validation.is_empty() {
                String::new()
            } else {
                format!(
                    ", held-out groups {}",
                    fmt_sig(mrlab_damper::metrics::median(g.cross_validation.iter().map(|c| c.1)), 3)
                )
            },
            g.model_file
        ))]);
    }
    if let Some(c) = &r.comparison {
        let beyond = c.params.iter().filter(|p| p.verdict == "changed beyond its uncertainty").count();
        items.push(vec![Inline::Text(format!(
            "Against the baseline {}: {} tests added, {} removed, {} of {} parameters changed beyond their \
                uncertainty, {} rankings changed.",
            c.baseline,
            c.added.len(),
            c.removed.len(),
            beyond,
            c.params.len(),
            c.rankings.len()
        ))]);
    }
    if !r.warnings.is_empty() || !r.fit_warnings.is_empty() {
        let tests: std::collections::BTreeSet<&str> = r.fit_warnings.iter().map(|w| w.test.as_str()).collect();
        items.push(vec![Inline::Text(format!(
            "{} warnings: {} from reading and analysing the files, {} from the fits (on {} tests or models); all \
                listed at the end, the fits' grouped by test.",
            r.warnings.len() + r.fit_warnings.len(),
            r.warnings.len(),
            r.fit_warnings.len(),
            tests.len()
        ))]);
    }
    s.push(Block::List(items));
    s
}

pub(crate) fn page(r: &LabResults, s: &LabSettings) -> Result<Page> {
    let mut sections = Vec::new();
    // --- what was found
    let mut found = Section::new("found", "Files and tests");
    let n_tests = r.tests.len();
    let analysed = r.tests.iter().filter(|t| !t.analysis.starts_with("not analysed")).count();
    found.para(format!(
        "{} files read ({} tests, {} of them analysed), {} skipped, {} ignored as documentation or sidecars. Work \
            units computed in this run: {}; reused from the cache (same source sha256 and settings {}): {}{}.",
        r.files.len(),
        n_tests,
        analysed,
        r.skipped.len(),
        r.ignored.len(),
        r.reuse.computed,
        r.settings_fingerprint,
        r.reuse.reused,
        if r.reuse.reused_by_stage.is_empty() {
            String::new()
        } else {
            format!(
                " ({})",
                r.reuse.reused_by_stage.iter().map(|(k, v)| format!("{v} {k}")).collect::<Vec<_>>().join(", ")
            )
        }
    ));
    let mut ft = Table::new(
        "Files read (sources relative to the input folder)",
        &["file", "format", "tests", "sha256 (first 12)", "parser warnings"],
    );
    for f in &r.files {
        ft.row(vec![
            Cell::text(&f.path),
            Cell::text(&f.format),
            Cell::int(f.tests),
            Cell::text(short(&f.sha256)),
            Cell::text(f.warnings.join("; ")),
        ]);
    }
    found.table(ft);
    let mut kinds: BTreeMap<&str, (usize, usize)> = BTreeMap::new();
    for t in &r.tests {
        let e = kinds.entry(t.kind.as_str()).or_default();
        e.0 += 1;
        if !t.analysis.starts_with("not analysed") {
            e.1 += 1;
        }
    }
    let mut kt = Table::new("Tests by kind", &["kind", "tests", "analysed"]);
    for (k, (n, a)) in &kinds {
        kt.row(vec![Cell::text(k.replace('_', " ")), Cell::int(*n), Cell::int(*a)]);
    }
    found.table(kt);
    let mut tt = Table::new(
        "Every test, its conditions and what was run on it",
        &["test", "kind", "rows", "conditions", "analysis"],
    );
    for t in &r.tests {
        tt.row(vec![
            Cell::text(&t.id),
            Cell::text(t.kind.replace('_', " ")),
            Cell::int(t.rows),
            Cell::text(&t.conditions),
            Cell::text(&t.analysis),
        ]);
    }
    found.table(tt);
    if !r.skipped.is_empty() {
        let mut st =
            Table::new("Files that could not be read (skipped; `--strict` makes this an error)", &["file", "reason"]);
        for k in &r.skipped {
            st.row(vec![Cell::text(&k.path), Cell::class(&k.reason, "bad")]);
        }
        found.table(st);
    }
    if !r.ignored.is_empty() {
        found.para(format!("Not treated as data: {}.", r.ignored.join(", ")));
    }
    sections.push(summary(r));

    // --- flow curves
    if !r.flow_curves.is_empty() {
        let mut fc = Section::new("flow-curves", "Flow curves");
        fc.para(
            "Each curve (points with positive stress) is fitted with the Bingham, Herschel-Bulkley, Casson and \
            bi-viscous models by bounded Levenberg-Marquardt on relative residuals; models are ranked by AICc with \
            Akaike weights in brackets. Intervals are 95 % from the Jacobian.",
        );
        let mut t = Table::new(
            "Flow curves: best model by AICc and its yield stress (the full ranking of every curve is in results.json)",
            &[
                "test",
                "field",
                "T [°C]",
                "points",
                "best model (Akaike weight)",
                "τ_y [Pa]",
                "95 % interval",
                "RMSE [Pa]",
                "runner-up (weight)",
            ],
        );
        for c in &r.flow_curves {
            let b = c.fits.first();
            let ty = b.and_then(|b| b.params.iter().find(|p| p.name.starts_with("tau_y")));
            let named =
                |f: &ModelResult| format!("{}{}", f.model, f.weight.map_or(String::new(), |w| format!(" ({w:.2})")));
            t.row(vec![
                Cell::text(&c.test),
                opt_cell(c.field, 4),
                opt_cell(c.temperature_k.map(|k| k - 273.15), 4),
                Cell::int(c.points),
                Cell::text(b.map_or("–".to_owned(), named)),
                opt_cell(ty.map(|p| p.value), 4),
                Cell::text(ty.map_or("–".into(), interval)),
                opt_cell(b.and_then(|b| b.rmse), 3),
                Cell::text(c.fits.get(1).map_or("–".to_owned(), named)),
            ]);
        }
        fc.table(t);
        let mut every = Table::new(
            "Every parameter of each curve's best model (95 % intervals from the Jacobian; \"no interval\" where the \
                estimate sits on a bound)",
            &["test", "model", "parameters"],
        );
        for c in &r.flow_curves {
            if let Some(b) = c.fits.first() {
                every.row(vec![
                    Cell::text(&c.test),
                    Cell::text(&b.model),
                    Cell::text(b.params.iter().map(est_text).collect::<Vec<_>>().join("; ")),
                ]);
            }
        }
        fc.table(every);
        let mut wins: BTreeMap<&str, usize> = BTreeMap::new();
        for c in &r.flow_curves {
            if let Some(b) = c.fits.first() {
                *wins.entry(b.model.as_str()).or_default() += 1;
            }
        }
        fc.para(format!(
            "Best model by AICc: {}.",
            wins.iter().map(|(m, n)| format!("{m} on {n}")).collect::<Vec<_>>().join(", ")
        ));
        let mut groups: BTreeMap<&str, Vec<usize>> = BTreeMap::new();
        for (i, c) in r.flow_curves.iter().enumerate() {
            groups.entry(c.group.as_str()).or_default().push(i);
        }
        for (gi, (g, idx)) in groups.iter().enumerate().take(12) {
            let mut p = XyPlot::new(format!("{g}: flow curves"), "shear rate [1/s]", "shear stress [Pa]");
            p.log_x = true;
            p.log_y = true;
            for (k, &i) in idx.iter().enumerate().take(8) {
                let c = &r.flow_curves[i];
                let label = c.field.map_or_else(|| c.test.clone(), |f| format!("H {}", fmt_sig(f, 4)));
                p.add(label, c.data.clone(), Style::Points, k);
                p.add("", c.best_curve.clone(), Style::Line, k);
            }
            fc.figure(
                &format!("fig-flow-{gi}"),
                p.render()?,
                format!(
                    "{g}: measured points (circles) and the best model by AICc (line) of each curve{}.",
                    if idx.len() > 8 { format!(", first 8 of {}", idx.len()) } else { String::new() }
                ),
            );
        }
        if !r.flow_global.is_empty() {
            let mut t = Table::new(
                "Global fit per group: shared parameters and a yield stress per curve (best model by AICc)",
                &["group", "model", "shared parameters", "yield stress per curve", "AICc", "RMSE [Pa]"],
            );
            for g in &r.flow_global {
                t.row(vec![
                    Cell::text(&g.group),
                    Cell::text(&g.model),
                    Cell::text(g.shared.iter().map(est_text).collect::<Vec<_>>().join("; ")),
                    Cell::text(
                        g.yield_stress
                            .iter()
                            .map(|(test, f, e)| {
                                format!(
                                    "{}: {}",
                                    f.map_or_else(|| test.clone(), |f| format!("H {}", fmt_sig(f, 4))),
                                    fmt_sig(e.value, 4)
                                )
                            })
                            .collect::<Vec<_>>()
                            .join("; "),
                    ),
                    opt_cell(g.aicc, 5),
                    opt_cell(g.rmse, 3),
                ]);
            }
            fc.table(t);
            let with_field: Vec<_> =
                r.flow_global.iter().filter(|g| g.yield_stress.iter().all(|y| y.1.is_some())).collect();
            if !with_field.is_empty() {
                let mut p = XyPlot::new("Yield stress against field (global fits)", "field", "yield stress [Pa]");
                for (k, g) in with_field.iter().enumerate().take(10) {
                    let mut pts: Vec<(f64, f64)> =
                        g.yield_stress.iter().filter_map(|y| Some((y.1?, y.2.value))).collect();
                    pts.sort_by(|a, b| a.0.total_cmp(&b.0));
                    p.add(g.group.clone(), pts, Style::LinePoints, k);
                }
                fc.figure(
                    "fig-yield-field",
                    p.render()?,
                    "Yield stress of the global fit of each group against the field of its curves (the field unit is \
                        the source's: A/m, or a level code where the file gives no unit).",
                );
            }
        }
        sections.push(fc);
    }

    // --- current sweeps
    if !r.current_sweeps.is_empty() {
        let mut cs = Section::new("current-sweeps", "Current sweeps");
        cs.para(
            "Shear stress against coil current, fitted with 3rd/4th-order polynomials (the thesis's eq. 4.3 form) \
            and saturating laws, ranked by AICc.",
        );
        let mut t = Table::new(
            "Current sweeps: laws ranked by AICc",
            &["test", "points", "best law", "parameters [95 % interval]", "RMSE [Pa]", "ranking (Akaike weight)"],
        );
        for c in &r.current_sweeps {
            let b = c.fits.first();
            t.row(vec![
                Cell::text(&c.test),
                Cell::int(c.data.len()),
                Cell::text(b.map_or("–", |b| b.model.as_str())),
                Cell::text(b.map_or(String::new(), |b| b.params.iter().map(est_text).collect::<Vec<_>>().join("; "))),
                opt_cell(b.and_then(|b| b.rmse), 3),
                Cell::text(ranking(&c.fits)),
            ]);
        }
        cs.table(t);
        sections.push(cs);
    }

    // --- rig tests
    if !r.rig_tests.is_empty() {
        let mut rs = Section::new("rig", "Damper rig tests");
        rs.para(
            "Each sinusoid test is cut into cycles at the displacement's phase after a transient; metrics are \
            means ± standard deviations over the steady cycles: peak tension and compression forces, dissipated energy \
            per cycle, equivalent damping Ceq = E / (π ω X²) and dynamic stiffness.",
        );
        let mut t = Table::new(
            "Cycle metrics per test",
            &["test", "command", "f [Hz]", "X [mm]", "cycles", "F_max+ [N]", "F_max− [N]", "E [J]", "Ceq [N·s/m]"],
        );
        for x in &r.rig_tests {
            let m = |n: &str| {
                x.metrics
                    .iter()
                    .find(|m| m.0 == n)
                    .map_or_else(|| "–".to_owned(), |m| format!("{} ± {}", fmt_sig(m.1, 4), fmt_sig(m.2, 2)))
            };
            t.row(vec![
                Cell::text(&x.test),
                Cell::text(
                    x.command.map_or_else(|| "series".to_owned(), |c| format!("{} {}", fmt_sig(c, 3), x.command_unit)),
                ),
                opt_cell(x.frequency_hz, 4),
                opt_cell(x.amplitude_m.map(|a| a * 1e3), 4),
                Cell::text(format!("{}/{}", x.cycles.0, x.cycles.1)),
                Cell::class(m("peak_tension_n"), "num"),
                Cell::class(m("peak_compression_n"), "num"),
                Cell::class(m("energy_j"), "num"),
                Cell::class(m("ceq_n_s_m"), "num"),
            ]);
        }
        rs.table(t);
        let mut pt = Table::new(
            "Preprocessing of each record before analysis and fits (mrlab_damper::Preprocess)",
            &["test", "source", "removed"],
        );
        for x in &r.rig_tests {
            pt.row(vec![Cell::text(&x.test), Cell::text(&x.source), Cell::text(&x.preprocessing)]);
        }
        rs.table(pt);
        for x in r.rig_tests.iter().filter(|x| x.note.is_some()) {
            rs.para(format!("{}: {}", x.test, x.note.as_deref().unwrap_or("")));
        }
        if !r.ceq_laws.is_empty() {
            let mut t = Table::new(
                "Ceq against the command per amplitude and frequency, laws ranked by AICc (weighted by the \
                    cycle-to-cycle spread)",
                &[
                    "group",
                    "points",
                    "best law",
                    "parameters [95 % interval]",
                    "RMSE [N·s/m]",
                    "ranking (Akaike weight)",
                ],
            );
            let mut p = XyPlot::new("Equivalent damping against the command", "command", "Ceq [N·s/m]");
            for (k, l) in r.ceq_laws.iter().enumerate() {
                let b = l.fits.first();
                t.row(vec![
                    Cell::text(&l.group),
                    Cell::int(l.points.len()),
                    Cell::text(b.map_or("–", |b| b.model.as_str())),
                    Cell::text(
                        b.map_or(String::new(), |b| b.params.iter().map(est_text).collect::<Vec<_>>().join("; ")),
                    ),
                    opt_cell(b.and_then(|b| b.rmse), 3),
                    Cell::text(ranking(&l.fits)),
                ]);
                if k < 10 {
                    p.add(l.group.clone(), l.points.iter().map(|q| (q.0, q.1)).collect(), Style::Points, k);
                    p.add("", l.best_curve.clone(), Style::Line, k);
                }
            }
            rs.table(t);
            rs.figure(
                "fig-ceq",
                p.render()?,
                "Ceq of each test (circles) and the best law of its amplitude-frequency group (line).",
            );
        }
        // per-test models
        let models: Vec<&str> =
            r.rig_tests.first().map(|x| x.models.iter().map(|m| m.model.as_str()).collect()).unwrap_or_default();
        if !models.is_empty() {
            let mut header = vec!["test"];
            header.extend(models.iter().copied());
            let mut t = Table::new("NRMSE (RMSE / max|F|) of each model fitted per test", &header);
            for x in &r.rig_tests {
                let mut row = vec![Cell::text(&x.test)];
                row.extend(x.models.iter().map(|m| opt_cell(m.nrmse, 3)));
                t.row(row);
            }
            let mut med = vec![Cell::text("median")];
            for k in 0..models.len() {
                med.push(Cell::sig(
                    mrlab_damper::metrics::median(
                        r.rig_tests.iter().filter_map(|x| x.models.get(k).and_then(|m| m.nrmse)),
                    ),
                    3,
                ));
            }
            t.row(med);
            rs.para(
                "Every damper model is a forward model F(x, v, u, t) integrated over the record; parameters in \
                which the force is linear are solved by least squares inside a seeded PSO search over the shape \
                parameters, then refined by Levenberg-Marquardt (the same identification as chapter 5).",
            );
            rs.table(t);
            for (k, m) in models.iter().enumerate() {
                let mut pt = Table::new(
                    format!(
                        "{m} per test: every parameter (95 % intervals; \"no interval\" where the estimate sits on a \
                            bound)"
                    ),
                    &["test", "NRMSE", "parameters"],
                );
                for x in &r.rig_tests {
                    if let Some(f) = x.models.get(k) {
                        pt.row(vec![
                            Cell::text(&x.test),
                            opt_cell(f.nrmse, 3),
                            Cell::text(f.params.iter().map(est_text).collect::<Vec<_>>().join("; ")),
                        ]);
                    }
                }
                rs.table(pt);
            }
        }
        sections.push(rs);
    }

    // --- global damper models
    if !r.damper_global.is_empty() {
        let mut gs = Section::new("global-damper", "Global damper models");
        gs.para(
            "One model over all rig tests: shape parameters shared, force parameters following the command by a \
            quadratic law, plus a rig inertia term. Cross-validation refits without a group of tests (same amplitude \
            and frequency) and predicts it. Saved models run in `mrlab damper predict --model FILE` and `mrlab \
            simulate ... --damper-model FILE`.",
        );
        let mut t = Table::new(
            "Global damper models",
            &[
                "model",
                "tests",
                "median NRMSE (training)",
                "cross-validation: median NRMSE per held-out group",
                "how obtained",
                "model file",
            ],
        );
        for g in &r.damper_global {
            t.row(vec![
                Cell::text(&g.model),
                Cell::int(g.training.len()),
                opt_cell(g.fit.nrmse, 3),
                Cell::text(if g.cross_validation.is_empty() {
                    "not cross-validated (see settings)".to_owned()
                } else {
                    g.cross_validation
                        .iter()
                        .map(|(l, v)| format!("{l}: {}", fmt_sig(*v, 3)))
                        .collect::<Vec<_>>()
                        .join("; ")
                }),
                Cell::text(match g.how.as_str() {
                    "search" => "candidate search + local fit",
                    "refined" => "refined from the previous run's parameters",
                    _ => "reused (same tests and settings)",
                }),
                Cell::text(&g.model_file),
            ]);
        }
        gs.table(t);
        for g in &r.damper_global {
            let mut t = Table::new(
                format!("{} global model: parameters (95 % intervals)", g.model),
                &["parameter", "value", "unit", "95 % interval"],
            );
            for e in &g.fit.params {
                t.row(vec![Cell::text(&e.name), Cell::sig(e.value, 5), Cell::text(&e.unit), Cell::text(interval(e))]);
            }
            gs.table(t);
        }
        sections.push(gs);
    }

    // --- DOE studies
    if !r.doe.is_empty() {
        let mut ds = Section::new("doe", "DOE run tables");
        ds.para(
            "Run tables named in lab.toml, fitted by QR least squares with the ANOVA on partial (type III) sums of \
            squares, blocks entered first; the same computation as `mrlab doe anova`.",
        );
        for d in &r.doe {
            let mut t = Table::new(
                format!(
                    "{} ~ {} ({}; {}): R² {}, adjusted {}, predicted {}, {} residual df",
                    d.response,
                    d.factors.join(", "),
                    d.file,
                    d.coding.join("; "),
                    d.fit.r2.map_or("–".into(), |v| fmt_sig(v, 4)),
                    d.adj_r2.map_or("–".into(), |v| fmt_sig(v, 4)),
                    d.pred_r2.map_or("–".into(), |v| fmt_sig(v, 4)),
                    d.df_resid
                ),
                &["term", "estimate", "std error", "95 % interval", "p"],
            );
            for (e, (_, p)) in d.fit.params.iter().zip(&d.p_values) {
                t.row(vec![
                    Cell::text(&e.name),
                    Cell::sig(e.value, 6),
                    opt_cell(e.std_error, 4),
                    Cell::text(interval(e)),
                    Cell::sig(*p, 3),
                ]);
            }
            ds.table(t);
            let mut a = Table::new(
                format!("ANOVA of {} (partial sums of squares)", d.response),
                &["source", "SS", "df", "MS", "F", "p"],
            );
            for (src, ss, df, ms, f, p) in &d.anova {
                a.row(vec![
                    Cell::text(src),
                    Cell::sig(*ss, 5),
                    Cell::int(df.round() as usize),
                    opt_cell(*ms, 5),
                    opt_cell(*f, 4),
                    opt_cell(*p, 3),
                ]);
            }
            ds.table(a);
        }
        sections.push(ds);
    }

    // --- comparison
    if let Some(c) = &r.comparison {
        let mut cs = Section::new("baseline", "Compared with the baseline");
        let beyond: Vec<_> = c.params.iter().filter(|p| p.verdict == "changed beyond its uncertainty").collect();
        cs.para(format!(
            "Baseline: {}. Tests added: {}; removed: {}. {} parameters compared on the same conditions and model; {} \
                changed beyond their uncertainty (|Δ| > 1.96 combined standard errors, independent estimates). {} \
                rankings changed their best model.",
            c.baseline,
            c.added.len(),
            c.removed.len(),
            c.params.len(),
            beyond.len(),
            c.rankings.len()
        ));
        cs.para(
            "The combined standard error treats the two estimates as independent. They are not where the two runs \
            share records: global models trained on n₁ and n₂ records of which k are shared give estimates correlated \
            by about k/√(n₁n₂), and the standard error of their difference is then smaller than the combined one, so \
            this test is conservative (a change it flags is beyond the uncertainty; a smaller real change can go \
            unflagged). A per-test fit of an unchanged file is the same fit in both runs (Δ = 0).",
        );
        if !c.added.is_empty() || !c.removed.is_empty() {
            cs.push(Block::List(
                c.added
                    .iter()
                    .map(|a| vec![Inline::Text(format!("added: {a}"))])
                    .chain(c.removed.iter().map(|a| vec![Inline::Text(format!("removed: {a}"))]))
                    .collect(),
            ));
        }
        let mut t = Table::new(
            "Parameters that changed beyond their uncertainty",
            &["unit", "model", "parameter", "baseline", "now", "z"],
        );
        for p in &beyond {
            t.row(vec![
                Cell::text(&p.unit),
                Cell::text(&p.model),
                Cell::text(format!("{} [{}]", p.param, p.param_unit)),
                Cell::sig(p.old, 5),
                Cell::sig(p.new, 5),
                opt_cell(p.z, 3),
            ]);
        }
        if !beyond.is_empty() {
            cs.table(t);
        }
        if !c.rankings.is_empty() {
            let mut t = Table::new("Rankings whose best model changed", &["unit", "baseline best", "now best"]);
            for (u, a, b) in &c.rankings {
                t.row(vec![Cell::text(u), Cell::text(a), Cell::text(b)]);
            }
            cs.table(t);
        }
        sections.push(cs);
    }

    sections.push(found);
    if !r.warnings.is_empty() || !r.fit_warnings.is_empty() {
        let mut w = Section::new("warnings", "Warnings");
        if !r.warnings.is_empty() {
            w.push(Block::List(r.warnings.iter().map(|x| vec![Inline::Text(x.clone())]).collect()));
        }
        if !r.fit_warnings.is_empty() {
            let mut t = Table::new(
                "What the fits warned about, by test (estimates at a bound, intervals of zero width or none, \
                    unphysical signs, held-out groups)",
                &["test", "fit", "warning"],
            );
            let mut last = "";
            for x in &r.fit_warnings {
                // the test named once per group of rows
                t.row(vec![
                    if x.test == last { Cell::class("", "muted") } else { Cell::text(&x.test) },
                    Cell::text(&x.fit),
                    Cell::text(&x.warning),
                ]);
                last = &x.test;
            }
            w.table(t);
        }
        sections.push(w);
    }
    let datasets = r
        .files
        .iter()
        .map(|f| DatasetRef { id: f.path.clone(), path: f.path.clone(), sha256: f.sha256.clone() })
        .collect();
    let parameters = vec![
        ("input folder".to_owned(), s.input_dir.display().to_string()),
        (
            "damper models per test".to_owned(),
            s.damper_per_test.iter().map(|m| m.name()).collect::<Vec<_>>().join(", "),
        ),
        ("global damper models".to_owned(), s.damper_global.iter().map(|m| m.name()).collect::<Vec<_>>().join(", ")),
        ("cross-validated".to_owned(), s.cross_validated.iter().map(|m| m.name()).collect::<Vec<_>>().join(", ")),
        ("settings fingerprint".to_owned(), r.settings_fingerprint.clone()),
    ];
    Ok(Page {
        title: "mrlab lab run".into(),
        subtitle: format!(
            "{} files, {} tests, {} flow curves, {} rig tests",
            r.files.len(),
            r.tests.len(),
            r.flow_curves.len(),
            r.rig_tests.len()
        ),
        sections,
        datasets,
        parameters,
        run: mrlab_core::RunInfo {
            mrlab_version: r.mrlab_version.clone(),
            git_commit: "not recorded (a lab run)".into(),
        },
    })
}
