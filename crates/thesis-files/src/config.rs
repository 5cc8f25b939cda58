//! Hyper-parameters of the network and of training, serialised as TOML in a model directory.

use std::path::Path;

use serde::{Deserialize, Serialize};

use crate::error::{ConfigError, FileError, FormatError};

/// `with_<field>` builders, one per field that has a default (the shape burn's `Config`
/// derive gave these types, which the rest of the workspace builds configurations with).
macro_rules! builders {
    ($type:ident { $($with:ident => $field:ident: $field_type:ty),* $(,)? }) => {
        impl $type {
            $(
                #[doc = concat!("Sets `", stringify!($field), "`.")]
                #[must_use]
                pub fn $with(mut self, $field: $field_type) -> Self {
                    self.$field = $field;
                    self
                }
            )*
        }
    };
}

/// The network's sizes: `Linear(input -> hidden)` -> `layers` x LSTM(hidden) -> `Linear(hidden -> 4 joints)`.
///
/// The defaults are the thesis's Table 4.1 (755 STFT features, 300 units, 3 LSTM layers, drop
/// probability 0.4, 25 joints).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ModelConfig {
    /// Audio feature dimension per frame (755 for the `stft755` features).
    pub input_dim: usize,
    /// Number of joints; the network predicts one quaternion `(x, y, z, w)` per joint.
    pub joints: usize,
    /// Width of the input projection and of every LSTM layer.
    pub hidden: usize,
    /// Number of stacked LSTM layers.
    pub lstm_layers: usize,
    /// Drop probability applied to the output of every LSTM layer while training (the thesis's
    /// `keep_prob` 0.6 is a drop probability of 0.4).
    pub dropout: f64,
}

impl ModelConfig {
    /// The thesis's sizes: 755 features, 25 joints, 300 units, 3 layers, drop probability 0.4.
    pub fn new() -> Self {
        ModelConfig {
            input_dim: 755,
            joints: 25,
            hidden: 300,
            lstm_layers: 3,
            dropout: 0.4,
        }
    }

    /// The output dimension, four quaternion components per joint.
    pub fn output_dim(&self) -> usize {
        4 * self.joints
    }

    /// Checks that every size is usable.
    pub fn validate(&self) -> Result<(), ConfigError> {
        if self.input_dim == 0 || self.joints == 0 || self.hidden == 0 || self.lstm_layers == 0 {
            return Err(ConfigError(format!(
                "model sizes must be positive: input_dim {}, joints {}, hidden {}, lstm_layers {}",
                self.input_dim, self.joints, self.hidden, self.lstm_layers
            )));
        }
        if !(0.0..1.0).contains(&self.dropout) {
            return Err(ConfigError(format!(
                "dropout must be in [0, 1), found {}",
                self.dropout
            )));
        }
        Ok(())
    }
}

impl Default for ModelConfig {
    fn default() -> Self {
        Self::new()
    }
}

builders!(ModelConfig {
    with_input_dim => input_dim: usize,
    with_joints => joints: usize,
    with_hidden => hidden: usize,
    with_lstm_layers => lstm_layers: usize,
    with_dropout => dropout: f64,
});

/// How training cuts the data: whole sequences (the thesis) or windows.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct WindowConfig {
    /// Frames per training window; `0` trains on whole sequences (the thesis mode).
    pub length: usize,
    /// Frames between the starts of consecutive windows of a sequence.
    pub stride: usize,
    /// Windows (or sequences) per batch; shorter ones are padded and masked.
    pub batch_size: usize,
}

impl WindowConfig {
    /// Windows of 256 frames every 128, 16 to a batch.
    pub fn new() -> Self {
        WindowConfig {
            length: 256,
            stride: 128,
            batch_size: 16,
        }
    }
}

impl Default for WindowConfig {
    fn default() -> Self {
        Self::new()
    }
}

builders!(WindowConfig {
    with_length => length: usize,
    with_stride => stride: usize,
    with_batch_size => batch_size: usize,
});

/// Optimisation settings; the defaults are the thesis's (Adam, learning rate 0.006,
/// TensorFlow's epsilon 1e-7).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct TrainingConfig {
    /// Adam learning rate.
    pub learning_rate: f64,
    /// Adam epsilon (TensorFlow's 1e-7; burn's own default is 1e-5).
    pub adam_epsilon: f32,
    /// Maximum number of epochs.
    pub epochs: usize,
    /// Stop after this many epochs without a validation improvement; `0` never stops early.
    pub early_stopping_patience: usize,
    /// Smallest validation-loss decrease that counts as an improvement.
    pub early_stopping_min_delta: f64,
    /// Clip each parameter's gradient to this L2 norm; `0` disables clipping.
    pub gradient_clip_norm: f32,
    /// Write a checkpoint every this many optimizer steps, at the first epoch end after that
    /// many steps, at every epoch end with a new best validation loss (the `MODEL` snapshot)
    /// and always at the end of training; `0` checkpoints at every epoch end.
    pub checkpoint_every_steps: usize,
    /// Seed for initialisation, shuffling and dropout.
    pub seed: u64,
    /// How the data is cut into batches.
    pub windows: WindowConfig,
}

