//! The seven parametric models. Each file-level comment gives the equations as coded; symbols
//! follow the cited papers.

use super::{Dynamics, ModelKind, ParamSpec, Scale};

const INF: f64 = f64::INFINITY;

// a table row constructor: one argument per column of the parameter table below
#[allow(clippy::too_many_arguments)]
const fn p(
    name: &'static str,
    unit: &'static str,
    scale: Scale,
    lo: f64,
    hi: f64,
    log: bool,
    linear: bool,
    dependent: bool,
) -> ParamSpec {
    ParamSpec { name, unit, scale, lo, hi, log, linear, dependent }
}

/// `f0`: force offset (load-cell zero, gas force), linear.
const F0: ParamSpec = p("f0", "N", Scale::Force, -0.3, 0.3, false, true, false);

fn sgn(v: f64) -> f64 {
    if v > 0.0 {
        1.0
    } else if v < 0.0 {
        -1.0
    } else {
        0.0
    }
}

/// Bouc-Wen evolution `ż = A w − β w |z|ⁿ − γ |w| z |z|ⁿ⁻¹` with `β = A(1−r)/2`,
/// `γ = A(1+r)/2`: normalised so that `|z| ≤ 1` (`β + γ = A`; any Bouc-Wen with `β + γ > 0`
/// rescales to this form), `A` the inverse of the yield displacement, `r` the loop shape.
fn bouc_wen_rate(a: f64, r: f64, n: f64, z: f64, w: f64) -> f64 {
    let beta = 0.5 * a * (1.0 - r);
    let gamma = 0.5 * a * (1.0 + r);
    let az = z.abs();
    // |z|^(n-1): the integer exponents that most fits fix are done without pow
    let zn1 = if n == 1.0 {
        1.0
    } else if n == 2.0 {
        az
    } else if az == 0.0 {
        0.0
    } else {
        ((n - 1.0) * az.ln()).exp()
    };
    a * w - beta * w * az * zn1 - gamma * w.abs() * z * zn1
}

/// Bingham plastic (Stanway, Sproston & Stevens 1987): `F = f_c sgn(v) + c0 v + f0`.
#[derive(Debug, Clone, Copy, Default)]
pub struct Bingham;

impl Dynamics for Bingham {
    fn kind(&self) -> ModelKind {
        ModelKind::Bingham
    }
    fn params(&self) -> Vec<ParamSpec> {
        vec![
            p("f_c", "N", Scale::Force, 0.0, 1.5, false, true, true),
            p("c0", "N·s/m", Scale::Damping, 0.0, 5.0, false, true, true),
            F0,
        ]
    }
    fn n_states(&self) -> usize {
        0
    }
    fn force(&self, p: &[f64], _st: &[f64], _x: f64, v: f64, _a: f64) -> f64 {
        p[0] * sgn(v) + p[1] * v + p[2]
    }
    fn basis(&self, _p: &[f64], _st: &[f64], _x: f64, v: f64, _a: f64, phi: &mut [f64]) -> f64 {
        phi[0] = sgn(v);
        phi[1] = v;
        phi[2] = 1.0;
        0.0
    }
}

/// Bouc-Wen (Wen 1976; the "simple Bouc-Wen" of Spencer et al. 1997):
/// `F = c0 v + k0 x + α z + f0`, `ż` the normalised Bouc-Wen evolution driven by `v`.
#[derive(Debug, Clone, Copy, Default)]
pub struct BoucWen;

