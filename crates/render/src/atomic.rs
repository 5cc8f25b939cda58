//! Writing files so that a reader never sees half of one: the workspace's `atomic_file` (a
//! temporary file beside the target, fsynced and renamed over it, removed on any error).

use crate::error::{RenderError, Result};
use atomic_file::AtomicFile;
use std::fs::File;
use std::io::BufWriter;
use std::path::Path;

/// Writes `path` atomically with the bytes `write` produces.
pub(crate) fn write_file(
    path: &Path,
    write: impl FnOnce(&mut BufWriter<File>) -> Result<()>,
) -> Result<()> {
    let io = |source| RenderError::io(path, source);
    let mut file = AtomicFile::create(path).map_err(io)?;
    write(file.writer())?;
    file.commit().map_err(io)
}
