//! Temporary files that a killed process left behind (a `render` killed while encoding leaves
//! `.o.gif.4242.0.1f2e3d4c.tmp`, tens of MB): the next write of the same target removes them.
//!
//! A temporary file is removed only when nobody can still be writing it: its writer holds an
//! exclusive `flock` on it from creation to rename (the kernel drops the lock when the process
//! dies, however it dies), and the process id in its name is not running. The lock protects
//! writers in other PID namespaces (containers sharing a folder), the process check the
//! instant between a writer creating its file and locking it. Unix only; elsewhere nothing is
//! cleaned up.

use std::ffi::OsStr;
use std::fs::File;
use std::io;
use std::path::Path;

/// Takes the writer's lock on a temporary file it just created.
#[cfg(unix)]
pub(crate) fn lock_temporary(file: &File) -> io::Result<()> {
    use std::os::fd::AsRawFd;
    // SAFETY: flock only reads the descriptor, which `file` keeps open.
    if unsafe { libc::flock(file.as_raw_fd(), libc::LOCK_EX | libc::LOCK_NB) } == 0 {
        Ok(())
    } else {
        Err(io::Error::last_os_error())
    }
}

#[cfg(not(unix))]
pub(crate) fn lock_temporary(_file: &File) -> io::Result<()> {
    Ok(())
}

/// Removes the temporary files of `name` in `dir` whose writers are gone (best effort: a
/// folder that cannot be read, or a file that cannot be removed, is left as it is).
pub(crate) fn remove_stale_temporaries(dir: &Path, name: &OsStr) {
    let Ok(entries) = std::fs::read_dir(dir) else {
        return;
    };
    let prefix = crate::temp_prefix(name);
    for entry in entries.flatten() {
        let file_name = entry.file_name();
        let Some(pid) = file_name
            .to_str()
            .and_then(|text| text.strip_prefix(&prefix))
            .and_then(writer_pid)
        else {
            continue;
        };
        if pid != std::process::id() && !process_is_running(pid) {
            remove_if_unlocked(&entry.path());
        }
    }
}

/// The process id in the rest of a temporary name after `.{name}.`:
/// `{pid}.{counter}.{8 hex digits}.tmp`, optionally followed by `.{extension}`.
fn writer_pid(rest: &str) -> Option<u32> {
    let mut parts = rest.splitn(5, '.');
    let pid = parts.next()?;
    let counter = parts.next()?;
    let random = parts.next()?;
    let tmp = parts.next()?;
    let digits = |s: &str| !s.is_empty() && s.bytes().all(|b| b.is_ascii_digit());
    let hex = random.len() == 8 && random.bytes().all(|b| b.is_ascii_hexdigit());
    if !(digits(pid) && digits(counter) && hex && tmp == "tmp") {
        return None;
    }
    pid.parse().ok()
}

#[cfg(unix)]
fn process_is_running(pid: u32) -> bool {
    let Ok(pid) = libc::pid_t::try_from(pid) else {
        return false;
    };
    // SAFETY: signal 0 only checks that the process exists and may be signalled.
    if unsafe { libc::kill(pid, 0) } == 0 {
        return true;
    }
    // EPERM: it runs, as another user.
    io::Error::last_os_error().raw_os_error() != Some(libc::ESRCH)
}

#[cfg(not(unix))]
fn process_is_running(_pid: u32) -> bool {
    true
}

/// Removes the regular file at `path` if no writer holds its lock.
#[cfg(unix)]
fn remove_if_unlocked(path: &Path) {
    use std::os::fd::AsRawFd;
    use std::os::unix::fs::OpenOptionsExt;
    // Non-blocking and without following a link: a FIFO or a link planted under such a name
    // is neither waited on nor followed.
    let Ok(file) = std::fs::OpenOptions::new()
        .read(true)
        .custom_flags(libc::O_NONBLOCK | libc::O_NOFOLLOW)
        .open(path)
    else {
        return;
    };
    if !file.metadata().is_ok_and(|m| m.is_file()) {
        return;
    }
    // SAFETY: flock only reads the descriptor, which `file` keeps open.
    if unsafe { libc::flock(file.as_raw_fd(), libc::LOCK_EX | libc::LOCK_NB) } == 0 {
        let _ = std::fs::remove_file(path);
    }
}

#[cfg(not(unix))]
fn remove_if_unlocked(_path: &Path) {}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn only_temporary_names_give_a_process_id() {
        assert_eq!(writer_pid("4242.0.1f2e3d4c.tmp"), Some(4242));
        assert_eq!(writer_pid("4242.17.1f2e3d4c.tmp.mp4"), Some(4242));
        for other in [
            "4242.0.1f2e3d4c.tmpx",
            "4242.0.1f2e3d4.tmp",
            "4242.0.1f2e3d4g.tmp",
            "x.0.1f2e3d4c.tmp",
            "4242..1f2e3d4c.tmp",
            "4242.0.1f2e3d4c.old",
            "4242.0.1f2e3d4c",
            "",
        ] {
            assert_eq!(writer_pid(other), None, "{other}");
        }
    }

    #[cfg(unix)]
    #[test]
    fn this_process_runs_and_a_reaped_child_does_not() {
        assert!(process_is_running(std::process::id()));
        let mut child = std::process::Command::new("true").spawn().unwrap();
        let pid = child.id();
        child.wait().unwrap();
        assert!(!process_is_running(pid));
    }
}
