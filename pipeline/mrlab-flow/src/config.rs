//! The damper description a user writes (TOML; lengths in mm, pressures in MPa, SI inside).
//!
//! ```toml
//! name = "Model-Mixed (Table 7.1)"
//! mode = "mixed"                  # shear | flow | mixed
//! [geometry]
//! bore_diameter_mm = 32           # cylinder bore
//! piston_diameter_mm = 30         # shear/mixed: the piston; flow: the channel's core
//! gap_mm = 1
//! gap_length_mm = 30              # the gap along the piston
//! active_length_mm = 30           # its magnetised part (default: all of it)
//! rod_diameter_mm = 5
//! [fluid]
//! name = "MRF-132DG"
//! law = "bingham"                 # bingham | herschel-bulkley | bi-viscous
//! density_kg_m3 = 3000
//! viscosity_pa_s = 0.112          # plastic viscosity (HB: the consistency K, Pa·sⁿ)
//! flow_index = 1.0                # Herschel-Bulkley n
//! pre_yield_viscosity_ratio = 1000  # bi-viscous μ_pre / μ_p
//! [fluid.field]                   # τ_y(B(I)): B against I, and τ_y(B) (eq. 7.2)
//! current_a = [0.1, 0.2, 0.3, 0.4, 0.5]
//! flux_density_t = [0.094, 0.11, 0.126, 0.14, 0.155]
//! yield_polynomial_pa = [100, 10300, 119100, -132400, 39700]   # ascending powers of B [T]
//! [accumulator]
//! precharge_mpa = 1.0             # absolute, at mid-stroke
//! gas_volume_cm3 = 20
//! polytropic_index = 1.4
//! [effects]
//! inertia = true
//! minor_loss_coefficient = 1.5    # entry 0.5 + exit 1.0
//! ```

use serde::Deserialize;

