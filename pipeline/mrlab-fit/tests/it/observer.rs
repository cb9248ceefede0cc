//! What the Levenberg-Marquardt fitter tells its observer, against a problem that counts its
//! own calls.

use std::cell::Cell;

use mrlab_core::{IterState, Observe};
use mrlab_fit::{LmSettings, Problem, levenberg_marquardt};
use nalgebra::DMatrix;

/// y = a exp(-b t) at t = 0..19, exactly (a = 2, b = 0.3), with an analytic Jacobian: every
/// residual vector the fitter evaluates outside a Jacobian is counted.
struct Decay<'c> {
    residual_calls: &'c Cell<usize>,
    jacobian_calls: &'c Cell<usize>,
}

impl Problem for Decay<'_> {
    fn n_params(&self) -> usize {
        2
    }
    fn n_residuals(&self) -> usize {
        20
    }
    fn residuals(&self, p: &[f64], r: &mut [f64]) {
        self.residual_calls.set(self.residual_calls.get() + 1);
        for (i, ri) in r.iter_mut().enumerate() {
            let t = i as f64;
            *ri = p[0] * (-p[1] * t).exp() - 2.0 * (-0.3 * t).exp();
        }
    }
    fn jacobian(&self, p: &[f64], j: &mut DMatrix<f64>) {
        self.jacobian_calls.set(self.jacobian_calls.get() + 1);
        for i in 0..20 {
            let t = i as f64;
            j[(i, 0)] = (-p[1] * t).exp();
            j[(i, 1)] = -p[0] * t * (-p[1] * t).exp();
        }
    }
}

struct Seen<'c> {
    residual_calls: &'c Cell<usize>,
    jacobian_calls: &'c Cell<usize>,
    /// (iteration, evaluations reported, counted; jacobians reported, counted)
    rows: Vec<(usize, usize, usize, f64, usize)>,
}

impl Observe for Seen<'_> {
    fn observe(&mut self, s: &IterState<'_>) {
        let jac = s.detail.iter().find(|d| d.0 == "jacobians").map_or(f64::NAN, |d| d.1);
        self.rows.push((s.iter, s.evaluations, self.residual_calls.get(), jac, self.jacobian_calls.get()));
    }
}

#[test]
fn the_observer_is_told_the_evaluations_made_not_the_iteration_count() {
    let (rc, jc) = (Cell::new(0), Cell::new(0));
    let prob = Decay { residual_calls: &rc, jacobian_calls: &jc };
    let mut seen = Seen { residual_calls: &rc, jacobian_calls: &jc, rows: Vec::new() };
    // a start far from (2, 0.3) so that some trial steps are rejected
    let rep = levenberg_marquardt(&prob, &[10.0, 2.0], &LmSettings::new(2), &mut seen).unwrap();
    assert!((rep.params[0] - 2.0).abs() < 1e-8 && (rep.params[1] - 0.3).abs() < 1e-8, "{:?}", rep.params);
    assert!(seen.rows.len() >= 3, "{:?}", seen.rows);
    for &(iter, told, counted, jac, jac_counted) in &seen.rows {
        assert_eq!((told, jac), (counted, jac_counted as f64), "iteration {iter}");
    }
    // a rejected step costs a residual vector but no Jacobian: from a far start some are
    // rejected, so the two counts part (here 7 evaluations and 3 Jacobians at iteration 6)
    assert!(seen.rows.iter().any(|r| r.3 + 1.0 < r.1 as f64), "{:?}", seen.rows);
}
