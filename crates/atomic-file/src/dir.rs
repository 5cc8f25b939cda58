//! A whole folder: [`AtomicDir`].

use std::fs::{self, File};
use std::io::{self, Write};
use std::path::{Component, Path, PathBuf};

use crate::{create_new_file, create_unique, split, sync_dir, sync_dir_best_effort, sync_file};

/// A hidden temporary folder beside a target folder, filled by the caller and renamed into
/// place whole by [`AtomicDir::commit`] (replacing what is there) or
/// [`AtomicDir::commit_new`] (only where nothing is); dropped uncommitted (an error, a panic),
/// it is removed with everything in it.
///
/// Fill it with [`AtomicDir::write_file`] and [`AtomicDir::create_file`], or by any means
/// under [`AtomicDir::path`] (a library that takes a path): committing syncs every file and
/// folder in it first.
#[derive(Debug)]
pub struct AtomicDir {
    temp: PathBuf,
    target: PathBuf,
    committed: bool,
}

impl AtomicDir {
    /// Creates the temporary folder for `target` (whose parent must exist), mode `0o777`
    /// less the umask on Unix.
    ///
    /// # Errors
    /// When `target` has no file name or the folder cannot be created.
    pub fn create(target: impl AsRef<Path>) -> io::Result<AtomicDir> {
        let target = target.as_ref();
        let (temp, ()) = create_unique(target, "tmp", |path| {
            let mut builder = fs::DirBuilder::new();
            #[cfg(unix)]
            std::os::unix::fs::DirBuilderExt::mode(&mut builder, 0o777);
            builder.create(path)
        })?;
        Ok(AtomicDir {
            temp,
            target: target.to_path_buf(),
            committed: false,
        })
    }

    /// The temporary folder to fill.
    #[must_use]
    pub fn path(&self) -> &Path {
        &self.temp
    }

    /// The path the folder becomes on commit.
    #[must_use]
    pub fn target(&self) -> &Path {
        &self.target
    }

    /// Writes the file `relative` (a relative path without `..`; missing folders are made)
    /// inside the temporary folder.
    ///
    /// # Errors
    /// When the path is not inside the folder, the file exists already or cannot be written.
    pub fn write_file(
        &self,
        relative: impl AsRef<Path>,
        bytes: impl AsRef<[u8]>,
    ) -> io::Result<()> {
        self.create_file(relative)?.write_all(bytes.as_ref())
    }

    /// Creates the file `relative` inside the temporary folder, as [`AtomicDir::write_file`],
    /// for writing in pieces (wrap it in a `BufWriter` for small ones).
    ///
    /// # Errors
    /// As [`AtomicDir::write_file`].
    pub fn create_file(&self, relative: impl AsRef<Path>) -> io::Result<File> {
        let relative = relative.as_ref();
        let inside = relative.components().next().is_some()
            && relative
                .components()
                .all(|component| matches!(component, Component::Normal(_)));
        if !inside {
            return Err(io::Error::new(
                io::ErrorKind::InvalidInput,
                format!("{} is not a path inside the folder", relative.display()),
            ));
        }
        let path = self.temp.join(relative);
        if let Some(parent) = path.parent() {
            fs::create_dir_all(parent)?;
        }
        create_new_file(&path)
    }

    /// Syncs everything in the temporary folder and renames it over the target, replacing
    /// whatever is there: on Linux the two are swapped in one step (`renameat2` with
    /// `RENAME_EXCHANGE`), so that the target path always names a whole folder; elsewhere (or
    /// on a filesystem without the swap) the old folder is first renamed aside, and put back
    /// if the new one cannot take its place. The replaced folder's permission bits are kept
    /// (Unix) and the old folder is removed (best effort).
    ///
    /// # Errors
    /// When a step fails; the target is then untouched and the temporary folder removed.
    pub fn commit(mut self) -> io::Result<()> {
        sync_tree(&self.temp)?;
        let replaced = match fs::symlink_metadata(&self.target) {
            Err(error) if error.kind() == io::ErrorKind::NotFound => None,
            Err(error) => return Err(error),
            Ok(metadata) => Some(metadata),
        };
        let Some(replaced) = replaced else {
            return self.rename_into_place();
        };
        keep_dir_mode(&self.temp, &replaced)?;
        if exchange(&self.temp, &self.target)? {
            self.committed = true;
            // The temporary name holds the old folder now.
            let _ = remove_any(&self.temp);
        } else {
            let aside = replace_in_two_steps(&self.temp, &self.target)?;
            self.committed = true;
            let _ = remove_any(&aside);
        }
        if let Ok((dir, _)) = split(&self.target) {
            sync_dir_best_effort(dir);
        }
        Ok(())
    }

    /// Syncs everything in the temporary folder and renames it to the target, which must not
    /// exist (an empty folder there may be replaced).
    ///
    /// # Errors
    /// [`io::ErrorKind::AlreadyExists`] when something is at the target, or when a step
    /// fails; the target is then untouched and the temporary folder removed.
    pub fn commit_new(mut self) -> io::Result<()> {
        sync_tree(&self.temp)?;
        if fs::symlink_metadata(&self.target).is_ok() {
            return Err(io::Error::new(
                io::ErrorKind::AlreadyExists,
                "the folder exists already",
            ));
        }
        self.rename_into_place()
    }

    fn rename_into_place(&mut self) -> io::Result<()> {
        fs::rename(&self.temp, &self.target)?;
        self.committed = true;
        if let Ok((dir, _)) = split(&self.target) {
            sync_dir_best_effort(dir);
        }
        Ok(())
    }
}

