//! The check of the `model_files` fuzz target, shared with the replay test
//! `crates/thesis-files/tests/fuzz_replay.rs` (both include this file).
//!
//! Any bytes (the UTF-8 prefix, so that arbitrary bytes reach the parsers) as the text of each
//! of a thesis model directory's own files, parsed by `thesis-files` (the readers the model
//! loader, the CLI's `--config` and Python use). None may panic, and:
//! - `config.toml`, both as a partial `--config` file laid over the defaults
//!   ([`ChoreoConfig::from_toml_str`]) and as a model's complete file
//!   ([`ChoreoConfig::from_model_file_text`]): what is accepted validates, and writes back as
//!   TOML that reads back to the same configuration;
//! - `manifest.json` ([`Manifest::parse`]): what is accepted names only a snapshot's own files,
//!   every required one among them, and round-trips through [`Manifest::to_json`];
//! - a `MODEL`/`CHECKPOINT` pointer ([`snapshot_name`]): what is accepted is one plain name,
//!   which stays inside `snapshots/` when joined to it;
//! - every error message is short: a planted file is never quoted whole.

use std::path::{Component, Path};

use thesis_files::{
    ChoreoConfig, MAX_FPS, Manifest, REQUIRED_FILES, SNAPSHOT_FILES, SNAPSHOTS, snapshot_name,
};

/// Runs the check on one input; panics (with the reason) when an invariant fails.
pub fn check(data: &[u8]) {
    let text = match std::str::from_utf8(data) {
        Ok(text) => text,
        Err(error) => std::str::from_utf8(&data[..error.valid_up_to()]).unwrap_or_default(),
    };
    check_config(text);
    check_manifest(text);
    check_pointer(text);
}

/// Error messages quote at most a short token of the input, plus their own words, however
/// long the input (a parser's picture of a 1 GB line must not become the message).
fn assert_short(message: &str, text: &str) {
    assert!(!message.is_empty(), "an empty error message");
    assert!(
        message.len() <= 1200,
        "a {} byte error message for a {} byte input: {message}",
        message.len(),
        text.len()
    );
}

fn check_config(text: &str) {
    let results = [
        (
            "--config",
            ChoreoConfig::from_toml_str(text).map_err(|e| e.to_string()),
        ),
        (
            "config.toml",
            ChoreoConfig::from_model_file_text(text).map_err(|e| e.to_string()),
        ),
    ];
    for (reader, result) in results {
        let config = match result {
            Ok(config) => config,
            Err(message) => {
                assert_short(&message, text);
                continue;
            }
        };
        config
            .validate()
            .unwrap_or_else(|error| panic!("{reader}: accepted, then invalid: {error}"));
        assert!(
            config.fps > 0.0 && config.fps <= MAX_FPS,
            "{reader}: fps {}",
            config.fps
        );
        let written = config
            .to_toml()
            .unwrap_or_else(|error| panic!("{reader}: cannot write it back: {error}"));
        let read_back = ChoreoConfig::from_model_file_text(&written).unwrap_or_else(|error| {
            panic!("{reader}: the written file does not read: {error}\n{written}")
        });
        assert_eq!(
            read_back, config,
            "{reader}: changed on a round trip:\n{written}"
        );
        // A complete file laid over the defaults is itself.
        assert_eq!(
            ChoreoConfig::from_toml_str(&written).ok().as_ref(),
            Some(&config),
            "{reader}: the written file read as --config differs:\n{written}"
        );
    }
}

fn check_manifest(text: &str) {
    let manifest = match Manifest::parse(text) {
        Ok(manifest) => manifest,
        Err(error) => return assert_short(&error.to_string(), text),
    };
    for file in manifest.files.keys() {
        assert!(
            SNAPSHOT_FILES.contains(&file.as_str()),
            "accepted the file {file:?}"
        );
    }
    for file in REQUIRED_FILES {
        assert!(manifest.files.contains_key(file), "accepted without {file}");
    }
    let written = manifest
        .to_json()
        .expect("an accepted manifest writes back");
    assert_eq!(
        Manifest::parse(&written).ok(),
        Some(manifest),
        "changed on a round trip"
    );
}

fn check_pointer(text: &str) {
    let name = match snapshot_name(text) {
        Ok(name) => name,
        Err(error) => return assert_short(&error.to_string(), text),
    };
    let joined = Path::new(SNAPSHOTS).join(name);
    let components: Vec<Component> = joined.components().collect();
    assert!(
        matches!(components[..], [Component::Normal(_), Component::Normal(_)]),
        "the pointer {name:?} leaves {SNAPSHOTS}/: {joined:?}"
    );
    assert_eq!(joined.parent(), Some(Path::new(SNAPSHOTS)), "{name:?}");
}
