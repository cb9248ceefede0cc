//! The sections of chapter 8.

use mrlab_core::Progress;
use mrlab_core::trace::{NullTrace, TraceObserver, path_segment};
use mrlab_report::plot::{Band, Heatmap, Style, XyPlot};
use mrlab_report::{Block, Cell, Inline, Section, Table};
use mrlab_vehicle::comfort::Weighting;
use mrlab_vehicle::control::ControllerKind;
use mrlab_vehicle::damper::{BinghamDamper, DamperModel, LiteralForce, ViscousDamper, sinusoid_response};
use mrlab_vehicle::linear;
use mrlab_vehicle::montecarlo::{self, Estimate, RoadModel, RunRecord, Shard, SweepResult, SweepSpec, Vehicle};
use mrlab_vehicle::quarter::{self, Integrator, RoadInput, RunSettings, TyreContact};
use mrlab_vehicle::road::{self, RoadClass};
use mrlab_vehicle::signal::{loglog_fit, welch};
use mrlab_vehicle::three_wheeler::{self, WHEELS};
use rand::SeedableRng as _;
use rand_distr::{Distribution as _, StandardNormal};

use super::{Inputs, Params};
use crate::Result;
use crate::chapter::Chapter;

/// The semi-active controller the thesis evaluates.
const SEMI: ControllerKind = ControllerKind::Fuzzy;

/// An optional skyhook gain for one row of a study.
type ControlParamsOverride = Option<f64>;

fn est(e: &Estimate, digits: usize) -> String {
    if e.ci95.is_finite() {
        format!("{:.*} ± {:.*}", digits, e.mean, digits, e.ci95)
    } else {
        format!("{:.*}", digits, e.mean)
    }
}

fn settings(inp: &Inputs, controller: ControllerKind, damper: &DamperModel, warmup_s: f64) -> RunSettings {
    RunSettings {
        controller,
        control: inp.control.clone(),
        damper: damper.clone(),
        integrator: Integrator::Rk4,
        warmup_s,
        tyre: TyreContact::Unilateral,
    }
}

/// The damper readings compared in the chapter: (name, what it is, model).
pub(crate) fn readings(inp: &Inputs, p: &Params) -> Vec<(String, String, DamperModel)> {
    let bp = &p.damper.bingham;
    let b = inp.bingham;
    let mut v = vec![(
        format!("bingham ({} Hz stroke)", bp.stroke_frequency_hz),
        "default: F(I) is the peak force of the 10 mm chapter-7 stroke; viscous part from the Table 7.6 split"
            .to_owned(),
        DamperModel::Bingham(b),
    )];
    for &f in &bp.alternative_frequencies_hz {
        v.push((
            format!("bingham ({f} Hz stroke)"),
            format!("the same split, F(I) read as the peak force at {f} Hz (v_ref = {:.3} m/s)", bp.v_ref(f)),
            DamperModel::Bingham(BinghamDamper::from_split(
                inp.shear,
                &inp.split,
                bp.v_ref(f),
                bp.v_smooth_m_s,
                b.i_max_a,
                b.tau_s,
            )),
        ));
    }
    v.push((
        "bingham, mixed column".into(),
        "Table 8.1's mixed-mode coefficients as the damper (the columns look swapped, see above)".into(),
        DamperModel::Bingham(BinghamDamper::from_split(
            inp.mixed,
            &inp.split_mixed,
            b.v_ref_m_s,
            bp.v_smooth_m_s,
            b.i_max_a,
            b.tau_s,
        )),
    ));
    v.push((
        "viscous, same peak forces".into(),
        format!(
            "c(I) = F(I)/v_ref, {:.0}-{:.0} N·s/m: no yield force",
            b.peak_force(0.0) / b.v_ref_m_s,
            b.peak_force(b.i_max_a) / b.v_ref_m_s
        ),
        DamperModel::Viscous(ViscousDamper {
            c_min_n_s_m: b.peak_force(0.0) / b.v_ref_m_s,
            c_max_n_s_m: b.peak_force(b.i_max_a) / b.v_ref_m_s,
            i_max_a: b.i_max_a,
            tau_s: b.tau_s,
        }),
    ));
    v.push((
        "tanh-viscous".into(),
        format!(
            "mrlab's first reading: F(I) as a yield force at every velocity plus c_v = {} N·s/m",
            inp.tanh.viscous_n_s_m
        ),
        DamperModel::TanhViscous(inp.tanh),
    ));
    if let Some((d, label)) = &inp.fitted {
        v.push((
            "fitted (chapter 5)".into(),
            format!("{label} identified on the real Quiroz et al. records, 0-1 A, forces as measured"),
            d.clone(),
        ));
    }
    v
}

// ---------------------------------------------------------------------------------------------

pub(crate) fn damper(ch: &mut Chapter<'_>, inp: &Inputs, p: &Params) -> Result<()> {
    let mut sec = Section::new("damper", "The MR damper in the loop (eqs. 8.1-8.2, Table 8.1)");
    let bp = &p.damper.bingham;
    let b = inp.bingham;
    sec.para(format!(
        "Eq. 8.1 fits the polynomial of eq. 8.2 to the force amplitudes of the CFD runs of chapter 7, a sinusoidal \
            stroke x = X_m cos(2π f t) with X_m = {} mm at 0.5-3 Hz (section 7.3.2). F(I) is therefore the peak force \
            of that stroke, reached at its peak velocity v_ref = 2π f X_m, and it already contains the fluid's viscous \
            force. As printed it has no velocity, so it cannot be used in a vehicle model as it stands. mrlab's \
            in-loop damper is a Bingham plastic whose peak force over the same stroke is F(I):",
        bp.stroke_amplitude_m * 1e3
    ));
    sec.equation("F(I) = C1 I³ + C2 I² + C3 I + C4", "(8.2)");
    sec.equation(
        "F_d = F_y(I) tanh(v_rel / v_s) + c_po v_rel,   F_y(I) = F(I) − c_po v_ref,   c_po = a / v_ref",
        "(mrlab)",
    );
    sec.equation("F(I_k) ≈ a + b τ_y(I_k),   k = 0.1 … 0.5 A (Table 7.6)", "(split)");
    sec.para(format!(
        "The split between the yield and the viscous part comes from the fluid: in a Bingham gap flow the yield part \
            of the pressure drop is proportional to τ_y (eq. 4.6: ΔP_τ = c τ_y L / h), the viscous part does not \
            depend on the field. Regressing F(I) on the Table 7.6 yield stresses at the five CFD currents leaves the \
            viscous part as the intercept a. With the default stroke frequency {} Hz, v_ref = {:.4} m/s and c_po = \
            {:.0} N·s/m; the current range is [0, {} A], the coil follows its command with τ = {} ms and v_s = {} m/s \
            regularises the sign (pre-yield slope F_y/v_s). F_d·v_rel > 0 for every v_rel ≠ 0, so the damper only \
            dissipates (checked in the tests).",
        bp.stroke_frequency_hz,
        b.v_ref_m_s,
        b.c_po_n_s_m,
        b.i_max_a,
        b.tau_s * 1e3,
        b.v_smooth_m_s
    ));
    // the split, with the eq. 4.6 reading of the slope
    let id = "thesis.table_7_1_damper_geometry";
    let t71 = mrlab_core::table::CsvTable::read(&ch.dataset(id)?)?;
    let pc = t71.col("parameter")?;
    let sh = t71.num("shear_mode_mm")?;
    let geo = |name: &str| {
        t71.rows
            .iter()
            .zip(&sh)
            .find(|(r, _)| r[pc].trim() == name)
            .map(|(_, v)| v * 1e-3)
            .ok_or_else(|| crate::ReproError::Dataset { id: id.into(), message: format!("row '{name}' missing") })
    };
    let (d_p, gap, len) = (geo("piston diameter")?, geo("annular gap")?, geo("piston length")?);
    let a_p = std::f64::consts::PI / 4.0 * d_p * d_p;
    let mut t = Table::new(
        "Split of F(I) by the Table 7.6 yield stress: F(I_k) ≈ a + b τ_y(I_k)",
        &[
            "Table 8.1 column",
            "a: viscous part at v_ref [N]",
            "b [N/Pa]",
            "RMS residual [N]",
            "L_eff = b h / (c A_p), c = 2.07-3.07 [mm]",
            "c_po [N·s/m]",
            "F_y(0) [N]",
            "F_y(0.5 A) [N]",
        ],
    );
    for (name, c, sp) in [("shear", inp.shear, &inp.split), ("mixed", inp.mixed, &inp.split_mixed)] {
        let d = BinghamDamper::from_split(c, sp, b.v_ref_m_s, b.v_smooth_m_s, b.i_max_a, b.tau_s);
        t.row(vec![
            Cell::text(name),
            Cell::sig(sp.viscous_n, 4),
            Cell::sig(sp.slope_n_pa, 4),
            Cell::sig(sp.rms_residual_n, 3),
            Cell::text(format!(
                "{:.0}-{:.0}",
                sp.slope_n_pa * gap / (3.07 * a_p) * 1e3,
                sp.slope_n_pa * gap / (2.07 * a_p) * 1e3
            )),
            Cell::sig(d.c_po_n_s_m, 4),
            Cell::sig(d.yield_force(0.0), 4),
            Cell::sig(d.yield_force(0.5), 4),
        ]);
    }
    sec.table(t);
    sec.para(format!(
        "Reading the shear-column slope b through eq. 4.6 (A_p = π D_p²/4 with the Table 7.1 piston diameter {:.0} mm, \
            gap h = {:.0} mm) gives the length over which the fluid would have to yield: {:.0}-{:.0} mm, against the \
            {:.0} mm piston length of Table 7.1, i.e. the CFD force grows with τ_y as if the whole piston length were \
            active. The residual of the straight line ({:.1} N) is the part of the cubic's curvature that τ_y does not \
            explain.",
        d_p * 1e3,
        gap * 1e3,
        inp.split.slope_n_pa * gap / (3.07 * a_p) * 1e3,
        inp.split.slope_n_pa * gap / (2.07 * a_p) * 1e3,
        len * 1e3,
        inp.split.rms_residual_n
    ));
    // Table 8.1 columns against the chapter-7 shear damper forces
    let f = |c: [f64; 4], i: f64| ((c[0] * i + c[1]) * i + c[2]) * i + c[3];
    let mut t = Table::new(
        "Table 8.1 against the CFD forces of the shear-mode damper printed in section 7.3.4 (maxima at 3 Hz)",
        &["current", "section 7.3.4 [N]", "Table 8.1 shear column F(I) [N]", "Table 8.1 mixed column F(I) [N]"],
    );
    for (i, printed) in [(0.1, 110.2), (0.4, 190.25)] {
        t.row(vec![
            Cell::text(format!("{i} A")),
            Cell::num(printed),
            Cell::sig(f(inp.shear, i), 4),
            Cell::sig(f(inp.mixed, i), 4),
        ]);
        ch.cell_as(mrlab_core::results::Agreement::Consistent, &format!("t8.1.shear_vs_7.3.4.{}A", i), "Table 8.1 / \
            section 7.3.4", "shear-mode damper force F(I)", "N", &format!("{i} A"), &format!("{printed}"), f(inp.shear, i), 0.10, "Table 8.1's shear-mode polynomial evaluated at the current, against the maximum CFD force of the shear-mode damper printed in section 7.3.4 (at 3 Hz); eq. 8.1 says the polynomial was fitted to those CFD forces. ±10 %: the fit frequency is not printed", "damper");
    }
    sec.table(t);
    sec.para(format!(
        "Eq. 8.1 says the polynomial was fitted to the chapter-7 CFD forces. The shear column gives {:.0}-{:.0} N at \
            0.1-0.4 A where section 7.3.4 prints 110-190 N for the shear-mode damper; the mixed column gives \
            {:.0}-{:.0} N, and section 7.3.6 says the mixed-mode damper's forces are \"significantly higher\" than the \
            others. The two columns of Table 8.1 look swapped. The chapter keeps the printed assignment (shear column) \
            and shows the mixed column as a reading in the comparison below.",
        f(inp.shear, 0.1),
        f(inp.shear, 0.4),
        f(inp.mixed, 0.1),
        f(inp.mixed, 0.4)
    ));
    // force-velocity plot of the readings
    let mut pl = XyPlot::new(
        "Damper force in the loop: Bingham (default) and tanh-viscous readings",
        "relative velocity v_rel [m/s]",
        "damper force F_d [N]",
    );
    let vs: Vec<f64> = (-100..=100).map(|k| k as f64 * 0.005).collect();
    let bm = DamperModel::Bingham(b);
    let tm = DamperModel::TanhViscous(inp.tanh);
    for (c, i) in [0.0, 0.25, 0.5].into_iter().enumerate() {
        pl.add(
            format!("bingham, I = {i} A"),
            vs.iter().map(|&v| (v, bm.force(0.0, v, i, &[]))).collect(),
            Style::Line,
            c,
        );
        pl.add(
            format!("tanh-viscous, I = {i} A"),
            vs.iter().map(|&v| (v, tm.force(0.0, v, i, &[]))).collect(),
            Style::Dashed,
            c,
        );
    }
    pl.add(
        format!("passive C1 = {} N·s/m", inp.car.c_s_n_s_m),
        vs.iter().map(|&v| (v, inp.car.c_s_n_s_m * v)).collect(),
        Style::Dashed,
        3,
    );
    sec.figure(
        "fig-damper-fv",
        pl.render()?,
        format!(
            "Force-velocity characteristics at three currents: the Bingham \
        reading (solid) meets F(I) at ±v_ref = ±{:.3} m/s; the tanh-viscous reading (dashed) adds c_v v to F(I) and \
        exceeds it everywhere above a few cm/s. The passive damper of Table 8.5 for comparison.",
            b.v_ref_m_s
        ),
    );
    let mut t = Table::new(
        "Damper force of each reading [N] at 0.01 m/s and at v_ref (algebraic readings: at that steady velocity; the \
            fitted model: on the 10 mm, 2 Hz stroke, the up-stroke sample at that velocity, so its hysteresis shows)",
        &["reading", "0 A, 0.01 m/s", "0 A, v_ref", "0.5 A, 0.01 m/s", "0.5 A, v_ref", "I_max", "I_max, v_ref"],
    );
    for (name, _, d) in readings(inp, p) {
        let at = |v: f64, i: f64| -> f64 {
            if d.n_states() == 0 {
                return d.force(0.0, v, i, &[]);
            }
            let r = sinusoid_response(&d, bp.stroke_amplitude_m, bp.stroke_frequency_hz, i, 3, 2000);
            r.iter()
                .filter(|q| q.1 > 0.0)
                .min_by(|a, c| (a.1 - v).abs().total_cmp(&(c.1 - v).abs()))
                .map_or(f64::NAN, |q| q.2)
        };
        t.row(vec![
            Cell::text(name),
            Cell::sig(at(0.01, 0.0), 3),
            Cell::sig(at(b.v_ref_m_s, 0.0), 4),
            Cell::sig(at(0.01, 0.5), 3),
            Cell::sig(at(b.v_ref_m_s, 0.5), 4),
            Cell::text(format!("{} A", d.i_max())),
            Cell::sig(at(b.v_ref_m_s, d.i_max()), 4),
        ]);
    }
    sec.table(t);
    if let Some((d, label)) = &inp.fitted {
        let mut pl = XyPlot::new(format!("{label}: force over the chapter-7 stroke"), "velocity [m/s]", "force [N]");
        for (c, i) in [0.0, 0.5, 1.0].into_iter().enumerate() {
            let r = sinusoid_response(d, bp.stroke_amplitude_m, bp.stroke_frequency_hz, i, 3, 2000);
            pl.add(format!("I = {i} A"), r.iter().map(|q| (q.1, q.2)).collect(), Style::Line, c);
        }
        sec.figure(
            "fig-damper-fitted",
            pl.render()?,
            format!(
                "The real damper of chapter 5 (global model, static force removed) on the {} mm, {} Hz stroke: a \
                    hysteretic force-velocity loop at each current.",
                bp.stroke_amplitude_m * 1e3,
                bp.stroke_frequency_hz
            ),
        );
    } else {
        sec.note(
            "The damper fitted on the real Quiroz et al. records in chapter 5 is not available (its records are \
            not in this checkout, or chapter 5 has not run), so the fitted reading is left out of this chapter.",
        );
    }
    ch.findings.push(format!(
        "Eq. 8.1 fits F(I) to peak CFD forces of a sinusoidal stroke, so mrlab's in-loop damper is the Bingham plastic \
            whose peak force over that stroke is F(I): the Table 7.6 split puts {:.0} N of the shear-mode force in the \
            viscous part (c_po = {:.0} N·s/m at a {} Hz stroke) and leaves a yield force of {:.0}-{:.0} N over 0-0.5 \
            A. Table 8.1's two columns look swapped against the chapter-7 forces.",
        inp.split.viscous_n,
        b.c_po_n_s_m,
        bp.stroke_frequency_hz,
        b.yield_force(0.0),
        b.yield_force(b.i_max_a)
    ));
    ch.sections.push(sec);
    Ok(())
}

