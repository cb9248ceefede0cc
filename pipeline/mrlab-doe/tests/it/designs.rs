//! Design generators against their defining properties.

use mrlab_doe::design::{Alpha, Factor, box_behnken, ccd, fractional_factorial, full_factorial, three_level_factorial};
use mrlab_doe::inspect::inspect;

fn factors(k: usize) -> Vec<Factor> {
    (0..k).map(|i| Factor::new(&format!("X{i}"), "u", 10.0 * i as f64, 10.0 * i as f64 + 2.0)).collect()
}

fn col(rows: &[Vec<f64>], f: impl Fn(&[f64]) -> f64) -> Vec<f64> {
    rows.iter().map(|r| f(r)).collect()
}

fn centred_dot(a: &[f64], b: &[f64]) -> f64 {
    let ma = a.iter().sum::<f64>() / a.len() as f64;
    let mb = b.iter().sum::<f64>() / b.len() as f64;
    a.iter().zip(b).map(|(x, y)| (x - ma) * (y - mb)).sum()
}

#[test]
fn rotatable_and_orthogonal_ccd() {
    // rotatable α = F^(1/4): √2 for k = 2, 1.68179 for k = 3
    let d = ccd(&factors(2), Alpha::Rotatable, 3, 3, &[], false).unwrap();
    assert!((d.alpha.unwrap() - 2f64.sqrt()).abs() < 1e-15);
    assert_eq!(d.runs(), 4 + 4 + 6);
    let d3 = ccd(&factors(3), Alpha::Rotatable, 4, 2, &[], true).unwrap();
    assert!((d3.alpha.unwrap() - 8f64.powf(0.25)).abs() < 1e-15);
    assert_eq!(d3.block.iter().filter(|b| **b == 2).count(), 8);
    // rotatability: the fourth moment condition Σ x_i^4 = 3 Σ x_i² x_j² holds
    let m4: f64 = d3.coded.iter().map(|r| r[0].powi(4)).sum();
    let m22: f64 = d3.coded.iter().map(|r| r[0].powi(2) * r[1].powi(2)).sum();
    assert!((m4 - 3.0 * m22).abs() < 1e-9, "{m4} vs 3 x {m22}");
    // orthogonal α: the centred pure-quadratic columns are orthogonal
    for (k, n0) in [(2, 2), (3, 6), (4, 4)] {
        let d = ccd(&factors(k), Alpha::Orthogonal, n0 / 2, n0 - n0 / 2, &[], false).unwrap();
        let a2 = col(&d.coded, |r| r[0] * r[0]);
        let b2 = col(&d.coded, |r| r[1] * r[1]);
        assert!(centred_dot(&a2, &b2).abs() < 1e-9, "k {k}: A² and B² are orthogonal");
    }
    let face = ccd(&factors(3), Alpha::FaceCentred, 1, 1, &[], false).unwrap();
    assert_eq!(face.alpha, Some(1.0));
    let r = inspect(&["A".into(), "B".into(), "C".into()], &face.actual());
    assert!(r.design_type.contains("face-centred"), "{}", r.design_type);
    let r = inspect(&["A".into(), "B".into(), "C".into()], &d3.actual());
    assert!((r.alpha.unwrap() - 8f64.powf(0.25)).abs() < 1e-9, "inspection recovers α");
    assert_eq!(r.center_points, 6);
}

#[test]
fn fractional_factorials_report_resolution() {
    let d = fractional_factorial(&factors(4), &["D=ABC"]).unwrap();
    assert_eq!(d.runs(), 8);
    assert_eq!(d.resolution, Some(4));
    assert_eq!(d.defining_relation, vec!["ABCD"]);
    let d = fractional_factorial(&factors(5), &["D=AB", "E=AC"]).unwrap();
    assert_eq!(d.resolution, Some(3));
    assert_eq!(d.defining_relation, vec!["ABD", "ACE", "BCDE"]);
    // main effects stay mutually orthogonal in a regular fraction (each product of two main-
    // effect columns is another word of the design, which sums to zero)
    for a in 0..5 {
        for b in a + 1..5 {
            let dot: f64 = d.coded.iter().map(|r| r[a] * r[b]).sum();
            assert_eq!(dot, 0.0, "columns {a},{b}");
        }
    }
    assert!(fractional_factorial(&factors(3), &["C=AX"]).is_err());
}

