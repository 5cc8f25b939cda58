//! The whole path from a file to a mono signal at the wanted rate. A 16-bit or float WAV can
//! be read from any position, so it is decoded and resampled in parts on separate threads.
//! Everything else is a stream: decoding runs on its own thread and hands mono chunks to the
//! resampler, so decoding (the slow part for MP3) overlaps with resampling and memory stays
//! at a few chunks plus the output.

use crate::decode::{
    DecodeOptions, DecodeReport, StreamInfo, decode_mono_head, open_random_access,
};
use crate::error::AudioError;
use crate::features::{
    FeatureConfig, Features, FrameExtractor, check_feature_count, check_finite, features_of_file,
};
use crate::limits::check_sample_rate;
use crate::resample::{MonoSource, StreamResampler, output_len, resample_source};
use std::path::Path;
use std::sync::mpsc;

/// A mono signal and its sample rate.
#[derive(Debug, Clone, PartialEq)]
pub struct Audio {
    /// Samples, nominally in [-1, 1].
    pub samples: Vec<f32>,
    /// Sample rate, in Hz.
    pub sample_rate: u32,
}

impl Audio {
    /// Duration in seconds.
    pub fn duration_seconds(&self) -> f64 {
        self.samples.len() as f64 / f64::from(self.sample_rate)
    }
}

/// Chunks in flight between the decoding thread and the resampler: bounds memory.
const CHANNEL_CHUNKS: usize = 16;

/// Mono frames per chunk sent to the resampler: many decoded packets (an MP3 packet is 1152
/// frames), so that the resampling thread wakes up rarely.
const BATCH_FRAMES: usize = 16_384;

enum Message {
    Start(StreamInfo),
    Chunk(Vec<f32>),
}

/// Decodes `path`, mixes it to mono and resamples it to `sample_rate` Hz (the file's own
/// rate when `None`), like `librosa.load(path, sr=sample_rate)`.
///
/// The source rate must be within [`MIN_SAMPLE_RATE`](crate::MIN_SAMPLE_RATE)..=
/// [`MAX_SAMPLE_RATE`](crate::MAX_SAMPLE_RATE), the duration at most
/// [`MAX_DURATION_SECONDS`](crate::MAX_DURATION_SECONDS) (checked on the header before the
/// output is allocated), the samples finite and within
/// ±[`MAX_SAMPLE_MAGNITUDE`](crate::MAX_SAMPLE_MAGNITUDE).
///
/// # Errors
/// See [`AudioError`]; [`AudioError::InvalidParameter`] (`sample_rate`) for a target rate
/// outside the bounds above.
pub fn load_mono(
    path: &Path,
    sample_rate: Option<u32>,
    options: &DecodeOptions,
) -> Result<(Audio, DecodeReport), AudioError> {
    if let Some(rate) = sample_rate {
        check_sample_rate("sample_rate", rate)?;
    }
    if let Some(source) = open_random_access(path)? {
        let rate = sample_rate.unwrap_or(source.sample_rate());
        let audio = Audio {
            samples: resample_source(&source, source.sample_rate(), rate)?.into_vec(),
            sample_rate: rate,
        };
        return Ok((audio, source.report()));
    }
    stream_mono(path, sample_rate, options, None, |_| {})
}

/// [`load_mono`] of the song's first `seconds` at least: a compressed file is decoded only
/// that far (plus the packet that crosses it), so that a pair whose dance covers a minute of
/// a four-minute song costs a minute's decoding. The samples before `seconds` equal those of
/// [`load_mono`] except the resampler's last few (its filter reaches ahead), so ask for a
/// little more than is used (a tenth of a second is ample). A WAV, or a song shorter than
/// `seconds`, is loaded whole; [`DecodeReport::source_frames`] counts what was decoded.
///
/// # Errors
/// See [`load_mono`]; the part of a file after `seconds` is not checked.
pub fn load_mono_head(
    path: &Path,
    sample_rate: Option<u32>,
    options: &DecodeOptions,
    seconds: f64,
) -> Result<(Audio, DecodeReport), AudioError> {
    if let Some(rate) = sample_rate {
        check_sample_rate("sample_rate", rate)?;
    }
    if open_random_access(path)?.is_some() {
        return load_mono(path, sample_rate, options);
    }
    stream_mono(path, sample_rate, options, Some(seconds), |_| {})
}

/// [`load_mono`] (of the head only when `until_seconds` is given, see [`load_mono_head`]),
/// calling `on_progress` with the output signal so far after each chunk.
fn stream_mono(
    path: &Path,
    sample_rate: Option<u32>,
    options: &DecodeOptions,
    until_seconds: Option<f64>,
    mut on_progress: impl FnMut(&[f32]),
) -> Result<(Audio, DecodeReport), AudioError> {
    let mut samples = Vec::new();
    let (report, rate) = stream_resampled(path, sample_rate, options, until_seconds, |chunk| {
        samples.extend_from_slice(chunk);
        on_progress(&samples);
    })?;
    let audio = Audio {
        samples,
        sample_rate: rate,
    };
    Ok((audio, report))
}

