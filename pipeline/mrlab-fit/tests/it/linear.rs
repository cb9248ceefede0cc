//! The sign-constrained weighted least squares against analytic solutions.

use mrlab_fit::weighted_lstsq_signed;

fn close(a: &[f64], b: &[f64], tol: f64) {
    assert_eq!(a.len(), b.len());
    for (x, y) in a.iter().zip(b) {
        assert!((x - y).abs() <= tol * (1.0 + y.abs()), "{a:?} against {b:?} (tolerance {tol})");
    }
}

#[test]
fn an_exact_polynomial_is_recovered_whatever_the_weights() {
    // y = 2 - 3 x + 0.5 x² on x = 0..10 holds exactly: any positive weights give the same θ;
    // 1e-10 relative is a few hundred ulps of the normal equations' condition (~1e5 after the
    // unit-norm scaling)
    let xs: Vec<f64> = (0..11).map(f64::from).collect();
    let rows: Vec<f64> = xs.iter().flat_map(|x| [1.0, *x, x * x]).collect();
    let y: Vec<f64> = xs.iter().map(|x| 2.0 - 3.0 * x + 0.5 * x * x).collect();
    let w: Vec<f64> = xs.iter().map(|x| 1.0 / (1.0 + x)).collect();
    close(&weighted_lstsq_signed(&rows, &y, &w, 3, &[]).unwrap(), &[2.0, -3.0, 0.5], 1e-10);
}

#[test]
fn one_column_of_ones_gives_the_weighted_mean() {
    // minimising Σ wᵢ² (θ − yᵢ)² gives θ = Σ wᵢ² yᵢ / Σ wᵢ²
    let y = [1.0, 4.0, -2.0, 7.5];
    let w = [1.0, 0.5, 2.0, 0.25];
    let mean = y.iter().zip(&w).map(|(y, w)| w * w * y).sum::<f64>() / w.iter().map(|w| w * w).sum::<f64>();
    close(&weighted_lstsq_signed(&[1.0; 4], &y, &w, 1, &[]).unwrap(), &[mean], 1e-14);
}

#[test]
fn a_binding_sign_constraint_gives_the_kkt_point() {
    // y = 5 - x on x = 1..4 with columns (x, 1): unconstrained θ = (-1, 5). With θ₁ ≥ 0 the
    // solution is θ₁ = 0 and θ₂ the mean of y (2.5); there the cost rises with θ₁ (its
    // derivative 2 Σ x (2.5 - y) = 10 > 0), so it is the KKT point. The bound holds exactly.
    let xs = [1.0, 2.0, 3.0, 4.0];
    let rows: Vec<f64> = xs.iter().flat_map(|x| [*x, 1.0]).collect();
    let y: Vec<f64> = xs.iter().map(|x| 5.0 - x).collect();
    let w = [1.0; 4];
    close(&weighted_lstsq_signed(&rows, &y, &w, 2, &[]).unwrap(), &[-1.0, 5.0], 1e-12);
    let sol = weighted_lstsq_signed(&rows, &y, &w, 2, &[vec![1.0, 0.0]]).unwrap();
    assert_eq!(sol[0], 0.0, "{sol:?}");
    close(&sol, &[0.0, 2.5], 1e-12);
    // a constraint that does not bind changes nothing
    close(&weighted_lstsq_signed(&rows, &y, &w, 2, &[vec![0.0, 1.0]]).unwrap(), &[-1.0, 5.0], 1e-12);
}

#[test]
fn a_constraint_on_a_combination_projects_onto_its_half_plane() {
    // an identity design (H = I): the solution is the Euclidean projection of the unconstrained
    // (-3, 1) onto θ₁ + θ₂ ≥ 0, which is (-2, 2) (as a quadratic law held non-negative at a
    // command is a constraint on a sum of coefficients)
    let rows = [1.0, 0.0, 0.0, 1.0];
    let sol = weighted_lstsq_signed(&rows, &[-3.0, 1.0], &[1.0, 1.0], 2, &[vec![1.0, 1.0]]).unwrap();
    close(&sol, &[-2.0, 2.0], 1e-12);
}

#[test]
fn collinear_columns_share_the_fit_and_bad_input_is_none() {
    // columns x and 2x, y = 3x: every (a, b) with a + 2b = 3 fits; the solve returns the
    // minimum-norm one in unit-norm column coordinates, where both columns are the same
    // vector: equal shares, a |x| = 2 b |x|, so a = 1.5 and b = 0.75
    let xs = [1.0, 2.0, 3.0];
    let rows: Vec<f64> = xs.iter().flat_map(|x| [*x, 2.0 * x]).collect();
    let y: Vec<f64> = xs.iter().map(|x| 3.0 * x).collect();
    close(&weighted_lstsq_signed(&rows, &y, &[1.0; 3], 2, &[]).unwrap(), &[1.5, 0.75], 1e-10);
    assert!(weighted_lstsq_signed(&[], &[], &[], 2, &[]).is_none());
    assert!(weighted_lstsq_signed(&[1.0, f64::NAN], &[1.0, 2.0], &[1.0; 2], 1, &[]).is_none());
    assert!(weighted_lstsq_signed(&[1.0, 2.0, 3.0], &[1.0, 2.0], &[1.0; 2], 1, &[]).is_none());
}
