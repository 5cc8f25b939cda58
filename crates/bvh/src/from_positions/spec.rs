//! The description of a point skeleton: which points give each joint's position, bone direction
//! and twist, and the rest pose they are measured against.

use super::FromPositionsError;
use crate::{Channel, Joint, Skeleton};
use rotations::{Axis, DVec3, EulerOrder};

/// An input point, or the mean of several (e.g. a neck halfway between the shoulders).
#[derive(Debug, Clone, PartialEq)]
pub enum PointRef {
    /// Input point number `n` of every frame.
    Point(usize),
    /// The mean of these input points.
    Mean(Vec<usize>),
}

impl PointRef {
    /// The position this reference denotes in one frame of points.
    pub fn locate(&self, frame: &[DVec3]) -> DVec3 {
        match self {
            PointRef::Point(n) => frame[*n],
            PointRef::Mean(points) => {
                points.iter().map(|&n| frame[n]).sum::<DVec3>() / points.len() as f64
            }
        }
    }

    fn indices(&self) -> &[usize] {
        match self {
            PointRef::Point(n) => std::slice::from_ref(n),
            PointRef::Mean(points) => points,
        }
    }
}

/// What fixes a joint's rotation about its own bone (its twist), which the bone direction alone
/// leaves open.
#[derive(Debug, Clone, PartialEq)]
pub enum TwistRef {
    /// The direction from `from` to `to`, taken perpendicular to the bone, must point where
    /// `rest` (also taken perpendicular to the bone's rest direction) points in the rest pose.
    /// Examples: the hip line for a pelvis, the far end of the next limb segment for a hinge.
    Towards {
        /// Start of the reference direction.
        from: PointRef,
        /// End of the reference direction.
        to: PointRef,
        /// The reference direction in the rest pose (need not be unit length).
        rest: DVec3,
    },
    /// A hinge: the parent's axis `rest` (given in rest-pose axes and turned with the parent),
    /// taken perpendicular to the bone, must point where `rest` points in the rest pose. For an
    /// elbow that bends in the rest pose's X-Z plane, `rest = Y`: the local rotation is then a
    /// pure bend about Y at any angle, folded or straight.
    ParentAxis {
        /// The hinge axis in the rest pose.
        rest: DVec3,
    },
    /// The twist is not observed: the joint turns by the smallest rotation, relative to its
    /// parent, that aims its bone.
    LeastRotation,
}

/// One joint of a [`PointSkeleton`].
#[derive(Debug, Clone, PartialEq)]
pub struct JointSpec {
    /// The BVH joint name.
    pub name: String,
    /// Index of the parent joint in [`PointSkeleton::joints`] (parents come first); `None` for
    /// the root.
    pub parent: Option<usize>,
    /// Where the joint is.
    pub at: PointRef,
    /// Direction from the parent joint to this one in the rest pose (ignored for the root,
    /// whose offset is zero). Its length comes from the data.
    pub rest_offset: DVec3,
    /// The point the joint's bone points at: a child joint's position or its end site.
    pub aim: PointRef,
    /// The direction of the bone in the rest pose.
    pub rest_aim: DVec3,
    /// What fixes the rotation about the bone.
    pub twist: TwistRef,
    /// Whether the joint ends in an `End Site` at `aim`.
    pub end_site: bool,
}

