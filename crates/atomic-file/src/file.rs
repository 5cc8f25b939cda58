//! One file: [`AtomicFile`], [`write_atomic`] and [`write_atomic_with`].

use std::fs::File;
use std::io::{self, BufWriter, Write};
use std::path::{Path, PathBuf};

use crate::stale::{lock_temporary, remove_stale_temporaries};
use crate::stream::{Destination, destination, open_stream};
use crate::{create_new_file, create_unique, split, sync_dir_best_effort};

/// Writes `bytes` to `path` atomically (see the [crate] documentation for the guarantees).
///
/// # Errors
/// When the temporary file cannot be created, written, synced or renamed over `path`; the
/// target is then untouched and no temporary file is left.
pub fn write_atomic(path: impl AsRef<Path>, bytes: impl AsRef<[u8]>) -> io::Result<()> {
    let mut file = AtomicFile::create(path)?;
    file.writer().write_all(bytes.as_ref())?;
    file.commit()
}

/// Writes `path` atomically with what `write` writes into a buffered temporary file (flushed
/// afterwards: `write` need not flush).
///
/// # Errors
/// `write`'s error, or as [`write_atomic`]. If `write` fails or panics, the target is
/// untouched and the temporary file is removed.
pub fn write_atomic_with<F>(path: impl AsRef<Path>, write: F) -> io::Result<()>
where
    F: FnOnce(&mut BufWriter<File>) -> io::Result<()>,
{
    let mut file = AtomicFile::create(path)?;
    write(file.writer())?;
    file.commit()
}

/// A hidden temporary file beside a target that [`AtomicFile::commit`] renames over the
/// target; dropped uncommitted (an error, a panic), it is removed.
///
/// Write through [`AtomicFile::writer`] (or the `Write` impl), or let another program write
/// [`AtomicFile::temp_path`] in place (opening the path, not replacing it), then commit.
///
/// A target that is a stream (a FIFO, a character device, `/dev/stdout`: see the [crate]
/// documentation) is written into instead: [`AtomicFile::create`] writes it directly,
/// [`AtomicFile::create_keeping_extension`] stages the bytes in a temporary file of the
/// system's temporary folder (for a program that seeks in what it writes) and copies them into
/// the stream on commit.
#[derive(Debug)]
pub struct AtomicFile {
    /// `None` only inside `commit` and `drop`.
    writer: Option<BufWriter<File>>,
    target: PathBuf,
    how: How,
    committed: bool,
}

/// Where the bytes go before the target has them.
#[derive(Debug)]
enum How {
    /// A temporary file beside the target, renamed over it.
    Replace { temp: PathBuf },
    /// Straight into the target, a stream.
    Stream,
    /// A temporary file in the system's temporary folder, copied into the target, a stream,
    /// on commit (the stream is opened only then).
    Staged { temp: PathBuf },
}

impl AtomicFile {
    /// Creates the temporary file for `target` (whose folder must exist), or opens `target`
    /// when it is a stream.
    ///
    /// # Errors
    /// When `target` has no file name, is a folder, a socket or a block device, or the file
    /// cannot be created (or the stream opened).
    pub fn create(target: impl AsRef<Path>) -> io::Result<AtomicFile> {
        AtomicFile::create_with_tail(target.as_ref(), "tmp".to_owned(), false)
    }

    /// As [`AtomicFile::create`], with a temporary name that ends in the target's extension
    /// (`.out.mp4.4242.0.1f2e3d4c.tmp.mp4`), for programs that pick a format by it; a stream
    /// target gets a staged temporary file too.
    ///
    /// # Errors
    /// As [`AtomicFile::create`].
    pub fn create_keeping_extension(target: impl AsRef<Path>) -> io::Result<AtomicFile> {
        let target = target.as_ref();
        match target.extension() {
            Some(extension) => {
                AtomicFile::create_with_extension(target, &extension.to_string_lossy())
            }
            None => AtomicFile::create_with_tail(target, "tmp".to_owned(), true),
        }
    }

    /// As [`AtomicFile::create_keeping_extension`], with the temporary name ending in
    /// `.tmp.{extension}` whatever the target's. Also for a file that another program reads
    /// while it writes the target (the song ffmpeg muxes into a video: `.out.mp4.….tmp.mp3`),
    /// which is then never committed: it is one of the target's temporary files, removed when
    /// dropped, or by the next write of the target after a kill.
    ///
    /// # Errors
    /// As [`AtomicFile::create`].
    pub fn create_with_extension(
        target: impl AsRef<Path>,
        extension: &str,
    ) -> io::Result<AtomicFile> {
        AtomicFile::create_with_tail(target.as_ref(), format!("tmp.{extension}"), true)
    }

    fn create_with_tail(target: &Path, tail: String, stage: bool) -> io::Result<AtomicFile> {
        let (dir, name) = split(target)?;
        let (file, how) = match destination(target)? {
            Destination::Replace => {
                remove_stale_temporaries(dir, name);
                let (temp, file) = create_unique(target, &tail, create_locked_file)?;
                (file, How::Replace { temp })
            }
            Destination::Stream if stage => {
                // Beside `/dev/stdout` is no place for a file: the system's temporary folder.
                let staging = std::env::temp_dir();
                remove_stale_temporaries(&staging, name);
                let (temp, file) = create_unique(&staging.join(name), &tail, create_locked_file)?;
                (file, How::Staged { temp })
            }
            Destination::Stream => (open_stream(target)?, How::Stream),
        };
        Ok(AtomicFile {
            writer: Some(BufWriter::new(file)),
            target: target.to_path_buf(),
            how,
            committed: false,
        })
    }

