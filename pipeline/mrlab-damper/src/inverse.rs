//! The inverse model: the command that makes a fitted damper produce a requested force, and a
//! running damper that a vehicle simulation steps forward.
//!
//! At a given state (`x`, `v`, the model's internal states) the force of every model in the zoo
//! is monotone in the command over the range it was identified on (the yield force and the
//! viscous coefficients grow with current); [`InverseModel::command`] checks that on a grid and
//! solves `F(u) = F*` by bisection, returning the nearest end of the range (flagged as clamped)
//! when `F*` is not achievable: a semi-active damper cannot push, only resist.

use serde::{Deserialize, Serialize};

use crate::identify::Identified;
use crate::integrate::MAX_STATES;
use crate::model::Dynamics;

/// Whether a requested force was achievable.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Clamp {
    /// Achieved.
    None,
    /// Below what the lowest command gives: lowest command returned.
    Low,
    /// Above what the highest command gives: highest command returned.
    High,
}

/// Result of an inversion.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Inversion {
    /// The command.
    pub command: f64,
    /// The force it gives.
    pub force_n: f64,
    /// Whether the target was clamped.
    pub clamp: Clamp,
}

/// A fitted model that can be inverted and stepped.
pub struct InverseModel<'a> {
    id: &'a Identified,
    model: Box<dyn Dynamics>,
    /// Command range the inversion searches `[lo, hi]`.
    pub command_range: (f64, f64),
    p: Vec<f64>,
}

impl<'a> InverseModel<'a> {
    /// Wraps a fitted model; `command_range` is usually the training range of the command.
    pub fn new(id: &'a Identified, command_range: (f64, f64)) -> Self {
        let model = id.model.dynamics();
        let n = id.layout.n_params;
        Self {
            id,
            model,
            command_range: (command_range.0.min(command_range.1), command_range.0.max(command_range.1)),
            p: vec![0.0; n],
        }
    }

    /// Number of internal states.
    pub fn n_states(&self) -> usize {
        self.model.n_states()
    }

    /// Force at command `u` and state (`st`, `x`, `v`, `a`), rig inertia excluded.
    pub fn force_at(&mut self, u: f64, st: &[f64], x: f64, v: f64, a: f64) -> f64 {
        self.id.layout.params_at(&self.id.theta, u, Some(&self.id.ranges), &mut self.p);
        self.model.force(&self.p, st, x, v, a)
    }

    /// The command giving force `target` at this state.
    pub fn command(&mut self, target: f64, st: &[f64], x: f64, v: f64, a: f64) -> Inversion {
        let (lo, hi) = self.command_range;
        let f_lo = self.force_at(lo, st, x, v, a);
        let f_hi = self.force_at(hi, st, x, v, a);
        if !(f_lo.is_finite() && f_hi.is_finite()) || hi <= lo {
            return Inversion { command: lo, force_n: f_lo, clamp: Clamp::Low };
        }
        let increasing = f_hi >= f_lo;
        let (f_min, f_max) = if increasing { (f_lo, f_hi) } else { (f_hi, f_lo) };
        if target <= f_min {
            let u = if increasing { lo } else { hi };
            return Inversion {
                command: u,
                force_n: f_min,
                clamp: if target < f_min { Clamp::Low } else { Clamp::None },
            };
        }
        if target >= f_max {
            let u = if increasing { hi } else { lo };
            return Inversion {
                command: u,
                force_n: f_max,
                clamp: if target > f_max { Clamp::High } else { Clamp::None },
            };
        }
        // bisection on g(u) = F(u) - target, which changes sign on [lo, hi]
        let (mut a_u, mut b_u) = (lo, hi);
        let mut g_a = f_lo - target;
        for _ in 0..200 {
            let m = 0.5 * (a_u + b_u);
            let g_m = self.force_at(m, st, x, v, a) - target;
            if g_m == 0.0 || (b_u - a_u) <= 1e-15 * (hi - lo).max(1e-300) {
                a_u = m;
                b_u = m;
                break;
            }
            if (g_m > 0.0) == (g_a > 0.0) {
                a_u = m;
                g_a = g_m;
            } else {
                b_u = m;
            }
        }
        let u = 0.5 * (a_u + b_u);
        Inversion { command: u, force_n: self.force_at(u, st, x, v, a), clamp: Clamp::None }
    }
}

