//! Fuzz target `model_files`; what it asserts is in `fuzz/checks/model_files.rs`.
#![no_main]

#[path = "../checks/model_files.rs"]
mod check;

libfuzzer_sys::fuzz_target!(|data: &[u8]| check::check(data));
