//! The three dampers (Table 7.1), Table 7.6 against eq. 7.2, and the results of sections
//! 7.3.4-7.3.6 with the chapter's claims and their sensitivity to mrlab's readings.

use mrlab_core::results::{Agreement, printed_precision_rel};
use mrlab_flow::damper::{Damper, Mode, Simulation};
use mrlab_report::plot::{Style, XyPlot};
use mrlab_report::{Block, Cell, Inline, Section, Table, fmt_sig};

use super::{AMPLITUDE_ALT_M, AMPLITUDE_M, CURRENTS_A, FREQUENCIES_HZ, sim};
use crate::Result;
use crate::chapter::Chapter;
use mrlab_core::table::CsvTable;

/// Tolerance of a model-against-CFD comparison: 5 % (the fully developed solution neglects end
/// effects of about h/L ≈ 3 % of the force; the CFD's own mesh study moves its velocity 6.5 %
/// between its two finest meshes, Table 7.5).
const TOL: f64 = 0.05;
const TOL_REASON: &str = "tolerance 5 %: end effects ≈ h/L = 3 % neglected here, and the thesis's own mesh study \
    changes its velocity by 6.5 % between its two finest meshes (Table 7.5)";

fn by_mode(ds: &[Damper], m: Mode) -> &Damper {
    ds.iter().find(|d| d.mode == m).unwrap_or(&ds[0])
}

