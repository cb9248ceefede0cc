//! The gap-flow solver on the page: the equations, the exact solution against the
//! finite-volume solver (observed order), velocity profiles at chosen instants, and the
//! independent code (FreeFEM) on the same case.

use mrlab_flow::damper::{Damper, Mode};
use mrlab_flow::fluid::Law;
use mrlab_flow::fv::{FvSettings, solve as fv_solve};
use mrlab_flow::gap::{Geometry, Walls, solve};
use mrlab_report::plot::{Style, XyPlot};
use mrlab_report::{Block, Cell, Inline, Section, Table, fmt_sig};

use super::{AMPLITUDE_M, flow_err};
use crate::Result;
use crate::chapter::Chapter;
use mrlab_core::table::CsvTable;

/// The FreeFEM cases (`peers/ch7/gap.edp -case flow|mixed`): (id, description, geometry,
/// walls, G, law).
pub(crate) fn peer_cases() -> Vec<(&'static str, &'static str, Geometry, Walls, f64, Law)> {
    let law =
        Law::BiViscous { yield_stress_pa: 3528.0, plastic_viscosity_pa_s: 0.112, pre_yield_viscosity_pa_s: 112.0 };
    vec![
        (
            "flow",
            "flow channel r = 10-11 mm, τ_y = 3528 Pa (0.4 A), G = 1.2 × 10⁷ Pa/m",
            Geometry::annulus(0.010, 0.001),
            Walls::default(),
            1.2e7,
            law,
        ),
        (
            "mixed",
            "mixed gap r = 15-16 mm, 0.4 A, cylinder wall at −0.126 m/s, G = −1.0 × 10⁷ Pa/m",
            Geometry::annulus(0.015, 0.001),
            Walls { inner_m_s: 0.0, outer_m_s: -0.126 },
            -1.0e7,
            law,
        ),
    ]
}

