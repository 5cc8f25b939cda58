//! A training dance in the form the generator samples from: per frame the local rotation of
//! every rotating joint, the root's world position and its heading.

use bvh::Bvh;
use rotations::{DQuat, DVec3, make_hemisphere_continuous, slerp};

use crate::error::{ChoreographyError, Result};

/// One dance of the library.
#[derive(Debug, Clone, PartialEq)]
pub struct Clip {
    /// The training pair's name, e.g. `DANCE_W_3`.
    pub name: String,
    /// Frames per second.
    pub fps: f64,
    /// Number of frames.
    pub frames: usize,
    /// Rotating joints per frame; joint 0 is the root (its rotation is in world axes).
    pub joints: usize,
    /// `frames * joints` local rotations, frame-major, signs continuous per joint.
    pub rotations: Vec<DQuat>,
    /// The root's world position per frame (file units, Y up).
    pub root: Vec<DVec3>,
    /// The root's heading about +Y per frame, radians, unwrapped (no 2π jumps).
    pub yaw: Vec<f64>,
    /// The dance's style (e.g. `waltz`), if its training pair had one: what `--style`
    /// chooses units by.
    pub style: Option<String>,
}

/// A pose sampled from a clip at any time.
#[derive(Debug, Clone, PartialEq)]
pub struct Pose {
    /// Local rotations of the rotating joints.
    pub rotations: Vec<DQuat>,
    /// The root's world position.
    pub root: DVec3,
    /// The root's heading, radians.
    pub yaw: f64,
}

impl Clip {
    /// The clip of a BVH dance whose root (joint 0) rotates and carries its world position.
    pub fn from_bvh(name: &str, motion: &Bvh) -> Result<Clip> {
        let rotating = motion.skeleton.rotating_joints();
        if rotating.first() != Some(&0) {
            return Err(ChoreographyError::clip(
                name,
                "the root joint has no rotation channels",
            ));
        }
        let frames = motion.motion.frame_count();
        if frames < 2 {
            return Err(ChoreographyError::clip(
                name,
                format!("{frames} frames: too short"),
            ));
        }
        let quaternions = motion.quaternions();
        let joints = rotating.len();
        let world = motion.world_positions();
        let mut rotations = vec![DQuat::IDENTITY; frames * joints];
        for joint in 0..joints {
            let mut track: Vec<DQuat> = (0..frames)
                .map(|frame| {
                    let [x, y, z, w] = quaternions.get(frame, joint);
                    DQuat::from_xyzw(x.into(), y.into(), z.into(), w.into()).normalize()
                })
                .collect();
            make_hemisphere_continuous(&mut track);
            for (frame, q) in track.into_iter().enumerate() {
                rotations[frame * joints + joint] = q;
            }
        }
        let floor = floor_heights(
            &(0..frames)
                .map(|f| {
                    world
                        .frame(f)
                        .iter()
                        .map(|p| p.y)
                        .fold(f64::INFINITY, f64::min)
                })
                .collect::<Vec<_>>(),
            motion.motion.fps(),
        );
        // Every clip stands on y = 0: captures differ in floor height (and one floor drifts
        // by 40 cm over a minute), and units of different clips must meet on the same floor.
        let root: Vec<DVec3> = (0..frames)
            .map(|f| world.position(f, 0) - DVec3::new(0.0, floor[f], 0.0))
            .collect();
        let yaw = unwrap_angles((0..frames).map(|f| heading(world.rotation(f, 0))));
        if root.iter().any(|p| !p.is_finite()) || rotations.iter().any(|q| !q.is_finite()) {
            return Err(ChoreographyError::clip(name, "non-finite motion values"));
        }
        Ok(Clip {
            name: name.to_string(),
            fps: motion.motion.fps(),
            frames,
            joints,
            rotations,
            root,
            yaw,
            style: None,
        })
    }

    /// Duration in seconds from the first to the last frame.
    pub fn duration(&self) -> f64 {
        (self.frames - 1) as f64 / self.fps
    }

    /// The rotations of frame `frame`.
    pub fn frame(&self, frame: usize) -> &[DQuat] {
        &self.rotations[frame * self.joints..(frame + 1) * self.joints]
    }

