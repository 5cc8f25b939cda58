//! Motion operations: forward kinematics, rotation order, resampling, centring, quaternion
//! features and joint edits, on hand-built skeletons (analytic answers) and on the shared files.

use test_support::bvh_files as shared_files;

use bvh::rotations::{Axis, DQuat, DVec3, EulerOrder, geodesic_angle};
use bvh::{Bvh, Channel, EditError, Joint, Motion, Quaternions, Skeleton};
use std::collections::HashMap;
use std::f64::consts::FRAC_1_SQRT_2;
use std::path::Path;

const POSITION_TOLERANCE: f64 = 1e-3;

fn joint(name: &str, parent: Option<usize>, offset: [f64; 3], channels: &[Channel]) -> Joint {
    Joint {
        name: name.to_string(),
        parent,
        offset: DVec3::from_array(offset),
        channels: channels.to_vec(),
        end_site: None,
    }
}

fn position_channels() -> [Channel; 3] {
    [Axis::X, Axis::Y, Axis::Z].map(Channel::Position)
}

fn rotation_channels(order: EulerOrder) -> [Channel; 3] {
    order.axes().map(Channel::Rotation)
}

/// root (6 channels, ZXY) -> spine (ZXY) -> head (end site); root -> leg (XYZ) -> foot (ZYX).
fn small_skeleton() -> Skeleton {
    let root_channels: Vec<Channel> = position_channels()
        .into_iter()
        .chain(rotation_channels(EulerOrder::ZXY))
        .collect();
    let mut head = joint(
        "head",
        Some(1),
        [0.0, 2.0, 0.0],
        &rotation_channels(EulerOrder::ZXY),
    );
    head.end_site = Some(DVec3::new(0.0, 0.5, 0.0));
    let mut foot = joint(
        "foot",
        Some(3),
        [0.0, -2.0, 0.0],
        &rotation_channels(EulerOrder::ZYX),
    );
    foot.end_site = Some(DVec3::new(0.0, 0.0, 0.3));
    Skeleton {
        joints: vec![
            joint("root", None, [0.0, 1.0, 0.0], &root_channels),
            joint(
                "spine",
                Some(0),
                [0.0, 1.0, 0.0],
                &rotation_channels(EulerOrder::ZXY),
            ),
            head,
            joint(
                "leg",
                Some(0),
                [0.5, 0.0, 0.0],
                &rotation_channels(EulerOrder::XYZ),
            ),
            foot,
        ],
    }
}

/// `frames` frames of smooth motion with large angles, for `small_skeleton`.
fn small_motion(frames: usize) -> Bvh {
    let skeleton = small_skeleton();
    let channels = skeleton.channel_count();
    let mut values = Vec::with_capacity(frames * channels);
    for frame in 0..frames {
        let t = frame as f64 * 0.1;
        for channel in 0..channels {
            let value = if channel < 3 {
                10.0 * (t + channel as f64).sin()
            } else {
                170.0 * (0.7 * t + 0.4 * channel as f64).sin()
            };
            values.push(value);
        }
    }
    Bvh {
        skeleton,
        motion: Motion {
            frame_time: 0.1,
            channels,
            values,
        },
    }
}

fn load(path: &Path) -> Bvh {
    Bvh::from_path(path).unwrap_or_else(|error| panic!("{error}"))
}

/// The largest distance between corresponding world positions of all points and frames.
fn max_position_difference(a: &Bvh, b: &Bvh) -> f64 {
    let (a, b) = (a.world_positions(), b.world_positions());
    assert_eq!(a.positions.len(), b.positions.len());
    a.positions
        .iter()
        .zip(&b.positions)
        .map(|(p, q)| p.distance(*q))
        .fold(0.0, f64::max)
}

fn close(a: DVec3, b: DVec3) -> bool {
    a.distance(b) < 1e-9
}

