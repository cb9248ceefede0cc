//! Section 6.6.1: the flux density in the gap for the three cylinders of Table 6.1.

use mrlab_magnetics::piston::{Field, MaterialSpec, Piston};
use mrlab_magnetics::solve::SolveSettings;
use mrlab_report::plot::{Style, XyPlot};
use mrlab_report::{Cell, Section, Table, fmt_sig};

use super::{CURRENTS_A, Inputs, par_map};
use crate::chapter::Chapter;
use crate::{ReproError, Result};

/// The three models solved at [`CURRENTS_A`] on the base geometry.
pub(crate) struct Base {
    /// `fields[model][current]`.
    pub fields: Vec<Vec<Field>>,
}

const MODEL_NAMES: [&str; 3] = ["model 1 (aluminium)", "model 2 (SA1018)", "model 3 (SA1018 + aluminium)"];

/// Wall readings of the sensitivity study: (thickness [mm], steel share of model 3's wall); the
/// first models' walls are all aluminium or all SA1018. (1, 0.5) is the shipped model 3.
const WALLS: [(f64, f64); 5] = [(1.0, 0.25), (1.0, 0.5), (1.0, 0.75), (2.0, 0.5), (2.0, 0.75)];

/// Cylinder wall layers from the bore outwards.
type Wall = Vec<(f64, MaterialSpec)>;

fn pct(a: f64, b: f64) -> f64 {
    100.0 * (a / b - 1.0)
}

