//! The built-in model, trained on the Dance-with-Melody training split (see
//! `models/builtin/TRAINING.md`) and embedded in the binary, so that dancing needs no training.

use std::path::{Path, PathBuf};

use crate::error::{ModelError, Result};
use thesis_lstm::ThesisNetwork;

/// Name of the built-in model's snapshot inside `models/builtin/snapshots/`.
const SNAPSHOT: &str = "builtin";

macro_rules! snapshot_file {
    ($name:literal) => {
        (
            $name,
            include_bytes!(concat!(
                env!("CARGO_MANIFEST_DIR"),
                "/../../models/builtin/snapshots/builtin/",
                $name
            ))
            .as_slice(),
        )
    };
}

/// The files of the built-in model's snapshot.
const FILES: [(&str, &[u8]); 6] = [
    snapshot_file!("config.toml"),
    snapshot_file!("normaliser.json"),
    snapshot_file!("skeleton.bvh"),
    snapshot_file!("weights.bpk"),
    snapshot_file!("progress.json"),
    snapshot_file!("manifest.json"),
];

/// The built-in thesis network on the default device.
///
/// burn reads weights lazily from their file, so the embedded files are unpacked into a model
/// directory of the user's own cache ([`cache_root`]: created 0700, refused when another user
/// owns it or others may write to it) and loaded from there with [`ThesisNetwork::load`]. An
/// existing copy is used only when every file holds exactly the embedded bytes; anything else
/// (a planted model, a half-written copy, a `MODEL` pointer elsewhere) is replaced.
pub(crate) fn thesis_network() -> Result<ThesisNetwork> {
    let root = cache_root()?;
    let dir = root.join(format!(
        "builtin-{}-{}",
        env!("CARGO_PKG_VERSION"),
        model_id()
    ));
    if !holds_embedded_files(&dir) {
        unpack(&dir)?;
    }
    Ok(ThesisNetwork::load(&dir, &thesis_lstm::default_device())?)
}

/// Names the built-in model by the SHA-256 of its files, so two versions never share a folder.
fn model_id() -> String {
    use sha2::{Digest, Sha256};
    let mut hash = Sha256::new();
    for (name, bytes) in FILES {
        hash.update(name.as_bytes());
        hash.update((bytes.len() as u64).to_le_bytes());
        hash.update(bytes);
    }
    hash.finalize()[..8]
        .iter()
        .map(|b| format!("{b:02x}"))
        .collect()
}

/// The pointer file's contents in an unpacked copy.
fn pointer_text() -> String {
    format!("{SNAPSHOT}\n")
}

/// Whether `dir` holds exactly the embedded model: the pointer and every snapshot file regular
/// files (no links) with the embedded bytes.
fn holds_embedded_files(dir: &Path) -> bool {
    let same = |path: &Path, expected: &[u8]| {
        std::fs::symlink_metadata(path)
            .is_ok_and(|m| m.is_file() && m.len() == expected.len() as u64)
            && std::fs::read(path).is_ok_and(|bytes| bytes == expected)
    };
    let snapshot = dir.join("snapshots").join(SNAPSHOT);
    same(&dir.join("MODEL"), pointer_text().as_bytes())
        && FILES
            .iter()
            .all(|(name, bytes)| same(&snapshot.join(name), bytes))
}

/// The folder for unpacked built-in models: `$XDG_CACHE_HOME/choreo`, else `~/.cache/choreo`,
/// else `choreo-<uid>` in the temporary folder; created 0700. The temporary folder is shared by
/// every local user, hence the ownership check rather than trust in a name.
fn cache_root() -> Result<PathBuf> {
    let base = std::env::var_os("XDG_CACHE_HOME")
        .map(PathBuf::from)
        .filter(|p| p.is_absolute())
        .or_else(|| {
            std::env::var_os("HOME")
                .map(PathBuf::from)
                .filter(|p| p.is_absolute())
                .map(|home| home.join(".cache"))
        });
    let root = match base {
        Some(base) => base.join("choreo"),
        None => std::env::temp_dir().join(format!("choreo-{}", user_id())),
    };
    create_private_dir(&root)?;
    Ok(root)
}

#[cfg(unix)]
fn user_id() -> u32 {
    // SAFETY: geteuid has no preconditions and cannot fail.
    unsafe { libc::geteuid() }
}

#[cfg(not(unix))]
fn user_id() -> u32 {
    0
}

