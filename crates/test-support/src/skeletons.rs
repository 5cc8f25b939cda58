//! The retargeting tests' skeletons (feature `skeletons`; see `crates/retarget/tests/data/README.md`
//! for where their names and proportions come from) and the measures they assert on.

use bvh::rotations::{Axis, DQuat, DVec3};
use bvh::{Bvh, Channel, Joint, Skeleton};
use std::path::Path;

/// The ten measured segments of a skeleton, by joint names, in this order: spine (its lowest
/// joint to its highest, the chest), neck (neck to head), left thigh, left shin, right thigh, right shin, left upper arm,
/// left forearm, right upper arm, right forearm.
pub type Segments = [(&'static str, &'static str); 10];

/// The names of the ten measured segments of [`Segments`], in its order.
pub const SEGMENT_NAMES: [&str; 10] = [
    "spine",
    "neck",
    "left hip-knee",
    "left knee-ankle",
    "right hip-knee",
    "right knee-ankle",
    "left shoulder-elbow",
    "left elbow-wrist",
    "right shoulder-elbow",
    "right elbow-wrist",
];

/// The measured segments of the Bandai-Namco source dance.
pub const BANDAI: Segments = [
    ("Spine", "Chest"),
    ("Neck", "Head"),
    ("UpperLeg_L", "LowerLeg_L"),
    ("LowerLeg_L", "Foot_L"),
    ("UpperLeg_R", "LowerLeg_R"),
    ("LowerLeg_R", "Foot_R"),
    ("UpperArm_L", "LowerArm_L"),
    ("LowerArm_L", "Hand_L"),
    ("UpperArm_R", "LowerArm_R"),
    ("LowerArm_R", "Hand_R"),
];

/// The measured segments of skeleton (a), Mixamo names.
pub const MIXAMO: Segments = [
    ("mixamorig:Spine", "mixamorig:Spine2"),
    ("mixamorig:Neck", "mixamorig:Head"),
    ("mixamorig:LeftUpLeg", "mixamorig:LeftLeg"),
    ("mixamorig:LeftLeg", "mixamorig:LeftFoot"),
    ("mixamorig:RightUpLeg", "mixamorig:RightLeg"),
    ("mixamorig:RightLeg", "mixamorig:RightFoot"),
    ("mixamorig:LeftArm", "mixamorig:LeftForeArm"),
    ("mixamorig:LeftForeArm", "mixamorig:LeftHand"),
    ("mixamorig:RightArm", "mixamorig:RightForeArm"),
    ("mixamorig:RightForeArm", "mixamorig:RightHand"),
];

/// The measured segments of skeleton (b), the CMU hierarchy.
pub const CMU: Segments = [
    ("LowerBack", "Spine1"),
    ("Neck", "Head"),
    ("LeftUpLeg", "LeftLeg"),
    ("LeftLeg", "LeftFoot"),
    ("RightUpLeg", "RightLeg"),
    ("RightLeg", "RightFoot"),
    ("LeftArm", "LeftForeArm"),
    ("LeftForeArm", "LeftHand"),
    ("RightArm", "RightForeArm"),
    ("RightForeArm", "RightHand"),
];

/// The measured segments of skeleton (c), Rigify-like names.
pub const RIGIFY: Segments = [
    ("DEF-spine", "DEF-chest"),
    ("DEF-neck", "DEF-head"),
    ("DEF-thigh.L", "DEF-shin.L"),
    ("DEF-shin.L", "DEF-foot.L"),
    ("DEF-thigh.R", "DEF-shin.R"),
    ("DEF-shin.R", "DEF-foot.R"),
    ("DEF-upper_arm.L", "DEF-forearm.L"),
    ("DEF-forearm.L", "DEF-hand.L"),
    ("DEF-upper_arm.R", "DEF-forearm.R"),
    ("DEF-forearm.R", "DEF-hand.R"),
];

/// The shared data's BVH `relative` (under `bvh/`), or `None` after a skip message.
pub fn shared_bvh(test: &str, relative: &str) -> Option<Bvh> {
    let path = crate::shared_path(test, Path::new("bvh").join(relative))?;
    Some(Bvh::from_path(&path).unwrap_or_else(|error| panic!("{error}")))
}

