use std::path::PathBuf;

/// Errors raised by the shared core utilities.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum CoreError {
    /// An I/O operation on `path` failed.
    #[error("{op} {path}: {source}")]
    Io {
        /// What was being done ("reading", "writing", "renaming").
        op: &'static str,
        /// The file involved.
        path: PathBuf,
        /// The underlying error.
        #[source]
        source: std::io::Error,
    },
    /// A unit string could not be interpreted.
    #[error("unknown unit '{unit}' (expected one of: {expected})")]
    UnknownUnit {
        /// The unit as found in the input.
        unit: String,
        /// A short list of accepted spellings.
        expected: &'static str,
    },
    /// The dataset catalog is malformed or inconsistent with the files on disk.
    #[error("{path}: {message}")]
    Catalog {
        /// The catalog file.
        path: PathBuf,
        /// What is wrong.
        message: String,
    },
    /// A shard specification or a set of shards to merge is inconsistent.
    #[error("{0}")]
    Shard(String),
    /// A JSON document could not be (de)serialised.
    #[error("{path}: {message}")]
    Json {
        /// The file involved.
        path: PathBuf,
        /// The serde message.
        message: String,
    },
    /// A CSV table as printed is unreadable or ragged, or lacks a column or row asked for.
    #[error("dataset {path}: {message}")]
    Table {
        /// The file (or the name of the text) read.
        path: String,
        /// What is wrong.
        message: String,
    },
    /// An output path the user gave cannot be written as a file (a directory, a trailing `/`).
    #[error("output {path}: {message}")]
    OutputPath {
        /// The path as given.
        path: PathBuf,
        /// What is wrong.
        message: String,
    },
    /// A worker of [`crate::par::par_map`] panicked on an item.
    #[error("internal error: a parallel worker failed on item {item}: {message}")]
    Worker {
        /// The item (0-based).
        item: usize,
        /// The panic's message.
        message: String,
    },
}

/// Result alias for the core crate.
pub type Result<T> = std::result::Result<T, CoreError>;

impl CoreError {
    /// True for errors caused by input the user gave (exit code 2).
    pub fn is_bad_input(&self) -> bool {
        matches!(
            self,
            Self::UnknownUnit { .. }
                | Self::Catalog { .. }
                | Self::Shard(_)
                | Self::Json { .. }
                | Self::Table { .. }
                | Self::OutputPath { .. }
        )
    }

    pub(crate) fn io(op: &'static str, path: impl Into<PathBuf>, source: std::io::Error) -> Self {
        Self::Io { op, path: path.into(), source }
    }
}
