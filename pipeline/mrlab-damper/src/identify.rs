//! Identification of damper models on rig records: global search, then local least squares.
//!
//! The residuals are `w_j (F_model − F_measured)` over each record's fit window (steady cycles),
//! with `w_j = 1 / max |F|` of record `j`, so a 0 A test counts as much as a 1 A test (the fit
//! minimises a sum of squared NRMSEs). The model is simulated from one cycle before the window
//! (warm-up of its internal states, which start at rest).
//!
//! Parameters in which the force is linear ([`crate::model::ParamSpec::linear`]) are solved by
//! weighted linear least squares at every evaluation (variable projection); the remaining shape
//! parameters are searched by a seeded PSO on a short window, then refined by the bounded
//! Levenberg-Marquardt of `mrlab-fit` on the full window. Both report to the same observer.
//! Finally every free parameter is refined together to give the covariance and 95 % intervals,
//! widened for the residuals' autocorrelation (AR(1) variance inflation `(1+ρ)/(1−ρ)`):
//! consecutive samples of a rig record are not independent.

use std::ops::Range;

use nalgebra::{DMatrix, DVector};
use serde::{Deserialize, Serialize};

use mrlab_core::{Cost, Observe};
use mrlab_fit::{LmSettings, Problem, levenberg_marquardt};
use mrlab_optim::Bounds;
use mrlab_optim::pso::{Boundary, PsoSettings, pso};

use crate::analysis::TestAnalysis;
use crate::integrate::{ParamMap, Scheme, SimInput, StepCheck, forces, simulate, step_convergence};
use crate::metrics::{Metrics, compare, median};
use crate::model::{CommandLaw, DataScales, Dynamics, Layout, ModelKind, ParamLaw, ParamSpec};
use crate::signal::lag1_autocorrelation;
use crate::{Command, DamperError, Result, RigRecord};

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
fn pso_settings(particles: usize, iterations: usize, seed: u64) -> PsoSettings {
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
        [Self::Physical, Self::Wide].into_iter().find(|r| r.name() == s.trim().to_ascii_lowercase())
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

/// A record with the samples to simulate and to compare.
#[derive(Debug, Clone, PartialEq)]
pub struct Window {
    /// Samples simulated (warm-up and fit).
    pub sim: Range<usize>,
    /// Samples compared (inside `sim`).
    pub fit: Range<usize>,
}

/// The fit window of a record: up to `max_cycles` consecutive steady cycles of its analysis,
/// simulated from `warmup_cycles` earlier; for records without an analysis (random excitation),
/// everything after the first 5 %.
pub fn window(rec: &RigRecord, analysis: Option<&TestAnalysis>, max_cycles: usize, warmup_cycles: usize) -> Window {
    let n = rec.len();
    let Some(a) = analysis.filter(|a| !a.cycle_bounds.is_empty()) else {
        let start = n / 20;
        return Window { sim: 0..n, fit: start..n };
    };
    let b = &a.cycle_bounds;
    let mut last = 0;
    while last + 1 < b.len() && last + 1 < max_cycles.max(1) && (b[last + 1].0 - b[last].1).abs() < 1.0 {
        last += 1;
    }
    let fit_start = b[0].0.ceil() as usize;
    let fit_end = ((b[last].1.floor() as usize) + 1).min(n);
    let period = (b[0].1 - b[0].0).max(1.0);
    let sim_start = (b[0].0 - warmup_cycles as f64 * period).floor().max(0.0) as usize;
    Window { sim: sim_start..fit_end, fit: fit_start..fit_end }
}

/// One record prepared for a fit (decimated when its cycles are long).
#[derive(Debug, Clone)]
pub struct FitRecord<'a> {
    /// The record.
    pub rec: std::borrow::Cow<'a, RigRecord>,
    /// Its window.
    pub window: Window,
}

/// Windows of `recs`, each record decimated to about `samples_per_cycle` (0: full rate).
pub fn prepare<'a>(
    recs: &[(&'a RigRecord, Option<&TestAnalysis>)],
    max_cycles: usize,
    warmup_cycles: usize,
    samples_per_cycle: usize,
) -> Vec<FitRecord<'a>> {
    recs.iter()
        .map(|(r, a)| {
            let w = window(r, *a, max_cycles, warmup_cycles);
            let period = a.and_then(|a| a.cycle_bounds.first()).map(|b| b.1 - b.0);
            let k = match (period, samples_per_cycle) {
                (Some(p), spc) if spc > 0 => ((p / spc as f64).floor() as usize).max(1),
                _ => 1,
            };
            if k == 1 {
                FitRecord { rec: std::borrow::Cow::Borrowed(*r), window: w }
            } else {
                let d = r.decimate(k);
                let n = d.len();
                let sc = |i: usize| i.div_ceil(k).min(n);
                FitRecord {
                    rec: std::borrow::Cow::Owned(d),
                    window: Window { sim: sc(w.sim.start)..sc(w.sim.end), fit: sc(w.fit.start)..sc(w.fit.end) },
                }
            }
        })
        .collect()
}

/// Characteristic magnitudes over the fit windows.
pub fn data_scales(recs: &[FitRecord<'_>]) -> DataScales {
    let (mut f, mut v, mut x) = (0.0f64, 0.0f64, 0.0f64);
    for r in recs {
        let w = r.window.fit.clone();
        let mean_x = r.rec.x_m[w.clone()].iter().sum::<f64>() / w.len().max(1) as f64;
        for i in w {
            f = f.max(r.rec.f_n[i].abs());
            v = v.max(r.rec.v_m_s[i].abs());
            x = x.max((r.rec.x_m[i] - mean_x).abs());
        }
    }
    DataScales { force_n: f.max(1e-9), velocity_m_s: v.max(1e-12), displacement_m: x.max(1e-12) }
}

/// The filtered command of a record (`η = None`: as recorded).
fn command_series(rec: &RigRecord, eta: Option<f64>, range: Range<usize>) -> Vec<f64> {
    match &rec.command {
        Command::Constant { value, .. } => vec![*value],
        Command::Series { values, .. } => {
            let v = &values[range];
            match eta {
                None => v.to_vec(),
                Some(eta) => {
                    // exact response of du/dt = -eta (u - c) to a command held over each step,
                    // starting settled at the first value
                    let g = (-eta * rec.dt_s).exp();
                    let mut u = v.first().copied().unwrap_or(0.0);
                    v.iter()
                        .map(|c| {
                            let out = u;
                            u = c + (u - c) * g;
                            out
                        })
                        .collect()
                }
            }
        }
    }
}

/// The simulation input of the samples `sim` of a record.
fn sim_input<'a>(rec: &'a RigRecord, sim: Range<usize>, u: &'a [f64]) -> SimInput<'a> {
    SimInput { dt: rec.dt_s, x: &rec.x_m[sim.clone()], v: &rec.v_m_s[sim.clone()], a: &rec.a_m_s2[sim], u }
}

/// What kind of fit vector slot.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum SlotRole {
    /// Searched nonlinearly.
    Free,
    /// Solved by linear least squares.
    Linear,
    /// Held fixed.
    Fixed,
}

/// One coordinate of an identification's search box ([`IdProblem::search_box`]), in SI.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SearchRange {
    /// Slot name (`alpha`, `alpha·u`, `eta`).
    pub name: String,
    /// Lower end.
    pub lo: f64,
    /// Upper end.
    pub hi: f64,
    /// Searched on a log scale.
    pub log: bool,
    /// Solved linearly (variable projection) rather than searched.
    pub linear: bool,
}

