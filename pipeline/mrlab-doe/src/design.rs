//! Design generation.

use serde::{Deserialize, Serialize};

use crate::{DoeError, Result};

/// A factor with its actual range; coded units map `low -> -1`, `high -> +1`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Factor {
    /// Name (`gap`).
    pub name: String,
    /// Unit of the actual values (`mm`).
    pub unit: String,
    /// Actual value at coded -1.
    pub low: f64,
    /// Actual value at coded +1.
    pub high: f64,
}

impl Factor {
    /// A factor.
    pub fn new(name: &str, unit: &str, low: f64, high: f64) -> Self {
        Self { name: name.into(), unit: unit.into(), low, high }
    }
    /// Coded value of an actual value.
    pub fn code(&self, actual: f64) -> f64 {
        (actual - 0.5 * (self.low + self.high)) / (0.5 * (self.high - self.low))
    }
    /// Actual value of a coded value.
    pub fn actual(&self, coded: f64) -> f64 {
        0.5 * (self.low + self.high) + coded * 0.5 * (self.high - self.low)
    }
}

/// Role of a run in a design.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum PointType {
    /// Factorial (cube) point.
    Factorial,
    /// Axial (star) point.
    Axial,
    /// Centre point.
    Center,
    /// Edge mid-point (Box-Behnken) or other.
    Other,
}

/// A run table in coded units with its factors.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RunTable {
    /// Design name (`CCD, rotatable, α = 1.682`).
    pub name: String,
    /// Factors.
    pub factors: Vec<Factor>,
    /// Coded settings, one row per run, in standard order.
    pub coded: Vec<Vec<f64>>,
    /// Block of each run (1-based).
    pub block: Vec<usize>,
    /// Point type of each run.
    pub point: Vec<PointType>,
    /// Resolution of a fractional factorial, when defined.
    pub resolution: Option<usize>,
    /// Defining relation words of a fractional factorial (`I = ABCD`).
    pub defining_relation: Vec<String>,
    /// α of a CCD.
    pub alpha: Option<f64>,
}

impl RunTable {
    /// Number of runs.
    pub fn runs(&self) -> usize {
        self.coded.len()
    }

    /// Actual settings.
    pub fn actual(&self) -> Vec<Vec<f64>> {
        self.coded.iter().map(|r| r.iter().zip(&self.factors).map(|(c, f)| f.actual(*c)).collect()).collect()
    }

    /// CSV with run, block, point type, actual and coded columns.
    pub fn to_csv(&self) -> String {
        let mut s = String::from("run,block,point");
        for f in &self.factors {
            s.push_str(&format!(",{}_{}", f.name, f.unit));
        }
        for f in &self.factors {
            s.push_str(&format!(",{}_coded", f.name));
        }
        s.push('\n');
        for (i, (c, a)) in self.coded.iter().zip(self.actual()).enumerate() {
            s.push_str(&format!("{},{},{:?}", i + 1, self.block[i], self.point[i]).to_lowercase());
            for v in &a {
                s.push_str(&format!(",{}", round12(*v)));
            }
            for v in c {
                s.push_str(&format!(",{}", round12(*v)));
            }
            s.push('\n');
        }
        s
    }
}

fn round12(v: f64) -> f64 {
    (v * 1e12).round() / 1e12
}

fn letter(i: usize) -> char {
    // A..Z skipping I (reserved for the identity)
    let letters: Vec<char> = ('A'..='Z').filter(|c| *c != 'I').collect();
    letters[i % letters.len()]
}

/// Most runs a design may have: a design is a plan of experiments, and a million runs is far
/// beyond any lab's; the estimate is checked before anything is allocated.
pub const MAX_RUNS: f64 = 1e6;

/// Refuses a design of `runs` runs (computed in floating point, so 2^100 does not overflow)
/// above [`MAX_RUNS`], naming it and its size.
fn check_runs(what: &str, runs: f64, hint: &str) -> Result<()> {
    if runs > MAX_RUNS {
        return Err(DoeError::Design(format!("{what}: {runs:.3e} runs, limit {MAX_RUNS:e}; {hint}")));
    }
    Ok(())
}

