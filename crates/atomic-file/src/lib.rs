//! Crash-safe writes of files and folders, one implementation for the whole workspace.
//!
//! A reader (or the next run after a crash or a kill) sees the old file or the new one, never
//! half of one:
//!
//! - the new content goes into a hidden temporary file in the target's own folder (so the
//!   rename is atomic), named from the target, the process id, a per-process counter and a
//!   random number (`.out.bvh.4242.0.1f2e3d4c.tmp`), created with `create_new`: it never
//!   follows or clobbers an existing file, and concurrent writers never share one;
//! - on Unix a new file gets mode `0o666` less the umask, like any file a program creates;
//!   a file that replaces another takes the replaced file's permission bits (`0o777`);
//! - the file is flushed and `fsync`ed, renamed over the target, and the folder is `fsync`ed
//!   (best effort) so that the rename survives a power cut;
//! - on any error, a writer that fails or panics included, the temporary file is removed and
//!   the target is untouched; a process killed outright leaves its temporary file, which the
//!   next write of the same target removes (on Unix: a writer holds an `flock` on its file
//!   until the rename, which the kernel drops when it dies, and a file is removed only when
//!   unlocked and its process id is not running).
//!
//! Only a regular file (or nothing) at the target is replaced. An existing FIFO or character
//! device (`/dev/null`, a terminal), and a name of an open descriptor (`/dev/stdout`,
//! `/dev/stderr`, `/dev/fd/N`, `/proc/self/fd/N`), is written into as a stream, so that
//! `choreo dance song.mp3 -o /dev/stdout | tool` works and `-o /dev/null` leaves `/dev/null`
//! alone; such a write is not atomic (a reader sees the bytes as they come). A folder, a socket
//! or a block device is refused.
//!
//! [`write_atomic`] writes bytes, [`write_atomic_with`] runs a streaming writer, and
//! [`AtomicFile`] is the same with the caller's own error type, or for a program (ffmpeg)
//! that writes the temporary path itself. [`AtomicDir`] does the same for a whole folder, and
//! [`FolderLock`] keeps a second writer out of one.
//!
//! Errors are plain [`std::io::Error`]s that do not name the path: callers wrap them.

#![warn(missing_docs)]

mod dir;
mod file;
mod lock;
mod stale;
mod stream;

pub use dir::AtomicDir;
pub use file::{AtomicFile, write_atomic, write_atomic_with};
pub use lock::FolderLock;
pub use stream::is_standard_output;

use std::ffi::OsStr;
use std::fs::{File, OpenOptions};
use std::hash::BuildHasher;
use std::io;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};

/// Makes a folder's entries (new files, renames) durable: `fsync` of the folder on Unix, a
/// no-op elsewhere.
///
/// # Errors
/// When the folder cannot be opened or synced.
pub fn sync_dir(dir: impl AsRef<Path>) -> io::Result<()> {
    #[cfg(unix)]
    {
        File::open(dir.as_ref())?.sync_all()
    }
    #[cfg(not(unix))]
    {
        let _ = dir;
        Ok(())
    }
}

/// Flushes a file written by someone else (a library that only takes a path) to disk.
///
/// # Errors
/// When the file cannot be opened or synced.
pub fn sync_file(path: impl AsRef<Path>) -> io::Result<()> {
    #[cfg(unix)]
    let file = File::open(path.as_ref())?;
    // Windows flushes only handles open for writing.
    #[cfg(not(unix))]
    let file = OpenOptions::new().write(true).open(path.as_ref())?;
    file.sync_all()
}

/// [`sync_dir`] where a failure changes nothing for the caller (the data is written and
/// renamed already; some filesystems refuse to sync a folder).
fn sync_dir_best_effort(dir: &Path) {
    let _ = sync_dir(dir);
}

/// The folder holding `target` (`.` for a bare name) and its file name.
fn split(target: &Path) -> io::Result<(&Path, &OsStr)> {
    let name = target.file_name().ok_or_else(|| {
        io::Error::new(
            io::ErrorKind::InvalidInput,
            "the path has no file name to write",
        )
    })?;
    let dir = match target.parent() {
        Some(parent) if !parent.as_os_str().is_empty() => parent,
        _ => Path::new("."),
    };
    Ok((dir, name))
}

