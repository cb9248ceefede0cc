//! MR damper force models for the vehicle simulations.

use serde::{Deserialize, Serialize};

/// The thesis's non-parametric model (eq. 8.2, Table 8.1), made physically consistent.
///
/// Eq. 8.2 gives a force magnitude `F(I) = C1 I³ + C2 I² + C3 I + C4` [N] fitted to CFD force
/// amplitudes; it has no velocity. mrlab makes it a dissipative damper force
/// `F_d = F(I) tanh(v / v_s) + c_v v` (v: relative velocity sprung − unsprung), so it always
/// opposes the relative motion: `tanh(v/v_s)` is the smooth sign (v_s sets the pre-yield
/// slope F/v_s) and `c_v` the viscous part of the off-state fluid. Current is limited to
/// `[0, I_max]` and follows the command with a first-order lag τ.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct PolyDamper {
    /// C1…C4 of eq. 8.2 [N/A³, N/A², N/A, N].
    pub c: [f64; 4],
    /// Smoothing velocity of the sign function [m/s].
    pub v_smooth_m_s: f64,
    /// Viscous coefficient [N·s/m].
    pub viscous_n_s_m: f64,
    /// Maximum coil current [A].
    pub i_max_a: f64,
    /// Coil current time constant [s].
    pub tau_s: f64,
}

impl PolyDamper {
    /// Shear-mode coefficients of Table 8.1 with mrlab's documented defaults: v_s = 0.02 m/s,
    /// c_v = 1000 N·s/m (one third of the passive damper of Table 8.5; the MR damper's
    /// off-state viscous damping is not published), I_max = 0.5 A (the range of the fuzzy
    /// output and of the chapter 7 tests), τ = 10 ms.
    pub fn table_8_1(c: [f64; 4]) -> Self {
        Self { c, v_smooth_m_s: 0.02, viscous_n_s_m: 1000.0, i_max_a: 0.5, tau_s: 0.010 }
    }

    /// Yield-force magnitude F(I) [N] (current clamped to `[0, I_max]`).
    pub fn yield_force(&self, i: f64) -> f64 {
        let i = i.clamp(0.0, self.i_max_a);
        ((self.c[0] * i + self.c[1]) * i + self.c[2]) * i + self.c[3]
    }

    /// Damper force [N] at relative velocity `v` [m/s] and actual current `i` [A]: positive
    /// when `v > 0` (it acts on the sprung mass as −F_d and on the unsprung mass as +F_d).
    pub fn force(&self, v: f64, i: f64) -> f64 {
        self.yield_force(i) * (v / self.v_smooth_m_s).tanh() + self.viscous_n_s_m * v
    }

    /// The current whose yield force is `f` (inverse of the monotone cubic), clamped to
    /// `[0, I_max]`.
    pub fn current_for(&self, f: f64) -> f64 {
        if f <= self.yield_force(0.0) {
            return 0.0;
        }
        if f >= self.yield_force(self.i_max_a) {
            return self.i_max_a;
        }
        let (mut lo, mut hi) = (0.0, self.i_max_a);
        for _ in 0..60 {
            let m = 0.5 * (lo + hi);
            if self.yield_force(m) < f {
                lo = m;
            } else {
                hi = m;
            }
        }
        0.5 * (lo + hi)
    }
}

/// A Bingham-plastic MR damper consistent with eq. 8.1: `F_d = F_y(I) tanh(v / v_s) + c_po v`.
///
/// Eq. 8.1 fits the polynomial `F(I)` to the CFD force *amplitudes* of a sinusoidal stroke, so
/// `F(I)` is the peak force at the stroke's peak velocity `v_ref` and already contains the
/// viscous part. The damper splits it into a current-independent viscous part `c_po v_ref`
/// and the yield force `F_y(I) = F(I) − c_po v_ref` (never negative), so that its force at
/// `v_ref` is `F(I)` again. The split comes from the fluid ([`BinghamDamper::split`]): the
/// yield part of a Bingham gap flow is proportional to the yield stress τ_y(I) (eq. 4.6's
/// second term), so regressing `F(I)` on τ_y(I) over the currents of Table 7.6 leaves the
/// viscous part as the intercept.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct BinghamDamper {
    /// C1…C4 of eq. 8.2 [N/A³, N/A², N/A, N].
    pub c: [f64; 4],
    /// Post-yield (viscous) damping c_po [N·s/m].
    pub c_po_n_s_m: f64,
    /// Peak velocity of the stroke the polynomial was fitted to [m/s].
    pub v_ref_m_s: f64,
    /// Smoothing velocity of the sign function [m/s] (a regularisation, small against v_ref).
    pub v_smooth_m_s: f64,
    /// Maximum coil current [A].
    pub i_max_a: f64,
    /// Coil current time constant [s].
    pub tau_s: f64,
}

