//! Damper-rig records from what ingest reads (ingested Parquet files, ingest output directories
//! selected by condition through their `index.json`, selection manifests, or instrument files
//! parsed on the fly), their grouping for cross-validation, and the rig analysis as condition
//! tables. The CLI (`rig analyze`, `fit damper`, `damper predict`), the lab and the chapters
//! load records here and nowhere else.

use std::path::{Path, PathBuf};

use mrlab_ingest::select::{Filter, Subject};
use mrlab_ingest::{DatasetIndex, Quantity, SidecarDefaults, Test, TestKind};

use crate::analysis::{AnalysisSettings, TestAnalysis};
use crate::identify::{Identified, IdentifySettings};
use crate::model::ModelKind;
use crate::{Command, CommandKind, DamperError, RawRig, Result, RigRecord};

/// A rig record with the conditions ingest found for it.
#[derive(Debug, Clone)]
pub struct LoadedRecord {
    /// The record.
    pub record: RigRecord,
    /// Ingest conditions (SI).
    pub conditions: mrlab_ingest::Conditions,
}

/// Converts an ingested damper-rig test into a record.
///
/// The command is a current or voltage column when the test has one (constant columns become a
/// constant command), else the current in its conditions (file name, sidecar). A column named
/// like a command whose unit ingest could not read is an error, never a silent guess.
///
/// # Errors
/// [`DamperError::Record`] naming the source and column (no force, no displacement, no command,
/// a command in unknown units, non-uniform time, too short).
pub fn record_from_test(test: &Test, source: &str, sha256: &str) -> Result<RigRecord> {
    let col = |q: Quantity| test.column(q).map(|c| c.values.clone());
    for c in &test.columns {
        let n = c.source_name.to_lowercase();
        if c.quantity == Quantity::Other && (n.contains("current") || n.contains("voltage") || n.contains("command")) {
            let head = if c.source_unit.is_empty() {
                c.source_name.clone()
            } else {
                format!("{} ({})", c.source_name, c.source_unit)
            };
            let what = if n.contains("current") {
                format!(
                    "a current in '{}'; expected A or mA (a voltage command belongs in a column named 'voltage (V)')",
                    c.source_unit
                )
            } else {
                format!("a command in '{}'; expected a current (A, mA) or a voltage (V, mV)", c.source_unit)
            };
            return Err(DamperError::Record { source_name: source.to_owned(), column: head, message: what });
        }
    }
    let series = |q: Quantity, kind: CommandKind| -> Option<Command> {
        let v = col(q)?;
        let (lo, hi) = v.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), x| (a.min(*x), b.max(*x)));
        Some(if hi - lo <= 1e-9 * hi.abs().max(1e-12) {
            Command::Constant { value: lo, kind }
        } else {
            Command::Series { values: v, kind }
        })
    };
    let command = series(Quantity::Current, CommandKind::Current)
        .or_else(|| series(Quantity::Voltage, CommandKind::Voltage))
        .or_else(|| test.conditions.current_a.map(|value| Command::Constant { value, kind: CommandKind::Current }));
    let raw = RawRig {
        id: test.id.clone(),
        source: source.to_owned(),
        sha256: sha256.to_owned(),
        t_s: col(Quantity::Time),
        dt_s: None,
        x_m: col(Quantity::Displacement),
        v_m_s: col(Quantity::Velocity),
        f_n: col(Quantity::Force),
        command,
        nominal_frequency_hz: test.conditions.frequency_hz,
        nominal_amplitude_m: test.conditions.amplitude_m,
    };
    let record = RigRecord::new(raw)?;
    // the filter its source applied, as ingest kept it (a sidecar's source_filter)
    match test.metadata.iter().find(|(k, _)| k == mrlab_ingest::SOURCE_FILTER_KEY) {
        Some((_, f)) => {
            let f = crate::LowPass::parse(f).map_err(|m| DamperError::Record {
                source_name: source.to_owned(),
                column: mrlab_ingest::SOURCE_FILTER_KEY.to_owned(),
                message: m,
            })?;
            record.declared_low_pass(f)
        }
        None => Ok(record),
    }
}

fn subject<'a>(t: &'a Test) -> Subject<'a> {
    Subject { id: &t.id, kind: t.kind, conditions: &t.conditions }
}

