//! What structure does a run table actually have?

use serde::{Deserialize, Serialize};

use crate::model::{ModelSpec, model_matrix};
use crate::regress::fit;

/// Levels of one factor.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct FactorLevels {
    /// Factor name.
    pub name: String,
    /// Distinct actual levels, ascending.
    pub levels: Vec<f64>,
    /// The same levels coded to [−1, 1] by the extreme levels... of the *factorial* range
    /// (axial levels of a CCD code beyond ±1).
    pub coded: Vec<f64>,
    /// Whether the levels are equally spaced.
    pub equally_spaced: bool,
}

/// Report of [`inspect`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct DesignReport {
    /// Runs.
    pub runs: usize,
    /// Per-factor levels.
    pub factors: Vec<FactorLevels>,
    /// What the design is (`3^3 full factorial`, `CCD (α = 1.682)`, ...).
    pub design_type: String,
    /// α of a CCD, in coded units.
    pub alpha: Option<f64>,
    /// Centre points (all factors at their middle level).
    pub center_points: usize,
    /// Distinct settings that appear more than once, and the total replicated runs.
    pub replicated_settings: usize,
    /// Largest absolute correlation between two columns of the quadratic model matrix
    /// (intercept excluded), in coded units.
    pub max_abs_correlation: f64,
    /// Whether the main-effect columns are mutually orthogonal.
    pub main_effects_orthogonal: bool,
    /// VIF of every quadratic-model term (coded units), by name; empty when not estimable.
    pub vif: Vec<(String, f64)>,
    /// Notes (unequal spacing, missing combinations...).
    pub notes: Vec<String>,
}

fn close(a: f64, b: f64) -> bool {
    (a - b).abs() <= 1e-9 * (1.0 + a.abs().max(b.abs()))
}

