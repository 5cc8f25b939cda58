//! Edits of the skeleton and its motion: centring, keeping or dropping joints, renaming.

use crate::error::shown;
use crate::{Bvh, Channel, Motion, Skeleton};
use std::collections::{HashMap, HashSet};

/// Why a motion edit or a conversion from quaternions was refused.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum EditError {
    /// Joint names that the skeleton does not have.
    #[error("unknown joint{}: {}", plural(names.len()), quoted(names))]
    UnknownJoints {
        /// The names not found, in the order given.
        names: Vec<String>,
    },
    /// The edit would leave a skeleton without joints.
    #[error("no joints would be left")]
    NoJointsLeft,
    /// Renaming would give two joints the same name.
    #[error("two joints would be named {name:?}")]
    DuplicateJointName {
        /// The name that would repeat.
        name: String,
    },
    /// A new joint name that a BVH file cannot hold: empty or containing white space.
    #[error("invalid joint name {name:?}: expected a non-empty name without white space")]
    InvalidJointName {
        /// The name refused.
        name: String,
    },
    /// A frame rate that is not positive and finite.
    #[error("invalid frame rate {fps}: expected a positive number of frames per second")]
    InvalidFrameRate {
        /// The frame rate given.
        fps: f64,
    },
    /// A positive frame rate outside [`crate::limits::MIN_FPS`] ..= [`crate::limits::MAX_FPS`]:
    /// its frame time could not be written or read back.
    #[error(
        "frame rate {} is out of range: expected {} to {} frames per second",
        shown(*fps), shown(*min), shown(*max)
    )]
    FrameRateOutOfRange {
        /// The frame rate given.
        fps: f64,
        /// The lowest frame rate allowed.
        min: f64,
        /// The highest frame rate allowed.
        max: f64,
    },
    /// Resampling would make more frames than [`crate::limits::MAX_RESAMPLED_FRAMES`] or more
    /// values than [`crate::limits::MAX_RESAMPLED_VALUES`].
    #[error(
        "resampling {} s of motion to {} fps would make {frames} frames of {channels} channels, \
         more than the limit of {max_frames} frames or {max_values} values",
        shown(*duration), shown(*fps)
    )]
    ResampleTooLarge {
        /// The duration of the motion in seconds.
        duration: f64,
        /// The frame rate asked for.
        fps: f64,
        /// The number of frames it would make.
        frames: u64,
        /// Channels per frame.
        channels: usize,
        /// The most frames allowed.
        max_frames: usize,
        /// The most values (frames x channels) allowed.
        max_values: usize,
    },
    /// The skeleton has no joint with rotation channels, so quaternions cannot describe it.
    #[error("the skeleton has no joint with rotation channels")]
    NoRotatingJoints,
    /// Quaternion values whose count is not a whole number of frames.
    #[error(
        "{len} quaternion values do not make whole frames: expected a multiple of 4 x {joints} \
         rotating joints"
    )]
    QuaternionShape {
        /// Number of values given.
        len: usize,
        /// Number of rotating joints of the skeleton.
        joints: usize,
    },
    /// A quaternion that is zero, NaN or infinite and so names no rotation.
    #[error("frame {frame}, joint {joint:?}: quaternion {values:?} is zero or not finite")]
    InvalidQuaternion {
        /// Frame index (from 0).
        frame: usize,
        /// Name of the joint.
        joint: String,
        /// The values `(x, y, z, w)` given.
        values: [f32; 4],
    },
}

fn plural(count: usize) -> &'static str {
    if count == 1 { "" } else { "s" }
}

fn quoted(names: &[String]) -> String {
    names
        .iter()
        .map(|name| format!("{name:?}"))
        .collect::<Vec<_>>()
        .join(", ")
}

impl Bvh {
    /// The motion without translation: every position channel set to 0, so that each joint
    /// (the root included) sits at its rest `OFFSET` from its parent and only the rotations move.
    ///
    /// With three.js's semantics (offset plus channel, see [`Bvh::world_positions`]) the root then
    /// stays at its rest offset. Files that animate a joint below the root (the Bandai Namco set
    /// moves `Hips` under a fixed `joint_Root`) are centred too, and their position channels,
    /// which repeat the offsets there, no longer stretch the bones.
    pub fn center(&self) -> Bvh {
        let mut centred = self.clone();
        let position_slots: Vec<usize> = self
            .skeleton
            .joints
            .iter()
            .flat_map(|joint| joint.channels.iter())
            .enumerate()
            .filter(|(_, channel)| matches!(channel, Channel::Position(_)))
            .map(|(slot, _)| slot)
            .collect();
        for frame in 0..centred.motion.frame_count() {
            let values = centred.motion.frame_mut(frame);
            for &slot in &position_slots {
                values[slot] = 0.0;
            }
        }
        centred
    }

