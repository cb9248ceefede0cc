//! Analytic test problems with known optima.

/// ZDT1 (Zitzler, Deb, Thiele 2000): `n` variables in [0, 1]; the Pareto front is
/// `f2 = 1 - sqrt(f1)` for `f1` in [0, 1], reached when `x[1..] = 0`.
pub fn zdt1(x: &[f64]) -> [f64; 2] {
    let f1 = x[0];
    let g = 1.0 + 9.0 * x[1..].iter().sum::<f64>() / (x.len() - 1) as f64;
    [f1, g * (1.0 - (f1 / g).sqrt())]
}

/// ZDT2: non-convex front `f2 = 1 - f1^2`.
pub fn zdt2(x: &[f64]) -> [f64; 2] {
    let f1 = x[0];
    let g = 1.0 + 9.0 * x[1..].iter().sum::<f64>() / (x.len() - 1) as f64;
    [f1, g * (1.0 - (f1 / g).powi(2))]
}

/// ZDT3: a disconnected front, `f2 = 1 - sqrt(f1) - f1 sin(10 π f1)` on the non-dominated
/// parts of `f1` in [0, 0.852], reached when `x[1..] = 0`.
pub fn zdt3(x: &[f64]) -> [f64; 2] {
    let f1 = x[0];
    let g = 1.0 + 9.0 * x[1..].iter().sum::<f64>() / (x.len() - 1) as f64;
    let r = f1 / g;
    [f1, g * (1.0 - r.sqrt() - r * (10.0 * std::f64::consts::PI * f1).sin())]
}

/// The ZDT benchmark problems with a known two-objective front.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Zdt {
    /// [`zdt1`]: convex front.
    Zdt1,
    /// [`zdt2`]: concave front.
    Zdt2,
    /// [`zdt3`]: disconnected front.
    Zdt3,
}

impl Zdt {
    /// The problem's number (1, 2, 3), as [`zdt_front`] takes it.
    pub fn number(self) -> u8 {
        match self {
            Self::Zdt1 => 1,
            Self::Zdt2 => 2,
            Self::Zdt3 => 3,
        }
    }

    /// The objectives.
    pub fn objectives(self) -> fn(&[f64]) -> [f64; 2] {
        match self {
            Self::Zdt1 => zdt1,
            Self::Zdt2 => zdt2,
            Self::Zdt3 => zdt3,
        }
    }
}

impl mrlab_core::Choice for Zdt {
    const ALL: &'static [Self] = &[Self::Zdt1, Self::Zdt2, Self::Zdt3];
    fn name(self) -> &'static str {
        match self {
            Self::Zdt1 => "zdt1",
            Self::Zdt2 => "zdt2",
            Self::Zdt3 => "zdt3",
        }
    }
    fn about(self) -> &'static str {
        match self {
            Self::Zdt1 => "convex front",
            Self::Zdt2 => "concave front",
            Self::Zdt3 => "disconnected front",
        }
    }
}

mrlab_core::choice_display_from_str!(Zdt);

/// The Pareto front of a ZDT problem (`which` = 1, 2, 3) as `n` points: `f2(f1)` at `x[1..] = 0`
/// on an even grid of `f1`, reduced to its non-dominated points (which removes the dominated
/// arcs of ZDT3).
pub fn zdt_front(which: u8, n: usize) -> Vec<[f64; 2]> {
    let pts: Vec<[f64; 2]> = (0..n)
        .map(|k| {
            let f1 = k as f64 / (n - 1).max(1) as f64;
            match which {
                1 => [f1, 1.0 - f1.sqrt()],
                2 => [f1, 1.0 - f1 * f1],
                _ => [f1, 1.0 - f1.sqrt() - f1 * (10.0 * std::f64::consts::PI * f1).sin()],
            }
        })
        .collect();
    // sorted by f1: a point is non-dominated when its f2 is below every earlier f2
    let mut out = Vec::new();
    let mut best = f64::INFINITY;
    for p in pts {
        if p[1] < best {
            best = p[1];
            out.push(p);
        }
    }
    out
}

/// Rosenbrock function; minimum 0 at (1, ..., 1).
pub fn rosenbrock(x: &[f64]) -> f64 {
    x.windows(2).map(|w| 100.0 * (w[1] - w[0] * w[0]).powi(2) + (1.0 - w[0]).powi(2)).sum()
}

/// Sphere function; minimum 0 at the origin.
pub fn sphere(x: &[f64]) -> f64 {
    x.iter().map(|v| v * v).sum()
}

/// Rastrigin function on [-5.12, 5.12]^n; global minimum 0 at the origin, many local minima.
pub fn rastrigin(x: &[f64]) -> f64 {
    10.0 * x.len() as f64 + x.iter().map(|v| v * v - 10.0 * (2.0 * std::f64::consts::PI * v).cos()).sum::<f64>()
}
