//! One validated rig test in SI units.

use serde::{Deserialize, Serialize};

use crate::signal::{dominant_frequency, savgol, sg_half_width};
use crate::{DamperError, Result};

/// What the command signal is.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum CommandKind {
    /// Coil current [A].
    Current,
    /// Driver voltage [V].
    Voltage,
}

impl CommandKind {
    /// SI unit symbol.
    pub fn unit(self) -> &'static str {
        match self {
            Self::Current => "A",
            Self::Voltage => "V",
        }
    }
    /// Name used in tables (`current_a`, `voltage_v`).
    pub fn column(self) -> &'static str {
        match self {
            Self::Current => "current_a",
            Self::Voltage => "voltage_v",
        }
    }
}

/// The damper's command during a test: constant (sinusoid tests at one current) or a column
/// that varies within the record (random-excitation tests that switch current or voltage).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "type", rename_all = "snake_case")]
pub enum Command {
    /// One value for the whole record.
    Constant {
        /// The value [A or V].
        value: f64,
        /// Current or voltage.
        kind: CommandKind,
    },
    /// One value per sample.
    Series {
        /// The values [A or V].
        values: Vec<f64>,
        /// Current or voltage.
        kind: CommandKind,
    },
}

impl Command {
    /// Current or voltage.
    pub fn kind(&self) -> CommandKind {
        match self {
            Self::Constant { kind, .. } | Self::Series { kind, .. } => *kind,
        }
    }
    /// The command at sample `i`.
    pub fn at(&self, i: usize) -> f64 {
        match self {
            Self::Constant { value, .. } => *value,
            Self::Series { values, .. } => values.get(i).copied().unwrap_or(f64::NAN),
        }
    }
    /// The constant value, if the command is constant.
    pub fn constant(&self) -> Option<f64> {
        match self {
            Self::Constant { value, .. } => Some(*value),
            Self::Series { .. } => None,
        }
    }
    /// Smallest and largest value.
    pub fn range(&self) -> (f64, f64) {
        match self {
            Self::Constant { value, .. } => (*value, *value),
            Self::Series { values, .. } => values.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| (a.min(*v), b.max(*v))),
        }
    }
}

/// Where the velocity came from.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "type", rename_all = "snake_case")]
pub enum VelocitySource {
    /// A velocity column of the record.
    Measured,
    /// Derived from displacement with a differentiating filter.
    Derived {
        /// The filter, e.g. `Savitzky-Golay order 3, 65 samples (-3 dB at 20 Hz)`.
        filter: String,
    },
}

/// One rig test: uniformly sampled displacement, velocity, acceleration and force, in SI units.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RigRecord {
    /// Test id (stable within a data set).
    pub id: String,
    /// Where it came from (file path), for messages and provenance.
    pub source: String,
    /// SHA-256 of the source file (empty when generated in memory).
    pub sha256: String,
    /// Time of the first sample [s].
    pub t0_s: f64,
    /// Sample interval [s].
    pub dt_s: f64,
    /// Displacement [m].
    pub x_m: Vec<f64>,
    /// Velocity [m/s].
    pub v_m_s: Vec<f64>,
    /// Acceleration [m/s²] (Savitzky-Golay second derivative of the displacement).
    pub a_m_s2: Vec<f64>,
    /// Force [N].
    pub f_n: Vec<f64>,
    /// The command.
    pub command: Command,
    /// Where the velocity came from.
    pub velocity: VelocitySource,
    /// Nominal excitation frequency [Hz] (from the file name or metadata), if known.
    pub nominal_frequency_hz: Option<f64>,
    /// Nominal displacement amplitude [m], if known.
    pub nominal_amplitude_m: Option<f64>,
}

/// The columns of a rig test as read from a file (SI units), before validation.
#[derive(Debug, Clone, Default)]
pub struct RawRig {
    /// Test id.
    pub id: String,
    /// File path (messages).
    pub source: String,
    /// SHA-256 of the file.
    pub sha256: String,
    /// Time [s]; `None` with `dt_s` for records without a time column.
    pub t_s: Option<Vec<f64>>,
    /// Sample interval [s] when there is no time column.
    pub dt_s: Option<f64>,
    /// Displacement [m].
    pub x_m: Option<Vec<f64>>,
    /// Velocity [m/s], if the record has it.
    pub v_m_s: Option<Vec<f64>>,
    /// Force [N].
    pub f_n: Option<Vec<f64>>,
    /// The command.
    pub command: Option<Command>,
    /// Nominal frequency [Hz].
    pub nominal_frequency_hz: Option<f64>,
    /// Nominal amplitude [m].
    pub nominal_amplitude_m: Option<f64>,
}

