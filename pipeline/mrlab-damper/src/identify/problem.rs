//! The weighted least-squares problem over a set of records: residuals, the linear slots
//! solved at every evaluation (variable projection), and the two views the fitter sees.

use nalgebra::DMatrix;
use serde::{Deserialize, Serialize};

use mrlab_fit::{Problem, weighted_lstsq_signed};

use super::settings::{ETA_FIT_RANGE_1_S, ETA_FIT_START_1_S, Eta, IdentifySettings, ParamRanges};
use super::window::{FitRecord, command_series, data_scales, sim_input};
use crate::integrate::{ParamMap, Scheme, SimInput, forces, simulate};
use crate::model::{DataScales, Dynamics, Layout, ModelKind, ParamSpec, SlotParam};
use crate::{Command, DamperError, Result, RigRecord};

/// The largest change `|λ| × command span` of an exponential law's rate: a factor of
/// `e^6.9 ≈ 1000` over the training commands.
pub const MAX_RATE_SPAN: f64 = 6.907_755_278_982_137;

/// What kind of fit vector slot.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(super) enum SlotRole {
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
    pub(super) model: Box<dyn Dynamics>,
    pub(super) specs: Vec<ParamSpec>,
    /// The layout.
    pub layout: Layout,
    pub(super) recs: Vec<FitRecord<'a>>,
    /// Per-record residual weight `1 / max |F|`.
    pub weights: Vec<f64>,
    /// Clamp ranges of the model parameters (nonlinear ones; linear ones unbounded).
    pub ranges: Vec<(f64, f64)>,
    pub(super) roles: Vec<SlotRole>,
    pub(super) template: Vec<f64>,
    pub(super) eta: Eta,
    pub(super) eta_value: Option<f64>,
    pub(super) scheme: Scheme,
    pub(super) n_res: usize,
    /// Data scales.
    pub scales: DataScales,
    /// Command span over the records (for coefficient ranges).
    pub command_span: (f64, f64),
    pub(super) calls: std::sync::atomic::AtomicUsize,
    /// Sign constraints on the linear slots (rows over the linear slots, in order).
    constraints: Vec<Vec<f64>>,
    /// Physical ranges ([`ParamRanges::Physical`]).
    pub(super) physical: bool,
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
            let SlotParam::Model(param) = slot.param else {
                // the rig mass: solved with the linear slots
                roles.push(SlotRole::Linear);
                template.push(0.0);
                continue;
            };
            let spec = &specs[param];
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
            && let Some(m) = lin.iter().position(|&j| layout.slots[j].param == SlotParam::RigMass)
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
                        if sl.param == SlotParam::Model(k) { u.powi(sl.power as i32) } else { 0.0 }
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
    pub(super) fn sign_constrained(&self, j: usize) -> bool {
        let sl = &self.layout.slots[j];
        let SlotParam::Model(param) = sl.param else {
            return self.physical;
        };
        let spec = &self.specs[param];
        spec.linear
            && spec.lo >= 0.0
            && sl.power == 0
            && !self.layout.slots.iter().any(|t| t.param == sl.param && t.is_polynomial_term())
    }

    /// The magnitude of slot `j`'s values on these data (its range's largest end; for the rig
    /// mass, the mass whose inertia is the data's force at the data's acceleration).
    pub(super) fn slot_scale(&self, j: usize) -> f64 {
        let sl = &self.layout.slots[j];
        let SlotParam::Model(param) = sl.param else {
            let acc = self.scales.velocity_m_s * self.scales.velocity_m_s / self.scales.displacement_m.max(1e-300);
            return self.scales.force_n / acc.max(1e-300);
        };
        let (lo, hi) = self.specs[param].range(&self.scales);
        lo.abs().max(hi.abs())
    }

    /// Indices of the searched slots (plus `η` last when fitted).
    pub(super) fn free(&self) -> Vec<usize> {
        (0..self.roles.len()).filter(|&j| self.roles[j] == SlotRole::Free).collect()
    }

    pub(super) fn n_free(&self) -> usize {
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

    /// Search range of slot `j` (and whether it is searched on a log scale). The rig mass, which
    /// is always solved linearly, is given `±` [`Self::slot_scale`] (from 0 under physical
    /// ranges), the box a peer that searches it needs.
    pub(super) fn slot_range(&self, j: usize) -> (f64, f64, bool) {
        let slot = &self.layout.slots[j];
        let SlotParam::Model(param) = slot.param else {
            let m = self.slot_scale(j);
            return (if self.physical { 0.0 } else { -m }, m, false);
        };
        let spec = &self.specs[param];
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
    pub(super) fn theta_from_free(&self, free_vals: &[f64]) -> (Vec<f64>, Option<f64>) {
        let mut th = self.template.clone();
        let free = self.free();
        for (k, &j) in free.iter().enumerate() {
            th[j] = free_vals[k];
        }
        let eta = if self.eta == Eta::Fit { free_vals.get(free.len()).copied() } else { self.eta_value };
        (th, eta)
    }

    /// Calls `f(record index, record, its simulation input)` for every record, with the command as
    /// the filter `eta` makes it; the simulation starts at the record's `window.sim.start`.
    fn each_record(&self, eta: Option<f64>, mut f: impl FnMut(usize, &FitRecord<'a>, &SimInput<'_>)) {
        for (r, fr) in self.recs.iter().enumerate() {
            let sim = fr.window.sim.clone();
            let u = command_series(&fr.rec, eta, sim.clone());
            f(r, fr, &sim_input(&fr.rec, sim, &u));
        }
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
            if let SlotParam::Model(k) = sl.param
                && sl.rate
                && k < rate_of.len()
            {
                rate_of[k] = *th;
            }
        }
        if solve_linear && nl > 0 {
            // rows: [phi_k u^q exp(λ_k u) ..., a], target F - rest
            let mut rows: Vec<f64> = Vec::with_capacity(self.n_res * nl);
            let mut target: Vec<f64> = Vec::with_capacity(self.n_res);
            let mut wrow: Vec<f64> = Vec::with_capacity(self.n_res);
            let mut phi = vec![0.0; nb.max(1)];
            let pm = ParamMap { layout: &self.layout, theta: &theta, ranges: &self.ranges };
            self.each_record(eta, |r, fr, inp| {
                let rec: &RigRecord = &fr.rec;
                let sim = fr.window.sim.clone();
                let fit = fr.window.fit.start - sim.start..fr.window.fit.end - sim.start;
                // after a divergence the rows hold NaN, which the solve rejects: the statistics
                // of the run are not needed
                let _stats = simulate(self.model.as_ref(), &pm, inp, self.scheme, |i, p, st| {
                    if !fit.contains(&i) {
                        return;
                    }
                    let rest = self.model.basis(p, st, inp.x[i], inp.v[i], inp.a[i], &mut phi);
                    let ui = if inp.u.len() == 1 { inp.u[0] } else { inp.u[i] };
                    for &j in &lin {
                        let slot = &self.layout.slots[j];
                        let col = match slot.param {
                            SlotParam::RigMass => inp.a[i],
                            SlotParam::Model(k) => {
                                let lam = rate_of[k];
                                let c = phi[lin_param_pos[k]] * ui.powi(slot.power as i32);
                                if lam == 0.0 { c } else { c * (lam * ui).exp() }
                            }
                        };
                        rows.push(col);
                    }
                    target.push(rec.f_n[sim.start + i] - rest);
                    wrow.push(self.weights[r]);
                });
            });
            let Some(sol) = weighted_lstsq_signed(&rows, &target, &wrow, nl, &self.constraints) else {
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
        let pm = ParamMap { layout: &self.layout, theta: &theta, ranges: &self.ranges };
        self.each_record(eta, |r, fr, inp| {
            let (f, _) = forces(self.model.as_ref(), &pm, inp, self.scheme);
            for i in fr.window.fit.clone() {
                let e = f[i - fr.window.sim.start] - fr.rec.f_n[i];
                residuals[k] = if e.is_finite() { self.weights[r] * e } else { 1e6 };
                k += 1;
            }
        });
        theta
    }
}

/// The variable-projection view: only the free slots (and `η`) are parameters.
pub(super) struct VarPro<'p, 'a> {
    pub(super) prob: &'p IdProblem<'a>,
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
pub(super) struct Full<'p, 'a> {
    pub(super) prob: &'p IdProblem<'a>,
    pub(super) slots: Vec<usize>,
    pub(super) theta: Vec<f64>,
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