fn index(skeleton: &Skeleton, name: &str) -> usize {
    skeleton
        .find(name)
        .unwrap_or_else(|| panic!("no joint {name}"))
}

/// Every joint below `joint` (not itself).
fn below(skeleton: &Skeleton, joint: usize) -> Vec<usize> {
    (0..skeleton.joints.len())
        .filter(|&j| {
            let mut at = skeleton.joints[j].parent;
            while let Some(p) = at {
                if p == joint {
                    return true;
                }
                at = skeleton.joints[p].parent;
            }
            false
        })
        .collect()
}

/// Skeleton (a): the hierarchy of the shared `misc/freebvh.bvh` (Mixamo names, 52 joints with
/// fingers), arms lowered 40 degrees into an A-pose, thighs 25 % longer, shins 10 % longer,
/// the spine 15 % longer and the arms 10 % shorter than Mixamo's.
pub fn mixamo_a_pose(freebvh: &Skeleton) -> Skeleton {
    let mut skeleton = freebvh.clone();
    let mut scale = |name: &str, factor: f64| {
        let j = index(&skeleton, name);
        skeleton.joints[j].offset *= factor;
    };
    for side in ["Left", "Right"] {
        scale(&format!("mixamorig:{side}Leg"), 1.25);
        scale(&format!("mixamorig:{side}Foot"), 1.1);
        scale(&format!("mixamorig:{side}ForeArm"), 0.9);
        scale(&format!("mixamorig:{side}Hand"), 0.9);
    }
    for name in ["mixamorig:Spine1", "mixamorig:Spine2", "mixamorig:Neck"] {
        scale(name, 1.15);
    }
    // Left arm along +X, right along -X, face +Z: lowering both arms turns them about Z.
    for (side, angle) in [("Left", -40f64), ("Right", 40f64)] {
        let arm = index(&skeleton, &format!("mixamorig:{side}Arm"));
        let turn = DQuat::from_rotation_z(angle.to_radians());
        for j in below(&skeleton, arm) {
            let joint = &mut skeleton.joints[j];
            joint.offset = turn * joint.offset;
            joint.end_site = joint.end_site.map(|end| turn * end);
        }
    }
    skeleton
}

/// One joint of a hand-built skeleton: name, parent name, offset, channel letters.
struct Spec(&'static str, Option<&'static str>, [f64; 3]);

fn build(specs: &[Spec], root_channels: Vec<Channel>, channels: Vec<Channel>) -> Skeleton {
    let mut joints: Vec<Joint> = Vec::new();
    for Spec(name, parent, offset) in specs {
        let parent = parent.map(|p| joints.iter().position(|j| j.name == p).unwrap());
        joints.push(Joint {
            name: (*name).into(),
            parent,
            offset: DVec3::from_array(*offset),
            channels: if parent.is_none() {
                root_channels.clone()
            } else {
                channels.clone()
            },
            end_site: None,
        });
    }
    // Chains end in end sites 5 cm (0.05 m) on along their last bone.
    let leaves: Vec<usize> = (0..joints.len())
        .filter(|&j| !joints.iter().any(|c| c.parent == Some(j)))
        .collect();
    for j in leaves {
        let along = joints[j].offset.normalize_or_zero();
        joints[j].end_site = Some(along * 0.05);
    }
    Skeleton { joints }
}

fn rotations(axes: [Axis; 3]) -> Vec<Channel> {
    axes.map(Channel::Rotation).to_vec()
}