pub(super) fn damper_section(ch: &mut Chapter<'_>, ds: &[Damper]) -> Result<()> {
    let t71 = CsvTable::read(&ch.dataset("thesis.table_7_1_damper_geometry")?)?;
    let mut sec = Section::new("dampers", "The three dampers (Table 7.1) and what each mode means");
    let mut t = Table::new(
        "Table 7.1: damper dimensions [mm] (as printed)",
        &["parameter", "symbol", "Model-Shear", "Model-Flow", "Model-Mixed"],
    );
    for r in &t71.rows {
        t.row(r.iter().take(5).map(Cell::text).collect());
    }
    sec.table(t);
    sec.para(
        "The thesis names three dampers but does not say how the fluid passes the piston in each. mrlab reads \
        them as the textbook modes, with Table 7.1's dimensions, and states every added dimension (the thesis's 32 mm \
        bore of Tables 4.2 and 5.2, its only stated rod, 5 mm, from Table 4.2):",
    );
    let mut m = Table::new(
        "mrlab's reading of the three modes (the files datasets/params/ch7/*.toml)",
        &[
            "damper",
            "how the fluid passes the piston",
            "gap radii [mm]",
            "displaced area [mm²]",
            "pressure acts on [mm²]",
            "wall motion across the gap",
        ],
    );
    for d in ds {
        let g = d.geometry;
        let how = match d.mode {
            Mode::Shear => {
                "through ports in the piston (no resistance): no pressure difference; the gap between piston and \
                    cylinder carries Couette flow only"
            }
            Mode::Flow => {
                "through a 1 mm annular channel around a 20 mm core inside a piston sealed in the bore (chapter 4's \
                    'channel through the piston head')"
            }
            Mode::Mixed => {
                "through the 1 mm gap between the sealed piston and the cylinder: Couette + Poiseuille (the chapter-5 \
                    rig damper)"
            }
        };
        let area = match d.mode {
            Mode::Shear => 0.0,
            Mode::Flow => d.displaced_area_m2(),
            Mode::Mixed => std::f64::consts::PI * (g.gap_inner_radius_m.powi(2) - g.rod_radius_m.powi(2)),
        };
        m.row(vec![
            Cell::text(&d.name),
            Cell::text(how),
            Cell::text(format!(
                "{}-{}",
                fmt_sig(g.gap_inner_radius_m * 1e3, 3),
                fmt_sig((g.gap_inner_radius_m + g.gap_m) * 1e3, 3)
            )),
            Cell::sig(d.displaced_area_m2() * 1e6, 4),
            Cell::sig(area * 1e6, 4),
            Cell::text(if d.mode == Mode::Flow {
                "none (both walls are the piston's)"
            } else {
                "the cylinder moves at −v relative to the piston"
            }),
        ]);
    }
    sec.table(m);
    sec.equation(
        "x = X cos ωt (7.7),   Q = (A_bore − A_rod) v,   F = Δp A_face − (p_acc − p_atm) A_rod − F_wall,   Δp \
        = −Σ G_k L_k − ρ L dŪ/dt − K ρ Ū|Ū|/2",
        "(damper)",
    );
    sec.para(
        "The gap's active (magnetised) and inactive lengths are in series with the same flow rate; here the whole \
        30 mm gap is active, as in the thesis's CFD set-up (its non-Newtonian region is the whole gap). The \
        compression chamber is held by a gas-charged accumulator (1.0 MPa absolute at mid-stroke, 20 cm³, polytropic \
        index 1.4: mrlab's choice; a monotube damper needs one and the thesis's CFD domain has none); its pressure on \
        the rod makes the compression-stroke force larger than the rebound force, the asymmetry section 7.3.6 \
        describes.",
    );
    sec.push(Block::Note(vec![Inline::Text(
        "Why the mode reading matters: a pure shear-mode gap of these dimensions yields a force of about 10 N at 0.4 A \
            (τ_y × piston surface = 3528 Pa × 2.8 × 10⁻³ m²), while the rig damper the thesis calls shear-mode and \
            validates in section 7.3.3 gives 92.6-161.2 N. Forces of that size need the displaced fluid to pass \
            through the gap: the validated 'shear-mode' damper is, physically, mrlab's mixed mode. Its claims are \
            compared with both readings below.".into(),
    )]));

    // Table 7.6 against eq. 7.2
    let t76 = CsvTable::read(&ch.dataset("thesis.table_7_6_flux_yield")?)?;
    let field = &by_mode(ds, Mode::Mixed).fluid.field;
    let mut y = Table::new(
        "Table 7.6: flux density (FEMM) and yield stress, against eq. 7.2 evaluated at the printed flux density",
        &["current [A]", "B [T] (as printed)", "τ_y [Pa] (as printed)", "eq. 7.2 at B [Pa]", "difference"],
    );
    for r in &t76.rows {
        let (Some(i), Some(b), Some(ty)) = (
            r.first().and_then(|v| v.parse::<f64>().ok()),
            r.get(1).and_then(|v| v.parse::<f64>().ok()),
            r.get(2).and_then(|v| v.parse::<f64>().ok()),
        ) else {
            continue;
        };
        let e = field.yield_of_flux_pa(b);
        // d ln τ_y / d ln B of eq. 7.2 at the printed B (central difference)
        let log_slope =
            (field.yield_of_flux_pa(b * (1.0 + 1e-6)) - field.yield_of_flux_pa(b * (1.0 - 1e-6))) / (2e-6 * e);
        y.row(vec![
            Cell::sig(i, 2),
            Cell::sig(b, 3),
            Cell::sig(ty, 4),
            Cell::sig(e, 5),
            Cell::text(format!("{:+.2} %", (e / ty - 1.0) * 100.0)),
        ]);
        let text = r.get(2).cloned().unwrap_or_default();
        ch.cell_as(
            Agreement::Consistent,
            &format!("t7.6.tau_y_{}A", fmt_sig(i, 2).replace('.', "p")),
            "7.3.1",
            "yield stress from eq. 7.2 at the printed flux density",
            "Pa",
            &format!("{i} A, B = {b} T"),
            &text,
            e,
            printed_precision_rel(&text).unwrap_or(0.0)
                + log_slope * printed_precision_rel(r.get(1).map_or("", String::as_str)).unwrap_or(0.0),
            "Table 7.6's yield stress against eq. 7.2 at Table 7.6's flux density: the thesis against itself \
                (tolerance, relative: half a unit of τ_y's last printed digit, plus half a unit of B's times d ln τ_y \
                / d ln B of eq. 7.2 at that B)",
            "dampers",
        );
    }
    sec.table(y);
    sec.para(
        "The flux density enters as Table 7.6 prints it (300 turns of 30 AWG in the FEMM model, Table 7.1's \
        note), interpolated linearly in current. The chapter-5 rig damper has 900 turns of 24 AWG (Table 5.2's note): \
        three times the ampere-turns, so its gap field, and its yield stress, would be higher than Table 7.6's. The \
        chapter-6 magnetostatic solver is where that belongs; until then Table 7.6 is used, as the issue allows.",
    );
    ch.sections.push(sec);
    Ok(())
}