#[test]
fn three_level_and_box_behnken() {
    let d = three_level_factorial(&factors(3)).unwrap();
    assert_eq!(d.runs(), 27);
    let r = inspect(&["A".into(), "B".into(), "C".into()], &d.actual());
    assert_eq!(r.design_type, "3^3 full factorial (27 distinct settings)");
    assert!(r.main_effects_orthogonal);
    let bb = box_behnken(&factors(3), 3).unwrap();
    assert_eq!(bb.runs(), 15);
    assert!(bb.coded.iter().all(|r| r.iter().filter(|v| **v == 0.0).count() >= 1));
    let ff = full_factorial(&factors(3)).unwrap();
    assert_eq!(ff.runs(), 8);
    let csv = ff.to_csv();
    assert!(csv.starts_with("run,block,point,X0_u,X1_u,X2_u,X0_coded,X1_coded,X2_coded\n"));
}

#[test]
fn inspection_recovers_the_generators_of_a_fraction() {
    // a half fraction E = ABCD under a CCD with α = 3.5 (the structure of thesis Table 6.5), and
    // a quarter fraction D = AB, E = −AC on its own: the inspector must return the generators,
    // the defining relation and the resolution the generator was given.
    let names: Vec<String> = ["A", "B", "C", "D", "E"].iter().map(|s| (*s).to_string()).collect();
    let d = ccd(&factors(5), mrlab_doe::design::Alpha::Value(3.5), 1, 0, &["E=ABCD"], false).unwrap();
    assert_eq!(d.runs(), 16 + 10 + 1);
    let r = inspect(&names, &d.actual());
    let f = r.fraction.as_ref().expect("a regular fraction");
    assert_eq!((f.k, f.p, f.cube_runs, f.resolution), (5, 1, 16, 5));
    assert_eq!(f.generators, vec!["E = ABCD".to_string()]);
    assert_eq!(f.defining_relation, vec!["+ABCDE".to_string()]);
    assert!((r.alpha.unwrap() - 3.5).abs() < 1e-9, "{:?}", r.alpha);
    assert!(r.design_type.contains("2^(5-1)") && r.design_type.contains("resolution 5"), "{}", r.design_type);
    // a quarter fraction D = AB, E = AC: the third word is the product of the two generator
    // words, (ABD)(ACE) = BCDE
    let q = fractional_factorial(&factors(5), &["D=AB", "E=AC"]).unwrap();
    let r = inspect(&names, &q.actual());
    let f = r.fraction.as_ref().expect("a regular quarter fraction");
    assert_eq!((f.p, f.cube_runs, f.resolution), (2, 8, 3));
    assert_eq!(f.generators, vec!["D = AB".to_string(), "E = AC".to_string()]);
    assert_eq!(f.defining_relation, vec!["+ABD".to_string(), "+ACE".to_string(), "+BCDE".to_string()]);
    // with the sign of a generator flipped (D = −AB), the inspector reports the sign
    let flipped: Vec<Vec<f64>> = q
        .coded
        .iter()
        .map(|row| {
            let mut r = row.clone();
            r[3] = -r[3];
            r
        })
        .collect();
    let f = inspect(&names, &flipped).fraction.expect("a regular fraction");
    assert_eq!(f.generators, vec!["D = −AB".to_string(), "E = AC".to_string()]);
    // a full factorial is not a fraction
    let full = full_factorial(&factors(3)).unwrap();
    assert!(inspect(&names[..3], &full.actual()).fraction.is_none());
}
