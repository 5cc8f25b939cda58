//! Bounded reads of a model directory's files: regular files only (a FIFO would block, a device
//! never end) and at most [`MAX_MODEL_FILE_BYTES`], checked on the file as opened (without
//! waiting: a FIFO opens at once and is refused).

use std::fs::{self, File};
use std::io::{ErrorKind, Read};
use std::path::Path;

use crate::error::FileError;

/// The largest file a model directory may hold: the thesis network's weights are 9.4 MB and
/// its optimizer state twice that; a model of 20x the thesis's width still fits.
pub const MAX_MODEL_FILE_BYTES: u64 = 1 << 30;

/// Reads a whole file of a model directory.
pub fn read_bytes(path: &Path) -> Result<Vec<u8>, FileError> {
    let io = |source: std::io::Error| FileError::Io {
        path: path.to_path_buf(),
        source,
    };
    let refuse = |message: String| io(std::io::Error::new(ErrorKind::InvalidData, message));
    let file = open_without_waiting(path).map_err(io)?;
    // The file as opened, not as it was named a moment before.
    let metadata = file.metadata().map_err(io)?;
    if !metadata.is_file() {
        return Err(refuse("not a regular file".into()));
    }
    let too_large = |bytes: u64| {
        refuse(format!(
            "{bytes} bytes, more than a model file may hold ({MAX_MODEL_FILE_BYTES})"
        ))
    };
    if metadata.len() > MAX_MODEL_FILE_BYTES {
        return Err(too_large(metadata.len()));
    }
    let mut bytes = Vec::new();
    file.take(MAX_MODEL_FILE_BYTES + 1)
        .read_to_end(&mut bytes)
        .map_err(io)?;
    // It grew while being read.
    if bytes.len() as u64 > MAX_MODEL_FILE_BYTES {
        return Err(too_large(bytes.len() as u64));
    }
    Ok(bytes)
}

/// Opens `path` for reading without waiting: a FIFO opens at once (no writer is awaited), and
/// is then refused as not a regular file; on a regular file the flag changes nothing.
fn open_without_waiting(path: &Path) -> std::io::Result<File> {
    let mut options = fs::OpenOptions::new();
    options.read(true);
    #[cfg(unix)]
    std::os::unix::fs::OpenOptionsExt::custom_flags(&mut options, libc::O_NONBLOCK);
    options.open(path)
}

/// Reads a whole text file of a model directory ([`read_bytes`]), naming it on failure.
pub fn read_text(path: &Path) -> Result<String, FileError> {
    String::from_utf8(read_bytes(path)?).map_err(|_| FileError::Io {
        path: path.to_path_buf(),
        source: std::io::Error::new(ErrorKind::InvalidData, "not UTF-8 text"),
    })
}

/// FNV-1a, 64 bits, as 16 hex digits: enough to tell whether two files of a snapshot were
/// written together (the built-in model's own files are checked with SHA-256 elsewhere).
pub fn fingerprint(bytes: &[u8]) -> String {
    let mut hash: u64 = 0xcbf2_9ce4_8422_2325;
    for &b in bytes {
        hash ^= u64::from(b);
        hash = hash.wrapping_mul(0x0000_0100_0000_01b3);
    }
    format!("{hash:016x}")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fingerprint_is_fnv1a_64() {
        // The published FNV-1a test vectors.
        assert_eq!(fingerprint(b""), "cbf29ce484222325");
        assert_eq!(fingerprint(b"a"), "af63dc4c8601ec8c");
        assert_eq!(fingerprint(b"foobar"), "85944171f73967e8");
    }

    #[test]
    fn only_regular_files_are_read() {
        let dir = std::env::temp_dir().join(format!("thesis-files-read-{}", std::process::id()));
        fs::create_dir_all(&dir).unwrap();
        let error = read_bytes(&dir).unwrap_err();
        assert!(error.to_string().contains("not a regular file"), "{error}");
        let missing = dir.join("missing.toml");
        let error = read_text(&missing).unwrap_err();
        assert!(
            matches!(&error, FileError::Io { path, source } if path == &missing && source.kind() == ErrorKind::NotFound),
            "{error:?}"
        );
        let binary = dir.join("binary");
        fs::write(&binary, [0xff, 0xfe]).unwrap();
        assert!(
            read_text(&binary)
                .unwrap_err()
                .to_string()
                .contains("not UTF-8")
        );
        fs::remove_dir_all(&dir).unwrap();
    }
}
