//! Music + dance data sets for choreo: the `dataset.toml` manifest, a loader that pairs every
//! motion frame with the audio features of exactly the same moment, and importers: of the
//! Dance-with-Melody data (point positions turned into BVH rotations), and of folders of BVH +
//! song pairs of any skeleton ([`bvh_pairs`], retargeted on import).
//!
//! A data set is a folder in one of two layouts (design §5): **stem pairs** (`name.bvh` beside
//! `name.{wav,mp3,flac,ogg}`, motion frame 0 heard at 0 s) or a **manifest** (`dataset.toml`
//! listing `[[pair]]` tables with `motion`, `audio`, `audio_offset_s` and an optional `split`).
//!
//! ```
//! use dataset::{Manifest, ManifestPair, Split, split_by_style};
//!
//! // A fixed split: one sequence of each style with two or more is held out.
//! let sequences = [("a1", "a"), ("a2", "a"), ("b1", "b")];
//! let splits = split_by_style(&sequences, 1);
//! assert_eq!(splits, [Split::Train, Split::Val, Split::Train]);
//!
//! let manifest = Manifest {
//!     pairs: vec![ManifestPair {
//!         motion: "a2.bvh".into(),
//!         audio: "a2.mp3".into(),
//!         audio_offset_s: 1.32,
//!         split: Some(splits[1]),
//!         style: Some("waltz".into()),
//!     }],
//! };
//! assert!(manifest.to_toml().contains("audio_offset_s = 1.32"));
//! ```
#![warn(missing_docs)]

mod atomic;
pub mod bvh_pairs;
mod cache;
pub mod dance_with_melody;
mod error;
mod loader;
mod manifest;
mod source;
mod split;
mod subset;

pub use dance_with_melody::style_from_name;
pub use error::DatasetError;
pub use loader::{DataSet, LENGTH_MISMATCH_S, LoadOptions, LoadedPair, PairSource, load_pair};
pub use manifest::{MANIFEST_FILE, Manifest, ManifestPair};
pub use source::{
    FileKind, MAX_AUDIO_BYTES, MAX_BVH_BYTES, MAX_CACHE_BYTES, MAX_JSON_BYTES, MAX_MANIFEST_BYTES,
    check_file, read_motion,
};
pub use split::{ParseSplitError, Split, split_by_style};
pub use subset::write_subset;
