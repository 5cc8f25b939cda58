//! The check of the `bvh_parse_write` fuzz target, shared with the replay test
//! `crates/bvh/tests/fuzz_replay.rs` (both include this file).
//!
//! Any bytes: [`Bvh::parse`] (of the UTF-8 prefix, so that arbitrary bytes reach the parser)
//! and [`Bvh::from_reader`] (the bytes themselves) must return, never panic, and agree. What
//! parses must write with the default [`WriteOptions`] (the parser only accepts what the writer
//! can write) and read back with the same joints (names and channels) and frame count.

use bvh::{Bvh, WriteOptions};

/// Runs the check on one input; panics (with the reason) when an invariant fails.
pub fn check(data: &[u8]) {
    let text = match std::str::from_utf8(data) {
        Ok(text) => text,
        // The valid prefix: arbitrary bytes still exercise the parser.
        Err(error) => std::str::from_utf8(&data[..error.valid_up_to()]).unwrap_or_default(),
    };
    let from_bytes = Bvh::from_reader(data);
    let parsed = Bvh::parse(text);
    if text.len() == data.len() {
        match (&parsed, &from_bytes) {
            (Ok(a), Ok(b)) => assert_eq!(a, b, "parse and from_reader disagree"),
            (Err(_), Err(_)) => {}
            _ => panic!("parse and from_reader disagree on whether the text is a BVH file"),
        }
    } else {
        assert!(
            from_bytes.is_err(),
            "from_reader accepted bytes that are not UTF-8"
        );
    }
    let Ok(bvh) = parsed else {
        return;
    };
    let motion = &bvh.motion;
    assert_eq!(
        motion.channels,
        bvh.skeleton.channel_count(),
        "the motion's channel count is not the skeleton's"
    );
    assert_eq!(
        motion.values.len(),
        motion.frame_count() * motion.channels,
        "the motion's values are not frames x channels"
    );
    let written = bvh
        .to_bvh_string(&WriteOptions::default())
        .unwrap_or_else(|error| panic!("a parsed file does not write: {error}"));
    let read_back = Bvh::parse(&written)
        .unwrap_or_else(|error| panic!("the written file does not parse: {error}\n{written}"));
    assert_eq!(
        read_back.skeleton.joints.len(),
        bvh.skeleton.joints.len(),
        "joint count changed"
    );
    assert_eq!(
        read_back.motion.frame_count(),
        bvh.motion.frame_count(),
        "frame count changed"
    );
    for (a, b) in read_back.skeleton.joints.iter().zip(&bvh.skeleton.joints) {
        assert_eq!(a.name, b.name, "a joint name changed");
        assert_eq!(a.parent, b.parent, "a parent changed");
        assert_eq!(a.channels, b.channels, "a joint's channels changed");
        assert_eq!(
            a.end_site.is_some(),
            b.end_site.is_some(),
            "an end site changed"
        );
    }
}
