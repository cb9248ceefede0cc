//! Decoding raw bytes into text lines and locale-aware number parsing.

use std::borrow::Cow;

use crate::error::{Loc, Result, quote};

/// The text encoding a file was decoded from.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Encoding {
    /// UTF-8 (with or without BOM).
    Utf8,
    /// UTF-16 little endian with BOM (RheoCompass default).
    Utf16Le,
    /// UTF-16 big endian with BOM.
    Utf16Be,
}

/// Decodes a file's bytes.
///
/// Accepts UTF-16 LE/BE with BOM and UTF-8 with or without BOM. Anything else (Latin-1, binary)
/// is rejected with the position of the first invalid byte: silently guessing an 8-bit code page
/// would corrupt unit strings such as `µN·m`.
pub(crate) fn decode<'a>(bytes: &'a [u8], loc: &Loc<'_>) -> Result<(Cow<'a, str>, Encoding)> {
    let (text, enc) = decode_inner(bytes, loc)?;
    // lines ended by CR alone (Excel's "CSV (Macintosh)", classic Mac OS): one line per CR
    if !text.contains('\n') && text.contains('\r') {
        return Ok((Cow::Owned(text.replace('\r', "\n")), enc));
    }
    Ok((text, enc))
}

fn decode_inner<'a>(bytes: &'a [u8], loc: &Loc<'_>) -> Result<(Cow<'a, str>, Encoding)> {
    if let Some(rest) = bytes.strip_prefix(&[0xFF, 0xFE]) {
        return decode_utf16(rest, true, loc).map(|s| (Cow::Owned(s), Encoding::Utf16Le));
    }
    if let Some(rest) = bytes.strip_prefix(&[0xFE, 0xFF]) {
        return decode_utf16(rest, false, loc).map(|s| (Cow::Owned(s), Encoding::Utf16Be));
    }
    let body = bytes.strip_prefix(&[0xEF, 0xBB, 0xBF]).unwrap_or(bytes);
    // report whichever comes first: a NUL byte or an invalid UTF-8 sequence
    let utf8 = std::str::from_utf8(body);
    let bad_utf8 = utf8.as_ref().err().map(std::str::Utf8Error::valid_up_to);
    let nul = memchr0(body);
    match (nul, bad_utf8) {
        (Some(n), b) if b.is_none_or(|b| n < b) => {
            let valid = std::str::from_utf8(&body[..n]).unwrap_or("");
            let (line, col) = line_col(valid, valid.len());
            Err(loc.err(line, col, "text (UTF-8 or UTF-16 with BOM)", "a NUL byte (binary data or UTF-16 without BOM)"))
        }
        (_, Some(pos)) => {
            let valid = std::str::from_utf8(&body[..pos]).unwrap_or("");
            let (line, col) = line_col(valid, valid.len());
            Err(loc.err(
                line,
                col,
                "UTF-8 text or UTF-16 with a byte-order mark",
                format!(
                    "byte 0x{:02X} at offset {} that is not valid UTF-8 (is the file Latin-1/Windows-1252 encoded, \
                    or binary?)",
                    body[pos], pos
                ),
            ))
        }
        // UTF-8 is borrowed, not copied: inputs can be gigabytes
        _ => Ok((Cow::Borrowed(utf8.unwrap_or_default()), Encoding::Utf8)),
    }
}

fn memchr0(b: &[u8]) -> Option<usize> {
    memchr::memchr(0, b)
}

fn decode_utf16(rest: &[u8], le: bool, loc: &Loc<'_>) -> Result<String> {
    if !rest.len().is_multiple_of(2) {
        return Err(loc.err(
            0,
            0,
            "an even number of bytes in a UTF-16 file",
            format!("{} bytes after the BOM", rest.len()),
        ));
    }
    let units = rest
        .chunks_exact(2)
        .map(|c| if le { u16::from_le_bytes([c[0], c[1]]) } else { u16::from_be_bytes([c[0], c[1]]) });
    let mut out = String::with_capacity(rest.len() / 2);
    for (i, r) in char::decode_utf16(units).enumerate() {
        match r {
            Ok('\0') => {
                let (line, col) = line_col(&out, out.len());
                return Err(loc.err(line, col, "UTF-16 text", "a NUL character (binary data)"));
            }
            Ok(c) => out.push(c),
            Err(_) => {
                let (line, col) = line_col(&out, out.len());
                return Err(loc.err(line, col, "valid UTF-16", format!("an unpaired surrogate at code unit {i}")));
            }
        }
    }
    Ok(out)
}

