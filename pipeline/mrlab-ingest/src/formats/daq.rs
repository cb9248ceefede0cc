//! DAQ exports of damper test rigs (e.g. the UTFSM MTS press):
//!
//! ```text
//! Header Size:  7
//! Version:  2
//! Sampling Interval:  0.001
//! Sampling Rate:  1000
//! Sample Count:  39800
//! Device Serial Number:  0
//! Sample Number, Date/Time, CHANNEL0, CHANNEL1, Events
//!          1,   05/13/2022 05:04:23.839 PM, -2.9924, 0.0443, DAQ Start
//! ```
//!
//! Channels are raw readings (volts); a [`Sidecar`](crate::Sidecar) or `--channel` flags give
//! their quantity and scaling. A record holding several test levels separated by rests is split
//! into one test per level by [`RestDetector`](crate::RestDetector), labelled with user-supplied
//! levels.

use std::io::Read;
use std::path::Path;

use sha2::{Digest as _, Sha256};

use crate::error::{Loc, Result, quote};
use crate::fields::MAX_LINE_BYTES;
use crate::model::{Column, Quantity, Test, TestKind, canonical_name, sanitize};
use crate::settings::Sidecar;
use crate::{IngestError, conditions_from_name};

/// True when the text starts like a DAQ export.
pub(crate) fn sniff(text: &str) -> bool {
    let mut lines = text.lines().take(20);
    lines.next().is_some_and(|l| l.trim_start().starts_with("Header Size:"))
        || text.lines().take(20).any(|l| l.starts_with("Sample Number, Date/Time"))
}

struct Header {
    header_lines: usize,
    dt_s: Option<f64>,
    sample_count: Option<usize>,
    channels: Vec<String>,
    has_events: bool,
    meta: Vec<(String, String)>,
}

fn parse_header(loc: &Loc<'_>, text: &str) -> Result<(Header, usize)> {
    let mut meta = Vec::new();
    let mut offset = 0;
    let mut declared_size = None;
    let mut sample_count: Option<(usize, usize, String)> = None;
    for (i, raw) in text.split_inclusive('\n').enumerate() {
        let n = i + 1;
        if raw.len() > MAX_LINE_BYTES {
            return Err(loc.err(
                n,
                1,
                format!("lines shorter than {MAX_LINE_BYTES} bytes"),
                format!("a line of {} bytes", raw.len()),
            ));
        }
        offset += raw.len();
        let line = raw.trim_end_matches(['\n', '\r']);
        if line.starts_with("Sample Number") {
            let cols: Vec<&str> = line.split(',').map(str::trim).collect();
            if cols.len() < 3 || cols[1] != "Date/Time" {
                return Err(loc.err(n, 2, "column header 'Sample Number, Date/Time, CHANNEL0, ...'", quote(line)));
            }
            let has_events = cols.last() == Some(&"Events");
            let channels: Vec<String> =
                cols[2..cols.len() - usize::from(has_events)].iter().map(|s| (*s).to_owned()).collect();
            if channels.is_empty() {
                return Err(loc.err(n, 3, "at least one CHANNEL column", quote(line)));
            }
            if let Some(sz) = declared_size
                && sz != n
            {
                return Err(loc.err(
                    n,
                    1,
                    format!("the column header at line {sz} (Header Size)"),
                    format!("it at line {n}"),
                ));
            }
            let get = |k: &str| meta.iter().find(|(a, _): &&(String, String)| a == k).map(|(_, v)| v.clone());
            let dt_s = match get("Sampling Interval") {
                Some(v) => Some(
                    v.parse::<f64>()
                        .ok()
                        .filter(|d| *d > 0.0 && d.is_finite())
                        .ok_or_else(|| loc.err(0, 0, "a positive 'Sampling Interval' in seconds", quote(&v)))?,
                ),
                None => None,
            };
            let sample_count = match sample_count {
                Some((line, col, v)) => {
                    Some(v.parse::<usize>().ok().filter(|c| (1..=1 << 40).contains(c)).ok_or_else(|| {
                        loc.err(line, col, "a 'Sample Count' of samples, a whole number from 1 to 2^40", quote(&v))
                    })?)
                }
                None => None,
            };
            return Ok((Header { header_lines: n, dt_s, sample_count, channels, has_events, meta }, offset));
        }
        let Some((k, v)) = line.split_once(':') else {
            return Err(loc.err(
                n,
                1,
                "a 'Key: value' header line or the 'Sample Number, Date/Time, ...' column header",
                quote(line),
            ));
        };
        let (k, v) = (k.trim().to_owned(), v.trim().to_owned());
        if k == "Sample Count" {
            sample_count = Some((n, k.len() + 2, v.clone()));
        }
        if k == "Header Size" {
            declared_size =
                Some(v.parse::<usize>().map_err(|_| loc.err(n, k.len() + 2, "an integer header size", quote(&v)))?);
        }
        meta.push((k, v));
        if n > 64 {
            break;
        }
    }
    Err(loc.err(0, 0, "a 'Sample Number, Date/Time, CHANNEL0, ...' column header", "none in the first 64 lines"))
}