fn check_factors(factors: &[Factor], min: usize) -> Result<()> {
    if factors.len() < min {
        return Err(DoeError::Design(format!("need at least {min} factors, got {}", factors.len())));
    }
    for f in factors {
        if !(f.low.is_finite() && f.high.is_finite()) {
            return Err(DoeError::Design(format!(
                "factor {}: expected finite low and high levels, found {} and {}",
                f.name, f.low, f.high
            )));
        }
        if !(f.high > f.low) {
            return Err(DoeError::Design(format!("factor {}: high ({}) must exceed low ({})", f.name, f.high, f.low)));
        }
    }
    Ok(())
}

/// Full 2^k factorial in standard (Yates) order.
pub fn full_factorial(factors: &[Factor]) -> Result<RunTable> {
    check_factors(factors, 1)?;
    let k = factors.len();
    check_runs(&format!("{k} factors full factorial"), 2f64.powi(k as i32), "use a fraction (generators)")?;
    let coded: Vec<Vec<f64>> =
        (0..1usize << k).map(|i| (0..k).map(|j| if i >> j & 1 == 1 { 1.0 } else { -1.0 }).collect()).collect();
    let n = coded.len();
    Ok(RunTable {
        name: format!("2^{k} full factorial"),
        factors: factors.to_vec(),
        coded,
        block: vec![1; n],
        point: vec![PointType::Factorial; n],
        resolution: None,
        defining_relation: Vec::new(),
        alpha: None,
    })
}

/// Letters of a word as factor indices.
fn word_indices(w: &str, k: usize) -> Result<Vec<usize>> {
    w.chars()
        .map(|c| {
            (0..k)
                .find(|&i| letter(i) == c.to_ascii_uppercase())
                .ok_or_else(|| DoeError::Design(format!("unknown factor letter '{c}' in '{w}'")))
        })
        .collect()
}

/// 2^(k-p) fractional factorial from generators such as `["D=ABC", "E=AB"]` (factor letters A,
/// B, C, ... skipping I). Reports the defining relation and the resolution (length of its
/// shortest word).
///
/// # Errors
/// Unknown letters, or a generator that defines a base factor.
pub fn fractional_factorial(factors: &[Factor], generators: &[&str]) -> Result<RunTable> {
    check_factors(factors, 2)?;
    let k = factors.len();
    let p = generators.len();
    if p >= k {
        return Err(DoeError::Design(format!("{p} generators for {k} factors")));
    }
    let base = k - p;
    check_runs(&format!("2^({k}-{p}) fractional factorial"), 2f64.powi(base as i32), "use more generators")?;
    let mut gens: Vec<(usize, Vec<usize>)> = Vec::new();
    for g in generators {
        let (lhs, rhs) =
            g.split_once('=').ok_or_else(|| DoeError::Design(format!("generator '{g}': expected e.g. D=ABC")))?;
        let t = word_indices(lhs.trim(), k)?;
        let r = word_indices(rhs.trim(), k)?;
        if t.len() != 1 || t[0] < base || r.iter().any(|&i| i >= base) {
            return Err(DoeError::Design(format!(
                "generator '{g}': the left side must be one added factor (from {}), the right side base factors",
                letter(base)
            )));
        }
        gens.push((t[0], r));
    }
    let mut coded = Vec::new();
    for i in 0..1usize << base {
        let mut row: Vec<f64> = (0..base).map(|j| if i >> j & 1 == 1 { 1.0 } else { -1.0 }).collect();
        row.resize(k, 0.0);
        for (t, r) in &gens {
            row[*t] = r.iter().map(|&j| row[j]).product();
        }
        coded.push(row);
    }
    // defining relation: products of the generator words t·r
    let words: Vec<u64> = gens.iter().map(|(t, r)| r.iter().fold(1u64 << t, |acc, j| acc ^ (1u64 << j))).collect();
    let mut relation = Vec::new();
    for mask in 1..1u32 << p {
        let w = (0..p).filter(|i| mask >> i & 1 == 1).fold(0u64, |acc, i| acc ^ words[i]);
        relation.push(w);
    }
    let resolution = relation.iter().map(|w| w.count_ones() as usize).min();
    let mut rel_words: Vec<String> =
        relation.iter().map(|w| (0..k).filter(|i| w >> i & 1 == 1).map(letter).collect()).collect();
    rel_words.sort_by(|a, b| a.len().cmp(&b.len()).then(a.cmp(b)));
    let n = coded.len();
    let roman = ["", "I", "II", "III", "IV", "V", "VI", "VII", "VIII"];
    Ok(RunTable {
        name: format!(
            "2^({k}-{p}) fractional factorial, resolution {}",
            resolution.map_or("?", |r| roman.get(r).copied().unwrap_or("?"))
        ),
        factors: factors.to_vec(),
        coded,
        block: vec![1; n],
        point: vec![PointType::Factorial; n],
        resolution,
        defining_relation: rel_words,
        alpha: None,
    })
}

