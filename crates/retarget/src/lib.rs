//! Retarget BVH motion onto another skeleton: a dance of choreo's 17-joint figure onto a
//! Mixamo rig, a CMU skeleton onto a game character, any body onto any body.
//!
//! [`retarget`] takes the source motion (a [`Bvh`]) and the target's [`Skeleton`] (e.g. the
//! hierarchy of the character's own BVH file, whose frames do not matter) and returns a new
//! [`Bvh`] on the target's hierarchy, offsets and channel orders, with a [`Report`] of which
//! target joint follows which source joint.
//!
//! - **Joint correspondence** by name: a built-in table of body parts ([`Part`]) knows the
//!   Mixamo, CMU, Blender/Rigify, SMPL, Bandai-Namco and choreo names, matched case-,
//!   separator- and prefix-insensitively ([`normalise`]); [`RetargetOptions::map`] names any
//!   other pair. Target joints without a source (fingers, twist bones, props) keep their rest
//!   rotation. A skeleton without hips, a spine or two legs is refused, naming what is missing.
//! - **World bone directions**, not Euler angles: rest poses differ (T-pose against A-pose,
//!   bones along other local axes, other rotation orders, another up axis or unit), so each
//!   target bone is turned so that it points where its source bone points, with the twist the
//!   source's rotation carries; the result is written in the target's own channel orders.
//! - **Proportions**: the root's travel and height are scaled by the ratio of leg lengths
//!   (target over source, hip to ankle); while a source foot is planted the target's ankle is
//!   held where the scaled source ankle is (two-bone IK, [`bvh::two_bone`], which the choreography crate's foot lock uses too), so a
//!   shorter or taller character neither skates nor floats; the lowest foot of the whole
//!   motion stands on the target's floor (height 0 along its up axis).
//!
//! ```
//! use bvh::{Bvh, Channel, Joint, Motion, Skeleton};
//! use bvh::rotations::{Axis, DVec3};
//!
//! // A small body in centimetres, Y up: hips, spine, head, two legs.
//! fn body(prefix: &str, scale: f64) -> Skeleton {
//!     let rotation = vec![Channel::Rotation(Axis::Z), Channel::Rotation(Axis::X), Channel::Rotation(Axis::Y)];
//!     let mut joints = vec![Joint {
//!         name: format!("{prefix}Hips"),
//!         parent: None,
//!         offset: DVec3::ZERO,
//!         channels: [vec![Channel::Position(Axis::X), Channel::Position(Axis::Y), Channel::Position(Axis::Z)], rotation.clone()].concat(),
//!         end_site: None,
//!     }];
//!     let mut add = |name: String, parent: usize, offset: DVec3, end: bool| {
//!         joints.push(Joint { name, parent: Some(parent), offset: offset * scale, channels: rotation.clone(), end_site: end.then_some(DVec3::new(0.0, 0.0, 10.0 * scale)) });
//!         joints.len() - 1
//!     };
//!     let spine = add(format!("{prefix}Spine"), 0, DVec3::new(0.0, 10.0, 0.0), false);
//!     add(format!("{prefix}Head"), spine, DVec3::new(0.0, 40.0, 0.0), true);
//!     for (side, x) in [("Left", 10.0), ("Right", -10.0)] {
//!         let upper = add(format!("{prefix}{side}UpLeg"), 0, DVec3::new(x, 0.0, 0.0), false);
//!         let lower = add(format!("{prefix}{side}Leg"), upper, DVec3::new(0.0, -45.0, 0.0), false);
//!         add(format!("{prefix}{side}Foot"), lower, DVec3::new(0.0, -45.0, 0.0), true);
//!     }
//!     Skeleton { joints }
//! }
//!
//! // Two frames of the source: standing, then walked 30 cm forward.
//! let source_skeleton = body("", 1.0);
//! let channels = source_skeleton.channel_count();
//! let mut values = vec![0.0; 2 * channels];
//! values[1] = 90.0;
//! values[channels + 1] = 90.0;
//! values[channels + 2] = 30.0;
//! let source = Bvh { skeleton: source_skeleton, motion: Motion { frame_time: 1.0 / 30.0, channels, values } };
//!
//! // A Mixamo-named character twice as tall.
//! let target = body("mixamorig:", 2.0);
//! let retargeted = retarget::retarget(&source, &target, &retarget::RetargetOptions::default())?;
//! assert_eq!(retargeted.bvh.skeleton, target);
//! assert_eq!(retargeted.report.source_of("mixamorig:LeftUpLeg"), Some("LeftUpLeg"));
//! assert!((retargeted.report.leg_ratio - 2.0).abs() < 1e-9);
//! // It walks twice as far, with its feet on the floor.
//! let world = retargeted.bvh.world_positions();
//! let walked = world.position(1, 0) - world.position(0, 0);
//! assert!((walked - DVec3::new(0.0, 0.0, 60.0)).length() < 1e-9);
//! assert!(world.position(0, target.find("mixamorig:LeftFoot").unwrap()).y.abs() < 1e-9);
//! # Ok::<(), retarget::RetargetError>(())
//! ```
#![warn(missing_docs)]