/// Parsed body: sample numbers and channel values.
struct Body {
    samples: Vec<u64>,
    channels: Vec<Vec<f64>>,
    events: Vec<(usize, String)>,
    first_timestamp: Option<String>,
}

/// Parses data lines of `body`, numbering from `first_line`. Works on bytes (memchr for line
/// and field boundaries, lexical for numbers); errors are reported from the text of the line.
fn parse_lines(
    loc: &Loc<'_>,
    b: &[u8],
    first_line: usize,
    names: &[String],
    has_events: bool,
    is_last_chunk: bool,
    out: &mut Body,
) -> Result<usize> {
    let n_ch = names.len();
    let mut line_no = first_line;
    let mut pos = 0;
    let expected_min = 2 + n_ch;
    let mut vals = [0.0f64; 16];
    while pos < b.len() {
        // fast path: one pass over a well-formed line without events
        if n_ch <= vals.len()
            && let Some((sample, next)) = fast_line(b, pos, n_ch, &mut vals)
        {
            if out.first_timestamp.is_none() {
                break_first_timestamp(b, pos, out);
            }
            out.samples.push(sample);
            for (col, v) in out.channels.iter_mut().zip(&vals[..n_ch]) {
                col.push(*v);
            }
            pos = next;
            line_no += 1;
            continue;
        }
        let (end, next, terminated) = match memchr::memchr(b'\n', &b[pos..]) {
            Some(i) => (pos + i, pos + i + 1, true),
            None => (b.len(), b.len(), false),
        };
        let mut line = &b[pos..end];
        if line.last() == Some(&b'\r') {
            line = &line[..line.len() - 1];
        }
        let last_line = next >= b.len() && is_last_chunk;
        let text = || std::str::from_utf8(line).unwrap_or("");
        pos = next;
        if line.len() > MAX_LINE_BYTES {
            return Err(loc.err(
                line_no,
                1,
                format!("lines shorter than {MAX_LINE_BYTES} bytes"),
                format!("a line of {} bytes", line.len()),
            ));
        }
        // sample number: leading spaces, digits, up to the first comma
        let Some(c1) = memchr::memchr(b',', line) else {
            if line.iter().all(u8::is_ascii_whitespace) {
                line_no += 1;
                continue;
            }
            let t = trim(line);
            return Err(match crate::fastnum::parse_uint(t) {
                Some(_) => short(loc, line_no, 1, expected_min, terminated, last_line),
                None => loc.err(line_no, 1, "an integer sample number", quote(std::str::from_utf8(t).unwrap_or("?"))),
            });
        };
        let f0 = trim(&line[..c1]);
        let Some(sample) = crate::fastnum::parse_uint(f0) else {
            return Err(loc.err(line_no, 1, "an integer sample number", quote(std::str::from_utf8(f0).unwrap_or("?"))));
        };
        // timestamp: kept only for the first row (provenance); not parsed
        let rest = &line[c1 + 1..];
        let Some(c2) = memchr::memchr(b',', rest) else {
            return Err(short(
                loc,
                line_no,
                1 + usize::from(!trim(rest).is_empty()),
                expected_min,
                terminated,
                last_line,
            ));
        };
        if out.first_timestamp.is_none() {
            out.first_timestamp = Some(utf8_field(loc, line_no, 2, trim(&rest[..c2]))?);
        }
        let mut rest = &rest[c2 + 1..];
        let mut nf = 2;
        let mut more = true;
        for (ch, col) in out.channels.iter_mut().enumerate() {
            if !more {
                return Err(short(loc, line_no, nf, expected_min, terminated, last_line));
            }
            let (field, tail) = match memchr::memchr(b',', rest) {
                Some(c) => (&rest[..c], &rest[c + 1..]),
                None => {
                    more = false;
                    (rest, &rest[rest.len()..])
                }
            };
            rest = tail;
            nf += 1;
            let t = trim(field);
            let v = match crate::fastnum::parse_decimal(t) {
                Some(v) => v,
                None => match lexical_core::parse::<f64>(t) {
                    Ok(v) if v.is_finite() => v,
                    Ok(_) => {
                        return Err(loc.err(
                            line_no,
                            nf,
                            "a finite number (NaN and infinity are not measurements)",
                            quote(std::str::from_utf8(t).unwrap_or("?")),
                        ));
                    }
                    Err(_) => {
                        let ts = std::str::from_utf8(t).unwrap_or("?");
                        let hint = if ts.contains(';') || ts.contains('\t') { " (wrong delimiter?)" } else { "" };
                        let what = if ts.is_empty() && !terminated && last_line {
                            " (truncated last line?)".to_owned()
                        } else {
                            hint.to_owned()
                        };
                        return Err(loc.err(
                            line_no,
                            nf,
                            format!("a number in channel {}", names[ch]),
                            format!("{}{what}", quote(ts)),
                        ));
                    }
                },
            };
            col.push(v);
        }
        if more {
            if !has_events {
                return Err(loc.err(
                    line_no,
                    nf + 1,
                    format!("{expected_min} fields"),
                    format!("an extra field in {}", quote(text())),
                ));
            }
            if memchr::memchr(b',', rest).is_some() {
                return Err(loc.err(line_no, nf + 2, format!("at most {} fields", expected_min + 1), "more fields"));
            }
            let ev = trim(rest);
            if !ev.is_empty() {
                out.events.push((out.samples.len(), utf8_field(loc, line_no, nf + 1, ev)?));
            }
        }
        out.samples.push(sample);
        line_no += 1;
    }
    Ok(line_no - first_line)
}

