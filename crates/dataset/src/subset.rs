//! A data set of some pairs of another: a `dataset.toml` in a new folder that refers to the
//! other data set's files.

use crate::{DataSet, DatasetError, MANIFEST_FILE, Manifest, ManifestPair, Split};
use std::path::{Path, PathBuf};

/// Writes `destination/dataset.toml` (creating the folder; atomically) listing the pairs of the
/// data set `source` (either layout) named in `names` (motion stems such as `DANCE_W_5`), in
/// that order, with their offsets, and their splits or `split` for all when given.
///
/// The manifest names the source's files by absolute paths, so the new data set works from any
/// working directory for as long as the source stays where it is; its feature cache is its
/// own (`destination/.choreo-cache`). Returns the manifest written.
///
/// ```
/// use dataset::{DataSet, Split, write_subset};
///
/// let folder = tempfile::tempdir()?;
/// let source = folder.path().join("all");
/// std::fs::create_dir(&source)?;
/// for name in ["a", "b"] {
///     std::fs::write(source.join(format!("{name}.bvh")), "")?;
///     std::fs::write(source.join(format!("{name}.wav")), "")?;
/// }
/// let subset = folder.path().join("only-b");
/// write_subset(&source, &["b"], Some(Split::Train), &subset)?;
/// let pairs = DataSet::open(&subset)?.pairs;
/// assert_eq!(pairs.len(), 1);
/// assert_eq!((pairs[0].name.as_str(), pairs[0].split), ("b", Some(Split::Train)));
/// assert!(write_subset(&source, &["c"], None, &subset).is_err());
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub fn write_subset<S: AsRef<str>>(
    source: &Path,
    names: &[S],
    split: Option<Split>,
    destination: &Path,
) -> Result<Manifest, DatasetError> {
    let data = DataSet::open(source)?;
    let absolute = |path: &Path| -> Result<PathBuf, DatasetError> {
        std::path::absolute(path).map_err(|error| DatasetError::io(path, error))
    };
    let mut pairs = Vec::with_capacity(names.len());
    for name in names {
        let name = name.as_ref();
        let pair = data.pairs.iter().find(|p| p.name == name).ok_or_else(|| {
            let known: Vec<&str> = data.pairs.iter().map(|p| p.name.as_str()).collect();
            DatasetError::Format {
                path: source.to_path_buf(),
                expected: format!("a pair named {name} (it has {})", known.join(", ")),
            }
        })?;
        pairs.push(ManifestPair {
            motion: absolute(&pair.motion)?,
            audio: absolute(&pair.audio)?,
            audio_offset_s: pair.audio_offset_s,
            split: split.or(pair.split),
            style: pair.style.clone(),
        });
    }
    if pairs.is_empty() {
        return Err(DatasetError::Empty(source.to_path_buf()));
    }
    std::fs::create_dir_all(destination).map_err(|error| DatasetError::io(destination, error))?;
    let manifest = Manifest { pairs };
    manifest.write(&destination.join(MANIFEST_FILE))?;
    Ok(manifest)
}
