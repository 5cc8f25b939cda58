//! WAV through `hound`: 16-bit integer and 32-bit float data (nearly every WAV) is read in
//! bulk straight from the data chunk, from any position ([`WavSource`], so that parts of a
//! long file can be decoded on separate threads); the other sample formats (8/24/32-bit
//! integer) go through hound's sample iterator.

use super::{
    CHUNK_FRAMES, DecodeReport, StreamInfo, check_duration, check_source_rate, open_checked,
    sample_error,
};
use crate::error::AudioError;
use crate::limits::sample_in_range;
use crate::resample::{MonoReader, MonoSource};
use std::fs::File;
use std::io::{BufReader, Read, Seek, SeekFrom};
use std::path::{Path, PathBuf};

/// Streams `path` (a RIFF/WAVE file) to mono chunks.
pub(super) fn decode_wav(
    path: &Path,
    on_start: impl FnOnce(StreamInfo),
    on_chunk: &mut impl FnMut(&[f32]),
) -> Result<DecodeReport, AudioError> {
    let reader = open_header(path)?;
    let spec = reader.spec();
    on_start(StreamInfo {
        sample_rate: spec.sample_rate,
        channels: usize::from(spec.channels),
    });
    match BulkFormat::of(spec) {
        Some(format) => {
            let source = WavSource::new(path, reader, format)?;
            let mut samples = source.reader_at(0)?;
            let mut chunk = vec![0.0f32; CHUNK_FRAMES];
            let mut done = 0u64;
            while done < source.frames {
                let frames = (source.frames - done).min(CHUNK_FRAMES as u64) as usize;
                samples.read(&mut chunk[..frames])?;
                on_chunk(&chunk[..frames]);
                done += frames as u64;
            }
            Ok(source.report())
        }
        None => {
            let frames = iterate_mono(path, reader, on_chunk)?;
            Ok(DecodeReport {
                path: path.to_owned(),
                source_sample_rate: spec.sample_rate,
                channels: usize::from(spec.channels),
                source_frames: frames,
                warnings: Vec::new(),
            })
        }
    }
}

/// Opens `path` and checks the header: a supported rate, at least one channel, at least one
/// frame and at most [`MAX_DURATION_SECONDS`](crate::MAX_DURATION_SECONDS) of them.
fn open_header(path: &Path) -> Result<hound::WavReader<BufReader<File>>, AudioError> {
    let file = open_checked(path)?;
    let reader = hound::WavReader::new(BufReader::with_capacity(1 << 16, file))
        .map_err(|error| wav_error(path, error, 0, 1))?;
    let spec = reader.spec();
    check_source_rate(path, spec.sample_rate)?;
    if spec.channels == 0 {
        return Err(AudioError::NoChannels {
            path: path.to_owned(),
        });
    }
    // hound takes a WAVE_FORMAT_EXTENSIBLE header's valid-bits field as the sample width
    // unchecked (a fuzzed file had 24 037 bits); it reads integers of up to 32 bits and floats
    // of 32.
    let readable = match spec.sample_format {
        hound::SampleFormat::Int => (1..=32).contains(&spec.bits_per_sample),
        hound::SampleFormat::Float => spec.bits_per_sample == 32,
    };
    if !readable {
        return Err(AudioError::UnsupportedCodec {
            path: path.to_owned(),
            detail: format!(
                "WAV with {}-bit {} samples",
                spec.bits_per_sample,
                match spec.sample_format {
                    hound::SampleFormat::Int => "integer",
                    hound::SampleFormat::Float => "float",
                }
            ),
            cause: None,
        });
    }
    if reader.duration() == 0 {
        return Err(AudioError::NoSamples {
            path: path.to_owned(),
        });
    }
    check_duration(path, u64::from(reader.duration()), spec.sample_rate)?;
    Ok(reader)
}

/// The sample formats read in bulk (hound's per-sample iterator costs more than the rest of
/// the pipeline).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(super) enum BulkFormat {
    Int16,
    Float32,
}

impl BulkFormat {
    fn of(spec: hound::WavSpec) -> Option<Self> {
        match (spec.sample_format, spec.bits_per_sample) {
            (hound::SampleFormat::Int, 16) => Some(BulkFormat::Int16),
            (hound::SampleFormat::Float, 32) => Some(BulkFormat::Float32),
            _ => None,
        }
    }

    fn width(self) -> usize {
        match self {
            BulkFormat::Int16 => 2,
            BulkFormat::Float32 => 4,
        }
    }
}

/// A 16-bit integer or 32-bit float WAV whose mono samples can be read from any frame.
#[derive(Debug, Clone)]
pub(crate) struct WavSource {
    path: PathBuf,
    /// Byte offset of the first sample in the file.
    data_start: u64,
    frames: u64,
    channels: usize,
    sample_rate: u32,
    format: BulkFormat,
}

impl WavSource {
    /// `None` when the WAV's sample format is not read in bulk.
    pub(crate) fn open(path: &Path) -> Result<Option<Self>, AudioError> {
        let reader = open_header(path)?;
        match BulkFormat::of(reader.spec()) {
            Some(format) => Self::new(path, reader, format).map(Some),
            None => Ok(None),
        }
    }