// ---------------------------------------------------------------------------------------------

pub(crate) fn roads(ch: &mut Chapter<'_>, inp: &Inputs, p: &Params) -> Result<()> {
    let mut sec = Section::new("roads", "Random road inputs (eq. 8.4, Table 8.2, Figure 8.2)");
    sec.para(
        "ISO 8608 describes a road class by its displacement PSD G_d(n) = G_d(n0) (n/n0)^-2 with n0 = 0.1 \
        cycles/m. The thesis generates the road in time with the first-order filter of eq. 8.4 (He et al. 2008). \
        Written with its constants (the OCR lost them), and discretised exactly as an Ornstein-Uhlenbeck process:",
    );
    sec.equation("ż_r(t) + 2π n00 u z_r(t) = 2π n0 √(G_d(n0) u) w(t),   n00 = 0.011 cycles/m", "(8.4)");
    sec.equation(
        "z_{k+1} = φ z_k + σ ε_k,   φ = exp(−2π n00 u Δt),   σ² = (π n0² G_d(n0) / (2 n00)) (1 − φ²)",
        "(exact)",
    );
    sec.para(
        "Its spatial PSD is G_d(n0) n0²/(n00² + n²), i.e. the ISO line for n ≫ n00. The three-wheeler needs three \
        tracks, so mrlab also builds roads in space by harmonic superposition (amplitude √(2 G_d(n_k) Δn), random \
        phase, inverse FFT) with the coherence exp(−ρ n Δy) between tracks and the wheelbase delay (l3 + l4)/u for the \
        rear wheels. The table checks every class of Table 8.2 by Welch estimation of generated roads (4 km, 5 cm \
        spacing; fit of log G_d against log n over 0.05-2 cycles/m).",
    );
    let mut t = Table::new(
        "Table 8.2 classes: printed G_d(n0) vs the level and slope estimated from generated roads",
        &[
            "class",
            "printed G_d(n0) (10⁻⁶ m³)",
            "harmonic road: G_d(n0)",
            "slope",
            "eq. 8.4 road at 20 m/s: G_d(n0)",
            "slope",
        ],
    );
    for (k, (class, gq)) in inp.classes.iter().enumerate() {
        let h = road::harmonic(*class, 4096.0, 0.05, road::N00, 8.0, 500 + k as u64);
        let (n, g) = welch(&h.z_m, 20.0, 2048);
        let (sh, gh) = loglog_fit(&n, &g, 0.05, 2.0, 0.1).unwrap_or((f64::NAN, f64::NAN));
        let u = 20.0;
        let dt = 1e-3;
        let (z, _) = road::filtered_white_noise(*class, u, dt, 200_000, 600 + k as u64);
        let (f, gt) = welch(&z, 1.0 / dt, 16384);
        let ns: Vec<f64> = f.iter().map(|f| f / u).collect();
        let gs: Vec<f64> = gt.iter().map(|g| g * u).collect();
        let (sf, gf) = loglog_fit(&ns, &gs, 0.1, 2.0, 0.1).unwrap_or((f64::NAN, f64::NAN));
        t.row(vec![
            Cell::text(class.letter().to_string()),
            Cell::sig(gq * 1e6, 4),
            Cell::sig(gh * 1e6, 4),
            Cell::sig(sh, 3),
            Cell::sig(gf * 1e6, 4),
            Cell::sig(sf, 3),
        ]);
        let c = class.letter();
        ch.cell_as(
            mrlab_core::results::Agreement::Verified,
            &format!("t8.2.gd.{c}.harmonic"),
            "Table 8.2",
            "G_d(n0) of a generated harmonic road",
            "10⁻⁶ m³",
            &format!("class {c}"),
            &format!("{}", gq * 1e6),
            gh * 1e6,
            0.10,
            "mrlab's road generator returns the PSD level it was given (a self-check): Welch estimate of a 4 km \
                generated road, fitted over 0.05-2 cycles/m; ±10 % covers the estimator's scatter",
            "roads",
        );
        ch.cell_as(mrlab_core::results::Agreement::Verified, &format!("t8.2.gd.{c}.eq84"), "Table 8.2", "G_d(n0) of \
            the eq. 8.4 road", "10⁻⁶ m³", &format!("class {c}, 20 m/s"), &format!("{}", gq * 1e6), gf * 1e6, 0.10, "mrlab's eq. 8.4 road returns the PSD level it was given (a self-check): Welch estimate of 200 s of the exact discretisation, converted to spatial frequency; ±10 % covers the estimator's scatter", "roads");
    }
    sec.table(t);
    // Figure 8.2
    let u = 25.0;
    let dt = p.simulation.dt_s;
    let mut pt = XyPlot::new("Figure 8.2(a): random road in time, 25 m/s", "time [s]", "road height z_r [mm]");
    let mut pp = XyPlot::new("Figure 8.2(b): road PSD, 25 m/s", "spatial frequency n [cycles/m]", "G_d(n) [m³]");
    pp.log_x = true;
    pp.log_y = true;
    for (c, class) in [RoadClass::B, RoadClass::D].into_iter().enumerate() {
        let n_long = (200.0 / dt) as usize;
        let (z, _) = road::filtered_white_noise(class, u, dt, n_long, p.simulation.first_seed);
        let show = (10.0 / dt) as usize;
        pt.add(
            format!("class {}", class.letter()),
            (0..show).step_by(10).map(|k| (k as f64 * dt, z[k] * 1e3)).collect(),
            Style::Line,
            c,
        );
        let (f, g) = welch(&z, 1.0 / dt, 16384);
        let pts: Vec<(f64, f64)> =
            f.iter().zip(&g).skip(1).map(|(f, g)| (f / u, g * u)).filter(|(n, _)| *n >= 0.005 && *n <= 4.0).collect();
        pp.add(format!("class {} (eq. 8.4, Welch)", class.letter()), pts, Style::Line, c);
        let iso: Vec<(f64, f64)> =
            [0.005, 0.011, 0.05, 0.1, 0.5, 1.0, 4.0].iter().map(|&n| (n, class.psd(n))).collect();
        pp.add(format!("ISO 8608 class {}", class.letter()), iso, Style::Dashed, c);
    }
    sec.figure(
        "fig-8-2a",
        pt.render()?,
        "Figure 8.2(a) regenerated: the first 10 s of the eq. 8.4 road for classes B and D at 25 m/s.",
    );
    sec.figure(
        "fig-8-2b",
        pp.render()?,
        "Figure 8.2(b) regenerated: PSD of 200 s of each road (Welch, converted to spatial frequency) against the ISO \
            8608 line; below n00 = 0.011 cycles/m the filter flattens the spectrum.",
    );
    ch.sections.push(sec);
    Ok(())
}

