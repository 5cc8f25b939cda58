//! What can go wrong when a BVH becomes glTF.

use std::path::PathBuf;

/// An error of the glTF export. Errors of [`crate::write_gltf`] name the file.
#[derive(Debug, thiserror::Error)]
pub enum GltfError {
    /// The skeleton has no joints: there is nothing to animate.
    #[error("the skeleton has no joints")]
    NoJoints,
    /// The motion has no frames: a glTF animation needs at least one keyframe.
    #[error("the motion has no frames (a glTF animation needs at least one)")]
    NoFrames,
    /// The motion's frames do not have one value per channel of the skeleton.
    #[error("the motion has {found} values per frame, the skeleton {expected} channels")]
    ChannelCount {
        /// The skeleton's channels.
        expected: usize,
        /// The motion's values per frame.
        found: usize,
    },
    /// A channel value of the motion is NaN or infinite.
    #[error("frame {frame}, joint {joint:?}: channel {channel} is {value} (not a finite number)")]
    NotFiniteValue {
        /// The frame (from 0).
        frame: usize,
        /// The joint's name.
        joint: String,
        /// The channel's name, e.g. `Xrotation`.
        channel: &'static str,
        /// The value found.
        value: f64,
    },
    /// An offset (of a joint or an end site) is NaN or infinite.
    #[error("joint {joint:?}: {what} is not finite ({x}, {y}, {z})")]
    NotFiniteOffset {
        /// The joint's name.
        joint: String,
        /// `OFFSET` or `End Site OFFSET`.
        what: &'static str,
        /// The offset's components.
        x: f64,
        /// See `x`.
        y: f64,
        /// See `x`.
        z: f64,
    },
    /// The frame time is not a positive, finite number of seconds.
    #[error("the frame time is {0} s (expected a positive number)")]
    FrameTime(f64),
    /// The scale option is not a positive, finite number.
    #[error("the scale is {0} (expected a positive number)")]
    Scale(f64),
    /// A value does not fit in the `f32` numbers glTF stores.
    #[error("{what} is {value}, too large for glTF's 32-bit numbers")]
    TooLarge {
        /// What overflowed.
        what: String,
        /// The value.
        value: f64,
    },
    /// The buffer would pass the 4 GiB a GLB file can hold.
    #[error("the glTF buffer would be {bytes} bytes (a GLB holds at most 4 GiB)")]
    BufferTooLarge {
        /// The buffer's size in bytes.
        bytes: u64,
    },
    /// The output's extension is neither `.glb` nor `.gltf`.
    #[error("{}: expected a .glb or .gltf file name", path.display())]
    Extension {
        /// The path given.
        path: PathBuf,
    },
    /// The body could not be measured on the motion.
    #[error("measuring the body: {0}")]
    Body(#[from] render::RenderError),
    /// The document could not be serialised.
    #[error("writing the glTF JSON: {0}")]
    Json(#[from] gltf_json::Error),
    /// The GLB container could not be written.
    #[error("writing the GLB container: {0}")]
    Glb(String),
    // The two variants below hold their cause in their message (a chain printer such as
    // anyhow's `{:#}` would say it twice otherwise), as the BVH crate's errors do.
    /// Writing the file failed.
    #[error("{}: {error}", path.display())]
    Io {
        /// The file.
        path: PathBuf,
        /// The cause.
        error: std::io::Error,
    },
    /// Another error, about the file at `path`.
    #[error("{}: {error}", path.display())]
    File {
        /// The file.
        path: PathBuf,
        /// The cause.
        error: Box<GltfError>,
    },
}

/// The result of the glTF export.
pub type Result<T, E = GltfError> = std::result::Result<T, E>;
