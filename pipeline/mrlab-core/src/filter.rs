//! Low-pass filters of measured signals, as a record declares or a stage applies them: shared
//! by ingest (a sidecar's `source_filter`) and the damper stage (records, saved models).

use serde::{Deserialize, Serialize};

/// A low-pass filter of the measured channels (force, displacement, a measured velocity).
///
/// The data of a rig's own pipeline are often filtered before anyone fits them (the Quiroz files:
/// a moving average). A model trained on such records describes the filtered force: a record
/// to predict must carry the same filter, or the model meets a force it never saw (sharper
/// yield transitions, a larger displacement amplitude).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case", tag = "kind")]
pub enum LowPass {
    /// A moving average over `window_s` seconds (the nearest whole number of samples at the
    /// record's rate), centred: the record loses `w − 1` samples and its time moves by half of them.
    MovingAverage {
        /// Window [s].
        window_s: f64,
    },
}

/// Longest moving-average window [s] (a rig cycle lasts seconds; a longer window averages the
/// excitation away).
pub const MAX_LOW_PASS_WINDOW_S: f64 = 10.0;

impl LowPass {
    /// Parses `moving-average:34ms` (or `ma:0.034s`): the window needs its unit (s or ms), a
    /// number of samples would mean another window at every sample rate.
    ///
    /// # Errors
    /// What was expected, in words.
    pub fn parse(s: &str) -> std::result::Result<Self, String> {
        let expected =
            "expected moving-average:WINDOW with its unit, e.g. moving-average:34ms or moving-average:0.034s";
        let (kind, arg) = s.trim().split_once(':').ok_or_else(|| format!("{expected}, found '{s}'"))?;
        if !matches!(kind.trim().to_ascii_lowercase().as_str(), "moving-average" | "ma") {
            return Err(format!("unknown filter '{}': {expected}", kind.trim()));
        }
        let arg = arg.trim().to_ascii_lowercase();
        let (num, scale) = if let Some(v) = arg.strip_suffix("ms") {
            (v, 1e-3)
        } else if let Some(v) = arg.strip_suffix('s') {
            (v, 1.0)
        } else {
            return Err(format!("'{arg}' has no unit: {expected}"));
        };
        let v: f64 = num.trim().parse().map_err(|_| format!("'{}' is not a number: {expected}", num.trim()))?;
        let f = Self::MovingAverage { window_s: v * scale };
        f.check().map_err(|m| format!("{s}: {m}"))?;
        Ok(f)
    }

    /// Checks the window (a file mrlab wrote is checked as any input).
    ///
    /// # Errors
    /// What was expected.
    pub fn check(&self) -> std::result::Result<(), String> {
        match *self {
            Self::MovingAverage { window_s }
                if window_s.is_finite() && window_s > 0.0 && window_s <= MAX_LOW_PASS_WINDOW_S =>
            {
                Ok(())
            }
            Self::MovingAverage { window_s } => Err(format!(
                "expected a moving-average window above 0 and at most {MAX_LOW_PASS_WINDOW_S} s, found {window_s} s"
            )),
        }
    }

    /// `moving-average:34ms`, as [`LowPass::parse`] reads it.
    pub fn name(&self) -> String {
        match *self {
            Self::MovingAverage { window_s } => format!("moving-average:{}ms", short(window_s * 1e3)),
        }
    }

    /// Samples of the window at interval `dt_s` (at least 1).
    pub fn samples(&self, dt_s: f64) -> usize {
        match *self {
            Self::MovingAverage { window_s } => ((window_s / dt_s).round() as usize).max(1),
        }
    }
}

/// A number in its shortest form with at most 6 significant digits (34, 0.5, 33.3333).
fn short(v: f64) -> String {
    let s = format!("{:.*}", (5 - v.abs().log10().floor().clamp(-6.0, 5.0) as i32).max(0) as usize, v);
    if s.contains('.') { s.trim_end_matches('0').trim_end_matches('.').to_owned() } else { s }
}
