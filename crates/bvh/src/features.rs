//! Joint rotations as quaternions, and back: the model's input and output, and exact changes of
//! rotation order.

use crate::kinematics::{JointSlots, RotationSlots};
use crate::{Bvh, Channel, EditError, Motion, Skeleton};
use rotations::{DQuat, EulerOrder, make_hemisphere_continuous, quat_to_euler, quat_to_euler_near};

/// The local rotation of every joint that has rotation channels, frame by frame: an array of
/// shape `(frame_count, joints.len(), 4)` holding unit quaternions `(x, y, z, w)`.
///
/// Each joint's sequence is hemisphere-continuous: `dot(q[t], q[t-1]) >= 0` (q and -q are the
/// same rotation, and a learned regressor should not see a sign jump that is not in the motion);
/// the first frame has `w >= 0`.
#[derive(Debug, Clone, PartialEq)]
pub struct Quaternions {
    /// Number of frames.
    pub frame_count: usize,
    /// Indices (into [`Skeleton::joints`]) of the joints with rotation channels, in file order.
    pub joints: Vec<usize>,
    /// `frame_count * joints.len() * 4` values, `values[(frame * J + joint) * 4 + component]`.
    pub values: Vec<f32>,
}

impl Quaternions {
    /// `[frame_count, joint_count, 4]`.
    pub fn shape(&self) -> [usize; 3] {
        [self.frame_count, self.joints.len(), 4]
    }

    /// The quaternion `[x, y, z, w]` of the `joint`-th rotating joint in `frame`.
    pub fn get(&self, frame: usize, joint: usize) -> [f32; 4] {
        let start = (frame * self.joints.len() + joint) * 4;
        [
            self.values[start],
            self.values[start + 1],
            self.values[start + 2],
            self.values[start + 3],
        ]
    }
}

impl Skeleton {
    /// Indices of the joints that have rotation channels, in file order: the joints of the
    /// quaternion features.
    pub fn rotating_joints(&self) -> Vec<usize> {
        (0..self.joints.len())
            .filter(|&joint| self.joints[joint].has_rotation())
            .collect()
    }
}

impl Bvh {
    /// The quaternion features of this motion; see [`Quaternions`].
    pub fn quaternions(&self) -> Quaternions {
        let joints = self.skeleton.rotating_joints();
        let slots = JointSlots::of(&self.skeleton);
        let frame_count = self.motion.frame_count();
        let joint_count = joints.len();
        let mut values = vec![0.0_f32; frame_count * joint_count * 4];
        for (column, &joint) in joints.iter().enumerate() {
            let mut track: Vec<DQuat> = self
                .motion
                .frames()
                .take(frame_count)
                .map(|frame| slots[joint].rotation(frame))
                .collect();
            if let Some(first) = track.first_mut()
                && first.w < 0.0
            {
                *first = -*first;
            }
            make_hemisphere_continuous(&mut track);
            for (frame, q) in track.iter().enumerate() {
                let start = (frame * joint_count + column) * 4;
                values[start..start + 4].copy_from_slice(&q.to_array().map(|v| v as f32));
            }
        }
        Quaternions {
            frame_count,
            joints,
            values,
        }
    }

    /// Builds motion for `skeleton` from quaternion features: the way a model's output becomes a
    /// BVH file.
    ///
    /// `values` holds `(frames, J, 4)` quaternions `(x, y, z, w)` flattened, `J` being the number
    /// of [rotating joints](Skeleton::rotating_joints) of `skeleton`; each 4-vector is normalised.
    /// Every rotating joint gets three rotation channels in `order`, with Euler angles kept
    /// continuous across frames (no 359 -> -1 jumps). Position channels stay where the skeleton
    /// has them, with value 0: every joint sits at its rest `OFFSET` (pose only, as
    /// [`Bvh::center`] leaves it).
    ///
    /// Errors: `fps` not positive and finite, a length that is not a multiple of `4 * J`, a
    /// skeleton without rotating joints, and a zero or non-finite 4-vector (named by frame and
    /// joint).
    pub fn from_quaternions(
        skeleton: &Skeleton,
        values: &[f32],
        fps: f64,
        order: EulerOrder,
    ) -> Result<Bvh, EditError> {
        if !(fps.is_finite() && fps > 0.0) {
            return Err(EditError::InvalidFrameRate { fps });
        }
        let joints = skeleton.rotating_joints();
        if joints.is_empty() {
            return Err(EditError::NoRotatingJoints);
        }
        let per_frame = joints.len() * 4;
        if !values.len().is_multiple_of(per_frame) {
            return Err(EditError::QuaternionShape {
                len: values.len(),
                joints: joints.len(),
            });
        }
        let frame_count = values.len() / per_frame;
        let target = with_rotation_channels(skeleton, order);
        let new_slots = JointSlots::of(&target);
        let mut motion = Motion {
            frame_time: 1.0 / fps,
            channels: target.channel_count(),
            values: vec![0.0; frame_count * target.channel_count()],
        };
        for (column, &joint) in joints.iter().enumerate() {
            let mut track = Vec::with_capacity(frame_count);
            for frame in 0..frame_count {
                let start = frame * per_frame + column * 4;
                let q = unit_quaternion(&values[start..start + 4]).ok_or_else(|| {
                    EditError::InvalidQuaternion {
                        frame,
                        joint: skeleton.joints[joint].name.clone(),
                        values: std::array::from_fn(|n| values[start + n]),
                    }
                })?;
                track.push(q);
            }
            write_euler_track(&mut motion, &new_slots[joint], track, None);
        }
        Ok(Bvh {
            skeleton: target,
            motion,
        })
    }

