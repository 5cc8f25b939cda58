//! Round trips: positions made by forward kinematics of known rotations must give those
//! rotations back; degenerate input must give fallbacks, never NaN.

use super::*;
use crate::Bvh;
use proptest::prelude::*;
use rotations::{DQuat, DVec3, EulerOrder, euler_degrees_to_quat, geodesic_angle};

/// A chain of three joints along +X; each joint `j` has a position point `2j` and a marker
/// point `2j + 1` one unit along its own +Z, which fixes its twist.
fn marked_chain() -> PointSkeleton {
    let joint = |j: usize| JointSpec {
        name: format!("j{j}"),
        parent: j.checked_sub(1),
        at: PointRef::Point(2 * j),
        rest_offset: DVec3::X,
        aim: PointRef::Point(2 * j + 2),
        rest_aim: DVec3::X,
        twist: TwistRef::Towards {
            from: PointRef::Point(2 * j),
            to: PointRef::Point(2 * j + 1),
            rest: DVec3::Z,
        },
        end_site: j == 2,
    };
    PointSkeleton {
        point_count: 8,
        joints: (0..3).map(joint).collect(),
        min_twist_angle_deg: 1.0,
        max_twist_step_deg: 180.0,
        max_twist_speed_deg: 180.0,
        max_rotation_step_deg: 180.0,
        // Off here: these tests check the solved rotations themselves.
        gimbal_margin_deg: 0.0,
        order: EulerOrder::ZXY,
        root_translation: RootTranslation::RootPoint,
    }
}

/// Points of `marked_chain` for local rotations `locals` (bone length 10, root at `root`).
fn chain_points(locals: &[DQuat; 3], root: DVec3) -> Vec<DVec3> {
    let mut points = Vec::new();
    let mut position = root;
    let mut world = DQuat::IDENTITY;
    for local in locals {
        world *= *local;
        points.push(position);
        points.push(position + world * DVec3::Z);
        position += world * DVec3::X * 10.0;
    }
    points.push(position);
    points.push(position + world * DVec3::Z);
    points
}

fn local_rotations(bvh: &Bvh, frame: usize) -> Vec<DQuat> {
    let values = bvh.motion.frame(frame);
    (0..3)
        .map(|j| {
            let start = 3 + 3 * j;
            euler_degrees_to_quat(
                EulerOrder::ZXY,
                [values[start], values[start + 1], values[start + 2]],
            )
        })
        .collect()
}

fn angles() -> impl Strategy<Value = [f64; 3]> {
    [-179.0..179.0f64, -89.0..89.0f64, -179.0..179.0f64]
}

proptest! {
    #[test]
    fn rotations_made_into_points_come_back(a in angles(), b in angles(), c in angles()) {
        let locals = [a, b, c].map(|angles| euler_degrees_to_quat(EulerOrder::ZXY, angles));
        let spec = marked_chain();
        let points = chain_points(&locals, DVec3::new(1.0, 2.0, 3.0));
        let lengths = spec.measure(&points).unwrap();
        let (bvh, report) = solve(&spec, &lengths, &points, 0.04).unwrap();
        prop_assert_eq!(report.total_fallbacks(), 0);
        for (solved, expected) in local_rotations(&bvh, 0).iter().zip(&locals) {
            prop_assert!(geodesic_angle(*solved, *expected) < 1e-7);
        }
        prop_assert!((bvh.motion.frame(0)[0] - 1.0).abs() < 1e-9);
        let quality = fit_quality(&spec, &bvh, &points).unwrap();
        prop_assert!(quality.max_angle_deg < 1e-5 && quality.max_position_error < 1e-6);
    }
}

#[test]
fn bone_lengths_are_means_over_frames_and_sequences() {
    let spec = marked_chain();
    let identity = [DQuat::IDENTITY; 3];
    let mut long = chain_points(&identity, DVec3::ZERO);
    for point in &mut long {
        *point *= 2.0; // bones of 20, markers 2 away
    }
    let mut lengths = spec.measure(&chain_points(&identity, DVec3::ZERO)).unwrap();
    lengths.merge(&spec.measure(&long).unwrap());
    assert_eq!(lengths.frames(), 2);
    assert!((lengths.offset(1) - 15.0).abs() < 1e-12);
    assert!((lengths.end_site(2) - 15.0).abs() < 1e-12);
    let skeleton = spec.rest_skeleton(&lengths);
    assert_eq!(skeleton.joints[0].channels.len(), 6);
    assert_eq!(skeleton.joints[1].channels.len(), 3);
    assert!((skeleton.joints[2].offset - DVec3::X * 15.0).length() < 1e-12);
}

