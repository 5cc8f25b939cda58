//! Decoding: every WAV sample format against the values written, channel averaging, and
//! each bad input of issue 7 with the error it must give.

mod common;

use audio_features::{AudioError, DecodeOptions, load_mono};
use std::path::{Path, PathBuf};

fn write_wav<S: hound::Sample + Copy>(path: &Path, spec: hound::WavSpec, samples: &[S]) {
    let mut writer = hound::WavWriter::create(path, spec).unwrap();
    for &sample in samples {
        writer.write_sample(sample).unwrap();
    }
    writer.finalize().unwrap();
}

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

fn shared_song_copy(dir: &Path, edit: impl FnOnce(&mut Vec<u8>)) -> Option<PathBuf> {
    let song = common::song("DANCE_C_2")?;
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
