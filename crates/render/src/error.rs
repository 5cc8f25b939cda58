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
    /// A requested start or duration is not a number of seconds it can be: a start below 0,
    /// a duration of 0 or below, or either not finite.
    #[error("the segment's {what} must be {expected}, got {value} s")]
    SegmentRange {
        /// `"start"` or `"duration"`.
        what: &'static str,
        /// What it must be.
        expected: &'static str,
        /// The value given.
        value: f64,
    },
    /// A requested time range holds no frame of the motion.
    #[error(
        "the segment from {start} s {} holds no frame of a {motion} s motion",
        lasting(*.duration)
    )]
    Segment {
        /// Requested start in seconds.
        start: f64,
        /// Requested duration in seconds (`None`: to the end).
        duration: Option<f64>,
        /// Duration of the motion in seconds.
        motion: f64,
    },
    /// A contact sheet would be a picture too large to allocate.
    #[error(
        "a contact sheet of {frames} frames of {tile_width}x{tile_height} in rows of {columns} \
         would be {width}x{height} pixels, more than the {max_pixels} a sheet may have: fewer \
         frames or smaller pictures"
    )]
    SheetSize {
        /// Pictures asked for.
        frames: usize,
        /// Pictures per row.
        columns: usize,
        /// Width of one picture.
        tile_width: u32,
        /// Height of one picture.
        tile_height: u32,
        /// Width of the sheet.
        width: u64,
        /// Height of the sheet.
        height: u64,
        /// The bound, [`MAX_SHEET_PIXELS`](crate::MAX_SHEET_PIXELS).
        max_pixels: u64,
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
    #[error("{0}")]
    Decode(#[from] audio_features::AudioError),
    /// An audio clip could not be used.
    #[error("audio: {0}")]
    Audio(String),
    /// The song's clip could not be encoded as WAV (for a video's sound track or a page).
    #[error("audio: cannot encode WAV: {0}")]
    WavEncode(#[from] hound::Error),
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
    /// `ffmpeg` reported success but what it wrote is no complete MP4 (a full disk: a file
    /// cut short, without its `moov` index).
    #[error("{}: ffmpeg wrote no complete MP4 ({reason}); the disk may be full", path.display())]
    IncompleteMp4 {
        /// The file being written.
        path: PathBuf,
        /// What is wrong with it.
        reason: String,
    },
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

/// "lasting 5 s", or "to the end" without a duration.
fn lasting(duration: Option<f64>) -> String {
    match duration {
        Some(seconds) => format!("lasting {seconds} s"),
        None => "to the end".to_string(),
    }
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
