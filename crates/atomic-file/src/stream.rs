//! Targets that are not files to replace: a FIFO, a character device (`/dev/null`, a
//! terminal) or the name of an open descriptor (`/dev/stdout`). Renaming a temporary file over
//! one of them would put a regular file in its place (as root, `-o /dev/null` would replace
//! `/dev/null`) and a reader on the other end would get nothing: they are written into, as a
//! stream, instead. A folder, a socket or a block device is refused.

use std::fs::{File, OpenOptions};
use std::io;
use std::path::Path;

/// How a target is written.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Destination {
    /// Nothing there yet, or a regular file: a temporary file renamed over it.
    Replace,
    /// A FIFO, a character device or an open descriptor: opened ([`open_stream`]) and
    /// written into.
    Stream,
}

/// How `target` is to be written, without opening it; a folder, a socket or a block device
/// is an error saying what it is (the caller names the path).
pub(crate) fn destination(target: &Path) -> io::Result<Destination> {
    if descriptor_alias(target).is_some() {
        return Ok(Destination::Stream);
    }
    let metadata = match std::fs::metadata(target) {
        Ok(metadata) => metadata,
        // Nothing there (a dangling link included): a new file.
        Err(error) if error.kind() == io::ErrorKind::NotFound => return Ok(Destination::Replace),
        Err(error) => return Err(error),
    };
    match Kind::of(&metadata) {
        Kind::File => Ok(Destination::Replace),
        Kind::Stream => Ok(Destination::Stream),
        Kind::Refused(what) => Err(refused(what)),
    }
}

/// Opens the stream `target` ([`Destination::Stream`]) for writing: a copy of the descriptor
/// it names, or the FIFO or device itself.
pub(crate) fn open_stream(target: &Path) -> io::Result<File> {
    match open_descriptor_alias(target)? {
        Some(file) => Ok(file),
        None => open_device(target),
    }
}

/// What a path holds, as far as writing it goes.
enum Kind {
    File,
    Stream,
    Refused(&'static str),
}

impl Kind {
    #[cfg(unix)]
    fn of(metadata: &std::fs::Metadata) -> Kind {
        use std::os::unix::fs::FileTypeExt;
        let kind = metadata.file_type();
        if kind.is_file() {
            Kind::File
        } else if kind.is_fifo() || kind.is_char_device() {
            Kind::Stream
        } else if kind.is_dir() {
            Kind::Refused("a folder")
        } else if kind.is_socket() {
            Kind::Refused("a socket")
        } else if kind.is_block_device() {
            // A disk: writing a file's bytes over it is never what was meant.
            Kind::Refused("a block device")
        } else {
            Kind::Refused("neither a file, a FIFO nor a character device")
        }
    }

