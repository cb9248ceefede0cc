//! The independent code: GetDP (with Gmsh's unstructured mesh) on the chapter-7 piston, with
//! linear materials and with the non-linear B-H curves of both the piston and the fluid, first-
//! and second-order elements (recorded by `peers/ch6/run.sh`), against mrlab's solver on the
//! same cases.

use mrlab_core::results::Agreement;
use mrlab_magnetics::piston::{Field, Piston};
use mrlab_magnetics::solve::SolveSettings;
use mrlab_report::{Cell, Section, Table, fmt_sig};

use crate::chapter::Chapter;
use crate::{ReproError, Result};
use mrlab_core::table::CsvTable;

/// One case compared: the geometry file, GetDP's recorded table, ids and bounds.
struct Case<'a> {
    geometry: &'a str,
    dataset: &'a str,
    id: &'a str,
    anchor: &'a str,
    /// Bounds on (gap field, pole flux, energy) for second order (the bounds).
    bounds: [f64; 3],
    condition: &'a str,
}

/// mrlab's fields at every (order, current) row of GetDP's table, on the same element size.
fn solve_rows(piston: &Piston, t: &CsvTable) -> Result<Vec<(usize, f64, Field)>> {
    let orders = t.num("order")?;
    let currents = t.num("current_a")?;
    let h_mm = t.num("h_device_mm")?;
    let mut out = Vec::new();
    for order in [1usize, 2] {
        let rows: Vec<usize> = (0..t.rows.len()).filter(|&r| orders[r] as usize == order).collect();
        let Some(&first) = rows.first() else { continue };
        let mut mesh = piston.default_mesh();
        mesh.h_fine_m = h_mm[first] * 1e-3;
        mesh.order = order;
        let cur: Vec<f64> = rows.iter().map(|&r| currents[r]).collect();
        let fields = piston.fields(&cur, &mesh, &SolveSettings::default()).map_err(ReproError::from)?;
        out.extend(rows.iter().zip(fields).map(|(&r, f)| (r, currents[r], f)));
    }
    Ok(out)
}

const QUANTITIES: [(&str, &str, &str, &str); 3] = [
    ("gap_b", "mean |B| over the poles on the gap centreline", "T", "gap_b_poles_t"),
    ("pole_flux", "flux across one pole", "Wb", "pole_flux_wb"),
    ("energy", "magnetic energy", "J", "energy_j"),
];

fn value(f: &Field, q: &str) -> f64 {
    match q {
        "gap_b" => f.gap_b_poles_t,
        "pole_flux" => f.gap_flux_wb,
        _ => f.energy_j,
    }
}

/// Compares the rows: the table, the largest second-order gap-field difference and the largest
/// |B| in the piston steel.
fn compare(ch: &mut Chapter<'_>, c: &Case<'_>) -> Result<(Table, f64, f64)> {
    let files = ch.dataset_files("params.ch6")?;
    let f = files
        .iter()
        .find(|p| p.file_name().is_some_and(|n| n == c.geometry))
        .ok_or_else(|| ch.ctx.missing("params.ch6", format!("no {}", c.geometry)))?;
    let piston = mrlab_magnetics::piston::read(f).map_err(ReproError::from)?;
    let t = CsvTable::read(&ch.dataset(c.dataset)?)?;
    let solved = solve_rows(&piston, &t)?;
    let orders = t.num("order")?;
    let printed = |r: usize, col: &str| t.cell(r, col).and_then(|v| v.parse::<f64>().ok()).unwrap_or(f64::NAN);
    // each code's own first-order error at this element size: its first-order result against
    // its second-order one on the same mesh (same current)
    let partner = |current: f64| {
        solved
            .iter()
            .find(|(r2, i2, _)| orders[*r2] as usize == 2 && (*i2 - current).abs() < 1e-12)
            .map(|(r2, _, f2)| (*r2, f2))
    };
    let mut tab = Table::new(
        format!("GetDP against mrlab ({})", c.condition),
        &["order", "current [A]", "quantity", "GetDP", "mrlab", "difference [%]", "tolerance [%]", "tolerance from"],
    );
    let mut worst2: f64 = 0.0;
    for (r, current, fld) in &solved {
        let order = orders[*r] as usize;
        for (k, (q, name, unit, col)) in QUANTITIES.iter().enumerate() {
            let g = printed(*r, col);
            let m = value(fld, q);
            let d = m / g - 1.0;
            let (tol, basis) = if order == 2 {
                worst2 = if *q == "gap_b" { worst2.max(d.abs()) } else { worst2 };
                (c.bounds[k], "the issue's bound".to_owned())
            } else if let Some((r2, f2)) = partner(*current) {
                // two first-order discretisations with errors of either sign: their difference is
                // bounded by the sum of each code's own first-order error (P1 against P2)
                let own = (m / value(f2, q) - 1.0).abs() + (g / printed(r2, col) - 1.0).abs();
                if own > c.bounds[k] {
                    (
                        own,
                        format!(
                            "first-order errors: mrlab {} % + GetDP {} %",
                            fmt_sig(100.0 * (m / value(f2, q) - 1.0), 2),
                            fmt_sig(100.0 * (g / printed(r2, col) - 1.0), 2)
                        ),
                    )
                } else {
                    (c.bounds[k], "the issue's bound".to_owned())
                }
            } else {
                (c.bounds[k], "the issue's bound".to_owned())
            };
            tab.row(vec![
                Cell::text(order.to_string()),
                Cell::sig(*current, 2),
                Cell::text(format!("{name} [{unit}]")),
                Cell::text(t.cell(*r, col).unwrap_or("")),
                Cell::sig(m, 6),
                Cell::sig(100.0 * d, 3),
                Cell::sig(tol * 100.0, 2),
                Cell::text(&basis),
            ]);
            ch.cell_as(
                Agreement::Verified,
                &format!("{}.p{order}.{}ma.{q}", c.id, (current * 1000.0).round()),
                "6.3",
                &format!("{name}, GetDP against mrlab, order {order}"),
                unit,
                &format!(
                    "{}, {current} A, order-{order} elements, {} mm in the device",
                    c.condition,
                    t.cell(*r, "h_device_mm").unwrap_or("?")
                ),
                t.cell(*r, col).unwrap_or(""),
                m,
                tol,
                format!("an independent FEM code on its own mesh (tolerance {} %: {basis})", fmt_sig(tol * 100.0, 2)),
                c.anchor,
            );
        }
    }
    let b_steel = solved.iter().map(|s| s.2.b_max_steel_t).fold(0.0, f64::max);
    Ok((tab, worst2, b_steel))
}

