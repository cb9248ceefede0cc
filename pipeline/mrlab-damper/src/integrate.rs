//! Integration of a model's internal states over a sampled record.
//!
//! Inputs (displacement, velocity, command) are interpolated linearly between samples, and each
//! sample interval is split into `m` sub-steps. Two schemes:
//!
//! * classical RK4 (explicit, order 4), stable while `λ h ≲ 2.8` for the model's largest rate
//!   `λ` ([`Dynamics::rate_bound`]);
//! * SDIRK2 (Alexander 1977, `γ = 1 − 1/√2`), two-stage, L-stable, order 2, each stage solved
//!   by Newton's method with a finite-difference Jacobian: for models that are stiff against the
//!   step (a sharp yield, a stiff internal spring).
//!
//! [`Scheme::Auto`] picks RK4 with `m = ⌈λ Δt / 0.5⌉` sub-steps (`λ h ≤ 0.5`, an accuracy
//! margin well inside RK4's stability region) and switches to SDIRK2 when that would need more
//! than [`AUTO_MAX_RK4_SUBSTEPS`]. [`step_convergence`] checks a result by halving the step.

use serde::{Deserialize, Serialize};

use crate::model::{Dynamics, Layout};

/// Largest number of RK4 sub-steps [`Scheme::Auto`] uses before switching to SDIRK2.
pub const AUTO_MAX_RK4_SUBSTEPS: usize = 8;

/// Most states a model may have.
pub const MAX_STATES: usize = 4;

/// Integration scheme.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(tag = "scheme", rename_all = "snake_case")]
pub enum Scheme {
    /// Chosen from the model's rates and the sample interval.
    Auto,
    /// As [`Scheme::Auto`], then the sub-steps doubled `doublings` times (what an
    /// identification settles on after checking convergence in the step).
    AutoRefined {
        /// Number of doublings.
        doublings: u32,
    },
    /// RK4 with a fixed number of sub-steps per sample interval.
    Rk4 {
        /// Sub-steps per sample interval.
        substeps: usize,
    },
    /// SDIRK2 with a fixed number of sub-steps per sample interval.
    Sdirk2 {
        /// Sub-steps per sample interval.
        substeps: usize,
    },
    /// One RK4 step over `samples` sample intervals (an even number: the midpoint stage falls on
    /// a sample), the states at the samples in between by cubic Hermite interpolation with the
    /// exact derivatives at both ends: for records sampled far faster than the model moves
    /// (a 10 kHz record of a 2 Hz test).
    Rk4Span {
        /// Sample intervals per step (even, ≥ 2).
        samples: usize,
    },
}

impl Scheme {
    /// The same scheme with twice the sub-steps (for convergence checks); `Auto` resolves first.
    pub fn refined(self) -> Self {
        match self {
            Self::Auto => Self::AutoRefined { doublings: 1 },
            Self::AutoRefined { doublings } => Self::AutoRefined { doublings: doublings + 1 },
            Self::Rk4Span { samples } => halve_span(samples),
            Self::Rk4 { substeps } => Self::Rk4 { substeps: 2 * substeps },
            Self::Sdirk2 { substeps } => Self::Sdirk2 { substeps: 2 * substeps },
        }
    }
    /// Sub-steps per sample interval (0 for `Auto`).
    pub fn substeps(self) -> usize {
        match self {
            Self::Auto | Self::AutoRefined { .. } | Self::Rk4Span { .. } => 0,
            Self::Rk4 { substeps } | Self::Sdirk2 { substeps } => substeps,
        }
    }
    /// Short description.
    pub fn describe(self) -> String {
        match self {
            Self::Auto => "auto".into(),
            Self::AutoRefined { doublings } => format!("auto, sub-steps doubled {doublings} time(s)"),
            Self::Rk4 { substeps } => format!("RK4, {substeps} sub-step(s) per sample"),
            Self::Sdirk2 { substeps } => format!("SDIRK2 (L-stable), {substeps} sub-step(s) per sample"),
            Self::Rk4Span { samples } => format!("RK4, one step per {samples} samples (Hermite in between)"),
        }
    }
}

