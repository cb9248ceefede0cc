//! # mrlab-ingest
//!
//! Brief overview: reads rheometer and damper-rig files into typed, SI-unit tests and writes one
//! Parquet file per test plus an `index.json` listing all tests with their conditions.
//!
//! * [`parse_file`] detects the [`Format`] of one input and returns its [`Test`]s; every input
//!   error is an [`IngestError::Parse`] naming file, line, column, what was expected and found.
//! * [`ingest`] runs a whole `mrlab ingest` invocation: parses *all* inputs first, and writes
//!   outputs only when every input parsed (each through a temporary file renamed on success),
//!   so a bad input never leaves partial outputs.
//! * [`write_test`] / [`read_test`] store and load a test (zstd, page statistics, SI units in
//!   Arrow field metadata, provenance as JSON in the file metadata).
//! * [`RestDetector`] splits multi-level rig records at the rests between levels.
//! * [`select::Filter`] selects tests by condition (`--where 'current_a >= 0.5'`).
//! * [`frame::Frame`] groups, aggregates and joins result tables by condition (polars, eager).
//! * [`synth`] writes RheoCompass-style exports reconstructed from published τ_y(I) fits
//!   (thesis Table 4.5), so the whole pipeline runs on instrument-format files.
//!
//! Formats: Anton Paar RheoCompass exports (both layouts; UTF-16/UTF-8; English, German, French,
//! Spanish and Italian labels; decimal commas) and RHEOPLUS/32 exports,
//! generic CSV with units in the header, DAQ exports with channel scaling, headerless
//! preprocessed rig columns, and plain tables.

mod clock;
mod error;
mod fastnum;
mod fields;
mod formats;
pub mod frame;
mod index;
mod infer;
pub mod manifest;
mod model;
mod names;
mod parquet_io;
mod segment;
pub mod select;
mod settings;
pub mod synth;
mod text;

use std::path::{Path, PathBuf};

pub use error::{IngestError, Result};
pub use fields::Delimiter;
pub use formats::csv::RawTable;
pub use index::{DatasetIndex, IndexColumn, IndexEntry};
pub use manifest::Manifest;
pub use model::{Column, Conditions, Quantity, Test, TestKind};
pub use names::conditions_from_name;
pub use parquet_io::{Provenance, StoredTest, read_test, write_test};
pub use segment::{RestDetector, Segment};
pub use settings::{
    CONDITIONS, ChannelScaling, Format, IngestSettings, SOURCE_FILTER_KEY, Segmentation, Sidecar, SidecarDefaults,
    SidecarFrom, check_condition, check_rate,
};
pub use text::{Encoding, NumberFormat};

use mrlab_core::Progress;

/// Version recorded as `parser_version` in provenance.
pub const PARSER_VERSION: &str = env!("CARGO_PKG_VERSION");

/// A parsed input file.
#[derive(Debug, Clone)]
pub struct ParsedFile {
    /// The input path.
    pub path: PathBuf,
    /// SHA-256 of its bytes.
    pub sha256: String,
    /// Detected (or forced) format.
    pub format: Format,
    /// Text encoding.
    pub encoding: Encoding,
    /// Tests found.
    pub tests: Vec<Test>,
    /// What was skipped or assumed while parsing (empty intervals, waveform sub-rows).
    pub warnings: Vec<String>,
}

/// Detects the format of decoded text.
pub fn detect_format(path: &Path, text: &str) -> Format {
    if formats::rheocompass::sniff_rheoplus(text) {
        return Format::Rheoplus;
    }
    if formats::rheocompass::sniff(text) {
        return Format::Rheocompass;
    }
    if formats::daq::sniff(text) {
        return Format::Daq;
    }
    if formats::rig::sniff(text) {
        return Format::RigColumns;
    }
    let header = text.lines().find(|l| !l.trim().is_empty() && !l.trim_start().starts_with('#')).unwrap_or("");
    let d = Delimiter::guess(header).unwrap_or(Delimiter::Comma);
    if formats::csv::header_has_units(header, d) || path.extension().is_some_and(|e| e == "txt") {
        Format::Csv
    } else {
        Format::Table
    }
}

