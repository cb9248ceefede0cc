//! The lab run's error type.

/// What stops a lab run (a file that cannot be read does not: it is listed and skipped).
#[derive(Debug, thiserror::Error)]
pub enum LabError {
    /// Bad settings or folders (exit 2).
    #[error("{0}")]
    Settings(String),
    /// A file that could not be read, with `--strict`.
    #[error("{0}")]
    Strict(String),
    /// An I/O failure on the output folder.
    #[error("{op} {path}: {source}")]
    Io {
        /// What was being done.
        op: &'static str,
        /// Path.
        path: std::path::PathBuf,
        /// Cause.
        source: std::io::Error,
    },
    /// Ingest failure while writing tables.
    #[error(transparent)]
    Ingest(#[from] mrlab_ingest::IngestError),
    /// Core failure (atomic writes).
    #[error(transparent)]
    Core(#[from] mrlab_core::CoreError),
    /// A model fit that cannot go on.
    #[error(transparent)]
    Damper(#[from] mrlab_damper::DamperError),
    /// Report rendering.
    #[error(transparent)]
    Report(#[from] mrlab_report::ReportError),
}

impl LabError {
    /// True when the user's input or settings are at fault (exit 2).
    pub fn is_input_error(&self) -> bool {
        matches!(self, Self::Settings(_) | Self::Strict(_))
    }
}

/// Result alias.
pub type Result<T> = std::result::Result<T, LabError>;
