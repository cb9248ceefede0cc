//! Rig records whose time column was printed with fewer digits than its step (`t` to 0.1 ms at
//! 3004.8 Hz: steps of 0.3 and 0.4 ms): a uniform clock under rounding. Such a column is
//! recognised from the printed times themselves and rebuilt as `t = t0 + i / fs`; with a rate
//! the user gives (`--rate`, a sidecar's `rate_hz`), that rate is used and checked against the
//! printed times.

use std::path::Path;

use crate::error::{IngestError, Result};
use crate::model::{Quantity, Test};

/// Relative spread of the steps within which a clock counts as uniform already (the damper
/// record's own limit).
const UNIFORM: f64 = 0.01;

/// Least-squares start and step of `t` against the sample number.
fn fit_clock(t: &[f64]) -> (f64, f64) {
    let n = t.len() as f64;
    let i_mean = 0.5 * (n - 1.0);
    let t_mean = t.iter().sum::<f64>() / n;
    let (mut sxy, mut sxx) = (0.0, 0.0);
    for (i, &v) in t.iter().enumerate() {
        let di = i as f64 - i_mean;
        sxy += di * (v - t_mean);
        sxx += di * di;
    }
    let dt = sxy / sxx;
    (t_mean - dt * i_mean, dt)
}

/// The largest distance of a printed time from the clock `t0 + i dt`, and its row.
fn worst(t: &[f64], t0: f64, dt: f64) -> (f64, usize) {
    t.iter()
        .enumerate()
        .map(|(i, &v)| ((v - (t0 + dt * i as f64)).abs(), i))
        .fold((0.0, 0), |a, b| if b.0 > a.0 { b } else { a })
}

/// The printing resolution the steps reveal, when they are those of a rounded uniform clock:
/// two step values (floor and ceiling of the true step in units of the resolution) that
/// differ by the resolution `q` and are both whole multiples of it (0.3 and 0.4 ms: q = 0.1
/// ms). A gap (steps of 1 and 6 ms) is not: 1 ms is no multiple of 5 ms.
fn resolution(steps: &[f64]) -> Option<f64> {
    let mut v: Vec<f64> = steps.to_vec();
    v.sort_by(f64::total_cmp);
    let scale = v.last().copied().unwrap_or(0.0).abs().max(1e-300);
    v.dedup_by(|a, b| (*a - *b).abs() <= 1e-9 * scale);
    let [lo, hi] = v[..] else { return None };
    let q = hi - lo;
    let whole = |x: f64| ((x / q) - (x / q).round()).abs() < 1e-3;
    (q > 0.0 && whole(lo) && whole(hi)).then_some(q)
}