    /// The pose at `time` seconds (clamped to the clip): rotations by slerp, the root position
    /// and heading linearly, between the two nearest frames.
    pub fn sample(&self, time: f64) -> Pose {
        let position = (time * self.fps).clamp(0.0, (self.frames - 1) as f64);
        let lower = position.floor() as usize;
        let upper = (lower + 1).min(self.frames - 1);
        let t = position - lower as f64;
        let rotations = self
            .frame(lower)
            .iter()
            .zip(self.frame(upper))
            .map(|(&a, &b)| slerp(a, b, t))
            .collect();
        Pose {
            rotations,
            root: self.root[lower].lerp(self.root[upper], t),
            yaw: self.yaw[lower] + (self.yaw[upper] - self.yaw[lower]) * t,
        }
    }
}

/// Seconds either side of a frame over which its floor is the lowest point.
const FLOOR_WINDOW_S: f64 = 2.0;

/// The floor under each frame, from the lowest point of each frame: the minimum within
/// [`FLOOR_WINDOW_S`] either side (a foot touches the floor every few steps), then a moving
/// average over the same span so that the floor moves smoothly where it drifts.
pub fn floor_heights(lowest: &[f64], fps: f64) -> Vec<f64> {
    let reach = (FLOOR_WINDOW_S * fps).round().max(0.0) as usize;
    let n = lowest.len();
    let window = |f: usize| f.saturating_sub(reach)..(f + reach + 1).min(n);
    let minima: Vec<f64> = (0..n)
        .map(|f| {
            lowest[window(f)]
                .iter()
                .copied()
                .fold(f64::INFINITY, f64::min)
        })
        .collect();
    (0..n)
        .map(|f| {
            let span = &minima[window(f)];
            span.iter().sum::<f64>() / span.len().max(1) as f64
        })
        .collect()
}

/// The heading of a root rotation: the angle about +Y of its forward (+Z) axis projected on
/// the floor; +X when the forward axis points straight up or down.
pub fn heading(rotation: DQuat) -> f64 {
    let forward = rotation * DVec3::Z;
    if forward.x.hypot(forward.z) > 1e-6 {
        forward.x.atan2(forward.z)
    } else {
        let side = rotation * DVec3::X;
        side.x.atan2(side.z) - std::f64::consts::FRAC_PI_2
    }
}

/// Angles with every jump over π between neighbours replaced by the equivalent smaller step.
pub fn unwrap_angles(angles: impl IntoIterator<Item = f64>) -> Vec<f64> {
    let mut out: Vec<f64> = Vec::new();
    for angle in angles {
        let next = match out.last() {
            Some(&previous) => previous + wrap_pi(angle - previous),
            None => angle,
        };
        out.push(next);
    }
    out
}

/// `angle` wrapped into `(-π, π]`.
pub fn wrap_pi(angle: f64) -> f64 {
    use std::f64::consts::{PI, TAU};
    let wrapped = (angle + PI).rem_euclid(TAU) - PI;
    if wrapped <= -PI {
        wrapped + TAU
    } else {
        wrapped
    }
}

/// A rotation by `angle` radians about +Y.
pub fn yaw_rotation(angle: f64) -> DQuat {
    DQuat::from_rotation_y(angle)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn heading_of_a_turn_about_y_is_its_angle() {
        for degrees in [-170.0f64, -90.0, 0.0, 30.0, 135.0] {
            let angle = degrees.to_radians();
            let tilted = yaw_rotation(angle) * DQuat::from_rotation_x(0.3);
            assert!((wrap_pi(heading(tilted) - angle)).abs() < 1e-9, "{degrees}");
        }
    }

    #[test]
    fn the_floor_is_the_lowest_point_nearby_and_follows_a_drift() {
        // Feet touch the floor (drifting up 1 cm a second) every second, in between they lift.
        let fps = 10.0;
        let lowest: Vec<f64> = (0..200)
            .map(|f| f as f64 / fps + if f % 10 == 0 { 0.0 } else { 5.0 })
            .collect();
        let floor = floor_heights(&lowest, fps);
        for (f, height) in floor.iter().enumerate().take(160).skip(40) {
            let expected = f as f64 / fps - 2.0;
            assert!(
                (height - expected).abs() < 1.1,
                "frame {f}: {height} vs {expected}"
            );
        }
        assert!(floor.windows(2).all(|w| (w[1] - w[0]).abs() < 0.5));
    }

    #[test]
    fn unwrapping_removes_the_jump_at_pi() {
        let angles = unwrap_angles([3.0, -3.1, -2.9]);
        assert!((angles[1] - (std::f64::consts::TAU - 3.1)).abs() < 1e-12);
        assert!(angles.windows(2).all(|w| (w[1] - w[0]).abs() < 1.0));
    }
}