impl TrainingConfig {
    /// Adam with the thesis's learning rate and epsilon, 100 epochs, early stopping after 10,
    /// gradients clipped to norm 1, a checkpoint every 200 steps, seed 42, windows of 256
    /// frames ([`WindowConfig::new`]).
    pub fn new() -> Self {
        TrainingConfig {
            learning_rate: 0.006,
            adam_epsilon: 1e-7,
            epochs: 100,
            early_stopping_patience: 10,
            early_stopping_min_delta: 0.0,
            gradient_clip_norm: 1.0,
            checkpoint_every_steps: 200,
            seed: 42,
            windows: WindowConfig::new(),
        }
    }

    /// The thesis setting: whole sequences, batch 1.
    pub fn thesis() -> Self {
        Self::new().with_windows(WindowConfig::new().with_length(0).with_batch_size(1))
    }

    /// Checks that every value is usable.
    pub fn validate(&self) -> Result<(), ConfigError> {
        let w = &self.windows;
        if w.batch_size == 0 {
            return Err(ConfigError("batch_size must be positive".into()));
        }
        if w.length > 0 && w.stride == 0 {
            return Err(ConfigError(
                "window stride must be positive when windows are used".into(),
            ));
        }
        if self.learning_rate.is_nan() || self.learning_rate <= 0.0 {
            return Err(ConfigError(format!(
                "learning_rate must be positive, found {}",
                self.learning_rate
            )));
        }
        // NaN or infinity here would train on silently (every comparison with NaN is false).
        if !(self.learning_rate.is_finite()
            && self.adam_epsilon.is_finite()
            && self.adam_epsilon > 0.0)
        {
            return Err(ConfigError(format!(
                "learning_rate and adam_epsilon must be finite and positive, found {} and {}",
                self.learning_rate, self.adam_epsilon
            )));
        }
        for (name, value) in [
            ("early_stopping_min_delta", self.early_stopping_min_delta),
            ("gradient_clip_norm", f64::from(self.gradient_clip_norm)),
        ] {
            if !(value.is_finite() && value >= 0.0) {
                return Err(ConfigError(format!(
                    "{name} must be finite and at least 0, found {value}"
                )));
            }
        }
        Ok(())
    }
}

impl Default for TrainingConfig {
    fn default() -> Self {
        Self::new()
    }
}

builders!(TrainingConfig {
    with_learning_rate => learning_rate: f64,
    with_adam_epsilon => adam_epsilon: f32,
    with_epochs => epochs: usize,
    with_early_stopping_patience => early_stopping_patience: usize,
    with_early_stopping_min_delta => early_stopping_min_delta: f64,
    with_gradient_clip_norm => gradient_clip_norm: f32,
    with_checkpoint_every_steps => checkpoint_every_steps: usize,
    with_seed => seed: u64,
    with_windows => windows: WindowConfig,
});

/// Everything a model directory records about how its model was made.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ChoreoConfig {
    /// The network's sizes.
    pub model: ModelConfig,
    /// How it was (or is being) trained.
    pub training: TrainingConfig,
    /// Frames per second of both the audio features and the motion (the thesis's 26).
    pub fps: f64,
}

/// The largest frame rate a model may run at: beyond it the features of one frame would hold
/// fewer samples than the STFT window needs, and buffers grow without use.
pub const MAX_FPS: f64 = 1000.0;

builders!(ChoreoConfig {
    with_fps => fps: f64,
});

impl Default for ChoreoConfig {
    /// The thesis's settings ([`ModelConfig::new`], [`TrainingConfig::new`], 26 fps): the one
    /// default the CLI, Python and a partial TOML file start from.
    fn default() -> Self {
        ChoreoConfig::new(ModelConfig::new(), TrainingConfig::new())
    }
}

impl ChoreoConfig {
    /// `model` and `training` at the thesis's 26 fps.
    pub fn new(model: ModelConfig, training: TrainingConfig) -> Self {
        ChoreoConfig {
            model,
            training,
            fps: 26.0,
        }
    }

