//! Decoding: every WAV sample format against the values written, channel averaging, and
//! each bad input of issue 7 with the error it must give.

use audio_features::{
    AudioError, DecodeOptions, FeatureConfig, StreamResampler, decode_mono_chunks,
    features_from_file, load_mono, load_mono_head, stft_features,
};
use std::path::{Path, PathBuf};
use test_support::write_wav;

fn spec(channels: u16, bits: u16, format: hound::SampleFormat) -> hound::WavSpec {
    hound::WavSpec {
        channels,
        sample_rate: 8000,
        bits_per_sample: bits,
        sample_format: format,
    }
}

fn decode(path: &Path) -> Result<Vec<f32>, AudioError> {
    load_mono(path, None, &DecodeOptions::default()).map(|(audio, _)| audio.samples)
}

#[test]
fn integer_wavs_of_every_width_decode_to_value_over_two_to_the_bits_minus_one() {
    let dir = tempfile::tempdir().unwrap();
    for bits in [8u16, 16, 24, 32] {
        let full = 1i64 << (bits - 1);
        // Stereo frames (left, right); mono is their mean.
        let values: Vec<i32> = [full - 1, -full, full / 2, 0, -full / 4, full / 4]
            .iter()
            .map(|&v| v as i32)
            .collect();
        let path = dir.path().join(format!("int{bits}.wav"));
        write_wav(&path, spec(2, bits, hound::SampleFormat::Int), &values);
        let mono = decode(&path).unwrap();
        let expected: Vec<f32> = values
            .chunks(2)
            .map(|f| ((f[0] as f64 + f[1] as f64) / 2.0 / full as f64) as f32)
            .collect();
        assert_eq!(mono.len(), 3, "{bits} bits");
        for (got, want) in mono.iter().zip(&expected) {
            assert!((got - want).abs() < 1e-6, "{bits} bits: {got} vs {want}");
        }
    }
}

#[test]
fn float_wav_with_three_channels_is_averaged() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("float.wav");
    write_wav(
        &path,
        spec(3, 32, hound::SampleFormat::Float),
        &[0.3f32, 0.6, -0.3, 1.0, 0.5, 0.0],
    );
    let (audio, report) = load_mono(&path, None, &DecodeOptions::default()).unwrap();
    assert_eq!(
        (
            report.channels,
            report.source_sample_rate,
            report.source_frames
        ),
        (3, 8000, 2)
    );
    assert!((audio.samples[0] - 0.2).abs() < 1e-7 && (audio.samples[1] - 0.5).abs() < 1e-7);
}

fn expect_error(path: &Path, options: DecodeOptions, check: impl Fn(&AudioError) -> bool) {
    match load_mono(path, Some(16_000), &options) {
        Ok(_) => panic!("{}: decoded, expected an error", path.display()),
        Err(error) => {
            assert!(
                check(&error),
                "{}: unexpected error {error:?}",
                path.display()
            );
            // Every message names the file.
            assert!(
                error.to_string().contains(&*path.to_string_lossy()),
                "{error}"
            );
        }
    }
}

#[test]
fn missing_file() {
    let path = PathBuf::from("/nonexistent/song.mp3");
    expect_error(&path, DecodeOptions::default(), |e| {
        matches!(e, AudioError::NotFound { .. })
    });
}

#[test]
fn empty_file() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("empty.mp3");
    std::fs::write(&path, b"").unwrap();
    expect_error(&path, DecodeOptions::default(), |e| {
        matches!(e, AudioError::EmptyFile { .. })
    });
}

#[test]
fn wav_without_samples() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("silent.wav");
    write_wav::<i16>(&path, spec(1, 16, hound::SampleFormat::Int), &[]);
    expect_error(&path, DecodeOptions::default(), |e| {
        matches!(e, AudioError::NoSamples { .. })
    });
}

#[test]
fn text_is_not_audio() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("notes.mp3");
    std::fs::write(
        &path,
        "these are not the samples you are looking for\n".repeat(50),
    )
    .unwrap();
    expect_error(&path, DecodeOptions::default(), |e| {
        matches!(e, AudioError::NotAudio { .. })
    });
    // The probe's own error is kept as the cause (issue 26: causes as `source()`, not only
    // as text), and the message still says it.
    let error = load_mono(&path, Some(16_000), &DecodeOptions::default()).unwrap_err();
    let cause = std::error::Error::source(&error).expect("the probe's error as the source");
    assert!(
        error.to_string().contains(&cause.to_string()),
        "{error} / {cause}"
    );
}