/// 1-based (line, column in characters) of a byte offset.
pub(crate) fn line_col(s: &str, pos: usize) -> (usize, usize) {
    let before = &s[..pos.min(s.len())];
    let line = before.matches('\n').count() + 1;
    let col = before.rsplit('\n').next().map_or(0, |l| l.chars().count()) + 1;
    (line, col)
}

/// Splits text into `(1-based line number, line)` without the line terminator (LF or CRLF).
pub(crate) fn numbered_lines(text: &str) -> impl Iterator<Item = (usize, &str)> {
    text.split('\n').enumerate().map(|(i, l)| (i + 1, l.strip_suffix('\r').unwrap_or(l)))
}

/// Decimal and digit-group separators of a file's numbers.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub struct NumberFormat {
    /// `.` or `,`.
    pub decimal: char,
    /// Thousands separator that may appear between digit groups, if any.
    pub group: Option<char>,
}

impl NumberFormat {
    /// `1,234.5`.
    pub const DOT: Self = Self { decimal: '.', group: Some(',') };
    /// `1.234,5` and `1 234,5`.
    pub const COMMA: Self = Self { decimal: ',', group: Some('.') };
    /// `1234.5` only (comma-delimited files, where `,` is never part of a number).
    pub const PLAIN: Self = Self { decimal: '.', group: None };
}

/// Outcome of parsing one cell.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum Cell {
    Number(f64),
    Empty,
}

/// Parses one numeric cell in the given format.
///
/// Rejects NaN and infinities (spelt `nan`, `inf`, `Infinity`, `-1.#IND`, ...): a measurement
/// must be a finite number. Digit-group separators are accepted only between groups of three digits.
pub(crate) fn parse_cell(raw: &str, fmt: NumberFormat) -> std::result::Result<Cell, String> {
    let t = raw.trim_matches(|c: char| c == ' ' || c == '\u{a0}' || c == '\u{202f}' || c == '"');
    if t.is_empty() {
        return Ok(Cell::Empty);
    }
    if let Ok(v) = t.parse::<f64>() {
        if !v.is_finite() {
            return Err("a finite number (NaN and infinity are not measurements)".to_owned());
        }
        if fmt.decimal == ',' && t.contains('.') && !t.contains(['e', 'E']) {
            // '1.5' in a decimal-comma file: only legal as a thousands group like '1.500'.
            return normalise_grouped(t, fmt);
        }
        return Ok(Cell::Number(v));
    }
    normalise_grouped(t, fmt)
}

fn normalise_grouped(t: &str, fmt: NumberFormat) -> std::result::Result<Cell, String> {
    let lower = t.to_ascii_lowercase();
    if lower.contains("nan") || lower.contains("inf") || lower.contains("#ind") {
        return Err("a finite number (NaN and infinity are not measurements)".to_owned());
    }
    let (mantissa, exponent) = match t.find(['e', 'E']) {
        Some(i) => (&t[..i], &t[i..]),
        None => (t, ""),
    };
    let (int_part, frac_part) = match mantissa.rfind(fmt.decimal) {
        Some(i) => (&mantissa[..i], Some(&mantissa[i + fmt.decimal.len_utf8()..])),
        None => (mantissa, None),
    };
    let (sign, digits) = match int_part.strip_prefix(['-', '+']) {
        Some(d) => (&int_part[..1], d),
        None => ("", int_part),
    };
    let groups: Vec<&str> = match fmt.group {
        Some(g) => digits
            .split(|c: char| c == g || (fmt.decimal == ',' && (c == ' ' || c == '\u{a0}' || c == '\u{202f}')))
            .collect(),
        None => vec![digits],
    };
    let grouped_ok = groups.len() == 1
        || (!groups[0].is_empty() && groups[0].len() <= 3 && groups[1..].iter().all(|g| g.len() == 3));
    let all_digits = |s: &str| s.bytes().all(|b| b.is_ascii_digit());
    if !grouped_ok || !groups.iter().all(|g| all_digits(g)) || frac_part.is_some_and(|f| !all_digits(f)) {
        let other = if fmt.decimal == '.' { ',' } else { '.' };
        if t.contains(other) && frac_part.is_none() && fmt.group.is_none_or(|g| g != other) {
            return Err(format!(
                "a number with decimal separator '{}' (this file uses '{}'; mixed decimal separators?)",
                fmt.decimal, fmt.decimal
            ));
        }
        return Err(format!("a number (decimal separator '{}')", fmt.decimal));
    }
    let mut s = String::with_capacity(t.len());
    s.push_str(sign);
    for g in &groups {
        s.push_str(g);
    }
    if let Some(f) = frac_part {
        s.push('.');
        s.push_str(f);
    }
    s.push_str(exponent);
    match s.parse::<f64>() {
        Ok(v) if v.is_finite() => Ok(Cell::Number(v)),
        Ok(_) => Err("a finite number (NaN and infinity are not measurements)".to_owned()),
        Err(_) => Err(format!("a number (decimal separator '{}')", fmt.decimal)),
    }
}