/// The least-squares problem over a set of records.
pub struct IdProblem<'a> {
    model: Box<dyn Dynamics>,
    specs: Vec<ParamSpec>,
    /// The layout.
    pub layout: Layout,
    recs: Vec<FitRecord<'a>>,
    /// Per-record residual weight `1 / max |F|`.
    pub weights: Vec<f64>,
    /// Clamp ranges of the model parameters (nonlinear ones; linear ones unbounded).
    pub ranges: Vec<(f64, f64)>,
    roles: Vec<SlotRole>,
    template: Vec<f64>,
    eta: Eta,
    eta_value: Option<f64>,
    scheme: Scheme,
    n_res: usize,
    /// Data scales.
    pub scales: DataScales,
    /// Command span over the records (for coefficient ranges).
    pub command_span: (f64, f64),
    calls: std::sync::atomic::AtomicUsize,
    /// Sign constraints on the linear slots (rows over the linear slots, in order).
    constraints: Vec<Vec<f64>>,
    /// Physical ranges ([`ParamRanges::Physical`]).
    physical: bool,
}

impl<'a> IdProblem<'a> {
    /// Builds the problem. `start` gives starting values for the fit vector (`None`: the middle
    /// of each range).
    ///
    /// # Errors
    /// [`DamperError::Settings`] for an unknown fixed parameter name or a command filter with
    /// no time-varying command.
    pub fn new(
        model: ModelKind,
        layout: Layout,
        recs: Vec<FitRecord<'a>>,
        s: &IdentifySettings,
        start: Option<&[f64]>,
    ) -> Result<Self> {
        let dynamics = model.dynamics();
        let specs = s.ranges.apply(dynamics.params());
        let scales = data_scales(&recs);
        let ranges: Vec<(f64, f64)> = specs
            .iter()
            .map(|p| if p.linear { (f64::NEG_INFINITY, f64::INFINITY) } else { p.range(&scales) })
            .collect();
        let (u_lo, u_hi) = recs
            .iter()
            .map(|r| r.rec.command.range())
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), (c, d)| (a.min(c), b.max(d)));
        let mut roles = Vec::with_capacity(layout.len());
        let mut template = Vec::with_capacity(layout.len());
        for (j, slot) in layout.slots.iter().enumerate() {
            if slot.param == usize::MAX {
                roles.push(SlotRole::Linear);
                template.push(0.0);
                continue;
            }
            let spec = &specs[slot.param];
            let fixed = s.fixed.iter().find(|(n, _)| n == &slot.name || (slot.power == 0 && n == spec.name));
            let role = if fixed.is_some() {
                SlotRole::Fixed
            } else if spec.linear && !slot.rate {
                SlotRole::Linear
            } else {
                SlotRole::Free
            };
            let (lo, hi) = spec.range(&scales);
            let mid = if spec.log && lo > 0.0 { (lo * hi).sqrt() } else { 0.5 * (lo + hi) };
            let v0 = match (fixed, start) {
                // a slot fixed by its own name (`alpha·u`) or, for the constant term, by the
                // parameter's (`alpha`)
                (Some((_, v)), _) => *v,
                (None, Some(st)) => st.get(j).copied().unwrap_or(mid),
                (None, None) => {
                    if slot.power == 0 {
                        mid
                    } else {
                        0.0
                    }
                }
            };
            roles.push(role);
            template.push(v0);
        }
        for (name, _) in &s.fixed {
            if !layout.slots.iter().any(|sl| &sl.name == name) && !specs.iter().any(|p| p.name == name) {
                let names: Vec<&str> = specs.iter().map(|p| p.name).collect();
                return Err(DamperError::Settings(format!(
                    "cannot fix '{name}': {} has parameters {}",
                    model.name(),
                    names.join(", ")
                )));
            }
        }
        let varying = recs.iter().any(|r| matches!(r.rec.command, Command::Series { .. }));
        let eta_value = match s.eta {
            Eta::None => None,
            Eta::Fixed { eta_1_s } => Some(eta_1_s),
            Eta::Fit if !varying => {
                return Err(DamperError::Settings(
                    "the command filter η can only be fitted on \
                records whose command varies in time; use a fixed η or none"
                        .into(),
                ));
            }
            Eta::Fit => Some(ETA_FIT_START_1_S),
        };
        let weights: Vec<f64> = recs
            .iter()
            .map(|r| 1.0 / r.rec.f_n[r.window.fit.clone()].iter().fold(1e-12f64, |m, v| m.max(v.abs())))
            .collect();
        let n_res = recs.iter().map(|r| r.window.fit.len()).sum();
        // sign constraints: a linear parameter whose range starts at zero (yield force, viscous
        // coefficients) must stay non-negative at every command of the training records
        let lin: Vec<usize> = (0..roles.len()).filter(|&j| roles[j] == SlotRole::Linear).collect();
        let mut grid: Vec<f64> = Vec::new();
        for r in &recs {
            let (a, b) = r.rec.command.range();
            for u in [a, b, 0.5 * (a + b)] {
                if u.is_finite() && !grid.iter().any(|g| (g - u).abs() <= 1e-12 * (1.0 + u.abs())) {
                    grid.push(u);
                }
            }
        }
        let mut constraints = Vec::new();
        if s.ranges == ParamRanges::Physical
            && let Some(m) = lin.iter().position(|&j| layout.slots[j].param == usize::MAX)
        {
            // a rig mass is a mass: m_e ≥ 0
            constraints.push((0..lin.len()).map(|c| if c == m { 1.0 } else { 0.0 }).collect());
        }
        for (k, spec) in specs.iter().enumerate() {
            if !(spec.linear && spec.lo >= 0.0) {
                continue;
            }
            for &u in &grid {
                let row: Vec<f64> = lin
                    .iter()
                    .map(|&j| {
                        let sl = &layout.slots[j];
                        if sl.param == k { u.powi(sl.power as i32) } else { 0.0 }
                    })
                    .collect();
                if row.iter().any(|v| *v != 0.0) {
                    constraints.push(row);
                }
            }
        }
        Ok(Self {
            model: dynamics,
            specs,
            layout,
            recs,
            weights,
            ranges,
            roles,
            template,
            eta: s.eta,
            eta_value,
            scheme: s.scheme,
            n_res,
            scales,
            command_span: (u_lo, u_hi),
            calls: std::sync::atomic::AtomicUsize::new(0),
            constraints,
            physical: s.ranges == ParamRanges::Physical,
        })
    }

    /// Whether linear slot `j` is held non-negative (a yield force, a viscous coefficient, a
    /// stiffness or the rig mass under physical ranges), as a single-term parameter.
    fn sign_constrained(&self, j: usize) -> bool {
        let sl = &self.layout.slots[j];
        if sl.param == usize::MAX {
            return self.physical;
        }
        let spec = &self.specs[sl.param];
        spec.linear
            && spec.lo >= 0.0
            && sl.power == 0
            && !self.layout.slots.iter().any(|t| t.param == sl.param && t.is_polynomial_term())
    }

    /// The magnitude of slot `j`'s values on these data (its range's largest end; for the rig
    /// mass, the mass whose inertia is the data's force at the data's acceleration).
    fn slot_scale(&self, j: usize) -> f64 {
        let sl = &self.layout.slots[j];
        if sl.param == usize::MAX {
            let acc = self.scales.velocity_m_s * self.scales.velocity_m_s / self.scales.displacement_m.max(1e-300);
            return self.scales.force_n / acc.max(1e-300);
        }
        let (lo, hi) = self.specs[sl.param].range(&self.scales);
        lo.abs().max(hi.abs())
    }

    /// Indices of the searched slots (plus `η` last when fitted).
    fn free(&self) -> Vec<usize> {
        (0..self.roles.len()).filter(|&j| self.roles[j] == SlotRole::Free).collect()
    }

    fn n_free(&self) -> usize {
        self.free().len() + usize::from(self.eta == Eta::Fit)
    }

    /// The box this problem is searched in, for a peer that must search the same one: every slot
    /// not held fixed, in layout order (the linear ones, which the identification solves by
    /// variable projection, with their parameter's range), then `eta` when it is fitted.
    pub fn search_box(&self) -> Vec<SearchRange> {
        let mut out: Vec<SearchRange> = (0..self.roles.len())
            .filter(|&j| self.roles[j] != SlotRole::Fixed)
            .map(|j| {
                let (lo, hi, log) = self.slot_range(j);
                let linear = self.roles[j] != SlotRole::Free;
                SearchRange { name: self.layout.slots[j].name.clone(), lo, hi, log, linear }
            })
            .collect();
        if self.eta == Eta::Fit {
            let (lo, hi) = ETA_FIT_RANGE_1_S;
            out.push(SearchRange { name: "eta".into(), lo, hi, log: true, linear: false });
        }
        out
    }

    /// Search range of slot `j` (and whether it is searched on a log scale).
    fn slot_range(&self, j: usize) -> (f64, f64, bool) {
        let slot = &self.layout.slots[j];
        let spec = &self.specs[slot.param];
        let (lo, hi) = spec.range(&self.scales);
        if slot.power == 0 {
            (lo, hi, spec.log && lo > 0.0)
        } else if slot.rate {
            let span = (self.command_span.1 - self.command_span.0).abs().max(1e-9);
            (-MAX_RATE_SPAN / span, MAX_RATE_SPAN / span, false)
        } else {
            let span = (self.command_span.1 - self.command_span.0).abs().max(1e-9);
            let w = 4.0 * (hi - lo).abs() / span.powi(slot.power as i32);
            (-w, w, false)
        }
    }

    /// The full fit vector from the free values (linear slots as in the template).
    fn theta_from_free(&self, free_vals: &[f64]) -> (Vec<f64>, Option<f64>) {
        let mut th = self.template.clone();
        let free = self.free();
        for (k, &j) in free.iter().enumerate() {
            th[j] = free_vals[k];
        }
        let eta = if self.eta == Eta::Fit { free_vals.get(free.len()).copied() } else { self.eta_value };
        (th, eta)
    }

    /// Simulates every record; with `solve_linear`, the linear slots are solved by weighted
    /// least squares first. Returns the residuals and the completed fit vector.
    pub fn evaluate(&self, theta_in: &[f64], eta: Option<f64>, solve_linear: bool, residuals: &mut [f64]) -> Vec<f64> {
        self.calls.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
        let mut theta = theta_in.to_vec();
        let lin: Vec<usize> = (0..self.roles.len()).filter(|&j| self.roles[j] == SlotRole::Linear).collect();
        let nl = lin.len();
        let nb = self.specs.iter().filter(|p| p.linear).count();
        let lin_param_pos: Vec<usize> = {
            let mut pos = vec![usize::MAX; self.specs.len()];
            let mut c = 0;
            for (k, p) in self.specs.iter().enumerate() {
                if p.linear {
                    pos[k] = c;
                    c += 1;
                }
            }
            pos
        };
        // the rate λ of each parameter with an exponential law (0: none)
        let mut rate_of = vec![0.0; self.specs.len()];
        for (sl, th) in self.layout.slots.iter().zip(&theta) {
            if sl.rate && sl.param < rate_of.len() {
                rate_of[sl.param] = *th;
            }
        }
        if solve_linear && nl > 0 {
            // rows: [phi_k u^q exp(λ_k u) ..., a], target F - rest
            let mut rows: Vec<f64> = Vec::with_capacity(self.n_res * nl);
            let mut target: Vec<f64> = Vec::with_capacity(self.n_res);
            let mut wrow: Vec<f64> = Vec::with_capacity(self.n_res);
            let mut phi = vec![0.0; nb.max(1)];
            for (r, fr) in self.recs.iter().enumerate() {
                let rec: &RigRecord = &fr.rec;
                let sim = fr.window.sim.clone();
                let u = command_series(rec, eta, sim.clone());
                let inp = sim_input(rec, sim.clone(), &u);
                let pm = ParamMap { layout: &self.layout, theta: &theta, ranges: &self.ranges };
                let fit = fr.window.fit.start - sim.start..fr.window.fit.end - sim.start;
                let stats = simulate(self.model.as_ref(), &pm, &inp, self.scheme, |i, p, st| {
                    if !fit.contains(&i) {
                        return;
                    }
                    let rest = self.model.basis(p, st, inp.x[i], inp.v[i], inp.a[i], &mut phi);
                    let ui = if u.len() == 1 { u[0] } else { u[i] };
                    for &j in &lin {
                        let slot = &self.layout.slots[j];
                        let col = if slot.param == usize::MAX {
                            inp.a[i]
                        } else {
                            let lam = rate_of[slot.param];
                            let c = phi[lin_param_pos[slot.param]] * ui.powi(slot.power as i32);
                            if lam == 0.0 { c } else { c * (lam * ui).exp() }
                        };
                        rows.push(col);
                    }
                    target.push(rec.f_n[sim.start + i] - rest);
                    wrow.push(self.weights[r]);
                });
                // after a divergence the rows hold NaN, which the solve rejects
                let _ = stats;
            }
            let Some(sol) = weighted_lstsq(&rows, &target, &wrow, nl, &self.constraints) else {
                residuals.iter_mut().for_each(|v| *v = 1e6);
                return theta;
            };
            for (c, &j) in lin.iter().enumerate() {
                theta[j] = sol[c];
            }
            // the residuals follow from the rows: no second simulation
            for (i, r) in residuals.iter_mut().enumerate() {
                let row = &rows[i * nl..(i + 1) * nl];
                let e = row.iter().zip(&sol).map(|(a, b)| a * b).sum::<f64>() - target[i];
                *r = if e.is_finite() { wrow[i] * e } else { 1e6 };
            }
            return theta;
        }
        // residuals with the completed theta
        let mut k = 0;
        for (r, fr) in self.recs.iter().enumerate() {
            let rec: &RigRecord = &fr.rec;
            let sim = fr.window.sim.clone();
            let u = command_series(rec, eta, sim.clone());
            let inp = sim_input(rec, sim.clone(), &u);
            let pm = ParamMap { layout: &self.layout, theta: &theta, ranges: &self.ranges };
            let (f, _) = forces(self.model.as_ref(), &pm, &inp, self.scheme);
            for i in fr.window.fit.clone() {
                let e = f[i - sim.start] - rec.f_n[i];
                residuals[k] = if e.is_finite() { self.weights[r] * e } else { 1e6 };
                k += 1;
            }
        }
        theta
    }
}