// ---------------------------------------------------------------------------------------------

pub(crate) fn comfort(ch: &mut Chapter<'_>) -> Result<()> {
    let mut sec = Section::new("comfort", "Ride comfort: ISO 2631-1 frequency weighting");
    sec.para(
        "The thesis judges comfort by the RMS sprung acceleration. mrlab also reports the ISO 2631-1 weighted \
        acceleration a_w (Wk, vertical), the vibration dose value VDV = (∫a_w⁴ dt)^¼, the crest factor and the MTVV \
        (maximum 1 s running RMS). Each weighting is the product of the standard's analog sections (high- and low-pass \
        band limits, acceleration-velocity transition, upward step), each realised by a pre-warped bilinear transform \
        so it works at any sample rate above 2.5 times its upper band limit.",
    );
    sec.equation(
        "W(s) = H_h(s) H_l(s) H_t(s) H_s(s),   H_t = (1 + s/ω3)/(1 + s/(Q4 ω4) + s²/ω4²),   H_s = (s² + ω5 \
        s/Q5 + ω5²)/(s² + ω6 s/Q6 + ω6²)",
        "(ISO 2631-1 A.2)",
    );
    let mut p = XyPlot::new("ISO 2631-1 weightings (analog magnitude)", "frequency [Hz]", "|W(f)|");
    p.log_x = true;
    p.log_y = true;
    let fs: Vec<f64> = (0..=160).map(|k| 10f64.powf(-2.0 + k as f64 * 0.025)).collect();
    for (c, w) in [Weighting::Wk, Weighting::Wd, Weighting::Wf].into_iter().enumerate() {
        p.add(
            format!("{w:?}"),
            fs.iter().map(|&f| (f, w.magnitude(f))).filter(|(_, m)| *m > 1e-3).collect(),
            Style::Line,
            c,
        );
    }
    sec.figure(
        "fig-weightings",
        p.render()?,
        "Magnitudes of the Wk, Wd and Wf weightings; the tests check them \
        against the nominal values of ISO 2631-1 Table 3 to the printed precision.",
    );
    ch.sections.push(sec);
    Ok(())
}

// ---------------------------------------------------------------------------------------------

pub(crate) fn models(ch: &mut Chapter<'_>, inp: &Inputs) -> Result<()> {
    let car = inp.car;
    let mut sec = Section::new("models", "Vehicle models (eqs. 8.8-8.19, Tables 8.5-8.6)");
    sec.para(
        "Quarter car (2 DOF): sprung mass M1 on the suspension spring K1 and the damper, unsprung mass M2 on the \
        tyre (K2, C2). Displacements from static equilibrium:",
    );
    sec.equation(
        "M1 ẍ1 = −K1 (x1 − x2) − F_d,   M2 ẍ2 = K1 (x1 − x2) + F_d − K2 (x2 − z_r) − C2 (ẋ2 − ż_r)",
        "(8.8-8.12)",
    );
    sec.para(format!(
        "Passive: F_d = C1 (ẋ1 − ẋ2) with C1 = {} N·s/m (damping ratio ζ = {:.3}). Undamped body-bounce frequency \
            {:.2} Hz, wheel hop {:.1} Hz.",
        car.c_s_n_s_m,
        car.damping_ratio(),
        car.body_frequency_hz(),
        car.wheel_frequency_hz()
    ));
    sec.para(
        "Three-wheeler (6 DOF): body bounce U, pitch β and roll α with the front wheel (a) on the centre line \
        ahead of the CG and the two rear wheels (b left, c right) behind it. With the corner displacements of eq. 8.13 \
        and the corner force F_j = K_j1 (z_j − U_tj) + F_dj:",
    );
    sec.equation("z_a = U − l3 β,   z_b = U + l4 β + l1 α,   z_c = U + l4 β − l2 α", "(8.13)");
    sec.equation(
        "Ms Ü = −(F_a + F_b + F_c),   Iy β̈ = l3 F_a − l4 (F_b + F_c),   Ix α̈ = −l1 F_b + l2 F_c",
        "(8.14-8.16, corrected)",
    );
    sec.equation("M_j Ü_tj = F_j − K_j2 (U_tj − Z_j) − C_j (U̇_tj − Ż_j),   j = a, b, c", "(8.17-8.19, corrected)");
    sec.note(
        "Typos in the printed equations, corrected here: eq. 8.15, headed \"pitch\", is the roll balance (lateral \
        arms l1, l2 and the roll inertia Ix) written with β̈; eq. 8.16, headed \"roll\", is the pitch balance (arms \
        l3, l4 and the pitch inertia Iy) written with α̈; eq. 8.19 uses U̇_tb in the rear-right tyre damping where \
        U̇_tc is meant. Table 8.6's Ca, Cb, Cc are the tyre damping of eqs. 8.17-8.19; the table gives no passive \
        suspension damping, so mrlab gives each corner the damping ratio of the Table 8.5 quarter car at its static \
        sprung load.",
    );
    let tw = inp.tw;
    sec.para(format!(
        "Passive three-wheeler suspension damping so obtained: front {:.0}, rear {:.0} N·s/m per corner.",
        tw.c_s_n_s_m[0], tw.c_s_n_s_m[1]
    ));
    // validation: frequency response
    let dt = 2e-4;
    let mut p = XyPlot::new("Passive quarter car: body transmissibility |X1/Z_r|", "frequency [Hz]", "|X1/Z_r|");
    p.log_x = true;
    p.log_y = true;
    let fgrid: Vec<f64> = (0..=120).map(|k| 10f64.powf(-0.5 + k as f64 * 0.0167)).collect();
    p.add(
        "exact (complex solve)",
        fgrid.iter().map(|&f| (f, linear::transmissibility(&car, f).0.norm())).collect(),
        Style::Line,
        0,
    );
    p.add(
        "exact wheel |X2/Z_r|",
        fgrid.iter().map(|&f| (f, linear::transmissibility(&car, f).1.norm())).collect(),
        Style::Dashed,
        1,
    );
    let mut sim_pts = Vec::new();
    let mut worst: f64 = 0.0;
    for f in [0.5, 1.0, 1.5, 1.9, 3.0, 6.0, 10.0, 16.0, 25.0] {
        let n = ((30.0f64).max(30.0 / f) / dt) as usize;
        let z: Vec<f64> = (0..n).map(|k| 0.01 * (std::f64::consts::TAU * f * k as f64 * dt).sin()).collect();
        let r = quarter::simulate(
            &car,
            &RoadInput { dt_s: dt, z_m: vec![z] },
            &settings(inp, ControllerKind::Passive, &inp.damper, 0.0),
            "",
            &mut NullTrace,
        )?;
        let peak = r.trace.body_m[3 * n / 4..].iter().fold(0.0f64, |m, v| m.max(v.abs())) / 0.01;
        worst = worst.max((peak / linear::transmissibility(&car, f).0.norm() - 1.0).abs());
        sim_pts.push((f, peak));
    }
    p.add("simulated (RK4, steady state)", sim_pts, Style::Points, 2);
    sec.figure(
        "fig-transmissibility",
        p.render()?,
        format!(
            "Exact transmissibility of the linear passive quarter car and the steady-state amplitude of the \
            simulation (largest deviation {:.2} %).",
            worst * 100.0
        ),
    );
    // stationary check: white-noise road velocity, exact (Lyapunov) vs simulated
    let q = 1e-4;
    let ex = linear::white_noise_rms(&car, q)?;
    let dt = 1e-3;
    let t_total = 1000.0;
    let n = (t_total / dt) as usize;
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(7);
    let sd = (q / dt).sqrt();
    let mut z = Vec::with_capacity(n);
    let mut zk = 0.0;
    for _ in 0..n {
        z.push(zk);
        let e: f64 = StandardNormal.sample(&mut rng);
        zk += sd * e * dt;
    }
    let sim = quarter::simulate(
        &car,
        &RoadInput { dt_s: dt, z_m: vec![z] },
        &settings(inp, ControllerKind::Passive, &inp.damper, 5.0),
        "",
        &mut NullTrace,
    )?;
    sec.para(format!(
        "Stationary check: for a white-noise road velocity of two-sided intensity q = {q} m²/s, the \
        Lyapunov equation A P + P Aᵀ + q B Bᵀ = 0 gives the exact stationary RMS responses; the simulator ({t_total} \
        s, RK4, Δt = 1 ms) must agree within its statistical scatter (about 2 % for this record length)."
    ));
    let mut t = Table::new(
        "Passive quarter car under white-noise road velocity: exact vs simulated",
        &["quantity", "Lyapunov (exact)", "simulated", "deviation"],
    );
    for (name, e, s_) in [
        ("RMS suspension travel [mm]", ex.travel_m * 1e3, sim.metrics.rms_travel_m * 1e3),
        ("RMS tyre deflection x2 − z_r [mm]", ex.road_holding_m * 1e3, sim.metrics.rms_road_holding_m * 1e3),
        ("RMS sprung acceleration [m/s²]", ex.body_acc_m_s2, sim.metrics.rms_acc_m_s2),
    ] {
        t.row(vec![
            Cell::text(name),
            Cell::sig(e, 4),
            Cell::sig(s_, 4),
            Cell::text(format!("{:+.2} %", 100.0 * (s_ / e - 1.0))),
        ]);
    }
    sec.table(t);
    ch.sections.push(sec);
    Ok(())
}

// ---------------------------------------------------------------------------------------------

