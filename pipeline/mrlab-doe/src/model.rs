//! Model terms and formulas.

use nalgebra::DMatrix;
use serde::{Deserialize, Serialize};

use crate::{DoeError, Result};

/// A transform applied to a variable inside a term (`log(x)`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum VarTransform {
    /// As is.
    Identity,
    /// Natural logarithm.
    Ln,
    /// Base-10 logarithm.
    Log10,
    /// Square root.
    Sqrt,
    /// Exponential.
    Exp,
    /// 1/x.
    Inverse,
    /// sgn(x) (0 at 0): Coulomb friction in a damper regression.
    Sign,
    /// tanh(x).
    Tanh,
    /// |x|.
    Abs,
}

impl VarTransform {
    fn apply(self, x: f64) -> f64 {
        match self {
            Self::Identity => x,
            Self::Ln => x.ln(),
            Self::Log10 => x.log10(),
            Self::Sqrt => x.sqrt(),
            Self::Exp => x.exp(),
            Self::Inverse => 1.0 / x,
            Self::Sign => {
                if x > 0.0 {
                    1.0
                } else if x < 0.0 {
                    -1.0
                } else {
                    0.0
                }
            }
            Self::Tanh => x.tanh(),
            Self::Abs => x.abs(),
        }
    }
    fn wrap(self, name: &str) -> String {
        match self {
            Self::Identity => name.to_owned(),
            Self::Ln => format!("ln({name})"),
            Self::Log10 => format!("log10({name})"),
            Self::Sqrt => format!("sqrt({name})"),
            Self::Exp => format!("exp({name})"),
            Self::Inverse => format!("inv({name})"),
            Self::Sign => format!("sign({name})"),
            Self::Tanh => format!("tanh({name})"),
            Self::Abs => format!("abs({name})"),
        }
    }
}

/// One model term.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub enum Term {
    /// The intercept.
    Intercept,
    /// Product of (variable, transform, power) factors.
    Monomial(Vec<(usize, VarTransform, u32)>),
    /// Block effect (treatment coded: one column per block after the first).
    Block,
}

impl Term {
    /// Linear term of variable `i`.
    pub fn var(i: usize) -> Self {
        Self::Monomial(vec![(i, VarTransform::Identity, 1)])
    }
    /// Product of two variables.
    pub fn product(i: usize, j: usize) -> Self {
        Self::Monomial(vec![(i, VarTransform::Identity, 1), (j, VarTransform::Identity, 1)])
    }
    /// Square of variable `i`.
    pub fn square(i: usize) -> Self {
        Self::Monomial(vec![(i, VarTransform::Identity, 2)])
    }

    /// Name using variable names: `A`, `AB`, `A^2` when names are single letters, else
    /// `x`, `x:y`, `x^2`.
    pub fn name(&self, names: &[String]) -> String {
        match self {
            Self::Intercept => "Intercept".into(),
            Self::Block => "Block".into(),
            Self::Monomial(f) => {
                let short = names.iter().all(|n| n.chars().count() == 1);
                let parts: Vec<String> = f
                    .iter()
                    .map(|(i, t, p)| {
                        let base = t.wrap(names.get(*i).map_or("?", String::as_str));
                        match (*p, short && *t == VarTransform::Identity) {
                            (1, _) => base,
                            (2, true) => format!("{base}²"),
                            (3, true) => format!("{base}³"),
                            (p, _) => format!("{base}^{p}"),
                        }
                    })
                    .collect();
                parts.join(if short { "" } else { ":" })
            }
        }
    }

    /// Order of the term (sum of powers); 0 for intercept and blocks.
    pub fn order(&self) -> u32 {
        match self {
            Self::Monomial(f) => f.iter().map(|x| x.2).sum(),
            _ => 0,
        }
    }

    fn value(&self, row: &[f64]) -> f64 {
        match self {
            Self::Intercept => 1.0,
            Self::Block => 0.0,
            Self::Monomial(f) => f.iter().map(|(i, t, p)| t.apply(row[*i]).powi(*p as i32)).product(),
        }
    }
}

/// The usual polynomial models of response-surface work.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum ModelSpec {
    /// Intercept and main effects.
    Linear,
    /// Linear plus all two-factor interactions.
    TwoFactorInteraction,
    /// Two-factor interactions plus pure quadratics (full second order).
    Quadratic,
}

