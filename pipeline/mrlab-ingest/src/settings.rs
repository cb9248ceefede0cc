//! Ingest settings: resolved from the command line and from sidecar TOML files.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use crate::model::{Conditions, Quantity};
use crate::segment::RestDetector;
use crate::{IngestError, Result};

/// Input formats mrlab reads.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, PartialOrd, Ord)]
#[serde(rename_all = "kebab-case")]
pub enum Format {
    /// Anton Paar RheoCompass text export.
    Rheocompass,
    /// Anton Paar RHEOPLUS/32 text export.
    Rheoplus,
    /// Delimited rheometer or rig file with units in the header.
    Csv,
    /// Plain table (thesis tables): header row, `#` comments, units as name suffixes.
    Table,
    /// DAQ export (`Sample Number, Date/Time, CHANNEL0, ...`).
    Daq,
    /// Preprocessed rig columns `t x v F` without header.
    RigColumns,
}

impl Format {
    /// Parser name recorded in provenance.
    pub fn parser_name(self) -> &'static str {
        match self {
            Self::Rheocompass => "rheocompass",
            Self::Rheoplus => "rheoplus",
            Self::Csv => "csv",
            Self::Table => "table",
            Self::Daq => "daq",
            Self::RigColumns => "rig-columns",
        }
    }
}

impl mrlab_core::Choice for Format {
    const ALL: &'static [Self] =
        &[Self::Rheocompass, Self::Rheoplus, Self::Csv, Self::Table, Self::Daq, Self::RigColumns];
    fn name(self) -> &'static str {
        self.parser_name()
    }
    fn about(self) -> &'static str {
        match self {
            Self::Rheocompass => "Anton Paar RheoCompass text export",
            Self::Rheoplus => "Anton Paar RHEOPLUS/32 text export",
            Self::Csv => "delimited rheometer or rig file with units in the header",
            Self::Table => "plain table: header row, # comments, units as name suffixes",
            Self::Daq => "DAQ export (Sample Number, Date/Time, CHANNEL0, ...)",
            Self::RigColumns => "preprocessed rig columns t x v F without a header",
        }
    }
}

mrlab_core::choice_display_from_str!(Format);

/// Scaling of one DAQ channel: `value[unit] = raw * scale + offset`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ChannelScaling {
    /// What the channel measures (`displacement`, `force`, `velocity`, `current`, `other`).
    pub quantity: String,
    /// Unit of the scaled value (`mm`, `N`, ...).
    pub unit: String,
    /// Multiplicative factor from the raw reading.
    #[serde(default = "one")]
    pub scale: f64,
    /// Additive offset.
    #[serde(default)]
    pub offset: f64,
}

fn one() -> f64 {
    1.0
}

impl ChannelScaling {
    /// Parses `QUANTITY:UNIT:SCALE[:OFFSET]` (the `--channel NAME=...` value).
    ///
    /// # Errors
    /// [`IngestError::Settings`] with the expected form.
    pub fn parse_spec(spec: &str) -> Result<Self> {
        let p: Vec<&str> = spec.split(':').collect();
        let bad = || {
            IngestError::Settings(format!(
                "channel scaling '{spec}': expected QUANTITY:UNIT:SCALE[:OFFSET], e.g. force:N:980.665"
            ))
        };
        if p.len() < 3 || p.len() > 4 {
            return Err(bad());
        }
        let scale = p[2].parse().map_err(|_| bad())?;
        let offset = p.get(3).map(|s| s.parse()).transpose().map_err(|_| bad())?.unwrap_or(0.0);
        let s = Self { quantity: p[0].to_owned(), unit: p[1].to_owned(), scale, offset };
        s.check(spec)?;
        Ok(s)
    }

