//! Blender as an independent reader (`crates/gltf-export/tests/blender/world_positions.py`):
//! the world position of every bone's head at some frames, as Blender's own glTF and BVH
//! importers make of a file.
//!
//! The reader is, in this order: the Python named by `CHOREO_BLENDER_PYTHON` (one with the
//! `bpy` module, e.g. a venv after `pip install bpy`; bpy 5.0 wheels exist for Python 3.11
//! only), `blender` on the `PATH` (run as `blender -b --python`), or `python3` if it imports
//! `bpy`. Without any the check is skipped with a message, under `CI=true` too: Blender is not
//! in requirements-dev.txt (a 370 MB wheel for one Python version).
//!
//! Shared by `crates/gltf-export/tests` and the CLI's tests (test-support's feature `gltf`).

use bvh::rotations::DVec3;
use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::process::Command;
use std::sync::OnceLock;

fn script() -> PathBuf {
    crate::workspace_root().join("crates/gltf-export/tests/blender/world_positions.py")
}

/// Whether `python` imports `bpy`.
fn has_bpy(python: &str) -> bool {
    Command::new(python)
        .args(["-c", "import bpy"])
        .output()
        .is_ok_and(|output| output.status.success())
}

/// The command that runs the script, before its arguments.
fn command() -> Option<Vec<String>> {
    if let Ok(python) = std::env::var("CHOREO_BLENDER_PYTHON") {
        assert!(
            has_bpy(&python),
            "CHOREO_BLENDER_PYTHON={python} cannot import bpy"
        );
        return Some(vec![python]);
    }
    let blender = Command::new("blender")
        .args(["-b", "--version"])
        .output()
        .is_ok_and(|output| output.status.success());
    if blender {
        return Some(
            [
                "blender",
                "-b",
                "--factory-startup",
                "--python-exit-code",
                "1",
                "--python",
            ]
            .map(String::from)
            .to_vec(),
        );
    }
    has_bpy("python3").then(|| vec!["python3".to_string()])
}

/// The reader's command, found once per test process; `None` after a message saying why.
fn reader() -> Option<&'static [String]> {
    static READER: OnceLock<Option<Vec<String>>> = OnceLock::new();
    READER
        .get_or_init(|| {
            let found = command();
            if found.is_none() {
                eprintln!(
                    "skipped: Blender check: no bpy (set CHOREO_BLENDER_PYTHON to a Python \
                     with `pip install bpy`) and no blender on the PATH"
                );
            }
            found
        })
        .as_deref()
}

/// Whether a Blender reader is there.
pub fn available() -> bool {
    reader().is_some()
}

/// What Blender made of a file.
pub struct Blender {
    /// The armature's bones, in Blender's order.
    pub bones: Vec<String>,
    /// Per requested frame, every bone's head by name, in the file's Y-up frame.
    pub positions: Vec<HashMap<String, DVec3>>,
}

/// Imports `file` (.glb, .gltf or .bvh) with Blender's importer at a scene rate of `fps` and
/// samples it at `frames`.
///
/// # Panics
/// Without a reader ([`available`]), or when Blender fails.
pub fn load(file: &Path, fps: f64, frames: &[usize]) -> Blender {
    let reader = reader().expect("a Blender reader");
    let mut command = Command::new(&reader[0]);
    command.args(&reader[1..]).arg(script());
    if reader.len() > 1 {
        // `blender ... --python SCRIPT -- ARGS`.
        command.arg("--");
    }
    let output = command
        .arg(file)
        .arg(fps.to_string())
        .args(frames.iter().map(usize::to_string))
        .output()
        .expect("run Blender");
    assert!(
        output.status.success(),
        "Blender failed on {}: {}",
        file.display(),
        String::from_utf8_lossy(&output.stderr)
    );
    // `blender` prints its banner on standard output before the script's JSON.
    let stdout = String::from_utf8_lossy(&output.stdout);
    let json = &stdout[stdout.find("{\"bones\"").expect("the script's JSON")..];
    let json: serde_json::Value = serde_json::from_str(json.trim()).expect("JSON");
    let point = |p: &serde_json::Value| {
        let n = |i: usize| p[i].as_f64().expect("a number");
        DVec3::new(n(0), n(1), n(2))
    };
    Blender {
        bones: json["bones"]
            .as_array()
            .unwrap()
            .iter()
            .map(|b| b.as_str().unwrap().to_string())
            .collect(),
        positions: json["frames"]
            .as_array()
            .unwrap()
            .iter()
            .map(|frame| {
                frame["positions"]
                    .as_object()
                    .unwrap()
                    .iter()
                    .map(|(name, p)| (name.clone(), point(p)))
                    .collect()
            })
            .collect(),
    }
}