mod contacts;
mod error;
mod mapping;
mod names;
mod report;
mod transfer;

pub use error::{RetargetError, Role};
pub use mapping::{MAX_JOINTS, Matched, map_from_toml};
pub use names::{Limb, Part, Side, body_parts, normalise};
pub use report::{Pair, Report};

use bvh::{Bvh, Channel, Motion, Skeleton};
use mapping::Correspondence;
use names::Limb::{Foot, LowerLeg, Toe, UpperLeg};
use rotations::{Axis, DMat3, DQuat, DVec3, quat_to_euler_degrees_near};
use std::collections::BTreeMap;
use transfer::{Leg, Rig, SourceFrame};

/// How to retarget.
#[derive(Debug, Clone, PartialEq)]
pub struct RetargetOptions {
    /// Explicit pairs, target joint name -> source joint name, that take precedence over the
    /// built-in name table (read one with [`map_from_toml`]).
    pub map: BTreeMap<String, String>,
    /// Hold each target foot where the scaled source foot is while the source's foot is
    /// planted (on by default).
    pub hold_feet: bool,
}

impl Default for RetargetOptions {
    fn default() -> Self {
        RetargetOptions {
            map: BTreeMap::new(),
            hold_feet: true,
        }
    }
}

/// The retargeted motion and how it was made.
#[derive(Debug, Clone, PartialEq)]
pub struct Retargeted {
    /// The motion on the target skeleton, at the source's frame rate.
    pub bvh: Bvh,
    /// Which target joints follow which source joints.
    pub report: Report,
}

/// Puts the motion of `source` on `target` (see the crate's documentation for how).
///
/// # Errors
/// A malformed skeleton (no joints, more than [`MAX_JOINTS`], an empty or duplicate name, a
/// non-finite offset), a skeleton without hips, a spine or two legs, a map naming unknown
/// joints, giving one source joint to two target joints or turning the hierarchy upside down,
/// a source motion whose values do not fit its skeleton or are not finite, a skeleton whose up
/// axis cannot be told from its rest pose.
pub fn retarget(
    source: &Bvh,
    target: &Skeleton,
    options: &RetargetOptions,
) -> Result<Retargeted, RetargetError> {
    mapping::check_skeleton(&source.skeleton, Role::Source)?;
    mapping::check_skeleton(target, Role::Target)?;
    check_motion(source)?;
    let correspondence = mapping::correspond(&source.skeleton, target, &options.map)?;
    let part = |part: Part| {
        correspondence
            .target(part)
            .expect("required parts are present")
    };
    let source_part = |part: Part| {
        correspondence
            .source(part)
            .expect("required parts are present")
    };

    let world = source.world_positions();
    let frames = world.frame_count;
    let target_rest = rest_positions(target);
    let Axes {
        rotation: axes,
        up,
        source_up,
    } = world_axes(&source.skeleton, &world, &target_rest, &correspondence)?;
    let (source_leg, target_leg) = leg_lengths(&world, &target_rest, &correspondence)?;
    let scale = target_leg / source_leg;
    let source_joints = source.skeleton.joints.len();

    let driven: Vec<bool> = (0..target.joints.len())
        .map(|t| {
            correspondence.source_of[t].is_some() && target.joints[t].rotation_order().is_some()
        })
        .collect();
    let rig = rig(
        target,
        &correspondence,
        &driven,
        &source.skeleton,
        &target_rest,
    );
    let source_of: Vec<Option<usize>> = correspondence
        .source_of
        .iter()
        .map(|pair| pair.map(|(s, _)| s))
        .collect();

    let legs: Vec<Leg> = [Side::Left, Side::Right]
        .into_iter()
        .map(|side| {
            let [upper, lower, foot] = legs_of(side, &part);
            Leg {
                upper,
                lower,
                foot,
                source_foot: source_part(Part::Sided(side, Foot)),
            }
        })
        .filter(|leg| driven[leg.upper] && driven[leg.lower])
        .collect();
    let source_hips = source_part(Part::Hips);
    let mut poses = Vec::with_capacity(frames);
    for f in 0..frames {
        let range = f * source_joints..(f + 1) * source_joints;
        let frame = SourceFrame {
            rotations: &world.rotations[range],
            positions: &world.frame(f)[..source_joints],
            axes,
        };
        let hips_at = axes * frame.positions[source_hips] * scale;
        poses.push(rig.pose(&rig.world_rotations(&source_of, &frame), hips_at));
    }
    if options.hold_feet {
        for leg in &legs {
            let track: Vec<DVec3> = (0..frames)
                .map(|f| world.position(f, leg.source_foot))
                .collect();
            let fps = source.motion.fps();
            for contact in contacts::contacts(&track, source_up, source_leg, fps) {
                hold_foot(&rig, &mut poses, *leg, &contact, up);
            }
        }
    }

    let lowest = lowest_foot(target, &correspondence, &poses, up);
    let floor_shift = -lowest * up;
    let motion = write_motion(
        target,
        &rig,
        &driven,
        &mut poses,
        floor_shift,
        source.motion.frame_time,
    );
    let report = Report::new(
        &source.skeleton,
        target,
        &correspondence,
        &driven,
        scale,
        rig.translation,
        axes,
    );
    Ok(Retargeted {
        bvh: Bvh {
            skeleton: target.clone(),
            motion,
        },
        report,
    })
}

