//! three.js's `GLTFLoader`, run by Node (`crates/gltf-export/tests/js/world_positions.mjs`):
//! the world position of every glTF node at some frames, as three.js plays the animation.
//!
//! Needs `node` and `npm` (`npm ci` runs in `tests/js` when `node_modules` is missing);
//! without them the check is skipped with a message, unless `CI=true`.
//!
//! Shared by `crates/gltf-export/tests` and the CLI's `tests/cli_gltf.rs` (test-support's feature `gltf`).

use bvh::rotations::DVec3;
use std::path::{Path, PathBuf};

fn js_dir() -> PathBuf {
    crate::workspace_root().join("crates/gltf-export/tests/js")
}

/// Whether Node and the `three` package are there (installed once per test process);
/// `false` after [`crate::skip`] says why.
pub fn available() -> bool {
    crate::node::available(&js_dir(), "three")
}

/// What three.js made of a file.
pub struct ThreeJs {
    /// The keyframe times of the first track.
    pub times: Vec<f64>,
    /// Per glTF node: three.js's (sanitised) name and whether it became a bone.
    pub nodes: Vec<(String, bool)>,
    /// How many skinned meshes the scene holds.
    pub skinned_meshes: usize,
    /// Per requested frame, every node's world position.
    pub positions: Vec<Vec<DVec3>>,
}

/// Runs the loader on `file` at `frames`.
pub fn load(file: &Path, frames: &[usize]) -> ThreeJs {
    let json = crate::node::run_json(&js_dir().join("world_positions.mjs"), file, frames);
    let number = |value: &serde_json::Value| value.as_f64().expect("a number");
    ThreeJs {
        times: json["times"]
            .as_array()
            .unwrap()
            .iter()
            .map(number)
            .collect(),
        nodes: json["nodes"]
            .as_array()
            .unwrap()
            .iter()
            .map(|node| {
                (
                    node["name"].as_str().unwrap().to_string(),
                    node["isBone"].as_bool().unwrap(),
                )
            })
            .collect(),
        skinned_meshes: json["skinnedMeshes"].as_u64().unwrap() as usize,
        positions: json["frames"]
            .as_array()
            .unwrap()
            .iter()
            .map(|frame| {
                frame["positions"]
                    .as_array()
                    .unwrap()
                    .iter()
                    .map(|p| DVec3::new(number(&p[0]), number(&p[1]), number(&p[2])))
                    .collect()
            })
            .collect(),
    }
}