impl Drop for AtomicDir {
    fn drop(&mut self) {
        if !self.committed {
            // Best effort: the error that got us here matters more.
            let _ = fs::remove_dir_all(&self.temp);
        }
    }
}

/// Renames `target` aside and `temp` into its place (putting `target` back if that fails);
/// returns where the old `target` is now.
fn replace_in_two_steps(temp: &Path, target: &Path) -> io::Result<PathBuf> {
    let (aside, ()) = create_unique(target, "old", |path| {
        if fs::symlink_metadata(path).is_ok() {
            return Err(io::ErrorKind::AlreadyExists.into());
        }
        fs::rename(target, path)
    })?;
    if let Err(error) = fs::rename(temp, target) {
        let _ = fs::rename(&aside, target);
        return Err(error);
    }
    Ok(aside)
}

/// Syncs every file and folder under `dir`, folders after what they hold; symbolic links are
/// not followed.
fn sync_tree(dir: &Path) -> io::Result<()> {
    for entry in fs::read_dir(dir)? {
        let entry = entry?;
        let kind = entry.file_type()?;
        if kind.is_dir() {
            sync_tree(&entry.path())?;
        } else if kind.is_file() {
            sync_file(entry.path())?;
        }
    }
    sync_dir(dir)
}

/// Removes a folder with what it holds, or a file or link.
fn remove_any(path: &Path) -> io::Result<()> {
    if fs::symlink_metadata(path)?.is_dir() {
        fs::remove_dir_all(path)
    } else {
        fs::remove_file(path)
    }
}

/// Gives the folder `temp` the permission bits of the folder it replaces (Unix).
#[cfg(unix)]
fn keep_dir_mode(temp: &Path, replaced: &fs::Metadata) -> io::Result<()> {
    use std::os::unix::fs::PermissionsExt;
    if !replaced.is_dir() {
        return Ok(());
    }
    let wanted = replaced.permissions().mode() & 0o777;
    let current = fs::metadata(temp)?.permissions().mode() & 0o777;
    if wanted == current {
        return Ok(());
    }
    match fs::set_permissions(temp, fs::Permissions::from_mode(wanted)) {
        Ok(()) => Ok(()),
        // Filesystems without Unix modes refuse; see `keep_mode` of a file.
        Err(_) if current & !wanted == 0 => Ok(()),
        Err(error) => Err(error),
    }
}

#[cfg(not(unix))]
fn keep_dir_mode(_temp: &Path, _replaced: &fs::Metadata) -> io::Result<()> {
    Ok(())
}

/// Swaps `a` and `b` in one step; `Ok(false)` when the kernel or filesystem cannot.
#[cfg(target_os = "linux")]
fn exchange(a: &Path, b: &Path) -> io::Result<bool> {
    use std::ffi::CString;
    use std::os::unix::ffi::OsStrExt;
    let a = CString::new(a.as_os_str().as_bytes())?;
    let b = CString::new(b.as_os_str().as_bytes())?;
    // SAFETY: both paths are NUL-terminated strings that outlive the call, which only reads
    // them; the raw syscall needs no glibc 2.28.
    let result = unsafe {
        libc::syscall(
            libc::SYS_renameat2,
            libc::c_long::from(libc::AT_FDCWD),
            a.as_ptr(),
            libc::c_long::from(libc::AT_FDCWD),
            b.as_ptr(),
            libc::c_long::from(libc::RENAME_EXCHANGE),
        )
    };
    if result == 0 {
        return Ok(true);
    }
    let error = io::Error::last_os_error();
    match error.raw_os_error() {
        // No such syscall (old kernel, a sandbox), or a filesystem without the flag.
        Some(libc::ENOSYS | libc::EINVAL | libc::EOPNOTSUPP | libc::EPERM) => Ok(false),
        _ => Err(error),
    }
}

#[cfg(not(target_os = "linux"))]
fn exchange(_a: &Path, _b: &Path) -> io::Result<bool> {
    Ok(false)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn folder_with(path: &Path, file: &str) {
        fs::create_dir(path).unwrap();
        fs::write(path.join(file), file).unwrap();
    }

    #[test]
    fn exchange_swaps_two_folders_where_it_can() {
        let dir = tempfile::tempdir().unwrap();
        let (a, b) = (dir.path().join("a"), dir.path().join("b"));
        folder_with(&a, "in-a");
        folder_with(&b, "in-b");
        if exchange(&a, &b).unwrap() {
            assert!(a.join("in-b").exists() && b.join("in-a").exists());
        } else {
            assert!(a.join("in-a").exists() && b.join("in-b").exists());
        }
        let error = exchange(&a, &dir.path().join("missing")).map(|_| ());
        assert!(error.is_err() || cfg!(not(target_os = "linux")));
    }

    #[test]
    fn two_steps_replace_a_folder_and_put_it_back_on_failure() {
        let dir = tempfile::tempdir().unwrap();
        let (temp, target) = (dir.path().join(".new"), dir.path().join("lib"));
        folder_with(&temp, "new");
        folder_with(&target, "old");
        let aside = replace_in_two_steps(&temp, &target).unwrap();
        assert!(target.join("new").exists() && aside.join("old").exists());
        assert!(!temp.exists());
        // A temporary folder that is gone cannot take the target's place: the old one stays.
        let error = replace_in_two_steps(&dir.path().join(".gone"), &target).unwrap_err();
        assert_eq!(error.kind(), io::ErrorKind::NotFound);
        assert!(target.join("new").exists());
    }
}
