//! `dataset.toml`: the manifest layout of a data set (design §5), a list of motion + audio
//! pairs with the offset at which each motion starts in its song.

use crate::source::{FileKind, read_text, shortened};
use crate::{DatasetError, Split, atomic::write_atomically};
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

/// The file name of a manifest inside a data set folder.
pub const MANIFEST_FILE: &str = "dataset.toml";

/// The content of a `dataset.toml`.
///
/// ```
/// use dataset::{Manifest, Split};
///
/// let text = r#"
/// [[pair]]
/// motion = "DANCE_C_2.bvh"
/// audio = "songs/DANCE_C_2.mp3"
/// audio_offset_s = 6.24
/// split = "val"
/// "#;
/// let manifest = Manifest::from_toml(text, "dataset.toml".as_ref())?;
/// assert_eq!(manifest.pairs[0].audio_offset_s, 6.24);
/// assert_eq!(manifest.pairs[0].split, Some(Split::Val));
/// assert_eq!(Manifest::from_toml(&manifest.to_toml(), "x".as_ref())?, manifest);
/// # Ok::<(), dataset::DatasetError>(())
/// ```
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct Manifest {
    /// The pairs, as `[[pair]]` tables.
    #[serde(rename = "pair", default)]
    pub pairs: Vec<ManifestPair>,
}

/// One `[[pair]]` of a manifest. Relative paths are relative to the manifest's folder.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ManifestPair {
    /// The BVH file.
    pub motion: PathBuf,
    /// The song.
    pub audio: PathBuf,
    /// Seconds into the song at which motion frame 0 is heard.
    #[serde(default)]
    pub audio_offset_s: f64,
    /// The part of the data set, if assigned.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub split: Option<Split>,
    /// The dance's style (`waltz`, `cha-cha`, ...), if known: the generator's `--style` and the
    /// style classifier's label. A manifest without it (written before styles were recorded)
    /// falls back on the Dance-with-Melody name ([`crate::style_from_name`]).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub style: Option<String>,
}

impl Manifest {
    /// Parses manifest text; `path` names the file in errors (with the line).
    pub fn from_toml(text: &str, path: &Path) -> Result<Manifest, DatasetError> {
        let manifest: Manifest = toml::from_str(text).map_err(|error| {
            let line = error
                .span()
                .map(|span| text[..span.start.min(text.len())].lines().count().max(1));
            DatasetError::Format {
                path: path.to_path_buf(),
                expected: match line {
                    Some(line) => format!(
                        "a dataset.toml of [[pair]] tables (line {line}: {})",
                        shortened(error.message())
                    ),
                    None => format!(
                        "a dataset.toml of [[pair]] tables ({})",
                        shortened(error.message())
                    ),
                },
            }
        })?;
        if let Some(pair) = manifest
            .pairs
            .iter()
            .find(|p| !p.audio_offset_s.is_finite())
        {
            return Err(DatasetError::Format {
                path: path.to_path_buf(),
                expected: format!("a finite audio_offset_s for {}", pair.motion.display()),
            });
        }
        Ok(manifest)
    }

    /// Reads `path`: a regular file of at most [`crate::MAX_MANIFEST_BYTES`].
    pub fn read(path: &Path) -> Result<Manifest, DatasetError> {
        let text = read_text(path, FileKind::Manifest)?;
        Manifest::from_toml(&text, path)
    }

    /// The manifest as TOML text.
    pub fn to_toml(&self) -> String {
        toml::to_string(self).expect("paths and numbers always serialise")
    }

    /// Writes the manifest to `path` atomically.
    pub fn write(&self, path: &Path) -> Result<(), DatasetError> {
        write_atomically(path, self.to_toml().as_bytes())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn an_error_names_the_file_and_line() {
        let text = "[[pair]]\nmotion = \"a.bvh\"\naudio = \"a.mp3\"\naudio_offset_s = \"soon\"\n";
        let error = Manifest::from_toml(text, Path::new("set/dataset.toml"))
            .unwrap_err()
            .to_string();
        assert!(error.starts_with("set/dataset.toml: "), "{error}");
        assert!(error.contains("line 4"), "{error}");
    }

    #[test]
    fn the_split_is_optional_and_offsets_default_to_zero() {
        let text = "[[pair]]\nmotion = \"a.bvh\"\naudio = \"a.wav\"\n";
        let manifest = Manifest::from_toml(text, Path::new("m.toml")).unwrap();
        assert_eq!(manifest.pairs[0].split, None);
        assert_eq!(manifest.pairs[0].audio_offset_s, 0.0);
        assert!(!manifest.to_toml().contains("split"));
    }
}
