//! The machine-readable "published vs reproduced" schema.
//!
//! Each chapter reproduction writes a [`ChapterResults`] to `reports/results/chN.json`. Rows carry
//! stable ids: the claim ids of `published_claims.csv` (`c4.pso_tau`) and ids for reproduced table
//! cells (`t4.6.force.h`). The index page builds its scoreboard from these files.

use std::path::Path;

use serde::{Deserialize, Serialize};

use crate::{CoreError, Result, RunInfo};

/// A published value as printed in the thesis: a number, a range (`31-33`) or a bound (`<1`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum Published {
    /// A single number.
    Number {
        /// The value.
        value: f64,
    },
    /// An inclusive range.
    Range {
        /// Lower end.
        lo: f64,
        /// Upper end.
        hi: f64,
    },
    /// "less than" a bound.
    Below {
        /// The bound.
        bound: f64,
    },
    /// "greater than" a bound.
    Above {
        /// The bound.
        bound: f64,
    },
}

impl Published {
    /// Parses `4200`, `31-33`, `<1`, `>5`, `6.3e-3`. Returns `None` for anything else.
    pub fn parse(text: &str) -> Option<Self> {
        let t = text.trim();
        if let Some(b) = t.strip_prefix('<') {
            return b.trim().parse().ok().map(|bound| Self::Below { bound });
        }
        if let Some(b) = t.strip_prefix('>') {
            return b.trim().parse().ok().map(|bound| Self::Above { bound });
        }
        if let Ok(value) = t.parse::<f64>() {
            return Some(Self::Number { value });
        }
        // a range "a-b" where the '-' is not a leading sign or an exponent sign
        let bytes = t.as_bytes();
        for i in 1..bytes.len() {
            if bytes[i] == b'-' && !matches!(bytes[i - 1], b'e' | b'E') {
                let (a, b) = (t[..i].trim().parse::<f64>(), t[i + 1..].trim().parse::<f64>());
                if let (Ok(lo), Ok(hi)) = (a, b) {
                    return Some(Self::Range { lo: lo.min(hi), hi: lo.max(hi) });
                }
            }
        }
        None
    }

    /// Relative deviation of `reproduced` from the published value: `(r - p) / |p|` for numbers;
    /// zero inside a range or when a bound holds, otherwise the relative distance to the nearest
    /// end or bound.
    pub fn deviation(&self, reproduced: f64) -> f64 {
        let rel = |p: f64| if p == 0.0 { reproduced - p } else { (reproduced - p) / p.abs() };
        match *self {
            Self::Number { value } => rel(value),
            Self::Range { lo, hi } => {
                if reproduced < lo {
                    rel(lo)
                } else if reproduced > hi {
                    rel(hi)
                } else {
                    0.0
                }
            }
            Self::Below { bound } => {
                if reproduced < bound {
                    0.0
                } else {
                    rel(bound)
                }
            }
            Self::Above { bound } => {
                if reproduced > bound {
                    0.0
                } else {
                    rel(bound)
                }
            }
        }
    }
}

/// How a published number fared, and what kind of agreement a match is.
///
/// A match within tolerance is one of three different statements, and the reports count them
/// separately: [`Reproduced`](Self::Reproduced) (recomputed from the thesis's inputs or from
/// independent data), [`Consistent`](Self::Consistent) (the thesis agrees with itself: one
/// printed number against another, or a refit of data that mrlab reconstructed from the thesis's
/// own numbers), [`Verified`](Self::Verified) (mrlab's own machinery checked against what it was
/// given, such as a road generator returning its PSD level).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize, PartialOrd, Ord)]
#[serde(rename_all = "snake_case")]
pub enum Verdict {
    /// Recomputed from the thesis's inputs or from independent data, within the tolerance.
    Reproduced,
    /// Within the tolerance, but only the thesis checked against itself (table vs table, text vs
    /// figure, or a refit of data reconstructed from its own numbers): not a confirmation.
    Consistent,
    /// mrlab's own machinery checked against the values it was given (a self-check).
    Verified,
    /// Computed, but outside the tolerance; the row's `reason` explains what differs.
    Deviates,
    /// The 95 % interval of the reproduced value straddles the tolerance band: the data cannot
    /// decide.
    Inconclusive,
    /// Cannot be computed from what was published (data not released, ill-defined claim);
    /// the row's `reason` says why.
    NotReproducible,
    /// The chapter has not been built yet.
    NotYetReproduced,
}

