//! The damper model zoo: forward models `F(x, v, u, t)` with internal states.
//!
//! Every model is a [`Dynamics`]: parameters described by [`ParamSpec`]s (name, unit, physical
//! range scaled to the data, whether the force is linear in it, whether it depends on the command
//! in a global model), internal states with their right-hand side, and the force as a function of
//! states and inputs. Parameters in which the force is linear and which do not enter the state
//! equations are solved by linear least squares inside the nonlinear search (variable
//! projection, Golub & Pereyra 1973), so the global search only sees the few shape parameters.
//!
//! A [`Layout`] maps a fit vector to the model's parameters at a command `u`: shared parameters
//! are one number; command-dependent ones follow a [`ParamLaw`] (`a + b u`, as in Spencer et al.
//! (1997), where `α`, `c0` and `c1` are linear in the filtered command; `a + b u + c u²`; or
//! `a exp(λ u)`), one law per parameter.

mod zoo;

use mrlab_core::Choice;
use serde::{Deserialize, Serialize};

pub use zoo::{Bingham, BoucWen, Dahl, LuGre, POLY_ORDER, Polynomial, Spencer, Tanh};

/// The models mrlab fits.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum ModelKind {
    /// Bingham plastic (Stanway et al. 1987): `F = f_c sgn(v) + c0 v + f0`.
    Bingham,
    /// Bouc-Wen hysteresis (Wen 1976) with a viscous and a stiffness element.
    BoucWen,
    /// Spencer's modified Bouc-Wen (Spencer, Dyke, Sain & Carlson 1997): Bouc-Wen element in
    /// series with an internal dashpot `c1`, plus accumulator stiffness `k1`.
    Spencer,
    /// Viscous Dahl (Dahl 1968; Ikhouane & Dyke 2007).
    Dahl,
    /// LuGre friction model (Canudas de Wit et al. 1995) as used for MR dampers (Jiménez &
    /// Álvarez-Icaza 2005), with a Stribeck curve.
    LuGre,
    /// Hyperbolic tangent model (Kwok et al. 2006).
    Tanh,
    /// Non-parametric polynomial in velocity with one coefficient set per branch (sign of the
    /// acceleration), coefficients linear in the current (Choi, Lee & Park 2001).
    Polynomial,
}

impl ModelKind {
    /// Every parametric model, in report order.
    pub const ALL: [Self; 7] =
        [Self::Bingham, Self::BoucWen, Self::Spencer, Self::Dahl, Self::LuGre, Self::Tanh, Self::Polynomial];

    /// Command-line / file name (`bouc-wen`).
    pub fn name(self) -> &'static str {
        match self {
            Self::Bingham => "bingham",
            Self::BoucWen => "bouc-wen",
            Self::Spencer => "spencer",
            Self::Dahl => "dahl",
            Self::LuGre => "lugre",
            Self::Tanh => "tanh",
            Self::Polynomial => "polynomial",
        }
    }

    /// Name in reports (`Spencer modified Bouc-Wen`).
    pub fn title(self) -> &'static str {
        match self {
            Self::Bingham => "Bingham (Stanway 1987)",
            Self::BoucWen => "Bouc-Wen",
            Self::Spencer => "Spencer modified Bouc-Wen (1997)",
            Self::Dahl => "viscous Dahl",
            Self::LuGre => "LuGre",
            Self::Tanh => "hyperbolic tangent (Kwok 2006)",
            Self::Polynomial => "polynomial, two branches (Choi 2001)",
        }
    }

    /// Parses a name (`bouc-wen`, `boucwen`, `bw`, `spencer`, ...; see [`Choice`]).
    pub fn parse(s: &str) -> Option<Self> {
        <Self as Choice>::from_name(s)
    }

    /// The model's dynamics.
    pub fn dynamics(self) -> Box<dyn Dynamics> {
        match self {
            Self::Bingham => Box::new(Bingham),
            Self::BoucWen => Box::new(BoucWen),
            Self::Spencer => Box::new(Spencer),
            Self::Dahl => Box::new(Dahl),
            Self::LuGre => Box::new(LuGre),
            Self::Tanh => Box::new(Tanh),
            Self::Polynomial => Box::new(Polynomial),
        }
    }
}