#[test]
fn nan_and_infinity_in_a_float_wav() {
    let dir = tempfile::tempdir().unwrap();
    for (name, bad) in [("nan.wav", f32::NAN), ("inf.wav", f32::INFINITY)] {
        let path = dir.path().join(name);
        write_wav(
            &path,
            spec(2, 32, hound::SampleFormat::Float),
            &[0.1f32, 0.2, 0.3, bad],
        );
        expect_error(&path, DecodeOptions::default(), |e| {
            matches!(
                e,
                AudioError::NonFiniteSample {
                    index: 1,
                    channel: 1,
                    ..
                }
            )
        });
    }
}

/// A valid 16-bit WAV with bytes patched at `offset`.
fn patched_wav(dir: &Path, name: &str, offset: usize, bytes: &[u8]) -> PathBuf {
    let path = dir.join(name);
    write_wav(
        &path,
        spec(1, 16, hound::SampleFormat::Int),
        &[1i16, 2, 3, 4],
    );
    let mut data = std::fs::read(&path).unwrap();
    data[offset..offset + bytes.len()].copy_from_slice(bytes);
    std::fs::write(&path, data).unwrap();
    path
}

#[test]
fn sample_rate_zero() {
    let dir = tempfile::tempdir().unwrap();
    // The fmt chunk's sample rate and byte rate are bytes 24..32 of a canonical WAV.
    let path = patched_wav(dir.path(), "zero_rate.wav", 24, &[0; 8]);
    expect_error(&path, DecodeOptions::default(), |e| {
        matches!(e, AudioError::InvalidSampleRate { rate: 0, .. })
    });
}

#[test]
fn unsupported_codec() {
    let dir = tempfile::tempdir().unwrap();
    // Format tag (bytes 20..22) 0x0055: MPEG layer 3 inside RIFF, which hound does not read.
    let path = patched_wav(dir.path(), "mp3_in_wav.wav", 20, &0x0055u16.to_le_bytes());
    expect_error(&path, DecodeOptions::default(), |e| {
        matches!(e, AudioError::UnsupportedCodec { .. })
    });
}

#[test]
fn an_extensible_wav_with_an_impossible_sample_width_is_refused() {
    // A fuzzed WAVE_FORMAT_EXTENSIBLE file whose valid-bits field says 24 037 bits a sample
    // (hound reports it as the width): refused naming the file and the width, not a panic.
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("wide.wav");
    std::fs::write(
        &path,
        include_bytes!(
            "../../../fuzz/artifacts/audio_decode_features/crash-d0646ba34d5c21fcfa6b40c7df228cbde8fca7ee"
        ),
    )
    .unwrap();
    expect_error(&path, DecodeOptions::default(), |e| {
        matches!(e, AudioError::UnsupportedCodec { detail, .. } if detail.contains("24037-bit"))
            && e.to_string().contains("wide.wav")
    });
}

fn shared_song_copy(dir: &Path, edit: impl FnOnce(&mut Vec<u8>)) -> Option<PathBuf> {
    let song = test_support::songs::song("DANCE_C_2")?;
    let mut bytes = std::fs::read(song).unwrap();
    edit(&mut bytes);
    let path = dir.join("edited.mp3");
    std::fs::write(&path, bytes).unwrap();
    Some(path)
}

#[test]
fn truncated_mp3() {
    let dir = tempfile::tempdir().unwrap();
    // Cut mid-frame: 200 001 bytes of a 128 kb/s MP3 end inside a frame.
    let Some(path) = shared_song_copy(dir.path(), |bytes| bytes.truncate(200_001)) else {
        return;
    };
    for strict in [false, true] {
        expect_error(
            &path,
            DecodeOptions { strict },
            |e| matches!(e, AudioError::Truncated { seconds_decoded, .. } if *seconds_decoded > 1.0),
        );
    }
}