/// The sidecar of an input: the one given, else the one `defaults` locate (beside the file,
/// its folder's, the catalog's), else none.
fn sidecar_for<'a>(
    path: &Path,
    given: Option<&'a Sidecar>,
    defaults: &SidecarDefaults,
) -> Result<std::borrow::Cow<'a, Sidecar>> {
    Ok(match given {
        Some(s) => std::borrow::Cow::Borrowed(s),
        None => std::borrow::Cow::Owned(defaults.read_for(path)?.unwrap_or_default()),
    })
}

/// Whether a file's first 64 KiB look like a DAQ export (UTF-16 text never is one).
fn read_head_is_daq(file: &mut std::fs::File, path: &Path) -> Result<bool> {
    let head = read_head(file, path)?;
    let text =
        std::str::from_utf8(&head).unwrap_or_else(|e| std::str::from_utf8(&head[..e.valid_up_to()]).unwrap_or(""));
    Ok(!head.starts_with(&[0xFF, 0xFE]) && !head.starts_with(&[0xFE, 0xFF]) && formats::daq::sniff(text))
}

/// A DAQ record whose channels no sidecar or `--channel` scaled stays in volts: no force, no
/// displacement, and the failure would come later ("no force column"). Names the channels and
/// the two ways to scale them.
fn unscaled_channels_warning(path: &Path, test: &Test) -> Option<String> {
    let raw: Vec<&str> = test
        .columns
        .iter()
        .filter(|c| c.quantity == model::Quantity::Other && c.unit == "V" && c.scale == 1.0)
        .map(|c| c.source_name.as_str())
        .collect();
    let first = raw.first()?;
    // channels left raw beside a scaled force and displacement are the user's choice
    let lacks: Vec<&str> = [(model::Quantity::Force, "force"), (model::Quantity::Displacement, "displacement")]
        .into_iter()
        .filter(|(q, _)| test.column(*q).is_none())
        .map(|(_, n)| n)
        .collect();
    if lacks.is_empty() {
        return None;
    }
    let stem = path.file_stem().map(|s| s.to_string_lossy().into_owned()).unwrap_or_default();
    Some(format!(
        "{}: {} {} unscaled (kept in volts as recorded, so the record has no {} column): give each channel its \
         quantity, unit and scale in a sidecar ({stem}.toml beside the file, [channels.{first}] quantity = \"force\", unit = \"N\", \
         scale = ...) or with --channel {first}=QUANTITY:UNIT:SCALE",
        path.display(),
        if raw.len() == 1 { "channel" } else { "channels" },
        if raw.len() == 1 { format!("{first} is") } else { format!("{} are", raw.join(", ")) },
        lacks.join(" or "),
    ))
}

/// The largest text export read whole (DAQ records are streamed and have no such limit).
pub const MAX_TEXT_BYTES: u64 = 1 << 30;

