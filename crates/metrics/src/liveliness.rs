//! Liveliness: how much the figure moves, root travel removed.

use crate::motion::PointMotion;
use crate::signal::{finite, mean, mean_speed};

/// Mean joint speed, pose only (cm/s):
/// `mean over frames f and points p of |q[f+1][p] - q[f][p]| * fps`, where `q` is
/// [`PointMotion::pose_only`] (the root's horizontal translation removed).
///
/// `None` (and a warning) for fewer than 2 frames or non-finite input.
pub fn mean_joint_speed(motion: &PointMotion, warnings: &mut Vec<String>) -> Option<f64> {
    if !motion.check_frames("mean joint speed", 2, warnings) {
        return None;
    }
    let speed = mean_speed(&motion.pose_only());
    finite("mean joint speed", mean(speed)?, warnings)
}

/// Mean distance from the motion's mean pose, pose only (cm):
/// `mean over f, p of |q[f][p] - mean_f q[f][p]|`, `q` as in [`mean_joint_speed`].
///
/// `None` (and a warning) for no frames or non-finite input; 0 for one frame.
pub fn mean_pose_distance(motion: &PointMotion, warnings: &mut Vec<String>) -> Option<f64> {
    if !motion.check_frames("mean pose distance", 1, warnings) {
        return None;
    }
    let q = motion.pose_only();
    let n = q.point_count();
    let mut mean_pose = vec![glam::DVec3::ZERO; n];
    for f in 0..q.frames {
        for (m, p) in mean_pose.iter_mut().zip(q.frame(f)) {
            *m += *p;
        }
    }
    for m in &mut mean_pose {
        *m /= q.frames as f64;
    }
    let d = mean((0..q.frames).flat_map(|f| {
        q.frame(f)
            .iter()
            .zip(&mean_pose)
            .map(|(p, m)| (*p - *m).length())
            .collect::<Vec<_>>()
    }))?;
    finite("mean pose distance", d, warnings)
}
