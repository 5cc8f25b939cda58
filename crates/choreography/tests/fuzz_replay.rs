//! Replays every saved input of the `model_library` fuzz target through the target's own check
//! (`fuzz/checks/model_library.rs`, included below): the seeds in `fuzz/corpus/model_library/`
//! and the crash inputs saved in `fuzz/artifacts/model_library/`. So loading a choreography
//! model directory keeps passing on every input the fuzzer ever found to fail, in every
//! `cargo test`, without cargo-fuzz. `scripts/fuzz.sh` runs the fuzzer itself.

#[path = "../../../fuzz/checks/model_library.rs"]
mod check;

#[test]
fn every_saved_fuzz_input_passes_the_targets_check() {
    test_support::replay_fuzz_inputs("model_library", check::check);
}