/// Reads a text export whole, checking it as it arrives: a NUL byte or an invalid UTF-8
/// sequence (in a file without a UTF-16 byte-order mark) stops the read at the chunk that holds
/// it, so `/dev/zero`, a sparse file or a binary file fails at its first bad byte (the decoder
/// then reports it with its line and column); more than [`MAX_TEXT_BYTES`] is refused with the
/// size, before reading when the size is known.
fn read_text_bytes(mut file: std::fs::File, path: &Path) -> Result<Vec<u8>> {
    let too_big = |n: u64| IngestError::Parse {
        file: path.to_path_buf(),
        line: 0,
        column: 0,
        expected: format!(
            "a text export of at most {} MiB (DAQ records, recognised by their header, are streamed without this \
                limit)",
            MAX_TEXT_BYTES >> 20
        ),
        found: format!("{n} bytes"),
    };
    let size = file.metadata().ok().filter(std::fs::Metadata::is_file).map(|m| m.len());
    if let Some(n) = size.filter(|&n| n > MAX_TEXT_BYTES) {
        return Err(too_big(n));
    }
    let mut buf: Vec<u8> = Vec::with_capacity(size.map_or(1 << 20, |n| n as usize + 1));
    let mut chunk = vec![0u8; 1 << 20];
    let mut checked = 0usize; // bytes known to be NUL-free, valid UTF-8
    let mut utf16 = None;
    loop {
        let k = match std::io::Read::read(&mut file, &mut chunk) {
            Ok(0) => break,
            Ok(k) => k,
            Err(e) if e.kind() == std::io::ErrorKind::Interrupted => continue,
            Err(e) => return Err(IngestError::io("reading", path, e)),
        };
        if (buf.len() + k) as u64 > MAX_TEXT_BYTES {
            return Err(too_big(buf.len() as u64 + k as u64));
        }
        buf.extend_from_slice(&chunk[..k]);
        if buf.len() < 2
            || *utf16.get_or_insert_with(|| buf.starts_with(&[0xFF, 0xFE]) || buf.starts_with(&[0xFE, 0xFF]))
        {
            continue;
        }
        let fresh = &buf[checked..];
        let nul = memchr::memchr(0, fresh).is_some();
        match std::str::from_utf8(fresh) {
            Ok(_) if !nul => checked = buf.len(),
            // a multi-byte character split by the chunk boundary: the rest comes next
            Err(e) if e.error_len().is_none() && !nul => checked += e.valid_up_to(),
            // a bad byte: what has been read is enough for the decoder to locate it
            _ => return Ok(buf),
        }
    }
    Ok(buf)
}

/// The first 64 KiB of a file (format sniffing).
fn read_head(file: &mut std::fs::File, path: &Path) -> Result<Vec<u8>> {
    let mut head = vec![0u8; 64 << 10];
    let mut n = 0;
    while n < head.len() {
        match std::io::Read::read(file, &mut head[n..]) {
            Ok(0) => break,
            Ok(k) => n += k,
            Err(e) if e.kind() == std::io::ErrorKind::Interrupted => {}
            Err(e) => return Err(IngestError::io("reading", path, e)),
        }
    }
    head.truncate(n);
    Ok(head)
}

/// Reads, decodes and parses one file.
///
/// # Errors
/// [`IngestError::Parse`] for malformed input, [`IngestError::Io`] when unreadable,
/// [`IngestError::Settings`] for inconsistent sidecar settings.
pub fn parse_file(
    path: &Path,
    format: Option<Format>,
    sidecar: Option<&Sidecar>,
    group_by: Option<&[String]>,
) -> Result<ParsedFile> {
    let sidecar = &*sidecar_for(path, sidecar, &SidecarDefaults::default())?;
    // DAQ records can be gigabytes: they are streamed (bounded memory, hashing overlapped)
    let mut file = std::fs::File::open(path).map_err(|e| IngestError::io("reading", path, e))?;
    let is_daq = format.map_or_else(|| read_head_is_daq(&mut file, path), |f| Ok(f == Format::Daq))?;
    if is_daq {
        std::io::Seek::rewind(&mut file).map_err(|e| IngestError::io("reading", path, e))?;
        let mut hasher = <sha2::Sha256 as sha2::Digest>::new();
        let size = file.metadata().ok().map(|m| m.len());
        let mut reader = std::io::BufReader::with_capacity(1 << 16, file);
        let tests = formats::daq::parse_reader(path, &mut reader, sidecar, size, Some(&mut hasher))?;
        let digest = sha2::Digest::finalize(hasher);
        let sha256 = digest.iter().map(|b| format!("{b:02x}")).collect();
        let mut warnings: Vec<String> =
            sidecar.condition_warnings().into_iter().map(|w| format!("{}: {w}", path.display())).collect();
        warnings.extend(tests.iter().filter_map(|t| unscaled_channels_warning(path, t)).take(1));
        return Ok(ParsedFile {
            path: path.to_path_buf(),
            sha256,
            format: Format::Daq,
            encoding: Encoding::Utf8,
            tests,
            warnings,
        });
    }
    std::io::Seek::rewind(&mut file).map_err(|e| IngestError::io("reading", path, e))?;
    let bytes = read_text_bytes(file, path)?;
    // the hash runs on another core while the text is decoded and parsed
    let (sha256, parsed) = std::thread::scope(|s| {
        let h = s.spawn(|| mrlab_core::sha256_hex(&bytes));
        let parsed = (|| {
            let (text, encoding) = text::decode(&bytes, &error::Loc { file: path })?;
            if text.trim().is_empty() {
                return Err(IngestError::Parse {
                    file: path.to_path_buf(),
                    line: 1,
                    column: 1,
                    expected: "data".into(),
                    found: "an empty file".into(),
                });
            }
            let format = format.unwrap_or_else(|| detect_format(path, &text));
            let (tests, warnings) = parse_text_warn(path, &text, format, sidecar, group_by)?;
            Ok((format, encoding, tests, warnings))
        })();
        (h.join().unwrap_or_default(), parsed)
    });
    let (format, encoding, tests, warnings) = parsed?;
    Ok(ParsedFile { path: path.to_path_buf(), sha256, format, encoding, tests, warnings })
}

