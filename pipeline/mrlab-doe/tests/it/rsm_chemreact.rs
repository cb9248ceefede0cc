//! The two-block ChemReact CCD (Myers, Montgomery & Anderson-Cook, Table 7.6) analysed as R's
//! `rsm(Yield ~ Block + SO(x1, x2))` does. Reference values: the rsm vignette (Lenth, "Response-
//! Surface Methods in R, Using rsm") output, printed to 5-7 significant digits; tolerances are
//! half a unit of the last printed digit.

use mrlab_doe::anova::{SsType, anova};
use mrlab_doe::model::{ModelSpec, Term, model_matrix};
use mrlab_doe::regress::{canonical, fit};

/// Factor settings, block numbers and responses of the design.
type Design = (Vec<Vec<f64>>, Vec<usize>, Vec<f64>);

fn load() -> Option<Design> {
    let p = crate::shared("rsm-chemreact/ChemReact_CCD_2blocks.csv")?;
    let text = std::fs::read_to_string(p).unwrap();
    let mut rows = Vec::new();
    let mut blocks = Vec::new();
    let mut y = Vec::new();
    for l in text.lines().skip(1) {
        let f: Vec<&str> = l.split(',').collect();
        rows.push(vec![f[4].parse().unwrap(), f[5].parse().unwrap()]);
        blocks.push(if f[2] == "B1" { 1 } else { 2 });
        y.push(f[3].parse().unwrap());
    }
    Some((rows, blocks, y))
}

fn near(got: f64, want: f64, half_unit: f64, what: &str) {
    assert!((got - want).abs() <= half_unit, "{what}: {got} vs rsm {want} (± {half_unit})");
}

#[test]
fn second_order_with_blocks_matches_rsm() {
    let Some((rows, blocks, y)) = load() else { return };
    let mut terms = vec![Term::Intercept, Term::Block];
    terms.extend(ModelSpec::Quadratic.terms(2).into_iter().skip(1));
    let names = vec!["x1".to_owned(), "x2".to_owned()];
    let (x, ranges) = model_matrix(&terms, &rows, Some(&blocks), &names).unwrap();
    let cn: Vec<String> = terms.iter().map(|t| t.name(&names)).collect();
    let f = fit(&x, &y, &terms, &ranges, &cn, 0.95).unwrap();
    // Estimates (rsm prints 5 decimals): (Intercept) 84.09543, Block2 -4.45753, x1 0.93254,
    // x2 0.57771, x1:x2 0.12500, x1^2 -1.30856, x2^2 -0.93344
    let want = [84.09543, -4.45753, 0.93254, 0.57771, 0.12500, -1.30856, -0.93344];
    let se = [0.07963, 0.08723, 0.05770, 0.05770, 0.08159, 0.06006, 0.06006];
    for k in 0..7 {
        near(f.coefficients[k].estimate, want[k], 5e-6, &format!("coefficient {}", f.coefficients[k].name));
        near(f.coefficients[k].std_error, se[k], 5e-6, &format!("std error {}", f.coefficients[k].name));
    }
    near(f.r2, 0.9981, 5e-5, "Multiple R-squared");
    near(f.adj_r2, 0.9964, 5e-5, "Adjusted R-squared");
    // lack of fit: rsm groups replicates by all predictors (block included)
    let settings: Vec<Vec<f64>> = rows.iter().zip(&blocks).map(|(r, b)| vec![r[0], r[1], *b as f64]).collect();
    let t = anova(&f, &x, &settings, SsType::Sequential).unwrap();
    let lof = t.row("Lack of Fit").unwrap();
    let pe = t.row("Pure Error").unwrap();
    assert_eq!((lof.df, pe.df), (3.0, 4.0));
    near(lof.ss, 0.05307, 5e-6, "lack of fit SS");
    near(pe.ss, 0.13333, 5e-6, "pure error SS");
    near(lof.f, 0.5307, 5e-5, "lack of fit F");
    near(lof.p, 0.6851, 5e-5, "lack of fit p");
    // canonical analysis: stationary point 0.3722954, 0.3343802 (coded); 86.86148, 176.67190
    // (original units); eigenvalues -0.9233027, -1.3186949
    let c = canonical(&f, 2).unwrap();
    near(c.xs[0], 0.3722954, 5e-8, "xs x1");
    near(c.xs[1], 0.3343802, 5e-8, "xs x2");
    near(85.0 + 5.0 * c.xs[0], 86.86148, 5e-6, "Time at xs");
    near(175.0 + 5.0 * c.xs[1], 176.67190, 5e-6, "Temp at xs");
    near(c.eigenvalues[0], -1.3186949, 5e-8, "eigenvalue 2");
    near(c.eigenvalues[1], -0.9233027, 5e-8, "eigenvalue 1");
    assert_eq!(c.nature, "maximum");
}

#[test]
fn a_ccd_in_actual_units_is_coded_as_rsm_codes_it() {
    // the same design given as Time [min] and Temp [°C]: the default coding must find the
    // cube (80/90, 170/180) and the axial points (±7.07 = ±1.414 × 5) and reproduce rsm's
    // coded estimates, which a range coding (axial points to ±1) would not
    let Some(p) = crate::shared("rsm-chemreact/ChemReact_CCD_2blocks.csv") else { return };
    let text = std::fs::read_to_string(p).unwrap();
    let (mut rows, mut blocks, mut y) = (Vec::new(), Vec::new(), Vec::new());
    for l in text.lines().skip(1) {
        let f: Vec<&str> = l.split(',').collect();
        rows.push(vec![f[0].parse::<f64>().unwrap(), f[1].parse::<f64>().unwrap()]);
        blocks.push(if f[2] == "B1" { 1 } else { 2 });
        y.push(f[3].parse::<f64>().unwrap());
    }
    let s = mrlab_doe::study::StudySettings {
        factors: vec!["Time".into(), "Temp".into()],
        response: "Yield".into(),
        model: ModelSpec::Quadratic,
        coding: mrlab_doe::study::Coding::Data,
        transform: mrlab_doe::transform::Transform::None,
        anova: None,
        eliminate: None,
    };
    let st = mrlab_doe::study::run_study(&rows, &y, Some(&blocks), &s).unwrap();
    assert_eq!(st.coding, vec![(85.0, 5.0), (175.0, 5.0)]);
    assert!(
        st.coding_notes[0].contains("(Time − 85) / 5 (central composite design: cube at ±1, axial points at ±1.414)"),
        "{:?}",
        st.coding_notes
    );
    let want = [84.09543, -4.45753, 0.93254, 0.57771, 0.12500, -1.30856, -0.93344];
    for (c, w) in st.fit.coefficients.iter().zip(want) {
        near(c.estimate, w, 5e-6, &format!("coefficient {}", c.name));
    }
    assert_eq!(st.letters, vec!["A", "B"], "names that are not letters keep Design-Expert's letters");
}
