//! The thesis's `stft755` features (design §3): one short STFT per motion frame.
//!
//! Motion frame `i` (at `fps` frames per second) takes the slice of `floor(sr / fps)` samples
//! starting at sample `floor(i * sr / fps)` — computed per frame, so the slices never drift
//! against the motion — zero-padded past the end of the signal. Each slice gets a centred
//! STFT (`n_fft`, `hop_length`, periodic Hann, `n_fft / 2` zeros on both sides), whose
//! magnitudes are flattened bin-major, exactly like
//! `np.abs(librosa.stft(slice, n_fft=300, hop_length=150)).reshape(-1)`.

use crate::error::AudioError;
use crate::limits::{
    MAX_FEATURE_DIM, MAX_FEATURE_VALUES, MAX_HOP_LENGTH, MAX_N_FFT, MIN_N_FFT, check_sample_rate,
};
use crate::spectrum::StftPlan;
use std::path::Path;

/// Parameters of the `stft755` features. [`Default`] is the thesis's configuration.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct FeatureConfig {
    /// Sample rate the audio is resampled to, in Hz (thesis: 16 000).
    pub sample_rate: u32,
    /// Motion frames per second (thesis: 26).
    pub fps: u32,
    /// FFT size of the per-slice STFT, in samples (thesis: 300).
    pub n_fft: usize,
    /// Hop between STFT frames inside a slice, in samples (thesis: 150).
    pub hop_length: usize,
}

impl Default for FeatureConfig {
    fn default() -> Self {
        FeatureConfig {
            sample_rate: 16_000,
            fps: 26,
            n_fft: 300,
            hop_length: 150,
        }
    }
}

impl FeatureConfig {
    /// Checks that every parameter is usable: `sample_rate` within
    /// [`MIN_SAMPLE_RATE`](crate::MIN_SAMPLE_RATE)..=[`MAX_SAMPLE_RATE`](crate::MAX_SAMPLE_RATE),
    /// `fps` between 1 and `sample_rate`, `n_fft` within
    /// [`MIN_N_FFT`](crate::MIN_N_FFT)..=[`MAX_N_FFT`](crate::MAX_N_FFT) (any size, not only
    /// powers of two), `hop_length` within 1..=[`MAX_HOP_LENGTH`](crate::MAX_HOP_LENGTH), and
    /// at most [`MAX_FEATURE_DIM`](crate::MAX_FEATURE_DIM) values per motion frame.
    ///
    /// # Errors
    /// [`AudioError::InvalidParameter`] naming the first bad parameter.
    pub fn validate(&self) -> Result<(), AudioError> {
        check_sample_rate("sample_rate", self.sample_rate)?;
        if self.fps == 0 || self.fps > self.sample_rate {
            return Err(AudioError::invalid(
                "fps",
                self.fps,
                "between 1 and sample_rate",
            ));
        }
        if !(MIN_N_FFT..=MAX_N_FFT).contains(&self.n_fft) {
            return Err(AudioError::invalid(
                "n_fft",
                self.n_fft,
                "an FFT size between 16 and 65536 samples",
            ));
        }
        if !(1..=MAX_HOP_LENGTH).contains(&self.hop_length) {
            return Err(AudioError::invalid(
                "hop_length",
                self.hop_length,
                "a hop between 1 and 65536 samples",
            ));
        }
        if self.dim() > MAX_FEATURE_DIM {
            return Err(AudioError::invalid(
                "hop_length",
                format!(
                    "{} ({} bins x {} STFT frames per motion frame)",
                    self.hop_length,
                    self.bins(),
                    self.stft_frames()
                ),
                "at most 1048576 values per motion frame: a larger hop_length, a smaller \
                 n_fft or a higher fps",
            ));
        }
        Ok(())
    }

    /// Samples per slice: `floor(sample_rate / fps)` (615 for the thesis).
    pub fn slice_len(&self) -> usize {
        (self.sample_rate / self.fps) as usize
    }

