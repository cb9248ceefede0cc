//! One validated rig test in SI units.

use serde::{Deserialize, Serialize};

use crate::signal::{dominant_frequency, savgol, sg_half_width};
pub use mrlab_core::filter::{LowPass, MAX_LOW_PASS_WINDOW_S};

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
            Self::Series { values, .. } => {
                values.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| (a.min(*v), b.max(*v)))
            }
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
    /// What [`RigRecord::preprocessed`] removed (`None`: the record as read).
    #[serde(default)]
    pub preprocessing: Option<Preprocessed>,
    /// The low-pass filter the record carries: one its source applied (declared), or one
    /// [`RigRecord::low_passed`] applied (`None`: none known).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub low_pass: Option<LowPassed>,
}

/// Who applied a record's low-pass filter.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum LowPassBy {
    /// The record's source (declared with the record).
    Source,
    /// mrlab ([`RigRecord::low_passed`]).
    Mrlab,
}

/// The low-pass filter a record carries.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct LowPassed {
    /// The filter.
    pub filter: LowPass,
    /// Who applied it.
    pub by: LowPassBy,
    /// Its window in samples at the record's rate (0: not known, a declared filter).
    pub samples: usize,
}

impl LowPassed {
    /// One line for outputs.
    pub fn describe(&self) -> String {
        match self.by {
            LowPassBy::Source => format!("low-passed by its source ({}, declared)", self.filter.name()),
            LowPassBy::Mrlab => {
                format!("low-passed by mrlab ({}: {} samples, centred)", self.filter.name(), self.samples)
            }
        }
    }
}

/// How a record is prepared before it is analysed, fitted or predicted.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum Preprocess {
    /// What `mrlab rig analyze` does: the offsets removed as [`Preprocess::Offsets`], then, for a
    /// sinusoid test, force and displacement smoothed by a zero-phase Savitzky-Golay filter at
    /// [`crate::analysis::DEFAULT_SMOOTHING`] times the excitation frequency, and a derived
    /// velocity and the acceleration taken from the smoothed displacement (random excitation:
    /// offsets only). A raw DAQ record and an authors' filtered file then reach a model alike.
    #[default]
    Rig,
    /// Displacement: offset and drift (a straight line, fitted together with the excitation's
    /// sinusoid for a sinusoid test); force: its mean over whole cycles (the whole record for
    /// random excitation); a derived velocity loses the drift with the displacement.
    Offsets,
    /// The record as read.
    None,
}

impl Preprocess {
    /// `rig`, `offsets`, `none`.
    pub fn name(self) -> &'static str {
        match self {
            Self::Rig => "rig",
            Self::Offsets => "offsets",
            Self::None => "none",
        }
    }

    /// Parses `rig` / `offsets` / `none`.
    pub fn parse(s: &str) -> Option<Self> {
        <Self as mrlab_core::Choice>::from_name(s)
    }

    /// One line for outputs.
    pub fn describe(self) -> &'static str {
        match self {
            Self::Rig => {
                "displacement offset and drift and the mean force removed, force and displacement smoothed \
                    (zero-phase, 30x the excitation frequency) as rig analyze does"
            }
            Self::Offsets => "displacement offset and drift and the mean force removed",
            Self::None => "records as read (no offset removal)",
        }
    }
}

impl mrlab_core::Choice for Preprocess {
    const ALL: &'static [Self] = &[Self::Rig, Self::Offsets, Self::None];
    fn name(self) -> &'static str {
        Preprocess::name(self)
    }
    fn about(self) -> &'static str {
        self.describe()
    }
}

mrlab_core::choice_display_from_str!(Preprocess);

/// What preprocessing removed from one record.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Preprocessed {
    /// How.
    pub how: Preprocess,
    /// Displacement offset at the first sample [m].
    pub displacement_offset_m: f64,
    /// Displacement drift [m/s].
    pub displacement_drift_m_s: f64,
    /// Mean force removed [N].
    pub force_offset_n: f64,
    /// Whether the offsets were taken against a sinusoid (whole cycles) or the whole record.
    pub sinusoid: bool,
    /// Cut-off of the zero-phase smoothing [Hz] (`None`: not smoothed).
    #[serde(default)]
    pub smoothing_hz: Option<f64>,
}