/// The regression of [`BinghamDamper::split`]: `F(I_k) ≈ a + b τ_y(I_k)`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct YieldSplit {
    /// Viscous part of the peak force, the intercept `a` [N].
    pub viscous_n: f64,
    /// Force per unit yield stress `b` [N/Pa] (eq. 4.6: `c L A_p / h`, c ≈ 2.07-3.07).
    pub slope_n_pa: f64,
    /// RMS residual of the regression [N].
    pub rms_residual_n: f64,
    /// Number of currents used.
    pub n: usize,
}

impl BinghamDamper {
    /// Peak force `F(I)` of eq. 8.2 (current clamped to `[0, I_max]`).
    pub fn peak_force(&self, i: f64) -> f64 {
        let i = i.clamp(0.0, self.i_max_a);
        ((self.c[0] * i + self.c[1]) * i + self.c[2]) * i + self.c[3]
    }
    /// Yield force `F_y(I)` [N].
    pub fn yield_force(&self, i: f64) -> f64 {
        (self.peak_force(i) - self.c_po_n_s_m * self.v_ref_m_s).max(0.0)
    }
    /// Force at relative velocity `v` and current `i`.
    pub fn force(&self, v: f64, i: f64) -> f64 {
        self.yield_force(i) * (v / self.v_smooth_m_s).tanh() + self.c_po_n_s_m * v
    }
    /// Regresses `F(I)` on the yield stress at the currents of `tau_y` (`(I [A], τ_y [Pa])`,
    /// e.g. Table 7.6). `None` with fewer than two distinct yield stresses.
    pub fn split(c: [f64; 4], tau_y: &[(f64, f64)]) -> Option<YieldSplit> {
        let n = tau_y.len();
        if n < 2 {
            return None;
        }
        let f = |i: f64| ((c[0] * i + c[1]) * i + c[2]) * i + c[3];
        let mx = tau_y.iter().map(|p| p.1).sum::<f64>() / n as f64;
        let my = tau_y.iter().map(|p| f(p.0)).sum::<f64>() / n as f64;
        let sxx: f64 = tau_y.iter().map(|p| (p.1 - mx).powi(2)).sum();
        if !(sxx > 0.0) {
            return None;
        }
        let sxy: f64 = tau_y.iter().map(|p| (p.1 - mx) * (f(p.0) - my)).sum();
        let b = sxy / sxx;
        let a = my - b * mx;
        let rss: f64 = tau_y.iter().map(|p| (f(p.0) - a - b * p.1).powi(2)).sum();
        Some(YieldSplit { viscous_n: a, slope_n_pa: b, rms_residual_n: (rss / n as f64).sqrt(), n })
    }
    /// The damper from the polynomial, the split's viscous part (`c_po = a / v_ref`, never
    /// negative) and the reference stroke velocity.
    pub fn from_split(
        c: [f64; 4],
        split: &YieldSplit,
        v_ref_m_s: f64,
        v_smooth_m_s: f64,
        i_max_a: f64,
        tau_s: f64,
    ) -> Self {
        Self { c, c_po_n_s_m: (split.viscous_n / v_ref_m_s).max(0.0), v_ref_m_s, v_smooth_m_s, i_max_a, tau_s }
    }
}

/// An ideal variable viscous damper, `F_d = c(I) v` with `c(I)` linear between `c_min` (0 A) and
/// `c_max` (`I_max`): the semi-active envelope a controller could reach with any damper.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct ViscousDamper {
    /// Damping at 0 A [N·s/m].
    pub c_min_n_s_m: f64,
    /// Damping at I_max [N·s/m].
    pub c_max_n_s_m: f64,
    /// Maximum command [A].
    pub i_max_a: f64,
    /// Command time constant [s].
    pub tau_s: f64,
}

/// A damper model identified on rig records (chapter 5), with its internal states; forces can
/// be scaled (a damper of the same behaviour, `force_scale` times stronger).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct FittedDamper {
    /// The identified model.
    pub id: mrlab_damper::identify::Identified,
    /// Command range of its training data [A or V].
    pub command_range: (f64, f64),
    /// Force multiplier.
    pub force_scale: f64,
    /// Command time constant [s].
    pub tau_s: f64,
    /// Force at rest at the lowest command (the accumulator's gas force and any offset), taken
    /// off so that the damper carries no static load: displacements are from equilibrium.
    pub static_force_n: f64,
    /// Name for reports.
    pub label: String,
}

