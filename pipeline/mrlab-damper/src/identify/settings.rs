//! What an identification is asked to do: the integration scheme, windows, search budget,
//! command laws, the command filter `η` and the parameter ranges.

use serde::{Deserialize, Serialize};

use mrlab_optim::pso::{Boundary, PsoSettings};

use crate::integrate::Scheme;
use crate::model::{CommandLaw, Layout, ModelKind, ParamLaw, ParamSpec};
use crate::{DamperError, Result};

/// The command filter `du/dt = −η (u − command)` of Spencer et al. (1997).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(tag = "type", rename_all = "snake_case")]
pub enum Eta {
    /// No filter: the model sees the command as recorded.
    None,
    /// A fixed `η` [1/s].
    Fixed {
        /// `η` [1/s].
        eta_1_s: f64,
    },
    /// `η` fitted (only identifiable when a record's command varies in time).
    Fit,
}

/// Range of a fitted command-filter rate η [1/s] (searched on a log scale) and its start.
pub const ETA_FIT_RANGE_1_S: (f64, f64) = (0.1, 1000.0);
/// Start of a fitted η [1/s].
pub const ETA_FIT_START_1_S: f64 = 50.0;

/// PSO particles when the settings leave them at 0: 10 + 3 per free parameter.
pub fn default_particles(free: usize) -> usize {
    10 + 3 * free
}

/// The global search's PSO constants (inertia 0.72, acceleration 1.49 each: Clerc's constriction
/// values; velocities clamped to 0.2 of the unit cube; reflecting walls).
pub(super) fn pso_settings(particles: usize, iterations: usize, seed: u64) -> PsoSettings {
    PsoSettings {
        particles,
        iterations,
        w: 0.72,
        w_damp: 1.0,
        c1: 1.49,
        c2: 1.49,
        velocity_clamp: Some(0.2),
        boundary: Boundary::Reflect,
        seed,
    }
}

impl std::fmt::Display for Eta {
    /// As [`Eta::parse`] reads it: `none`, `fit` or the rate in 1/s.
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Self::None => f.write_str("none"),
            Self::Fit => f.write_str("fit"),
            Self::Fixed { eta_1_s } => write!(f, "{eta_1_s}"),
        }
    }
}

/// Largest command-filter rate [1/s] (a filter faster than any rig's sampling is no filter).
pub const MAX_ETA_1_S: f64 = 1e6;

impl Eta {
    /// Parses `none`, `fit` or a rate in 1/s (`190`).
    ///
    /// # Errors
    /// What was expected.
    pub fn parse(s: &str) -> std::result::Result<Self, String> {
        match s.trim().to_ascii_lowercase().as_str() {
            "none" => Ok(Self::None),
            "fit" => Ok(Self::Fit),
            t => {
                let v: f64 = t.parse().map_err(|_| format!("expected none, fit or a rate in 1/s, found '{s}'"))?;
                if v.is_finite() && v > 0.0 && v <= MAX_ETA_1_S {
                    Ok(Self::Fixed { eta_1_s: v })
                } else {
                    Err(format!("expected a rate above 0 and at most {MAX_ETA_1_S} 1/s, found {v}"))
                }
            }
        }
    }
}

/// Settings of the identification.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct IdentifySettings {
    /// Integration scheme.
    pub scheme: Scheme,
    /// Steady cycles per record in the local fit (sinusoid tests).
    pub max_cycles: usize,
    /// Steady cycles per record in the global search.
    pub search_cycles: usize,
    /// Cycles simulated before the window (state warm-up).
    pub warmup_cycles: usize,
    /// Samples per cycle the global search works on (records are decimated to about this;
    /// 0: full rate).
    pub search_samples_per_cycle: usize,
    /// Samples per cycle the local fit works on (0: full rate). Metrics are always computed at
    /// the full rate.
    pub fit_samples_per_cycle: usize,
    /// PSO particles (0: [`default_particles`], `10 + 3 × free parameters`).
    pub particles: usize,
    /// PSO iterations.
    pub iterations: usize,
    /// RNG seed of the global search.
    pub seed: u64,
    /// Levenberg-Marquardt iterations.
    pub lm_max_iter: usize,
    /// Relative tolerance of the local fit (reduction of the sum of squares and step).
    pub tolerance: f64,
    /// Parameters held fixed (`name`, value in SI).
    pub fixed: Vec<(String, f64)>,
    /// Command law of dependent parameters (global models).
    pub law: CommandLaw,
    /// Command-dependent parameters by name (`None`: the model's defaults).
    pub dependent: Option<Vec<String>>,
    /// Per-parameter laws by name, over `law` and `dependent` (`alpha` quadratic, `A`
    /// exponential, `k0` constant), as [`select_laws`](crate::select::select_laws) chooses them.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub laws: Vec<(String, ParamLaw)>,
    /// Append a rig inertia term `m_e a` (global models: separates inertia from stiffness across
    /// frequencies; per test the two are collinear for a sinusoid).
    pub rig_mass: bool,
    /// Command filter.
    pub eta: Eta,
    /// Parameter ranges: physical (stiffnesses and the rig mass non-negative, the Bouc-Wen
    /// exponent `n` at most [`N_MAX_PHYSICAL`]) or the wide search ranges of the models' tables.
    #[serde(default = "ParamRanges::wide")]
    pub ranges: ParamRanges,
}

