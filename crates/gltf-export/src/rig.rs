//! The skeleton and its motion as glTF wants them: a rest translation per node, the bind pose,
//! and keyframe tracks of local rotations and translations.
//!
//! A glTF node's transform is `T · R` of its translation and rotation, the same order as BVH
//! forward kinematics (`parent · T(offset + position) · R`, three.js's semantics, see
//! [`bvh::Bvh::world_positions`]), so a joint becomes a node one to one: translation
//! `offset + position channels`, rotation the product of its rotation channels.
//!
//! The rest (bind) pose has every rotation at identity and every joint at `offset + position
//! channels of frame 0`. A BVH's own rest pose is its offsets alone; frame 0's positions are
//! added because a joint with position channels never sits at its bare offset in the motion
//! (the Bandai-Namco files give every joint position channels equal to its offset, which
//! three.js adds to the offset), and a mesh bound to bones of another length than the
//! animated ones would be torn apart at the joints.

use crate::error::{GltfError, Result};
use bvh::{Bvh, Channel};
use glam::{DVec3, Vec3};

/// The nodes, bind pose and keyframes of one BVH, in glTF's units (file units times the
/// scale) and `f32`.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Rig {
    /// Joint names, in BVH file order (node `j` is joint `j`).
    pub names: Vec<String>,
    /// Parent joint of each joint.
    pub parents: Vec<Option<usize>>,
    /// Each joint's node translation at rest.
    pub rest_translations: Vec<Vec3>,
    /// Each joint's world position in the bind pose.
    pub bind_positions: Vec<Vec3>,
    /// The end sites: the joint carrying each and its offset, in joint order (the order of
    /// [`bvh::WorldPositions`]'s end-site points).
    pub end_sites: Vec<(usize, Vec3)>,
    /// Keyframe times in seconds: frame index times the frame time.
    pub times: Vec<f32>,
    /// Per joint with rotation channels: the joint and its local rotation `[x, y, z, w]` at
    /// every frame, hemisphere-continuous (so that a viewer's slerp between keys takes the
    /// short way).
    pub rotations: Vec<(usize, Vec<[f32; 4]>)>,
    /// Per joint with position channels: the joint and its local translation at every frame.
    pub translations: Vec<(usize, Vec<[f32; 3]>)>,
}

impl Rig {
    /// The rig of `bvh` at `scale` glTF units per file unit.
    ///
    /// Errors: no joints, no frames, a bad frame time or scale, a NaN or infinite offset or
    /// channel value (named by frame, joint and channel), a value beyond `f32`.
    pub fn of(bvh: &Bvh, scale: f64) -> Result<Rig> {
        check(bvh, scale)?;
        let skeleton = &bvh.skeleton;
        let motion = &bvh.motion;
        let frame_count = motion.frame_count();
        let starts = skeleton.channel_starts();
        let local_translation = |joint: usize, frame: usize| -> DVec3 {
            let values = motion.frame(frame);
            let mut position = skeleton.joints[joint].offset;
            let mut moved = DVec3::ZERO;
            for (n, channel) in skeleton.joints[joint].channels.iter().enumerate() {
                if let Channel::Position(axis) = channel {
                    // The last channel of an axis wins, as in the BVH crate's forward kinematics.
                    moved[axis.index()] = values[starts[joint] + n];
                }
            }
            position += moved;
            position * scale
        };

        let joint_count = skeleton.joints.len();
        let rest: Vec<DVec3> = (0..joint_count)
            .map(|joint| local_translation(joint, 0))
            .collect();
        let mut bind = Vec::with_capacity(joint_count);
        for (joint, translation) in rest.iter().enumerate() {
            let parent = skeleton.joints[joint]
                .parent
                .map_or(DVec3::ZERO, |p| bind[p]);
            bind.push(parent + *translation);
        }
        let rest_translations = to_f32_vectors(&rest, "a joint's rest translation")?;
        let bind_positions = to_f32_vectors(&bind, "a joint's bind position")?;

        let mut end_sites = Vec::new();
        for (joint, data) in skeleton.joints.iter().enumerate() {
            if let Some(offset) = data.end_site {
                end_sites.push((joint, fit_f32_vector(offset * scale, "an end site offset")?));
            }
        }

        let times = (0..frame_count)
            .map(|frame| frame as f64 * motion.frame_time)
            .map(|seconds| fit_f32(seconds, "a keyframe time"))
            .collect::<Result<Vec<f32>>>()?;

        let quaternions = bvh.quaternions();
        let rotations = quaternions
            .joints
            .iter()
            .enumerate()
            .map(|(column, &joint)| {
                let track = (0..frame_count)
                    .map(|frame| quaternions.get(frame, column))
                    .collect();
                (joint, track)
            })
            .collect();

        let mut translations = Vec::new();
        for (joint, data) in skeleton.joints.iter().enumerate() {
            if !data
                .channels
                .iter()
                .any(|channel| matches!(channel, Channel::Position(_)))
            {
                continue;
            }
            let track = (0..frame_count)
                .map(|frame| fit_f32_vector(local_translation(joint, frame), "a translation"))
                .map(|vector| vector.map(|v| v.to_array()))
                .collect::<Result<Vec<[f32; 3]>>>()?;
            translations.push((joint, track));
        }

        Ok(Rig {
            names: skeleton.joints.iter().map(|j| j.name.clone()).collect(),
            parents: skeleton.joints.iter().map(|j| j.parent).collect(),
            rest_translations,
            bind_positions,
            end_sites,
            times,
            rotations,
            translations,
        })
    }

