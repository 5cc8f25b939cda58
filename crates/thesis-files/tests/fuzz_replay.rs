//! Replays every saved input of the `model_files` fuzz target through the target's own check
//! (`fuzz/checks/model_files.rs`, included below): the seeds in `fuzz/corpus/model_files/`
//! and the crash inputs saved in `fuzz/artifacts/model_files/`. So the readers of a model
//! directory's config, manifest and pointers keep passing on every input the fuzzer ever
//! found to fail, in every `cargo test`, without cargo-fuzz. `scripts/fuzz.sh` runs the
//! fuzzer itself.

#[path = "../../../fuzz/checks/model_files.rs"]
mod check;

#[test]
fn every_saved_fuzz_input_passes_the_targets_check() {
    test_support::replay_fuzz_inputs("model_files", check::check);
}