/// Weighted least squares by the normal equations on unit-norm columns, subject to linear
/// sign constraints `C θ ≥ 0` (rows over the `nc` unknowns; empty for none). Unconstrained
/// problems are solved by SVD with a relative singular-value cut-off (collinear columns get the
/// minimum-norm solution); constrained ones by a primal active-set method on the small normal
/// system.
fn weighted_lstsq(rows: &[f64], target: &[f64], w: &[f64], nc: usize, constraints: &[Vec<f64>]) -> Option<Vec<f64>> {
    let m = target.len();
    if m == 0 || rows.len() != m * nc || rows.iter().any(|v| !v.is_finite()) || target.iter().any(|v| !v.is_finite()) {
        return None;
    }
    let mut scale = vec![0.0f64; nc];
    for i in 0..m {
        for c in 0..nc {
            scale[c] += (w[i] * rows[i * nc + c]).powi(2);
        }
    }
    let scale: Vec<f64> = scale.iter().map(|s| if *s > 0.0 { s.sqrt() } else { 1.0 }).collect();
    let mut ata = DMatrix::<f64>::zeros(nc, nc);
    let mut atb = DVector::<f64>::zeros(nc);
    for i in 0..m {
        let wi2 = w[i] * w[i];
        let row = &rows[i * nc..(i + 1) * nc];
        for a in 0..nc {
            let ra = row[a] / scale[a];
            atb[a] += wi2 * ra * target[i];
            for b in a..nc {
                ata[(a, b)] += wi2 * ra * row[b] / scale[b];
            }
        }
    }
    for a in 0..nc {
        for b in 0..a {
            ata[(a, b)] = ata[(b, a)];
        }
    }
    let svd = ata.clone().svd(true, true);
    let smax = svd.singular_values.max();
    let free = svd.solve(&atb, smax * 1e-13).ok()?;
    // constraints in scaled coordinates
    let cs: Vec<DVector<f64>> =
        constraints.iter().map(|c| DVector::from_iterator(nc, (0..nc).map(|k| c[k] / scale[k]))).collect();
    let feasible = |x: &DVector<f64>| cs.iter().all(|c| c.dot(x) >= -1e-12 * c.norm() * x.norm().max(1e-300));
    let mut sol = if cs.is_empty() || feasible(&free) { free } else { active_set_qp(&ata, &atb, &cs, smax)? };
    // a bound on one unknown (a stiffness, the rig mass) holds exactly: a round-off of −1e-11 at
    // an active bound is a zero, not a negative stiffness
    for c in &cs {
        let mut nz = c.iter().enumerate().filter(|(_, v)| **v != 0.0);
        if let (Some((k, &v)), None) = (nz.next(), nz.next())
            && v * sol[k] < 0.0
        {
            sol[k] = 0.0;
        }
    }
    Some((0..nc).map(|c| sol[c] / scale[c]).collect())
}