impl Dynamics for BoucWen {
    fn kind(&self) -> ModelKind {
        ModelKind::BoucWen
    }
    fn params(&self) -> Vec<ParamSpec> {
        vec![
            p("c0", "N·s/m", Scale::Damping, 0.0, 5.0, false, true, true),
            p("k0", "N/m", Scale::Stiffness, -1.0, 1.0, false, true, false),
            p("alpha", "N", Scale::Force, 0.0, 2.0, false, true, true),
            p("A", "1/m", Scale::InvDisplacement, 1.0, 3000.0, true, false, false),
            p("r", "1", Scale::One, -0.999, 0.999, false, false, false),
            p("n", "1", Scale::One, 1.0, 4.0, false, false, false),
            F0,
        ]
    }
    fn n_states(&self) -> usize {
        1
    }
    fn rhs(&self, p: &[f64], st: &[f64], _x: f64, v: f64, out: &mut [f64]) {
        out[0] = bouc_wen_rate(p[3], p[4], p[5], st[0], v);
    }
    fn force(&self, p: &[f64], st: &[f64], x: f64, v: f64, _a: f64) -> f64 {
        p[0] * v + p[1] * x + p[2] * st[0] + p[6]
    }
    fn basis(&self, _p: &[f64], st: &[f64], x: f64, v: f64, _a: f64, phi: &mut [f64]) -> f64 {
        phi[0] = v;
        phi[1] = x;
        phi[2] = st[0];
        phi[3] = 1.0;
        0.0
    }
    fn rate_bound(&self, p: &[f64], v_max: f64) -> f64 {
        p[3] * p[5].max(1.0) * v_max
    }
}

/// Spencer's modified Bouc-Wen (Spencer, Dyke, Sain & Carlson 1997):
/// `F = c1 ẏ + k1 x + f0`, `ẏ = (α z + c0 ẋ + k0 (x − y)) / (c0 + c1)`, `z` the normalised
/// Bouc-Wen evolution driven by `ẋ − ẏ`. (`k1 x0` is folded into `f0`.)
#[derive(Debug, Clone, Copy, Default)]
pub struct Spencer;

impl Spencer {
    fn y_dot(p: &[f64], st: &[f64], x: f64, v: f64) -> f64 {
        (p[0] * st[0] + p[1] * v + p[3] * (x - st[1])) / (p[1] + p[2])
    }
}

impl Dynamics for Spencer {
    fn kind(&self) -> ModelKind {
        ModelKind::Spencer
    }
    fn params(&self) -> Vec<ParamSpec> {
        vec![
            p("alpha", "N", Scale::Force, 0.01, 3.0, true, false, true),
            p("c0", "N·s/m", Scale::Damping, 0.01, 20.0, true, false, true),
            p("c1", "N·s/m", Scale::Damping, 0.1, 1000.0, true, false, true),
            p("k0", "N/m", Scale::Stiffness, 1e-3, 10.0, true, false, false),
            p("k1", "N/m", Scale::Stiffness, -2.0, 2.0, false, true, false),
            p("A", "1/m", Scale::InvDisplacement, 1.0, 3000.0, true, false, false),
            p("r", "1", Scale::One, -0.999, 0.999, false, false, false),
            p("n", "1", Scale::One, 1.0, 4.0, false, false, false),
            F0,
        ]
    }
    fn n_states(&self) -> usize {
        2
    }
    fn init(&self, _p: &[f64], x0: f64, st: &mut [f64]) {
        st[0] = 0.0;
        st[1] = x0;
    }
    fn rhs(&self, p: &[f64], st: &[f64], x: f64, v: f64, out: &mut [f64]) {
        let yd = Self::y_dot(p, st, x, v);
        out[0] = bouc_wen_rate(p[5], p[6], p[7], st[0], v - yd);
        out[1] = yd;
    }
    fn force(&self, p: &[f64], st: &[f64], x: f64, v: f64, _a: f64) -> f64 {
        p[2] * Self::y_dot(p, st, x, v) + p[4] * x + p[8]
    }
    fn basis(&self, p: &[f64], st: &[f64], x: f64, v: f64, _a: f64, phi: &mut [f64]) -> f64 {
        phi[0] = x;
        phi[1] = 1.0;
        p[2] * Self::y_dot(p, st, x, v)
    }
    fn rate_bound(&self, p: &[f64], v_max: f64) -> f64 {
        let c = (p[1] + p[2]).max(1e-300);
        p[5] * p[7].max(1.0) * v_max + (p[0] * p[5] + p[3]) / c
    }
}

