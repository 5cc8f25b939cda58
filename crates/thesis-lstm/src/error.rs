//! The one error type of the thesis network's crate.

use std::path::PathBuf;

pub use thesis_files::{ConfigError, FileError, FormatError};

/// Why a weights or optimizer file was refused.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum WeightsError {
    /// burn could not save or apply the file (missing tensors, a shape mismatch, I/O, ...).
    #[error("{0}")]
    Record(#[from] burn::store::RecordError),
    /// The weights load, but hold NaN or infinity somewhere.
    #[error("the weights hold non-finite values (NaN or infinity)")]
    NotFinite,
}

/// Everything that can go wrong while building, training, saving, loading or running the thesis
/// network.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum ThesisError {
    /// A file of a model directory could not be read or written.
    #[error("{path}: {source}")]
    Io {
        /// The file or directory concerned.
        path: PathBuf,
        /// The operating-system error.
        source: std::io::Error,
    },
    /// A text file of a model directory (TOML or JSON) is malformed.
    #[error("{path}: {source}")]
    Format {
        /// The file concerned.
        path: PathBuf,
        /// The parser's error (with line and column) or the rule the file broke.
        source: FormatError,
    },
    /// A burnpack weights or optimizer file could not be saved or applied.
    #[error("{path}: {source}")]
    Weights {
        /// The file concerned.
        path: PathBuf,
        /// What burn said (missing tensors, shape mismatch, ...), or what the weights hold.
        source: WeightsError,
    },
    /// The loss curve could not be drawn or its history read back.
    #[error("{path}: {source}")]
    Plot {
        /// The picture or history file concerned.
        path: PathBuf,
        /// What the caller's plot ([`crate::TrainOptions::loss_plot`]) said.
        source: Box<dyn std::error::Error + Send + Sync>,
    },
    /// The files of a model directory do not belong together.
    #[error("{path}: {what} does not match: expected {expected}, found {found}")]
    Mismatch {
        /// The model directory or file concerned.
        path: PathBuf,
        /// What was compared, e.g. "feature dimension of normaliser.json".
        what: String,
        /// The value the configuration requires.
        expected: String,
        /// The value found.
        found: String,
    },
    /// A model directory holds no trained model yet.
    #[error("{path}: no model here ({reason})")]
    NoModel {
        /// The directory concerned.
        path: PathBuf,
        /// Why it holds none.
        reason: String,
    },
    /// An array handed to the crate has the wrong length or shape.
    #[error("{what}: expected {expected}, found {found}")]
    Shape {
        /// The argument concerned.
        what: String,
        /// The shape or length expected.
        expected: String,
        /// The shape or length found.
        found: String,
    },
    /// A configuration value is out of its range.
    #[error("invalid configuration: {0}")]
    InvalidConfig(String),
    /// Training needs at least one sequence.
    #[error("no training data: {0}")]
    NoData(String),
    /// A data set could not be opened or loaded (the error names the file).
    #[error("{0}")]
    Dataset(#[from] dataset::DatasetError),
    /// A song could not be decoded or its features computed (the error names the file).
    #[error("{0}")]
    Audio(#[from] audio_features::AudioError),
    /// A BVH skeleton or motion file could not be read or written (the error names the file
    /// and, for its text, the line).
    #[error("{0}")]
    Bvh(#[from] bvh::BvhError),
    /// Motion built in memory (a generated dance, the mean pose) is not a valid BVH.
    #[error("building {what}: {source}")]
    BuildMotion {
        /// What was being built, e.g. "the dance for song.mp3".
        what: String,
        /// What the `bvh` crate said.
        source: bvh::EditError,
    },
}

impl From<FileError> for ThesisError {
    fn from(error: FileError) -> Self {
        match error {
            FileError::Io { path, source } => ThesisError::Io { path, source },
            FileError::Format { path, source } => ThesisError::Format { path, source },
            // FileError is non-exhaustive: a variant added there keeps its message and file.
            other => ThesisError::InvalidConfig(other.to_string()),
        }
    }
}

impl From<ConfigError> for ThesisError {
    fn from(ConfigError(message): ConfigError) -> Self {
        ThesisError::InvalidConfig(message)
    }
}

impl ThesisError {
    pub(crate) fn io(path: impl Into<PathBuf>, source: std::io::Error) -> Self {
        ThesisError::Io {
            path: path.into(),
            source,
        }
    }

    pub(crate) fn format(path: impl Into<PathBuf>, source: impl Into<FormatError>) -> Self {
        ThesisError::Format {
            path: path.into(),
            source: source.into(),
        }
    }

    /// A file that parses but breaks a rule of its own.
    pub(crate) fn invalid(path: impl Into<PathBuf>, message: impl Into<String>) -> Self {
        Self::format(path, FormatError::Invalid(message.into()))
    }

    pub(crate) fn shape(what: &str, expected: impl ToString, found: impl ToString) -> Self {
        ThesisError::Shape {
            what: what.to_string(),
            expected: expected.to_string(),
            found: found.to_string(),
        }
    }
}

/// The crate's result type.
pub type Result<T> = std::result::Result<T, ThesisError>;
