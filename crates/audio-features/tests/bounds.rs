//! Resource bounds: files and parameters outside the crate's limits are errors naming the file
//! or the parameter (never an allocation abort, a panic or non-finite features), and the
//! values at the limits still work.

use audio_features::{
    AudioError, DecodeOptions, FeatureConfig, MAX_DURATION_SECONDS, MAX_N_FFT,
    MAX_SAMPLE_MAGNITUDE, MAX_SAMPLE_RATE, MAX_STRETCH_RATE, MIN_N_FFT, MIN_SAMPLE_RATE,
    MIN_STRETCH_RATE, StreamResampler, features_from, features_from_file, load_mono, resample,
    stft_features, time_stretch,
};
use std::path::{Path, PathBuf};
use test_support::{write_wav_f32, write_wav_i16};

/// Overwrites the size of the data chunk of the WAV at `path` (the file keeps its samples).
fn claim_data_bytes(path: &Path, bytes: u32) {
    let mut data = std::fs::read(path).unwrap();
    let at = data.windows(4).position(|w| w == b"data").unwrap() + 4;
    data[at..at + 4].copy_from_slice(&bytes.to_le_bytes());
    std::fs::write(path, data).unwrap();
}

fn tone(len: usize, amplitude: f32) -> Vec<f32> {
    (0..len)
        .map(|n| amplitude * (n as f32 * 0.07).sin())
        .collect()
}

fn decode(path: &Path) -> Result<Vec<f32>, AudioError> {
    load_mono(path, None, &DecodeOptions::default()).map(|(audio, _)| audio.samples)
}

fn features(path: &Path) -> Result<audio_features::Features, AudioError> {
    features_from_file(path, &FeatureConfig::default(), &DecodeOptions::default())
        .map(|(features, _)| features)
}

/// The error's message names `path`.
fn assert_names(error: &AudioError, path: &Path) {
    let message = error.to_string();
    assert!(
        message.contains(&path.display().to_string()),
        "{message:?} does not name {}",
        path.display()
    );
}

fn assert_parameter(result: Result<impl std::fmt::Debug, AudioError>, expected: &str) -> String {
    match result {
        Err(error @ AudioError::InvalidParameter { name, .. }) => {
            assert_eq!(name, expected, "{error}");
            let message = error.to_string();
            assert!(message.contains(expected), "{message}");
            message
        }
        other => panic!("expected an invalid {expected}, got {other:?}"),
    }
}

fn in_temp(name: &str) -> (tempfile::TempDir, PathBuf) {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join(name);
    (dir, path)
}

#[test]
fn a_one_hz_header_is_an_invalid_sample_rate_naming_the_file() {
    // 32 KB of samples that the header says last 16 000 s (4.4 h) at 1 Hz.
    let (_dir, path) = in_temp("one-hertz.wav");
    write_wav_i16(&path, 1, 1, &vec![1_000i16; 16_000]);
    let by_decode = decode(&path).unwrap_err();
    let by_features = features(&path).unwrap_err();
    let by_target = load_mono(&path, Some(22_050), &DecodeOptions::default()).unwrap_err();
    for error in [by_decode, by_features, by_target] {
        assert!(
            matches!(error, AudioError::InvalidSampleRate { rate: 1, .. }),
            "{error:?}"
        );
        assert_names(&error, &path);
        let message = error.to_string();
        assert!(message.contains("1 Hz"), "{message}");
        assert!(message.contains("4000 to 384000 Hz"), "{message}");
    }
}

#[test]
fn source_rates_just_outside_the_bounds_are_rejected() {
    let dir = tempfile::tempdir().unwrap();
    // (Not 4e9: the byte rate hound writes in the header would overflow its 32 bits.)
    for rate in [MIN_SAMPLE_RATE - 1, MAX_SAMPLE_RATE + 1, 1_000_000_000] {
        let path = dir.path().join(format!("rate-{rate}.wav"));
        write_wav_i16(&path, rate, 1, &[1, 2, 3, 4]);
        let error = decode(&path).unwrap_err();
        assert!(
            matches!(error, AudioError::InvalidSampleRate { rate: r, .. } if r == rate),
            "{error:?}"
        );
        assert_names(&error, &path);
    }
}

