//! Property tests: no run table, response or model makes the analysis panic. Random designs
//! (1-6 blocks, duplicated and constant columns, NaN or infinite cells, fewer runs than
//! terms) go through the model matrix, the fit, the ANOVA (both sums of squares), backward
//! elimination, Box-Cox and the canonical analysis; each returns a value or an error.

use mrlab_doe::anova::{SsType, anova, backward_elimination};
use mrlab_doe::model::{ModelSpec, Term, column_names, model_matrix, parse_terms};
use mrlab_doe::regress::{canonical, fit};
use mrlab_doe::transform::box_cox;
use proptest::prelude::*;

fn cell() -> impl Strategy<Value = f64> {
    prop_oneof![8 => -3.0f64..3.0, 1 => Just(0.0), 1 => Just(1.0), 1 => Just(f64::NAN), 1 => Just(f64::INFINITY)]
}

fn analyse(rows: &[Vec<f64>], y: &[f64], blocks: Option<&[usize]>, spec: ModelSpec) {
    let k = rows.first().map_or(0, Vec::len);
    let names: Vec<String> = (0..k).map(|i| ((b'A' + i as u8) as char).to_string()).collect();
    let mut terms = spec.terms(k);
    if blocks.is_some() {
        terms.insert(1, Term::Block);
    }
    let settings: Vec<Vec<f64>> = rows.iter().enumerate().map(|(i, r)| {
        let mut v = r.clone();
        v.push(blocks.map_or(0.0, |b| b[i] as f64));
        v
    }).collect();
    let build = |t: &[Term], yv: &[f64]| -> mrlab_doe::Result<(mrlab_doe::Fit, nalgebra::DMatrix<f64>)> {
        let (x, r) = model_matrix(t, rows, blocks, &names)?;
        let cn = column_names(t, &r, &names);
        Ok((fit(&x, yv, t, &r, &cn, 0.95)?, x))
    };
    if let Ok((f, x)) = build(&terms, y) {
        let _ = anova(&f, &x, &settings, SsType::Partial);
        let _ = anova(&f, &x, &settings, SsType::Sequential);
        let _ = canonical(&f, k);
        let _ = f.pred_r2();
        let _ = box_cox(y, f.df_resid, |z| Ok(build(&terms, z)?.0.sse));
    }
    let _ = backward_elimination(&terms, 0.1, true, |t| build(t, y), &settings);
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 300, ..ProptestConfig::default() })]

    #[test]
    fn random_designs_never_panic(
        k in 1usize..4,
        n in 0usize..24,
        seed_rows in proptest::collection::vec(proptest::collection::vec(cell(), 3), 24),
        ys in proptest::collection::vec(cell(), 24),
        n_blocks in 0usize..7,
        block_of in proptest::collection::vec(0usize..6, 24),
        spec in prop_oneof![Just(ModelSpec::Linear), Just(ModelSpec::TwoFactorInteraction), Just(ModelSpec::Quadratic)],
    ) {
        let rows: Vec<Vec<f64>> = seed_rows.iter().take(n).map(|r| r[..k].to_vec()).collect();
        let y: Vec<f64> = ys[..n].to_vec();
        let blocks: Option<Vec<usize>> = (n_blocks > 0).then(|| block_of[..n].iter().map(|b| b % n_blocks + 1).collect());
        analyse(&rows, &y, blocks.as_deref(), spec);
    }

    #[test]
    fn random_term_specifications_never_panic(spec in "[A-Cx0-9^*:()+ logexpsqrtanhign,]{0,40}") {
        let names = vec!["A".to_owned(), "B".to_owned(), "C".to_owned()];
        if let Ok(terms) = parse_terms(&spec, &names) {
            let rows: Vec<Vec<f64>> = (0..8).map(|i| vec![i as f64 - 3.5, (i * i) as f64 * 0.1, 1.0 + i as f64]).collect();
            if let Ok((x, r)) = model_matrix(&terms, &rows, None, &names) {
                let cn = column_names(&terms, &r, &names);
                let y: Vec<f64> = (0..8).map(|i| i as f64).collect();
                let _ = fit(&x, &y, &terms, &r, &cn, 0.95);
            }
        }
    }
}