/// Inspects a run table given as actual factor settings (one row per run).
pub fn inspect(names: &[String], rows: &[Vec<f64>]) -> DesignReport {
    let k = names.len();
    let n = rows.len();
    let mut factors = Vec::with_capacity(k);
    let mut notes = Vec::new();
    let mut coded_rows = vec![vec![0.0; k]; n];
    let mut alpha: Option<f64> = None;
    for j in 0..k {
        let mut lv: Vec<f64> = rows.iter().map(|r| r[j]).collect();
        lv.sort_by(f64::total_cmp);
        lv.dedup_by(|a, b| close(*a, *b));
        let (lo, hi) = (lv[0], lv[lv.len() - 1]);
        let mid = 0.5 * (lo + hi);
        // CCD: five symmetric levels -α, -1, 0, 1, α; code by the inner pair
        let (center, half) = if lv.len() == 5 && close(lv[2], mid) && close(lv[1] + lv[3], 2.0 * mid) {
            let a = (lv[4] - mid) / (lv[3] - mid);
            alpha = Some(a);
            (mid, lv[3] - mid)
        } else {
            (mid, 0.5 * (hi - lo))
        };
        let coded: Vec<f64> = lv.iter().map(|v| (v - center) / half).collect();
        let steps: Vec<f64> = lv.windows(2).map(|w| w[1] - w[0]).collect();
        let equally_spaced = steps.iter().all(|s| close(*s, steps[0]));
        if lv.len() >= 3 && !equally_spaced && alpha.is_none() {
            notes.push(format!(
                "factor {} has {} unequally spaced levels {:?}: in coded units they are {:?}, so a 'centre' at the middle level is not the centre of the range",
                names[j],
                lv.len(),
                lv,
                coded.iter().map(|c| (c * 1e4).round() / 1e4).collect::<Vec<_>>()
            ));
        }
        for (i, r) in rows.iter().enumerate() {
            coded_rows[i][j] = (r[j] - center) / half;
        }
        factors.push(FactorLevels { name: names[j].clone(), levels: lv, coded, equally_spaced });
    }
    // replicates and centre points
    let groups = crate::anova::replicate_groups(&coded_rows);
    let replicated_settings = groups.iter().filter(|g| g.len() > 1).count();
    let middle: Vec<f64> = factors.iter().map(|f| if f.levels.len() % 2 == 1 { f.coded[f.levels.len() / 2] } else { f64::NAN }).collect();
    let center_points = coded_rows.iter().filter(|r| r.iter().zip(&middle).all(|(a, b)| close(*a, *b))).count();
    let distinct = groups.len();
    let nlev: Vec<usize> = factors.iter().map(|f| f.levels.len()).collect();
    let full_size: usize = nlev.iter().product();
    let design_type = if nlev.iter().all(|&l| l == 2) {
        if distinct == 1 << k { format!("2^{k} full factorial") } else { format!("two-level design with {distinct} of {} combinations (fractional or irregular)", 1usize << k) }
    } else if nlev.iter().all(|&l| l == 3) && distinct == full_size {
        format!("3^{k} full factorial ({full_size} distinct settings{})", if n > distinct { format!(", {} replicated runs", n - distinct) } else { String::new() })
    } else if let (Some(a), true) = (alpha, nlev.iter().all(|&l| l == 5)) {
        format!("central composite design, α = {a:.4} (coded)")
    } else if nlev.iter().all(|&l| l == 3) {
        let axial_like = coded_rows.iter().filter(|r| r.iter().filter(|v| v.abs() > 1e-9).count() == 1).count();
        let corner = coded_rows.iter().filter(|r| r.iter().all(|v| (v.abs() - 1.0).abs() < 1e-9)).count();
        if corner == 1 << k && axial_like == 2 * k { "face-centred central composite design (α = 1)".into() } else { format!("three-level design with {distinct} of {full_size} combinations") }
    } else {
        format!("irregular design: levels per factor {nlev:?}, {distinct} distinct settings")
    };
    // model-matrix correlations and VIFs for the quadratic model in coded units
    let terms = ModelSpec::Quadratic.terms(k);
    let letters: Vec<String> = (0..k).map(|i| ((b'A' + i as u8) as char).to_string()).collect();
    let (mut max_abs_correlation, mut main_effects_orthogonal, mut vif) = (f64::NAN, false, Vec::new());
    if let Ok((x, ranges)) = model_matrix(&terms, &coded_rows, None, &letters) {
        let p = x.ncols();
        let cols: Vec<Vec<f64>> = (1..p).map(|c| x.column(c).iter().copied().collect()).collect();
        let corr = |a: &[f64], b: &[f64]| {
            let ma = a.iter().sum::<f64>() / a.len() as f64;
            let mb = b.iter().sum::<f64>() / b.len() as f64;
            let (mut sab, mut saa, mut sbb) = (0.0, 0.0, 0.0);
            for (x, y) in a.iter().zip(b) {
                sab += (x - ma) * (y - mb);
                saa += (x - ma).powi(2);
                sbb += (y - mb).powi(2);
            }
            sab / (saa * sbb).sqrt()
        };
        let mut m: f64 = 0.0;
        for a in 0..cols.len() {
            for b in a + 1..cols.len() {
                m = m.max(corr(&cols[a], &cols[b]).abs());
            }
        }
        max_abs_correlation = m;
        main_effects_orthogonal = (0..k).all(|a| (a + 1..k).all(|b| corr(&cols[a], &cols[b]).abs() < 1e-9));
        let names = crate::model::column_names(&terms, &ranges, &letters);
        let y: Vec<f64> = (0..n).map(|i| i as f64).collect();
        if let Ok(f) = fit(&x, &y, &terms, &ranges, &names, 0.95) {
            vif = f.coefficients.iter().skip(1).map(|c| (c.name.clone(), c.vif)).collect();
        }
    }
    DesignReport { runs: n, factors, design_type, alpha, center_points, replicated_settings, max_abs_correlation, main_effects_orthogonal, vif, notes }
}
