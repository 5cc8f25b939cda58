//! BVH motion capture files: read every real-world flavour, write files that Blender and
//! three.js read, and edit motion.
//!
//! A [`Bvh`] is a [`Skeleton`] (joints with name, parent, offset, channels and end sites, in
//! file order) and a [`Motion`] (the frame time and every channel value, frame by frame, in
//! file units and degrees). Read one with [`Bvh::parse`], [`Bvh::from_reader`] or
//! [`Bvh::from_path`]; write it with [`Bvh::write`], [`Bvh::to_bvh_string`] or
//! [`Bvh::save`] (atomic), choosing the decimals with [`WriteOptions`]. The parser takes any
//! channel order per joint, tabs, CRLF, `.0083333`, `5.1072e-06` and names like
//! `mixamorig:Hips`, at well over 100 MB/s. Errors ([`BvhError`]) name the file and line and
//! say what was expected, in one line.
//!
//! ```
//! use bvh::{Bvh, WriteOptions};
//!
//! let text = "\
//! HIERARCHY
//! ROOT Hips
//! {
//! \tOFFSET 0 0 0
//! \tCHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation
//! \tJOINT Head
//! \t{
//! \t\tOFFSET 0 10 0
//! \t\tCHANNELS 3 Zrotation Xrotation Yrotation
//! \t\tEnd Site
//! \t\t{
//! \t\t\tOFFSET 0 5 0
//! \t\t}
//! \t}
//! }
//! MOTION
//! Frames: 2
//! Frame Time: .0333333
//! 0 90 0 0 0 0 0 0 0
//! 1 90 0 0 0 0 5.1072e-06 -45 0
//! ";
//! let bvh = Bvh::parse(text)?;
//! assert_eq!(bvh.skeleton.joint_names(), ["Hips", "Head"]);
//! assert_eq!(bvh.motion.frame_count(), 2);
//! assert!((bvh.motion.fps() - 30.0).abs() < 1e-4);
//! assert_eq!(bvh.motion.frame(1)[7], -45.0);
//!
//! // Three decimals are enough for this motion: it reads back unchanged.
//! let written = bvh.to_bvh_string(&WriteOptions { precision: 3 })?;
//! assert!(written.contains("\nFrame Time: 0.0333333\n"));
//! let read_back = Bvh::parse(&written)?;
//! assert_eq!(read_back.skeleton, bvh.skeleton);
//! assert_eq!(read_back.motion.frame(1)[6], 0.0);
//! # Ok::<(), bvh::BvhError>(())
//! ```
//!
//! A broken file gives the line and what was expected:
//!
//! ```
//! let error = bvh::Bvh::parse("HIERARCHY\nROOT Hips\n{\n\tCHANNELS 1 Xrot\n}\n").unwrap_err();
//! assert_eq!(error.line(), Some(4));
//! assert_eq!(
//!     error.to_string(),
//!     "line 4: expected a channel name (Xposition..Zrotation), found \"Xrot\""
//! );
//! ```
#![warn(missing_docs)]

mod decimal;
mod edit;
mod error;
mod features;
mod fixed;
pub mod from_positions;
mod hierarchy;
mod kinematics;
pub mod limits;
mod motion;
mod parse;
mod resample;
mod skeleton;
mod words;
mod write;

pub use edit::EditError;
pub use error::{BvhError, BvhErrorKind};
pub use features::Quaternions;
pub use kinematics::{WorldPositions, two_bone};
pub use motion::Motion;
pub use rotations;
pub use skeleton::{Channel, Joint, Skeleton};
pub use write::WriteOptions;

/// A BVH file: the hierarchy and its motion.
#[derive(Debug, Clone, PartialEq)]
pub struct Bvh {
    /// The joint hierarchy.
    pub skeleton: Skeleton,
    /// The frames.
    pub motion: Motion,
}

/// The README's Rust examples, compiled as doc tests so that they stay true.
#[cfg(doctest)]
#[doc = include_str!("../../../README.md")]
struct ReadmeExamples;