/// Rebuilds the time column of a rig record when it is a rounded uniform clock, or from the
/// rate given. Returns the warning that says what was done (none when the clock was uniform
/// and no rate was given).
///
/// # Errors
/// A rate that the printed times contradict (by more than half a step plus the printing
/// resolution), naming the row.
pub(crate) fn regularise(path: &Path, test: &mut Test, rate_hz: Option<f64>) -> Result<Option<String>> {
    let Some(col) = test.columns.iter_mut().find(|c| c.quantity == Quantity::Time) else { return Ok(None) };
    let t = &col.values;
    if t.len() < 3 || t.iter().any(|v| !v.is_finite()) {
        return Ok(None);
    }
    let steps: Vec<f64> = t.windows(2).map(|w| w[1] - w[0]).collect();
    let q = resolution(&steps);
    let row = |i: usize| test.source_lines.0 + i;
    if let Some(fs) = rate_hz {
        let dt = 1.0 / fs;
        let t0 = t.iter().enumerate().map(|(i, &v)| v - dt * i as f64).sum::<f64>() / t.len() as f64;
        let (w, i) = worst(t, t0, dt);
        if w > 0.5 * dt + 0.5 * q.unwrap_or(0.0) + 1e-12 {
            return Err(IngestError::Parse {
                file: path.to_path_buf(),
                line: row(i),
                column: 0,
                expected: format!("a time within half a step of the {fs} Hz clock (the rate given)"),
                found: format!("{} s, {w:.3e} s from it (is the rate right? does the record have a gap?)", t[i]),
            });
        }
        let rebuilt: Vec<f64> = (0..t.len()).map(|k| t0 + dt * k as f64).collect();
        col.values = rebuilt;
        return Ok(Some(format!(
            "{}: test {}: time rebuilt as t = t0 + i / {fs} Hz (the rate given); the printed times were within {w:.2e} \
                s of it",
            path.display(),
            test.id
        )));
    }
    let mut sorted = steps.clone();
    sorted.sort_by(f64::total_cmp);
    let median = sorted[sorted.len() / 2];
    if !(median > 0.0) || steps.iter().all(|d| ((d - median) / median).abs() <= UNIFORM) {
        return Ok(None);
    }
    let Some(q) = q else { return Ok(None) };
    let (t0, dt) = fit_clock(t);
    let (w, _) = worst(t, t0, dt);
    // a rounded uniform clock: every printed time within half the printing resolution of
    // one straight line (0.6: the fitted line itself is off the true clock by about
    // q / sqrt(n)); a gap or a jump in the clock is not, and is left for the record
    // check to name)
    if !(dt > 0.0 && w <= 0.6 * q) {
        return Ok(None);
    }
    col.values = (0..t.len()).map(|k| t0 + dt * k as f64).collect();
    Ok(Some(format!(
        "{}: test {}: the time column is a uniform clock of {:.6} Hz printed to {q:.1e} s (steps {:.4e} to {:.4e} s): rebuilt as \
         t = t0 + i / fs (the printed times are within {w:.2e} s of it); give --rate HZ (or rate_hz in the sidecar) to set the rate",
        path.display(),
        test.id,
        1.0 / dt,
        sorted[0],
        sorted[sorted.len() - 1],
    )))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn rig(t: Vec<f64>) -> Test {
        let mut test = Test {
            id: "r".into(),
            kind: crate::model::TestKind::DamperRig,
            columns: Vec::new(),
            text_columns: Vec::new(),
            conditions: crate::model::Conditions::default(),
            metadata: Vec::new(),
            scaling: Vec::new(),
            source_lines: (2, 1 + t.len()),
        };
        test.columns.push(crate::model::Column {
            name: "time_s".into(),
            quantity: Quantity::Time,
            unit: "s".into(),
            source_name: "t".into(),
            source_unit: "s".into(),
            scale: 1.0,
            offset: 0.0,
            values: t,
        });
        test
    }

    #[test]
    fn a_rounded_clock_is_rebuilt_exactly() {
        // 3004.8 Hz printed to 0.1 ms: steps of 0.3 and 0.4 ms
        let fs = 3004.8;
        let printed: Vec<f64> = (0..3000).map(|i| (f64::from(i) / fs * 1e4).round() / 1e4).collect();
        let mut t = rig(printed);
        let w = regularise(Path::new("r.csv"), &mut t, None).unwrap().expect("rebuilt");
        assert!(w.contains("3004.8") && w.contains("printed to 1.0e-4 s"), "{w}");
        // least squares on rounded times recovers the rate to well under 1e-4 relative
        let rebuilt = &t.columns[0].values;
        let rate = 2999.0 / (rebuilt[2999] - rebuilt[0]);
        assert!((rate / fs - 1.0).abs() < 1e-5, "{rate}");
        assert!(rebuilt.windows(2).all(|w| ((w[1] - w[0]) * fs - 1.0).abs() < 1e-5));
    }

    #[test]
    fn a_uniform_clock_and_a_gap_are_left_alone() {
        let mut t = rig((0..100).map(|i| f64::from(i) * 1e-3).collect());
        assert!(regularise(Path::new("r.csv"), &mut t, None).unwrap().is_none());
        let mut gap: Vec<f64> = (0..100).map(|i| f64::from(i) * 1e-3).collect();
        for v in &mut gap[50..] {
            *v += 5e-3;
        }
        let mut t = rig(gap.clone());
        assert!(regularise(Path::new("r.csv"), &mut t, None).unwrap().is_none());
        assert_eq!(t.columns[0].values, gap, "a gap is not rounding: left for the record check to name");
    }

    #[test]
    fn a_rate_is_used_and_checked() {
        let printed: Vec<f64> = (0..1000).map(|i| (f64::from(i) / 3004.8 * 1e4).round() / 1e4).collect();
        let mut t = rig(printed.clone());
        assert!(regularise(Path::new("r.csv"), &mut t, Some(3004.8)).unwrap().is_some());
        assert!((t.columns[0].values[999] - 999.0 / 3004.8).abs() < 1e-4);
        let mut t = rig(printed);
        let e = regularise(Path::new("r.csv"), &mut t, Some(3000.0))
            .expect_err("a wrong rate drifts away from the printed times");
        assert!(e.to_string().contains("the 3000 Hz clock"), "{e}");
    }
}