/// What a parameter scales with, so that its search range follows the data (a 20 N damper and
/// a 20 kN damper get the same relative ranges).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Scale {
    /// Force: `max |F|` [N].
    Force,
    /// Damping: `max |F| / max |v|` [N·s/m].
    Damping,
    /// Stiffness: `max |F| / max |x|` [N/m].
    Stiffness,
    /// Inverse displacement: `1 / max |x|` [1/m].
    InvDisplacement,
    /// Inverse velocity: `1 / max |v|` [s/m].
    InvVelocity,
    /// Velocity: `max |v|` [m/s].
    Velocity,
    /// Dimensionless (the factors are the range).
    One,
}

/// Characteristic magnitudes of a data set (all positive).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct DataScales {
    /// `max |F|` [N].
    pub force_n: f64,
    /// `max |v|` [m/s].
    pub velocity_m_s: f64,
    /// `max |x|` [m].
    pub displacement_m: f64,
}

impl DataScales {
    /// The magnitude a [`Scale`] stands for.
    pub fn of(&self, s: Scale) -> f64 {
        match s {
            Scale::Force => self.force_n,
            Scale::Damping => self.force_n / self.velocity_m_s,
            Scale::Stiffness => self.force_n / self.displacement_m,
            Scale::InvDisplacement => 1.0 / self.displacement_m,
            Scale::InvVelocity => 1.0 / self.velocity_m_s,
            Scale::Velocity => self.velocity_m_s,
            Scale::One => 1.0,
        }
    }
}

/// One model parameter.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ParamSpec {
    /// Symbol (`alpha`, `c0`).
    pub name: &'static str,
    /// SI unit.
    pub unit: &'static str,
    /// What it scales with.
    pub scale: Scale,
    /// Lower end of the search range, in units of the scale.
    pub lo: f64,
    /// Upper end of the search range, in units of the scale.
    pub hi: f64,
    /// Searched on a log scale (positive parameters spanning decades).
    pub log: bool,
    /// The force is linear in it and it does not enter the state equations (solved by linear
    /// least squares inside the search).
    pub linear: bool,
    /// Depends on the command in a global model by default.
    pub dependent: bool,
}

impl ParamSpec {
    /// Physical range `(lo, hi)` for data of scales `s`.
    pub fn range(&self, s: &DataScales) -> (f64, f64) {
        let m = s.of(self.scale);
        (self.lo * m, self.hi * m)
    }
}

/// A forward damper model with internal states.
///
/// `p` is always the model's own parameter vector (in [`Dynamics::params`] order) at the
/// current command; states live in `st`.
pub trait Dynamics: Send + Sync {
    /// Which model.
    fn kind(&self) -> ModelKind;
    /// Parameters in order.
    fn params(&self) -> Vec<ParamSpec>;
    /// Number of internal states (0 for algebraic models).
    fn n_states(&self) -> usize;
    /// Initial states at rest at displacement `x0`.
    fn init(&self, _p: &[f64], _x0: f64, st: &mut [f64]) {
        st.iter_mut().for_each(|s| *s = 0.0);
    }
    /// Time derivatives of the states.
    fn rhs(&self, _p: &[f64], _st: &[f64], _x: f64, _v: f64, _out: &mut [f64]) {}
    /// The force.
    fn force(&self, p: &[f64], st: &[f64], x: f64, v: f64, a: f64) -> f64;
    /// Regressors of the linear parameters: `F = Σ p_k φ_k + rest` over the indices of the
    /// linear parameters, in order; `rest` (the part of the force that is not linear in them) is
    /// returned. Only called for models with linear parameters.
    fn basis(&self, p: &[f64], st: &[f64], x: f64, v: f64, a: f64, phi: &mut [f64]) -> f64;
    /// An upper bound of the states' rate of change [1/s] at velocities up to `v_max` (chooses
    /// the integration step: stiff when large against the sample rate).
    fn rate_bound(&self, _p: &[f64], _v_max: f64) -> f64 {
        0.0
    }
}

