/// Errors raised by chapter reproductions.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum ReproError {
    /// The chapter is not part of this version.
    #[error("chapter {chapter} is not built yet (available: {built:?})")]
    UnknownChapter {
        /// Requested chapter.
        chapter: u32,
        /// Chapters that can be built.
        built: Vec<u32>,
    },
    /// A dataset is missing or malformed.
    #[error("dataset {id}: {message}")]
    Dataset {
        /// Catalog id.
        id: String,
        /// What is wrong.
        message: String,
    },
    /// Fitting failure.
    #[error(transparent)]
    Fit(#[from] mrlab_fit::FitError),
    /// DOE failure.
    #[error(transparent)]
    Doe(#[from] mrlab_doe::DoeError),
    /// Optimiser failure.
    #[error(transparent)]
    Optim(#[from] mrlab_optim::OptimError),
    /// Ingest failure.
    #[error(transparent)]
    Ingest(#[from] mrlab_ingest::IngestError),
    /// Report rendering failure.
    #[error(transparent)]
    Report(#[from] mrlab_report::ReportError),
    /// Vehicle simulation failure.
    #[error(transparent)]
    Vehicle(#[from] mrlab_vehicle::VehicleError),
    /// Core failure.
    #[error(transparent)]
    Core(#[from] mrlab_core::CoreError),
    /// Damper analysis or identification failure.
    #[error(transparent)]
    Damper(#[from] mrlab_damper::DamperError),
    /// Magnetostatic solver or piston-geometry failure (chapters 6-7).
    #[error(transparent)]
    Magnetics(#[from] mrlab_magnetics::MagError),
    /// Gap-flow or damper-flow failure (chapter 7).
    #[error(transparent)]
    Flow(#[from] mrlab_flow::FlowError),
}

impl ReproError {
    /// True for errors caused by input data (exit code 2).
    pub fn is_bad_input(&self) -> bool {
        match self {
            Self::UnknownChapter { .. } | Self::Dataset { .. } => true,
            Self::Ingest(e) => e.is_bad_input(),
            Self::Core(e) => e.is_bad_input(),
            Self::Damper(e) => e.is_bad_input(),
            Self::Flow(e) => matches!(e, mrlab_flow::FlowError::Config { .. } | mrlab_flow::FlowError::Io { .. }),
            Self::Magnetics(e) => {
                matches!(e, mrlab_magnetics::MagError::Config { .. } | mrlab_magnetics::MagError::Io { .. })
            }
            _ => false,
        }
    }
}

/// Result alias.
pub type Result<T> = std::result::Result<T, ReproError>;