/// Most parameters a fitted model may have.
const MAX_PARAMS: usize = 16;

impl FittedDamper {
    /// Wraps an identified model. A model fitted at a single command (`lo == hi`) is a passive
    /// damper: every controller gets that command.
    ///
    /// # Errors
    /// A model with more states or parameters than the vehicle simulators carry, or an empty
    /// command range.
    pub fn new(
        id: mrlab_damper::identify::Identified,
        command_range: (f64, f64),
        force_scale: f64,
        tau_s: f64,
        label: impl Into<String>,
    ) -> crate::Result<Self> {
        let m = id.model.dynamics();
        if m.n_states() > MAX_DAMPER_STATES || id.layout.n_params > MAX_PARAMS {
            return Err(crate::VehicleError::Settings(format!(
                "damper model {} has {} states and {} parameters; at most {MAX_DAMPER_STATES} and {MAX_PARAMS} are \
                    supported",
                id.model.name(),
                m.n_states(),
                id.layout.n_params
            )));
        }
        let (lo, hi) = (command_range.0.min(command_range.1), command_range.0.max(command_range.1));
        if !(lo.is_finite() && hi.is_finite() && force_scale.is_finite() && force_scale > 0.0 && tau_s > 0.0) {
            return Err(crate::VehicleError::Settings(format!(
                "fitted damper: command range [{lo}, {hi}] must be finite, force scale > 0 and τ > 0 (a model fitted \
                    at one command is a passive damper: its range is that command)"
            )));
        }
        let mut d = Self { id, command_range: (lo, hi), force_scale, tau_s, static_force_n: 0.0, label: label.into() };
        let mut st = [0.0; MAX_DAMPER_STATES];
        let ns = m.n_states();
        let p = d.params(lo);
        m.init(&p[..d.id.layout.n_params], 0.0, &mut st[..ns]);
        d.static_force_n = d.force_scale * m.force(&p[..d.id.layout.n_params], &st[..ns], 0.0, 0.0, 0.0);
        Ok(d)
    }

    fn params(&self, u: f64) -> [f64; MAX_PARAMS] {
        let mut p = [0.0; MAX_PARAMS];
        let u = u.clamp(self.command_range.0, self.command_range.1);
        self.id.layout.params_at(&self.id.theta, u, Some(&self.id.ranges), &mut p[..self.id.layout.n_params]);
        p
    }
}

/// The damper in the loop.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "model", rename_all = "kebab-case")]
pub enum DamperModel {
    /// `F(I) tanh(v / v_s) + c_v v`: eq. 8.2 read as a yield force at every velocity plus a
    /// separate viscous term (mrlab's first reading; it counts the viscous force twice).
    TanhViscous(PolyDamper),
    /// The Bingham plastic consistent with eq. 8.1 (peak force over the test stroke = F(I)).
    Bingham(BinghamDamper),
    /// An ideal variable viscous damper.
    Viscous(ViscousDamper),
    /// A model identified on rig records.
    Fitted(Box<FittedDamper>),
    /// Eqs. 8.10-8.12 read literally: the damper force is an input of the state equations in
    /// place of C1, `F_d = sgn(I) F(|I|)` with the signed fuzzy current `I ∈ [−I_max, I_max]`.
    /// It depends on no velocity and can push as well as resist: an active force, documented
    /// as the thesis's formulation, not as an MR damper.
    Literal(LiteralForce),
}

/// The literal reading of eqs. 8.10-8.12 (see [`DamperModel::Literal`]).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct LiteralForce {
    /// C1…C4 of eq. 8.2.
    pub c: [f64; 4],
    /// Largest |current| [A].
    pub i_max_a: f64,
    /// Coil time constant [s].
    pub tau_s: f64,
}

impl From<PolyDamper> for DamperModel {
    fn from(d: PolyDamper) -> Self {
        Self::TanhViscous(d)
    }
}

/// Most internal states a damper model may have.
pub const MAX_DAMPER_STATES: usize = 4;