    /// Quantities a channel may be scaled to.
    pub const QUANTITIES: [&'static str; 8] =
        ["displacement", "force", "velocity", "current", "voltage", "time", "temperature", "other"];

    /// Checks the quantity name and the unit (`what` names the setting in the message).
    ///
    /// # Errors
    /// An unknown quantity (the message lists the valid ones) or unit.
    pub fn check(&self, what: &str) -> Result<()> {
        if !Self::QUANTITIES.contains(&self.quantity.as_str()) {
            return Err(IngestError::Settings(format!(
                "channel scaling '{what}': unknown quantity '{}'; expected one of {}",
                self.quantity,
                Self::QUANTITIES.join(", ")
            )));
        }
        let conv = mrlab_core::units::parse_unit(&self.unit)
            .map_err(|e| IngestError::Settings(format!("channel scaling '{what}': {e}")))?;
        let q = self.quantity();
        if q != Quantity::Other && q.si_unit() != conv.si_unit {
            return Err(IngestError::Settings(format!(
                "channel scaling '{what}': unit '{}' is not a unit of {} (its SI unit is {})",
                self.unit,
                self.quantity,
                q.si_unit()
            )));
        }
        if !(self.scale.is_finite() && self.offset.is_finite()) {
            return Err(IngestError::Settings(format!("channel scaling '{what}': scale and offset must be finite")));
        }
        if self.scale == 0.0 {
            return Err(IngestError::Settings(format!(
                "channel scaling '{what}': a scale of 0 makes every value of the channel {}; expected a non-zero scale",
                self.offset
            )));
        }
        Ok(())
    }

    pub(crate) fn quantity(&self) -> Quantity {
        match self.quantity.as_str() {
            "displacement" => Quantity::Displacement,
            "force" => Quantity::Force,
            "velocity" => Quantity::Velocity,
            "current" => Quantity::Current,
            "voltage" => Quantity::Voltage,
            "time" => Quantity::Time,
            "temperature" => Quantity::Temperature,
            _ => Quantity::Other,
        }
    }
}

/// How a multi-level record is split and what the levels are.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Segmentation {
    /// Condition that differs between levels: `current`, `frequency` or `amplitude`.
    pub by: String,
    /// Unit of the labels (`A`, `Hz`, `mm`).
    pub unit: String,
    /// One label per level, in recording order.
    pub labels: Vec<f64>,
    /// Rest detector window [s].
    #[serde(default)]
    pub window_s: Option<f64>,
    /// Minimum rest between levels [s].
    #[serde(default)]
    pub min_rest_s: Option<f64>,
}

impl Segmentation {
    /// Parses the `--levels BY=LABEL,LABEL,...` value (unit implied by BY: A, Hz, mm).
    ///
    /// # Errors
    /// [`IngestError::Settings`] with the expected form.
    pub fn parse_spec(spec: &str) -> Result<Self> {
        let bad = || {
            IngestError::Settings(format!(
                "levels '{spec}': expected current|frequency|amplitude=L1,L2,..., e.g. current=0,0.25,0.5"
            ))
        };
        let (by, list) = spec.split_once('=').ok_or_else(bad)?;
        let unit = match by {
            "current" => "A",
            "frequency" => "Hz",
            "amplitude" => "mm",
            _ => return Err(bad()),
        };
        let labels = list
            .split(',')
            .map(|s| s.trim().parse::<f64>().ok().filter(|v| v.is_finite()))
            .collect::<Option<Vec<_>>>()
            .ok_or_else(bad)?;
        if labels.is_empty() {
            return Err(bad());
        }
        let s = Self { by: by.to_owned(), unit: unit.to_owned(), labels, window_s: None, min_rest_s: None };
        s.check().map_err(|m| IngestError::Settings(format!("levels '{spec}': {m}")))?;
        Ok(s)
    }

    /// Checks the labels and windows: finite labels, positive frequencies and amplitudes, positive
    /// detector windows.
    ///
    /// # Errors
    /// What is wrong, naming the label.
    pub fn check(&self) -> std::result::Result<(), String> {
        if !["current", "frequency", "amplitude"].contains(&self.by.as_str()) {
            return Err(format!("by = '{}': expected current, frequency or amplitude", self.by));
        }
        if self.labels.is_empty() {
            return Err("expected at least one level label".into());
        }
        for (i, &l) in self.labels.iter().enumerate() {
            if !l.is_finite() || (self.by != "current" && l <= 0.0) {
                let what = if self.by == "current" { "a finite current" } else { "a positive number" };
                return Err(format!(
                    "label {} = {l} {}: expected {what} (a {} level cannot be {l})",
                    i + 1,
                    self.unit,
                    self.by
                ));
            }
        }
        mrlab_core::units::parse_unit(&self.unit).map_err(|e| format!("unit '{}': {e}", self.unit))?;
        for (name, w) in [("window_s", self.window_s), ("min_rest_s", self.min_rest_s)] {
            if w.is_some_and(|w| !(w.is_finite() && w > 0.0)) {
                return Err(format!("{name} = {}: expected a positive number of seconds", w.unwrap_or_default()));
            }
        }
        Ok(())
    }

    pub(crate) fn detector(&self) -> RestDetector {
        let d = RestDetector::default();
        RestDetector {
            window_s: self.window_s.unwrap_or(d.window_s),
            min_rest_s: self.min_rest_s.unwrap_or(d.min_rest_s),
            ..d
        }
    }
}