struct Grid {
    /// (mode, f, i) -> simulation at the default amplitude
    runs: Vec<(Mode, f64, f64, Simulation)>,
}

impl Grid {
    fn get(&self, m: Mode, f: f64, i: f64) -> Option<&Simulation> {
        self.runs.iter().find(|r| r.0 == m && (r.1 - f).abs() < 1e-9 && (r.2 - i).abs() < 1e-9).map(|r| &r.3)
    }
}

pub(super) fn results_sections(ch: &mut Chapter<'_>, ds: &[Damper]) -> Result<()> {
    let mut runs = Vec::new();
    for d in ds {
        for &f in &FREQUENCIES_HZ {
            for &i in &CURRENTS_A {
                runs.push((d.mode, f, i, sim(d, f, i, AMPLITUDE_M)?));
            }
        }
    }
    let grid = Grid { runs };
    frequency_section(ch, &grid)?;
    let length = length_section(ch, by_mode(ds, Mode::Mixed))?;
    modes_section(ch, ds, &grid)?;
    claims(ch, ds, &grid, length)?;
    Ok(())
}

fn frequency_section(ch: &mut Chapter<'_>, grid: &Grid) -> Result<()> {
    let mut sec =
        Section::new("frequency", "Force against time and the influence of frequency (section 7.3.4, Figure 7.11)");
    sec.para(
        "The mixed-mode damper (the chapter-5 rig damper, the one the thesis validates) driven at X = 10 mm. The \
        peak forces are given as the mean of the rebound and compression peaks, which removes the accumulator's gas \
        force; the thesis's CFD has no gas.",
    );
    let mut pt = XyPlot::new("Force against time, mixed mode, 0.4 A, X = 10 mm", "time [s]", "force [N]");
    for (k, &f) in FREQUENCIES_HZ.iter().enumerate() {
        let Some(s) = grid.get(Mode::Mixed, f, 0.4) else { continue };
        let n = s.samples.len() / 2;
        pt.add(
            format!("{f} Hz"),
            s.samples[n..].iter().map(|p| (p.t_s - s.samples[n].t_s, p.force_n)).collect(),
            Style::Line,
            k,
        );
    }
    sec.figure(
        "fig-7-11",
        pt.render()?,
        "Figure 7.11 (mrlab): force against time over one cycle at 1-3 Hz, 0.4 A, \
        mixed mode (time from the top of the stroke).",
    );
    let mut t = Table::new(
        "Peak force [N] (mean of rebound and compression peaks), mixed mode, X = 10 mm",
        &["current [A]", "1 Hz", "1.5 Hz", "2 Hz", "2.5 Hz", "3 Hz", "3 Hz / 1 Hz"],
    );
    for &i in &CURRENTS_A {
        let mut row = vec![Cell::sig(i, 2)];
        for &f in &FREQUENCIES_HZ {
            row.push(grid.get(Mode::Mixed, f, i).map_or(Cell::text("–"), |s| Cell::sig(s.peak_force_symmetric_n(), 4)));
        }
        let r = grid
            .get(Mode::Mixed, 3.0, i)
            .zip(grid.get(Mode::Mixed, 1.0, i))
            .map_or(f64::NAN, |(a, b)| a.peak_force_symmetric_n() / b.peak_force_symmetric_n());
        row.push(Cell::sig(r, 3));
        t.row(row);
    }
    sec.table(t);
    let (a, b) = (
        grid.get(Mode::Mixed, 2.5, 0.4).map_or(f64::NAN, Simulation::peak_force_symmetric_n),
        grid.get(Mode::Mixed, 3.0, 0.4).map_or(f64::NAN, Simulation::peak_force_symmetric_n),
    );
    sec.para(format!(
        "The force grows with frequency through its viscous part only; the yield part does not depend on velocity, so \
            the growth flattens: 2.5 Hz and 3 Hz differ by {} % at 0.4 A, as section 7.3.4 observes ('very close to \
            each other').",
        fmt_sig((b / a - 1.0) * 100.0, 2)
    ));
    ch.sections.push(sec);
    Ok(())
}

