//! `manifest.json` and the pointer files: what a snapshot records about itself, and which names
//! a model directory's own files may use.
//!
//! A model directory is something people download and share, so its files may name only the
//! files of a snapshot: never an absolute path, `../` or a device, which would be opened
//! before anything else was checked.

use std::collections::BTreeMap;

use serde::{Deserialize, Serialize};

use crate::error::FormatError;

/// The folder of a model directory that holds its snapshots.
pub const SNAPSHOTS: &str = "snapshots";
/// A snapshot's configuration ([`ChoreoConfig`](crate::ChoreoConfig) as TOML).
pub const CONFIG: &str = "config.toml";
/// A snapshot's feature normaliser (JSON).
pub const NORMALISER: &str = "normaliser.json";
/// A snapshot's skeleton, a BVH file of 0 frames.
pub const SKELETON: &str = "skeleton.bvh";
/// A snapshot's network weights (burnpack).
pub const WEIGHTS: &str = "weights.bpk";
/// A snapshot's optimizer state (burnpack), written with checkpoints.
pub const OPTIMIZER: &str = "optimizer.bpk";
/// A snapshot's training progress and loss history (JSON).
pub const PROGRESS: &str = "progress.json";
/// A snapshot's manifest: the fingerprints of the other files.
pub const MANIFEST: &str = "manifest.json";

/// The files a manifest may name.
pub const SNAPSHOT_FILES: [&str; 6] = [CONFIG, NORMALISER, SKELETON, WEIGHTS, OPTIMIZER, PROGRESS];

/// The files every manifest must vouch for: everything loaded to generate (the optimizer's
/// state is read only when resuming, and checked then).
pub const REQUIRED_FILES: [&str; 5] = [CONFIG, NORMALISER, SKELETON, PROGRESS, WEIGHTS];

/// The longest name quoted in an error: enough to recognise, never a whole planted file.
const QUOTE_CHARS: usize = 64;

/// What a snapshot recorded when it was written: the model's sizes, its step, and a
/// [`fingerprint`](crate::fingerprint) of every file.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Manifest {
    /// The model's feature dimension, as its config says.
    pub input_dim: usize,
    /// The model's joints, as its config says.
    pub joints: usize,
    /// The optimizer steps done, as its progress says.
    pub step: usize,
    /// File name -> fingerprint, for files of [`SNAPSHOT_FILES`] only.
    pub files: BTreeMap<String, String>,
}

impl Manifest {
    /// Parses a manifest and checks its names: every one of [`REQUIRED_FILES`] present, and
    /// nothing outside [`SNAPSHOT_FILES`].
    pub fn parse(text: &str) -> Result<Manifest, FormatError> {
        let manifest: Manifest = serde_json::from_str(text)?;
        manifest.check_names()?;
        Ok(manifest)
    }

    /// The manifest as the JSON a snapshot stores, after the same check as [`parse`](Self::parse).
    pub fn to_json(&self) -> Result<String, FormatError> {
        self.check_names()?;
        Ok(serde_json::to_string_pretty(self)?)
    }

    fn check_names(&self) -> Result<(), FormatError> {
        if let Some(file) = self
            .files
            .keys()
            .find(|file| !SNAPSHOT_FILES.contains(&file.as_str()))
        {
            return Err(FormatError::Invalid(format!(
                "names the file {:?}, not one of a snapshot's files ({})",
                file.chars().take(QUOTE_CHARS).collect::<String>(),
                SNAPSHOT_FILES.join(", ")
            )));
        }
        if let Some(missing) = REQUIRED_FILES
            .into_iter()
            .find(|file| !self.files.contains_key(*file))
        {
            return Err(FormatError::Invalid(format!(
                "lists no fingerprint for {missing}"
            )));
        }
        Ok(())
    }
}

/// A file name without any path part: what a pointer may name.
pub fn is_plain_name(name: &str) -> bool {
    !name.is_empty() && name != "." && name != ".." && !name.contains(['/', '\\', '\0'])
}

/// The snapshot a pointer file's text names: one plain name inside `snapshots/`, surrounding
/// white space ignored.
pub fn snapshot_name(pointer_text: &str) -> Result<&str, FormatError> {
    let name = pointer_text.trim();
    if is_plain_name(name) {
        Ok(name)
    } else {
        Err(FormatError::Invalid(format!(
            "names {:?}, not a snapshot of this directory (a plain name inside {SNAPSHOTS}/)",
            name.chars().take(QUOTE_CHARS).collect::<String>()
        )))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn manifest_text(files: &[&str]) -> String {
        let files: Vec<String> = files
            .iter()
            .map(|f| format!("{f:?}: \"0123456789abcdef\""))
            .collect();
        format!(
            "{{\"input_dim\": 755, \"joints\": 17, \"step\": 3, \"files\": {{{}}}}}",
            files.join(", ")
        )
    }

    #[test]
    fn a_complete_manifest_parses_and_round_trips() {
        let mut files = REQUIRED_FILES.to_vec();
        files.push(OPTIMIZER);
        let manifest = Manifest::parse(&manifest_text(&files)).unwrap();
        assert_eq!(
            (manifest.input_dim, manifest.joints, manifest.step),
            (755, 17, 3)
        );
        assert_eq!(manifest.files.len(), 6);
        assert_eq!(
            Manifest::parse(&manifest.to_json().unwrap()).unwrap(),
            manifest
        );
    }

    #[test]
    fn paths_and_unknown_files_are_refused() {
        for planted in ["/etc/passwd", "../../../../dev/zero", "weights.bpk/..", "x"] {
            let mut files = REQUIRED_FILES.to_vec();
            files.push(planted);
            let error = Manifest::parse(&manifest_text(&files))
                .unwrap_err()
                .to_string();
            assert!(
                error.contains("not one of a snapshot's files"),
                "{planted}: {error}"
            );
        }
        let error = Manifest::parse(&manifest_text(&[CONFIG, NORMALISER, SKELETON, WEIGHTS]))
            .unwrap_err()
            .to_string();
        assert_eq!(error, "lists no fingerprint for progress.json");
        let long = "a".repeat(10_000);
        let error = Manifest::parse(&manifest_text(&[&long]))
            .unwrap_err()
            .to_string();
        assert!(
            error.len() < 300,
            "quotes at most a short token: {}",
            error.len()
        );
    }

    #[test]
    fn malformed_json_keeps_the_parser_error() {
        let error = Manifest::parse("{\"input_dim\": 1,\n \"joints\": }").unwrap_err();
        match error {
            FormatError::Json(json) => assert_eq!(json.line(), 2),
            other => panic!("{other:?}"),
        }
    }

    #[test]
    fn pointers_name_plain_snapshot_names_only() {
        assert_eq!(
            snapshot_name("step-000000012-99\n").unwrap(),
            "step-000000012-99"
        );
        for bad in ["", "\n", ".", "..", "/abs", "../x", "a/b", "a\\b", "a\0b"] {
            assert!(snapshot_name(bad).is_err(), "{bad:?}");
        }
    }
}