/// Parses already-decoded text in a given format (used by [`parse_file`] and by fuzz tests).
///
/// # Errors
/// As [`parse_file`].
pub fn parse_text(
    path: &Path,
    text: &str,
    format: Format,
    sidecar: &Sidecar,
    group_by: Option<&[String]>,
) -> Result<Vec<Test>> {
    parse_text_warn(path, text, format, sidecar, group_by).map(|(t, _)| t)
}

fn parse_text_warn(
    path: &Path,
    text: &str,
    format: Format,
    sidecar: &Sidecar,
    group_by: Option<&[String]>,
) -> Result<(Vec<Test>, Vec<String>)> {
    let mut warnings = Vec::new();
    let head = text.trim_start_matches('\u{feff}').trim_start();
    if matches!(format, Format::Csv | Format::Table)
        && (head.starts_with('{') || head.starts_with('['))
        && serde_json::from_str::<serde::de::IgnoredAny>(text).is_ok()
    {
        return Err(IngestError::Parse {
            file: path.to_path_buf(),
            line: 1,
            column: 1,
            expected: "a rheometer export or a delimited table (CSV, tab or semicolon separated)".into(),
            found:
                "a JSON document (mrlab's own JSON files, such as saved models and results, are not instrument files)"
                    .into(),
        });
    }
    let mut tests = match format {
        Format::Rheocompass | Format::Rheoplus => {
            let dialect = if format == Format::Rheoplus {
                formats::rheocompass::Dialect::Rheoplus
            } else {
                formats::rheocompass::Dialect::RheoCompass
            };
            let (t, w) = formats::rheocompass::parse(path, text, dialect)?;
            warnings = w;
            t
        }
        Format::Csv => formats::csv::parse(path, text, formats::csv::Mode::Measurement, group_by)?,
        Format::Table => formats::csv::parse(path, text, formats::csv::Mode::Table, group_by)?,
        Format::Daq => formats::daq::parse(path, text, sidecar)?,
        Format::RigColumns => formats::rig::parse(path, text, sidecar)?,
    };
    // the conditions a sidecar or `--condition` gives hold for every test of the file; the
    // DAQ and headerless rig parsers apply them themselves (over the file name's)
    if !matches!(format, Format::Daq | Format::RigColumns) && !sidecar.conditions.is_empty() {
        for t in &mut tests {
            let before = t.conditions.clone();
            settings::apply_conditions(&mut t.conditions, sidecar)?;
            for (name, was, now) in [
                ("current_a", before.current_a, t.conditions.current_a),
                ("frequency_hz", before.frequency_hz, t.conditions.frequency_hz),
                ("amplitude_m", before.amplitude_m, t.conditions.amplitude_m),
                ("gap_m", before.gap_m, t.conditions.gap_m),
            ] {
                if let (Some(a), Some(b)) = (was, now)
                    && a != b
                {
                    warnings.push(format!(
                        "{}: test {}: the given condition {name} = {b} replaces the file's {a}",
                        path.display(),
                        t.id
                    ));
                }
            }
            if let (Some(a), Some(b)) = (&before.sample, &t.conditions.sample)
                && a != b
            {
                warnings.push(format!(
                    "{}: test {}: the given sample '{b}' replaces the file's '{a}'",
                    path.display(),
                    t.id
                ));
            }
        }
    }
    warnings.extend(sidecar.condition_warnings().into_iter().map(|w| format!("{}: {w}", path.display())));
    // a rig record's clock: rounded times rebuilt, a given rate applied (DAQ records take
    // theirs from the header's Sampling Interval)
    for t in tests.iter_mut().filter(|t| t.kind == TestKind::DamperRig) {
        warnings.extend(clock::regularise(path, t, sidecar.rate_hz)?);
    }
    // the filter the source applied, kept with each rig record (in its canonical form)
    if let Some(f) = &sidecar.source_filter {
        let f = mrlab_core::filter::LowPass::parse(f)
            .map_err(|m| IngestError::Settings(format!("{}source_filter: {m}", sidecar.source_prefix())))?;
        let rigs: Vec<&mut Test> = tests.iter_mut().filter(|t| t.kind == TestKind::DamperRig).collect();
        if rigs.is_empty() {
            warnings.push(format!(
                "{}: a source filter was given but the file holds no rig record; ignored",
                path.display()
            ));
        }
        for t in rigs {
            t.metadata.retain(|(k, _)| k != settings::SOURCE_FILTER_KEY);
            t.metadata.push((settings::SOURCE_FILTER_KEY.to_owned(), f.name()));
        }
    }
    if sidecar.rate_hz.is_some() && !tests.iter().any(|t| t.kind == TestKind::DamperRig) {
        warnings.push(format!(
            "{}: a rate was given but the file holds no rig record with a time column; ignored",
            path.display()
        ));
    }
    // a damper-rig table (CSV with a header) takes the conditions it lacks from its file name
    // (`10mm1x5Hz0x2A.csv`), as the headerless rig format does
    if matches!(format, Format::Csv | Format::Table) {
        let stem = path.file_stem().map(|s| s.to_string_lossy().into_owned()).unwrap_or_default();
        let named = conditions_from_name(&stem);
        for t in tests.iter_mut().filter(|t| t.kind == TestKind::DamperRig) {
            let c = &mut t.conditions;
            c.current_a = c.current_a.or(named.current_a);
            c.frequency_hz = c.frequency_hz.or(named.frequency_hz);
            c.amplitude_m = c.amplitude_m.or(named.amplitude_m);
        }
    }
    Ok((tests, warnings))
}

