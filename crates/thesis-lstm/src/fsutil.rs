//! File access for model directories: crash-safe writes (through the `atomic-file` crate: a
//! reader sees the old file or the new one, never a torn one) and bounded reads of regular
//! files only.

use std::fs::{self, File};
use std::path::Path;

use crate::error::{Result, ThesisError};

/// Writes `bytes` to `path` atomically (the workspace's one atomic write).
pub(crate) fn write_atomic(path: &Path, bytes: &[u8]) -> Result<()> {
    atomic_file::write_atomic(path, bytes).map_err(|e| ThesisError::io(path, e))
}

/// Makes a directory's entries (new files, renames) durable.
pub(crate) fn sync_dir(dir: &Path) -> Result<()> {
    atomic_file::sync_dir(dir).map_err(|e| ThesisError::io(dir, e))
}

/// Flushes a file written by someone else (burnpack) to disk.
pub(crate) fn sync_file(path: &Path) -> Result<()> {
    atomic_file::sync_file(path).map_err(|e| ThesisError::io(path, e))
}

/// The largest file a model directory may hold: the thesis network's weights are 9.4 MB and
/// its optimizer state twice that; a model of 20x the thesis's width still fits.
pub(crate) const MAX_MODEL_FILE_BYTES: u64 = 1 << 30;

/// Reads a whole file of a model directory: regular files only (a FIFO would block, a device
/// never end) and at most [`MAX_MODEL_FILE_BYTES`], checked before opening.
pub(crate) fn read_bytes(path: &Path) -> Result<Vec<u8>> {
    let refuse = |message: String| {
        ThesisError::io(
            path,
            std::io::Error::new(std::io::ErrorKind::InvalidData, message),
        )
    };
    let metadata = fs::metadata(path).map_err(|e| ThesisError::io(path, e))?;
    if !metadata.is_file() {
        return Err(refuse("not a regular file".into()));
    }
    if metadata.len() > MAX_MODEL_FILE_BYTES {
        return Err(refuse(format!(
            "{} bytes, more than a model file may hold ({MAX_MODEL_FILE_BYTES})",
            metadata.len()
        )));
    }
    let mut bytes = Vec::new();
    File::open(path)
        .and_then(|file| {
            use std::io::Read;
            file.take(MAX_MODEL_FILE_BYTES + 1).read_to_end(&mut bytes)
        })
        .map_err(|e| ThesisError::io(path, e))?;
    Ok(bytes)
}

/// Reads a whole text file of a model directory ([`read_bytes`]), naming it on failure.
pub(crate) fn read_text(path: &Path) -> Result<String> {
    String::from_utf8(read_bytes(path)?).map_err(|_| {
        ThesisError::io(
            path,
            std::io::Error::new(std::io::ErrorKind::InvalidData, "not UTF-8 text"),
        )
    })
}

/// FNV-1a, 64 bits: enough to tell whether two files of a snapshot were written together.
pub(crate) fn fingerprint(bytes: &[u8]) -> String {
    let mut hash: u64 = 0xcbf2_9ce4_8422_2325;
    for &b in bytes {
        hash ^= u64::from(b);
        hash = hash.wrapping_mul(0x0000_0100_0000_01b3);
    }
    format!("{hash:016x}")
}
