//! The one error type of this crate.

use std::path::PathBuf;

/// Everything that can go wrong while building a figure or writing a picture of it.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum RenderError {
    /// The frame rate is zero, negative or not finite.
    #[error("the frame rate must be a positive number of frames per second, got {0}")]
    FrameRate(f64),
    /// The figure has no points or no frames.
    #[error(
        "a figure needs at least one point and one frame, got {points} points and {frames} frames"
    )]
    Empty {
        /// Number of points.
        points: usize,
        /// Number of frames.
        frames: usize,
    },
    /// The number of names or parents differs from the number of points.
    #[error("the figure has {points} points but {what} has {found} entries")]
    PointCount {
        /// Which list disagrees (`"names"` or `"parents"`).
        what: &'static str,
        /// Number of points (the length of `parents`).
        points: usize,
        /// Length of the disagreeing list.
        found: usize,
    },
    /// The positions are not a whole number of frames.
    #[error("{positions} positions are not a whole number of frames of {points} points")]
    PositionCount {
        /// Points per frame.
        points: usize,
        /// Number of positions given.
        positions: usize,
    },
    /// A parent index points outside the figure or at the point itself.
    #[error("point {point} has parent {parent}, expected another point below {points}")]
    Parent {
        /// The point whose parent is wrong.
        point: usize,
        /// The parent index given.
        parent: usize,
        /// Number of points.
        points: usize,
    },
    /// A position is NaN or infinite.
    #[error("frame {frame}, point {point}: the position {position:?} is not finite")]
    NotFinite {
        /// Frame index.
        frame: usize,
        /// Point index.
        point: usize,
        /// The value found.
        position: [f32; 3],
    },
    /// A requested time range holds no frame of the motion.
    #[error(
        "the segment from {start} s lasting {duration:?} s holds no frame of a {motion} s motion"
    )]
    Segment {
        /// Requested start in seconds.
        start: f64,
        /// Requested duration in seconds (`None`: to the end).
        duration: Option<f64>,
        /// Duration of the motion in seconds.
        motion: f64,
    },
    /// The image size is zero or too large to allocate.
    #[error("cannot draw a {width}x{height} image: sides must be between 16 and 8192 pixels")]
    ImageSize {
        /// Requested width.
        width: u32,
        /// Requested height.
        height: u32,
    },
    /// An overlay was asked for with no figure.
    #[error("a scene needs at least one figure")]
    NoFigure,
    /// A song could not be decoded.
    #[error(transparent)]
    Decode(#[from] audio_features::AudioError),
    /// An audio clip could not be used.
    #[error("audio: {0}")]
    Audio(String),
    /// Reading or writing a file failed.
    #[error("{}: {source}", path.display())]
    Io {
        /// The file.
        path: PathBuf,
        /// The underlying error.
        source: std::io::Error,
    },
    /// GIF encoding failed.
    #[error("{}: GIF encoding failed: {source}", path.display())]
    Gif {
        /// The file being written.
        path: PathBuf,
        /// The encoder's error.
        source: gif::EncodingError,
    },
    /// PNG encoding failed.
    #[error("{}: PNG encoding failed: {message}", path.display())]
    Png {
        /// The file being written.
        path: PathBuf,
        /// The encoder's message.
        message: String,
    },
    /// `ffmpeg` is not installed (not on `PATH`).
    #[error(
        "writing MP4 needs ffmpeg, which was not found on PATH: install it (e.g. `apt-get install ffmpeg`) or write .gif/.html instead"
    )]
    FfmpegMissing,
    /// `ffmpeg` ran but failed.
    #[error("{}: ffmpeg failed ({status}): {stderr}", path.display())]
    Ffmpeg {
        /// The file being written.
        path: PathBuf,
        /// How ffmpeg ended.
        status: String,
        /// The last lines ffmpeg printed.
        stderr: String,
    },
}

/// `Result` with [`RenderError`].
pub type Result<T, E = RenderError> = std::result::Result<T, E>;

impl RenderError {
    /// Wraps an I/O error with the file it concerns.
    pub(crate) fn io(path: impl Into<PathBuf>, source: std::io::Error) -> Self {
        RenderError::Io {
            path: path.into(),
            source,
        }
    }
}