    /// Keeps the named joints and their ancestors; every other joint goes with its channels.
    ///
    /// A kept joint that loses all its children gets an `End Site` at its first child's offset
    /// (unless it had one), so the bone keeps its length when drawn.
    pub fn keep_joints(&self, names: &[&str]) -> Result<Bvh, EditError> {
        let named = self.find_all(names)?;
        let mut keep = vec![false; self.skeleton.joints.len()];
        for joint in named {
            let mut current = Some(joint);
            while let Some(index) = current.filter(|&index| !keep[index]) {
                keep[index] = true;
                current = self.skeleton.joints[index].parent;
            }
        }
        self.retain(&keep)
    }

    /// Drops the named joints together with their subtrees (nothing is re-parented).
    ///
    /// A joint that loses all its children gets an `End Site` at its first child's offset
    /// (unless it had one).
    pub fn drop_joints(&self, names: &[&str]) -> Result<Bvh, EditError> {
        let named: HashSet<usize> = self.find_all(names)?.into_iter().collect();
        let mut keep = vec![true; self.skeleton.joints.len()];
        // Parents come before their children, so one pass sees every ancestor decided.
        for (index, joint) in self.skeleton.joints.iter().enumerate() {
            let parent_kept = joint.parent.is_none_or(|parent| keep[parent]);
            keep[index] = parent_kept && !named.contains(&index);
        }
        self.retain(&keep)
    }

    /// Renames joints: `map` goes from old to new names; joints not in it keep theirs.
    ///
    /// Errors name old names the skeleton lacks, new names that are empty or hold white space,
    /// and a result in which two joints share a name.
    pub fn rename_joints(&self, map: &HashMap<String, String>) -> Result<Bvh, EditError> {
        let mut unknown: Vec<String> = map
            .keys()
            .filter(|name| self.skeleton.find(name).is_none())
            .cloned()
            .collect();
        if !unknown.is_empty() {
            unknown.sort();
            return Err(EditError::UnknownJoints { names: unknown });
        }
        let mut renamed = self.clone();
        for joint in &mut renamed.skeleton.joints {
            if let Some(new_name) = map.get(&joint.name) {
                if new_name.is_empty() || new_name.chars().any(char::is_whitespace) {
                    return Err(EditError::InvalidJointName {
                        name: new_name.clone(),
                    });
                }
                joint.name.clone_from(new_name);
            }
        }
        let mut seen = HashSet::new();
        for joint in &renamed.skeleton.joints {
            if !seen.insert(joint.name.as_str()) {
                return Err(EditError::DuplicateJointName {
                    name: joint.name.clone(),
                });
            }
        }
        Ok(renamed)
    }

    /// Indices of the joints called `names`, or an error listing every name not found.
    fn find_all(&self, names: &[&str]) -> Result<Vec<usize>, EditError> {
        let found: Vec<Option<usize>> = names.iter().map(|name| self.skeleton.find(name)).collect();
        let unknown: Vec<String> = names
            .iter()
            .zip(&found)
            .filter(|(_, index)| index.is_none())
            .map(|(name, _)| (*name).to_string())
            .collect();
        if unknown.is_empty() {
            Ok(found.into_iter().flatten().collect())
        } else {
            Err(EditError::UnknownJoints { names: unknown })
        }
    }

    /// The joints with `keep[j]` and their channels; `keep` must hold every kept joint's parent.
    fn retain(&self, keep: &[bool]) -> Result<Bvh, EditError> {
        if !keep.contains(&true) {
            return Err(EditError::NoJointsLeft);
        }
        let old_joints = &self.skeleton.joints;
        let mut new_index = vec![None; old_joints.len()];
        let mut joints = Vec::new();
        for (index, joint) in old_joints.iter().enumerate().filter(|(i, _)| keep[*i]) {
            new_index[index] = Some(joints.len());
            let mut kept = joint.clone();
            kept.parent = joint.parent.and_then(|parent| new_index[parent]);
            joints.push(kept);
        }
        // A kept joint whose children all went gets an End Site where its first child was.
        for (index, joint) in old_joints.iter().enumerate() {
            let Some(parent) = joint.parent else { continue };
            let Some(new_parent) = new_index[parent] else {
                continue;
            };
            if keep[index] || joints[new_parent].end_site.is_some() {
                continue;
            }
            if !self.skeleton.children(parent).any(|child| keep[child]) {
                joints[new_parent].end_site = Some(joint.offset);
            }
        }
        let columns: Vec<usize> = old_joints
            .iter()
            .zip(self.skeleton.channel_starts())
            .zip(keep)
            .filter(|(_, kept)| **kept)
            .flat_map(|((joint, start), _)| start..start + joint.channels.len())
            .collect();
        let motion = Motion {
            frame_time: self.motion.frame_time,
            channels: columns.len(),
            values: self
                .motion
                .frames()
                .take(self.motion.frame_count())
                .flat_map(|frame| columns.iter().map(|&column| frame[column]))
                .collect(),
        };
        Ok(Bvh {
            skeleton: Skeleton { joints },
            motion,
        })
    }
}
