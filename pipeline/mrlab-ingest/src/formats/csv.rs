//! Delimited tables with a header row: generic rheometer CSV (units in the header, e.g.
//! `Shear Rate (1/s)`) and plain tables (the thesis tables, `#` comment lines allowed).
//!
//! A file holding many tests (e.g. several samples and field levels, one after the other) is
//! split into one test per run of rows with equal *condition columns*: text columns and numeric
//! columns that change value rarely. `group_by` overrides the automatic choice.

use std::path::Path;

use crate::error::{Loc, Result, quote};
use crate::fields::{ColDef, Delimiter, check_increasing, check_line_len, number};
use crate::infer::infer;
use crate::model::{Column, Conditions, Quantity, Test, TestKind, sanitize, split_header_unit};
use crate::text::{NumberFormat, detect_number_format, numbered_lines};

/// How to treat cells that are not numbers.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Mode {
    /// Measurement file: a column with a unit in its header must hold numbers in every row; a
    /// column without a unit is numeric when all its cells are numbers, text otherwise.
    Measurement,
    /// Table as printed: a column is numeric only if every non-empty cell is a number.
    Table,
}

/// Numbered lines that are neither blank nor `#` comments, each checked for length.
fn data_lines<'t>(loc: &Loc<'_>, text: &'t str) -> Result<Vec<(usize, &'t str)>> {
    let mut lines = Vec::new();
    for (n, l) in numbered_lines(text) {
        check_line_len(loc, n, l)?;
        if !l.trim().is_empty() && !l.trim_start().starts_with('#') {
            lines.push((n, l));
        }
    }
    Ok(lines)
}

/// True when any header field carries a unit in brackets or parentheses.
pub(crate) fn header_has_units(header: &str, d: Delimiter) -> bool {
    d.split(header).iter().any(|h| split_header_unit(h).1.is_some())
}

