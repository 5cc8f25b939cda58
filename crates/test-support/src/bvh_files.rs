//! Finding the shared BVH files (`$CHOREO_DATA/bvh`) from the bvh crate's integration tests.

use std::path::PathBuf;

/// `$CHOREO_DATA/bvh`, or `None` (after saying so) when the folder is absent outside CI.
///
/// # Panics
/// When the folder is missing and `CI=true`: CI must not skip these tests.
pub fn bvh_dir() -> Option<PathBuf> {
    crate::shared_path("the shared BVH files", "bvh")
}

/// Every `.bvh` file under `$CHOREO_DATA/bvh`, sorted; empty when the folder is absent.
pub fn all_bvh_files() -> Vec<PathBuf> {
    let Some(dir) = bvh_dir() else {
        return Vec::new();
    };
    let mut files = Vec::new();
    for flavour in std::fs::read_dir(&dir).expect("read the bvh folder") {
        let flavour = flavour.expect("list the bvh folder").path();
        if !flavour.is_dir() {
            continue;
        }
        for entry in std::fs::read_dir(&flavour).expect("read a flavour folder") {
            let path = entry.expect("list a flavour folder").path();
            if path.extension().is_some_and(|ext| ext == "bvh") {
                files.push(path);
            }
        }
    }
    files.sort();
    assert!(!files.is_empty(), "no .bvh files under {}", dir.display());
    files
}
