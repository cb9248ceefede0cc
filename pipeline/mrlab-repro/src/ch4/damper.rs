//! Section 4.4 and Appendix A: flow-mode damping force.

use mrlab_fit::{LmSettings, Problem, levenberg_marquardt};
use mrlab_flow::valve::{FlowModeGeometry, eq46, force_annular, force_parallel_plate};
use mrlab_report::plot::{Style, XyPlot};
use mrlab_report::{Block, Cell, Inline, Section, Table, fmt_sig};

use super::Ch4;
use crate::Result;
use mrlab_core::table::CsvTable;
use mrlab_ingest::synth::{reconstruction_rows, table_4_5};

fn geometry(t: &CsvTable, gap_m: f64) -> Result<FlowModeGeometry> {
    let v = |sym: &str| -> Result<f64> {
        let r = t
            .rows
            .iter()
            .find(|r| r[1] == sym)
            .ok_or_else(|| crate::ReproError::Dataset { id: t.path.clone(), message: format!("no row {sym}") })?;
        r[2].parse::<f64>()
            .map_err(|_| crate::ReproError::Dataset { id: t.path.clone(), message: format!("{sym}: not a number") })
    };
    Ok(FlowModeGeometry { cylinder_d_m: v("Dc")?, piston_d_m: v("Dp")?, gap_m, length_m: v("L")?, rod_d_m: v("d0")? })
}

struct VelocityFit<'a> {
    geoms: &'a [FlowModeGeometry],
    tau: &'a [f64],
    force: &'a [f64],
}

/// Eq. 4.6 depends on η and u only through their product (Q η = A_p u η in both terms), so the
/// fit has one parameter, `p = η u` [Pa·m]: `eq46(g, τ, p, 1)` is eq. 4.6 at any (η, u) with
/// η u = p.
impl Problem for VelocityFit<'_> {
    fn n_params(&self) -> usize {
        1
    }
    fn n_residuals(&self) -> usize {
        self.force.len()
    }
    fn residuals(&self, p: &[f64], r: &mut [f64]) {
        for i in 0..self.force.len() {
            r[i] = eq46(&self.geoms[i], self.tau[i], p[0], 1.0).total_n.ln() - self.force[i].ln();
        }
    }
}

