//! Chapter 8 inputs: the thesis tables and mrlab's simulation settings.

use serde::Deserialize;

use mrlab_vehicle::control::ControlParams;
use mrlab_vehicle::damper::{BinghamDamper, DamperModel, FittedDamper, PolyDamper, YieldSplit};
use mrlab_vehicle::fuzzy::{Mamdani, term_index};
use mrlab_vehicle::quarter::QuarterCar;
use mrlab_vehicle::road::RoadClass;
use mrlab_vehicle::three_wheeler::ThreeWheeler;

use crate::chapter::Chapter;
use crate::{ReproError, Result};
use mrlab_core::table::CsvTable;

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct SimP {
    pub dt_s: f64,
    pub duration_s: f64,
    pub warmup_s: f64,
    pub realisations: usize,
    pub first_seed: u64,
    pub speeds_m_s: Vec<f64>,
    pub classes: Vec<String>,
    pub resonance_speed_m_s: f64,
    pub threads: usize,
}

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct DamperP {
    pub model: String,
    pub i_max_a: f64,
    pub tau_s: f64,
    pub bingham: BinghamP,
    pub tanh_viscous: TanhP,
    pub fitted: FittedP,
}

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct BinghamP {
    pub stroke_amplitude_m: f64,
    pub stroke_frequency_hz: f64,
    pub alternative_frequencies_hz: Vec<f64>,
    pub v_smooth_m_s: f64,
}

impl BinghamP {
    /// Peak velocity of the reference stroke at `f` [m/s].
    pub fn v_ref(&self, f: f64) -> f64 {
        std::f64::consts::TAU * f * self.stroke_amplitude_m
    }
}

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct TanhP {
    pub v_smooth_m_s: f64,
    pub viscous_n_s_m: f64,
}

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct FittedP {
    pub model_file: String,
}

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct EnvelopeP {
    pub c_low_n_s_m: f64,
    pub c_high_n_s_m: f64,
    pub c_high_sweep_n_s_m: Vec<f64>,
    pub c_sky_sweep_n_s_m: Vec<f64>,
}

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct CompareP {
    pub classes: Vec<String>,
    pub speed_m_s: f64,
    pub realisations: usize,
}

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct ControlP {
    pub c_sky_n_s_m: f64,
}

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct TwP {
    pub class: String,
    pub speed_m_s: f64,
    pub rho: f64,
    pub realisations: usize,
}

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct BbP {
    pub speed_m_s: f64,
    pub lead_in_m: f64,
    pub run_out_m: f64,
}

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct SensP {
    pub viscous_n_s_m: Vec<f64>,
    pub v_smooth_m_s: Vec<f64>,
    pub class: String,
    pub speed_m_s: f64,
    pub realisations: usize,
    pub force_scale: Vec<f64>,
}

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct RerunP {
    pub speed_m_s: f64,
    pub duration_s: f64,
    pub decimate: usize,
}

/// `datasets/params/ch8.toml`.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct Params {
    pub simulation: SimP,
    pub damper: DamperP,
    pub control: ControlP,
    pub comparison: CompareP,
    pub envelope: EnvelopeP,
    pub three_wheeler: TwP,
    pub belgian_block: BbP,
    pub sensitivity: SensP,
    pub rerun: RerunP,
}

/// Everything read from the thesis tables.
#[derive(Debug, Clone)]
pub(crate) struct Inputs {
    pub car: QuarterCar,
    pub tw: ThreeWheeler,
    pub shear: [f64; 4],
    pub mixed: [f64; 4],
    pub rules: [[usize; 5]; 5],
    pub pid: (f64, f64, f64),
    /// Table 8.2: class, printed Gq(n0) [m³].
    pub classes: Vec<(RoadClass, f64)>,
    /// The in-loop damper of every run (the `model` of ch8.toml).
    pub damper: DamperModel,
    /// The Bingham reading (shear column) at the default stroke frequency.
    pub bingham: BinghamDamper,
    /// Its split of F(I) by Table 7.6 (shear and mixed column).
    pub split: YieldSplit,
    pub split_mixed: YieldSplit,
    /// The tanh-viscous reading (shear column).
    pub tanh: PolyDamper,
    /// The chapter-5 global Spencer model, when chapter 5 wrote it.
    pub fitted: Option<(DamperModel, String)>,
    pub control: ControlParams,
    pub sim_classes: Vec<RoadClass>,
}

fn bad(id: &str, m: impl Into<String>) -> ReproError {
    ReproError::Dataset { id: id.to_owned(), message: m.into() }
}

