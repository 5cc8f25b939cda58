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
    #[error("{path}: {source}")]
    Format {
        /// The file concerned.
        path: PathBuf,
        /// The parser's error (with line and column) or the rule the file broke.
        source: thesis_lstm::FormatError,
    },
    /// A burnpack weights or optimizer file could not be saved or applied.
    #[error("{path}: {source}")]
    Weights {
        /// The file concerned.
        path: PathBuf,
        /// What burn said (missing tensors, shape mismatch, ...), or what the weights hold.
        source: thesis_lstm::error::WeightsError,
    },
    /// A plot (the loss curve of a model directory, a plot of the evaluation report) could
    /// not be drawn.
    #[error("{path}: {source}")]
    Plot {
        /// The picture concerned.
        path: PathBuf,
        /// What the plot said (the renderer's error, for the plots drawn through it).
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
    /// `choreo eval --generated`: the folder holds no dance that could be scored.
    #[error("{path}: no generated dance could be scored ({reasons})")]
    NothingScored {
        /// The folder of generated dances.
        path: PathBuf,
        /// Why, for the first songs.
        reasons: String,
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
    /// The skeleton of a model directory (its `skeleton.bvh`) could not be read or written:
    /// a model file, not the caller's BVH (the error names the file and the line).
    #[error(transparent)]
    Skeleton(bvh::BvhError),
    /// Motion built in memory (a generated dance, the mean pose) is not a valid BVH.
    #[error("building {what}: {source}")]
    BuildMotion {
        /// What was being built, e.g. "the dance for song.mp3".
        what: String,
        /// What the `bvh` crate said.
        source: bvh::EditError,
    },
    /// Motion handed to the `bvh` crate's editing functions (re-exported here) was refused.
    #[error(transparent)]
    Edit(#[from] bvh::EditError),
    /// A dance could not be put on a character's skeleton (the error names the skeleton, the
    /// joint and the problem).
    #[error(transparent)]
    Retarget(#[from] retarget::RetargetError),
    /// A picture, GIF, video or player page could not be made (the `render` crate, re-exported
    /// here).
    #[error(transparent)]
    Render(#[from] render::RenderError),
    /// Motion could not be written as glTF (the `gltf` module; the error names the file).
    #[error(transparent)]
    Gltf(#[from] gltf_export::GltfError),
}

/// What an error is about, for a binding that gives each its own exception class (choreo-py's
/// one mapping): the area it belongs to, or that the caller's input is out of range.
/// [`ModelError::missing_path`] says, beside it, whether a file was not found.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[non_exhaustive]
pub enum ErrorKind {
    /// A BVH file or text ([`ModelError::bvh_error`] has its file and line), but not a model
    /// directory's skeleton, which is [`ErrorKind::Model`].
    Bvh,
    /// A song: decoding it or computing its features.
    Audio,
    /// A data set: its folder, its manifest or a file it lists.
    Dataset,
    /// A model directory, training, a generator or a metric.
    Model,
    /// Input that does not fit the model: features of another dimension, a data set of
    /// another skeleton or feature set.
    ModelInput,
    /// An argument out of its range: a configuration value, an audio parameter, an image size,
    /// motion of the wrong shape.
    InvalidArgument,
    /// Drawing or encoding a picture or video.
    Render,
}

/// A glTF export's error: a scale out of range or a file name that is not glTF is the
/// caller's argument; anything else is about the motion or its file, like a BVH write's.
fn gltf_kind(error: &gltf_export::GltfError) -> ErrorKind {
    use gltf_export::GltfError as G;
    match error {
        G::File { error, .. } => gltf_kind(error),
        G::Scale(_) | G::Extension { .. } => ErrorKind::InvalidArgument,
        _ => ErrorKind::Bvh,
    }
}

impl ModelError {
    /// What the error is about; with [`missing_path`](Self::missing_path), all a binding needs
    /// to choose its exception.
    pub fn kind(&self) -> ErrorKind {
        use dataset::DatasetError as D;
        use render::RenderError as R;
        match self {
            ModelError::Bvh(_) | ModelError::Dataset(D::Bvh(_)) => ErrorKind::Bvh,
            ModelError::Audio(error)
            | ModelError::Dataset(D::Audio { source: error, .. })
            | ModelError::Render(R::Decode(error)) => audio_kind(error),
            ModelError::Dataset(_) => ErrorKind::Dataset,
            ModelError::Shape { .. } | ModelError::Mismatch { .. } => ErrorKind::ModelInput,
            ModelError::InvalidConfig(_) | ModelError::Edit(_) | ModelError::Retarget(_) => {
                ErrorKind::InvalidArgument
            }
            // A direction the generator cannot dance (an unknown style, an energy out of
            // range, a floor area or key pose that cannot be danced) is the caller's argument.
            ModelError::Choreography(source) | ModelError::Song { source, .. }
                if matches!(
                    source,
                    choreography::ChoreographyError::Style(_)
                        | choreography::ChoreographyError::StyleMetre { .. }
                        | choreography::ChoreographyError::Option { .. }
                        | choreography::ChoreographyError::Direction { .. }
                ) =>
            {
                ErrorKind::InvalidArgument
            }
            ModelError::Render(
                R::ImageSize { .. }
                | R::FrameRate(_)
                | R::SheetSize { .. }
                | R::SegmentRange { .. },
            ) => ErrorKind::InvalidArgument,
            // The song a video or player page is made with.
            ModelError::Render(R::Audio(_) | R::Io { .. }) => ErrorKind::Audio,
            ModelError::Render(_) => ErrorKind::Render,
            ModelError::Gltf(error) => gltf_kind(error),
            _ => ErrorKind::Model,
        }
    }

    /// The file or directory that does not exist, when that is the error: what a binding
    /// reports as "file not found".
    pub fn missing_path(&self) -> Option<&std::path::Path> {
        use audio_features::AudioError as A;
        use dataset::DatasetError as D;
        use render::RenderError as R;
        let not_found = |source: &std::io::Error| source.kind() == std::io::ErrorKind::NotFound;
        match self {
            ModelError::Io { path, source }
            | ModelError::Dataset(D::Io { path, source })
            | ModelError::Render(R::Io { path, source })
                if not_found(source) =>
            {
                Some(path)
            }
            ModelError::NoModel { path, .. } => Some(path),
            ModelError::Gltf(gltf_export::GltfError::Io { path, error }) if not_found(error) => {
                Some(path)
            }
            ModelError::Audio(A::NotFound { path })
            | ModelError::Dataset(D::Audio {
                source: A::NotFound { path },
                ..
            })
            | ModelError::Render(R::Decode(A::NotFound { path })) => Some(path),
            _ => self
                .bvh_error()
                .filter(|error| matches!(error.kind(), bvh::BvhErrorKind::Io(io) if not_found(io)))
                .and_then(bvh::BvhError::path),
        }
    }

    /// The BVH error inside, with its file and line, when the error is about a BVH file.
    pub fn bvh_error(&self) -> Option<&bvh::BvhError> {
        match self {
            ModelError::Bvh(error) | ModelError::Skeleton(error) => Some(error),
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
            T::Format { path, source } => ModelError::Format { path, source },
            T::Weights { path, source } => ModelError::Weights { path, source },
            T::Plot { path, source } => ModelError::Plot { path, source },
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
            // The thesis network's only BVH file is its model directory's skeleton.
            T::Bvh(error) => ModelError::Skeleton(error),
            T::BuildMotion { what, source } => ModelError::BuildMotion { what, source },
            // The thesis error is non-exhaustive: a variant added there without a mapping here
            // still keeps its message.
            other => ModelError::InvalidConfig(other.to_string()),
        }
    }
}

/// An audio parameter out of range is the caller's argument; anything else is the song's.
fn audio_kind(error: &audio_features::AudioError) -> ErrorKind {
    match error {
        audio_features::AudioError::InvalidParameter { .. } => ErrorKind::InvalidArgument,
        _ => ErrorKind::Audio,
    }
}

/// The crate's result type.
pub type Result<T> = std::result::Result<T, ModelError>;

impl From<choreo_evaluation::EvalError> for ModelError {
    fn from(error: choreo_evaluation::EvalError) -> Self {
        use choreo_evaluation::EvalError as E;
        match error {
            E::Io { path, source } => ModelError::Io { path, source },
            E::Plot { path, source } => ModelError::Plot {
                path,
                source: Box::new(source),
            },
            E::NothingScored { path, reasons } => ModelError::NothingScored { path, reasons },
            E::InvalidConfig(message) => ModelError::InvalidConfig(message),
            E::NoData(message) => ModelError::NoData(message),
            E::BuildMotion { what, source } => ModelError::BuildMotion { what, source },
            E::Thesis(error) => error.into(),
            E::Dataset(error) => ModelError::Dataset(error),
            E::Audio(error) => ModelError::Audio(error),
            E::Metrics(error) => ModelError::Metrics(error),
            // The evaluation error is non-exhaustive: a variant added there without a mapping
            // here still keeps its message.
            other => ModelError::InvalidConfig(other.to_string()),
        }
    }
}
