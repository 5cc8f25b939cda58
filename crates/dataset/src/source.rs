//! Opening the files a data set names, defensively: a `dataset.toml` or a Dance-with-Melody
//! folder may name anything, and `/dev/zero`, `/dev/urandom` or a named pipe would make a plain
//! `read` hang or fill memory. Every file is checked by its metadata *before* it is opened
//! (opening a FIFO blocks until a writer appears), must be a regular file (symbolic links are
//! followed, so a link to a regular file is fine and a link to a device is not), and may be at
//! most a size cap for its kind. The handle is checked again after opening and reads stop at
//! the cap, so a file swapped or grown in between still cannot exhaust memory.
//!
//! Errors name the file and never quote its content: a non-BVH file such as `/etc/passwd` is
//! reported as "not a BVH file", not with its first line.

use crate::DatasetError;
use bvh::Bvh;
use std::fs::{File, Metadata};
use std::io::Read;
use std::path::Path;

const MIB: u64 = 1 << 20;

/// The largest BVH file read: 512 MiB. A BVH frame is about 10 bytes per channel, so this is
/// an hour of 120 fps capture of 40 joints (4 hours at the importer's 25 fps and 17 joints),
/// far beyond any dance; parsing holds the text and the values (~2x the file) in memory.
pub const MAX_BVH_BYTES: u64 = 512 * MIB;

/// The largest song read: 1 GiB, an hour and a half of 16-bit 48 kHz stereo WAV (a compressed
/// song of that size would be days long). Songs are decoded as a stream, so this bounds the
/// time spent on a wrong file rather than the memory.
pub const MAX_AUDIO_BYTES: u64 = 1024 * MIB;

/// The largest JSON file read (`config.json`, `skeletons.json`): 64 MiB. `skeletons.json`
/// takes about 1.5 kB per frame (23 points and a centre as decimal text), so this is over an
/// hour of 25 fps motion; the largest of the Dance-with-Melody data is 2.8 MB. Parsed, it
/// takes about as much memory again.
pub const MAX_JSON_BYTES: u64 = 64 * MIB;

/// The largest `dataset.toml` read: 16 MiB, about 50 000 `[[pair]]` tables of absolute paths.
pub const MAX_MANIFEST_BYTES: u64 = 16 * MIB;

/// The largest feature cache entry read: 1 GiB, the `stft755` rows of about 100 hours of
/// motion at 26 fps (an entry is 4 bytes per value); anything larger is not one of ours.
pub const MAX_CACHE_BYTES: u64 = 1024 * MIB;

/// What a file of a data set is expected to be; decides its size cap and how errors name it.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FileKind {
    /// A BVH motion file, at most [`MAX_BVH_BYTES`].
    Motion,
    /// A song, at most [`MAX_AUDIO_BYTES`]; must not be empty.
    Audio,
    /// A JSON file of the Dance-with-Melody layout, at most [`MAX_JSON_BYTES`].
    Json,
    /// A `dataset.toml`, at most [`MAX_MANIFEST_BYTES`].
    Manifest,
    /// A feature cache entry, at most [`MAX_CACHE_BYTES`].
    Cache,
}

impl FileKind {
    /// The size cap of this kind, in bytes.
    pub const fn max_bytes(self) -> u64 {
        match self {
            FileKind::Motion => MAX_BVH_BYTES,
            FileKind::Audio => MAX_AUDIO_BYTES,
            FileKind::Json => MAX_JSON_BYTES,
            FileKind::Manifest => MAX_MANIFEST_BYTES,
            FileKind::Cache => MAX_CACHE_BYTES,
        }
    }

    /// How an error names what was expected.
    fn describe(self) -> &'static str {
        match self {
            FileKind::Motion => "a BVH file",
            FileKind::Audio => "an audio file",
            FileKind::Json => "a JSON file",
            FileKind::Manifest => "a dataset.toml file",
            FileKind::Cache => "a feature cache entry",
        }
    }
}

fn format_error(path: &Path, expected: String) -> DatasetError {
    DatasetError::Format {
        path: path.to_path_buf(),
        expected,
    }
}

/// What a non-regular file is, for an error.
fn file_type_name(metadata: &Metadata) -> &'static str {
    let file_type = metadata.file_type();
    if file_type.is_dir() {
        return "a directory";
    }
    #[cfg(unix)]
    {
        use std::os::unix::fs::FileTypeExt;
        if file_type.is_fifo() {
            return "a named pipe (FIFO)";
        }
        if file_type.is_char_device() {
            return "a character device";
        }
        if file_type.is_block_device() {
            return "a block device";
        }
        if file_type.is_socket() {
            return "a socket";
        }
    }
    "something that is not a regular file"
}