impl mrlab_core::Choice for ModelSpec {
    const ALL: &'static [Self] = &[Self::Linear, Self::TwoFactorInteraction, Self::Quadratic];
    fn name(self) -> &'static str {
        match self {
            Self::Linear => "linear",
            Self::TwoFactorInteraction => "2fi",
            Self::Quadratic => "quadratic",
        }
    }
    fn about(self) -> &'static str {
        match self {
            Self::Linear => "intercept and main effects",
            Self::TwoFactorInteraction => "linear plus every two-factor interaction",
            Self::Quadratic => "two-factor interactions plus pure quadratics",
        }
    }
}

mrlab_core::choice_display_from_str!(ModelSpec);

impl ModelSpec {
    /// Terms for `k` factors, in Design-Expert order: intercept, A, B, ..., AB, AC, ..., A², B², ...
    pub fn terms(self, k: usize) -> Vec<Term> {
        let mut t = vec![Term::Intercept];
        t.extend((0..k).map(Term::var));
        if matches!(self, Self::TwoFactorInteraction | Self::Quadratic) {
            for i in 0..k {
                for j in i + 1..k {
                    t.push(Term::product(i, j));
                }
            }
        }
        if self == Self::Quadratic {
            t.extend((0..k).map(Term::square));
        }
        t
    }
}

/// A full second-order polynomial of three variables with coefficients in the order of
/// [`ModelSpec::Quadratic`]`.terms(3)` (intercept, x0, x1, x2, x0x1, x0x2, x1x2, x0², x1², x2²:
/// the order of thesis Table 4.6), evaluated at `x`.
pub fn quadratic_3(c: &[f64], x: &[f64]) -> f64 {
    let (a, b, d) = (x[0], x[1], x[2]);
    c[0] + c[1] * a
        + c[2] * b
        + c[3] * d
        + c[4] * a * b
        + c[5] * a * d
        + c[6] * b * d
        + c[7] * a * a
        + c[8] * b * b
        + c[9] * d * d
}

/// Model matrix for `terms` on rows of variable values, with the column range of each term.
///
/// # Errors
/// A non-finite entry (e.g. `log` of a non-positive value) names the term and row.
pub fn model_matrix(
    terms: &[Term],
    rows: &[Vec<f64>],
    blocks: Option<&[usize]>,
    names: &[String],
) -> Result<(DMatrix<f64>, Vec<std::ops::Range<usize>>)> {
    let n = rows.len();
    let mut block_levels: Vec<usize> = blocks.map(|b| b.to_vec()).unwrap_or_default();
    block_levels.sort_unstable();
    block_levels.dedup();
    let mut ranges = Vec::with_capacity(terms.len());
    let mut cols = 0;
    for t in terms {
        let w = match t {
            Term::Block => block_levels.len().saturating_sub(1),
            _ => 1,
        };
        ranges.push(cols..cols + w);
        cols += w;
    }
    let mut x = DMatrix::zeros(n, cols);
    for (ti, t) in terms.iter().enumerate() {
        let r = ranges[ti].clone();
        match t {
            Term::Block => {
                let b = blocks
                    .ok_or_else(|| DoeError::Model("the model has a Block term but the runs have no blocks".into()))?;
                for i in 0..n {
                    if let Some(pos) = block_levels.iter().position(|l| *l == b[i])
                        && pos > 0
                    {
                        x[(i, r.start + pos - 1)] = 1.0;
                    }
                }
            }
            _ => {
                for i in 0..n {
                    let v = t.value(&rows[i]);
                    if !v.is_finite() {
                        return Err(DoeError::Data(format!(
                            "term '{}' is not finite at row {} (log or sqrt of a non-positive value?)",
                            t.name(names),
                            i + 1
                        )));
                    }
                    x[(i, r.start)] = v;
                }
            }
        }
    }
    Ok((x, ranges))
}

/// One name per model-matrix column: a term's name, and for the block term (one column per
/// block after the first) `Block[2]`, `Block[3]`, ...
pub fn column_names(terms: &[Term], ranges: &[std::ops::Range<usize>], names: &[String]) -> Vec<String> {
    let mut out = Vec::new();
    for (t, r) in terms.iter().zip(ranges) {
        if *t == Term::Block {
            out.extend((0..r.len()).map(|k| format!("{}[{}]", t.name(names), k + 2)));
        } else {
            out.extend(std::iter::repeat_n(t.name(names), r.len()));
        }
    }
    out
}