/// 3^k full factorial at coded levels -1, 0, +1.
pub fn three_level_factorial(factors: &[Factor]) -> Result<RunTable> {
    check_factors(factors, 1)?;
    let k = factors.len();
    check_runs(
        &format!("{k} factors three-level factorial"),
        3f64.powi(k as i32),
        "use a central composite or Box-Behnken design",
    )?;
    let n = 3usize.pow(k as u32);
    let coded: Vec<Vec<f64>> =
        (0..n).map(|i| (0..k).map(|j| ((i / 3usize.pow(j as u32)) % 3) as f64 - 1.0).collect()).collect();
    let point = coded
        .iter()
        .map(|r| {
            if r.iter().all(|v| *v == 0.0) {
                PointType::Center
            } else if r.iter().all(|v| v.abs() == 1.0) {
                PointType::Factorial
            } else {
                PointType::Other
            }
        })
        .collect();
    Ok(RunTable {
        name: format!("3^{k} full factorial"),
        factors: factors.to_vec(),
        coded,
        block: vec![1; n],
        point,
        resolution: None,
        defining_relation: Vec::new(),
        alpha: None,
    })
}

/// Axial distance of a central composite design.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Alpha {
    /// α = F^(1/4), F = number of factorial points: constant prediction variance on spheres.
    Rotatable,
    /// α = √k: all non-centre points on a sphere.
    Spherical,
    /// α making the quadratic terms orthogonal to each other (given the centre points).
    Orthogonal,
    /// α = 1: axial points on the cube faces (three levels).
    FaceCentred,
    /// α = k^(1/4) (Design-Expert's "practical" for k > 5).
    Practical,
    /// A given value.
    Value(f64),
}

impl std::str::FromStr for Alpha {
    type Err = String;

    /// Parses `rotatable`, `spherical`, `orthogonal`, `face-centred` (`face-centered`, `face`),
    /// `practical` or a positive number.
    fn from_str(s: &str) -> std::result::Result<Self, String> {
        Ok(match s.trim().to_ascii_lowercase().as_str() {
            "rotatable" => Self::Rotatable,
            "spherical" => Self::Spherical,
            "orthogonal" => Self::Orthogonal,
            "face-centred" | "face-centered" | "face" => Self::FaceCentred,
            "practical" => Self::Practical,
            v => Self::Value(v.parse().ok().filter(|a: &f64| a.is_finite() && *a > 0.0).ok_or_else(|| {
                format!(
                    "alpha '{}': expected rotatable, spherical, orthogonal, face-centred, practical or a positive \
                        number",
                    s.trim()
                )
            })?),
        })
    }
}

/// The kinds of design `mrlab doe design` generates.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum DesignKind {
    /// Two-level full factorial ([`full_factorial`]).
    Full,
    /// Two-level fractional factorial from generators ([`fractional_factorial`]).
    Fractional,
    /// Three-level full factorial ([`three_level_factorial`]).
    ThreeLevel,
    /// Central composite design ([`ccd`]).
    Ccd,
    /// Box-Behnken design ([`box_behnken`]).
    BoxBehnken,
}

impl mrlab_core::Choice for DesignKind {
    const ALL: &'static [Self] = &[Self::Full, Self::Fractional, Self::ThreeLevel, Self::Ccd, Self::BoxBehnken];
    fn name(self) -> &'static str {
        match self {
            Self::Full => "full",
            Self::Fractional => "fractional",
            Self::ThreeLevel => "three-level",
            Self::Ccd => "ccd",
            Self::BoxBehnken => "box-behnken",
        }
    }
    fn about(self) -> &'static str {
        match self {
            Self::Full => "two-level full factorial",
            Self::Fractional => "two-level fractional factorial (--generators)",
            Self::ThreeLevel => "three-level full factorial",
            Self::Ccd => "central composite design (--alpha, --center cube,axial)",
            Self::BoxBehnken => "Box-Behnken design (--center N)",
        }
    }
}