#[test]
fn degenerate_frames_fall_back_without_nan() {
    let spec = marked_chain();
    let twisted = DQuat::from_rotation_x(0.7);
    let mut points = chain_points(&[twisted, DQuat::IDENTITY, DQuat::IDENTITY], DVec3::ZERO);
    // Frame 2: joint 1's marker lies on its bone, and joint 2's bone has no length.
    let mut second = points.clone();
    second[3] = second[2] + DVec3::X;
    second[6] = second[4];
    points.extend(second);
    let lengths = spec.measure(&points).unwrap();
    let (bvh, report) = solve(&spec, &lengths, &points, 0.04).unwrap();
    assert!(bvh.motion.values.iter().all(|v| v.is_finite()));
    assert_eq!(report.twist_fallbacks, [0, 1, 0]);
    assert_eq!(report.bone_fallbacks, [0, 0, 1]);
    // Joint 1 kept its world twist (0.7 about X) from frame 1.
    let world_1 = local_rotations(&bvh, 1)[0] * local_rotations(&bvh, 1)[1];
    assert!(geodesic_angle(world_1, twisted) < 1e-9);
}

#[test]
fn a_twist_that_jumps_is_held() {
    let mut spec = marked_chain();
    spec.max_twist_step_deg = 45.0;
    let mut points = chain_points(&[DQuat::IDENTITY; 3], DVec3::ZERO);
    // The root's marker swaps to the other side for one frame: a 180-degree twist.
    let mut flipped = points.clone();
    flipped[1] = flipped[0] - DVec3::Z;
    points.extend(flipped);
    let lengths = spec.measure(&points).unwrap();
    let (bvh, report) = solve(&spec, &lengths, &points, 0.04).unwrap();
    assert_eq!(report.twist_jumps[0], 1);
    assert!(geodesic_angle(local_rotations(&bvh, 1)[0], DQuat::IDENTITY) < 1e-9);
}

#[test]
fn a_twist_seen_again_after_being_unobserved_turns_towards_it_at_the_easing_speed() {
    let mut spec = marked_chain();
    spec.max_twist_step_deg = 45.0;
    spec.max_twist_speed_deg = 10.0;
    let twisted = |degrees: f64| {
        chain_points(
            &[
                DQuat::from_rotation_x(degrees.to_radians()),
                DQuat::IDENTITY,
                DQuat::IDENTITY,
            ],
            DVec3::ZERO,
        )
    };
    // Frame 1: the root's marker lies on its bone (twist unobserved, kept at 0); frames 2-7:
    // the reference is back at 60 degrees, farther than a jump, but the kept twist was only a
    // guess; frame 8: it moves on by 20 degrees at once.
    let mut unobserved = twisted(0.0);
    unobserved[1] = unobserved[0] + DVec3::X;
    let mut points = twisted(0.0);
    points.extend(unobserved);
    for degrees in [60.0, 60.0, 60.0, 60.0, 60.0, 60.0, 80.0] {
        points.extend(twisted(degrees));
    }
    let lengths = spec.measure(&points).unwrap();
    let (bvh, report) = solve(&spec, &lengths, &points, 0.04).unwrap();
    assert_eq!(report.twist_fallbacks[0], 1);
    assert_eq!(report.twist_eased[0], 5);
    assert_eq!(report.twist_jumps[0], 0);
    // 10 degrees per frame while catching up, then the reference itself (a 20-degree step
    // after catching up is not eased).
    for (frame, expected) in [
        (1, 0.0),
        (2, 10.0),
        (3, 20.0),
        (6, 50.0),
        (7, 60.0),
        (8, 80.0f64),
    ] {
        let root = local_rotations(&bvh, frame)[0];
        let angle = geodesic_angle(root, DQuat::from_rotation_x(expected.to_radians()));
        assert!(
            angle < 1e-9,
            "frame {frame}: {} degrees off",
            angle.to_degrees()
        );
    }
}

#[test]
fn a_joint_turns_at_most_the_largest_rotation_step_per_frame() {
    let mut spec = marked_chain();
    spec.max_rotation_step_deg = 30.0;
    // The whole chain swings 90 degrees about Z in one frame (marker glitch) and stays there.
    let swung = DQuat::from_rotation_z(90f64.to_radians());
    let mut points = chain_points(&[DQuat::IDENTITY; 3], DVec3::ZERO);
    for _ in 0..3 {
        points.extend(chain_points(
            &[swung, DQuat::IDENTITY, DQuat::IDENTITY],
            DVec3::ZERO,
        ));
    }
    let lengths = spec.measure(&points).unwrap();
    let (bvh, report) = solve(&spec, &lengths, &points, 0.04).unwrap();
    assert_eq!(report.rotation_limits[0], 2);
    for (frame, expected) in [(1, 30.0), (2, 60.0), (3, 90.0f64)] {
        let root = local_rotations(&bvh, frame)[0];
        let angle = geodesic_angle(root, DQuat::from_rotation_z(expected.to_radians()));
        assert!(
            angle < 1e-9,
            "frame {frame}: {} degrees off",
            angle.to_degrees()
        );
    }
}