/// Parses a term specification such as `x + x^2 + a*b + a:b + log(c) + poly(t,3)` over the
/// given variable names. `1` or `intercept` terms are ignored (the intercept is controlled
/// separately); `a*b` expands to `a + b + a:b`.
///
/// # Errors
/// Unknown variable names or malformed terms.
pub fn parse_terms(spec: &str, names: &[String]) -> Result<Vec<Term>> {
    let find = |n: &str| -> Result<usize> {
        names.iter().position(|x| x == n.trim()).ok_or_else(|| {
            DoeError::Model(format!(
                "unknown variable '{}' in the term specification (columns: {})",
                n.trim(),
                names.join(", ")
            ))
        })
    };
    let parse_factor = |f: &str| -> Result<(usize, VarTransform, u32)> {
        let f = f.trim();
        let (base, pow) = match f.rsplit_once('^') {
            Some((b, p)) if !b.ends_with(')') || f.rfind(')').is_some_and(|c| c < f.rfind('^').unwrap_or(0)) => {
                (b, p.trim().parse::<u32>().map_err(|_| DoeError::Model(format!("bad power in '{f}'")))?)
            }
            _ => (f, 1),
        };
        let base = base.trim();
        for (pre, t) in [
            ("log10(", VarTransform::Log10),
            ("log(", VarTransform::Ln),
            ("ln(", VarTransform::Ln),
            ("sqrt(", VarTransform::Sqrt),
            ("exp(", VarTransform::Exp),
            ("inv(", VarTransform::Inverse),
            ("sign(", VarTransform::Sign),
            ("sgn(", VarTransform::Sign),
            ("tanh(", VarTransform::Tanh),
            ("abs(", VarTransform::Abs),
        ] {
            if let Some(inner) = base.strip_prefix(pre).and_then(|s| s.strip_suffix(')')) {
                return Ok((find(inner)?, t, pow));
            }
        }
        Ok((find(base)?, VarTransform::Identity, pow))
    };
    let mut out: Vec<Term> = Vec::new();
    let push = |out: &mut Vec<Term>, t: Term| {
        if !out.contains(&t) {
            out.push(t);
        }
    };
    // split on '+' outside parentheses
    let mut parts = Vec::new();
    let mut depth = 0;
    let mut cur = String::new();
    for c in spec.chars() {
        match c {
            '(' => depth += 1,
            ')' => depth -= 1,
            _ => {}
        }
        if c == '+' && depth == 0 {
            parts.push(std::mem::take(&mut cur));
        } else {
            cur.push(c);
        }
    }
    parts.push(cur);
    for p in parts {
        let p = p.trim();
        if p.is_empty() {
            return Err(DoeError::Model(format!("empty term in '{spec}'")));
        }
        if p == "1" || p.eq_ignore_ascii_case("intercept") {
            continue;
        }
        if let Some(inner) = p.strip_prefix("poly(").and_then(|s| s.strip_suffix(')')) {
            let (v, d) =
                inner.split_once(',').ok_or_else(|| DoeError::Model(format!("'{p}': expected poly(VAR, DEGREE)")))?;
            let i = find(v)?;
            let d: u32 = d.trim().parse().map_err(|_| DoeError::Model(format!("'{p}': bad degree")))?;
            for k in 1..=d {
                push(&mut out, Term::Monomial(vec![(i, VarTransform::Identity, k)]));
            }
            continue;
        }
        if p.contains('*') {
            let fs: Vec<(usize, VarTransform, u32)> = p.split('*').map(&parse_factor).collect::<Result<_>>()?;
            for f in &fs {
                push(&mut out, Term::Monomial(vec![*f]));
            }
            push(&mut out, Term::Monomial(fs));
            continue;
        }
        let fs: Vec<(usize, VarTransform, u32)> = p.split(':').map(&parse_factor).collect::<Result<_>>()?;
        push(&mut out, Term::Monomial(fs));
    }
    if out.is_empty() {
        return Err(DoeError::Model(format!("no terms in '{spec}'")));
    }
    Ok(out)
}