/// Decodes bytes (UTF-8 or UTF-16 with BOM) and parses them; the entry point of the
/// no-panic property tests.
///
/// # Errors
/// As [`parse_file`].
pub fn parse_bytes(path: &Path, bytes: &[u8], format: Option<Format>) -> Result<Vec<Test>> {
    let (text, _) = text::decode(bytes, &error::Loc { file: path })?;
    if text.trim().is_empty() {
        return Err(IngestError::Parse {
            file: path.to_path_buf(),
            line: 1,
            column: 1,
            expected: "data".into(),
            found: "an empty file".into(),
        });
    }
    let format = format.unwrap_or_else(|| detect_format(path, &text));
    parse_text(path, &text, format, &Sidecar::default(), None)
}

/// Reads a delimited table without unit conversion (for regression and DOE on any CSV).
///
/// # Errors
/// Unreadable file, bad encoding, ragged rows.
pub fn read_raw_table(path: &Path) -> Result<RawTable> {
    let file = std::fs::File::open(path).map_err(|e| IngestError::io("reading", path, e))?;
    let bytes = read_text_bytes(file, path)?;
    if bytes.starts_with(b"PAR1") {
        // an ingested test: its SI columns by canonical name
        let st = read_test(path)?;
        let t = &st.test;
        let n = t.n_rows();
        let mut names: Vec<String> = t.columns.iter().map(|c| c.name.clone()).collect();
        names.extend(t.text_columns.iter().map(|c| c.0.clone()));
        let cells = (0..n)
            .map(|r| {
                t.columns
                    .iter()
                    .map(|c| Some(c.values[r]).filter(|v| v.is_finite()))
                    .chain(t.text_columns.iter().map(|_| None))
                    .collect()
            })
            .collect();
        let text = (0..n)
            .map(|r| {
                t.columns
                    .iter()
                    .map(|c| c.values[r].to_string())
                    .chain(t.text_columns.iter().map(|c| c.1[r].clone()))
                    .collect()
            })
            .collect();
        return Ok(RawTable { names, cells, text, lines: (1..=n).collect() });
    }
    let (text, _) = text::decode(&bytes, &error::Loc { file: path })?;
    formats::csv::read_raw(path, &text)
}