/// The inputs of a simulation, all sampled at `dt`.
#[derive(Debug, Clone, Copy)]
pub struct SimInput<'a> {
    /// Sample interval [s].
    pub dt: f64,
    /// Displacement [m].
    pub x: &'a [f64],
    /// Velocity [m/s].
    pub v: &'a [f64],
    /// Acceleration [m/s²].
    pub a: &'a [f64],
    /// Command per sample (filtered), or one value for the whole record.
    pub u: &'a [f64],
}

impl SimInput<'_> {
    fn u_at(&self, i: usize) -> f64 {
        if self.u.len() == 1 { self.u[0] } else { self.u[i.min(self.u.len() - 1)] }
    }
    fn constant_u(&self) -> bool {
        self.u.len() == 1 || self.u.windows(2).all(|w| w[0] == w[1])
    }
}

/// Model parameters at a command: the layout, the fit vector and the physical ranges used to
/// clamp command-dependent nonlinear parameters.
#[derive(Debug, Clone, Copy)]
pub struct ParamMap<'a> {
    /// The layout.
    pub layout: &'a Layout,
    /// The fit vector.
    pub theta: &'a [f64],
    /// Clamp ranges per model parameter (`±inf` for none).
    pub ranges: &'a [(f64, f64)],
}

impl ParamMap<'_> {
    /// Parameters at command `u`.
    pub fn at(&self, u: f64, out: &mut [f64]) {
        self.layout.params_at(self.theta, u, Some(self.ranges), out);
    }
}

/// What a simulation did.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct SimStats {
    /// The scheme actually used.
    pub scheme: Scheme,
    /// True when the states stopped being finite (the output is then `NaN` from there on).
    pub diverged: bool,
}

/// Half the span of an [`Scheme::Rk4Span`] (a span of 2 halves to one step per sample).
fn halve_span(samples: usize) -> Scheme {
    let half = samples / 2;
    if half >= 2 && half.is_multiple_of(2) {
        Scheme::Rk4Span { samples: half }
    } else if half >= 4 {
        Scheme::Rk4Span { samples: half - half % 2 }
    } else {
        Scheme::Rk4 { substeps: 1 }
    }
}

/// Longest span [`Scheme::Auto`] uses for an oversampled record.
pub const AUTO_MAX_SPAN: usize = 16;

/// The scheme [`Scheme::Auto`] resolves to for these parameters and inputs.
pub fn resolve(model: &dyn Dynamics, pm: &ParamMap<'_>, inp: &SimInput<'_>, scheme: Scheme) -> Scheme {
    if let Scheme::AutoRefined { doublings } = scheme {
        let mut s = resolve(model, pm, inp, Scheme::Auto);
        for _ in 0..doublings {
            s = match s {
                Scheme::Rk4 { substeps } => Scheme::Rk4 { substeps: 2 * substeps },
                Scheme::Sdirk2 { substeps } => Scheme::Sdirk2 { substeps: 2 * substeps },
                Scheme::Rk4Span { samples } => halve_span(samples),
                other => other,
            };
        }
        return s;
    }
    if scheme != Scheme::Auto {
        return scheme;
    }
    if model.n_states() == 0 {
        return Scheme::Rk4 { substeps: 1 };
    }
    let v_max = inp.v.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    let (u_lo, u_hi) = inp.u.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), u| (a.min(*u), b.max(*u)));
    let mut p = vec![0.0; pm.layout.n_params];
    let mut rate: f64 = 0.0;
    for u in [u_lo, u_hi] {
        pm.at(u, &mut p);
        rate = rate.max(model.rate_bound(&p, v_max));
    }
    let need_exact = rate * inp.dt / 0.5;
    let need = need_exact.ceil();
    // an oversampled record: one step may span several samples (λ h ≤ 0.5 still holds)
    let span = if need_exact > 0.0 { (1.0 / need_exact).floor() as usize } else { AUTO_MAX_SPAN };
    let span = span.min(AUTO_MAX_SPAN);
    let span = span - span % 2;
    if span >= 2 && inp.constant_u() && inp.x.len() > 2 * span {
        Scheme::Rk4Span { samples: span }
    } else if !need.is_finite() || need <= 1.0 {
        Scheme::Rk4 { substeps: 1 }
    } else if need as usize <= AUTO_MAX_RK4_SUBSTEPS {
        Scheme::Rk4 { substeps: need as usize }
    } else {
        Scheme::Sdirk2 { substeps: ((rate * inp.dt / 25.0).ceil() as usize).clamp(1, 256) }
    }
}

