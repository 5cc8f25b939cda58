//! [`FolderLock`]: one writer at a time for a whole folder.

use std::fs::File;
use std::io;
use std::path::Path;

/// An exclusive lock on a folder, held until dropped: a second [`FolderLock::try_lock`] of the
/// same folder, from this process or another, fails while it lives. Two `choreo train` runs
/// into one model directory would otherwise both write it and each replace the other's model.
///
/// On Unix it is an `flock` of the folder itself: nothing is written into the folder, and
/// the kernel releases the lock when its holder exits, however it ends (no stale lock file
/// after a kill). Elsewhere it locks nothing.
#[derive(Debug)]
pub struct FolderLock {
    // Holds the lock while open.
    _folder: File,
}

impl FolderLock {
    /// Locks the existing folder `dir` without waiting.
    ///
    /// # Errors
    /// [`io::ErrorKind::WouldBlock`] when another holder has the lock; the error of opening
    /// `dir` (not found, not a folder, ...) otherwise.
    pub fn try_lock(dir: impl AsRef<Path>) -> io::Result<FolderLock> {
        let dir = dir.as_ref();
        if !std::fs::metadata(dir)?.is_dir() {
            return Err(io::Error::new(
                io::ErrorKind::NotADirectory,
                "it is not a folder",
            ));
        }
        let folder = File::open(dir)?;
        lock(&folder)?;
        Ok(FolderLock { _folder: folder })
    }
}

#[cfg(unix)]
fn lock(folder: &File) -> io::Result<()> {
    use std::os::fd::AsRawFd;
    // SAFETY: flock only reads the descriptor, which `folder` keeps open.
    if unsafe { libc::flock(folder.as_raw_fd(), libc::LOCK_EX | libc::LOCK_NB) } == 0 {
        return Ok(());
    }
    let error = io::Error::last_os_error();
    if error.kind() == io::ErrorKind::WouldBlock {
        return Err(io::Error::new(
            io::ErrorKind::WouldBlock,
            "another process is writing it (it holds the folder's lock)",
        ));
    }
    Err(error)
}

#[cfg(not(unix))]
fn lock(_folder: &File) -> io::Result<()> {
    Ok(())
}