#[test]
fn forward_kinematics_adds_position_channels_to_the_offset() {
    let mut skeleton = small_skeleton();
    skeleton.joints.truncate(3);
    skeleton.joints[2].end_site = Some(DVec3::new(0.0, 0.5, 0.0));
    // root at offset (0,1,0) + channels (3,4,5), turned 90 degrees about Z (the first channel
    // of ZXY); spine turned 90 degrees about X (its second channel).
    let bvh = Bvh {
        motion: Motion {
            frame_time: 1.0,
            channels: skeleton.channel_count(),
            values: vec![3.0, 4.0, 5.0, 90.0, 0.0, 0.0, 0.0, 90.0, 0.0, 0.0, 0.0, 0.0],
        },
        skeleton,
    };
    let world = bvh.world_positions();
    assert_eq!(world.point_count(), 4);
    assert_eq!(world.parents, vec![None, Some(0), Some(1), Some(2)]);
    let root = DVec3::new(3.0, 5.0, 5.0);
    assert!(close(world.position(0, 0), root));
    // Rz(90) takes the spine's offset +Y to -X.
    let spine = root + DVec3::new(-1.0, 0.0, 0.0);
    assert!(close(world.position(0, 1), spine));
    // Rz(90)·Rx(90) takes +Y to +Z (Rx) and leaves it (Rz).
    let head = spine + DVec3::new(0.0, 0.0, 2.0);
    assert!(close(world.position(0, 2), head));
    assert!(close(
        world.position(0, 3),
        head + DVec3::new(0.0, 0.0, 0.5)
    ));
    assert_eq!(world.end_site_of(2), Some(3));
    assert_eq!(world.end_site_of(1), None);
}

#[test]
fn rotation_channels_compose_in_channel_order() {
    // Zrotation 90 then Xrotation 90: Rz·Rx maps +Y to +Z; Xrotation then Zrotation: Rx·Rz
    // maps +Y to -X first (Rz) and then leaves X alone.
    for (channels, expected) in [
        ([Axis::Z, Axis::X], DVec3::Z),
        ([Axis::X, Axis::Z], DVec3::NEG_X),
    ] {
        let mut root = joint("root", None, [0.0; 3], &channels.map(Channel::Rotation));
        root.end_site = Some(DVec3::Y);
        let bvh = Bvh {
            skeleton: Skeleton { joints: vec![root] },
            motion: Motion {
                frame_time: 1.0,
                channels: 2,
                values: vec![90.0, 90.0],
            },
        };
        assert!(
            close(bvh.world_positions().position(0, 1), expected),
            "{channels:?}"
        );
    }
}

#[test]
fn changing_rotation_order_keeps_the_pose_of_a_built_motion() {
    let bvh = small_motion(200);
    for order in EulerOrder::ALL {
        let changed = bvh.with_rotation_order(order);
        for joint in &changed.skeleton.joints {
            assert_eq!(joint.rotation_order(), Some(order), "{}", joint.name);
        }
        assert_eq!(
            changed.skeleton.joints[0].channels[..3],
            position_channels()
        );
        assert!(max_position_difference(&bvh, &changed) < 1e-9, "{order}");
    }
}

#[test]
fn changing_rotation_order_keeps_every_shared_pose() {
    for path in shared_files::all_bvh_files() {
        let bvh = load(&path);
        let features = bvh.quaternions();
        for order in EulerOrder::ALL {
            let changed = bvh.with_rotation_order(order);
            assert_no_euler_jumps(&changed, &features, &path);
            let worst = max_position_difference(&bvh, &changed);
            assert!(
                worst < POSITION_TOLERANCE,
                "{} to {order}: {worst}",
                path.display()
            );
            assert_eq!(changed.motion.frame_count(), bvh.motion.frame_count());
        }
    }
}

#[test]
fn changing_to_the_same_order_unwraps_angles_without_moving_anything() {
    let mut root = joint("root", None, [0.0; 3], &rotation_channels(EulerOrder::ZXY));
    root.end_site = Some(DVec3::X);
    // A turn about Z that crosses 180 degrees, stored wrapped as files often do.
    let bvh = Bvh {
        skeleton: Skeleton { joints: vec![root] },
        motion: Motion {
            frame_time: 1.0,
            channels: 3,
            values: vec![
                170.0, 0.0, 0.0, 179.0, 0.0, 0.0, -179.0, 0.0, 0.0, -170.0, 0.0, 0.0,
            ],
        },
    };
    let same = bvh.with_rotation_order(EulerOrder::ZXY);
    let z: Vec<f64> = (0..4).map(|frame| same.motion.frame(frame)[0]).collect();
    for (angle, expected) in z.iter().zip([170.0, 179.0, 181.0, 190.0]) {
        assert!((angle - expected).abs() < 1e-9, "{z:?}");
    }
    assert!(max_position_difference(&bvh, &same) < 1e-12);
}

