//! The on-disk cache of audio features: one file per (song content, offset, frame count,
//! feature parameters), so that a second epoch or a second run decodes nothing.

use crate::DatasetError;
use crate::atomic::write_atomically;
use crate::source::{FileKind, capped, open_file, read_file};
use audio_features::{FeatureConfig, Features};
use sha2::{Digest, Sha256};
use std::io::Read;
use std::path::{Path, PathBuf};

/// Bumped whenever the cached bytes or the feature computation change meaning.
const CACHE_VERSION: u32 = 1;
const MAGIC: &[u8; 8] = b"CHOREOF1";
/// Magic, frames, dim (u64 each), then the audio duration after the offset (f64).
const HEADER_BYTES: usize = 8 + 8 + 8 + 8;

/// SHA-256 of a song's content, as hex (a regular file of at most
/// [`crate::MAX_AUDIO_BYTES`]; reading stops there).
pub(crate) fn content_hash(path: &Path) -> Result<String, DatasetError> {
    let mut file = capped(open_file(path, FileKind::Audio)?, FileKind::Audio);
    let mut hasher = Sha256::new();
    let mut buffer = vec![0u8; 1 << 20];
    loop {
        let read = file
            .read(&mut buffer)
            .map_err(|error| DatasetError::io(path, error))?;
        if read == 0 {
            break;
        }
        hasher.update(&buffer[..read]);
    }
    Ok(hex(&hasher.finalize()))
}

fn hex(bytes: &[u8]) -> String {
    bytes.iter().map(|byte| format!("{byte:02x}")).collect()
}

/// The cache file for these inputs.
pub(crate) fn entry_path(
    cache_dir: &Path,
    audio_hash: &str,
    offset_s: f64,
    frames: usize,
    config: &FeatureConfig,
) -> PathBuf {
    let key = format!(
        "v{CACHE_VERSION} {audio_hash} offset={:016x} frames={frames} sr={} fps={} n_fft={} hop={}",
        offset_s.to_bits(),
        config.sample_rate,
        config.fps,
        config.n_fft,
        config.hop_length
    );
    let digest = hex(&Sha256::digest(key.as_bytes()));
    cache_dir.join(format!("stft-{}.bin", &digest[..32]))
}

/// Cached features and the audio duration (seconds after the offset) they were cut from.
pub(crate) struct CachedFeatures {
    pub features: Features,
    pub audio_seconds: f64,
}

/// Reads an entry; `None` when it is missing, unreadable or not a regular file within
/// [`crate::MAX_CACHE_BYTES`] (it is then recomputed).
pub(crate) fn read_entry(path: &Path) -> Option<CachedFeatures> {
    let bytes = read_file(path, FileKind::Cache).ok()?;
    if bytes.len() < HEADER_BYTES || &bytes[..8] != MAGIC {
        return None;
    }
    let word = |n: usize| u64::from_le_bytes(bytes[8 * n..8 * n + 8].try_into().unwrap());
    let frames = usize::try_from(word(1)).ok()?;
    let dim = usize::try_from(word(2)).ok()?;
    let audio_seconds = f64::from_bits(word(3));
    let body = &bytes[HEADER_BYTES..];
    if body.len() != frames.checked_mul(dim)?.checked_mul(4)? {
        return None;
    }
    let data = body
        .chunks_exact(4)
        .map(|chunk| f32::from_le_bytes(chunk.try_into().unwrap()))
        .collect();
    Some(CachedFeatures {
        features: Features { frames, dim, data },
        audio_seconds,
    })
}

/// Writes an entry atomically.
pub(crate) fn write_entry(path: &Path, entry: &CachedFeatures) -> Result<(), DatasetError> {
    let features = &entry.features;
    let mut bytes = Vec::with_capacity(HEADER_BYTES + features.data.len() * 4);
    bytes.extend_from_slice(MAGIC);
    bytes.extend_from_slice(&(features.frames as u64).to_le_bytes());
    bytes.extend_from_slice(&(features.dim as u64).to_le_bytes());
    bytes.extend_from_slice(&entry.audio_seconds.to_bits().to_le_bytes());
    for value in &features.data {
        bytes.extend_from_slice(&value.to_le_bytes());
    }
    if let Some(parent) = path.parent() {
        std::fs::create_dir_all(parent).map_err(|error| DatasetError::io(parent, error))?;
    }
    write_atomically(path, &bytes)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn an_entry_reads_back_and_a_truncated_one_is_a_miss() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("sub/entry.bin");
        let entry = CachedFeatures {
            features: Features {
                frames: 2,
                dim: 3,
                data: vec![1.0, 2.0, 3.0, 4.0, 5.0, -6.5],
            },
            audio_seconds: 12.25,
        };
        write_entry(&path, &entry).unwrap();
        let read = read_entry(&path).unwrap();
        assert_eq!(read.features, entry.features);
        assert_eq!(read.audio_seconds, 12.25);
        let bytes = std::fs::read(&path).unwrap();
        std::fs::write(&path, &bytes[..bytes.len() - 1]).unwrap();
        assert!(read_entry(&path).is_none());
    }

    #[test]
    fn keys_differ_by_every_parameter() {
        let dir = Path::new("/cache");
        let config = FeatureConfig::default();
        let base = entry_path(dir, "abc", 1.5, 100, &config);
        assert_ne!(base, entry_path(dir, "abd", 1.5, 100, &config));
        assert_ne!(base, entry_path(dir, "abc", 1.6, 100, &config));
        assert_ne!(base, entry_path(dir, "abc", 1.5, 101, &config));
        let other = FeatureConfig {
            n_fft: 512,
            ..config
        };
        assert_ne!(base, entry_path(dir, "abc", 1.5, 100, &other));
        assert_eq!(base, entry_path(dir, "abc", 1.5, 100, &config));
    }
}