/// How a command-dependent parameter varies with the (filtered) command.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum CommandLaw {
    /// `p(u) = a + b u` (Spencer et al. 1997).
    Linear,
    /// `p(u) = a + b u + c u²` (captures the saturation of real coils over 0-1 A).
    Quadratic,
}

impl CommandLaw {
    /// Coefficients per dependent parameter.
    pub fn terms(self) -> usize {
        match self {
            Self::Linear => 2,
            Self::Quadratic => 3,
        }
    }
    /// Parses `linear` / `quadratic`.
    pub fn parse(s: &str) -> Option<Self> {
        <Self as Choice>::from_name(s)
    }
}

/// How one parameter of a global model follows the (filtered) command `u`: the laws a user
/// would try, chosen per parameter by cross-validation over whole records
/// ([`crate::identify::select_laws`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ParamLaw {
    /// `p(u) = a` (shared by every command).
    Constant,
    /// `p(u) = a + b u`.
    Linear,
    /// `p(u) = a + b u + c u²`.
    Quadratic,
    /// `p(u) = a exp(λ u)` (a positive parameter that grows or decays geometrically, as the
    /// Bouc-Wen β = γ of Quiroz's global model does).
    Exponential,
}

impl ParamLaw {
    /// Every law, simplest first.
    pub const ALL: [Self; 4] = [Self::Constant, Self::Linear, Self::Quadratic, Self::Exponential];

    /// Name (`constant`, `linear`, `quadratic`, `exponential`).
    pub fn name(self) -> &'static str {
        match self {
            Self::Constant => "constant",
            Self::Linear => "linear",
            Self::Quadratic => "quadratic",
            Self::Exponential => "exponential",
        }
    }

    /// Formula in `u`.
    pub fn formula(self) -> &'static str {
        match self {
            Self::Constant => "a",
            Self::Linear => "a + b·u",
            Self::Quadratic => "a + b·u + c·u²",
            Self::Exponential => "a·exp(λ·u)",
        }
    }

    /// Parses a [`Self::name`].
    pub fn parse(s: &str) -> Option<Self> {
        <Self as Choice>::from_name(s)
    }

    /// Coefficients per parameter (constant 1, linear and exponential 2, quadratic 3).
    pub fn n_coefficients(self) -> usize {
        match self {
            Self::Constant => 1,
            Self::Linear | Self::Exponential => 2,
            Self::Quadratic => 3,
        }
    }

    /// The law of a [`CommandLaw`].
    pub fn of(law: CommandLaw) -> Self {
        match law {
            CommandLaw::Linear => Self::Linear,
            CommandLaw::Quadratic => Self::Quadratic,
        }
    }
}

/// What a slot of the fit vector sets: a model parameter, or the rig's moving mass `m_e` (an
/// inertia term `m_e a` added to the model's force, not a parameter of the model).
///
/// Written to model files as the parameter's index, the rig mass as [`SlotParam::RIG_MASS_INDEX`]
/// (the marker files written before the type existed carry).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SlotParam {
    /// The model parameter of this index (in [`Dynamics::params`] order).
    Model(usize),
    /// The rig mass `m_e` [kg].
    RigMass,
}

impl SlotParam {
    /// The index model files give the rig mass.
    pub const RIG_MASS_INDEX: u64 = u64::MAX;

    /// The model parameter's index (`None` for the rig mass).
    pub fn index(self) -> Option<usize> {
        match self {
            Self::Model(k) => Some(k),
            Self::RigMass => None,
        }
    }
}

