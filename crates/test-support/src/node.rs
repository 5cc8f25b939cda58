//! The independent JavaScript readers the tests run with Node (three.js's `BVHLoader` and
//! `GLTFLoader`): installing a script folder's packages once, and running one of its scripts
//! on a file, read back as JSON.
//!
//! Needs `node` and `npm` (`npm ci` runs in the folder when `node_modules` lacks the package);
//! without them a check is skipped with a message, unless `CI=true`.

use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::process::Command;
use std::sync::Mutex;

/// Whether `program --version` runs.
fn runs(program: &str) -> bool {
    Command::new(program)
        .arg("--version")
        .output()
        .is_ok_and(|output| output.status.success())
}

/// Whether Node and the npm package `package` are there for the scripts in `js_dir`,
/// installing the folder's packages at most once per test process (tests run in parallel, and
/// two installs into one folder break each other); `false` after [`crate::skip`] says why.
pub fn available(js_dir: &Path, package: &str) -> bool {
    static INSTALLED: Mutex<Option<HashMap<PathBuf, bool>>> = Mutex::new(None);
    let mut installed = INSTALLED.lock().unwrap_or_else(|e| e.into_inner());
    *installed
        .get_or_insert_with(HashMap::new)
        .entry(js_dir.to_path_buf())
        .or_insert_with(|| install(js_dir, package))
}

fn install(js_dir: &Path, package: &str) -> bool {
    let check = format!("{package} check");
    if !runs("node") {
        crate::skip(&check, "node not found (it needs Node 20 and npm)");
        return false;
    }
    if js_dir
        .join("node_modules")
        .join(package)
        .join("package.json")
        .is_file()
    {
        return true;
    }
    if !runs("npm") {
        crate::skip(&check, "npm not found");
        return false;
    }
    let status = Command::new("npm")
        .args(["ci", "--no-audit", "--no-fund"])
        .current_dir(js_dir)
        .status()
        .expect("run npm ci");
    assert!(status.success(), "npm ci in {} failed", js_dir.display());
    true
}

/// Runs `node SCRIPT FILE FRAMES...` and gives what it printed as JSON. The loaders report
/// problems with `console.warn`/`console.error` but carry on, so a clean load is silent: any
/// output on standard error fails.
pub fn run_json(script: &Path, file: &Path, frames: &[usize]) -> serde_json::Value {
    let output = Command::new("node")
        .arg(script)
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
    assert!(
        output.stderr.is_empty(),
        "three.js complained about {}: {}",
        file.display(),
        String::from_utf8_lossy(&output.stderr)
    );
    serde_json::from_slice(&output.stdout).expect("node printed JSON")
}
