//! The per-frame work: world bone rotations from the source, aimed so that every bone points
//! where its source bone points, the feet held where the source's feet are planted, and the
//! local rotations and root translation that give that pose on the target.
//!
//! A BVH skeleton's rest pose is the pose with every channel at zero, so every joint's rest
//! world rotation is the identity, in the source as in the target. The rest-pose-relative
//! world rotation transfer `R_target = C · R_source · R_source_rest⁻¹ · C⁻¹ · R_target_rest`
//! (with `C` the rotation from the source's world axes to the target's) is then
//! `C · R_source · C⁻¹`: the source bone's rotation away from its rest, in the target's axes.
//! It carries the twist; because the rest poses differ (T-pose against A-pose, bones along X
//! against along Y), the bone's direction then still differs from the source's by the
//! difference of the rest poses, and the smallest rotation that turns it onto the source
//! bone's direction (the swing) is applied on top.

use bvh::two_bone;
use rotations::{DQuat, DVec3};

use bvh::Skeleton;

/// What the transfer needs to know about the target, computed once.
pub(crate) struct Rig<'a> {
    /// The target skeleton.
    pub skeleton: &'a Skeleton,
    /// Per joint: whether its world rotation is driven from a source joint.
    pub driven: Vec<bool>,
    /// Per joint: the joint it aims at and the aim in its own frame (rest positions' difference).
    pub aim: Vec<Option<(usize, DVec3)>>,
    /// The hips joint.
    pub hips: usize,
    /// The joint whose position channels carry the travel (the hips or one above), if any.
    pub translation: Option<usize>,
    /// Per joint: whether it moves with the translation joint (it or a joint below it).
    pub moves: Vec<bool>,
}

/// One leg, for holding its foot: target joints and the source ankle.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Leg {
    pub upper: usize,
    pub lower: usize,
    pub foot: usize,
    pub source_foot: usize,
}

/// A target pose: per joint the local rotation, world rotation and world position, and the
/// translation channels' values of the translation joint (in its parent's frame).
pub(crate) struct Pose {
    pub local: Vec<DQuat>,
    pub world: Vec<DQuat>,
    pub position: Vec<DVec3>,
    pub translation: DVec3,
}

/// The source side of one frame, in the target's world axes.
pub(crate) struct SourceFrame<'a> {
    /// World rotation of every source joint.
    pub rotations: &'a [DQuat],
    /// World position of every source joint.
    pub positions: &'a [DVec3],
    /// The rotation from the source's world axes to the target's.
    pub axes: DQuat,
}

impl Rig<'_> {
    /// The desired world rotation of every driven target joint for one source frame.
    pub fn world_rotations(&self, source_of: &[Option<usize>], frame: &SourceFrame) -> Vec<DQuat> {
        let axes = frame.axes;
        (0..self.skeleton.joints.len())
            .map(|t| {
                let Some(s) = source_of[t].filter(|_| self.driven[t]) else {
                    return DQuat::IDENTITY;
                };
                let rotation = axes * frame.rotations[s] * axes.inverse();
                let Some((aim, rest_aim)) = self.aim[t] else {
                    return rotation;
                };
                let Some(aim_source) = source_of[aim] else {
                    return rotation;
                };
                let wanted = axes * (frame.positions[aim_source] - frame.positions[s]);
                match (
                    (rotation * rest_aim).try_normalize(),
                    wanted.try_normalize(),
                ) {
                    (Some(now), Some(wanted)) => {
                        (DQuat::from_rotation_arc(now, wanted) * rotation).normalize()
                    }
                    _ => rotation,
                }
            })
            .collect()
    }

    /// Forward kinematics of the target with the driven joints at their `desired` world
    /// rotations (the others at rest relative to their parent) and the hips at `hips_at`
    /// (as near as the translation joint's channels allow).
    pub fn pose(&self, desired: &[DQuat], hips_at: DVec3) -> Pose {
        let joints = &self.skeleton.joints;
        let count = joints.len();
        let mut local = vec![DQuat::IDENTITY; count];
        let mut world = vec![DQuat::IDENTITY; count];
        let mut position = vec![DVec3::ZERO; count];
        for (j, joint) in joints.iter().enumerate() {
            let (parent_world, parent_position) = joint
                .parent
                .map_or((DQuat::IDENTITY, DVec3::ZERO), |p| (world[p], position[p]));
            if self.driven[j] {
                world[j] = desired[j];
                local[j] = (parent_world.inverse() * desired[j]).normalize();
            } else {
                world[j] = parent_world;
            }
            position[j] = parent_position + parent_world * joint.offset;
        }
        let mut translation = DVec3::ZERO;
        if let Some(mover) = self.translation {
            let shift = hips_at - position[self.hips];
            let parent_world = joints[mover].parent.map_or(DQuat::IDENTITY, |p| world[p]);
            translation = parent_world.inverse() * shift;
            for (p, moves) in position.iter_mut().zip(&self.moves) {
                if *moves {
                    *p += shift;
                }
            }
        }
        Pose {
            local,
            world,
            position,
            translation,
        }
    }

    /// Turns the hip and knee of `leg` (in `desired`) so that its ankle reaches `goal` in
    /// `pose`, the foot keeping its world rotation.
    pub fn reach(&self, desired: &mut [DQuat], pose: &Pose, leg: Leg, goal: DVec3) {
        let (at_hip, at_knee) = two_bone(
            pose.position[leg.upper],
            pose.position[leg.lower],
            pose.position[leg.foot],
            goal,
        );
        desired[leg.upper] = (at_hip * pose.world[leg.upper]).normalize();
        desired[leg.lower] = (at_knee * at_hip * pose.world[leg.lower]).normalize();
        desired[leg.foot] = pose.world[leg.foot];
    }
}
