//! Anton Paar rheometer text exports: RheoCompass (both export layouts) and the older
//! RHEOPLUS/32.
//!
//! RheoCompass, "full" layout (tab separated, UTF-16LE with BOM or UTF-8):
//!
//! ```text
//! Project:<TAB>MR fluids
//! Test:<TAB>Current sweep
//! Result:<TAB>Viscosity curve 1
//! Interval and data points:<TAB>1<TAB>21
//! Interval data:<TAB>Point No.<TAB>Time<TAB>Shear Rate<TAB>Shear Stress ...
//! <TAB><TAB>Constant component<TAB> ...            (optional second header line)
//! <TAB><TAB>[s]<TAB>[1/s]<TAB>[Pa] ...
//! <TAB>1<TAB>2,01<TAB>1,00<TAB>12,5 ...
//! ```
//!
//! RheoCompass, "short" layout: `Test:`, `Result:`, `Interval:<TAB>1`, then the header row
//! starting in column 1, an optional second header line, the units row and the data.
//! RHEOPLUS/32: `Data Series Information` blocks (`Name:`, `Device:`, `Measuring System:`),
//! `Interval:` and `Number of Data Points:`, a profile description, then header, units, data;
//! `******` marks a value the instrument did not compute.
//!
//! Every layout is read the same way: after an interval marker the units row (every non-empty
//! cell `[...]`) is located, the header is the line before it with the most names, lines in
//! between are further header lines, and the data run to the next blank line. Columns are
//! aligned by position. Intervals without values are skipped with a warning; rows without a
//! point number inside an interval that declares fewer points (LAOS waveform sub-rows) are
//! skipped with a warning. Interval labels are recognised in English, German, French,
//! Spanish and Italian.

use std::path::Path;

use crate::error::{Loc, Result, quote};
use crate::fields::{ColDef, check_increasing, check_line_len, number};
use crate::model::{Conditions, Quantity, Test, TestKind};
use crate::text::{NumberFormat, detect_number_format, numbered_lines};

/// Interval markers that also give the number of points: `label<TAB>interval<TAB>points`.
const FULL_MARKERS: [(&str, NumberFormat); 5] = [
    ("Interval and data points:", NumberFormat::DOT),
    ("Intervall und Datenpunkte:", NumberFormat::COMMA),
    ("Intervalle et points de données:", NumberFormat::COMMA),
    ("Intervalo y puntos de datos:", NumberFormat::COMMA),
    ("Intervallo e punti dati:", NumberFormat::COMMA),
];
/// Interval markers of the short RheoCompass layout and of RHEOPLUS: `label<TAB>interval`.
const SHORT_MARKERS: [&str; 6] =
    ["Interval:", "Intervall:", "Intervalle:", "Intervalle :", "Intervalo:", "Intervallo:"];
/// Point-count lines of RHEOPLUS (`Number of Data Points:<TAB><TAB><TAB>13`).
const POINT_COUNT: [&str; 3] = ["Number of Data Points:", "Anzahl der Messpunkte:", "Nombre de points de mesure:"];
/// Labels of the test and result names (RHEOPLUS names its data series with `Name:`).
const TEST_LABELS: [&str; 2] = ["Test", "Prueba"];
const RESULT_LABELS: [&str; 5] = ["Result", "Ergebnis", "Résultat", "Resultado", "Risultato"];
/// Lines that open a new block (and end a data run).
const BLOCK_STARTS: [&str; 2] = ["Data Series Information", "Datenreiheninformation"];

/// Which software wrote the file.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Dialect {
    /// RheoCompass.
    RheoCompass,
    /// RHEOPLUS/32.
    Rheoplus,
}

fn marker(t: &str) -> Option<(&'static str, Option<NumberFormat>)> {
    if let Some((m, f)) = FULL_MARKERS.iter().find(|(m, _)| t.starts_with(m)) {
        return Some((m, Some(*f)));
    }
    SHORT_MARKERS
        .iter()
        .find(|m| t.starts_with(*m) && t[m.len()..].trim().chars().next().is_some_and(|c| c.is_ascii_digit()))
        .map(|m| (*m, None))
}