/// Size as an error shows it: MiB with a decimal, and the exact bytes.
fn size_text(bytes: u64) -> String {
    format!("{:.1} MiB ({bytes} bytes)", bytes as f64 / MIB as f64)
}

/// Checks metadata (of an opened handle or of a path) against `kind`; returns the size.
fn check_metadata(path: &Path, metadata: &Metadata, kind: FileKind) -> Result<u64, DatasetError> {
    if !metadata.is_file() {
        return Err(format_error(
            path,
            format!(
                "a regular file ({}), found {}",
                kind.describe(),
                file_type_name(metadata)
            ),
        ));
    }
    let size = metadata.len();
    if size > kind.max_bytes() {
        return Err(format_error(
            path,
            format!(
                "{} of at most {}, found {}",
                kind.describe(),
                size_text(kind.max_bytes()),
                size_text(size)
            ),
        ));
    }
    Ok(size)
}

/// Checks, without opening it, that `path` is a regular file (following symbolic links) of at
/// most `kind`'s size cap, and for audio not empty; returns its size in bytes.
///
/// # Errors
/// [`DatasetError::Io`] when it does not exist or cannot be looked at,
/// [`DatasetError::Format`] for a directory, device, FIFO or socket, or a file over the cap.
pub fn check_file(path: &Path, kind: FileKind) -> Result<u64, DatasetError> {
    let metadata = std::fs::metadata(path).map_err(|error| DatasetError::io(path, error))?;
    let size = check_metadata(path, &metadata, kind)?;
    if size == 0 && kind == FileKind::Audio {
        return Err(format_error(
            path,
            "an audio file (WAV, MP3, FLAC or OGG/Vorbis), found an empty file (0 bytes)".into(),
        ));
    }
    Ok(size)
}

/// [`check_file`], but a file that does not exist or is empty passes (its reader reports it
/// when it is read): what [`crate::DataSet::open`] checks of every pair.
pub(crate) fn check_if_present(path: &Path, kind: FileKind) -> Result<(), DatasetError> {
    match std::fs::metadata(path) {
        Ok(metadata) => check_metadata(path, &metadata, kind).map(|_| ()),
        Err(error) if error.kind() == std::io::ErrorKind::NotFound => Ok(()),
        Err(error) => Err(DatasetError::io(path, error)),
    }
}

/// Opens `path` after [`check_file`], and checks the opened handle again (it may have been
/// replaced in between). Read it through [`capped`].
pub(crate) fn open_file(path: &Path, kind: FileKind) -> Result<File, DatasetError> {
    check_file(path, kind)?;
    let file = File::open(path).map_err(|error| DatasetError::io(path, error))?;
    let metadata = file
        .metadata()
        .map_err(|error| DatasetError::io(path, error))?;
    check_metadata(path, &metadata, kind)?;
    Ok(file)
}

/// A reader of `file` that ends at `kind`'s cap plus one byte, so that growth past the cap is
/// seen by [`read_file`] and cannot fill memory.
pub(crate) fn capped(file: File, kind: FileKind) -> std::io::Take<File> {
    file.take(kind.max_bytes() + 1)
}

/// The whole content of the regular file `path`, at most `kind`'s cap.
pub(crate) fn read_file(path: &Path, kind: FileKind) -> Result<Vec<u8>, DatasetError> {
    let file = open_file(path, kind)?;
    let mut bytes = Vec::new();
    capped(file, kind)
        .read_to_end(&mut bytes)
        .map_err(|error| DatasetError::io(path, error))?;
    if bytes.len() as u64 > kind.max_bytes() {
        return Err(format_error(
            path,
            format!(
                "{} of at most {}, found a file that grew past it while read",
                kind.describe(),
                size_text(kind.max_bytes())
            ),
        ));
    }
    Ok(bytes)
}

/// [`read_file`] as UTF-8 text; an error says so without quoting the content.
pub(crate) fn read_text(path: &Path, kind: FileKind) -> Result<String, DatasetError> {
    String::from_utf8(read_file(path, kind)?).map_err(|error| {
        format_error(
            path,
            format!(
                "{} of UTF-8 text, found a byte that is not UTF-8 at offset {}",
                kind.describe(),
                error.utf8_error().valid_up_to()
            ),
        )
    })
}

/// The most characters of a parser's message shown in an error: parsers quote the offending
/// value (`invalid type: string "..."`), which may be a whole line of someone else's file.
const MAX_MESSAGE_CHARS: usize = 100;

