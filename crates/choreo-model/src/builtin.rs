//! The built-in model, trained on the Dance-with-Melody training split (see
//! `models/builtin/TRAINING.md`) and embedded in the binary, so that dancing needs no training.

use std::path::{Path, PathBuf};

use crate::error::{ModelError, Result};
use crate::generate::Choreographer;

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

impl Choreographer {
    /// The built-in model on the default device.
    ///
    /// burn reads weights lazily from their file, so the embedded files are unpacked once into
    /// a model directory in the system's temporary folder (named by the crate version and a
    /// fingerprint of the files, written to a temporary name and renamed into place) that stays there,
    /// and loaded from it with [`Choreographer::load`], passing the same checks as any model.
    pub fn builtin() -> Result<Self> {
        // manifest.json holds the fingerprints of every other file: its own names the model.
        let manifest = FILES.iter().find(|(name, _)| *name == "manifest.json");
        let id = crate::fsutil::fingerprint(manifest.map_or(&[][..], |(_, bytes)| bytes));
        let dir =
            std::env::temp_dir().join(format!("choreo-builtin-{}-{id}", env!("CARGO_PKG_VERSION")));
        if let Ok(model) = Choreographer::load(&dir, &crate::default_device()) {
            return Ok(model);
        }
        unpack(&dir)?;
        Choreographer::load(&dir, &crate::default_device())
    }
}

/// Writes the embedded model directory to `dir`, replacing whatever is there.
fn unpack(dir: &Path) -> Result<()> {
    let nanos = std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map_or(0, |d| d.as_nanos());
    let temp = PathBuf::from(format!(
        "{}.tmp-{}-{nanos}",
        dir.display(),
        std::process::id()
    ));
    let snapshot = temp.join("snapshots").join(SNAPSHOT);
    std::fs::create_dir_all(&snapshot).map_err(|e| ModelError::io(&snapshot, e))?;
    for (name, bytes) in FILES {
        let path = snapshot.join(name);
        std::fs::write(&path, bytes).map_err(|e| ModelError::io(&path, e))?;
    }
    let pointer = temp.join("MODEL");
    std::fs::write(&pointer, format!("{SNAPSHOT}\n")).map_err(|e| ModelError::io(&pointer, e))?;
    // A broken leftover (another process may have just renamed a good one here: fine either way).
    let _ = std::fs::remove_dir_all(dir);
    if std::fs::rename(&temp, dir).is_err() {
        // Another process won the race; its copy is identical.
        let _ = std::fs::remove_dir_all(&temp);
    }
    Ok(())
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
