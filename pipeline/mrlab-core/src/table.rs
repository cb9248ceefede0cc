//! A CSV table as printed (the thesis tables under `datasets/thesis/`, peer results): a header
//! and text cells, `#` comment lines and blank lines skipped, RFC 4180 quoting.

use std::path::Path;

use crate::results::split_csv_line;
use crate::{CoreError, Result};

/// A CSV table as printed: header and string cells.
#[derive(Debug, Clone, PartialEq)]
pub struct CsvTable {
    /// Column names.
    pub header: Vec<String>,
    /// Rows of cells.
    pub rows: Vec<Vec<String>>,
    /// Source path (or the name given to [`CsvTable::parse`]).
    pub path: String,
}

fn bad(path: &str, message: String) -> CoreError {
    CoreError::Table { path: path.to_owned(), message }
}

impl CsvTable {
    /// Reads a table from a file.
    ///
    /// # Errors
    /// [`CoreError::Table`] for an unreadable file or ragged rows.
    pub fn read(path: &Path) -> Result<Self> {
        let name = path.display().to_string();
        let text = std::fs::read_to_string(path).map_err(|e| bad(&name, e.to_string()))?;
        Self::parse(&text, &name)
    }

    /// Parses a table from text; `name` identifies it in errors.
    ///
    /// # Errors
    /// [`CoreError::Table`] for ragged rows.
    pub fn parse(text: &str, name: &str) -> Result<Self> {
        let mut lines = text.lines().filter(|l| !l.starts_with('#') && !l.trim().is_empty());
        let header = split_csv_line(lines.next().unwrap_or(""));
        let mut rows = Vec::new();
        for l in lines {
            let r = split_csv_line(l);
            if r.len() != header.len() {
                return Err(bad(name, format!("row '{l}' has {} fields, header {}", r.len(), header.len())));
            }
            rows.push(r);
        }
        Ok(Self { header, rows, path: name.to_owned() })
    }

    /// Index of a column.
    ///
    /// # Errors
    /// Unknown column.
    pub fn col(&self, name: &str) -> Result<usize> {
        self.header.iter().position(|h| h == name).ok_or_else(|| bad(&self.path, format!("no column '{name}'")))
    }

    /// A numeric column.
    ///
    /// # Errors
    /// Unknown column or non-numeric cell.
    pub fn num(&self, name: &str) -> Result<Vec<f64>> {
        let c = self.col(name)?;
        self.rows
            .iter()
            .map(|r| {
                r[c].trim()
                    .parse::<f64>()
                    .map_err(|_| bad(&self.path, format!("column '{name}': '{}' is not a number", r[c])))
            })
            .collect()
    }

    /// A text cell by row index and column.
    pub fn cell(&self, row: usize, name: &str) -> Option<&str> {
        self.col(name).ok().and_then(|c| self.rows.get(row).map(|r| r[c].as_str()))
    }

    /// The numbers after the first cell of the row whose first cell is `key` (a table of
    /// coefficients by row name, as Table 4.6).
    ///
    /// # Errors
    /// No such row, or a cell that is not a number.
    pub fn row_numbers(&self, key: &str) -> Result<Vec<f64>> {
        let r = self
            .rows
            .iter()
            .find(|r| r.first().is_some_and(|c| c == key))
            .ok_or_else(|| bad(&self.path, format!("no row {key}")))?;
        r[1..]
            .iter()
            .map(|s| s.trim().parse::<f64>().map_err(|_| bad(&self.path, format!("row {key}: '{s}' is not a number"))))
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reads_quoted_cells_skips_comments_and_refuses_ragged_rows() {
        let t = CsvTable::parse("# note\nname,lower,upper\n\"a, b\",1,2\nc,3,4.5\n", "t.csv").unwrap();
        assert_eq!(t.header, ["name", "lower", "upper"]);
        assert_eq!(t.cell(0, "name"), Some("a, b"));
        assert_eq!(t.num("upper").unwrap(), [2.0, 4.5]);
        assert_eq!(t.row_numbers("c").unwrap(), [3.0, 4.5]);
        assert!(t.num("name").unwrap_err().to_string().contains("column 'name': 'a, b' is not a number"));
        assert!(t.row_numbers("z").unwrap_err().to_string().contains("no row z"));
        let e = CsvTable::parse("a,b\n1\n", "r.csv").unwrap_err().to_string();
        assert_eq!(e, "dataset r.csv: row '1' has 1 fields, header 2");
    }
}
