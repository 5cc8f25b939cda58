//! glTF 2.0 export of BVH motion: the skeleton as a skin, the motion as one animation, and a
//! skinned body mesh, so that Blender, three.js, Godot or Unity show the dance on a figure
//! with volume.
//!
//! [`to_gltf`] turns a [`bvh::Bvh`] into a [`Document`] (the JSON document model of the
//! `gltf-json` crate and one binary buffer); [`write_gltf`] writes it, atomically, as a `.glb`
//! (binary: JSON and buffer in one file) or a `.gltf` (JSON with the buffer embedded as a
//! base64 `data:` URI), chosen by the file's extension.
//!
//! What the file holds:
//! - **one node per joint**, named as in the BVH, its translation the joint's `OFFSET` (plus
//!   its position channels in frame 0, see below), and one leaf node per `End Site`
//!   (`"<joint> End"`, not animated);
//! - **a skin** over the joint nodes with their inverse bind matrices; the bind pose is the
//!   rest pose with every rotation at identity;
//! - **one animation** (`"motion"`): for every joint with rotation channels a rotation track
//!   (unit quaternions, hemisphere-continuous) and for every joint with position channels (the
//!   root, or every joint of a Bandai-Namco file) a translation track, keyed at every frame
//!   (`time = frame index × frame time`), linear;
//! - **a body mesh** (unless [`GltfOptions::mesh`] is off): the renderer's tapered capsule
//!   per bone and ball for the head ([`render::BodyShape`]) as triangles with normals, every
//!   vertex weighted to the joint that moves its bone and blended into the next joint near
//!   each end (at most three joints per vertex, weights summing to 1), one plain material.
//!
//! Forward kinematics of the nodes is that of [`bvh::Bvh::world_positions`] (three.js's
//! reading of BVH: a joint's translation is its offset *plus* its position channels), so every
//! joint of the glTF sits where choreo's player and three.js's `BVHLoader` draw it. glTF is Y up,
//! like BVH. Its unit is the metre while BVH files come in centimetres, inches or anything
//! else: positions are the file's units times [`GltfOptions::scale`] (1 by default, so that
//! nothing is guessed; 0.01 turns centimetres into metres). [`guess_unit`] tells the unit
//! from the figure's height, as `choreo` does when `--gltf-scale` is not given.
//!
//! ```
//! use choreo_gltf::{GltfOptions, to_gltf, write_gltf};
//!
//! let bvh = bvh::Bvh::parse("\
//! HIERARCHY
//! ROOT Hips
//! {
//! \tOFFSET 0 90 0
//! \tCHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation
//! \tJOINT Head
//! \t{
//! \t\tOFFSET 0 60 0
//! \t\tCHANNELS 3 Zrotation Xrotation Yrotation
//! \t\tEnd Site
//! \t\t{
//! \t\t\tOFFSET 0 20 0
//! \t\t}
//! \t}
//! }
//! MOTION
//! Frames: 2
//! Frame Time: 0.04
//! 0 0 0 0 0 0 0 0 0
//! 5 0 0 0 0 0 30 0 0
//! ")?;
//! let document = to_gltf(&bvh, &GltfOptions { scale: 0.01, ..GltfOptions::default() })?;
//! // Hips, Head and the head's end site; then the body's node.
//! assert_eq!(document.root.nodes.len(), 4);
//! assert_eq!(document.root.nodes[1].translation, Some([0.0, 0.6, 0.0]));
//! assert_eq!(document.root.skins[0].joints.len(), 2);
//! assert_eq!(document.root.animations[0].channels.len(), 3); // Hips: move, turn; Head: turn
//!
//! let folder = tempfile::tempdir()?;
//! let path = folder.path().join("dance.glb");
//! write_gltf(&path, &bvh, &GltfOptions::default())?;
//! assert_eq!(&std::fs::read(&path)?[..4], b"glTF");
//!
//! // Nothing is written for what cannot be a glTF file.
//! let error = write_gltf(folder.path().join("dance.obj"), &bvh, &GltfOptions::default());
//! assert!(error.unwrap_err().to_string().ends_with("dance.obj: expected a .glb or .gltf file name"));
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```
#![warn(missing_docs)]

mod document;
mod error;
mod mesh;
mod rig;
mod units;

pub use error::{GltfError, Result};
pub use gltf_json;
pub use units::{HUMAN_HEIGHT_M, Unit, UnitGuess, guess_unit};

use base64::Engine;
use std::borrow::Cow;
use std::path::Path;

/// What to put in the file.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GltfOptions {
    /// Write the skinned body mesh (on by default); without it the file holds the skeleton
    /// and its animation alone.
    pub mesh: bool,
    /// glTF units (metres) per BVH file unit; 1 keeps the file's units.
    pub scale: f64,
}

impl Default for GltfOptions {
    fn default() -> GltfOptions {
        GltfOptions {
            mesh: true,
            scale: 1.0,
        }
    }
}

/// The two containers of glTF 2.0.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Format {
    /// `.glb`: a binary file holding the JSON and the buffer.
    Binary,
    /// `.gltf`: JSON, with the buffer embedded as a base64 `data:` URI.
    ///
    /// Embedded rather than a `.bin` file beside it: one file is replaced in one atomic
    /// rename, while a pair could be left half old, half new by a crash between the two, and
    /// `-o -` (standard output) could not carry a second file at all.
    Embedded,
}

impl Format {
    /// The format a path's extension names (`.glb` or `.gltf`, any case), if any.
    pub fn from_path(path: impl AsRef<Path>) -> Option<Format> {
        let extension = path.as_ref().extension()?.to_str()?.to_ascii_lowercase();
        match extension.as_str() {
            "glb" => Some(Format::Binary),
            "gltf" => Some(Format::Embedded),
            _ => None,
        }
    }
}

/// A glTF document: the JSON part and the binary buffer its accessors read.
#[derive(Debug, Clone)]
pub struct Document {
    /// The JSON document (nodes, skin, animation, mesh, accessors); its one buffer has no URI
    /// until written in a container.
    pub root: gltf_json::Root,
    /// The bytes of buffer 0.
    pub buffer: Vec<u8>,
}

impl Document {
    /// The document in `format`'s container.
    ///
    /// # Errors
    /// When serialising fails.
    pub fn to_bytes(&self, format: Format) -> Result<Vec<u8>> {
        match format {
            Format::Binary => self.to_glb(),
            Format::Embedded => self.to_embedded_json().map(String::into_bytes),
        }
    }

    /// The document as a GLB file: a JSON chunk and a binary chunk.
    ///
    /// # Errors
    /// When serialising fails.
    pub fn to_glb(&self) -> Result<Vec<u8>> {
        let json = self.root.to_vec()?;
        let glb = gltf::binary::Glb {
            header: gltf::binary::Header {
                magic: *b"glTF",
                version: 2,
                // `to_vec` computes the length itself.
                length: 0,
            },
            json: Cow::Owned(json),
            bin: Some(Cow::Borrowed(&self.buffer)),
        };
        glb.to_vec()
            .map_err(|error| GltfError::Glb(error.to_string()))
    }

    /// The document as a `.gltf` JSON text with the buffer embedded as a data URI.
    ///
    /// # Errors
    /// When serialising fails.
    pub fn to_embedded_json(&self) -> Result<String> {
        let mut root = self.root.clone();
        let encoded = base64::engine::general_purpose::STANDARD.encode(&self.buffer);
        if let Some(buffer) = root.buffers.first_mut() {
            buffer.uri = Some(format!("data:application/octet-stream;base64,{encoded}"));
        }
        Ok(root.to_string()?)
    }
}

/// The glTF document of `bvh`: see the [crate documentation](crate).
///
/// # Errors
/// A skeleton without joints, a motion without frames, a bad frame time or scale, a NaN or
/// infinite offset or channel value (named by frame, joint and channel), numbers beyond
/// `f32`, more than 65 535 joints, a buffer over 4 GiB.
pub fn to_gltf(bvh: &bvh::Bvh, options: &GltfOptions) -> Result<Document> {
    document::build(bvh, options)
}

/// Writes `bvh` as glTF to `path`, a `.glb` or a `.gltf` by its extension (see [`Format`]),
/// atomically: a reader sees the old file or the new one, and nothing is left on an error.
///
/// # Errors
/// As [`to_gltf`], an extension other than `.glb`/`.gltf`, and I/O errors (a missing folder,
/// no permission); each names `path`.
pub fn write_gltf(path: impl AsRef<Path>, bvh: &bvh::Bvh, options: &GltfOptions) -> Result<()> {
    let path = path.as_ref();
    let format = Format::from_path(path).ok_or_else(|| GltfError::Extension {
        path: path.to_path_buf(),
    })?;
    let in_file = |error: GltfError| GltfError::File {
        path: path.to_path_buf(),
        error: Box::new(error),
    };
    let bytes = to_gltf(bvh, options)
        .and_then(|document| document.to_bytes(format))
        .map_err(in_file)?;
    atomic_file::write_atomic(path, bytes).map_err(|error| GltfError::Io {
        path: path.to_path_buf(),
        error,
    })
}
