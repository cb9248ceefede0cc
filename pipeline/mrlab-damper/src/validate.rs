//! Checks of fitted models read back from files mrlab wrote (saved models, lab caches): a file
//! edited by hand, truncated or written by another program is refused naming the field, never
//! simulated into a panic or a non-finite force.
//!
//! A fitted model is accepted when its layout is one mrlab builds for its model kind (per test,
//! or a linear/quadratic command law with an optional rig-mass slot last), every number is
//! finite, and every model parameter over the training command range stays within a million
//! times the data's own scale for it (the search range scaled to the training data; for the
//! polynomial, the force each term contributes at the largest training velocity). A fit never
//! ends there; an edit to 1e15 or 1e308 does.

use crate::identify::Identified;
use crate::integrate::Scheme;
use crate::model::{DataScales, Layout, ModelKind, POLY_ORDER, ParamSpec};

/// How far beyond the data's scale a parameter may lie: a million times.
pub const SCALE_LIMIT: f64 = 1e6;

/// Most sub-steps per sample (or sample intervals per span) a scheme may ask for.
pub const MAX_SUBSTEPS: usize = 4096;

/// A field that fails its check.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Invalid {
    /// Path of the field in the file (`fitted.layout.n_params`).
    pub field: String,
    /// What was expected and what was found.
    pub message: String,
}

impl std::fmt::Display for Invalid {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "field '{}': {}", self.field, self.message)
    }
}

fn invalid(prefix: &str, field: impl std::fmt::Display, message: impl Into<String>) -> Invalid {
    Invalid { field: format!("{prefix}{field}"), message: message.into() }
}

/// The scale of parameter `k` of `model` on data of scales `s`: the largest magnitude of its
/// search range, or for unbounded polynomial coefficients `max|F| / max|v|^i`.
fn magnitude(model: ModelKind, k: usize, spec: &ParamSpec, s: &DataScales) -> f64 {
    let m = spec.lo.abs().max(spec.hi.abs()) * s.of(spec.scale);
    if m.is_finite() {
        return m;
    }
    if model == ModelKind::Polynomial {
        return s.force_n / s.velocity_m_s.powi((k % (POLY_ORDER + 1)) as i32);
    }
    f64::INFINITY
}

/// The layouts mrlab writes: per test, or one law per parameter (with or without the rig mass).
fn known_layout(layout: &Layout) -> bool {
    let model = layout.model;
    if *layout == Layout::per_test(model) {
        return true;
    }
    layout.n_params == model.dynamics().params().len()
        && layout
            .laws()
            .is_some_and(|laws| *layout == Layout::with_laws(model, &laws, layout.rig_mass, &layout.command_unit))
}

fn check_scheme(prefix: &str, scheme: Scheme) -> Result<(), Invalid> {
    let ok = match scheme {
        Scheme::Auto => true,
        Scheme::AutoRefined { doublings } => doublings <= 12,
        Scheme::Rk4 { substeps } | Scheme::Sdirk2 { substeps } => (1..=MAX_SUBSTEPS).contains(&substeps),
        Scheme::Rk4Span { samples } => samples >= 2 && samples % 2 == 0 && samples <= MAX_SUBSTEPS,
    };
    if ok {
        Ok(())
    } else {
        Err(invalid(
            prefix,
            "scheme",
            format!(
                "expected auto (at most 12 doublings) or 1..={MAX_SUBSTEPS} sub-steps (an even span of \
                    2..={MAX_SUBSTEPS} samples), found {}",
                scheme.describe()
            ),
        ))
    }
}