impl Serialize for SlotParam {
    fn serialize<S: serde::Serializer>(&self, s: S) -> std::result::Result<S::Ok, S::Error> {
        match self {
            Self::Model(k) => s.serialize_u64(*k as u64),
            Self::RigMass => s.serialize_u64(Self::RIG_MASS_INDEX),
        }
    }
}

impl<'de> Deserialize<'de> for SlotParam {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> std::result::Result<Self, D::Error> {
        let v = u64::deserialize(d)?;
        if v == Self::RIG_MASS_INDEX {
            return Ok(Self::RigMass);
        }
        usize::try_from(v).map(Self::Model).map_err(|_| {
            serde::de::Error::custom(format_args!("expected a parameter index or {}, found {v}", Self::RIG_MASS_INDEX))
        })
    }
}

/// One entry of a fit vector.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Slot {
    /// The model parameter (or the rig mass) it sets.
    pub param: SlotParam,
    /// Power of `u` it multiplies (0 for shared parameters and intercepts; 1 for the rate `λ`
    /// of an exponential law).
    pub power: u32,
    /// Display name (`alpha`, `alpha·u`, `alpha·u²`, `alpha·λ`).
    pub name: String,
    /// Unit (the parameter's unit, divided by the command unit per power).
    pub unit: String,
    /// The rate `λ` of an exponential law `a exp(λ u)` (the parameter's other slots are
    /// multiplied by `exp(λ u)`).
    #[serde(default, skip_serializing_if = "std::ops::Not::not")]
    pub rate: bool,
}

impl Slot {
    /// A polynomial coefficient of a command-dependent parameter (power ≥ 1, not a rate).
    pub fn is_polynomial_term(&self) -> bool {
        self.power > 0 && !self.rate
    }
}

/// Maps a fit vector to model parameters at a command.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Layout {
    /// The model.
    pub model: ModelKind,
    /// Slots of the fit vector, in order.
    pub slots: Vec<Slot>,
    /// Number of model parameters.
    pub n_params: usize,
    /// Whether a rig inertia term `m_e a` is appended (last slot) to the force.
    pub rig_mass: bool,
    /// Unit of the command (`A` or `V`), for slot units.
    pub command_unit: String,
}

impl Layout {
    /// A layout with one number per parameter (per-test fits, constant command).
    pub fn per_test(model: ModelKind) -> Self {
        let specs = model.dynamics().params();
        let slots = specs
            .iter()
            .enumerate()
            .map(|(k, p)| Slot {
                param: SlotParam::Model(k),
                power: 0,
                name: p.name.to_owned(),
                unit: p.unit.to_owned(),
                rate: false,
            })
            .collect();
        Self { model, slots, n_params: specs.len(), rig_mass: false, command_unit: "A".into() }
    }

    /// A global layout: the model's default command-dependent parameters (or `dependent` by
    /// name, when given) follow `law`; the others are shared. `rig_mass` appends an inertia term.
    pub fn global(
        model: ModelKind,
        law: CommandLaw,
        dependent: Option<&[String]>,
        rig_mass: bool,
        command_unit: &str,
    ) -> Self {
        let laws: Vec<ParamLaw> = model
            .dynamics()
            .params()
            .iter()
            .map(|p| {
                if dependent.map_or(p.dependent, |d| d.iter().any(|n| n == p.name)) {
                    ParamLaw::of(law)
                } else {
                    ParamLaw::Constant
                }
            })
            .collect();
        Self::with_laws(model, &laws, rig_mass, command_unit)
    }

