//! Hyper-parameters of the network and of training, serialised as TOML in a model directory.

use std::path::Path;

use burn::config::Config;

use crate::error::ThesisError;

/// The network's sizes: `Linear(input -> hidden)` -> `layers` x LSTM(hidden) -> `Linear(hidden -> 4 joints)`.
///
/// The defaults are the thesis's Table 4.1 (755 STFT features, 300 units, 3 LSTM layers, drop
/// probability 0.4, 25 joints).
#[derive(Config, Debug, PartialEq)]
pub struct ModelConfig {
    /// Audio feature dimension per frame (755 for the `stft755` features).
    #[config(default = 755)]
    pub input_dim: usize,
    /// Number of joints; the network predicts one quaternion `(x, y, z, w)` per joint.
    #[config(default = 25)]
    pub joints: usize,
    /// Width of the input projection and of every LSTM layer.
    #[config(default = 300)]
    pub hidden: usize,
    /// Number of stacked LSTM layers.
    #[config(default = 3)]
    pub lstm_layers: usize,
    /// Drop probability applied to the output of every LSTM layer while training (the thesis's
    /// `keep_prob` 0.6 is a drop probability of 0.4).
    #[config(default = 0.4)]
    pub dropout: f64,
}

impl ModelConfig {
    /// The output dimension, four quaternion components per joint.
    pub fn output_dim(&self) -> usize {
        4 * self.joints
    }

    /// Checks that every size is usable.
    pub fn validate(&self) -> Result<(), ThesisError> {
        if self.input_dim == 0 || self.joints == 0 || self.hidden == 0 || self.lstm_layers == 0 {
            return Err(ThesisError::InvalidConfig(format!(
                "model sizes must be positive: input_dim {}, joints {}, hidden {}, lstm_layers {}",
                self.input_dim, self.joints, self.hidden, self.lstm_layers
            )));
        }
        if !(0.0..1.0).contains(&self.dropout) {
            return Err(ThesisError::InvalidConfig(format!(
                "dropout must be in [0, 1), found {}",
                self.dropout
            )));
        }
        Ok(())
    }
}

/// How training cuts the data: whole sequences (the thesis) or windows.
#[derive(Config, Debug, PartialEq)]
pub struct WindowConfig {
    /// Frames per training window; `0` trains on whole sequences (the thesis mode).
    #[config(default = 256)]
    pub length: usize,
    /// Frames between the starts of consecutive windows of a sequence.
    #[config(default = 128)]
    pub stride: usize,
    /// Windows (or sequences) per batch; shorter ones are padded and masked.
    #[config(default = 16)]
    pub batch_size: usize,
}

/// Optimisation settings; the defaults are the thesis's (Adam, learning rate 0.006,
/// TensorFlow's epsilon 1e-7).
#[derive(Config, Debug, PartialEq)]
pub struct TrainingConfig {
    /// Adam learning rate.
    #[config(default = 0.006)]
    pub learning_rate: f64,
    /// Adam epsilon (TensorFlow's 1e-7; burn's own default is 1e-5).
    #[config(default = 1e-7)]
    pub adam_epsilon: f32,
    /// Maximum number of epochs.
    #[config(default = 100)]
    pub epochs: usize,
    /// Stop after this many epochs without a validation improvement; `0` never stops early.
    #[config(default = 10)]
    pub early_stopping_patience: usize,
    /// Smallest validation-loss decrease that counts as an improvement.
    #[config(default = 0.0)]
    pub early_stopping_min_delta: f64,
    /// Clip each parameter's gradient to this L2 norm; `0` disables clipping.
    #[config(default = 1.0)]
    pub gradient_clip_norm: f32,
    /// Write a checkpoint every this many optimizer steps, at the first epoch end after that
    /// many steps, at every epoch end with a new best validation loss (the `MODEL` snapshot)
    /// and always at the end of training; `0` checkpoints at every epoch end.
    #[config(default = 200)]
    pub checkpoint_every_steps: usize,
    /// Seed for initialisation, shuffling and dropout.
    #[config(default = 42)]
    pub seed: u64,
    /// How the data is cut into batches.
    #[config(default = "WindowConfig::new()")]
    pub windows: WindowConfig,
}

impl TrainingConfig {
    /// The thesis setting: whole sequences, batch 1.
    pub fn thesis() -> Self {
        Self::new().with_windows(WindowConfig::new().with_length(0).with_batch_size(1))
    }

