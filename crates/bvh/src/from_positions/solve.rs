//! The solver: per frame, a world rotation for each joint from its bone and twist reference,
//! then local rotations and continuous Euler angles.

use super::FromPositionsError;
use super::hand_off::TwistHandOff;
use super::spec::{BoneLengths, JointSpec, PointSkeleton, RootTranslation, TwistRef};
use crate::Skeleton;
use crate::{Bvh, Motion};
use rotations::{DMat3, DQuat, DVec3, geodesic_angle, quat_to_euler_degrees_near, slerp};

/// Bones shorter than this (in input units) have no direction.
const MIN_BONE_LENGTH: f64 = 1e-6;

/// How often the solver could not use a frame's points as they were.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct SolveReport {
    /// Number of frames solved.
    pub frames: usize,
    /// Per joint: frames whose twist reference was (nearly) along the bone, so the previous
    /// frame's twist was kept.
    pub twist_fallbacks: Vec<usize>,
    /// Per joint: frames whose twist reference jumped by more than
    /// [`PointSkeleton::max_twist_step_deg`], so the previous frame's twist was kept.
    pub twist_jumps: Vec<usize>,
    /// Per joint: frames whose bone had no length (coincident points), so the previous frame's
    /// local rotation was kept.
    pub bone_fallbacks: Vec<usize>,
    /// Per joint: frames after a kept twist whose twist turned towards its reference by only
    /// [`PointSkeleton::max_twist_speed_deg`] (not fallbacks: the reference was used).
    pub twist_eased: Vec<usize>,
    /// Per joint: frames whose local rotation would have changed by more than
    /// [`PointSkeleton::max_rotation_step_deg`], so it turned only that far towards the points.
    pub rotation_limits: Vec<usize>,
    /// Per joint: frames whose twist was handed off to its children to keep its middle Euler
    /// angle out of [`PointSkeleton::gimbal_margin_deg`] of ±90 degrees (not fallbacks: no
    /// point and no other joint's world rotation moved).
    pub gimbal_hand_offs: Vec<usize>,
    /// Per joint: frames whose middle Euler angle stayed within
    /// [`PointSkeleton::gimbal_margin_deg`] of ±90 degrees, because no twist that moves no
    /// point could change it: the twist axis cannot turn the middle angle (a leg along Y
    /// turned 90 degrees about X, where ZXY's last angle is its twist), or the joint has no
    /// such twist (children along different axes, or no children and a measured twist).
    pub gimbal_locked: Vec<usize>,
}

impl SolveReport {
    /// All fallbacks of all joints.
    pub fn total_fallbacks(&self) -> usize {
        [
            &self.twist_fallbacks,
            &self.twist_jumps,
            &self.bone_fallbacks,
        ]
        .iter()
        .map(|counts| counts.iter().sum::<usize>())
        .sum()
    }

    /// All twist hand-offs of all joints ([`SolveReport::gimbal_hand_offs`]).
    pub fn total_gimbal_hand_offs(&self) -> usize {
        self.gimbal_hand_offs.iter().sum()
    }
}