    /// A global layout with one law per model parameter (`laws` in the model's parameter order;
    /// missing entries are constant). `rig_mass` appends an inertia term.
    pub fn with_laws(model: ModelKind, laws: &[ParamLaw], rig_mass: bool, command_unit: &str) -> Self {
        let specs = model.dynamics().params();
        let mut slots = Vec::new();
        for (k, p) in specs.iter().enumerate() {
            let slot = |power: u32, name: String, unit: String, rate: bool| Slot {
                param: SlotParam::Model(k),
                power,
                name,
                unit,
                rate,
            };
            slots.push(slot(0, p.name.to_owned(), p.unit.to_owned(), false));
            match laws.get(k).copied().unwrap_or(ParamLaw::Constant) {
                ParamLaw::Constant => {}
                ParamLaw::Linear | ParamLaw::Quadratic => {
                    slots.push(slot(1, format!("{}·u", p.name), format!("{}/{command_unit}", p.unit), false));
                    if laws[k] == ParamLaw::Quadratic {
                        slots.push(slot(2, format!("{}·u²", p.name), format!("{}/{command_unit}²", p.unit), false));
                    }
                }
                ParamLaw::Exponential => {
                    slots.push(slot(1, format!("{}·λ", p.name), format!("1/{command_unit}"), true))
                }
            }
        }
        if rig_mass {
            slots.push(Slot {
                param: SlotParam::RigMass,
                power: 0,
                name: "m_e".into(),
                unit: "kg".into(),
                rate: false,
            });
        }
        Self { model, slots, n_params: specs.len(), rig_mass, command_unit: command_unit.into() }
    }

    /// The law of each model parameter, read from the slots (`None` for a slot pattern that no
    /// [`ParamLaw`] makes, as an edited model file may hold).
    pub fn laws(&self) -> Option<Vec<ParamLaw>> {
        (0..self.n_params)
            .map(|k| {
                let mine: Vec<&Slot> = self.slots.iter().filter(|s| s.param == SlotParam::Model(k)).collect();
                let max_power = mine.iter().filter(|s| !s.rate).map(|s| s.power).max()?;
                match (mine.iter().any(|s| s.rate), max_power) {
                    (true, 0) => Some(ParamLaw::Exponential),
                    (false, 0) => Some(ParamLaw::Constant),
                    (false, 1) => Some(ParamLaw::Linear),
                    (false, 2) => Some(ParamLaw::Quadratic),
                    _ => None,
                }
            })
            .collect()
    }

    /// Length of the fit vector.
    pub fn len(&self) -> usize {
        self.slots.len()
    }

    /// True when the fit vector is empty (never for a real model).
    pub fn is_empty(&self) -> bool {
        self.slots.is_empty()
    }

    /// The factor `exp(λ u)` of parameter `param` (1 without an exponential law).
    pub fn rate_factor(&self, theta: &[f64], param: usize, u: f64) -> f64 {
        self.slots
            .iter()
            .zip(theta)
            .filter(|(s, _)| s.rate && s.param == SlotParam::Model(param))
            .map(|(_, th)| (th * u).exp())
            .product()
    }

    /// True when any parameter depends on the command.
    pub fn is_command_dependent(&self) -> bool {
        self.slots.iter().any(|s| s.power > 0)
    }

    /// Model parameters at command `u` from the fit vector `theta`, clamped to `ranges` (the
    /// physical ranges) when given.
    pub fn params_at(&self, theta: &[f64], u: f64, ranges: Option<&[(f64, f64)]>, out: &mut [f64]) {
        out.iter_mut().for_each(|v| *v = 0.0);
        let mut has_rate = false;
        for (s, th) in self.slots.iter().zip(theta) {
            if let SlotParam::Model(k) = s.param
                && k < self.n_params
            {
                if s.rate {
                    has_rate = true;
                } else {
                    out[k] += th * u.powi(s.power as i32);
                }
            }
        }
        if has_rate {
            for (s, th) in self.slots.iter().zip(theta) {
                if let SlotParam::Model(k) = s.param
                    && s.rate
                    && k < self.n_params
                {
                    out[k] *= (th * u).exp();
                }
            }
        }
        if let Some(r) = ranges {
            for (k, v) in out.iter_mut().enumerate() {
                let (lo, hi) = r[k];
                if *v < lo.min(hi) {
                    *v = lo.min(hi);
                } else if *v > hi.max(lo) {
                    *v = hi.max(lo);
                }
            }
        }
    }

