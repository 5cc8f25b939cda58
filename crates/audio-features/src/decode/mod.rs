//! Streaming decoding of a song to mono `f32` chunks: WAV through `hound` ([`wav`]), MP3,
//! FLAC and OGG/Vorbis through `symphonia` ([`compressed`]). Channels are averaged as they
//! are decoded, so a long stereo file never exists in memory as stereo samples.

mod compressed;
mod pcm;
mod wav;

pub use pcm::{PcmFormat, PcmToMono};

pub(crate) use wav::WavSource;

use crate::error::AudioError;
use std::fs::File;
use std::io::Read;
use std::path::{Path, PathBuf};

/// How forgiving decoding is.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct DecodeOptions {
    /// `false` (the default): a corrupt packet in the middle of a stream is replaced by
    /// silence of one packet's length, as media players do, and reported in
    /// [`DecodeReport::warnings`]. `true`: it is an
    /// [`AudioError::CorruptPacket`].
    pub strict: bool,
}

/// A problem that decoding recovered from (only in lenient mode).
#[derive(Debug, Clone, PartialEq)]
pub struct DecodeWarning {
    /// Where in the stream it happened, in seconds of decoded audio before it.
    pub seconds: f64,
    /// What the decoder said.
    pub message: String,
}

/// What decoding found out about a file.
#[derive(Debug, Clone, PartialEq)]
pub struct DecodeReport {
    /// The decoded file.
    pub path: PathBuf,
    /// The file's own sample rate, in Hz.
    pub source_sample_rate: u32,
    /// The file's channel count (averaged to mono).
    pub channels: usize,
    /// Number of decoded sample frames (per channel), at the source rate.
    pub source_frames: u64,
    /// Corrupt packets that were replaced by silence (always empty in strict mode).
    pub warnings: Vec<DecodeWarning>,
}

/// Sample rate and channel count, known before the first chunk arrives.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct StreamInfo {
    /// Source sample rate, in Hz (never 0).
    pub sample_rate: u32,
    /// Source channel count (never 0).
    pub channels: usize,
}

/// Decodes `path` to mono, calling `on_start` once with the stream's format and then
/// `on_chunk` with consecutive mono chunks (channel averages, in [-1, 1] for integer formats).
///
/// Every sample is finite and within ±[`MAX_SAMPLE_MAGNITUDE`](crate::MAX_SAMPLE_MAGNITUDE),
/// the source rate is within [`MIN_SAMPLE_RATE`](crate::MIN_SAMPLE_RATE)..=
/// [`MAX_SAMPLE_RATE`](crate::MAX_SAMPLE_RATE), and decoding stops with
/// [`AudioError::TooLong`] past [`MAX_DURATION_SECONDS`](crate::MAX_DURATION_SECONDS).
///
/// # Errors
/// Every variant of [`AudioError`] that concerns reading a file; see its documentation.
pub fn decode_mono_chunks(
    path: &Path,
    options: &DecodeOptions,
    on_start: impl FnOnce(StreamInfo),
    on_chunk: impl FnMut(&[f32]),
) -> Result<DecodeReport, AudioError> {
    decode_mono_head(path, options, None, on_start, on_chunk)
}

/// [`decode_mono_chunks`], where a compressed stream may stop once `until_seconds` of it are
/// decoded (a WAV is always read whole: it is cheap, and read in parallel elsewhere).
pub(crate) fn decode_mono_head(
    path: &Path,
    options: &DecodeOptions,
    until_seconds: Option<f64>,
    on_start: impl FnOnce(StreamInfo),
    mut on_chunk: impl FnMut(&[f32]),
) -> Result<DecodeReport, AudioError> {
    if is_wav(path)? {
        wav::decode_wav(path, on_start, &mut on_chunk)
    } else {
        compressed::decode_compressed(path, options, until_seconds, on_start, &mut on_chunk)
    }
}

/// A WAV whose samples can be read from any position, so that parts of it can be decoded
/// and resampled on separate threads; `None` for other formats (and the rarer WAV sample
/// formats), which are decoded as a stream.
///
/// # Errors
/// The errors of [`decode_mono_chunks`] that concern the header.
pub(crate) fn open_random_access(path: &Path) -> Result<Option<WavSource>, AudioError> {
    if is_wav(path)? {
        WavSource::open(path)
    } else {
        Ok(None)
    }
}

/// Whether the file starts like a RIFF/WAVE file (the container decides, not the extension).
fn is_wav(path: &Path) -> Result<bool, AudioError> {
    let mut file = open_checked(path)?;
    let mut magic = [0u8; 12];
    let magic_len = read_up_to(&mut file, &mut magic).map_err(|source| io_error(path, source))?;
    if magic_len == 0 {
        return Err(AudioError::EmptyFile {
            path: path.to_owned(),
        });
    }
    Ok(magic_len == 12 && &magic[0..4] == b"RIFF" && &magic[8..12] == b"WAVE")
}

fn open_checked(path: &Path) -> Result<File, AudioError> {
    File::open(path).map_err(|source| {
        if source.kind() == std::io::ErrorKind::NotFound {
            AudioError::NotFound {
                path: path.to_owned(),
            }
        } else {
            io_error(path, source)
        }
    })
}

/// The error for a decoded sample that is not finite or lies beyond
/// ±[`MAX_SAMPLE_MAGNITUDE`](crate::MAX_SAMPLE_MAGNITUDE).
fn sample_error(path: &Path, index: u64, channel: usize, value: f32) -> AudioError {
    let path = path.to_owned();
    if value.is_finite() {
        AudioError::SampleOutOfRange {
            path,
            index,
            channel,
            value,
        }
    } else {
        AudioError::NonFiniteSample {
            path,
            index,
            channel,
            value,
        }
    }
}

/// The source sample rate of `path` is supported.
fn check_source_rate(path: &Path, rate: u32) -> Result<(), AudioError> {
    if (crate::limits::MIN_SAMPLE_RATE..=crate::limits::MAX_SAMPLE_RATE).contains(&rate) {
        Ok(())
    } else {
        Err(AudioError::InvalidSampleRate {
            path: path.to_owned(),
            rate,
        })
    }
}

/// `frames` at `rate` Hz are within [`MAX_DURATION_SECONDS`](crate::MAX_DURATION_SECONDS).
fn check_duration(path: &Path, frames: u64, rate: u32) -> Result<(), AudioError> {
    if frames > crate::limits::max_frames(rate) {
        Err(AudioError::TooLong {
            path: path.to_owned(),
            seconds: frames as f64 / f64::from(rate),
        })
    } else {
        Ok(())
    }
}

fn io_error(path: &Path, source: std::io::Error) -> AudioError {
    AudioError::Io {
        path: path.to_owned(),
        source,
    }
}

fn read_up_to(reader: &mut impl Read, buffer: &mut [u8]) -> std::io::Result<usize> {
    let mut filled = 0;
    while filled < buffer.len() {
        match reader.read(&mut buffer[filled..])? {
            0 => break,
            n => filled += n,
        }
    }
    Ok(filled)
}

/// Frames per chunk handed to `on_chunk`: large enough to amortise the call, small enough to
/// keep memory flat.
const CHUNK_FRAMES: usize = 16_384;