/// Checks a fitted model read back from a file; `prefix` is its path in the file (`fitted.`),
/// `command_range` the training range its parameters are evaluated over.
///
/// # Errors
/// The first field that fails, with what was expected and found.
pub fn check_identified(id: &Identified, command_range: (f64, f64), prefix: &str) -> Result<(), Invalid> {
    let model = id.model;
    let layout = &id.layout;
    if layout.model != model {
        return Err(invalid(
            prefix,
            "layout.model",
            format!("expected {} (the model's kind), found {}", model.name(), layout.model.name()),
        ));
    }
    let specs = model.dynamics().params();
    let n = specs.len();
    if layout.n_params != n {
        return Err(invalid(
            prefix,
            "layout.n_params",
            format!("expected {n} for {}, found {}", model.name(), layout.n_params),
        ));
    }
    if layout.command_unit != "A" && layout.command_unit != "V" {
        return Err(invalid(
            prefix,
            "layout.command_unit",
            format!("expected \"A\" or \"V\", found \"{}\"", layout.command_unit),
        ));
    }
    if let Some((k, i)) =
        layout.slots.iter().enumerate().find_map(|(k, s)| s.param.index().filter(|&i| i >= n).map(|i| (k, i)))
    {
        return Err(invalid(
            prefix,
            format_args!("layout.slots[{k}].param"),
            format!("expected a parameter index below {n} ({}), found {i}", model.name()),
        ));
    }
    if !known_layout(layout) {
        return Err(invalid(
            prefix,
            "layout.slots",
            format!(
                "not a layout mrlab writes for {}: one slot per parameter, a linear or quadratic command law for the \
                    dependent ones, and m_e last when layout.rig_mass is true",
                model.name()
            ),
        ));
    }
    if id.theta.len() != layout.len() {
        return Err(invalid(
            prefix,
            "theta",
            format!("expected {} values (one per layout slot), found {}", layout.len(), id.theta.len()),
        ));
    }
    if let Some((k, v)) = id.theta.iter().enumerate().find(|(_, v)| !v.is_finite()) {
        return Err(invalid(
            prefix,
            format_args!("theta[{k}]"),
            format!("expected a finite number ({}), found {v}", layout.slots[k].name),
        ));
    }
    if id.ranges.len() != n {
        return Err(invalid(
            prefix,
            "ranges",
            format!("expected {n} ranges (one per parameter), found {}", id.ranges.len()),
        ));
    }
    for (k, (lo, hi)) in id.ranges.iter().enumerate() {
        // NaN stands for an open end (JSON has no infinity)
        if lo.is_infinite() && *lo > 0.0 || hi.is_infinite() && *hi < 0.0 || lo.is_finite() && hi.is_finite() && lo > hi
        {
            return Err(invalid(
                prefix,
                format_args!("ranges[{k}]"),
                format!("expected lo ≤ hi ({}), found [{lo}, {hi}]", specs[k].name),
            ));
        }
    }
    let sc = &id.scales;
    for (name, v) in [("force_n", sc.force_n), ("velocity_m_s", sc.velocity_m_s), ("displacement_m", sc.displacement_m)]
    {
        if !(v.is_finite() && v > 0.0) {
            return Err(invalid(
                prefix,
                format_args!("scales.{name}"),
                format!("expected a positive finite number, found {v}"),
            ));
        }
    }
    if let Some(eta) = id.eta_1_s
        && !(eta.is_finite() && eta > 0.0 && eta <= 1e6)
    {
        return Err(invalid(prefix, "eta_1_s", format!("expected a command filter rate in (0, 1e6] 1/s, found {eta}")));
    }
    let (u_lo, u_hi) = command_range;
    let mut p = vec![0.0; n];
    for j in 0..=10 {
        let u = u_lo + (u_hi - u_lo) * f64::from(j) / 10.0;
        // unclamped: a value the clamp would hide is still not a fitted one
        layout.params_at(&id.theta, u, None, &mut p);
        for (k, spec) in specs.iter().enumerate() {
            let limit = SCALE_LIMIT * magnitude(model, k, spec, sc);
            if !(p[k].is_finite() && p[k].abs() <= limit) {
                return Err(invalid(
                    prefix,
                    "theta",
                    format!(
                        "{} = {:.3e} {} at a command of {u} {}: more than {SCALE_LIMIT:e} times the data's scale \
                            ({:.3e}); not a fitted value",
                        spec.name,
                        p[k],
                        spec.unit,
                        layout.command_unit,
                        limit / SCALE_LIMIT
                    ),
                ));
            }
        }
    }
    if layout.rig_mass {
        // m_e a against the force, at the acceleration of a sinusoid with the data's velocity and
        // displacement (a = v² / x)
        let m = layout.rig_mass(&id.theta);
        let a = sc.velocity_m_s * sc.velocity_m_s / sc.displacement_m;
        if (m * a).abs() > SCALE_LIMIT * sc.force_n {
            return Err(invalid(
                prefix,
                "theta",
                format!(
                    "m_e = {m:.3e} kg: its inertia force {:.3e} N is more than {SCALE_LIMIT:e} times the data's force; \
                        not a fitted value",
                    m * a
                ),
            ));
        }
    }
    check_scheme(prefix, id.scheme)
}