impl Verdict {
    /// Every verdict, in report order.
    pub const ALL: [Self; 7] = [
        Self::Reproduced,
        Self::Consistent,
        Self::Verified,
        Self::Deviates,
        Self::Inconclusive,
        Self::NotReproducible,
        Self::NotYetReproduced,
    ];

    /// Text shown in reports.
    pub fn label(self) -> &'static str {
        match self {
            Self::Reproduced => "reproduced",
            Self::Consistent => "consistent",
            Self::Verified => "verified",
            Self::Deviates => "deviates",
            Self::Inconclusive => "inconclusive",
            Self::NotReproducible => "not reproducible",
            Self::NotYetReproduced => "not yet reproduced",
        }
    }

    /// One sentence saying what the verdict means (legends of the reports).
    pub fn meaning(self) -> &'static str {
        match self {
            Self::Reproduced => "recomputed from the thesis's inputs or independent data, within the tolerance",
            Self::Consistent => {
                "within the tolerance, but the thesis checked against itself (table vs table, or a refit of data \
                    reconstructed from its own numbers): not a confirmation"
            }
            Self::Verified => "mrlab's own machinery checked against the values it was given",
            Self::Deviates => "computed, outside the tolerance; the reason says what differs",
            Self::Inconclusive => {
                "the 95 % interval of the reproduced value straddles the tolerance: the data cannot decide"
            }
            Self::NotReproducible => "cannot be computed from what was published; the reason says why",
            Self::NotYetReproduced => "the chapter is not built yet",
        }
    }
}

/// Counts of rows per verdict, in [`Verdict::ALL`] order.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct Tally(pub [usize; 7]);

impl Tally {
    /// Counts `rows`.
    pub fn of<'a>(rows: impl IntoIterator<Item = &'a ResultRow>) -> Self {
        let mut t = [0; 7];
        for r in rows {
            t[r.verdict as usize] += 1;
        }
        Self(t)
    }
    /// Rows with verdict `v`.
    pub fn get(&self, v: Verdict) -> usize {
        self.0[v as usize]
    }
    /// All rows.
    pub fn total(&self) -> usize {
        self.0.iter().sum()
    }
    /// `"3 reproduced, 1 consistent, 2 deviate"`: the non-zero counts in report order.
    pub fn summary(&self) -> String {
        let parts: Vec<String> = Verdict::ALL
            .iter()
            .filter(|v| self.get(**v) > 0)
            .map(|v| format!("{} {}", self.get(*v), v.label()))
            .collect();
        if parts.is_empty() { "none".to_owned() } else { parts.join(", ") }
    }
}

/// What kind of agreement a within-tolerance match is (see [`Verdict`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Agreement {
    /// Independent recomputation.
    Reproduced,
    /// The thesis against itself.
    Consistent,
    /// A self-check of mrlab's machinery.
    Verified,
}

impl Agreement {
    fn verdict(self) -> Verdict {
        match self {
            Self::Reproduced => Verdict::Reproduced,
            Self::Consistent => Verdict::Consistent,
            Self::Verified => Verdict::Verified,
        }
    }
}

/// Half a unit of the last printed digit of `text`, relative to its value: the tolerance that
/// the printed precision implies (`1.92` -> 0.005 / 1.92). `None` for non-numbers and zero.
pub fn printed_precision_rel(text: &str) -> Option<f64> {
    let t = text.trim().trim_start_matches(['<', '>']).trim();
    let v: f64 = t.parse().ok()?;
    if v == 0.0 {
        return None;
    }
    let mantissa = t.split(['e', 'E']).next().unwrap_or(t);
    let exp: i32 = t.split(['e', 'E']).nth(1).and_then(|e| e.parse().ok()).unwrap_or(0);
    let decimals = mantissa.split_once('.').map_or(0, |(_, d)| d.len()) as i32;
    Some(0.5 * 10f64.powi(exp - decimals) / v.abs())
}