pub(super) fn section(ch: &mut Chapter<'_>, ds: &[Damper]) -> Result<()> {
    let mut sec = Section::new("solver", "The gap flow: exact solution, finite-volume solver and an independent code");
    sec.para(
        "In the piston's frame the gap flow is fully developed and quasi-steady (see the assumptions below): the axial \
            momentum balance then fixes the shear stress across the gap up to one constant,",
    );
    sec.equation("(1/r) d(r τ)/dr = dp/dz = −G   ⇒   τ(r) = −G r / 2 + C / r", "(gap)");
    sec.para(
        "and the velocity is the integral of the inverse constitutive law, u(r) = u_in + ∫ γ̇(τ(r)) dr, with C \
        set by the outer wall's velocity. For the Bingham fluid γ̇ = 0 where |τ| ≤ τ_y (the plug, whose edges are \
        roots of a quadratic) and γ̇ = (τ ∓ τ_y)/μ_p elsewhere, so every integral is in closed form: the exact \
        plug-flow solution of the thesis's Appendix A, generalised to the annulus with moving walls. The bi-viscous \
        law of eq. 7.6 is piecewise linear too; a Herschel-Bulkley branch is integrated by adaptive Gauss-Kronrod \
        quadrature. The flow rate the piston forces through the gap fixes G (a monotone scalar equation).",
    );
    sec.equation("eq. 7.6:  τ = μ_pre γ̇  for γ̇ < γ̇_c = τ_y / (μ_pre − μ_p),   τ = τ_y + μ_p γ̇  above", "(7.6)");

    // --- convergence of the FV solver to the exact solutions
    let bi = Law::BiViscous { yield_stress_pa: 3528.0, plastic_viscosity_pa_s: 0.112, pre_yield_viscosity_pa_s: 11.2 };
    let geom = Geometry::annulus(0.015, 0.001);
    let walls = Walls { inner_m_s: 0.0, outer_m_s: -0.12 };
    let g = -4.0e7;
    let exact = solve(geom, bi, g, walls).map_err(flow_err)?;
    let q = exact.flow_rate_m3_s();
    let mut t = Table::new(
        "Finite-volume solver against the exact solution: bi-viscous fluid (τ_y = 3528 Pa, μ_p = 0.112 Pa·s, μ_pre = \
            100 μ_p), mixed-mode gap (r = 15-16 mm, cylinder wall at −0.12 m/s, G = −4 × 10⁷ Pa/m)",
        &["cells", "flow rate [m³/s]", "relative error", "observed order", "Newton iterations"],
    );
    let mut last: Option<f64> = None;
    let mut orders = Vec::new();
    for n in [25usize, 50, 100, 200, 400, 800] {
        let fv = fv_solve(geom, bi, g, walls, &FvSettings { cells: n, ..FvSettings::default() }).map_err(flow_err)?;
        let e = ((fv.flow_rate_m3_s - q) / q).abs();
        let ord = last.map(|l| (l / e).log2());
        if let Some(o) = ord {
            orders.push(o);
        }
        t.row(vec![
            Cell::int(n),
            Cell::sig(fv.flow_rate_m3_s, 8),
            Cell::sig(e, 3),
            ord.map_or(Cell::text("–"), |o| Cell::sig(o, 3)),
            Cell::int(fv.iterations),
        ]);
        last = Some(e);
    }
    t.row(vec![Cell::text("exact"), Cell::sig(q, 8), Cell::text("–"), Cell::text("–"), Cell::text("–")]);
    sec.table(t);
    let mean_order = orders.iter().sum::<f64>() / orders.len().max(1) as f64;
    sec.para(format!(
        "The finite-volume solver (cell-centred, Newton iterations on the tridiagonal system) solves the same law, so \
            its error is discretisation only: observed order {} on average (second order; the kinks of the velocity \
            gradient at the yield surfaces cost little). The test suite asserts the order between 1.8 and 2.2.",
        fmt_sig(mean_order, 3)
    ));
    let bingham = Law::Bingham { yield_stress_pa: 3528.0, plastic_viscosity_pa_s: 0.112 };
    let chan = Geometry::annulus(0.010, 0.001);
    let gb = 2.5e7;
    let ex = solve(chan, bingham, gb, Walls::default()).map_err(flow_err)?;
    let mut r = Table::new(
        "Regularised (Papanastasiou) finite-volume Bingham solutions against the exact plug flow: flow channel r = \
            10-11 mm, G = 2.5 × 10⁷ Pa/m, 800 cells",
        &["regularisation m [s]", "flow rate [m³/s]", "relative error"],
    );
    for m in [0.01, 0.1, 1.0, 10.0] {
        let fv = fv_solve(
            chan,
            bingham,
            gb,
            Walls::default(),
            &FvSettings { cells: 800, regularisation_s: m, ..FvSettings::default() },
        )
        .map_err(flow_err)?;
        r.row(vec![
            Cell::sig(m, 2),
            Cell::sig(fv.flow_rate_m3_s, 6),
            Cell::sig(((fv.flow_rate_m3_s - ex.flow_rate_m3_s()) / ex.flow_rate_m3_s()).abs(), 3),
        ]);
    }
    r.row(vec![Cell::text("exact"), Cell::sig(ex.flow_rate_m3_s(), 6), Cell::text("–")]);
    sec.table(r);
    sec.para(
        "A regularised viscosity is what a CFD code (the thesis's CFX set-up, OpenFOAM's capped models) must use: \
        its error falls as the regularisation sharpens, and the exact solver gives the limit directly, at a cost of \
        microseconds per instant.",
    );

    // --- velocity profiles at chosen instants (lab frame)
    let mixed =
        ds.iter().find(|d| d.mode == Mode::Mixed).ok_or_else(|| ch.ctx.missing("params.ch7", "no mixed damper"))?;
    let flow =
        ds.iter().find(|d| d.mode == Mode::Flow).ok_or_else(|| ch.ctx.missing("params.ch7", "no flow damper"))?;
    let w = 2.0 * std::f64::consts::PI * 2.0;
    let mut pv = XyPlot::new(
        "Velocity across the gap, 0.4 A, 2 Hz, X = 10 mm (lab frame)",
        "distance from the inner wall [mm]",
        "axial velocity [m/s]",
    );
    for (k, (d, frac, label)) in [
        (mixed, 1.0, "mixed, peak velocity"),
        (mixed, 0.5, "mixed, half the peak velocity"),
        (flow, 1.0, "flow, peak velocity"),
    ]
    .into_iter()
    .enumerate()
    {
        let v = AMPLITUDE_M * w * frac;
        let (act, _) = d.gap_profiles(0.4, v).map_err(flow_err)?;
        let (lo, hi) = act.geometry.span();
        // the piston moves at v: lab velocity = u_rel + v
        let pts: Vec<(f64, f64)> = (0..=100)
            .map(|j| lo + (hi - lo) * j as f64 / 100.0)
            .map(|x| ((x - lo) * 1e3, act.velocity_m_s(x) + v))
            .collect();
        pv.add(format!("{label} (exact)"), pts, Style::Line, k);
        let fv = fv_solve(
            act.geometry,
            act.law,
            act.pressure_gradient_pa_m,
            act.walls,
            &FvSettings { cells: 40, regularisation_s: 1.0, ..FvSettings::default() },
        )
        .map_err(flow_err)?;
        pv.add(
            format!("{label} (finite volume, 40 cells, m = 1 s)"),
            fv.x.iter().zip(&fv.u).map(|(x, u)| ((x - lo) * 1e3, u + v)).collect(),
            Style::Points,
            k,
        );
    }
    sec.figure(
        "fig-velocity-profiles",
        pv.render()?,
        "Axial velocity across the 1 mm gap in the lab frame: the mixed-mode damper at its peak velocity and at half \
            of it (the piston wall moves with the piston, the cylinder wall is at rest; the flat part is the rigid \
            plug), and the flow-mode channel (both walls move with the piston). Lines: exact solution; circles: the \
            regularised finite-volume solver on 40 cells.",
    );

    // --- assumptions, with numbers
    let mu = mixed.viscosity_pa_s();
    let rho = mixed.fluid.density_kg_m3;
    let wo3 = mixed.womersley(3.0);
    let v3 = AMPLITUDE_M * 2.0 * std::f64::consts::PI * 3.0;
    let u_gap = mixed.displaced_area_m2() * v3 / mixed.gap_geometry().area_m2();
    let re = rho * u_gap * 2.0 * mixed.geometry.gap_m / mu;
    // compressibility: hydraulic stiffness of the compressed chamber (bulk modulus 1.5 GPa, a
    // chamber 60 mm long, the rebound chamber's annulus)
    let k_bulk = 1.5e9;
    let vol = mixed.displaced_area_m2() * 0.060;
    let k_h = k_bulk * mixed.displaced_area_m2().powi(2) / vol;
    let s3 = super::sim(mixed, 3.0, 0.4, AMPLITUDE_M)?;
    let lag = s3.peak_force_symmetric_n() / k_h;
    let inertia_share =
        s3.samples.iter().map(|s| s.inertia_force_n.abs()).fold(0.0, f64::max) / s3.peak_force_symmetric_n();
    let minor_share =
        s3.samples.iter().map(|s| s.minor_loss_force_n.abs()).fold(0.0, f64::max) / s3.peak_force_symmetric_n();
    let mut a = Table::new(
        "What the fully developed, quasi-steady model neglects or includes, at the most demanding point (mixed mode, 3 \
            Hz, 0.4 A, X = 10 mm)",
        &["effect", "measure", "value", "consequence"],
    );
    a.row(vec![
        Cell::text("unsteadiness of the gap flow"),
        Cell::text("Womersley number (h/2)√(ωρ/μ)"),
        Cell::sig(wo3, 3),
        Cell::text(
            "below 1: the viscous diffusion time across the gap is shorter than the cycle; the profile follows the \
                piston quasi-steadily (the thesis's transient CFD resolves what is not there)",
        ),
    ]);
    a.row(vec![
        Cell::text("turbulence"),
        Cell::text("gap Reynolds number ρ Ū 2h / μ"),
        Cell::sig(re, 3),
        Cell::text("laminar by far: the SST k-ω model of the thesis's CFD has nothing to model"),
    ]);
    a.row(vec![
        Cell::text("fluid inertia in the gap"),
        Cell::text("ρ L dŪ/dt, largest share of the peak force"),
        Cell::text(format!("{} %", fmt_sig(inertia_share * 100.0, 2))),
        Cell::text(
            "included (plug-flow approximation, valid at Womersley numbers below 1); it peaks at the stroke \
            ends where the yield force is small",
        ),
    ]);
    a.row(vec![
        Cell::text("entry and exit losses"),
        Cell::text("K ρ Ū|Ū|/2, K = 1.5, largest share"),
        Cell::text(format!("{} %", fmt_sig(minor_share * 100.0, 2))),
        Cell::text("included"),
    ]);
    a.row(vec![
        Cell::text("compressibility"),
        Cell::text("piston travel lost to compressing a 60 mm chamber (bulk modulus 1.5 GPa)"),
        Cell::text(format!("{} µm", fmt_sig(lag * 1e6, 2))),
        Cell::text(format!(
            "{} % of the stroke: neglected (entrained air would raise it; the accumulator gas is modelled)",
            fmt_sig(lag / AMPLITUDE_M * 100.0, 2)
        )),
    ]);
    a.row(vec![
        Cell::text("end effects"),
        Cell::text("entrance length over gap length, ≈ h / L"),
        Cell::text(format!("{} %", fmt_sig(mixed.geometry.gap_m / mixed.geometry.gap_length_m * 100.0, 2))),
        Cell::text("the fully developed profile holds over all but about one gap width at each end"),
    ]);
    sec.table(a);
    ch.findings.push(format!(
        "The gap flow is laminar (Re ≤ {}) and quasi-steady (Womersley number {} at 3 Hz): the fully developed \
            solution carries the physics, and the exact solver runs a full 75-case sweep in seconds (see the README's \
            benchmark) where the thesis's CFD took hours.",
        fmt_sig(re, 2),
        fmt_sig(wo3, 2)
    ));

    // --- independent code
    let peer = ch.dataset("peers.ch7.freefem")?;
    let pt = CsvTable::read(&peer)?;
    let mut p = Table::new(
        "FreeFEM (peers/ch7/gap.edp: the fully developed flow on the gap's cross-section in Cartesian coordinates, P2 \
            triangles, damped Newton iterations on the bi-viscous law with μ_pre = 1000 μ_p) against mrlab's exact \
            solution",
        &["case", "FreeFEM flow rate [m³/s]", "triangles", "mrlab exact [m³/s]", "difference"],
    );
    let cases = peer_cases();
    for row in &pt.rows {
        let name = row.first().cloned().unwrap_or_default();
        let qf: f64 = row.get(1).and_then(|v| v.parse().ok()).unwrap_or(f64::NAN);
        let tri = row.get(2).cloned().unwrap_or_default();
        let Some(&(id, desc, geo, wl, gg, law)) = cases.iter().find(|c| c.0 == name) else { continue };
        let qm = solve(geo, law, gg, wl).map_err(flow_err)?.flow_rate_m3_s();
        let dev = (qf / qm - 1.0) * 100.0;
        p.row(vec![
            Cell::text(desc),
            Cell::sig(qf, 6),
            Cell::text(tri),
            Cell::sig(qm, 6),
            Cell::text(format!("{dev:+.3} %")),
        ]);
        ch.cell_as(
            mrlab_core::results::Agreement::Verified,
            &format!("t7.peer.freefem.{id}"),
            "7.2.2",
            &format!("flow rate, {desc}"),
            "m³/s",
            "FreeFEM 4.11 vs mrlab exact",
            &format!("{qf:.6e}"),
            qm,
            3e-3,
            "mrlab's exact solver against an independent finite-element code on the same fully developed case \
                (tolerance 0.3 %: FreeFEM's mesh and Picard tolerance)",
            "solver",
        );
    }
    sec.table(p);
    sec.push(Block::Note(vec![
        Inline::Text("The peer's input deck and the script that runs it are committed (".into()),
        Inline::Code("peers/ch7/gap.edp".into()),
        Inline::Text(", ".into()),
        Inline::Code("peers/ch7/run.sh".into()),
        Inline::Text(
            "; FreeFEM from the Debian package freefem++). The recorded result lives in \
            datasets/peers/ch7/freefem_result.csv; CI does not run FreeFEM."
                .into(),
        ),
    ]));
    ch.sections.push(sec);
    Ok(())
}