    #[cfg(not(unix))]
    fn of(metadata: &std::fs::Metadata) -> Kind {
        if metadata.is_dir() {
            Kind::Refused("a folder")
        } else {
            Kind::File
        }
    }
}

fn refused(what: &str) -> io::Error {
    let kind = if what == "a folder" {
        io::ErrorKind::IsADirectory
    } else {
        io::ErrorKind::InvalidInput
    };
    io::Error::new(
        kind,
        format!("it is {what}: only a file, a FIFO or a character device can be written"),
    )
}

/// Opens an existing FIFO or character device for writing (a FIFO waits for its reader, as
/// `cat > fifo` does), and checks that it still is one once open.
#[cfg(unix)]
fn open_device(target: &Path) -> io::Result<File> {
    use std::os::unix::fs::OpenOptionsExt;
    // No O_CREAT (it exists) and no O_TRUNC (meaningless for a stream); a terminal must not
    // become the controlling one.
    let file = OpenOptions::new()
        .write(true)
        .custom_flags(libc::O_NOCTTY)
        .open(target)?;
    match Kind::of(&file.metadata()?) {
        Kind::Stream => Ok(file),
        // Replaced between the look and the open.
        Kind::File => Err(io::Error::other(
            "it was replaced by a regular file while being opened",
        )),
        Kind::Refused(what) => Err(refused(what)),
    }
}

#[cfg(not(unix))]
fn open_device(target: &Path) -> io::Result<File> {
    OpenOptions::new().write(true).open(target)
}

/// The descriptor a path names, if it is one of the names of an open descriptor:
/// `/dev/stdout` (1), `/dev/stderr` (2), `/dev/fd/N` or `/proc/self/fd/N`. These are written
/// through a copy of the descriptor whatever it points at: a pipe, a socket, a terminal, or a
/// file the shell opened (`> out.bvh`, `>> log`, which only the descriptor's own offset and
/// flags write correctly), and never replaced, since the name belongs to the system.
#[cfg(unix)]
fn descriptor_alias(target: &Path) -> Option<i32> {
    let text = target.to_str()?;
    match text {
        "/dev/stdout" => Some(1),
        "/dev/stderr" => Some(2),
        _ => {
            let number = text
                .strip_prefix("/dev/fd/")
                .or_else(|| text.strip_prefix("/proc/self/fd/"))?;
            // Digits only: "+1" or " 1" name no descriptor.
            if number.is_empty() || !number.bytes().all(|b| b.is_ascii_digit()) {
                return None;
            }
            number.parse().ok()
        }
    }
}

#[cfg(not(unix))]
fn descriptor_alias(_target: &Path) -> Option<i32> {
    None
}

/// A writable copy of the descriptor `target` names (see [`descriptor_alias`]).
#[cfg(unix)]
fn open_descriptor_alias(target: &Path) -> io::Result<Option<File>> {
    let Some(descriptor) = descriptor_alias(target) else {
        return Ok(None);
    };
    let file = duplicate(descriptor)?;
    if file.metadata()?.is_dir() {
        return Err(refused("a folder"));
    }
    Ok(Some(file))
}

/// A new descriptor for what `descriptor` is open on (EBADF when it is not open).
#[cfg(unix)]
fn duplicate(descriptor: i32) -> io::Result<File> {
    use std::os::fd::FromRawFd;
    // SAFETY: F_DUPFD_CLOEXEC only reads its arguments; a descriptor that is not open makes
    // it fail with EBADF, and a new descriptor is returned otherwise.
    let copy = unsafe { libc::fcntl(descriptor, libc::F_DUPFD_CLOEXEC, 0) };
    if copy < 0 {
        return Err(io::Error::last_os_error());
    }
    // SAFETY: `copy` is a new open descriptor that nothing else owns.
    Ok(unsafe { File::from_raw_fd(copy) })
}

#[cfg(not(unix))]
fn open_descriptor_alias(_target: &Path) -> io::Result<Option<File>> {
    Ok(None)
}

/// Whether writing `target` writes this process's standard output: `/dev/stdout` and the
/// other names of descriptor 1, or the very file, pipe or terminal it is open on. A program
/// that writes its result there prints its messages to standard error instead.
pub fn is_standard_output(target: impl AsRef<Path>) -> bool {
    is_standard_output_at(target.as_ref())
}

#[cfg(unix)]
fn is_standard_output_at(target: &Path) -> bool {
    use std::os::unix::fs::MetadataExt;
    if descriptor_alias(target) == Some(1) {
        return true;
    }
    let Ok(metadata) = std::fs::metadata(target) else {
        return false;
    };
    // A closed standard output is nothing.
    let Ok(stdout) = duplicate(1) else {
        return false;
    };
    stdout
        .metadata()
        .is_ok_and(|own| (own.dev(), own.ino()) == (metadata.dev(), metadata.ino()))
}

#[cfg(not(unix))]
fn is_standard_output_at(_target: &Path) -> bool {
    false
}

#[cfg(all(test, unix))]
mod tests {
    use super::*;

    #[test]
    fn descriptor_names_are_recognised_exactly() {
        for (path, fd) in [
            ("/dev/stdout", Some(1)),
            ("/dev/stderr", Some(2)),
            ("/dev/fd/7", Some(7)),
            ("/proc/self/fd/12", Some(12)),
            ("/dev/fd/", None),
            ("/dev/fd/+1", None),
            ("/dev/fd/1/x", None),
            ("dev/stdout", None),
            ("/dev/stdout2", None),
            ("/tmp/stdout", None),
        ] {
            assert_eq!(descriptor_alias(Path::new(path)), fd, "{path}");
        }
    }

    #[test]
    fn a_descriptor_that_is_not_open_is_an_error() {
        let error = open_descriptor_alias(Path::new("/dev/fd/999999")).unwrap_err();
        assert_eq!(error.raw_os_error(), Some(libc::EBADF));
    }
}