/// A sidecar TOML describing how to read one rig file.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Sidecar {
    /// Channel scalings by channel name (`CHANNEL0`).
    #[serde(default)]
    pub channels: BTreeMap<String, ChannelScaling>,
    /// Level splitting.
    #[serde(default)]
    pub segments: Option<Segmentation>,
    /// Conditions valid for the whole file (`frequency_hz`, `amplitude_mm`, `current_a`, `sample`).
    #[serde(default)]
    pub conditions: BTreeMap<String, toml::Value>,
    /// Column units of a headerless rig file, in order (default `s mm mm/s N`).
    #[serde(default)]
    pub columns: Option<Vec<String>>,
    /// Sampling rate of a rig record with a time column [Hz]: the time is rebuilt as
    /// t = t0 + i / rate (for a time column printed with too few digits).
    #[serde(default)]
    pub rate_hz: Option<f64>,
    /// The low-pass filter the file's rig records already carry from their source
    /// (`moving-average:34ms`): stored with each record ([`SOURCE_FILTER_KEY`]) so that a model
    /// trained on them applies it to records that do not carry it.
    #[serde(default)]
    pub source_filter: Option<String>,
    /// The file it was read from (named in messages); none when built from flags.
    #[serde(skip)]
    pub source: Option<std::path::PathBuf>,
}

/// A condition value as a label: a text as written, a number in its shortest form.
pub(crate) fn value_text(v: &toml::Value) -> String {
    match v {
        toml::Value::String(s) => s.clone(),
        toml::Value::Integer(i) => i.to_string(),
        toml::Value::Float(x) => x.to_string(),
        toml::Value::Boolean(b) => b.to_string(),
        other => format!("{other:?}"),
    }
}

/// Checks a sampling rate: positive, finite, at most 1 GHz.
///
/// # Errors
/// What was expected and found.
pub fn check_rate(hz: f64) -> std::result::Result<(), String> {
    if hz.is_finite() && hz > 0.0 && hz <= 1e9 {
        Ok(())
    } else {
        Err(format!("expected a sampling rate in (0, 1e9] Hz, found {hz}"))
    }
}

/// The conditions mrlab interprets (any other name is kept as a text label for `--where`).
pub const CONDITIONS: [&str; 6] = ["frequency_hz", "amplitude_mm", "amplitude_m", "current_a", "gap_mm", "sample"];

/// Checks one condition value: a frequency, amplitude or gap must be a positive number, a
/// current a finite number, a sample a text; any other name must be a text or a number.
///
/// # Errors
/// What was expected and found (the caller names the file or the option).
pub fn check_condition(key: &str, v: &toml::Value) -> std::result::Result<(), String> {
    let num = v.as_float().or_else(|| v.as_integer().map(|i| i as f64));
    let found = v.as_str().map_or_else(|| value_text(v), |s| format!("'{s}'"));
    let positive = |unit: &str| match num {
        Some(x) if x.is_finite() && x > 0.0 => Ok(()),
        _ => Err(format!("expected a positive number [{unit}], found {found}")),
    };
    match key {
        "frequency_hz" => positive("Hz"),
        "amplitude_mm" => positive("mm"),
        "amplitude_m" => positive("m"),
        "gap_mm" => positive("mm"),
        "current_a" => match num {
            Some(x) if x.is_finite() => Ok(()),
            _ => Err(format!("expected a finite number [A], found {found}")),
        },
        "sample" => v.as_str().map(|_| ()).ok_or_else(|| format!("expected a text (the sample's name), found {found}")),
        _ => match v {
            toml::Value::String(_) | toml::Value::Integer(_) => Ok(()),
            toml::Value::Float(x) if x.is_finite() => Ok(()),
            _ => Err(format!("expected a text or a finite number, found {found}")),
        },
    }
}

/// The metadata key under which a rig record keeps the filter its source applied (a sidecar's
/// `source_filter`, `mrlab ingest --source-filter`), in [`mrlab_core::filter::LowPass::name`]'s form.
pub const SOURCE_FILTER_KEY: &str = "mrlab.source_filter";