/// A skeleton defined on tracked points: a joint tree whose rotations are solved so that forward
/// kinematics points every bone where the points say.
///
/// The rest pose is given by the unit directions of [`JointSpec`] in world axes (all joint
/// rotations are the identity in the rest pose); bone lengths come from data
/// ([`PointSkeleton::measure`]).
#[derive(Debug, Clone, PartialEq)]
pub struct PointSkeleton {
    /// Number of points in each input frame.
    pub point_count: usize,
    /// The joints, parents before children.
    pub joints: Vec<JointSpec>,
    /// Below this angle in degrees between a bone and its twist reference the twist counts as
    /// unobserved, and the previous frame's twist is kept.
    pub min_twist_angle_deg: f64,
    /// A twist reference that would turn a joint about its bone by more than this many degrees
    /// from one frame to the next is taken for a marker glitch (swapped points, a straight limb
    /// seen bent backwards), and the previous frame's twist is kept.
    pub max_twist_step_deg: f64,
    /// After frames whose twist was kept (see the two fields above), the most the twist turns
    /// towards its reference per frame, in degrees, until it has caught up. A reference seen
    /// again (a limb bending after being straight, the end of a glitch) is often tens of
    /// degrees from the kept twist; turning there in one frame would be a jolt that near gimbal
    /// lock swings Euler angles by more than 90 degrees. Use
    /// [`PointSkeleton::max_twist_step_deg`] or more for no easing.
    pub max_twist_speed_deg: f64,
    /// A joint whose local rotation would change by more than this many degrees from one frame
    /// to the next is taken for a marker glitch (a marker jumping to another body part, a hand
    /// folding back through the opposite of its rest direction on a too short bone); it turns
    /// only this far towards the points. Use 180 for no limit.
    pub max_rotation_step_deg: f64,
    /// Gimbal-lock avoidance: a joint whose middle Euler angle comes within this many degrees
    /// of ±90 and whose children all lie along one rest axis is twisted about that axis just
    /// back to the margin, and the opposite twist is handed to its children, which moves no
    /// point and no other joint's world rotation (counted in
    /// [`crate::from_positions::SolveReport::gimbal_hand_offs`]). Once the lock is left the
    /// twist returns to the measured one, never across a lock, at
    /// [`PointSkeleton::max_twist_speed_deg`] times `sin(margin)` per frame: on the margin
    /// that moves the Euler angles by at most the twist easing speed. 0 turns it off.
    ///
    /// Why it helps: the outer two angles turn up to `1 / cos(middle)` times as fast as the
    /// joint, without bound at ±90. Within the margin `m` they turn at most `1 / sin(m)` times
    /// as fast: 3.9 for 15 degrees, so a channel step over 90 degrees takes a joint turning
    /// more than 23 degrees in one frame (580 degrees per second at 25 fps). A larger margin
    /// hands off more twist for a lower factor (2.0 at 30 degrees). A margin of
    /// `asin(max_twist_step_deg / 90)` (30 degrees for a 45-degree step) makes every channel
    /// step over 90 degrees need a turn that the twist checks would already call a glitch.
    pub gimbal_margin_deg: f64,
    /// Rotation channel order of every joint in the output.
    pub order: EulerOrder,
    /// How the root's translation is chosen.
    pub root_translation: RootTranslation,
}

/// How [`crate::from_positions::solve`] places the root.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum RootTranslation {
    /// At the root joint's point.
    RootPoint,
    /// Where the mean squared distance of all joints and end sites to their points is least:
    /// with fixed bone lengths and noisy points the error is spread over the body instead of
    /// growing towards the hands and feet.
    BestFit,
}

/// Sums of bone lengths over frames; [`BoneLengths::offset`] gives the means.
///
/// Measure each sequence with [`PointSkeleton::measure`] and [`BoneLengths::merge`] them to get
/// one skeleton for a whole data set.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct BoneLengths {
    offset_sums: Vec<f64>,
    end_site_sums: Vec<f64>,
    frames: usize,
}

impl BoneLengths {
    /// Adds the frames measured in `other`.
    pub fn merge(&mut self, other: &BoneLengths) {
        if self.frames == 0 {
            *self = other.clone();
            return;
        }
        for (sum, more) in self.offset_sums.iter_mut().zip(&other.offset_sums) {
            *sum += more;
        }
        for (sum, more) in self.end_site_sums.iter_mut().zip(&other.end_site_sums) {
            *sum += more;
        }
        self.frames += other.frames;
    }

    /// Number of frames measured.
    pub fn frames(&self) -> usize {
        self.frames
    }

    /// Mean distance from joint `joint`'s parent to the joint (0 for the root, or when nothing
    /// was measured).
    pub fn offset(&self, joint: usize) -> f64 {
        self.offset_sums.get(joint).copied().unwrap_or(0.0) / self.frames.max(1) as f64
    }

    /// Mean distance from joint `joint` to its end site (0 if it has none).
    pub fn end_site(&self, joint: usize) -> f64 {
        self.end_site_sums.get(joint).copied().unwrap_or(0.0) / self.frames.max(1) as f64
    }
}

