//! Atomic file writes: readers see the old file or the new one, never half of one (the
//! workspace's `atomic_file`: fsync, the replaced file's mode, no temporary file left on error).

use crate::DatasetError;
use std::path::Path;

/// Writes `bytes` to a temporary file beside `path`, then renames it over `path`.
pub(crate) fn write_atomically(path: &Path, bytes: &[u8]) -> Result<(), DatasetError> {
    atomic_file::write_atomic(path, bytes).map_err(|error| DatasetError::io(path, error))
}