#[test]
fn source_rates_at_the_bounds_decode_resample_and_give_finite_features() {
    let dir = tempfile::tempdir().unwrap();
    for rate in [MIN_SAMPLE_RATE, MAX_SAMPLE_RATE] {
        let path = dir.path().join(format!("rate-{rate}.wav"));
        // Half a second.
        let len = rate as usize / 2;
        write_wav_f32(&path, rate, 1, &tone(len, 0.5));
        let samples = decode(&path).unwrap();
        assert_eq!(samples.len(), len, "{rate} Hz");
        let (audio, report) = load_mono(&path, Some(16_000), &DecodeOptions::default()).unwrap();
        assert_eq!(report.source_sample_rate, rate);
        assert_eq!(audio.samples.len(), 8_000, "{rate} Hz to 16 kHz");
        let features = features(&path).unwrap();
        assert_eq!(features.frames, 13);
        assert!(features.data.iter().all(|v| v.is_finite()));
        assert!(features.data.iter().any(|&v| v > 1.0), "{rate} Hz: silent");
    }
}

#[test]
fn target_rates_outside_the_bounds_name_the_parameter() {
    let (_dir, path) = in_temp("ok.wav");
    write_wav_i16(&path, 16_000, 1, &[1, 2, 3, 4]);
    for rate in [0, MIN_SAMPLE_RATE - 1, MAX_SAMPLE_RATE + 1, 4_000_000_000] {
        let message = assert_parameter(
            load_mono(&path, Some(rate), &DecodeOptions::default()),
            "sample_rate",
        );
        assert!(message.contains(&rate.to_string()), "{message}");
        let config = FeatureConfig {
            sample_rate: rate,
            ..FeatureConfig::default()
        };
        assert_parameter(
            features_from_file(&path, &config, &DecodeOptions::default()),
            "sample_rate",
        );
        assert_parameter(stft_features(&[0.0; 100], &config), "sample_rate");
        assert_parameter(resample(&[0.0; 100], 16_000, rate), "to");
        assert_parameter(resample(&[0.0; 100], rate, 16_000), "from");
        assert_parameter(StreamResampler::new(16_000, rate).map(|_| ()), "to");
    }
    // At the bounds the target rate works.
    for rate in [MIN_SAMPLE_RATE, MAX_SAMPLE_RATE] {
        let (audio, _) = load_mono(&path, Some(rate), &DecodeOptions::default()).unwrap();
        assert_eq!(audio.sample_rate, rate);
        assert_eq!(audio.samples.len(), (4 * rate as usize).div_ceil(16_000));
    }
}

#[test]
fn a_header_longer_than_two_hours_is_too_long_before_anything_is_read() {
    let (_dir, path) = in_temp("long.wav");
    write_wav_i16(&path, 4_000, 1, &[1; 100]);
    // One frame more than 2 hours at 4 kHz (2 bytes per frame).
    let frames = MAX_DURATION_SECONDS as u32 * 4_000 + 1;
    claim_data_bytes(&path, frames * 2);
    for error in [decode(&path).unwrap_err(), features(&path).unwrap_err()] {
        match &error {
            AudioError::TooLong { seconds, .. } => {
                assert!(*seconds > MAX_DURATION_SECONDS as f64, "{seconds}")
            }
            other => panic!("expected TooLong, got {other:?}"),
        }
        assert_names(&error, &path);
        let message = error.to_string();
        assert!(message.contains("7200 s (2 hours)"), "{message}");
    }
    // A header of 12 hours at 44.1 kHz (near the largest data chunk a WAV can declare).
    let (_dir, path) = in_temp("longer.wav");
    write_wav_i16(&path, 44_100, 1, &[1; 100]);
    claim_data_bytes(&path, 44_100 * 3_600 * 12 * 2);
    assert!(matches!(decode(&path), Err(AudioError::TooLong { .. })));
}

#[test]
fn a_header_of_exactly_two_hours_passes_the_duration_bound_and_is_truncated() {
    // Exactly the limit is allowed; the file only holds 100 of its frames, which is found
    // from the file's size before the 2-hour output is allocated.
    let (_dir, path) = in_temp("two-hours.wav");
    write_wav_i16(&path, 4_000, 1, &[1; 100]);
    claim_data_bytes(&path, MAX_DURATION_SECONDS as u32 * 4_000 * 2);
    for error in [decode(&path).unwrap_err(), features(&path).unwrap_err()] {
        match &error {
            AudioError::Truncated {
                seconds_decoded, ..
            } => assert_eq!(*seconds_decoded, 100.0 / 4_000.0),
            other => panic!("expected Truncated, got {other:?}"),
        }
        assert_names(&error, &path);
    }
}