/// Parses `   123,   <timestamp>, -2.9924, 0.0443\r\n` in a single pass. Returns the sample
/// number and the start of the next line, with the channel values in `vals`; `None` for
/// anything else (events column, exponents, long numbers, malformed input), which the general
/// path then parses or reports.
#[inline]
fn fast_line(b: &[u8], mut i: usize, n_ch: usize, vals: &mut [f64]) -> Option<(u64, usize)> {
    let n = b.len();
    while i < n && b[i] == b' ' {
        i += 1;
    }
    let mut sample: u64 = 0;
    let start = i;
    while i < n && b[i].is_ascii_digit() {
        sample = sample.checked_mul(10)?.checked_add(u64::from(b[i] - b'0'))?;
        i += 1;
    }
    if i == start || i >= n || b[i] != b',' {
        return None;
    }
    // timestamp: skip to the next comma (never contains one)
    i += 1;
    i += memchr::memchr(b',', &b[i..(i + 64).min(n)])? + 1;
    for (k, slot) in vals.iter_mut().take(n_ch).enumerate() {
        while i < n && b[i] == b' ' {
            i += 1;
        }
        let neg = i < n && b[i] == b'-';
        if neg {
            i += 1;
        }
        let mut m: u64 = 0;
        let mut digits = 0u32;
        let mut frac = 0usize;
        let mut dot = false;
        while i < n {
            let c = b[i];
            if c.is_ascii_digit() {
                m = m * 10 + u64::from(c - b'0');
                digits += 1;
                if dot {
                    frac += 1;
                }
            } else if c == b'.' && !dot {
                dot = true;
            } else {
                break;
            }
            i += 1;
        }
        if digits == 0 || digits > 15 {
            return None;
        }
        let v = m as f64 / crate::fastnum::pow10(frac)?;
        *slot = if neg { -v } else { v };
        while i < n && b[i] == b' ' {
            i += 1;
        }
        let last = k + 1 == n_ch;
        match (b.get(i), last) {
            (Some(b','), false) => i += 1,
            (Some(b'\r'), true) if b.get(i + 1) == Some(&b'\n') => return Some((sample, i + 2)),
            (Some(b'\n'), true) => return Some((sample, i + 1)),
            _ => return None,
        }
    }
    None
}

#[cold]
fn break_first_timestamp(b: &[u8], pos: usize, out: &mut Body) {
    let line_end = memchr::memchr(b'\n', &b[pos..]).map_or(b.len(), |e| pos + e);
    let line = &b[pos..line_end];
    if let Some(ts) = line.split(|&c| c == b',').nth(1) {
        out.first_timestamp = std::str::from_utf8(trim(ts)).ok().map(str::to_owned);
    }
}

/// A text field kept in the output must be UTF-8 (and free of NUL bytes).
fn utf8_field(loc: &Loc<'_>, line: usize, column: usize, f: &[u8]) -> Result<String> {
    match std::str::from_utf8(f) {
        Ok(s) if !s.contains('\0') => Ok(s.to_owned()),
        _ => Err(loc.err(
            line,
            column,
            "UTF-8 text",
            "bytes that are not UTF-8 text (binary data, or a Latin-1 export?)",
        )),
    }
}

fn trim(b: &[u8]) -> &[u8] {
    let s = b.iter().position(|c| !c.is_ascii_whitespace()).unwrap_or(b.len());
    let e = b.iter().rposition(|c| !c.is_ascii_whitespace()).map_or(s, |p| p + 1);
    &b[s..e.max(s)]
}

