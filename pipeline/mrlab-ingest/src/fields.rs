//! Splitting lines into fields and turning header + unit information into typed columns.

use mrlab_core::units::{UnitConversion, parse_unit};

use crate::error::{Loc, Result, quote};
use crate::model::{Column, Quantity, canonical_name};
use crate::text::{Cell, NumberFormat, parse_cell};

/// Longest line accepted (bytes). Longer lines are almost always a file without line breaks
/// (binary, or a wrong line terminator) and would make error messages useless.
pub(crate) const MAX_LINE_BYTES: usize = 1 << 20;

/// Field delimiter of a delimited text file.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Delimiter {
    /// `\t`
    Tab,
    /// `,`
    Comma,
    /// `;`
    Semicolon,
    /// Runs of spaces or tabs.
    Whitespace,
}

impl Delimiter {
    pub(crate) fn name(self) -> &'static str {
        match self {
            Self::Tab => "tab",
            Self::Comma => "','",
            Self::Semicolon => "';'",
            Self::Whitespace => "whitespace",
        }
    }

    /// Splits a line. Quoted fields (`"a,b"`) are honoured for comma and semicolon.
    pub(crate) fn split(self, line: &str) -> Vec<&str> {
        match self {
            Self::Whitespace => line.split_whitespace().collect(),
            Self::Tab => line.split('\t').collect(),
            Self::Comma | Self::Semicolon => {
                let d = if self == Self::Comma { b',' } else { b';' };
                split_quoted(line, d)
            }
        }
    }

    /// Guesses the delimiter of a header line: the most frequent of tab, `;`, `,`.
    pub(crate) fn guess(header: &str) -> Option<Self> {
        let count = |c: char| header.matches(c).count();
        let cands = [(Self::Tab, count('\t')), (Self::Semicolon, count(';')), (Self::Comma, count(','))];
        cands.iter().filter(|c| c.1 > 0).max_by_key(|c| c.1).map(|c| c.0)
    }
}

fn split_quoted(line: &str, d: u8) -> Vec<&str> {
    let b = line.as_bytes();
    let mut out = Vec::new();
    let mut start = 0;
    let mut quoted = false;
    for (i, &c) in b.iter().enumerate() {
        if c == b'"' {
            quoted = !quoted;
        } else if c == d && !quoted {
            out.push(line[start..i].trim_matches('"'));
            start = i + 1;
        }
    }
    out.push(line[start..].trim_matches('"'));
    out
}

/// Checks the length of a line.
pub(crate) fn check_line_len(loc: &Loc<'_>, line_no: usize, line: &str) -> Result<()> {
    if line.len() > MAX_LINE_BYTES {
        return Err(loc.err(
            line_no,
            1,
            format!("lines shorter than {} bytes", MAX_LINE_BYTES),
            format!("a line of {} bytes (missing line breaks, or not a text table?)", line.len()),
        ));
    }
    Ok(())
}

/// Definition of a numeric column resolved from a header (and units row).
#[derive(Debug, Clone)]
pub(crate) struct ColDef {
    pub source_name: String,
    pub source_unit: String,
    pub quantity: Quantity,
    pub conv: UnitConversion,
}

impl ColDef {
    /// Resolves a header name and unit string. The unit may be empty (dimensionless or unknown).
    pub(crate) fn resolve(loc: &Loc<'_>, line: usize, column: usize, name: &str, unit: &str) -> Result<Self> {
        let conv = parse_unit(unit).map_err(|e| {
            loc.err(
                line,
                column,
                format!("a known unit for column {}", quote(name)),
                match e {
                    mrlab_core::CoreError::UnknownUnit { unit, .. } => format!("unknown unit {}", quote(&unit)),
                    other => other.to_string(),
                },
            )
        })?;
        let mut quantity = Quantity::from_header(name);
        if quantity != Quantity::Other && quantity.si_unit() != conv.si_unit && conv.si_unit != "1" {
            // header says "force" but the unit is volts, etc.: keep it, under its own name
            quantity = Quantity::Other;
        }
        if conv.si_unit == "1"
            && !matches!(quantity, Quantity::Strain | Quantity::PointNumber | Quantity::Other)
            && !unit.trim().is_empty()
        {
            quantity = Quantity::Other;
        }
        Ok(Self { source_name: name.trim().to_owned(), source_unit: unit.trim().to_owned(), quantity, conv })
    }

    /// The SI unit of the stored values.
    pub(crate) fn si_unit(&self) -> &'static str {
        if self.quantity != Quantity::Other && self.conv.si_unit == "1" && self.source_unit.is_empty() {
            // unit missing in the source: values are stored as given, unit unknown
            "1"
        } else {
            self.conv.si_unit
        }
    }

    pub(crate) fn into_column(self, values: Vec<f64>, taken: &[String]) -> Column {
        let unit = self.si_unit().to_owned();
        let mut stem_source = self.source_name.clone();
        if self.source_unit.trim_matches(['[', ']', '(', ')']) == "%" {
            // `particle_pct` stored as a fraction is named `particle_frac`
            let lower = stem_source.to_lowercase();
            if let Some(s) = lower.strip_suffix("_pct").or_else(|| lower.strip_suffix(" pct")) {
                stem_source = format!("{s}_frac");
            } else {
                stem_source.push_str("_frac");
            }
        }
        let name = canonical_name(self.quantity, &stem_source, &unit, taken);
        Column {
            name,
            quantity: self.quantity,
            unit,
            source_name: self.source_name,
            source_unit: self.source_unit,
            scale: self.conv.factor,
            offset: self.conv.offset,
            values,
        }
    }
}

/// Parses one numeric field, converting the error into a located parse error.
pub(crate) fn number(
    loc: &Loc<'_>,
    line: usize,
    column: usize,
    col_name: &str,
    raw: &str,
    fmt: NumberFormat,
    allow_empty: bool,
) -> Result<f64> {
    match parse_cell(raw, fmt) {
        Ok(Cell::Number(v)) => Ok(v),
        Ok(Cell::Empty) if allow_empty => Ok(f64::NAN),
        Ok(Cell::Empty) => {
            Err(loc.err(line, column, format!("a number in column {}", quote(col_name)), "an empty cell"))
        }
        Err(expected) => Err(loc.err(line, column, format!("{expected} in column {}", quote(col_name)), quote(raw))),
    }
}

/// Checks that a time-like column strictly increases; names the first offending row.
pub(crate) fn check_increasing(
    loc: &Loc<'_>,
    values: &[f64],
    line_of_row: impl Fn(usize) -> usize,
    column: usize,
    name: &str,
) -> Result<()> {
    for i in 1..values.len() {
        let (a, b) = (values[i - 1], values[i]);
        if a.is_nan() || b.is_nan() {
            continue;
        }
        if b <= a {
            let what = if b == a { "duplicated" } else { "decreasing" };
            return Err(loc.err(
                line_of_row(i),
                column,
                format!("strictly increasing {name} (previous row: {a})"),
                format!("{b} ({what} {name})"),
            ));
        }
    }
    Ok(())
}