impl Sidecar {
    /// Reads a sidecar file.
    ///
    /// # Errors
    /// I/O failure or invalid TOML (the message names the file and position).
    pub fn read(path: &Path) -> Result<Self> {
        let text = std::fs::read_to_string(path).map_err(|e| IngestError::io("reading", path, e))?;
        let mut s: Self =
            toml::from_str(&text).map_err(|e| IngestError::Settings(format!("{}: {e}", path.display())))?;
        for (name, c) in &s.channels {
            c.check(&format!("{} [channels.{name}]", path.display()))?;
        }
        for (k, v) in &s.conditions {
            check_condition(k, v)
                .map_err(|m| IngestError::Settings(format!("{}: [conditions] {k}: {m}", path.display())))?;
        }
        if let Some(r) = s.rate_hz {
            check_rate(r).map_err(|m| IngestError::Settings(format!("{}: rate_hz: {m}", path.display())))?;
        }
        if let Some(f) = &s.source_filter {
            mrlab_core::filter::LowPass::parse(f)
                .map_err(|m| IngestError::Settings(format!("{}: source_filter: {m}", path.display())))?;
        }
        if let Some(seg) = &s.segments {
            seg.check().map_err(|m| IngestError::Settings(format!("{}: [segments] {m}", path.display())))?;
        }
        s.source = Some(path.to_path_buf());
        Ok(s)
    }

    /// `FILE: ` when read from a file, else nothing (a prefix for messages).
    pub(crate) fn source_prefix(&self) -> String {
        self.source.as_ref().map_or_else(String::new, |p| format!("{}: ", p.display()))
    }

    /// Warnings for conditions mrlab does not interpret (kept as text labels), naming each.
    pub fn condition_warnings(&self) -> Vec<String> {
        self.conditions
            .keys()
            .filter(|k| !CONDITIONS.contains(&k.as_str()))
            .map(|k| {
                format!(
                    "{}condition '{k}' is not one mrlab interprets ({}); kept as a label for --where",
                    self.source_prefix(),
                    CONDITIONS.join(", ")
                )
            })
            .collect()
    }

    /// The sidecar of an input file: `FILE.toml` (e.g. `ME5mm3Hz.txt.toml`) or, failing that,
    /// the file name with its extension replaced (`ME5mm3Hz.toml`).
    pub fn beside(input: &Path) -> Option<std::path::PathBuf> {
        let mut p = input.as_os_str().to_owned();
        p.push(".toml");
        let full = std::path::PathBuf::from(p);
        if full.exists() {
            return Some(full);
        }
        let swapped = input.with_extension("toml");
        (input.extension().is_some_and(|e| e != "toml") && swapped.exists()).then_some(swapped)
    }
}

/// Where the sidecar of a file comes from when none is given: beside the file (`NAME.toml`,
/// `NAME.ext.toml`), else its folder's (`FOLDER.toml` beside the folder: one sidecar for every file
/// of a folder, e.g. the filter a source applied to all its records), else the dataset catalog's
/// (`sidecar` of a shipped dataset that holds the file, e.g. the channel scaling of a raw DAQ
/// export). The first found is used whole; sidecars are not merged.
#[derive(Debug, Clone, Default)]
pub struct SidecarDefaults {
    catalog: Option<mrlab_core::catalog::Catalog>,
}

impl SidecarDefaults {
    /// Sidecars beside files and folders, and those `catalog` names for its datasets.
    pub fn from_catalog(catalog: mrlab_core::catalog::Catalog) -> Self {
        Self { catalog: Some(catalog) }
    }

    /// The sidecar file for `input`, if any (see the type's documentation for the order), with
    /// where it was found.
    pub fn locate(&self, input: &Path) -> Option<(std::path::PathBuf, SidecarFrom)> {
        if let Some(p) = Sidecar::beside(input) {
            return Some((p, SidecarFrom::Beside));
        }
        if let Some(dir) = input.parent().filter(|d| !d.as_os_str().is_empty() && d.parent().is_some()) {
            let mut p = dir.as_os_str().to_owned();
            p.push(".toml");
            let p = std::path::PathBuf::from(p);
            if p.is_file() {
                return Some((p, SidecarFrom::Folder));
            }
        }
        let c = self.catalog.as_ref()?;
        let with_sidecar = || c.datasets.iter().filter(|d| d.sidecar.is_some());
        let d = match with_sidecar().find(|d| c.holds(d, input)) {
            Some(d) => d,
            // a copy elsewhere: recognised by its bytes
            None if with_sidecar().any(|d| !d.sha256.is_empty()) => {
                let h = file_sha256(input)?;
                with_sidecar().find(|d| d.sha256.iter().any(|k| k.eq_ignore_ascii_case(&h)))?
            }
            None => return None,
        };
        Some((c.sidecar(d)?, SidecarFrom::Catalog(d.id.clone())))
    }