fn short(loc: &Loc<'_>, line: usize, got: usize, want: usize, terminated: bool, last: bool) -> IngestError {
    let hint = if !terminated && last { " (truncated last line?)" } else { "" };
    loc.err(line, got + 1, format!("{want} comma-separated fields"), format!("{got} fields{hint}"))
}

/// Parses a DAQ export held in memory.
pub(crate) fn parse(path: &Path, text: &str, sidecar: &Sidecar) -> Result<Vec<Test>> {
    parse_reader(path, &mut std::io::Cursor::new(text.as_bytes()), sidecar, Some(text.len() as u64), None)
}

/// Bytes read and parsed per step when streaming.
const CHUNK_BYTES: usize = 32 << 20;

/// Read buffers in flight: the one being filled and hashed, up to two queued, the one being
/// parsed (4 × 32 MiB at most).
const READ_BUFFERS: usize = 4;

fn fill(reader: &mut dyn Read, buf: &mut [u8], filled: &mut usize, path: &Path) -> Result<bool> {
    while *filled < buf.len() {
        match reader.read(&mut buf[*filled..]) {
            Ok(0) => return Ok(true),
            Ok(n) => *filled += n,
            Err(e) if e.kind() == std::io::ErrorKind::Interrupted => {}
            Err(e) => return Err(IngestError::io("reading", path, e)),
        }
    }
    Ok(false)
}

/// Parses a DAQ export from a reader in 32 MiB steps: memory stays at the size of the parsed
/// columns, never the size of the file. A reader thread fills the buffers, feeds every byte to
/// the SHA-256 (when `hasher` is given) and hands each buffer's complete lines to the parser
/// (this thread), which hands the buffer back ([`READ_BUFFERS`] in flight): reading and hashing
/// run beside parsing, with no wait at every step and no second read of the file. With three
/// or more cores each step's lines are parsed in two halves on two threads.
pub(crate) fn parse_reader(
    path: &Path,
    reader: &mut (dyn Read + Send),
    sidecar: &Sidecar,
    size_hint: Option<u64>,
    hasher: Option<&mut Sha256>,
) -> Result<Vec<Test>> {
    parse_reader_into(path, reader, sidecar, size_hint, hasher, None)
}