pub(crate) fn controllers(ch: &mut Chapter<'_>, inp: &Inputs) -> Result<()> {
    let mut sec = Section::new("controllers", "Controllers (Tables 8.3-8.4) and baselines");
    sec.para(
        "Fuzzy controller (Table 8.3): inputs relative velocity ẋ1 − ẋ2 on [−3, 3] m/s and sprung velocity ẋ1 on \
        [−1, 1] m/s, output current on [−0.5, 0.5] A; five evenly spaced triangular terms per variable (NL NM S PM PL, \
        the outer input terms as shoulders), min for AND and implication, max aggregation, centroid over 201 points.",
    );
    let mut t = Table::new(
        "Table 8.3 rule base as used (rows: relative velocity, columns: sprung velocity)",
        &["", "NL", "NM", "S", "PM", "PL"],
    );
    for (i, row) in inp.rules.iter().enumerate() {
        let mut cells = vec![Cell::text(mrlab_vehicle::fuzzy::TERMS[i])];
        cells.extend(row.iter().map(|o| Cell::text(mrlab_vehicle::fuzzy::TERMS[*o])));
        t.row(cells);
    }
    sec.table(t);
    let m = &inp.control.fuzzy;
    let xs: Vec<f64> = (0..=60).map(|k| -3.0 + k as f64 * 0.1).collect();
    let ys: Vec<f64> = (0..=40).map(|k| -1.0 + k as f64 * 0.05).collect();
    let z: Vec<Vec<f64>> = ys.iter().map(|&y| xs.iter().map(|&x| m.eval(x, y)).collect()).collect();
    let neg = z.iter().flatten().filter(|v| **v < -1e-9).count() as f64 / (xs.len() * ys.len()) as f64;
    let hm = Heatmap {
        title: "Fuzzy controller output (Table 8.3)".into(),
        x_label: "relative velocity [m/s]".into(),
        y_label: "sprung velocity [m/s]".into(),
        z_label: "current [A]".into(),
        xs,
        ys,
        z,
        overlay: Vec::new(),
        levels: 9,
    };
    sec.figure("fig-fuzzy-surface", hm.render()?, "Control surface of the Table 8.3 rule base.");
    sec.note(format!(
        "The rule base asks for a negative current on {:.0} % of the input plane. An MR coil cannot produce a negative \
            damping force, so `fuzzy` (the thesis's controller) saturates the command to [0, I_max]. `fuzzy-clipped` \
            reads the output as a desired force instead and applies |u| only when the damper can produce that force (u \
            · v_rel > 0).",
        neg * 100.0
    ));
    sec.para(format!(
        "PID (Table 8.4): I = Kp e + Ki ∫e dt + Kd ė on the relative displacement e = x1 − x2 with Kp = \
        {}, Ki = {}, Kd = {}, saturated to [0, I_max].",
        inp.pid.0, inp.pid.1, inp.pid.2
    ));
    sec.para(format!(
        "Baselines (not in the thesis): passive-soft (0 A) and passive-hard (I_max); on-off skyhook (I_max when ẋ1 (ẋ1 \
            − ẋ2) > 0); continuous skyhook (the current whose force is c_sky |ẋ1|, c_sky = {} N·s/m); on-off \
            groundhook (I_max when −ẋ2 (ẋ1 − ẋ2) > 0); hybrid (mean of skyhook and groundhook); active-skyhook, an \
            ideal actuator F_d = C1 (ẋ1 − ẋ2) + c_sky ẋ1 with no MR damper (the comfort envelope). The fuzzy and PID \
            outputs are currents on the 0-0.5 A scale of Table 8.3; a damper with another command range (the fitted \
            one, 0-1 A) gets them scaled to its range.",
        inp.control.c_sky
    ));
    ch.sections.push(sec);
    Ok(())
}

// ---------------------------------------------------------------------------------------------

pub(crate) fn quarter_spec(inp: &Inputs, p: &Params) -> SweepSpec {
    SweepSpec {
        vehicle: Vehicle::QuarterCar(inp.car),
        road: RoadModel::FilteredWhiteNoise,
        classes: inp.sim_classes.clone(),
        speeds_m_s: p.simulation.speeds_m_s.clone(),
        controllers: ControllerKind::ALL.to_vec(),
        first_seed: p.simulation.first_seed,
        realisations: p.simulation.realisations,
        duration_s: p.simulation.duration_s,
        dt_s: p.simulation.dt_s,
        warmup_s: p.simulation.warmup_s,
        control: inp.control.clone(),
        damper: inp.damper.clone(),
        integrator: Integrator::Rk4,
        tyre: TyreContact::Unilateral,
    }
}

fn run_sweep(spec: &SweepSpec, threads: usize, label: &str, progress: &mut dyn Progress) -> Result<SweepResult> {
    progress.start(label, Some(spec.jobs().len() as u64));
    let mut last = 0usize;
    let r = montecarlo::run(spec, Shard::ALL, threads, &mut |done, _| {
        progress.advance((done - last) as u64);
        last = done;
    });
    progress.finish();
    Ok(r?)
}

/// "reduces … by x %" or "increases … by x %" for a paired reduction in per cent.
fn change(reduction_pct: f64) -> String {
    if reduction_pct >= 0.0 {
        format!("reduces it by {reduction_pct:.1} %")
    } else {
        format!("increases it by {:.1} %", -reduction_pct)
    }
}

/// Paired change against passive at one speed, % (negative: the controller lowers the metric).
fn change_at_speed(
    r: &SweepResult,
    class: RoadClass,
    speed: f64,
    k: ControllerKind,
    f: &dyn Fn(&RunRecord) -> f64,
) -> Estimate {
    mrlab_vehicle::montecarlo::paired_change_pct(r, class, Some(speed), k, ControllerKind::Passive, f)
}

/// Paired reduction against passive over every speed of a class, % (positive: lower).
fn pooled_reduction(
    r: &SweepResult,
    class: RoadClass,
    semi: ControllerKind,
    f: &dyn Fn(&RunRecord) -> f64,
) -> Estimate {
    mrlab_vehicle::montecarlo::paired_reduction_pct(r, class, semi, ControllerKind::Passive, f)
}

pub(crate) fn quarter_sweep(
    ch: &mut Chapter<'_>,
    inp: &Inputs,
    p: &Params,
    progress: &mut dyn Progress,
) -> Result<SweepResult> {
    let spec = quarter_spec(inp, p);
    let r = run_sweep(&spec, p.simulation.threads, "chapter 8: quarter-car Monte Carlo", progress)?;
    let sums = montecarlo::summarize(&r, ControllerKind::Passive);
    let mut sec = Section::new("quarter-random", "Quarter car on random roads (Figures 8.7-8.8)");
    sec.para(format!(
        "Monte Carlo: {} road realisations per class and speed (eq. 8.4 roads, seeds {}…), speeds {:?} m/s, {} s per \
            run at Δt = {} ms (RK4) after a {} s warm-up, all {} controllers on the same realisations. Reductions are \
            paired: computed per realisation against the passive car on the same road, then averaged, with Student-t \
            95 % intervals. \"Road holding\" is the thesis's RMS of x2 − z_r (tyre deflection), proportional to the \
            dynamic tyre load when C2 is small.",
        spec.realisations,
        spec.first_seed,
        spec.speeds_m_s,
        spec.duration_s - spec.warmup_s,
        spec.dt_s * 1e3,
        spec.warmup_s,
        spec.controllers.len()
    ));
    let shown = [
        ControllerKind::Passive,
        SEMI,
        ControllerKind::FuzzyClipped,
        ControllerKind::SkyhookOnOff,
        ControllerKind::Pid,
    ];
    for (fig, class) in [("8-7", RoadClass::B), ("8-8", RoadClass::D)] {
        if !spec.classes.contains(&class) {
            continue;
        }
        let mut pa = XyPlot::new(
            format!("Figure {}(a): class {} road", fig.replace('-', "."), class.letter()),
            "speed [m/s]",
            "RMS sprung acceleration [m/s²]",
        );
        let mut ph = XyPlot::new(
            format!("Figure {}(b): class {} road", fig.replace('-', "."), class.letter()),
            "speed [m/s]",
            "RMS road holding x2 − z_r [mm]",
        );
        for (c, k) in shown.iter().enumerate() {
            let rows: Vec<_> = sums.iter().filter(|s| s.class == class && s.controller == *k).collect();
            pa.add(k.name(), rows.iter().map(|s| (s.speed_m_s, s.rms_acc.mean)).collect(), Style::LinePoints, c);
            ph.add(
                k.name(),
                rows.iter().map(|s| (s.speed_m_s, s.road_holding.mean * 1e3)).collect(),
                Style::LinePoints,
                c,
            );
            if c < 2 {
                pa.bands.push(Band {
                    name: String::new(),
                    points: rows
                        .iter()
                        .map(|s| (s.speed_m_s, s.rms_acc.mean - s.rms_acc.ci95, s.rms_acc.mean + s.rms_acc.ci95))
                        .collect(),
                    color: c,
                });
                ph.bands.push(Band {
                    name: String::new(),
                    points: rows
                        .iter()
                        .map(|s| {
                            (
                                s.speed_m_s,
                                (s.road_holding.mean - s.road_holding.ci95) * 1e3,
                                (s.road_holding.mean + s.road_holding.ci95) * 1e3,
                            )
                        })
                        .collect(),
                    color: c,
                });
            }
        }
        sec.figure(
            &format!("fig-{fig}a"),
            pa.render()?,
            format!(
                "Figure {}(a) regenerated: RMS sprung acceleration against speed on the class {} road (means over the \
                    realisations; bands: 95 % intervals of passive and fuzzy).",
                fig.replace('-', "."),
                class.letter()
            ),
        );
        sec.figure(
            &format!("fig-{fig}b"),
            ph.render()?,
            format!(
                "Figure {}(b) regenerated: RMS road holding against speed on the class {} road.",
                fig.replace('-', "."),
                class.letter()
            ),
        );
        // the absolute curves nearly coincide: the paired differences from passive show what
        // each controller changes, with 95 % intervals over the realisations
        let mut da = XyPlot::new(
            format!("Figure {}(a), as differences: class {} road", fig.replace('-', "."), class.letter()),
            "speed [m/s]",
            "RMS sprung acceleration vs passive [%]",
        );
        let mut dh = XyPlot::new(
            format!("Figure {}(b), as differences: class {} road", fig.replace('-', "."), class.letter()),
            "speed [m/s]",
            "RMS road holding vs passive [%]",
        );
        da.hlines.push((0.0, 7));
        dh.hlines.push((0.0, 7));
        for (c, k) in shown.iter().enumerate().skip(1) {
            let acc: Vec<(f64, Estimate)> = spec
                .speeds_m_s
                .iter()
                .map(|&u| (u, change_at_speed(&r, class, u, *k, &|x| x.ride.rms_acc_m_s2)))
                .collect();
            let hold: Vec<(f64, Estimate)> = spec
                .speeds_m_s
                .iter()
                .map(|&u| (u, change_at_speed(&r, class, u, *k, &|x| x.ride.rms_road_holding_m)))
                .collect();
            for (plot, vals) in [(&mut da, &acc), (&mut dh, &hold)] {
                plot.add(k.name(), vals.iter().map(|(u, e)| (*u, e.mean)).collect(), Style::LinePoints, c);
                if vals.iter().all(|(_, e)| e.ci95.is_finite()) {
                    plot.bands.push(Band {
                        name: String::new(),
                        points: vals.iter().map(|(u, e)| (*u, e.mean - e.ci95, e.mean + e.ci95)).collect(),
                        color: c,
                    });
                }
            }
        }
        sec.figure(
            &format!("fig-{fig}a-diff"),
            da.render()?,
            format!(
                "RMS sprung acceleration of each controller relative to passive on the class {} road, paired per \
                    realisation (bands: 95 % intervals); below 0: better than passive.",
                class.letter()
            ),
        );
        sec.figure(
            &format!("fig-{fig}b-diff"),
            dh.render()?,
            format!(
                "RMS road holding of each controller relative to passive on the class {} road, paired per \
                realisation (bands: 95 % intervals).",
                class.letter()
            ),
        );
    }
    // claims
    for (class, acc_id, hold_id) in
        [(RoadClass::B, "c8.acc_red_B", "c8.hold_red_B"), (RoadClass::D, "c8.acc_red_D", "c8.hold_red_D")]
    {
        if !spec.classes.contains(&class) {
            continue;
        }
        let a = pooled_reduction(&r, class, SEMI, &|x| x.ride.rms_acc_m_s2);
        let h = pooled_reduction(&r, class, SEMI, &|x| x.ride.rms_road_holding_m);
        let why = |e: &Estimate, what: &str| {
            format!(
                "fuzzy (Table 8.3, current ≥ 0) with the {} damper reading vs passive C1, {what}, paired over {} \
                    (speed, road) pairs: {} % (95 % CI); the result depends on the damper reading (section \
                    damper-readings); the thesis does not state its speeds, run length or damper force law, so ±10 % \
                    relative is the tolerance (≈ 3 points)",
                inp.damper.name(),
                e.n,
                est(e, 1)
            )
        };
        ch.claim_row(acc_id, a.mean, 0.10, why(&a, "RMS sprung acceleration"), "quarter-random");
        if a.ci95.is_finite() {
            ch.with_interval(a.mean - a.ci95, a.mean + a.ci95);
        }
        ch.claim_row(hold_id, h.mean, 0.10, why(&h, "RMS road holding"), "quarter-random");
        if h.ci95.is_finite() {
            ch.with_interval(h.mean - h.ci95, h.mean + h.ci95);
        }
    }
    // summary table over controllers
    let mut t = Table::new(
        "All controllers against passive, pooled over speeds (paired % reductions, 95 % CI; P = performance indices of \
            eqs. 8.5-8.6, < 1 is better)",
        &[
            "class",
            "controller",
            "RMS acc. reduction",
            "road-holding reduction",
            "Wk a_w [m/s²]",
            "VDV [m/s^1.75]",
            "RMS travel [mm]",
            "RMS tyre load / static",
            "airborne [%]",
            "P_comfort",
            "P_road holding",
        ],
    );
    for &class in &spec.classes {
        let base: Vec<&RunRecord> =
            r.records.iter().filter(|x| x.job.class == class && x.controller == ControllerKind::Passive).collect();
        for &k in &spec.controllers {
            let recs: Vec<&RunRecord> =
                r.records.iter().filter(|x| x.job.class == class && x.controller == k).collect();
            let mean = |f: &dyn Fn(&RunRecord) -> f64| Estimate::from(&recs.iter().map(|x| f(x)).collect::<Vec<_>>());
            let ratio = |f: &dyn Fn(&RunRecord) -> f64| {
                Estimate::from(
                    &recs
                        .iter()
                        .filter_map(|x| base.iter().find(|b| b.job.index == x.job.index).map(|b| f(x) / f(b)))
                        .collect::<Vec<_>>(),
                )
            };
            let a = pooled_reduction(&r, class, k, &|x| x.ride.rms_acc_m_s2);
            let h = pooled_reduction(&r, class, k, &|x| x.ride.rms_road_holding_m);
            t.row(vec![
                Cell::text(class.letter().to_string()),
                Cell::text(k.name()),
                Cell::text(format!("{} %", est(&a, 1))),
                Cell::text(format!("{} %", est(&h, 1))),
                Cell::text(est(&mean(&|x| x.ride.aw_rms_m_s2), 3)),
                Cell::text(est(&mean(&|x| x.ride.vdv_m_s175), 2)),
                Cell::text(est(&mean(&|x| x.ride.rms_travel_m * 1e3), 2)),
                Cell::text(est(&mean(&|x| x.ride.dtl_ratio), 3)),
                {
                    let air = mean(&|x| 100.0 * x.ride.airborne_fraction);
                    if air.mean > 1.0 { Cell::class(est(&air, 2), "warn") } else { Cell::text(est(&air, 2)) }
                },
                Cell::text(est(&ratio(&|x| x.ride.rms_acc_m_s2), 3)),
                Cell::text(est(&ratio(&|x| x.ride.rms_tyre_force_n), 3)),
            ]);
        }
    }
    sec.table(t);
    let worst_air = r
        .records
        .iter()
        .map(|x| (x.ride.airborne_fraction, x.job.class, x.job.speed_m_s, x.controller))
        .fold((0.0, RoadClass::B, 0.0, ControllerKind::Passive), |m, x| if x.0 > m.0 { x } else { m });
    sec.para(format!(
        "The tyre is unilateral: when K2 δ + C2 δ̇ exceeds the static load the wheel leaves the road and carries no \
            load (a linear tyre would pull it down). The largest airborne fraction in the sweep is {:.2} % of the time \
            (class {}, {} m/s, {}); cells above 1 % are marked, and there the dynamic tyre load saturates at the \
            static load, so road-holding figures are lower bounds of how bad it is.",
        100.0 * worst_air.0,
        worst_air.1.letter(),
        worst_air.2,
        worst_air.3.name()
    ));
    if spec.classes.contains(&RoadClass::B) {
        let a = pooled_reduction(&r, RoadClass::B, SEMI, &|x| x.ride.rms_acc_m_s2);
        let s = pooled_reduction(&r, RoadClass::B, ControllerKind::SkyhookOnOff, &|x| x.ride.rms_acc_m_s2);
        ch.findings.push(format!(
            "Quarter car, class B, against the passive C1 damper, with mrlab's {} reading of eq. \
            8.2 in the loop: the thesis's fuzzy controller {} (RMS sprung acceleration; published: a 29 % reduction); \
            on-off skyhook with the same MR damper {}. This is a property of the damper reading as much as of the \
            controller: see the comparison of readings.",
            inp.damper.name(),
            change(a.mean),
            change(s.mean)
        ));
    }
    ch.sections.push(sec);
    Ok(r)
}