/// One compared number.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ResultRow {
    /// Stable id (`c4.pso_tau`, `t4.6.force.h`).
    pub id: String,
    /// Thesis chapter.
    pub chapter: u32,
    /// Thesis section or table (`4.8.2`, `Table 4.10`).
    pub section: String,
    /// What is compared.
    pub quantity: String,
    /// Unit of both values, as the thesis prints it.
    pub unit: String,
    /// Conditions (gap, current, road class...).
    pub condition: String,
    /// The published value exactly as printed.
    pub published_text: String,
    /// The reproduced value (in `unit`), when computed.
    pub reproduced: Option<f64>,
    /// Relative deviation (see [`Published::deviation`]).
    pub deviation_rel: Option<f64>,
    /// Relative tolerance used for the verdict.
    pub tolerance_rel: Option<f64>,
    /// The verdict.
    pub verdict: Verdict,
    /// Why: how it was computed, what differs, or why it cannot be computed.
    pub reason: String,
    /// Anchor of the report section that explains the row (`ch4.html#pso`).
    pub link: String,
    /// 95 % interval of the reproduced value, where the method gives one.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub interval: Option<(f64, f64)>,
}

impl ResultRow {
    /// Judges a reproduced value against the published text with a relative tolerance; a match
    /// is an independent reproduction ([`Agreement::Reproduced`]). See [`Self::judged_as`].
    #[allow(clippy::too_many_arguments)]
    pub fn judged(
        id: &str,
        chapter: u32,
        section: &str,
        quantity: &str,
        unit: &str,
        condition: &str,
        published_text: &str,
        reproduced: f64,
        tolerance_rel: f64,
        reason: impl Into<String>,
        link: &str,
    ) -> Self {
        Self::judged_as(
            Agreement::Reproduced,
            id,
            chapter,
            section,
            quantity,
            unit,
            condition,
            published_text,
            reproduced,
            tolerance_rel,
            reason,
            link,
        )
    }

    /// Judges a reproduced value against the published text with a relative tolerance; a match
    /// gets the verdict of `agreement`, a miss [`Verdict::Deviates`].
    ///
    /// The tolerance should reflect the printed precision and the method (state it in `reason`).
    #[allow(clippy::too_many_arguments)]
    pub fn judged_as(
        agreement: Agreement,
        id: &str,
        chapter: u32,
        section: &str,
        quantity: &str,
        unit: &str,
        condition: &str,
        published_text: &str,
        reproduced: f64,
        tolerance_rel: f64,
        reason: impl Into<String>,
        link: &str,
    ) -> Self {
        let published = Published::parse(published_text);
        let deviation_rel = published.as_ref().map(|p| p.deviation(reproduced));
        let verdict = match deviation_rel {
            Some(d) if reproduced.is_finite() && d.abs() <= tolerance_rel => agreement.verdict(),
            Some(_) => Verdict::Deviates,
            None => Verdict::NotReproducible,
        };
        Self {
            id: id.to_owned(),
            chapter,
            section: section.to_owned(),
            quantity: quantity.to_owned(),
            unit: unit.to_owned(),
            condition: condition.to_owned(),
            published_text: published_text.to_owned(),
            reproduced: Some(reproduced),
            deviation_rel,
            tolerance_rel: Some(tolerance_rel),
            verdict,
            reason: reason.into(),
            link: link.to_owned(),
            interval: None,
        }
    }