/// As [`parse_reader`]; with a `sink`, each buffer's rows go to the sink as soon as they are
/// parsed (sample numbers checked on the way) and the returned test's columns are empty: the
/// sink holds the values. A record split into levels (`[segments]`) needs every row first and
/// takes no sink.
pub(crate) fn parse_reader_into(
    path: &Path,
    reader: &mut (dyn Read + Send),
    sidecar: &Sidecar,
    size_hint: Option<u64>,
    hasher: Option<&mut Sha256>,
    mut sink: Option<&mut dyn RowSink>,
) -> Result<Vec<Test>> {
    if sink.is_some() && sidecar.segments.is_some() {
        return Err(IngestError::Settings(format!(
            "{}: a record split into levels cannot be streamed",
            path.display()
        )));
    }
    let loc = Loc { file: path };
    let mut buf = vec![0u8; CHUNK_BYTES];
    let mut filled = 0;
    let eof = fill(reader, &mut buf, &mut filled, path)?;
    let head_len = {
        let valid = match std::str::from_utf8(&buf[..filled]) {
            Ok(s) => s,
            Err(e) => std::str::from_utf8(&buf[..e.valid_up_to()]).unwrap_or(""),
        };
        parse_header(&loc, valid)?
    };
    let (h, offset) = head_len;
    // size the columns once from the file size and the length of the first lines
    let first_lines = &buf[offset..filled.min(offset + (64 << 10))];
    let per_line = first_lines.len() / memchr::memchr_iter(b'\n', first_lines).count().max(1);
    let rows_hint = if sink.is_some() {
        CHUNK_BYTES / per_line.max(1) + 16
    } else {
        size_hint.map_or(0, |n| (n as usize).saturating_sub(offset) / per_line.max(1) + 16)
    };
    let mut stream = Streamed::default();
    let mut data = Body {
        samples: Vec::with_capacity(rows_hint),
        channels: (0..h.channels.len()).map(|_| Vec::with_capacity(rows_hint)).collect(),
        events: Vec::new(),
        first_timestamp: None,
    };
    let cores = std::thread::available_parallelism().map_or(1, std::num::NonZeroUsize::get);
    // two parser threads only where a core is free for the second (the reader/hash takes one)
    let split = cores >= 3;
    let scratch_rows = if split { CHUNK_BYTES / 2 / per_line.max(1) + 16 } else { 0 };
    let mut scratch = Body {
        samples: Vec::with_capacity(scratch_rows),
        channels: (0..h.channels.len()).map(|_| Vec::with_capacity(scratch_rows)).collect(),
        events: Vec::new(),
        first_timestamp: None,
    };
    let mut line_no = h.header_lines + 1;
    /// A filled buffer: its complete lines end at `region_end`, `filled` bytes read, last one.
    type Filled = Result<(Vec<u8>, usize, usize, bool)>;
    std::thread::scope(|sc| -> Result<()> {
        let (to_parse, parse_rx) = std::sync::mpsc::sync_channel::<Filled>(READ_BUFFERS - 2);
        let (back_tx, back) = std::sync::mpsc::channel::<Vec<u8>>();
        let mut hasher = hasher;
        let loc = &loc;
        let reader_thread = sc.spawn(move || {
            let mut buf = buf;
            let (mut filled, mut eof) = (filled, eof);
            // bytes at the start of `buf` already hashed (the partial line carried over)
            let mut fresh = 0;
            let mut buffers = 1;
            loop {
                if let Some(hs) = hasher.as_deref_mut() {
                    hs.update(&buf[fresh..filled]);
                }
                let region_end = if eof {
                    filled
                } else {
                    match memchr::memrchr(b'\n', &buf[..filled]) {
                        Some(p) => p + 1,
                        None => {
                            // line 0: the parser puts in the number of the line it is at
                            let _ = to_parse.send(Err(loc.err(
                                0,
                                1,
                                format!("lines shorter than {MAX_LINE_BYTES} bytes"),
                                format!("a line longer than {CHUNK_BYTES} bytes"),
                            )));
                            return;
                        }
                    }
                };
                if eof {
                    let _ = to_parse.send(Ok((buf, region_end, filled, true)));
                    return;
                }
                // the next buffer: one handed back by the parser, a new one while fewer than
                // READ_BUFFERS exist, else wait for one
                let mut nb = match back.try_recv() {
                    Ok(b) => b,
                    Err(_) if buffers < READ_BUFFERS => {
                        buffers += 1;
                        vec![0u8; CHUNK_BYTES]
                    }
                    Err(_) => match back.recv() {
                        Ok(b) => b,
                        Err(_) => return,
                    },
                };
                let leftover = filled - region_end;
                nb[..leftover].copy_from_slice(&buf[region_end..filled]);
                let full = std::mem::replace(&mut buf, nb);
                if to_parse.send(Ok((full, region_end, filled, false))).is_err() {
                    return;
                }
                fresh = leftover;
                filled = leftover;
                match fill(reader, &mut buf, &mut filled, path) {
                    Ok(e) => eof = e,
                    Err(e) => {
                        let _ = to_parse.send(Err(e));
                        return;
                    }
                }
            }
        });
        let mut start = offset;
        let result = (|| -> Result<()> {
            for msg in parse_rx.iter() {
                let (b, region_end, _filled, eof) = match msg {
                    Err(IngestError::Parse { file, line: 0, column, expected, found }) => {
                        return Err(IngestError::Parse { file, line: line_no, column, expected, found });
                    }
                    other => other?,
                };
                // no separate encoding pass over gigabytes: numeric fields are validated by the
                // number parser, the text fields mrlab keeps (first timestamp, events) are
                // checked as UTF-8
                let region = &b[start..region_end];
                let mid = if split && region.len() > (1 << 20) {
                    memchr::memchr(b'\n', &region[region.len() / 2..])
                        .map_or(region.len(), |p| region.len() / 2 + p + 1)
                } else {
                    region.len()
                };
                let (first, second) = region.split_at(mid);
                let lines_a;
                let mut lines_b = 0;
                if second.is_empty() {
                    lines_a = parse_lines(loc, first, line_no, &h.channels, h.has_events, eof, &mut data)?;
                } else {
                    // the first half straight into the columns, the second into a scratch body
                    // reused across steps; its line numbers are fixed up after
                    scratch.samples.clear();
                    for c in &mut scratch.channels {
                        c.clear();
                    }
                    scratch.events.clear();
                    let (ra, rb) = std::thread::scope(|s| {
                        let sc2 = &mut scratch;
                        let (lr, names, ev) = (&loc, &h.channels, h.has_events);
                        let hb = s.spawn(move || parse_lines(lr, second, 0, names, ev, eof, sc2));
                        let ra = parse_lines(loc, first, line_no, &h.channels, h.has_events, false, &mut data);
                        (ra, hb.join())
                    });
                    lines_a = ra?;
                    lines_b = match rb {
                        Ok(Ok(n)) => n,
                        Ok(Err(IngestError::Parse { file, line, column, expected, found })) => {
                            return Err(IngestError::Parse {
                                file,
                                line: line + line_no + lines_a,
                                column,
                                expected,
                                found,
                            });
                        }
                        Ok(Err(e)) => return Err(e),
                        Err(_) => return Err(IngestError::Settings("parser thread panicked".into())),
                    };
                    let offset_rows = data.samples.len();
                    data.samples.extend_from_slice(&scratch.samples);
                    for (c, v) in data.channels.iter_mut().zip(&scratch.channels) {
                        c.extend_from_slice(v);
                    }
                    data.events.extend(scratch.events.drain(..).map(|(r, e)| (r + offset_rows, e)));
                    if data.first_timestamp.is_none() {
                        data.first_timestamp = scratch.first_timestamp.take();
                    }
                }
                line_no += lines_a + lines_b;
                if let Some(sk) = sink.as_deref_mut() {
                    stream.take(loc, path, &h, sidecar, &mut data, sk)?;
                }
                start = 0;
                if eof {
                    return Ok(());
                }
                let _ = back_tx.send(b);
            }
            Err(IngestError::Settings(format!("{}: the reader thread stopped", path.display())))
        })();
        drop(parse_rx);
        drop(back_tx);
        if reader_thread.join().is_err() {
            return Err(IngestError::Settings("the reader thread panicked".into()));
        }
        result
    })?;
    let n = if sink.is_some() { stream.rows } else { data.samples.len() };
    if n == 0 {
        return Err(loc.err(
            h.header_lines + 1,
            1,
            "at least one data row after the column header",
            "end of file (header only)",
        ));
    }
    // sample numbers must increase by exactly one (a streaming parse checked them per buffer)
    for i in 1..data.samples.len() {
        if data.samples[i] != data.samples[i - 1] + 1 {
            let what = if data.samples[i] <= data.samples[i - 1] {
                "a duplicated or decreasing sample number (non-monotonic time)"
            } else {
                "a gap in the sample numbers"
            };
            return Err(loc.err(
                h.header_lines + 1 + i,
                1,
                format!("sample number {} after {}", data.samples[i - 1] + 1, data.samples[i - 1]),
                format!("{} ({what})", data.samples[i]),
            ));
        }
    }
    if let Some(count) = h.sample_count
        && count != n
    {
        return Err(loc.err(
            h.header_lines + n,
            0,
            format!("{count} samples (Sample Count in the header)"),
            format!("{n} data rows (truncated file?)"),
        ));
    }
    let dt = h.dt_s.ok_or_else(|| loc.err(0, 0, "a 'Sampling Interval' header line", "none"))?;
    // columns
    let first_sample = stream.first_sample.unwrap_or_else(|| data.samples[0]);
    let (mut columns, transforms, scaling) = plan_columns(path, &h, sidecar, first_sample, dt)?;
    let event_samples: Vec<u64> = if sink.is_some() {
        stream.events.iter().map(|(s, _)| *s).collect()
    } else {
        data.events.iter().map(|(r, _)| data.samples[*r]).collect()
    };
    if sink.is_none() {
        let t0 = first_sample as f64;
        columns[0].values = data.samples.iter().map(|&s| (s as f64 - t0) * dt).collect();
        drop(std::mem::take(&mut data.samples));
        for ((col, raw), tr) in columns[1..].iter_mut().zip(std::mem::take(&mut data.channels)).zip(&transforms) {
            let mut values = raw;
            if let Some((f, o)) = *tr {
                for v in &mut values {
                    *v = *v * f + o;
                }
            }
            col.values = values;
        }
    }
    let events: Vec<String> = if sink.is_some() {
        stream.events.into_iter().map(|(_, e)| e).collect()
    } else {
        data.events.into_iter().map(|(_, e)| e).collect()
    };
    let stem_raw = path.file_stem().map(|s| s.to_string_lossy().into_owned()).unwrap_or_default();
    let mut base = conditions_from_name(&stem_raw);
    crate::settings::apply_conditions(&mut base, sidecar)?;
    let mut meta = h.meta;
    if let Some(ts) = &data.first_timestamp {
        meta.push(("First Date/Time".into(), ts.clone()));
    }
    for (ev, sample) in events.iter().zip(&event_samples) {
        meta.push((format!("Event at sample {sample}"), ev.clone()));
    }
    let stem = crate::model::sanitize_id(&stem_raw);
    let whole = Test {
        id: stem.clone(),
        kind: TestKind::DamperRig,
        columns,
        text_columns: Vec::new(),
        conditions: base,
        metadata: meta,
        scaling,
        source_lines: (h.header_lines + 1, h.header_lines + n),
    };
    let Some(seg) = &sidecar.segments else {
        return Ok(vec![whole]);
    };
    let Some(x) = whole.column(Quantity::Displacement) else {
        return Err(IngestError::Settings(format!(
            "{}: splitting into levels needs a displacement channel; give one with --channel \
                NAME=displacement:mm:SCALE",
            path.display()
        )));
    };
    let segs = seg.detector().segments(&x.values, dt);
    if segs.len() != seg.labels.len() {
        let spans: Vec<String> =
            segs.iter().map(|s| format!("{:.2}-{:.2} s", s.start as f64 * dt, s.end as f64 * dt)).collect();
        return Err(IngestError::Settings(format!(
            "{}: {} level labels given but the rest detector found {} active segments ({}); adjust --levels or the \
                sidecar's segments.window_s / min_rest_s",
            path.display(),
            seg.labels.len(),
            segs.len(),
            spans.join(", ")
        )));
    }
    let conv =
        mrlab_core::units::parse_unit(&seg.unit).map_err(|e| IngestError::Settings(format!("segments.unit: {e}")))?;
    let mut out = Vec::with_capacity(segs.len());
    for (k, (s, &label)) in segs.iter().zip(&seg.labels).enumerate() {
        let mut c = whole.conditions.clone();
        let v = conv.to_si(label);
        match seg.by.as_str() {
            "current" => c.current_a = Some(v),
            "frequency" => c.frequency_hz = Some(v),
            "amplitude" => c.amplitude_m = Some(v),
            other => {
                return Err(IngestError::Settings(format!(
                    "segments.by = '{other}': expected current, frequency or amplitude"
                )));
            }
        }
        let columns = whole
            .columns
            .iter()
            .map(|col| Column { values: col.values[s.start..s.end].to_vec(), ..col.clone() })
            .collect();
        let mut scaling = whole.scaling.clone();
        scaling.push(format!(
            "level {} of {}: samples {}..{} ({:.3}-{:.3} s) by rest detection, labelled {} = {} {}",
            k + 1,
            segs.len(),
            s.start + 1,
            s.end,
            s.start as f64 * dt,
            s.end as f64 * dt,
            seg.by,
            label,
            seg.unit
        ));
        out.push(Test {
            id: format!("{stem}.{}{}", seg.by, sanitize(&format!("{label}")).replace('_', "p")),
            kind: TestKind::DamperRig,
            columns,
            text_columns: Vec::new(),
            conditions: c,
            metadata: whole.metadata.clone(),
            scaling,
            source_lines: (h.header_lines + 1 + s.start, h.header_lines + s.end),
        });
    }
    Ok(out)
}

