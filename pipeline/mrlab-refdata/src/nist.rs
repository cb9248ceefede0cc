//! NIST StRD `.dat` files: data and certified values.

use std::path::Path;

use crate::RefError;

/// A certified parameter.
#[derive(Debug, Clone, PartialEq)]
pub struct CertifiedParam {
    /// Name as printed (`b1`, `B0`).
    pub name: String,
    /// Certified estimate.
    pub value: f64,
    /// Certified standard deviation of the estimate.
    pub sd: f64,
    /// Starting values (nonlinear problems only): start 1 and start 2.
    pub starts: Option<(f64, f64)>,
}

/// A row of a certified ANOVA table.
#[derive(Debug, Clone, PartialEq)]
pub struct AnovaRow {
    /// Source (`Regression`, `Residual`, `Between`, `Within`).
    pub source: String,
    /// Degrees of freedom.
    pub df: f64,
    /// Sum of squares.
    pub ss: f64,
    /// Mean square.
    pub ms: f64,
    /// F statistic (only on the first row).
    pub f: Option<f64>,
}

/// One NIST StRD dataset.
#[derive(Debug, Clone, PartialEq)]
pub struct Dataset {
    /// Dataset name (`Misra1a`).
    pub name: String,
    /// Data rows as printed (`y x1 x2 ...` for regression; `group response` for ANOVA).
    pub rows: Vec<Vec<f64>>,
    /// The same rows as the decimal strings printed in the file.
    pub raw_rows: Vec<Vec<String>>,
    /// Certified parameters (regression problems).
    pub params: Vec<CertifiedParam>,
    /// Certified residual standard deviation.
    pub residual_sd: Option<f64>,
    /// Certified R².
    pub r_squared: Option<f64>,
    /// Certified residual sum of squares (nonlinear problems).
    pub rss: Option<f64>,
    /// Certified ANOVA rows.
    pub anova: Vec<AnovaRow>,
}

fn nums(s: &str) -> Vec<f64> {
    s.split_whitespace().filter_map(|t| t.parse::<f64>().ok()).collect()
}

impl Dataset {
    /// Reads a `.dat` file.
    ///
    /// # Errors
    /// [`RefError`] when the file is unreadable or lacks a data section.
    pub fn read(path: &Path) -> Result<Self, RefError> {
        let p = path.display().to_string();
        let text = std::fs::read_to_string(path).map_err(|e| RefError::Io { path: p.clone(), source: e })?;
        let name = path.file_stem().map(|s| s.to_string_lossy().into_owned()).unwrap_or_default();
        let lines: Vec<&str> = text.lines().collect();
        // the data section starts after the last "Data:" line
        let data_start = lines
            .iter()
            .rposition(|l| l.trim_start().starts_with("Data:"))
            .ok_or_else(|| RefError::Format { path: p.clone(), message: "no Data: section".into() })?;
        let rows: Vec<Vec<f64>> = lines[data_start + 1..].iter().map(|l| nums(l)).filter(|v| !v.is_empty()).collect();
        let raw_rows: Vec<Vec<String>> = lines[data_start + 1..]
            .iter()
            .map(|l| l.split_whitespace().filter(|t| t.parse::<f64>().is_ok()).map(str::to_owned).collect::<Vec<_>>())
            .filter(|v| !v.is_empty())
            .collect();
        let mut params = Vec::new();
        let mut residual_sd = None;
        let mut r_squared = None;
        let mut rss = None;
        let mut anova = Vec::new();
        let mut after_residual = false;
        for l in &lines[..data_start] {
            let t = l.trim();
            let first = t.split_whitespace().next().unwrap_or("");
            // nonlinear: "b1 =   500   250   2.38E+02  2.70E+00"
            if first.len() >= 2
                && first.starts_with('b')
                && first[1..].chars().all(|c| c.is_ascii_digit())
                && t.contains('=')
            {
                let v = nums(t.split_once('=').map_or("", |x| x.1));
                if v.len() == 4 {
                    params.push(CertifiedParam {
                        name: first.into(),
                        value: v[2],
                        sd: v[3],
                        starts: Some((v[0], v[1])),
                    });
                }
                continue;
            }
            // linear: "B0   -0.26   0.23"
            if first.len() >= 2 && first.starts_with('B') && first[1..].chars().all(|c| c.is_ascii_digit()) {
                let v = nums(&t[first.len()..]);
                if v.len() == 2 {
                    params.push(CertifiedParam { name: first.into(), value: v[0], sd: v[1], starts: None });
                }
                continue;
            }
            if let Some(rest) = t.strip_prefix("Residual Sum of Squares:") {
                rss = nums(rest).first().copied();
            } else if let Some(rest) = t.strip_prefix("Residual Standard Deviation:") {
                residual_sd = nums(rest).first().copied();
            } else if t == "Residual" || t.starts_with("Certified Residual") {
                after_residual = true;
            } else if after_residual && t.starts_with("Standard Deviation") {
                residual_sd = nums(t).first().copied();
                after_residual = false;
            } else if let Some(rest) = t.strip_prefix("R-Squared").or_else(|| t.strip_prefix("Certified R-Squared")) {
                r_squared = nums(rest).first().copied();
            } else if ["Regression", "Residual", "Between", "Within"].iter().any(|k| t.starts_with(k)) {
                let v = nums(t);
                let src: String =
                    t.split_whitespace().take_while(|w| w.parse::<f64>().is_err()).collect::<Vec<_>>().join(" ");
                if v.len() >= 3 {
                    anova.push(AnovaRow { source: src, df: v[0], ss: v[1], ms: v[2], f: v.get(3).copied() });
                } else if v.len() == 2 && t.contains("Infinity") {
                    anova.push(AnovaRow { source: src, df: v[0], ss: v[1], ms: f64::NAN, f: Some(f64::INFINITY) });
                }
            }
        }
        // "Regression 5 18814317208116.7 3762863441623.33 Infinity": ms parsed, F infinite
        for r in &mut anova {
            if r.source == "Regression" && r.f.is_none() {
                r.f = Some(f64::INFINITY);
            }
        }
        if rows.is_empty() {
            return Err(RefError::Format { path: p, message: "empty data section".into() });
        }
        Ok(Self { name, rows, raw_rows, params, residual_sd, r_squared, rss, anova })
    }