/// `min ½ xᵀHx − gᵀx` subject to `cᵢ·x ≥ 0` (homogeneous, so `x = 0` is feasible), by the
/// primal active-set method (Nocedal & Wright, Algorithm 16.3). `H` is positive semi-definite
/// and may be singular (a quadratic law on two commands): each equality-constrained step is the
/// minimum-norm solution of its KKT system (SVD, relative cut-off 1e-13, as the unconstrained
/// solve), so a direction the data do not see takes no step instead of one amplified from
/// round-off. The constraint rows are rescaled to the size of `H` (a homogeneous constraint
/// means the same at any positive scale), which keeps the KKT system balanced.
fn active_set_qp(h: &DMatrix<f64>, g: &DVector<f64>, cs: &[DVector<f64>], smax: f64) -> Option<DVector<f64>> {
    let n = g.len();
    let hr = h.clone();
    let cs: Vec<DVector<f64>> =
        cs.iter().map(|c| if c.norm() > 0.0 { c * (smax.max(1e-300) / c.norm()) } else { c.clone() }).collect();
    let mut x = DVector::<f64>::zeros(n);
    let mut work: Vec<usize> = Vec::new();
    for _ in 0..(10 * (n + cs.len()) + 20) {
        // equality-constrained step: [H Cᵀ; C 0] [p; -λ] = [g - Hx; 0]
        let k = work.len();
        let mut kkt = DMatrix::<f64>::zeros(n + k, n + k);
        kkt.view_mut((0, 0), (n, n)).copy_from(&hr);
        for (r, &i) in work.iter().enumerate() {
            for c in 0..n {
                kkt[(n + r, c)] = cs[i][c];
                kkt[(c, n + r)] = cs[i][c];
            }
        }
        let mut rhs = DVector::<f64>::zeros(n + k);
        let grad = &g.clone() - &hr * &x;
        rhs.rows_mut(0, n).copy_from(&grad);
        let svd = kkt.svd(true, true);
        let kmax = svd.singular_values.max();
        let sol = svd.solve(&rhs, 1e-13 * kmax.max(1e-300)).ok()?;
        let p = sol.rows(0, n).into_owned();
        if p.norm() <= 1e-12 * (x.norm() + 1e-300) + 1e-300 {
            // multipliers: λ = -sol[n..]
            let mut most_neg = None;
            let mut worst = 0.0;
            for (r, _) in work.iter().enumerate() {
                let lam = -sol[n + r];
                if lam < worst {
                    worst = lam;
                    most_neg = Some(r);
                }
            }
            match most_neg {
                None => return Some(x),
                Some(r) => {
                    work.remove(r);
                }
            }
        } else {
            let mut alpha = 1.0;
            let mut block = None;
            for (i, c) in cs.iter().enumerate() {
                if work.contains(&i) {
                    continue;
                }
                let cp = c.dot(&p);
                if cp < 0.0 {
                    let a = -c.dot(&x) / cp;
                    if a < alpha {
                        alpha = a.max(0.0);
                        block = Some(i);
                    }
                }
            }
            x += alpha * &p;
            if let Some(i) = block {
                work.push(i);
            }
        }
    }
    Some(x)
}

/// The variable-projection view: only the free slots (and `η`) are parameters.
struct VarPro<'p, 'a> {
    prob: &'p IdProblem<'a>,
}

impl Problem for VarPro<'_, '_> {
    fn n_params(&self) -> usize {
        self.prob.n_free()
    }
    fn n_residuals(&self) -> usize {
        self.prob.n_res
    }
    fn residuals(&self, p: &[f64], r: &mut [f64]) {
        let (th, eta) = self.prob.theta_from_free(p);
        self.prob.evaluate(&th, eta, true, r);
    }
    // each column is two simulations of every record: on every core (the same matrix)
    fn jacobian(&self, p: &[f64], j: &mut DMatrix<f64>) {
        mrlab_fit::parallel_numeric_jacobian(self, p, j);
    }
}

/// The full view: every non-fixed slot (and `η`) is a parameter (for the covariance).
struct Full<'p, 'a> {
    prob: &'p IdProblem<'a>,
    slots: Vec<usize>,
    theta: Vec<f64>,
}

impl Problem for Full<'_, '_> {
    fn n_params(&self) -> usize {
        self.slots.len() + usize::from(self.prob.eta == Eta::Fit)
    }
    fn n_residuals(&self) -> usize {
        self.prob.n_res
    }
    fn residuals(&self, p: &[f64], r: &mut [f64]) {
        let mut th = self.theta.clone();
        for (k, &j) in self.slots.iter().enumerate() {
            th[j] = p[k];
        }
        let eta = if self.prob.eta == Eta::Fit { p.last().copied() } else { self.prob.eta_value };
        self.prob.evaluate(&th, eta, false, r);
    }
    fn jacobian(&self, p: &[f64], j: &mut DMatrix<f64>) {
        mrlab_fit::parallel_numeric_jacobian(self, p, j);
    }
}

/// One estimated entry of the fit vector.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Estimate {
    /// Name (`alpha`, `alpha·u`).
    pub name: String,
    /// Unit.
    pub unit: String,
    /// Value (SI).
    #[serde(deserialize_with = "crate::serde_nan::f64")]
    pub value: f64,
    /// Standard error, widened for residual autocorrelation (`NaN` when fixed or undetermined).
    #[serde(deserialize_with = "crate::serde_nan::f64")]
    pub std_error: f64,
    /// 95 % interval.
    #[serde(deserialize_with = "crate::serde_nan::pair")]
    pub interval: (f64, f64),
    /// Held fixed.
    pub fixed: bool,
    /// Ended on a bound of its search range.
    pub at_bound: bool,
}