mrlab_core::choice_display_from_str!(DesignKind);

/// Central composite design: 2^k (or fractional) cube, 2k axial points at ±α, centre points in
/// the cube and axial blocks. With `blocks` the cube and axial portions are blocks 1 and 2.
///
/// # Errors
/// Invalid factors or generators.
pub fn ccd(
    factors: &[Factor],
    alpha: Alpha,
    center_cube: usize,
    center_axial: usize,
    generators: &[&str],
    blocks: bool,
) -> Result<RunTable> {
    let cube =
        if generators.is_empty() { full_factorial(factors)? } else { fractional_factorial(factors, generators)? };
    let k = factors.len();
    let f = cube.runs() as f64;
    let n0 = (center_cube + center_axial) as f64;
    check_runs(
        &format!("{k} factors central composite"),
        f + 2.0 * k as f64 + n0,
        "use fewer center points or a fractional cube",
    )?;
    let a = match alpha {
        Alpha::Rotatable => f.powf(0.25),
        Alpha::Spherical => (k as f64).sqrt(),
        Alpha::FaceCentred => 1.0,
        Alpha::Practical => (k as f64).powf(0.25),
        Alpha::Value(v) => v,
        Alpha::Orthogonal => {
            // Myers, Montgomery & Anderson-Cook eq. (7.10): α = [F (√(F + 2k + n0) − √F)² / 4]^(1/4)
            let q = ((f + 2.0 * k as f64 + n0).sqrt() - f.sqrt()).powi(2);
            (f * q / 4.0).powf(0.25)
        }
    };
    if !(a > 0.0) {
        return Err(DoeError::Design(format!("α must be positive, got {a}")));
    }
    let mut coded = cube.coded.clone();
    let mut point = vec![PointType::Factorial; coded.len()];
    let mut block = vec![1usize; coded.len()];
    for _ in 0..center_cube {
        coded.push(vec![0.0; k]);
        point.push(PointType::Center);
        block.push(1);
    }
    let b2 = if blocks { 2 } else { 1 };
    for j in 0..k {
        for s in [-1.0, 1.0] {
            let mut r = vec![0.0; k];
            r[j] = s * a;
            coded.push(r);
            point.push(PointType::Axial);
            block.push(b2);
        }
    }
    for _ in 0..center_axial {
        coded.push(vec![0.0; k]);
        point.push(PointType::Center);
        block.push(b2);
    }
    let kind = match alpha {
        Alpha::Rotatable => "rotatable",
        Alpha::Spherical => "spherical",
        Alpha::Orthogonal => "orthogonal",
        Alpha::FaceCentred => "face-centred",
        Alpha::Practical => "practical",
        Alpha::Value(_) => "given α",
    };
    Ok(RunTable {
        name: format!("CCD ({kind}, α = {a:.4}), {} runs", coded.len()),
        factors: factors.to_vec(),
        coded,
        block,
        point,
        resolution: cube.resolution,
        defining_relation: cube.defining_relation,
        alpha: Some(a),
    })
}

/// Box-Behnken design for 3 to 5 factors: every pair of factors at ±1 with the others at 0,
/// plus centre points.
///
/// # Errors
/// Fewer than 3 or more than 5 factors.
pub fn box_behnken(factors: &[Factor], centers: usize) -> Result<RunTable> {
    check_factors(factors, 3)?;
    check_runs("Box-Behnken", centers as f64, "use fewer center points")?;
    let k = factors.len();
    if k > 5 {
        return Err(DoeError::Design(format!("Box-Behnken designs are built here for 3 to 5 factors, got {k}")));
    }
    let mut coded = Vec::new();
    for a in 0..k {
        for b in a + 1..k {
            for (sa, sb) in [(-1.0, -1.0), (1.0, -1.0), (-1.0, 1.0), (1.0, 1.0)] {
                let mut r = vec![0.0; k];
                r[a] = sa;
                r[b] = sb;
                coded.push(r);
            }
        }
    }
    let mut point = vec![PointType::Other; coded.len()];
    for _ in 0..centers {
        coded.push(vec![0.0; k]);
        point.push(PointType::Center);
    }
    let n = coded.len();
    Ok(RunTable {
        name: format!("Box-Behnken, {n} runs"),
        factors: factors.to_vec(),
        coded,
        block: vec![1; n],
        point,
        resolution: None,
        defining_relation: Vec::new(),
        alpha: None,
    })
}