/// True when the text is a RheoCompass export.
pub(crate) fn sniff(text: &str) -> bool {
    let head: Vec<&str> = text.lines().take(300).collect();
    head.iter().any(|l| FULL_MARKERS.iter().any(|(m, _)| l.trim_start().starts_with(m)))
        || (head.iter().any(|l| RESULT_LABELS.iter().any(|r| l.starts_with(&format!("{r}:"))))
            && head.iter().any(|l| marker(l.trim()).is_some()))
}

/// True when the text is a RHEOPLUS/32 export.
pub(crate) fn sniff_rheoplus(text: &str) -> bool {
    let head: Vec<&str> = text.lines().take(60).collect();
    head.iter().any(|l| BLOCK_STARTS.iter().any(|b| l.trim() == *b)) && head.iter().any(|l| marker(l.trim()).is_some())
}

struct Block<'a> {
    index: usize,
    declared_points: Option<usize>,
    marker_line: usize,
    header: (usize, &'a str),
    extra_header: Vec<&'a str>,
    units: (usize, &'a str),
    rows: Vec<(usize, &'a str)>,
    meta: Vec<(String, String)>,
    test: Option<String>,
    result: Option<String>,
}

fn cells(l: &str) -> Vec<&str> {
    l.split('\t').collect()
}

fn non_empty(l: &str) -> usize {
    l.split('\t').filter(|c| !c.trim().is_empty()).count()
}

fn is_units_row(l: &str) -> bool {
    let mut any = false;
    for c in l.split('\t') {
        let t = c.trim();
        if t.is_empty() {
            continue;
        }
        if !(t.starts_with('[') && t.ends_with(']')) {
            return false;
        }
        any = true;
    }
    any
}

fn is_blank(l: &str) -> bool {
    l.split('\t').all(|c| c.trim().is_empty())
}

/// A `key:<TAB>value` (or `key: value`) metadata line.
fn meta_pair(l: &str) -> Option<(String, String)> {
    let t = l.trim_start_matches([' ', '-']);
    let (k, v) = t.split_once('\t').or_else(|| t.split_once(": "))?;
    let k = k.trim();
    if !k.ends_with(':') && !l.contains(": ") {
        return None;
    }
    let k = k.trim_end_matches(':').trim();
    let v = v.trim().trim_matches('\t').trim();
    (!k.is_empty()).then(|| (k.to_owned(), v.to_owned()))
}

fn starts_block(t: &str) -> bool {
    BLOCK_STARTS.contains(&t)
        || TEST_LABELS
            .iter()
            .chain(RESULT_LABELS.iter())
            .any(|k| t.starts_with(&format!("{k}:")) || t.starts_with(&format!("{k} :")))
}

fn is_test_label(key: &str, dialect: Dialect) -> bool {
    TEST_LABELS.contains(&key) || (dialect == Dialect::Rheoplus && key == "Name")
}

/// Parses an export into one test per measuring interval; the second value lists warnings
/// (skipped empty intervals and waveform sub-rows).
pub(crate) fn parse(path: &Path, text: &str, dialect: Dialect) -> Result<(Vec<Test>, Vec<String>)> {
    let loc = Loc { file: path };
    let lines: Vec<(usize, &str)> = numbered_lines(text).collect();
    for &(n, l) in &lines {
        check_line_len(&loc, n, l)?;
    }
    let mut global_meta = Vec::new();
    let mut pending_meta: Vec<(String, String)> = Vec::new();
    let mut blocks: Vec<Block<'_>> = Vec::new();
    let mut warnings = Vec::new();
    let mut empty_intervals: Vec<(usize, usize)> = Vec::new();
    let mut hint = NumberFormat::DOT;
    let (mut test, mut result): (Option<String>, Option<String>) = (None, None);
    let mut i = 0;
    while i < lines.len() {
        let (n, l) = lines[i];
        let t = l.trim();
        if BLOCK_STARTS.contains(&t) {
            // a RHEOPLUS data series: its metadata belong to the intervals that follow
            pending_meta.clear();
            test = None;
            result = None;
            i += 1;
            continue;
        }
        if let Some((m, fmt)) = marker(t) {
            if let Some(f) = fmt {
                hint = f;
            }
            let rest: Vec<&str> = t[m.len()..].split('\t').map(str::trim).filter(|s| !s.is_empty()).collect();
            let index = rest
                .first()
                .and_then(|s| s.parse().ok())
                .ok_or_else(|| loc.err(n, 2, "an interval number after the marker", quote(t)))?;
            let mut declared_points = rest.get(1).and_then(|s| s.parse().ok());
            // the units row: the first all-bracket row before the next blank line that follows
            // the header, the next marker or block
            let mut u = None;
            let mut j = i + 1;
            let mut seen_header = false;
            while let Some(&(_, rl)) = lines.get(j) {
                let rt = rl.trim();
                if marker(rt).is_some() || starts_block(rt) {
                    break;
                }
                if is_units_row(rl) {
                    u = Some(j);
                    break;
                }
                if let Some(pc) = POINT_COUNT.iter().find(|p| rt.starts_with(*p)) {
                    declared_points = declared_points.or_else(|| rt[pc.len()..].trim().parse().ok());
                }
                if seen_header && looks_numeric(rl) {
                    // numbers right after the header: the units row is missing
                    break;
                }
                if non_empty(rl) > 1 {
                    seen_header = true;
                }
                j += 1;
            }
            let Some(u) = u else {
                // no units row: name the line where it was expected
                let hdr = (i + 1..j.min(lines.len())).max_by_key(|&k| (non_empty(lines[k].1), std::cmp::Reverse(k)));
                return Err(match hdr {
                    Some(h) if non_empty(lines[h].1) > 1 => {
                        let (ln, ll) = lines.get(h + 1).copied().unwrap_or((lines[h].0 + 1, ""));
                        loc.err(
                            ln,
                            2,
                            "a units row such as '[Pa]  [1/s]  [A]' after the header row",
                            if ll.is_empty() { "end of interval".to_owned() } else { quote(ll.trim()) },
                        )
                    }
                    _ => loc.err(
                        n + 1,
                        1,
                        "an 'Interval data:' header row after the interval marker",
                        lines.get(i + 1).map_or("end of file".to_owned(), |x| quote(x.1)),
                    ),
                });
            };
            // the header: the line between marker and units with the most names
            let Some(h) = (i + 1..u)
                .filter(|&k| non_empty(lines[k].1) > 1)
                .max_by_key(|&k| (non_empty(lines[k].1), std::cmp::Reverse(k)))
            else {
                return Err(loc.err(lines[u].0, 1, "an 'Interval data:' header row", quote(lines[u].1)));
            };
            // interval settings (RHEOPLUS: point count, time setting, profile)
            let mut meta = pending_meta.clone();
            meta.extend(lines[i + 1..h].iter().filter_map(|&(_, ml)| meta_pair(ml)));
            let extra_header: Vec<&str> = lines[h + 1..u].iter().map(|x| x.1).collect();
            let mut k = u + 1;
            let mut rows = Vec::new();
            while let Some(&(rn, rl)) = lines.get(k) {
                let rt = rl.trim();
                if is_blank(rl) || marker(rt).is_some() || starts_block(rt) {
                    break;
                }
                rows.push((rn, rl));
                k += 1;
            }
            // an interval that holds only empty rows
            while lines.get(k).is_some_and(|x| is_blank(x.1) && !x.1.is_empty()) {
                k += 1;
            }
            if rows.is_empty() {
                empty_intervals.push((lines[u].0, index));
                warnings.push(format!("{}: interval {index} (line {n}) holds no values; skipped", path.display()));
            } else {
                blocks.push(Block {
                    index,
                    declared_points,
                    marker_line: n,
                    header: lines[h],
                    extra_header,
                    units: lines[u],
                    rows,
                    meta,
                    test: test.clone(),
                    result: result.clone(),
                });
            }
            i = k;
            continue;
        }
        if let Some((k, v)) = meta_pair(l) {
            if is_test_label(&k, dialect) {
                test = Some(v);
                result = None;
                pending_meta.clear();
            } else if RESULT_LABELS.contains(&k.as_str()) {
                result = Some(v);
            } else if dialect == Dialect::RheoCompass
                && test.is_none()
                && blocks.is_empty()
                && empty_intervals.is_empty()
            {
                global_meta.push((k, v));
            } else {
                pending_meta.push((k, v));
            }
        }
        i += 1;
    }
    if blocks.is_empty() {
        if let Some(&(line, _)) = empty_intervals.first() {
            return Err(loc.err(line + 1, 1, "at least one data row after the units row", "end of interval"));
        }
        return Err(loc.err(0, 0, "at least one measuring interval", "no interval marker"));
    }
    // decimal separator: decided once per file from all data cells
    let data_cells = blocks.iter().flat_map(|b| b.rows.iter()).flat_map(|&(n, l)| {
        l.split('\t').enumerate().filter(|(_, s)| !is_placeholder(s)).map(move |(c, s)| (n, c + 1, s))
    });
    let fmt = detect_number_format(data_cells, hint, &loc)?;
    let stem =
        crate::model::sanitize_id(&path.file_stem().map(|s| s.to_string_lossy().into_owned()).unwrap_or_default());
    let ids = block_ids(&stem, &blocks);
    let mut tests = Vec::with_capacity(blocks.len());
    for (b, id) in blocks.into_iter().zip(ids) {
        let (t, w) = block_to_test(&loc, b, fmt, &global_meta, id)?;
        warnings.extend(w);
        tests.extend(t);
    }
    if tests.is_empty() {
        return Err(loc.err(
            0,
            0,
            "at least one interval with a valid point",
            "every point marked invalid by the instrument",
        ));
    }
    Ok((tests, warnings))
}

/// Most non-empty cells of the line are numbers (a data row).
fn looks_numeric(l: &str) -> bool {
    let cs: Vec<&str> = l.split('\t').map(str::trim).filter(|c| !c.is_empty()).collect();
    let num = cs
        .iter()
        .filter(|c| {
            is_placeholder(c)
                || crate::text::parse_cell(c, NumberFormat::DOT).is_ok()
                || crate::text::parse_cell(c, NumberFormat::COMMA).is_ok()
        })
        .count();
    cs.len() > 1 && 2 * num > cs.len()
}

/// `******`: a value the instrument did not compute (RHEOPLUS).
fn is_placeholder(s: &str) -> bool {
    let t = s.trim();
    !t.is_empty() && t.chars().all(|c| c == '*')
}

/// Test ids: the file stem, plus the parts (test name, result name, interval) that tell the
/// blocks of one file apart.
fn block_ids(stem: &str, blocks: &[Block<'_>]) -> Vec<String> {
    if blocks.len() == 1 {
        return vec![stem.to_owned()];
    }
    let part = |b: &Block<'_>, k: usize| -> String {
        match k {
            0 => b.test.as_deref().map(crate::model::sanitize_id).unwrap_or_default(),
            1 => b.result.as_deref().map(crate::model::sanitize_id).unwrap_or_default(),
            _ => format!("i{}", b.index),
        }
    };
    let varies = |k: usize| blocks.iter().any(|b| part(b, k) != part(&blocks[0], k));
    let use_parts: Vec<usize> = (0..3).filter(|&k| varies(k)).collect();
    let mut out: Vec<String> = blocks
        .iter()
        .map(|b| {
            let mut s = stem.to_owned();
            for &k in &use_parts {
                let p = part(b, k);
                if !p.is_empty() {
                    s.push('.');
                    s.push_str(&p);
                }
            }
            s
        })
        .collect();
    // still equal (same names, same interval number): number them in file order
    for i in 0..out.len() {
        if out[..i].contains(&out[i]) || out[i + 1..].contains(&out[i]) {
            let base = out[i].clone();
            for (k, o) in (1..).zip(out.iter_mut().filter(|o| **o == base)) {
                *o = format!("{base}.{k}");
            }
        }
    }
    out
}

fn block_to_test(
    loc: &Loc<'_>,
    b: Block<'_>,
    fmt: NumberFormat,
    global: &[(String, String)],
    id: String,
) -> Result<(Option<Test>, Vec<String>)> {
    let mut warnings = Vec::new();
    let (hn, hl) = b.header;
    let (un, ul) = b.units;
    let names = cells(hl);
    let units = cells(ul);
    // a label cell (`Interval data:`) in the first column is not a column name
    let first = usize::from(names.first().is_some_and(|c| c.trim().ends_with(':')));
    let cols: Vec<(usize, &str)> =
        names.iter().enumerate().skip(first).filter(|(_, s)| !s.trim().is_empty()).map(|(k, s)| (k, *s)).collect();
    if cols.is_empty() {
        return Err(loc.err(hn, 2, "column names after the header label", "no column names"));
    }
    let width = cols.last().map_or(0, |c| c.0 + 1);
    let mut defs = Vec::with_capacity(cols.len());
    for &(k, name) in &cols {
        let unit = units.get(k).copied().unwrap_or("").trim();
        defs.push(ColDef::resolve(loc, un, k + 1, name, unit)?);
    }
    let subheader: Vec<String> = b
        .extra_header
        .iter()
        .flat_map(|l| l.split('\t'))
        .map(str::trim)
        .filter(|s| !s.is_empty())
        .map(str::to_owned)
        .collect();
    // waveform sub-rows: rows without a point number when the interval declares fewer points
    let point_col =
        cols.iter().position(|&(_, n)| Quantity::from_header(n) == Quantity::PointNumber).map(|p| cols[p].0);
    let mut data: Vec<(usize, &str)> = b.rows.clone();
    if let (Some(declared), Some(pc)) = (b.declared_points, point_col)
        && data.len() > declared
    {
        let kept: Vec<(usize, &str)> =
            data.iter().copied().filter(|&(_, l)| cells(l).get(pc).is_some_and(|c| !c.trim().is_empty())).collect();
        if kept.len() == declared {
            warnings.push(format!(
                "{}: interval {} (line {}): {} rows without a point number (waveform sub-rows of an oscillation \
                    result) skipped",
                loc.file.display(),
                b.index,
                b.marker_line,
                data.len() - kept.len()
            ));
            data = kept;
        }
    }
    if let Some(declared) = b.declared_points
        && declared != data.len()
    {
        let last = data.last().map_or(un, |r| r.0);
        return Err(loc.err(
            last,
            0,
            format!("{declared} data points (declared at line {})", b.marker_line),
            format!("{} rows (truncated or padded interval?)", data.len()),
        ));
    }
    // points the instrument marked invalid (`(invalid)`, `(invalide)`, `(ungültig)`, ... in the
    // point-number column, every value empty): they hold no measurement
    if let Some(pc) = point_col {
        let marker_of = |l: &str| -> Option<String> {
            let c = cells(l).get(pc).copied().unwrap_or("").trim();
            (c.len() > 2
                && c.starts_with('(')
                && c.ends_with(')')
                && !c[1..c.len() - 1].chars().any(|ch| ch.is_ascii_digit()))
            .then(|| c.to_owned())
        };
        let marked: Vec<(usize, String)> = data.iter().filter_map(|&(n, l)| marker_of(l).map(|m| (n, m))).collect();
        if !marked.is_empty() {
            let with_values = data
                .iter()
                .filter(|&&(_, l)| {
                    marker_of(l).is_some() && cells(l).iter().enumerate().any(|(k, c)| k != pc && !c.trim().is_empty())
                })
                .count();
            let mut kinds: Vec<&str> = marked.iter().map(|m| m.1.as_str()).collect();
            kinds.dedup();
            warnings.push(format!(
                "{}: interval {} (line {}): {} marked {} by the instrument dropped (first at line {}){}",
                loc.file.display(),
                b.index,
                b.marker_line,
                if marked.len() == 1 { "1 point".to_owned() } else { format!("{} points", marked.len()) },
                kinds.iter().map(|k| format!("'{k}'")).collect::<Vec<_>>().join(", "),
                marked[0].0,
                if with_values > 0 { format!("; {with_values} of them held values") } else { String::new() }
            ));
            data.retain(|&(_, l)| marker_of(l).is_none());
        }
        if data.is_empty() {
            warnings.push(format!(
                "{}: interval {} (line {}): every point is marked invalid; no test written",
                loc.file.display(),
                b.index,
                b.marker_line
            ));
            return Ok((None, warnings));
        }
    }
    // columns without a physical unit (`[]`, e.g. Status) may hold text such as `Dy_auto`
    let cell = |l: &str, k: usize| -> String {
        let c = cells(l).get(k).copied().unwrap_or("").trim();
        if is_placeholder(c) { String::new() } else { c.to_owned() }
    };
    let unitless: Vec<bool> =
        cols.iter().map(|&(k, _)| units.get(k).is_none_or(|u| matches!(u.trim(), "" | "[]" | "[-]"))).collect();
    let is_text: Vec<bool> = cols
        .iter()
        .enumerate()
        .map(|(ci, &(k, _))| {
            unitless[ci]
                && data.iter().any(|&(_, rl)| {
                    let c = cell(rl, k);
                    !c.is_empty() && crate::text::parse_cell(&c, fmt).is_err()
                })
        })
        .collect();
    let mut values: Vec<Vec<f64>> = vec![Vec::with_capacity(data.len()); cols.len()];
    let mut texts: Vec<Vec<String>> = vec![Vec::new(); cols.len()];
    for &(rn, rl) in &data {
        let cs = cells(rl);
        if cs.iter().skip(width).any(|c| !c.trim().is_empty()) {
            return Err(loc.err(
                rn,
                width + 1,
                format!("at most {} values (one per column)", cols.len()),
                format!("{} non-empty cells", cs.iter().filter(|c| !c.trim().is_empty()).count()),
            ));
        }
        for (ci, &(k, name)) in cols.iter().enumerate() {
            let raw = cell(rl, k);
            if is_text[ci] {
                texts[ci].push(raw);
            } else {
                values[ci].push(number(loc, rn, k + 1, name.trim(), &raw, fmt, true)?);
            }
        }
    }
    let first_line = data.first().map_or(hn, |r| r.0);
    for (ci, d) in defs.iter().enumerate() {
        if d.quantity == Quantity::Time {
            check_increasing(loc, &values[ci], |r| data[r].0, cols[ci].0 + 1, "time")?;
        }
    }
    let mut columns = Vec::with_capacity(cols.len());
    let mut taken: Vec<String> = Vec::new();
    let mut scaling = Vec::new();
    let mut text_columns = Vec::new();
    for (ci, (d, v)) in defs.into_iter().zip(values).enumerate() {
        if is_text[ci] {
            text_columns.push((crate::model::sanitize(&d.source_name), std::mem::take(&mut texts[ci])));
            continue;
        }
        let conv = d.conv;
        let v: Vec<f64> = v.into_iter().map(|x| conv.to_si(x)).collect();
        let col = d.into_column(v, &taken);
        if !conv.is_identity() {
            scaling.push(format!(
                "{} [{}] -> {} [{}]: x{}{}",
                col.source_name,
                col.source_unit,
                col.name,
                col.unit,
                conv.factor,
                if conv.offset != 0.0 { format!(" + {}", conv.offset) } else { String::new() }
            ));
        }
        taken.push(col.name.clone());
        columns.push(col);
    }
    let mut metadata: Vec<(String, String)> = global.to_vec();
    if let Some(t) = &b.test {
        metadata.push(("Test".into(), t.clone()));
    }
    if let Some(r) = &b.result {
        metadata.push(("Result".into(), r.clone()));
    }
    metadata.extend(b.meta);
    metadata.push(("Interval".into(), b.index.to_string()));
    if !subheader.is_empty() {
        metadata.push(("Header line 2".into(), subheader.join(", ")));
    }
    let mut conditions = Conditions::default();
    for (k, v) in &metadata {
        let kl = k.to_lowercase();
        if matches!(kl.as_str(), "sample" | "probe" | "échantillon" | "muestra" | "campione") && !v.is_empty() {
            conditions.sample = Some(v.clone());
            conditions.volume_fraction =
                conditions.volume_fraction.or_else(|| crate::names::volume_fraction_from_text(v));
        }
    }
    let mut test = Test {
        id,
        kind: TestKind::Table,
        columns,
        text_columns,
        conditions,
        metadata,
        scaling,
        source_lines: (first_line, data.last().map_or(first_line, |r| r.0)),
    };
    crate::infer::infer(&mut test);
    if test.conditions.temperature_k.is_none() {
        let named = [b.test.as_deref(), b.result.as_deref()];
        test.conditions.temperature_k = named.iter().flatten().find_map(|s| crate::names::temperature_from_text(s));
    }
    if let Some(r) = &b.result {
        crate::infer::kind_from_result_name(&mut test, r);
    }
    Ok((Some(test), warnings))
}