    fn new(
        path: &Path,
        reader: hound::WavReader<BufReader<File>>,
        format: BulkFormat,
    ) -> Result<Self, AudioError> {
        let spec = reader.spec();
        let frames = u64::from(reader.duration());
        let channels = usize::from(spec.channels);
        // hound stops reading the header at the start of the data chunk.
        let mut file = reader.into_inner();
        let data_start = file
            .stream_position()
            .map_err(|source| super::io_error(path, source))?;
        // The whole output is allocated before the samples are read: a header that declares
        // more data than the file holds is an error now, not after the allocation.
        let file_len = file
            .get_ref()
            .metadata()
            .map_err(|source| super::io_error(path, source))?
            .len();
        let frame_bytes = (channels * format.width()) as u64;
        let present = file_len.saturating_sub(data_start) / frame_bytes;
        if present < frames {
            return Err(AudioError::Truncated {
                path: path.to_owned(),
                seconds_decoded: present as f64 / f64::from(spec.sample_rate),
                detail: format!(
                    "the data chunk is shorter than its header says ({present} of {frames} \
                     sample frames)"
                ),
                cause: None,
            });
        }
        Ok(WavSource {
            path: path.to_owned(),
            data_start,
            frames,
            channels,
            sample_rate: spec.sample_rate,
            format,
        })
    }

    /// The file's own sample rate, in Hz.
    pub(crate) fn sample_rate(&self) -> u32 {
        self.sample_rate
    }

    /// What decoding the whole file reports (a WAV has no recoverable errors).
    pub(crate) fn report(&self) -> DecodeReport {
        DecodeReport {
            path: self.path.clone(),
            source_sample_rate: self.sample_rate,
            channels: self.channels,
            source_frames: self.frames,
            warnings: Vec::new(),
        }
    }

    fn frame_bytes(&self) -> usize {
        self.channels * self.format.width()
    }
}

impl MonoSource for WavSource {
    fn frames(&self) -> u64 {
        self.frames
    }

    fn reader_at(&self, frame: u64) -> Result<impl MonoReader + '_, AudioError> {
        let mut file = open_checked(&self.path)?;
        let offset = self.data_start + frame * self.frame_bytes() as u64;
        file.seek(SeekFrom::Start(offset))
            .map_err(|source| super::io_error(&self.path, source))?;
        Ok(WavMonoReader {
            source: self,
            data: BufReader::with_capacity(1 << 18, file),
            frame,
            bytes: Vec::new(),
        })
    }
}

/// Reads consecutive mono frames of a [`WavSource`].
struct WavMonoReader<'a> {
    source: &'a WavSource,
    data: BufReader<File>,
    /// The next frame to read.
    frame: u64,
    bytes: Vec<u8>,
}

impl MonoReader for WavMonoReader<'_> {
    fn read(&mut self, out: &mut [f32]) -> Result<(), AudioError> {
        let source = &self.source;
        self.bytes.resize(out.len() * source.frame_bytes(), 0);
        if let Err(error) = self.data.read_exact(&mut self.bytes) {
            return Err(wav_error(
                &source.path,
                hound::Error::IoError(error),
                self.frame,
                source.sample_rate,
            ));
        }
        mix_down(source.format, source.channels, &self.bytes, out).map_err(
            |(offset, channel, value)| {
                sample_error(&source.path, self.frame + offset as u64, channel, value)
            },
        )?;
        self.frame += out.len() as u64;
        Ok(())
    }
}

/// libsndfile's (and so librosa's) convention: full scale is 2^(bits - 1).
const INT16_SCALE: f32 = 1.0 / 32_768.0;

/// Averages the interleaved frames in `bytes` into `out`; a NaN, an infinity or a float beyond
/// ±[`MAX_SAMPLE_MAGNITUDE`](crate::MAX_SAMPLE_MAGNITUDE) is an error `(frame, channel, value)`.
pub(super) fn mix_down(
    format: BulkFormat,
    channels: usize,
    bytes: &[u8],
    out: &mut [f32],
) -> Result<(), (usize, usize, f32)> {
    let int16 = |b: &[u8]| f32::from(i16::from_le_bytes([b[0], b[1]]));
    match (format, channels) {
        // The usual cases get loops the compiler can vectorise. Scaling the sum by a power
        // of two gives the same value as averaging scaled samples.
        (BulkFormat::Int16, 1) => {
            for (mono, b) in out.iter_mut().zip(bytes.chunks_exact(2)) {
                *mono = int16(b) * INT16_SCALE;
            }
        }
        (BulkFormat::Int16, 2) => {
            for (mono, b) in out.iter_mut().zip(bytes.chunks_exact(4)) {
                *mono = (int16(&b[..2]) + int16(&b[2..])) * (0.5 * INT16_SCALE);
            }
        }
        (BulkFormat::Int16, _) => average(channels, 2, bytes, out, |b| int16(b) * INT16_SCALE),
        (BulkFormat::Float32, _) => {
            let float32 = |b: &[u8]| f32::from_le_bytes([b[0], b[1], b[2], b[3]]);
            for (offset, frame) in bytes.chunks_exact(channels * 4).enumerate() {
                for (channel, sample) in frame.chunks_exact(4).enumerate() {
                    let value = float32(sample);
                    if !sample_in_range(value) {
                        return Err((offset, channel, value));
                    }
                }
            }
            average(channels, 4, bytes, out, float32);
        }
    }
    Ok(())
}

