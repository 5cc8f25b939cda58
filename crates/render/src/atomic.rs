//! Writing files so that a reader never sees half of one: write a temporary file beside the
//! target, then rename it over the target.

use crate::error::{RenderError, Result};
use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};

/// A temporary file beside `path` that becomes `path` on [`Staged::commit`] and is removed
/// when dropped uncommitted.
pub(crate) struct Staged {
    temporary: PathBuf,
    target: PathBuf,
    committed: bool,
}

impl Staged {
    /// Reserves a temporary name beside `path` (same folder, so the rename is atomic), keeping
    /// the extension (ffmpeg picks its muxer by it).
    pub fn beside(path: &Path) -> Staged {
        let name = path
            .file_name()
            .map(|name| name.to_string_lossy().into_owned())
            .unwrap_or_default();
        let temporary = path.with_file_name(format!(".{}.{name}", std::process::id()));
        Staged {
            temporary,
            target: path.to_path_buf(),
            committed: false,
        }
    }

    /// The temporary path to write.
    pub fn path(&self) -> &Path {
        &self.temporary
    }

    /// Moves the finished temporary file onto the target.
    pub fn commit(mut self) -> Result<()> {
        std::fs::rename(&self.temporary, &self.target)
            .map_err(|source| RenderError::io(&self.target, source))?;
        self.committed = true;
        Ok(())
    }
}

impl Drop for Staged {
    fn drop(&mut self) {
        if !self.committed {
            // Best effort: the file may never have been created.
            let _ = std::fs::remove_file(&self.temporary);
        }
    }
}

/// Writes `path` atomically with the bytes `write` produces.
pub(crate) fn write_file(
    path: &Path,
    write: impl FnOnce(&mut BufWriter<File>) -> Result<()>,
) -> Result<()> {
    let staged = Staged::beside(path);
    let file = File::create(staged.path()).map_err(|source| RenderError::io(path, source))?;
    let mut writer = BufWriter::new(file);
    write(&mut writer)?;
    writer
        .flush()
        .map_err(|source| RenderError::io(path, source))?;
    staged.commit()
}
