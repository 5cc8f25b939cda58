//! Hyper-parameters of the network and of training, serialised as TOML in a model directory.

use burn::config::Config;

use crate::error::ModelError;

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
    pub fn validate(&self) -> Result<(), ModelError> {
        if self.input_dim == 0 || self.joints == 0 || self.hidden == 0 || self.lstm_layers == 0 {
            return Err(ModelError::InvalidConfig(format!(
                "model sizes must be positive: input_dim {}, joints {}, hidden {}, lstm_layers {}",
                self.input_dim, self.joints, self.hidden, self.lstm_layers
            )));
        }
        if !(0.0..1.0).contains(&self.dropout) {
            return Err(ModelError::InvalidConfig(format!(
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
    pub fn validate(&self) -> Result<(), ModelError> {
        let w = &self.windows;
        if w.batch_size == 0 {
            return Err(ModelError::InvalidConfig(
                "batch_size must be positive".into(),
            ));
        }
        if w.length > 0 && w.stride == 0 {
            return Err(ModelError::InvalidConfig(
                "window stride must be positive when windows are used".into(),
            ));
        }
        if self.learning_rate.is_nan() || self.learning_rate <= 0.0 {
            return Err(ModelError::InvalidConfig(format!(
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
    /// Frames per second of both the audio features and the motion.
    #[config(default = 30.0)]
    pub fps: f64,
}
