//! Fuzz target `bvh_parse_write`; what it asserts is in `fuzz/checks/bvh_parse_write.rs`.
#![no_main]

#[path = "../checks/bvh_parse_write.rs"]
mod check;

libfuzzer_sys::fuzz_target!(|data: &[u8]| check::check(data));