/// A Latin hypercube of `n` points in the box `[lo, hi]` (McKay, Beckman & Conover 1979): per
/// factor, each of the `n` equal strata of the range holds exactly one point, placed uniformly
/// within it; strata are permuted independently per factor (Fisher-Yates) with `rng`.
pub fn latin_hypercube<R: rand::Rng + ?Sized>(lo: &[f64], hi: &[f64], n: usize, rng: &mut R) -> Vec<Vec<f64>> {
    let k = lo.len().min(hi.len());
    let mut cols: Vec<Vec<f64>> = Vec::with_capacity(k);
    for j in 0..k {
        let mut strata: Vec<usize> = (0..n).collect();
        for i in (1..n).rev() {
            let s = rng.random_range(0..=i);
            strata.swap(i, s);
        }
        cols.push(
            strata.iter().map(|&s| lo[j] + (hi[j] - lo[j]) * (s as f64 + rng.random::<f64>()) / n as f64).collect(),
        );
    }
    (0..n).map(|i| (0..k).map(|j| cols[j][i]).collect()).collect()
}

#[cfg(test)]
mod size_tests {
    use super::*;

    fn factors(k: usize) -> Vec<Factor> {
        (0..k).map(|i| Factor { name: format!("x{i}"), unit: String::new(), low: 0.0, high: 1.0 }).collect()
    }

    #[test]
    fn designs_beyond_a_million_runs_are_refused_with_their_size_before_allocating() {
        // 30 factors: 2^30 = 1.07e9 runs (26 GB of coded levels); 3^30 = 2e14
        let e = full_factorial(&factors(30)).unwrap_err().to_string();
        assert!(e.contains("30 factors full factorial: 1.074e9 runs, limit 1e6; use a fraction"), "{e}");
        assert!(three_level_factorial(&factors(30)).unwrap_err().to_string().contains("2.059e14 runs"));
        assert!(full_factorial(&factors(200)).unwrap_err().to_string().contains("runs, limit"));
        assert!(
            ccd(&factors(3), Alpha::Rotatable, 2_000_000, 0, &[], false)
                .unwrap_err()
                .to_string()
                .contains("central composite")
        );
        // the largest allowed full factorial is built
        assert_eq!(full_factorial(&factors(19)).unwrap().runs(), 1 << 19);
        // an infinite bound gave rows of NaN/inf
        let inf = [Factor { name: "a".into(), unit: String::new(), low: 0.0, high: f64::INFINITY }];
        assert!(full_factorial(&inf).unwrap_err().to_string().contains("expected finite low and high"));
    }
}

#[cfg(test)]
mod lhs_tests {
    use rand::SeedableRng as _;

    #[test]
    fn latin_hypercube_puts_one_point_in_every_stratum_of_every_factor() {
        // the defining property of a Latin hypercube: per factor, each of the n equal strata
        // of the range holds exactly one of the n points
        let (lo, hi) = (vec![500.0, 22.0, 0.1], vec![1000.0, 27.0, 1.0]);
        let n = 97;
        let pts = super::latin_hypercube(&lo, &hi, n, &mut rand_chacha::ChaCha8Rng::seed_from_u64(1));
        assert_eq!(pts.len(), n);
        for j in 0..3 {
            let mut seen = vec![0usize; n];
            for p in &pts {
                let u = (p[j] - lo[j]) / (hi[j] - lo[j]);
                assert!((0.0..1.0).contains(&u));
                seen[(u * n as f64) as usize] += 1;
            }
            assert!(seen.iter().all(|c| *c == 1), "factor {j}");
        }
    }
}