/// Holds the target's foot of `leg` in place over the frames of `contact` (one of the
/// source's contacts): its ankle is pinned to the mean of its own horizontal positions over
/// the contact (the height stays its own), as the choreography crate's foot lock does, by
/// turning hip and knee. The pull fades in and out at the contact's ends.
///
/// Not `choreography::lock_feet` itself: that finds legs by name (a foot whose parent is the
/// knee and grandparent the hip, so a twist bone between breaks it), takes Y as up and has
/// centimetre thresholds; a foreign skeleton may be Z up in metres with twist bones. Its
/// two-bone IK is reused.
fn hold_foot(
    rig: &Rig,
    poses: &mut [transfer::Pose],
    leg: Leg,
    contact: &std::ops::Range<usize>,
    up: DVec3,
) {
    let flat = |p: DVec3| p - up * p.dot(up);
    let pin = contact.clone().fold(DVec3::ZERO, |sum, f| {
        sum + flat(poses[f].position[leg.foot])
    }) / contact.len() as f64;
    for f in contact.clone() {
        let pose = &poses[f];
        let ankle = pose.position[leg.foot];
        let goal = ankle + (pin - flat(ankle)) * contacts::hold(contact, f);
        let mut desired = pose.world.clone();
        rig.reach(&mut desired, pose, leg, goal);
        let hips_at = pose.position[rig.hips];
        poses[f] = rig.pose(&desired, hips_at);
    }
}

/// Refuses motion whose values do not fit its skeleton or are not finite.
fn check_motion(source: &Bvh) -> Result<(), RetargetError> {
    let motion = &source.motion;
    let problem = |problem: String| RetargetError::Motion { problem };
    let channels = source.skeleton.channel_count();
    if motion.channels != channels || !motion.values.len().is_multiple_of(channels.max(1)) {
        return Err(problem(format!(
            "has {} values of {} per frame, but its skeleton has {channels} channels",
            motion.values.len(),
            motion.channels
        )));
    }
    if motion.frame_count() == 0 {
        return Err(problem("has no frames".into()));
    }
    if !(motion.frame_time.is_finite() && motion.frame_time > 0.0) {
        return Err(problem(format!("has frame time {}", motion.frame_time)));
    }
    if let Some(at) = motion.values.iter().position(|v| !v.is_finite()) {
        return Err(problem(format!(
            "has a non-finite value in frame {}",
            at / channels.max(1)
        )));
    }
    Ok(())
}

/// The rest position of every joint (all channels zero).
fn rest_positions(skeleton: &Skeleton) -> Vec<DVec3> {
    let mut positions: Vec<DVec3> = Vec::with_capacity(skeleton.joints.len());
    for joint in &skeleton.joints {
        let base = joint.parent.map_or(DVec3::ZERO, |p| positions[p]);
        positions.push(base + joint.offset);
    }
    positions
}

/// The world axes of both sides: the rotation from the source's to the target's, and each
/// side's up direction.
struct Axes {
    rotation: DQuat,
    up: DVec3,
    source_up: DVec3,
}

