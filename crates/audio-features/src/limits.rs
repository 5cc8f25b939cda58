//! The bounds every input is checked against, so that a broken or hostile file (a header that
//! says 1 Hz, a float WAV holding 1e18) or an absurd option gives an error naming the file or
//! the option, instead of an allocation abort, a panic or a matrix of NaNs.

use crate::error::AudioError;

/// Lowest sample rate accepted, in Hz, for a file's own rate and for a rate to resample to.
/// 8 kHz (telephone audio) is the lowest rate real recordings use; half of it leaves room for
/// odd files, while refusing headers like "1 Hz" that make a few kilobytes hours long.
pub const MIN_SAMPLE_RATE: u32 = 4_000;

/// Highest sample rate accepted, in Hz: 384 kHz (8 x 48 kHz) is the highest rate studio
/// converters record at. Above it a header is not telling the truth, and the resampler's FFT
/// blocks and the resampled signal grow with the rate.
pub const MAX_SAMPLE_RATE: u32 = 384_000;

/// Longest audio decoded, in seconds: 2 hours, longer than any song or DJ set a dance is made
/// for. At 16 kHz two hours are 460 MB of samples and 565 MB of `stft755` features. Checked
/// against the length a header declares before anything is allocated, and again while a
/// stream (MP3, FLAC, OGG) is decoded.
pub const MAX_DURATION_SECONDS: u64 = 7_200;

/// Largest magnitude of a decoded sample. Integer formats lie within ±1 by construction; the
/// full scale of a float WAV is ±1 too, and real float files go over it by a few dB at most.
/// 1000 (60 dB over full scale) leaves room for any of them and keeps every FFT downstream (a
/// 65 536-point STFT sums 65 536 samples, its power squares that) far from `f32` overflow.
/// A larger sample is an error rather than clipped: clipping would silently turn a broken file
/// (integer sample values stored as floats, or garbage) into a square wave.
pub const MAX_SAMPLE_MAGNITUDE: f32 = 1_000.0;

/// Smallest `n_fft` of the per-slice STFT: 16 samples (9 bins), the least that is still a
/// spectrum worth a feature.
pub const MIN_N_FFT: usize = 16;

/// Largest `n_fft` of the per-slice STFT: 65 536 samples (4 s at 16 kHz, far longer than one
/// motion frame's slice). Any power of two or other size in between is accepted.
pub const MAX_N_FFT: usize = 65_536;

/// Largest `hop_length` of the per-slice STFT (the smallest is 1), as large as [`MAX_N_FFT`].
pub const MAX_HOP_LENGTH: usize = 65_536;

/// Most feature values per motion frame (`bins x STFT frames`): 2^20, 4 MiB of `f32` per row
/// and over a thousand times the thesis's 755. `n_fft = 65536` with `hop_length = 1` would
/// otherwise ask for billions of values per row.
pub const MAX_FEATURE_DIM: usize = 1 << 20;

/// Most feature values in one matrix (`frames x dim`): 2^29, 2 GiB of `f32`, almost four times
/// the `stft755` features of a 2-hour song. Checked before the matrix is allocated.
pub const MAX_FEATURE_VALUES: usize = 1 << 29;

/// Slowest time stretch: a tenth of the speed (the thesis's augmentation uses 0.8..1.25).
/// Slower, the phase vocoder's output (`len / rate` samples) grows without bound (`1e-9` asks
/// for a billion times the song).
pub const MIN_STRETCH_RATE: f64 = 0.1;

/// Fastest time stretch: ten times the speed. Faster, the output (`len / rate` samples) is a
/// handful of samples or empty.
pub const MAX_STRETCH_RATE: f64 = 10.0;

/// `rate` is within [`MIN_SAMPLE_RATE`]..=[`MAX_SAMPLE_RATE`]; otherwise an
/// [`AudioError::InvalidParameter`] naming the parameter `name`. The one check of a sample
/// rate given by a caller: the decoder's resampling target, the feature configuration, and the
/// front ends' own parameters (the CLI's `--sr`, Python's `sr=`) all go through it.
///
/// ```
/// use audio_features::check_sample_rate;
///
/// assert!(check_sample_rate("sr", 22_050).is_ok());
/// let error = check_sample_rate("sr", 0).unwrap_err().to_string();
/// assert!(error.contains("sr = 0") && error.contains("between 4000 and 384000 Hz"), "{error}");
/// ```
pub fn check_sample_rate(name: &'static str, rate: u32) -> Result<(), AudioError> {
    if (MIN_SAMPLE_RATE..=MAX_SAMPLE_RATE).contains(&rate) {
        Ok(())
    } else {
        Err(AudioError::invalid(name, rate, SAMPLE_RATES))
    }
}

