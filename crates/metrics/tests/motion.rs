//! Building a `PointMotion` from a BVH file: points, names, heading, pose only, travel.

use bvh::{Bvh, Channel, Joint, Motion, Skeleton};
use metrics::PointMotion;
use metrics::joints::{Side, foot_points, side_of};
use metrics::rotations::{Axis, DVec3};
use metrics::travel::{root_speed, turning_rate};

/// A root that walks along +X at 30 cm per frame (10 fps) while turning about Y by the given
/// angles, with a leg and a foot end site.
fn walker(yaw_degrees: &[f64]) -> Bvh {
    let root = Joint {
        name: "Hips".into(),
        parent: None,
        offset: DVec3::ZERO,
        channels: vec![
            Channel::Position(Axis::X),
            Channel::Position(Axis::Y),
            Channel::Position(Axis::Z),
            Channel::Rotation(Axis::Y),
        ],
        end_site: None,
    };
    let foot = Joint {
        name: "LeftFoot".into(),
        parent: Some(0),
        offset: DVec3::new(10.0, -90.0, 0.0),
        channels: vec![],
        end_site: Some(DVec3::new(0.0, 0.0, 15.0)),
    };
    let values = yaw_degrees
        .iter()
        .enumerate()
        .flat_map(|(f, yaw)| [30.0 * f as f64, 95.0, 0.0, *yaw])
        .collect();
    Bvh {
        skeleton: Skeleton {
            joints: vec![root, foot],
        },
        motion: Motion {
            frame_time: 0.1,
            channels: 4,
            values,
        },
    }
}

/// Points are joints then end sites named `<joint>_end`; the yaw follows the root's Y
/// rotation and is unwrapped across +-180 degrees; pose only removes the horizontal travel.
#[test]
fn from_bvh_gives_points_heading_and_pose() {
    let yaws = [0.0, 90.0, 170.0, -170.0, -90.0, 0.0];
    let motion = PointMotion::from_bvh(&walker(&yaws));
    assert_eq!(motion.names, ["Hips", "LeftFoot", "LeftFoot_end"]);
    assert_eq!(motion.parents, [None, Some(0), Some(1)]);
    assert_eq!(motion.frames, 6);
    assert!((motion.fps - 10.0).abs() < 1e-12);
    let expected = [0.0, 90.0, 170.0, 190.0, 270.0, 360.0];
    for (yaw, e) in motion.root_yaw.iter().zip(expected) {
        assert!((yaw.to_degrees() - e).abs() < 1e-9, "{:?}", motion.root_yaw);
    }
    // The end site sits 15 cm along the foot's turned +Z.
    let toe = motion.position(1, 2) - motion.position(1, 1);
    assert!((toe - DVec3::new(15.0, 0.0, 0.0)).length() < 1e-9, "{toe}");
    let pose = motion.pose_only();
    for f in 0..motion.frames {
        assert!(pose.position(f, 0).x.abs() < 1e-12);
        assert!((pose.position(f, 0).y - 95.0).abs() < 1e-12);
    }
    let mut warnings = Vec::new();
    let speed = root_speed(&motion, &mut warnings).unwrap();
    assert!((speed - 300.0).abs() < 1e-9, "{speed}");
    // 360 degrees in 0.5 s: 43200 degrees per minute.
    let turning = turning_rate(&motion, &mut warnings).unwrap();
    assert!((turning - 43200.0).abs() < 1e-6, "{turning}");
    assert_eq!(foot_points(&motion, Side::Left).unwrap(), [1, 2]);
    assert!(foot_points(&motion, Side::Right).is_err());
}

/// Sides are read from the common naming schemes, and nothing else.
#[test]
fn sides_from_names() {
    for (name, side) in [
        ("LeftFoot", Some(Side::Left)),
        ("RightHand_end", Some(Side::Right)),
        ("UpperArm_L", Some(Side::Left)),
        ("Toes_R_end", Some(Side::Right)),
        ("l_hip", Some(Side::Left)),
        ("LThigh", Some(Side::Left)),
        ("RShin", Some(Side::Right)),
        ("mixamorig:LeftToeBase", Some(Side::Left)),
        ("Hips", None),
        ("Spine", None),
        ("Neck_end", None),
        ("LowerBack", None),
    ] {
        assert_eq!(side_of(name), side, "{name}");
    }
}