    /// Column `k` minus its first value, the subtraction done exactly in decimal before the
    /// conversion to `f64`. NIST's hardest ANOVA sets (SmLs07-09 style, e.g. values
    /// `1000000000000.4`) are not representable in binary; centring them exactly first keeps the
    /// certified digits (sums of squares are shift invariant).
    pub fn column_shifted(&self, k: usize) -> Vec<f64> {
        let parse = |s: &str| -> Option<(i128, u32)> {
            let (neg, t) = s.strip_prefix('-').map_or((false, s), |r| (true, r));
            if t.contains(['e', 'E']) {
                return None;
            }
            let (ip, fp) = t.split_once('.').unwrap_or((t, ""));
            let m: i128 = format!("{ip}{fp}").parse().ok()?;
            Some((if neg { -m } else { m }, fp.len() as u32))
        };
        let vals: Vec<Option<(i128, u32)>> = self.raw_rows.iter().map(|r| r.get(k).and_then(|s| parse(s))).collect();
        let scale = vals.iter().flatten().map(|v| v.1).max().unwrap_or(0);
        if vals.iter().any(Option::is_none) || scale > 30 {
            let c = self.column(k);
            let first = c.first().copied().unwrap_or(0.0);
            return c.iter().map(|v| v - first).collect();
        }
        let aligned: Vec<i128> = vals.iter().flatten().map(|(m, s)| m * 10i128.pow(scale - s)).collect();
        let first = aligned.first().copied().unwrap_or(0);
        aligned.iter().map(|m| (m - first) as f64 / 10f64.powi(scale as i32)).collect()
    }

    /// Column `k` of the data rows.
    pub fn column(&self, k: usize) -> Vec<f64> {
        self.rows.iter().map(|r| r.get(k).copied().unwrap_or(f64::NAN)).collect()
    }
}

/// Number of agreeing significant digits between a computed and a certified value, as NIST's
/// log relative error `LRE = -log10(|x - c| / |c|)` (or `-log10|x|` when `c = 0`), capped at 15.
pub fn lre(x: f64, certified: f64) -> f64 {
    let e = if certified == 0.0 { x.abs() } else { (x - certified).abs() / certified.abs() };
    if e == 0.0 { 15.0 } else { (-e.log10()).min(15.0) }
}