/// Integrates the model over the record, calling `at_sample(i, params, states)` at every sample
/// `i` (states at that sample, parameters at its command). Returns what was done.
pub fn simulate<F: FnMut(usize, &[f64], &[f64])>(
    model: &dyn Dynamics,
    pm: &ParamMap<'_>,
    inp: &SimInput<'_>,
    scheme: Scheme,
    mut at_sample: F,
) -> SimStats {
    let n = inp.x.len();
    let ns = model.n_states();
    let scheme = resolve(model, pm, inp, scheme);
    let mut p = vec![0.0; pm.layout.n_params];
    pm.at(inp.u_at(0), &mut p);
    let const_u = inp.constant_u();
    let mut st = [0.0; MAX_STATES];
    model.init(&p, inp.x.first().copied().unwrap_or(0.0), &mut st[..ns]);
    let mut diverged = false;
    let mut ws = Work::new(pm.layout.n_params);
    if let Scheme::Rk4Span { samples } = scheme
        && ns > 0
        && const_u
        && samples >= 2
    {
        return simulate_span(model, inp, &p, &mut st, ns, samples, scheme, at_sample);
    }
    for i in 0..n {
        if !const_u {
            pm.at(inp.u_at(i), &mut p);
        }
        at_sample(i, &p, &st[..ns]);
        if i + 1 == n || ns == 0 {
            continue;
        }
        if diverged {
            continue;
        }
        let m = scheme.substeps().max(1);
        let h = inp.dt / m as f64;
        let seg = Segment {
            x0: inp.x[i],
            x1: inp.x[i + 1],
            v0: inp.v[i],
            v1: inp.v[i + 1],
            u0: inp.u_at(i),
            u1: inp.u_at(i + 1),
            const_u,
        };
        for k in 0..m {
            let f0 = k as f64 / m as f64;
            let f1 = (k + 1) as f64 / m as f64;
            match scheme {
                Scheme::Sdirk2 { .. } => sdirk2_step(model, pm, &seg, f0, f1, h, &mut st[..ns], &p, &mut ws),
                _ => rk4_step(model, pm, &seg, f0, f1, h, &mut st[..ns], &p, &mut ws),
            }
        }
        if st[..ns].iter().any(|s| !s.is_finite()) {
            diverged = true;
            st[..ns].iter_mut().for_each(|s| *s = f64::NAN);
        }
    }
    SimStats { scheme, diverged }
}