#[test]
fn corrupt_mp3_frame_is_skipped_with_a_warning_unless_strict() {
    let dir = tempfile::tempdir().unwrap();
    let Some(path) = shared_song_copy(dir.path(), |bytes| {
        // Overwrite the bodies of a few frames in the middle (headers start with 0xFFE/0xFFF),
        // keeping each frame header so that the demuxer still finds the frames.
        let middle = bytes.len() / 2;
        let mut corrupted = 0;
        let mut i = middle;
        while corrupted < 8 && i + 400 < bytes.len() {
            if bytes[i] == 0xFF && bytes[i + 1] & 0xE0 == 0xE0 {
                for b in &mut bytes[i + 6..i + 300] {
                    *b = 0xFF;
                }
                corrupted += 1;
                i += 300;
            } else {
                i += 1;
            }
        }
    }) else {
        return;
    };
    let (audio, report) = load_mono(&path, Some(16_000), &DecodeOptions::default()).unwrap();
    assert!(!report.warnings.is_empty(), "no warning for corrupt frames");
    // Skipped packets become silence: the song keeps its length (10 062 444 frames, as
    // libsndfile decodes the intact file) to within one packet of decoder delay.
    assert!(
        report.source_frames.abs_diff(10_062_444) <= 1152,
        "{}",
        report.source_frames
    );
    assert!(
        report.warnings.iter().all(|w| w.seconds > 10.0),
        "{:?}",
        report.warnings
    );
    assert!(audio.duration_seconds() > 100.0);
    expect_error(&path, DecodeOptions { strict: true }, |e| {
        matches!(e, AudioError::CorruptPacket { .. })
    });
    let strict = load_mono(&path, Some(16_000), &DecodeOptions { strict: true }).unwrap_err();
    assert!(
        std::error::Error::source(&strict).is_some(),
        "the decoder's error is the source of {strict}"
    );
}

#[test]
fn zero_target_rate_is_rejected() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("ok.wav");
    write_wav(&path, spec(1, 16, hound::SampleFormat::Int), &[1i16, 2]);
    assert!(matches!(
        load_mono(&path, Some(0), &DecodeOptions::default()),
        Err(AudioError::InvalidParameter {
            name: "sample_rate",
            ..
        })
    ));
}

/// 20 s of a stereo 44.1 kHz chirp with different channels: long enough that a WAV is
/// decoded and resampled in parts on separate threads.
fn long_stereo_chirp() -> Vec<f32> {
    (0..44_100 * 20)
        .flat_map(|n| {
            let t = n as f64 / 44_100.0;
            let left = 0.4 * (2.0 * std::f64::consts::PI * (50.0 + 300.0 * t) * t).sin();
            let right = 0.3 * (2.0 * std::f64::consts::PI * 3_000.0 * t).sin();
            [left as f32, right as f32]
        })
        .collect()
}

#[test]
fn a_long_wav_read_in_parallel_parts_equals_the_streamed_decode() {
    let dir = tempfile::tempdir().unwrap();
    let float_path = dir.path().join("long-float.wav");
    let int_path = dir.path().join("long-int16.wav");
    let samples = long_stereo_chirp();
    write_wav(
        &float_path,
        hound::WavSpec {
            sample_rate: 44_100,
            ..spec(2, 32, hound::SampleFormat::Float)
        },
        &samples,
    );
    let ints: Vec<i16> = samples.iter().map(|&v| (v * 32_767.0) as i16).collect();
    write_wav(
        &int_path,
        hound::WavSpec {
            sample_rate: 44_100,
            ..spec(2, 16, hound::SampleFormat::Int)
        },
        &ints,
    );
    let config = FeatureConfig::default();
    for path in [float_path, int_path] {
        // The reference: one sequential pass, decoding and resampling chunk by chunk.
        let mut stream = StreamResampler::new(44_100, 16_000).unwrap();
        let mut mono = Vec::new();
        decode_mono_chunks(
            &path,
            &DecodeOptions::default(),
            |_| {},
            |chunk| {
                mono.extend_from_slice(chunk);
                stream.push(chunk);
            },
        )
        .unwrap();
        // The mono mix is the channel mean.
        let pairs = if path.ends_with("long-float.wav") {
            samples.clone()
        } else {
            ints.iter().map(|&v| f32::from(v) / 32_768.0).collect()
        };
        for (n, frame) in pairs.chunks(2).enumerate().step_by(997) {
            assert!((mono[n] - (frame[0] + frame[1]) / 2.0).abs() < 1e-7, "{n}");
        }
        let streamed = stream.finish();

        let (audio, report) = load_mono(&path, Some(16_000), &DecodeOptions::default()).unwrap();
        assert_eq!((report.source_frames, report.channels), (44_100 * 20, 2));
        assert_eq!(audio.samples.len(), streamed.len());
        let worst = audio
            .samples
            .iter()
            .zip(&streamed)
            .map(|(a, b)| (a - b).abs())
            .fold(0.0f32, f32::max);
        assert!(worst <= 1e-6, "{}: max difference {worst}", path.display());

        let (features, _) = features_from_file(&path, &config, &DecodeOptions::default()).unwrap();
        assert_eq!(features, stft_features(&audio.samples, &config).unwrap());
    }
}

