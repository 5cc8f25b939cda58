//! Hyper-parameters of the network and of training, serialised as TOML in a model directory.
//!
//! They live in the burn-free `thesis-files` crate (so that the CLI's readers and the fuzzer
//! need no burn) and are re-exported here unchanged.

pub use thesis_files::{ChoreoConfig, MAX_FPS, ModelConfig, TrainingConfig, WindowConfig};