/// Solves joint rotations for every frame of `points` (frame-major world positions,
/// [`PointSkeleton::point_count`] per frame) and returns the BVH with the rest skeleton of
/// `lengths`, root translation from the root's point, and `frame_time` seconds per frame.
///
/// Each joint's world rotation turns its rest bone direction exactly onto the observed one; the
/// twist about the bone follows the joint's [`TwistRef`]. Frames where that is impossible
/// (coincident points, a twist reference along the bone) keep the previous frame's twist and
/// are counted in the [`SolveReport`]; nothing produces NaN. Euler angles continue from frame to
/// frame (no 359 -> -1 jumps), and joints that can twist without moving a point (an upper arm
/// whose forearm lies along it) hand twist on to their children when near gimbal lock (see
/// [`PointSkeleton::gimbal_margin_deg`]).
pub fn solve(
    spec: &PointSkeleton,
    lengths: &BoneLengths,
    points: &[DVec3],
    frame_time: f64,
) -> Result<(Bvh, SolveReport), FromPositionsError> {
    spec.validate()?;
    let frame_count = spec.frame_count(points)?;
    if !(frame_time.is_finite() && frame_time > 0.0) {
        return Err(FromPositionsError::FrameTime(frame_time));
    }
    let skeleton = spec.rest_skeleton(lengths);
    let channels = skeleton.channel_count();
    let joint_count = spec.joints.len();
    let min_twist_sine = spec.min_twist_angle_deg.to_radians().sin();
    let max_rotation_step = spec.max_rotation_step_deg.to_radians();

    let mut report = SolveReport {
        frames: frame_count,
        twist_fallbacks: vec![0; joint_count],
        twist_jumps: vec![0; joint_count],
        bone_fallbacks: vec![0; joint_count],
        twist_eased: vec![0; joint_count],
        rotation_limits: vec![0; joint_count],
        gimbal_hand_offs: vec![0; joint_count],
        gimbal_locked: vec![0; joint_count],
    };
    let mut hand_off = TwistHandOff::new(spec);
    let mut values = Vec::with_capacity(frame_count * channels);
    let mut previous_world: Option<Vec<DQuat>> = None;
    let mut previous_local = vec![DQuat::IDENTITY; joint_count];
    let mut previous_angles = vec![[0.0; 3]; joint_count];
    let mut twist_states = vec![TwistState::OnReference; joint_count];
    for frame in points.chunks_exact(spec.point_count) {
        let mut world = vec![DQuat::IDENTITY; joint_count];
        for (index, joint) in spec.joints.iter().enumerate() {
            let parent_world = joint.parent.map_or(DQuat::IDENTITY, |parent| world[parent]);
            let context = JointContext {
                joint,
                frame,
                parent_world,
                previous_world: previous_world.as_ref().map(|world| world[index]),
                previous_local: previous_local[index],
                min_twist_sine,
                max_twist_step: spec.max_twist_step_deg.to_radians(),
                max_twist_speed: spec.max_twist_speed_deg.to_radians(),
                twist_state: twist_states[index],
            };
            let (rotation, fallback) = context.world_rotation();
            match fallback {
                Some(Fallback::Bone) => report.bone_fallbacks[index] += 1,
                Some(Fallback::Twist) => report.twist_fallbacks[index] += 1,
                Some(Fallback::TwistJump) => report.twist_jumps[index] += 1,
                Some(Fallback::Eased) => report.twist_eased[index] += 1,
                None => {}
            }
            twist_states[index] = match fallback {
                None => TwistState::OnReference,
                Some(Fallback::Twist) => TwistState::AfterUnobserved,
                Some(Fallback::TwistJump) => TwistState::AfterGlitch,
                Some(Fallback::Bone | Fallback::Eased) => twist_states[index],
            };
            let mut local = (parent_world.inverse() * rotation).normalize();
            let step = geodesic_angle(previous_local[index], local);
            if previous_world.is_some() && step > max_rotation_step {
                local = slerp(previous_local[index], local, max_rotation_step / step);
                report.rotation_limits[index] += 1;
            }
            world[index] = (parent_world * local).normalize();
            previous_local[index] = local;
        }
        let root_position = match spec.root_translation {
            RootTranslation::RootPoint => spec.joints[0].at.locate(frame),
            RootTranslation::BestFit => best_fit_root(spec, &skeleton, &world, frame),
        };
        values.extend(root_position.to_array());
        // Only the written rotations change: the solve goes on from the measured twists.
        let written = hand_off.apply(&previous_local, &mut report);
        for (index, local) in written.into_iter().enumerate() {
            let angles = quat_to_euler_degrees_near(spec.order, local, previous_angles[index]);
            previous_angles[index] = angles;
            values.extend(angles);
        }
        previous_world = Some(world);
    }
    let motion = Motion {
        frame_time,
        channels,
        values,
    };
    Ok((Bvh { skeleton, motion }, report))
}

/// Why a joint's rotation in one frame did not come from its points alone.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Fallback {
    /// The bone had no length.
    Bone,
    /// The twist reference was along the bone.
    Twist,
    /// The twist reference jumped.
    TwistJump,
    /// The twist turned only part of the way towards its reference.
    Eased,
}

/// Where a joint's twist stands relative to its reference after the previous frame.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum TwistState {
    /// It followed the reference.
    OnReference,
    /// It was kept because the reference jumped, and has not caught up since: a reference that
    /// jumps again is still a glitch.
    AfterGlitch,
    /// It was kept because the reference was not observed, and has not caught up since: the
    /// kept twist is only a guess, so the reference is followed however far it is (eased).
    AfterUnobserved,
}

/// What solving one joint in one frame needs to know.
struct JointContext<'a> {
    joint: &'a JointSpec,
    frame: &'a [DVec3],
    parent_world: DQuat,
    previous_world: Option<DQuat>,
    previous_local: DQuat,
    min_twist_sine: f64,
    max_twist_step: f64,
    /// The most the twist may turn towards its reference while it catches up after being kept.
    max_twist_speed: f64,
    twist_state: TwistState,
}