/// Skeleton (c): Rigify-like deform names (`DEF-thigh.L`), Z up, metres, facing -Y, a
/// T-pose with twist bones in the upper arms, forearms and thighs, three fingers of three
/// joints per hand and a prop on the right hand; rotation order XYZ. Segment lengths are
/// Winter's fractions of a 1.75 m body (Biomechanics and Motor Control of Human Movement,
/// table 4.1).
pub fn rigify_z_up() -> Skeleton {
    let h = 1.75;
    let (thigh, shank, upper_arm, forearm, hand) =
        (0.245 * h, 0.246 * h, 0.186 * h, 0.146 * h, 0.108 * h);
    let mut specs = vec![
        Spec("DEF-hips", None, [0.0, 0.0, 0.0]),
        Spec("DEF-spine", Some("DEF-hips"), [0.0, 0.0, 0.10]),
        Spec("DEF-spine.001", Some("DEF-spine"), [0.0, 0.0, 0.12]),
        Spec("DEF-chest", Some("DEF-spine.001"), [0.0, 0.0, 0.14]),
        Spec("DEF-neck", Some("DEF-chest"), [0.0, 0.0, 0.16]),
        Spec("DEF-head", Some("DEF-neck"), [0.0, 0.0, 0.11]),
    ];
    let mut legs = Vec::new();
    let sides: [(&str, f64); 2] = [("L", 1.0), ("R", -1.0)];
    let leaked = |s: String| -> &'static str { Box::leak(s.into_boxed_str()) };
    for (side, x) in sides {
        let n = |base: &str| leaked(format!("DEF-{base}.{side}"));
        specs.extend([
            Spec(n("shoulder"), Some("DEF-chest"), [x * 0.03, 0.0, 0.13]),
            Spec(n("upper_arm"), Some(n("shoulder")), [x * 0.16, 0.0, 0.0]),
            Spec(
                n("upper_arm_twist"),
                Some(n("upper_arm")),
                [x * upper_arm / 2.0, 0.0, 0.0],
            ),
            Spec(
                n("forearm"),
                Some(n("upper_arm_twist")),
                [x * upper_arm / 2.0, 0.0, 0.0],
            ),
            Spec(
                n("forearm_twist"),
                Some(n("forearm")),
                [x * forearm / 2.0, 0.0, 0.0],
            ),
            Spec(
                n("hand"),
                Some(n("forearm_twist")),
                [x * forearm / 2.0, 0.0, 0.0],
            ),
        ]);
        // Depth-first file order, as BVH writes it: the fingers and the prop under the hand,
        // the legs (under the hips) after both arms (under the chest).
        for (finger, y) in [("f_index", -0.02), ("f_middle", 0.0), ("f_ring", 0.02)] {
            let first = leaked(format!("DEF-{finger}.01.{side}"));
            let second = leaked(format!("DEF-{finger}.02.{side}"));
            let third = leaked(format!("DEF-{finger}.03.{side}"));
            specs.extend([
                Spec(first, Some(n("hand")), [x * hand * 0.45, y, 0.0]),
                Spec(second, Some(first), [x * hand * 0.25, 0.0, 0.0]),
                Spec(third, Some(second), [x * hand * 0.2, 0.0, 0.0]),
            ]);
        }
        if side == "R" {
            specs.push(Spec("prop_sword", Some("DEF-hand.R"), [-0.05, 0.0, -0.02]));
        }
        legs.extend([
            Spec(n("thigh"), Some("DEF-hips"), [x * 0.09, 0.0, -0.05]),
            Spec(n("thigh_twist"), Some(n("thigh")), [0.0, 0.0, -thigh / 2.0]),
            Spec(n("shin"), Some(n("thigh_twist")), [0.0, 0.0, -thigh / 2.0]),
            Spec(n("foot"), Some(n("shin")), [0.0, 0.0, -shank]),
            Spec(n("toe"), Some(n("foot")), [0.0, -0.14, -0.05]),
        ]);
    }
    specs.extend(legs);
    // The hips stand 0.93 m above the floor: the legs are 0.05 + thigh + shank long.
    let mut skeleton = build(
        &specs,
        [
            vec![
                Channel::Position(Axis::X),
                Channel::Position(Axis::Y),
                Channel::Position(Axis::Z),
            ],
            rotations([Axis::X, Axis::Y, Axis::Z]),
        ]
        .concat(),
        rotations([Axis::X, Axis::Y, Axis::Z]),
    );
    skeleton.joints[0].offset = DVec3::new(0.0, 0.0, 0.05 + thigh + shank);
    skeleton
}

