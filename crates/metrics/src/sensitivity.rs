//! Music sensitivity: how different two dances are, pose for pose.

use crate::error::MetricsError;
use crate::motion::PointMotion;
use crate::signal::{finite, mean};

/// Mean joint distance between two motions of one skeleton, pose only (cm):
/// `mean over frames f < min(frames_a, frames_b) and points p of |qa[f][p] - qb[f][p]|`,
/// `q` = [`PointMotion::pose_only`]. Frame `f` of each is compared (the motions should share
/// a rate). Issue 11 reports it for the dances generated for two songs as a ratio to the same
/// distance between their real dances.
///
/// An error when the point counts differ; `None` and a warning when there is no common frame
/// or the input is not finite.
pub fn mean_joint_distance(
    a: &PointMotion,
    b: &PointMotion,
    warnings: &mut Vec<String>,
) -> Result<Option<f64>, MetricsError> {
    if a.point_count() != b.point_count() {
        return Err(MetricsError::SkeletonMismatch {
            left: a.point_count(),
            right: b.point_count(),
        });
    }
    if !a.check_frames("mean joint distance", 1, warnings)
        || !b.check_frames("mean joint distance", 1, warnings)
    {
        return Ok(None);
    }
    if (a.fps - b.fps).abs() > 1e-6 * a.fps {
        warnings.push(format!(
            "mean joint distance: the motions have different rates ({} and {} fps)",
            a.fps, b.fps
        ));
    }
    let (qa, qb) = (a.pose_only(), b.pose_only());
    let frames = a.frames.min(b.frames);
    let d = mean((0..frames).flat_map(|f| {
        qa.frame(f)
            .iter()
            .zip(qb.frame(f))
            .map(|(x, y)| (*x - *y).length())
            .collect::<Vec<_>>()
    }));
    Ok(d.and_then(|d| finite("mean joint distance", d, warnings)))
}