fn average(
    channels: usize,
    width: usize,
    bytes: &[u8],
    out: &mut [f32],
    convert: impl Fn(&[u8]) -> f32,
) {
    let inverse_channels = 1.0 / channels as f32;
    for (mono, frame) in out.iter_mut().zip(bytes.chunks_exact(channels * width)) {
        let sum: f32 = frame.chunks_exact(width).map(&convert).sum();
        *mono = if channels == 1 {
            sum
        } else {
            sum * inverse_channels
        };
    }
}

/// Decodes any WAV sample format through hound's sample iterator.
fn iterate_mono(
    path: &Path,
    mut reader: hound::WavReader<BufReader<File>>,
    on_chunk: &mut impl FnMut(&[f32]),
) -> Result<u64, AudioError> {
    let spec = reader.spec();
    let channels = usize::from(spec.channels);
    let mut mixer = MonoMixer::new(channels);
    let frames = match spec.sample_format {
        hound::SampleFormat::Float => {
            let mut index = 0u64;
            let mut samples = reader.samples::<f32>();
            mixer.run(on_chunk, |frame| {
                for (channel, slot) in frame.iter_mut().enumerate() {
                    match samples.next() {
                        None => return Ok(false),
                        Some(Err(error)) => {
                            return Err(wav_error(path, error, index, spec.sample_rate));
                        }
                        Some(Ok(value)) if !sample_in_range(value) => {
                            return Err(sample_error(path, index, channel, value));
                        }
                        Some(Ok(value)) => *slot = value,
                    }
                }
                index += 1;
                Ok(true)
            })?
        }
        hound::SampleFormat::Int => {
            // libsndfile's (and so librosa's) convention: full scale is 2^(bits-1).
            let scale = 1.0 / (1u64 << (spec.bits_per_sample - 1)) as f32;
            let mut index = 0u64;
            let mut samples = reader.samples::<i32>();
            mixer.run(on_chunk, |frame| {
                for slot in frame.iter_mut() {
                    match samples.next() {
                        None => return Ok(false),
                        Some(Err(error)) => {
                            return Err(wav_error(path, error, index, spec.sample_rate));
                        }
                        Some(Ok(value)) => *slot = value as f32 * scale,
                    }
                }
                index += 1;
                Ok(true)
            })?
        }
    };
    Ok(frames)
}

fn wav_error(path: &Path, error: hound::Error, frames_read: u64, sample_rate: u32) -> AudioError {
    let path = path.to_owned();
    match error {
        hound::Error::IoError(source) if source.kind() == std::io::ErrorKind::UnexpectedEof => {
            AudioError::Truncated {
                path,
                seconds_decoded: frames_read as f64 / f64::from(sample_rate.max(1)),
                detail: "the data chunk is shorter than its header says".into(),
                cause: Some(source.into()),
            }
        }
        hound::Error::IoError(source) => AudioError::Io { path, source },
        hound::Error::FormatError(detail) => AudioError::NotAudio {
            path,
            detail: format!("malformed WAV: {detail}"),
            cause: None,
        },
        other => AudioError::UnsupportedCodec {
            path,
            detail: format!("WAV: {other}"),
            cause: Some(other.into()),
        },
    }
}

/// Averages interleaved frames into mono chunks of [`CHUNK_FRAMES`].
struct MonoMixer {
    frame: Vec<f32>,
    chunk: Vec<f32>,
    frames: u64,
}

impl MonoMixer {
    fn new(channels: usize) -> Self {
        MonoMixer {
            frame: vec![0.0; channels],
            chunk: Vec::with_capacity(CHUNK_FRAMES),
            frames: 0,
        }
    }

    /// Pulls frames from `next_frame` (which fills one frame, or returns `false` at the end)
    /// until the end; returns the frame count.
    fn run(
        &mut self,
        on_chunk: &mut impl FnMut(&[f32]),
        mut next_frame: impl FnMut(&mut [f32]) -> Result<bool, AudioError>,
    ) -> Result<u64, AudioError> {
        let inverse_channels = 1.0 / self.frame.len() as f32;
        while next_frame(&mut self.frame)? {
            let sum: f32 = self.frame.iter().sum();
            self.chunk.push(if self.frame.len() == 1 {
                sum
            } else {
                sum * inverse_channels
            });
            self.frames += 1;
            if self.chunk.len() == CHUNK_FRAMES {
                on_chunk(&self.chunk);
                self.chunk.clear();
            }
        }
        if !self.chunk.is_empty() {
            on_chunk(&self.chunk);
            self.chunk.clear();
        }
        Ok(self.frames)
    }
}
