//! Time stretching by a phase vocoder, as `librosa.effects.time_stretch` does it: STFT with
//! `n_fft = 2048`, `hop = 512`; frames resampled in time with linear magnitude interpolation
//! and accumulated phase; inverse STFT to `round(len / rate)` samples.

use crate::error::AudioError;
use crate::limits::{MAX_STRETCH_RATE, MIN_STRETCH_RATE};
use crate::spectrum::{Spectrogram, istft, stft};
use realfft::num_complex::Complex;
use std::f64::consts::PI;

/// FFT size of the phase vocoder, in samples (librosa's default).
pub const STRETCH_N_FFT: usize = 2048;
/// Hop of the phase vocoder, in samples (`n_fft / 4`, librosa's default).
pub const STRETCH_HOP: usize = 512;

/// Stretches `samples` in time by `1 / rate` without changing the pitch: `rate > 1` is
/// faster (shorter), `rate < 1` slower. The output has `round(len / rate)` samples.
///
/// # Errors
/// [`AudioError::InvalidParameter`] unless `rate` is within
/// [`MIN_STRETCH_RATE`](crate::MIN_STRETCH_RATE)..=[`MAX_STRETCH_RATE`](crate::MAX_STRETCH_RATE)
/// (`rate`), or if the stretched signal would be empty (`samples`: no samples, or fewer than
/// `rate / 2`).
///
/// # Example
/// ```
/// let tone: Vec<f32> = (0..22_050).map(|n| (n as f32 * 0.1).sin()).collect();
/// let faster = audio_features::time_stretch(&tone, 2.0)?;
/// assert_eq!(faster.len(), 11_025);
/// # Ok::<(), audio_features::AudioError>(())
/// ```
pub fn time_stretch(samples: &[f32], rate: f64) -> Result<Vec<f32>, AudioError> {
    // NaN is outside every range.
    if !(MIN_STRETCH_RATE..=MAX_STRETCH_RATE).contains(&rate) {
        return Err(AudioError::invalid(
            "rate",
            rate,
            "a speed factor between 0.1 and 10",
        ));
    }
    let length = (samples.len() as f64 / rate).round() as usize;
    if length == 0 {
        return Err(AudioError::invalid(
            "samples",
            format!("{} samples stretched by {rate}", samples.len()),
            "enough samples that the stretched signal is not empty",
        ));
    }
    let spectrogram = stft(samples, STRETCH_N_FFT, STRETCH_HOP);
    let stretched = phase_vocoder(&spectrogram, rate, STRETCH_HOP);
    Ok(istft(&stretched, STRETCH_N_FFT, STRETCH_HOP, length))
}

/// `librosa.phase_vocoder(D, rate=rate, hop_length=hop)`: reads the spectrogram at the
/// fractional frames `0, rate, 2 rate, ...`.
pub fn phase_vocoder(spectrogram: &Spectrogram, rate: f64, hop: usize) -> Spectrogram {
    let bins = spectrogram.bins;
    let n_fft = 2 * (bins - 1);
    let steps: Vec<f64> = (0..)
        .map(|k| k as f64 * rate)
        .take_while(|&step| step < spectrogram.frames as f64)
        .collect();
    // Expected phase advance of each bin over one hop.
    let advance: Vec<f64> = (0..bins)
        .map(|k| hop as f64 * 2.0 * PI * k as f64 / n_fft as f64)
        .collect();
    let zero = vec![Complex::new(0.0f32, 0.0); bins];
    let column = |t: usize| -> &[Complex<f32>] {
        if t < spectrogram.frames {
            spectrogram.frame(t)
        } else {
            &zero
        }
    };
    // librosa keeps the accumulated phase in float32 (it is rounded after every step); the
    // rounding matters once the phase has grown to ~1e6 rad, so it is reproduced here.
    let mut phase: Vec<f32> = column(0).iter().map(|c| c.arg()).collect();
    let mut data = Vec::with_capacity(steps.len() * bins);
    for &step in &steps {
        let left = column(step as usize);
        let right = column(step as usize + 1);
        let alpha = step.fract();
        for k in 0..bins {
            let magnitude =
                (1.0 - alpha) * f64::from(left[k].norm()) + alpha * f64::from(right[k].norm());
            let (sin, cos) = phase[k].sin_cos();
            let magnitude = magnitude as f32;
            data.push(Complex::new(magnitude * cos, magnitude * sin));
            let delta = f64::from(right[k].arg()) - f64::from(left[k].arg()) - advance[k];
            // numpy's round is half-to-even.
            let wrapped = delta - 2.0 * PI * (delta / (2.0 * PI)).round_ties_even();
            phase[k] = (f64::from(phase[k]) + advance[k] + wrapped) as f32;
        }
    }
    Spectrogram {
        bins,
        frames: steps.len(),
        data,
    }
}