/// Viscous Dahl (Dahl 1968; Ikhouane & Dyke 2007): `F = k_x x + c_x v + F_d z + f0`,
/// `ż = σ (v − |v| z)`.
#[derive(Debug, Clone, Copy, Default)]
pub struct Dahl;

impl Dynamics for Dahl {
    fn kind(&self) -> ModelKind {
        ModelKind::Dahl
    }
    fn params(&self) -> Vec<ParamSpec> {
        vec![
            p("k_x", "N/m", Scale::Stiffness, -1.0, 1.0, false, true, false),
            p("c_x", "N·s/m", Scale::Damping, 0.0, 5.0, false, true, true),
            p("F_d", "N", Scale::Force, 0.0, 2.0, false, true, true),
            p("sigma", "1/m", Scale::InvDisplacement, 1.0, 3000.0, true, false, false),
            F0,
        ]
    }
    fn n_states(&self) -> usize {
        1
    }
    fn rhs(&self, p: &[f64], st: &[f64], _x: f64, v: f64, out: &mut [f64]) {
        out[0] = p[3] * (v - v.abs() * st[0]);
    }
    fn force(&self, p: &[f64], st: &[f64], x: f64, v: f64, _a: f64) -> f64 {
        p[0] * x + p[1] * v + p[2] * st[0] + p[4]
    }
    fn basis(&self, _p: &[f64], st: &[f64], x: f64, v: f64, _a: f64, phi: &mut [f64]) -> f64 {
        phi[0] = x;
        phi[1] = v;
        phi[2] = st[0];
        phi[3] = 1.0;
        0.0
    }
    fn rate_bound(&self, p: &[f64], v_max: f64) -> f64 {
        p[3] * v_max
    }
}

/// LuGre (Canudas de Wit, Olsson, Åström & Lischinsky 1995), the form used for MR dampers by
/// Jiménez & Álvarez-Icaza (2005): `F = σ0 z + σ1 ż + σ2 v + f0`, `ż = v − σ0 |v| z / g(v)`,
/// `g(v) = F_c + (F_s − F_c) exp(−(v/v_s)²)`.
#[derive(Debug, Clone, Copy, Default)]
pub struct LuGre;

impl LuGre {
    fn g(p: &[f64], v: f64) -> f64 {
        let (fc, fs, vs) = (p[3], p[4], p[5].max(1e-12));
        (fc + (fs - fc) * (-(v / vs).powi(2)).exp()).max(1e-9)
    }
    fn z_dot(p: &[f64], z: f64, v: f64) -> f64 {
        v - p[0] * v.abs() * z / Self::g(p, v)
    }
}

impl Dynamics for LuGre {
    fn kind(&self) -> ModelKind {
        ModelKind::LuGre
    }
    fn params(&self) -> Vec<ParamSpec> {
        vec![
            p("sigma0", "N/m", Scale::Stiffness, 1.0, 3000.0, true, false, false),
            p("sigma1", "N·s/m", Scale::Damping, -2.0, 2.0, false, true, false),
            p("sigma2", "N·s/m", Scale::Damping, 0.0, 5.0, false, true, true),
            p("F_c", "N", Scale::Force, 0.01, 2.0, true, false, true),
            p("F_s", "N", Scale::Force, 0.01, 2.0, true, false, true),
            p("v_s", "m/s", Scale::Velocity, 0.001, 2.0, true, false, false),
            F0,
        ]
    }
    fn n_states(&self) -> usize {
        1
    }
    fn rhs(&self, p: &[f64], st: &[f64], _x: f64, v: f64, out: &mut [f64]) {
        out[0] = Self::z_dot(p, st[0], v);
    }
    fn force(&self, p: &[f64], st: &[f64], _x: f64, v: f64, _a: f64) -> f64 {
        p[0] * st[0] + p[1] * Self::z_dot(p, st[0], v) + p[2] * v + p[6]
    }
    fn basis(&self, p: &[f64], st: &[f64], _x: f64, v: f64, _a: f64, phi: &mut [f64]) -> f64 {
        phi[0] = Self::z_dot(p, st[0], v);
        phi[1] = v;
        phi[2] = 1.0;
        p[0] * st[0]
    }
    fn rate_bound(&self, p: &[f64], v_max: f64) -> f64 {
        p[0] * v_max / p[3].min(p[4]).max(1e-9)
    }
}

