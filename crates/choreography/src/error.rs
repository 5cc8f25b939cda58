//! The one error type of the crate.

use std::path::PathBuf;

/// What can go wrong building, saving, loading or using a choreography library.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum ChoreographyError {
    /// A training dance cannot be used (no rotating root, too short, no beats, ...).
    #[error("{name}: {message}")]
    Clip {
        /// The pair's name.
        name: String,
        /// What is wrong with it.
        message: String,
    },
    /// Nothing to learn from: no usable pair, or no unit survived.
    #[error("no training data: {0}")]
    NoData(String),
    /// The song cannot be danced to (empty, too short, no usable samples).
    #[error("the song: {0}")]
    Song(String),
    /// An option out of range.
    #[error("option `{name}` = {value}: {expected}")]
    Option {
        /// The option's name.
        name: &'static str,
        /// Its value.
        value: String,
        /// What it must be.
        expected: &'static str,
    },
    /// An asked style that the library or the song cannot dance (unknown, of another metre,
    /// a library without styles).
    #[error("{0}")]
    Style(String),
    /// An asked style whose metre does not fit the song's (a waltz on a song in four), and no
    /// `force_style`.
    #[error(
        "option `style` = {style:?}: {style} is danced in {style_metre} beats a bar and the song \
         is heard in {song_metre} (metre confidence {confidence:.2}); --force dances it anyway, \
         on bars of {style_metre}"
    )]
    StyleMetre {
        /// The asked style.
        style: String,
        /// Beats a bar of its units.
        style_metre: usize,
        /// Beats a bar the song is heard in.
        song_metre: usize,
        /// How sure the analysis is of the song's metre.
        confidence: f64,
    },
    /// A file of a library directory could not be read or written (or was not read: not a
    /// regular file, such as a FIFO or a device, or too large).
    #[error("{}: {source}", path.display())]
    Io {
        /// The file.
        path: PathBuf,
        /// The cause.
        #[source]
        source: std::io::Error,
    },
    /// A file of a library directory is malformed or belongs to another library.
    #[error("{}: {message}", path.display())]
    Format {
        /// The file.
        path: PathBuf,
        /// What is wrong.
        message: String,
    },
    /// Building the output BVH failed.
    #[error("building the dance: {0}")]
    Motion(#[from] bvh::EditError),
    /// Reading the skeleton of a library failed.
    #[error("the library's skeleton: {0}")]
    Skeleton(#[from] bvh::BvhError),
    /// A data set's folder, manifest or listed file could not be read while loading its
    /// pairs (the error names the file). Boxed, as the next: they are large, and rare.
    #[error("{0}")]
    Dataset(#[source] Box<dataset::DatasetError>),
    /// A training song could not be decoded (the error names the file).
    #[error("{0}")]
    Audio(#[source] Box<audio_features::AudioError>),
    /// A direction of the dance (issue 24: floor area, key poses) cannot be danced.
    #[error("option `{option}`: {message}")]
    Direction {
        /// The option's name (`area`, `keys`).
        option: &'static str,
        /// What is wrong with it.
        message: String,
    },
}

impl ChoreographyError {
    pub(crate) fn clip(name: &str, message: impl Into<String>) -> Self {
        ChoreographyError::Clip {
            name: name.to_string(),
            message: message.into(),
        }
    }

    pub(crate) fn io(path: &std::path::Path, source: std::io::Error) -> Self {
        ChoreographyError::Io {
            path: path.to_path_buf(),
            source,
        }
    }

    pub(crate) fn format(path: &std::path::Path, message: impl Into<String>) -> Self {
        ChoreographyError::Format {
            path: path.to_path_buf(),
            message: message.into(),
        }
    }
}

impl From<dataset::DatasetError> for ChoreographyError {
    fn from(error: dataset::DatasetError) -> Self {
        ChoreographyError::Dataset(Box::new(error))
    }
}

impl From<audio_features::AudioError> for ChoreographyError {
    fn from(error: audio_features::AudioError) -> Self {
        ChoreographyError::Audio(Box::new(error))
    }
}

/// The crate's result type.
pub type Result<T> = std::result::Result<T, ChoreographyError>;
