//! Finding the shared data for the integration tests.

use std::path::PathBuf;

/// The shared data folder (`CHOREO_DATA`, default `../shared/data` beside the checkout), or
/// `None` after printing why the test is skipped. In CI (`CI=true`) a missing folder fails.
pub fn shared_data(sub: &str) -> Option<PathBuf> {
    let root = std::env::var_os("CHOREO_DATA")
        .map(PathBuf::from)
        .unwrap_or_else(|| {
            PathBuf::from(concat!(env!("CARGO_MANIFEST_DIR"), "/../../../shared/data"))
        });
    let path = root.join(sub);
    if path.is_dir() {
        return Some(path);
    }
    if std::env::var("CI").is_ok_and(|ci| ci == "true") {
        panic!("{} is missing (set CHOREO_DATA)", path.display());
    }
    eprintln!("skipped: {} not found (set CHOREO_DATA)", path.display());
    None
}