/// [`Scheme::Rk4Span`]: RK4 steps over `m` samples at a constant command; the states at the
/// samples inside a step by cubic Hermite interpolation with the derivatives at both ends (the
/// end derivative is the next step's first stage). The last partial step, if any, uses
/// one-sample RK4 steps.
#[allow(clippy::too_many_arguments)]
fn simulate_span<F: FnMut(usize, &[f64], &[f64])>(
    model: &dyn Dynamics,
    inp: &SimInput<'_>,
    p: &[f64],
    st: &mut [f64; MAX_STATES],
    ns: usize,
    m: usize,
    scheme: Scheme,
    mut at_sample: F,
) -> SimStats {
    let n = inp.x.len();
    let dt = inp.dt;
    let mut diverged = false;
    let mut d0 = [0.0; MAX_STATES];
    model.rhs(p, &st[..ns], inp.x[0], inp.v[0], &mut d0[..ns]);
    let mut i = 0;
    let mut k2 = [0.0; MAX_STATES];
    let mut k3 = [0.0; MAX_STATES];
    let mut k4 = [0.0; MAX_STATES];
    let mut tmp = [0.0; MAX_STATES];
    let mut s1 = [0.0; MAX_STATES];
    let mut d1 = [0.0; MAX_STATES];
    let mut si = [0.0; MAX_STATES];
    while i < n {
        at_sample(i, p, &st[..ns]);
        if i + 1 == n {
            break;
        }
        let span = if i + m < n { m } else { 1 };
        let h = span as f64 * dt;
        let (xm, vm) = if span == 1 {
            (0.5 * (inp.x[i] + inp.x[i + 1]), 0.5 * (inp.v[i] + inp.v[i + 1]))
        } else {
            (inp.x[i + span / 2], inp.v[i + span / 2])
        };
        let (x1, v1) = (inp.x[i + span], inp.v[i + span]);
        for j in 0..ns {
            tmp[j] = st[j] + 0.5 * h * d0[j];
        }
        model.rhs(p, &tmp[..ns], xm, vm, &mut k2[..ns]);
        for j in 0..ns {
            tmp[j] = st[j] + 0.5 * h * k2[j];
        }
        model.rhs(p, &tmp[..ns], xm, vm, &mut k3[..ns]);
        for j in 0..ns {
            tmp[j] = st[j] + h * k3[j];
        }
        model.rhs(p, &tmp[..ns], x1, v1, &mut k4[..ns]);
        for j in 0..ns {
            s1[j] = st[j] + h / 6.0 * (d0[j] + 2.0 * k2[j] + 2.0 * k3[j] + k4[j]);
        }
        if s1[..ns].iter().any(|s| !s.is_finite()) {
            diverged = true;
            for q in i + 1..n {
                let nan = [f64::NAN; MAX_STATES];
                at_sample(q, p, &nan[..ns]);
            }
            break;
        }
        model.rhs(p, &s1[..ns], x1, v1, &mut d1[..ns]);
        for q in 1..span {
            let th = q as f64 / span as f64;
            let (h00, h10, h01, h11) = (
                2.0 * th.powi(3) - 3.0 * th * th + 1.0,
                th.powi(3) - 2.0 * th * th + th,
                -2.0 * th.powi(3) + 3.0 * th * th,
                th.powi(3) - th * th,
            );
            for j in 0..ns {
                si[j] = h00 * st[j] + h10 * h * d0[j] + h01 * s1[j] + h11 * h * d1[j];
            }
            at_sample(i + q, p, &si[..ns]);
        }
        st[..ns].copy_from_slice(&s1[..ns]);
        d0[..ns].copy_from_slice(&d1[..ns]);
        i += span;
    }
    SimStats { scheme, diverged }
}

/// Inputs over one sample interval.
struct Segment {
    x0: f64,
    x1: f64,
    v0: f64,
    v1: f64,
    u0: f64,
    u1: f64,
    const_u: bool,
}

impl Segment {
    fn at(&self, f: f64) -> (f64, f64, f64) {
        (self.x0 + (self.x1 - self.x0) * f, self.v0 + (self.v1 - self.v0) * f, self.u0 + (self.u1 - self.u0) * f)
    }
}

/// Scratch space (no allocation per step), with the parameters at the last command it was
/// asked for: the stages of a step and a step's Newton iterations evaluate the model at the
/// same command many times, and the parameters at a command are a function of it alone within
/// one simulation, so they are computed once per distinct command value (bit for bit the same).
struct Work {
    p: Vec<f64>,
    u_bits: Option<u64>,
}

impl Work {
    fn new(n: usize) -> Self {
        Self { p: vec![0.0; n], u_bits: None }
    }
    /// The parameters at command `u`.
    fn params_at(&mut self, pm: &ParamMap<'_>, u: f64) -> &[f64] {
        if self.u_bits != Some(u.to_bits()) {
            pm.at(u, &mut self.p);
            self.u_bits = Some(u.to_bits());
        }
        &self.p
    }
}

#[allow(clippy::too_many_arguments)]
fn eval(
    model: &dyn Dynamics,
    pm: &ParamMap<'_>,
    seg: &Segment,
    f: f64,
    st: &[f64],
    p_const: &[f64],
    ws: &mut Work,
    out: &mut [f64],
) {
    let (x, v, u) = seg.at(f);
    if seg.const_u {
        model.rhs(p_const, st, x, v, out);
    } else {
        model.rhs(ws.params_at(pm, u), st, x, v, out);
    }
}