    /// Attaches the 95 % interval `(lo, hi)` of the reproduced value and re-judges: when the
    /// interval reaches both inside and outside the tolerance band around the published value,
    /// the verdict becomes [`Verdict::Inconclusive`] (a match or a miss that the data cannot
    /// decide).
    #[must_use]
    pub fn with_interval(mut self, lo: f64, hi: f64) -> Self {
        self.interval = Some((lo.min(hi), lo.max(hi)));
        if let (Some(p), Some(tol)) = (Published::parse(&self.published_text), self.tolerance_rel) {
            let (dlo, dhi) = (p.deviation(lo.min(hi)), p.deviation(lo.max(hi)));
            let inside = |d: f64| d.abs() <= tol;
            // the interval crosses the band edge: one end in, one out, or it spans the band
            let straddles = inside(dlo) != inside(dhi) || (dlo < -tol && dhi > tol);
            if straddles
                && matches!(
                    self.verdict,
                    Verdict::Reproduced | Verdict::Consistent | Verdict::Verified | Verdict::Deviates
                )
            {
                self.verdict = Verdict::Inconclusive;
            }
        }
        self
    }

    /// A row that cannot be computed, with the reason.
    pub fn not_reproducible(claim: &Claim, reason: impl Into<String>, link: &str) -> Self {
        Self {
            id: claim.id.clone(),
            chapter: claim.chapter,
            section: claim.section.clone(),
            quantity: claim.quantity.clone(),
            unit: claim.unit.clone(),
            condition: claim.condition.clone(),
            published_text: claim.value.clone(),
            reproduced: None,
            deviation_rel: None,
            tolerance_rel: None,
            verdict: Verdict::NotReproducible,
            reason: reason.into(),
            link: link.to_owned(),
            interval: None,
        }
    }

    /// Builds a judged row for a claim of `published_claims.csv` (an independent reproduction
    /// when it matches; see [`Self::for_claim_as`]).
    pub fn for_claim(
        claim: &Claim,
        reproduced: f64,
        tolerance_rel: f64,
        reason: impl Into<String>,
        link: &str,
    ) -> Self {
        Self::for_claim_as(Agreement::Reproduced, claim, reproduced, tolerance_rel, reason, link)
    }

    /// Builds a judged row for a claim with the given kind of agreement.
    pub fn for_claim_as(
        agreement: Agreement,
        claim: &Claim,
        reproduced: f64,
        tolerance_rel: f64,
        reason: impl Into<String>,
        link: &str,
    ) -> Self {
        Self::judged_as(
            agreement,
            &claim.id,
            claim.chapter,
            &claim.section,
            &claim.quantity,
            &claim.unit,
            &claim.condition,
            &claim.value,
            reproduced,
            tolerance_rel,
            reason,
            link,
        )
    }
}

/// A dataset a chapter used, for the provenance footer.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct DatasetRef {
    /// Catalog id.
    pub id: String,
    /// Path relative to the repository root.
    pub path: String,
    /// SHA-256 of the file.
    pub sha256: String,
}

/// Everything a chapter reproduced, as written to `reports/results/chN.json`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ChapterResults {
    /// Chapter number.
    pub chapter: u32,
    /// Chapter title.
    pub title: String,
    /// All compared rows, claims first, then table cells, in a stable order.
    pub rows: Vec<ResultRow>,
    /// Inputs used.
    pub datasets: Vec<DatasetRef>,
    /// Parameters (seeds, tolerances, settings) as `name = value` pairs, sorted.
    pub parameters: Vec<(String, String)>,
    /// mrlab version and commit.
    pub run: RunInfo,
}

impl ChapterResults {
    /// Reads a results file.
    ///
    /// # Errors
    /// I/O failure or malformed JSON.
    pub fn read(path: &Path) -> Result<Self> {
        let text = std::fs::read_to_string(path).map_err(|e| CoreError::io("reading", path, e))?;
        let r: Self = serde_json::from_str(&text)
            .map_err(|e| CoreError::Json { path: path.to_path_buf(), message: e.to_string() })?;
        // a file mrlab wrote is checked like any input: `chN.json` holds chapter N, once per id
        let named = path
            .file_stem()
            .and_then(|s| s.to_str())
            .and_then(|s| s.strip_prefix("ch"))
            .and_then(|n| n.parse::<u32>().ok());
        if let Some(n) = named
            && n != r.chapter
        {
            return Err(CoreError::Json {
                path: path.to_path_buf(),
                message: format!("field 'chapter': expected {n} (the file's name), found {}", r.chapter),
            });
        }
        let mut ids: Vec<&str> = r.rows.iter().map(|row| row.id.as_str()).collect();
        ids.sort_unstable();
        if let Some(w) = ids.windows(2).find(|w| w[0] == w[1]) {
            return Err(CoreError::Json {
                path: path.to_path_buf(),
                message: format!("rows: id '{}' appears twice", w[0]),
            });
        }
        Ok(r)
    }