/// Hyperbolic tangent (Kwok, Ha, Nguyen, Li & Samali 2006):
/// `F = c v + k x + α tanh(β v + δ sgn(x)) + f0`.
#[derive(Debug, Clone, Copy, Default)]
pub struct Tanh;

impl Dynamics for Tanh {
    fn kind(&self) -> ModelKind {
        ModelKind::Tanh
    }
    fn params(&self) -> Vec<ParamSpec> {
        vec![
            p("c", "N·s/m", Scale::Damping, 0.0, 5.0, false, true, true),
            p("k", "N/m", Scale::Stiffness, -1.0, 1.0, false, true, false),
            p("alpha", "N", Scale::Force, 0.0, 2.0, false, true, true),
            p("beta", "s/m", Scale::InvVelocity, 0.1, 300.0, true, false, false),
            p("delta", "1", Scale::One, -3.0, 3.0, false, false, false),
            F0,
        ]
    }
    fn n_states(&self) -> usize {
        0
    }
    fn force(&self, p: &[f64], _st: &[f64], x: f64, v: f64, _a: f64) -> f64 {
        p[0] * v + p[1] * x + p[2] * (p[3] * v + p[4] * sgn(x)).tanh() + p[5]
    }
    fn basis(&self, p: &[f64], _st: &[f64], x: f64, v: f64, _a: f64, phi: &mut [f64]) -> f64 {
        phi[0] = v;
        phi[1] = x;
        phi[2] = (p[3] * v + p[4] * sgn(x)).tanh();
        phi[3] = 1.0;
        0.0
    }
}

/// Non-parametric polynomial (Choi, Lee & Park 2001): `F = Σᵢ aᵢ vⁱ`, `i = 0..6`, with one
/// coefficient set for each branch of the loop (acceleration ≥ 0 and < 0); in a global model
/// every coefficient is linear in the current, as in the paper.
#[derive(Debug, Clone, Copy, Default)]
pub struct Polynomial;

/// Polynomial order of [`Polynomial`] (Choi et al. used 6).
pub const POLY_ORDER: usize = 6;

const POLY_NAMES: [&str; 14] =
    ["a0+", "a1+", "a2+", "a3+", "a4+", "a5+", "a6+", "a0-", "a1-", "a2-", "a3-", "a4-", "a5-", "a6-"];
const POLY_UNITS: [&str; 7] = ["N", "N·s/m", "N·s²/m²", "N·s³/m³", "N·s⁴/m⁴", "N·s⁵/m⁵", "N·s⁶/m⁶"];

impl Dynamics for Polynomial {
    fn kind(&self) -> ModelKind {
        ModelKind::Polynomial
    }
    fn params(&self) -> Vec<ParamSpec> {
        (0..2 * (POLY_ORDER + 1))
            .map(|k| p(POLY_NAMES[k], POLY_UNITS[k % (POLY_ORDER + 1)], Scale::One, -INF, INF, false, true, true))
            .collect()
    }
    fn n_states(&self) -> usize {
        0
    }
    fn force(&self, p: &[f64], _st: &[f64], _x: f64, v: f64, a: f64) -> f64 {
        let off = if a >= 0.0 { 0 } else { POLY_ORDER + 1 };
        let mut acc = 0.0;
        let mut vp = 1.0;
        for i in 0..=POLY_ORDER {
            acc += p[off + i] * vp;
            vp *= v;
        }
        acc
    }
    fn basis(&self, _p: &[f64], _st: &[f64], _x: f64, v: f64, a: f64, phi: &mut [f64]) -> f64 {
        let upper = a >= 0.0;
        let mut vp = 1.0;
        for i in 0..=POLY_ORDER {
            phi[i] = if upper { vp } else { 0.0 };
            phi[POLY_ORDER + 1 + i] = if upper { 0.0 } else { vp };
            vp *= v;
        }
        0.0
    }
}