impl DamperModel {
    /// Short name (`bingham`, `tanh-viscous`, `viscous`, `fitted`).
    pub fn name(&self) -> &'static str {
        match self {
            Self::TanhViscous(_) => "tanh-viscous",
            Self::Bingham(_) => "bingham",
            Self::Viscous(_) => "viscous",
            Self::Fitted(_) => "fitted",
            Self::Literal(_) => "literal-8.10",
        }
    }
    /// The same damper with every force multiplied by `k` (the force-scale study).
    pub fn scaled(&self, k: f64) -> Self {
        match self {
            Self::TanhViscous(d) => {
                Self::TanhViscous(PolyDamper { c: d.c.map(|c| c * k), viscous_n_s_m: d.viscous_n_s_m * k, ..*d })
            }
            Self::Bingham(d) => {
                Self::Bingham(BinghamDamper { c: d.c.map(|c| c * k), c_po_n_s_m: d.c_po_n_s_m * k, ..*d })
            }
            Self::Viscous(d) => {
                Self::Viscous(ViscousDamper { c_min_n_s_m: d.c_min_n_s_m * k, c_max_n_s_m: d.c_max_n_s_m * k, ..*d })
            }
            Self::Fitted(d) => Self::Fitted(Box::new(FittedDamper {
                force_scale: d.force_scale * k,
                static_force_n: d.static_force_n * k,
                ..(**d).clone()
            })),
            Self::Literal(d) => Self::Literal(LiteralForce { c: d.c.map(|c| c * k), ..*d }),
        }
    }
    /// Maximum command [A].
    pub fn i_max(&self) -> f64 {
        match self {
            Self::TanhViscous(d) => d.i_max_a,
            Self::Bingham(d) => d.i_max_a,
            Self::Viscous(d) => d.i_max_a,
            Self::Fitted(d) => d.command_range.1,
            Self::Literal(d) => d.i_max_a,
        }
    }
    /// Lowest command [A] (negative only for the literal reading's signed current).
    pub fn i_min(&self) -> f64 {
        match self {
            Self::Fitted(d) => d.command_range.0,
            Self::Literal(d) => -d.i_max_a,
            _ => 0.0,
        }
    }
    /// The "off" command [A]: what passive-soft and the off state of switching controllers use.
    pub fn i_off(&self) -> f64 {
        match self {
            Self::Fitted(d) => d.command_range.0,
            _ => 0.0,
        }
    }
    /// Command time constant [s].
    pub fn tau_s(&self) -> f64 {
        match self {
            Self::TanhViscous(d) => d.tau_s,
            Self::Bingham(d) => d.tau_s,
            Self::Viscous(d) => d.tau_s,
            Self::Fitted(d) => d.tau_s,
            Self::Literal(d) => d.tau_s,
        }
    }
    /// Number of internal states.
    pub fn n_states(&self) -> usize {
        match self {
            Self::Fitted(d) => d.id.model.dynamics().n_states(),
            _ => 0,
        }
    }
    /// Initial internal states at rest at relative displacement `x_rel`.
    pub fn init(&self, x_rel: f64, st: &mut [f64]) {
        if let Self::Fitted(d) = self {
            let p = d.params(d.command_range.0);
            d.id.model.dynamics().init(&p[..d.id.layout.n_params], x_rel, st);
        }
    }
    /// Damper force [N] at relative displacement `x_rel` (from static equilibrium), velocity
    /// `v_rel` (sprung − unsprung), current `i` and internal states `st`; it acts on the sprung
    /// mass as −F_d and on the unsprung mass as +F_d.
    pub fn force(&self, x_rel: f64, v_rel: f64, i: f64, st: &[f64]) -> f64 {
        match self {
            Self::TanhViscous(d) => d.force(v_rel, i),
            Self::Bingham(d) => d.force(v_rel, i),
            Self::Viscous(d) => {
                (d.c_min_n_s_m + (d.c_max_n_s_m - d.c_min_n_s_m) * (i / d.i_max_a).clamp(0.0, 1.0)) * v_rel
            }
            Self::Fitted(d) => {
                let p = d.params(i);
                d.force_scale * d.id.model.dynamics().force(&p[..d.id.layout.n_params], st, x_rel, v_rel, 0.0)
                    - d.static_force_n
            }
            Self::Literal(d) => {
                let a = i.abs().min(d.i_max_a);
                let f = ((d.c[0] * a + d.c[1]) * a + d.c[2]) * a + d.c[3];
                if i > 0.0 {
                    f
                } else if i < 0.0 {
                    -f
                } else {
                    0.0
                }
            }
        }
    }
    /// Time derivatives of the internal states.
    pub fn rhs(&self, x_rel: f64, v_rel: f64, i: f64, st: &[f64], out: &mut [f64]) {
        if let Self::Fitted(d) = self {
            let p = d.params(i);
            d.id.model.dynamics().rhs(&p[..d.id.layout.n_params], st, x_rel, v_rel, out);
        }
    }
    /// An upper bound of the internal states' rate of change [1/s] at relative velocities up
    /// to `v_max` (0 for algebraic models): chooses the sub-step of the simulators.
    pub fn rate_bound(&self, v_max: f64) -> f64 {
        match self {
            Self::Fitted(d) => {
                let m = d.id.model.dynamics();
                let n = d.id.layout.n_params;
                m.rate_bound(&d.params(d.command_range.0)[..n], v_max)
                    .max(m.rate_bound(&d.params(d.command_range.1)[..n], v_max))
            }
            _ => 0.0,
        }
    }
    /// Sub-steps per control interval `dt` so that `rate · dt / m ≤ 0.5` (RK4 is then well
    /// inside its stability region on the damper states), at most 256.
    pub fn substeps(&self, dt: f64, v_rel: f64) -> usize {
        let r = self.rate_bound(2.0 * v_rel.abs() + 0.05);
        if r > 0.0 && r.is_finite() { ((r * dt / 0.5).ceil() as usize).clamp(1, 256) } else { 1 }
    }
    /// The current in `[i_off, i_max]` whose force magnitude at this state is closest to
    /// `|target|` (bisection; every model's force grows with the current).
    pub fn current_for(&self, target: f64, x_rel: f64, v_rel: f64, st: &[f64]) -> f64 {
        let (lo, hi) = (self.i_off(), self.i_max());
        let g = |i: f64| self.force(x_rel, v_rel, i, st).abs() - target.abs();
        if g(lo) >= 0.0 {
            return lo;
        }
        if g(hi) <= 0.0 {
            return hi;
        }
        let (mut a, mut b) = (lo, hi);
        for _ in 0..60 {
            let m = 0.5 * (a + b);
            if g(m) < 0.0 {
                a = m;
            } else {
                b = m;
            }
        }
        0.5 * (a + b)
    }
}

