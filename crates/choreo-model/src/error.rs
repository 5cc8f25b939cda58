//! The facade's one error type: the thesis network's errors, mapped variant by variant so that
//! a caller matches one enum whichever generator failed, and the choreography and metric errors.

use std::path::PathBuf;

/// Everything that can go wrong while building, training, saving, loading or running a model.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum ModelError {
    /// A file of a model directory could not be read or written.
    #[error("{path}: {source}")]
    Io {
        /// The file or directory concerned.
        path: PathBuf,
        /// The operating-system error.
        source: std::io::Error,
    },
    /// A text file of a model directory (TOML or JSON) is malformed.
    #[error("{path}: {message}")]
    Format {
        /// The file concerned.
        path: PathBuf,
        /// What the parser said, with line and column where it gave them.
        message: String,
    },
    /// A burnpack weights or optimizer file could not be saved or applied.
    #[error("{path}: {message}")]
    Weights {
        /// The file concerned.
        path: PathBuf,
        /// What burn said (missing tensors, shape mismatch, ...).
        message: String,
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
    #[error(transparent)]
    Dataset(#[from] dataset::DatasetError),
    /// A song could not be decoded or its features computed (the error names the file).
    #[error(transparent)]
    Audio(#[from] audio_features::AudioError),
    /// The choreography generator failed (the error names the file or option).
    #[error(transparent)]
    Choreography(#[from] choreography::ChoreographyError),
    /// The song `path` could not be danced to by the choreography generator.
    #[error("{path}: {source}")]
    Song {
        /// The song file.
        path: PathBuf,
        /// What the generator said.
        source: choreography::ChoreographyError,
    },
    /// A dance metric could not be computed (a joint it needs is missing, ...).
    #[error(transparent)]
    Metrics(#[from] ::metrics::MetricsError),
    /// A BVH skeleton or motion file could not be read or written (the error names the file
    /// and, for its text, the line).
    #[error(transparent)]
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

impl ModelError {
    /// The file or directory that does not exist, when that is the error: what a binding
    /// reports as "file not found".
    pub fn missing_path(&self) -> Option<&std::path::Path> {
        match self {
            ModelError::Io { path, source } if source.kind() == std::io::ErrorKind::NotFound => {
                Some(path)
            }
            ModelError::NoModel { path, .. } => Some(path),
            ModelError::Audio(audio_features::AudioError::NotFound { path }) => Some(path),
            _ => None,
        }
    }

    /// The BVH error inside, with its file and line, when the error is about a BVH file.
    pub fn bvh_error(&self) -> Option<&bvh::BvhError> {
        match self {
            ModelError::Bvh(error) => Some(error),
            ModelError::Dataset(dataset::DatasetError::Bvh(error)) => Some(error),
            _ => None,
        }
    }

    pub(crate) fn io(path: impl Into<PathBuf>, source: std::io::Error) -> Self {
        ModelError::Io {
            path: path.into(),
            source,
        }
    }
}

impl From<thesis_lstm::ThesisError> for ModelError {
    fn from(error: thesis_lstm::ThesisError) -> Self {
        use thesis_lstm::ThesisError as T;
        match error {
            T::Io { path, source } => ModelError::Io { path, source },
            T::Format { path, message } => ModelError::Format { path, message },
            T::Weights { path, message } => ModelError::Weights { path, message },
            T::Mismatch {
                path,
                what,
                expected,
                found,
            } => ModelError::Mismatch {
                path,
                what,
                expected,
                found,
            },
            T::NoModel { path, reason } => ModelError::NoModel { path, reason },
            T::Shape {
                what,
                expected,
                found,
            } => ModelError::Shape {
                what,
                expected,
                found,
            },
            T::InvalidConfig(message) => ModelError::InvalidConfig(message),
            T::NoData(message) => ModelError::NoData(message),
            T::Dataset(error) => ModelError::Dataset(error),
            T::Audio(error) => ModelError::Audio(error),
            T::Bvh(error) => ModelError::Bvh(error),
            T::BuildMotion { what, source } => ModelError::BuildMotion { what, source },
            // The thesis error is non-exhaustive: a variant added there without a mapping here
            // still keeps its message.
            other => ModelError::InvalidConfig(other.to_string()),
        }
    }
}

/// The crate's result type.
pub type Result<T> = std::result::Result<T, ModelError>;