/// What [`check_sample_rate`] accepts, in its errors.
const SAMPLE_RATES: &str = "a sample rate between 4000 and 384000 Hz";

/// A sample rate given as any integer (a Python `int` may be negative or beyond `u32`),
/// checked as by [`check_sample_rate`]; the error names the parameter and the value given.
///
/// ```
/// use audio_features::sample_rate_argument;
///
/// assert_eq!(sample_rate_argument("sr", 22_050).unwrap(), 22_050);
/// let error = sample_rate_argument("sr", -1).unwrap_err().to_string();
/// assert!(error.contains("sr = -1") && error.contains("between 4000 and 384000 Hz"), "{error}");
/// ```
pub fn sample_rate_argument(name: &'static str, rate: i64) -> Result<u32, AudioError> {
    match u32::try_from(rate) {
        Ok(rate) => check_sample_rate(name, rate).map(|()| rate),
        Err(_) => Err(AudioError::invalid(name, rate, SAMPLE_RATES)),
    }
}

/// A signal handed over by a caller (not decoded from a file, whose decoder checks its
/// samples) has only finite samples; otherwise an [`AudioError::InvalidParameter`] naming the
/// parameter `name` and the first sample that is not. The one check of such signals, so that
/// every function given one (Python's `audio_features`, `beat_track`, `time_stretch`)
/// refuses the same signal the same way instead of returning NaNs or nothing.
///
/// ```
/// use audio_features::check_signal;
///
/// assert!(check_signal("y", &[0.0, 0.5, -1.0]).is_ok());
/// let error = check_signal("y", &[0.0, f32::NAN]).unwrap_err().to_string();
/// assert!(error.contains("y = a signal whose sample 1 is NaN"), "{error}");
/// ```
pub fn check_signal(name: &'static str, samples: &[f32]) -> Result<(), AudioError> {
    match samples.iter().position(|sample| !sample.is_finite()) {
        None => Ok(()),
        Some(index) => Err(AudioError::invalid(
            name,
            format!("a signal whose sample {index} is {}", samples[index]),
            "finite samples",
        )),
    }
}

/// Whether a decoded sample is acceptable: finite and within ±[`MAX_SAMPLE_MAGNITUDE`].
#[inline]
pub(crate) fn sample_in_range(value: f32) -> bool {
    // NaN fails the comparison, infinities exceed the bound.
    value.abs() <= MAX_SAMPLE_MAGNITUDE
}

/// Most source frames a file at `sample_rate` Hz may hold ([`MAX_DURATION_SECONDS`]).
pub(crate) fn max_frames(sample_rate: u32) -> u64 {
    MAX_DURATION_SECONDS * u64::from(sample_rate)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The messages spell the bounds out as literals (`&'static str`): they must agree.
    #[test]
    fn messages_state_the_constants() {
        let message = check_sample_rate("to", 1).unwrap_err().to_string();
        assert!(message.contains(&MIN_SAMPLE_RATE.to_string()), "{message}");
        assert!(message.contains(&MAX_SAMPLE_RATE.to_string()), "{message}");
        assert!(check_sample_rate("to", MIN_SAMPLE_RATE).is_ok());
        assert!(check_sample_rate("to", MAX_SAMPLE_RATE).is_ok());
        assert!(check_sample_rate("to", MAX_SAMPLE_RATE + 1).is_err());
        assert!(check_sample_rate("to", MIN_SAMPLE_RATE - 1).is_err());
    }

    #[test]
    fn samples_in_range() {
        assert!(sample_in_range(1.0) && sample_in_range(-MAX_SAMPLE_MAGNITUDE));
        assert!(!sample_in_range(f32::NAN));
        assert!(!sample_in_range(f32::NEG_INFINITY));
        assert!(!sample_in_range(MAX_SAMPLE_MAGNITUDE * 1.001));
    }
}
