//! The file pipeline: the built-in model dances to a WAV file, and model directories that do
//! not belong together are refused.

use std::path::Path;

use choreo_model::audio_features::{DecodeOptions, features_from_file};
use choreo_model::bvh::{Bvh, WriteOptions};
use choreo_model::pipeline::feature_config;
use choreo_model::rotations::{DQuat, geodesic_angle};
use choreo_model::{Choreographer, ModelError, default_device};

const SAMPLE_RATE: u32 = 16_000;

/// A two-second tone with clicks, not a whole number of frames long.
fn write_song(path: &Path, samples: usize, pitch_hz: f32) {
    let spec = hound::WavSpec {
        channels: 1,
        sample_rate: SAMPLE_RATE,
        bits_per_sample: 16,
        sample_format: hound::SampleFormat::Int,
    };
    let mut writer = hound::WavWriter::create(path, spec).unwrap();
    for n in 0..samples {
        let t = n as f32 / SAMPLE_RATE as f32;
        let click = if n % 8000 < 200 { 0.5 } else { 0.0 };
        let value = 0.3 * (2.0 * std::f32::consts::PI * pitch_hz * t).sin() + click;
        writer.write_sample((value * 20_000.0) as i16).unwrap();
    }
    writer.finalize().unwrap();
}

#[test]
fn builtin_model_dances_to_a_wav_with_its_skeleton_and_frame_rate() {
    let dir = tempfile::tempdir().unwrap();
    let song = dir.path().join("tone.wav");
    let samples = 2 * SAMPLE_RATE as usize + 123;
    write_song(&song, samples, 440.0);

    let choreographer = Choreographer::builtin().unwrap();
    let fps = choreographer.config().fps;
    assert_eq!(fps, 26.0);
    let motion = choreographer.dance(&song).unwrap();

    // ceil(32123 * 26 / 16000) = ceil(52.2) = 53 frames.
    assert_eq!(motion.motion.frame_count(), 53);
    assert!((motion.motion.frame_time - 1.0 / 26.0).abs() < 1e-12);
    let names: Vec<&str> = motion.skeleton.joint_names();
    assert_eq!(names, choreographer.skeleton().joint_names());

    // Written and read back, the BVH holds the rotations the network generated.
    let path = dir.path().join("dance.bvh");
    motion.save(&path, &WriteOptions::default()).unwrap();
    let reread = Bvh::from_path(&path).unwrap().quaternions();
    let (features, _) =
        features_from_file(&song, &feature_config(fps), &DecodeOptions::default()).unwrap();
    let dance = choreographer.generate(&features.data).unwrap();
    assert_eq!(reread.frame_count, dance.frames);
    let mut worst: f64 = 0.0;
    for frame in 0..dance.frames {
        for (joint, expected) in dance.frame(frame).iter().enumerate() {
            let [x, y, z, w] = reread.get(frame, joint).map(f64::from);
            let found = DQuat::from_xyzw(x, y, z, w);
            assert!((found.length() - 1.0).abs() < 1e-5);
            worst = worst.max(geodesic_angle(found, *expected).to_degrees());
        }
    }
    assert!(
        worst < 0.01,
        "round trip changed a rotation by {worst} degrees"
    );
}

#[test]
fn a_missing_song_is_an_error_naming_it() {
    let choreographer = Choreographer::builtin().unwrap();
    let error = choreographer
        .dance(Path::new("/nonexistent/song.wav"))
        .unwrap_err();
    assert!(matches!(error, ModelError::Audio(_)), "{error:?}");
    assert!(
        error.to_string().contains("/nonexistent/song.wav"),
        "{error}"
    );
}

