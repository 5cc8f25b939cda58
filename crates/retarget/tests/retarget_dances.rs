//! A real dance (the shared Bandai-Namco `dataset-1_dance-short_normal_001.bvh`, 1901 frames,
//! ZXY, bones along their local X) retargeted onto (a) a Mixamo-named skeleton in A-pose with
//! other proportions, (b) the CMU skeleton of `cmu_01_01.bvh` (ZYX, legs splayed in its
//! rest pose, inches-like units) and (c) a Rigify-like Z-up skeleton in metres with twist
//! bones, fingers and a prop: world limb directions, foot skating, the root's path, the floor
//! and a round trip.

use test_support::skeletons as support;

use bvh::Bvh;
use bvh::rotations::{DQuat, DVec3};
use retarget::{RetargetOptions, retarget};
use support::*;

const DANCE: &str = "bandai-namco/dataset-1_dance-short_normal_001.bvh";

/// The hips joint of each target.
fn hips(label: &str) -> &'static str {
    match &label[..3] {
        "(a)" => "mixamorig:Hips",
        "(b)" => "Hips",
        _ => "DEF-hips",
    }
}

struct Target {
    label: &'static str,
    skeleton: bvh::Skeleton,
    segments: Segments,
    up: DVec3,
}

fn targets(test: &str) -> Option<(Bvh, Vec<Target>)> {
    let dance = shared_bvh(test, DANCE)?;
    let freebvh = shared_bvh(test, "misc/freebvh.bvh")?;
    let cmu = shared_bvh(test, "misc/cmu_01_01.bvh")?;
    Some((
        dance,
        vec![
            Target {
                label: "(a) Mixamo A-pose",
                skeleton: mixamo_a_pose(&freebvh.skeleton),
                segments: MIXAMO,
                up: DVec3::Y,
            },
            Target {
                label: "(b) CMU",
                skeleton: cmu.skeleton,
                segments: CMU,
                up: DVec3::Y,
            },
            Target {
                label: "(c) Rigify Z-up metres",
                skeleton: rigify_z_up(),
                segments: RIGIFY,
                up: DVec3::Z,
            },
        ],
    ))
}

#[test]
fn a_dance_on_three_skeletons_keeps_limb_directions_feet_root_path_and_floor() {
    let Some((dance, targets)) = targets("retarget_dances") else {
        return;
    };
    let source_skating = skating(&dance, &BANDAI, DVec3::Y);
    let source_leg = leg_length(&dance, &BANDAI);
    for target in &targets {
        let retargeted = retarget(&dance, &target.skeleton, &RetargetOptions::default())
            .unwrap_or_else(|error| panic!("{}: {error}", target.label));
        let out = &retargeted.bvh;
        let report = &retargeted.report;
        assert!(
            out.skeleton == target.skeleton,
            "{}: the target's hierarchy",
            target.label
        );
        assert_eq!(out.motion.frame_count(), dance.motion.frame_count());
        // It writes and reads back.
        let text = out
            .to_bvh_string(&bvh::WriteOptions::default())
            .expect("writes");
        let read_back = Bvh::parse(&text).expect("reads back");
        assert_eq!(
            read_back.skeleton.joint_names(),
            target.skeleton.joint_names()
        );
        assert_eq!(read_back.motion.frame_count(), out.motion.frame_count());

        let errors = direction_errors(&dance, &BANDAI, out, &target.segments, report.axes);
        let mean = errors.iter().sum::<f64>() / errors.len() as f64;
        let target_leg = leg_length(out, &target.segments);
        let ratio = target_leg / source_leg;
        let skating_ratio = skating(out, &target.segments, target.up) / source_skating;
        let path = root_path_error(
            &dance,
            "Hips",
            out,
            hips(target.label),
            report.leg_ratio,
            report.axes,
        );
        let world = out.world_positions();
        let lowest = (0..world.frame_count)
            .flat_map(|f| {
                world
                    .frame(f)
                    .iter()
                    .map(|p| p.dot(target.up))
                    .collect::<Vec<_>>()
            })
            .fold(f64::INFINITY, f64::min);
        eprintln!(
            "{}: limb directions mean {mean:.3} deg ({}), skating x{skating_ratio:.3} of the \
             source's, leg ratio {:.4} (measured {ratio:.4}), root path error {:.3} %, lowest \
             point {lowest:.4}, at rest {}",
            target.label,
            SEGMENT_NAMES
                .iter()
                .zip(errors)
                .map(|(name, error)| format!("{name} {error:.2}"))
                .collect::<Vec<_>>()
                .join(", "),
            report.leg_ratio,
            path * 100.0,
            report.at_rest.len(),
        );
        assert!(
            mean <= 2.0,
            "{}: mean limb direction error {mean}",
            target.label
        );
        assert!(
            errors.iter().all(|&e| e <= 4.0),
            "{}: a segment is off by more than 4 degrees: {errors:?}",
            target.label
        );
        assert!(
            skating_ratio <= 1.2,
            "{}: skating x{skating_ratio}",
            target.label
        );
        assert!(
            (report.leg_ratio / ratio - 1.0).abs() < 0.01,
            "{}: leg ratio {} against the measured {ratio}",
            target.label,
            report.leg_ratio
        );
        assert!(path <= 0.05, "{}: root path off by {path}", target.label);
        // The lowest foot stands on the floor; only the feet may reach it.
        assert!(
            lowest.abs() < 1e-6 * target_leg,
            "{}: lowest point {lowest}",
            target.label
        );
    }
}