#[allow(clippy::too_many_arguments)]
fn rk4_step(
    model: &dyn Dynamics,
    pm: &ParamMap<'_>,
    seg: &Segment,
    f0: f64,
    f1: f64,
    h: f64,
    st: &mut [f64],
    p: &[f64],
    ws: &mut Work,
) {
    let ns = st.len();
    let fm = 0.5 * (f0 + f1);
    let mut k1 = [0.0; MAX_STATES];
    let mut k2 = [0.0; MAX_STATES];
    let mut k3 = [0.0; MAX_STATES];
    let mut k4 = [0.0; MAX_STATES];
    let mut tmp = [0.0; MAX_STATES];
    eval(model, pm, seg, f0, st, p, ws, &mut k1[..ns]);
    for j in 0..ns {
        tmp[j] = st[j] + 0.5 * h * k1[j];
    }
    eval(model, pm, seg, fm, &tmp[..ns], p, ws, &mut k2[..ns]);
    for j in 0..ns {
        tmp[j] = st[j] + 0.5 * h * k2[j];
    }
    eval(model, pm, seg, fm, &tmp[..ns], p, ws, &mut k3[..ns]);
    for j in 0..ns {
        tmp[j] = st[j] + h * k3[j];
    }
    eval(model, pm, seg, f1, &tmp[..ns], p, ws, &mut k4[..ns]);
    for j in 0..ns {
        st[j] += h / 6.0 * (k1[j] + 2.0 * k2[j] + 2.0 * k3[j] + k4[j]);
    }
}

/// `γ` of Alexander's two-stage L-stable SDIRK.
const GAMMA: f64 = 1.0 - std::f64::consts::FRAC_1_SQRT_2;

/// Solves `K = f(f_at, base + c h K)` for the stage slope `K` by simplified Newton (Jacobian
/// of `f` by forward differences once, at the explicit predictor).
#[allow(clippy::too_many_arguments)]
fn stage(
    model: &dyn Dynamics,
    pm: &ParamMap<'_>,
    seg: &Segment,
    f_at: f64,
    base: &[f64],
    ch: f64,
    p: &[f64],
    ws: &mut Work,
    k: &mut [f64],
) {
    let ns = base.len();
    let mut y = [0.0; MAX_STATES];
    let mut fy = [0.0; MAX_STATES];
    let mut fyp = [0.0; MAX_STATES];
    // predictor: the explicit slope at the base point
    eval(model, pm, seg, f_at, base, p, ws, k);
    for j in 0..ns {
        y[j] = base[j] + ch * k[j];
    }
    eval(model, pm, seg, f_at, &y[..ns], p, ws, &mut fy[..ns]);
    // iteration matrix I - ch J_f at the predictor
    let mut jm = [[0.0; MAX_STATES]; MAX_STATES];
    for c in 0..ns {
        let e = 1e-7 * y[c].abs().max(1e-6);
        let keep = y[c];
        y[c] = keep + e;
        eval(model, pm, seg, f_at, &y[..ns], p, ws, &mut fyp[..ns]);
        y[c] = keep;
        for r in 0..ns {
            jm[r][c] = -ch * (fyp[r] - fy[r]) / e;
        }
        jm[c][c] += 1.0;
    }
    for it in 0..10 {
        if it > 0 {
            for j in 0..ns {
                y[j] = base[j] + ch * k[j];
            }
            eval(model, pm, seg, f_at, &y[..ns], p, ws, &mut fy[..ns]);
        }
        let mut g = [0.0; MAX_STATES];
        for j in 0..ns {
            g[j] = k[j] - fy[j];
        }
        let d = solve_small(&jm, &g, ns);
        let mut change: f64 = 0.0;
        let mut size: f64 = 0.0;
        for j in 0..ns {
            k[j] -= d[j];
            change = change.max(d[j].abs());
            size = size.max(k[j].abs());
        }
        if !change.is_finite() || change <= 1e-10 * size + 1e-300 {
            break;
        }
    }
}

