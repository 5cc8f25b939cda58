//! The loader pairs motion frame i with the audio slice starting at
//! floor((offset + i / fps) * sample_rate), and caches the features.

use audio_features::{DecodeOptions, FeatureConfig, load_mono, stft_features};
use bvh::rotations::{Axis, DVec3};
use bvh::{Bvh, Channel, Joint, Motion, Skeleton, WriteOptions};
use dataset::{DataSet, LoadOptions, Manifest, ManifestPair, Split};
use std::path::Path;

const OFFSET_S: f64 = 1.3;

/// A 16 kHz chirp of `seconds` seconds, so that every slice has a different spectrum.
fn write_chirp(path: &Path, seconds: f64) {
    let samples = (seconds * 16_000.0) as usize;
    let samples: Vec<i16> = (0..samples)
        .map(|n| {
            let t = n as f64 / 16_000.0;
            let value = (2.0 * std::f64::consts::PI * (200.0 * t + 300.0 * t * t)).sin() * 0.5;
            (value * 32_000.0) as i16
        })
        .collect();
    test_support::write_wav_i16(path, 16_000, 1, &samples);
}

/// A one-joint BVH of `frames` frames at 25 fps that turns about Y.
fn write_motion(path: &Path, frames: usize) {
    let joint = Joint {
        name: "Hips".into(),
        parent: None,
        offset: DVec3::ZERO,
        channels: vec![
            Channel::Position(Axis::X),
            Channel::Position(Axis::Y),
            Channel::Position(Axis::Z),
            Channel::Rotation(Axis::Z),
            Channel::Rotation(Axis::X),
            Channel::Rotation(Axis::Y),
        ],
        end_site: Some(DVec3::Y),
    };
    let values = (0..frames)
        .flat_map(|f| [f as f64, 90.0, 0.0, 0.0, 0.0, f as f64])
        .collect();
    let bvh = Bvh {
        skeleton: Skeleton {
            joints: vec![joint],
        },
        motion: Motion {
            frame_time: 0.04,
            channels: 6,
            values,
        },
    };
    bvh.save(path, &WriteOptions::default()).unwrap();
}

#[test]
fn audio_rows_start_at_the_offset_and_a_second_load_hits_the_cache() {
    let dir = tempfile::tempdir().unwrap();
    write_chirp(&dir.path().join("song.wav"), 6.0);
    // 100 frames at 25 fps = 4 s of motion; the song has 6 - 1.3 = 4.7 s after the offset.
    write_motion(&dir.path().join("dance.bvh"), 100);
    let manifest = Manifest {
        pairs: vec![ManifestPair {
            motion: "dance.bvh".into(),
            audio: "song.wav".into(),
            audio_offset_s: OFFSET_S,
            split: Some(Split::Train),
            style: Some("rumba".into()),
        }],
    };
    manifest.write(&dir.path().join("dataset.toml")).unwrap();

    let cache = dir.path().join("cache");
    let options = LoadOptions {
        cache_dir: Some(cache.clone()),
        ..LoadOptions::default()
    };
    let set = DataSet::open(dir.path()).unwrap();
    assert_eq!(
        set.pairs[0].style.as_deref(),
        Some("rumba"),
        "the manifest's style"
    );
    let first = set.load(&options).unwrap().remove(0);
    assert!(!first.cache_hit);
    assert_eq!(first.frames, 104, "4 s at 26 fps");
    assert_eq!(first.quaternions.frame_count, 104);
    assert_eq!(first.motion.motion.frame_count(), 104);
    assert_eq!(first.audio_features.frames, 104);
    assert_eq!(first.length_mismatch_s(), None);
    assert!(
        first
            .motion
            .motion
            .frames()
            .all(|f| f[..3] == [0.0, 0.0, 0.0]),
        "centred"
    );

    // The direct computation: decode, cut the slice by the formula, one STFT frame set.
    let config = FeatureConfig::default();
    let (audio, _) = load_mono(
        &dir.path().join("song.wav"),
        Some(16_000),
        &DecodeOptions::default(),
    )
    .unwrap();
    for i in [0usize, 1, 13, 50, 103] {
        let start = ((OFFSET_S + i as f64 / 26.0) * 16_000.0).floor() as usize;
        let slice = &audio.samples[start..start + config.slice_len()];
        let expected = stft_features(slice, &config).unwrap();
        let got = first.audio_features.row(i);
        let max = expected.row(0).iter().fold(0.0f32, |m, v| m.max(v.abs()));
        let error = got
            .iter()
            .zip(expected.row(0))
            .fold(0.0f32, |m, (a, b)| m.max((a - b).abs()));
        assert!(error <= 1e-5 * max, "frame {i}: error {error} of {max}");
    }
    // A slice one frame later is different, so the check above can fail.
    assert_ne!(first.audio_features.row(13), first.audio_features.row(14));

    let second = set.load(&options).unwrap().remove(0);
    assert!(second.cache_hit, "second load decodes nothing");
    assert_eq!(second.audio_features, first.audio_features);

    // New content under the same name is a miss.
    write_chirp(&dir.path().join("song.wav"), 5.0);
    let third = set.load(&options).unwrap().remove(0);
    assert!(!third.cache_hit);
}

#[test]
fn a_longer_motion_is_trimmed_to_the_audio_and_reported() {
    let dir = tempfile::tempdir().unwrap();
    write_chirp(&dir.path().join("dance.wav"), 2.0);
    write_motion(&dir.path().join("dance.bvh"), 100); // 4 s
    let options = LoadOptions {
        cache_dir: Some(dir.path().join("cache")),
        ..LoadOptions::default()
    };
    let set = DataSet::open(dir.path()).unwrap();
    assert_eq!(set.pairs[0].audio_offset_s, 0.0, "stem pair layout");
    let pair = set.load(&options).unwrap().remove(0);
    assert_eq!(pair.frames, 52, "2 s at 26 fps");
    assert_eq!(pair.quaternions.frame_count, 52);
    let mismatch = pair.length_mismatch_s().unwrap();
    assert!((mismatch - 2.0).abs() < 0.05, "{mismatch}");
}
