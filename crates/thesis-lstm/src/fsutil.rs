//! File access for model directories: crash-safe writes (through the `atomic-file` crate: a
//! reader sees the old file or the new one, never a torn one) and the bounded reads of
//! `thesis-files`, with this crate's error.

use std::path::Path;

use crate::error::{Result, ThesisError};

/// Writes `bytes` to `path` atomically (the workspace's one atomic write).
pub(crate) fn write_atomic(path: &Path, bytes: &[u8]) -> Result<()> {
    atomic_file::write_atomic(path, bytes).map_err(|e| ThesisError::io(path, e))
}

/// Reads a whole file of a model directory (regular files of bounded size only).
pub(crate) fn read_bytes(path: &Path) -> Result<Vec<u8>> {
    Ok(thesis_files::read_bytes(path)?)
}

/// Reads a whole text file of a model directory ([`read_bytes`]), naming it on failure.
pub(crate) fn read_text(path: &Path) -> Result<String> {
    Ok(thesis_files::read_text(path)?)
}
