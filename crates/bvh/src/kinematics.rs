//! Forward kinematics: the world position of every joint and end site, frame by frame.

use crate::{Bvh, Channel, Skeleton};
use rotations::{Axis, DQuat, DVec3, EulerOrder, euler_degrees_to_quat};

/// The rotation channels of one joint, with their slots in a frame.
#[derive(Debug, Clone, PartialEq)]
pub(crate) enum RotationSlots {
    /// The joint has no rotation channels.
    None,
    /// Three rotation channels of distinct axes: an Euler order and the slots of its angles.
    Euler {
        /// The order of the channels.
        order: EulerOrder,
        /// Slot of each angle within a frame, in channel order.
        slots: [usize; 3],
    },
    /// Any other list of rotation channels (one, two, or a repeated axis), composed in order.
    Other(Vec<(Axis, usize)>),
}

/// Where each of a joint's values lives within a frame; computed once per skeleton so that
/// per-frame loops do no searching.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct JointSlots {
    /// Slot of the X, Y and Z position channel (the last one wins if an axis repeats, as in
    /// three.js).
    pub position: [Option<usize>; 3],
    /// The rotation channels.
    pub rotation: RotationSlots,
}

impl JointSlots {
    /// The slots of every joint of `skeleton`, in joint order.
    pub fn of(skeleton: &Skeleton) -> Vec<JointSlots> {
        let starts = skeleton.channel_starts();
        skeleton
            .joints
            .iter()
            .zip(starts)
            .map(|(joint, start)| {
                let mut position = [None; 3];
                let mut rotation = Vec::new();
                for (n, channel) in joint.channels.iter().enumerate() {
                    match *channel {
                        Channel::Position(axis) => position[axis.index()] = Some(start + n),
                        Channel::Rotation(axis) => rotation.push((axis, start + n)),
                    }
                }
                JointSlots {
                    position,
                    rotation: RotationSlots::from_channels(rotation),
                }
            })
            .collect()
    }

    /// The position channel values of this joint (0 where an axis has no channel).
    pub fn translation(&self, frame: &[f64]) -> DVec3 {
        let value = |slot: Option<usize>| slot.map_or(0.0, |slot| frame[slot]);
        DVec3::new(
            value(self.position[0]),
            value(self.position[1]),
            value(self.position[2]),
        )
    }

    /// The local rotation of this joint in `frame`.
    pub fn rotation(&self, frame: &[f64]) -> DQuat {
        match &self.rotation {
            RotationSlots::None => DQuat::IDENTITY,
            RotationSlots::Euler { order, slots } => {
                euler_degrees_to_quat(*order, slots.map(|slot| frame[slot]))
            }
            RotationSlots::Other(channels) => {
                channels.iter().fold(DQuat::IDENTITY, |q, &(axis, slot)| {
                    q * rotations::axis_rotation(axis, frame[slot].to_radians())
                })
            }
        }
    }
}

impl RotationSlots {
    fn from_channels(channels: Vec<(Axis, usize)>) -> RotationSlots {
        if channels.is_empty() {
            return RotationSlots::None;
        }
        if let [(a, sa), (b, sb), (c, sc)] = channels[..]
            && let Some(order) = EulerOrder::from_axes([a, b, c])
        {
            return RotationSlots::Euler {
                order,
                slots: [sa, sb, sc],
            };
        }
        RotationSlots::Other(channels)
    }
}

/// World positions of all joints and end sites (the "points") for every frame.
///
/// Points are the joints in file order (point `j` is joint `j` of the skeleton), followed by the
/// end sites in the order of the joints that carry them. `parents` links each point to the
/// point it hangs from, so `(parents[p], p)` pairs are the bones to draw.
#[derive(Debug, Clone, PartialEq)]
pub struct WorldPositions {
    /// Number of frames.
    pub frame_count: usize,
    /// Number of joints: points `0..joint_count` are the joints.
    pub joint_count: usize,
    /// For every point, the point it is attached to (`None` for a root).
    pub parents: Vec<Option<usize>>,
    /// For each end site point `joint_count + n`, the joint it ends: `end_site_joints[n]`.
    pub end_site_joints: Vec<usize>,
    /// `frame_count * point_count()` positions in file units, frame-major.
    pub positions: Vec<DVec3>,
    /// `frame_count * joint_count` world rotations of the joints, frame-major.
    pub rotations: Vec<DQuat>,
}

