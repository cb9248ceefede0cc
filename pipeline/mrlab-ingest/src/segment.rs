//! Rest detection: splitting a rig record that holds several test levels, separated by rests,
//! into one segment per level.

/// Settings of the rest detector.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RestDetector {
    /// Window of the moving-average motion envelope [s].
    pub window_s: f64,
    /// Activity threshold as a fraction of the envelope's 95th percentile.
    pub threshold_frac: f64,
    /// Rests shorter than this are bridged (treated as part of a test) [s].
    pub min_rest_s: f64,
    /// Active runs shorter than this are discarded [s].
    pub min_active_s: f64,
}

impl Default for RestDetector {
    fn default() -> Self {
        Self { window_s: 0.2, threshold_frac: 0.1, min_rest_s: 1.0, min_active_s: 1.0 }
    }
}

/// A detected active segment `[start, end)` in sample indices.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Segment {
    /// First sample.
    pub start: usize,
    /// One past the last sample.
    pub end: usize,
}

impl RestDetector {
    /// Finds the active segments of a displacement record sampled every `dt_s` seconds.
    ///
    /// The motion envelope is the centred moving average of `|x[i+1] - x[i]|` over `window_s`;
    /// samples whose envelope exceeds `threshold_frac` times its 95th percentile are active.
    /// Active runs separated by less than `min_rest_s` are merged, runs shorter than
    /// `min_active_s` dropped, and each run is widened by half a window on both sides (the
    /// moving average shortens it by that much).
    pub fn segments(&self, x: &[f64], dt_s: f64) -> Vec<Segment> {
        let n = x.len();
        if n < 3 || dt_s <= 0.0 {
            return Vec::new();
        }
        let d: Vec<f64> = x.windows(2).map(|w| (w[1] - w[0]).abs()).collect();
        let w = ((self.window_s / dt_s).round() as usize).clamp(3, d.len());
        let half = w / 2;
        // centred moving average by prefix sums
        let mut prefix = Vec::with_capacity(d.len() + 1);
        prefix.push(0.0);
        for v in &d {
            let last = prefix.last().copied().unwrap_or(0.0);
            prefix.push(last + v);
        }
        let env: Vec<f64> = (0..d.len())
            .map(|i| {
                let a = i.saturating_sub(half);
                let b = (i + half + 1).min(d.len());
                (prefix[b] - prefix[a]) / (b - a) as f64
            })
            .collect();
        let mut sorted = env.clone();
        sorted.sort_by(f64::total_cmp);
        let p95 = sorted[((sorted.len() - 1) as f64 * 0.95) as usize];
        if p95 <= 0.0 {
            return Vec::new();
        }
        let thr = self.threshold_frac * p95;
        let mut runs: Vec<Segment> = Vec::new();
        let mut i = 0;
        while i < env.len() {
            if env[i] > thr {
                let s = i;
                while i < env.len() && env[i] > thr {
                    i += 1;
                }
                runs.push(Segment { start: s, end: i });
            } else {
                i += 1;
            }
        }
        let min_rest = (self.min_rest_s / dt_s) as usize;
        let mut merged: Vec<Segment> = Vec::new();
        for r in runs {
            match merged.last_mut() {
                Some(last) if r.start - last.end < min_rest => last.end = r.end,
                _ => merged.push(r),
            }
        }
        let min_active = (self.min_active_s / dt_s) as usize;
        merged
            .into_iter()
            .filter(|r| r.end - r.start >= min_active)
            .map(|r| Segment { start: r.start.saturating_sub(half), end: (r.end + half + 1).min(n) })
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn finds_three_bursts_of_sine_between_rests() {
        // 3 bursts of 4 s of a 2 Hz sine, rests of 3 s, 1 kHz
        let dt = 1e-3;
        let mut x = Vec::new();
        let mut truth = Vec::new();
        for _ in 0..3 {
            x.extend(std::iter::repeat_n(0.0, 3000));
            let s = x.len();
            x.extend((0..4000).map(|i| (2.0 * std::f64::consts::PI * 2.0 * i as f64 * dt).sin() * 5e-3));
            truth.push((s, x.len()));
        }
        x.extend(std::iter::repeat_n(0.0, 3000));
        let segs = RestDetector::default().segments(&x, dt);
        assert_eq!(segs.len(), 3);
        for (s, (a, b)) in segs.iter().zip(truth) {
            // edges within one window (0.2 s = 200 samples) of the truth
            assert!((s.start as i64 - a as i64).abs() <= 200, "{s:?} vs {a}");
            assert!((s.end as i64 - b as i64).abs() <= 200, "{s:?} vs {b}");
        }
    }
}