/// Bytes of the target's name kept in a temporary name: a name may have 255 bytes in all.
const NAME_BYTES: usize = 128;

/// How many taken temporary names to step over before giving up.
const NAME_TRIES: u32 = 64;

/// The start of every temporary name of `name`: `.{name}.`, the name cut to [`NAME_BYTES`].
fn temp_prefix(name: &OsStr) -> String {
    let name = name.to_string_lossy();
    let mut end = name.len().min(NAME_BYTES);
    while !name.is_char_boundary(end) {
        end -= 1;
    }
    format!(".{}.", &name[..end])
}

/// A hidden name beside `name`, unique to this call: `.{name}.{pid}.{counter}.{random}.{tail}`.
fn temp_name(name: &OsStr, tail: &str) -> String {
    static COUNTER: AtomicU64 = AtomicU64::new(0);
    let counter = COUNTER.fetch_add(1, Ordering::Relaxed);
    let nanos = std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map_or(0, |d| d.as_nanos());
    // `RandomState` is seeded from the OS: another process with a recycled pid (a container
    // restarted, a PID namespace) still picks other names.
    let random = std::hash::RandomState::new().hash_one((nanos, counter));
    format!(
        "{}{}.{counter}.{:08x}.{tail}",
        temp_prefix(name),
        std::process::id(),
        random as u32
    )
}

/// Runs `create` on fresh temporary names beside `target` until one is not taken.
fn create_unique<T>(
    target: &Path,
    tail: &str,
    mut create: impl FnMut(&Path) -> io::Result<T>,
) -> io::Result<(PathBuf, T)> {
    let (dir, name) = split(target)?;
    let mut tries = 0;
    loop {
        let path = dir.join(temp_name(name, tail));
        match create(&path) {
            Ok(made) => return Ok((path, made)),
            Err(error) if error.kind() == io::ErrorKind::AlreadyExists && tries < NAME_TRIES => {
                tries += 1;
            }
            Err(error) => return Err(error),
        }
    }
}

/// Creates a file that must not exist yet, mode `0o666` less the umask on Unix.
fn create_new_file(path: &Path) -> io::Result<File> {
    let mut options = OpenOptions::new();
    options.write(true).create_new(true);
    #[cfg(unix)]
    std::os::unix::fs::OpenOptionsExt::mode(&mut options, 0o666);
    options.open(path)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn temp_names_are_hidden_unique_and_short_enough() {
        let long = "é".repeat(200);
        let a = temp_name(OsStr::new(&long), "tmp");
        let b = temp_name(OsStr::new(&long), "tmp");
        assert_ne!(a, b);
        assert!(a.starts_with('.') && a.ends_with(".tmp"), "{a}");
        assert!(a.len() < 200, "{} bytes", a.len());
        let short = temp_name(OsStr::new("out.bvh"), "tmp");
        let pid = std::process::id().to_string();
        assert!(short.starts_with(&format!(".out.bvh.{pid}.")), "{short}");
    }

    #[test]
    fn taken_names_are_stepped_over_a_bounded_number_of_times() {
        let mut calls = 0;
        let (path, ()) = create_unique(Path::new("dir/out.bvh"), "tmp", |_| {
            calls += 1;
            if calls < 4 {
                Err(io::ErrorKind::AlreadyExists.into())
            } else {
                Ok(())
            }
        })
        .unwrap();
        assert_eq!(calls, 4);
        assert_eq!(path.parent(), Some(Path::new("dir")));
        let error = create_unique(Path::new("out.bvh"), "tmp", |_| {
            Err::<(), _>(io::ErrorKind::AlreadyExists.into())
        })
        .unwrap_err();
        assert_eq!(error.kind(), io::ErrorKind::AlreadyExists);
    }

    #[test]
    fn a_bare_name_lives_in_the_current_folder() {
        let (dir, name) = split(Path::new("out.bvh")).unwrap();
        assert_eq!((dir, name), (Path::new("."), OsStr::new("out.bvh")));
        let error = split(Path::new("/")).unwrap_err();
        assert_eq!(error.kind(), io::ErrorKind::InvalidInput);
    }
}