/// A fitted model.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Identified {
    /// The model.
    pub model: ModelKind,
    /// The fit vector layout.
    pub layout: Layout,
    /// The fit vector.
    pub theta: Vec<f64>,
    /// The command filter `η` [1/s], when used.
    pub eta_1_s: Option<f64>,
    /// Estimates with intervals, in layout order (`η` last when fitted).
    pub estimates: Vec<Estimate>,
    /// Metrics per training record (id, metrics over its fit window).
    pub per_record: Vec<(String, Metrics)>,
    /// Clamp ranges of the model parameters (`±inf`, read back from JSON as `NaN`, for none).
    #[serde(deserialize_with = "crate::serde_nan::vec_pair")]
    pub ranges: Vec<(f64, f64)>,
    /// Data scales of the training set.
    pub scales: DataScales,
    /// The integration scheme the model was identified with (and must be simulated with).
    pub scheme: Scheme,
    /// Its check by halving the step on the most demanding record.
    pub step_check: StepCheck,
    /// Identifiability and convergence warnings.
    pub warnings: Vec<String>,
    /// Objective evaluations.
    pub evaluations: usize,
    /// Lag-1 autocorrelation of the residuals.
    #[serde(deserialize_with = "crate::serde_nan::f64")]
    pub residual_lag1: f64,
    /// Parameter correlation matrix (layout order), for the identifiability report.
    #[serde(deserialize_with = "crate::serde_nan::vec_vec")]
    pub correlation: Vec<Vec<f64>>,
}

impl Identified {
    /// Median NRMSE over the training records.
    pub fn median_nrmse(&self) -> f64 {
        median(self.per_record.iter().map(|(_, m)| m.nrmse))
    }
}