/// What one `mrlab ingest` run wrote.
#[derive(Debug, Clone, serde::Serialize)]
pub struct IngestOutcome {
    /// Index entries written (one per test), in input order.
    pub written: Vec<IndexEntry>,
    /// Path of the updated index.
    pub index_path: PathBuf,
    /// Parser warnings of every input (skipped intervals, waveform sub-rows).
    pub warnings: Vec<String>,
    /// The sidecar each input was read with when none was given (`FILE: SIDECAR (where from)`).
    pub sidecars: Vec<String>,
}

/// Runs an ingest: parse every input, then write every test and update the index.
///
/// Nothing is written unless all inputs parse. Test ids that collide across inputs get a
/// `.2`, `.3`... suffix in input order.
///
/// # Errors
/// The first input error, or an I/O failure while writing.
pub fn ingest(settings: &IngestSettings, progress: &mut dyn Progress) -> Result<IngestOutcome> {
    if settings.inputs.is_empty() {
        return Err(IngestError::Settings("no input files given".into()));
    }
    // the same file named twice would become two tests of one measurement
    let mut seen: Vec<(PathBuf, usize)> = Vec::new();
    for (i, p) in settings.inputs.iter().enumerate() {
        let key = std::fs::canonicalize(p).unwrap_or_else(|_| p.clone());
        if let Some((_, j)) = seen.iter().find(|(k, _)| *k == key) {
            return Err(IngestError::Settings(format!(
                "{}: given twice (inputs {} and {}); each file is one measurement, name it once",
                p.display(),
                j + 1,
                i + 1
            )));
        }
        seen.push((key, i));
    }
    let sidecars: Vec<String> = if settings.sidecar.is_some() {
        Vec::new()
    } else {
        settings
            .inputs
            .iter()
            .filter_map(|p| {
                settings
                    .sidecars
                    .locate(p)
                    .map(|(s, from)| format!("{}: sidecar {} ({from})", p.display(), s.display()))
            })
            .collect()
    };
    // one large DAQ record: parsed and written at once (row groups encoded while later
    // buffers are parsed)
    if let [single] = settings.inputs.as_slice()
        && let Some((entry, unscaled)) = ingest_daq_streaming(single, settings)?
    {
        let mut index = DatasetIndex::load(&settings.out_dir)?;
        index.upsert([entry.clone()]);
        index.save(&settings.out_dir)?;
        let sidecar = sidecar_for(single, settings.sidecar.as_ref(), &settings.sidecars)?;
        let mut warnings: Vec<String> =
            sidecar.condition_warnings().into_iter().map(|w| format!("{}: {w}", single.display())).collect();
        warnings.extend(unscaled);
        return Ok(IngestOutcome {
            written: vec![entry],
            index_path: settings.out_dir.join(DatasetIndex::FILE),
            warnings,
            sidecars,
        });
    }
    progress.start("parsing", Some(settings.inputs.len() as u64));
    let mut parsed = Vec::with_capacity(settings.inputs.len());
    for p in &settings.inputs {
        let sidecar = sidecar_for(p, settings.sidecar.as_ref(), &settings.sidecars)?;
        parsed.push(parse_file(p, settings.format, Some(&sidecar), settings.group_by.as_deref())?);
        progress.advance(1);
    }
    progress.finish();
    let written = write_parsed(&mut parsed, &settings.out_dir, settings.zstd_level, settings.row_group_rows, progress)?;
    let mut index = DatasetIndex::load(&settings.out_dir)?;
    index.upsert(written.iter().cloned());
    index.save(&settings.out_dir)?;
    let mut warnings: Vec<String> = parsed.iter().flat_map(|f| f.warnings.iter().cloned()).collect();
    // two names, one content (a copy): kept, since the user named both, but said
    for (i, f) in parsed.iter().enumerate() {
        if let Some(first) = parsed[..i].iter().find(|g| g.sha256 == f.sha256) {
            warnings.push(format!(
                "{}: the same bytes as {} (a copy?): both were ingested as separate tests",
                f.path.display(),
                first.path.display()
            ));
        }
    }
    Ok(IngestOutcome { written, index_path: settings.out_dir.join(DatasetIndex::FILE), warnings, sidecars })
}

