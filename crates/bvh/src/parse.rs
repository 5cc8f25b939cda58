//! Reading BVH text: the hierarchy word by word, then the channel values in one tight loop.
//!
//! Positions are kept as byte offsets; a line number is only computed when an error needs one,
//! so the loop over the (large) `MOTION` section does no bookkeeping beyond finding words.

use std::io::Read;
use std::path::Path;

use crate::decimal::parse_decimal;
use crate::error::{BvhError, BvhErrorKind};
use crate::hierarchy::parse_hierarchy;
use crate::limits::{MAX_FRAME_TIME, MIN_FRAME_TIME};
use crate::words::{Cursor, Word, count_while, line_at, parse_number};
use crate::{Bvh, Motion};

impl Bvh {
    /// Parses the text of a BVH file.
    ///
    /// Accepts the flavours found in the wild: any channel order per joint, 3 or 6 (or any
    /// number of) channels, tabs or spaces, CRLF line endings, a UTF-8 byte order mark, names
    /// such as `mixamorig:Hips`, numbers such as `.0083333` or `5.1072e-06`, and several
    /// `ROOT`s. Keywords are matched ignoring ASCII case.
    ///
    /// A file is refused when it nests joints deeper than [`crate::limits::MAX_DEPTH`], holds
    /// more than [`crate::limits::MAX_JOINTS`] joints, or has a frame time outside
    /// [`crate::limits::MIN_FRAME_TIME`] ..= [`crate::limits::MAX_FRAME_TIME`].
    ///
    /// # Errors
    /// A [`BvhError`] with the line and what was expected, see [`BvhErrorKind`].
    pub fn parse(text: &str) -> Result<Bvh, BvhError> {
        let text = text.strip_prefix('\u{feff}').unwrap_or(text);
        if text.trim().is_empty() {
            return Err(BvhError::at_line(1, BvhErrorKind::Empty));
        }
        let mut cursor = Cursor { text, pos: 0 };
        let skeleton = parse_hierarchy(&mut cursor)?;
        let channels = skeleton.channel_count();
        let header = parse_motion_header(&mut cursor)?;
        let values = parse_values(text, cursor.pos, &header, channels)?;
        Ok(Bvh {
            skeleton,
            motion: Motion {
                frame_time: header.frame_time,
                channels,
                values,
            },
        })
    }

    /// Reads a BVH file from `reader` to its end and parses it, see [`Bvh::parse`].
    ///
    /// # Errors
    /// I/O errors, text that is not UTF-8, and every error of [`Bvh::parse`].
    pub fn from_reader(mut reader: impl Read) -> Result<Bvh, BvhError> {
        let mut bytes = Vec::new();
        reader.read_to_end(&mut bytes)?;
        parse_bytes(&bytes)
    }

    /// Reads and parses the BVH file at `path`, see [`Bvh::parse`].
    ///
    /// # Errors
    /// As [`Bvh::from_reader`]; the error names `path`.
    pub fn from_path(path: impl AsRef<Path>) -> Result<Bvh, BvhError> {
        let path = path.as_ref();
        let bytes = std::fs::read(path).map_err(|error| BvhError::from(error).with_path(path))?;
        parse_bytes(&bytes).map_err(|error| error.with_path(path))
    }
}

fn parse_bytes(bytes: &[u8]) -> Result<Bvh, BvhError> {
    match std::str::from_utf8(bytes) {
        Ok(text) => Bvh::parse(text),
        Err(error) => Err(BvhError::at_line(
            line_at(bytes, error.valid_up_to()),
            BvhErrorKind::NotUtf8,
        )),
    }
}

/// `Frames:` and `Frame Time:` after `MOTION`.
struct MotionHeader {
    frames: usize,
    frames_line: usize,
    frame_time: f64,
}

fn parse_motion_header(cursor: &mut Cursor<'_>) -> Result<MotionHeader, BvhError> {
    cursor.expect("MOTION", "MOTION")?;
    cursor.expect("Frames:", "Frames:")?;
    let (frames, frames_word) = cursor.count("the number of frames")?;
    let frames_line = cursor.line(frames_word.start);
    cursor.expect("Frame", "Frame Time:")?;
    cursor.expect("Time:", "Frame Time:")?;
    let (frame_time, frame_time_word) = cursor.number("the frame time")?;
    if frame_time <= 0.0 {
        let kind = BvhErrorKind::InvalidFrameTime { frame_time };
        return Err(cursor.error(frame_time_word, kind));
    }
    if !(MIN_FRAME_TIME..=MAX_FRAME_TIME).contains(&frame_time) {
        let kind = BvhErrorKind::FrameTimeOutOfRange {
            frame_time,
            min: MIN_FRAME_TIME,
            max: MAX_FRAME_TIME,
        };
        return Err(cursor.error(frame_time_word, kind));
    }
    Ok(MotionHeader {
        frames,
        frames_line,
        frame_time,
    })
}

/// The channel values from byte `pos` to the end: exactly `frames x channels` numbers.
///
/// Values are a flat stream of words: line breaks need not separate frames.
fn parse_values(
    text: &str,
    mut pos: usize,
    header: &MotionHeader,
    channels: usize,
) -> Result<Vec<f64>, BvhError> {
    let bytes = text.as_bytes();
    let expected = header.frames.saturating_mul(channels);
    // Every value takes at least two bytes, so a huge `Frames:` cannot reserve more memory
    // than the text could fill.
    let mut values = Vec::with_capacity(expected.min(bytes.len().saturating_sub(pos) / 2 + 1));
    let mut last_start = pos;
    loop {
        while pos < bytes.len() && bytes[pos].is_ascii_whitespace() {
            pos += 1;
        }
        if pos == bytes.len() {
            break;
        }
        let start = pos;
        if values.len() == expected {
            let surplus = count_words(&bytes[start..]);
            let kind = frame_count_mismatch(header, channels, expected.saturating_add(surplus));
            return Err(BvhError::at_line(line_at(bytes, start), kind));
        }
        last_start = start;
        if let Some((value, end)) = parse_decimal(bytes, start) {
            values.push(value);
            pos = end;
            continue;
        }
        // Rare numbers (many digits, big exponents) and errors.
        pos += count_while(&bytes[pos..], |b| !b.is_ascii_whitespace());
        let word = Word {
            text: &text[start..pos],
            start,
        };
        values.push(parse_number(text, word, "a channel value")?);
    }
    if values.len() < expected {
        let kind = frame_count_mismatch(header, channels, values.len());
        return Err(BvhError::at_line(line_at(bytes, last_start), kind));
    }
    Ok(values)
}

fn frame_count_mismatch(header: &MotionHeader, channels: usize, values: usize) -> BvhErrorKind {
    BvhErrorKind::FrameCountMismatch {
        frames: header.frames,
        frames_line: header.frames_line,
        channels,
        values,
    }
}

fn count_words(bytes: &[u8]) -> usize {
    bytes
        .split(|b| b.is_ascii_whitespace())
        .filter(|word| !word.is_empty())
        .count()
}
