//! librosa's tempo estimation and beat tracking (`librosa.beat.beat_track`, Ellis 2007),
//! reproduced as the baseline that [`crate::rhythm`] is measured against: the tempo is the
//! autocorrelation peak of the onset envelope under a log-normal prior around 120 BPM; beats
//! are placed by dynamic programming that rewards onset strength and penalises deviations
//! from that tempo. It makes 3:2 and octave errors on a four-on-the-floor and tracks its
//! off-beats (see [`crate::rhythm::beats`]); use [`crate::beat_track`] for the beats of a song.

use crate::median::median;
use crate::onset::{Aggregate, ONSET_HOP, onset_strength};
use realfft::RealFftPlanner;

/// Tempo and beat positions of a song.
#[derive(Debug, Clone, PartialEq)]
pub struct Beats {
    /// Global tempo estimate, in beats per minute (0 when the signal has no onsets).
    pub tempo_bpm: f64,
    /// Beat positions, in onset-envelope frames (one frame per 512 samples).
    pub frames: Vec<usize>,
    /// Beat positions, in seconds from the start.
    pub times: Vec<f64>,
}

/// `librosa.beat.beat_track(y=samples, sr=sample_rate)` with its defaults: hop 512,
/// `start_bpm = 120`, `tightness = 100`, trimmed weak trailing beats.
///
/// # Example
/// ```
/// // A click every 0.5 s is 120 BPM.
/// let sr = 22_050;
/// let mut signal = vec![0.0f32; sr as usize * 20];
/// for click in (0..signal.len()).step_by(sr as usize / 2) { signal[click] = 1.0; }
/// let beats = audio_features::beat_track_librosa(&signal, sr);
/// assert!((beats.tempo_bpm - 120.0).abs() < 3.0);
/// ```
pub fn beat_track_librosa(samples: &[f32], sample_rate: u32) -> Beats {
    let envelope = onset_strength(samples, sample_rate, Aggregate::Median);
    beat_track_envelope(&envelope, f64::from(sample_rate) / ONSET_HOP as f64)
}

/// [`beat_track_librosa`] from its onset envelope (`onset_strength(.., Aggregate::Median)`, `frame_rate`
/// envelope frames per second), for callers that need the envelope too.
pub fn beat_track_envelope(envelope: &[f32], frame_rate: f64) -> Beats {
    if envelope.iter().all(|&v| v == 0.0) {
        return Beats {
            tempo_bpm: 0.0,
            frames: Vec::new(),
            times: Vec::new(),
        };
    }
    let tempo_bpm = estimate_tempo(envelope, frame_rate);
    let frames = track_beats(envelope, tempo_bpm, frame_rate, 100.0);
    let times = frames.iter().map(|&f| f as f64 / frame_rate).collect();
    Beats {
        tempo_bpm,
        frames,
        times,
    }
}

/// `librosa.feature.tempo(onset_envelope=envelope)`: the lag maximising the mean normalised
/// autocorrelation (8-second windows) weighted by a log-normal prior (120 BPM, 1 octave),
/// below 320 BPM. `frame_rate` is envelope frames per second.
pub fn estimate_tempo(envelope: &[f32], frame_rate: f64) -> f64 {
    // time_to_frames(8.0): whole samples first, then whole frames.
    let sample_rate = frame_rate * ONSET_HOP as f64;
    let window_len = ((8.0 * sample_rate) as usize / ONSET_HOP).max(2);
    let autocorrelation = mean_windowed_autocorrelation(envelope, window_len);
    let bpm_of_lag = |lag: usize| 60.0 * frame_rate / lag as f64;
    let first_allowed = (1..window_len)
        .find(|&lag| bpm_of_lag(lag) < 320.0)
        .unwrap_or(1);
    let mut best = (f64::NEG_INFINITY, first_allowed);
    for (lag, &value) in autocorrelation.iter().enumerate().skip(first_allowed) {
        let log_prior = -0.5 * (bpm_of_lag(lag).log2() - 120f64.log2()).powi(2);
        let score = (1e6 * value).ln_1p() + log_prior;
        if score > best.0 {
            best = (score, lag);
        }
    }
    bpm_of_lag(best.1)
}