pub(super) fn section(ch: &mut Ch4<'_>) -> Result<()> {
    let t42 = CsvTable::read(&ch.dataset("thesis.table_4_2_flow_mode_damper")?)?;
    let t47 = CsvTable::read(&ch.dataset("thesis.table_4_7_doe_fluid")?)?;
    let mut sec = Section::new("damper-force", "Flow-mode damping force (eq. 4.6, Appendix A)");
    sec.rich(vec![Inline::Text(
        "The flow-mode damper of Table 4.2 pushes fluid through an annular gap h of length L in the piston head. The \
            thesis uses the Phillips/Wereley approximation (eq. 4.6):"
            .into(),
    )]);
    sec.equation(
        "F = ΔP A_p,  ΔP = 12 η Q L / (w h³) + c τ_y L / h,  c = 2.07 + 12 Q η / (12 Q η + 0.4 w τ_y h²),  Q = A_p u",
        "(4.6)",
    );
    sec.equation("A_p = π/4 [D_p² − ((D_c + h)² − D_c²) − d_o²],   w = π (D_p + h)", "(4.6), legible part");
    sec.rich(vec![Inline::Text(
        "and compares it, in Appendix A, with the exact Bingham plug flow. mrlab computes both \
        exact solutions: parallel plates (plug fraction δ from Q/w = G h³/(12η) (1 − δ)² (1 + δ/2)) and the annulus R₁ \
        = D_p/2 < r < R₂ = R₁ + h (plug r₁ < r < r₂ with r₂ − r₁ = 2τ_y/G and velocity continuity; Fredrickson & \
        Bird)."
            .into(),
    )]);
    sec.push(Block::Note(vec![Inline::Text(
        "Choices where the printed equation is illegible: w = π(D_p + h) (the OCR \
        reads '(D, + h)'); A_p as legible above. The thesis states neither the piston velocity nor the fluid viscosity \
        used for Table 4.7; they are estimated below from the table itself."
            .into(),
    )]));
    // comparison of the three models
    let gaps = [0.00025, 0.0005, 0.001];
    let (tau_y, eta) = (3000.0, 0.4);
    let mut p = XyPlot::new(
        format!("Damping force vs piston velocity (τ_y = {tau_y} Pa, η = {eta} Pa·s)"),
        "piston velocity u [m/s]",
        "force F [N]",
    );
    let mut rel = XyPlot::new(
        "Eq. 4.6 relative to the exact annular solution",
        "piston velocity u [m/s]",
        "F_eq4.6 / F_annulus − 1 [%]",
    );
    let mut tab = Table::new(
        format!("Force at τ_y = {tau_y} Pa, η = {eta} Pa·s: eq. 4.6 vs exact solutions"),
        &["gap [mm]", "u [m/s]", "eq. 4.6 [N]", "c", "parallel plates [N]", "annulus [N]", "eq. 4.6 vs annulus"],
    );
    let us: Vec<f64> = (1..=60).map(|k| k as f64 * 0.005).collect();
    let mut worst: f64 = 0.0;
    for (ci, &h) in gaps.iter().enumerate() {
        let g = geometry(&t42, h)?;
        let mut a = Vec::new();
        let mut b = Vec::new();
        let mut c = Vec::new();
        let mut r = Vec::new();
        for &u in &us {
            let e = eq46(&g, tau_y, eta, u);
            let fp = force_parallel_plate(&g, tau_y, eta, u)?;
            let fa = force_annular(&g, tau_y, eta, u)?;
            a.push((u, e.total_n));
            b.push((u, fp));
            c.push((u, fa));
            r.push((u, 100.0 * (e.total_n / fa - 1.0)));
            worst = worst.max((e.total_n / fa - 1.0).abs());
        }
        p.add(format!("h = {} mm eq. 4.6", h * 1e3), a, Style::Dashed, ci);
        p.add(format!("h = {} mm annulus (exact)", h * 1e3), c, Style::Line, ci);
        p.add("", b, Style::Points, ci);
        rel.add(format!("h = {} mm", h * 1e3), r, Style::Line, ci);
        for u in [0.01, 0.05, 0.1, 0.3] {
            let e = eq46(&g, tau_y, eta, u);
            let fp = force_parallel_plate(&g, tau_y, eta, u)?;
            let fa = force_annular(&g, tau_y, eta, u)?;
            tab.row(vec![
                Cell::num(h * 1e3),
                Cell::num(u),
                Cell::num(e.total_n),
                Cell::sig(e.c, 4),
                Cell::num(fp),
                Cell::num(fa),
                Cell::text(format!("{:+.2} %", 100.0 * (e.total_n / fa - 1.0))),
            ]);
        }
    }
    p.log_y = true;
    sec.figure(
        "fig-damper-models",
        p.render()?,
        "Damping force of the Table 4.2 damper against piston velocity for three gaps: eq. 4.6 (dashed), exact annular \
            Bingham solution (solid) and exact parallel-plate solution (points).",
    );
    sec.figure(
        "fig-damper-error",
        rel.render()?,
        "Deviation of eq. 4.6 from the exact annular solution. It is largest at low velocity, where the plug fills \
            most of the gap and the constant 2.07 of the Phillips coefficient dominates.",
    );
    sec.table(tab);
    sec.rich(vec![Inline::Text(format!(
        "Over 0.005-0.3 m/s and the three gaps, eq. 4.6 stays within {:.1} % of the \
        exact annular solution; the parallel-plate and annular exact solutions differ by less than the gap-to-radius \
        ratio (h/R ≤ 6.7 %).",
        100.0 * worst
    ))]);
    ch.findings.push(format!(
        "Eq. 4.6 (Phillips/Wereley) is within {:.1} % of the exact annular Bingham solution for \
        the Table 4.2 damper at 0.005-0.3 m/s.",
        100.0 * worst
    ));
    // Table 4.7 force column
    let h = t47.num("gap_mm")?;
    let pct = t47.num("particle_pct")?;
    let cur = t47.num("current_a")?;
    let tau = t47.num("shear_stress_pa")?;
    let force = t47.num("damping_force_n")?;
    let runs = t47.num("run")?;
    let geoms: Vec<FlowModeGeometry> = h.iter().map(|&g| geometry(&t42, g * 1e-3)).collect::<Result<_>>()?;
    // run 14 repeats run 9's force at another gap (0.25 vs 1 mm): excluded from the estimate
    let keep: Vec<usize> = (0..runs.len()).filter(|&i| runs[i] != 14.0).collect();
    let g_k: Vec<FlowModeGeometry> = keep.iter().map(|&i| geoms[i]).collect();
    let t_k: Vec<f64> = keep.iter().map(|&i| tau[i]).collect();
    let f_k: Vec<f64> = keep.iter().map(|&i| force[i]).collect();
    let prob = VelocityFit { geoms: &g_k, tau: &t_k, force: &f_k };
    let fit = levenberg_marquardt(&prob, &[0.015], &LmSettings::new(1).with_bounds(vec![1e-9], vec![1e3]), &mut ())?;
    let eta_u = fit.params[0];
    // any pair with this product gives the same forces; shown at u = 1 m/s
    let (eta_hat, u_hat) = (eta_u, 1.0);
    ch.param(
        "Table 4.7 force: estimated η·u",
        format!(
            "η·u = {} Pa·m (95 % CI {}…{}), least squares on ln F excluding run 14; eq. 4.6 depends on η and u only \
                through their product",
            fmt_sig(eta_u, 4),
            fmt_sig(fit.intervals[0].0, 3),
            fmt_sig(fit.intervals[0].1, 3)
        ),
    );
    let printed = table_4_5(&ch.dataset("thesis.table_4_5_tau_polynomials")?)
        .map_err(|m| ch.ctx.missing("thesis.table_4_5_tau_polynomials", m))?;
    let polys = reconstruction_rows(&printed);
    let mut t = Table::new(
        format!("Table 4.7 damping force: printed vs eq. 4.6 with the estimated η·u = {} Pa·m", fmt_sig(eta_u, 3)),
        &[
            "run",
            "h [mm]",
            "P [%]",
            "C [A]",
            "printed F [N]",
            "eq. 4.6 with printed τ [N]",
            "ratio",
            "eq. 4.6 with τ_y(I) of Table 4.5 [N]",
        ],
    );
    let mut within = 0;
    for i in 0..runs.len() {
        let e = eq46(&geoms[i], tau[i], eta_hat, u_hat).total_n;
        let tp = polys.iter().find(|r| r.sample_pct == pct[i] && r.gap_mm == h[i]).map_or(f64::NAN, |r| r.eval(cur[i]));
        let e2 = eq46(&geoms[i], tp, eta_hat, u_hat).total_n;
        let ratio = e / force[i];
        within += usize::from((ratio - 1.0).abs() <= 0.1);
        ch.cell_as(
            mrlab_core::results::Agreement::Consistent,
            &format!("t4.7.force.run{}", runs[i]),
            "Table 4.7",
            &format!("damping force, run {}", runs[i]),
            "N",
            &format!("h = {} mm, P = {} %, C = {} A", h[i], pct[i], cur[i]),
            &format!("{}", force[i]),
            e,
            0.10,
            if runs[i] == 14.0 {
                "printed value repeats run 9 (1.0 mm) although run 14 is at 0.25 mm; eq. 4.6 with the printed τ"
                    .to_owned()
            } else {
                "eq. 4.6 with the printed τ and the viscous term η·u fitted to this same column (a consistency check, \
                    not a confirmation); tolerance 10 %"
                    .to_string()
            },
            "damper-force",
        );
        t.row(vec![
            Cell::int(runs[i] as usize),
            Cell::num(h[i]),
            Cell::num(pct[i]),
            Cell::num(cur[i]),
            Cell::num(force[i]),
            Cell::num(e),
            Cell::class(format!("{ratio:.3}"), if (ratio - 1.0).abs() <= 0.1 { "good" } else { "warn" }),
            Cell::num(e2),
        ]);
    }
    sec.rich(vec![Inline::Text(format!(
        "The thesis computed Table 4.7's force column from eq. 4.6 without stating u or η. Eq. 4.6 depends on them \
            only through their product (Q η = A_p u η in both terms), so only η·u can be estimated: least squares on \
            ln F over 26 runs (run 14 excluded) gives η·u = {} Pa·m (95 % CI {}…{}; for example η = {} Pa·s at u = \
            0.05 m/s). It leaves a residual standard deviation of {:.0} % in F: only {within} of 27 printed forces are \
            matched within 10 %. No single η·u reproduces the column; per-sample viscosities reduce but do not remove \
            the scatter (the gap dependence of the printed forces is weaker than eq. 4.6's 1/h³), so the column is \
            reported as not reproducible from the published information.",
        fmt_sig(eta_u, 3),
        fmt_sig(fit.intervals[0].0, 3),
        fmt_sig(fit.intervals[0].1, 3),
        fmt_sig(eta_u / 0.05, 3),
        100.0 * (fit.residual_sd.exp() - 1.0)
    ))]);
    sec.table(t);
    ch.findings.push(format!(
        "Table 4.7's damping-force column cannot be regenerated from eq. 4.6: with the best \
        single η·u = {} Pa·m (the only identifiable combination of viscosity and velocity) only {within}/27 forces \
        match within 10 %; run 14's force (122.45 N at 0.25 mm) repeats run 9's (1.0 mm).",
        fmt_sig(eta_u, 3)
    ));
    ch.sections.push(sec);
    Ok(())
}
