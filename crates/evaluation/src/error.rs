//! The evaluation's own errors, with the errors of the crates below it kept as their causes.
//! Their messages are the facade's (`choreo_model::ModelError`), which each maps onto.

use std::path::PathBuf;

/// Why an evaluation, a report or a loss curve could not be made.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum EvalError {
    /// A file or folder could not be read or written.
    #[error("{path}: {source}")]
    Io {
        /// The file or folder.
        path: PathBuf,
        /// The operating system's error.
        source: std::io::Error,
    },
    /// A plot could not be drawn or written.
    #[error("{path}: {source}")]
    Plot {
        /// The PNG file.
        path: PathBuf,
        /// What the renderer said.
        source: render::RenderError,
    },
    /// A folder of generated dances gave none that could be scored.
    #[error("{path}: no generated dance could be scored ({reasons})")]
    NothingScored {
        /// The folder.
        path: PathBuf,
        /// The first songs and why their files were not scored.
        reasons: String,
    },
    /// An option that cannot be used (an asked style the classifier does not know, a
    /// nearest-neighbour control without the thesis network).
    #[error("invalid configuration: {0}")]
    InvalidConfig(String),
    /// Nothing to evaluate: a split without pairs, a dance without a beat.
    #[error("no training data: {0}")]
    NoData(String),
    /// A control's motion could not be built.
    #[error("building {what}: {source}")]
    BuildMotion {
        /// Which motion, e.g. "the mean pose".
        what: String,
        /// The edit that failed.
        source: bvh::EditError,
    },
    /// The thesis network's (the nearest-neighbour control, the loss history).
    #[error("{0}")]
    Thesis(#[from] thesis_lstm::ThesisError),
    /// The data set's.
    #[error("{0}")]
    Dataset(#[from] dataset::DatasetError),
    /// A song could not be decoded or stretched.
    #[error("{0}")]
    Audio(#[from] audio_features::AudioError),
    /// The metrics'.
    #[error("{0}")]
    Metrics(#[from] metrics::MetricsError),
}

impl EvalError {
    pub(crate) fn io(path: impl Into<PathBuf>, source: std::io::Error) -> Self {
        EvalError::Io {
            path: path.into(),
            source,
        }
    }
}

/// The evaluation's result.
pub type Result<T> = std::result::Result<T, EvalError>;
