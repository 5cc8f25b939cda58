//! The check of the `audio_decode_features` fuzz target, shared with the replay test
//! `crates/audio-features/tests/fuzz_replay.rs` (both include this file).
//!
//! Any bytes, written to a file without an extension (the container is found from the
//! content): [`decode_mono_chunks`] (WAV, MP3, OGG/Vorbis, FLAC; lenient) must return, never
//! panic, and what it decodes must keep its documented bounds: the format is announced once,
//! before any samples, with a rate within [`MIN_SAMPLE_RATE`]..=[`MAX_SAMPLE_RATE`] and at
//! least one channel; every sample is finite and within ±[`MAX_SAMPLE_MAGNITUDE`]; the report
//! counts exactly the frames delivered. For what decodes (up to [`MAX_FEATURE_FRAMES`]
//! frames, to keep one input's work small), [`stft_features`] at the source rate and the
//! whole [`features_from_file`] pipeline (resampling to 16 kHz) must succeed with a full,
//! finite matrix, and the pipeline must report the same decode.

use audio_features::{
    DecodeOptions, FeatureConfig, Features, MAX_SAMPLE_MAGNITUDE, MAX_SAMPLE_RATE, MIN_SAMPLE_RATE,
    StreamInfo, decode_mono_chunks, features_from_file, stft_features,
};
use std::cell::Cell;
use std::path::PathBuf;

/// Decoded inputs longer than this many frames are only decoded, not turned into features:
/// features are linear in the length and the property does not need long signals.
pub const MAX_FEATURE_FRAMES: usize = 1 << 22;

/// Runs the check on one input; panics (with the reason) when an invariant fails.
pub fn check(data: &[u8]) {
    let file = TempInput::new(data);
    let path = file.path.as_path();
    let options = DecodeOptions::default();
    let mut info: Option<StreamInfo> = None;
    let starts = Cell::new(0usize);
    let mut samples: Vec<f32> = Vec::new();
    let mut delivered = 0u64;
    let decoded = decode_mono_chunks(
        path,
        &options,
        |start| {
            starts.set(starts.get() + 1);
            info = Some(start);
        },
        |chunk| {
            assert_eq!(starts.get(), 1, "samples before the format was announced");
            for (offset, &value) in chunk.iter().enumerate() {
                assert!(
                    value.is_finite() && value.abs() <= MAX_SAMPLE_MAGNITUDE,
                    "sample {} is {value}",
                    delivered + offset as u64
                );
            }
            delivered += chunk.len() as u64;
            if samples.len() + chunk.len() <= MAX_FEATURE_FRAMES {
                samples.extend_from_slice(chunk);
            }
        },
    );
    assert!(
        starts.get() <= 1,
        "the format was announced {} times",
        starts.get()
    );
    let report = match decoded {
        Ok(report) => report,
        Err(error) => {
            let _ = error.to_string();
            return;
        }
    };
    let info = info.expect("a decode succeeded without announcing the format");
    assert!(
        (MIN_SAMPLE_RATE..=MAX_SAMPLE_RATE).contains(&info.sample_rate),
        "sample rate {} out of bounds",
        info.sample_rate
    );
    assert!(info.channels > 0, "no channels");
    assert_eq!(report.source_sample_rate, info.sample_rate, "reported rate");
    assert_eq!(report.channels, info.channels, "reported channels");
    assert_eq!(report.source_frames, delivered, "reported frame count");
    assert!(delivered > 0, "a decode succeeded without samples");
    for warning in &report.warnings {
        assert!(warning.seconds.is_finite() && warning.seconds >= 0.0);
    }
    if delivered > MAX_FEATURE_FRAMES as u64 {
        return;
    }

    let source_config = FeatureConfig {
        sample_rate: info.sample_rate,
        ..FeatureConfig::default()
    };
    let features = stft_features(&samples, &source_config)
        .unwrap_or_else(|error| panic!("no features at the source rate: {error}"));
    assert_eq!(features.frames, source_config.frame_count(samples.len()));
    check_matrix(&features, &source_config, "stft_features");

    let config = FeatureConfig::default();
    let (features, pipeline_report) = features_from_file(path, &config, &options)
        .unwrap_or_else(|error| panic!("features_from_file failed on a decodable file: {error}"));
    check_matrix(&features, &config, "features_from_file");
    assert_eq!(pipeline_report, report, "the pipeline decoded differently");
}

fn check_matrix(features: &Features, config: &FeatureConfig, what: &str) {
    assert_eq!(features.dim, config.dim(), "{what}: dim");
    assert_eq!(
        features.data.len(),
        features.frames * features.dim,
        "{what}: matrix size"
    );
    if let Some(index) = features.data.iter().position(|value| !value.is_finite()) {
        panic!("{what}: value {index} is {}", features.data[index]);
    }
}

/// The input as a file, removed when dropped; one name per process and input.
struct TempInput {
    path: PathBuf,
}

impl TempInput {
    fn new(data: &[u8]) -> TempInput {
        thread_local! {
            static COUNTER: Cell<u64> = const { Cell::new(0) };
        }
        let n = COUNTER.with(|counter| {
            counter.set(counter.get() + 1);
            counter.get()
        });
        let path = std::env::temp_dir().join(format!(
            "choreo-fuzz-audio-{}-{:?}-{n}",
            std::process::id(),
            std::thread::current().id()
        ));
        std::fs::write(&path, data).expect("cannot write the input to a temporary file");
        TempInput { path }
    }
}

impl Drop for TempInput {
    fn drop(&mut self) {
        let _ = std::fs::remove_file(&self.path);
    }
}
