//! Fuzz target `dataset_manifest`; what it asserts is in `fuzz/checks/dataset_manifest.rs`.
#![no_main]

#[path = "../checks/dataset_manifest.rs"]
mod check;

libfuzzer_sys::fuzz_target!(|data: &[u8]| check::check(data));
