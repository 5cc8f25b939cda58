//! The writer's layout, its refusals, and random skeletons and motions that come back from
//! `write` then `parse` exactly.

use bvh::rotations::{Axis, DVec3};
use bvh::{Bvh, BvhErrorKind, Channel, Joint, Motion, Skeleton, WriteOptions};
use proptest::prelude::*;

fn joint(name: &str, parent: Option<usize>, offset: [f64; 3], channels: &[Channel]) -> Joint {
    Joint {
        name: name.to_string(),
        parent,
        offset: DVec3::from_array(offset),
        channels: channels.to_vec(),
        end_site: None,
    }
}

/// Hips (6 channels) with two children, the first of which ends in an End Site.
fn small_bvh() -> Bvh {
    use Axis::{X, Y, Z};
    let mut spine = joint(
        "mixamorig:Spine",
        Some(0),
        [0.0, 10.5, -0.25],
        &[
            Channel::Rotation(Z),
            Channel::Rotation(X),
            Channel::Rotation(Y),
        ],
    );
    spine.end_site = Some(DVec3::new(0.0, 5.0, 0.0));
    let hips = joint(
        "Hips",
        None,
        [1.0, 2.0, 3.0],
        &[
            Channel::Position(X),
            Channel::Position(Y),
            Channel::Position(Z),
            Channel::Rotation(Y),
            Channel::Rotation(X),
            Channel::Rotation(Z),
        ],
    );
    let leg = joint(
        "Left Leg",
        Some(0),
        [2.0, 0.0, 0.0],
        &[Channel::Rotation(X)],
    );
    Bvh {
        skeleton: Skeleton {
            joints: vec![hips, spine, leg],
        },
        motion: Motion {
            frame_time: 1.0 / 30.0,
            channels: 10,
            values: (0..20).map(|value| value as f64 * 0.5 - 4.0).collect(),
        },
    }
}

#[test]
fn writes_the_standard_layout() {
    let expected = "\
HIERARCHY
ROOT Hips
{
\tOFFSET 1.000 2.000 3.000
\tCHANNELS 6 Xposition Yposition Zposition Yrotation Xrotation Zrotation
\tJOINT mixamorig:Spine
\t{
\t\tOFFSET 0.000 10.500 -0.250
\t\tCHANNELS 3 Zrotation Xrotation Yrotation
\t\tEnd Site
\t\t{
\t\t\tOFFSET 0.000 5.000 0.000
\t\t}
\t}
\tJOINT Left Leg
\t{
\t\tOFFSET 2.000 0.000 0.000
\t\tCHANNELS 1 Xrotation
\t}
}
MOTION
Frames: 2
Frame Time: 0.03333333333333333
-4.000 -3.500 -3.000 -2.500 -2.000 -1.500 -1.000 -0.500 0.000 0.500
1.000 1.500 2.000 2.500 3.000 3.500 4.000 4.500 5.000 5.500
";
    let text = small_bvh()
        .to_bvh_string(&WriteOptions { precision: 3 })
        .unwrap();
    assert_eq!(text, expected);
    assert_eq!(Bvh::parse(&text).unwrap(), small_bvh());
}

#[test]
fn write_and_to_bvh_string_agree() {
    let mut bytes = Vec::new();
    small_bvh()
        .write(&mut bytes, &WriteOptions::default())
        .unwrap();
    let text = small_bvh().to_bvh_string(&WriteOptions::default()).unwrap();
    assert_eq!(String::from_utf8(bytes).unwrap(), text);
}

#[test]
fn joints_out_of_depth_first_order_are_written_with_their_values() {
    // Chest (index 3) belongs under Spine (index 1), before Leg: the file order is Hips,
    // Spine, Chest, Leg, and the values must move with their joints.
    let joints = vec![
        joint("Hips", None, [0.0; 3], &[Channel::Position(Axis::X)]),
        joint("Spine", Some(0), [0.0; 3], &[Channel::Rotation(Axis::Y)]),
        joint("Leg", Some(0), [0.0; 3], &[Channel::Rotation(Axis::X)]),
        joint("Chest", Some(1), [0.0; 3], &[Channel::Rotation(Axis::Z)]),
    ];
    let bvh = Bvh {
        skeleton: Skeleton { joints },
        motion: Motion {
            frame_time: 0.5,
            channels: 4,
            values: vec![1.0, 2.0, 3.0, 4.0],
        },
    };
    let read = Bvh::parse(&bvh.to_bvh_string(&WriteOptions::default()).unwrap()).unwrap();
    assert_eq!(
        read.skeleton.joint_names(),
        ["Hips", "Spine", "Chest", "Leg"]
    );
    assert_eq!(read.motion.values, [1.0, 2.0, 4.0, 3.0]);
}

#[test]
fn a_joint_without_channels_gets_a_channels_0_line() {
    let mut bvh = small_bvh();
    bvh.skeleton.joints[2].channels.clear();
    bvh.motion.channels = 9;
    bvh.motion.values.truncate(18);
    let text = bvh.to_bvh_string(&WriteOptions::default()).unwrap();
    assert!(text.contains(
        "\tJOINT Left Leg\n\t{\n\t\tOFFSET 2.000000 0.000000 0.000000\n\t\tCHANNELS 0\n\t}\n"
    ));
    assert_eq!(Bvh::parse(&text).unwrap(), bvh);
}

