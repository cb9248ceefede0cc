//! The one CSV reader behind road profiles and acceleration records: a header row with an
//! optional unit per cell (`distance (m)`, `az (g)`), numeric rows, `#` comments; every value
//! converted to SI and every error named by file, line and column.

use mrlab_core::units::parse_unit;

use crate::{Result, VehicleError};

/// A numeric table in SI units.
pub(crate) struct UnitTable {
    pub path: String,
    /// Line number of the header.
    pub header_line: usize,
    /// Column names without their units.
    pub names: Vec<String>,
    /// SI unit of each column.
    pub si_units: Vec<&'static str>,
    /// Columns whose header gave no unit, with the unit assumed for them.
    pub assumed: Vec<(String, &'static str)>,
    /// Columns in SI units.
    pub cols: Vec<Vec<f64>>,
}

impl UnitTable {
    /// A format error at `line`.
    pub fn err_at(&self, line: usize, m: impl std::fmt::Display) -> VehicleError {
        VehicleError::Format { path: self.path.clone(), message: format!("line {line}: {m}") }
    }

    /// A format error about the whole file.
    pub fn err(&self, m: impl Into<String>) -> VehicleError {
        VehicleError::Format { path: self.path.clone(), message: m.into() }
    }

    /// Requires column `c` to have the SI unit `si` (`what` names the kind for the message).
    pub fn require_unit(&self, c: usize, si: &str, what: &str) -> Result<()> {
        if self.si_units[c] == si {
            Ok(())
        } else {
            Err(self.err_at(
                self.header_line,
                format!("column {} '{}': expected {what}, got {}", c + 1, self.names[c], self.si_units[c]),
            ))
        }
    }

    /// The common step of column `c`, which must increase uniformly (relative tolerance `rel`).
    pub fn uniform_step(&self, c: usize, rel: f64) -> Result<f64> {
        let u = &self.cols[c];
        let step = (u[u.len() - 1] - u[0]) / (u.len() - 1) as f64;
        if !(step > 0.0) {
            return Err(self.err(format!("column {} '{}' must increase", c + 1, self.names[c])));
        }
        if let Some(k) = u.windows(2).position(|w| ((w[1] - w[0]) - step).abs() > rel * step) {
            return Err(self.err(format!(
                "column {} '{}' is not uniformly spaced (data row {}: step {}, mean step {step})",
                c + 1,
                self.names[c],
                k + 2,
                u[k + 1] - u[k]
            )));
        }
        Ok(step)
    }
}

/// Splits `name (unit)` into its name and unit text (`""` when there is none).
fn split_header_cell(cell: &str) -> (&str, &str) {
    let cell = cell.trim();
    match (cell.find('('), cell.rfind(')')) {
        (Some(a), Some(b)) if b > a => (cell[..a].trim(), &cell[a..=b]),
        _ => (cell, ""),
    }
}

/// Reads a comma-separated table; `default_unit(c)` is the unit of a header cell without one;
/// `expected_header` is quoted when the file is empty. At least `min_rows` data rows.
pub(crate) fn read(
    path: &std::path::Path,
    default_unit: &dyn Fn(usize) -> &'static str,
    expected_header: &str,
    min_rows: usize,
) -> Result<UnitTable> {
    let p = path.display().to_string();
    let text = std::fs::read_to_string(path).map_err(|e| VehicleError::Io { path: p.clone(), source: e })?;
    let bad = |line: usize, m: String| VehicleError::Format { path: p.clone(), message: format!("line {line}: {m}") };
    let mut rows = text
        .lines()
        .enumerate()
        .map(|(i, l)| (i + 1, l.trim_end_matches('\r')))
        .filter(|(_, l)| !l.trim().is_empty() && !l.starts_with('#'));
    let Some((header_line, header)) = rows.next() else {
        return Err(VehicleError::Format {
            path: p.clone(),
            message: format!("empty file: expected a header row '{expected_header}'"),
        });
    };
    let mut names = Vec::new();
    let mut si_units = Vec::new();
    let mut factors = Vec::new();
    let mut assumed = Vec::new();
    for (c, cell) in header.split(',').enumerate() {
        let (name, unit) = split_header_cell(cell);
        if unit.is_empty() {
            assumed.push((name.to_owned(), default_unit(c)));
        }
        let conv = parse_unit(if unit.is_empty() { default_unit(c) } else { unit })
            .map_err(|e| bad(header_line, format!("column {}: {e}", c + 1)))?;
        names.push(name.to_owned());
        si_units.push(conv.si_unit);
        factors.push(conv);
    }
    if names.len() < 2 {
        return Err(bad(header_line, format!("expected at least two columns separated by ',' ('{expected_header}')")));
    }
    let mut cols: Vec<Vec<f64>> = vec![Vec::new(); names.len()];
    for (line, l) in rows {
        let cells: Vec<&str> = l.split(',').collect();
        if cells.len() != names.len() {
            return Err(bad(line, format!("expected {} cells, found {}", names.len(), cells.len())));
        }
        for (c, cell) in cells.iter().enumerate() {
            let v: f64 = cell
                .trim()
                .parse()
                .map_err(|_| bad(line, format!("column {}: expected a number, found '{}'", c + 1, cell.trim())))?;
            if !v.is_finite() {
                return Err(bad(line, format!("column {}: expected a finite number, found '{}'", c + 1, cell.trim())));
            }
            cols[c].push(factors[c].to_si(v));
        }
    }
    if cols[0].len() < min_rows {
        return Err(VehicleError::Format {
            path: p,
            message: format!("{} data rows: expected at least {min_rows}", cols[0].len()),
        });
    }
    Ok(UnitTable { path: p, header_line, names, si_units, assumed, cols })
}
