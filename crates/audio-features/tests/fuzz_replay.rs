//! Replays every saved input of the `audio_decode_features` fuzz target through the target's
//! own check (`fuzz/checks/audio_decode_features.rs`, included below): the seeds in
//! `fuzz/corpus/audio_decode_features/` and the crash inputs saved in
//! `fuzz/artifacts/audio_decode_features/`. So decoding (WAV, MP3, OGG, FLAC) and the features
//! keep passing on every input the fuzzer ever found to fail, in every `cargo test`, without
//! cargo-fuzz. `scripts/fuzz.sh` runs the fuzzer itself.

#[path = "../../../fuzz/checks/audio_decode_features.rs"]
mod check;

#[test]
fn every_saved_fuzz_input_passes_the_targets_check() {
    test_support::replay_fuzz_inputs("audio_decode_features", check::check);
}