    /// Frequency bins per STFT frame: `n_fft / 2 + 1` (151).
    pub fn bins(&self) -> usize {
        self.n_fft / 2 + 1
    }

    /// STFT frames per slice with centring: `1 + slice_len / hop_length` (5).
    pub fn stft_frames(&self) -> usize {
        1 + self.slice_len() / self.hop_length
    }

    /// Values per motion frame: `bins() * stft_frames()` (755).
    pub fn dim(&self) -> usize {
        self.bins() * self.stft_frames()
    }

    /// Motion frames for a signal of `samples` samples: `ceil(samples * fps / sample_rate)`.
    pub fn frame_count(&self, samples: usize) -> usize {
        (samples as u64 * u64::from(self.fps)).div_ceil(u64::from(self.sample_rate)) as usize
    }

    /// First sample of motion frame `frame`: `floor(frame * sample_rate / fps)`, in exact
    /// integer arithmetic.
    pub fn slice_start(&self, frame: usize) -> usize {
        (frame as u64 * u64::from(self.sample_rate) / u64::from(self.fps)) as usize
    }
}

/// A `(frames, dim)` matrix of features, row-major `f32`.
#[derive(Debug, Clone, PartialEq)]
pub struct Features {
    /// Number of motion frames (rows).
    pub frames: usize,
    /// Values per frame (columns), [`FeatureConfig::dim`].
    pub dim: usize,
    /// `frames * dim` values, row `i` at `data[i * dim..(i + 1) * dim]`.
    pub data: Vec<f32>,
}

impl Features {
    /// The features of motion frame `frame`.
    ///
    /// # Panics
    /// If `frame >= self.frames`, like slice indexing.
    pub fn row(&self, frame: usize) -> &[f32] {
        &self.data[frame * self.dim..(frame + 1) * self.dim]
    }
}

/// `stft755` features of a whole mono signal sampled at `config.sample_rate`:
/// [`FeatureConfig::frame_count`] frames.
///
/// # Errors
/// [`AudioError::InvalidParameter`] if the configuration is invalid, if the matrix would hold
/// more than [`MAX_FEATURE_VALUES`](crate::MAX_FEATURE_VALUES) values (`frames`), or if a
/// feature would be NaN or infinite (`samples`: NaNs, infinities or samples so large that
/// the STFT overflows `f32`; samples within ±[`MAX_SAMPLE_MAGNITUDE`](crate::MAX_SAMPLE_MAGNITUDE)
/// never do).
///
/// # Example
/// ```
/// use audio_features::{stft_features, FeatureConfig};
/// let config = FeatureConfig::default();
/// let one_second = vec![0.0f32; 16_000];
/// let features = stft_features(&one_second, &config)?;
/// assert_eq!((features.frames, features.dim), (26, 755));
/// # Ok::<(), audio_features::AudioError>(())
/// ```
pub fn stft_features(samples: &[f32], config: &FeatureConfig) -> Result<Features, AudioError> {
    config.validate()?;
    let frames = config.frame_count(samples.len());
    compute(
        samples,
        config,
        frames,
        |frame| config.slice_start(frame),
        None,
    )
}

/// [`stft_features`] of the decoded `path`: a non-finite feature is an
/// [`AudioError::NonFiniteFeature`] naming the file.
pub(crate) fn features_of_file(
    samples: &[f32],
    config: &FeatureConfig,
    path: &Path,
) -> Result<Features, AudioError> {
    config.validate()?;
    let frames = config.frame_count(samples.len());
    compute(
        samples,
        config,
        frames,
        |frame| config.slice_start(frame),
        Some(path),
    )
}