/// Parses a delimited table.
pub(crate) fn parse(path: &Path, text: &str, mode: Mode, group_by: Option<&[String]>) -> Result<Vec<Test>> {
    let loc = Loc { file: path };
    let lines = data_lines(&loc, text)?;
    let Some(&(hn, header)) = lines.first() else {
        return Err(loc.err(
            1,
            1,
            "a header row",
            if text.trim().is_empty() { "an empty file".into() } else { "only comment lines".to_owned() },
        ));
    };
    let delim = Delimiter::guess(header).unwrap_or(Delimiter::Comma);
    let mut names: Vec<&str> = delim.split(header);
    // a delimiter at the end of every line (common in exported CSV) is no column
    let trailing = names.len() > 1
        && names.last().is_some_and(|n| n.trim().is_empty())
        && names[..names.len() - 1].iter().all(|n| !n.trim().is_empty());
    if trailing {
        names.pop();
    }
    if names.iter().any(|n| n.trim().is_empty()) {
        let c = names.iter().position(|n| n.trim().is_empty()).map_or(1, |p| p + 1);
        return Err(loc.err(hn, c, "a column name", "an empty header field"));
    }
    check_unique_names(&loc, hn, names.iter().copied())?;
    let width = names.len();
    let data = &lines[1..];
    if data.is_empty() {
        return Err(loc.err(hn + 1, 1, "at least one data row after the header", "end of file (header only)"));
    }
    let ends_with_newline = text.ends_with('\n');
    let mut rows: Vec<(usize, Vec<&str>)> = Vec::with_capacity(data.len());
    for (k, &(n, l)) in data.iter().enumerate() {
        let mut f = delim.split(l);
        if trailing && f.len() == width + 1 && f[width].trim().is_empty() {
            f.pop();
        }
        if f.len() != width {
            let last = k + 1 == data.len() && !ends_with_newline;
            let other = [Delimiter::Comma, Delimiter::Semicolon, Delimiter::Tab]
                .into_iter()
                .find(|d| *d != delim && d.split(l).len() == width);
            let hint = if last && f.len() < width {
                " (truncated last line?)".to_owned()
            } else if let Some(o) = other {
                format!(" (this line looks {}-separated: wrong delimiter?)", o.name())
            } else {
                String::new()
            };
            return Err(loc.err(
                n,
                f.len().min(width) + 1,
                format!("{width} fields separated by {}", delim.name()),
                format!("{} fields{hint}", f.len()),
            ));
        }
        rows.push((n, f));
    }
    // number format: comma-delimited files never use decimal commas
    let fmt = if delim == Delimiter::Comma {
        NumberFormat::PLAIN
    } else {
        let cells = rows.iter().flat_map(|(n, f)| f.iter().enumerate().map(move |(c, s)| (*n, c + 1, *s)));
        detect_number_format(cells, NumberFormat::DOT, &loc)?
    };
    // column typing
    let mut numeric = vec![false; width];
    let mut defs: Vec<Option<ColDef>> = Vec::with_capacity(width);
    for (c, raw_name) in names.iter().enumerate() {
        let (name, unit) = split_header_unit(raw_name);
        let unit_s = unit.clone().unwrap_or_default();
        let all_numeric = rows.iter().all(|(_, f)| {
            let t = f[c].trim();
            t.is_empty() || matches!(crate::text::parse_cell(t, fmt), Ok(crate::text::Cell::Number(_)))
        }) && rows.iter().any(|(_, f)| !f[c].trim().is_empty());
        // a column with a unit in its header must be numeric (every cell is checked); a column
        // without a unit is numeric when all its cells are numbers, text otherwise
        numeric[c] = unit.as_deref() != Some("text")
            && match mode {
                Mode::Measurement => unit.is_some() || all_numeric,
                Mode::Table => all_numeric,
            };
        // one text cell (or at most 1 % of them) in a column of numbers is a typo, not a text
        // column: name the first (a column meant as text says so in its header: `label (text)`).
        // A real column of labels among numbers (Saberi's 'removed from the paper', 10 % of
        // its cells) stays text.
        if !numeric[c] && unit.as_deref() != Some("text") {
            let kinds: Vec<(usize, bool)> = rows
                .iter()
                .filter(|(_, f)| !f[c].trim().is_empty())
                .map(|(n, f)| {
                    (*n, matches!(crate::text::parse_cell(f[c].trim(), fmt), Ok(crate::text::Cell::Number(_))))
                })
                .collect();
            let n_num = kinds.iter().filter(|k| k.1).count();
            let n_text = kinds.len() - n_num;
            if n_num >= 3
                && n_text >= 1
                && (n_text == 1 || 100 * n_text <= kinds.len())
                && let Some(&(ln, _)) = kinds.iter().find(|k| !k.1)
            {
                let raw = rows.iter().find(|(n, _)| *n == ln).map_or("", |(_, f)| f[c].trim());
                return Err(loc.err(
                    ln,
                    c + 1,
                    format!(
                        "a number in column '{}' ({n_num} of its {} cells are numbers; name it '{} (text)' if it \
                        holds text)",
                        name.trim(),
                        kinds.len(),
                        name.trim()
                    ),
                    format!("'{raw}'"),
                ));
            }
        }
        if numeric[c] {
            let (name, unit_s) =
                if mode == Mode::Table && unit.is_none() { table_suffix_unit(&name) } else { (name, unit_s) };
            defs.push(Some(ColDef::resolve(&loc, hn, c + 1, &name, &unit_s)?));
        } else {
            defs.push(None);
        }
    }
    // parse values
    let mut num_vals: Vec<Vec<f64>> = vec![Vec::new(); width];
    let mut text_vals: Vec<Vec<String>> = vec![Vec::new(); width];
    for (n, f) in &rows {
        for c in 0..width {
            if numeric[c] {
                let v = number(&loc, *n, c + 1, names[c].trim(), f[c], fmt, mode == Mode::Table)?;
                num_vals[c].push(v);
            } else {
                text_vals[c].push(f[c].trim().to_owned());
            }
        }
    }
    // groups
    let cond_cols: Vec<usize> = match group_by {
        Some(cols) => {
            let mut idx = Vec::new();
            for g in cols {
                let found = names.iter().position(|n| n.trim() == g.trim() || split_header_unit(n).0 == g.trim());
                match found {
                    Some(i) => idx.push(i),
                    None => {
                        return Err(crate::IngestError::Settings(format!(
                            "{}: --group-by column '{g}' not found; columns are: {}",
                            path.display(),
                            names.join(", ")
                        )));
                    }
                }
            }
            idx
        }
        None if mode == Mode::Measurement => auto_condition_columns(&numeric, &num_vals, &text_vals, &defs),
        None => Vec::new(),
    };
    let key = |r: usize| -> Vec<String> {
        cond_cols
            .iter()
            .map(|&c| if numeric[c] { format!("{}", num_vals[c][r]) } else { text_vals[c][r].clone() })
            .collect()
    };
    let mut groups: Vec<(usize, usize)> = Vec::new();
    let mut start = 0;
    for r in 1..=rows.len() {
        if r == rows.len() || key(r) != key(start) {
            groups.push((start, r));
            start = r;
        }
    }
    let stem =
        crate::model::sanitize_id(&path.file_stem().map(|s| s.to_string_lossy().into_owned()).unwrap_or_default());
    let mut tests = Vec::with_capacity(groups.len());
    let mut used_ids: Vec<String> = Vec::new();
    for (g, &(a, b)) in groups.iter().enumerate() {
        let mut columns: Vec<Column> = Vec::new();
        let mut text_columns = Vec::new();
        let mut taken: Vec<String> = Vec::new();
        let mut scaling = Vec::new();
        let mut conditions = Conditions::default();
        for c in 0..width {
            if cond_cols.contains(&c) && groups.len() > 1 {
                // condition columns become conditions of the test
                let (name, _) = split_header_unit(names[c]);
                let value = if numeric[c] { fmt_num(num_vals[c][a]) } else { text_vals[c][a].clone() };
                assign_condition(&mut conditions, &name, defs[c].as_ref(), numeric[c].then(|| num_vals[c][a]), &value);
                continue;
            }
            if let Some(d) = &defs[c] {
                let conv = d.conv;
                let v: Vec<f64> = num_vals[c][a..b].iter().map(|&x| conv.to_si(x)).collect();
                let col = d.clone().into_column(v, &taken);
                if !conv.is_identity() {
                    scaling.push(format!(
                        "{} [{}] -> {} [{}]: x{}",
                        col.source_name, col.source_unit, col.name, col.unit, conv.factor
                    ));
                }
                taken.push(col.name.clone());
                columns.push(col);
            } else {
                text_columns.push((sanitize(names[c]), text_vals[c][a..b].to_vec()));
            }
        }
        for col in &columns {
            if col.quantity == Quantity::Time {
                let pos = columns.iter().position(|x| x.name == col.name).unwrap_or(0);
                check_increasing(&loc, &col.values, |r| rows[a + r].0, pos + 1, "time")?;
            }
        }
        let mut id = if groups.len() > 1 {
            let label: Vec<String> = cond_cols
                .iter()
                .map(|&c| sanitize(&if numeric[c] { fmt_num(num_vals[c][a]) } else { text_vals[c][a].clone() }))
                .collect();
            format!("{stem}.{}", label.join("."))
        } else {
            stem.clone()
        };
        if used_ids.contains(&id) {
            id = format!("{id}.g{}", g + 1);
        }
        used_ids.push(id.clone());
        let mut test = Test {
            id,
            kind: TestKind::Table,
            columns,
            text_columns,
            conditions,
            metadata: Vec::new(),
            scaling,
            source_lines: (rows[a].0, rows[b - 1].0),
        };
        if mode == Mode::Measurement {
            infer(&mut test);
        }
        tests.push(test);
    }
    Ok(tests)
}