    /// Checks that every value is usable.
    pub fn validate(&self) -> Result<(), ThesisError> {
        let w = &self.windows;
        if w.batch_size == 0 {
            return Err(ThesisError::InvalidConfig(
                "batch_size must be positive".into(),
            ));
        }
        if w.length > 0 && w.stride == 0 {
            return Err(ThesisError::InvalidConfig(
                "window stride must be positive when windows are used".into(),
            ));
        }
        if self.learning_rate.is_nan() || self.learning_rate <= 0.0 {
            return Err(ThesisError::InvalidConfig(format!(
                "learning_rate must be positive, found {}",
                self.learning_rate
            )));
        }
        Ok(())
    }
}

/// Everything a model directory records about how its model was made.
#[derive(Config, Debug, PartialEq)]
pub struct ChoreoConfig {
    /// The network's sizes.
    pub model: ModelConfig,
    /// How it was (or is being) trained.
    pub training: TrainingConfig,
    /// Frames per second of both the audio features and the motion (the thesis's 26).
    #[config(default = 26.0)]
    pub fps: f64,
}

/// The largest frame rate a model may run at: beyond it the features of one frame would hold
/// fewer samples than the STFT window needs, and buffers grow without use.
pub const MAX_FPS: f64 = 1000.0;

impl Default for ChoreoConfig {
    /// The thesis's settings ([`ModelConfig::new`], [`TrainingConfig::new`], 26 fps): the one
    /// default the CLI, Python and a partial TOML file start from.
    fn default() -> Self {
        ChoreoConfig::new(ModelConfig::new(), TrainingConfig::new())
    }
}

impl ChoreoConfig {
    /// Checks every value: the network's sizes, training's settings and the frame rate.
    pub fn validate(&self) -> Result<(), ThesisError> {
        if !(self.fps > 0.0 && self.fps <= MAX_FPS) {
            return Err(ThesisError::InvalidConfig(format!(
                "fps must be in (0, {MAX_FPS}], found {}",
                self.fps
            )));
        }
        self.model.validate()?;
        self.training.validate()
    }

    /// Reads a TOML file laid over the defaults: keys it leaves out keep their default, a key
    /// the configuration does not have is an error naming the key and its line, and the result
    /// is validated. The one reader of `--config` files and of Python's config paths.
    pub fn from_toml_file(path: impl AsRef<Path>) -> Result<Self, ThesisError> {
        let path = path.as_ref();
        let text = crate::fsutil::read_text(path)?;
        Self::from_toml_str(&text).map_err(|error| match error {
            ThesisError::InvalidConfig(message) => ThesisError::Format {
                path: path.to_path_buf(),
                message,
            },
            other => other,
        })
    }

    /// [`from_toml_file`](Self::from_toml_file) on text; errors are `InvalidConfig`, with the
    /// line of the offending key.
    pub fn from_toml_str(text: &str) -> Result<Self, ThesisError> {
        let table: toml::Table = toml::from_str(text)
            .map_err(|e| ThesisError::InvalidConfig(one_line(&e.to_string())))?;
        let overrides = serde_json::to_value(table)
            .map_err(|e| ThesisError::InvalidConfig(format!("not a configuration: {e}")))?;
        Self::from_overrides(overrides).map_err(|error| match error {
            ThesisError::InvalidConfig(message) => {
                let line = unknown_key_in(&message).and_then(|key| line_of_key(text, key));
                ThesisError::InvalidConfig(match line {
                    Some(line) => format!("line {line}: {message}"),
                    None => message,
                })
            }
            other => other,
        })
    }

    /// The defaults with `overrides` (a JSON object of the same shape, possibly partial, e.g.
    /// from a Python dict) laid over them, validated; an unknown key is an error naming it.
    pub fn from_overrides(overrides: serde_json::Value) -> Result<Self, ThesisError> {
        let mut merged = serde_json::to_value(ChoreoConfig::default())
            .map_err(|e| ThesisError::InvalidConfig(format!("internal JSON error: {e}")))?;
        merge(&mut merged, overrides, "").map_err(ThesisError::InvalidConfig)?;
        let config: ChoreoConfig = serde_json::from_value(merged)
            .map_err(|e| ThesisError::InvalidConfig(e.to_string()))?;
        config.validate()?;
        Ok(config)
    }
}

