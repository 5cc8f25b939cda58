//! The text files of a thesis model directory, kept apart from the network so that they can be
//! read, checked and fuzzed without burn:
//!
//! - [`ChoreoConfig`]: `config.toml`, the network's sizes and training's settings. One default
//!   (the thesis's, 26 fps), one reader that lays a partial TOML over it and names an unknown
//!   key with its line, one [`ChoreoConfig::validate`].
//! - [`Manifest`]: `manifest.json`, the fingerprints a snapshot was written with; it may name
//!   only the files a snapshot holds.
//! - [`snapshot_name`]: what a `MODEL` or `CHECKPOINT` pointer may name.
//! - [`read_bytes`] / [`read_text`]: reads of regular files of bounded size only, since model
//!   directories are downloaded and shared.
//!
//! ```
//! use thesis_files::ChoreoConfig;
//!
//! let config = ChoreoConfig::from_toml_str("[training]\nepochs = 7\n")?;
//! assert_eq!((config.training.epochs, config.fps), (7, 26.0));
//! let typo = ChoreoConfig::from_toml_str("[training]\nepochz = 7\n").unwrap_err();
//! assert!(typo.to_string().contains("line 2: unknown key \"training.epochz\""));
//! # Ok::<(), thesis_files::ConfigError>(())
//! ```
#![warn(missing_docs)]

mod config;
mod error;
mod manifest;
mod read;

pub use config::{ChoreoConfig, MAX_FPS, ModelConfig, TrainingConfig, WindowConfig};
pub use error::{ConfigError, FileError, FormatError};
pub use manifest::{
    CONFIG, MANIFEST, Manifest, NORMALISER, OPTIMIZER, PROGRESS, REQUIRED_FILES, SKELETON,
    SNAPSHOT_FILES, SNAPSHOTS, WEIGHTS, is_plain_name, snapshot_name,
};
pub use read::{MAX_MODEL_FILE_BYTES, fingerprint, read_bytes, read_text};