// ---------------------------------------------------------------------------------------------

pub(crate) fn resonance(ch: &mut Chapter<'_>, inp: &Inputs, p: &Params, r: &SweepResult) -> Result<()> {
    let u = p.simulation.resonance_speed_m_s;
    let spec = &r.spec;
    let mut sec = Section::new("resonance", "Time and frequency response at 35 m/s (Figures 8.9-8.10)");
    sec.para(
        "The resonance reduction is computed on the amplitude spectrum √PSD of the sprung acceleration (Welch, \
        Hann, ~0.12 Hz resolution): the maximum in 0.3-5 Hz (the body mode) of the fuzzy car against that of the \
        passive car on the same road, paired per realisation.",
    );
    let sums = montecarlo::summarize(r, ControllerKind::Passive);
    for (class, id) in [(RoadClass::B, "c8.resonance_red_B"), (RoadClass::D, "c8.resonance_red_D")] {
        let Some(s) = sums.iter().find(|s| s.class == class && s.controller == SEMI && s.speed_m_s == u) else {
            continue;
        };
        let e = s.resonance_reduction_pct;
        ch.claim_row(
            id,
            e.mean,
            0.10,
            format!(
                "body-mode peak of √PSD of the sprung acceleration, fuzzy vs passive at {u} m/s, paired over {} \
                roads: {} % (95 % CI); ±10 % relative tolerance",
                e.n,
                est(&e, 1)
            ),
            "resonance",
        );
        if e.ci95.is_finite() {
            ch.with_interval(e.mean - e.ci95, e.mean + e.ci95);
        }
    }
    // resonance frequency of the passive car
    let pf: Vec<f64> = r
        .records
        .iter()
        .filter(|x| x.controller == ControllerKind::Passive && x.job.speed_m_s == u)
        .map(|x| x.ride.acc_peak_hz)
        .collect();
    let f_est = Estimate::from(&pf);
    ch.claim_row(
        "c8.resonance_freq",
        f_est.mean,
        0.0,
        format!(
            "frequency of the body-mode maximum of the passive \
        sprung-acceleration PSD at {u} m/s: {} Hz over {} roads; undamped body frequency {:.2} Hz; a 95 % interval \
        reaching above 2 Hz makes it inconclusive",
            est(&f_est, 2),
            f_est.n,
            inp.car.body_frequency_hz()
        ),
        "resonance",
    );
    if f_est.ci95.is_finite() {
        ch.with_interval(f_est.mean - f_est.ci95, f_est.mean + f_est.ci95);
    }
    // figures for the first realisation
    let mut pt =
        XyPlot::new(format!("Figure 8.9: sprung acceleration at {u} m/s"), "time [s]", "sprung acceleration [m/s²]");
    let mut pf_plot = XyPlot::new(
        format!("Figure 8.10: spectrum of sprung acceleration at {u} m/s"),
        "frequency [Hz]",
        "√PSD [m/s²/√Hz]",
    );
    let mut c = 0;
    for class in [RoadClass::B, RoadClass::D] {
        if !spec.classes.contains(&class) {
            continue;
        }
        let job = montecarlo::Job { index: 0, class, speed_m_s: u, seed: spec.first_seed };
        let road = spec.road_input(&job);
        for k in [ControllerKind::Passive, SEMI] {
            let run =
                quarter::simulate(&inp.car, &road, &settings(inp, k, &inp.damper, spec.warmup_s), "", &mut NullTrace)?;
            let dt = spec.dt_s;
            let w0 = (spec.warmup_s / dt) as usize;
            let acc = &run.trace.body_acc_m_s2;
            pt.add(
                format!("class {} {}", class.letter(), k.name()),
                (w0..w0 + (5.0 / dt) as usize).step_by(5).map(|i| ((i - w0) as f64 * dt, acc[i])).collect(),
                Style::Line,
                c,
            );
            let (f, g) = welch(&acc[w0..], 1.0 / dt, 8192);
            pf_plot.add(
                format!("class {} {}", class.letter(), k.name()),
                f.iter().zip(&g).filter(|(f, _)| **f > 0.1 && **f <= 20.0).map(|(f, g)| (*f, g.sqrt())).collect(),
                if k == SEMI { Style::Line } else { Style::Dashed },
                c,
            );
            c += 1;
        }
    }
    pf_plot.log_y = true;
    sec.figure(
        "fig-8-9",
        pt.render()?,
        format!(
            "Figure 8.9 regenerated: 5 s of sprung acceleration at {u} m/s (first road realisation), passive and fuzzy."
        ),
    );
    sec.figure(
        "fig-8-10",
        pf_plot.render()?,
        format!(
            "Figure 8.10 regenerated: amplitude spectrum of the sprung acceleration at {u} m/s (first realisation); \
                the body mode lies below 2 Hz, the wheel hop near {:.0} Hz.",
            inp.car.wheel_frequency_hz()
        ),
    );
    ch.sections.push(sec);
    Ok(())
}

// ---------------------------------------------------------------------------------------------

