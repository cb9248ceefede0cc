//! Property tests: no run table, response or model makes the analysis panic. Random designs
//! (1-6 blocks, duplicated and constant columns, NaN or infinite cells, fewer runs than
//! terms) go through the study the CLI and the lab run use (model matrix, fit, ANOVA of both
//! sums of squares, backward elimination, Box-Cox, canonical analysis); each returns a value or
//! an error.

use mrlab_doe::anova::SsType;
use mrlab_doe::model::{ModelSpec, column_names, model_matrix, parse_terms};
use mrlab_doe::regress::fit;
use mrlab_doe::study::{Coding, StudySettings, run_study};
use mrlab_doe::transform::Transform;
use proptest::prelude::*;

fn cell() -> impl Strategy<Value = f64> {
    prop_oneof![8 => -3.0f64..3.0, 1 => Just(0.0), 1 => Just(1.0), 1 => Just(f64::NAN), 1 => Just(f64::INFINITY)]
}

/// Runs the study `mrlab doe fit|anova` and the lab run perform (coding, model matrix, fit,
/// ANOVA of both kinds, elimination, Box-Cox, canonical analysis) under several settings.
fn analyse(rows: &[Vec<f64>], y: &[f64], blocks: Option<&[usize]>, spec: ModelSpec) {
    let k = rows.first().map_or(0, Vec::len);
    let factors: Vec<String> = (0..k).map(|i| format!("x{i}")).collect();
    let variants = [
        (Coding::Data, Some(SsType::Partial), None, Transform::None),
        (Coding::Actual, Some(SsType::Sequential), Some(0.1), Transform::None),
        (Coding::Ranges(vec![(-1.0, 1.0); k]), None, Some(0.05), Transform::Log10),
    ];
    for (coding, anova, eliminate, transform) in variants {
        let s = StudySettings {
            factors: factors.clone(),
            response: "y".into(),
            model: spec,
            coding,
            transform,
            anova,
            eliminate,
        };
        if let Ok(st) = run_study(rows, y, blocks, &s) {
            let _ = st.fit.pred_r2();
        }
    }
}

const SEED: u64 = 0x6d72_6c61_625f_646f;

/// Fixed seed and case count, so that CI runs the same cases every time (a failure is
/// reproducible); `PROPTEST_RNG_SEED` and `PROPTEST_CASES` override both for exploration runs.
fn config(cases: u32) -> ProptestConfig {
    let mut c = ProptestConfig::default();
    if std::env::var_os("PROPTEST_CASES").is_none() {
        c.cases = cases;
    }
    if std::env::var_os("PROPTEST_RNG_SEED").is_none() {
        c.rng_seed = proptest::test_runner::RngSeed::Fixed(SEED);
    }
    c
}

proptest! {
    #![proptest_config(config(300))]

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
