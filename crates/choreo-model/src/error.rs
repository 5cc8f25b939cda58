//! The facade's one error type. The errors of the crates below are wrapped, not copied: each is
//! the [`source`](std::error::Error::source) of its `ModelError`, with its own causes below it,
//! so a caller can walk from the facade down to the file and line that failed, and [`kind`]
//! answers from the wrapped error itself.
//!
//! [`kind`]: ModelError::kind

use std::path::{Path, PathBuf};

use audio_features::AudioError;
use choreo_evaluation::EvalError;
use choreography::ChoreographyError;
use dataset::DatasetError;
use render::RenderError;
use thesis_lstm::ThesisError;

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
    /// A model directory holds no trained model yet.
    #[error("{path}: no model here ({reason})")]
    NoModel {
        /// The directory concerned.
        path: PathBuf,
        /// Why it holds none.
        reason: String,
    },
    /// A configuration value is out of its range.
    #[error("invalid configuration: {0}")]
    InvalidConfig(String),
    /// Training needs at least one sequence.
    #[error("no training data: {0}")]
    NoData(String),
    /// The thesis network's (its model directory's files, its training, its skeleton): the
    /// error names the file.
    #[error("{0}")]
    Thesis(#[from] thesis_lstm::ThesisError),
    /// The evaluation's (`choreo eval`, the report, the loss curve).
    #[error("{0}")]
    Evaluation(#[from] choreo_evaluation::EvalError),
    /// A data set could not be opened or loaded (the error names the file).
    #[error("{0}")]
    Dataset(#[from] dataset::DatasetError),
    /// A song could not be decoded or its features computed (the error names the file).
    #[error("{0}")]
    Audio(#[from] audio_features::AudioError),
    /// The choreography generator failed (the error names the file or option).
    #[error("{0}")]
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
    #[error("{0}")]
    Metrics(#[from] ::metrics::MetricsError),
    /// A BVH skeleton or motion file could not be read or written (the error names the file
    /// and, for its text, the line).
    #[error("{0}")]
    Bvh(#[from] bvh::BvhError),
    /// Motion handed to the `bvh` crate's editing functions (re-exported here) was refused.
    #[error("{0}")]
    Edit(#[from] bvh::EditError),
    /// A dance could not be put on a character's skeleton (the error names the skeleton, the
    /// joint and the problem).
    #[error("{0}")]
    Retarget(#[from] retarget::RetargetError),
    /// A picture, GIF, video or player page could not be made (the `render` crate, re-exported
    /// here).
    #[error("{0}")]
    Render(#[from] render::RenderError),
    /// Motion could not be written as glTF (the `gltf` module; the error names the file).
    #[error("{0}")]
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

impl ModelError {
    /// What the error is about; with [`missing_path`](Self::missing_path), all a binding needs
    /// to choose its exception.
    pub fn kind(&self) -> ErrorKind {
        match self {
            ModelError::Io { .. } | ModelError::NoModel { .. } | ModelError::NoData(_) => {
                ErrorKind::Model
            }
            ModelError::InvalidConfig(_) | ModelError::Edit(_) | ModelError::Retarget(_) => {
                ErrorKind::InvalidArgument
            }
            ModelError::Thesis(error) => thesis_kind(error),
            ModelError::Evaluation(error) => evaluation_kind(error),
            ModelError::Dataset(error) => dataset_kind(error),
            ModelError::Audio(error) => audio_kind(error),
            ModelError::Choreography(error) | ModelError::Song { source: error, .. } => {
                choreography_kind(error)
            }
            ModelError::Bvh(_) => ErrorKind::Bvh,
            ModelError::Render(error) => render_kind(error),
            ModelError::Gltf(error) => gltf_kind(error),
            _ => ErrorKind::Model,
        }
    }

    /// The file or directory that does not exist, when that is the error: what a binding
    /// reports as "file not found".
    pub fn missing_path(&self) -> Option<&Path> {
        match self {
            ModelError::Io { path, source } => not_found(path, source),
            ModelError::NoModel { path, .. } => Some(path),
            ModelError::Thesis(error) => thesis_missing(error),
            ModelError::Evaluation(error) => evaluation_missing(error),
            ModelError::Dataset(error) => dataset_missing(error),
            ModelError::Audio(error) => audio_missing(error),
            ModelError::Choreography(error) => choreography_missing(error),
            ModelError::Render(error) => render_missing(error),
            ModelError::Gltf(gltf_export::GltfError::Io { path, error }) => not_found(path, error),
            ModelError::Bvh(error) => bvh_missing(error),
            _ => None,
        }
    }

    /// The BVH error inside, with its file and line, when the error is about a BVH file (the
    /// caller's, a data set's or a model directory's skeleton).
    pub fn bvh_error(&self) -> Option<&bvh::BvhError> {
        match self {
            ModelError::Bvh(error) => Some(error),
            ModelError::Thesis(error) => thesis_bvh(error),
            ModelError::Evaluation(EvalError::Thesis(error)) => thesis_bvh(error),
            ModelError::Dataset(DatasetError::Bvh(error))
            | ModelError::Evaluation(EvalError::Dataset(DatasetError::Bvh(error))) => Some(error),
            ModelError::Choreography(ChoreographyError::Dataset(error)) => match &**error {
                DatasetError::Bvh(error) => Some(error),
                _ => None,
            },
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

/// The crate's result type.
pub type Result<T> = std::result::Result<T, ModelError>;

// What each wrapped crate's error is about. Each answers from its own variants; an error that
// wraps another's asks that one.

/// The thesis network's: its model directory's files and training are the model's (its
/// skeleton too: a model file, not the caller's BVH); arrays or data of another shape are input
/// that does not fit it.
fn thesis_kind(error: &ThesisError) -> ErrorKind {
    match error {
        ThesisError::Mismatch { .. } | ThesisError::Shape { .. } => ErrorKind::ModelInput,
        ThesisError::InvalidConfig(_) => ErrorKind::InvalidArgument,
        ThesisError::Dataset(error) => dataset_kind(error),
        ThesisError::Audio(error) => audio_kind(error),
        _ => ErrorKind::Model,
    }
}

fn evaluation_kind(error: &EvalError) -> ErrorKind {
    match error {
        EvalError::InvalidConfig(_) => ErrorKind::InvalidArgument,
        EvalError::Thesis(error) => thesis_kind(error),
        EvalError::Dataset(error) => dataset_kind(error),
        EvalError::Audio(error) => audio_kind(error),
        _ => ErrorKind::Model,
    }
}

/// A data set's: its BVH files are BVH errors, its songs audio errors.
fn dataset_kind(error: &DatasetError) -> ErrorKind {
    match error {
        DatasetError::Bvh(_) => ErrorKind::Bvh,
        DatasetError::Audio { source, .. } => audio_kind(source),
        _ => ErrorKind::Dataset,
    }
}

/// An audio parameter out of range is the caller's argument; anything else is the song's.
fn audio_kind(error: &AudioError) -> ErrorKind {
    match error {
        AudioError::InvalidParameter { .. } => ErrorKind::InvalidArgument,
        _ => ErrorKind::Audio,
    }
}

/// A direction the generator cannot dance (an unknown style, an energy out of range, a floor
/// area or key pose that cannot be danced) is the caller's argument.
fn choreography_kind(error: &ChoreographyError) -> ErrorKind {
    match error {
        ChoreographyError::Style(_)
        | ChoreographyError::StyleMetre { .. }
        | ChoreographyError::Option { .. }
        | ChoreographyError::Direction { .. } => ErrorKind::InvalidArgument,
        ChoreographyError::Dataset(error) => dataset_kind(error),
        ChoreographyError::Audio(error) => audio_kind(error),
        _ => ErrorKind::Model,
    }
}

/// A size or rate out of range is the caller's argument; the song a video or player page is
/// made with is audio.
fn render_kind(error: &RenderError) -> ErrorKind {
    match error {
        RenderError::Decode(error) => audio_kind(error),
        RenderError::ImageSize { .. }
        | RenderError::FrameRate(_)
        | RenderError::SheetSize { .. }
        | RenderError::SegmentRange { .. } => ErrorKind::InvalidArgument,
        RenderError::Audio(_) | RenderError::WavEncode(_) | RenderError::Io { .. } => {
            ErrorKind::Audio
        }
        _ => ErrorKind::Render,
    }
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

// The file that does not exist, asked of each wrapped crate's error.

fn not_found<'a>(path: &'a Path, source: &std::io::Error) -> Option<&'a Path> {
    (source.kind() == std::io::ErrorKind::NotFound).then_some(path)
}

fn thesis_missing(error: &ThesisError) -> Option<&Path> {
    match error {
        ThesisError::Io { path, source } => not_found(path, source),
        ThesisError::NoModel { path, .. } => Some(path),
        ThesisError::Dataset(error) => dataset_missing(error),
        ThesisError::Audio(error) => audio_missing(error),
        ThesisError::Bvh(error) => bvh_missing(error),
        _ => None,
    }
}

fn evaluation_missing(error: &EvalError) -> Option<&Path> {
    match error {
        EvalError::Io { path, source } => not_found(path, source),
        EvalError::Thesis(error) => thesis_missing(error),
        EvalError::Dataset(error) => dataset_missing(error),
        EvalError::Audio(error) => audio_missing(error),
        _ => None,
    }
}

fn dataset_missing(error: &DatasetError) -> Option<&Path> {
    match error {
        DatasetError::Io { path, source } => not_found(path, source),
        DatasetError::Audio { source, .. } => audio_missing(source),
        DatasetError::Bvh(error) => bvh_missing(error),
        _ => None,
    }
}

/// The choreography generator's: a data set's file or song it loads pairs from.
fn choreography_missing(error: &ChoreographyError) -> Option<&Path> {
    match error {
        ChoreographyError::Dataset(error) => dataset_missing(error),
        ChoreographyError::Audio(error) => audio_missing(error),
        _ => None,
    }
}

fn audio_missing(error: &AudioError) -> Option<&Path> {
    match error {
        AudioError::NotFound { path } => Some(path),
        _ => None,
    }
}

fn render_missing(error: &RenderError) -> Option<&Path> {
    match error {
        RenderError::Io { path, source } => not_found(path, source),
        RenderError::Decode(error) => audio_missing(error),
        _ => None,
    }
}

fn bvh_missing(error: &bvh::BvhError) -> Option<&Path> {
    match error.kind() {
        bvh::BvhErrorKind::Io(io) if io.kind() == std::io::ErrorKind::NotFound => error.path(),
        _ => None,
    }
}

/// The BVH error of the thesis network's: its skeleton, or a data set's BVH file.
fn thesis_bvh(error: &ThesisError) -> Option<&bvh::BvhError> {
    match error {
        ThesisError::Bvh(error) | ThesisError::Dataset(DatasetError::Bvh(error)) => Some(error),
        _ => None,
    }
}
