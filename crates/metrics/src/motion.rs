//! The input of every metric: world positions of points (joints and end sites) per frame.

use crate::joints::find_root;
use bvh::Bvh;
use glam::{DQuat, DVec3};

/// World positions of a figure's points, frame by frame, from forward kinematics.
///
/// Positions are in cm with Y up (the units of the BVH files of this project; a file in other
/// units gives metrics in those units). `positions[frame * point_count() + point]`.
#[derive(Debug, Clone, PartialEq)]
pub struct PointMotion {
    /// Frames per second.
    pub fps: f64,
    /// The name of every point: joint names, then `<joint>_end` for end sites.
    pub names: Vec<String>,
    /// For every point, the point it hangs from (`None` for a root).
    pub parents: Vec<Option<usize>>,
    /// Number of frames.
    pub frames: usize,
    /// `frames * point_count()` world positions, frame-major, cm, Y up.
    pub positions: Vec<DVec3>,
    /// Heading of the root joint (see [`PointMotion::root`]) about +Y per frame, radians,
    /// unwrapped (no jumps over pi between frames).
    pub root_yaw: Vec<f64>,
}

impl PointMotion {
    /// Forward kinematics of `bvh` ([`bvh::Bvh::world_positions`]): the joints in file order,
    /// then the end sites named `<joint>_end`.
    ///
    /// The root yaw is the heading of the [root point](PointMotion::root): its world rotation
    /// applied to +Z, projected onto the XZ plane, `atan2(x, z)`; where that projection is
    /// shorter than 1e-6 the rotated +X is used instead (minus 90 degrees, so both agree on an
    /// upright figure). The yaw is unwrapped over frames.
    pub fn from_bvh(bvh: &Bvh) -> PointMotion {
        let world = bvh.world_positions();
        let mut names: Vec<String> = bvh.skeleton.joints.iter().map(|j| j.name.clone()).collect();
        names.extend(
            world
                .end_site_joints
                .iter()
                .map(|&joint| format!("{}_end", bvh.skeleton.joints[joint].name)),
        );
        let root = find_root(&names, &world.parents).filter(|&r| r < world.joint_count);
        let root_yaw = match root {
            Some(root) => unwrap_angles(
                (0..world.frame_count)
                    .map(|frame| heading(world.rotation(frame, root)))
                    .collect(),
            ),
            None => vec![0.0; world.frame_count],
        };
        PointMotion {
            fps: bvh.motion.fps(),
            names,
            parents: world.parents,
            frames: world.frame_count,
            positions: world.positions,
            root_yaw,
        }
    }

    /// Number of points (joints and end sites).
    pub fn point_count(&self) -> usize {
        self.names.len()
    }

    /// Duration in seconds, `frames / fps` (as [`bvh::Motion::duration`]).
    pub fn duration(&self) -> f64 {
        if self.fps > 0.0 {
            self.frames as f64 / self.fps
        } else {
            0.0
        }
    }

    /// The positions of every point in frame `frame`.
    pub fn frame(&self, frame: usize) -> &[DVec3] {
        let n = self.point_count();
        &self.positions[frame * n..(frame + 1) * n]
    }

    /// Position of `point` in `frame`.
    pub fn position(&self, frame: usize, point: usize) -> DVec3 {
        self.positions[frame * self.point_count() + point]
    }

    /// The point whose translation counts as the figure's: the first point whose name contains
    /// "hips" or "pelvis" (case-insensitive), else the first point without a parent, else 0.
    ///
    /// (A file whose top joint is a fixed "joint_Root" above the hips, as the Bandai-Namco data,
    /// moves its hips.)
    pub fn root(&self) -> usize {
        find_root(&self.names, &self.parents).unwrap_or(0)
    }

    /// The motion with the root's horizontal (x, z) translation subtracted from every point in
    /// every frame: what the figure does, not where it goes. Heights and the yaw are kept.
    pub fn pose_only(&self) -> PointMotion {
        let n = self.point_count();
        let root = self.root();
        let mut positions = self.positions.clone();
        if n > 0 {
            for frame in positions.chunks_exact_mut(n) {
                let r = frame[root];
                let shift = DVec3::new(r.x, 0.0, r.z);
                for p in frame.iter_mut() {
                    *p -= shift;
                }
            }
        }
        PointMotion {
            positions,
            ..self.clone()
        }
    }

    /// Whether the motion is usable: positive finite fps, positions of the stated size, all
    /// finite. Pushes a warning naming what is wrong otherwise.
    pub(crate) fn check(&self, metric: &str, warnings: &mut Vec<String>) -> bool {
        let n = self.point_count();
        if !(self.fps.is_finite() && self.fps > 0.0) {
            warnings.push(format!(
                "{metric}: fps {} is not a positive number",
                self.fps
            ));
            return false;
        }
        if n == 0 || self.positions.len() != self.frames * n {
            warnings.push(format!(
                "{metric}: {} positions for {} frames of {n} points",
                self.positions.len(),
                self.frames
            ));
            return false;
        }
        if let Some(bad) = self.positions.iter().position(|p| !p.is_finite()) {
            warnings.push(format!(
                "{metric}: position of point {} in frame {} is not finite",
                bad % n,
                bad / n
            ));
            return false;
        }
        true
    }

    /// Like [`PointMotion::check`], and the motion has at least `min_frames` frames.
    pub(crate) fn check_frames(
        &self,
        metric: &str,
        min_frames: usize,
        warnings: &mut Vec<String>,
    ) -> bool {
        if !self.check(metric, warnings) {
            return false;
        }
        if self.frames < min_frames {
            warnings.push(format!(
                "{metric}: needs at least {min_frames} frames, the motion has {}",
                self.frames
            ));
            return false;
        }
        true
    }
}

/// Heading about +Y of a world rotation (see [`PointMotion::from_bvh`]).
pub(crate) fn heading(rotation: DQuat) -> f64 {
    let z = rotation * DVec3::Z;
    if z.x.hypot(z.z) > 1e-6 {
        return z.x.atan2(z.z);
    }
    let x = rotation * DVec3::X;
    x.x.atan2(x.z) - std::f64::consts::FRAC_PI_2
}

/// Adds multiples of 2 pi so that no step between neighbours exceeds pi.
pub(crate) fn unwrap_angles(mut angles: Vec<f64>) -> Vec<f64> {
    use std::f64::consts::TAU;
    let mut offset = 0.0;
    for i in 1..angles.len() {
        let step = angles[i] + offset - angles[i - 1];
        if step.is_finite() {
            offset -= (step / TAU).round() * TAU;
        }
        angles[i] += offset;
    }
    angles
}