/// Ingests one DAQ record by streaming: the reader thread reads and hashes, this thread parses,
/// and full row groups are encoded on every core while later buffers are still being parsed;
/// the footer (with the source's SHA-256 in the provenance) is written last and the file
/// renamed into place only when every check passed. `None` when the file is not a DAQ record,
/// its sidecar splits it into levels, or a format other than DAQ is forced: the general path
/// then reads it.
fn ingest_daq_streaming(path: &Path, settings: &IngestSettings) -> Result<Option<(IndexEntry, Option<String>)>> {
    if settings.format.is_some_and(|f| f != Format::Daq) {
        return Ok(None);
    }
    let sidecar = &*sidecar_for(path, settings.sidecar.as_ref(), &settings.sidecars)?;
    if sidecar.segments.is_some() {
        return Ok(None);
    }
    let mut file = std::fs::File::open(path).map_err(|e| IngestError::io("reading", path, e))?;
    let is_daq = settings.format == Some(Format::Daq) || read_head_is_daq(&mut file, path)?;
    if !is_daq {
        return Ok(None);
    }
    std::io::Seek::rewind(&mut file).map_err(|e| IngestError::io("reading", path, e))?;
    let size = file.metadata().ok().map(|m| m.len());
    let mut reader = std::io::BufReader::with_capacity(1 << 16, file);
    let stem_raw = path.file_stem().map(|s| s.to_string_lossy().into_owned()).unwrap_or_default();
    let id = model::sanitize_id(&stem_raw);
    let mut conditions = conditions_from_name(&stem_raw);
    settings::apply_conditions(&mut conditions, sidecar)?;
    let dest_name = format!("{id}.parquet");
    let dest = settings.out_dir.join(&dest_name);
    let mut out = mrlab_core::AtomicFile::create(&dest)?;
    let mut hasher = <sha2::Sha256 as sha2::Digest>::new();
    let (shared, jobs) = parquet_io::stream_queues();
    let (done_tx, done_rx) = std::sync::mpsc::channel();
    let workers = std::thread::available_parallelism().map_or(1, std::num::NonZeroUsize::get);
    let (test, sha) = std::thread::scope(|sc| -> Result<(Test, String)> {
        for _ in 0..workers {
            let d = done_tx.clone();
            let sh = &shared;
            sc.spawn(move || parquet_io::encoder_loop(sh, &d));
        }
        drop(done_tx);
        let mut sink = parquet_io::StreamSink::new(
            &dest,
            out.writer(),
            &shared,
            jobs,
            done_rx,
            conditions,
            settings.zstd_level,
            settings.row_group_rows,
        );
        let mut tests =
            formats::daq::parse_reader_into(path, &mut reader, sidecar, size, Some(&mut hasher), Some(&mut sink))?;
        let test = tests.pop().ok_or_else(|| IngestError::Settings(format!("{}: no test", path.display())))?;
        let sha: String = sha2::Digest::finalize(hasher.clone()).iter().map(|b| format!("{b:02x}")).collect();
        let prov = Provenance {
            test_id: test.id.clone(),
            kind: test.kind,
            source_path: path.to_string_lossy().into_owned(),
            source_sha256: sha,
            parser: Format::Daq.parser_name().to_owned(),
            parser_version: PARSER_VERSION.to_owned(),
            scaling: test.scaling.clone(),
            conditions: test.conditions.clone(),
            metadata: test.metadata.clone(),
            source_lines: test.source_lines,
        };
        sink.finish(&prov)?;
        Ok((test, prov.source_sha256))
    })?;
    out.commit()?;
    let unscaled = unscaled_channels_warning(path, &test);
    Ok(Some((
        IndexEntry {
            id: test.id.clone(),
            file: dest_name,
            kind: test.kind,
            source_path: path.to_string_lossy().into_owned(),
            source_sha256: sha,
            parser: Format::Daq.parser_name().to_owned(),
            n_rows: test.source_lines.1 + 1 - test.source_lines.0,
            columns: test.columns.iter().map(|c| IndexColumn { name: c.name.clone(), unit: c.unit.clone() }).collect(),
            conditions: test.conditions.clone(),
        },
        unscaled,
    )))
}