fn symbol_values(t: &CsvTable, id: &str) -> Result<Vec<(String, f64)>> {
    let sym = t.col("symbol")?;
    let vals = t.num("value")?;
    if vals.is_empty() {
        return Err(bad(id, "no rows"));
    }
    Ok(t.rows.iter().zip(vals).map(|(r, v)| (r[sym].trim().to_owned(), v)).collect())
}

fn get(v: &[(String, f64)], id: &str, s: &str) -> Result<f64> {
    v.iter().find(|(k, _)| k == s).map(|(_, x)| *x).ok_or_else(|| bad(id, format!("symbol '{s}' missing")))
}

pub(crate) fn read(ch: &mut Chapter<'_>) -> Result<(Inputs, Params)> {
    let pp = ch.dataset("params.ch8")?;
    let text = std::fs::read_to_string(&pp).map_err(|e| bad("params.ch8", format!("{}: {e}", pp.display())))?;
    let p: Params = toml::from_str(&text).map_err(|e| bad("params.ch8", format!("{}: {e}", pp.display())))?;

    let id = "thesis.table_8_5_quarter_car";
    let t = CsvTable::read(&ch.dataset(id)?)?;
    let v = symbol_values(&t, id)?;
    let car = QuarterCar {
        m_s_kg: get(&v, id, "M1")?,
        m_u_kg: get(&v, id, "M2")?,
        k_s_n_m: get(&v, id, "K1")?,
        k_t_n_m: get(&v, id, "K2")?,
        c_s_n_s_m: get(&v, id, "C1")?,
        c_t_n_s_m: get(&v, id, "C2")?,
    };

    let id = "thesis.table_8_6_three_wheeler";
    let t = CsvTable::read(&ch.dataset(id)?)?;
    let v = symbol_values(&t, id)?;
    let g = |s: &str| get(&v, id, s);
    let tw = ThreeWheeler {
        m_s_kg: g("Ms")?,
        i_pitch_kg_m2: g("Iy")?,
        i_roll_kg_m2: g("Ix")?,
        m_u_kg: [g("Ma")?, g("Mb")?, g("Mc")?],
        k_s_n_m: [g("Ka1")?, g("Kb1")?, g("Kc1")?],
        k_t_n_m: [g("Ka2")?, g("Kb2")?, g("Kc2")?],
        c_t_n_s_m: [g("Ca")?, g("Cb")?, g("Cc")?],
        c_s_n_s_m: [0.0; 3],
        l_lat_m: [g("l1")?, g("l2")?],
        l_long_m: [g("l3")?, g("l4")?],
    }
    .with_damping_ratio(car.damping_ratio());

    let id = "thesis.table_8_1_force_polynomial";
    let t = CsvTable::read(&ch.dataset(id)?)?;
    let sh = t.num("shear_mode")?;
    let mx = t.num("mixed_mode")?;
    if sh.len() != 4 || mx.len() != 4 {
        return Err(bad(id, "expected the four coefficients C1..C4"));
    }
    let shear = [sh[0], sh[1], sh[2], sh[3]];
    let mixed = [mx[0], mx[1], mx[2], mx[3]];

    let id = "thesis.table_8_3_fuzzy_rules";
    let t = CsvTable::read(&ch.dataset(id)?)?;
    let mut rules = [[0usize; 5]; 5];
    if t.rows.len() != 5 || t.header.len() != 6 {
        return Err(bad(id, "expected a 5 x 5 rule table with row and column labels"));
    }
    for (i, r) in t.rows.iter().enumerate() {
        if term_index(&r[0]) != Some(i) {
            return Err(bad(
                id,
                format!("row {} label '{}': expected {}", i + 1, r[0], mrlab_vehicle::fuzzy::TERMS[i]),
            ));
        }
        for j in 0..5 {
            rules[i][j] = term_index(&r[j + 1]).ok_or_else(|| {
                bad(id, format!("row {} column {}: '{}' is not one of NL NM S PM PL", i + 1, j + 2, r[j + 1]))
            })?;
        }
    }

    let id = "thesis.table_8_4_pid";
    let t = CsvTable::read(&ch.dataset(id)?)?;
    let pid = (t.num("Kp")?[0], t.num("Ki")?[0], t.num("Kd")?[0]);

    let id = "thesis.table_8_2_road_classes";
    let t = CsvTable::read(&ch.dataset(id)?)?;
    let cls = t.col("class")?;
    let gq = t.num("Gq_n0_1e-6_m3")?;
    let classes =
        t.rows.iter().zip(gq).map(|(r, g)| Ok((RoadClass::parse(&r[cls])?, g * 1e-6))).collect::<Result<Vec<_>>>()?;

    let id = "thesis.table_7_6_flux_yield";
    let t = CsvTable::read(&ch.dataset(id)?)?;
    let tau_y: Vec<(f64, f64)> = t.num("current_a")?.into_iter().zip(t.num("yield_stress_pa")?).collect();
    let split = BinghamDamper::split(shear, &tau_y)
        .ok_or_else(|| bad(id, "needs at least two currents with different yield stresses"))?;
    let split_mixed = BinghamDamper::split(mixed, &tau_y)
        .ok_or_else(|| bad(id, "needs at least two currents with different yield stresses"))?;
    let dp = &p.damper;
    let bp = &dp.bingham;
    if !(bp.stroke_amplitude_m > 0.0 && bp.stroke_frequency_hz > 0.0 && bp.v_smooth_m_s > 0.0) {
        return Err(bad("params.ch8", "damper.bingham: stroke amplitude, frequency and v_smooth must be > 0"));
    }
    let bingham = BinghamDamper::from_split(
        shear,
        &split,
        bp.v_ref(bp.stroke_frequency_hz),
        bp.v_smooth_m_s,
        dp.i_max_a,
        dp.tau_s,
    );
    let tanh = PolyDamper {
        c: shear,
        v_smooth_m_s: dp.tanh_viscous.v_smooth_m_s,
        viscous_n_s_m: dp.tanh_viscous.viscous_n_s_m,
        i_max_a: dp.i_max_a,
        tau_s: dp.tau_s,
    };
    let damper = match dp.model.as_str() {
        "bingham" => DamperModel::Bingham(bingham),
        "tanh-viscous" => DamperModel::TanhViscous(tanh),
        m => return Err(bad("params.ch8", format!("damper.model '{m}': expected bingham or tanh-viscous"))),
    };
    // the chapter-5 model, when present (it needs the real records)
    let mpath = ch.ctx.out_dir.join(&dp.fitted.model_file);
    let fitted = if mpath.exists() {
        let saved = mrlab_damper::saved::SavedModel::load(&mpath)?;
        match saved.fitted {
            mrlab_damper::saved::Fitted::Parametric(id) => {
                let label = format!("{} (global, {} tests)", id.model.title(), saved.training.len());
                let f = FittedDamper::new(*id, saved.command_range, 1.0, dp.tau_s, label.clone())?;
                Some((DamperModel::Fitted(Box::new(f)), label))
            }
            mrlab_damper::saved::Fitted::Svr(_) => {
                return Err(bad(
                    "params.ch8",
                    format!(
                        "{}: a support-vector model has no states to run in a vehicle; save a parametric model",
                        mpath.display()
                    ),
                ));
            }
        }
    } else {
        None
    };
    let control = ControlParams { fuzzy: Mamdani::table_8_3(rules), pid, c_sky: p.control.c_sky_n_s_m };
    let sim_classes =
        p.simulation.classes.iter().map(|c| RoadClass::parse(c)).collect::<std::result::Result<Vec<_>, _>>()?;
    for (k, v) in [
        ("ch8.dt_s", p.simulation.dt_s.to_string()),
        ("ch8.duration_s", p.simulation.duration_s.to_string()),
        ("ch8.warmup_s", p.simulation.warmup_s.to_string()),
        ("ch8.realisations", p.simulation.realisations.to_string()),
        ("ch8.first_seed", p.simulation.first_seed.to_string()),
        ("ch8.speeds_m_s", format!("{:?}", p.simulation.speeds_m_s)),
        ("ch8.damper.model", p.damper.model.clone()),
        ("ch8.damper.bingham.stroke", format!("{} m at {} Hz", bp.stroke_amplitude_m, bp.stroke_frequency_hz)),
        ("ch8.damper.bingham.v_smooth_m_s", bp.v_smooth_m_s.to_string()),
        ("ch8.damper.tanh_viscous.v_smooth_m_s", p.damper.tanh_viscous.v_smooth_m_s.to_string()),
        ("ch8.damper.tanh_viscous.viscous_n_s_m", p.damper.tanh_viscous.viscous_n_s_m.to_string()),
        ("ch8.damper.i_max_a", p.damper.i_max_a.to_string()),
        ("ch8.damper.tau_s", p.damper.tau_s.to_string()),
        (
            "ch8.damper.fitted",
            if fitted.is_some() {
                p.damper.fitted.model_file.clone()
            } else {
                format!("{} (absent)", p.damper.fitted.model_file)
            },
        ),
        ("ch8.c_sky_n_s_m", p.control.c_sky_n_s_m.to_string()),
        ("ch8.three_wheeler.zeta", format!("{:.4}", car.damping_ratio())),
    ] {
        ch.param(k, v);
    }
    Ok((
        Inputs {
            car,
            tw,
            shear,
            mixed,
            rules,
            pid,
            classes,
            damper,
            bingham,
            split,
            split_mixed,
            tanh,
            fitted,
            control,
            sim_classes,
        },
        p,
    ))
}