impl WorldPositions {
    /// Number of points: joints plus end sites.
    pub fn point_count(&self) -> usize {
        self.parents.len()
    }

    /// The positions of all points in frame `frame`.
    pub fn frame(&self, frame: usize) -> &[DVec3] {
        let points = self.point_count();
        &self.positions[frame * points..(frame + 1) * points]
    }

    /// World position of joint (or point) `point` in frame `frame`.
    pub fn position(&self, frame: usize, point: usize) -> DVec3 {
        self.positions[frame * self.point_count() + point]
    }

    /// World rotation of joint `joint` in frame `frame`.
    pub fn rotation(&self, frame: usize, joint: usize) -> DQuat {
        self.rotations[frame * self.joint_count + joint]
    }

    /// The point index of the end site of `joint`, if it has one.
    pub fn end_site_of(&self, joint: usize) -> Option<usize> {
        self.end_site_joints
            .iter()
            .position(|&owner| owner == joint)
            .map(|n| self.joint_count + n)
    }
}

impl Bvh {
    /// Forward kinematics of every frame, with the semantics of three.js's `BVHLoader` (and so
    /// of what a browser shows):
    ///
    /// - a joint's local translation is its `OFFSET` **plus** its position channels (axes
    ///   without a channel count as 0), so a joint without position channels sits at its offset;
    /// - its local rotation is the product of its rotation channels in channel order,
    ///   `Zrotation Xrotation Yrotation` meaning `Rz · Rx · Ry` on column vectors;
    /// - translation comes before rotation wherever the channels are listed: the world
    ///   transform of a joint is `parent_world · T(offset + position) · R`, and an end site sits
    ///   at `joint_world · offset`.
    ///
    /// Blender's importer reads position channels differently (they *replace* the offset), so
    /// the two agree only where a joint with position channels has a zero offset.
    ///
    /// # Panics
    /// When the motion has fewer values per frame than the skeleton has channels, which
    /// [`Bvh::parse`] and every edit in this crate rule out. The same holds for the other
    /// motion operations.
    ///
    /// ```
    /// use bvh::{Bvh, Channel, Joint, Motion, Skeleton};
    /// use bvh::rotations::{Axis, DVec3};
    ///
    /// // A root that moves along X and an arm of length 1 that turns 90 degrees about Z.
    /// let root = Joint {
    ///     name: "root".into(),
    ///     parent: None,
    ///     offset: DVec3::ZERO,
    ///     channels: vec![Channel::Position(Axis::X), Channel::Rotation(Axis::Z)],
    ///     end_site: Some(DVec3::new(1.0, 0.0, 0.0)),
    /// };
    /// let bvh = Bvh {
    ///     skeleton: Skeleton { joints: vec![root] },
    ///     motion: Motion { frame_time: 0.1, channels: 2, values: vec![5.0, 90.0] },
    /// };
    /// let world = bvh.world_positions();
    /// assert_eq!(world.point_count(), 2); // the joint and its end site
    /// assert!((world.position(0, 1) - DVec3::new(5.0, 1.0, 0.0)).length() < 1e-12);
    /// ```
    pub fn world_positions(&self) -> WorldPositions {
        let skeleton = &self.skeleton;
        let slots = JointSlots::of(skeleton);
        let joint_count = skeleton.joints.len();
        let end_site_joints: Vec<usize> = skeleton
            .joints
            .iter()
            .enumerate()
            .filter(|(_, joint)| joint.end_site.is_some())
            .map(|(index, _)| index)
            .collect();
        let parents: Vec<Option<usize>> = skeleton
            .joints
            .iter()
            .map(|joint| joint.parent)
            .chain(end_site_joints.iter().map(|&joint| Some(joint)))
            .collect();
        let point_count = parents.len();
        let frame_count = self.motion.frame_count();

        let mut positions = Vec::with_capacity(frame_count * point_count);
        let mut rotations = Vec::with_capacity(frame_count * joint_count);
        for frame in self.motion.frames().take(frame_count) {
            let frame_start = rotations.len();
            let point_start = positions.len();
            for (joint, slots) in skeleton.joints.iter().zip(&slots) {
                let local = joint.offset + slots.translation(frame);
                let rotation = slots.rotation(frame);
                let (position, world_rotation) = match joint.parent {
                    Some(parent) => {
                        let parent_rotation: DQuat = rotations[frame_start + parent];
                        let parent_position: DVec3 = positions[point_start + parent];
                        (
                            parent_position + parent_rotation * local,
                            parent_rotation * rotation,
                        )
                    }
                    None => (local, rotation),
                };
                positions.push(position);
                rotations.push(world_rotation);
            }
            for &joint in &end_site_joints {
                let end_offset = skeleton.joints[joint].end_site.unwrap_or(DVec3::ZERO);
                let position =
                    positions[point_start + joint] + rotations[frame_start + joint] * end_offset;
                positions.push(position);
            }
        }
        WorldPositions {
            frame_count,
            joint_count,
            parents,
            end_site_joints,
            positions,
            rotations,
        }
    }
}