/// `message` cut to [`MAX_MESSAGE_CHARS`] characters (with `...`), keeping a trailing
/// ` at line L column C` of serde_json.
pub(crate) fn shortened(message: &str) -> String {
    let (text, position) = match message.rfind(" at line ") {
        Some(at) => message.split_at(at),
        None => (message, ""),
    };
    match text.char_indices().nth(MAX_MESSAGE_CHARS) {
        Some((cut, _)) => format!("{}...{position}", &text[..cut]),
        None => message.to_string(),
    }
}

/// Bytes of a BVH file's start looked at before parsing: enough for a byte order mark, blank
/// lines and `HIERARCHY`.
const BVH_SNIFF_BYTES: u64 = 4096;

/// Reads the BVH file `path`: a regular file of at most [`MAX_BVH_BYTES`] whose first word is
/// `HIERARCHY`, then parsed by [`Bvh::from_path`].
///
/// A file that does not start like a BVH file (a password file, a song, random bytes) is an
/// error that does not quote any of its content.
///
/// # Errors
/// Those of [`check_file`], [`DatasetError::Format`] for a file that is not BVH, and
/// [`DatasetError::Bvh`] (naming the file) for a BVH file that does not parse.
pub fn read_motion(path: &Path) -> Result<Bvh, DatasetError> {
    let file = open_file(path, FileKind::Motion)?;
    let mut start = Vec::new();
    file.take(BVH_SNIFF_BYTES)
        .read_to_end(&mut start)
        .map_err(|error| DatasetError::io(path, error))?;
    if let Some(found) = not_bvh(&start) {
        return Err(format_error(
            path,
            format!("a BVH file starting with HIERARCHY, found {found}"),
        ));
    }
    // The bvh crate reads the file again (a few MB: cheap), so that its errors name the file
    // and the line; the checks above bound what it can be.
    Ok(Bvh::from_path(path)?)
}

/// `Some(description)` when `start` (a file's first bytes) is not the start of a BVH file;
/// `None` when it is, or when it is only blank so far (the parser decides).
fn not_bvh(start: &[u8]) -> Option<&'static str> {
    let text = start.strip_prefix("\u{feff}".as_bytes()).unwrap_or(start);
    let word_start = text.iter().position(|b| !b.is_ascii_whitespace())?;
    let rest = &text[word_start..];
    let word_len = rest
        .iter()
        .position(|b| b.is_ascii_whitespace())
        .unwrap_or(rest.len());
    let word = &rest[..word_len];
    if word.eq_ignore_ascii_case(b"HIERARCHY") {
        return None;
    }
    // A start of HIERARCHY cut by the end of the sniffed bytes (or of a tiny file): the parser
    // decides, and can only quote a part of HIERARCHY.
    let cut = word_start + word_len == text.len();
    if cut && word_len < 9 && word.eq_ignore_ascii_case(&b"HIERARCHY"[..word_len]) {
        return None;
    }
    if std::str::from_utf8(word).is_err() || word.iter().any(|b| b.is_ascii_control()) {
        Some("binary data (not text)")
    } else {
        Some("other text (not a BVH file)")
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bvh_sniffing_accepts_hierarchy_and_names_nothing_else() {
        assert_eq!(not_bvh(b"HIERARCHY\nROOT Hips"), None);
        assert_eq!(not_bvh(b"\xef\xbb\xbf  \r\nhierarchy\n"), None);
        assert_eq!(not_bvh(b"   "), None);
        assert_eq!(not_bvh(b"HIER"), None, "cut short: the parser decides");
        assert_eq!(
            not_bvh(b"root:x:0:0:root:/root:/bin/bash\n"),
            Some("other text (not a BVH file)")
        );
        assert_eq!(not_bvh(b"\x00\x01\xff"), Some("binary data (not text)"));
    }

    #[test]
    fn long_parser_messages_are_cut_keeping_the_position() {
        let long = format!("invalid type: string \"{}\", expected u64", "x".repeat(300));
        let short = shortened(&format!("{long} at line 1 column 320"));
        assert!(short.ends_with("... at line 1 column 320"), "{short}");
        assert!(short.len() < 130, "{short}");
        assert_eq!(shortened("expected value"), "expected value");
    }

    #[test]
    fn a_directory_and_an_oversize_file_are_refused_by_metadata() {
        let dir = tempfile::tempdir().unwrap();
        let error = check_file(dir.path(), FileKind::Json)
            .unwrap_err()
            .to_string();
        assert!(error.contains("found a directory"), "{error}");
        let big = dir.path().join("big.json");
        File::create(&big)
            .unwrap()
            .set_len(MAX_JSON_BYTES + 1)
            .unwrap();
        let error = check_file(&big, FileKind::Json).unwrap_err().to_string();
        assert!(error.contains("of at most 64.0 MiB"), "{error}");
        assert!(error.contains("big.json"), "{error}");
    }
}