    /// Checks every value: the network's sizes, training's settings and the frame rate.
    pub fn validate(&self) -> Result<(), ConfigError> {
        if !(self.fps > 0.0 && self.fps <= MAX_FPS) {
            return Err(ConfigError(format!(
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
    pub fn from_toml_file(path: impl AsRef<Path>) -> Result<Self, FileError> {
        let path = path.as_ref();
        let text = crate::read::read_text(path)?;
        Self::from_toml_str(&text).map_err(|error| FileError::Format {
            path: path.to_path_buf(),
            source: FormatError::Config(error),
        })
    }

    /// [`from_toml_file`](Self::from_toml_file) on text; the error names the line of the
    /// offending key.
    pub fn from_toml_str(text: &str) -> Result<Self, ConfigError> {
        let table: toml::Table =
            toml::from_str(text).map_err(|e| ConfigError(crate::error::toml_summary(&e)))?;
        let overrides = serde_json::to_value(table)
            .map_err(|e| ConfigError(format!("not a configuration: {e}")))?;
        Self::from_overrides(overrides).map_err(|ConfigError(message)| {
            let line = unknown_key_in(&message).and_then(|key| line_of_key(text, key));
            ConfigError(match line {
                Some(line) => format!("line {line}: {message}"),
                None => message,
            })
        })
    }

    /// The defaults with `overrides` (a JSON object of the same shape, possibly partial, e.g.
    /// from a Python dict) laid over them, validated; an unknown key is an error naming it.
    pub fn from_overrides(overrides: serde_json::Value) -> Result<Self, ConfigError> {
        let mut merged = serde_json::to_value(ChoreoConfig::default())
            .map_err(|e| ConfigError(format!("internal JSON error: {e}")))?;
        merge(&mut merged, overrides, "").map_err(ConfigError)?;
        let config: ChoreoConfig =
            serde_json::from_value(merged).map_err(|e| ConfigError(e.to_string()))?;
        config.validate()?;
        Ok(config)
    }

    /// The configuration as the TOML text of a model directory's `config.toml`.
    pub fn to_toml(&self) -> Result<String, FormatError> {
        Ok(toml::to_string(self)?)
    }

    /// Reads a model directory's `config.toml` as written by [`to_toml`](Self::to_toml): every
    /// key present, the values validated.
    pub fn from_model_file_text(text: &str) -> Result<Self, FormatError> {
        let config: ChoreoConfig = toml::from_str(text)?;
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
            (
                "[training]\nadam_epsilon = 0.0\n",
                "adam_epsilon must be finite and positive",
            ),
            (
                "[training]\ngradient_clip_norm = -1.0\n",
                "gradient_clip_norm must be finite and at least 0",
            ),
            (
                "[training]\nearly_stopping_min_delta = -0.5\n",
                "early_stopping_min_delta must be finite and at least 0",
            ),
        ] {
            let error = ChoreoConfig::from_toml_str(text).unwrap_err().to_string();
            assert!(error.contains(expected), "{text}: {error}");
        }
    }

    #[test]
    fn the_builtin_models_config_reads_and_writes_back_byte_for_byte() {
        // Written by the burn `Config` derive these types had before: the same keys, order
        // and values must come back, or published model directories would stop loading.
        let text = include_str!("../../../models/builtin/snapshots/builtin/config.toml");
        let config = ChoreoConfig::from_model_file_text(text).unwrap();
        assert_eq!(config.to_toml().unwrap(), text);
        assert_eq!((config.model.joints, config.fps), (17, 26.0));
        // A model file must hold every key: it is not laid over the defaults.
        let error = ChoreoConfig::from_model_file_text("fps = 26.0\n").unwrap_err();
        assert!(matches!(error, FormatError::Toml(_)), "{error:?}");
    }

    #[test]
    fn the_defaults_are_the_thesis_settings() {
        let config = ChoreoConfig::default();
        assert_eq!(config.fps, 26.0);
        assert_eq!(config.model, ModelConfig::new().with_joints(25));
        assert_eq!(
            (
                config.model.input_dim,
                config.model.hidden,
                config.model.lstm_layers
            ),
            (755, 300, 3)
        );
        assert_eq!(config.model.dropout, 0.4);
        assert_eq!(config.training.learning_rate, 0.006);
        assert_eq!(config.training.adam_epsilon, 1e-7);
        let thesis = TrainingConfig::thesis();
        assert_eq!((thesis.windows.length, thesis.windows.batch_size), (0, 1));
        assert_eq!(
            TrainingConfig::new().with_seed(7).with_epochs(3),
            TrainingConfig {
                seed: 7,
                epochs: 3,
                ..TrainingConfig::new()
            }
        );
    }

    #[test]
    fn a_file_error_names_the_file() {
        let dir = std::env::temp_dir().join(format!("choreo-config-test-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("typo.toml");
        std::fs::write(&path, "[training]\nepochz = 1\n").unwrap();
        let error = ChoreoConfig::from_toml_file(&path).unwrap_err();
        assert!(
            matches!(&error, FileError::Format { path: named, source: FormatError::Config(_) } if named == &path),
            "{error:?}"
        );
        let text = error.to_string();
        assert!(text.starts_with(&path.display().to_string()), "{text}");
        assert!(
            text.contains("line 2: unknown key \"training.epochz\""),
            "{text}"
        );
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