pub(crate) fn three_wheeler(ch: &mut Chapter<'_>, inp: &Inputs, p: &Params, progress: &mut dyn Progress) -> Result<()> {
    let tp = &p.three_wheeler;
    let class = RoadClass::parse(&tp.class)?;
    let spec = SweepSpec {
        vehicle: Vehicle::ThreeWheeler(inp.tw),
        road: RoadModel::Harmonic { rho: tp.rho },
        classes: vec![class],
        controllers: vec![ControllerKind::Passive, SEMI, ControllerKind::SkyhookOnOff],
        first_seed: p.simulation.first_seed + 1000,
        realisations: tp.realisations,
        ..quarter_spec(inp, p)
    };
    let r = run_sweep(&spec, p.simulation.threads, "chapter 8: three-wheeler Monte Carlo", progress)?;
    let mut sec = Section::new("three-wheeler", "Three-wheeler on a random road (Figures 8.12-8.13)");
    sec.para(format!(
        "Class {} road built in space (harmonic superposition, 0.011-8 cycles/m) with three tracks: the front wheel on \
            the centre line and the rear wheels at ±{} m, coherence exp(−{} n Δy), the rear tracks delayed by the \
            wheelbase {:.3} m. {} realisations per speed; each corner has its own MR damper and controller.",
        class.letter(),
        inp.tw.l_lat_m[0],
        tp.rho,
        inp.tw.wheelbase_m(),
        tp.realisations
    ));
    let ctl_mean = |k: ControllerKind, speed: f64, f: &dyn Fn(&RunRecord) -> f64| -> f64 {
        let v: Vec<f64> = r.records.iter().filter(|x| x.controller == k && x.job.speed_m_s == speed).map(f).collect();
        Estimate::from(&v).mean
    };
    let mut ph =
        XyPlot::new("Figure 8.12(a): three-wheeler road holding", "speed [m/s]", "RMS road holding U_t − Z [mm]");
    let mut pa = XyPlot::new(
        "Figure 8.12(b): three-wheeler body acceleration",
        "speed [m/s]",
        "RMS acceleration [m/s², rad/s²]",
    );
    for (j, w) in WHEELS.iter().enumerate() {
        for (c, k) in [(0usize, ControllerKind::Passive), (1, SEMI)] {
            ph.add(
                format!("{w} {}", k.name()),
                spec.speeds_m_s
                    .iter()
                    .map(|&s| {
                        (
                            s,
                            1e3 * ctl_mean(k, s, &|x| {
                                x.three_wheeler.as_ref().map_or(f64::NAN, |t| t.wheels[j].rms_road_holding_m)
                            }),
                        )
                    })
                    .collect(),
                if c == 0 { Style::Dashed } else { Style::LinePoints },
                j,
            );
        }
    }
    for (m, name) in ["bounce", "pitch", "roll"].iter().enumerate() {
        for (c, k) in [(0usize, ControllerKind::Passive), (1, SEMI)] {
            pa.add(
                format!("{name} {}", k.name()),
                spec.speeds_m_s
                    .iter()
                    .map(|&s| {
                        (s, ctl_mean(k, s, &|x| x.three_wheeler.as_ref().map_or(f64::NAN, |t| t.modes[m].rms_acc)))
                    })
                    .collect(),
                if c == 0 { Style::Dashed } else { Style::LinePoints },
                m,
            );
        }
    }
    sec.figure(
        "fig-8-12a",
        ph.render()?,
        "Figure 8.12(a) regenerated: RMS road holding of each wheel against speed (dashed passive, solid fuzzy).",
    );
    sec.figure(
        "fig-8-12b",
        pa.render()?,
        "Figure 8.12(b) regenerated: RMS bounce (m/s²), pitch and roll (rad/s²) accelerations against speed.",
    );
    // PSD peaks at the chosen speed
    let u = tp.speed_m_s;
    let peaks = |k: ControllerKind, f: &dyn Fn(&three_wheeler::ThreeWheelerMetrics) -> f64| -> Estimate {
        Estimate::from(
            &r.records
                .iter()
                .filter(|x| x.controller == k && x.job.speed_m_s == u)
                .filter_map(|x| x.three_wheeler.as_ref().map(f))
                .collect::<Vec<_>>(),
        )
    };
    let acc_pk = peaks(SEMI, &|t| t.modes[0].acc_peak_hz);
    let disp_pk = peaks(SEMI, &|t| t.modes[0].disp_peak_hz);
    let acc_pk_p = peaks(ControllerKind::Passive, &|t| t.modes[0].acc_peak_hz);
    let disp_pk_p = peaks(ControllerKind::Passive, &|t| t.modes[0].disp_peak_hz);
    let (acc_lo, acc_hi) = (acc_pk.mean - acc_pk.ci95, acc_pk.mean + acc_pk.ci95);
    ch.claim_row(
        "c8.tw_bounce_acc_peak",
        acc_pk.mean,
        0.10,
        format!(
            "maximum of the bounce-acceleration PSD in 0.5-5 Hz, fuzzy MR dampers, class {} at {u} m/s: {} Hz over {} \
                roads (passive: {} Hz); PSD resolution 0.12 Hz, so ±10 % relative",
            class.letter(),
            est(&acc_pk, 2),
            acc_pk.n,
            est(&acc_pk_p, 2)
        ),
        "three-wheeler",
    );
    if acc_pk.ci95.is_finite() {
        ch.with_interval(acc_lo, acc_hi);
    }
    ch.claim_row(
        "c8.tw_bounce_disp_peak",
        disp_pk.mean,
        0.10,
        format!(
            "largest local maximum of the bounce-displacement PSD in 0.5-5 Hz (below 0.5 Hz the road's n⁻² spectrum \
                dominates), fuzzy, class {} at {u} m/s: {} Hz (passive: {} Hz); ±10 % relative",
            class.letter(),
            est(&disp_pk, 2),
            est(&disp_pk_p, 2)
        ),
        "three-wheeler",
    );
    if disp_pk.ci95.is_finite() {
        ch.with_interval(disp_pk.mean - disp_pk.ci95, disp_pk.mean + disp_pk.ci95);
    }
    // Figure 8.13: PSDs of one realisation
    let job = montecarlo::Job { index: 0, class, speed_m_s: u, seed: spec.first_seed };
    let road = spec.road_input(&job);
    let run =
        three_wheeler::simulate(&inp.tw, &road, &settings(inp, SEMI, &inp.damper, spec.warmup_s), "", &mut NullTrace)?;
    let w0 = (spec.warmup_s / spec.dt_s) as usize;
    for name in ["bounce", "pitch", "roll"] {
        let mut pl = XyPlot::new(
            format!("Figure 8.13: {name} (fuzzy, class {} at {u} m/s)", class.letter()),
            "frequency [Hz]",
            "PSD / max",
        );
        for (c, (series, label)) in
            [(format!("body/{name}"), "displacement"), (format!("body/{name}_acceleration"), "acceleration")]
                .iter()
                .enumerate()
        {
            if let Some(x) = run.trace.get(series) {
                let (f, g) = welch(&x[w0..], 1.0 / spec.dt_s, 8192);
                let band: Vec<(f64, f64)> =
                    f.iter().zip(&g).filter(|(f, _)| **f >= 0.2 && **f <= 6.0).map(|(f, g)| (*f, *g)).collect();
                let mx = band.iter().fold(0.0f64, |a, b| a.max(b.1)).max(1e-300);
                pl.add(*label, band.iter().map(|(f, g)| (*f, g / mx)).collect(), Style::Line, c);
            }
        }
        sec.figure(
            &format!("fig-8-13-{name}"),
            pl.render()?,
            format!(
                "Figure 8.13 regenerated ({name}): displacement and acceleration PSDs of the body, each normalised \
                to its maximum in 0.2-6 Hz (first realisation)."
            ),
        );
    }
    let modes = inp.tw.modes();
    let mut mt = Table::new(
        "Undamped modes of the Table 8.6 three-wheeler (K φ = ω² M φ)",
        &["mode", "dominant degree of freedom", "frequency [Hz]"],
    );
    for (i, (f, name)) in modes.iter().enumerate() {
        mt.row(vec![Cell::int(i + 1), Cell::text(*name), Cell::sig(*f, 3)]);
    }
    sec.table(mt);
    if let Some((fb, _)) = modes.iter().find(|m| m.1 == "bounce") {
        sec.note(format!(
            "The Table 8.6 stiffnesses put the undamped bounce mode at {fb:.2} Hz, so the bounce-acceleration PSD \
                peaks near it; a 1.7 Hz peak (as published) would need about {:.0} % of the printed suspension \
                stiffness. The displacement PSD's local maximum sits lower because the road's n⁻² spectrum tilts it \
                towards low frequencies.",
            100.0 * (1.7 / fb).powi(2)
        ));
        ch.findings.push(format!(
            "Three-wheeler: the Table 8.6 parameters give an undamped bounce mode at {fb:.2} Hz, \
            which is where the simulated bounce-acceleration PSD peaks; the published 1.7 Hz does not follow from the \
            printed parameters."
        ));
    }
    let mut t = Table::new(
        format!("Three-wheeler at {u} m/s, class {} (means over roads)", class.letter()),
        &[
            "controller",
            "bounce RMS acc [m/s²]",
            "pitch RMS acc [rad/s²]",
            "roll RMS acc [rad/s²]",
            "front road holding [mm]",
            "rear-left road holding [mm]",
            "rear-right road holding [mm]",
            "bounce acc. peak [Hz]",
        ],
    );
    for k in &spec.controllers {
        let g = |f: &dyn Fn(&three_wheeler::ThreeWheelerMetrics) -> f64| peaks(*k, f);
        t.row(vec![
            Cell::text(k.name()),
            Cell::text(est(&g(&|t| t.modes[0].rms_acc), 3)),
            Cell::text(est(&g(&|t| t.modes[1].rms_acc), 3)),
            Cell::text(est(&g(&|t| t.modes[2].rms_acc), 3)),
            Cell::text(est(&g(&|t| t.wheels[0].rms_road_holding_m * 1e3), 2)),
            Cell::text(est(&g(&|t| t.wheels[1].rms_road_holding_m * 1e3), 2)),
            Cell::text(est(&g(&|t| t.wheels[2].rms_road_holding_m * 1e3), 2)),
            Cell::text(est(&g(&|t| t.modes[0].acc_peak_hz), 2)),
        ]);
    }
    sec.table(t);
    ch.sections.push(sec);
    Ok(())
}

// ---------------------------------------------------------------------------------------------

pub(crate) fn belgian_block(ch: &mut Chapter<'_>, inp: &Inputs, p: &Params) -> Result<()> {
    let mut sec = Section::new("belgian-block", "Measured road: OpenCRG Belgian block");
    let id = "real.opencrg.belgian_block";
    if !ch.ctx.has_external(id) {
        sec.note(
            "The real OpenCRG Belgian block (../shared/data/opencrg-belgian-block) is not present in this \
            checkout, so this section is skipped.",
        );
        ch.sections.push(sec);
        return Ok(());
    }
    let path = ch.dataset(id)?;
    let crg = road::read_crg(&path)?;
    let bp = &p.belgian_block;
    let u = bp.speed_m_s;
    let dt = p.simulation.dt_s;
    // a flat lead-in and run-out around the 10 m block; heights relative to the block's trend
    let make = |v: f64| -> Result<Vec<f64>> {
        let t = road::detrended(&crg.track(v)?);
        let n_in = (bp.lead_in_m / t.dx_m) as usize;
        let n_out = (bp.run_out_m / t.dx_m) as usize;
        let (a, b) = (t.z_m[0], t.z_m[t.z_m.len() - 1]);
        let z: Vec<f64> =
            std::iter::repeat_n(a, n_in).chain(t.z_m.iter().copied()).chain(std::iter::repeat_n(b, n_out)).collect();
        let prof = road::Profile { dx_m: t.dx_m, z_m: z };
        let n = (prof.length_m() / u / dt) as usize;
        Ok(prof.to_time(u, dt, n, 0.0).0)
    };
    let centre = make(0.0)?;
    let rms = mrlab_vehicle::signal::rms(&road::detrended(&crg.track(0.0)?).z_m);
    sec.para(format!(
        "The measured pavé ({:.1} m long, {:.1} m wide on a {:.0} mm grid; RMS height of the detrended centre line \
            {:.1} mm) is driven at {u} m/s with a {} m flat lead-in and {} m run-out. A single short event, so the \
            metrics are transient ones: VDV, peak sprung acceleration, largest suspension travel and the lowest tyre \
            load (zero: the wheel leaves the ground; the tyre cannot pull it down) and the fraction of the event spent \
            off the road.",
        crg.du_m * (crg.z_m.len() as f64 - 1.0),
        crg.dv_m * (crg.z_m.first().map_or(0, Vec::len) as f64 - 1.0),
        crg.du_m * 1e3,
        rms * 1e3,
        bp.lead_in_m,
        bp.run_out_m
    ));
    let mut t = Table::new(
        format!("Quarter car over the Belgian block at {u} m/s (centre line)"),
        &[
            "controller",
            "VDV Wk [m/s^1.75]",
            "peak |acc| [m/s²]",
            "max |travel| [mm]",
            "min tyre load / static",
            "airborne [%]",
            "RMS acc [m/s²]",
        ],
    );
    let static_load = inp.car.static_load_n();
    let mut pl = XyPlot::new(
        format!("Sprung acceleration over the Belgian block at {u} m/s"),
        "time [s]",
        "sprung acceleration [m/s²]",
    );
    for (c, k) in ControllerKind::ALL.into_iter().enumerate() {
        let run = quarter::simulate(
            &inp.car,
            &RoadInput { dt_s: dt, z_m: vec![centre.clone()] },
            &settings(inp, k, &inp.damper, 0.0),
            "",
            &mut NullTrace,
        )?;
        let tr = &run.trace;
        let aw = mrlab_vehicle::comfort::weight(&tr.body_acc_m_s2, 1.0 / dt, Weighting::Wk)?;
        let cm = mrlab_vehicle::comfort::metrics(&aw, 1.0 / dt);
        let peak = tr.body_acc_m_s2.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        let travel = tr.travel_m.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        // tyre load = static − (K2 (x2 − z_r) + C2 (ẋ2 − ż_r)): an extended tyre carries less
        let min_load = tr.tyre_force_n.iter().fold(f64::INFINITY, |m, f| m.min(static_load - f)) / static_load;
        t.row(vec![
            Cell::text(k.name()),
            Cell::sig(cm.vdv, 3),
            Cell::sig(peak, 3),
            Cell::sig(travel * 1e3, 3),
            Cell::sig(min_load, 3),
            Cell::sig(100.0 * run.metrics.airborne_fraction, 3),
            Cell::sig(mrlab_vehicle::signal::rms(&tr.body_acc_m_s2), 3),
        ]);
        if matches!(k, ControllerKind::Passive | ControllerKind::Fuzzy | ControllerKind::SkyhookOnOff) {
            pl.add(
                k.name(),
                tr.body_acc_m_s2.iter().enumerate().step_by(4).map(|(i, a)| (i as f64 * dt, *a)).collect(),
                Style::Line,
                c % 10,
            );
        }
    }
    sec.table(t);
    sec.figure(
        "fig-belgian-acc",
        pl.render()?,
        "Sprung acceleration over the measured Belgian block (passive, fuzzy, on-off skyhook).",
    );
    ch.sections.push(sec);
    Ok(())
}