/// Loads every damper-rig test of `inputs` that `filter` accepts, in a stable order (inputs in
/// the given order; tests of a directory by id).
///
/// An input is an ingested Parquet file, an ingest output directory (with `index.json`), a
/// selection manifest (`mrlab datasets select --manifest`), or an instrument file, parsed with
/// its sidecar when present (beside it, or its folder's; see [`load_records_with`] for the
/// dataset catalog's).
///
/// # Errors
/// Unreadable inputs, malformed files, or records that fail validation.
pub fn load_records(inputs: &[PathBuf], filter: Option<&Filter>) -> Result<Vec<LoadedRecord>> {
    load_records_with(inputs, filter, &SidecarDefaults::default())
}

/// [`load_records`], with instrument files read with the sidecar `sidecars` locate (beside the
/// file, its folder's, or the dataset catalog's for a shipped dataset).
///
/// # Errors
/// As [`load_records`].
pub fn load_records_with(
    inputs: &[PathBuf],
    filter: Option<&Filter>,
    sidecars: &SidecarDefaults,
) -> Result<Vec<LoadedRecord>> {
    let mut out = Vec::new();
    for input in inputs {
        if input.is_dir() && !input.join(DatasetIndex::FILE).exists() {
            // a plain folder of instrument files: each file in name order (sidecars skipped)
            let mut files: Vec<PathBuf> = std::fs::read_dir(input)
                .map_err(|e| DamperError::Dataset {
                    id: input.display().to_string(),
                    message: format!("cannot list: {e}"),
                })?
                .filter_map(|e| e.ok().map(|e| e.path()))
                .filter(|p| {
                    p.is_file()
                        && !p.extension().is_some_and(|e| e == "toml" || e == "json")
                        && !p.file_name().is_some_and(|n| n.to_string_lossy().starts_with('.'))
                })
                .collect();
            files.sort();
            if files.is_empty() {
                return Err(DamperError::Dataset {
                    id: input.display().to_string(),
                    message: "an empty folder: expected instrument files or an `mrlab ingest --out` directory".into(),
                });
            }
            out.extend(load_records_with(&files, filter, sidecars)?);
        } else if input.is_dir() {
            let index = DatasetIndex::load(input)?;
            if index.tests.is_empty() {
                return Err(DamperError::Dataset {
                    id: input.display().to_string(),
                    message: "index.json lists no tests".into(),
                });
            }
            let mut entries: Vec<_> = index.tests.iter().filter(|e| e.kind == TestKind::DamperRig).collect();
            entries.sort_by(|a, b| a.id.cmp(&b.id));
            for e in entries {
                if let Some(f) = filter
                    && !f.matches(&Subject { id: &e.id, kind: e.kind, conditions: &e.conditions })
                {
                    continue;
                }
                let stored = mrlab_ingest::read_test(&input.join(&e.file))?;
                let record =
                    record_from_test(&stored.test, &stored.provenance.source_path, &stored.provenance.source_sha256)?;
                out.push(LoadedRecord { record, conditions: stored.test.conditions.clone() });
            }
        } else if mrlab_ingest::Manifest::sniff(input) {
            // a saved selection: its Parquet files, checked against the directory's index
            let files = mrlab_ingest::Manifest::load(input)?.files(input)?;
            out.extend(load_records_with(&files, filter, sidecars)?);
        } else if input.extension().is_some_and(|e| e.eq_ignore_ascii_case("parquet")) {
            let stored = mrlab_ingest::read_test(input)?;
            if stored.test.kind != TestKind::DamperRig {
                return Err(DamperError::Dataset {
                    id: input.display().to_string(),
                    message: format!("expected a damper-rig test, found a {:?} test", stored.test.kind),
                });
            }
            if filter.is_some_and(|f| !f.matches(&subject(&stored.test))) {
                continue;
            }
            let record =
                record_from_test(&stored.test, &stored.provenance.source_path, &stored.provenance.source_sha256)?;
            out.push(LoadedRecord { record, conditions: stored.test.conditions.clone() });
        } else {
            let sidecar = sidecars.read_for(input)?;
            let parsed = mrlab_ingest::parse_file(input, None, sidecar.as_ref(), None)?;
            let rig: Vec<&Test> = parsed.tests.iter().filter(|t| t.kind == TestKind::DamperRig).collect();
            if rig.is_empty() {
                // a table that looks like a rig record but lacks a column gets the record's own
                // error (which column, what was expected)
                if let Some(t) = parsed
                    .tests
                    .iter()
                    .find(|t| t.column(Quantity::Displacement).is_some() || t.column(Quantity::Force).is_some())
                {
                    record_from_test(t, &input.display().to_string(), &parsed.sha256)?;
                }
                return Err(DamperError::Dataset {
                    id: input.display().to_string(),
                    message: "no damper-rig test in this file (expected columns such as time (s), displacement (mm), \
                        force (N))"
                        .into(),
                });
            }
            for t in rig {
                if filter.is_some_and(|f| !f.matches(&subject(t))) {
                    continue;
                }
                let record = record_from_test(t, &input.display().to_string(), &parsed.sha256)?;
                out.push(LoadedRecord { record, conditions: t.conditions.clone() });
            }
        }
    }
    Ok(out)
}

