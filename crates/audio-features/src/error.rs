//! The one error type of the crate: every variant names the file (or the parameter) at fault.

use std::path::PathBuf;

/// A decoder's or reader's own error (symphonia's, hound's, the operating system's), kept as
/// the `source()` of the [`AudioError`] that reports it rather than only as its text.
pub type DecodeCause = Box<dyn std::error::Error + Send + Sync + 'static>;

/// Everything that can go wrong while decoding a song or computing its features.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum AudioError {
    /// The file does not exist.
    #[error("{path}: no such file")]
    NotFound {
        /// The file that was asked for.
        path: PathBuf,
    },
    /// The file could not be read (permissions, a directory, an I/O failure).
    #[error("{path}: cannot read: {source}")]
    Io {
        /// The file being read.
        path: PathBuf,
        /// The underlying I/O error.
        source: std::io::Error,
    },
    /// The file has zero bytes.
    #[error("{path}: the file is empty (0 bytes), expected WAV, MP3, FLAC or OGG/Vorbis audio")]
    EmptyFile {
        /// The empty file.
        path: PathBuf,
    },
    /// The file is a valid audio container but holds no samples.
    #[error("{path}: the audio stream has no samples (zero length)")]
    NoSamples {
        /// The file without samples.
        path: PathBuf,
    },
    /// The bytes are not a format this crate recognises.
    #[error("{path}: not an audio file (expected WAV, MP3, FLAC or OGG/Vorbis): {detail}")]
    NotAudio {
        /// The file that was probed.
        path: PathBuf,
        /// What the probe said.
        detail: String,
        /// The decoder's or reader's own error, when it gave one (the `source()`).
        #[source]
        cause: Option<DecodeCause>,
    },
    /// The container is recognised but its codec or sample format is not supported.
    #[error("{path}: unsupported codec or sample format: {detail}")]
    UnsupportedCodec {
        /// The file whose codec is unsupported.
        path: PathBuf,
        /// Which codec or format was found.
        detail: String,
        /// The decoder's or reader's own error, when it gave one (the `source()`).
        #[source]
        cause: Option<DecodeCause>,
    },
    /// The file ends in the middle of the stream (for example an MP3 cut mid-frame).
    #[error("{path}: truncated: the stream ends early after {seconds_decoded:.3} s ({detail})")]
    Truncated {
        /// The truncated file.
        path: PathBuf,
        /// How much audio was decoded before the end, in seconds.
        seconds_decoded: f64,
        /// What the decoder reported.
        detail: String,
        /// The decoder's or reader's own error, when it gave one (the `source()`).
        #[source]
        cause: Option<DecodeCause>,
    },
    /// A packet could not be decoded and strict decoding was asked for.
    #[error("{path}: corrupt audio packet at {seconds:.3} s: {detail}")]
    CorruptPacket {
        /// The file with the corrupt packet.
        path: PathBuf,
        /// Position of the packet, in seconds from the start.
        seconds: f64,
        /// What the decoder reported.
        detail: String,
        /// The decoder's or reader's own error, when it gave one (the `source()`).
        #[source]
        cause: Option<DecodeCause>,
    },
    /// A floating-point file holds a NaN or an infinity.
    #[error("{path}: sample {index} (channel {channel}) is {value}, expected a finite number")]
    NonFiniteSample {
        /// The file holding the sample.
        path: PathBuf,
        /// Frame index of the sample.
        index: u64,
        /// Channel of the sample.
        channel: usize,
        /// The offending value.
        value: f32,
    },
    /// The header declares a sample rate outside
    /// [`MIN_SAMPLE_RATE`](crate::MIN_SAMPLE_RATE)..=[`MAX_SAMPLE_RATE`](crate::MAX_SAMPLE_RATE)
    /// (0 Hz or no rate at all included).
    #[error(
        "{path}: invalid sample rate {rate} Hz in the header (supported: {min} to {max} Hz)",
        min = crate::limits::MIN_SAMPLE_RATE,
        max = crate::limits::MAX_SAMPLE_RATE
    )]
    InvalidSampleRate {
        /// The file with the bad header.
        path: PathBuf,
        /// The declared rate.
        rate: u32,
    },
    /// A sample is finite but beyond ±[`MAX_SAMPLE_MAGNITUDE`](crate::MAX_SAMPLE_MAGNITUDE)
    /// (a float WAV holding 1e18, or integer sample values stored as floats).
    #[error(
        "{path}: sample {index} (channel {channel}) is {value:e}, out of range: samples must lie \
         within ±{limit} (full scale is ±1)",
        limit = crate::limits::MAX_SAMPLE_MAGNITUDE
    )]
    SampleOutOfRange {
        /// The file holding the sample.
        path: PathBuf,
        /// Frame index of the sample.
        index: u64,
        /// Channel of the sample.
        channel: usize,
        /// The offending value.
        value: f32,
    },
    /// The audio is longer than [`MAX_DURATION_SECONDS`](crate::MAX_DURATION_SECONDS) (by
    /// the length its header declares, or by what was decoded so far).
    #[error(
        "{path}: the audio is too long: {seconds:.0} s or more, the limit is {limit} s (2 hours)",
        limit = crate::limits::MAX_DURATION_SECONDS
    )]
    TooLong {
        /// The file that is too long.
        path: PathBuf,
        /// Its duration (or the duration decoded before giving up), in seconds.
        seconds: f64,
    },
    /// A computed feature came out NaN or infinite (never returned as a feature).
    #[error("{path}: feature {index} of motion frame {frame} is {value}, expected a finite number")]
    NonFiniteFeature {
        /// The file whose features were computed.
        path: PathBuf,
        /// The motion frame (row).
        frame: usize,
        /// The value's index within the row.
        index: usize,
        /// The offending value.
        value: f32,
    },
    /// The header declares zero channels.
    #[error("{path}: the header declares no channels")]
    NoChannels {
        /// The file with the bad header.
        path: PathBuf,
    },
    /// A parameter passed by the caller is out of range.
    #[error("invalid parameter {name} = {value}: {expected}")]
    InvalidParameter {
        /// The parameter's name, as in the API.
        name: &'static str,
        /// Its value, formatted.
        value: String,
        /// What was expected.
        expected: &'static str,
    },
    /// Writing an output file failed.
    #[error("{path}: cannot write: {source}")]
    Write {
        /// The file being written.
        path: PathBuf,
        /// What went wrong.
        #[source]
        source: std::io::Error,
    },
}

impl AudioError {
    pub(crate) fn invalid(
        name: &'static str,
        value: impl ToString,
        expected: &'static str,
    ) -> Self {
        AudioError::InvalidParameter {
            name,
            value: value.to_string(),
            expected,
        }
    }
}