    /// Number of joints.
    pub fn joint_count(&self) -> usize {
        self.names.len()
    }

    /// The bind-pose world position of every point of [`bvh::WorldPositions`]: the joints,
    /// then the end sites.
    pub fn bind_points(&self) -> Vec<Vec3> {
        let mut points = self.bind_positions.clone();
        points.extend(
            self.end_sites
                .iter()
                .map(|&(joint, offset)| self.bind_positions[joint] + offset),
        );
        points
    }
}

/// Refuses what glTF cannot hold or a viewer cannot play, before any work.
fn check(bvh: &Bvh, scale: f64) -> Result<()> {
    if !(scale.is_finite() && scale > 0.0) {
        return Err(GltfError::Scale(scale));
    }
    let skeleton = &bvh.skeleton;
    if skeleton.joints.is_empty() {
        return Err(GltfError::NoJoints);
    }
    let frame_time = bvh.motion.frame_time;
    if !(frame_time.is_finite() && frame_time > 0.0) {
        return Err(GltfError::FrameTime(frame_time));
    }
    if bvh.motion.channels != skeleton.channel_count() {
        return Err(GltfError::ChannelCount {
            expected: skeleton.channel_count(),
            found: bvh.motion.channels,
        });
    }
    if bvh.motion.frame_count() == 0 {
        return Err(GltfError::NoFrames);
    }
    for joint in &skeleton.joints {
        let offsets = [
            ("OFFSET", Some(joint.offset)),
            ("End Site OFFSET", joint.end_site),
        ];
        for (what, offset) in offsets {
            if let Some(offset) = offset
                && !offset.is_finite()
            {
                return Err(GltfError::NotFiniteOffset {
                    joint: joint.name.clone(),
                    what,
                    x: offset.x,
                    y: offset.y,
                    z: offset.z,
                });
            }
        }
    }
    // Which joint and channel each slot of a frame belongs to, for the error.
    let slots: Vec<(usize, Channel)> = skeleton
        .joints
        .iter()
        .enumerate()
        .flat_map(|(joint, data)| data.channels.iter().map(move |&channel| (joint, channel)))
        .collect();
    for (frame, values) in bvh.motion.frames().enumerate() {
        if let Some(slot) = values.iter().position(|value| !value.is_finite()) {
            let (joint, channel) = slots[slot];
            return Err(GltfError::NotFiniteValue {
                frame,
                joint: skeleton.joints[joint].name.clone(),
                channel: channel.name(),
                value: values[slot],
            });
        }
    }
    Ok(())
}

/// `value` as `f32`, refused where it would become infinite.
fn fit_f32(value: f64, what: &str) -> Result<f32> {
    let narrow = value as f32;
    if narrow.is_finite() {
        Ok(narrow)
    } else {
        Err(GltfError::TooLarge {
            what: what.to_string(),
            value,
        })
    }
}

fn fit_f32_vector(vector: DVec3, what: &str) -> Result<Vec3> {
    Ok(Vec3::new(
        fit_f32(vector.x, what)?,
        fit_f32(vector.y, what)?,
        fit_f32(vector.z, what)?,
    ))
}

fn to_f32_vectors(vectors: &[DVec3], what: &str) -> Result<Vec<Vec3>> {
    vectors.iter().map(|&v| fit_f32_vector(v, what)).collect()
}