/// Decodes `path` to mono at `sample_rate` Hz (the file's own rate when `None`) and hands the
/// samples to `on_samples` as they are resampled, keeping none of them: the memory of a stream
/// of any length stays at a few chunks. Returns the decoder's report and the output rate.
///
/// # Errors
/// See [`load_mono`].
pub(crate) fn stream_resampled(
    path: &Path,
    sample_rate: Option<u32>,
    options: &DecodeOptions,
    until_seconds: Option<f64>,
    mut on_samples: impl FnMut(&[f32]),
) -> Result<(DecodeReport, u32), AudioError> {
    if let Some(rate) = sample_rate {
        check_sample_rate("sample_rate", rate)?;
    }
    let (sender, receiver) = mpsc::sync_channel::<Message>(CHANNEL_CHUNKS);
    std::thread::scope(|scope| {
        let decoder = scope.spawn(move || decode_batches(path, options, until_seconds, &sender));
        let mut resampler: Option<StreamResampler> = None;
        let mut resample_error = None;
        for message in receiver.iter() {
            match message {
                Message::Start(info) => match StreamResampler::new(
                    info.sample_rate,
                    sample_rate.unwrap_or(info.sample_rate),
                ) {
                    Ok(created) => resampler = Some(created),
                    Err(error) => {
                        resample_error = Some(error);
                        break;
                    }
                },
                Message::Chunk(chunk) => {
                    if let Some(resampler) = resampler.as_mut() {
                        resampler.push(&chunk);
                        on_samples(&resampler.take_output());
                    }
                }
            }
        }
        drop(receiver);
        let report = match decoder.join() {
            Ok(result) => result?,
            Err(panic) => std::panic::resume_unwind(panic),
        };
        if let Some(error) = resample_error {
            return Err(error);
        }
        let resampler = resampler.ok_or_else(|| AudioError::NoSamples {
            path: path.to_owned(),
        })?;
        on_samples(&resampler.finish());
        let rate = sample_rate.unwrap_or(report.source_sample_rate);
        Ok((report, rate))
    })
}

/// Decodes `path` on the calling thread, sending its start and its mono samples in batches
/// of [`BATCH_FRAMES`] (a send only fails once the receiver gave up, i.e. already failed).
fn decode_batches(
    path: &Path,
    options: &DecodeOptions,
    until_seconds: Option<f64>,
    sender: &mpsc::SyncSender<Message>,
) -> Result<DecodeReport, AudioError> {
    let mut batch = Vec::with_capacity(BATCH_FRAMES);
    let result = decode_mono_head(
        path,
        options,
        until_seconds,
        |info| {
            let _ = sender.send(Message::Start(info));
        },
        |chunk| {
            batch.extend_from_slice(chunk);
            if batch.len() >= BATCH_FRAMES {
                let full = std::mem::replace(&mut batch, Vec::with_capacity(BATCH_FRAMES));
                let _ = sender.send(Message::Chunk(full));
            }
        },
    );
    if !batch.is_empty() {
        let _ = sender.send(Message::Chunk(batch));
    }
    result
}

/// The whole `stft755` pipeline for one file: decode, mono, resample to
/// `config.sample_rate`, features. A 16-bit or float WAV is decoded and resampled in parts
/// on separate threads, then its features are computed in parts. Any other file is decoded
/// on its own thread while resampling and the features of every slice whose samples have
/// arrived run on the calling thread.
///
/// The bounds of [`load_mono`] apply; the matrix holds at most
/// [`MAX_FEATURE_VALUES`](crate::MAX_FEATURE_VALUES) values (checked before it is allocated)
/// and every value is finite.
///
/// # Errors
/// See [`AudioError`].
pub fn features_from_file(
    path: &Path,
    config: &FeatureConfig,
    options: &DecodeOptions,
) -> Result<(Features, DecodeReport), AudioError> {
    config.validate()?;
    if let Some(source) = open_random_access(path)? {
        let expected = output_len(source.frames(), source.sample_rate(), config.sample_rate);
        check_feature_count(config.frame_count(expected), config.dim())?;
        let signal = resample_source(&source, source.sample_rate(), config.sample_rate)?;
        return Ok((
            features_of_file(signal.samples(), config, path)?,
            source.report(),
        ));
    }
    let mut extractor = FrameExtractor::new(config);
    let dim = config.dim();
    let mut data: Vec<f32> = Vec::new();
    let mut next_frame = 0usize;
    // Rows stop being computed once the matrix would outgrow its bound; the error comes after
    // the stream ends (the decoder's duration bound stops it).
    let mut too_many = false;
    let (audio, report) = stream_mono(path, Some(config.sample_rate), options, None, |signal| {
        while !too_many && config.slice_start(next_frame) + config.slice_len() <= signal.len() {
            if check_feature_count(next_frame + 1, dim).is_err() {
                too_many = true;
                break;
            }
            data.resize((next_frame + 1) * dim, 0.0);
            extractor.row(
                signal,
                config.slice_start(next_frame),
                &mut data[next_frame * dim..],
            );
            next_frame += 1;
        }
    })?;
    // The last slices reach past the end of the signal: zero-padded.
    let frames = config.frame_count(audio.samples.len());
    check_feature_count(frames, dim)?;
    data.resize(frames * dim, 0.0);
    for frame in next_frame..frames {
        extractor.row(
            &audio.samples,
            config.slice_start(frame),
            &mut data[frame * dim..],
        );
    }
    data.truncate(frames * dim);
    check_finite(&data, dim, Some(path))?;
    Ok((Features { frames, dim, data }, report))
}