/// The filter records that carry none are brought onto: the one filter all the others carry
/// (declared by their source or applied), when there is exactly one and some record carries
/// none. `None` when every record carries the same filter or none does, or when the records
/// carry different filters (which no filter can reconcile: one model cannot be trained on them).
pub fn common_filter(filters: impl IntoIterator<Item = Option<crate::LowPass>>) -> Option<crate::LowPass> {
    let mut one: Option<crate::LowPass> = None;
    let mut unfiltered = false;
    for f in filters {
        match (f, one) {
            (None, _) => unfiltered = true,
            (Some(f), None) => one = Some(f),
            (Some(f), Some(o)) if f != o => return None,
            (Some(_), Some(_)) => {}
        }
    }
    one.filter(|_| unfiltered)
}

/// The filter [`onto_common_filter`] applied and the ids of the records it low-passed.
pub type Brought = (crate::LowPass, Vec<String>);

/// Records that carry no filter, low-passed by [`common_filter`] of them all, as a model trained
/// on the others applies it to a record it predicts: a raw DAQ record trained beside its
/// authors' moving-averaged files reaches the model on their footing. Apply before
/// [`RigRecord::preprocessed`]. Returns the records and, when some were filtered, the filter
/// and their ids.
///
/// # Errors
/// A record too short for the filter ([`RigRecord::low_passed`]).
pub fn onto_common_filter(recs: Vec<RigRecord>) -> Result<(Vec<RigRecord>, Option<Brought>)> {
    let Some(f) = common_filter(recs.iter().map(|r| r.low_pass.map(|l| l.filter))) else {
        return Ok((recs, None));
    };
    let mut ids = Vec::new();
    let recs = recs
        .into_iter()
        .map(|r| {
            if r.low_pass.is_some() {
                return Ok(r);
            }
            ids.push(r.id.clone());
            r.low_passed(f)
        })
        .collect::<Result<Vec<_>>>()?;
    Ok((recs, Some((f, ids))))
}

/// Analyses every record as a sinusoid test, in parallel, in input order (one result per
/// record).
///
/// # Errors
/// The outer error is a worker that failed ([`DamperError::Core`]); each record's own result
/// says whether it could be analysed.
pub fn analyze_all(recs: &[&RigRecord], s: &AnalysisSettings) -> Result<Vec<Result<TestAnalysis>>> {
    Ok(mrlab_core::par::par_map(recs.len(), |i| crate::analysis::analyze(recs[i], s), &mut mrlab_core::NullProgress)?)
}

/// Cycle analyses for fitting, in parallel, in input order: sinusoid tests are analysed (and
/// must have at least two cycles), records without a sinusoidal excitation get `None` (they are
/// fitted whole).
///
/// # Errors
/// As [`analyze_all`].
pub fn analyze_all_for_fit(recs: &[&RigRecord], s: &AnalysisSettings) -> Result<Vec<Result<Option<TestAnalysis>>>> {
    Ok(mrlab_core::par::par_map(
        recs.len(),
        |i| crate::analysis::analyze_for_fit(recs[i], s),
        &mut mrlab_core::NullProgress,
    )?)
}

/// Per-test identification of `model` on every record (in parallel, each seeded the same).
///
/// # Errors
/// The first fit that fails.
pub fn fit_per_test(
    model: ModelKind,
    pairs: &[(&RigRecord, Option<&TestAnalysis>)],
    s: &IdentifySettings,
    progress: &mut dyn mrlab_core::Progress,
) -> Result<Vec<Identified>> {
    let layout = crate::model::Layout::per_test(model);
    mrlab_core::par::par_map(
        pairs.len(),
        |i| crate::identify::identify(model, layout.clone(), &[pairs[i]], s, None, &mut ()),
        progress,
    )?
    .into_iter()
    .collect()
}

/// How records are grouped for cross-validation.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum GroupKey {
    /// Same amplitude and frequency.
    Condition,
    /// Same frequency.
    Frequency,
    /// Same amplitude.
    Amplitude,
    /// Same command (current or voltage).
    Command,
    /// Each record alone (leave one record out).
    Record,
}

