//! Replays every saved input of the `dataset_manifest` fuzz target through the target's own
//! check (`fuzz/checks/dataset_manifest.rs`, included below): the seeds in
//! `fuzz/corpus/dataset_manifest/` and the crash inputs saved in
//! `fuzz/artifacts/dataset_manifest/`. So the `dataset.toml` parser keeps passing on every
//! input the fuzzer ever found to fail, in every `cargo test`, without cargo-fuzz.
//! `scripts/fuzz.sh` runs the fuzzer itself.

#[path = "../../../fuzz/checks/dataset_manifest.rs"]
mod check;

#[test]
fn every_saved_fuzz_input_passes_the_targets_check() {
    test_support::replay_fuzz_inputs("dataset_manifest", check::check);
}