pub(super) fn section(ch: &mut Chapter<'_>) -> Result<()> {
    let t = CsvTable::read(&ch.dataset("peers.ch6.getdp")?)?;
    let mut sec = Section::new("peer", "An independent code: GetDP on the piston with linear materials");
    sec.para(format!(
        "The same case in GetDP ({}, with Gmsh {}): peers/ch6/piston.geo states the chapter-7 piston independently \
            (OpenCASCADE rectangles fragmented so every interface is a mesh edge, an unstructured Frontal-Delaunay \
            mesh of {} triangles, 0.1 mm in the device), peers/ch6/piston.pro the axisymmetric weak form in the flux \
            function, here with linear materials (core μ_r 1000, fluid 5, cylinder 2000; 300 turns at 0.4 A), with \
            first-order nodal elements or with the hierarchical second-order edge functions added (BF_Node_2E); \
            peers/ch6/run.sh (through peers/ch6/getdp.py) runs both and records the result (not in CI). mrlab solves \
            datasets/params/ch6/getdp_linear.toml on its tensor mesh at 0.1 mm with 3-node or 6-node triangles, and \
            reads the gap field by integrating its finite-element field along the gap centreline (as GetDP samples its \
            own on 6000 points of the line). The issue's bounds (gap field 0.1 %, flux and energy 0.2 %) hold the \
            second-order solutions; two first-order solutions differ by their discretisation errors, so their \
            tolerance is the larger of the bound and the sum of each code's own first-order error (its first-order \
            result against its second-order one on the same mesh).",
        t.cell(0, "getdp_version").unwrap_or("?"),
        t.cell(0, "gmsh_version").unwrap_or("?"),
        t.cell(0, "triangles").unwrap_or("?"),
    ));
    let (tab, worst_lin, _) = compare(
        ch,
        &Case {
            geometry: "getdp_linear.toml",
            dataset: "peers.ch6.getdp",
            id: "t6.peer.getdp",
            anchor: "peer",
            bounds: [0.001, 0.002, 0.002],
            condition: "chapter-7 piston, linear materials",
        },
    )?;
    sec.table(tab);
    ch.sections.push(sec);
    ch.dataset_files("peers.ch6.bh")?;
    let tn = CsvTable::read(&ch.dataset("peers.ch6.getdp_nl")?)?;
    let (tab, worst_nl, b_steel) = compare(
        ch,
        &Case {
            geometry: "getdp_nonlinear.toml",
            dataset: "peers.ch6.getdp_nl",
            id: "t6.peer.getdp_nl",
            anchor: "peer-nonlinear",
            bounds: [0.002, 0.002, 0.002],
            condition: "chapter-7 piston, non-linear SAE 1018 and MRF-132DG from the same dense tables",
        },
    )?;
    let mut sec = Section::new("peer-nonlinear", "GetDP on the non-linear piston");
    sec.para(format!(
        "The non-linear case: the piston in SAE 1018 and the gap in MRF-132DG, the cylinder linear (μ_r 2000), 0.4 A \
            (the steel below its knee) and 2 A (the core saturated: up to {} T in the steel, in mrlab's solve). Both \
            codes read the same dense B-H tables (datasets/peers/ch6/bh/, written by `mrlab magnetics bh-table` from \
            mrlab's curves: 3000 intervals to 3 T for the steel, 2000 to 2 T for the fluid); mrlab interpolates them \
            with its monotone cubic, GetDP (the same peers/ch6/piston.pro with nonlinear = 1) linearly in B² for ν = \
            H/B and for the energy density, and solves by Newton's method with the exact Jacobian (JacNL: 2 dν/dB² \
            ∇ψ⊗∇ψ/r³) from ψ = 0. Both at {} mm in the device; the issue's bound is 0.2 % on the gap field, and the \
            flux and energy are held to it too; first-order tolerances as above.",
        fmt_sig(b_steel, 3),
        tn.cell(0, "h_device_mm").unwrap_or("?")
    ));
    sec.table(tab);
    ch.sections.push(sec);
    ch.findings.push(format!(
        "With second-order elements GetDP and mrlab agree on the piston's gap field within {} % (linear materials) and \
            {} % (the non-linear steel and fluid from the same dense B-H tables, 0.4 A and 2 A).",
        fmt_sig(worst_lin * 100.0, 2),
        fmt_sig(worst_nl * 100.0, 2)
    ));
    Ok(())
}