    /// Serialises to pretty JSON with a trailing newline (deterministic: no timestamps).
    pub fn to_json(&self) -> String {
        let mut s = serde_json::to_string_pretty(self).unwrap_or_default();
        s.push('\n');
        s
    }

    /// Counts rows per verdict.
    pub fn tally(&self) -> Tally {
        Tally::of(&self.rows)
    }
}

/// One row of `published_claims.csv`.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct Claim {
    /// Stable id (`c4.max_tau_25`).
    pub id: String,
    /// Chapter number.
    pub chapter: u32,
    /// Section, table or `abstract`.
    pub section: String,
    /// What the number is.
    pub quantity: String,
    /// The number as printed (`4200`, `31-33`, `<1`).
    pub value: String,
    /// Unit as printed.
    pub unit: String,
    /// Conditions as printed.
    pub condition: String,
}

/// Reads `published_claims.csv` (header `id,chapter,section,quantity,value,unit,condition`).
///
/// # Errors
/// I/O failure, a wrong header, or a row with the wrong number of fields (the error names the
/// line).
pub fn read_claims(path: &Path) -> Result<Vec<Claim>> {
    let text = std::fs::read_to_string(path).map_err(|e| CoreError::io("reading", path, e))?;
    let bad = |line: usize, message: String| CoreError::Catalog {
        path: path.to_path_buf(),
        message: format!("line {line}: {message}"),
    };
    let mut lines = text.lines().enumerate().filter(|(_, l)| !l.trim().is_empty() && !l.starts_with('#'));
    let Some((_, header)) = lines.next() else {
        return Err(bad(1, "empty file, expected a header row".into()));
    };
    let expected = ["id", "chapter", "section", "quantity", "value", "unit", "condition"];
    if split_csv_line(header) != expected {
        return Err(bad(1, format!("expected header '{}'", expected.join(","))));
    }
    let mut out = Vec::new();
    for (i, line) in lines {
        let f = split_csv_line(line);
        if f.len() != expected.len() {
            return Err(bad(i + 1, format!("expected {} fields, found {}", expected.len(), f.len())));
        }
        let chapter = f[1]
            .trim()
            .parse()
            .map_err(|_| bad(i + 1, format!("column 2: expected a chapter number, found '{}'", f[1])))?;
        out.push(Claim {
            id: f[0].clone(),
            chapter,
            section: f[2].clone(),
            quantity: f[3].clone(),
            value: f[4].clone(),
            unit: f[5].clone(),
            condition: f[6].clone(),
        });
    }
    Ok(out)
}

