//! Fuzz target `model_library`; what it asserts is in `fuzz/checks/model_library.rs`.
#![no_main]

#[path = "../checks/model_library.rs"]
mod check;

libfuzzer_sys::fuzz_target!(|data: &[u8]| check::check(data));