impl GroupKey {
    /// Parses `condition`, `frequency`, `amplitude`, `current` (or `command`), `record`.
    pub fn parse(s: &str) -> Option<Self> {
        <Self as mrlab_core::Choice>::from_name(s)
    }
}

impl mrlab_core::Choice for GroupKey {
    const ALL: &'static [Self] = &[Self::Condition, Self::Frequency, Self::Amplitude, Self::Command, Self::Record];
    fn name(self) -> &'static str {
        match self {
            Self::Condition => "condition",
            Self::Frequency => "frequency",
            Self::Amplitude => "amplitude",
            Self::Command => "current",
            Self::Record => "record",
        }
    }
    fn aliases(self) -> &'static [&'static str] {
        if self == Self::Command { &["command", "voltage"] } else { &[] }
    }
    fn about(self) -> &'static str {
        match self {
            Self::Condition => "hold out the records of one amplitude and frequency at a time",
            Self::Frequency => "hold out one frequency at a time",
            Self::Amplitude => "hold out one amplitude at a time",
            Self::Command => "hold out one command level (current or voltage) at a time",
            Self::Record => "hold out one record at a time",
        }
    }
}

mrlab_core::choice_display_from_str!(GroupKey);

fn round3(v: f64) -> f64 {
    if v == 0.0 || !v.is_finite() {
        return v;
    }
    let e = v.abs().log10().floor() as i32 - 2;
    let m = 10f64.powi(e);
    (v / m).round() * m
}

/// Nominal (or detected) frequency [Hz] and amplitude [m] of a record, to three digits.
pub fn nominal(rec: &RigRecord, a: Option<&TestAnalysis>) -> (Option<f64>, Option<f64>) {
    let f = rec.nominal_frequency_hz.or_else(|| a.map(|a| a.excitation.frequency_hz)).map(round3);
    let x = rec.nominal_amplitude_m.or_else(|| a.map(|a| a.excitation.amplitude)).map(round3);
    (f, x)
}

/// Groups of record indices sharing a key, labelled, in order of first appearance.
pub fn groups(pairs: &[(&RigRecord, Option<&TestAnalysis>)], key: GroupKey) -> Vec<(String, Vec<usize>)> {
    let mut out: Vec<(String, Vec<usize>)> = Vec::new();
    for (i, (r, a)) in pairs.iter().enumerate() {
        let (f, x) = nominal(r, *a);
        let fs = f.map_or("? Hz".to_owned(), |v| format!("{v} Hz"));
        let xs = x.map_or("? mm".to_owned(), |v| format!("{} mm", round3(v * 1e3)));
        let label = match key {
            GroupKey::Condition => format!("{xs} at {fs}"),
            GroupKey::Frequency => fs,
            GroupKey::Amplitude => xs,
            GroupKey::Command => {
                let (lo, hi) = r.command.range();
                let unit = r.command.kind().unit();
                if lo == hi {
                    format!("{} {unit}", round3(lo))
                } else {
                    format!("{}-{} {unit}", round3(lo), round3(hi))
                }
            }
            GroupKey::Record => r.id.clone(),
        };
        match out.iter_mut().find(|g| g.0 == label) {
            Some(g) => g.1.push(i),
            None => out.push((label, vec![i])),
        }
    }
    out
}

/// The rig analysis as condition tables (built and aggregated with polars).
#[derive(Debug, Clone)]
pub struct CycleTables {
    /// One row per kept cycle: test, condition, command, nominal frequency and amplitude, cycle
    /// number and every metric.
    pub cycles: mrlab_ingest::frame::Frame,
    /// One row per test: mean and cycle-to-cycle sd of every metric, the off-state peak force
    /// of the same condition, controllable force and dynamic range.
    pub tests: mrlab_ingest::frame::Frame,
    /// (test, controllable force [N], dynamic range) for tests with an off-state partner.
    pub dynamic_range: Vec<(String, f64, f64)>,
}

impl CycleTables {
    /// The per-test table as JSON rows.
    pub fn by_test_json(&self) -> serde_json::Value {
        self.tests.to_json()
    }
}