// ---------------------------------------------------------------------------------------------

pub(crate) fn sensitivity(ch: &mut Chapter<'_>, inp: &Inputs, p: &Params) -> Result<()> {
    let sp = &p.sensitivity;
    let class = RoadClass::parse(&sp.class)?;
    let mut sec = Section::new("sensitivity", "Sensitivity to the damper settings the thesis does not state");
    sec.para(format!(
        "The fuzzy controller's benefit depends on settings of the in-loop damper that the thesis does \
        not publish. The first table repeats the class {} comparison at {} m/s ({} roads) over the smoothing velocity \
        v_s of the Bingham reading and, for the tanh-viscous variant, over its viscous coefficient c_v and v_s.",
        class.letter(),
        sp.speed_m_s,
        sp.realisations
    ));
    let mut t = Table::new(
        "Fuzzy vs passive: paired reduction of RMS sprung acceleration / road holding (%)",
        &["reading", "c_v [N·s/m]", "v_s [m/s]", "acc. reduction", "road-holding reduction"],
    );
    let mut variants: Vec<(String, String, DamperModel)> = Vec::new();
    for &vs in &sp.v_smooth_m_s {
        variants.push((
            "bingham".into(),
            format!("{:.0} (c_po)", inp.bingham.c_po_n_s_m),
            DamperModel::Bingham(BinghamDamper { v_smooth_m_s: vs, ..inp.bingham }),
        ));
    }
    for &cv in &sp.viscous_n_s_m {
        for &vs in &sp.v_smooth_m_s {
            variants.push((
                "tanh-viscous".into(),
                format!("{cv}"),
                DamperModel::TanhViscous(mrlab_vehicle::damper::PolyDamper {
                    viscous_n_s_m: cv,
                    v_smooth_m_s: vs,
                    ..inp.tanh
                }),
            ));
        }
    }
    for (name, cv, d) in variants {
        let mut spec = quarter_spec(inp, p);
        spec.classes = vec![class];
        spec.speeds_m_s = vec![sp.speed_m_s];
        spec.realisations = sp.realisations;
        spec.controllers = vec![ControllerKind::Passive, SEMI];
        let vs = match &d {
            DamperModel::Bingham(b) => b.v_smooth_m_s,
            DamperModel::TanhViscous(b) => b.v_smooth_m_s,
            _ => f64::NAN,
        };
        spec.damper = d;
        let r = montecarlo::run(&spec, Shard::ALL, p.simulation.threads, &mut |_, _| {})?;
        let a = pooled_reduction(&r, class, SEMI, &|x| x.ride.rms_acc_m_s2);
        let h = pooled_reduction(&r, class, SEMI, &|x| x.ride.rms_road_holding_m);
        t.row(vec![Cell::text(name), Cell::text(cv), Cell::num(vs), Cell::text(est(&a, 1)), Cell::text(est(&h, 1))]);
    }
    sec.table(t);
    // how strong would the damper have to be?
    let d = &inp.damper;
    sec.para(format!(
        "The in-loop damper ({}) can only vary its force at v_ref between {:.0} and {:.0} N. The second \
        table multiplies every force of the damper by a factor to show how large the controllable force must be before \
        a controller beats the passive suspension on these roads.",
        d.name(),
        d.force(0.0, inp.bingham.v_ref_m_s, 0.0, &[]),
        d.force(0.0, inp.bingham.v_ref_m_s, d.i_max(), &[])
    ));
    let mut t = Table::new(
        format!(
            "Force-scale study at {} m/s ({} roads per class): paired RMS-acceleration reduction vs passive (%)",
            sp.speed_m_s, sp.realisations
        ),
        &["force scale", "class", "fuzzy", "fuzzy-clipped", "skyhook-on-off", "passive-hard"],
    );
    let ks = [SEMI, ControllerKind::FuzzyClipped, ControllerKind::SkyhookOnOff, ControllerKind::PassiveHard];
    for &scale in &sp.force_scale {
        for &cl in &inp.sim_classes {
            let mut spec = quarter_spec(inp, p);
            spec.classes = vec![cl];
            spec.speeds_m_s = vec![sp.speed_m_s];
            spec.realisations = sp.realisations;
            spec.controllers = std::iter::once(ControllerKind::Passive).chain(ks).collect();
            spec.damper = inp.damper.scaled(scale);
            let r = montecarlo::run(&spec, Shard::ALL, p.simulation.threads, &mut |_, _| {})?;
            let mut cells = vec![Cell::num(scale), Cell::text(cl.letter().to_string())];
            for k in ks {
                cells.push(Cell::text(est(&pooled_reduction(&r, cl, k, &|x| x.ride.rms_acc_m_s2), 1)));
            }
            t.row(cells);
        }
    }
    sec.table(t);
    ch.sections.push(sec);
    Ok(())
}

// ---------------------------------------------------------------------------------------------