use crate::damper::{Accumulator, Damper, DamperGeometry, Effects, Fluid, Mode};
use crate::fluid::{EQ_7_2_PA, FieldYield, Law};
use crate::{FlowError, Result};

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawDamper {
    name: Option<String>,
    mode: String,
    geometry: RawGeometry,
    fluid: RawFluid,
    accumulator: Option<RawAccumulator>,
    effects: Option<RawEffects>,
    ambient_mpa: Option<f64>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawGeometry {
    bore_diameter_mm: Option<f64>,
    piston_diameter_mm: f64,
    gap_mm: f64,
    gap_length_mm: f64,
    active_length_mm: Option<f64>,
    rod_diameter_mm: f64,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawFluid {
    name: Option<String>,
    law: Option<String>,
    density_kg_m3: f64,
    viscosity_pa_s: f64,
    flow_index: Option<f64>,
    pre_yield_viscosity_ratio: Option<f64>,
    field: Option<RawField>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawField {
    current_a: Vec<f64>,
    flux_density_t: Vec<f64>,
    yield_polynomial_pa: Option<Vec<f64>>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawAccumulator {
    precharge_mpa: f64,
    gas_volume_cm3: f64,
    polytropic_index: Option<f64>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawEffects {
    inertia: Option<bool>,
    minor_loss_coefficient: Option<f64>,
}

/// The default pre-yield to plastic viscosity ratio of the bi-viscous law.
pub const DEFAULT_PRE_YIELD_RATIO: f64 = 1000.0;

/// Parses and validates a damper TOML. `file` names it in errors.
///
/// # Errors
/// [`FlowError::Config`] naming the field (TOML syntax errors carry the line and column).
pub fn parse(text: &str, file: &str) -> Result<Damper> {
    let raw: RawDamper = toml::from_str(text).map_err(|e| {
        let (line, col) = e.span().map_or((0, 0), |s| line_col(text, s.start));
        FlowError::Config {
            file: if line > 0 { format!("{file}:{line}:{col}") } else { file.into() },
            field: "(toml)".into(),
            message: e.message().to_owned(),
        }
    })?;
    let bad = |f: &str, m: String| FlowError::Config { file: file.into(), field: f.into(), message: m };
    let mode: Mode = raw.mode.parse().map_err(|m: String| bad("mode", m))?;
    let g = &raw.geometry;
    let mm = 1e-3;
    let bore = match (g.bore_diameter_mm, mode) {
        (Some(b), _) => b,
        (None, Mode::Shear | Mode::Mixed) => g.piston_diameter_mm + 2.0 * g.gap_mm,
        (None, Mode::Flow) => {
            return Err(bad(
                "geometry.bore_diameter_mm",
                "missing: a flow-mode damper needs the cylinder bore (the channel is inside the piston)".into(),
            ));
        }
    };
    let geometry = DamperGeometry {
        bore_radius_m: 0.5 * bore * mm,
        gap_inner_radius_m: 0.5 * g.piston_diameter_mm * mm,
        gap_m: g.gap_mm * mm,
        gap_length_m: g.gap_length_mm * mm,
        active_length_m: g.active_length_mm.unwrap_or(g.gap_length_mm) * mm,
        rod_radius_m: 0.5 * g.rod_diameter_mm * mm,
    };
    let f = &raw.fluid;
    let law_name = f.law.as_deref().ok_or_else(|| {
        bad("fluid.law", "missing: an MR fluid needs a yield law (bingham, herschel-bulkley or bi-viscous)".into())
    })?;
    let law = match law_name {
        "bingham" => Law::Bingham { yield_stress_pa: 0.0, plastic_viscosity_pa_s: f.viscosity_pa_s },
        "herschel-bulkley" => Law::HerschelBulkley {
            yield_stress_pa: 0.0,
            consistency_pa_sn: f.viscosity_pa_s,
            flow_index: f.flow_index.ok_or_else(|| {
                bad(
                    "fluid.flow_index",
                    "missing: a herschel-bulkley fluid needs its flow index n (with \
                    n = 1 it is a Bingham fluid: write law = \"bingham\")"
                        .into(),
                )
            })?,
        },
        "bi-viscous" => Law::BiViscous {
            yield_stress_pa: 0.0,
            plastic_viscosity_pa_s: f.viscosity_pa_s,
            pre_yield_viscosity_pa_s: f.viscosity_pa_s * f.pre_yield_viscosity_ratio.unwrap_or(DEFAULT_PRE_YIELD_RATIO),
        },
        other => {
            return Err(bad(
                "fluid.law",
                format!(
                    "unknown law '{other}' (expected bingham, herschel-bulkley or \
            bi-viscous)"
                ),
            ));
        }
    };
    if f.flow_index.is_some() && law_name != "herschel-bulkley" {
        return Err(bad(
            "fluid.flow_index",
            format!("only a herschel-bulkley fluid has a flow index (law is '{law_name}')"),
        ));
    }
    if f.pre_yield_viscosity_ratio.is_some() && law_name != "bi-viscous" {
        return Err(bad(
            "fluid.pre_yield_viscosity_ratio",
            format!("only a bi-viscous fluid has a pre-yield viscosity (law is '{law_name}')"),
        ));
    }
    let field = f.field.as_ref().ok_or_else(|| {
        bad(
            "fluid.field",
            "missing: the yield stress needs [fluid.field] with \
            current_a and flux_density_t (and yield_polynomial_pa, default eq. 7.2)"
                .into(),
        )
    })?;
    let field = FieldYield {
        current_a: field.current_a.clone(),
        flux_density_t: field.flux_density_t.clone(),
        yield_poly_pa: field.yield_polynomial_pa.clone().unwrap_or_else(|| EQ_7_2_PA.to_vec()),
    };
    let acc = raw.accumulator.as_ref();
    let accumulator = Accumulator {
        precharge_pa: acc.map_or(1.0, |a| a.precharge_mpa) * 1e6,
        gas_volume_m3: acc.map_or(20.0, |a| a.gas_volume_cm3) * 1e-6,
        polytropic_index: acc.and_then(|a| a.polytropic_index).unwrap_or(1.4),
    };
    let eff = raw.effects.as_ref();
    let effects = Effects {
        inertia: eff.and_then(|e| e.inertia).unwrap_or(true),
        minor_loss_coefficient: eff.and_then(|e| e.minor_loss_coefficient).unwrap_or(1.5),
    };
    let damper = Damper {
        name: raw.name.clone().unwrap_or_else(|| format!("{} mode damper", mode.name())),
        mode,
        geometry,
        fluid: Fluid {
            name: f.name.clone().unwrap_or_else(|| "MR fluid".into()),
            density_kg_m3: f.density_kg_m3,
            law,
            field,
        },
        accumulator,
        effects,
        ambient_pa: raw.ambient_mpa.unwrap_or(0.101_325) * 1e6,
    };
    damper.validate(file)?;
    Ok(damper)
}

/// Reads and validates a damper TOML file.
///
/// # Errors
/// I/O or [`FlowError::Config`].
pub fn read(path: &std::path::Path) -> Result<Damper> {
    let text =
        std::fs::read_to_string(path).map_err(|source| FlowError::Io { path: path.display().to_string(), source })?;
    parse(&text, &path.display().to_string())
}

fn line_col(text: &str, offset: usize) -> (usize, usize) {
    let before = &text[..offset.min(text.len())];
    let line = before.matches('\n').count() + 1;
    let col = before.rsplit('\n').next().map_or(0, |l| l.chars().count()) + 1;
    (line, col)
}

/// The thesis's three dampers (Table 7.1 with Table 7.6's flux densities), shipped as
/// `datasets/params/ch7/{shear,flow,mixed}.toml`.
pub fn preset_text(mode: Mode) -> &'static str {
    match mode {
        Mode::Shear => include_str!("../../../datasets/params/ch7/shear.toml"),
        Mode::Flow => include_str!("../../../datasets/params/ch7/flow.toml"),
        Mode::Mixed => include_str!("../../../datasets/params/ch7/mixed.toml"),
    }
}

/// The thesis's damper of a mode (see [`preset_text`]).
///
/// # Errors
/// Never for the shipped presets (they are tested).
pub fn preset(mode: Mode) -> Result<Damper> {
    parse(preset_text(mode), &format!("datasets/params/ch7/{}.toml", mode.name()))
}
