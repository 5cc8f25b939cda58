//! The name table on real hierarchies of each scheme, the explicit map, and every bad input
//! giving an error that names the problem.

use test_support::skeletons as support;

use bvh::rotations::{Axis, DVec3};
use bvh::{Bvh, Channel, Joint, Skeleton};
use retarget::{Limb, Part, RetargetError, RetargetOptions, Side, body_parts, retarget};
use std::collections::BTreeMap;
use support::*;

/// The joint the table gives `part`, by name.
fn joint_of(skeleton: &Skeleton, part: Part) -> Option<&str> {
    let parts = body_parts(skeleton);
    parts
        .iter()
        .position(|p| *p == Some(part))
        .map(|j| skeleton.joints[j].name.as_str())
}

/// Asserts the table's joints for the main parts of a skeleton, in the order hips, spine,
/// chest, neck, head, then for the left side clavicle, upper arm, forearm, hand, upper leg,
/// lower leg, foot, toe.
fn assert_parts(skeleton: &Skeleton, expected: [Option<&str>; 13]) {
    let parts = [
        Part::Hips,
        Part::Spine,
        Part::Chest,
        Part::Neck,
        Part::Head,
        Part::Sided(Side::Left, Limb::Clavicle),
        Part::Sided(Side::Left, Limb::UpperArm),
        Part::Sided(Side::Left, Limb::Forearm),
        Part::Sided(Side::Left, Limb::Hand),
        Part::Sided(Side::Left, Limb::UpperLeg),
        Part::Sided(Side::Left, Limb::LowerLeg),
        Part::Sided(Side::Left, Limb::Foot),
        Part::Sided(Side::Left, Limb::Toe),
    ];
    for (part, expected) in parts.into_iter().zip(expected) {
        assert_eq!(joint_of(skeleton, part), expected, "{part}");
    }
}

/// A skeleton from `(name, parent name, offset)`, three rotation channels per joint and
/// position channels on the root.
fn skeleton(specs: &[(&str, Option<&str>, [f64; 3])]) -> Skeleton {
    let rotation = [Axis::Z, Axis::X, Axis::Y].map(Channel::Rotation).to_vec();
    let mut joints: Vec<Joint> = Vec::new();
    for (name, parent, offset) in specs {
        let parent = parent.map(|p| joints.iter().position(|j| j.name == p).unwrap());
        let mut channels = rotation.clone();
        if parent.is_none() {
            channels.splice(0..0, [Axis::X, Axis::Y, Axis::Z].map(Channel::Position));
        }
        joints.push(Joint {
            name: (*name).to_string(),
            parent,
            offset: DVec3::from_array(*offset),
            channels,
            end_site: None,
        });
    }
    Skeleton { joints }
}

