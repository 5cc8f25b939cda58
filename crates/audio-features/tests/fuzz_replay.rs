//! Replays every saved input of the `audio_decode_features` fuzz target through the target's
//! own check (`fuzz/checks/audio_decode_features.rs`, included below): the seeds in
//! `fuzz/corpus/audio_decode_features/` and the crash inputs saved in
//! `fuzz/artifacts/audio_decode_features/`. So decoding (WAV, MP3, OGG, FLAC) and the features
//! keep passing on every input the fuzzer ever found to fail, in every `cargo test`, without
//! cargo-fuzz. `scripts/fuzz.sh` runs the fuzzer itself.

use std::path::{Path, PathBuf};

#[path = "../../../fuzz/checks/audio_decode_features.rs"]
mod check;

const TARGET: &str = "audio_decode_features";

#[test]
fn every_saved_fuzz_input_passes_the_targets_check() {
    let fuzz = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../fuzz");
    let corpus = inputs(&fuzz.join("corpus").join(TARGET));
    // A wrong path must not pass with nothing to replay.
    assert!(
        !corpus.is_empty(),
        "no seeds in {}",
        fuzz.join("corpus").join(TARGET).display()
    );
    let artifacts = inputs(&fuzz.join("artifacts").join(TARGET));
    let mut failures = Vec::new();
    for path in corpus.iter().chain(&artifacts) {
        let data =
            std::fs::read(path).unwrap_or_else(|error| panic!("{}: {error}", path.display()));
        if let Err(panic) = std::panic::catch_unwind(|| check::check(&data)) {
            let message = panic
                .downcast_ref::<String>()
                .map(String::as_str)
                .or_else(|| panic.downcast_ref::<&str>().copied())
                .unwrap_or("(no message)");
            failures.push(format!("{}: {message}", path.display()));
        }
    }
    assert!(
        failures.is_empty(),
        "{} of {} saved inputs fail the check of {TARGET}:\n{}",
        failures.len(),
        corpus.len() + artifacts.len(),
        failures.join("\n")
    );
}

/// The files of `dir` (none when it does not exist), sorted, hidden files left out.
fn inputs(dir: &Path) -> Vec<PathBuf> {
    let Ok(entries) = std::fs::read_dir(dir) else {
        return Vec::new();
    };
    let mut files: Vec<PathBuf> = entries
        .map(|entry| entry.expect("a readable folder").path())
        .filter(|path| path.is_file())
        .filter(|path| {
            path.file_name()
                .and_then(|name| name.to_str())
                .is_some_and(|name| !name.starts_with('.'))
        })
        .collect();
    files.sort();
    files
}