/// The damper alone on a rig stroke `x = X cos(2π f t)` (eq. 7.7) at constant current `i`:
/// `(x, v, F)` at `per_cycle` samples of the last of `cycles` cycles (internal states
/// integrated with sub-stepped RK4 from rest at `x = X`).
pub fn sinusoid_response(
    d: &DamperModel,
    amplitude_m: f64,
    frequency_hz: f64,
    i: f64,
    cycles: usize,
    per_cycle: usize,
) -> Vec<(f64, f64, f64)> {
    let w = std::f64::consts::TAU * frequency_hz;
    let ns = d.n_states();
    let mut st = [0.0; MAX_DAMPER_STATES];
    d.init(amplitude_m, &mut st[..ns]);
    let dt = 1.0 / (frequency_hz * per_cycle as f64);
    let kin = |t: f64| (amplitude_m * (w * t).cos(), -amplitude_m * w * (w * t).sin());
    let mut out = Vec::with_capacity(per_cycle);
    let cycles = cycles.max(1);
    for k in 0..cycles * per_cycle {
        let t = k as f64 * dt;
        if k >= (cycles - 1) * per_cycle {
            let (x, v) = kin(t);
            out.push((x, v, d.force(x, v, i, &st[..ns])));
        }
        if ns == 0 {
            continue;
        }
        let sub = d.substeps(dt, amplitude_m * w);
        let h = dt / sub as f64;
        for q in 0..sub {
            let t0 = t + q as f64 * h;
            let f = |tt: f64, s: &[f64], o: &mut [f64]| {
                let (x, v) = kin(tt);
                d.rhs(x, v, i, s, o);
            };
            let mut k1 = [0.0; MAX_DAMPER_STATES];
            let mut k2 = [0.0; MAX_DAMPER_STATES];
            let mut k3 = [0.0; MAX_DAMPER_STATES];
            let mut k4 = [0.0; MAX_DAMPER_STATES];
            let mut tmp = [0.0; MAX_DAMPER_STATES];
            f(t0, &st[..ns], &mut k1[..ns]);
            for j in 0..ns {
                tmp[j] = st[j] + 0.5 * h * k1[j];
            }
            f(t0 + 0.5 * h, &tmp[..ns], &mut k2[..ns]);
            for j in 0..ns {
                tmp[j] = st[j] + 0.5 * h * k2[j];
            }
            f(t0 + 0.5 * h, &tmp[..ns], &mut k3[..ns]);
            for j in 0..ns {
                tmp[j] = st[j] + h * k3[j];
            }
            f(t0 + h, &tmp[..ns], &mut k4[..ns]);
            for j in 0..ns {
                st[j] += h / 6.0 * (k1[j] + 2.0 * k2[j] + 2.0 * k3[j] + k4[j]);
            }
        }
    }
    out
}