/// How a channel's raw values become its column: `Some((f, o))` for `raw × f + o`, `None`
/// when kept as recorded (volts).
type Transform = Option<(f64, f64)>;

/// The columns of a DAQ record before any value is known: `time_s` from the sample numbers,
/// then each channel with its sidecar scaling (or in volts), their names, units and the
/// scaling lines of the provenance. Used when the record is assembled after parsing and when a
/// streaming writer needs the schema before the first row.
fn plan_columns(
    path: &Path,
    h: &Header,
    sidecar: &Sidecar,
    first_sample: u64,
    dt: f64,
) -> Result<(Vec<Column>, Vec<Transform>, Vec<String>)> {
    let t0 = first_sample as f64;
    let mut scaling = vec![format!("time_s = (Sample Number - {first_sample}) x Sampling Interval {dt} s")];
    let mut columns = vec![Column {
        name: "time_s".into(),
        quantity: Quantity::Time,
        unit: "s".into(),
        source_name: "Sample Number".into(),
        source_unit: String::new(),
        scale: dt,
        offset: -t0 * dt,
        values: Vec::new(),
    }];
    let mut transforms = Vec::new();
    let mut taken = vec!["time_s".to_owned()];
    // a scaling for a channel the file does not have is a typo, not a no-op
    if let Some(missing) = sidecar.channels.keys().find(|k| !h.channels.contains(k)) {
        return Err(IngestError::Settings(format!(
            "{}: channel scaling for '{missing}', which is not in the file; its channels are {}",
            path.display(),
            h.channels.join(", ")
        )));
    }
    for name in &h.channels {
        let (col, tr) = match sidecar.channels.get(name) {
            Some(sc) => {
                let conv = mrlab_core::units::parse_unit(&sc.unit)
                    .map_err(|e| IngestError::Settings(format!("channel {name}: {e}")))?;
                let q = sc.quantity();
                if q != Quantity::Other && q.si_unit() != conv.si_unit {
                    return Err(IngestError::Settings(format!(
                        "channel {name}: unit '{}' is not a unit of {}",
                        sc.unit, sc.quantity
                    )));
                }
                let f = sc.scale * conv.factor;
                let o = sc.offset * conv.factor + conv.offset;
                scaling.push(format!(
                    "{name}: {} [{}] = raw x {} + {}; to SI x{}",
                    sc.quantity, sc.unit, sc.scale, sc.offset, conv.factor
                ));
                let src = if q == Quantity::Other { sc.quantity.clone() } else { name.clone() };
                let cname = canonical_name(q, &src, conv.si_unit, &taken);
                (
                    Column {
                        name: cname,
                        quantity: q,
                        unit: conv.si_unit.into(),
                        source_name: name.clone(),
                        source_unit: "V".into(),
                        scale: f,
                        offset: o,
                        values: Vec::new(),
                    },
                    Some((f, o)),
                )
            }
            None => {
                let cname = canonical_name(Quantity::Other, &format!("{}_V", name.to_lowercase()), "1", &taken);
                (
                    Column {
                        name: cname,
                        quantity: Quantity::Other,
                        unit: "V".into(),
                        source_name: name.clone(),
                        source_unit: "V".into(),
                        scale: 1.0,
                        offset: 0.0,
                        values: Vec::new(),
                    },
                    None,
                )
            }
        };
        taken.push(col.name.clone());
        columns.push(col);
        transforms.push(tr);
    }
    Ok((columns, transforms, scaling))
}