/// Splits one RFC 4180 CSV line (comma separated, `"` quoting with `""` escapes).
pub fn split_csv_line(line: &str) -> Vec<String> {
    let mut out = Vec::new();
    let mut cur = String::new();
    let mut quoted = false;
    let mut chars = line.trim_end_matches(['\r', '\n']).chars().peekable();
    while let Some(c) = chars.next() {
        match (c, quoted) {
            ('"', true) if chars.peek() == Some(&'"') => {
                cur.push('"');
                chars.next();
            }
            ('"', true) => quoted = false,
            ('"', false) if cur.is_empty() => quoted = true,
            (',', false) => out.push(std::mem::take(&mut cur)),
            (c, _) => cur.push(c),
        }
    }
    out.push(cur);
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_results_file_names_its_chapter() {
        let dir = std::env::temp_dir().join(format!("mrlab-results-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let body = |n: u32| {
            format!(
                "{{\"chapter\": {n}, \"title\": \"t\", \"rows\": [], \"datasets\": [], \"parameters\": [], \"run\": \
                    {{\"mrlab_version\": \"0\", \"git_commit\": \"x\"}}}}"
            )
        };
        std::fs::write(dir.join("ch5.json"), body(5)).unwrap();
        assert_eq!(ChapterResults::read(&dir.join("ch5.json")).unwrap().chapter, 5);
        std::fs::write(dir.join("ch5.json"), body(4)).unwrap();
        let e = ChapterResults::read(&dir.join("ch5.json")).expect_err("edited chapter").to_string();
        assert!(e.contains("field 'chapter': expected 5 (the file's name), found 4"), "{e}");
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn published_forms_parse() {
        assert_eq!(Published::parse("4200"), Some(Published::Number { value: 4200.0 }));
        assert_eq!(Published::parse("31-33"), Some(Published::Range { lo: 31.0, hi: 33.0 }));
        assert_eq!(Published::parse("<1"), Some(Published::Below { bound: 1.0 }));
        assert_eq!(Published::parse("6.3e-3"), Some(Published::Number { value: 6.3e-3 }));
        assert_eq!(Published::parse("-2.5"), Some(Published::Number { value: -2.5 }));
        assert_eq!(Published::parse("B-H curve"), None);
    }

    #[test]
    fn deviation_and_verdict() {
        let p = Published::Number { value: 200.0 };
        assert!((p.deviation(210.0) - 0.05).abs() < 1e-15);
        let r = Published::Range { lo: 31.0, hi: 33.0 };
        assert_eq!(r.deviation(32.0), 0.0);
        assert!((r.deviation(34.65) - 0.05).abs() < 1e-12);
        let row = ResultRow::judged("x", 4, "s", "q", "Pa", "", "100", 104.0, 0.05, "", "");
        assert_eq!(row.verdict, Verdict::Reproduced);
        let row = ResultRow::judged("x", 4, "s", "q", "Pa", "", "100", 106.0, 0.05, "", "");
        assert_eq!(row.verdict, Verdict::Deviates);
        let row = ResultRow::judged_as(Agreement::Consistent, "x", 4, "s", "q", "Pa", "", "100", 104.0, 0.05, "", "");
        assert_eq!(row.verdict, Verdict::Consistent);
    }

    #[test]
    fn intervals_that_straddle_the_band_are_inconclusive() {
        // 1.68 +- 0.64 against 1.6 +- 10 %: the interval reaches 1.04..2.32, both in and out
        let row = ResultRow::judged("x", 8, "s", "q", "Hz", "", "1.6", 1.68, 0.10, "", "").with_interval(1.04, 2.32);
        assert_eq!(row.verdict, Verdict::Inconclusive);
        // a tight interval inside the band keeps the match
        let row = ResultRow::judged("x", 8, "s", "q", "Hz", "", "1.6", 1.62, 0.10, "", "").with_interval(1.60, 1.64);
        assert_eq!(row.verdict, Verdict::Reproduced);
        // a tight interval outside the band keeps the miss
        let row = ResultRow::judged("x", 8, "s", "q", "Hz", "", "1.6", 2.0, 0.10, "", "").with_interval(1.95, 2.05);
        assert_eq!(row.verdict, Verdict::Deviates);
    }

    #[test]
    fn printed_precision() {
        // 1.92: half a unit of the second decimal
        assert!((printed_precision_rel("1.92").unwrap_or(0.0) - 0.005 / 1.92).abs() < 1e-15);
        assert!((printed_precision_rel("4200").unwrap_or(0.0) - 0.5 / 4200.0).abs() < 1e-15);
        assert!((printed_precision_rel("6.3e-3").unwrap_or(0.0) - 0.05e-3 / 6.3e-3).abs() < 1e-12);
        assert_eq!(printed_precision_rel("abc"), None);
    }

    #[test]
    fn csv_quoting() {
        assert_eq!(split_csv_line(r#"a,"b,c","d""e",f"#), vec!["a", "b,c", "d\"e", "f"]);
    }
}
