//! Replays every saved input of the `bvh_parse_write` fuzz target through the target's own
//! check (`fuzz/checks/bvh_parse_write.rs`, included below): the seeds in
//! `fuzz/corpus/bvh_parse_write/` and the crash inputs saved in
//! `fuzz/artifacts/bvh_parse_write/`. So `Bvh::parse`, `Bvh::from_reader` and the writer keep
//! passing on every input the fuzzer ever found to fail, in every `cargo test`, without
//! cargo-fuzz. `scripts/fuzz.sh` runs the fuzzer itself.

#[path = "../../../fuzz/checks/bvh_parse_write.rs"]
mod check;

#[test]
fn every_saved_fuzz_input_passes_the_targets_check() {
    test_support::replay_fuzz_inputs("bvh_parse_write", check::check);
}
