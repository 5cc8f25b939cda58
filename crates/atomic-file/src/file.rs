//! One file: [`AtomicFile`], [`write_atomic`] and [`write_atomic_with`].

use std::fs::File;
use std::io::{self, BufWriter, Write};
use std::path::{Path, PathBuf};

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
#[derive(Debug)]
pub struct AtomicFile {
    /// `None` only inside `commit` and `drop`.
    writer: Option<BufWriter<File>>,
    temp: PathBuf,
    target: PathBuf,
    committed: bool,
}

impl AtomicFile {
    /// Creates the temporary file for `target` (whose folder must exist).
    ///
    /// # Errors
    /// When `target` has no file name or the file cannot be created.
    pub fn create(target: impl AsRef<Path>) -> io::Result<AtomicFile> {
        AtomicFile::create_with_tail(target.as_ref(), "tmp".to_owned())
    }

    /// As [`AtomicFile::create`], with a temporary name that ends in the target's extension
    /// (`.out.mp4.4242.0.1f2e3d4c.tmp.mp4`), for programs that pick a format by it.
    ///
    /// # Errors
    /// As [`AtomicFile::create`].
    pub fn create_keeping_extension(target: impl AsRef<Path>) -> io::Result<AtomicFile> {
        let target = target.as_ref();
        let tail = match target.extension() {
            Some(extension) => format!("tmp.{}", extension.to_string_lossy()),
            None => "tmp".to_owned(),
        };
        AtomicFile::create_with_tail(target, tail)
    }

    fn create_with_tail(target: &Path, tail: String) -> io::Result<AtomicFile> {
        split(target)?;
        let (temp, file) = create_unique(target, &tail, create_new_file)?;
        Ok(AtomicFile {
            writer: Some(BufWriter::new(file)),
            temp,
            target: target.to_path_buf(),
            committed: false,
        })
    }

    /// The temporary file's path.
    #[must_use]
    pub fn temp_path(&self) -> &Path {
        &self.temp
    }

    /// The path the file becomes on commit.
    #[must_use]
    pub fn target(&self) -> &Path {
        &self.target
    }

    /// The buffered temporary file.
    pub fn writer(&mut self) -> &mut BufWriter<File> {
        self.writer
            .as_mut()
            .expect("the writer lives until commit or drop")
    }

    /// Flushes and syncs the temporary file, gives it the mode of the file it replaces (on
    /// Unix), renames it over the target and syncs the folder (best effort).
    ///
    /// # Errors
    /// When a step fails; the target is then untouched and the temporary file removed.
    pub fn commit(mut self) -> io::Result<()> {
        let mut writer = self
            .writer
            .take()
            .expect("the writer lives until commit or drop");
        let flushed = writer.flush();
        let (file, _) = writer.into_parts();
        flushed?;
        keep_mode(&file, &self.target)?;
        file.sync_all()?;
        // Closed before the rename (Windows renames no open file).
        drop(file);
        std::fs::rename(&self.temp, &self.target)?;
        self.committed = true;
        if let Ok((dir, _)) = split(&self.target) {
            sync_dir_best_effort(dir);
        }
        Ok(())
    }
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
        if !self.committed {
            // Best effort: the error that got us here matters more.
            let _ = std::fs::remove_file(&self.temp);
        }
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
