//! The independent code: GetDP (with Gmsh's unstructured mesh) on the chapter-7 piston with
//! linear materials, recorded by `peers/ch6/run.sh`, against mrlab's solver on the same case.

use mrlab_core::results::Agreement;
use mrlab_magnetics::solve::SolveSettings;
use mrlab_report::{Cell, Section, Table, fmt_sig};

use super::mag;
use crate::Result;
use crate::chapter::Chapter;
use crate::tables::CsvTable;

/// Element size of mrlab's solve for the comparison [m] (GetDP's run used 0.1 mm as well).
const H_M: f64 = 0.1e-3;

pub(super) fn section(ch: &mut Chapter<'_>) -> Result<()> {
    let files = ch.dataset_files("params.ch6")?;
    let f = files.iter().find(|p| p.file_name().is_some_and(|n| n == "getdp_linear.toml")).ok_or_else(|| ch.ctx.missing("params.ch6", "no getdp_linear.toml"))?;
    let piston = mrlab_magnetics::piston::read(f).map_err(mag)?;
    let t = CsvTable::read(&ch.dataset("peers.ch6.getdp")?)?;
    let mut mesh = piston.default_mesh();
    mesh.h_fine_m = H_M;
    let fld = piston.field(0.4, &mesh, &SolveSettings::default()).map_err(mag)?;
    let mut sec = Section::new("peer", "An independent code: GetDP on the piston with linear materials");
    sec.para(format!(
        "The same case in GetDP ({}, with Gmsh {}): peers/ch6/piston.geo states the chapter-7 piston independently (OpenCASCADE rectangles fragmented so every interface is a mesh edge, an unstructured Frontal-Delaunay mesh of {} first-order triangles, 0.1 mm in the device), peers/ch6/piston.pro the axisymmetric weak form in the flux function with linear materials (core μ_r 1000, fluid 5, cylinder 2000; 300 turns at 0.4 A); peers/ch6/run.sh runs both and records the result (not in CI). mrlab solves datasets/params/ch6/getdp_linear.toml on its tensor mesh at 0.1 mm ({} triangles). The issue's bound for linear materials is 0.1 % on the gap field.",
        t.cell(0, "getdp_version").unwrap_or("?"),
        t.cell(0, "gmsh_version").unwrap_or("?"),
        t.cell(0, "triangles").unwrap_or("?"),
        fld.elements
    ));
    let mut tab = Table::new("GetDP against mrlab (chapter-7 piston, linear materials, 0.4 A)", &["quantity", "GetDP", "mrlab", "difference [%]", "tolerance [%]"]);
    for (id, name, unit, col, v, tol) in [
        ("t6.peer.getdp.gap_b", "mean |B| over the poles on the gap centreline", "T", "gap_b_poles_t", fld.gap_b_poles_t, 0.001),
        ("t6.peer.getdp.pole_flux", "flux across one pole", "Wb", "pole_flux_wb", fld.gap_flux_wb, 0.002),
        ("t6.peer.getdp.energy", "magnetic energy", "J", "energy_j", fld.energy_j, 0.002),
    ] {
        let printed = t.cell(0, col).unwrap_or("").to_string();
        let p: f64 = printed.parse().unwrap_or(f64::NAN);
        tab.row(vec![Cell::text(format!("{name} [{unit}]")), Cell::text(&printed), Cell::sig(v, 6), Cell::sig(100.0 * (v / p - 1.0), 3), Cell::sig(tol * 100.0, 2)]);
        ch.cell_as(
            Agreement::Verified,
            id,
            "6.3",
            &format!("{name}, GetDP against mrlab"),
            unit,
            "chapter-7 piston, linear materials, 0.4 A, 0.1 mm elements in the device",
            &printed,
            v,
            tol,
            format!("an independent FEM code on its own mesh (tolerance {} %: two first-order discretisations at 0.1 mm)", tol * 100.0),
            "peer",
        );
    }
    sec.table(tab);
    ch.findings.push(format!(
        "GetDP and mrlab agree on the linear piston's gap field within {} %.",
        fmt_sig((fld.gap_b_poles_t / t.cell(0, "gap_b_poles_t").and_then(|s| s.parse::<f64>().ok()).unwrap_or(f64::NAN) - 1.0).abs() * 100.0, 2)
    ));
    ch.sections.push(sec);
    Ok(())
}
