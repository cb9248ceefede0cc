//! Test kind and conditions inferred from the columns themselves.

use crate::model::{Quantity, Test, TestKind};

/// Relative spread below which a column counts as constant.
const CONSTANT_REL: f64 = 1e-3;

fn finite(values: &[f64]) -> impl Iterator<Item = f64> + '_ {
    values.iter().copied().filter(|v| v.is_finite())
}

/// `Some(mean)` when the column is constant to within [`CONSTANT_REL`] of its magnitude
/// (or within `abs_tol`), `None` otherwise.
pub(crate) fn constant_value(values: &[f64], abs_tol: f64) -> Option<f64> {
    let (mut lo, mut hi, mut sum, mut n) = (f64::INFINITY, f64::NEG_INFINITY, 0.0, 0usize);
    for v in finite(values) {
        lo = lo.min(v);
        hi = hi.max(v);
        sum += v;
        n += 1;
    }
    if n == 0 {
        return None;
    }
    if lo == hi {
        // exactly constant: report the value as written, not a rounded mean
        return Some(lo);
    }
    let mean = sum / n as f64;
    (hi - lo <= abs_tol.max(CONSTANT_REL * mean.abs())).then_some(mean)
}

/// Fills `kind` (when still [`TestKind::Table`]) and the numeric conditions that constant
/// columns reveal. Conditions already set (from metadata or file names) are kept.
pub(crate) fn infer(test: &mut Test) {
    // a column counts when it holds a value (`Test::holds`)
    let has = |q| test.holds(q);
    // at least two values that differ (a column of NaN, `******` in RHEOPLUS, does not vary)
    let varies = |q, tol| {
        test.column(q).is_some_and(|c| {
            c.values.iter().filter(|v| v.is_finite()).count() >= 2 && constant_value(&c.values, tol).is_none()
        })
    };
    if test.kind == TestKind::Table {
        test.kind = if has(Quantity::RelaxationModulus)
            && !varies(Quantity::AngularFrequency, 1e-9)
            && !varies(Quantity::Frequency, 1e-9)
        {
            TestKind::Relaxation
        } else if has(Quantity::StorageModulus) {
            if varies(Quantity::AngularFrequency, 1e-9) || varies(Quantity::Frequency, 1e-9) {
                TestKind::FrequencySweep
            } else if varies(Quantity::Strain, 1e-12) || varies(Quantity::ShearStress, 1e-9) {
                TestKind::AmplitudeSweep
            } else {
                TestKind::Oscillation
            }
        } else if has(Quantity::ShearStress)
            && (varies(Quantity::Current, 1e-3)
                || varies(Quantity::FluxDensity, 1e-3)
                || varies(Quantity::FieldStrength, 1.0))
            && !varies(Quantity::ShearRate, 1e-3)
        {
            TestKind::CurrentSweep
        } else if has(Quantity::ShearStress) && varies(Quantity::ShearRate, 1e-6) {
            TestKind::FlowCurve
        } else if has(Quantity::Force) && (has(Quantity::Displacement) || has(Quantity::Velocity)) {
            TestKind::DamperRig
        } else {
            TestKind::Table
        };
    }
    let constant = |q, tol| test.column(q).and_then(|c| constant_value(&c.values, tol));
    let current = constant(Quantity::Current, 1e-3);
    let gap = constant(Quantity::Gap, 1e-6);
    let rate = if test.kind == TestKind::CurrentSweep { constant(Quantity::ShearRate, 1e-3) } else { None };
    let temp = constant(Quantity::Temperature, 0.5).map(|t| (t * 100.0).round() / 100.0);
    let field = constant(Quantity::FieldStrength, 1.0);
    let c = &mut test.conditions;
    c.current_a = c.current_a.or(current);
    c.gap_m = c.gap_m.or(gap);
    c.shear_rate_1_s = c.shear_rate_1_s.or(rate);
    c.temperature_k = c.temperature_k.or(temp);
    c.field = c.field.or(field);
}

/// Refines the kind from an instrument's result name (`Amplitude sweep 1`, `Step strain`,
/// `Viscosity curve 1`) when the columns alone left it open.
pub(crate) fn kind_from_result_name(test: &mut Test, result: &str) {
    let r = result.to_lowercase();
    let hint = if r.contains("relax") || r.contains("step strain") || r.contains("sprung") {
        Some(TestKind::Relaxation)
    } else if r.contains("amplitude") || r.contains("amplitud") {
        Some(TestKind::AmplitudeSweep)
    } else if r.contains("frequency") || r.contains("frequenz") || r.contains("fréquence") || r.contains("frecuencia")
    {
        Some(TestKind::FrequencySweep)
    } else {
        None
    };
    if let Some(k) = hint
        && matches!(test.kind, TestKind::Table | TestKind::Oscillation)
    {
        test.kind = k;
    }
    // a rotational result named as a flow or viscosity curve, whose columns hold stress and
    // rate but did not decide it (a rate that barely varies)
    let flow_named = [
        "flow curve",
        "viscosity curve",
        "courbe d'écoulement",
        "courbe de viscosité",
        "fließkurve",
        "viskositätskurve",
        "curva de flujo",
        "curva di flusso",
    ]
    .iter()
    .any(|n| r.contains(n));
    if flow_named
        && test.kind == TestKind::Table
        && test.holds(Quantity::ShearStress)
        && test.holds(Quantity::ShearRate)
    {
        test.kind = TestKind::FlowCurve;
    }
}