    /// The same motion with every rotating joint's channels in `order`, the pose unchanged.
    ///
    /// Each joint's rotation is converted exactly (through quaternions) and the new angles are
    /// kept continuous from frame to frame (no 359 -> -1 jumps). A joint already in `order`
    /// keeps the angles of its first frame; later ones may change by whole turns or to the
    /// equivalent solution where that is nearer to the frame before, which the pose does not
    /// see. Position channels keep their values; in the channel list they now come first.
    pub fn with_rotation_order(&self, order: EulerOrder) -> Bvh {
        let target = with_rotation_channels(&self.skeleton, order);
        let old_slots = JointSlots::of(&self.skeleton);
        let new_slots = JointSlots::of(&target);
        let frame_count = self.motion.frame_count();
        let mut motion = Motion {
            frame_time: self.motion.frame_time,
            channels: target.channel_count(),
            values: vec![0.0; frame_count * target.channel_count()],
        };
        let old_starts = self.skeleton.channel_starts();
        let new_starts = target.channel_starts();
        for (joint, (old, new)) in old_slots.iter().zip(&new_slots).enumerate() {
            // Position channels keep their relative order, so the k-th one maps to the k-th one.
            let copies: Vec<(usize, usize)> =
                position_slots(&self.skeleton, joint, old_starts[joint])
                    .into_iter()
                    .zip(position_slots(&target, joint, new_starts[joint]))
                    .collect();
            // A joint already in `order` starts from its own first angles (and so keeps them);
            // every later frame is unwrapped against the one before, which also removes the
            // 179 -> -179 wraps that some files (Bandai Namco's) contain.
            let seed = match old.rotation {
                RotationSlots::Euler {
                    order: old_order,
                    slots,
                } if old_order == order && frame_count > 0 => {
                    Some(slots.map(|slot| self.motion.frame(0)[slot].to_radians()))
                }
                _ => None,
            };
            let track = self
                .motion
                .frames()
                .take(frame_count)
                .map(|frame| old.rotation(frame));
            write_euler_track(&mut motion, new, track, seed);
            for frame in 0..frame_count {
                let source = self.motion.frame(frame);
                let destination = motion.frame_mut(frame);
                for &(from, to) in &copies {
                    destination[to] = source[from];
                }
            }
        }
        Bvh {
            skeleton: target,
            motion,
        }
    }
}

/// The slots (within a frame) of joint `joint`'s position channels, in channel order.
fn position_slots(skeleton: &Skeleton, joint: usize, start: usize) -> Vec<usize> {
    skeleton.joints[joint]
        .channels
        .iter()
        .enumerate()
        .filter(|(_, channel)| matches!(channel, Channel::Position(_)))
        .map(|(n, _)| start + n)
        .collect()
}

/// `skeleton` with the rotation channels of every rotating joint replaced by three channels in
/// `order`, after its position channels.
fn with_rotation_channels(skeleton: &Skeleton, order: EulerOrder) -> Skeleton {
    let mut target = skeleton.clone();
    for joint in &mut target.joints {
        if !joint.has_rotation() {
            continue;
        }
        joint
            .channels
            .retain(|channel| matches!(channel, Channel::Position(_)));
        joint
            .channels
            .extend(order.axes().into_iter().map(Channel::Rotation));
    }
    target
}

/// Writes `rotations` (one per frame) into the Euler channels of `slots` (nothing for a joint
/// without rotation channels) as continuous angles in degrees: the first frame gets the
/// solution nearest to `seed` (radians), or the principal angles without one, and every later
/// frame the solution closest to its predecessor.
fn write_euler_track(
    motion: &mut Motion,
    slots: &JointSlots,
    rotations: impl IntoIterator<Item = DQuat>,
    seed: Option<[f64; 3]>,
) {
    let RotationSlots::Euler { order, slots } = slots.rotation else {
        return;
    };
    let mut previous = seed;
    for (frame, q) in rotations.into_iter().enumerate() {
        let angles = match previous {
            None => quat_to_euler(order, q),
            Some(previous) => quat_to_euler_near(order, q, previous),
        };
        previous = Some(angles);
        let values = motion.frame_mut(frame);
        for n in 0..3 {
            values[slots[n]] = angles[n].to_degrees();
        }
    }
}

/// `(x, y, z, w)` normalised, or `None` for a zero, NaN or infinite 4-vector.
fn unit_quaternion(values: &[f32]) -> Option<DQuat> {
    let q = DQuat::from_xyzw(
        f64::from(values[0]),
        f64::from(values[1]),
        f64::from(values[2]),
        f64::from(values[3]),
    );
    let length = q.length();
    (length.is_finite() && length > 1e-12).then(|| q / length)
}