/// SMPL's 24 joints in its own order, with its parents (the kinematic tree of the SMPL
/// model) and rough offsets in metres, Y up; `names` gives the spelling.
fn smpl(names: [&'static str; 24]) -> Skeleton {
    let parents: [Option<usize>; 24] = [
        None,
        Some(0),
        Some(0),
        Some(0),
        Some(1),
        Some(2),
        Some(3),
        Some(4),
        Some(5),
        Some(6),
        Some(7),
        Some(8),
        Some(9),
        Some(9),
        Some(9),
        Some(12),
        Some(13),
        Some(14),
        Some(16),
        Some(17),
        Some(18),
        Some(19),
        Some(20),
        Some(21),
    ];
    let offsets: [[f64; 3]; 24] = [
        [0.0, 0.93, 0.0],
        [0.06, -0.09, 0.0],
        [-0.06, -0.09, 0.0],
        [0.0, 0.11, 0.0],
        [0.04, -0.38, 0.0],
        [-0.04, -0.38, 0.0],
        [0.0, 0.14, 0.0],
        [-0.01, -0.40, -0.04],
        [0.01, -0.40, -0.04],
        [0.0, 0.06, 0.0],
        [0.03, -0.06, 0.12],
        [-0.03, -0.06, 0.12],
        [0.0, 0.21, -0.03],
        [0.08, 0.12, 0.0],
        [-0.08, 0.12, 0.0],
        [0.0, 0.09, 0.05],
        [0.1, 0.03, 0.0],
        [-0.1, 0.03, 0.0],
        [0.26, 0.0, 0.0],
        [-0.26, 0.0, 0.0],
        [0.25, 0.0, 0.0],
        [-0.25, 0.0, 0.0],
        [0.08, 0.0, 0.0],
        [-0.08, 0.0, 0.0],
    ];
    let specs: Vec<(&str, Option<&str>, [f64; 3])> = (0..24)
        .map(|j| (names[j], parents[j].map(|p| names[p]), offsets[j]))
        .collect();
    skeleton(&specs)
}

const SMPL_NAMES: [&str; 24] = [
    "pelvis",
    "left_hip",
    "right_hip",
    "spine1",
    "left_knee",
    "right_knee",
    "spine2",
    "left_ankle",
    "right_ankle",
    "spine3",
    "left_foot",
    "right_foot",
    "neck",
    "left_collar",
    "right_collar",
    "head",
    "left_shoulder",
    "right_shoulder",
    "left_elbow",
    "right_elbow",
    "left_wrist",
    "right_wrist",
    "left_hand",
    "right_hand",
];

const SMPL_SHORT_NAMES: [&str; 24] = [
    "Pelvis",
    "L_Hip",
    "R_Hip",
    "Spine1",
    "L_Knee",
    "R_Knee",
    "Spine2",
    "L_Ankle",
    "R_Ankle",
    "Spine3",
    "L_Foot",
    "R_Foot",
    "Neck",
    "L_Collar",
    "R_Collar",
    "Head",
    "L_Shoulder",
    "R_Shoulder",
    "L_Elbow",
    "R_Elbow",
    "L_Wrist",
    "R_Wrist",
    "L_Hand",
    "R_Hand",
];

/// choreo's own 17 joints, as the Dance-with-Melody importer builds them
/// (`crates/dataset/src/dance_with_melody/skeleton.rs`): the head is the neck's end site.
fn choreo_skeleton() -> Skeleton {
    let mut specs = vec![
        ("Hips", None, [0.0, 95.0, 0.0]),
        ("Spine", Some("Hips"), [0.0, 8.0, 0.0]),
        ("Neck", Some("Spine"), [0.0, 45.0, 0.0]),
    ];
    for (side, x) in [("Right", -1.0), ("Left", 1.0)] {
        let n =
            |part: &str| -> &'static str { Box::leak(format!("{side}{part}").into_boxed_str()) };
        specs.extend([
            (n("Shoulder"), Some("Neck"), [x * 16.0, 0.0, 0.0]),
            (n("Arm"), Some(n("Shoulder")), [x * 28.0, 0.0, 0.0]),
            (n("ForeArm"), Some(n("Arm")), [x * 26.0, 0.0, 0.0]),
            (n("Hand"), Some(n("ForeArm")), [x * 8.0, 0.0, 0.0]),
        ]);
    }
    for (side, x) in [("Right", -1.0), ("Left", 1.0)] {
        let n =
            |part: &str| -> &'static str { Box::leak(format!("{side}{part}").into_boxed_str()) };
        specs.extend([
            (n("UpLeg"), Some("Hips"), [x * 9.0, 0.0, 0.0]),
            (n("Leg"), Some(n("UpLeg")), [0.0, -44.0, 0.0]),
            (n("Foot"), Some(n("Leg")), [0.0, -43.0, 0.0]),
        ]);
    }
    let mut skeleton = skeleton(&specs);
    assert_eq!(skeleton.joints.len(), 17);
    let neck = skeleton.find("Neck").unwrap();
    skeleton.joints[neck].end_site = Some(DVec3::new(0.0, 20.0, 0.0));
    skeleton
}

#[test]
fn the_table_places_the_parts_of_every_scheme() {
    // Mixamo (the shared freebvh.bvh).
    if let Some(mixamo) = shared_bvh("names_mixamo", "misc/freebvh.bvh") {
        let m = |n: &'static str| Some(n);
        assert_parts(
            &mixamo.skeleton,
            [
                m("mixamorig:Hips"),
                m("mixamorig:Spine"),
                m("mixamorig:Spine2"),
                m("mixamorig:Neck"),
                m("mixamorig:Head"),
                m("mixamorig:LeftShoulder"),
                m("mixamorig:LeftArm"),
                m("mixamorig:LeftForeArm"),
                m("mixamorig:LeftHand"),
                m("mixamorig:LeftUpLeg"),
                m("mixamorig:LeftLeg"),
                m("mixamorig:LeftFoot"),
                m("mixamorig:LeftToeBase"),
            ],
        );
        let parts = body_parts(&mixamo.skeleton);
        let finger = mixamo.skeleton.find("mixamorig:LeftHandIndex1").unwrap();
        assert_eq!(parts[finger], None, "fingers have no part");
    }
    // CMU (the shared cmu_01_01.bvh): LHipJoint and Spine (between LowerBack and Spine1)
    // have no part.
    if let Some(cmu) = shared_bvh("names_cmu", "misc/cmu_01_01.bvh") {
        assert_parts(
            &cmu.skeleton,
            [
                Some("Hips"),
                Some("LowerBack"),
                Some("Spine1"),
                Some("Neck"),
                Some("Head"),
                Some("LeftShoulder"),
                Some("LeftArm"),
                Some("LeftForeArm"),
                Some("LeftHand"),
                Some("LeftUpLeg"),
                Some("LeftLeg"),
                Some("LeftFoot"),
                Some("LeftToeBase"),
            ],
        );
        let parts = body_parts(&cmu.skeleton);
        assert_eq!(parts[cmu.skeleton.find("LHipJoint").unwrap()], None);
    }
    // Bandai-Namco (the shared dance): joint_Root above the hips has no part.
    if let Some(bandai) = shared_bvh(
        "names_bandai",
        "bandai-namco/dataset-1_dance-short_normal_001.bvh",
    ) {
        assert_parts(
            &bandai.skeleton,
            [
                Some("Hips"),
                Some("Spine"),
                Some("Chest"),
                Some("Neck"),
                Some("Head"),
                Some("Shoulder_L"),
                Some("UpperArm_L"),
                Some("LowerArm_L"),
                Some("Hand_L"),
                Some("UpperLeg_L"),
                Some("LowerLeg_L"),
                Some("Foot_L"),
                Some("Toes_L"),
            ],
        );
        assert_eq!(body_parts(&bandai.skeleton)[0], None, "joint_Root");
    }
    // mocapbank.bvh: Collar, then Shoulder as the upper arm, Elbow, Wrist, Hip, Knee, Ankle.
    if let Some(mocapbank) = shared_bvh("names_mocapbank", "misc/mocapbank.bvh") {
        assert_parts(
            &mocapbank.skeleton,
            [
                Some("Hips"),
                Some("Chest"),
                Some("Chest2"),
                Some("Neck"),
                Some("Head"),
                Some("LeftCollar"),
                Some("LeftShoulder"),
                Some("LeftElbow"),
                Some("LeftWrist"),
                Some("LeftHip"),
                Some("LeftKnee"),
                Some("LeftAnkle"),
                None,
            ],
        );
    }
    // SMPL, both spellings: left_shoulder is the upper arm (after left_collar), left_foot the
    // toe (after left_ankle), left_hand beyond the wrist has no part.
    for (names, hand) in [(SMPL_NAMES, "left_hand"), (SMPL_SHORT_NAMES, "L_Hand")] {
        let smpl = smpl(names);
        let n = |j: usize| Some(names[j]);
        assert_parts(
            &smpl,
            [
                n(0),
                n(3),
                n(9),
                n(12),
                n(15),
                n(13),
                n(16),
                n(18),
                n(20),
                n(1),
                n(4),
                n(7),
                n(10),
            ],
        );
        assert_eq!(body_parts(&smpl)[smpl.find(hand).unwrap()], None);
    }
    // Rigify-like deform bones.
    let rigify = rigify_z_up();
    assert_parts(
        &rigify,
        [
            Some("DEF-hips"),
            Some("DEF-spine"),
            Some("DEF-chest"),
            Some("DEF-neck"),
            Some("DEF-head"),
            Some("DEF-shoulder.L"),
            Some("DEF-upper_arm.L"),
            Some("DEF-forearm.L"),
            Some("DEF-hand.L"),
            Some("DEF-thigh.L"),
            Some("DEF-shin.L"),
            Some("DEF-foot.L"),
            Some("DEF-toe.L"),
        ],
    );
    // choreo's own: no head joint, no toes.
    assert_parts(
        &choreo_skeleton(),
        [
            Some("Hips"),
            Some("Spine"),
            None,
            Some("Neck"),
            None,
            Some("LeftShoulder"),
            Some("LeftArm"),
            Some("LeftForeArm"),
            Some("LeftHand"),
            Some("LeftUpLeg"),
            Some("LeftLeg"),
            Some("LeftFoot"),
            None,
        ],
    );
}

/// Three frames of `skeleton` standing still (the root at its offset).
fn still(skeleton: Skeleton) -> Bvh {
    let channels = skeleton.channel_count();
    Bvh {
        skeleton,
        motion: bvh::Motion {
            frame_time: 1.0 / 30.0,
            channels,
            values: vec![0.0; 3 * channels],
        },
    }
}

#[test]
fn smpl_and_choreo_skeletons_retarget_onto_each_other_in_both_directions() {
    let choreo = still(choreo_skeleton());
    let smpl = smpl(SMPL_NAMES);
    let onto_smpl = retarget(&choreo, &smpl, &RetargetOptions::default()).unwrap();
    let report = &onto_smpl.report;
    assert_eq!(report.source_of("left_shoulder"), Some("LeftArm"));
    assert_eq!(report.source_of("left_hip"), Some("LeftUpLeg"));
    assert_eq!(report.source_of("spine1"), Some("Spine"));
    assert_eq!(report.source_of("left_foot"), None, "choreo has no toe");
    // The report's text names each pair and the joints at rest.
    let text = report.to_string();
    assert!(
        text.contains("left_knee <- LeftLeg (left lower leg)"),
        "{text}"
    );
    assert!(
        text.contains("at rest (") && text.contains("left_hand"),
        "{text}"
    );
    let back = retarget(
        &still(onto_smpl.bvh.skeleton.clone()),
        &choreo.skeleton,
        &RetargetOptions::default(),
    )
    .unwrap();
    assert_eq!(back.report.source_of("LeftForeArm"), Some("left_elbow"));
}

#[test]
fn an_explicit_map_overrides_the_table_and_places_unknown_names() {
    let choreo = still(choreo_skeleton());
    // A skeleton with names no table knows, for every joint.
    let mut target = choreo_skeleton();
    for (j, joint) in target.joints.iter_mut().enumerate() {
        joint.name = format!("bone_{j:02}");
    }
    let names: Vec<String> = target.joints.iter().map(|j| j.name.clone()).collect();
    let error = retarget(&choreo, &target, &RetargetOptions::default()).unwrap_err();
    assert!(
        error
            .to_string()
            .starts_with("the target skeleton has no joint for hips, spine, left upper leg"),
        "{error}"
    );
    let map: BTreeMap<String, String> = names
        .iter()
        .zip(&choreo.skeleton.joints)
        .map(|(t, s)| (t.clone(), s.name.clone()))
        .collect();
    let options = RetargetOptions {
        map,
        ..RetargetOptions::default()
    };
    let retargeted = retarget(&choreo, &target, &options).unwrap();
    assert_eq!(retargeted.report.pairs.len(), 17);
    assert!(
        retargeted
            .report
            .pairs
            .iter()
            .all(|p| p.matched == retarget::Matched::Map)
    );
    // The map wins over the table: the right thigh follows the left one.
    let options = RetargetOptions {
        map: [("RightUpLeg".to_string(), "LeftUpLeg".to_string())].into(),
        ..RetargetOptions::default()
    };
    let crossed = retarget(&choreo, &choreo.skeleton, &options).unwrap();
    assert_eq!(crossed.report.source_of("RightUpLeg"), Some("LeftUpLeg"));
    assert_eq!(
        crossed.report.source_of("LeftUpLeg"),
        None,
        "its source is taken"
    );
}

fn error(source: &Bvh, target: &Skeleton, map: &[(&str, &str)]) -> String {
    let options = RetargetOptions {
        map: map
            .iter()
            .map(|(t, s)| (t.to_string(), s.to_string()))
            .collect(),
        ..RetargetOptions::default()
    };
    let error: RetargetError = retarget(source, target, &options).unwrap_err();
    error.to_string()
}

#[test]
fn bad_input_gives_an_error_that_names_the_problem() {
    let source = still(choreo_skeleton());
    let good = choreo_skeleton();

    let mut legless = good.clone();
    legless
        .joints
        .retain(|j| !j.name.contains("Leg") && !j.name.contains("Foot"));
    assert_eq!(
        error(&source, &legless, &[]),
        "the target skeleton has no joint for left upper leg, left lower leg, left foot, right \
         upper leg, right lower leg, right foot (the name table knows Mixamo, CMU, Rigify, SMPL, \
         Bandai-Namco and choreo names; name the joints with a map)"
    );
    let mut spineless = choreo_skeleton();
    spineless.joints[1].name = "Torso_Bone".into();
    assert!(
        error(&source, &spineless, &[]).starts_with("the target skeleton has no joint for spine (")
    );

    let mut duplicate = good.clone();
    duplicate.joints[5].name = "Twin".into();
    duplicate.joints[9].name = "Twin".into();
    assert_eq!(
        error(&source, &duplicate, &[]),
        "the target skeleton has two joints named \"Twin\" (joints 5 and 9)"
    );
    let mut unnamed = good.clone();
    unnamed.joints[4].name = " ".into();
    assert_eq!(
        error(&source, &unnamed, &[]),
        "the target skeleton has a joint without a name (joint 4)"
    );
    let mut nan = good.clone();
    nan.joints[12].offset.y = f64::NAN;
    assert_eq!(
        error(&source, &nan, &[]),
        "the target skeleton has a non-finite offset at joint \"RightLeg\""
    );
    let mut huge = good.clone();
    for n in 0..100_000 {
        let parent = huge.joints.len() - 1;
        huge.joints.push(Joint {
            name: format!("prop{n}"),
            parent: Some(parent),
            offset: DVec3::X,
            channels: Vec::new(),
            end_site: None,
        });
    }
    assert_eq!(
        error(&source, &huge, &[]),
        "the target skeleton has 100017 joints, more than the 10000 a skeleton may have"
    );
    assert_eq!(
        error(&source, &good, &[("LeftToe", "LeftFoot")]),
        "the joint map names target joint \"LeftToe\", which the target skeleton does not have"
    );
    assert_eq!(
        error(&source, &good, &[("LeftFoot", "LeftToe")]),
        "the joint map names source joint \"LeftToe\" (for \"LeftFoot\"), which the source \
         skeleton does not have"
    );
    assert_eq!(
        error(
            &source,
            &good,
            &[("LeftFoot", "Hips"), ("RightFoot", "Hips")]
        ),
        "the joint map maps both \"LeftFoot\" and \"RightFoot\" to source joint \"Hips\""
    );
    assert_eq!(
        error(
            &source,
            &good,
            &[("LeftUpLeg", "LeftFoot"), ("LeftFoot", "LeftUpLeg")]
        ),
        "the joint map makes a cycle: target \"LeftUpLeg\" is above \"LeftFoot\" but its source \
         \"LeftFoot\" is not above \"LeftUpLeg\""
    );
    let mut broken = still(choreo_skeleton());
    broken.motion.values[7] = f64::NAN;
    assert_eq!(
        error(&broken, &good, &[]),
        "the source motion has a non-finite value in frame 0"
    );
    assert!(matches!(
        retarget::map_from_toml("LeftFoot = 3"),
        Err(RetargetError::Map { .. })
    ));
    assert_eq!(
        retarget::map_from_toml("LeftFoot = 3")
            .unwrap_err()
            .to_string(),
        "the joint map maps \"LeftFoot\" to 3, expected a non-empty source joint name in quotes"
    );
    assert!(
        retarget::map_from_toml("LeftFoot = ")
            .unwrap_err()
            .to_string()
            .starts_with("the joint map is not valid TOML: ")
    );
}
