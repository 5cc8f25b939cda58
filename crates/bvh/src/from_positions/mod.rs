//! Positions to rotations: turn tracked 3D points into BVH joint rotations (inverse kinematics
//! on a fixed skeleton).
//!
//! A [`PointSkeleton`] names, for every joint, the point it sits at, the point its bone aims at,
//! and what fixes its twist about the bone ([`TwistRef`]); its rest pose is given by unit
//! directions. [`PointSkeleton::measure`] averages bone lengths (over one sequence, or over many
//! with [`BoneLengths::merge`]), [`solve`] computes the motion and [`fit_quality`] measures, by
//! forward kinematics, how well it reproduces the points. Joints near gimbal lock of their
//! Euler channels hand twist on to their children (see [`PointSkeleton::gimbal_margin_deg`]).
//!
//! ```
//! use bvh::from_positions::{
//!     JointSpec, PointRef, PointSkeleton, RootTranslation, TwistRef, fit_quality, solve,
//! };
//! use bvh::rotations::{DVec3, EulerOrder};
//!
//! // An arm of three points: shoulder (the root), elbow, wrist. Rest pose: straight along +X,
//! // elbow bending towards +Z.
//! let joint = |name: &str, parent, at, aim, end_site| JointSpec {
//!     name: name.into(),
//!     parent,
//!     at: PointRef::Point(at),
//!     rest_offset: DVec3::X,
//!     aim: PointRef::Point(aim),
//!     rest_aim: DVec3::X,
//!     twist: TwistRef::Towards {
//!         from: PointRef::Point(1),
//!         to: PointRef::Point(if at == 0 { 2 } else { 0 }),
//!         rest: DVec3::Z,
//!     },
//!     end_site,
//! };
//! let spec = PointSkeleton {
//!     point_count: 3,
//!     joints: vec![joint("Arm", None, 0, 1, false), joint("ForeArm", Some(0), 1, 2, true)],
//!     min_twist_angle_deg: 5.0,
//!     max_twist_step_deg: 90.0,
//!     max_twist_speed_deg: 90.0,
//!     max_rotation_step_deg: 180.0,
//!     gimbal_margin_deg: 15.0,
//!     order: EulerOrder::ZXY,
//!     root_translation: RootTranslation::RootPoint,
//! };
//! // Two frames: the arm pointing down with the elbow bent forward, then raised sideways.
//! let points = [
//!     DVec3::ZERO, DVec3::new(0.0, -30.0, 0.0), DVec3::new(0.0, -30.0, 25.0),
//!     DVec3::ZERO, DVec3::new(30.0, 0.0, 0.0), DVec3::new(30.0, 25.0, 0.0),
//! ];
//! let lengths = spec.measure(&points)?;
//! let (bvh, report) = solve(&spec, &lengths, &points, 1.0 / 25.0)?;
//! assert_eq!(report.total_fallbacks(), 0);
//! let quality = fit_quality(&spec, &bvh, &points)?;
//! assert!(quality.max_angle_deg < 1e-6 && quality.max_position_error < 1e-6);
//! # Ok::<(), bvh::from_positions::FromPositionsError>(())
//! ```

mod hand_off;
mod quality;
mod solve;
mod spec;
#[cfg(test)]
mod tests;

pub use quality::{FitQuality, fit_quality};
pub use solve::{SolveReport, solve};
pub use spec::{BoneLengths, JointSpec, PointRef, PointSkeleton, RootTranslation, TwistRef};

/// Solving rotations from positions failed: the skeleton description or the input is unusable.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum FromPositionsError {
    /// The first joint must be the only root.
    #[error("point skeleton: the first joint must be the root (no parent)")]
    NoRoot,
    /// A joint's description is inconsistent.
    #[error("point skeleton: joint {joint:?} {why}")]
    InvalidSkeleton {
        /// The joint's name.
        joint: String,
        /// What is wrong with it.
        why: String,
    },
    /// A setting of the skeleton is out of range.
    #[error("point skeleton: {setting} is {value}, expected {expected}")]
    Setting {
        /// The field of [`PointSkeleton`].
        setting: &'static str,
        /// Its value.
        value: f64,
        /// What it must be.
        expected: &'static str,
    },
    /// The number of points is not a whole number of frames.
    #[error("expected a multiple of {per_frame} points (one frame each), found {values}")]
    PointCount {
        /// Points given.
        values: usize,
        /// Points per frame.
        per_frame: usize,
    },
    /// An input coordinate is NaN or infinite.
    #[error("point {point} of frame {frame} is not finite")]
    NotFinite {
        /// The frame (0-based).
        frame: usize,
        /// The point within the frame.
        point: usize,
    },
    /// The frame time is not a positive number of seconds.
    #[error("expected a positive frame time in seconds, found {0}")]
    FrameTime(f64),
    /// A BVH given for comparison does not match the skeleton or the points.
    #[error(
        "expected a BVH of {expected_joints} joints and {expected_frames} frames, found \
         {joints} joints and {frames} frames"
    )]
    Mismatch {
        /// Joints of the BVH.
        joints: usize,
        /// Frames of the BVH.
        frames: usize,
        /// Joints of the point skeleton.
        expected_joints: usize,
        /// Frames of the points.
        expected_frames: usize,
    },
}