/// Copies the built-in model into a directory, letting `edit` change one of its files.
fn edited_builtin(edit: impl FnOnce(&Path)) -> tempfile::TempDir {
    let source = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../models/builtin");
    let dir = tempfile::tempdir().unwrap();
    let snapshot = dir.path().join("snapshots/builtin");
    std::fs::create_dir_all(&snapshot).unwrap();
    for entry in std::fs::read_dir(source.join("snapshots/builtin")).unwrap() {
        let entry = entry.unwrap();
        std::fs::copy(entry.path(), snapshot.join(entry.file_name())).unwrap();
    }
    std::fs::copy(source.join("MODEL"), dir.path().join("MODEL")).unwrap();
    edit(&snapshot);
    dir
}

#[test]
fn a_skeleton_with_other_joints_is_refused() {
    let dir = edited_builtin(|snapshot| {
        let path = snapshot.join("skeleton.bvh");
        let text = std::fs::read_to_string(&path).unwrap();
        // Drop one JOINT keyword: the header now has one joint fewer than the weights.
        let edited = text.replacen("JOINT Neck", "End Site", 1);
        assert_ne!(edited, text);
        std::fs::write(&path, edited).unwrap();
    });
    let error = Choreographer::load(dir.path(), &default_device()).unwrap_err();
    assert!(matches!(error, ModelError::Mismatch { .. }), "{error:?}");
    assert!(error.to_string().contains("skeleton.bvh"), "{error}");
}

#[test]
fn a_config_with_another_feature_dimension_is_refused() {
    let dir = edited_builtin(|snapshot| {
        let path = snapshot.join("config.toml");
        let text = std::fs::read_to_string(&path).unwrap();
        let edited = text.replace("input_dim = 755", "input_dim = 754");
        assert_ne!(edited, text);
        std::fs::write(&path, edited).unwrap();
    });
    let error = Choreographer::load(dir.path(), &default_device()).unwrap_err();
    assert!(matches!(error, ModelError::Mismatch { .. }), "{error:?}");
    assert!(error.to_string().contains("normaliser.json"), "{error}");
}

#[test]
fn evaluating_a_data_set_without_training_pairs_is_an_error_not_a_panic() {
    let dir = tempfile::tempdir().unwrap();
    let skeleton = std::fs::read_to_string(
        Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("../../models/builtin/snapshots/builtin/skeleton.bvh"),
    )
    .unwrap();
    // The built-in skeleton with 52 frames of its rest pose, and a 2 s song, in the validation
    // split only: the baselines have no training frames to come from.
    let mut motion =
        Bvh::parse(&format!("{skeleton}MOTION\nFrames: 0\nFrame Time: 0.04\n")).unwrap();
    let channels = motion.skeleton.channel_count();
    motion.motion.frame_time = 1.0 / 26.0;
    motion.motion.values = vec![0.0; 52 * channels];
    motion
        .save(dir.path().join("rest.bvh"), &WriteOptions::default())
        .unwrap();
    write_song(
        &dir.path().join("rest.wav"),
        2 * SAMPLE_RATE as usize,
        440.0,
    );
    std::fs::write(
        dir.path().join("dataset.toml"),
        "[[pair]]\nmotion = \"rest.bvh\"\naudio = \"rest.wav\"\nsplit = \"val\"\n",
    )
    .unwrap();
    let choreographer = Choreographer::builtin().unwrap();
    let error = choreo_model::evaluate_on_dataset(&choreographer, dir.path()).unwrap_err();
    assert!(matches!(error, ModelError::NoData(_)), "{error:?}");
    assert!(error.to_string().contains("training split"), "{error}");
}

#[test]
fn dancing_to_features_equals_dancing_to_the_song() {
    let dir = tempfile::tempdir().unwrap();
    let song = dir.path().join("tone.wav");
    write_song(&song, 40_000, 330.0);
    let choreographer = Choreographer::builtin().unwrap();
    let from_song = choreographer.dance(&song).unwrap();
    let (features, _) =
        features_from_file(&song, &feature_config(26.0), &DecodeOptions::default()).unwrap();
    let from_features = choreographer.dance_to_features(&features.data).unwrap();
    assert_eq!(
        from_song.motion.frame_count(),
        from_features.motion.frame_count()
    );
    assert_eq!(from_song.motion.values, from_features.motion.values);
}