/// `librosa.feature.tempogram` averaged over time: per envelope frame, the autocorrelation
/// of a Hann-windowed, centred window (edges ramped to zero), normalised by its maximum.
fn mean_windowed_autocorrelation(envelope: &[f32], window_len: usize) -> Vec<f64> {
    let half = window_len / 2;
    let n = envelope.len();
    // np.pad(mode="linear_ramp", end_values=0): ramps from 0 towards the edge values.
    let mut padded = Vec::with_capacity(n + 2 * half);
    let first = f64::from(envelope[0]);
    let last = f64::from(envelope[n - 1]);
    padded.extend((0..half).map(|i| first * i as f64 / half as f64));
    padded.extend(envelope.iter().map(|&v| f64::from(v)));
    padded.extend((0..half).map(|i| last * (half - 1 - i) as f64 / half as f64));
    padded.resize(padded.len().max(n - 1 + window_len), 0.0);

    let window: Vec<f64> = crate::spectrum::hann_periodic(window_len)
        .iter()
        .map(|&w| f64::from(w))
        .collect();
    let fft_len = 2 * window_len;
    let mut planner = RealFftPlanner::<f64>::new();
    let forward = planner.plan_fft_forward(fft_len);
    let inverse = planner.plan_fft_inverse(fft_len);
    let mut input = forward.make_input_vec();
    let mut spectrum = forward.make_output_vec();
    let mut output = inverse.make_output_vec();
    let mut mean = vec![0.0f64; window_len];
    for start in 0..n {
        input.fill(0.0);
        for ((slot, &value), &w) in input.iter_mut().zip(&padded[start..]).zip(&window) {
            *slot = value * w;
        }
        forward
            .process(&mut input, &mut spectrum)
            .expect("buffers made by the plan itself");
        for bin in spectrum.iter_mut() {
            *bin = bin.norm_sqr().into();
        }
        inverse
            .process(&mut spectrum, &mut output)
            .expect("buffers made by the plan itself");
        // Normalise by the largest absolute value (norm = inf), unless it is ~0.
        let peak = output[..window_len]
            .iter()
            .fold(0.0f64, |m, v| m.max(v.abs()));
        let scale = if peak > f64::from(f32::MIN_POSITIVE) {
            1.0 / peak
        } else {
            1.0 / fft_len as f64
        };
        for (sum, &value) in mean.iter_mut().zip(&output[..window_len]) {
            *sum += value * scale;
        }
    }
    mean.iter_mut().for_each(|v| *v /= n as f64);
    mean
}

/// The dynamic-programming beat tracker of `librosa.beat.beat_track` (`__beat_tracker`) for
/// a fixed tempo; returns beat frames in increasing order.
pub fn track_beats(
    envelope: &[f32],
    tempo_bpm: f64,
    frame_rate: f64,
    tightness: f64,
) -> Vec<usize> {
    let frames_per_beat = (frame_rate * 60.0 / tempo_bpm).round_ties_even().max(1.0);
    let local = local_score(&normalize_by_std(envelope), frames_per_beat);
    let (backlink, cumulative) = dynamic_programme(&local, frames_per_beat, tightness);
    let mut beats = vec![false; envelope.len()];
    let mut n = last_beat(&cumulative) as isize;
    while n >= 0 {
        beats[n as usize] = true;
        n = backlink[n as usize];
    }
    trim_beats(&local, &mut beats);
    beats
        .iter()
        .enumerate()
        .filter_map(|(frame, &is_beat)| is_beat.then_some(frame))
        .collect()
}

fn normalize_by_std(envelope: &[f32]) -> Vec<f64> {
    let n = envelope.len() as f64;
    let mean = envelope.iter().map(|&v| f64::from(v)).sum::<f64>() / n;
    let variance = envelope
        .iter()
        .map(|&v| (f64::from(v) - mean).powi(2))
        .sum::<f64>()
        / (n - 1.0).max(1.0);
    let norm = variance.sqrt() + f64::from(f32::MIN_POSITIVE);
    envelope.iter().map(|&v| f64::from(v) / norm).collect()
}