#[test]
fn refuses_to_write_what_would_not_read_back() {
    let refused = |edit: &dyn Fn(&mut Bvh)| {
        let mut bvh = small_bvh();
        edit(&mut bvh);
        let error = bvh.to_bvh_string(&WriteOptions::default()).unwrap_err();
        assert_eq!(error.line(), None);
        error
    };
    let error = refused(&|bvh| {
        bvh.motion.values.pop();
    });
    assert!(matches!(
        error.kind(),
        BvhErrorKind::InconsistentMotion {
            skeleton_channels: 10,
            motion_channels: 10,
            values: 19
        }
    ));
    let error = refused(&|bvh| bvh.motion.channels = 9);
    assert!(matches!(
        error.kind(),
        BvhErrorKind::InconsistentMotion { .. }
    ));
    let error = refused(&|bvh| bvh.motion.values[13] = f64::NAN);
    assert!(matches!(
        error.kind(),
        BvhErrorKind::NonFiniteValue {
            frame: 1,
            channel: 3,
            ..
        }
    ));
    let error = refused(&|bvh| bvh.motion.frame_time = 0.0);
    assert!(matches!(
        error.kind(),
        BvhErrorKind::InvalidFrameTime { .. }
    ));
    for name in ["", "Hips", " Leg", "a\nb", "a{"] {
        let error = refused(&|bvh| bvh.skeleton.joints[2].name = name.to_string());
        assert!(
            matches!(error.kind(), BvhErrorKind::UnwritableJointName { .. }),
            "{name:?}"
        );
    }
    let error = refused(&|bvh| bvh.skeleton.joints[1].end_site = Some(DVec3::NAN));
    assert!(
        matches!(error.kind(), BvhErrorKind::NonFiniteOffset { joint } if joint == "mixamorig:Spine")
    );
    let error = refused(&|bvh| bvh.skeleton.joints[1].parent = Some(2));
    assert!(matches!(
        error.kind(),
        BvhErrorKind::ParentAfterChild { .. }
    ));
}

/// Channel values that 6 decimals write exactly: whole millionths.
fn millionths(range: std::ops::Range<i64>) -> impl Strategy<Value = f64> {
    range.prop_map(|millionths| millionths as f64 / 1e6)
}

fn channel() -> impl Strategy<Value = Channel> {
    (any::<bool>(), 0..3usize).prop_map(|(position, axis)| {
        let axis = [Axis::X, Axis::Y, Axis::Z][axis];
        if position {
            Channel::Position(axis)
        } else {
            Channel::Rotation(axis)
        }
    })
}

/// One joint before it is placed: how many levels to climb from the previous joint to find
/// its parent (past the top: a new root), and its contents.
type JointPlan = (usize, String, [f64; 3], Vec<Channel>, Option<[f64; 3]>);

fn joint_plan() -> impl Strategy<Value = JointPlan> {
    (
        0..4usize,
        "[A-Za-z0-9_:]{1,10}",
        std::array::from_fn(|_| millionths(-10_000_000_000..10_000_000_000)),
        prop::collection::vec(channel(), 0..=6),
        prop::option::of(std::array::from_fn(|_| millionths(-1_000_000..1_000_000))),
    )
}

/// Joints in depth-first order: each one's parent is on the path to the previous joint.
fn place_joints(plans: Vec<JointPlan>) -> Vec<Joint> {
    let mut joints: Vec<Joint> = Vec::new();
    for (index, (climb, name, offset, channels, end_site)) in plans.into_iter().enumerate() {
        let mut parent = index.checked_sub(1);
        for _ in 0..climb {
            parent = parent.and_then(|parent| joints[parent].parent);
        }
        joints.push(Joint {
            // '#' is not in the random names, so the suffix keeps names unique.
            name: format!("{name}#{index}"),
            parent,
            offset: DVec3::from_array(offset),
            channels,
            end_site: end_site.map(DVec3::from_array),
        });
    }
    joints
}

fn random_bvh() -> impl Strategy<Value = Bvh> {
    (
        prop::collection::vec(joint_plan(), 1..12),
        0..6usize,
        1e-4f64..1.0,
    )
        .prop_flat_map(|(plans, frames, frame_time)| {
            let joints = place_joints(plans);
            let channels: usize = joints.iter().map(|joint| joint.channels.len()).sum();
            let values =
                prop::collection::vec(millionths(-1_000_000_000..1_000_000_000), frames * channels);
            (Just(joints), Just(channels), values, Just(frame_time))
        })
        .prop_map(|(joints, channels, values, frame_time)| Bvh {
            skeleton: Skeleton { joints },
            motion: Motion {
                frame_time,
                channels,
                values,
            },
        })
}

proptest! {
    #[test]
    fn random_files_come_back_exactly(original in random_bvh()) {
        let text = original.to_bvh_string(&WriteOptions::default()).unwrap();
        let parsed = Bvh::parse(&text).map_err(|error| TestCaseError::fail(format!("{error}\n{text}")))?;
        prop_assert_eq!(parsed, original);
    }

    #[test]
    fn parsing_any_text_never_panics(text in "(HIERARCHY|ROOT|JOINT|End Site|OFFSET|CHANNELS|MOTION|Frames:|Frame Time:|[{}]|Xrotation|[ \t\r\n]|-?[0-9.e]{1,4}|[a-z:]{1,3})*") {
        let _ = Bvh::parse(&text);
    }

    #[test]
    fn cutting_a_valid_file_anywhere_gives_an_error_not_a_panic(cut in 0usize..600) {
        let text = small_bvh().to_bvh_string(&WriteOptions::default()).unwrap();
        let cut = cut.min(text.len());
        match Bvh::parse(&text[..cut]) {
            // Only the last number may lose digits and still read.
            Ok(_) => prop_assert!(cut > text.trim_end().rfind(' ').unwrap()),
            Err(error) => {
                let line = error.line().unwrap();
                prop_assert!((1..=text[..cut].lines().count().max(1)).contains(&line), "{}", error);
            }
        }
    }
}