/// Every damper reading on the same roads: which results follow from the damper model.
pub(crate) fn damper_readings(
    ch: &mut Chapter<'_>,
    inp: &Inputs,
    p: &Params,
    progress: &mut dyn Progress,
) -> Result<()> {
    let cp = &p.comparison;
    let classes = cp.classes.iter().map(|c| RoadClass::parse(c)).collect::<std::result::Result<Vec<_>, _>>()?;
    let mut sec = Section::new("damper-readings", "What the damper model decides: every reading on the same roads");
    sec.para(format!(
        "The chapter's headline numbers depend on how eq. 8.2 is turned into a damper force, which the thesis does not \
            say. Every reading below runs on the same {} roads per class at {} m/s (eq. 8.4, the chapter's seeds), \
            with the same controllers; reductions are paired against the passive C1 car. A result that changes between \
            rows follows from the damper reading, not from the controller.",
        cp.realisations, cp.speed_m_s
    ));
    let ks = [
        SEMI,
        ControllerKind::FuzzyClipped,
        ControllerKind::SkyhookOnOff,
        ControllerKind::Skyhook,
        ControllerKind::PassiveSoft,
        ControllerKind::PassiveHard,
    ];
    let mut hdr = vec!["reading", "class"];
    hdr.extend(ks.iter().map(|k| k.name()));
    hdr.push("fuzzy: road holding");
    let mut t = Table::new(
        format!(
            "Paired RMS sprung-acceleration reduction vs passive (%, 95 % CI) at {} m/s; last column: fuzzy's \
                road-holding reduction",
            cp.speed_m_s
        ),
        &hdr,
    );
    let rd = readings(inp, p);
    progress.start("chapter 8: damper readings", Some((rd.len() * classes.len()) as u64));
    let mut fuzzy_b: Vec<(String, Estimate)> = Vec::new();
    let mut descr = Vec::new();
    for (name, what, d) in &rd {
        descr.push(vec![Inline::Strong(name.clone()), Inline::Text(format!(": {what}."))]);
        for &cl in &classes {
            let mut spec = quarter_spec(inp, p);
            spec.classes = vec![cl];
            spec.speeds_m_s = vec![cp.speed_m_s];
            spec.realisations = cp.realisations;
            spec.controllers = std::iter::once(ControllerKind::Passive).chain(ks).collect();
            spec.damper = d.clone();
            let r = montecarlo::run(&spec, Shard::ALL, p.simulation.threads, &mut |_, _| {})?;
            let mut cells = vec![Cell::text(name.clone()), Cell::text(cl.letter().to_string())];
            for k in ks {
                let e = pooled_reduction(&r, cl, k, &|x| x.ride.rms_acc_m_s2);
                if k == SEMI && cl == RoadClass::B {
                    fuzzy_b.push((name.clone(), e));
                }
                cells.push(Cell::text(est(&e, 1)));
            }
            cells.push(Cell::text(est(&pooled_reduction(&r, cl, SEMI, &|x| x.ride.rms_road_holding_m), 1)));
            t.row(cells);
            progress.advance(1);
        }
    }
    sec.push(Block::List(descr));
    sec.table(t);
    // the thesis's formulation read literally, and the envelope of an ideal damper
    let b = inp.bingham;
    let ep = &p.envelope;
    let literal = DamperModel::Literal(LiteralForce { c: inp.shear, i_max_a: b.i_max_a, tau_s: b.tau_s });
    let ideal = DamperModel::Viscous(ViscousDamper {
        c_min_n_s_m: ep.c_low_n_s_m,
        c_max_n_s_m: ep.c_high_n_s_m,
        i_max_a: b.i_max_a,
        tau_s: b.tau_s,
    });
    sec.para(format!(
        "Two more readings bound the question. Eqs. 8.10-8.12 read literally put the damper force into the input \
            vector u = [F_d, z_r, ż_r] in place of C1, and the fuzzy output is a signed current (Table 8.3: −0.5 to \
            0.5 A): F_d = sgn(I) F(|I|) with no velocity dependence, a force that can push as well as resist (an \
            active actuator of {:.0}-{:.0} N, not an MR damper; a negative mean power means it feeds energy in). The \
            envelope is what any semi-active damper could reach on this car: an ideal variable viscous damper between \
            {} and {} N·s/m (switched by on-off skyhook, set by continuous skyhook or by the fuzzy rule base), and the \
            ideal active skyhook F_d = C1 v_rel + c_sky ẋ1 (c_sky = {} N·s/m), a linear system whose stationary \
            response the tests check against the Lyapunov solution.",
        inp.shear[3],
        b.peak_force(b.i_max_a),
        ep.c_low_n_s_m,
        ep.c_high_n_s_m,
        inp.control.c_sky
    ));
    let mut t = Table::new(
        format!(
            "The literal reading and the envelope at {} m/s (paired % reductions vs passive C1, 95 % CI; mean power of \
                the force element; fraction of time a wheel is off the road)",
            cp.speed_m_s
        ),
        &[
            "reading",
            "controller",
            "class",
            "RMS acc. reduction",
            "road-holding reduction",
            "mean power [W]",
            "airborne [%]",
        ],
    );
    let cases: Vec<(&str, &DamperModel, Vec<ControllerKind>)> = vec![
        ("literal eqs. 8.10-8.12", &literal, vec![SEMI]),
        ("ideal variable viscous", &ideal, vec![ControllerKind::SkyhookOnOff, ControllerKind::Skyhook, SEMI]),
        ("active skyhook (ideal actuator)", &inp.damper, vec![ControllerKind::ActiveSkyhook]),
    ];
    let mut env_b_d: Vec<(String, f64, f64)> = Vec::new();
    for (name, d, ks) in cases {
        let mut per: Vec<(ControllerKind, Vec<f64>)> = ks.iter().map(|k| (*k, Vec::new())).collect();
        for &cl in &classes {
            let mut spec = quarter_spec(inp, p);
            spec.classes = vec![cl];
            spec.speeds_m_s = vec![cp.speed_m_s];
            spec.realisations = cp.realisations;
            spec.controllers = std::iter::once(ControllerKind::Passive).chain(ks.iter().copied()).collect();
            spec.damper = d.clone();
            let r = montecarlo::run(&spec, Shard::ALL, p.simulation.threads, &mut |_, _| {})?;
            for (k, v) in per.iter_mut() {
                let a = pooled_reduction(&r, cl, *k, &|x| x.ride.rms_acc_m_s2);
                let h = pooled_reduction(&r, cl, *k, &|x| x.ride.rms_road_holding_m);
                let recs: Vec<&RunRecord> = r.records.iter().filter(|x| x.controller == *k).collect();
                let pw = Estimate::from(&recs.iter().map(|x| x.ride.damper_power_w).collect::<Vec<_>>());
                let air = Estimate::from(&recs.iter().map(|x| 100.0 * x.ride.airborne_fraction).collect::<Vec<_>>());
                t.row(vec![
                    Cell::text(name),
                    Cell::text(k.name()),
                    Cell::text(cl.letter().to_string()),
                    Cell::text(est(&a, 1)),
                    Cell::text(est(&h, 1)),
                    Cell::text(est(&pw, 1)),
                    Cell::text(est(&air, 2)),
                ]);
                v.push(a.mean);
            }
        }
        for (k, v) in per {
            if v.len() == 2 {
                env_b_d.push((format!("{name}, {}", k.name()), v[0], v[1]));
            }
        }
    }
    sec.table(t);
    // how strong the envelope would have to be
    let published: f64 = ch.claim("c8.acc_red_B").value.parse().unwrap_or(f64::NAN);
    let published_d: f64 = ch.claim("c8.acc_red_D").value.parse().unwrap_or(f64::NAN);
    let mut hdr2 = vec!["envelope setting".to_owned()];
    hdr2.extend(classes.iter().map(|c| format!("class {}: RMS acc. reduction", c.letter())));
    hdr2.extend(classes.iter().map(|c| format!("class {}: road-holding reduction", c.letter())));
    let hdr2r: Vec<&str> = hdr2.iter().map(String::as_str).collect();
    let mut t2 = Table::new(
        format!("Envelope strength study at {} m/s: paired % reductions vs passive C1 (95 % CI)", cp.speed_m_s),
        &hdr2r,
    );
    let mut settings_list: Vec<(String, DamperModel, ControllerKind, ControlParamsOverride)> = Vec::new();
    for &ch_ in &ep.c_high_sweep_n_s_m {
        settings_list.push((
            format!("variable viscous {:.0}-{:.0} N·s/m, skyhook-on-off", ep.c_low_n_s_m, ch_),
            DamperModel::Viscous(ViscousDamper {
                c_min_n_s_m: ep.c_low_n_s_m,
                c_max_n_s_m: ch_,
                i_max_a: b.i_max_a,
                tau_s: b.tau_s,
            }),
            ControllerKind::SkyhookOnOff,
            None,
        ));
    }
    for &cs in &ep.c_sky_sweep_n_s_m {
        settings_list.push((
            format!("active skyhook, c_sky = {cs:.0} N·s/m"),
            inp.damper.clone(),
            ControllerKind::ActiveSkyhook,
            Some(cs),
        ));
    }
    let mut matches = Vec::new();
    for (name, d, k, c_sky) in settings_list {
        let mut acc = Vec::new();
        let mut hold = Vec::new();
        for &cl in &classes {
            let mut spec = quarter_spec(inp, p);
            spec.classes = vec![cl];
            spec.speeds_m_s = vec![cp.speed_m_s];
            spec.realisations = cp.realisations;
            spec.controllers = vec![ControllerKind::Passive, k];
            spec.damper = d.clone();
            if let Some(cs) = c_sky {
                spec.control.c_sky = cs;
            }
            let r = montecarlo::run(&spec, Shard::ALL, p.simulation.threads, &mut |_, _| {})?;
            acc.push(pooled_reduction(&r, cl, k, &|x| x.ride.rms_acc_m_s2));
            hold.push(pooled_reduction(&r, cl, k, &|x| x.ride.rms_road_holding_m));
        }
        if classes == [RoadClass::B, RoadClass::D]
            && (acc[0].mean - published).abs() <= 0.1 * published
            && (acc[1].mean - published_d).abs() <= 0.1 * published_d
        {
            matches.push(name.clone());
        }
        let mut row = vec![Cell::text(name)];
        row.extend(acc.iter().map(|e| Cell::text(est(e, 1))));
        row.extend(hold.iter().map(|e| Cell::text(est(e, 1))));
        t2.row(row);
    }
    progress.finish();
    sec.table(t2);
    if published.is_finite() && published_d.is_finite() {
        let msg = if matches.is_empty() {
            format!(
                "No envelope setting in the study gives both published comfort reductions ({published} % on B and \
                    {published_d} % on D) within ±10 %."
            )
        } else {
            format!(
                "Envelope settings that give both published comfort reductions ({published} % on B, {published_d} % on \
                    D) within ±10 %: {}. These are linear (or switched linear) force laws; none is the Table 8.1 MR \
                    damper.",
                matches.join("; ")
            )
        };
        sec.rich(vec![
            Inline::Strong("Which assumption gives the published reductions. ".into()),
            Inline::Text(msg.clone()),
        ]);
        ch.findings.push(msg);
    }
    if classes.len() == 2 && published_d.is_finite() {
        let lines: Vec<String> =
            env_b_d.iter().map(|(n, bv, dv)| format!("{n}: {bv:.1} % (B) / {dv:.1} % (D)")).collect();
        let msg = format!(
            "The thesis reports nearly the same reduction on both roads ({published} % on B, {published_d} % on D). A \
                linear (viscous) force law responds to a road class in proportion to its amplitude, so its percentages \
                do not depend on the class; friction-type (Bingham, tanh) dampers do, strongly, because their yield \
                force is fixed while the road amplitude grows fourfold from B to D. At {} m/s: {}.",
            cp.speed_m_s,
            lines.join("; ")
        );
        sec.rich(vec![Inline::Strong("Class dependence. ".into()), Inline::Text(msg.clone())]);
        ch.findings.push(msg);
    }
    if !fuzzy_b.is_empty() && published.is_finite() {
        let mut hits: Vec<String> = fuzzy_b
            .iter()
            .filter(|(_, e)| e.ci95.is_finite() && (e.mean - published).abs() <= e.ci95.max(0.1 * published))
            .map(|(n, _)| format!("fuzzy on {n}"))
            .collect();
        hits.extend(
            env_b_d.iter().filter(|(_, bv, _)| (bv - published).abs() <= 0.1 * published).map(|(n, _, _)| n.clone()),
        );
        let (lo, hi) =
            fuzzy_b.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), (_, e)| (a.min(e.mean), b.max(e.mean)));
        let msg = format!(
            "Across the damper readings the fuzzy controller's class-B reduction at {} m/s ranges from {lo:.1} % to \
                {hi:.1} % (published: {published} %). {}",
            cp.speed_m_s,
            if hits.is_empty() {
                "No damper reading with the thesis's controller, and none of the default envelope settings above, \
                    reproduces the published value within its 95 % interval or ±10 %; the strength study says what \
                    would."
                    .to_owned()
            } else {
                format!("Within the 95 % interval (or ±10 %) of the published value: {}.", hits.join(", "))
            }
        );
        sec.rich(vec![Inline::Strong("Which reading gives the published number. ".into()), Inline::Text(msg.clone())]);
        ch.findings.push(msg);
    }
    ch.sections.push(sec);
    Ok(())
}

// ---------------------------------------------------------------------------------------------

/// Passes every `step`-th sample on.
struct Decimate<'a>(&'a mut dyn TraceObserver, usize);

impl TraceObserver for Decimate<'_> {
    fn wants_traces(&self) -> bool {
        self.0.wants_traces()
    }
    fn on_trace(&mut self, trace: &mrlab_core::trace::TraceSet) {
        self.0.on_trace(&trace.decimated(self.1));
    }
}

/// Showcase runs streamed to the trace observer (the rerun recording in `make`).
pub(crate) fn traces(ch: &mut Chapter<'_>, inp: &Inputs, p: &Params, obs: &mut dyn TraceObserver) -> Result<()> {
    let rp = &p.rerun;
    let mut dec = Decimate(obs, rp.decimate);
    let obs: &mut dyn TraceObserver = &mut dec;
    let mut sec = Section::new("recording", "Simulation traces in rerun");
    let dt = p.simulation.dt_s;
    let n = (rp.duration_s / dt) as usize + 1;
    let mut paths = Vec::new();
    for class in inp.sim_classes.clone() {
        let (z, _) = road::filtered_white_noise(class, rp.speed_m_s, dt, n, p.simulation.first_seed);
        let road_in = RoadInput { dt_s: dt, z_m: vec![z] };
        let tag = path_segment(&format!("{}_{}ms", class.letter(), rp.speed_m_s));
        for k in ControllerKind::ALL {
            let entity = format!("quarter_car/{tag}/{}", k.name());
            quarter::simulate(&inp.car, &road_in, &settings(inp, k, &inp.damper, 0.0), &entity, obs)?;
            paths.push(entity);
        }
        let spec = SweepSpec {
            vehicle: Vehicle::ThreeWheeler(inp.tw),
            road: RoadModel::Harmonic { rho: p.three_wheeler.rho },
            classes: vec![class],
            speeds_m_s: vec![rp.speed_m_s],
            controllers: vec![ControllerKind::Passive],
            realisations: 1,
            duration_s: rp.duration_s,
            warmup_s: 0.0,
            ..quarter_spec(inp, p)
        };
        let road3 = spec.road_input(&montecarlo::Job {
            index: 0,
            class,
            speed_m_s: rp.speed_m_s,
            seed: p.simulation.first_seed,
        });
        for k in [ControllerKind::Passive, SEMI] {
            let entity = format!("three_wheeler/{tag}/{}", k.name());
            three_wheeler::simulate(&inp.tw, &road3, &settings(inp, k, &inp.damper, 0.0), &entity, obs)?;
            paths.push(entity);
        }
    }
    sec.para(format!(
        "`make` streams {} runs ({} s each, every {}th sample of the {} ms step) to reports/ch8.rrd: road input, body \
            and wheel motion, accelerations, suspension travel, tyre force, damper force and coil current, under \
            <vehicle>/<road>/<controller>/… entity paths, with a blueprint that opens one tab of time-series plots per \
            run. Open it with `mrlab view reports/ch8.rrd` (needs the rerun viewer, `pip install rerun-sdk==0.36.3`). \
            Runs:",
        paths.len(),
        rp.duration_s,
        rp.decimate,
        dt * 1e3
    ));
    sec.push(Block::List(paths.iter().map(|p| vec![Inline::Code(p.clone())]).collect()));
    ch.sections.push(sec);
    Ok(())
}