#[test]
fn center_leaves_every_joint_at_its_rest_offset_from_its_parent() {
    let bvh = small_motion(20);
    let centred = bvh.center();
    let (before, after) = (bvh.world_positions(), centred.world_positions());
    for frame in 0..20 {
        assert!(close(after.position(frame, 0), DVec3::new(0.0, 1.0, 0.0)));
        assert_eq!(after.rotation(frame, 0), before.rotation(frame, 0));
        // Relative to the root, everything is where it was.
        for point in 1..after.point_count() {
            let relative_before = before.position(frame, point) - before.position(frame, 0);
            let relative_after = after.position(frame, point) - after.position(frame, 0);
            assert!(close(relative_before, relative_after));
        }
    }
}

#[test]
fn resampling_interpolates_rotation_by_slerp_and_position_linearly() {
    // Two frames at 1 fps: x from 0 to 10, a turn about Z from 0 to 90 degrees.
    let mut root = joint(
        "root",
        None,
        [0.0; 3],
        &[
            Channel::Position(Axis::X),
            Channel::Rotation(Axis::Z),
            Channel::Rotation(Axis::X),
            Channel::Rotation(Axis::Y),
        ],
    );
    root.end_site = Some(DVec3::X);
    let bvh = Bvh {
        skeleton: Skeleton { joints: vec![root] },
        motion: Motion {
            frame_time: 1.0,
            channels: 4,
            values: vec![0.0, 0.0, 0.0, 0.0, 10.0, 90.0, 0.0, 0.0],
        },
    };
    let resampled = bvh.resample(2.0).unwrap();
    // 2 s at 2 fps: frames at 0, 0.5, 1 and 1.5 s, the last one holding the last source frame.
    assert_eq!(resampled.motion.frame_count(), 4);
    assert_eq!(resampled.motion.frame_time, 0.5);
    let world = resampled.world_positions();
    let half = DVec3::new(FRAC_1_SQRT_2, FRAC_1_SQRT_2, 0.0);
    assert!(close(
        world.position(1, 1),
        DVec3::new(5.0, 0.0, 0.0) + half
    ));
    assert!(close(world.position(2, 1), DVec3::new(10.0, 1.0, 0.0)));
    assert_eq!(resampled.motion.frame(3), bvh.motion.frame(1));
    assert_eq!(
        bvh.resample(0.0).unwrap_err(),
        EditError::InvalidFrameRate { fps: 0.0 }
    );
    assert!(bvh.resample(f64::NAN).is_err());
}

#[test]
fn resampling_cmu_from_120_to_26_fps() {
    let Some(dir) = shared_files::bvh_dir() else {
        return;
    };
    let bvh = load(&dir.join("misc/cmu_01_01.bvh"));
    let resampled = bvh.resample(26.0).unwrap();
    let source_frames = bvh.motion.frame_count();
    // 120 fps exactly ("Frame Time: .0083333" rounds 1/120).
    let duration = source_frames as f64 / 120.0;
    assert_eq!(
        resampled.motion.frame_count(),
        (duration * 26.0).round() as usize
    );
    assert!((resampled.motion.fps() - 26.0).abs() < 1e-12);

    let source = bvh.world_positions();
    let output = resampled.world_positions();
    let mut coinciding = 0;
    let mut worst_excess = 0.0_f64;
    for frame in 0..resampled.motion.frame_count() {
        // Output frame i is at i/26 s, i.e. source frame i*120/26 = i*60/13.
        let (whole, remainder) = (frame * 60 / 13, frame * 60 % 13);
        if remainder == 0 {
            coinciding += 1;
            assert_eq!(
                resampled.motion.frame(frame),
                bvh.motion.frame(whole),
                "frame {frame}"
            );
            continue;
        }
        let (before, after) = (source.frame(whole), source.frame(whole + 1));
        for (point, position) in output.frame(frame).iter().enumerate() {
            let (low, high) = (
                before[point].min(after[point]),
                before[point].max(after[point]),
            );
            let excess = (low - *position)
                .max(*position - high)
                .max(DVec3::ZERO)
                .length();
            worst_excess = worst_excess.max(excess);
            // Slerp of each joint's local rotation moves points along arcs, and a chain of
            // arcs can leave the box of its ends a little (here at most 0.005 units on a
            // skeleton about 26 units tall).
            assert!(
                excess < 0.01,
                "frame {frame}, point {point}: {position} is {excess} outside {low}..{high}"
            );
        }
    }
    assert_eq!(coinciding, resampled.motion.frame_count().div_ceil(13));
    eprintln!("resampled cmu_01_01: largest distance outside the neighbours' box {worst_excess}");
}