    /// Reads the sidecar [`SidecarDefaults::locate`] finds for `input`.
    ///
    /// # Errors
    /// As [`Sidecar::read`].
    pub fn read_for(&self, input: &Path) -> Result<Option<Sidecar>> {
        self.locate(input).map(|(p, _)| Sidecar::read(&p)).transpose()
    }
}

/// Files larger than this are not recognised as copies of a catalogued dataset by their bytes (the
/// shipped datasets with a sidecar hold files of at most a few MiB; hashing a user's multi-GiB DAQ
/// export to find out would cost seconds for nothing).
pub const RECOGNISED_COPY_MAX_BYTES: u64 = 64 << 20;

/// The SHA-256 of a regular file of at most [`RECOGNISED_COPY_MAX_BYTES`], streamed (none for a
/// larger file, a device or a pipe, which are never catalogued, or one that cannot be read: the
/// reader reports that).
fn file_sha256(path: &Path) -> Option<String> {
    use sha2::Digest as _;
    use std::io::Read as _;
    let meta = std::fs::metadata(path).ok()?;
    if !meta.is_file() || meta.len() > RECOGNISED_COPY_MAX_BYTES {
        return None;
    }
    let mut f = std::fs::File::open(path).ok()?.take(RECOGNISED_COPY_MAX_BYTES + 1);
    let mut h = sha2::Sha256::new();
    std::io::copy(&mut f, &mut h).ok()?;
    Some(h.finalize().iter().map(|b| format!("{b:02x}")).collect())
}

/// Where [`SidecarDefaults::locate`] found a sidecar.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum SidecarFrom {
    /// Beside the file.
    Beside,
    /// Beside the file's folder (`FOLDER.toml`).
    Folder,
    /// Named by the dataset catalog for the dataset (its id) that holds the file.
    Catalog(String),
}

impl std::fmt::Display for SidecarFrom {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Self::Beside => f.write_str("beside the file"),
            Self::Folder => f.write_str("its folder's"),
            Self::Catalog(id) => write!(f, "the dataset catalog's for {id}"),
        }
    }
}

/// Settings of one `mrlab ingest` invocation.
#[derive(Debug, Clone, Default)]
pub struct IngestSettings {
    /// Input files.
    pub inputs: Vec<PathBuf>,
    /// Output directory (Parquet files and `index.json`).
    pub out_dir: PathBuf,
    /// Force a format instead of detecting it.
    pub format: Option<Format>,
    /// Sidecar applied to every input (overrides a `<file>.toml` next to the input).
    pub sidecar: Option<Sidecar>,
    /// Where an input's sidecar is found when `sidecar` is none.
    pub sidecars: SidecarDefaults,
    /// Columns to split generic CSV files by (overrides automatic detection).
    pub group_by: Option<Vec<String>>,
    /// Zstd level for Parquet (1-22).
    pub zstd_level: i32,
    /// Rows per Parquet row group.
    pub row_group_rows: usize,
}

impl IngestSettings {
    /// Settings with the defaults used by `make`.
    pub fn new(inputs: Vec<PathBuf>, out_dir: PathBuf) -> Self {
        Self { inputs, out_dir, zstd_level: 3, row_group_rows: 1 << 20, ..Self::default() }
    }
}

/// Applies `[conditions]` of a sidecar (`frequency_hz`, `amplitude_mm`, `amplitude_m`,
/// `current_a`, `gap_mm`, `sample`; anything else is kept as an "other" condition).
pub(crate) fn apply_conditions(c: &mut Conditions, sidecar: &Sidecar) -> Result<()> {
    for (k, v) in &sidecar.conditions {
        check_condition(k, v)
            .map_err(|m| IngestError::Settings(format!("{}condition '{k}': {m}", sidecar.source_prefix())))?;
        let num = v.as_float().or_else(|| v.as_integer().map(|i| i as f64)).unwrap_or(f64::NAN);
        let text = value_text(v);
        match k.as_str() {
            "frequency_hz" => c.frequency_hz = Some(num),
            "amplitude_mm" => c.amplitude_m = Some(num * 1e-3),
            "amplitude_m" => c.amplitude_m = Some(num),
            "current_a" => c.current_a = Some(num),
            "gap_mm" => c.gap_m = Some(num * 1e-3),
            "sample" => c.sample = Some(text.clone()),
            _ => {
                c.other.insert(k.clone(), text.clone());
            }
        }
    }
    Ok(())
}