#[test]
fn bad_descriptions_and_input_are_errors() {
    let mut spec = marked_chain();
    spec.joints[1].parent = Some(2);
    assert!(matches!(
        spec.validate(),
        Err(FromPositionsError::InvalidSkeleton { .. })
    ));
    let spec = marked_chain();
    let lengths = BoneLengths::default();
    let error = solve(&spec, &lengths, &[DVec3::ZERO; 7], 0.04).unwrap_err();
    assert_eq!(
        error,
        FromPositionsError::PointCount {
            values: 7,
            per_frame: 8
        }
    );
    let mut points = chain_points(&[DQuat::IDENTITY; 3], DVec3::ZERO);
    points[5].y = f64::NAN;
    let error = solve(&spec, &lengths, &points, 0.04).unwrap_err();
    assert_eq!(error, FromPositionsError::NotFinite { frame: 0, point: 5 });
}

// Twist hand-off near gimbal lock.

/// An arm along +X: a fixed root, then upper arm, forearm (a hinge about Y, bending towards
/// +Z) and hand (twist unobserved). Points: 0 root, 1 shoulder, 2 elbow, 3 wrist, 4 hand tip.
fn arm_chain(gimbal_margin_deg: f64) -> PointSkeleton {
    let joint = |name: &str, at: usize, twist: TwistRef| JointSpec {
        name: name.into(),
        parent: at.checked_sub(1),
        at: PointRef::Point(at),
        rest_offset: DVec3::X,
        aim: PointRef::Point(at + 1),
        rest_aim: DVec3::X,
        twist,
        end_site: at == 3,
    };
    let elbow_plane = TwistRef::Towards {
        from: PointRef::Point(2),
        to: PointRef::Point(3),
        rest: DVec3::Z,
    };
    PointSkeleton {
        point_count: 5,
        joints: vec![
            joint("Root", 0, TwistRef::LeastRotation),
            joint("Arm", 1, elbow_plane),
            joint("ForeArm", 2, TwistRef::ParentAxis { rest: DVec3::Y }),
            joint("Hand", 3, TwistRef::LeastRotation),
        ],
        min_twist_angle_deg: 5.0,
        max_twist_step_deg: 180.0,
        max_twist_speed_deg: 15.0,
        max_rotation_step_deg: 180.0,
        gimbal_margin_deg,
        order: EulerOrder::ZXY,
        root_translation: RootTranslation::RootPoint,
    }
}

/// Points of `arm_chain` for the upper arm's local rotation `arm`, the elbow bent 60 degrees.
fn arm_points(arm: DQuat) -> Vec<DVec3> {
    let forearm = arm * DQuat::from_rotation_y(-60f64.to_radians());
    let elbow = arm * DVec3::X * 30.0;
    let wrist = elbow + forearm * DVec3::X * 25.0;
    vec![
        -DVec3::X * 10.0,
        DVec3::ZERO,
        elbow,
        wrist,
        wrist + forearm * DVec3::X * 8.0,
    ]
}

/// Solves `points` with `spec` and with the hand-off turned off.
fn solve_with_and_without_hand_off(
    spec: &PointSkeleton,
    points: &[DVec3],
) -> ((Bvh, SolveReport), Bvh) {
    let lengths = spec.measure(points).unwrap();
    let off = PointSkeleton {
        gimbal_margin_deg: 0.0,
        ..spec.clone()
    };
    let (plain, plain_report) = solve(&off, &lengths, points, 0.04).unwrap();
    assert_eq!(plain_report.total_gimbal_hand_offs(), 0);
    (solve(spec, &lengths, points, 0.04).unwrap(), plain)
}

fn assert_same_world_positions(a: &Bvh, b: &Bvh) {
    let (a, b) = (a.world_positions(), b.world_positions());
    let largest = a
        .positions
        .iter()
        .zip(&b.positions)
        .map(|(p, q)| p.distance(*q))
        .fold(0.0, f64::max);
    assert!(largest < 1e-9, "positions differ by {largest}");
}