/// The largest Bouc-Wen exponent `n` of [`ParamRanges::Physical`]: between a smooth (`n = 1`)
/// and a sharp yield; Spencer et al. (1997) and the data's authors fix `n = 2`.
pub const N_MAX_PHYSICAL: f64 = 3.0;

/// Which parameter ranges an identification searches.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ParamRanges {
    /// Stiffnesses (`k0`, `k1`, `k`, `k_x`) and the rig mass `m_e` at least 0, the Bouc-Wen
    /// exponent `n` at most [`N_MAX_PHYSICAL`]: a fit that needs a negative stiffness to match
    /// one record does not carry to the next.
    Physical,
    /// The models' own search ranges (negative stiffness allowed: on a sinusoid it stands in for
    /// the moving mass), `n` up to 4.
    Wide,
}

impl ParamRanges {
    /// [`Self::Wide`]: what settings written before the choice existed used.
    fn wide() -> Self {
        Self::Wide
    }

    /// Name (`physical`, `wide`).
    pub fn name(self) -> &'static str {
        match self {
            Self::Physical => "physical",
            Self::Wide => "wide",
        }
    }

    /// Parses a [`Self::name`].
    pub fn parse(s: &str) -> Option<Self> {
        <Self as mrlab_core::Choice>::from_name(s)
    }

    /// The model's parameter table under these ranges.
    pub fn apply(self, mut specs: Vec<ParamSpec>) -> Vec<ParamSpec> {
        if self == Self::Physical {
            for p in &mut specs {
                if p.scale == crate::model::Scale::Stiffness {
                    p.lo = p.lo.max(0.0);
                }
                if p.name == "n" {
                    p.hi = p.hi.min(N_MAX_PHYSICAL);
                }
            }
        }
        specs
    }
}

impl Default for IdentifySettings {
    fn default() -> Self {
        Self {
            scheme: Scheme::Auto,
            max_cycles: 4,
            search_cycles: 2,
            warmup_cycles: 1,
            search_samples_per_cycle: 100,
            fit_samples_per_cycle: 250,
            particles: 0,
            iterations: 40,
            seed: 1,
            lm_max_iter: 200,
            tolerance: 1e-9,
            fixed: Vec::new(),
            law: CommandLaw::Quadratic,
            dependent: None,
            laws: Vec::new(),
            rig_mass: true,
            eta: Eta::None,
            ranges: ParamRanges::Physical,
        }
    }
}

impl IdentifySettings {
    /// The law of each parameter of `model` in a global model: `laws` by name, else `law` for
    /// the dependent parameters (`dependent`, or the model's defaults), else constant.
    pub fn param_laws(&self, model: ModelKind) -> Vec<ParamLaw> {
        model
            .dynamics()
            .params()
            .iter()
            .map(|p| {
                if let Some((_, l)) = self.laws.iter().find(|(n, _)| n == p.name) {
                    *l
                } else if self.dependent.as_ref().map_or(p.dependent, |d| d.iter().any(|n| n == p.name)) {
                    ParamLaw::of(self.law)
                } else {
                    ParamLaw::Constant
                }
            })
            .collect()
    }

    /// The global layout of `model` these settings describe (commands in `command_unit`).
    pub fn global_layout(&self, model: ModelKind, command_unit: &str) -> Layout {
        Layout::with_laws(model, &self.param_laws(model), self.rig_mass, command_unit)
    }

    /// Checks that every parameter named in `laws` exists in `model`.
    ///
    /// # Errors
    /// [`DamperError::Settings`] naming the unknown parameter and the model's parameters.
    pub fn check_laws(&self, model: ModelKind) -> Result<()> {
        let specs = model.dynamics().params();
        for (n, _) in &self.laws {
            if !specs.iter().any(|p| p.name == n) {
                let names: Vec<&str> = specs.iter().map(|p| p.name).collect();
                return Err(DamperError::Settings(format!(
                    "no parameter '{n}' for a command law: {} has {}",
                    model.name(),
                    names.join(", ")
                )));
            }
        }
        Ok(())
    }
}

impl mrlab_core::Choice for ParamRanges {
    const ALL: &'static [Self] = &[Self::Physical, Self::Wide];
    fn name(self) -> &'static str {
        ParamRanges::name(self)
    }
    fn about(self) -> &'static str {
        match self {
            Self::Physical => "stiffnesses and the rig mass at least 0, the Bouc-Wen exponent n at most 3",
            Self::Wide => {
                "the models' search ranges (a negative stiffness may stand in for the moving mass, n up to 4)"
            }
        }
    }
}

mrlab_core::choice_display_from_str!(ParamRanges);
