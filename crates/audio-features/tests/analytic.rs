//! Properties with a known answer, no reference program needed: the bin and magnitude of a
//! pure tone, silence, frame counts, drift-free slice starts, windows at an offset, the
//! resampler's pass and stop bands, time-stretch lengths and a metronome's tempo.

use audio_features::{
    FeatureConfig, beat_track, features_from, resample, stft_features, time_stretch,
};
use std::f64::consts::PI;

fn sine(frequency: f64, amplitude: f64, sample_rate: f64, len: usize) -> Vec<f32> {
    (0..len)
        .map(|n| (amplitude * (2.0 * PI * frequency * n as f64 / sample_rate).sin()) as f32)
        .collect()
}

#[test]
fn a_sine_on_a_bin_centre_lands_in_that_bin_with_amplitude_times_n_fft_over_4() {
    let config = FeatureConfig::default();
    let bin = 20;
    let frequency = bin as f64 * 16_000.0 / 300.0; // 1066.7 Hz
    let amplitude = 0.5;
    let features = stft_features(&sine(frequency, amplitude, 16_000.0, 32_000), &config).unwrap();
    let row = features.row(10);
    // Middle STFT frame (t = 2) lies wholly inside the slice. A periodic Hann window sums to
    // n_fft / 2, so a sine of amplitude A gives A * n_fft / 4 in its bin, half that in the
    // two neighbours (the window's leakage) and nothing elsewhere.
    let at = |k: usize| row[k * 5 + 2];
    assert!(
        (at(bin) - 75.0 * amplitude as f32).abs() < 1e-3,
        "{}",
        at(bin)
    );
    assert!((at(bin - 1) - 37.5 * amplitude as f32).abs() < 1e-3);
    assert!((at(bin + 1) - 37.5 * amplitude as f32).abs() < 1e-3);
    for k in (0..151usize).filter(|k| k.abs_diff(bin) > 1) {
        assert!(at(k) < 1e-3, "bin {k}: {}", at(k));
    }
}

#[test]
fn silence_gives_zeros() {
    let features = stft_features(&vec![0.0; 20_000], &FeatureConfig::default()).unwrap();
    assert_eq!(features.frames, 33);
    assert!(features.data.iter().all(|&v| v == 0.0));
}

#[test]
fn frame_count_is_ceil_of_samples_times_fps_over_rate() {
    let config = FeatureConfig::default();
    for (samples, frames) in [
        (1, 1),
        (615, 1),
        (616, 2),
        (16_000, 26),
        (16_001, 27),
        (0, 0),
    ] {
        let features = stft_features(&vec![0.1; samples], &config).unwrap();
        assert_eq!(features.frames, frames, "{samples} samples");
        assert_eq!(features.data.len(), frames * 755);
    }
}

#[test]
fn feature_dimension_follows_the_parameters() {
    let thesis = FeatureConfig::default();
    assert_eq!(
        (thesis.slice_len(), thesis.bins(), thesis.stft_frames()),
        (615, 151, 5)
    );
    assert_eq!(thesis.dim(), 755);
    let other = FeatureConfig {
        sample_rate: 22_050,
        fps: 30,
        n_fft: 512,
        hop_length: 128,
    };
    // 735 samples per slice -> 1 + 735 / 128 = 6 STFT frames of 257 bins.
    assert_eq!(other.dim(), 257 * 6);
    let features = stft_features(&vec![0.0; 22_050], &other).unwrap();
    assert_eq!((features.frames, features.dim), (30, 1542));
}

/// An impulse at the start of a slice sits at the centre of its first (centred) STFT frame,
/// where the Hann window is exactly 1: every bin of that frame has magnitude 1. One sample
/// off, the window is 0.99989.
fn first_stft_frame_sees_unit_impulse(row: &[f32]) -> bool {
    (0..151).all(|k| (row[k * 5] - 1.0).abs() < 1e-6)
}

#[test]
fn slice_starts_never_drift() {
    let config = FeatureConfig::default();
    let start = 5000 * 16_000 / 26; // floor(5000 * 16000 / 26) = 3 076 923
    assert_eq!(start, 3_076_923);
    assert_eq!(config.slice_start(5000), start);
    let mut signal = vec![0.0f32; start + 2000];
    signal[start] = 1.0;
    let features = stft_features(&signal, &config).unwrap();
    assert!(first_stft_frame_sees_unit_impulse(features.row(5000)));
    // Contiguous 615-sample slices would put frame 5000 at 3 075 000, 120 ms early.
    signal[start] = 0.0;
    signal[start - 1] = 1.0;
    let shifted = stft_features(&signal, &config).unwrap();
    assert!(!first_stft_frame_sees_unit_impulse(shifted.row(5000)));
}