fn fmt_num(v: f64) -> String {
    if v.fract() == 0.0 && v.abs() < 1e15 { format!("{}", v as i64) } else { format!("{v}") }
}

/// Numeric columns that change value at most once every 5 rows on average and are not the
/// measured quantities, plus every text column.
fn auto_condition_columns(
    numeric: &[bool],
    num: &[Vec<f64>],
    text: &[Vec<String>],
    defs: &[Option<ColDef>],
) -> Vec<usize> {
    let mut out = Vec::new();
    // one continuous record (its time increases over every row): a current or voltage column
    // that returns to a level it left is the command signal of that record (a voltage switching
    // between 0 and 2.25 V), not a condition that splits it into tests
    let continuous = (0..numeric.len()).any(|c| {
        numeric[c]
            && defs[c].as_ref().is_some_and(|d| d.quantity == Quantity::Time)
            && num[c].len() > 1
            && num[c].windows(2).all(|w| w[1] > w[0])
    });
    let revisits = |v: &[f64]| {
        let mut seen: Vec<f64> = Vec::new();
        for (k, x) in v.iter().enumerate() {
            if k > 0 && v[k - 1] == *x {
                continue;
            }
            if seen.contains(x) {
                return true;
            }
            seen.push(*x);
        }
        false
    };
    for c in 0..numeric.len() {
        if continuous
            && numeric[c]
            && defs[c].as_ref().is_some_and(|d| matches!(d.quantity, Quantity::Current | Quantity::Voltage))
            && revisits(&num[c])
        {
            continue;
        }
        let n = if numeric[c] { num[c].len() } else { text[c].len() };
        if n < 2 {
            continue;
        }
        let changes = if numeric[c] {
            num[c].windows(2).filter(|w| w[0] != w[1]).count()
        } else {
            text[c].windows(2).filter(|w| w[0] != w[1]).count()
        };
        let measured = defs[c].as_ref().is_some_and(|d| {
            matches!(
                d.quantity,
                Quantity::ShearRate
                    | Quantity::ShearStress
                    | Quantity::Time
                    | Quantity::Force
                    | Quantity::Displacement
                    | Quantity::Torque
                    | Quantity::PointNumber
            )
        });
        if !measured && changes > 0 && changes * 5 <= n {
            out.push(c);
        }
    }
    out
}