#[test]
fn huge_finite_float_samples_are_out_of_range_naming_the_file() {
    let dir = tempfile::tempdir().unwrap();
    for (name, bad) in [
        ("1e18.wav", 1e18f32),
        ("minus-1e18.wav", -1e18),
        ("3e38.wav", 3e38),
        ("just-over.wav", MAX_SAMPLE_MAGNITUDE * 1.001),
    ] {
        let path = dir.path().join(name);
        // Stereo, the bad value in frame 3's right channel, after valid samples.
        let mut samples = tone(8_000, 0.5);
        samples[7] = bad;
        write_wav_f32(&path, 8_000, 2, &samples);
        let by_target = load_mono(&path, Some(16_000), &DecodeOptions::default()).unwrap_err();
        for error in [
            decode(&path).unwrap_err(),
            features(&path).unwrap_err(),
            by_target,
        ] {
            match &error {
                AudioError::SampleOutOfRange {
                    index,
                    channel,
                    value,
                    ..
                } => assert_eq!((*index, *channel, *value), (3, 1, bad)),
                other => panic!("{name}: expected SampleOutOfRange, got {other:?}"),
            }
            assert_names(&error, &path);
            assert!(error.to_string().contains("out of range"), "{error}");
        }
    }
}

#[test]
fn samples_at_full_scale_and_at_the_bound_give_finite_features() {
    let dir = tempfile::tempdir().unwrap();
    for amplitude in [1.0f32, MAX_SAMPLE_MAGNITUDE] {
        let path = dir.path().join(format!("square-{amplitude}.wav"));
        // A square wave at exactly ±amplitude: the loudest a signal with these samples gets.
        let samples: Vec<f32> = (0..44_100)
            .map(|n| {
                if (n / 50) % 2 == 0 {
                    amplitude
                } else {
                    -amplitude
                }
            })
            .collect();
        write_wav_f32(&path, 44_100, 1, &samples);
        assert_eq!(decode(&path).unwrap(), samples);
        let features = features(&path).unwrap();
        assert_eq!(features.frames, 26);
        assert!(features.data.iter().all(|v| v.is_finite()), "±{amplitude}");
        // The largest magnitude of a 300-point Hann-windowed frame of ±a is below 150 a.
        let loudest = features.data.iter().copied().fold(0.0f32, f32::max);
        assert!(
            loudest > 10.0 * amplitude && loudest < 150.0 * amplitude,
            "{loudest}"
        );
        let features_max_n_fft = features_from_file(
            &path,
            &FeatureConfig {
                n_fft: MAX_N_FFT,
                hop_length: 615,
                ..FeatureConfig::default()
            },
            &DecodeOptions::default(),
        )
        .unwrap()
        .0;
        assert!(features_max_n_fft.data.iter().all(|v| v.is_finite()));
    }
}

#[test]
fn non_finite_float_samples_are_still_non_finite_errors() {
    let (_dir, path) = in_temp("nan.wav");
    let mut samples = tone(100, 0.5);
    samples[10] = f32::NAN;
    write_wav_f32(&path, 8_000, 1, &samples);
    let error = decode(&path).unwrap_err();
    assert!(
        matches!(error, AudioError::NonFiniteSample { index: 10, .. }),
        "{error:?}"
    );
    assert_names(&error, &path);
}

#[test]
fn empty_audio_keeps_its_errors() {
    let (_dir, path) = in_temp("no-samples.wav");
    write_wav_i16(&path, 16_000, 1, &[]);
    let error = features(&path).unwrap_err();
    assert!(matches!(error, AudioError::NoSamples { .. }), "{error:?}");
    assert_names(&error, &path);
    assert!(error.to_string().contains("no samples"), "{error}");
    let (_dir, path) = in_temp("zero-bytes.wav");
    std::fs::write(&path, b"").unwrap();
    let error = decode(&path).unwrap_err();
    assert!(matches!(error, AudioError::EmptyFile { .. }), "{error:?}");
    assert_names(&error, &path);
}

