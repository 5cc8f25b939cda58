//! three.js's `GLTFLoader`, run by Node (`crates/gltf-export/tests/js/world_positions.mjs`):
//! the world position of every glTF node at some frames, as three.js plays the animation.
//!
//! Needs `node` and `npm` (`npm ci` runs in `tests/js` when `node_modules` is missing);
//! without them the check is skipped with a message, unless `CI=true`.
//!
//! Shared by `crates/gltf-export/tests` and the CLI's `tests/cli_gltf.rs` (test-support's feature `gltf`).

use bvh::rotations::DVec3;
use std::path::{Path, PathBuf};
use std::process::Command;
use std::sync::OnceLock;

fn js_dir() -> PathBuf {
    crate::workspace_root().join("crates/gltf-export/tests/js")
}

fn runs(program: &str) -> bool {
    Command::new(program)
        .arg("--version")
        .output()
        .is_ok_and(|output| output.status.success())
}

/// Whether Node and the `three` package are there (installing it once per test process:
/// two installs into one folder at once break each other); `false` after [`crate::skip`]
/// says why.
pub fn available() -> bool {
    static AVAILABLE: OnceLock<bool> = OnceLock::new();
    *AVAILABLE.get_or_init(install)
}

fn install() -> bool {
    if !runs("node") {
        crate::skip(
            "three.js check",
            "node not found (it needs Node 20 and npm)",
        );
        return false;
    }
    if js_dir().join("node_modules/three/package.json").is_file() {
        return true;
    }
    if !runs("npm") {
        crate::skip("three.js check", "npm not found");
        return false;
    }
    let status = Command::new("npm")
        .args(["ci", "--no-audit", "--no-fund"])
        .current_dir(js_dir())
        .status()
        .expect("run npm ci");
    assert!(status.success(), "npm ci in {} failed", js_dir().display());
    true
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
    let output = Command::new("node")
        .arg(js_dir().join("world_positions.mjs"))
        .arg(file)
        .args(frames.iter().map(usize::to_string))
        .output()
        .expect("run node");
    assert!(
        output.status.success(),
        "node failed on {}: {}",
        file.display(),
        String::from_utf8_lossy(&output.stderr)
    );
    // GLTFLoader reports problems with console.warn/error but carries on; a clean load is
    // silent.
    assert!(
        output.stderr.is_empty(),
        "three.js complained about {}: {}",
        file.display(),
        String::from_utf8_lossy(&output.stderr)
    );
    let json: serde_json::Value = serde_json::from_slice(&output.stdout).expect("JSON");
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