/// Solves two-bone IK: the hip and knee world rotation changes that bring the ankle from
/// `ankle` to `target` (as near as the leg reaches), keeping the knee in the plane of hip,
/// knee and target. Returns the world-space deltas `(at the hip, at the knee)`.
pub fn two_bone(hip: DVec3, knee: DVec3, ankle: DVec3, target: DVec3) -> (DQuat, DQuat) {
    let (upper, lower) = ((knee - hip).length(), (ankle - knee).length());
    let to_target = target - hip;
    let reach = to_target
        .length()
        .clamp((upper - lower).abs() + 1e-6, upper + lower - 1e-6);
    let Some(direction) = to_target.try_normalize() else {
        return (DQuat::IDENTITY, DQuat::IDENTITY);
    };
    // The knee's new place: at `upper` from the hip, `lower` from the target, in the plane of
    // the target direction and the current knee.
    let along = (upper * upper - lower * lower + reach * reach) / (2.0 * reach);
    let out = (upper * upper - along * along).max(0.0).sqrt();
    let side = (knee - hip) - direction * (knee - hip).dot(direction);
    let side = side
        .try_normalize()
        .unwrap_or_else(|| direction.any_orthonormal_vector());
    let new_knee = hip + direction * along + side * out;
    let at_hip = DQuat::from_rotation_arc((knee - hip).normalize(), (new_knee - hip).normalize());
    let moved_ankle = hip + at_hip * (ankle - hip);
    let reached = hip + direction * reach;
    let at_knee = match (
        (moved_ankle - new_knee).try_normalize(),
        (reached - new_knee).try_normalize(),
    ) {
        (Some(from), Some(to)) => DQuat::from_rotation_arc(from, to),
        _ => DQuat::IDENTITY,
    };
    (at_hip, at_knee)
}

#[cfg(test)]
mod two_bone_tests {
    use super::*;

    #[test]
    fn two_bone_ik_reaches_targets_within_reach_and_keeps_bone_lengths() {
        let hip = DVec3::new(0.0, 90.0, 0.0);
        let knee = DVec3::new(0.0, 48.0, 5.0);
        let ankle = DVec3::new(0.0, 8.0, 0.0);
        for target in [
            DVec3::new(10.0, 12.0, 5.0),
            DVec3::new(-15.0, 12.0, -10.0),
            DVec3::new(3.0, 30.0, 20.0),
        ] {
            let (at_hip, at_knee) = two_bone(hip, knee, ankle, target);
            let new_knee = hip + at_hip * (knee - hip);
            let new_ankle = new_knee + at_knee * (at_hip * (ankle - knee));
            assert!(
                (new_ankle - target).length() < 1e-6,
                "{target} -> {new_ankle}"
            );
            assert!(((new_knee - hip).length() - (knee - hip).length()).abs() < 1e-9);
            assert!(((new_ankle - new_knee).length() - (ankle - knee).length()).abs() < 1e-9);
        }
        // Out of reach: the leg points straight at the target.
        let far = DVec3::new(0.0, -200.0, 0.0);
        let (at_hip, at_knee) = two_bone(hip, knee, ankle, far);
        let new_knee = hip + at_hip * (knee - hip);
        let new_ankle = new_knee + at_knee * (at_hip * (ankle - knee));
        let direction = (far - hip).normalize();
        assert!(((new_ankle - hip).normalize() - direction).length() < 1e-4);
    }
}
