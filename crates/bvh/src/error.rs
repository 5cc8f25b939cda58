//! The error of reading or writing a BVH file: where it happened and what was wrong.

use std::fmt;
use std::path::{Path, PathBuf};

/// Reading or writing a BVH file failed.
///
/// Displays as one line, `path:line: what was expected, what was found`, e.g.
/// `dance.bvh:12: expected a channel name (Xposition..Zrotation), found "Xrot"`. The path is
/// present when the file was opened by path ([`crate::Bvh::from_path`], [`crate::Bvh::save`]),
/// the line for errors in the text of a file.
#[derive(Debug)]
pub struct BvhError {
    path: Option<PathBuf>,
    line: Option<usize>,
    kind: BvhErrorKind,
}

impl BvhError {
    /// An error of `kind` at the 1-based `line` of the text.
    pub(crate) fn at_line(line: usize, kind: BvhErrorKind) -> BvhError {
        BvhError {
            path: None,
            line: Some(line),
            kind,
        }
    }

    /// An error of `kind` that belongs to no line (writing, I/O).
    pub(crate) fn new(kind: BvhErrorKind) -> BvhError {
        BvhError {
            path: None,
            line: None,
            kind,
        }
    }

    /// The same error, naming the file it is about (for text the caller read itself).
    pub fn with_path(mut self, path: &Path) -> BvhError {
        self.path = Some(path.to_path_buf());
        self
    }

    /// What went wrong.
    pub fn kind(&self) -> &BvhErrorKind {
        &self.kind
    }

    /// The 1-based line of the text where the problem was found, if it is about the text.
    pub fn line(&self) -> Option<usize> {
        self.line
    }

    /// The file the error is about, if it was read from or written to a path.
    pub fn path(&self) -> Option<&Path> {
        self.path.as_deref()
    }
}

// The kind's message already includes an I/O error's text, so there is no separate source: a
// chain printer (anyhow's `{:#}`) would print it twice.
impl std::error::Error for BvhError {}

impl fmt::Display for BvhError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match (&self.path, self.line) {
            (Some(path), Some(line)) => write!(f, "{}:{line}: ", path.display())?,
            (Some(path), None) => write!(f, "{}: ", path.display())?,
            (None, Some(line)) => write!(f, "line {line}: ")?,
            (None, None) => {}
        }
        write!(f, "{}", self.kind)
    }
}