impl Preprocessed {
    /// One line for outputs (`x offset −30.12 mm, drift 0.004 mm/s; mean force 41.3 N removed`).
    pub fn describe(&self) -> String {
        match self.how {
            Preprocess::None => Preprocess::None.describe().to_owned(),
            Preprocess::Rig | Preprocess::Offsets => format!(
                "displacement offset {:.3} mm and drift {:.4} mm/s, mean force {:.2} N removed ({}){}",
                self.displacement_offset_m * 1e3,
                self.displacement_drift_m_s * 1e3,
                self.force_offset_n,
                if self.sinusoid { "over whole cycles of the sinusoid" } else { "over the whole record" },
                self.smoothing_hz.map_or_else(String::new, |fc| format!(
                    "; force and displacement smoothed (zero-phase Savitzky-Golay, -3 dB near {fc:.3} Hz)"
                ))
            ),
        }
    }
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
        let f = raw.f_n.ok_or_else(|| {
            DamperError::record(src, "force", "the record has no force column (expected a column such as 'force (N)')")
        })?;
        let x = raw.x_m.ok_or_else(|| {
            DamperError::record(
                src,
                "displacement",
                "the record has no displacement column (expected a column such as 'displacement (mm)')",
            )
        })?;
        let n = f.len();
        if n < MIN_SAMPLES {
            return Err(DamperError::record(
                src,
                "force",
                format!("expected at least {MIN_SAMPLES} samples, found {n}"),
            ));
        }
        if x.len() != n {
            return Err(DamperError::record(
                src,
                "displacement",
                format!("expected {n} values (as many as force), found {}", x.len()),
            ));
        }
        for (name, col) in [("force", &f), ("displacement", &x)] {
            if let Some(i) = col.iter().position(|v| !v.is_finite()) {
                return Err(DamperError::record(
                    src,
                    name,
                    format!("row {}: expected a finite number, found {}", i + 1, col[i]),
                ));
            }
        }
        let (t0, dt) = match (&raw.t_s, raw.dt_s) {
            (Some(t), _) => uniform_step(src, t, n)?,
            (None, Some(dt)) if dt > 0.0 && dt.is_finite() => (0.0, dt),
            _ => return Err(DamperError::record(src, "time", "the record has no time column and no sample interval")),
        };
        let command = raw.command.ok_or_else(|| {
            DamperError::record(
                src,
                "current",
                "no command: expected a current (A) or \
                voltage (V) column, or the current in the file name (10mm1Hz0x5A) or a sidecar",
            )
        })?;
        match &command {
            Command::Constant { value, .. } if !value.is_finite() => {
                return Err(DamperError::record(src, "current", format!("expected a finite command, found {value}")));
            }
            Command::Series { values, kind } => {
                if values.len() != n {
                    return Err(DamperError::record(
                        src,
                        kind.column(),
                        format!("expected {n} values, found {}", values.len()),
                    ));
                }
                if let Some(i) = values.iter().position(|v| !v.is_finite()) {
                    return Err(DamperError::record(
                        src,
                        kind.column(),
                        format!("row {}: expected a finite number", i + 1),
                    ));
                }
            }
            Command::Constant { .. } => {}
        }
        let (derived_v, filter, a) = derive(&x, dt);
        let (v, velocity) = match raw.v_m_s {
            Some(v) => {
                if v.len() != n {
                    return Err(DamperError::record(
                        src,
                        "velocity",
                        format!("expected {n} values, found {}", v.len()),
                    ));
                }
                if let Some(i) = v.iter().position(|a| !a.is_finite()) {
                    return Err(DamperError::record(
                        src,
                        "velocity",
                        format!("row {}: expected a finite number", i + 1),
                    ));
                }
                (v, VelocitySource::Measured)
            }
            None => (derived_v, VelocitySource::Derived { filter }),
        };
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
            preprocessing: None,
            low_pass: None,
        })
    }

    /// The record with its velocity derived from its displacement (as for a record without a
    /// velocity column), replacing a measured one: compares records whose velocities were made
    /// differently (a one-sided difference against a derived one) on one footing.
    #[must_use]
    pub fn with_derived_velocity(mut self) -> Self {
        if self.velocity == VelocitySource::Measured {
            let (v, filter, _) = derive(&self.x_m, self.dt_s);
            self.v_m_s = v;
            self.velocity = VelocitySource::Derived { filter };
        }
        self
    }

    /// The record declared to carry `filter` from its source (nothing is changed but the label).
    ///
    /// # Errors
    /// [`DamperError::Record`] when the record already carries another filter (a sidecar's
    /// `source_filter` against a flag).
    pub fn declared_low_pass(mut self, filter: LowPass) -> Result<Self> {
        match self.low_pass {
            Some(had) if had.filter != filter => Err(DamperError::record(
                &self.source,
                "force",
                format!("declared as {}, but the record is already {}", filter.name(), had.describe()),
            )),
            Some(_) => Ok(self),
            None => {
                self.low_pass = Some(LowPassed { filter, by: LowPassBy::Source, samples: 0 });
                Ok(self)
            }
        }
    }

    /// The record low-passed by `filter` (force, displacement and a measured velocity; a
    /// derived velocity and the acceleration derived again from the filtered displacement; a
    /// command series sampled at each window's centre). Apply it before [`RigRecord::preprocessed`],
    /// as a rig's pipeline filters before it removes offsets.
    ///
    /// # Errors
    /// [`DamperError::Record`] when the record already carries a filter (filtering twice is
    /// another filter), or when fewer than [`MIN_SAMPLES`] samples would remain.
    pub fn low_passed(mut self, filter: LowPass) -> Result<Self> {
        if let Some(had) = &self.low_pass {
            return Err(DamperError::record(
                &self.source,
                "force",
                format!(
                    "the record is already {}; low-passing it again with {} would be another filter",
                    had.describe(),
                    filter.name()
                ),
            ));
        }
        let w = filter.samples(self.dt_s);
        let n = self.len();
        if n < w + MIN_SAMPLES {
            return Err(DamperError::record(
                &self.source,
                "force",
                format!(
                    "{} is {w} samples at {:.6} s: the record's {n} samples would leave fewer than {MIN_SAMPLES}",
                    filter.name(),
                    self.dt_s
                ),
            ));
        }
        let avg = |v: &[f64]| -> Vec<f64> {
            // a running sum, summed afresh every 4096 windows so that its rounding cannot
            // accumulate over a long record
            let mut out = Vec::with_capacity(v.len() + 1 - w);
            let mut acc: f64 = v[..w].iter().sum();
            out.push(acc / w as f64);
            for k in w..v.len() {
                acc = if (k - w + 1).is_multiple_of(4096) {
                    v[k + 1 - w..=k].iter().sum()
                } else {
                    acc + v[k] - v[k - w]
                };
                out.push(acc / w as f64);
            }
            out
        };
        if w > 1 {
            self.x_m = avg(&self.x_m);
            self.f_n = avg(&self.f_n);
            let m = self.x_m.len();
            if let Command::Series { values, .. } = &mut self.command {
                *values = values[w / 2..w / 2 + m].to_vec();
            }
            let (v, filt, a) = derive(&self.x_m, self.dt_s);
            self.v_m_s = match self.velocity {
                VelocitySource::Measured => avg(&self.v_m_s),
                VelocitySource::Derived { .. } => {
                    self.velocity = VelocitySource::Derived { filter: filt };
                    v
                }
            };
            self.a_m_s2 = a;
            self.t0_s += (w - 1) as f64 * 0.5 * self.dt_s;
        }
        self.low_pass = Some(LowPassed { filter, by: LowPassBy::Mrlab, samples: w });
        Ok(self)
    }

    /// The record with its offsets removed as `how` says (see [`Preprocess`]); what was removed
    /// is kept in [`RigRecord::preprocessing`]. Preprocessing a record twice removes nothing
    /// more the second time (and keeps the first record of what was removed).
    #[must_use]
    pub fn preprocessed(mut self, how: Preprocess) -> Self {
        if how == Preprocess::None {
            self.preprocessing.get_or_insert(Preprocessed {
                how,
                displacement_offset_m: 0.0,
                displacement_drift_m_s: 0.0,
                force_offset_n: 0.0,
                sinusoid: false,
                smoothing_hz: None,
            });
            return self;
        }
        if self.preprocessing.is_some_and(|p| p.how != Preprocess::None) {
            return self;
        }
        let (n, dt) = (self.len(), self.dt_s);
        // the excitation from the middle 60 % of the record, as the rig analysis reads it
        let mid = &self.x_m[n / 5..(4 * n / 5).max(n / 5 + 1)];
        let sine =
            crate::signal::fit_sine(if mid.len() >= 16 { mid } else { &self.x_m }, dt, &self.source, "displacement")
                .ok()
                .filter(|s| s.r2 >= crate::analysis::MIN_SINE_R2);
        let (x_off, x_drift) = match &sine {
            Some(s) => crate::signal::remove_line_with_sine(&mut self.x_m, dt, s.frequency_hz),
            None => crate::signal::detrend(&mut self.x_m, crate::signal::Detrend::Linear),
        };
        if matches!(self.velocity, VelocitySource::Derived { .. }) {
            let d = x_drift / dt;
            self.v_m_s.iter_mut().for_each(|v| *v -= d);
        }
        // the force's mean over whole cycles (between the first and last up-crossing of the
        // displacement), else over the record
        let window = sine
            .as_ref()
            .map(|s| crate::signal::up_crossings(&self.x_m, 0.0, 0.3 * s.amplitude))
            .filter(|u| u.len() >= 2)
            .map_or(0..n, |u| (u[0].ceil() as usize).min(n - 1)..(u[u.len() - 1].floor() as usize + 1).min(n));
        let part = &self.f_n[window];
        let f_off = if part.is_empty() { 0.0 } else { part.iter().sum::<f64>() / part.len() as f64 };
        self.f_n.iter_mut().for_each(|v| *v -= f_off);
        // the rig analysis's smoothing, for sinusoid tests (a random excitation has no
        // excitation frequency to scale the cut-off with)
        let mut smoothing_hz = None;
        if let (Preprocess::Rig, Some(s)) = (how, &sine) {
            let fs = 1.0 / dt;
            let fc = (crate::analysis::DEFAULT_SMOOTHING * s.frequency_hz).min(0.4 * fs);
            let half = sg_half_width(fs, fc, 3);
            if 2 * half + 1 < n {
                self.x_m = savgol(&self.x_m, dt, half, 3, 0);
                self.f_n = savgol(&self.f_n, dt, half, 3, 0);
                if matches!(self.velocity, VelocitySource::Derived { .. }) {
                    self.v_m_s = savgol(&self.x_m, dt, half, 3, 1);
                    self.velocity = VelocitySource::Derived {
                        filter: format!(
                            "Savitzky-Golay order 3, {} samples (-3 dB near {fc:.3} Hz) of the smoothed displacement",
                            2 * half + 1
                        ),
                    };
                }
                self.a_m_s2 = savgol(&self.x_m, dt, half, 3, 2);
                smoothing_hz = Some(fc);
            }
        }
        self.preprocessing = Some(Preprocessed {
            how,
            displacement_offset_m: x_off,
            displacement_drift_m_s: x_drift / dt,
            force_offset_n: f_off,
            sinusoid: sine.is_some(),
            smoothing_hz,
        });
        self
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
        Self {
            dt_s: self.dt_s * k as f64,
            x_m: pick(&self.x_m),
            v_m_s: pick(&self.v_m_s),
            a_m_s2: pick(&self.a_m_s2),
            f_n: pick(&self.f_n),
            command,
            ..self.clone()
        }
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

/// Velocity (with its filter in words) and acceleration from a displacement: Savitzky-Golay
/// derivatives, cut-off 20x the dominant frequency, at most 0.4 of the sample rate.
fn derive(x: &[f64], dt: f64) -> (Vec<f64>, String, Vec<f64>) {
    let fs = 1.0 / dt;
    let f_dom = dominant_frequency(x, dt).unwrap_or(fs / 50.0);
    let cutoff = (20.0 * f_dom).min(0.4 * fs).max(f_dom);
    let half = sg_half_width(fs, cutoff, 3);
    (
        savgol(x, dt, half, 3, 1),
        format!("Savitzky-Golay order 3, {} samples (-3 dB near {:.3} Hz)", 2 * half + 1, cutoff),
        savgol(x, dt, half, 3, 2),
    )
}

/// Start time and sample interval of a uniformly sampled time column.
fn uniform_step(src: &str, t: &[f64], n: usize) -> Result<(f64, f64)> {
    if t.len() != n {
        return Err(DamperError::record(
            src,
            "time",
            format!("expected {n} values (as many as force), found {}", t.len()),
        ));
    }
    if let Some(i) = t.iter().position(|v| !v.is_finite()) {
        return Err(DamperError::record(src, "time", format!("row {}: expected a finite time", i + 1)));
    }
    let steps: Vec<f64> = t.windows(2).map(|w| w[1] - w[0]).collect();
    if let Some(i) = steps.iter().position(|d| !(*d > 0.0)) {
        return Err(DamperError::record(
            src,
            "time",
            format!("row {}: time must increase, found {} after {}", i + 2, t[i + 1], t[i]),
        ));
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
                format!(
                    "non-uniform sampling at row {}: step {d} s where the record's step is {median} s (more than {} % off); resample the record to a uniform rate, or, if its time column was printed with too few \
                     digits, ingest it with --rate HZ (or rate_hz in its sidecar)",
                    i + 2,
                    MAX_STEP_JITTER * 100.0
                ),
            ));
        }
    }
    let dt = (t[n - 1] - t[0]) / (n - 1) as f64;
    Ok((t[0], dt))
}