/// Takes the rows of a DAQ record while it is parsed (streaming ingest of one large record).
pub(crate) trait RowSink {
    /// Once, before the first rows: the record's id and its columns (values empty).
    ///
    /// # Errors
    /// Whatever the sink cannot do (create its output).
    fn start(&mut self, id: &str, columns: &[Column]) -> Result<()>;
    /// After each buffer: that buffer's rows as columns (time and scaled channels, in the
    /// order of `start`'s columns).
    ///
    /// # Errors
    /// Whatever the sink cannot do.
    fn rows(&mut self, columns: Vec<Vec<f64>>) -> Result<()>;
}

/// What a streaming parse keeps once a buffer's rows have gone to the sink.
#[derive(Default)]
struct Streamed {
    first_sample: Option<u64>,
    last_sample: Option<u64>,
    rows: usize,
    /// (sample number, text) of each event.
    events: Vec<(u64, String)>,
    transforms: Vec<Transform>,
    dt_s: f64,
}

impl Streamed {
    /// Checks a buffer's sample numbers, hands its rows to the sink and empties the body.
    fn take(
        &mut self,
        loc: &Loc<'_>,
        path: &Path,
        h: &Header,
        sidecar: &Sidecar,
        data: &mut Body,
        sink: &mut dyn RowSink,
    ) -> Result<()> {
        if data.samples.is_empty() {
            return Ok(());
        }
        if self.first_sample.is_none() {
            let dt = h.dt_s.ok_or_else(|| loc.err(0, 0, "a 'Sampling Interval' header line", "none"))?;
            let (columns, transforms, _) = plan_columns(path, h, sidecar, data.samples[0], dt)?;
            let stem_raw = path.file_stem().map(|s| s.to_string_lossy().into_owned()).unwrap_or_default();
            sink.start(&crate::model::sanitize_id(&stem_raw), &columns)?;
            self.first_sample = Some(data.samples[0]);
            self.transforms = transforms;
            self.dt_s = dt;
        }
        // sample numbers must increase by exactly one, across buffers too
        let mut prev = self.last_sample;
        for (i, &s) in data.samples.iter().enumerate() {
            if let Some(p) = prev
                && s != p + 1
            {
                let what = if s <= p {
                    "a duplicated or decreasing sample number (non-monotonic time)"
                } else {
                    "a gap in the sample numbers"
                };
                return Err(loc.err(
                    h.header_lines + 1 + self.rows + i,
                    1,
                    format!("sample number {} after {p}", p + 1),
                    format!("{s} ({what})"),
                ));
            }
            prev = Some(s);
        }
        self.last_sample = prev;
        self.events.extend(data.events.drain(..).map(|(r, e)| (data.samples[r], e)));
        let t0 = self.first_sample.unwrap_or(0) as f64;
        let dt = self.dt_s;
        let mut cols = Vec::with_capacity(1 + data.channels.len());
        cols.push(data.samples.iter().map(|&s| (s as f64 - t0) * dt).collect());
        for (raw, tr) in data.channels.iter().zip(&self.transforms) {
            cols.push(match *tr {
                Some((f, o)) => raw.iter().map(|&v| v * f + o).collect(),
                None => raw.clone(),
            });
        }
        self.rows += data.samples.len();
        data.samples.clear();
        for c in &mut data.channels {
            c.clear();
        }
        sink.rows(cols)
    }
}