    /// The rig mass in `theta`, if the layout has one.
    pub fn rig_mass(&self, theta: &[f64]) -> f64 {
        if self.rig_mass { theta.last().copied().unwrap_or(0.0) } else { 0.0 }
    }
}

impl Choice for ModelKind {
    const ALL: &'static [Self] = &ModelKind::ALL;
    fn name(self) -> &'static str {
        ModelKind::name(self)
    }
    fn aliases(self) -> &'static [&'static str] {
        match self {
            Self::Bingham | Self::LuGre => &[],
            Self::BoucWen => &["boucwen", "bw"],
            Self::Spencer => &["modified-bouc-wen", "mbw"],
            Self::Dahl => &["viscous-dahl"],
            Self::Tanh => &["kwok", "hyperbolic-tangent"],
            Self::Polynomial => &["poly", "choi"],
        }
    }
    fn about(self) -> &'static str {
        self.title()
    }
}

impl Choice for CommandLaw {
    const ALL: &'static [Self] = &[Self::Linear, Self::Quadratic];
    fn name(self) -> &'static str {
        match self {
            Self::Linear => "linear",
            Self::Quadratic => "quadratic",
        }
    }
    fn about(self) -> &'static str {
        match self {
            Self::Linear => "p(u) = a + b·u",
            Self::Quadratic => "p(u) = a + b·u + c·u²",
        }
    }
}

impl Choice for ParamLaw {
    const ALL: &'static [Self] = &ParamLaw::ALL;
    fn name(self) -> &'static str {
        ParamLaw::name(self)
    }
    fn about(self) -> &'static str {
        self.formula()
    }
}

mrlab_core::choice_display_from_str!(ModelKind, CommandLaw, ParamLaw);

/// Damper models named in a list, as every command and the lab read one: model names
/// ([`ModelKind`]'s and their aliases), `svr` (the data-driven model), `all` (every model the
/// command fits) and `none` (nothing), comma separated or repeated; duplicates are dropped and
/// the order is kept.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct ModelSelection {
    /// The parametric models, in the order named.
    pub models: Vec<ModelKind>,
    /// The support-vector model was named.
    pub svr: bool,
    /// `all` was named.
    pub all: bool,
}

impl ModelSelection {
    /// The words a list may hold besides [`ModelKind`]'s names.
    pub const WORDS: [&'static str; 3] = ["svr", "all", "none"];

    /// Reads a list of names (each may itself be comma separated).
    ///
    /// # Errors
    /// A name that is none of [`ModelKind`]'s and not `svr`, `all` or `none`.
    pub fn parse<S: AsRef<str>>(names: &[S]) -> std::result::Result<Self, String> {
        let mut out = Self::default();
        for n in names.iter().flat_map(|n| n.as_ref().split(',')) {
            let n = n.trim();
            match n.to_ascii_lowercase().as_str() {
                "" | "none" => {}
                "all" => {
                    out.all = true;
                    out.svr = true;
                    for m in ModelKind::ALL {
                        if !out.models.contains(&m) {
                            out.models.push(m);
                        }
                    }
                }
                "svr" => out.svr = true,
                _ => {
                    let m = ModelKind::parse(n).ok_or_else(|| {
                        format!("unknown damper model '{n}': expected {}, svr, all or none", ModelKind::expected())
                    })?;
                    if !out.models.contains(&m) {
                        out.models.push(m);
                    }
                }
            }
        }
        Ok(out)
    }

    /// Nothing was named (an empty list or `none`).
    pub fn is_empty(&self) -> bool {
        self.models.is_empty() && !self.svr
    }
}
