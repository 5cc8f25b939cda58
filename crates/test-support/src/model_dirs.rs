//! Model folders with a fault, for the tests of how errors reach the user.

use std::path::{Path, PathBuf};

/// A copy of the built-in thesis network in a folder of its own, whose `skeleton.bvh` has a
/// word where an OFFSET number belongs.
pub struct BrokenSkeleton {
    /// The model folder (its `MODEL` pointer and `snapshots/builtin/`).
    pub model: PathBuf,
    /// The broken `skeleton.bvh`.
    pub skeleton: PathBuf,
    /// The broken line, 1-based.
    pub line: usize,
}

/// Writes [`BrokenSkeleton`] into `dir/model`.
///
/// # Panics
/// When the built-in model cannot be read or the copy written.
pub fn thesis_model_with_a_broken_skeleton(dir: &Path) -> BrokenSkeleton {
    let builtin = crate::workspace_root().join("models/builtin");
    let model = dir.join("model");
    let snapshot = model.join("snapshots/builtin");
    std::fs::create_dir_all(&snapshot).unwrap();
    for entry in std::fs::read_dir(builtin.join("snapshots/builtin")).unwrap() {
        let entry = entry.unwrap();
        std::fs::copy(entry.path(), snapshot.join(entry.file_name())).unwrap();
    }
    std::fs::copy(builtin.join("MODEL"), model.join("MODEL")).unwrap();
    let skeleton = snapshot.join("skeleton.bvh");
    let text = std::fs::read_to_string(&skeleton).unwrap();
    let broken = text
        .lines()
        .position(|line| line.trim_start().starts_with("OFFSET"))
        .expect("the skeleton has an OFFSET");
    let lines: Vec<&str> = text
        .lines()
        .enumerate()
        .map(|(k, line)| {
            if k == broken {
                "\tOFFSET 0.0 zero 0.0"
            } else {
                line
            }
        })
        .collect();
    std::fs::write(&skeleton, lines.join("\n") + "\n").unwrap();
    BrokenSkeleton {
        model,
        skeleton,
        line: broken + 1,
    }
}
