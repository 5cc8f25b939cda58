//! Travel: how fast the figure goes across the floor and how fast it turns.

use crate::motion::PointMotion;
use crate::signal::{finite, mean};

/// Mean horizontal speed of the root ([`PointMotion::root`]), cm/s:
/// `mean_f |(x, z)[f+1] - (x, z)[f]| * fps`.
///
/// `None` and a warning for fewer than 2 frames or non-finite input.
pub fn root_speed(motion: &PointMotion, warnings: &mut Vec<String>) -> Option<f64> {
    if !motion.check_frames("root speed", 2, warnings) {
        return None;
    }
    let root = motion.root();
    let v = mean((0..motion.frames - 1).map(|f| {
        let d = motion.position(f + 1, root) - motion.position(f, root);
        d.x.hypot(d.z) * motion.fps
    }))?;
    finite("root speed", v, warnings)
}

/// Mean turning rate of the root, degrees per minute:
/// `mean_f |yaw[f+1] - yaw[f]| * fps * 60`, in degrees, from [`PointMotion::root_yaw`].
///
/// `None` and a warning for fewer than 2 frames, a yaw of the wrong length or non-finite.
pub fn turning_rate(motion: &PointMotion, warnings: &mut Vec<String>) -> Option<f64> {
    if !motion.check_frames("turning rate", 2, warnings) {
        return None;
    }
    if motion.root_yaw.len() != motion.frames || motion.root_yaw.iter().any(|y| !y.is_finite()) {
        warnings.push(format!(
            "turning rate: {} finite yaw values needed ({} given)",
            motion.frames,
            motion.root_yaw.len()
        ));
        return None;
    }
    let rate = mean(
        motion
            .root_yaw
            .windows(2)
            .map(|w| (w[1] - w[0]).abs().to_degrees() * motion.fps * 60.0),
    )?;
    finite("turning rate", rate, warnings)
}