fn assign_condition(c: &mut Conditions, name: &str, def: Option<&ColDef>, num: Option<f64>, text: &str) {
    let q = def.map(|d| d.quantity);
    let si = def.zip(num).map(|(d, v)| d.conv.to_si(v));
    let lname = name.to_lowercase();
    match q {
        Some(Quantity::Current) => c.current_a = si,
        Some(Quantity::Gap) => c.gap_m = si,
        Some(Quantity::FieldStrength) => c.field = si,
        Some(Quantity::Temperature) => c.temperature_k = si,
        Some(Quantity::Frequency) => c.frequency_hz = si,
        _ if lname.contains("sample") && c.sample.is_none() && num.is_none() => c.sample = Some(text.to_owned()),
        _ if (lname.contains("concentration") || lname.contains("fraction"))
            && def.is_some_and(|d| d.conv.si_unit == "1" && d.conv.factor == 0.01) =>
        {
            c.volume_fraction = si
        }
        _ => {
            c.other.insert(name.trim().to_owned(), text.to_owned());
        }
    }
}

/// Units encoded as a suffix in table column names, in the same grammar as header units:
/// `gap_mm`, `shear_stress_pa`, `force_kn`, `voltage_v`, `velocity_cm_s` (cm/s),
/// `shear_rate_1_s` (1/s), `viscosity_pa_s` (Pa·s), `permeability_H_per_m` (H/m),
/// `particle_pct` (%). The longest trailing run of `_`-separated tokens that parses as a unit
/// (joined by `/`, else `·`) and agrees with the quantity the rest of the name names is taken;
/// a name without one is unitless.
fn table_suffix_unit(name: &str) -> (String, String) {
    let tokens: Vec<&str> = name.split('_').collect();
    for k in (1..=3usize).rev() {
        if tokens.len() <= k {
            continue;
        }
        let (stem, tail) = tokens.split_at(tokens.len() - k);
        if tail.iter().any(|t| t.is_empty()) {
            continue;
        }
        let mut cands: Vec<String> = Vec::new();
        if k == 3 && tail[1].eq_ignore_ascii_case("per") {
            cands.push(format!("{}/{}", tail[0], tail[2]));
        } else if !tail.iter().any(|t| t.eq_ignore_ascii_case("per")) {
            cands.push(tail.join("/"));
            if k > 1 {
                cands.push(tail.join("·"));
            }
        }
        for u in cands {
            let u = if u.eq_ignore_ascii_case("pct") { "%".to_owned() } else { u };
            let Ok(conv) = mrlab_core::units::parse_unit(&u) else { continue };
            let q = Quantity::from_header(&stem.join(" "));
            if q == Quantity::Other || q.si_unit() == conv.si_unit || conv.si_unit == "1" {
                return (name.to_owned(), u);
            }
        }
    }
    (name.to_owned(), String::new())
}