/// Identifies `model` on the records (each with its analysis when it is a sinusoid test).
/// One record with a constant command: a per-test fit. Several records, or a varying command:
/// pass a global `layout` (see [`Layout::global`]).
///
/// # Errors
/// Settings errors, or fitter failures.
pub fn identify(
    model: ModelKind,
    layout: Layout,
    recs: &[(&RigRecord, Option<&TestAnalysis>)],
    s: &IdentifySettings,
    start: Option<&[f64]>,
    obs: &mut dyn Observe,
) -> Result<Identified> {
    if recs.is_empty() {
        return Err(DamperError::Settings("no records to fit".into()));
    }
    let fitrecs = prepare(recs, s.max_cycles, s.warmup_cycles, s.fit_samples_per_cycle);
    let prob = IdProblem::new(model, layout.clone(), fitrecs, s, start)?;
    let free = prob.free();
    let nf = prob.n_free();
    let mut evaluations = 0usize;
    let mut warnings = Vec::new();
    // bounds of the free vector
    let mut lo = Vec::with_capacity(nf);
    let mut hi = Vec::with_capacity(nf);
    let mut logs = Vec::with_capacity(nf);
    for &j in &free {
        let (a, b, l) = prob.slot_range(j);
        lo.push(a);
        hi.push(b);
        logs.push(l);
    }
    if prob.eta == Eta::Fit {
        lo.push(ETA_FIT_RANGE_1_S.0);
        hi.push(ETA_FIT_RANGE_1_S.1);
        logs.push(true);
    }
    let mut x0: Vec<f64> = free.iter().map(|&j| prob.template[j]).collect();
    if prob.eta == Eta::Fit {
        x0.push(prob.eta_value.unwrap_or(ETA_FIT_START_1_S));
    }
    if nf > 0 && start.is_none() {
        // global search on a short window, in the unit cube (log where the range spans decades)
        let short = prepare(recs, s.search_cycles, s.warmup_cycles, s.search_samples_per_cycle);
        let sp = IdProblem::new(model, layout.clone(), short, s, None)?;
        let to_nat = |u: &[f64]| -> Vec<f64> {
            (0..nf)
                .map(|k| {
                    if logs[k] {
                        (lo[k].ln() + u[k] * (hi[k].ln() - lo[k].ln())).exp()
                    } else {
                        lo[k] + u[k] * (hi[k] - lo[k])
                    }
                })
                .collect()
        };
        let vp = VarPro { prob: &sp };
        let cost = |u: &[f64]| mrlab_fit::SumOfSquares(&vp).cost(&to_nat(u));
        let particles = if s.particles > 0 { s.particles } else { default_particles(nf) };
        let ps = pso_settings(particles, s.iterations, s.seed);
        let bounds = Bounds::new(vec![0.0; nf], vec![1.0; nf])?;
        let best = pso(&cost, &bounds, &ps, obs)?;
        evaluations += sp.calls.load(std::sync::atomic::Ordering::Relaxed);
        x0 = to_nat(&best.x);
    }
    // local refinement of the free slots (variable projection), then convergence in the step:
    // while halving the step on the most demanding record changes the output by more than
    // STEP_TOLERANCE of the fit error, double the sub-steps and polish the fit again
    let mut prob = prob;
    let mut theta;
    let mut eta;
    let mut free_vals = x0.clone();
    let mut doublings = 0u32;
    loop {
        let vp = VarPro { prob: &prob };
        if nf > 0 {
            let mut ls = LmSettings::new(nf).with_bounds(lo.clone(), hi.clone());
            ls.max_iter = if doublings == 0 { s.lm_max_iter } else { 50 };
            ls.ftol = s.tolerance;
            ls.xtol = s.tolerance;
            ls.gtol = s.tolerance * 0.1;
            let rep = levenberg_marquardt(&vp, &free_vals, &ls, obs)?;
            if rep.termination == mrlab_fit::Termination::MaxIterations && doublings == 0 {
                warnings.push(format!(
                    "the local fit stopped at its iteration limit ({}; fit damper --lm-max-iter \
                    raises it) before converging",
                    s.lm_max_iter
                ));
            }
            free_vals = rep.params.clone();
            let (th, e) = prob.theta_from_free(&rep.params);
            let mut r = vec![0.0; prob.n_res];
            theta = prob.evaluate(&th, e, true, &mut r);
            eta = e;
        } else {
            let mut r = vec![0.0; prob.n_res];
            theta = prob.evaluate(&prob.template, prob.eta_value, true, &mut r);
            eta = prob.eta_value;
        }
        let refinable = matches!(prob.scheme, Scheme::Auto | Scheme::AutoRefined { .. }) && prob.model.n_states() > 0;
        if !refinable || doublings >= MAX_STEP_DOUBLINGS {
            break;
        }
        let (per, check) =
            full_rate_metrics(prob.model.as_ref(), &layout, &theta, &prob.ranges, eta, recs, s, prob.scheme);
        let med = median(per.iter().map(|(_, m)| m.nrmse));
        if !(check.change_nrmse > STEP_TOLERANCE * med) {
            break;
        }
        doublings += 1;
        let refined = IdentifySettings { scheme: Scheme::AutoRefined { doublings }, ..s.clone() };
        let start_theta = theta.clone();
        evaluations += prob.calls.load(std::sync::atomic::Ordering::Relaxed);
        prob = IdProblem::new(
            model,
            layout.clone(),
            prepare(recs, s.max_cycles, s.warmup_cycles, s.fit_samples_per_cycle),
            &refined,
            Some(&start_theta),
        )?;
    }
    let s_final = IdentifySettings { scheme: prob.scheme, ..s.clone() };
    let s = &s_final;
    // joint refinement of every non-fixed slot: covariance and intervals
    let slots: Vec<usize> = (0..prob.roles.len()).filter(|&j| prob.roles[j] != SlotRole::Fixed).collect();
    let fp = Full { prob: &prob, slots: slots.clone(), theta: theta.clone() };
    let mut p0: Vec<f64> = slots.iter().map(|&j| theta[j]).collect();
    let mut flo: Vec<f64> = Vec::new();
    let mut fhi: Vec<f64> = Vec::new();
    let dependent = layout.is_command_dependent();
    for &j in &slots {
        if prob.roles[j] == SlotRole::Free {
            let (a, b, _) = prob.slot_range(j);
            flo.push(a);
            fhi.push(b);
        } else {
            // sign-constrained linear parameters keep their sign in a per-test polish, and the
            // rig mass under physical ranges in any
            let sl = &layout.slots[j];
            let signed =
                if sl.param == usize::MAX { prob.physical } else { prob.specs[sl.param].lo >= 0.0 && !dependent };
            flo.push(if signed { 0.0 } else { f64::NEG_INFINITY });
            fhi.push(f64::INFINITY);
        }
    }
    if prob.eta == Eta::Fit {
        p0.push(eta.unwrap_or(ETA_FIT_START_1_S));
        flo.push(ETA_FIT_RANGE_1_S.0);
        fhi.push(ETA_FIT_RANGE_1_S.1);
    }
    // the variable-projection optimum is a stationary point of the joint problem: no
    // iterations, only the Jacobian there (and the fitter's Gauss-Newton polish)
    let mut ls = LmSettings::new(p0.len()).with_bounds(flo.clone(), fhi.clone());
    ls.max_iter = 0;
    let rep = levenberg_marquardt(&fp, &p0, &ls, obs)?;
    // keep the joint optimum only if it is at least as good
    let mut r_vp = vec![0.0; prob.n_res];
    let _ = prob.evaluate(&theta, eta, false, &mut r_vp);
    let ssr_vp: f64 = r_vp.iter().map(|v| v * v).sum();
    let (theta_final, eta_final, residuals) = if rep.ssr <= ssr_vp {
        let mut th = theta.clone();
        for (k, &j) in slots.iter().enumerate() {
            th[j] = rep.params[k];
        }
        let e = if prob.eta == Eta::Fit { rep.params.last().copied() } else { eta };
        let mut r = vec![0.0; prob.n_res];
        let _ = prob.evaluate(&th, e, false, &mut r);
        (th, e, r)
    } else {
        (theta.clone(), eta, r_vp)
    };
    theta = theta_final;
    evaluations += prob.calls.load(std::sync::atomic::Ordering::Relaxed);
    let rho = lag1_autocorrelation(&residuals).clamp(-0.99, 0.99);
    let inflate = ((1.0 + rho) / (1.0 - rho)).max(1.0).sqrt();
    let tq = student_t(rep.dof);
    let mut estimates = Vec::new();
    let mut k = 0;
    for (j, slot) in layout.slots.iter().enumerate() {
        let fixed = prob.roles[j] == SlotRole::Fixed;
        let (value, se, at_bound) = if fixed {
            (theta[j], f64::NAN, false)
        } else {
            let se = rep.std_errors.get(k).copied().unwrap_or(f64::NAN) * inflate;
            let ab = match prob.roles[j] {
                SlotRole::Free => {
                    let (a, b, _) = prob.slot_range(j);
                    let span = (b - a).abs();
                    (theta[j] - a).abs() <= 1e-6 * span || (b - theta[j]).abs() <= 1e-6 * span
                }
                // a sign-constrained linear parameter held at zero by its constraint
                SlotRole::Linear => prob.sign_constrained(j) && theta[j].abs() <= 1e-9 * prob.slot_scale(j),
                SlotRole::Fixed => false,
            };
            k += 1;
            (theta[j], se, ab)
        };
        estimates.push(Estimate {
            name: slot.name.clone(),
            unit: slot.unit.clone(),
            value,
            std_error: se,
            interval: (value - tq * se, value + tq * se),
            fixed,
            at_bound,
        });
    }
    if prob.eta == Eta::Fit {
        let v = eta_final.unwrap_or(f64::NAN);
        let se = rep.std_errors.last().copied().unwrap_or(f64::NAN) * inflate;
        estimates.push(Estimate {
            name: "eta".into(),
            unit: "1/s".into(),
            value: v,
            std_error: se,
            interval: (v - tq * se, v + tq * se),
            fixed: false,
            at_bound: false,
        });
    }
    // identifiability: correlations and relative widths
    let names: Vec<String> = estimates.iter().filter(|e| !e.fixed).map(|e| e.name.clone()).collect();
    let cov = &rep.covariance;
    let m = names.len().min(cov.len());
    let mut corr = vec![vec![f64::NAN; m]; m];
    for a in 0..m {
        for b in 0..m {
            let d = (cov[a][a] * cov[b][b]).sqrt();
            corr[a][b] = if d > 0.0 { cov[a][b] / d } else { f64::NAN };
        }
    }
    for a in 0..m {
        for b in a + 1..m {
            if corr[a][b].abs() > 0.99 {
                warnings.push(format!(
                    "{} and {} are correlated (ρ = {:.4}): not separately identifiable from these records",
                    names[a], names[b], corr[a][b]
                ));
            }
        }
    }
    for e in &estimates {
        if e.at_bound {
            warnings.push(format!("{} ended on a bound of its search range ({})", e.name, fmt_g(e.value)));
        } else if !e.fixed && e.std_error.is_finite() && e.value != 0.0 && (tq * e.std_error / e.value.abs()) > 1.0 {
            warnings.push(format!(
                "{} is poorly determined: 95 % interval ±{:.0} % of its value",
                e.name,
                100.0 * tq * e.std_error / e.value.abs()
            ));
        } else if !e.fixed && !e.std_error.is_finite() {
            warnings.push(format!("{} is not determined by these records (singular Jacobian)", e.name));
        } else if !e.fixed && e.value != 0.0 && e.std_error <= 1e-9 * e.value.abs() {
            warnings.push(format!(
                "{} = {} has an interval of zero width (standard error {:.1e}): the Jacobian does not see it move, \
                    which is a flat or degenerate spot of the fit, not a precise estimate",
                e.name,
                fmt_g(e.value),
                e.std_error
            ));
        }
        if !e.fixed && e.value < 0.0 {
            match e.name.as_str() {
                "m_e" => warnings.push(format!(
                    "m_e = {} kg: a negative rig mass is unphysical (inertia and stiffness trade off in these records)",
                    fmt_g(e.value)
                )),
                "k1" | "k0" | "k_x" => warnings.push(format!(
                    "{} = {} N/m: a negative stiffness (on a sinusoid it stands in for the moving mass, m ω² x)",
                    e.name,
                    fmt_g(e.value)
                )),
                _ => {}
            }
        }
    }
    if rho > 0.5 {
        warnings.push(format!(
            "residuals are strongly autocorrelated (lag-1 ρ = {rho:.3}): intervals are widened by \
            {inflate:.2}x for it, and the model misses systematic features of the loop"
        ));
    }
    // per-record metrics at the full rate, and the step check on the most demanding record
    let (per_record, step_check) =
        full_rate_metrics(prob.model.as_ref(), &layout, &theta, &prob.ranges, eta_final, recs, s, s.scheme);
    let med = median(per_record.iter().map(|(_, m)| m.nrmse));
    if step_check.change_nrmse > STEP_TOLERANCE * med {
        warnings.push(format!(
            "the output changes by {:.2e} (NRMSE) when the step is halved, against a fit NRMSE of \
            {med:.3}: use more sub-steps",
            step_check.change_nrmse
        ));
    }
    Ok(Identified {
        model,
        layout,
        theta,
        eta_1_s: eta_final,
        estimates,
        per_record,
        ranges: prob.ranges.clone(),
        scales: prob.scales,
        scheme: s.scheme,
        step_check,
        warnings,
        evaluations,
        residual_lag1: rho,
        correlation: corr,
    })
}

/// A fit counts as converged in the step when halving the step changes the model output by
/// less than this fraction of the fit's median NRMSE.
pub const STEP_TOLERANCE: f64 = 0.05;
/// Most doublings of the sub-steps an identification tries.
pub const MAX_STEP_DOUBLINGS: u32 = 4;