#[test]
fn fft_sizes_and_hops_outside_the_bounds_name_the_option() {
    let signal = tone(16_000, 0.5);
    for n_fft in [0, 2, MIN_N_FFT - 1, MAX_N_FFT + 1, 100_000_000] {
        let config = FeatureConfig {
            n_fft,
            ..FeatureConfig::default()
        };
        let message = assert_parameter(config.validate(), "n_fft");
        assert!(message.contains(&n_fft.to_string()), "{message}");
        assert_parameter(stft_features(&signal, &config), "n_fft");
    }
    for hop_length in [0, 65_537, usize::MAX] {
        let config = FeatureConfig {
            hop_length,
            ..FeatureConfig::default()
        };
        assert_parameter(stft_features(&signal, &config), "hop_length");
    }
    // The largest FFT with a hop of one sample would be 32 769 x 616 values per frame.
    let config = FeatureConfig {
        n_fft: MAX_N_FFT,
        hop_length: 1,
        ..FeatureConfig::default()
    };
    let message = assert_parameter(config.validate(), "hop_length");
    assert!(
        message.contains("32769 bins x 616 STFT frames"),
        "{message}"
    );
    // The bounds themselves work, and odd sizes are fine.
    for n_fft in [MIN_N_FFT, 17, 300, MAX_N_FFT] {
        let config = FeatureConfig {
            n_fft,
            ..FeatureConfig::default()
        };
        let features = stft_features(&signal, &config).unwrap();
        assert_eq!((features.frames, features.dim), (26, (n_fft / 2 + 1) * 5));
        assert!(features.data.iter().all(|v| v.is_finite()));
    }
}

#[test]
fn a_feature_matrix_beyond_its_bound_is_refused_before_allocation() {
    let signal = tone(16_000, 0.5);
    let message = assert_parameter(
        features_from(&signal, 0.0, usize::MAX, &FeatureConfig::default()),
        "frames",
    );
    assert!(message.contains("536870912"), "{message}");
    // 711 112 frames of 755 values: just over 2^29 values.
    assert_parameter(
        features_from(&signal, 0.0, 711_112, &FeatureConfig::default()),
        "frames",
    );
    assert_eq!(
        features_from(&signal, 0.0, 3, &FeatureConfig::default())
            .unwrap()
            .frames,
        3
    );
}

#[test]
fn samples_too_large_for_float32_ffts_give_errors_not_non_finite_features() {
    // In memory (no file): the STFT of 1e30 overflows, and is an error, not inf features.
    let mut signal = tone(16_000, 0.5);
    signal[5_000] = 1e30;
    let message = assert_parameter(stft_features(&signal, &FeatureConfig::default()), "samples");
    assert!(
        message.contains("inf") || message.contains("NaN"),
        "{message}"
    );
    assert_parameter(
        features_from(&signal, 0.0, 26, &FeatureConfig::default()),
        "samples",
    );
    // The resampler refuses what would overflow its FFTs, instead of panicking inside rubato.
    for bad in [3e38f32, -3e38, f32::NAN, f32::INFINITY] {
        let mut signal = tone(44_100, 0.5);
        signal[20_000] = bad;
        let message = assert_parameter(resample(&signal, 44_100, 16_000), "samples");
        assert!(message.contains("sample 20000"), "{message}");
        // A stream cannot return an error: the value is clipped, the output stays finite.
        let mut stream = StreamResampler::new(44_100, 16_000).unwrap();
        stream.push(&signal);
        let output = stream.finish();
        assert_eq!(output.len(), 16_000);
        assert!(output.iter().all(|v| v.is_finite()), "{bad}");
    }
    // Large but harmless values (integer-scaled samples) still resample.
    let loud = tone(44_100, 32_767.0);
    let resampled = resample(&loud, 44_100, 16_000).unwrap();
    assert!(resampled.iter().all(|v| v.is_finite()));
    assert!(resampled.iter().any(|v| v.abs() > 30_000.0));
}

#[test]
fn stretch_rates_outside_the_bounds_and_empty_results_are_errors() {
    let signal = tone(16_000, 0.5);
    for rate in [
        1e-9,
        1e9,
        0.0,
        -1.0,
        f64::NAN,
        f64::INFINITY,
        MIN_STRETCH_RATE * 0.999,
        MAX_STRETCH_RATE * 1.001,
    ] {
        let message = assert_parameter(time_stretch(&signal, rate), "rate");
        assert!(message.contains("between 0.1 and 10"), "{message}");
    }
    for (rate, len) in [(MIN_STRETCH_RATE, 160_000), (MAX_STRETCH_RATE, 1_600)] {
        let stretched = time_stretch(&signal, rate).unwrap();
        assert_eq!(stretched.len(), len, "rate {rate}");
        assert!(stretched.iter().all(|v| v.is_finite()));
    }
    // An empty result is an error: no samples, or 4 samples ten times faster (0.4 rounds to 0).
    assert_parameter(time_stretch(&[], 1.0), "samples");
    assert_parameter(time_stretch(&[0.1; 4], MAX_STRETCH_RATE), "samples");
    assert_eq!(time_stretch(&[0.1; 5], MAX_STRETCH_RATE).unwrap().len(), 1);
}