/// Relative deviation of one time step from the median step above which a record is rejected
/// as non-uniformly sampled.
pub const MAX_STEP_JITTER: f64 = 0.01;

/// Fewest samples a record may have.
pub const MIN_SAMPLES: usize = 16;

impl RigRecord {
    /// Validates the columns and builds the record; derives the velocity (Savitzky-Golay first
    /// derivative, cut-off 20x the dominant frequency, at most 0.4 of the sample rate) when the
    /// record has none, and always the acceleration.
    ///
    /// # Errors
    /// [`DamperError::Record`] naming the file and column: no force or displacement column,
    /// columns of different lengths, non-finite values, non-uniform or non-increasing time, no
    /// command, too few samples.
    pub fn new(raw: RawRig) -> Result<Self> {
        let src = raw.source.as_str();
        let f = raw.f_n.ok_or_else(|| DamperError::record(src, "force", "the record has no force column (expected a column such as 'force (N)')"))?;
        let x = raw.x_m.ok_or_else(|| DamperError::record(src, "displacement", "the record has no displacement column (expected a column such as 'displacement (mm)')"))?;
        let n = f.len();
        if n < MIN_SAMPLES {
            return Err(DamperError::record(src, "force", format!("expected at least {MIN_SAMPLES} samples, found {n}")));
        }
        if x.len() != n {
            return Err(DamperError::record(src, "displacement", format!("expected {n} values (as many as force), found {}", x.len())));
        }
        for (name, col) in [("force", &f), ("displacement", &x)] {
            if let Some(i) = col.iter().position(|v| !v.is_finite()) {
                return Err(DamperError::record(src, name, format!("row {}: expected a finite number, found {}", i + 1, col[i])));
            }
        }
        let (t0, dt) = match (&raw.t_s, raw.dt_s) {
            (Some(t), _) => uniform_step(src, t, n)?,
            (None, Some(dt)) if dt > 0.0 && dt.is_finite() => (0.0, dt),
            _ => return Err(DamperError::record(src, "time", "the record has no time column and no sample interval")),
        };
        let command =
            raw.command.ok_or_else(|| DamperError::record(src, "current", "no command: expected a current (A) or voltage (V) column, or the current in the file name (10mm1Hz0x5A) or a sidecar"))?;
        match &command {
            Command::Constant { value, .. } if !value.is_finite() => return Err(DamperError::record(src, "current", format!("expected a finite command, found {value}"))),
            Command::Series { values, kind } => {
                if values.len() != n {
                    return Err(DamperError::record(src, kind.column(), format!("expected {n} values, found {}", values.len())));
                }
                if let Some(i) = values.iter().position(|v| !v.is_finite()) {
                    return Err(DamperError::record(src, kind.column(), format!("row {}: expected a finite number", i + 1)));
                }
            }
            Command::Constant { .. } => {}
        }
        let fs = 1.0 / dt;
        let f_dom = dominant_frequency(&x, dt).unwrap_or(fs / 50.0);
        let cutoff = (20.0 * f_dom).min(0.4 * fs).max(f_dom);
        let half = sg_half_width(fs, cutoff, 3);
        let (v, velocity) = match raw.v_m_s {
            Some(v) => {
                if v.len() != n {
                    return Err(DamperError::record(src, "velocity", format!("expected {n} values, found {}", v.len())));
                }
                if let Some(i) = v.iter().position(|a| !a.is_finite()) {
                    return Err(DamperError::record(src, "velocity", format!("row {}: expected a finite number", i + 1)));
                }
                (v, VelocitySource::Measured)
            }
            None => (savgol(&x, dt, half, 3, 1), VelocitySource::Derived { filter: format!("Savitzky-Golay order 3, {} samples (-3 dB near {:.3} Hz)", 2 * half + 1, cutoff) }),
        };
        let a = savgol(&x, dt, half, 3, 2);
        Ok(Self {
            id: raw.id,
            source: raw.source,
            sha256: raw.sha256,
            t0_s: t0,
            dt_s: dt,
            x_m: x,
            v_m_s: v,
            a_m_s2: a,
            f_n: f,
            command,
            velocity,
            nominal_frequency_hz: raw.nominal_frequency_hz,
            nominal_amplitude_m: raw.nominal_amplitude_m,
        })
    }

