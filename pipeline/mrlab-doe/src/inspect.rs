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
    /// α per factor of a CCD (axial distance over the factorial half-range, each from the
    /// printed levels: rounding of the levels makes them differ slightly).
    #[serde(default)]
    pub alpha_per_factor: Vec<f64>,
    /// The two-level cube of the design (its factorial points), when it is a regular fraction.
    #[serde(default)]
    pub fraction: Option<Fraction>,
}

/// A regular two-level fraction found among the factorial (cube) points.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Fraction {
    /// k in 2^(k−p).
    pub k: usize,
    /// p in 2^(k−p).
    pub p: usize,
    /// Distinct cube points.
    pub cube_runs: usize,
    /// Defining relation words with their sign (`+ABCDE`).
    pub defining_relation: Vec<String>,
    /// Generators for the added factors in terms of the base factors (`E = ABCD`).
    pub generators: Vec<String>,
    /// Resolution (the shortest word's length).
    pub resolution: usize,
}

/// Finds the fraction among the rows whose coded settings are all ±1: every word (product of
/// factor columns) that is constant over those points belongs to the defining relation.
fn find_fraction(coded_rows: &[Vec<f64>], k: usize) -> Option<Fraction> {
    if !(2..=16).contains(&k) {
        return None;
    }
    let mut cube: Vec<Vec<i8>> = coded_rows
        .iter()
        .filter(|r| r.iter().all(|v| (v.abs() - 1.0).abs() < 1e-9))
        .map(|r| r.iter().map(|v| if *v > 0.0 { 1 } else { -1 }).collect())
        .collect();
    cube.sort();
    cube.dedup();
    let n = cube.len();
    if n < 2 || !n.is_power_of_two() || n >= 1 << k {
        return None;
    }
    let p = k - n.trailing_zeros() as usize;
    let letter = |i: usize| char::from(b'A' + (i % 26) as u8);
    let word = |mask: usize| (0..k).filter(|i| mask & (1 << i) != 0).map(letter).collect::<String>();
    let mut words = Vec::new();
    for mask in 1usize..(1 << k) {
        let sign = |r: &Vec<i8>| (0..k).filter(|i| mask & (1 << i) != 0).map(|i| r[i]).product::<i8>();
        let s0 = sign(&cube[0]);
        if cube.iter().all(|r| sign(r) == s0) {
            words.push((mask, s0));
        }
    }
    // a regular fraction has exactly 2^p − 1 words
    if words.len() != (1 << p) - 1 {
        return None;
    }
    let base = k - p;
    let mut generators = Vec::new();
    for j in base..k {
        let w = words
            .iter()
            .filter(|(m, _)| m & (1 << j) != 0 && m >> base == 1 << (j - base))
            .min_by_key(|(m, _)| m.count_ones())?;
        let rhs = word(w.0 & !(1 << j));
        generators.push(format!("{} = {}{rhs}", letter(j), if w.1 < 0 { "−" } else { "" }));
    }
    let resolution = words.iter().map(|(m, _)| m.count_ones() as usize).min()?;
    let mut rel: Vec<(usize, i8)> = words;
    rel.sort_by_key(|(m, _)| (m.count_ones(), *m));
    Some(Fraction {
        k,
        p,
        cube_runs: n,
        defining_relation: rel.iter().map(|(m, s)| format!("{}{}", if *s < 0 { "−" } else { "+" }, word(*m))).collect(),
        generators,
        resolution,
    })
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
    let mut alpha_per_factor = Vec::new();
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
            alpha_per_factor.push(a);
            (mid, lv[3] - mid)
        } else {
            (mid, 0.5 * (hi - lo))
        };
        let coded: Vec<f64> = lv.iter().map(|v| (v - center) / half).collect();
        let steps: Vec<f64> = lv.windows(2).map(|w| w[1] - w[0]).collect();
        let equally_spaced = steps.iter().all(|s| close(*s, steps[0]));
        if lv.len() >= 3 && !equally_spaced && alpha.is_none() {
            notes.push(format!(
                "factor {} has {} unequally spaced levels {:?}: in coded units they are {:?}, so a 'centre' at the \
                    middle level is not the centre of the range",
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
    let middle: Vec<f64> =
        factors.iter().map(|f| if f.levels.len() % 2 == 1 { f.coded[f.levels.len() / 2] } else { f64::NAN }).collect();
    let center_points = coded_rows.iter().filter(|r| r.iter().zip(&middle).all(|(a, b)| close(*a, *b))).count();
    let distinct = groups.len();
    let nlev: Vec<usize> = factors.iter().map(|f| f.levels.len()).collect();
    let full_size: usize = nlev.iter().product();
    let design_type = if nlev.iter().all(|&l| l == 2) {
        if distinct == 1 << k {
            format!("2^{k} full factorial")
        } else {
            format!("two-level design with {distinct} of {} combinations (fractional or irregular)", 1usize << k)
        }
    } else if nlev.iter().all(|&l| l == 3) && distinct == full_size {
        format!(
            "3^{k} full factorial ({full_size} distinct settings{})",
            if n > distinct { format!(", {} replicated runs", n - distinct) } else { String::new() }
        )
    } else if let (Some(a), true) = (alpha, nlev.iter().all(|&l| l == 5)) {
        format!("central composite design, α = {a:.4} (coded)")
    } else if nlev.iter().all(|&l| l == 3) {
        let axial_like = coded_rows.iter().filter(|r| r.iter().filter(|v| v.abs() > 1e-9).count() == 1).count();
        let corner = coded_rows.iter().filter(|r| r.iter().all(|v| (v.abs() - 1.0).abs() < 1e-9)).count();
        if corner == 1 << k && axial_like == 2 * k {
            "face-centred central composite design (α = 1)".into()
        } else {
            format!("three-level design with {distinct} of {full_size} combinations")
        }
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
    let fraction = find_fraction(&coded_rows, k);
    if alpha_per_factor.len() == k {
        alpha = Some(alpha_per_factor.iter().sum::<f64>() / k as f64);
    } else {
        alpha_per_factor.clear();
    }
    let design_type = match (&fraction, alpha) {
        (Some(f), Some(a)) if nlev.iter().all(|&l| l == 5) => {
            format!(
                "central composite design on a 2^({}-{}) fraction (resolution {}, {}), α = {a:.4} (coded, mean over \
                    the factors)",
                f.k,
                f.p,
                f.resolution,
                f.generators.join(", ")
            )
        }
        (Some(f), None) if nlev.iter().all(|&l| l == 2) => format!(
            "2^({}-{}) fractional factorial, resolution {} ({})",
            f.k,
            f.p,
            f.resolution,
            f.generators.join(", ")
        ),
        _ => design_type,
    };
    DesignReport {
        runs: n,
        factors,
        design_type,
        alpha,
        center_points,
        replicated_settings,
        max_abs_correlation,
        main_effects_orthogonal,
        vif,
        notes,
        alpha_per_factor,
        fraction,
    }
}
