//! Error classification and machine-readable output.

/// An error with the exit code it maps to.
pub struct Failure {
    /// 2 = bad input or usage, 1 = anything else.
    pub code: u8,
    /// The error chain, printed once with `{:#}`.
    pub error: anyhow::Error,
}

impl Failure {
    /// Bad input or usage (exit code 2).
    pub fn bad_input(error: impl Into<anyhow::Error>) -> Self {
        Self { code: 2, error: error.into() }
    }
}

impl From<anyhow::Error> for Failure {
    fn from(error: anyhow::Error) -> Self {
        let code = if is_bad_input(&error) { 2 } else { 1 };
        Self { code, error }
    }
}

/// Walks the error chain for library errors that denote bad input.
fn is_bad_input(e: &anyhow::Error) -> bool {
    e.chain().any(|c| {
        c.downcast_ref::<mrlab_ingest::IngestError>().is_some_and(mrlab_ingest::IngestError::is_bad_input)
            || c.downcast_ref::<mrlab_repro::ReproError>().is_some_and(mrlab_repro::ReproError::is_bad_input)
            || c.downcast_ref::<mrlab_core::CoreError>().is_some_and(mrlab_core::CoreError::is_bad_input)
            || c.downcast_ref::<mrlab_vehicle::VehicleError>().is_some()
            || c.downcast_ref::<mrlab_trace::TraceError>()
                .is_some_and(|e| matches!(e, mrlab_trace::TraceError::Read { .. }))
            || c.downcast_ref::<mrlab_damper::DamperError>().is_some_and(mrlab_damper::DamperError::is_bad_input)
            || c.downcast_ref::<mrlab_flow::FlowError>()
                .is_some_and(|e| matches!(e, mrlab_flow::FlowError::Config { .. } | mrlab_flow::FlowError::Io { .. }))
            || c.downcast_ref::<mrlab_magnetics::MagError>().is_some_and(|e| {
                matches!(e, mrlab_magnetics::MagError::Config { .. } | mrlab_magnetics::MagError::Io { .. })
            })
            || c.downcast_ref::<BadInput>().is_some()
    })
}

/// Marker error for invalid arguments detected after parsing.
#[derive(Debug)]
pub struct BadInput(pub String);

impl std::fmt::Display for BadInput {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::error::Error for BadInput {}

/// Prints a value as pretty JSON on stdout.
pub fn print_json(v: &impl serde::Serialize) -> anyhow::Result<()> {
    let s = serde_json::to_string_pretty(v)?;
    println!("{s}");
    Ok(())
}

impl From<mrlab_vehicle::VehicleError> for Failure {
    fn from(e: mrlab_vehicle::VehicleError) -> Self {
        anyhow::Error::from(e).into()
    }
}

impl From<mrlab_trace::TraceError> for Failure {
    fn from(e: mrlab_trace::TraceError) -> Self {
        anyhow::Error::from(e).into()
    }
}

/// The error chain as one line, `outer: inner: ...`, leaving out a cause whose text the
/// message before it already ends with (library errors that print their I/O cause).
pub fn chain_text(e: &anyhow::Error) -> String {
    let mut out = String::new();
    for c in e.chain() {
        let t = c.to_string();
        if out.is_empty() {
            out = t;
        } else if !out.ends_with(&t) {
            out.push_str(": ");
            out.push_str(&t);
        }
    }
    out
}

/// A number for a text table with `digits` decimals, or nothing where it does not apply (NaN:
/// the VIF of the intercept, the F of the residual).
pub fn cell(v: f64, digits: usize) -> String {
    if v.is_finite() { format!("{v:.digits$}") } else { String::new() }
}
