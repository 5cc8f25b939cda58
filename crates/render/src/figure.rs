//! [`Figure`]: what to draw — points moving in the world, and the bones that join them.

use crate::error::{RenderError, Result};

/// A moving stick figure: world positions of points for every frame, and for each point the
/// point it hangs from (a bone is drawn from a point to its parent).
///
/// Positions are in any length unit with **Y up** (BVH's convention); the camera fits whatever
/// size the figure has. A figure is checked when built, so drawing it never fails on its data.
///
/// ```
/// use choreo_render::Figure;
///
/// // Two points, a bone between them, two frames at 10 fps.
/// let figure = Figure::new(
///     10.0,
///     vec!["hip".into(), "head".into()],
///     vec![None, Some(0)],
///     vec![[0.0, 1.0, 0.0], [0.0, 2.0, 0.0], [0.5, 1.0, 0.0], [0.5, 2.0, 0.0]],
/// )?;
/// assert_eq!(figure.frame_count(), 2);
/// assert_eq!(figure.duration(), 0.2);
/// assert_eq!(figure.bones().collect::<Vec<_>>(), [(1, 0)]);
/// # Ok::<(), choreo_render::RenderError>(())
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct Figure {
    frames_per_second: f64,
    names: Vec<String>,
    parents: Vec<Option<usize>>,
    positions: Vec<[f32; 3]>,
}

impl Figure {
    /// A figure of `parents.len()` points; `positions` holds `frames * points` positions,
    /// frame-major. `names` has one name per point.
    ///
    /// Fails when the lists disagree in length, a parent is not another point of the figure,
    /// a position is not finite, or the frame rate is not positive.
    pub fn new(
        frames_per_second: f64,
        names: Vec<String>,
        parents: Vec<Option<usize>>,
        positions: Vec<[f32; 3]>,
    ) -> Result<Figure> {
        let points = parents.len();
        if !(frames_per_second.is_finite() && frames_per_second > 0.0) {
            return Err(RenderError::FrameRate(frames_per_second));
        }
        if names.len() != points {
            return Err(RenderError::PointCount {
                what: "names",
                points,
                found: names.len(),
            });
        }
        if points > 0 && !positions.len().is_multiple_of(points) {
            return Err(RenderError::PositionCount {
                points,
                positions: positions.len(),
            });
        }
        let frames = positions.len().checked_div(points).unwrap_or(0);
        if frames == 0 {
            return Err(RenderError::Empty { points, frames });
        }
        for (point, parent) in parents.iter().enumerate() {
            if let Some(parent) = *parent
                && (parent >= points || parent == point)
            {
                return Err(RenderError::Parent {
                    point,
                    parent,
                    points,
                });
            }
        }
        if let Some(index) = positions
            .iter()
            .position(|position| !position.iter().all(|value| value.is_finite()))
        {
            return Err(RenderError::NotFinite {
                frame: index / points,
                point: index % points,
                position: positions[index],
            });
        }
        Ok(Figure {
            frames_per_second,
            names,
            parents,
            positions,
        })
    }

    /// The joints and end sites of a BVH file, by forward kinematics
    /// ([`bvh::Bvh::world_positions`], three.js's semantics). End sites are named after their
    /// joint with ` End` appended.
    ///
    /// A joint below the root whose position channels move (root motion carried by a child of
    /// a static ground marker, as in the Bandai-Namco files) is drawn without a bone to its
    /// parent: that link runs across the floor and is no part of the body.
    pub fn from_bvh(bvh: &bvh::Bvh) -> Result<Figure> {
        let mut world = bvh.world_positions();
        for joint in 0..bvh.skeleton.joints.len() {
            if translates_over_time(bvh, joint) {
                world.parents[joint] = None;
            }
        }
        let joint_names = bvh.skeleton.joint_names();
        let names = joint_names
            .iter()
            .map(|name| name.to_string())
            .chain(
                world
                    .end_site_joints
                    .iter()
                    .map(|&joint| format!("{} End", joint_names[joint])),
            )
            .collect();
        let positions = world
            .positions
            .iter()
            .map(|position| position.as_vec3().to_array())
            .collect();
        Figure::new(bvh.motion.fps(), names, world.parents, positions)
    }

    /// Frames per second.
    pub fn frames_per_second(&self) -> f64 {
        self.frames_per_second
    }

    /// Number of frames (at least 1).
    pub fn frame_count(&self) -> usize {
        self.positions.len() / self.point_count()
    }

    /// Number of points per frame (at least 1).
    pub fn point_count(&self) -> usize {
        self.parents.len()
    }

    /// Duration in seconds: `frame_count / frames_per_second` (each frame is shown for one
    /// frame time).
    pub fn duration(&self) -> f64 {
        self.frame_count() as f64 / self.frames_per_second
    }

    /// Point names.
    pub fn names(&self) -> &[String] {
        &self.names
    }

    /// Parent of each point.
    pub fn parents(&self) -> &[Option<usize>] {
        &self.parents
    }

    /// All positions, frame-major.
    pub fn positions(&self) -> &[[f32; 3]] {
        &self.positions
    }

