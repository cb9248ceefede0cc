use std::path::PathBuf;

/// Errors raised while reading, validating or writing a dataset.
///
/// Every input error names the file, the 1-based line and column (field) where the problem was
/// found, what was expected and what was found, so a user can open the file and fix it.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum IngestError {
    /// The input does not match its format.
    #[error("{}: expected {expected}, found {found}", location(file, *line, *column))]
    Parse {
        /// The input file.
        file: PathBuf,
        /// 1-based line number (0 when the problem concerns the whole file).
        line: usize,
        /// 1-based column (field) number (0 when the problem concerns the whole line).
        column: usize,
        /// What the parser expected.
        expected: String,
        /// What it found (quoted and shortened input, or a description).
        found: String,
    },
    /// The input could not be read or an output could not be written.
    #[error("{op} {}: {source}", path.display())]
    Io {
        /// What was being done.
        op: &'static str,
        /// The file.
        path: PathBuf,
        /// Underlying error.
        #[source]
        source: std::io::Error,
    },
    /// Settings given on the command line or in a sidecar are invalid.
    #[error("{0}")]
    Settings(String),
    /// Writing Parquet failed.
    #[error("writing Parquet {}: {message}", path.display())]
    Parquet {
        /// The output file.
        path: PathBuf,
        /// The parquet/arrow message.
        message: String,
    },
    /// Shared-core failure (atomic writes, hashing).
    #[error(transparent)]
    Core(#[from] mrlab_core::CoreError),
}

impl IngestError {
    /// True for errors caused by the input data or settings (exit code 2), false for
    /// environment failures (exit code 1).
    pub fn is_bad_input(&self) -> bool {
        // an input the user gave that cannot be read as asked (missing, a folder, a link loop,
        // no permission) is bad input, as a malformed one is
        match self {
            Self::Parse { .. } | Self::Settings(_) | Self::Io { op: "reading", .. } => true,
            Self::Core(e) => e.is_bad_input(),
            _ => false,
        }
    }

    pub(crate) fn io(op: &'static str, path: impl Into<PathBuf>, source: std::io::Error) -> Self {
        Self::Io { op, path: path.into(), source }
    }
}

/// `file:line:column`, `file:line` or `file` (zeros mean "whole line" / "whole file").
fn location(file: &std::path::Path, line: usize, column: usize) -> String {
    match (line, column) {
        (0, _) => file.display().to_string(),
        (l, 0) => format!("{}:{l}", file.display()),
        (l, c) => format!("{}:{l}:{c}", file.display()),
    }
}

/// Result alias for the ingest crate.
pub type Result<T> = std::result::Result<T, IngestError>;

/// Quotes a piece of input for an error message, shortened to 40 characters.
pub(crate) fn quote(s: &str) -> String {
    let mut out: String = s.chars().take(40).flat_map(char::escape_debug).collect();
    if s.chars().count() > 40 {
        out.push('…');
    }
    format!("'{out}'")
}

/// Builder for parse errors located in one file.
#[derive(Debug, Clone)]
pub(crate) struct Loc<'a> {
    pub file: &'a std::path::Path,
}

impl Loc<'_> {
    pub fn err(
        &self,
        line: usize,
        column: usize,
        expected: impl Into<String>,
        found: impl Into<String>,
    ) -> IngestError {
        IngestError::Parse {
            file: self.file.to_path_buf(),
            line,
            column,
            expected: expected.into(),
            found: found.into(),
        }
    }
}