/// The target's axes from its rest pose (all it has); the source's up from its motion,
/// because some skeletons' rest poses lie on their side (Bandai-Namco's bones run along their
/// local X), and its left from its rest pose (only the facing of the whole dance depends on
/// it).
fn world_axes(
    source: &Skeleton,
    world: &bvh::WorldPositions,
    target_rest: &[DVec3],
    correspondence: &Correspondence,
) -> Result<Axes, RetargetError> {
    let [hips, top, left, right] = axis_joints(&correspondence.target_parts);
    let target_axes = body_axes(
        target_rest[top] - target_rest[hips],
        target_rest[left] - target_rest[right],
        Role::Target,
    )?;
    let source_rest = rest_positions(source);
    let [hips, top, left, right] = axis_joints(&correspondence.source_parts);
    let source_up = (0..world.frame_count).fold(DVec3::ZERO, |sum, f| {
        sum + (world.position(f, top) - world.position(f, hips)).normalize_or_zero()
    });
    let source_axes = body_axes(
        source_up,
        source_rest[left] - source_rest[right],
        Role::Source,
    )?;
    Ok(Axes {
        rotation: DQuat::from_mat3(&(target_axes * source_axes.transpose())).normalize(),
        up: target_axes.col(1),
        source_up: source_axes.col(1),
    })
}

/// The source's leg length (over its motion) and the target's (in its rest pose); refuses
/// legs of length zero.
fn leg_lengths(
    world: &bvh::WorldPositions,
    target_rest: &[DVec3],
    correspondence: &Correspondence,
) -> Result<(f64, f64), RetargetError> {
    let legs = |parts: &dyn Fn(Part) -> Option<usize>| {
        [Side::Left, Side::Right]
            .map(|side| legs_of(side, &|part| parts(part).expect("legs are required parts")))
    };
    let source_leg = mean_leg_length(
        |f, j| world.position(f, j),
        world.frame_count,
        &legs(&|part| correspondence.source(part)),
    );
    let target_leg = mean_leg_length(
        |_, j| target_rest[j],
        1,
        &legs(&|part| correspondence.target(part)),
    );
    for (leg, role) in [(source_leg, Role::Source), (target_leg, Role::Target)] {
        if !(leg > 0.0 && leg.is_finite()) {
            return Err(RetargetError::Skeleton {
                role,
                problem: "has legs of length zero".into(),
            });
        }
    }
    Ok((source_leg, target_leg))
}

/// The joints that tell a body's axes: the hips, the highest of head, neck, chest and spine,
/// and the left and right upper legs.
fn axis_joints(parts: &[Option<Part>]) -> [usize; 4] {
    let at = |part: Part| parts.iter().position(|p| *p == Some(part));
    let top = [Part::Head, Part::Neck, Part::Chest, Part::Spine]
        .into_iter()
        .find_map(at);
    [
        at(Part::Hips),
        top,
        at(Part::Sided(Side::Left, UpperLeg)),
        at(Part::Sided(Side::Right, UpperLeg)),
    ]
    .map(|joint| joint.expect("hips, spine and legs are required parts"))
}

/// A body's world axes, snapped to the nearest world axes (skeletons and capture volumes are
/// set up along them): columns left (right hip to left hip), up (hips to head) and forward
/// (left × up).
fn body_axes(up: DVec3, left: DVec3, role: Role) -> Result<DMat3, RetargetError> {
    let unclear = |what: &str| RetargetError::Skeleton {
        role,
        problem: format!("has no clear {what} direction"),
    };
    let up = snap(up, None).ok_or_else(|| unclear("up (hips to head)"))?;
    let left = snap(left, Some(up)).ok_or_else(|| unclear("left (right hip to left hip)"))?;
    Ok(DMat3::from_cols(left, up, left.cross(up)))
}

/// The world axis (±X, ±Y, ±Z) nearest `v`, other than `not` (and its opposite).
fn snap(v: DVec3, not: Option<DVec3>) -> Option<DVec3> {
    [Axis::X, Axis::Y, Axis::Z]
        .into_iter()
        .map(Axis::unit)
        .filter(|axis| not.is_none_or(|not| axis.dot(not).abs() < 0.5))
        .map(|axis| axis * v.dot(axis).signum())
        .max_by(|a, b| a.dot(v).total_cmp(&b.dot(v)))
        .filter(|axis| axis.dot(v) > 1e-9)
}

/// The upper leg, lower leg and foot of one side, through `joint` (part -> joint index).
fn legs_of(side: Side, joint: &impl Fn(Part) -> usize) -> [usize; 3] {
    [UpperLeg, LowerLeg, Foot].map(|limb| joint(Part::Sided(side, limb)))
}