    /// Number of samples.
    pub fn len(&self) -> usize {
        self.f_n.len()
    }

    /// True when the record holds no samples (never, for a validated record).
    pub fn is_empty(&self) -> bool {
        self.f_n.is_empty()
    }

    /// Time of sample `i` [s].
    pub fn t(&self, i: usize) -> f64 {
        self.t0_s + i as f64 * self.dt_s
    }

    /// Duration [s].
    pub fn duration_s(&self) -> f64 {
        (self.len().saturating_sub(1)) as f64 * self.dt_s
    }

    /// Every `k`-th sample (`k = 1`: a copy). The signals are smooth against the sample rate
    /// of a rig (hundreds of samples per cycle), so no anti-alias filter is applied; identification
    /// uses this to search on ~200 samples per cycle and reports metrics at the full rate.
    pub fn decimate(&self, k: usize) -> Self {
        let k = k.max(1);
        if k == 1 {
            return self.clone();
        }
        let pick = |v: &[f64]| v.iter().step_by(k).copied().collect::<Vec<f64>>();
        let command = match &self.command {
            Command::Constant { .. } => self.command.clone(),
            Command::Series { values, kind } => Command::Series { values: pick(values), kind: *kind },
        };
        Self { dt_s: self.dt_s * k as f64, x_m: pick(&self.x_m), v_m_s: pick(&self.v_m_s), a_m_s2: pick(&self.a_m_s2), f_n: pick(&self.f_n), command, ..self.clone() }
    }

    /// The samples `range` as a new record (same id with a suffix).
    pub fn slice(&self, range: std::ops::Range<usize>, suffix: &str) -> Self {
        let r = range.start.min(self.len())..range.end.min(self.len());
        let command = match &self.command {
            Command::Constant { .. } => self.command.clone(),
            Command::Series { values, kind } => Command::Series { values: values[r.clone()].to_vec(), kind: *kind },
        };
        Self {
            id: format!("{}{suffix}", self.id),
            t0_s: self.t(r.start),
            x_m: self.x_m[r.clone()].to_vec(),
            v_m_s: self.v_m_s[r.clone()].to_vec(),
            a_m_s2: self.a_m_s2[r.clone()].to_vec(),
            f_n: self.f_n[r].to_vec(),
            command,
            ..self.clone()
        }
    }
}

/// Start time and sample interval of a uniformly sampled time column.
fn uniform_step(src: &str, t: &[f64], n: usize) -> Result<(f64, f64)> {
    if t.len() != n {
        return Err(DamperError::record(src, "time", format!("expected {n} values (as many as force), found {}", t.len())));
    }
    if let Some(i) = t.iter().position(|v| !v.is_finite()) {
        return Err(DamperError::record(src, "time", format!("row {}: expected a finite time", i + 1)));
    }
    let steps: Vec<f64> = t.windows(2).map(|w| w[1] - w[0]).collect();
    if let Some(i) = steps.iter().position(|d| !(*d > 0.0)) {
        return Err(DamperError::record(src, "time", format!("row {}: time must increase, found {} after {}", i + 2, t[i + 1], t[i])));
    }
    let mut sorted = steps.clone();
    sorted.sort_by(f64::total_cmp);
    let median = sorted[sorted.len() / 2];
    // every step against the median step: a gap or a doubled sample names its row
    for (i, d) in steps.iter().enumerate() {
        if ((d - median) / median).abs() > MAX_STEP_JITTER {
            return Err(DamperError::record(
                src,
                "time",
                format!("non-uniform sampling at row {}: step {d} s where the record's step is {median} s (more than {} % off); resample the record to a uniform rate", i + 2, MAX_STEP_JITTER * 100.0),
            ));
        }
    }
    let dt = (t[n - 1] - t[0]) / (n - 1) as f64;
    Ok((t[0], dt))
}