/// Metrics of every record at the full rate over its window, and the step check on the record
/// that moves fastest per sample.
#[allow(clippy::too_many_arguments)]
fn full_rate_metrics(
    model: &dyn Dynamics,
    layout: &Layout,
    theta: &[f64],
    ranges: &[(f64, f64)],
    eta: Option<f64>,
    recs: &[(&RigRecord, Option<&TestAnalysis>)],
    s: &IdentifySettings,
    scheme: Scheme,
) -> (Vec<(String, Metrics)>, StepCheck) {
    let mut per_record = Vec::new();
    let mut worst = (0usize, 0.0f64);
    for (r, (rec, a)) in recs.iter().enumerate() {
        let w = window(rec, *a, s.max_cycles, s.warmup_cycles);
        let sim = w.sim.clone();
        let u = command_series(rec, eta, sim.clone());
        let inp = sim_input(rec, sim.clone(), &u);
        let pm = ParamMap { layout, theta, ranges };
        let (f, _) = forces(model, &pm, &inp, scheme);
        let fit = w.fit.start - sim.start..w.fit.end - sim.start;
        per_record.push((rec.id.clone(), compare(&rec.f_n[sim.clone()], &f, &rec.x_m[sim.clone()], fit)));
        let demand = rec.v_m_s[sim].iter().fold(0.0f64, |m, v| m.max(v.abs())) * rec.dt_s;
        if demand > worst.1 {
            worst = (r, demand);
        }
    }
    let (wrec, wa) = recs[worst.0];
    let sim = window(wrec, wa, s.max_cycles, s.warmup_cycles).sim;
    let u = command_series(wrec, eta, sim.clone());
    let inp = sim_input(wrec, sim.clone(), &u);
    let pm = ParamMap { layout, theta, ranges };
    (per_record, step_convergence(model, &pm, &inp, scheme))
}

/// Two-sided 97.5 % quantile of Student's t.
fn student_t(dof: usize) -> f64 {
    use statrs::distribution::{ContinuousCDF as _, StudentsT};
    if dof == 0 {
        return f64::NAN;
    }
    StudentsT::new(0.0, 1.0, dof as f64).map(|d| d.inverse_cdf(0.975)).unwrap_or(1.96)
}

fn fmt_g(v: f64) -> String {
    if v != 0.0 && (v.abs() >= 1e5 || v.abs() < 1e-3) { format!("{v:.3e}") } else { format!("{v:.4}") }
}

/// Starting fit vector of a global model from per-test fits: command-dependent slots by a
/// least-squares polynomial of the per-test values against the command, shared slots by their
/// median.
pub fn global_start(layout: &Layout, per_test: &[(f64, &Identified)]) -> Vec<f64> {
    let mut out = vec![0.0; layout.len()];
    for (j, slot) in layout.slots.iter().enumerate() {
        if slot.param == usize::MAX {
            continue;
        }
        let pts: Vec<(f64, f64)> = per_test
            .iter()
            .filter_map(|(u, id)| {
                let v =
                    id.layout.slots.iter().position(|s| s.param == slot.param && s.power == 0).map(|k| id.theta[k])?;
                v.is_finite().then_some((*u, v))
            })
            .collect();
        if pts.is_empty() {
            continue;
        }
        if layout.slots.iter().any(|s| s.param == slot.param && s.rate) {
            // a exp(λ u): log-linear regression of positive per-test values, else constant
            let (a, lam) = if pts.iter().all(|p| p.1 > 0.0) && pts.len() >= 2 {
                let ln: Vec<(f64, f64)> = pts.iter().map(|p| (p.0, p.1.ln())).collect();
                let (slope, icpt) = line_fit(&ln);
                (icpt.exp(), slope)
            } else {
                (median(pts.iter().map(|p| p.1)), 0.0)
            };
            out[j] = if slot.rate { lam } else { a };
            continue;
        }
        let degree = layout.slots.iter().filter(|s| s.param == slot.param).map(|s| s.power).max().unwrap_or(0) as usize;
        if degree == 0 {
            out[j] = median(pts.iter().map(|p| p.1));
        } else {
            let deg = degree.min(pts.len().saturating_sub(1));
            let a = DMatrix::from_fn(pts.len(), deg + 1, |i, q| pts[i].0.powi(q as i32));
            let b = DVector::from_iterator(pts.len(), pts.iter().map(|p| p.1));
            let sol = a.svd(true, true).solve(&b, 1e-12).ok();
            out[j] = sol.and_then(|s| s.get(slot.power as usize).copied()).unwrap_or(0.0);
        }
    }
    out
}

/// Identifies one command-dependent model over many records, started from their per-test fits:
/// candidate starts are the regression of the per-test parameters on the command
/// ([`global_start`]) and, for each per-test fit, the same with that fit's shared (shape)
/// parameters; the two best on the short search window are refined by Levenberg-Marquardt and
/// the better result kept. Global fits use at most [`GLOBAL_CYCLES`] steady cycles per record at
/// [`GLOBAL_SAMPLES_PER_CYCLE`] samples per cycle.
///
/// # Errors
/// Settings errors, or fitter failures.
pub fn identify_global(
    model: ModelKind,
    layout: Layout,
    recs: &[(&RigRecord, Option<&TestAnalysis>)],
    per_test: &[&Identified],
    s: &IdentifySettings,
    obs: &mut dyn Observe,
) -> Result<Identified> {
    identify_global_from(model, layout, recs, per_test, s, 2, obs)
}

/// The local-fit settings of a global model (fewer cycles and samples than a per-test fit).
fn global_settings(s: &IdentifySettings) -> IdentifySettings {
    IdentifySettings {
        max_cycles: s.max_cycles.min(GLOBAL_CYCLES),
        fit_samples_per_cycle: if s.fit_samples_per_cycle == 0 {
            GLOBAL_SAMPLES_PER_CYCLE
        } else {
            s.fit_samples_per_cycle.min(GLOBAL_SAMPLES_PER_CYCLE)
        },
        tolerance: s.tolerance.max(GLOBAL_TOLERANCE),
        ..s.clone()
    }
}

/// Refits a global model from a known parameter vector (a previous global fit of the same
/// layout, for example on last week's records): the local fit of [`identify_global`] without
/// its candidate search. Used by incremental lab runs when tests were added or removed.
///
/// # Errors
/// As [`identify_global`]; a start whose length differs from the layout's.
pub fn refine_global(
    model: ModelKind,
    layout: Layout,
    recs: &[(&RigRecord, Option<&TestAnalysis>)],
    start: &[f64],
    s: &IdentifySettings,
    obs: &mut dyn Observe,
) -> Result<Identified> {
    if start.len() != layout.len() || recs.is_empty() {
        return Err(DamperError::Settings(format!(
            "a start of {} values for a layout of {} parameters over {} records",
            start.len(),
            layout.len(),
            recs.len()
        )));
    }
    identify(model, layout, recs, &global_settings(s), Some(start), obs)
}

