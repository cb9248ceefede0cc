//! The one outlier rule (a Bonferroni-corrected R-student limit, checked against the Student t
//! quantiles that have closed forms) and the options a user names (transform, α, coding).

use mrlab_doe::model::Term;
use mrlab_doe::regress::{Fit, fit};
use mrlab_doe::study::Coding;
use mrlab_doe::transform::Transform;
use mrlab_doe::{Alpha, ModelSpec};
use nalgebra::DMatrix;

/// A straight-line fit of `y` on `x`.
fn line(x: &[f64], y: &[f64]) -> Fit {
    let m = DMatrix::from_fn(x.len(), 2, |i, j| if j == 0 { 1.0 } else { x[i] });
    fit(&m, y, &[Term::Intercept, Term::var(0)], &[0..1, 1..2], &["1".into(), "x".into()], 0.95).unwrap()
}

#[test]
fn the_outlier_limit_is_the_bonferroni_t_quantile() {
    // n = 4 runs, 2 parameters: n - p - 1 = 1 degree of freedom, where Student's t is Cauchy:
    // t(q) = tan(π (q − 1/2)), with q = 1 − α/(2n) = 1 − 0.05/8
    let f = line(&[0.0, 1.0, 2.0, 3.0], &[0.1, 0.9, 2.2, 2.8]);
    let want = (std::f64::consts::PI * (0.5 - 0.05 / 8.0)).tan();
    assert!((f.outlier_limit() / want - 1.0).abs() < 1e-9, "{} vs {want}", f.outlier_limit());
    // n = 5: 2 degrees of freedom, t(q) = (2q − 1) / sqrt(2 q (1 − q)), q = 1 − 0.05/10
    let f = line(&[0.0, 1.0, 2.0, 3.0, 4.0], &[0.1, 0.9, 2.2, 2.8, 4.1]);
    let q: f64 = 1.0 - 0.05 / 10.0;
    let want = (2.0 * q - 1.0) / (2.0 * q * (1.0 - q)).sqrt();
    assert!((f.outlier_limit() / want - 1.0).abs() < 1e-9, "{} vs {want}", f.outlier_limit());
}

#[test]
fn a_planted_outlier_is_the_only_run_flagged() {
    // twelve runs on y = 1 + 2x with a small alternating error, one run moved by 3 units: its
    // R-student (about 40) is far beyond the limit (about 4), no other run is, nor influential
    let x: Vec<f64> = (0..12).map(f64::from).collect();
    let mut y: Vec<f64> =
        x.iter().enumerate().map(|(i, v)| 1.0 + 2.0 * v + if i % 2 == 0 { 0.05 } else { -0.05 }).collect();
    y[7] += 3.0;
    let f = line(&x, &y);
    assert_eq!(
        f.outlier_runs(),
        vec![7],
        "R-student {:?}",
        f.cases.iter().map(|c| c.ext_studentized).collect::<Vec<_>>()
    );
    // without the bump nothing is flagged
    y[7] -= 3.0;
    assert!(line(&x, &y).outlier_runs().is_empty());
}

#[test]
fn transforms_alphas_and_codings_parse_as_documented_and_refuse_the_rest() {
    assert_eq!("log".parse::<Transform>(), Ok(Transform::Log10));
    assert_eq!("boxcox:0.5".parse::<Transform>(), Ok(Transform::BoxCox(0.5)));
    assert_eq!("power:-1".parse::<Transform>(), Ok(Transform::Power(-1.0)));
    for bad in ["power", "power:nan", "boxcox:inf", "cube"] {
        assert!(bad.parse::<Transform>().is_err(), "{bad}");
    }
    assert_eq!("face-centered".parse::<Alpha>(), Ok(Alpha::FaceCentred));
    assert_eq!("1.682".parse::<Alpha>(), Ok(Alpha::Value(1.682)));
    // an axial distance is a positive finite number
    for bad in ["NaN", "-1.5", "0", "inf", "rotatble"] {
        let e = bad.parse::<Alpha>().unwrap_err();
        assert!(e.contains("positive number"), "{bad}: {e}");
    }
    assert_eq!("0.25:1,25:35".parse::<Coding>(), Ok(Coding::Ranges(vec![(0.25, 1.0), (25.0, 35.0)])));
    assert_eq!("Actual".parse::<Coding>(), Ok(Coding::Actual));
    for bad in ["1:1", "2:1", "a:1", "0.25", "0:nan"] {
        assert!(bad.parse::<Coding>().is_err(), "{bad}");
    }
    // the model names a user types are the ones files and reports print
    for &m in <ModelSpec as mrlab_core::Choice>::ALL {
        assert_eq!(m.to_string().parse::<ModelSpec>(), Ok(m));
    }
    assert_eq!("2fi".parse::<ModelSpec>(), Ok(ModelSpec::TwoFactorInteraction));
}