/// Creates `dir` (and its parents) as 0700, and refuses it when it is a link, is owned by
/// another user, or group or others may write to it.
fn create_private_dir(dir: &Path) -> Result<()> {
    let mut builder = std::fs::DirBuilder::new();
    builder.recursive(true);
    #[cfg(unix)]
    std::os::unix::fs::DirBuilderExt::mode(&mut builder, 0o700);
    builder.create(dir).map_err(|e| ModelError::io(dir, e))?;
    let metadata = std::fs::symlink_metadata(dir).map_err(|e| ModelError::io(dir, e))?;
    let refuse = |reason: String| {
        Err(ModelError::io(
            dir,
            std::io::Error::new(std::io::ErrorKind::PermissionDenied, reason),
        ))
    };
    if !metadata.is_dir() {
        return refuse("the built-in model's cache folder is not a plain folder".into());
    }
    #[cfg(unix)]
    {
        use std::os::unix::fs::MetadataExt;
        if metadata.uid() != user_id() {
            return refuse(format!(
                "the built-in model's cache folder belongs to user {}, not to you ({})",
                metadata.uid(),
                user_id()
            ));
        }
        if metadata.mode() & 0o022 != 0 {
            return refuse(format!(
                "others may write to the built-in model's cache folder (mode {:o})",
                metadata.mode() & 0o777
            ));
        }
    }
    Ok(())
}

/// Writes the embedded model directory to `dir` (inside the private cache folder): built in a
/// temporary sibling folder and swapped into place whole, replacing whatever is there (a
/// planted or broken copy; a concurrent process's identical copy is fine either way).
fn unpack(dir: &Path) -> Result<()> {
    let folder = atomic_file::AtomicDir::create(dir).map_err(|e| ModelError::io(dir, e))?;
    for (name, bytes) in FILES {
        let relative = Path::new("snapshots").join(SNAPSHOT).join(name);
        folder
            .write_file(&relative, bytes)
            .map_err(|e| ModelError::io(dir.join(&relative), e))?;
    }
    folder
        .write_file("MODEL", pointer_text())
        .map_err(|e| ModelError::io(dir.join("MODEL"), e))?;
    folder.commit().map_err(|e| ModelError::io(dir, e))
}

/// The built-in choreography library (`models/builtin/choreography/`, made by
/// `choreo train` on the Dance-with-Melody training split), read from the binary itself: no
/// file is unpacked, so nothing outside the binary is trusted.
pub(crate) fn library() -> Result<choreography::Library> {
    macro_rules! library_file {
        ($name:literal) => {
            include_bytes!(concat!(
                env!("CARGO_MANIFEST_DIR"),
                "/../../models/builtin/choreography/",
                $name
            ))
            .as_slice()
        };
    }
    Ok(choreography::Library::from_files(
        Path::new("<built-in model>/choreography"),
        library_file!("library.json"),
        library_file!("rotations.npy"),
        library_file!("root.npy"),
    )?)
}

/// The built-in style classifier (`models/builtin/style-classifier.json`, made by `choreo
/// train` on the Dance-with-Melody training split), read from the binary itself.
pub fn style_classifier() -> Result<::metrics::style::StyleClassifier> {
    let bytes = include_bytes!(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../models/builtin/style-classifier.json"
    ));
    Ok(::metrics::style::StyleClassifier::from_json(
        bytes,
        Path::new("<built-in model>/style-classifier.json"),
    )?)
}

/// The skeleton of the built-in model (`skeleton.bvh` of its snapshot, the one the
/// choreography library's clips are on): the 17-joint figure that `choreo dataset import
/// dance-with-melody` solves on the whole Dance-with-Melody data, with its frames dropped.
pub fn library_skeleton() -> bvh::Skeleton {
    let (_, bytes) = FILES
        .iter()
        .find(|(name, _)| *name == "skeleton.bvh")
        .expect("the snapshot has a skeleton");
    let text = std::str::from_utf8(bytes).expect("the embedded skeleton is UTF-8");
    // A snapshot's skeleton.bvh is the hierarchy alone.
    bvh::Bvh::parse(&format!("{text}MOTION\nFrames: 0\nFrame Time: 0.04\n"))
        .expect("the embedded skeleton parses")
        .skeleton
}

/// Imports a folder of `NAME.bvh` + song pairs of any skeleton as a data set on
/// [`library_skeleton`] (see [`dataset::bvh_pairs`]), so that [`crate::train_choreography`]
/// builds a library from it whose dances the built-in model's skeleton and characters share.
///
/// # Errors
/// Those of [`dataset::bvh_pairs::import`].
pub fn import_bvh_pairs(
    source: impl AsRef<Path>,
    destination: impl AsRef<Path>,
    options: &dataset::bvh_pairs::BvhImportOptions,
    on_pair: impl Fn(&dataset::bvh_pairs::ImportedPair) + Sync,
) -> Result<Vec<dataset::bvh_pairs::ImportedPair>> {
    Ok(dataset::bvh_pairs::import(
        source.as_ref(),
        destination.as_ref(),
        &library_skeleton(),
        options,
        on_pair,
    )?)
}

#[cfg(test)]
mod library_skeleton_tests {
    #[test]
    fn the_library_skeleton_is_the_built_in_librarys() {
        let library = super::library().unwrap();
        assert_eq!(library.skeleton.skeleton, super::library_skeleton());
        assert_eq!(super::library_skeleton().joints.len(), 17);
    }
}