/// Per frame, the world direction of each segment.
pub fn directions(bvh: &Bvh, segments: &Segments) -> Vec<[DVec3; 10]> {
    let world = bvh.world_positions();
    let pairs = segments.map(|(a, b)| (index(&bvh.skeleton, a), index(&bvh.skeleton, b)));
    (0..world.frame_count)
        .map(|f| pairs.map(|(a, b)| (world.position(f, b) - world.position(f, a)).normalize()))
        .collect()
}

/// Mean angle in degrees between the segments of `a` (turned by `axes` into `b`'s world)
/// and `b`, per segment.
pub fn direction_errors(
    a: &Bvh,
    a_segments: &Segments,
    b: &Bvh,
    b_segments: &Segments,
    axes: DQuat,
) -> [f64; 10] {
    let (da, db) = (directions(a, a_segments), directions(b, b_segments));
    assert_eq!(da.len(), db.len());
    let mut sums = [0.0; 10];
    for (fa, fb) in da.iter().zip(&db) {
        for s in 0..10 {
            sums[s] += (axes * fa[s])
                .dot(fb[s])
                .clamp(-1.0, 1.0)
                .acos()
                .to_degrees();
        }
    }
    sums.map(|sum| sum / da.len() as f64)
}

/// Hip-to-ankle leg length of the skeleton's left and right legs, averaged over the frames.
pub fn leg_length(bvh: &Bvh, segments: &Segments) -> f64 {
    let world = bvh.world_positions();
    let mut total = 0.0;
    for f in 0..world.frame_count {
        for (upper, lower) in [(2, 3), (4, 5)] {
            let (hip, knee) = segments[upper];
            let (_, ankle) = segments[lower];
            let [hip, knee, ankle] =
                [hip, knee, ankle].map(|n| world.position(f, index(&bvh.skeleton, n)));
            total += hip.distance(knee) + knee.distance(ankle);
        }
    }
    total / (2 * world.frame_count) as f64
}

/// Foot skating in leg lengths per second: the mean horizontal speed of each ankle over the
/// frame steps where it is low (within 5 % of a leg length of its 10th-percentile height) in
/// both frames.
pub fn skating(bvh: &Bvh, segments: &Segments, up: DVec3) -> f64 {
    let world = bvh.world_positions();
    let leg = leg_length(bvh, segments);
    let fps = bvh.motion.fps();
    let (mut sum, mut steps) = (0.0, 0usize);
    for (_, ankle) in [segments[3], segments[5]] {
        let ankle = index(&bvh.skeleton, ankle);
        let track: Vec<DVec3> = (0..world.frame_count)
            .map(|f| world.position(f, ankle))
            .collect();
        let mut heights: Vec<f64> = track.iter().map(|p| p.dot(up)).collect();
        heights.sort_by(f64::total_cmp);
        let low = heights[heights.len() / 10] + 0.05 * leg;
        for pair in track.windows(2) {
            if pair[0].dot(up) <= low && pair[1].dot(up) <= low {
                let step = pair[1] - pair[0];
                sum += (step - up * step.dot(up)).length() * fps / leg;
                steps += 1;
            }
        }
    }
    sum / steps.max(1) as f64
}

/// The relative error of the target's hips path (from its first frame) against the source's
/// scaled by `ratio` and turned by `axes`: the summed distance over the summed length.
pub fn root_path_error(
    source: &Bvh,
    source_hips: &str,
    target: &Bvh,
    target_hips: &str,
    ratio: f64,
    axes: DQuat,
) -> f64 {
    let (ws, wt) = (source.world_positions(), target.world_positions());
    let (s, t) = (
        index(&source.skeleton, source_hips),
        index(&target.skeleton, target_hips),
    );
    let (s0, t0) = (ws.position(0, s), wt.position(0, t));
    let (mut off, mut length) = (0.0, 0.0);
    for f in 0..ws.frame_count {
        let expected = axes * (ws.position(f, s) - s0) * ratio;
        off += (wt.position(f, t) - t0 - expected).length();
        length += expected.length();
    }
    off / length
}