pub(super) fn section(ch: &mut Chapter<'_>, inp: &Inputs) -> Result<Base> {
    let mut sec =
        Section::new("variants", "Flux density for the three cylinders (section 6.6.1, Table 6.1, Figure 6.6)");
    let m0 = &inp.models[0];
    sec.para(format!(
        "The piston is chapter 5's rig damper (Table 5.2): {} mm piston, {} mm core, {} mm long with a {} mm coil \
            housing and {} mm flanges, {} mm gap, {} turns (section 6.3). Figure 6.2(b)'s dimensions did not survive \
            in the thesis text, so the cylinder keeps Table 5.2's 1 mm wall (outer radius {} mm). Model 1's wall is \
            aluminium, model 2's SA1018, and model 3's composite wall is mrlab's reading of Figure 6.2(c): the same 1 \
            mm split into 0.5 mm SA1018 inside and 0.5 mm aluminium outside. SA1018 takes FEMM's '1018 Steel' B-H \
            curve and MRF-132DG Carlson's law at 32 % iron: the thesis shows its curves only as Figure 6.3. The flux \
            density is the mean |B| on the gap centreline over the two poles (flanges), where the field crosses the \
            gap.",
        fmt_sig(m0.piston_radius_m * 2e3, 3),
        fmt_sig(m0.core_radius_m * 2e3, 3),
        fmt_sig(m0.piston_length_m * 1e3, 3),
        fmt_sig(m0.coil_length_m * 1e3, 3),
        fmt_sig((m0.piston_length_m - m0.coil_length_m) * 0.5e3, 2),
        fmt_sig(m0.gap_m * 1e3, 3),
        m0.turns,
        fmt_sig(m0.outer_radius_m() * 1e3, 3)
    ));
    let s = SolveSettings::default();
    // mesh study on model 3 at 0.4 A
    let m3 = &inp.models[2];
    let mesh = inp.mesh(m3);
    let hs = [0.4e-3, mesh.h_fine_m, 0.2e-3];
    let studied = par_map(&hs, |h| {
        let mut m = mesh;
        m.h_fine_m = *h;
        m3.field(0.4, &m, &s).map_err(ReproError::from)
    })?;
    let mut mt = Table::new(
        "Mesh study: model 3 at 0.4 A",
        &["largest element in the device [mm]", "triangles", "B over the poles [T]", "Newton iterations"],
    );
    for (h, f) in hs.iter().zip(&studied) {
        mt.row(vec![
            Cell::sig(h * 1e3, 3),
            Cell::int(f.elements),
            Cell::sig(f.gap_b_poles_t, 5),
            Cell::int(f.iterations),
        ]);
    }
    let mesh_change = (studied[2].gap_b_poles_t / studied[1].gap_b_poles_t - 1.0).abs();
    sec.para(format!(
        "Mesh: elements of at most {} mm in the device (half the gap, at most 0.3 mm: chapter 6 solves 135 design \
            points and candidates); the gap field moves by {:.2} % from this mesh to a 0.2 mm one (table below), a \
            bound on the mesh error of every flux density in this chapter.",
        fmt_sig(mesh.h_fine_m * 1e3, 2),
        mesh_change * 100.0
    ));
    sec.table(mt);
    let idx = [0usize, 1, 2];
    let fields: Vec<Vec<Field>> = par_map(&idx, |m| {
        inp.models[*m].fields(&CURRENTS_A, &inp.mesh(&inp.models[*m]), &s).map_err(ReproError::from)
    })?;
    let mut t = Table::new(
        "Mean flux density over the poles [T] and the flux returning outside the cylinder (share of the core flux) for \
            the three models",
        &[
            "current [A]",
            "model 1 [T]",
            "model 2 [T]",
            "model 3 [T]",
            "model 2 over model 1 [%]",
            "model 2 over model 3 [%]",
            "outside, model 1 [%]",
            "outside, model 2 [%]",
            "outside, model 3 [%]",
        ],
    );
    let mut plot = XyPlot::new(
        "Figure 6.6(d) (mrlab): flux density in the gap against current",
        "current [A]",
        "mean |B| over the poles [T]",
    );
    for (k, i) in CURRENTS_A.iter().enumerate() {
        let b: Vec<f64> = fields.iter().map(|f| f[k].gap_b_poles_t).collect();
        t.row(vec![
            Cell::sig(*i, 2),
            Cell::sig(b[0], 4),
            Cell::sig(b[1], 4),
            Cell::sig(b[2], 4),
            Cell::sig(pct(b[1], b[0]), 4),
            Cell::sig(pct(b[1], b[2]), 3),
            Cell::sig(fields[0][k].external_leakage * 100.0, 3),
            Cell::sig(fields[1][k].external_leakage * 100.0, 3),
            Cell::sig(fields[2][k].external_leakage * 100.0, 3),
        ]);
    }
    for (m, f) in fields.iter().enumerate() {
        plot.add(MODEL_NAMES[m], f.iter().map(|x| (x.current_a, x.gap_b_poles_t)).collect(), Style::LinePoints, m);
    }
    sec.table(t);
    sec.figure(
        "fig-6-6",
        plot.render()?,
        "Mean flux density over the poles against current for the three cylinders \
        (mrlab's solver; 0.1-1 A as section 6.3 states, the thesis plots 0.1-0.4 A).",
    );
    // the claims: the thesis's percentages are read over Figure 6.6's currents, 0.1-0.4 A
    let upto = CURRENTS_A.iter().filter(|i| **i <= 0.4 + 1e-9).count();
    let r21: Vec<f64> = (0..upto).map(|k| pct(fields[1][k].gap_b_poles_t, fields[0][k].gap_b_poles_t)).collect();
    let r23: Vec<f64> = (0..upto).map(|k| pct(fields[1][k].gap_b_poles_t, fields[2][k].gap_b_poles_t)).collect();
    let range = |v: &[f64]| {
        (v.iter().copied().fold(f64::INFINITY, f64::min), v.iter().copied().fold(f64::NEG_INFINITY, f64::max))
    };
    let at04 = upto - 1;
    let (lo, hi) = range(&r21);
    ch.claim_row(
        "c6.flux_model2_vs_1",
        r21[at04],
        0.10,
        format!(
            "mean |B| over the poles, model 2 over model 1 at 0.4 A; {}-{} % over 0.1-0.4 A (the interval); tolerance \
                10 %: the B-H curves are FEMM's and Carlson's, not the thesis's figure 6.3, and Figure 6.2's \
                dimensions are lost",
            fmt_sig(lo, 3),
            fmt_sig(hi, 3)
        ),
        "variants",
    );
    ch.with_interval(lo, hi);
    let (lo, hi) = range(&r23);
    ch.claim_row(
        "c6.flux_model2_vs_3",
        r23[at04],
        0.25,
        format!(
            "model 2 over model 3 at 0.4 A with mrlab's 0.5 + 0.5 mm composite wall; {}-{} % over 0.1-0.4 A; the \
            value follows from the split of the wall, which the thesis does not give (sensitivity table below); \
            tolerance 25 %",
            fmt_sig(lo, 3),
            fmt_sig(hi, 3)
        ),
        "variants",
    );
    ch.with_interval(lo, hi);
    let l3: Vec<f64> = fields[2].iter().map(|f| f.external_leakage * 100.0).collect();
    let (lo, hi) = range(&l3);
    ch.claim_row(
        "c6.leakage_model3",
        fields[2][at04].external_leakage * 100.0,
        0.0,
        format!(
            "share of the core flux returning outside the composite cylinder (2π ψ at the outer radius on the midplane \
                over the core flux) at 0.4 A; {}-{} % over 0.1-1 A; model 1 (aluminium) {} %, model 2 {} % at 0.4 A",
            fmt_sig(lo, 3),
            fmt_sig(hi, 3),
            fmt_sig(fields[0][at04].external_leakage * 100.0, 3),
            fmt_sig(fields[1][at04].external_leakage * 100.0, 3)
        ),
        "variants",
    );
    ch.with_interval(lo, hi);
    // sensitivity to the unknown wall: split and thickness, at 0.4 A
    let al = || MaterialSpec::Named("aluminium".into());
    let st = || MaterialSpec::Named("sae1018".into());
    let readings: Vec<(String, Wall, Wall, Wall)> = WALLS
        .iter()
        .map(|&(w, f)| {
            (
                format!("{w} mm wall, {} mm SA1018 + {} mm aluminium", w * f, w * (1.0 - f)),
                vec![(w * 1e-3, al())],
                vec![(w * 1e-3, st())],
                vec![(w * f * 1e-3, st()), (w * (1.0 - f) * 1e-3, al())],
            )
        })
        .collect();
    // the 1 mm wall's models 1 and 2 and the 0.5 + 0.5 mm composite are the base solves above
    let at = CURRENTS_A.iter().position(|i| (*i - 0.4).abs() < 1e-9).unwrap_or(3);
    let known = |r: usize, m: usize| -> Option<Field> {
        let (w, f) = WALLS[r];
        match m {
            0 | 1 if w == 1.0 => Some(fields[m][at].clone()),
            2 if (w, f) == (1.0, 0.5) => Some(fields[2][at].clone()),
            _ => None,
        }
    };
    let jobs: Vec<(usize, usize)> =
        (0..readings.len()).flat_map(|r| (0..3).map(move |m| (r, m))).filter(|&(r, m)| known(r, m).is_none()).collect();
    let new = par_map(&jobs, |&(r, m)| {
        let mut p: Piston = inp.models[0].clone();
        p.cylinder = match m {
            0 => readings[r].1.clone(),
            1 => readings[r].2.clone(),
            _ => readings[r].3.clone(),
        };
        p.field(0.4, &inp.mesh(&p), &s).map_err(ReproError::from)
    })?;
    let mut solved: Vec<Field> = Vec::new();
    for r in 0..readings.len() {
        for m in 0..3 {
            if let Some(f) = known(r, m) {
                solved.push(f);
            } else if let Some(k) = jobs.iter().position(|j| *j == (r, m)) {
                solved.push(new[k].clone());
            }
        }
    }
    let mut sens = Table::new(
        "Sensitivity to the cylinder wall that Figure 6.2 does not give (0.4 A): the model 2 / model 1 and model 2 / \
            model 3 increases, and model 3's outside flux",
        &[
            "wall reading",
            "model 1 [T]",
            "model 2 [T]",
            "model 3 [T]",
            "model 2 over model 1 [%]",
            "model 2 over model 3 [%]",
            "outside, model 3 [%]",
        ],
    );
    let mut closest: Option<(f64, String)> = None;
    for (r, rd) in readings.iter().enumerate() {
        let b: Vec<f64> = (0..3).map(|m| solved[r * 3 + m].gap_b_poles_t).collect();
        let (a, c) = (pct(b[1], b[0]), pct(b[1], b[2]));
        sens.row(vec![
            Cell::text(&rd.0),
            Cell::sig(b[0], 4),
            Cell::sig(b[1], 4),
            Cell::sig(b[2], 4),
            Cell::sig(a, 4),
            Cell::sig(c, 3),
            Cell::sig(solved[r * 3 + 2].external_leakage * 100.0, 3),
        ]);
        // distance to the thesis's pair in percentage points
        let d = (a - 61.94).abs() + (c - 2.61).abs();
        if closest.as_ref().is_none_or(|x| d < x.0) {
            closest = Some((
                d,
                format!("{} (model 2 over model 1 {} %, over model 3 {} %)", rd.0, fmt_sig(a, 3), fmt_sig(c, 3)),
            ));
        }
    }
    sec.table(sens);
    // how the model 2 / model 3 difference moves with current (both walls saturate)
    let all23: Vec<(f64, f64)> = CURRENTS_A
        .iter()
        .enumerate()
        .map(|(k, i)| (*i, pct(fields[1][k].gap_b_poles_t, fields[2][k].gap_b_poles_t)))
        .collect();
    let peak = all23.iter().copied().fold((f64::NAN, f64::NEG_INFINITY), |a, b| if b.1 > a.1 { b } else { a });
    let last = all23.last().copied().unwrap_or((f64::NAN, f64::NAN));
    if let Some((_, txt)) = closest {
        sec.para(format!(
            "Of these readings, the one nearest the thesis's pair (61.94 % and 2.61 %) is {txt}. With the shipped 0.5 \
                + 0.5 mm wall, model 2 leads model 3 most at {} A ({} %) and by {} % at {} A: the thinner steel layer \
                saturates first, then model 2's wall saturates too. An aluminium layer outside a steel wall as thick \
                as model 2's leaves the gap field as it is (the 2 mm wall with 1 mm of SA1018 against model 2's 1 mm \
                wall in the table): aluminium is non-magnetic.",
            fmt_sig(peak.0, 2),
            fmt_sig(peak.1, 3),
            fmt_sig(last.1, 3),
            fmt_sig(last.0, 2)
        ));
    }
    // field maps of models 1 and 3 at 0.4 A
    let maps = par_map(&[0usize, 2], |m| {
        let p = &inp.models[*m];
        p.field_map(0.4, &inp.mesh(p), &s, 121).map_err(ReproError::from)
    })?;
    for (k, m) in [0usize, 2].iter().enumerate() {
        let (fm, rs, zs, z) = &maps[k];
        let hm =
            mrlab_report::plot::Heatmap::field_map(&format!("|B| at 0.4 A, {}", MODEL_NAMES[*m]), rs, zs, z.clone());
        sec.figure(
            &format!("fig-6-6-map-{}", m + 1),
            hm.render()?,
            format!(
                "Flux density magnitude at 0.4 A, {} (largest |B| in the piston steel {} T, flux across one pole {} \
                    Wb, {} % of the core flux returning outside the cylinder).",
                MODEL_NAMES[*m],
                fmt_sig(fm.b_max_steel_t, 3),
                fmt_sig(fm.gap_flux_wb, 3),
                fmt_sig(fm.external_leakage * 100.0, 3)
            ),
        );
    }
    ch.findings.push(format!(
        "On mrlab's reading of the piston (Table 5.2's 1 mm wall; Figure 6.2's dimensions are lost) and with FEMM's \
            and Carlson's B-H curves, the SA1018 cylinder (model 2) carries {} % more gap flux density than the \
            aluminium one at 0.4 A (thesis: 61.94 %), and {} % more than mrlab's 0.5 + 0.5 mm composite wall (thesis: \
            2.61 %; the split is not given, see the sensitivity table).",
        fmt_sig(r21[at04], 3),
        fmt_sig(r23[at04], 3)
    ));
    ch.sections.push(sec);
    Ok(Base { fields })
}