    /// The bones as `(point, parent)` pairs.
    pub fn bones(&self) -> impl Iterator<Item = (usize, usize)> + '_ {
        self.parents
            .iter()
            .enumerate()
            .filter_map(|(point, parent)| parent.map(|parent| (point, parent)))
    }

    /// The positions of frame `index`, or of the last frame when `index` is past the end.
    pub fn frame(&self, index: usize) -> &[[f32; 3]] {
        let points = self.point_count();
        let index = index.min(self.frame_count() - 1);
        &self.positions[index * points..(index + 1) * points]
    }

    /// The frame shown at `seconds` from the start: frame `floor(seconds * fps)`, clamped to
    /// the first and last frame.
    pub fn frame_at(&self, seconds: f64) -> &[[f32; 3]] {
        // A small tolerance so that `i / fps` maps back to frame i despite rounding.
        let index = (seconds * self.frames_per_second + 1e-6).floor().max(0.0) as usize;
        self.frame(index)
    }

    /// The frames from `start` seconds, lasting `duration` seconds (to the end when `None`),
    /// with the time of its first frame in the original motion.
    ///
    /// The first frame is the one shown at `start` ([`Figure::frame_at`]); the returned time is
    /// that frame's own time, which is what a song must be offset by to stay in sync.
    pub fn segment(&self, start: f64, duration: Option<f64>) -> Result<(Figure, f64)> {
        if !(start.is_finite() && start >= 0.0) {
            return Err(RenderError::SegmentRange {
                what: "start",
                expected: "a number of seconds from 0 on",
                value: start,
            });
        }
        if let Some(seconds) = duration.filter(|d| !(d.is_finite() && *d > 0.0)) {
            return Err(RenderError::SegmentRange {
                what: "duration",
                expected: "a positive number of seconds",
                value: seconds,
            });
        }
        let error = RenderError::Segment {
            start,
            duration,
            motion: self.duration(),
        };
        let first = (start * self.frames_per_second + 1e-6).floor() as usize;
        if first >= self.frame_count() {
            return Err(error);
        }
        let available = self.frame_count() - first;
        let count = match duration {
            Some(seconds) => ((seconds * self.frames_per_second).round() as usize).min(available),
            None => available,
        };
        if count == 0 {
            return Err(error);
        }
        let points = self.point_count();
        let figure = Figure {
            positions: self.positions[first * points..(first + count) * points].to_vec(),
            ..self.clone()
        };
        Ok((figure, first as f64 / self.frames_per_second))
    }
}

/// Whether a position channel of `joint` moves over the motion (beyond rounding noise):
/// the joint then carries root motion, and the link to its parent is no rigid bone.
fn translates_over_time(bvh: &bvh::Bvh, joint: usize) -> bool {
    let start = bvh.skeleton.channel_starts()[joint];
    let motion = &bvh.motion;
    let noise = 1e-6 * (1.0 + bvh.skeleton.joints[joint].offset.length());
    bvh.skeleton.joints[joint]
        .channels
        .iter()
        .enumerate()
        .filter(|(_, channel)| matches!(channel, bvh::Channel::Position(_)))
        .any(|(n, _)| {
            let values = motion.frames().map(|frame| frame[start + n]);
            let (low, high) = values.fold((f64::INFINITY, f64::NEG_INFINITY), |(low, high), v| {
                (low.min(v), high.max(v))
            });
            high - low > noise
        })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn line(frames: usize) -> Figure {
        let positions = (0..frames)
            .flat_map(|f| [[f as f32, 0.0, 0.0], [f as f32, 1.0, 0.0]])
            .collect();
        Figure::new(
            10.0,
            vec!["a".into(), "b".into()],
            vec![None, Some(0)],
            positions,
        )
        .unwrap()
    }

    #[test]
    fn rejects_inconsistent_input() {
        let names = || vec!["a".to_string(), "b".to_string()];
        let two = vec![[0.0; 3]; 2];
        assert!(matches!(
            Figure::new(0.0, names(), vec![None, Some(0)], two.clone()),
            Err(RenderError::FrameRate(_))
        ));
        assert!(matches!(
            Figure::new(30.0, names(), vec![None, Some(0)], vec![[0.0; 3]; 3]),
            Err(RenderError::PositionCount {
                points: 2,
                positions: 3
            })
        ));
        assert!(matches!(
            Figure::new(30.0, names(), vec![None, Some(1)], two.clone()),
            Err(RenderError::Parent { point: 1, .. })
        ));
        assert!(matches!(
            Figure::new(30.0, names(), vec![None, Some(0)], vec![]),
            Err(RenderError::Empty { frames: 0, .. })
        ));
        assert!(matches!(
            Figure::new(30.0, vec![], vec![None, Some(0)], two.clone()),
            Err(RenderError::PointCount { what: "names", .. })
        ));
        let mut bad = two;
        bad[1][2] = f32::NAN;
        assert!(matches!(
            Figure::new(30.0, names(), vec![None, Some(0)], bad),
            Err(RenderError::NotFinite {
                frame: 0,
                point: 1,
                ..
            })
        ));
    }

    #[test]
    fn frame_at_uses_the_frame_shown_at_that_time() {
        let figure = line(5);
        assert_eq!(figure.frame_at(0.0)[0][0], 0.0);
        assert_eq!(figure.frame_at(0.3)[0][0], 3.0); // 0.3 * 10 is 2.9999... in floats
        assert_eq!(figure.frame_at(0.39)[0][0], 3.0);
        assert_eq!(figure.frame_at(-1.0)[0][0], 0.0);
        assert_eq!(figure.frame_at(9.0)[0][0], 4.0);
    }

    #[test]
    fn segment_keeps_the_asked_frames_and_reports_their_time() {
        let figure = line(10);
        let (part, first_time) = figure.segment(0.25, Some(0.3)).unwrap();
        assert_eq!(part.frame_count(), 3);
        assert_eq!(part.frame(0)[0][0], 2.0);
        assert!((first_time - 0.2).abs() < 1e-12);
        let (rest, _) = figure.segment(0.8, None).unwrap();
        assert_eq!(rest.frame_count(), 2);
        assert!(figure.segment(1.0, None).is_err());
        assert!(figure.segment(0.0, Some(0.0)).is_err());
    }
}
