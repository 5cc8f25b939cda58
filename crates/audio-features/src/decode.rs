//! Streaming decoding of a song to mono `f32` chunks: WAV through `hound`, MP3, FLAC and
//! OGG/Vorbis through `symphonia`. Channels are averaged as they are decoded, so a long stereo
//! file never exists in memory as stereo samples.

use crate::error::AudioError;
use std::fs::File;
use std::io::{BufReader, Read};
use std::path::{Path, PathBuf};
use symphonia::core::audio::{Audio, GenericAudioBufferRef};
use symphonia::core::codecs::audio::AudioDecoderOptions;
use symphonia::core::errors::Error as SymphoniaError;
use symphonia::core::formats::probe::Hint;
use symphonia::core::formats::{FormatOptions, TrackType};
use symphonia::core::io::MediaSourceStream;
use symphonia::core::meta::MetadataOptions;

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
/// # Errors
/// Every variant of [`AudioError`] that concerns reading a file; see its documentation.
pub fn decode_mono_chunks(
    path: &Path,
    options: &DecodeOptions,
    on_start: impl FnOnce(StreamInfo),
    mut on_chunk: impl FnMut(&[f32]),
) -> Result<DecodeReport, AudioError> {
    let mut file = open_checked(path)?;
    let mut magic = [0u8; 12];
    let magic_len = read_up_to(&mut file, &mut magic).map_err(|source| io_error(path, source))?;
    drop(file);
    if magic_len == 0 {
        return Err(AudioError::EmptyFile {
            path: path.to_owned(),
        });
    }
    if magic_len == 12 && &magic[0..4] == b"RIFF" && &magic[8..12] == b"WAVE" {
        decode_wav(path, on_start, &mut on_chunk)
    } else {
        decode_compressed(path, options, on_start, &mut on_chunk)
    }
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

fn decode_wav(
    path: &Path,
    on_start: impl FnOnce(StreamInfo),
    on_chunk: &mut impl FnMut(&[f32]),
) -> Result<DecodeReport, AudioError> {
    let file = open_checked(path)?;
    let reader = hound::WavReader::new(BufReader::with_capacity(1 << 16, file))
        .map_err(|error| wav_error(path, error, 0, 1))?;
    let spec = reader.spec();
    if spec.sample_rate == 0 {
        return Err(AudioError::InvalidSampleRate {
            path: path.to_owned(),
            rate: 0,
        });
    }
    let channels = usize::from(spec.channels);
    if channels == 0 {
        return Err(AudioError::NoChannels {
            path: path.to_owned(),
        });
    }
    if reader.duration() == 0 {
        return Err(AudioError::NoSamples {
            path: path.to_owned(),
        });
    }
    on_start(StreamInfo {
        sample_rate: spec.sample_rate,
        channels,
    });
    let frames = match (spec.sample_format, spec.bits_per_sample) {
        // The common formats: convert the data chunk in bulk (hound's per-sample iterator
        // costs more than the rest of the pipeline).
        (hound::SampleFormat::Int, 16) => {
            let total = u64::from(reader.len());
            let scale = 1.0 / 32_768.0;
            bulk_mono(
                path,
                reader.into_inner(),
                total,
                channels,
                spec.sample_rate,
                2,
                on_chunk,
                |b| f32::from(i16::from_le_bytes([b[0], b[1]])) * scale,
            )?
        }
        (hound::SampleFormat::Float, 32) => {
            let total = u64::from(reader.len());
            bulk_mono(
                path,
                reader.into_inner(),
                total,
                channels,
                spec.sample_rate,
                4,
                on_chunk,
                |b| f32::from_le_bytes([b[0], b[1], b[2], b[3]]),
            )?
        }
        _ => iterate_mono(path, reader, on_chunk)?,
    };
    Ok(DecodeReport {
        path: path.to_owned(),
        source_sample_rate: spec.sample_rate,
        channels,
        source_frames: frames,
        warnings: Vec::new(),
    })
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
                        Some(Ok(value)) if !value.is_finite() => {
                            return Err(AudioError::NonFiniteSample {
                                path: path.to_owned(),
                                index,
                                channel,
                                value,
                            });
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

/// Reads `total` interleaved samples of `width` bytes each from the data chunk in large
/// blocks, converting each with `convert` and averaging channels.
#[allow(clippy::too_many_arguments)]
fn bulk_mono(
    path: &Path,
    mut data: BufReader<File>,
    total: u64,
    channels: usize,
    sample_rate: u32,
    width: usize,
    on_chunk: &mut impl FnMut(&[f32]),
    convert: impl Fn(&[u8]) -> f32,
) -> Result<u64, AudioError> {
    let total_frames = total / channels as u64;
    let mut bytes = vec![0u8; CHUNK_FRAMES * channels * width];
    let mut mono = Vec::with_capacity(CHUNK_FRAMES);
    let inverse_channels = 1.0 / channels as f32;
    let mut done = 0u64;
    while done < total_frames {
        let frames = (total_frames - done).min(CHUNK_FRAMES as u64) as usize;
        let block = &mut bytes[..frames * channels * width];
        if let Err(source) = data.read_exact(block) {
            return Err(wav_error(
                path,
                hound::Error::IoError(source),
                done,
                sample_rate,
            ));
        }
        mono.clear();
        for (offset, frame) in block.chunks_exact(channels * width).enumerate() {
            let mut sum = 0.0f32;
            for (channel, sample) in frame.chunks_exact(width).enumerate() {
                let value = convert(sample);
                if !value.is_finite() {
                    return Err(AudioError::NonFiniteSample {
                        path: path.to_owned(),
                        index: done + offset as u64,
                        channel,
                        value,
                    });
                }
                sum += value;
            }
            mono.push(if channels == 1 {
                sum
            } else {
                sum * inverse_channels
            });
        }
        on_chunk(&mono);
        done += frames as u64;
    }
    Ok(total_frames)
}

fn wav_error(path: &Path, error: hound::Error, frames_read: u64, sample_rate: u32) -> AudioError {
    let path = path.to_owned();
    match error {
        hound::Error::IoError(source) if source.kind() == std::io::ErrorKind::UnexpectedEof => {
            AudioError::Truncated {
                path,
                seconds_decoded: frames_read as f64 / f64::from(sample_rate.max(1)),
                detail: "the data chunk is shorter than its header says".into(),
            }
        }
        hound::Error::IoError(source) => AudioError::Io { path, source },
        hound::Error::FormatError(detail) => AudioError::NotAudio {
            path,
            detail: format!("malformed WAV: {detail}"),
        },
        other => AudioError::UnsupportedCodec {
            path,
            detail: format!("WAV: {other}"),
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

/// Consecutive failing packets after which a lenient decode gives up: a file of garbage after
/// a valid header would otherwise produce one warning per byte.
const MAX_CONSECUTIVE_BAD_PACKETS: usize = 64;

fn decode_compressed(
    path: &Path,
    options: &DecodeOptions,
    on_start: impl FnOnce(StreamInfo),
    on_chunk: &mut impl FnMut(&[f32]),
) -> Result<DecodeReport, AudioError> {
    let file = open_checked(path)?;
    let stream = MediaSourceStream::new(Box::new(file), Default::default());
    let mut hint = Hint::new();
    if let Some(extension) = path.extension().and_then(|e| e.to_str()) {
        hint.with_extension(extension);
    }
    let mut format = symphonia::default::get_probe()
        .probe(
            &hint,
            stream,
            FormatOptions::default(),
            MetadataOptions::default(),
        )
        .map_err(|error| AudioError::NotAudio {
            path: path.to_owned(),
            detail: error.to_string(),
        })?;
    let track = format
        .default_track(TrackType::Audio)
        .ok_or_else(|| AudioError::NotAudio {
            path: path.to_owned(),
            detail: "the container has no audio track".into(),
        })?;
    let track_id = track.id;
    // The frame count the container declares (an MP3's Xing/LAME header, FLAC's STREAMINFO):
    // decoding far fewer frames means the file was cut short.
    let declared_frames = track.num_frames;
    let params = track
        .codec_params
        .as_ref()
        .and_then(|params| params.audio())
        .ok_or_else(|| AudioError::UnsupportedCodec {
            path: path.to_owned(),
            detail: "the track is not an audio codec".into(),
        })?
        .clone();
    let sample_rate = params.sample_rate.unwrap_or(0);
    if sample_rate == 0 {
        return Err(AudioError::InvalidSampleRate {
            path: path.to_owned(),
            rate: sample_rate,
        });
    }
    let mut decoder = symphonia::default::get_codecs()
        .make_audio_decoder(&params, &AudioDecoderOptions::default())
        .map_err(|error| AudioError::UnsupportedCodec {
            path: path.to_owned(),
            detail: format!("{:?}: {error}", params.codec),
        })?;

    let mut on_start = Some(on_start);
    let mut channels = params.channels.as_ref().map_or(0, |c| c.count());
    let mut report = DecodeReport {
        path: path.to_owned(),
        source_sample_rate: sample_rate,
        channels,
        source_frames: 0,
        warnings: Vec::new(),
    };
    let mut mono: Vec<f32> = Vec::new();
    let mut planes: Vec<Vec<f32>> = Vec::new();
    let mut consecutive_bad = 0usize;
    let mut last_packet_frames = 0usize;
    let seconds = |frames: u64| frames as f64 / f64::from(sample_rate);
    loop {
        let packet = match format.next_packet() {
            Ok(Some(packet)) => packet,
            Ok(None) => break,
            Err(SymphoniaError::IoError(error))
                if error.kind() == std::io::ErrorKind::UnexpectedEof =>
            {
                return Err(AudioError::Truncated {
                    path: path.to_owned(),
                    seconds_decoded: seconds(report.source_frames),
                    detail: error.to_string(),
                });
            }
            Err(SymphoniaError::ResetRequired) => break,
            Err(error) => {
                return Err(AudioError::CorruptPacket {
                    path: path.to_owned(),
                    seconds: seconds(report.source_frames),
                    detail: error.to_string(),
                });
            }
        };
        if packet.track_id != track_id {
            continue;
        }
        let decoded = match decoder.decode(&packet) {
            Ok(decoded) => decoded,
            Err(error @ (SymphoniaError::DecodeError(_) | SymphoniaError::IoError(_))) => {
                let at = seconds(report.source_frames);
                if options.strict || consecutive_bad >= MAX_CONSECUTIVE_BAD_PACKETS {
                    return Err(AudioError::CorruptPacket {
                        path: path.to_owned(),
                        seconds: at,
                        detail: error.to_string(),
                    });
                }
                consecutive_bad += 1;
                report.warnings.push(DecodeWarning {
                    seconds: at,
                    message: format!(
                        "replaced a corrupt packet by {last_packet_frames} frames of silence: {error}"
                    ),
                });
                // Silence of one packet's length keeps the rest of the song in time (with
                // the motion it is paired with), as players do.
                mono.clear();
                mono.resize(last_packet_frames, 0.0);
                if !mono.is_empty() {
                    report.source_frames += mono.len() as u64;
                    on_chunk(&mono);
                }
                continue;
            }
            Err(SymphoniaError::Unsupported(what)) => {
                return Err(AudioError::UnsupportedCodec {
                    path: path.to_owned(),
                    detail: what.to_string(),
                });
            }
            Err(error) => {
                return Err(AudioError::CorruptPacket {
                    path: path.to_owned(),
                    seconds: seconds(report.source_frames),
                    detail: error.to_string(),
                });
            }
        };
        consecutive_bad = 0;
        if decoded.frames() == 0 {
            continue;
        }
        last_packet_frames = decoded.frames();
        mix_to_mono(&decoded, &mut planes, &mut mono);
        if let Some(start) = on_start.take() {
            channels = decoded.num_planes();
            report.channels = channels;
            start(StreamInfo {
                sample_rate,
                channels,
            });
        }
        report.source_frames += mono.len() as u64;
        on_chunk(&mono);
    }
    if report.source_frames == 0 {
        return Err(AudioError::NoSamples {
            path: path.to_owned(),
        });
    }
    if let Some(declared) = declared_frames {
        // Up to a few packets of decoder delay, plus the packets skipped as corrupt.
        let per_packet = params.max_frames_per_packet.unwrap_or(1152).max(1152);
        let tolerance = per_packet * (4 + report.warnings.len() as u64);
        if report.source_frames + tolerance < declared {
            return Err(AudioError::Truncated {
                path: path.to_owned(),
                seconds_decoded: seconds(report.source_frames),
                detail: format!(
                    "the header declares {declared} sample frames, the stream holds {}",
                    report.source_frames
                ),
            });
        }
    }
    if channels == 0 {
        return Err(AudioError::NoChannels {
            path: path.to_owned(),
        });
    }
    Ok(report)
}

/// Averages the planes of a decoded buffer into `mono` (replacing its contents).
fn mix_to_mono(
    decoded: &GenericAudioBufferRef<'_>,
    planes: &mut Vec<Vec<f32>>,
    mono: &mut Vec<f32>,
) {
    mono.clear();
    if let GenericAudioBufferRef::F32(buffer) = decoded {
        // The MP3 and Vorbis decoders' native format: read the planes in place.
        average_planes(buffer.iter_planes(), buffer.frames(), mono);
    } else {
        decoded.copy_to_vecs_planar::<f32>(planes);
        average_planes(planes.iter().map(Vec::as_slice), decoded.frames(), mono);
    }
}

fn average_planes<'a>(planes: impl Iterator<Item = &'a [f32]>, frames: usize, mono: &mut Vec<f32>) {
    mono.resize(frames, 0.0);
    let mut count = 0usize;
    for plane in planes {
        for (sum, &sample) in mono.iter_mut().zip(plane) {
            *sum += sample;
        }
        count += 1;
    }
    if count > 1 {
        let inverse = 1.0 / count as f32;
        mono.iter_mut().for_each(|sample| *sample *= inverse);
    }
}