/// Builds the condition tables of analysed records. The controllable force and the dynamic range
/// (eqs. 5.1-5.3 in their measured form) compare each test's mean peak force with the off-state
/// test (command 0) of the same amplitude and frequency: `F_c = F(I) − F(0)`, `D = F(I) / F(0)`.
///
/// # Errors
/// Table operation failures.
pub fn cycle_tables(pairs: &[(&RigRecord, Option<&TestAnalysis>)]) -> Result<CycleTables> {
    use crate::analysis::CYCLE_COLUMNS;
    let mut test = Vec::new();
    let mut cond = Vec::new();
    let mut unit = Vec::new();
    let mut num: Vec<Vec<f64>> = vec![Vec::new(); 4 + CYCLE_COLUMNS.len()];
    for (r, a) in pairs {
        let Some(a) = a else { continue };
        let (f, x) = nominal(r, Some(a));
        let label = groups(&[(*r, Some(a))], GroupKey::Condition).first().map(|g| g.0.clone()).unwrap_or_default();
        for c in &a.cycles {
            test.push(r.id.clone());
            cond.push(label.clone());
            unit.push(r.command.kind().unit().to_owned());
            num[0].push(a.command.unwrap_or(f64::NAN));
            num[1].push(f.unwrap_or(f64::NAN));
            num[2].push(x.unwrap_or(f64::NAN));
            num[3].push(c.index as f64);
            for (k, v) in c.values().iter().enumerate() {
                num[4 + k].push(*v);
            }
        }
    }
    let mut named: Vec<(String, String, Vec<f64>)> = vec![
        ("command".into(), unit.first().cloned().unwrap_or_else(|| "A".into()), std::mem::take(&mut num[0])),
        ("nominal_frequency_hz".into(), "Hz".into(), std::mem::take(&mut num[1])),
        ("nominal_amplitude_m".into(), "m".into(), std::mem::take(&mut num[2])),
        ("cycle".into(), "1".into(), std::mem::take(&mut num[3])),
    ];
    for (k, (name, u)) in CYCLE_COLUMNS.iter().enumerate() {
        named.push(((*name).to_owned(), (*u).to_owned(), std::mem::take(&mut num[4 + k])));
    }
    let cycles = mrlab_ingest::frame::Frame::new(
        vec![("test".into(), test), ("condition".into(), cond), ("command_unit".into(), unit)],
        named,
    )?;
    let metrics: Vec<&str> = CYCLE_COLUMNS.iter().map(|c| c.0).collect();
    let by_test = cycles.group_mean_sd(
        &["test", "condition", "command_unit", "command", "nominal_frequency_hz", "nominal_amplitude_m"],
        &metrics,
    )?;
    let off = by_test
        .filter_eq("command", 0.0)?
        .select(&["condition", "peak_force_n_mean"])?
        .rename("peak_force_n_mean", "off_state_peak_force_n")?;
    let joined = by_test.join_left(&off, &["condition"])?;
    let ids = joined.text("test")?;
    let peak = joined.num("peak_force_n_mean")?;
    let peak_off = joined.num("off_state_peak_force_n")?;
    let fc: Vec<f64> = peak.iter().zip(&peak_off).map(|(p, o)| p - o).collect();
    let d: Vec<f64> = peak.iter().zip(&peak_off).map(|(p, o)| p / o).collect();
    let tests = joined.with_num("controllable_force_n", "N", fc.clone())?.with_num("dynamic_range", "1", d.clone())?;
    let dynamic_range =
        ids.into_iter().zip(fc).zip(d).filter(|((_, f), _)| f.is_finite()).map(|((i, f), d)| (i, f, d)).collect();
    Ok(CycleTables { cycles, tests, dynamic_range })
}

/// Writes `cycles.parquet` and `tests.parquet` into `dir` (zstd, units in the field metadata),
/// each atomically.
///
/// # Errors
/// Table conversion or I/O failures.
pub fn write_tables(dir: &Path, t: &CycleTables) -> Result<()> {
    for (name, frame) in [("cycles", &t.cycles), ("tests", &t.tests)] {
        let test = frame.to_test(name)?;
        let prov = mrlab_ingest::Provenance {
            test_id: name.into(),
            kind: TestKind::Table,
            source_path: "mrlab rig analyze".into(),
            source_sha256: String::new(),
            parser: "mrlab-damper analysis".into(),
            parser_version: mrlab_ingest::PARSER_VERSION.into(),
            scaling: Vec::new(),
            conditions: Default::default(),
            metadata: vec![(
                "description".into(),
                if name == "cycles" {
                    "one row per steady cycle".into()
                } else {
                    "one row per test: mean and sd over its cycles, off-state peak force, controllable force, dynamic \
                        range"
                        .into()
                },
            )],
            source_lines: (1, frame.height()),
        };
        mrlab_ingest::write_test(&dir.join(format!("{name}.parquet")), &test, &prov, 3, 1 << 16)?;
    }
    Ok(())
}
