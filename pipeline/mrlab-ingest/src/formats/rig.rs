//! Preprocessed rig files: whitespace-separated columns without a header, by default
//! `t [s]  x [mm]  v [mm/s]  F [N]`, with test conditions in the file name
//! (`10mm1Hz0x25A.txt`: 10 mm amplitude, 1 Hz, 0.25 A).

use std::path::Path;

use crate::error::{Loc, Result, quote};
use crate::fields::{ColDef, check_increasing, check_line_len, number};
use crate::model::{Test, TestKind};
use crate::settings::Sidecar;
use crate::settings::apply_conditions;
use crate::text::{NumberFormat, numbered_lines};
use crate::{IngestError, conditions_from_name};

const DEFAULT_COLUMNS: [(&str, &str); 4] =
    [("time", "s"), ("displacement", "mm"), ("velocity", "mm/s"), ("force", "N")];

/// True when the first non-empty line is whitespace-separated numbers only.
pub(crate) fn sniff(text: &str) -> bool {
    let Some(first) = text.lines().find(|l| !l.trim().is_empty()) else { return false };
    let f: Vec<&str> = first.split_whitespace().collect();
    f.len() >= 2 && f.iter().all(|s| s.parse::<f64>().is_ok()) && !first.contains(',') && !first.contains(';')
}

/// Parses a headerless rig file.
pub(crate) fn parse(path: &Path, text: &str, sidecar: &Sidecar) -> Result<Vec<Test>> {
    let loc = Loc { file: path };
    let specs: Vec<(String, String)> = match &sidecar.columns {
        Some(cols) => cols
            .iter()
            .map(|c| {
                c.split_once(':').map(|(q, u)| (q.to_owned(), u.to_owned())).ok_or_else(|| {
                    IngestError::Settings(format!("sidecar columns entry '{c}': expected QUANTITY:UNIT, e.g. force:N"))
                })
            })
            .collect::<Result<_>>()?,
        None => DEFAULT_COLUMNS.iter().map(|(q, u)| ((*q).to_owned(), (*u).to_owned())).collect(),
    };
    let width = specs.len();
    let mut defs = Vec::with_capacity(width);
    for (k, (q, u)) in specs.iter().enumerate() {
        defs.push(ColDef::resolve(&loc, 0, k + 1, q, u)?);
    }
    let mut values: Vec<Vec<f64>> = vec![Vec::new(); width];
    let mut line_of_row = Vec::new();
    let ends_nl = text.ends_with('\n');
    let all: Vec<(usize, &str)> = numbered_lines(text).collect();
    let last_nonempty = all.iter().rposition(|(_, l)| !l.trim().is_empty()).unwrap_or(0);
    for (idx, &(n, l)) in all.iter().enumerate() {
        check_line_len(&loc, n, l)?;
        if l.trim().is_empty() {
            continue;
        }
        let f: Vec<&str> = l.split_whitespace().collect();
        if f.len() != width {
            let hint = if idx == last_nonempty && !ends_nl && f.len() < width {
                " (truncated last line?)"
            } else if l.contains(',') || l.contains(';') {
                " (wrong delimiter? expected whitespace)"
            } else {
                ""
            };
            return Err(loc.err(
                n,
                f.len().min(width) + 1,
                format!("{width} whitespace-separated numbers (t x v F)"),
                format!("{} fields{hint}", f.len()),
            ));
        }
        for (k, raw) in f.iter().enumerate() {
            values[k].push(number(&loc, n, k + 1, &specs[k].0, raw, NumberFormat::PLAIN, false)?);
        }
        line_of_row.push(n);
    }
    if line_of_row.is_empty() {
        return Err(loc.err(
            1,
            1,
            "rows of whitespace-separated numbers",
            if text.trim().is_empty() { "an empty file".to_owned() } else { quote(text.lines().next().unwrap_or("")) },
        ));
    }
    if let Some(k) = defs.iter().position(|d| d.quantity == crate::model::Quantity::Time) {
        check_increasing(&loc, &values[k], |r| line_of_row[r], k + 1, "time")?;
    }
    let mut columns = Vec::with_capacity(width);
    let mut taken = Vec::new();
    let mut scaling = Vec::new();
    for (d, v) in defs.into_iter().zip(values) {
        let conv = d.conv;
        let col = d.into_column(v.into_iter().map(|x| conv.to_si(x)).collect(), &taken);
        if !conv.is_identity() {
            scaling.push(format!(
                "{} [{}] -> {} [{}]: x{}",
                col.source_name, col.source_unit, col.name, col.unit, conv.factor
            ));
        }
        taken.push(col.name.clone());
        columns.push(col);
    }
    let stem_raw = path.file_stem().map(|s| s.to_string_lossy().into_owned()).unwrap_or_default();
    let mut conditions = conditions_from_name(&stem_raw);
    apply_conditions(&mut conditions, sidecar)?;
    Ok(vec![Test {
        id: crate::model::sanitize_id(&stem_raw),
        kind: TestKind::DamperRig,
        columns,
        text_columns: Vec::new(),
        conditions,
        metadata: Vec::new(),
        scaling,
        source_lines: (line_of_row[0], line_of_row[line_of_row.len() - 1]),
    }])
}