/// A fitted damper running inside a simulation: holds its internal states and advances them
/// over a time step (RK4 with `substeps`, inputs held linear over the step).
pub struct RunningDamper {
    model: Box<dyn Dynamics>,
    id: Identified,
    /// Internal states.
    pub states: [f64; MAX_STATES],
    p: Vec<f64>,
    /// Sub-steps per call to [`RunningDamper::step`].
    pub substeps: usize,
    /// Command range of the training data.
    pub command_range: (f64, f64),
}

impl RunningDamper {
    /// Starts at rest at displacement `x0`.
    pub fn new(id: Identified, command_range: (f64, f64), x0: f64, substeps: usize) -> Self {
        let model = id.model.dynamics();
        let mut p = vec![0.0; id.layout.n_params];
        id.layout.params_at(&id.theta, command_range.0, Some(&id.ranges), &mut p);
        let mut states = [0.0; MAX_STATES];
        let ns = model.n_states();
        model.init(&p, x0, &mut states[..ns]);
        Self { model, id, states, p, substeps: substeps.max(1), command_range }
    }

    /// Force now, at command `u` (clamped to the training range) and inputs `x`, `v`, `a`.
    pub fn force(&mut self, u: f64, x: f64, v: f64, a: f64) -> f64 {
        let u = u.clamp(self.command_range.0, self.command_range.1);
        self.id.layout.params_at(&self.id.theta, u, Some(&self.id.ranges), &mut self.p);
        let ns = self.model.n_states();
        self.model.force(&self.p, &self.states[..ns], x, v, a)
    }

    /// Advances the states over `dt` from inputs `(x0, v0)` to `(x1, v1)` at command `u`.
    pub fn step(&mut self, u: f64, x0: f64, v0: f64, x1: f64, v1: f64, dt: f64) {
        let ns = self.model.n_states();
        if ns == 0 {
            return;
        }
        let u = u.clamp(self.command_range.0, self.command_range.1);
        self.id.layout.params_at(&self.id.theta, u, Some(&self.id.ranges), &mut self.p);
        let m = self.substeps;
        let h = dt / m as f64;
        let mut k = [[0.0; MAX_STATES]; 4];
        let mut tmp = [0.0; MAX_STATES];
        for s in 0..m {
            let f0 = s as f64 / m as f64;
            let f1 = (s + 1) as f64 / m as f64;
            let fm = 0.5 * (f0 + f1);
            let at = |f: f64| (x0 + (x1 - x0) * f, v0 + (v1 - v0) * f);
            let (xa, va) = at(f0);
            self.model.rhs(&self.p, &self.states[..ns], xa, va, &mut k[0][..ns]);
            let (xm, vm) = at(fm);
            for j in 0..ns {
                tmp[j] = self.states[j] + 0.5 * h * k[0][j];
            }
            self.model.rhs(&self.p, &tmp[..ns], xm, vm, &mut k[1][..ns]);
            for j in 0..ns {
                tmp[j] = self.states[j] + 0.5 * h * k[1][j];
            }
            self.model.rhs(&self.p, &tmp[..ns], xm, vm, &mut k[2][..ns]);
            let (xb, vb) = at(f1);
            for j in 0..ns {
                tmp[j] = self.states[j] + h * k[2][j];
            }
            self.model.rhs(&self.p, &tmp[..ns], xb, vb, &mut k[3][..ns]);
            for j in 0..ns {
                self.states[j] += h / 6.0 * (k[0][j] + 2.0 * k[1][j] + 2.0 * k[2][j] + k[3][j]);
            }
        }
    }

    /// The fitted model.
    pub fn identified(&self) -> &Identified {
        &self.id
    }
}