#[test]
fn quaternion_features_of_a_known_rotation() {
    let mut root = joint("root", None, [0.0; 3], &rotation_channels(EulerOrder::ZXY));
    root.end_site = Some(DVec3::Y);
    let bvh = Bvh {
        skeleton: Skeleton { joints: vec![root] },
        motion: Motion {
            frame_time: 1.0,
            channels: 3,
            // 90 degrees about Z; then 200 degrees about Z, whose w is negative unless flipped
            // to stay near the first.
            values: vec![90.0, 0.0, 0.0, 200.0, 0.0, 0.0],
        },
    };
    let features = bvh.quaternions();
    assert_eq!(features.shape(), [2, 1, 4]);
    let s = std::f32::consts::FRAC_1_SQRT_2;
    let first = features.get(0, 0);
    assert!(
        first
            .iter()
            .zip([0.0, 0.0, s, s])
            .all(|(a, b)| (a - b).abs() < 1e-6)
    );
    let half = 100.0_f32.to_radians();
    let second = features.get(1, 0);
    let expected = [0.0, 0.0, half.sin(), half.cos()];
    assert!(
        second
            .iter()
            .zip(expected)
            .all(|(a, b)| (a - b).abs() < 1e-6),
        "{second:?}"
    );
}

#[test]
fn shared_quaternions_are_continuous_and_convert_back_to_the_same_pose() {
    for path in shared_files::all_bvh_files() {
        let bvh = load(&path);
        let features = bvh.quaternions();
        let [frames, joints, _] = features.shape();
        assert_eq!(
            joints,
            bvh.skeleton
                .joints
                .iter()
                .filter(|j| j.has_rotation())
                .count()
        );
        for frame in 1..frames {
            for joint in 0..joints {
                let (a, b) = (features.get(frame - 1, joint), features.get(frame, joint));
                let dot: f32 = a.iter().zip(b).map(|(x, y)| x * y).sum();
                assert!(
                    dot >= 0.0,
                    "{}: frame {frame} joint {joint}",
                    path.display()
                );
            }
        }

        let back = Bvh::from_quaternions(
            &bvh.skeleton,
            &features.values,
            bvh.motion.fps(),
            EulerOrder::ZXY,
        )
        .unwrap();
        // Pose only: compare with the original with its translations removed.
        let worst = max_position_difference(&bvh.center(), &back);
        assert!(worst < POSITION_TOLERANCE, "{}: {worst}", path.display());
        assert_no_euler_jumps(&back, &features, &path);
    }
}

/// No Euler angle changes by more than 90 degrees from one frame to the next unless the joint
/// really turned: by more than 45 degrees (CMU's frame 0 is a reference pose), or near gimbal
/// lock (middle angle within 30 degrees of +-90 on either frame), where the outer angles are
/// ill-conditioned and real motion turns them fast (the Bandai Namco dance's own file jumps 88
/// and 91 degrees at frame 496 of `LowerArm_L`, its middle angle at 86 degrees).
fn assert_no_euler_jumps(bvh: &Bvh, features: &Quaternions, path: &Path) {
    let euler_slots: Vec<[usize; 3]> = bvh
        .skeleton
        .joints
        .iter()
        .zip(bvh.skeleton.channel_starts())
        .filter(|(joint, _)| joint.has_rotation())
        .map(|(joint, start)| {
            assert!(joint.rotation_order().is_some());
            let first = joint
                .channels
                .iter()
                .position(|c| matches!(c, Channel::Rotation(_)));
            let first = start + first.unwrap();
            [first, first + 1, first + 2]
        })
        .collect();
    assert_eq!(euler_slots.len(), features.joints.len());
    let mut worst = 0.0_f64;
    for frame in 1..bvh.motion.frame_count() {
        let (a, b) = (bvh.motion.frame(frame - 1), bvh.motion.frame(frame));
        for (joint, slots) in euler_slots.iter().enumerate() {
            let jump = slots
                .iter()
                .map(|&s| (a[s] - b[s]).abs())
                .fold(0.0, f64::max);
            let middle = a[slots[1]].abs().max(b[slots[1]].abs());
            let quaternion = |frame| DQuat::from_array(features.get(frame, joint).map(f64::from));
            let turn = geodesic_angle(quaternion(frame - 1), quaternion(frame)).to_degrees();
            if middle < 60.0 && turn < 45.0 {
                worst = worst.max(jump);
                assert!(
                    jump <= 90.0,
                    "{}: frame {frame} slots {slots:?} jump {jump}",
                    path.display()
                );
            }
        }
    }
    eprintln!(
        "{}: largest Euler step of a joint turning < 45 degrees away from gimbal lock: {worst:.1}",
        path.display()
    );
}

