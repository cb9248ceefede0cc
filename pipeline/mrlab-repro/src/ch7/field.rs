//! Section 7.3.1: the flux density in the gap from mrlab's own magnetostatic solver (the
//! chapter-6 solver, `mrlab-magnetics`) against Table 7.6, under the thesis's two statements
//! about the cylinder.

use mrlab_core::results::Agreement;
use mrlab_magnetics::piston::MaterialSpec;
use mrlab_magnetics::solve::SolveSettings;
use mrlab_report::plot::{Heatmap, Style, XyPlot};
use mrlab_report::{Cell, Section, Table, fmt_sig};

use crate::chapter::Chapter;
use crate::{ReproError, Result};
use mrlab_core::table::CsvTable;

pub(super) fn section(ch: &mut Chapter<'_>, ds: &[mrlab_flow::damper::Damper]) -> Result<()> {
    let files = ch.dataset_files("params.ch7")?;
    let f = files
        .iter()
        .find(|p| p.file_name().is_some_and(|n| n == "piston.toml"))
        .ok_or_else(|| ch.ctx.missing("params.ch7", "no piston.toml"))?;
    let piston = mrlab_magnetics::piston::read(f).map_err(ReproError::from)?;
    let t76 = CsvTable::read(&ch.dataset("thesis.table_7_6_flux_yield")?)?;
    let mut printed: Vec<(f64, String)> =
        t76.rows.iter().filter_map(|r| Some((r.first()?.parse::<f64>().ok()?, r.get(1)?.clone()))).collect();
    printed.sort_by(|a, b| a.0.total_cmp(&b.0));
    let mut sec = Section::new(
        "field",
        "Flux density in the gap: mrlab's magnetostatic solver against Table 7.6 (section 7.3.1)",
    );
    sec.para(
        "The thesis takes the gap's flux density from FEMM (Table 7.6, 300 turns) and treats the whole 30 mm gap \
        as magnetised. mrlab solves the same piston (datasets/params/ch7/piston.toml: Table 7.1's dimensions, SAE 1018 \
        piston with FEMM's B-H curve, MRF-132DG by Carlson's law at 32 % iron) with its own axisymmetric \
        finite-element solver (first-order triangles on an interface-fitted mesh, Newton iterations on the B-H curves; \
        `mrlab magnetics solve`). The thesis states the cylinder two ways: steel of relative permeability 2000 (Table \
        7.2) and stainless steel, 'least magnetic permeability' (section 7.2.1); both are solved, with a SAE 1018 wall \
        as a third reading.",
    );
    let s = SolveSettings::default();
    let mut mesh = piston.default_mesh();
    // mesh study at 0.4 A on the default reading
    let mut mt = Table::new(
        "Mesh study: mean |B| over the poles at 0.4 A (cylinder μ_r = 2000)",
        &["largest element in the device [mm]", "triangles", "B [T]", "Newton iterations"],
    );
    let mut studied = Vec::new();
    for h in [0.4e-3, 0.28e-3, 0.2e-3, 0.14e-3] {
        let mut m = mesh;
        m.h_fine_m = h;
        let fld = piston.field(0.4, &m, &s).map_err(ReproError::from)?;
        mt.row(vec![
            Cell::sig(h * 1e3, 3),
            Cell::int(fld.elements),
            Cell::sig(fld.gap_b_poles_t, 5),
            Cell::int(fld.iterations),
        ]);
        studied.push(fld.gap_b_poles_t);
    }
    let mesh_change = (studied[3] / studied[2] - 1.0).abs();
    sec.para(format!(
        "The mesh study (below) moves the gap field by {:.2} % from the 0.2 mm mesh used here to a 0.14 mm mesh.",
        mesh_change * 100.0
    ));
    mesh.h_fine_m = 0.2e-3;
    let readings: Vec<(&str, MaterialSpec)> = vec![
        ("steel, μ_r = 2000 (Table 7.2)", MaterialSpec::RelativePermeability(2000.0)),
        ("stainless (non-magnetic, section 7.2.1)", MaterialSpec::Named("stainless".into())),
        ("SAE 1018", MaterialSpec::Named("sae1018".into())),
    ];
    let mut t = Table::new(
        "Flux density in the gap [T]: Table 7.6 against mrlab's solver (mean |B| on the gap centreline over the two 2 \
            mm poles, and over the whole 30 mm piston)",
        &[
            "current [A]",
            "Table 7.6",
            "μ_r 2000: poles",
            "μ_r 2000: piston",
            "stainless: poles",
            "SAE 1018: poles",
            "τ_y at the poles, μ_r 2000 [Pa]",
        ],
    );
    let mut profile_plot = XyPlot::new(
        "Figure 7.6 (mrlab): |B| along the gap centreline, cylinder μ_r = 2000",
        "position along the piston [mm]",
        "|B| [T]",
    );
    let currents: Vec<f64> = printed.iter().map(|p| p.0).collect();
    // the three readings in parallel (results in reading order)
    let results: Vec<Vec<mrlab_magnetics::piston::Field>> = crate::chapter::par_map(&readings, |(_, m)| {
        let mut p = piston.clone();
        p.cylinder = vec![(piston.cylinder[0].0, m.clone())];
        Ok(p.fields(&currents, &mesh, &s)?)
    })?;
    let eq72 = mrlab_flow::fluid::eq_7_2_pa;
    for (k, (i, text)) in printed.iter().enumerate() {
        let d = &results[0][k];
        t.row(vec![
            Cell::sig(*i, 2),
            Cell::text(text),
            Cell::sig(d.gap_b_poles_t, 4),
            Cell::sig(d.gap_b_piston_t, 4),
            Cell::sig(results[1][k].gap_b_poles_t, 4),
            Cell::sig(results[2][k].gap_b_poles_t, 4),
            Cell::sig(eq72(d.gap_b_poles_t), 4),
        ]);
        ch.cell_as(
            Agreement::Reproduced,
            &format!("t7.6.b_{}A", fmt_sig(*i, 2).replace('.', "p")),
            "7.3.1",
            "flux density in the gap (mean over the poles), mrlab's magnetostatic solver",
            "T",
            &format!("{i} A, 300 turns, cylinder μ_r = 2000"),
            text,
            d.gap_b_poles_t,
            0.05,
            format!(
                "mrlab's axisymmetric FEM on Table 7.1's piston; over the whole piston length {} T; with a stainless \
                    cylinder {} T (tolerance 5 %: the B-H data, FEMM's and Carlson's curves, not the thesis's figure \
                    6.3; the value moves by {:.2} % from this mesh (0.2 mm) to a 0.14 mm one)",
                fmt_sig(d.gap_b_piston_t, 3),
                fmt_sig(results[1][k].gap_b_poles_t, 3),
                mesh_change * 100.0
            ),
            "field",
        );
        if *i <= 0.4 + 1e-9 {
            profile_plot.add(
                format!("{i} A"),
                d.gap_profile.iter().map(|(z, b)| (z * 1e3, *b)).collect(),
                Style::Line,
                k,
            );
        }
    }
    sec.table(mt);
    sec.table(t);
    sec.figure(
        "fig-7-6",
        profile_plot.render()?,
        "Flux density along the gap centreline at 0.1-0.4 A (mrlab's solver, cylinder μ_r = 2000): the field crosses \
            the gap at the two 2 mm flanges (poles) and is weak along the 26 mm coil.",
    );
    let (fm, rs, zs, z) = piston.field_map(0.4, &mesh, &s, 121).map_err(ReproError::from)?;
    let hm = Heatmap::field_map("|B| at 0.4 A, cylinder μ_r = 2000", &rs, &zs, z);
    sec.figure(
        "fig-7-5",
        hm.render()?,
        format!(
            "Figure 7.5 (mrlab): flux density magnitude in the piston, gap and cylinder at 0.4 A (largest |B| in the \
                piston steel {} T; flux across one pole {} Wb; leakage {} %).",
            fmt_sig(fm.b_max_steel_t, 3),
            fmt_sig(fm.gap_flux_wb, 3),
            fmt_sig(fm.leakage * 100.0, 3)
        ),
    );
    let ratio = results[0].last().map_or(f64::NAN, |f| f.gap_b_poles_t)
        / results[0].first().map_or(f64::NAN, |f| f.gap_b_poles_t);
    sec.para(format!(
        "No reading reproduces Table 7.6. Its flux density grows by {} from 0.1 to 0.5 A; a circuit whose steel is far \
            from saturation grows almost in proportion to the current (mrlab: {} with the μ_r = 2000 cylinder). Table \
            7.6's field is also spread over the whole gap, where the solved field is concentrated at the flanges: \
            mrlab's chapter-7 damper keeps Table 7.6 and the thesis's 30 mm active length, so that its forces answer \
            the thesis's set-up; with the solved field the active length would be the two poles.",
        fmt_sig(
            printed.last().map_or(f64::NAN, |p| p.1.parse::<f64>().unwrap_or(f64::NAN))
                / printed.first().map_or(f64::NAN, |p| p.1.parse::<f64>().unwrap_or(f64::NAN)),
            3
        ),
        fmt_sig(ratio, 3)
    ));
    // what the solved field does to the force: the mixed damper with the FEM pole field over
    // the two 2 mm poles (the rest of the gap off-state) against Table 7.6 over the whole gap
    if let Some(mixed) = ds.iter().find(|d| d.mode == mrlab_flow::damper::Mode::Mixed) {
        let mut coupled = mixed.clone();
        coupled.fluid.field.current_a = currents.clone();
        coupled.fluid.field.flux_density_t = results[0].iter().map(|f| f.gap_b_poles_t).collect();
        coupled.geometry.active_length_m = 2.0 * (piston.piston_length_m - piston.coil_length_m) / 2.0;
        let mut ft = Table::new(
            "Peak force of the mixed-mode damper at 2 Hz, X = 10 mm [N]: Table 7.6's field over the whole 30 mm gap \
                (the thesis's set-up, used on this page) against the solved field over the two 2 mm poles",
            &["current [A]", "Table 7.6, 30 mm active", "solved field, 4 mm active", "ratio"],
        );
        for &i in currents.iter().filter(|i| **i <= 0.4 + 1e-9) {
            let a = super::sim(mixed, 2.0, i, super::AMPLITUDE_M)?.peak_force_symmetric_n();
            let b = super::sim(&coupled, 2.0, i, super::AMPLITUDE_M)?.peak_force_symmetric_n();
            ft.row(vec![Cell::sig(i, 2), Cell::sig(a, 4), Cell::sig(b, 4), Cell::sig(b / a, 3)]);
        }
        sec.table(ft);
        sec.para(
            "With the field where the solver puts it, most of the gap carries the off-state fluid and the \
            controllable part of the force shrinks: the yield force scales with the magnetised length, which the \
            thesis's set-up takes as the whole gap. The printed chapter-7 forces and the rig's are closer to the \
            whole-gap reading. The rig damper itself (Table 5.2) has 900 turns but a non-magnetic cylinder, for which \
            the solved field is far lower still (the stainless column above, at a third of its ampere-turns): with \
            these B-H curves (FEMM's SAE 1018, Carlson's law for the fluid: mrlab's choices, the thesis shows its \
            curves only as Figure 6.3) the thesis's field, its geometry and its measured forces do not describe one \
            damper, and this page keeps the thesis's set-up so that each printed number is answered on its own terms.",
        );
    }
    ch.findings.push(format!(
        "mrlab's magnetostatic solver, with FEMM's SAE 1018 curve and Carlson's MR-fluid law (mrlab's material \
            choices), gives {} T over the poles at 0.4 A for the Table 7.1 piston (Table 7.6: 0.14 T), concentrated at \
            the 2 mm flanges; with the stainless cylinder the text also describes, {} T.",
        fmt_sig(results[0].get(3).map_or(f64::NAN, |f| f.gap_b_poles_t), 3),
        fmt_sig(results[1].get(3).map_or(f64::NAN, |f| f.gap_b_poles_t), 3)
    ));
    ch.sections.push(sec);
    Ok(())
}
