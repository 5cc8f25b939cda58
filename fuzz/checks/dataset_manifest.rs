//! The check of the `dataset_manifest` fuzz target, shared with the replay test
//! `crates/dataset/tests/fuzz_replay.rs` (both include this file).
//!
//! Any bytes (the UTF-8 prefix, so that arbitrary bytes reach the parser) as the text of a
//! `dataset.toml`: [`Manifest::from_toml`] must return, never panic (its error, with the line,
//! must format). What parses must have only finite offsets, serialise with
//! [`Manifest::to_toml`] and parse back to the same manifest.

use dataset::Manifest;
use std::path::Path;

/// Runs the check on one input; panics (with the reason) when an invariant fails.
pub fn check(data: &[u8]) {
    let text = match std::str::from_utf8(data) {
        Ok(text) => text,
        Err(error) => std::str::from_utf8(&data[..error.valid_up_to()]).unwrap_or_default(),
    };
    let path = Path::new("fuzz/dataset.toml");
    let manifest = match Manifest::from_toml(text, path) {
        Ok(manifest) => manifest,
        Err(error) => {
            let message = error.to_string();
            assert!(
                message.contains("dataset.toml"),
                "the error does not name the file: {message}"
            );
            return;
        }
    };
    for pair in &manifest.pairs {
        assert!(
            pair.audio_offset_s.is_finite(),
            "a non-finite offset parsed"
        );
    }
    let written = manifest.to_toml();
    let read_back = Manifest::from_toml(&written, path)
        .unwrap_or_else(|error| panic!("the written manifest does not parse: {error}\n{written}"));
    assert_eq!(
        read_back, manifest,
        "the manifest changed on a round trip:\n{written}"
    );
}