/// The upper arm, tilted 6 degrees out of the parent's X-Y plane, twists from 12 to 172 degrees
/// about its bone in steps of 20, passing 6 degrees from ZXY gimbal lock (its Y axis near the
/// parent's Z): its Z and Y angles swing by about 90 degrees between the frames at 72 and 92
/// degrees of twist unless the twist is handed on.
#[test]
fn a_twist_across_gimbal_lock_is_handed_down_the_arm_without_moving_a_point() {
    let tilt = DQuat::from_rotation_y(6f64.to_radians());
    let twists: Vec<f64> = (0..9).map(|n| 12.0 + 20.0 * n as f64).collect();
    let points: Vec<DVec3> = twists
        .iter()
        .flat_map(|twist| arm_points(tilt * DQuat::from_rotation_x(twist.to_radians())))
        .collect();
    let spec = arm_chain(15.0);
    let ((bvh, report), plain) = solve_with_and_without_hand_off(&spec, &points);

    let plain_fit = fit_quality(&spec, &plain, &points).unwrap();
    assert!(plain_fit.max_euler_step_deg > 90.0, "{plain_fit:?}");
    let fit = fit_quality(&spec, &bvh, &points).unwrap();
    assert!(fit.max_euler_step_deg < 60.0, "{fit:?}");
    assert!(
        fit.max_position_error < 1e-9 && fit.max_angle_deg < 1e-5,
        "{fit:?}"
    );
    assert_same_world_positions(&bvh, &plain);

    // Off the margin (twist up to 72 degrees: middle angle asin(cos 6 · sin 72) = 71.0) nothing
    // is touched.
    for frame in 0..4 {
        assert_eq!(
            bvh.motion.frame(frame),
            plain.motion.frame(frame),
            "{frame}"
        );
    }
    // Entering it at 92 degrees (middle angle 83.7), the arm turns back exactly onto the
    // margin: 75 degrees, or its equivalent 105 on the other branch of the Euler angles.
    let arm_x_channel = 3 + 3 + 1;
    let entering = bvh.motion.frame(4)[arm_x_channel].to_radians().sin();
    assert!(
        (entering - 75f64.to_radians().sin()).abs() < 1e-9,
        "{entering}"
    );
    assert_eq!(report.gimbal_hand_offs[0], 0);
    assert!(report.gimbal_hand_offs[1] >= 4, "{report:?}");
    assert_eq!(report.gimbal_locked, [0; 4], "{report:?}");
}

/// A joint whose children lie along the middle axis's partner (a leg along -Y, raised 85 degrees
/// about X) cannot leave the lock by twisting: it is left alone and counted.
#[test]
fn a_joint_whose_twist_cannot_leave_the_lock_is_counted_and_left_alone() {
    let mut spec = arm_chain(15.0);
    for joint in &mut spec.joints {
        joint.rest_offset = -DVec3::Y;
        joint.rest_aim = -DVec3::Y;
        joint.twist = TwistRef::LeastRotation;
    }
    let raised = DQuat::from_rotation_x(85f64.to_radians());
    let frame = [
        DVec3::Y * 10.0,
        DVec3::ZERO,
        raised * DVec3::Y * -40.0,
        raised * DVec3::Y * -80.0,
        raised * DVec3::Y * -90.0,
    ];
    let points = frame.repeat(3);
    let ((bvh, report), plain) = solve_with_and_without_hand_off(&spec, &points);
    assert_eq!(report.gimbal_locked[1], 3, "{report:?}");
    assert_eq!(report.total_gimbal_hand_offs(), 0, "{report:?}");
    assert_eq!(bvh.motion.values, plain.motion.values);
}

proptest! {
    /// Any pose: the same points, and no joint that can twist freely near gimbal lock.
    #[test]
    fn hand_offs_move_no_point_and_leave_no_free_joint_near_lock(
        a in angles(), b in angles(), c in angles(), d in angles(),
    ) {
        let mut spec = marked_chain();
        spec.gimbal_margin_deg = 15.0;
        let mut points = Vec::new();
        for [first, second] in [[a, b], [c, d]] {
            let locals = [first, second, [0.0, 0.0, 0.0]]
                .map(|angles| euler_degrees_to_quat(EulerOrder::ZXY, angles));
            points.extend(chain_points(&locals, DVec3::ZERO));
        }
        let ((bvh, report), plain) = solve_with_and_without_hand_off(&spec, &points);
        assert_same_world_positions(&bvh, &plain);
        // Joints 0 and 1 hand off to the next along X; joint 2 ends the chain with a measured
        // twist, so it is never twisted itself.
        prop_assert_eq!(&report.gimbal_locked[..2], &[0, 0]);
        for frame in 0..2 {
            let values = bvh.motion.frame(frame);
            for joint in 0..2 {
                let middle = values[3 + 3 * joint + 1];
                let sine = middle.to_radians().sin().abs();
                prop_assert!(sine <= 75f64.to_radians().sin() + 1e-9, "{values:?}");
            }
        }
    }
}