/// A delimited table read without unit conversion: header names verbatim, cells as numbers
/// where they parse.
#[derive(Debug, Clone, PartialEq)]
pub struct RawTable {
    /// Column names as in the header.
    pub names: Vec<String>,
    /// Cells, row-major; `None` where a cell is not a number.
    pub cells: Vec<Vec<Option<f64>>>,
    /// Text of every cell.
    pub text: Vec<Vec<String>>,
    /// 1-based source line of each row.
    pub lines: Vec<usize>,
}

impl RawTable {
    /// A numeric column by name.
    ///
    /// # Errors
    /// Unknown column, or a non-numeric cell (named by line and column).
    pub fn column(&self, path: &Path, name: &str) -> Result<Vec<f64>> {
        let loc = Loc { file: path };
        let c = self.names.iter().position(|n| n == name).ok_or_else(|| {
            crate::IngestError::Settings(format!(
                "{}: no column '{name}' (columns: {})",
                path.display(),
                self.names.join(", ")
            ))
        })?;
        self.cells
            .iter()
            .enumerate()
            .map(|(r, row)| {
                row[c].ok_or_else(|| {
                    loc.err(
                        self.lines[r],
                        c + 1,
                        format!("a number in column '{name}'"),
                        format!("'{}'", self.text[r][c]),
                    )
                })
            })
            .collect()
    }
}

/// Two header fields with one name make every reference to it ambiguous (which one is `v`?):
/// refused at the second, naming the first.
fn check_unique_names<'a>(loc: &Loc<'_>, line: usize, names: impl Iterator<Item = &'a str>) -> Result<()> {
    let mut seen: Vec<&str> = Vec::new();
    for (c, n) in names.enumerate() {
        let n = n.trim();
        if let Some(first) = seen.iter().position(|s| *s == n) {
            return Err(loc.err(
                line,
                c + 1,
                format!(
                    "a column name not used before (column {} is already '{}'; rename one)",
                    first + 1,
                    seen[first]
                ),
                quote(n),
            ));
        }
        seen.push(n);
    }
    Ok(())
}

/// Reads a delimited table (`,` `;` or tab, `#` comments) without unit conversion.
pub(crate) fn read_raw(path: &Path, text: &str) -> Result<RawTable> {
    let loc = Loc { file: path };
    let lines = data_lines(&loc, text)?;
    let Some(&(hn, header)) = lines.first() else {
        return Err(loc.err(
            1,
            1,
            "a header row",
            if text.trim().is_empty() { "an empty file".into() } else { "only comment lines".to_owned() },
        ));
    };
    let delim = Delimiter::guess(header).unwrap_or(Delimiter::Comma);
    let names: Vec<String> = delim.split(header).iter().map(|s| s.trim().to_owned()).collect();
    check_unique_names(&loc, hn, names.iter().map(String::as_str))?;
    let fmt = if delim == Delimiter::Comma { NumberFormat::PLAIN } else { NumberFormat::DOT };
    let mut t = RawTable { names, cells: Vec::new(), text: Vec::new(), lines: Vec::new() };
    for &(n, l) in &lines[1..] {
        let f = delim.split(l);
        if f.len() != t.names.len() {
            return Err(loc.err(
                n,
                f.len().min(t.names.len()) + 1,
                format!("{} fields separated by {}", t.names.len(), delim.name()),
                format!("{} fields", f.len()),
            ));
        }
        t.cells.push(
            f.iter()
                .map(|c| match crate::text::parse_cell(c, fmt) {
                    Ok(crate::text::Cell::Number(v)) => Some(v),
                    _ => None,
                })
                .collect(),
        );
        t.text.push(f.iter().map(|c| c.trim().to_owned()).collect());
        t.lines.push(n);
    }
    if t.cells.is_empty() {
        return Err(loc.err(hn + 1, 1, "at least one data row after the header", "end of file (header only)"));
    }
    Ok(t)
}