#[test]
fn from_quaternions_normalises_and_writes_the_requested_order() {
    let skeleton = small_skeleton();
    // Five rotating joints; frame 0 all identity scaled by 3, frame 1 a turn about Y for all.
    let turn = DQuat::from_rotation_y(0.5);
    let mut values = vec![0.0_f32; 2 * 5 * 4];
    for joint in 0..5 {
        values[joint * 4 + 3] = 3.0;
        values[20 + joint * 4..20 + joint * 4 + 4]
            .copy_from_slice(&turn.to_array().map(|v| v as f32 * 0.5));
    }
    let bvh = Bvh::from_quaternions(&skeleton, &values, 26.0, EulerOrder::XYZ).unwrap();
    assert_eq!(bvh.motion.frame_count(), 2);
    assert!((bvh.motion.fps() - 26.0).abs() < 1e-9);
    for joint in &bvh.skeleton.joints {
        assert_eq!(joint.rotation_order(), Some(EulerOrder::XYZ));
    }
    // Root: position channels at 0 (so at its rest offset), then X, Y, Z angles.
    assert_eq!(bvh.motion.frame(0)[..6], [0.0; 6]);
    let root_frame_1 = &bvh.motion.frame(1)[..6];
    assert!(root_frame_1[..3] == [0.0; 3] && root_frame_1[3].abs() < 1e-9);
    assert!((root_frame_1[4] - 0.5_f64.to_degrees()).abs() < 1e-4);
}

#[test]
fn from_quaternions_refuses_bad_input() {
    let skeleton = small_skeleton();
    let mut values = [0.0_f32, 0.0, 0.0, 1.0].repeat(5 * 3);
    let build = |values: &[f32]| Bvh::from_quaternions(&skeleton, values, 30.0, EulerOrder::ZXY);
    assert!(build(&values).is_ok());
    assert_eq!(
        build(&values[..7]).unwrap_err(),
        EditError::QuaternionShape { len: 7, joints: 5 }
    );
    values[(5 + 3) * 4 + 3] = 0.0; // frame 1, joint 3 ("leg") becomes the zero vector
    assert_eq!(
        build(&values).unwrap_err(),
        EditError::InvalidQuaternion {
            frame: 1,
            joint: "leg".into(),
            values: [0.0; 4]
        }
    );
    values[(5 + 3) * 4] = f32::NAN;
    assert!(matches!(
        build(&values),
        Err(EditError::InvalidQuaternion { frame: 1, .. })
    ));
    assert!(matches!(
        Bvh::from_quaternions(&skeleton, &[], -1.0, EulerOrder::ZXY),
        Err(EditError::InvalidFrameRate { .. })
    ));
    let no_rotation = Skeleton {
        joints: vec![joint("root", None, [0.0; 3], &position_channels())],
    };
    assert_eq!(
        Bvh::from_quaternions(&no_rotation, &[], 30.0, EulerOrder::ZXY).unwrap_err(),
        EditError::NoRotatingJoints
    );
}

#[test]
fn keep_joints_keeps_ancestors_and_their_channels() {
    let bvh = small_motion(5);
    let kept = bvh.keep_joints(&["spine"]).unwrap();
    assert_eq!(kept.skeleton.joint_names(), ["root", "spine"]);
    assert_eq!(kept.skeleton.joints[1].parent, Some(0));
    // spine lost its child: the head's offset becomes its end site.
    assert_eq!(
        kept.skeleton.joints[1].end_site,
        Some(DVec3::new(0.0, 2.0, 0.0))
    );
    assert_eq!(kept.motion.channels, 9);
    for frame in 0..5 {
        assert_eq!(kept.motion.frame(frame), &bvh.motion.frame(frame)[..9]);
    }
    // The kept joints move exactly as before.
    let (before, after) = (bvh.world_positions(), kept.world_positions());
    for frame in 0..5 {
        assert_eq!(after.frame(frame)[..2], before.frame(frame)[..2]);
    }
}

