//! Fuzz target `audio_decode_features`; what it asserts is in `fuzz/checks/audio_decode_features.rs`.
#![no_main]

#[path = "../checks/audio_decode_features.rs"]
mod check;

libfuzzer_sys::fuzz_target!(|data: &[u8]| check::check(data));