    /// The temporary file's path; for a stream written directly, the target itself.
    #[must_use]
    pub fn temp_path(&self) -> &Path {
        match &self.how {
            How::Replace { temp } | How::Staged { temp, .. } => temp,
            How::Stream => &self.target,
        }
    }

    /// The path the file becomes on commit.
    #[must_use]
    pub fn target(&self) -> &Path {
        &self.target
    }

    /// Whether the target is a stream (a FIFO, a character device, an open descriptor),
    /// written into rather than replaced, and so not atomically.
    #[must_use]
    pub fn is_stream(&self) -> bool {
        !matches!(self.how, How::Replace { .. })
    }

    /// The buffered temporary file (or stream).
    pub fn writer(&mut self) -> &mut BufWriter<File> {
        self.writer
            .as_mut()
            .expect("the writer lives until commit or drop")
    }

    /// Flushes and syncs the temporary file, gives it the mode of the file it replaces (on
    /// Unix), renames it over the target and syncs the folder (best effort). A stream is
    /// flushed (a staged one first gets the staged bytes).
    ///
    /// # Errors
    /// When a step fails; the target is then untouched (a stream keeps what it was sent) and
    /// the temporary file removed.
    pub fn commit(mut self) -> io::Result<()> {
        let mut writer = self
            .writer
            .take()
            .expect("the writer lives until commit or drop");
        let flushed = writer.flush();
        let (file, _) = writer.into_parts();
        flushed?;
        match &mut self.how {
            How::Replace { temp } => {
                keep_mode(&file, &self.target)?;
                file.sync_all()?;
                rename_into_place(file, temp, &self.target)?;
                self.committed = true;
                if let Ok((dir, _)) = split(&self.target) {
                    sync_dir_best_effort(dir);
                }
            }
            How::Stream => self.committed = true,
            How::Staged { temp } => {
                drop(file);
                let mut stream = match destination(&self.target)? {
                    Destination::Stream => open_stream(&self.target)?,
                    Destination::Replace => {
                        return Err(io::Error::other(
                            "it was replaced by a regular file while being written",
                        ));
                    }
                };
                io::copy(&mut File::open(&*temp)?, &mut stream)?;
                stream.flush()?;
            }
        }
        Ok(())
    }
}

/// Renames the temporary file `temp` (open as `file`) over `target`.
fn rename_into_place(file: File, temp: &Path, target: &Path) -> io::Result<()> {
    // Unix: renamed while still open, so that its lock keeps it from being taken for a dead
    // writer's file up to the last moment. Windows renames no open file.
    #[cfg(not(unix))]
    drop(file);
    std::fs::rename(temp, target)?;
    #[cfg(unix)]
    drop(file);
    Ok(())
}

/// [`create_new_file`] with the writer's lock on it (best effort: a filesystem without
/// locks still takes the file, whose stale copy then stays after a kill).
fn create_locked_file(path: &Path) -> io::Result<File> {
    let file = create_new_file(path)?;
    let _ = lock_temporary(&file);
    Ok(file)
}

impl Write for AtomicFile {
    fn write(&mut self, buf: &[u8]) -> io::Result<usize> {
        self.writer().write(buf)
    }

    fn write_all(&mut self, buf: &[u8]) -> io::Result<()> {
        self.writer().write_all(buf)
    }

    fn flush(&mut self) -> io::Result<()> {
        self.writer().flush()
    }
}

impl Drop for AtomicFile {
    fn drop(&mut self) {
        if let Some(writer) = self.writer.take() {
            // Closed unflushed: the content is thrown away (and Windows deletes no open file).
            drop(writer.into_parts());
        }
        let temp = match &self.how {
            How::Replace { temp } if !self.committed => temp,
            // Staged bytes are removed whether they were copied or not.
            How::Staged { temp, .. } => temp,
            _ => return,
        };
        // Best effort: the error that got us here matters more.
        let _ = std::fs::remove_file(temp);
    }
}

/// Gives `file` the permission bits of the file at `target`, if there is one; a new file
/// keeps the mode the umask gave it.
#[cfg(unix)]
fn keep_mode(file: &File, target: &Path) -> io::Result<()> {
    use std::os::unix::fs::PermissionsExt;
    let Ok(replaced) = std::fs::metadata(target) else {
        return Ok(());
    };
    let wanted = replaced.permissions().mode() & 0o777;
    let current = file.metadata()?.permissions().mode() & 0o777;
    if wanted == current {
        return Ok(());
    }
    match file.set_permissions(std::fs::Permissions::from_mode(wanted)) {
        Ok(()) => Ok(()),
        // Filesystems without Unix modes (FAT, some network shares) refuse: that matters only
        // when the new file would be open to more people than the old one.
        Err(_) if current & !wanted == 0 => Ok(()),
        Err(error) => Err(error),
    }
}

#[cfg(not(unix))]
fn keep_mode(_file: &File, _target: &Path) -> io::Result<()> {
    Ok(())
}
