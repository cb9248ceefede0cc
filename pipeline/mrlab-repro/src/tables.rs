//! Reading the thesis tables shipped under `datasets/thesis/`.

use std::path::Path;

use crate::{ReproError, Result};

/// A CSV table as printed: header and string cells (`#` lines skipped).
#[derive(Debug, Clone, PartialEq)]
pub struct CsvTable {
    /// Column names.
    pub header: Vec<String>,
    /// Rows of cells.
    pub rows: Vec<Vec<String>>,
    /// Source path.
    pub path: String,
}

impl CsvTable {
    /// Reads a table.
    ///
    /// # Errors
    /// I/O or ragged rows.
    pub fn read(path: &Path) -> Result<Self> {
        let text = std::fs::read_to_string(path).map_err(|e| ReproError::Dataset { id: path.display().to_string(), message: e.to_string() })?;
        let mut lines = text.lines().filter(|l| !l.starts_with('#') && !l.trim().is_empty());
        let header = mrlab_core::results::split_csv_line(lines.next().unwrap_or(""));
        let mut rows = Vec::new();
        for l in lines {
            let r = mrlab_core::results::split_csv_line(l);
            if r.len() != header.len() {
                return Err(ReproError::Dataset { id: path.display().to_string(), message: format!("row '{l}' has {} fields, header {}", r.len(), header.len()) });
            }
            rows.push(r);
        }
        Ok(Self { header, rows, path: path.display().to_string() })
    }

    /// Index of a column.
    ///
    /// # Errors
    /// Unknown column.
    pub fn col(&self, name: &str) -> Result<usize> {
        self.header.iter().position(|h| h == name).ok_or_else(|| ReproError::Dataset { id: self.path.clone(), message: format!("no column '{name}'") })
    }

    /// A numeric column.
    ///
    /// # Errors
    /// Unknown column or non-numeric cell.
    pub fn num(&self, name: &str) -> Result<Vec<f64>> {
        let c = self.col(name)?;
        self.rows.iter().map(|r| r[c].trim().parse::<f64>().map_err(|_| ReproError::Dataset { id: self.path.clone(), message: format!("column '{name}': '{}' is not a number", r[c]) })).collect()
    }

    /// A text cell by row predicate and column.
    pub fn cell(&self, row: usize, name: &str) -> Option<&str> {
        self.col(name).ok().and_then(|c| self.rows.get(row).map(|r| r[c].as_str()))
    }
}