/// (F35/F15 with the whole gap active, F35/F15 with a 35 mm gap whose active part varies)
fn length_section(ch: &mut Chapter<'_>, mixed: &Damper) -> Result<(f64, f64)> {
    let mut sec = Section::new("gap-length", "Effective gap length 15-35 mm (section 7.3.5, Figure 7.12)");
    sec.para(
        "Two readings of 'varying the length of the annular gap': (a) the whole gap is active and its length \
        changes (a longer piston), (b) the piston is 35 mm long and its magnetised part changes, the rest carrying the \
        off-state fluid. Mixed mode, 0.4 A, 2 Hz, X = 10 mm.",
    );
    let mut t = Table::new(
        "Peak force [N] against the active gap length",
        &[
            "active length [mm]",
            "(a) whole gap active",
            "(b) 35 mm gap, active part",
            "(a) relative to 15 mm",
            "(b) relative to 15 mm",
        ],
    );
    let mut pl = XyPlot::new(
        "Peak force against active gap length, mixed mode, 0.4 A, 2 Hz",
        "active gap length [mm]",
        "peak force [N]",
    );
    let mut fa = Vec::new();
    let mut fb = Vec::new();
    for l in [15.0, 20.0, 25.0, 30.0, 35.0] {
        let mut a = mixed.clone();
        a.geometry.gap_length_m = l * 1e-3;
        a.geometry.active_length_m = l * 1e-3;
        let mut b = mixed.clone();
        b.geometry.gap_length_m = 0.035;
        b.geometry.active_length_m = l * 1e-3;
        fa.push((l, sim(&a, 2.0, 0.4, AMPLITUDE_M)?.peak_force_symmetric_n()));
        fb.push((l, sim(&b, 2.0, 0.4, AMPLITUDE_M)?.peak_force_symmetric_n()));
    }
    for (&(l, a), &(_, b)) in fa.iter().zip(&fb) {
        t.row(vec![
            Cell::sig(l, 2),
            Cell::sig(a, 4),
            Cell::sig(b, 4),
            Cell::sig(a / fa[0].1, 3),
            Cell::sig(b / fb[0].1, 3),
        ]);
    }
    pl.add("(a) whole gap active", fa.clone(), Style::LinePoints, 0);
    pl.add("(b) 35 mm gap, active part varies", fb.clone(), Style::LinePoints, 1);
    sec.table(t);
    sec.figure(
        "fig-7-12",
        pl.render()?,
        "Figure 7.12 (mrlab): peak force against active gap length under the two readings.",
    );
    let ra = fa[4].1 / fa[0].1;
    let rb = fb[4].1 / fb[0].1;
    sec.para(format!(
        "Both parts of the gap force, yield and viscous, grow in proportion to the length, so reading (a) gives nearly \
            35/15 = 2.33 ({}); the inactive remainder of reading (b) adds a constant viscous part and gives {}. The \
            printed 1.72 lies below both.",
        fmt_sig(ra, 3),
        fmt_sig(rb, 3)
    ));
    ch.sections.push(sec);
    Ok((ra, rb))
}

