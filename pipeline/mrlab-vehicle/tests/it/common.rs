//! Shared settings: the published tables typed in once (Tables 8.1, 8.3, 8.4).

use mrlab_vehicle::control::{ControlParams, ControllerKind};
use mrlab_vehicle::damper::PolyDamper;
use mrlab_vehicle::quarter::{Integrator, RunSettings, TyreContact};

/// Table 8.3, rows relative velocity NL..PL, columns sprung velocity NL..PL (0 = NL … 4 = PL).
pub const RULES: [[usize; 5]; 5] =
    [[4, 4, 4, 3, 2], [4, 4, 3, 2, 1], [4, 3, 2, 1, 0], [3, 2, 1, 0, 0], [2, 1, 0, 0, 0]];
/// Table 8.1 shear mode.
pub const SHEAR: [f64; 4] = [150.0, -225.0, 407.15, 336.2];
/// Table 8.4.
pub const PID: (f64, f64, f64) = (10.0, 0.05, 15.0);

/// Settings with the textbook bilateral tyre (the exact linear references assume it) and the
/// tanh-viscous damper.
pub fn settings(controller: ControllerKind, integrator: Integrator, warmup_s: f64) -> RunSettings {
    RunSettings {
        controller,
        control: ControlParams::thesis(RULES, PID),
        damper: PolyDamper::table_8_1(SHEAR).into(),
        integrator,
        warmup_s,
        tyre: TyreContact::Bilateral,
    }
}

/// A model "identified" with known parameters: `theta` in the order of `layout`, valid over
/// commands `range`.
pub fn fitted(
    layout: mrlab_damper::model::Layout,
    theta: Vec<f64>,
    range: (f64, f64),
) -> mrlab_vehicle::damper::DamperModel {
    use mrlab_damper::integrate::{Scheme, StepCheck};
    assert_eq!(layout.len(), theta.len());
    let model = layout.model;
    let id = mrlab_damper::identify::Identified {
        model,
        ranges: vec![(f64::NEG_INFINITY, f64::INFINITY); layout.n_params],
        layout,
        theta,
        eta_1_s: None,
        estimates: Vec::new(),
        per_record: Vec::new(),
        scales: mrlab_damper::model::DataScales { force_n: 1.0, velocity_m_s: 1.0, displacement_m: 1.0 },
        scheme: Scheme::Auto,
        step_check: StepCheck { scheme: Scheme::Auto, refined: Scheme::Auto, change_nrmse: 0.0 },
        warnings: Vec::new(),
        evaluations: 0,
        residual_lag1: 0.0,
        correlation: Vec::new(),
    };
    let d = mrlab_vehicle::damper::FittedDamper::new(id, range, 1.0, 0.01, "test").expect("valid model");
    mrlab_vehicle::damper::DamperModel::Fitted(Box::new(d))
}