#[test]
fn drop_joints_drops_subtrees() {
    let bvh = small_motion(5);
    let dropped = bvh.drop_joints(&["spine"]).unwrap();
    assert_eq!(dropped.skeleton.joint_names(), ["root", "leg", "foot"]);
    assert_eq!(dropped.skeleton.joints[1].parent, Some(0));
    assert_eq!(dropped.skeleton.joints[2].parent, Some(1));
    assert_eq!(
        dropped.skeleton.joints[2].end_site,
        Some(DVec3::new(0.0, 0.0, 0.3))
    );
    assert_eq!(dropped.motion.channels, 12);
    let frame = bvh.motion.frame(3);
    let expected: Vec<f64> = frame[..6].iter().chain(&frame[12..]).copied().collect();
    assert_eq!(dropped.motion.frame(3), expected);
    assert_eq!(
        bvh.drop_joints(&["root"]).unwrap_err(),
        EditError::NoJointsLeft
    );
}

#[test]
fn keep_and_drop_name_every_unknown_joint() {
    let bvh = small_motion(2);
    let expected = EditError::UnknownJoints {
        names: vec!["Spine".into(), "tail".into()],
    };
    assert_eq!(
        bvh.keep_joints(&["Spine", "head", "tail"]).unwrap_err(),
        expected
    );
    assert_eq!(bvh.drop_joints(&["Spine", "tail"]).unwrap_err(), expected);
    assert_eq!(expected.to_string(), r#"unknown joints: "Spine", "tail""#);
    assert_eq!(bvh.keep_joints(&[]).unwrap_err(), EditError::NoJointsLeft);
}

#[test]
fn keep_joints_on_a_shared_file_keeps_their_world_positions() {
    let Some(dir) = shared_files::bvh_dir() else {
        return;
    };
    let bvh = load(&dir.join("misc/cmu_01_01.bvh"));
    let kept = bvh.keep_joints(&["LeftHand", "Head"]).unwrap();
    let before = bvh.world_positions();
    let after = kept.world_positions();
    for name in ["Hips", "LeftHand", "Head"] {
        let (old, new) = (
            bvh.skeleton.find(name).unwrap(),
            kept.skeleton.find(name).unwrap(),
        );
        for frame in (0..bvh.motion.frame_count()).step_by(97) {
            assert_eq!(
                after.position(frame, new),
                before.position(frame, old),
                "{name}"
            );
        }
    }
    assert!(kept.skeleton.find("RightFoot").is_none());
}

#[test]
fn rename_joints_renames_and_refuses_clashes() {
    let bvh = small_motion(2);
    let map = |pairs: &[(&str, &str)]| -> HashMap<String, String> {
        pairs
            .iter()
            .map(|(a, b)| (a.to_string(), b.to_string()))
            .collect()
    };
    let renamed = bvh
        .rename_joints(&map(&[("root", "Hips"), ("head", "mixamorig:Head")]))
        .unwrap();
    assert_eq!(
        renamed.skeleton.joint_names(),
        ["Hips", "spine", "mixamorig:Head", "leg", "foot"]
    );
    assert_eq!(renamed.motion, bvh.motion);
    // Swapping two names is fine; giving two joints one name is not.
    assert!(
        bvh.rename_joints(&map(&[("leg", "foot"), ("foot", "leg")]))
            .is_ok()
    );
    assert_eq!(
        bvh.rename_joints(&map(&[("leg", "foot")])).unwrap_err(),
        EditError::DuplicateJointName {
            name: "foot".into()
        }
    );
    assert_eq!(
        bvh.rename_joints(&map(&[("nose", "x"), ("root", "y")]))
            .unwrap_err(),
        EditError::UnknownJoints {
            names: vec!["nose".into()]
        }
    );
    assert_eq!(
        bvh.rename_joints(&map(&[("root", "left hip")]))
            .unwrap_err(),
        EditError::InvalidJointName {
            name: "left hip".into()
        }
    );
}