fn modes_section(ch: &mut Chapter<'_>, ds: &[Damper], grid: &Grid) -> Result<()> {
    let mut sec = Section::new("modes", "Comparison of the three modes (section 7.3.6, Figures 7.13-7.14)");
    // force and pressure against time at 2 Hz, 0.4 A
    let mut pf = XyPlot::new("Force against time, 0.4 A, 2 Hz, X = 10 mm", "time [s]", "force [N]");
    let mut pp = XyPlot::new("Chamber pressure against time, 0.4 A, 2 Hz", "time [s]", "pressure (absolute) [MPa]");
    for (k, d) in ds.iter().enumerate() {
        let Some(s) = grid.get(d.mode, 2.0, 0.4) else { continue };
        let n = s.samples.len() / 2;
        let t0 = s.samples[n].t_s;
        pf.add(d.name.clone(), s.samples[n..].iter().map(|p| (p.t_s - t0, p.force_n)).collect(), Style::Line, k);
        pp.add(
            format!("{} rebound chamber", d.name),
            s.samples[n..].iter().map(|p| (p.t_s - t0, p.p_rebound_pa / 1e6)).collect(),
            Style::Line,
            k,
        );
    }
    if let Some(s) = grid.get(Mode::Mixed, 2.0, 0.4) {
        let n = s.samples.len() / 2;
        let t0 = s.samples[n].t_s;
        pp.add(
            "compression chamber (accumulator), all modes",
            s.samples[n..].iter().map(|p| (p.t_s - t0, p.p_compression_pa / 1e6)).collect(),
            Style::Dashed,
            3,
        );
    }
    sec.figure(
        "fig-7-13a",
        pf.render()?,
        "Figure 7.13 (mrlab): force against time for the three dampers at 0.4 A, 2 Hz. The compression half (negative \
            force) is larger by twice the accumulator's gas force on the rod.",
    );
    sec.figure(
        "fig-7-13b",
        pp.render()?,
        "Figure 7.13 (mrlab): rebound-chamber pressure (solid) and the \
        accumulator-held compression-chamber pressure (dashed), 0.4 A, 2 Hz.",
    );
    // energy and Ceq against current
    let mut pe = XyPlot::new("Energy dissipated per cycle, 2 Hz, X = 10 mm", "current I [A]", "energy per cycle [J]");
    let mut pc = XyPlot::new("Equivalent damping against current, 1 and 3 Hz", "current I [A]", "C_eq [N·s/m]");
    let mut t = Table::new(
        "Peak force, energy per cycle and C_eq at 2 Hz, X = 10 mm",
        &[
            "damper",
            "current [A]",
            "peak rebound [N]",
            "peak compression [N]",
            "energy [J]",
            "C_eq [N·s/m]",
            "lowest chamber pressure [kPa]",
        ],
    );
    for (k, d) in ds.iter().enumerate() {
        let pts: Vec<(f64, f64)> =
            CURRENTS_A.iter().filter_map(|&i| grid.get(d.mode, 2.0, i).map(|s| (i, s.energy_per_cycle_j))).collect();
        pe.add(d.name.clone(), pts, Style::LinePoints, k);
        for (j, f) in [1.0, 3.0].into_iter().enumerate() {
            let pts: Vec<(f64, f64)> =
                CURRENTS_A.iter().filter_map(|&i| grid.get(d.mode, f, i).map(|s| (i, s.ceq_n_s_m))).collect();
            pc.add(format!("{} {f} Hz", d.name), pts, if j == 0 { Style::LinePoints } else { Style::Dashed }, k);
        }
        for &i in &CURRENTS_A {
            let Some(s) = grid.get(d.mode, 2.0, i) else { continue };
            t.row(vec![
                Cell::text(&d.name),
                Cell::sig(i, 2),
                Cell::sig(s.peak_rebound_n, 4),
                Cell::sig(s.peak_compression_n, 4),
                Cell::sig(s.energy_per_cycle_j, 4),
                Cell::sig(s.ceq_n_s_m, 4),
                Cell::sig(s.min_pressure_pa / 1e3, 4),
            ]);
        }
    }
    sec.figure(
        "fig-7-14e",
        pe.render()?,
        "Figure 7.14(e) (mrlab): energy dissipated per cycle against current for the three dampers, 2 Hz.",
    );
    sec.figure(
        "fig-7-14",
        pc.render()?,
        "Figure 7.14(a-d) (mrlab): equivalent damping C_eq = E/(π ω X²) against \
        current at 1 Hz (solid with circles) and 3 Hz (dashed): it rises with current and falls with frequency, as the \
        thesis observes.",
    );
    sec.table(t);
    // asymmetry and its source
    let mixed = by_mode(ds, Mode::Mixed);
    let mut a = Table::new(
        "Stroke asymmetry of the mixed-mode damper (0.4 A, 2 Hz) against the accumulator precharge",
        &[
            "precharge [MPa, absolute]",
            "peak rebound [N]",
            "peak compression [N]",
            "difference [N]",
            "2 (p₀ − p_atm) A_rod [N]",
            "lowest pressure [kPa]",
        ],
    );
    for p0 in [0.101_325, 0.5, 1.0, 2.0] {
        let mut d = mixed.clone();
        d.accumulator.precharge_pa = p0 * 1e6;
        let s = sim(&d, 2.0, 0.4, AMPLITUDE_M)?;
        a.row(vec![
            Cell::sig(p0, 3),
            Cell::sig(s.peak_rebound_n, 4),
            Cell::sig(s.peak_compression_n, 4),
            Cell::sig(s.peak_compression_n - s.peak_rebound_n, 3),
            Cell::sig(2.0 * (p0 * 1e6 - d.ambient_pa) * d.rod_area_m2(), 3),
            Cell::sig(s.min_pressure_pa / 1e3, 4),
        ]);
    }
    sec.table(a);
    sec.para(
        "Section 7.3.6 explains the larger compression force by the larger piston area exposed to pressure in the \
        compression stroke. In a monotube damper that area difference is the rod, and what acts on it is the \
        accumulator's gas pressure: the asymmetry is 2 (p₀ − p_atm) A_rod, zero without a precharge, and the precharge \
        must exceed the largest pressure drop, or the rebound chamber cavitates (negative absolute pressure in the \
        first row: the model then warns).",
    );
    ch.sections.push(sec);
    Ok(())
}