/// Hip-to-ankle length (upper plus lower leg) averaged over the legs and `frames` frames of
/// `position(frame, joint)`. Measured on the moving source rather than its offsets, because
/// some files (Bandai-Namco's) repeat the offsets in their position channels.
fn mean_leg_length(
    position: impl Fn(usize, usize) -> DVec3,
    frames: usize,
    legs: &[[usize; 3]],
) -> f64 {
    let mut total = 0.0;
    for f in 0..frames {
        for [upper, lower, foot] in legs {
            total += position(f, *upper).distance(position(f, *lower))
                + position(f, *lower).distance(position(f, *foot));
        }
    }
    total / (frames * legs.len()).max(1) as f64
}

/// What the transfer needs of the target.
fn rig<'a>(
    target: &'a Skeleton,
    correspondence: &Correspondence,
    driven: &[bool],
    source: &Skeleton,
    rest: &[DVec3],
) -> Rig<'a> {
    let aim = mapping::aims(source, target, correspondence, driven)
        .into_iter()
        .enumerate()
        .map(|(t, aim)| aim.map(|a| (a, rest[a] - rest[t])))
        .collect();
    let hips = correspondence
        .target(Part::Hips)
        .expect("the hips are a required part");
    let mut translation = Some(hips);
    while let Some(j) = translation
        && !target.joints[j]
            .channels
            .iter()
            .any(|c| matches!(c, Channel::Position(_)))
    {
        translation = target.joints[j].parent;
    }
    let moves = (0..target.joints.len())
        .map(|j| translation.is_some_and(|m| j == m || mapping::is_below(target, j, m)))
        .collect();
    Rig {
        skeleton: target,
        driven: driven.to_vec(),
        aim,
        hips,
        translation,
        moves,
    }
}

/// The lowest height along `up` that any point of the feet (the foot and toe joints, what
/// hangs below them, their end sites) reaches in `poses`.
fn lowest_foot(
    target: &Skeleton,
    correspondence: &Correspondence,
    poses: &[transfer::Pose],
    up: DVec3,
) -> f64 {
    let feet: Vec<usize> = [Side::Left, Side::Right]
        .into_iter()
        .flat_map(|side| [Foot, Toe].map(|limb| correspondence.target(Part::Sided(side, limb))))
        .flatten()
        .collect();
    let in_feet: Vec<usize> = (0..target.joints.len())
        .filter(|&j| {
            feet.iter()
                .any(|&f| j == f || mapping::is_below(target, j, f))
        })
        .collect();
    let mut lowest = f64::INFINITY;
    for pose in poses {
        for &j in &in_feet {
            lowest = lowest.min(pose.position[j].dot(up));
            if let Some(end) = target.joints[j].end_site {
                lowest = lowest.min((pose.position[j] + pose.world[j] * end).dot(up));
            }
        }
    }
    if lowest.is_finite() { lowest } else { 0.0 }
}

/// The target's frames: each driven joint's local rotation in its own channel order (angles
/// continuous from frame to frame), the translation joint's position channels with the floor
/// shift, every other channel at zero (the rest pose).
fn write_motion(
    target: &Skeleton,
    rig: &Rig,
    driven: &[bool],
    poses: &mut [transfer::Pose],
    floor_shift: DVec3,
    frame_time: f64,
) -> Motion {
    let channels = target.channel_count();
    let starts = target.channel_starts();
    let orders: Vec<_> = target
        .joints
        .iter()
        .map(|joint| joint.rotation_order())
        .collect();
    let mut previous = vec![[0.0; 3]; target.joints.len()];
    let mut values = vec![0.0; poses.len() * channels];
    for (pose, frame) in poses
        .iter_mut()
        .zip(values.chunks_exact_mut(channels.max(1)))
    {
        if let Some(mover) = rig.translation {
            let parent_world = target.joints[mover]
                .parent
                .map_or(DQuat::IDENTITY, |p| pose.world[p]);
            pose.translation += parent_world.inverse() * floor_shift;
        }
        for (j, joint) in target.joints.iter().enumerate() {
            let angles = match orders[j] {
                Some(order) if driven[j] => {
                    previous[j] = quat_to_euler_degrees_near(order, pose.local[j], previous[j]);
                    previous[j]
                }
                _ => [0.0; 3],
            };
            let mut rotation = angles.into_iter();
            for (slot, channel) in frame[starts[j]..].iter_mut().zip(&joint.channels) {
                *slot = match channel {
                    Channel::Position(axis) if rig.translation == Some(j) => {
                        pose.translation[axis.index()]
                    }
                    Channel::Position(_) => 0.0,
                    Channel::Rotation(_) => rotation.next().unwrap_or(0.0),
                };
            }
        }
    }
    Motion {
        frame_time,
        channels,
        values,
    }
}
