//! Layouts real exporters produce that the shared files do not all show.

use bvh::rotations::Axis;
use bvh::{Bvh, Channel};

#[test]
fn reads_a_byte_order_mark_crlf_and_lowercase_keywords() {
    let text = "\u{feff}hierarchy\r\nroot Hips {\r\n  offset 1 2 3\r\n  channels 3 xposition YPOSITION Zrotation \r\n  end site\r\n  {\r\n    offset 0 1 0\r\n  }\r\n}\r\nmotion\r\nframes: 1\r\nframe time: 0.5\r\n7 8 9\r\n\r\n\r\n";
    let bvh = Bvh::parse(text).unwrap();
    let hips = &bvh.skeleton.joints[0];
    assert_eq!(hips.name, "Hips");
    assert_eq!(hips.offset.to_array(), [1.0, 2.0, 3.0]);
    assert_eq!(
        hips.channels,
        [
            Channel::Position(Axis::X),
            Channel::Position(Axis::Y),
            Channel::Rotation(Axis::Z)
        ]
    );
    assert_eq!(hips.end_site.map(|end| end.y), Some(1.0));
    assert_eq!(bvh.motion.values, [7.0, 8.0, 9.0]);
    assert_eq!(bvh.motion.frame_time, 0.5);
}

#[test]
fn reads_several_roots_names_with_spaces_and_joints_without_channels() {
    let text = "HIERARCHY
ROOT Left Hand
{
OFFSET 0 0 0
CHANNELS 1 Xrotation
JOINT Thumb Tip
{
OFFSET 1 0 0
}
}
ROOT Prop
{
OFFSET 0 0 0
CHANNELS 2 Yposition Zrotation
}
MOTION
Frames: 2
Frame Time: 0.25
1 2 3
4 5 6";
    let bvh = Bvh::parse(text).unwrap();
    assert_eq!(
        bvh.skeleton.joint_names(),
        ["Left Hand", "Thumb Tip", "Prop"]
    );
    let parents: Vec<_> = bvh
        .skeleton
        .joints
        .iter()
        .map(|joint| joint.parent)
        .collect();
    assert_eq!(parents, [None, Some(0), None]);
    assert!(bvh.skeleton.joints[1].channels.is_empty());
    assert_eq!(bvh.motion.channels, 3);
    assert_eq!(bvh.motion.frame(1), [4.0, 5.0, 6.0]);
}

#[test]
fn reads_frames_that_wrap_over_lines_and_an_empty_motion() {
    let hierarchy =
        "HIERARCHY\nROOT Hips\n{\n\tOFFSET 0 0 0\n\tCHANNELS 3 Xposition Yposition Zposition\n}\n";
    let wrapped = format!("{hierarchy}MOTION\nFrames: 2\nFrame Time: 0.1\n1 2\n3 4\n5\n6");
    assert_eq!(
        Bvh::parse(&wrapped).unwrap().motion.values,
        [1.0, 2.0, 3.0, 4.0, 5.0, 6.0]
    );
    let empty = format!("{hierarchy}MOTION\nFrames: 0\nFrame Time: 0.1");
    let bvh = Bvh::parse(&empty).unwrap();
    assert_eq!(bvh.motion.frame_count(), 0);
    assert!(bvh.motion.values.is_empty());
}

#[test]
fn reads_numbers_the_fast_path_leaves_to_std() {
    // Too many digits, a tiny exponent, a mantissa above 2^53.
    let words = ["0.12345678901234567890123", "1e-300", "-9007199254740993"];
    let hierarchy =
        "HIERARCHY\nROOT Hips\n{\n\tOFFSET 0 0 0\n\tCHANNELS 3 Xposition Yposition Zposition\n}\n";
    let text = format!(
        "{hierarchy}MOTION\nFrames: 1\nFrame Time: 0.1\n{}",
        words.join(" ")
    );
    let expected: Vec<f64> = words.iter().map(|word| word.parse().unwrap()).collect();
    assert_eq!(Bvh::parse(&text).unwrap().motion.values, expected);
}

/// A chain of `depth` joints, each inside the previous one.
fn chain(depth: usize) -> String {
    let mut text = String::from("HIERARCHY\n");
    for index in 0..depth {
        let keyword = if index == 0 { "ROOT" } else { "JOINT" };
        text.push_str(&format!("{keyword} j{index}\n{{\nOFFSET 0 1 0\n"));
    }
    text.push_str(&"}\n".repeat(depth));
    text.push_str("MOTION\nFrames: 0\nFrame Time: 1\n");
    text
}

#[test]
fn deep_nesting_does_not_overflow_the_stack() {
    // The deepest chain allowed parses, writes and reads back; a far deeper one is refused
    // (see tests/bounds.rs) without recursing.
    let depth = bvh::limits::MAX_DEPTH;
    let bvh = Bvh::parse(&chain(depth)).unwrap();
    assert_eq!(bvh.skeleton.joints.len(), depth);
    assert_eq!(bvh.skeleton.joints[depth - 1].parent, Some(depth - 2));
    let written = bvh
        .to_bvh_string(&bvh::WriteOptions { precision: 0 })
        .unwrap();
    assert_eq!(Bvh::parse(&written).unwrap(), bvh);
    assert!(Bvh::parse(&chain(100_000)).is_err());
}
