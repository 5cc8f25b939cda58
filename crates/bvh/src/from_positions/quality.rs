//! How well a solved BVH reproduces the points it was solved from, by forward kinematics.

use super::FromPositionsError;
use super::spec::PointSkeleton;
use crate::{Bvh, Channel};
use rotations::DVec3;

/// Errors of a BVH's forward kinematics against the source points.
#[derive(Debug, Clone, PartialEq)]
pub struct FitQuality {
    /// Mean angle in degrees between each bone (joint to child joint or end site) and the same
    /// bone in the points, over bones and frames.
    pub mean_angle_deg: f64,
    /// 95th percentile of those angles.
    pub p95_angle_deg: f64,
    /// Largest of those angles.
    pub max_angle_deg: f64,
    /// Mean distance (input units) between each joint or end site and its source point.
    pub mean_position_error: f64,
    /// Largest of those distances.
    pub max_position_error: f64,
    /// Number of non-finite channel values in the motion.
    pub non_finite_values: usize,
    /// Largest change of any rotation channel between consecutive frames, in degrees.
    pub max_euler_step_deg: f64,
    /// The joint whose channel made that change.
    pub max_euler_step_joint: usize,
}

/// Measures how well `bvh` (solved from `points` with `spec`, same joint order) reproduces
/// them: bone directions, positions, finiteness and Euler continuity.
pub fn fit_quality(
    spec: &PointSkeleton,
    bvh: &Bvh,
    points: &[DVec3],
) -> Result<FitQuality, FromPositionsError> {
    let frame_count = spec.frame_count(points)?;
    let (max_euler_step_deg, max_euler_step_joint) = max_rotation_step(bvh);
    if bvh.skeleton.joints.len() != spec.joints.len() || bvh.motion.frame_count() != frame_count {
        return Err(FromPositionsError::Mismatch {
            joints: bvh.skeleton.joints.len(),
            frames: bvh.motion.frame_count(),
            expected_joints: spec.joints.len(),
            expected_frames: frame_count,
        });
    }
    let world = bvh.world_positions();
    // Every point of the forward kinematics with the source point it stands for.
    let mut sources = Vec::with_capacity(world.point_count());
    sources.extend(spec.joints.iter().map(|joint| &joint.at));
    sources.extend(
        world
            .end_site_joints
            .iter()
            .map(|&joint| &spec.joints[joint].aim),
    );

    let mut angles = Vec::new();
    let mut distance_sum = 0.0;
    let mut max_position_error: f64 = 0.0;
    for (frame, source_frame) in points.chunks_exact(spec.point_count).enumerate() {
        let solved = world.frame(frame);
        let source: Vec<DVec3> = sources.iter().map(|r| r.locate(source_frame)).collect();
        for (point, parent) in world.parents.iter().enumerate() {
            let distance = solved[point].distance(source[point]);
            distance_sum += distance;
            max_position_error = max_position_error.max(distance);
            let Some(parent) = *parent else { continue };
            let solved_bone = solved[point] - solved[parent];
            let source_bone = source[point] - source[parent];
            if solved_bone.length() > 1e-9 && source_bone.length() > 1e-9 {
                angles.push(solved_bone.angle_between(source_bone).to_degrees());
            }
        }
    }
    angles.sort_by(f64::total_cmp);
    let mean = |values: &[f64]| values.iter().sum::<f64>() / values.len().max(1) as f64;
    let p95 = angles
        .get((angles.len() as f64 * 0.95) as usize)
        .or(angles.last())
        .copied()
        .unwrap_or(0.0);
    Ok(FitQuality {
        mean_angle_deg: mean(&angles),
        p95_angle_deg: p95,
        max_angle_deg: angles.last().copied().unwrap_or(0.0),
        mean_position_error: distance_sum / (world.point_count() * frame_count).max(1) as f64,
        max_position_error,
        non_finite_values: bvh.motion.values.iter().filter(|v| !v.is_finite()).count(),
        max_euler_step_deg,
        max_euler_step_joint,
    })
}

/// The largest change of any rotation channel between consecutive frames, in degrees, and
/// the joint it belongs to.
fn max_rotation_step(bvh: &Bvh) -> (f64, usize) {
    // (slot in a frame, joint) of every rotation channel.
    let rotation_slots: Vec<(usize, usize)> = bvh
        .skeleton
        .joints
        .iter()
        .enumerate()
        .flat_map(|(joint, spec)| spec.channels.iter().map(move |channel| (joint, *channel)))
        .enumerate()
        .filter(|(_, (_, channel))| matches!(channel, Channel::Rotation(_)))
        .map(|(slot, (joint, _))| (slot, joint))
        .collect();
    let frames: Vec<&[f64]> = bvh.motion.frames().collect();
    let mut largest = (0.0, 0);
    for pair in frames.windows(2) {
        for &(slot, joint) in &rotation_slots {
            let step = (pair[1][slot] - pair[0][slot]).abs();
            if step > largest.0 {
                largest = (step, joint);
            }
        }
    }
    largest
}