impl JointContext<'_> {
    /// The joint's world rotation in this frame, and the fallback used if any.
    fn world_rotation(&self) -> (DQuat, Option<Fallback>) {
        let joint = self.joint;
        let bone = joint.aim.locate(self.frame) - joint.at.locate(self.frame);
        if bone.length() < MIN_BONE_LENGTH {
            return (
                self.parent_world * self.previous_local,
                Some(Fallback::Bone),
            );
        }
        let bone = bone.normalize();
        let rest_aim = joint.rest_aim.normalize();
        let (reference, rest) = match &joint.twist {
            TwistRef::LeastRotation => return (self.least_rotation(rest_aim, bone), None),
            TwistRef::Towards { from, to, rest } => {
                (to.locate(self.frame) - from.locate(self.frame), *rest)
            }
            TwistRef::ParentAxis { rest } => (self.parent_world * *rest, *rest),
        };
        let across = reference - reference.dot(bone) * bone;
        if across.length() <= self.min_twist_sine * reference.length()
            || across.length() < MIN_BONE_LENGTH
        {
            return (
                self.keep_previous_twist(rest_aim, bone),
                Some(Fallback::Twist),
            );
        }
        let measured = frame_rotation(rest_aim, rest, bone, across);
        if self.previous_world.is_some() {
            let kept = self.keep_previous_twist(rest_aim, bone);
            let step = geodesic_angle(measured, kept);
            if step > self.max_twist_step && self.twist_state != TwistState::AfterUnobserved {
                return (kept, Some(Fallback::TwistJump));
            }
            // Both aim the bone, so they differ by a turn about it, and so does every
            // rotation between them.
            if step > self.max_twist_speed && self.twist_state != TwistState::OnReference {
                let eased = slerp(kept, measured, self.max_twist_speed / step);
                return (eased, Some(Fallback::Eased));
            }
        }
        (measured, None)
    }

    /// The smallest rotation, relative to the parent, that aims the bone.
    fn least_rotation(&self, rest_aim: DVec3, bone: DVec3) -> DQuat {
        let local_bone = self.parent_world.inverse() * bone;
        self.parent_world * DQuat::from_rotation_arc(rest_aim, local_bone)
    }

    /// Aims the bone with the smallest change from the previous frame's world rotation, so the
    /// twist carries over; in the first frame, the smallest rotation relative to the parent.
    fn keep_previous_twist(&self, rest_aim: DVec3, bone: DVec3) -> DQuat {
        match self.previous_world {
            Some(previous) => {
                let swing = DQuat::from_rotation_arc((previous * rest_aim).normalize(), bone);
                (swing * previous).normalize()
            }
            None => self.least_rotation(rest_aim, bone),
        }
    }
}

/// The rotation that takes the rest frame (bone `rest_aim`, twist reference `rest_reference`)
/// onto the observed frame (`bone`, `across`); both references are made perpendicular to their
/// bones first.
fn frame_rotation(rest_aim: DVec3, rest_reference: DVec3, bone: DVec3, across: DVec3) -> DQuat {
    let rest = orthonormal_frame(rest_aim, rest_reference);
    let observed = orthonormal_frame(bone, across);
    DQuat::from_mat3(&(observed * rest.transpose())).normalize()
}

/// Columns: `primary`, the part of `secondary` perpendicular to it, and their cross product.
fn orthonormal_frame(primary: DVec3, secondary: DVec3) -> DMat3 {
    let x = primary.normalize();
    let y = (secondary - secondary.dot(x) * x).normalize();
    DMat3::from_cols(x, y, x.cross(y))
}

/// The root position that minimises the squared distances of all joints and end sites to their
/// points, given the frame's world rotations: the mean of `point - position relative to the
/// root` (the root's own offset is zero).
fn best_fit_root(
    spec: &PointSkeleton,
    skeleton: &Skeleton,
    world: &[DQuat],
    frame: &[DVec3],
) -> DVec3 {
    let mut relative = vec![DVec3::ZERO; spec.joints.len()];
    let mut sum = DVec3::ZERO;
    let mut count = 0.0;
    for (index, (joint, spec_joint)) in skeleton.joints.iter().zip(&spec.joints).enumerate() {
        if let Some(parent) = joint.parent {
            relative[index] = relative[parent] + world[parent] * joint.offset;
        }
        sum += spec_joint.at.locate(frame) - relative[index];
        count += 1.0;
        if let Some(end) = joint.end_site {
            sum += spec_joint.aim.locate(frame) - (relative[index] + world[index] * end);
            count += 1.0;
        }
    }
    sum / count
}
