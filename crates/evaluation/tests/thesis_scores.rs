//! The thesis's evaluation on a data set (`thesis_scores`): a data set the baselines cannot be
//! made from is an error, not a panic.

use std::path::Path;

use bvh::{Bvh, WriteOptions};
use choreo_evaluation::EvalError;
use choreo_evaluation::thesis_scores::evaluate_on_dataset;
use thesis_lstm::{ThesisNetwork, default_device};

const SAMPLE_RATE: u32 = 16_000;

/// The repository's built-in model (the facade embeds these same files in the binary).
fn builtin() -> ThesisNetwork {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../models/builtin");
    ThesisNetwork::load(dir, &default_device()).unwrap()
}

/// A two-second tone with clicks, not a whole number of frames long.
fn write_song(path: &Path, samples: usize, pitch_hz: f32) {
    let samples: Vec<i16> = (0..samples)
        .map(|n| {
            let t = n as f32 / SAMPLE_RATE as f32;
            let click = if n % 8000 < 200 { 0.5 } else { 0.0 };
            let value = 0.3 * (2.0 * std::f32::consts::PI * pitch_hz * t).sin() + click;
            (value * 20_000.0) as i16
        })
        .collect();
    test_support::write_wav_i16(path, SAMPLE_RATE, 1, &samples);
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
    let choreographer = builtin();
    let error = evaluate_on_dataset(&choreographer, dir.path()).unwrap_err();
    assert!(matches!(error, EvalError::NoData(_)), "{error:?}");
    assert!(error.to_string().contains("training split"), "{error}");
}