impl PointSkeleton {
    /// Checks that the description is usable: a gimbal margin in `[0, 90)`, parents first,
    /// point numbers in range, rest directions non-zero and twist references not along their
    /// bones.
    pub fn validate(&self) -> Result<(), FromPositionsError> {
        let invalid = |joint: &JointSpec, why: String| FromPositionsError::InvalidSkeleton {
            joint: joint.name.clone(),
            why,
        };
        if !(0.0..90.0).contains(&self.gimbal_margin_deg) {
            return Err(FromPositionsError::Setting {
                setting: "gimbal_margin_deg",
                value: self.gimbal_margin_deg,
                expected: "at least 0 and below 90 degrees",
            });
        }
        if self.joints.first().is_none_or(|root| root.parent.is_some()) {
            return Err(FromPositionsError::NoRoot);
        }
        for (index, joint) in self.joints.iter().enumerate() {
            if index > 0 && joint.parent.is_none_or(|parent| parent >= index) {
                return Err(invalid(joint, "needs a parent listed before it".into()));
            }
            let mut references = vec![&joint.at, &joint.aim];
            if let TwistRef::Towards { from, to, .. } = &joint.twist {
                references.extend([from, to]);
            }
            for reference in references {
                if reference.indices().is_empty() {
                    return Err(invalid(joint, "refers to an empty set of points".into()));
                }
                if let Some(&n) = reference.indices().iter().find(|&&n| n >= self.point_count) {
                    return Err(invalid(
                        joint,
                        format!("refers to point {n}, but frames have {}", self.point_count),
                    ));
                }
            }
            if joint.rest_aim.length() < 1e-9 || (index > 0 && joint.rest_offset.length() < 1e-9) {
                return Err(invalid(joint, "has a zero rest direction".into()));
            }
            if let TwistRef::Towards { rest, .. } | TwistRef::ParentAxis { rest } = &joint.twist
                && rest
                    .normalize_or_zero()
                    .cross(joint.rest_aim.normalize())
                    .length()
                    < 1e-6
            {
                return Err(invalid(
                    joint,
                    "has a rest twist reference along its bone".into(),
                ));
            }
            // A child at its parent's aim must continue the parent's bone, or forward
            // kinematics could not reproduce the parent's bone direction.
            if let Some(parent) = joint.parent.map(|parent| &self.joints[parent])
                && parent.aim == joint.at
                && parent
                    .rest_aim
                    .normalize()
                    .dot(joint.rest_offset.normalize())
                    < 1.0 - 1e-9
            {
                return Err(invalid(
                    joint,
                    format!(
                        "sits at the aim of {} but its rest offset differs",
                        parent.name
                    ),
                ));
            }
        }
        Ok(())
    }

    /// Number of frames in `points` (frame-major, [`PointSkeleton::point_count`] per frame),
    /// after checking that it is whole and finite.
    pub(crate) fn frame_count(&self, points: &[DVec3]) -> Result<usize, FromPositionsError> {
        if self.point_count == 0 || !points.len().is_multiple_of(self.point_count) {
            return Err(FromPositionsError::PointCount {
                values: points.len(),
                per_frame: self.point_count,
            });
        }
        if let Some(index) = points.iter().position(|point| !point.is_finite()) {
            return Err(FromPositionsError::NotFinite {
                frame: index / self.point_count,
                point: index % self.point_count,
            });
        }
        Ok(points.len() / self.point_count)
    }

    /// Sums the bone lengths of every frame of `points` (frame-major world or centred
    /// positions, [`PointSkeleton::point_count`] per frame).
    pub fn measure(&self, points: &[DVec3]) -> Result<BoneLengths, FromPositionsError> {
        self.validate()?;
        let frames = self.frame_count(points)?;
        let mut lengths = BoneLengths {
            offset_sums: vec![0.0; self.joints.len()],
            end_site_sums: vec![0.0; self.joints.len()],
            frames,
        };
        for frame in points.chunks_exact(self.point_count) {
            for (index, joint) in self.joints.iter().enumerate() {
                let at = joint.at.locate(frame);
                if let Some(parent) = joint.parent {
                    lengths.offset_sums[index] += at.distance(self.joints[parent].at.locate(frame));
                }
                if joint.end_site {
                    lengths.end_site_sums[index] += at.distance(joint.aim.locate(frame));
                }
            }
        }
        Ok(lengths)
    }

    /// The BVH hierarchy of the rest pose: offsets along the rest directions with the measured
    /// mean lengths, 6 channels on the root and 3 rotation channels on every other joint.
    pub fn rest_skeleton(&self, lengths: &BoneLengths) -> Skeleton {
        let rotation_channels = self.order.axes().map(Channel::Rotation);
        let joints = self
            .joints
            .iter()
            .enumerate()
            .map(|(index, spec)| {
                let mut channels = Vec::with_capacity(6);
                let offset = match spec.parent {
                    None => {
                        channels.extend([Axis::X, Axis::Y, Axis::Z].map(Channel::Position));
                        DVec3::ZERO
                    }
                    Some(_) => spec.rest_offset.normalize() * lengths.offset(index),
                };
                channels.extend(rotation_channels);
                Joint {
                    name: spec.name.clone(),
                    parent: spec.parent,
                    offset,
                    channels,
                    end_site: spec
                        .end_site
                        .then(|| spec.rest_aim.normalize() * lengths.end_site(index)),
                }
            })
            .collect();
        Skeleton { joints }
    }
}
