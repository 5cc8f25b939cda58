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