/// Writes the tests of parsed files as Parquet into `out_dir` (one file per test, provenance
/// in its metadata) and returns their index entries, in input order. Test ids that collide
/// across files get a `.2`, `.3`... suffix in input order. The index itself is not touched.
///
/// # Errors
/// An I/O failure while writing.
pub fn write_parsed(
    parsed: &mut [ParsedFile],
    out_dir: &Path,
    zstd_level: i32,
    row_group_rows: usize,
    progress: &mut dyn Progress,
) -> Result<Vec<IndexEntry>> {
    let mut ids: Vec<String> = Vec::new();
    for f in parsed.iter_mut() {
        for t in &mut f.tests {
            let base = t.id.clone();
            let mut k = 2;
            while ids.contains(&t.id) {
                t.id = format!("{base}.{k}");
                k += 1;
            }
            ids.push(t.id.clone());
        }
    }
    let total: usize = parsed.iter().map(|f| f.tests.len()).sum();
    progress.start("writing parquet", Some(total as u64));
    let mut written = Vec::with_capacity(total);
    for f in parsed.iter() {
        let source_path = f.path.to_string_lossy().into_owned();
        for t in &f.tests {
            let prov = Provenance {
                test_id: t.id.clone(),
                kind: t.kind,
                source_path: source_path.clone(),
                source_sha256: f.sha256.clone(),
                parser: f.format.parser_name().to_owned(),
                parser_version: PARSER_VERSION.to_owned(),
                scaling: t.scaling.clone(),
                conditions: t.conditions.clone(),
                metadata: t.metadata.clone(),
                source_lines: t.source_lines,
            };
            let file = format!("{}.parquet", t.id);
            write_test(&out_dir.join(&file), t, &prov, zstd_level, row_group_rows)?;
            written.push(IndexEntry {
                id: t.id.clone(),
                file,
                kind: t.kind,
                source_path: source_path.clone(),
                source_sha256: f.sha256.clone(),
                parser: prov.parser.clone(),
                n_rows: t.n_rows(),
                columns: t
                    .columns
                    .iter()
                    .map(|c| IndexColumn { name: c.name.clone(), unit: c.unit.clone() })
                    .chain(t.text_columns.iter().map(|(n, _)| IndexColumn { name: n.clone(), unit: "text".into() }))
                    .collect(),
                conditions: t.conditions.clone(),
            });
            progress.advance(1);
        }
    }
    progress.finish();
    Ok(written)
}