/// What was wrong. The `found` fields hold the offending text already quoted (`"Xrot"`) or
/// the words `end of file`.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum BvhErrorKind {
    /// The file holds nothing but whitespace.
    #[error("the file is empty, expected a BVH file starting with HIERARCHY")]
    Empty,
    /// The file does not start with `HIERARCHY`.
    #[error("expected HIERARCHY at the start of the file, found {found}")]
    MissingHierarchy {
        /// What the file starts with instead.
        found: String,
    },
    /// The hierarchy is not followed by `MOTION`.
    #[error("expected MOTION after the hierarchy, found {found}")]
    MissingMotion {
        /// What follows the hierarchy instead.
        found: String,
    },
    /// A joint's `{` is never closed: the file reached `found` first.
    #[error(
        "expected '}}' closing joint \"{joint}\" (opened on line {opened_on_line}), found {found}"
    )]
    UnclosedBrace {
        /// The innermost joint still open.
        joint: String,
        /// The line of that joint's `ROOT`/`JOINT` keyword.
        opened_on_line: usize,
        /// What came instead of the `}`.
        found: String,
    },
    /// A `}` that closes nothing.
    #[error("found '}}' that closes no joint, expected ROOT or MOTION")]
    UnexpectedCloseBrace,
    /// A token other than the keyword the grammar requires here.
    #[error("expected {expected}, found {found}")]
    Unexpected {
        /// What the grammar allows here.
        expected: &'static str,
        /// What the file holds.
        found: String,
    },
    /// The file ends inside the hierarchy or the `MOTION` header.
    #[error("unexpected end of file, expected {expected}")]
    UnexpectedEof {
        /// What the grammar needed next.
        expected: &'static str,
    },
    /// `ROOT` or `JOINT` without a name on its line.
    #[error("expected a joint name after {keyword}, found {found}")]
    MissingJointName {
        /// `ROOT` or `JOINT`.
        keyword: &'static str,
        /// What followed the keyword.
        found: String,
    },
    /// Two joints of the same name.
    #[error("duplicate joint name \"{name}\" (first defined on line {first_line})")]
    DuplicateJointName {
        /// The repeated name.
        name: String,
        /// The line of the first joint with that name.
        first_line: usize,
    },
    /// A word in a `CHANNELS` list that is not a channel name.
    #[error("expected a channel name (Xposition..Zrotation), found {found}")]
    UnknownChannel {
        /// The word.
        found: String,
    },
    /// `CHANNELS n` followed by a different number of channel names.
    #[error("CHANNELS declares {declared} channels but lists {listed}")]
    ChannelCountMismatch {
        /// The number after `CHANNELS`.
        declared: usize,
        /// The number of channel names that follow it.
        listed: usize,
    },
    /// A word where a number belongs.
    #[error("expected {expected}, found {found}")]
    InvalidNumber {
        /// Which number, e.g. `an OFFSET value` or `a channel value`.
        expected: &'static str,
        /// The word.
        found: String,
    },
    /// `nan`, `inf` or a number too large for `f64`.
    #[error("expected a finite number, found {found}")]
    NonFiniteNumber {
        /// The word.
        found: String,
    },
    /// The file ends in the middle of a number, e.g. `12.5e-`.
    #[error("the file ends in the middle of the number {found}")]
    TruncatedNumber {
        /// The incomplete number.
        found: String,
    },
    /// `Frame Time:` that is zero, negative or not finite.
    #[error("expected a positive frame time in seconds, found {frame_time}")]
    InvalidFrameTime {
        /// The frame time given.
        frame_time: f64,
    },
    /// `Frame Time:` outside [`crate::limits::MIN_FRAME_TIME`] ..=
    /// [`crate::limits::MAX_FRAME_TIME`], when reading or writing.
    #[error(
        "frame time {} s is out of range: expected {} to {} seconds ({} to {} frames per second)",
        shown(*frame_time), shown(*min), shown(*max), shown(1.0 / *max), shown(1.0 / *min)
    )]
    FrameTimeOutOfRange {
        /// The frame time given.
        frame_time: f64,
        /// The shortest frame time allowed.
        min: f64,
        /// The longest frame time allowed.
        max: f64,
    },
    /// A joint nested deeper than [`crate::limits::MAX_DEPTH`] (a root is at depth 1), when
    /// reading or writing.
    #[error(
        "joint \"{joint}\" is nested {depth} joints deep, deeper than the limit of {limit} \
         (real skeletons are under 30 deep)"
    )]
    TooDeep {
        /// The first joint past the limit.
        joint: String,
        /// Its depth.
        depth: usize,
        /// The deepest nesting allowed.
        limit: usize,
    },
    /// More joints than [`crate::limits::MAX_JOINTS`], when reading or writing.
    #[error(
        "joint \"{joint}\" is joint number {count}, more than the limit of {limit} joints per \
         skeleton"
    )]
    TooManyJoints {
        /// The first joint past the limit.
        joint: String,
        /// Its number, counting from 1.
        count: usize,
        /// The most joints allowed.
        limit: usize,
    },
    /// Writing: [`crate::WriteOptions::precision`] above [`crate::limits::MAX_PRECISION`].
    #[error("cannot write: precision {precision} is more than the limit of {limit} decimals")]
    PrecisionTooLarge {
        /// The precision asked for.
        precision: usize,
        /// The most decimals allowed.
        limit: usize,
    },
    /// The number of channel values differs from `Frames:` x channels per frame.
    #[error(
        "`Frames: {frames}` on line {frames_line} needs {} values ({frames} frames x {channels} channels), found {values}",
        frames.saturating_mul(*channels)
    )]
    FrameCountMismatch {
        /// The count given by `Frames:`.
        frames: usize,
        /// The line of `Frames:`.
        frames_line: usize,
        /// Channels per frame, from the hierarchy.
        channels: usize,
        /// The number of values the file holds.
        values: usize,
    },
    /// The file is not UTF-8 text.
    #[error("the file is not UTF-8 text")]
    NotUtf8,
    /// Writing: the motion does not fit the skeleton.
    #[error(
        "cannot write: the skeleton has {skeleton_channels} channels, the motion {motion_channels} channels and {values} values"
    )]
    InconsistentMotion {
        /// [`crate::Skeleton::channel_count`].
        skeleton_channels: usize,
        /// [`crate::Motion::channels`].
        motion_channels: usize,
        /// The length of [`crate::Motion::values`].
        values: usize,
    },
    /// Writing: a channel value is NaN or infinite, which no reader accepts.
    #[error("cannot write: value {value} of frame {frame}, channel {channel} is not finite")]
    NonFiniteValue {
        /// 0-based frame index.
        frame: usize,
        /// 0-based channel index within the frame.
        channel: usize,
        /// The value.
        value: f64,
    },
    /// Writing: a joint name that would not read back: empty, repeated, with whitespace
    /// around it, or holding a line break or brace.
    #[error(
        "cannot write: joint name {name:?} is empty, repeated, has whitespace around it, or holds a line break or brace"
    )]
    UnwritableJointName {
        /// The name.
        name: String,
    },
    /// Writing: an `OFFSET` or `End Site` offset is NaN or infinite.
    #[error("cannot write: the offset of joint \"{joint}\" is not finite")]
    NonFiniteOffset {
        /// The joint's name.
        joint: String,
    },
    /// Writing: a joint's parent does not come before it in [`crate::Skeleton::joints`].
    #[error("cannot write: the parent of joint \"{joint}\" does not come before it")]
    ParentAfterChild {
        /// The joint's name.
        joint: String,
    },
    /// Reading or writing the file failed.
    #[error("{0}")]
    Io(std::io::Error),
}

impl From<std::io::Error> for BvhError {
    fn from(error: std::io::Error) -> BvhError {
        BvhError::new(BvhErrorKind::Io(error))
    }
}

/// `value` as an error message shows it: as `Display` writes it for everyday magnitudes, in
/// exponent form (`1e308`, `1e-300`) for huge or tiny ones rather than hundreds of digits.
pub(crate) fn shown(value: f64) -> String {
    let magnitude = value.abs();
    if magnitude == 0.0 || (1e-6..1e16).contains(&magnitude) || !magnitude.is_finite() {
        format!("{value}")
    } else {
        format!("{value:e}")
    }
}