/// A `frames x dim` matrix is within [`MAX_FEATURE_VALUES`].
pub(crate) fn check_feature_count(frames: usize, dim: usize) -> Result<(), AudioError> {
    match frames.checked_mul(dim) {
        Some(values) if values <= MAX_FEATURE_VALUES => Ok(()),
        _ => Err(AudioError::invalid(
            "frames",
            format!("{frames} motion frames x {dim} values"),
            "at most 536870912 feature values in all (2 GiB of float32): a shorter song, \
             a lower fps or fewer values per frame",
        )),
    }
}

/// Every value of the rows `data` (`dim` values each) is finite; otherwise the error for
/// the first one that is not, naming `path` (the signal's file) when there is one.
pub(crate) fn check_finite(
    data: &[f32],
    dim: usize,
    path: Option<&Path>,
) -> Result<(), AudioError> {
    match data.iter().position(|value| !value.is_finite()) {
        None => Ok(()),
        Some(position) => Err(non_finite_feature(
            position / dim,
            position % dim,
            data[position],
            path,
        )),
    }
}

fn non_finite_feature(frame: usize, index: usize, value: f32, path: Option<&Path>) -> AudioError {
    match path {
        Some(path) => AudioError::NonFiniteFeature {
            path: path.to_owned(),
            frame,
            index,
            value,
        },
        None => AudioError::invalid(
            "samples",
            format!("a signal whose feature {index} of motion frame {frame} is {value}"),
            "finite samples small enough for float32 STFTs (within ±1000 always are)",
        ),
    }
}

/// Features of `frames` motion frames of a window starting `offset_seconds` into `samples`
/// (mono, at `config.sample_rate`): frame `i` is the slice starting at sample
/// `floor((offset_seconds + i / fps) * sample_rate)`. This is what a data-set loader needs to
/// cut a training window at an arbitrary time; with `offset_seconds = 0` the rows equal those
/// of [`stft_features`]. Samples past the end of the signal are zeros.
///
/// # Errors
/// [`AudioError::InvalidParameter`] if the configuration is invalid, the offset is negative
/// or not finite, or for the matrix size and non-finite features as in [`stft_features`].
///
/// # Example
/// ```
/// use audio_features::{features_from, stft_features, FeatureConfig};
/// let config = FeatureConfig::default();
/// let signal: Vec<f32> = (0..48_000).map(|n| (n as f32 * 0.05).sin()).collect();
/// let whole = stft_features(&signal, &config)?;
/// // One second in: motion frame 26 of the whole song.
/// let window = features_from(&signal, 1.0, 4, &config)?;
/// assert_eq!(window.row(0), whole.row(26));
/// # Ok::<(), audio_features::AudioError>(())
/// ```
pub fn features_from(
    samples: &[f32],
    offset_seconds: f64,
    frames: usize,
    config: &FeatureConfig,
) -> Result<Features, AudioError> {
    config.validate()?;
    if !offset_seconds.is_finite() || offset_seconds < 0.0 {
        return Err(AudioError::invalid(
            "offset_seconds",
            offset_seconds,
            "a finite time >= 0 s",
        ));
    }
    let fps = f64::from(config.fps);
    let rate = f64::from(config.sample_rate);
    compute(
        samples,
        config,
        frames,
        |frame| {
            // (offset * fps + i) * sr / fps: exact for offset 0, so it agrees with slice_start.
            ((offset_seconds * fps + frame as f64) * rate / fps).floor() as usize
        },
        None,
    )
}

/// Fewest motion frames worth a thread of their own (about 10 s of audio).
const MIN_FRAMES_PER_PART: usize = 256;

/// Most threads one feature computation uses.
const MAX_PARTS: usize = 8;

