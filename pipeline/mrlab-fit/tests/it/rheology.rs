//! Flow-curve fits recover known parameters from exact synthetic data, and the yield laws
//! recover the polynomial they were generated from.

use mrlab_fit::rheology::{FlowFitSettings, FlowModel, Residuals, fit_flow_curve, fit_global};
use mrlab_fit::yield_law::{YieldLaw, fit_yield_law, select_by_aicc};

fn rates() -> Vec<f64> {
    (0..50).map(|i| 10f64.powf(-2.0 + 4.0 * i as f64 / 49.0)).collect()
}

#[test]
fn exact_data_give_the_generating_parameters() {
    let g = rates();
    let cases: [(FlowModel, Vec<f64>); 4] = [
        (FlowModel::Bingham, vec![1500.0, 0.8]),
        (FlowModel::HerschelBulkley, vec![1500.0, 5.0, 0.7]),
        (FlowModel::Casson, vec![1500.0, 0.5]),
        (FlowModel::Biviscous, vec![1500.0, 0.8, 5000.0]),
    ];
    for (model, p) in cases {
        let t: Vec<f64> = g.iter().map(|&x| model.stress(&p, x)).collect();
        for res in [Residuals::Absolute, Residuals::Relative] {
            let s = FlowFitSettings { model, residuals: res, rate_window: (0.0, f64::INFINITY) };
            let f = fit_flow_curve(&g, &t, &s).unwrap();
            for (k, want) in p.iter().enumerate() {
                let got = f.report.params[k];
                assert!((got / want - 1.0).abs() < 1e-6, "{model:?} {res:?} p{k}: {got} vs {want}");
            }
            assert!(f.gof.r2 > 1.0 - 1e-12);
        }
    }
}

#[test]
fn window_and_global_fit() {
    let g = rates();
    let levels = [200.0, 900.0, 2500.0];
    let curves: Vec<(Vec<f64>, Vec<f64>)> =
        levels.iter().map(|&ty| (g.clone(), g.iter().map(|&x| ty + 3.0 * x.powf(0.8)).collect())).collect();
    let s = FlowFitSettings {
        model: FlowModel::HerschelBulkley,
        residuals: Residuals::Relative,
        rate_window: (0.1, 100.0),
    };
    let gf = fit_global(&curves, &s).unwrap();
    for (l, ty) in levels.iter().enumerate() {
        assert!((gf.yield_stress[l].value / ty - 1.0).abs() < 1e-6);
    }
    assert!((gf.shared[0].value / 3.0 - 1.0).abs() < 1e-6 && (gf.shared[1].value / 0.8 - 1.0).abs() < 1e-6);
    // a window holding fewer points than parameters + 2 is rejected
    let s = FlowFitSettings { rate_window: (50.0, 60.0), ..s };
    assert!(fit_flow_curve(&g, &curves[0].1, &s).is_err());
}

/// Noise-free data from the thesis's 35 % / 1.0 mm polynomial (Table 4.5) are fitted back
/// exactly; with a saturating law in the candidate set, AICc still prefers the polynomial on
/// polynomial data.
#[test]
fn polynomial_yield_law_recovers_table_4_5_row() {
    let a = [-59.484, 1715.6, 2131.9, -1642.3, 342.22];
    let x: Vec<f64> = (0..21).map(|i| i as f64 * 0.1).collect();
    let y: Vec<f64> = x.iter().map(|&i| a.iter().rev().fold(0.0, |acc, c| acc * i + c)).collect();
    let f = fit_yield_law(&x, &y, YieldLaw::Polynomial(4)).unwrap();
    for k in 0..5 {
        assert!((f.report.params[k] - a[k]).abs() < 1e-8 * a[k].abs().max(1.0), "a{k}");
    }
    let ranked = select_by_aicc(&x, &y, &[YieldLaw::Tanh, YieldLaw::TanhLinear, YieldLaw::Polynomial(4)]);
    assert_eq!(ranked[0].0.law, YieldLaw::Polynomial(4));
    let sum: f64 = ranked.iter().map(|r| r.1).sum();
    assert!((sum - 1.0).abs() < 1e-12);
}
