//! The error type of this crate.

use std::path::{Path, PathBuf};

/// Reading, importing or loading a data set failed.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum DatasetError {
    /// A file or folder could not be read or written.
    #[error("{}: {source}", path.display())]
    Io {
        /// The file or folder.
        path: PathBuf,
        /// What the operating system said.
        source: std::io::Error,
    },
    /// A file's content is not what was expected.
    #[error("{}: expected {expected}", path.display())]
    Format {
        /// The file.
        path: PathBuf,
        /// What was expected, and what was found where that helps.
        expected: String,
    },
    /// A folder holds nothing to import or load.
    #[error("{}: no sequences or pairs found", .0.display())]
    Empty(PathBuf),
    /// Solving rotations from positions failed.
    #[error("{}: {source}", path.display())]
    Solve {
        /// The sequence.
        path: PathBuf,
        /// Why.
        source: bvh::from_positions::FromPositionsError,
    },
    /// Reading or writing a BVH file failed (the error names the file).
    #[error("{0}")]
    Bvh(#[from] bvh::BvhError),
    /// Editing motion (resampling) failed.
    #[error("{}: {source}", path.display())]
    Edit {
        /// The motion file.
        path: PathBuf,
        /// Why.
        source: bvh::EditError,
    },
    /// Retargeting a motion onto the data set's skeleton failed (the message is the
    /// retargeter's).
    #[error("{}: {source}", path.display())]
    Retarget {
        /// The motion file.
        path: PathBuf,
        /// Why.
        source: retarget::RetargetError,
    },
    /// Decoding audio or computing its features failed.
    #[error("{}", audio_message(path, source))]
    Audio {
        /// The audio file.
        path: PathBuf,
        /// Why.
        source: audio_features::AudioError,
    },
}

/// The audio error's own message, which already names the file, or `path: message` for the
/// one kind that does not (a parameter out of range).
fn audio_message(path: &Path, source: &audio_features::AudioError) -> String {
    match source {
        audio_features::AudioError::InvalidParameter { .. } => {
            format!("{}: {source}", path.display())
        }
        _ => source.to_string(),
    }
}

impl DatasetError {
    /// An I/O error about `path`.
    pub(crate) fn io(path: &Path, source: std::io::Error) -> DatasetError {
        DatasetError::Io {
            path: path.to_path_buf(),
            source,
        }
    }
}