#[allow(clippy::too_many_arguments)]
fn sdirk2_step(
    model: &dyn Dynamics,
    pm: &ParamMap<'_>,
    seg: &Segment,
    f0: f64,
    f1: f64,
    h: f64,
    st: &mut [f64],
    p: &[f64],
    ws: &mut Work,
) {
    let ns = st.len();
    let mut k1 = [0.0; MAX_STATES];
    let mut k2 = [0.0; MAX_STATES];
    let mut base = [0.0; MAX_STATES];
    stage(model, pm, seg, f0 + GAMMA * (f1 - f0), st, GAMMA * h, p, ws, &mut k1[..ns]);
    for j in 0..ns {
        base[j] = st[j] + (1.0 - GAMMA) * h * k1[j];
    }
    stage(model, pm, seg, f1, &base[..ns], GAMMA * h, p, ws, &mut k2[..ns]);
    for j in 0..ns {
        st[j] += (1.0 - GAMMA) * h * k1[j] + GAMMA * h * k2[j];
    }
}

/// Solves a small dense system by Gaussian elimination with partial pivoting.
fn solve_small(a: &[[f64; MAX_STATES]; MAX_STATES], b: &[f64; MAX_STATES], n: usize) -> [f64; MAX_STATES] {
    let mut m = *a;
    let mut x = *b;
    for c in 0..n {
        let piv = (c..n).max_by(|&i, &j| m[i][c].abs().total_cmp(&m[j][c].abs())).unwrap_or(c);
        m.swap(c, piv);
        x.swap(c, piv);
        let d = m[c][c];
        if d == 0.0 {
            continue;
        }
        for r in c + 1..n {
            let f = m[r][c] / d;
            for k in c..n {
                m[r][k] -= f * m[c][k];
            }
            x[r] -= f * x[c];
        }
    }
    for c in (0..n).rev() {
        let mut s = x[c];
        for k in c + 1..n {
            s -= m[c][k] * x[k];
        }
        x[c] = if m[c][c] != 0.0 { s / m[c][c] } else { 0.0 };
    }
    x
}

/// The model force at every sample.
pub fn forces(model: &dyn Dynamics, pm: &ParamMap<'_>, inp: &SimInput<'_>, scheme: Scheme) -> (Vec<f64>, SimStats) {
    let mut out = vec![f64::NAN; inp.x.len()];
    let m_e = pm.layout.rig_mass(pm.theta);
    let stats = simulate(model, pm, inp, scheme, |i, p, st| {
        out[i] = model.force(p, st, inp.x[i], inp.v[i], inp.a[i]) + m_e * inp.a[i];
    });
    // after a divergence the states are NaN, so are the forces from there on
    (out, stats)
}

/// Result of [`step_convergence`].
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct StepCheck {
    /// The scheme of the reported result.
    pub scheme: Scheme,
    /// The refined scheme it was compared with.
    pub refined: Scheme,
    /// RMS difference between the two outputs divided by `max |F|` of the refined output.
    #[serde(deserialize_with = "crate::serde_nan::f64")]
    pub change_nrmse: f64,
}

/// Runs the model with `scheme` and with twice the sub-steps and reports the normalised change:
/// a result is converged in the step when the change is far below the fit's NRMSE.
pub fn step_convergence(model: &dyn Dynamics, pm: &ParamMap<'_>, inp: &SimInput<'_>, scheme: Scheme) -> StepCheck {
    let s = resolve(model, pm, inp, scheme);
    let r = match s {
        Scheme::Rk4 { substeps } => Scheme::Rk4 { substeps: 2 * substeps },
        Scheme::Sdirk2 { substeps } => Scheme::Sdirk2 { substeps: 2 * substeps },
        Scheme::Rk4Span { samples } => halve_span(samples),
        other => other,
    };
    let (a, _) = forces(model, pm, inp, s);
    let (b, _) = forces(model, pm, inp, r);
    let fmax = b.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    let rms = (a.iter().zip(&b).map(|(p, q)| (p - q).powi(2)).sum::<f64>() / a.len().max(1) as f64).sqrt();
    StepCheck { scheme: s, refined: r, change_nrmse: if fmax > 0.0 { rms / fmax } else { rms } }
}
