//! The errors of this crate: structural problems that no value can stand in for.

/// A metric cannot be computed on this input at all (as opposed to an edge case such as a
/// motion that is too short, which gives `None` and a warning).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum MetricsError {
    /// A metric needs a joint that the skeleton does not have.
    #[error("no joint for {what} (looked for names containing {patterns})")]
    MissingJoint {
        /// What the metric needs, e.g. "left foot" or "SMPL lwrist".
        what: String,
        /// The name patterns tried, in order.
        patterns: String,
    },
    /// Two motions that must share a skeleton do not.
    #[error("the motions have different skeletons ({left} and {right} points)")]
    SkeletonMismatch {
        /// Points of the first motion.
        left: usize,
        /// Points of the second motion.
        right: usize,
    },
    /// Feature vectors of one set (or of two sets compared) differ in length.
    #[error("feature vectors have different lengths ({left} and {right})")]
    DimensionMismatch {
        /// Length of one vector.
        left: usize,
        /// Length of another.
        right: usize,
    },
    /// Writing a report file failed.
    #[error("cannot write {path}: {message}")]
    Io {
        /// The file or folder.
        path: String,
        /// The operating system's message.
        message: String,
    },
    /// A saved style classifier cannot be used.
    #[error("style classifier {path}: {message}")]
    StyleModel {
        /// The file.
        path: String,
        /// What is wrong with it.
        message: String,
    },
    /// A model cannot be trained on the data given.
    #[error("{0}")]
    Training(String),
    /// Drawing a plot of the report failed.
    #[error("cannot draw {path}: {message}")]
    Plot {
        /// The PNG file.
        path: String,
        /// The plotting library's message.
        message: String,
    },
}
