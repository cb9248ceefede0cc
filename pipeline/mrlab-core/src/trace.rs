//! Simulation traces as plain columns, and the observer simulators stream them to.
//!
//! A [`TraceSet`] is one simulation run: a base entity path (`quarter_car/B_25ms/fuzzy`), a
//! fixed sample interval and named series with units. Simulators (`mrlab-vehicle`) emit them;
//! the rerun writer in `mrlab-trace`
//! consumes them; nothing here depends on rerun.

/// One sampled quantity.
#[derive(Debug, Clone, PartialEq)]
pub struct Series {
    /// Path below the run's entity (`body/acceleration`).
    pub name: String,
    /// SI unit.
    pub unit: &'static str,
    /// Samples at `t = t0 + k dt`.
    pub values: Vec<f64>,
}

/// All series of one run.
#[derive(Debug, Clone, PartialEq)]
pub struct TraceSet {
    /// Entity path of the run: `<vehicle>/<road>/<controller>`.
    pub entity: String,
    /// Time of the first sample [s].
    pub t0_s: f64,
    /// Sample interval [s].
    pub dt_s: f64,
    /// The series.
    pub series: Vec<Series>,
}

impl TraceSet {
    /// Number of samples (of the longest series).
    pub fn len(&self) -> usize {
        self.series.iter().map(|s| s.values.len()).max().unwrap_or(0)
    }

    /// True when there are no samples.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Keeps every `step`-th sample (for compact recordings).
    pub fn decimated(&self, step: usize) -> Self {
        let step = step.max(1);
        Self {
            entity: self.entity.clone(),
            t0_s: self.t0_s,
            dt_s: self.dt_s * step as f64,
            series: self
                .series
                .iter()
                .map(|s| Series {
                    name: s.name.clone(),
                    unit: s.unit,
                    values: s.values.iter().step_by(step).copied().collect(),
                })
                .collect(),
        }
    }

    /// The series called `name`.
    pub fn get(&self, name: &str) -> Option<&[f64]> {
        self.series.iter().find(|s| s.name == name).map(|s| s.values.as_slice())
    }
}

/// Receives finished runs. Simulators call [`TraceObserver::on_trace`] only when
/// [`TraceObserver::wants_traces`] is true, so a null observer costs nothing.
pub trait TraceObserver {
    /// Whether traces should be assembled at all.
    fn wants_traces(&self) -> bool {
        false
    }
    /// One finished run.
    fn on_trace(&mut self, _trace: &TraceSet) {}
}

/// Observer that discards traces (tests, Monte Carlo).
#[derive(Debug, Default, Clone, Copy)]
pub struct NullTrace;

impl TraceObserver for NullTrace {}

/// Observer that keeps every trace in memory.
#[derive(Debug, Default, Clone)]
pub struct CollectTraces(pub Vec<TraceSet>);

impl TraceObserver for CollectTraces {
    fn wants_traces(&self) -> bool {
        true
    }
    fn on_trace(&mut self, trace: &TraceSet) {
        self.0.push(trace.clone());
    }
}

/// Turns an arbitrary label into an entity-path segment (`B 25 m/s` → `B_25_m_s`).
pub fn path_segment(s: &str) -> String {
    let out: String =
        s.chars().map(|c| if c.is_ascii_alphanumeric() || c == '-' || c == '.' { c } else { '_' }).collect();
    out.trim_matches('_').to_owned()
}