/// Puts `overrides` over `base`, table by table; a key `base` does not have is an error (a
/// typo must not be ignored silently).
fn merge(
    base: &mut serde_json::Value,
    overrides: serde_json::Value,
    prefix: &str,
) -> Result<(), String> {
    use serde_json::Value;
    match (base, overrides) {
        (Value::Object(base), Value::Object(overrides)) => {
            for (key, value) in overrides {
                let name = if prefix.is_empty() {
                    key.clone()
                } else {
                    format!("{prefix}.{key}")
                };
                let Some(slot) = base.get_mut(&key) else {
                    let known: Vec<&str> = base.keys().map(String::as_str).collect();
                    return Err(format!(
                        "unknown key {name:?} (expected one of {})",
                        known.join(", ")
                    ));
                };
                merge(slot, value, &name)?;
            }
            Ok(())
        }
        (Value::Object(_), value) => Err(format!("{prefix:?}: expected a table, found {value}")),
        (base, value) => {
            *base = value;
            Ok(())
        }
    }
}

/// The key (last path part) an "unknown key" message names.
fn unknown_key_in(message: &str) -> Option<&str> {
    let quoted = message.strip_prefix("unknown key \"")?;
    let name = &quoted[..quoted.find('"')?];
    name.rsplit('.').next()
}

/// The 1-based line on which `key` is assigned (`key = ...` or `"key" = ...`), or opens a
/// table (`[..key]`).
fn line_of_key(text: &str, key: &str) -> Option<usize> {
    text.lines()
        .position(|line| {
            let line = line.trim_start();
            let assigned = line
                .strip_prefix(key)
                .or_else(|| line.strip_prefix(&format!("\"{key}\"")))
                .is_some_and(|rest| rest.trim_start().starts_with('='));
            let table = line.starts_with('[')
                && line
                    .trim_matches(|c| c == '[' || c == ']' || c == ' ')
                    .rsplit('.')
                    .next()
                    == Some(key);
            assigned || table
        })
        .map(|index| index + 1)
}

/// A parser message on one line (toml's span the line with a caret picture).
fn one_line(message: &str) -> String {
    message.split_whitespace().collect::<Vec<_>>().join(" ")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_partial_file_keeps_every_default_it_leaves_out() {
        let config = ChoreoConfig::from_toml_str("[training]\nepochs = 7\n").unwrap();
        let mut expected = ChoreoConfig::default();
        expected.training.epochs = 7;
        assert_eq!(config, expected);
        assert_eq!(config.fps, 26.0);
        assert_eq!(
            ChoreoConfig::from_toml_str("").unwrap(),
            ChoreoConfig::default()
        );
    }

    #[test]
    fn unknown_keys_are_named_with_their_line() {
        let error = ChoreoConfig::from_toml_str("fpz = 3\n")
            .unwrap_err()
            .to_string();
        assert!(error.contains("line 1: unknown key \"fpz\""), "{error}");
        let error = ChoreoConfig::from_toml_str("[model]\nhidden = 8\n\n[training]\nbogus = 1\n")
            .unwrap_err()
            .to_string();
        assert!(
            error.contains("line 5: unknown key \"training.bogus\""),
            "{error}"
        );
        assert!(
            error.contains("learning_rate"),
            "lists the known keys: {error}"
        );
        let error = ChoreoConfig::from_toml_str("[trainin]\nepochs = 1\n")
            .unwrap_err()
            .to_string();
        assert!(error.contains("line 1: unknown key \"trainin\""), "{error}");
    }

    #[test]
    fn values_out_of_range_and_wrong_types_are_refused() {
        for (text, expected) in [
            ("fps = 1e9\n", "fps must be in (0, 1000]"),
            ("fps = 0.0\n", "fps must be in (0, 1000]"),
            ("[model]\ndropout = 1.5\n", "dropout must be in [0, 1)"),
            (
                "[training]\nlearning_rate = -1.0\n",
                "learning_rate must be positive",
            ),
            ("model = 3\n", "\"model\": expected a table"),
            ("[training]\nepochs = \"many\"\n", "invalid type"),
        ] {
            let error = ChoreoConfig::from_toml_str(text).unwrap_err().to_string();
            assert!(error.contains(expected), "{text}: {error}");
        }
    }

    #[test]
    fn a_file_error_names_the_file() {
        let dir = std::env::temp_dir().join(format!("choreo-config-test-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("typo.toml");
        std::fs::write(&path, "[training]\nepochz = 1\n").unwrap();
        let error = ChoreoConfig::from_toml_file(&path).unwrap_err();
        assert!(matches!(error, ThesisError::Format { .. }), "{error:?}");
        let text = error.to_string();
        assert!(text.starts_with(&path.display().to_string()), "{text}");
        assert!(
            text.contains("line 2: unknown key \"training.epochz\""),
            "{text}"
        );
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