#[test]
fn nan_late_in_a_long_float_wav_is_reported_at_its_frame() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("late-nan.wav");
    let mut samples = long_stereo_chirp();
    // Frame 700 000 (15.9 s, in the second half), right channel.
    samples[2 * 700_000 + 1] = f32::NAN;
    write_wav(
        &path,
        hound::WavSpec {
            sample_rate: 44_100,
            ..spec(2, 32, hound::SampleFormat::Float)
        },
        &samples,
    );
    expect_error(&path, DecodeOptions::default(), |e| {
        matches!(
            e,
            AudioError::NonFiniteSample {
                index: 700_000,
                channel: 1,
                ..
            }
        )
    });
}

#[test]
fn a_long_wav_cut_short_is_truncated() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("cut.wav");
    let ints: Vec<i16> = long_stereo_chirp()
        .iter()
        .map(|&v| (v * 32_767.0) as i16)
        .collect();
    write_wav(
        &path,
        hound::WavSpec {
            sample_rate: 44_100,
            ..spec(2, 16, hound::SampleFormat::Int)
        },
        &ints,
    );
    // Keep the header (which still declares 20 s) and the first 10 s of samples.
    let bytes = std::fs::read(&path).unwrap();
    std::fs::write(&path, &bytes[..44 + 44_100 * 10 * 4]).unwrap();
    expect_error(
        &path,
        DecodeOptions::default(),
        |e| matches!(e, AudioError::Truncated { seconds_decoded, .. } if *seconds_decoded > 5.0 && *seconds_decoded <= 10.0),
    );
}

#[test]
fn features_written_as_npy_read_back_with_their_shape_and_values() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("feats.npy");
    // More values than one write block (16 384).
    let signal: Vec<f32> = (0..50_000)
        .map(|n| ((n as f32) * 0.37).sin() * 0.5)
        .collect();
    let features = stft_features(&signal, &FeatureConfig::default()).unwrap();
    features.write_npy(&path).unwrap();
    let (shape, values) = test_support::songs::read_npy(&path);
    assert_eq!(shape, [features.frames as u64, features.dim as u64]);
    assert_eq!(values, features.data);
}

/// The head of a song is the whole song's first samples: equal before the asked length less
/// a resampler chunk, decoded only that far, and a file cut short after it is no error.
#[test]
fn the_head_of_an_mp3_is_the_start_of_the_whole_song() {
    let Some(song) = test_support::songs::song("DANCE_C_2") else {
        return;
    };
    let options = DecodeOptions::default();
    let (whole, whole_report) = load_mono(&song, Some(22_050), &options).unwrap();
    let (head, head_report) = load_mono_head(&song, Some(22_050), &options, 30.0).unwrap();
    let used = 29 * 22_050;
    assert!(head.samples.len() >= 30 * 22_050, "{}", head.samples.len());
    assert!(head.samples.len() < 32 * 22_050, "{}", head.samples.len());
    assert_eq!(head.samples[..used], whole.samples[..used]);
    assert!(head_report.source_frames < whole_report.source_frames / 4);
    // A head longer than the song is the whole song.
    let (all, _) = load_mono_head(&song, Some(22_050), &options, 1.0e6).unwrap();
    assert_eq!(all.samples, whole.samples);
    // The end of a truncated file lies beyond the head: not decoded, not an error.
    let dir = tempfile::tempdir().unwrap();
    let cut = shared_song_copy(dir.path(), |bytes| bytes.truncate(bytes.len() / 2)).unwrap();
    assert!(load_mono(&cut, Some(22_050), &options).is_err());
    let (cut_head, _) = load_mono_head(&cut, Some(22_050), &options, 30.0).unwrap();
    assert_eq!(cut_head.samples[..used], whole.samples[..used]);
}

/// A WAV's head is the whole file (it is read in parallel from any position).
#[test]
fn the_head_of_a_wav_is_the_whole_wav() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("tone.wav");
    let samples: Vec<i16> = (0..44_100)
        .map(|n| ((n as f32 * 0.01).sin() * 9000.0) as i16)
        .collect();
    test_support::write_wav_i16(&path, 44_100, 1, &samples);
    let options = DecodeOptions::default();
    let (head, _) = load_mono_head(&path, Some(22_050), &options, 0.1).unwrap();
    assert_eq!(head, load_mono(&path, Some(22_050), &options).unwrap().0);
}