/// The rows of `frames` motion frames, in consecutive parts on separate threads when there
/// are many (each row depends only on its own slice). The size is checked before the matrix
/// is allocated, every value afterwards (a non-finite one is an error naming `path`, or the
/// samples when there is no file).
fn compute(
    samples: &[f32],
    config: &FeatureConfig,
    frames: usize,
    slice_start: impl Fn(usize) -> usize + Sync,
    path: Option<&Path>,
) -> Result<Features, AudioError> {
    let dim = config.dim();
    check_feature_count(frames, dim)?;
    let mut data = vec![0.0f32; frames * dim];
    let threads = std::thread::available_parallelism().map_or(1, |n| n.get());
    let parts = (frames / MIN_FRAMES_PER_PART).clamp(1, threads.min(MAX_PARTS));
    let frames_per_part = frames.div_ceil(parts).max(1);
    let slice_start = &slice_start;
    // Each part checks its own rows while they are in cache: the first non-finite value as
    // (frame, index, value).
    let fill = move |first_frame: usize, rows: &mut [f32]| -> Option<(usize, usize, f32)> {
        let mut extractor = FrameExtractor::new(config);
        for (offset, row) in rows.chunks_exact_mut(dim).enumerate() {
            extractor.row(samples, slice_start(first_frame + offset), row);
            if let Some(index) = row.iter().position(|value| !value.is_finite()) {
                return Some((first_frame + offset, index, row[index]));
            }
        }
        None
    };
    let bad = std::thread::scope(|scope| {
        let mut parts = data.chunks_mut(frames_per_part * dim).enumerate();
        let head = parts.next();
        let others: Vec<_> = parts
            .map(|(index, rows)| scope.spawn(move || fill(index * frames_per_part, rows)))
            .collect();
        let mut bad = head.and_then(|(_, rows)| fill(0, rows));
        for part in others {
            let part_bad = part
                .join()
                .unwrap_or_else(|panic| std::panic::resume_unwind(panic));
            // The earliest frame's value, as a single pass would find it.
            bad = bad.or(part_bad);
        }
        bad
    });
    if let Some((frame, index, value)) = bad {
        return Err(non_finite_feature(frame, index, value, path));
    }
    Ok(Features { frames, dim, data })
}

/// Computes one motion frame's features at a time, reusing its FFT plan and buffers; lets a
/// streaming pipeline compute rows as soon as their samples have arrived.
pub(crate) struct FrameExtractor {
    config: FeatureConfig,
    plan: StftPlan,
    padded: Vec<f32>,
}

impl FrameExtractor {
    /// `config` must be valid ([`FeatureConfig::validate`]).
    pub(crate) fn new(config: &FeatureConfig) -> Self {
        let pad = config.n_fft / 2;
        // The zero-padded slice: pad zeros, the slice, pad zeros (plus room for the last frame).
        let last_frame_end = (config.stft_frames() - 1) * config.hop_length + config.n_fft;
        FrameExtractor {
            config: *config,
            plan: StftPlan::new(config.n_fft),
            padded: vec![0.0f32; last_frame_end.max(2 * pad + config.slice_len())],
        }
    }

    /// Writes the features of the slice starting at sample `start` of `samples` (zeros past
    /// its end) into `row` (`config.dim()` values).
    pub(crate) fn row(&mut self, samples: &[f32], start: usize, row: &mut [f32]) {
        let config = &self.config;
        let stft_frames = config.stft_frames();
        let pad = config.n_fft / 2;
        let start = start.min(samples.len());
        let end = (start + config.slice_len()).min(samples.len());
        // The leading `pad` zeros are never overwritten; only what follows the slice (all of
        // the tail for an interior slice) needs zeroing again.
        let copied = end - start;
        self.padded[pad..pad + copied].copy_from_slice(&samples[start..end]);
        self.padded[pad + copied..].fill(0.0);
        for t in 0..stft_frames {
            let frame = &self.padded[t * config.hop_length..][..config.n_fft];
            let magnitudes = self.plan.magnitudes(frame);
            // Bin-major: value (bin, t) at bin * stft_frames + t.
            let column = row.iter_mut().skip(t).step_by(stft_frames);
            for (slot, &magnitude) in column.zip(magnitudes) {
                *slot = magnitude;
            }
        }
    }
}