#[test]
fn features_from_an_offset_start_at_floor_of_offset_plus_i_over_fps_times_rate() {
    let config = FeatureConfig::default();
    let signal = sine(440.0, 0.3, 16_000.0, 48_000);
    let whole = stft_features(&signal, &config).unwrap();
    // On the frame grid: rows equal the whole song's rows.
    let window = features_from(&signal, 13.0 / 26.0, 10, &config).unwrap();
    for i in 0..10 {
        assert_eq!(window.row(i), whole.row(13 + i));
    }
    // Off the grid: frame 3 of a window at 0.01 s starts at floor((0.01 + 3/26) * 16000).
    let start = ((0.01 + 3.0 / 26.0) * 16_000.0f64).floor() as usize;
    assert_eq!(start, 2006);
    let mut impulse = vec![0.0f32; 48_000];
    impulse[start] = 1.0;
    let window = features_from(&impulse, 0.01, 5, &config).unwrap();
    assert!(first_stft_frame_sees_unit_impulse(window.row(3)));
    // Past the end: zeros.
    let beyond = features_from(&signal, 10.0, 2, &config).unwrap();
    assert!(beyond.data.iter().all(|&v| v == 0.0));
    assert!(features_from(&signal, -1.0, 2, &config).is_err());
    assert!(features_from(&signal, f64::NAN, 2, &config).is_err());
}

#[test]
fn resampling_keeps_a_passband_tone_and_removes_what_would_alias() {
    let from = 44_100.0;
    let to = 16_000.0;
    let input_len = 44_100 * 2;
    let tone = sine(1000.0, 0.5, from, input_len);
    let output = resample(&tone, 44_100, 16_000).unwrap();
    assert_eq!(output.len(), 32_000); // ceil(88 200 * 16000 / 44100)
    let expected = sine(1000.0, 0.5, to, 32_000);
    // Away from the edges (where the input starts and stops abruptly) the resampled tone is
    // the tone sampled at 16 kHz.
    let (mut error, mut energy) = (0.0f64, 0.0f64);
    for n in 2000..30_000 {
        error += f64::from(output[n] - expected[n]).powi(2);
        energy += f64::from(expected[n]).powi(2);
    }
    assert!(
        (error / energy).sqrt() < 1e-3,
        "relative RMS {}",
        (error / energy).sqrt()
    );
    // 10 kHz is above the new Nyquist (8 kHz): it must be filtered, not aliased to 6 kHz.
    let high = resample(&sine(10_000.0, 0.5, from, input_len), 44_100, 16_000).unwrap();
    let rms = (high[2000..30_000]
        .iter()
        .map(|&v| f64::from(v).powi(2))
        .sum::<f64>()
        / 28_000.0)
        .sqrt();
    assert!(
        rms < 0.5 / 2f64.sqrt() * 1e-3,
        "alias RMS {rms} (60 dB below the input)"
    );
}

#[test]
fn equal_rates_pass_samples_through() {
    let signal = sine(300.0, 0.2, 16_000.0, 1234);
    assert_eq!(resample(&signal, 16_000, 16_000).unwrap(), signal);
    assert!(resample(&signal, 0, 16_000).is_err());
}

#[test]
fn time_stretch_length_is_len_over_rate_and_keeps_the_pitch() {
    let tone = sine(1000.0, 0.5, 16_000.0, 16_000);
    for (rate, len) in [(0.8, 20_000), (1.2, 13_333), (2.0, 8_000)] {
        let stretched = time_stretch(&tone, rate).unwrap();
        assert_eq!(stretched.len(), len, "rate {rate}");
        // Same pitch: the middle of the output is still a 1 kHz tone of amplitude 0.5.
        let features = stft_features(&stretched, &FeatureConfig::default()).unwrap();
        let row = features.row(features.frames / 2);
        let loudest = (0..151)
            .max_by(|&a, &b| row[a * 5 + 2].total_cmp(&row[b * 5 + 2]))
            .unwrap();
        assert_eq!(loudest, 19, "rate {rate}"); // 1000 / (16000 / 300) = 18.75
    }
    assert!(time_stretch(&tone, 0.0).is_err());
    assert!(time_stretch(&tone, f64::INFINITY).is_err());
}

#[test]
fn a_metronome_at_100_bpm_is_tracked() {
    let sr = 22_050u32;
    let period = 0.6; // 100 BPM
    let mut signal = vec![0.0f32; sr as usize * 30];
    let clicks: Vec<usize> = (0..)
        .map(|k| (k as f64 * period * f64::from(sr)) as usize)
        .take_while(|&n| n + 200 < signal.len())
        .collect();
    for &click in &clicks {
        // A short decaying burst: broadband like a drum hit.
        for n in 0..200 {
            signal[click + n] = ((n as f32 * 1.7).sin()) * (-(n as f32) / 40.0).exp();
        }
    }
    let beats = beat_track(&signal, sr);
    assert!(
        (beats.tempo_bpm - 100.0).abs() < 2.0,
        "tempo {}",
        beats.tempo_bpm
    );
    // Beats are one period apart, each within 50 ms of a click.
    for pair in beats.times.windows(2) {
        assert!((pair[1] - pair[0] - period).abs() < 0.03, "{pair:?}");
    }
    for &time in &beats.times {
        let nearest = clicks
            .iter()
            .map(|&c| (c as f64 / f64::from(sr) - time).abs())
            .fold(f64::MAX, f64::min);
        assert!(
            nearest < 0.05,
            "beat at {time} s is {nearest} s from a click"
        );
    }
    assert!(beats.times.len() >= 40, "{} beats", beats.times.len());
}

#[test]
fn silence_has_no_beats() {
    let beats = beat_track(&vec![0.0; 22_050 * 5], 22_050);
    assert_eq!(beats.tempo_bpm, 0.0);
    assert!(beats.times.is_empty());
}