fn claims(ch: &mut Chapter<'_>, ds: &[Damper], grid: &Grid, length: (f64, f64)) -> Result<()> {
    let shear = by_mode(ds, Mode::Shear);
    let flow = by_mode(ds, Mode::Flow);
    let mixed = by_mode(ds, Mode::Mixed);
    let g = |m: Mode, f: f64, i: f64| grid.get(m, f, i).map_or(f64::NAN, Simulation::peak_force_symmetric_n);
    let e = |m: Mode, f: f64, i: f64| grid.get(m, f, i).map_or(f64::NAN, |s| s.energy_per_cycle_j);
    // alternative amplitude
    let alt = |d: &Damper, f: f64, i: f64| sim(d, f, i, AMPLITUDE_ALT_M);
    let m3_4 = g(Mode::Mixed, 3.0, 0.4);
    let m3_1 = g(Mode::Mixed, 3.0, 0.1);
    let a_m3_4 = alt(mixed, 3.0, 0.4)?.peak_force_symmetric_n();
    let a_m3_1 = alt(mixed, 3.0, 0.1)?.peak_force_symmetric_n();
    let why_rig = "the thesis's Model-Shear is the validated rig damper; its forces need the displaced fluid to pass \
        the gap, so mrlab computes it as the mixed-mode (sealed piston) damper; peak = mean of rebound and compression \
        peaks (gas offset removed); X = 10 mm";
    // the stroke is ambiguous (Table 7.3: 'stroke length 10 mm'): each claim carries the range over
    // the two readings X = 10 mm and X = 5 mm as its interval, so a claim that holds under one
    // reading only is inconclusive, not reproduced
    const STROKE: &str = "interval: the two readings of Table 7.3's 'stroke length 10 mm' (X = 10 mm or 5 mm)";
    ch.claim_row(
        "c7.max_force_3hz",
        m3_4,
        TOL,
        format!("{why_rig}; at X = 5 mm: {} N; {STROKE}; {TOL_REASON}", fmt_sig(a_m3_4, 4)),
        "frequency",
    );
    ch.with_interval(m3_4, a_m3_4);
    ch.claim_row(
        "c7.max_force_01A",
        m3_1,
        TOL,
        format!("0.1 A at 3 Hz; {why_rig}; at X = 5 mm: {} N; {STROKE}; {TOL_REASON}", fmt_sig(a_m3_1, 4)),
        "frequency",
    );
    ch.with_interval(m3_1, a_m3_1);
    ch.claim_row(
        "c7.length_ratio",
        length.0,
        TOL,
        format!(
            "mixed mode, 0.4 A, 2 Hz: whole gap active (reading a); with a 35 mm gap whose active part varies \
            (reading b): {}; interval: the two readings; {TOL_REASON}",
            fmt_sig(length.1, 3)
        ),
        "gap-length",
    );
    ch.with_interval(length.0, length.1);
    let (ms, mf) =
        (e(Mode::Mixed, 2.0, 0.4) / e(Mode::Shear, 2.0, 0.4), e(Mode::Mixed, 2.0, 0.4) / e(Mode::Flow, 2.0, 0.4));
    let (a_mixed, a_flow, a_shear) = (alt(mixed, 2.0, 0.4)?, alt(flow, 2.0, 0.4)?, alt(shear, 2.0, 0.4)?);
    let reading = "textbook modes on Table 7.1's dimensions (shear: ports bypass the gap; flow: channel through the \
        piston; mixed: sealed piston), 2 Hz, X = 10 mm";
    ch.claim_row(
        "c7.energy_mixed_vs_shear",
        ms,
        TOL,
        format!("{reading}; a pure shear gap dissipates little, so the ratio is large; {STROKE}; {TOL_REASON}"),
        "modes",
    );
    ch.with_interval(ms, a_mixed.energy_per_cycle_j / a_shear.energy_per_cycle_j);
    ch.claim_row(
        "c7.energy_mixed_vs_flow",
        mf,
        TOL,
        format!(
            "{reading}; the flow channel's smaller circumference (20 mm core) needs more pressure than the 30 mm \
            piston's gap; {STROKE}; {TOL_REASON}"
        ),
        "modes",
    );
    ch.with_interval(mf, a_mixed.energy_per_cycle_j / a_flow.energy_per_cycle_j);
    for (id, m, a5) in [
        ("c7.force_mixed", Mode::Mixed, &a_mixed),
        ("c7.force_flow", Mode::Flow, &a_flow),
        ("c7.force_shear", Mode::Shear, &a_shear),
    ] {
        let v = g(m, 2.0, 0.4);
        let a5 = a5.peak_force_symmetric_n();
        ch.claim_row(
            id,
            v,
            TOL,
            format!(
                "0.4 A assumed (the condition says 2 Hz only); {reading}; at X = 5 mm: {} N; {STROKE}; {TOL_REASON}",
                fmt_sig(a5, 4)
            ),
            "modes",
        );
        ch.with_interval(v, a5);
    }
    let r10 = g(Mode::Mixed, 2.0, 0.4) / g(Mode::Shear, 2.0, 0.4);
    ch.claim_row(
        "c7.mixed_over_shear",
        r10,
        TOL,
        format!("peak-force ratio, {reading}; {STROKE}; {TOL_REASON}"),
        "modes",
    );
    ch.with_interval(r10, a_mixed.peak_force_symmetric_n() / a_shear.peak_force_symmetric_n());

    // sensitivity: which reading gives the printed number
    let mut sec = Section::new("readings", "The claims under each plausible reading");
    sec.para(
        "Each of mrlab's choices where the thesis is silent, and what the claims become under the alternatives. A \
        cell within 5 % of the printed value is marked ✓.",
    );
    let mut t = Table::new(
        "Claims under the alternative readings",
        &[
            "claim",
            "printed",
            "mrlab default",
            "X = 5 mm",
            "bi-viscous, μ_pre = 1000 μ_p",
            "rod 8 mm",
            "no inertia or losses",
        ],
    );
    type Variant = Box<dyn Fn(&Damper) -> Damper>;
    let variants: Vec<(&str, Variant, f64)> = vec![
        ("default", Box::new(|d: &Damper| d.clone()), AMPLITUDE_M),
        ("x5", Box::new(|d: &Damper| d.clone()), AMPLITUDE_ALT_M),
        (
            "biviscous",
            Box::new(|d: &Damper| {
                let mut x = d.clone();
                let mu = x.viscosity_pa_s();
                x.fluid.law = mrlab_flow::fluid::Law::BiViscous {
                    yield_stress_pa: 0.0,
                    plastic_viscosity_pa_s: mu,
                    pre_yield_viscosity_pa_s: 1000.0 * mu,
                };
                x
            }),
            AMPLITUDE_M,
        ),
        (
            "rod8",
            Box::new(|d: &Damper| {
                let mut x = d.clone();
                x.geometry.rod_radius_m = 0.004;
                x
            }),
            AMPLITUDE_M,
        ),
        (
            "nolosses",
            Box::new(|d: &Damper| {
                let mut x = d.clone();
                x.effects.inertia = false;
                x.effects.minor_loss_coefficient = 0.0;
                x
            }),
            AMPLITUDE_M,
        ),
    ];
    type Eval = fn(&[Simulation; 6]) -> f64;
    let rows: Vec<(&str, &str, Eval)> = vec![
        ("c7.max_force_3hz (mixed, 3 Hz, 0.4 A)", "190.25", |s| s[0].peak_force_symmetric_n()),
        ("c7.max_force_01A (mixed, 3 Hz, 0.1 A)", "110.2", |s| s[1].peak_force_symmetric_n()),
        ("c7.force_mixed (2 Hz, 0.4 A)", "490", |s| s[2].peak_force_symmetric_n()),
        ("c7.force_flow", "270", |s| s[3].peak_force_symmetric_n()),
        ("c7.force_shear", "160", |s| s[4].peak_force_symmetric_n()),
        ("c7.energy_mixed_vs_shear", "2.95", |s| s[2].energy_per_cycle_j / s[4].energy_per_cycle_j),
        ("c7.energy_mixed_vs_flow", "1.78", |s| s[2].energy_per_cycle_j / s[3].energy_per_cycle_j),
        ("c7.mixed_over_shear", "3", |s| s[2].peak_force_symmetric_n() / s[4].peak_force_symmetric_n()),
        ("reading 'thesis shear = mrlab mixed': force_shear", "160", |s| s[2].peak_force_symmetric_n()),
    ];
    let mut sims: Vec<[Simulation; 6]> = Vec::new();
    for (_, f, x) in &variants {
        let (sm, fm, hm) = (f(mixed), f(flow), f(shear));
        sims.push([
            sim(&sm, 3.0, 0.4, *x)?,
            sim(&sm, 3.0, 0.1, *x)?,
            sim(&sm, 2.0, 0.4, *x)?,
            sim(&fm, 2.0, 0.4, *x)?,
            sim(&hm, 2.0, 0.4, *x)?,
            sim(&hm, 2.0, 0.1, *x)?,
        ]);
    }
    for (name, printed, ev) in &rows {
        let p: f64 = printed.parse().unwrap_or(f64::NAN);
        let mut row = vec![Cell::text(*name), Cell::text(*printed)];
        for s in &sims {
            let v = ev(s);
            let ok = ((v - p) / p).abs() <= TOL;
            row.push(Cell::class(format!("{}{}", fmt_sig(v, 4), if ok { " ✓" } else { "" }), "num"));
        }
        t.row(row);
    }
    sec.table(t);
    let flow_dev = |v: f64| fmt_sig((v / 270.0 - 1.0) * 100.0, 2);
    let (dev10, dev5) = (flow_dev(g(Mode::Flow, 2.0, 0.4)), flow_dev(a_flow.peak_force_symmetric_n()));
    sec.para(format!(
        "The flow-mode force at 2 Hz is the one printed number a reading comes close to: {dev10} % from \
        it at X = 10 mm, {dev5} % at X = 5 mm, so its verdict is inconclusive (the thesis's stroke decides it, and the \
        flow channel's layout is mrlab's reading of Table 7.1). No reading brings the mixed and shear numbers, or the \
        ratios between the modes, near the printed ones: the thesis's Model-Shear forces (validated on the rig) are \
        those of a damper whose fluid passes the gap, and its Model-Mixed force of 490 N would need about twice the \
        pressure the same gap gives. The printed mode comparison cannot be recomputed from Table 7.1 without the port \
        and channel layout the thesis does not give."
    ));
    ch.sections.push(sec);
    ch.findings.push(format!(
        "Mode comparison at 2 Hz, 0.4 A, under mrlab's readings (X = 10 mm, the mode layouts of the 'dampers' \
            section): mixed {} N, flow {} N, shear {} N (printed 490, 270, 160). The flow-mode force is {} % from the \
            printed value at X = 10 mm and {} % at X = 5 mm (inconclusive); a pure shear gap of Table 7.1's dimensions \
            gives only about 10 N under either reading, so the thesis's validated 'shear-mode' damper must force its \
            fluid through the gap.",
        fmt_sig(g(Mode::Mixed, 2.0, 0.4), 4),
        fmt_sig(g(Mode::Flow, 2.0, 0.4), 4),
        fmt_sig(g(Mode::Shear, 2.0, 0.4), 3),
        dev10,
        dev5
    ));
    Ok(())
}