/// Same-mode convolution with a Gaussian of +-1 beat (librosa's loop bounds included: the
/// envelope's first value never contributes).
fn local_score(onsets: &[f64], frames_per_beat: f64) -> Vec<f64> {
    let reach = frames_per_beat as isize;
    let window: Vec<f64> = (-reach..=reach)
        .map(|k| (-0.5 * (k as f64 * 32.0 / frames_per_beat).powi(2)).exp())
        .collect();
    let n = onsets.len() as isize;
    let width = window.len() as isize;
    let half = width / 2;
    (0..n)
        .map(|i| {
            let from = (i + half - n + 1).max(0);
            let to = (i + half).min(width);
            (from..to)
                .map(|k| window[k as usize] * onsets[(i + half - k) as usize])
                .sum()
        })
        .collect()
}

fn dynamic_programme(
    local: &[f64],
    frames_per_beat: f64,
    tightness: f64,
) -> (Vec<isize>, Vec<f64>) {
    let threshold = 0.01 * local.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    let mut backlink = vec![-1isize; local.len()];
    let mut cumulative = vec![0.0f64; local.len()];
    let nearest = (frames_per_beat / 2.0).round_ties_even() as isize;
    let farthest = (2.0 * frames_per_beat) as isize;
    let log_period = frames_per_beat.ln();
    let mut first_beat = true;
    for (i, &score) in local.iter().enumerate() {
        let i_signed = i as isize;
        let mut best = (f64::NEG_INFINITY, -1isize);
        let mut previous = i_signed - nearest;
        while previous >= i_signed - farthest && previous >= 0 {
            let gap = (i_signed - previous) as f64;
            let candidate =
                cumulative[previous as usize] - tightness * (gap.ln() - log_period).powi(2);
            if candidate > best.0 {
                best = (candidate, previous);
            }
            previous -= 1;
        }
        cumulative[i] = if best.1 >= 0 { score + best.0 } else { score };
        if first_beat && score < threshold {
            backlink[i] = -1;
        } else {
            backlink[i] = best.1;
            first_beat = false;
        }
    }
    (backlink, cumulative)
}

/// The last local maximum of the cumulative score that reaches half the median of all
/// local maxima.
fn last_beat(cumulative: &[f64]) -> usize {
    let n = cumulative.len();
    let is_peak = |i: usize| {
        let before = if i == 0 {
            cumulative[0]
        } else {
            cumulative[i - 1]
        };
        let after = if i + 1 == n {
            cumulative[i]
        } else {
            cumulative[i + 1]
        };
        cumulative[i] > before && cumulative[i] >= after
    };
    let mut peaks: Vec<f64> = (0..n)
        .filter(|&i| is_peak(i))
        .map(|i| cumulative[i])
        .collect();
    let Some(median) = median(&mut peaks) else {
        return n - 1;
    };
    (0..n)
        .rev()
        .find(|&i| is_peak(i) && cumulative[i] >= 0.5 * median)
        .unwrap_or(n - 1)
}

/// Drops beats before the first and after the last frame whose local score exceeds half
/// the RMS of the (Hann-smoothed) beat scores.
fn trim_beats(local: &[f64], beats: &mut [bool]) {
    let beat_scores: Vec<f64> = local
        .iter()
        .zip(beats.iter())
        .filter_map(|(&score, &is_beat)| is_beat.then_some(score))
        .collect();
    // np.convolve(scores, hanning(5)) sliced [2 : len(local) + 2], as librosa does.
    let hann = [0.0, 0.5, 1.0, 0.5, 0.0];
    let full_len = beat_scores.len() + hann.len() - 1;
    let end = full_len.min(local.len() + 2);
    let smoothed: Vec<f64> = (2..end)
        .map(|k| {
            (0..hann.len())
                .filter(|&j| k >= j && k - j < beat_scores.len())
                .map(|j| beat_scores[k - j] * hann[j])
                .sum()
        })
        .collect();
    let threshold = if smoothed.is_empty() {
        0.0
    } else {
        0.5 * (smoothed.iter().map(|v| v * v).sum::<f64>() / smoothed.len() as f64).sqrt()
    };
    let mut n = 0;
    while n < local.len() && local[n] <= threshold {
        beats[n] = false;
        n += 1;
    }
    let mut n = local.len();
    while n > 0 && local[n - 1] <= threshold {
        beats[n - 1] = false;
        n -= 1;
    }
}