#[test]
fn the_z_up_target_turns_the_y_up_dance_upright_and_leaves_fingers_twists_and_prop_at_rest() {
    let Some((dance, targets)) = targets("z_up_at_rest") else {
        return;
    };
    let target = &targets[2];
    let retargeted = retarget(&dance, &target.skeleton, &RetargetOptions::default()).unwrap();
    let report = &retargeted.report;
    // Y up to Z up: +Y goes to +Z.
    assert!(
        (report.axes * DVec3::Y - DVec3::Z).length() < 1e-9,
        "{}",
        report.axes
    );
    for name in [
        "DEF-thigh_twist.L",
        "DEF-upper_arm_twist.R",
        "DEF-forearm_twist.L",
        "DEF-f_index.02.L",
        "DEF-f_ring.03.R",
        "prop_sword",
    ] {
        assert!(
            report.at_rest.iter().any(|n| n == name),
            "{name} is not at rest: {report}"
        );
        let j = retargeted.bvh.skeleton.find(name).unwrap();
        let start = retargeted.bvh.skeleton.channel_starts()[j];
        assert!(
            retargeted
                .bvh
                .motion
                .frames()
                .all(|frame| frame[start..start + 3] == [0.0; 3]),
            "{name} moves"
        );
    }
    assert_eq!(report.source_of("DEF-thigh.L"), Some("UpperLeg_L"));
    assert_eq!(report.source_of("DEF-chest"), Some("Chest"));
    assert_eq!(
        report.source_of("DEF-spine.001"),
        None,
        "the middle of the spine follows"
    );
    assert_eq!(report.translation_joint.as_deref(), Some("DEF-hips"));
}

#[test]
fn a_round_trip_through_the_cmu_skeleton_returns_the_limb_directions() {
    let Some((dance, targets)) = targets("round_trip") else {
        return;
    };
    let options = RetargetOptions::default();
    let a = retarget(&dance, &targets[0].skeleton, &options).unwrap();
    let b = retarget(&a.bvh, &targets[1].skeleton, &options).unwrap();
    let back = retarget(&b.bvh, &targets[0].skeleton, &options).unwrap();
    let axes: DQuat = back.report.axes * b.report.axes;
    assert!(axes.angle_between(DQuat::IDENTITY) < 1e-9);
    let errors = direction_errors(&a.bvh, &MIXAMO, &back.bvh, &MIXAMO, DQuat::IDENTITY);
    let mean = errors.iter().sum::<f64>() / errors.len() as f64;
    eprintln!(
        "round trip (a) -> (b) -> (a): limb directions mean {mean:.3} deg, worst {:.3}",
        errors.iter().cloned().fold(0.0, f64::max)
    );
    assert!(mean <= 1.0, "round trip mean error {mean}: {errors:?}");
    let path = root_path_error(
        &a.bvh,
        "mixamorig:Hips",
        &back.bvh,
        "mixamorig:Hips",
        1.0,
        DQuat::IDENTITY,
    );
    assert!(path < 0.01, "round trip root path off by {path}");
}