/// [`identify_global`] refining the `starts_kept` best candidate starts (cross-validation uses
/// one).
///
/// # Errors
/// As [`identify_global`].
pub fn identify_global_from(
    model: ModelKind,
    layout: Layout,
    recs: &[(&RigRecord, Option<&TestAnalysis>)],
    per_test: &[&Identified],
    s: &IdentifySettings,
    starts_kept: usize,
    obs: &mut dyn Observe,
) -> Result<Identified> {
    if recs.len() != per_test.len() || recs.is_empty() {
        return Err(DamperError::Settings(format!("{} records but {} per-test fits", recs.len(), per_test.len())));
    }
    let gs = global_settings(s);
    let starts: Vec<(f64, &Identified)> = recs
        .iter()
        .zip(per_test)
        .map(|((r, _), id)| {
            let (a, b) = r.command.range();
            (0.5 * (a + b), *id)
        })
        .collect();
    let base = global_start(&layout, &starts);
    let shared_slot = |j: usize| {
        let sl = &layout.slots[j];
        sl.param != usize::MAX && sl.power == 0 && !layout.slots.iter().any(|t| t.param == sl.param && t.power > 0)
    };
    let mut candidates = vec![base.clone()];
    for id in per_test {
        let mut c = base.clone();
        for j in 0..layout.len() {
            if shared_slot(j)
                && let Some(k) = id.layout.slots.iter().position(|t| t.param == layout.slots[j].param && t.power == 0)
            {
                c[j] = id.theta[k];
            }
        }
        candidates.push(c);
    }
    let short = prepare(recs, gs.search_cycles, gs.warmup_cycles, gs.search_samples_per_cycle);
    let sp = IdProblem::new(model, layout.clone(), short, &gs, None)?;
    let mut r = vec![0.0; sp.n_res];
    let mut ranked: Vec<(f64, usize)> = candidates
        .iter()
        .enumerate()
        .map(|(k, c)| {
            // clamp the free slots into their ranges before evaluating
            let mut th = c.clone();
            for j in sp.free() {
                let (a, b, _) = sp.slot_range(j);
                th[j] = th[j].clamp(a.min(b), a.max(b));
            }
            sp.evaluate(&th, sp.eta_value, true, &mut r);
            (r.iter().map(|v| v * v).sum::<f64>(), k)
        })
        .collect();
    ranked.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
    let mut best: Option<(f64, Identified)> = None;
    for &(_, k) in ranked.iter().take(starts_kept.max(1)) {
        let mut st = candidates[k].clone();
        for j in sp.free() {
            let (a, b, _) = sp.slot_range(j);
            st[j] = st[j].clamp(a.min(b), a.max(b));
        }
        let fitted = identify(model, layout.clone(), recs, &gs, Some(&st), obs)?;
        let cost: f64 =
            fitted.per_record.iter().map(|(_, m)| if m.nrmse.is_finite() { m.nrmse * m.nrmse } else { 1e6 }).sum();
        if best.as_ref().is_none_or(|(c, _)| cost < *c) {
            best = Some((cost, fitted));
        }
    }
    best.map(|b| b.1).ok_or_else(|| DamperError::Settings("no global start".into()))
}

/// Least-squares line through `(x, y)` points: `(slope, intercept)` (slope 0 when every `x` is
/// equal).
fn line_fit(pts: &[(f64, f64)]) -> (f64, f64) {
    let n = pts.len() as f64;
    let (mx, my) = (pts.iter().map(|p| p.0).sum::<f64>() / n, pts.iter().map(|p| p.1).sum::<f64>() / n);
    let sxy: f64 = pts.iter().map(|p| (p.0 - mx) * (p.1 - my)).sum();
    let sxx: f64 = pts.iter().map(|p| (p.0 - mx).powi(2)).sum();
    let slope = if sxx > 0.0 { sxy / sxx } else { 0.0 };
    (slope, my - slope * mx)
}

/// The largest change `|λ| × command span` of an exponential law's rate: a factor of
/// `e^6.9 ≈ 1000` over the training commands.
pub const MAX_RATE_SPAN: f64 = 6.907_755_278_982_137;

/// Steady cycles per record used by global fits (many records: two cycles each suffice).
pub const GLOBAL_CYCLES: usize = 2;
/// Samples per cycle of global fits (metrics are computed at the full rate).
pub const GLOBAL_SAMPLES_PER_CYCLE: usize = 100;
/// Relative tolerance of global fits.
pub const GLOBAL_TOLERANCE: f64 = 1e-7;

/// Predicts a record with a fitted model over its window; returns (model force over the
/// simulated samples, the window, metrics).
pub fn predict(
    id: &Identified,
    rec: &RigRecord,
    analysis: Option<&TestAnalysis>,
    s: &IdentifySettings,
) -> (Vec<f64>, Window, Metrics) {
    let w = window(rec, analysis, s.max_cycles, s.warmup_cycles);
    let model = id.model.dynamics();
    let sim = w.sim.clone();
    let u = command_series(rec, id.eta_1_s, sim.clone());
    let inp = sim_input(rec, sim.clone(), &u);
    let pm = ParamMap { layout: &id.layout, theta: &id.theta, ranges: &id.ranges };
    let f = forces_on_new_record(model.as_ref(), &pm, &inp, id.scheme);
    let fit = w.fit.start - sim.start..w.fit.end - sim.start;
    let m = compare(&rec.f_n[sim.clone()], &f, &rec.x_m[sim], fit);
    (f, w, m)
}

/// The model force over a whole record (from rest at its first sample), with the model's scheme.
pub fn simulate_record(id: &Identified, rec: &RigRecord) -> Vec<f64> {
    let scheme = id.scheme;
    let model = id.model.dynamics();
    let u = command_series(rec, id.eta_1_s, 0..rec.len());
    let inp = SimInput { dt: rec.dt_s, x: &rec.x_m, v: &rec.v_m_s, a: &rec.a_m_s2, u: &u };
    let pm = ParamMap { layout: &id.layout, theta: &id.theta, ranges: &id.ranges };
    forces_on_new_record(model.as_ref(), &pm, &inp, scheme)
}

/// The model force on a record it was not fitted on. An automatic scheme chooses its sub-steps
/// from this record's rates; where that still diverges (a non-finite force: the implicit
/// stage's iteration can fail on a stiff hysteresis whose asymmetry `r` is not 0), the sub-steps
/// are doubled, up to `MAX_STEP_DOUBLINGS + 2` times, as the fit refines its own step. A fixed
/// scheme is used as given.
fn forces_on_new_record(model: &dyn Dynamics, pm: &ParamMap<'_>, inp: &SimInput<'_>, scheme: Scheme) -> Vec<f64> {
    let (mut f, _) = forces(model, pm, inp, scheme);
    let mut d = match scheme {
        Scheme::Auto => 0,
        Scheme::AutoRefined { doublings } => doublings,
        _ => return f,
    };
    while f.iter().any(|v| !v.is_finite()) && d < MAX_STEP_DOUBLINGS + 2 {
        d += 1;
        f = forces(model, pm, inp, Scheme::AutoRefined { doublings: d }).0;
    }
    f
}

/// One cross-validation fold.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Fold {
    /// What is held out (`frequency 0.5 Hz`).
    pub label: String,
    /// Held-out record ids.
    pub held_out: Vec<String>,
    /// Metrics of each held-out record.
    pub metrics: Vec<(String, Metrics)>,
    /// Median NRMSE over the held-out records.
    pub median_nrmse: f64,
}

/// Leave-group-out cross-validation of a global model: for each group (records sharing a
/// key), fit on the others (started from their per-test fits) and predict the group.
///
/// # Errors
/// Fitter failures.
#[allow(clippy::too_many_arguments)]
pub fn cross_validate(
    model: ModelKind,
    recs: &[(&RigRecord, Option<&TestAnalysis>)],
    per_test: &[&Identified],
    groups: &[(String, Vec<usize>)],
    s: &IdentifySettings,
    command_unit: &str,
    obs: &mut dyn Observe,
) -> Result<Vec<Fold>> {
    let mut out = Vec::new();
    for (label, idx) in groups {
        let train: Vec<usize> = (0..recs.len()).filter(|i| !idx.contains(i)).collect();
        if train.is_empty() {
            continue;
        }
        let layout = s.global_layout(model, command_unit);
        let tr: Vec<(&RigRecord, Option<&TestAnalysis>)> = train.iter().map(|&i| recs[i]).collect();
        let tp: Vec<&Identified> = train.iter().map(|&i| per_test[i]).collect();
        let fitted = identify_global_from(model, layout, &tr, &tp, s, 1, obs)?;
        let metrics: Vec<(String, Metrics)> =
            idx.iter().map(|&i| (recs[i].0.id.clone(), predict(&fitted, recs[i].0, recs[i].1, s).2)).collect();
        let median_nrmse = median(metrics.iter().map(|(_, m)| m.nrmse));
        out.push(Fold {
            label: label.clone(),
            held_out: idx.iter().map(|&i| recs[i].0.id.clone()).collect(),
            metrics,
            median_nrmse,
        });
    }
    Ok(out)
}
