//! Onset strength in the manner of `librosa.onset.onset_strength`: a 128-band Slaney mel
//! power spectrogram in dB, its positive first difference between frames, aggregated over
//! the bands and shifted to compensate for the centred STFT.

use crate::median::median;
use crate::spectrum::stft;

/// FFT size of the onset analysis, in samples (librosa's default).
pub const ONSET_N_FFT: usize = 2048;
/// Hop of the onset analysis, in samples (librosa's default); one envelope value per hop.
pub const ONSET_HOP: usize = 512;
/// Mel bands of the onset analysis (librosa's default).
pub const ONSET_MELS: usize = 128;

/// How the per-band differences of one frame are combined.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Aggregate {
    /// The mean over bands (`onset_strength`'s default).
    Mean,
    /// The median over bands (what `beat_track` uses).
    Median,
}

/// The onset strength envelope of a mono signal at `sample_rate` Hz: one value per
/// [`ONSET_HOP`] samples (`1 + len / 512` values), frame `t` at `t * 512 / sample_rate` s.
///
/// # Example
/// ```
/// use audio_features::{onset_strength, Aggregate};
/// // Silence, then a click train: the envelope is zero before the first click.
/// let mut signal = vec![0.0f32; 22_050];
/// for click in (11_025..22_050).step_by(2_205) { signal[click] = 1.0; }
/// let envelope = onset_strength(&signal, 22_050, Aggregate::Mean);
/// assert_eq!(envelope.len(), 1 + 22_050 / 512);
/// assert!(envelope[..15].iter().all(|&v| v == 0.0));
/// assert!(envelope.iter().any(|&v| v > 0.0));
/// ```
pub fn onset_strength(samples: &[f32], sample_rate: u32, aggregate: Aggregate) -> Vec<f32> {
    let mel_db = mel_power_db(samples, sample_rate);
    let frames = mel_db.len() / ONSET_MELS;
    // Centred frames: librosa shifts by lag (1) + n_fft / (2 hop) (2) frames.
    let shift = 1 + ONSET_N_FFT / (2 * ONSET_HOP);
    let mut envelope = vec![0.0f32; frames];
    let mut rises = vec![0.0f32; ONSET_MELS];
    for t in 1..frames {
        let (previous, current) = (
            &mel_db[(t - 1) * ONSET_MELS..t * ONSET_MELS],
            &mel_db[t * ONSET_MELS..(t + 1) * ONSET_MELS],
        );
        for ((rise, &now), &before) in rises.iter_mut().zip(current).zip(previous) {
            *rise = (now - before).max(0.0);
        }
        let target = t - 1 + shift;
        if target < frames {
            envelope[target] = match aggregate {
                Aggregate::Mean => {
                    rises.iter().map(|&v| f64::from(v)).sum::<f64>() as f32 / ONSET_MELS as f32
                }
                Aggregate::Median => median(&mut rises).unwrap_or(0.0),
            };
        }
    }
    envelope
}

/// `librosa.power_to_db(librosa.feature.melspectrogram(y=samples, sr=sample_rate))`,
/// frame-major (`ONSET_MELS` values per frame).
fn mel_power_db(samples: &[f32], sample_rate: u32) -> Vec<f32> {
    let spectrogram = stft(samples, ONSET_N_FFT, ONSET_HOP);
    let filters = mel_filters(sample_rate, ONSET_N_FFT, ONSET_MELS);
    let mut power = vec![0.0f32; spectrogram.bins];
    let mut mel_db = Vec::with_capacity(spectrogram.frames * ONSET_MELS);
    for t in 0..spectrogram.frames {
        for (p, bin) in power.iter_mut().zip(spectrogram.frame(t)) {
            *p = bin.norm_sqr();
        }
        for filter in &filters {
            let energy: f32 = filter
                .weights
                .iter()
                .zip(&power[filter.first_bin..])
                .map(|(w, p)| w * p)
                .sum();
            // power_to_db with ref = 1, amin = 1e-10.
            mel_db.push(10.0 * energy.max(1e-10).log10());
        }
    }
    // top_db = 80 below the loudest value of the whole spectrogram.
    let floor = mel_db.iter().copied().fold(f32::NEG_INFINITY, f32::max) - 80.0;
    mel_db.iter_mut().for_each(|v| *v = v.max(floor));
    mel_db
}

/// One triangular mel filter: its non-zero weights, starting at FFT bin `first_bin`.
pub(crate) struct MelFilter {
    pub(crate) first_bin: usize,
    pub(crate) weights: Vec<f32>,
}

/// `librosa.filters.mel(sr=sample_rate, n_fft=n_fft, n_mels=n_mels)`: Slaney mel scale,
/// `fmin = 0`, `fmax = sr / 2`, Slaney area normalisation.
pub(crate) fn mel_filters(sample_rate: u32, n_fft: usize, n_mels: usize) -> Vec<MelFilter> {
    let nyquist = f64::from(sample_rate) / 2.0;
    let bins = n_fft / 2 + 1;
    let fft_freqs: Vec<f64> = (0..bins)
        .map(|k| nyquist * k as f64 / (bins - 1) as f64)
        .collect();
    let max_mel = hz_to_mel(nyquist);
    let mel_freqs: Vec<f64> = (0..n_mels + 2)
        .map(|i| mel_to_hz(max_mel * i as f64 / (n_mels + 1) as f64))
        .collect();
    (0..n_mels)
        .map(|m| {
            let (lower, center, upper) = (mel_freqs[m], mel_freqs[m + 1], mel_freqs[m + 2]);
            let norm = 2.0 / (upper - lower);
            let weights: Vec<f32> = fft_freqs
                .iter()
                .map(|&f| {
                    let rising = (f - lower) / (center - lower);
                    let falling = (upper - f) / (upper - center);
                    (rising.min(falling).max(0.0) * norm) as f32
                })
                .collect();
            let first_bin = weights.iter().position(|&w| w > 0.0).unwrap_or(0);
            let last_bin = weights.iter().rposition(|&w| w > 0.0).unwrap_or(0);
            MelFilter {
                first_bin,
                weights: weights[first_bin..=last_bin.max(first_bin)].to_vec(),
            }
        })
        .collect()
}

const MEL_LINEAR_STEP: f64 = 200.0 / 3.0;
const MEL_LOG_START_HZ: f64 = 1000.0;
const MEL_LOG_START: f64 = MEL_LOG_START_HZ / MEL_LINEAR_STEP;

fn mel_log_step() -> f64 {
    6.4f64.ln() / 27.0
}

/// Slaney's mel scale: linear below 1 kHz, logarithmic above.
fn hz_to_mel(hz: f64) -> f64 {
    if hz >= MEL_LOG_START_HZ {
        MEL_LOG_START + (hz / MEL_LOG_START_HZ).ln() / mel_log_step()
    } else {
        hz / MEL_LINEAR_STEP
    }
}

fn mel_to_hz(mel: f64) -> f64 {
    if mel >= MEL_LOG_START {
        MEL_LOG_START_HZ * (mel_log_step() * (mel - MEL_LOG_START)).exp()
    } else {
        MEL_LINEAR_STEP * mel
    }
}