/// Decides the decimal separator of tab- or semicolon-delimited data from sample cells.
///
/// A cell with both `.` and `,` uses the last one as decimal mark; a cell with one `,` followed by
/// other than exactly three digits is decimal-comma evidence, likewise for `.`. Returns the
/// detected format, or an error naming the first cell contradicting the majority (mixed
/// separators within one file).
pub(crate) fn detect_number_format<'a>(
    cells: impl Iterator<Item = (usize, usize, &'a str)>,
    hint: NumberFormat,
    loc: &Loc<'_>,
) -> Result<NumberFormat> {
    let mut votes: Vec<(usize, usize, char, &'a str)> = Vec::new();
    for (line, col, c) in cells {
        let t = c.trim();
        if t.is_empty()
            || !t.bytes().any(|b| b.is_ascii_digit())
            || t.bytes().any(|b| b.is_ascii_alphabetic() && b != b'e' && b != b'E')
        {
            continue;
        }
        let last_dot = t.rfind('.');
        let last_comma = t.rfind(',');
        let mark = match (last_dot, last_comma) {
            (Some(d), Some(c)) => Some(if d > c { '.' } else { ',' }),
            (Some(d), None) => {
                (t.len() - d - 1 != 3 || t.matches('.').count() == 1 && t.contains(['e', 'E'])).then_some('.')
            }
            (None, Some(c)) => (t.len() - c - 1 != 3).then_some(','),
            (None, None) => None,
        };
        if let Some(m) = mark {
            votes.push((line, col, m, c));
        }
    }
    let commas = votes.iter().filter(|v| v.2 == ',').count();
    let dots = votes.len() - commas;
    let fmt = if commas == 0 && dots == 0 {
        hint
    } else if commas > dots {
        NumberFormat::COMMA
    } else {
        NumberFormat::DOT
    };
    if let Some(&(line, col, m, cell)) = votes.iter().find(|v| v.2 != fmt.decimal) {
        return Err(loc.err(
            line,
            col,
            format!("decimal separator '{}' as in the rest of the file ({} cells)", fmt.decimal, commas.max(dots)),
            format!("{} using '{m}' (mixed decimal separators)", quote(cell)),
        ));
    }
    Ok(fmt)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn locale_numbers() {
        assert_eq!(parse_cell("1.234,5", NumberFormat::COMMA), Ok(Cell::Number(1234.5)));
        assert_eq!(parse_cell("1 234,5", NumberFormat::COMMA), Ok(Cell::Number(1234.5)));
        assert_eq!(parse_cell("-0,25", NumberFormat::COMMA), Ok(Cell::Number(-0.25)));
        assert_eq!(parse_cell("1,234.5", NumberFormat::DOT), Ok(Cell::Number(1234.5)));
        assert_eq!(parse_cell("6,23E-01", NumberFormat::COMMA), Ok(Cell::Number(0.623)));
        assert_eq!(parse_cell("", NumberFormat::DOT), Ok(Cell::Empty));
        assert!(parse_cell("NaN", NumberFormat::DOT).is_err());
        assert!(parse_cell("inf", NumberFormat::DOT).is_err());
        assert!(parse_cell("1,5", NumberFormat::PLAIN).is_err());
        assert!(parse_cell("12,34.5", NumberFormat::DOT).is_err());
        assert!(parse_cell("abc", NumberFormat::DOT).is_err());
        assert!(parse_cell("1.5", NumberFormat::COMMA).is_err());
    }
}
