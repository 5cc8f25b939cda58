//! The thesis music-to-motion LSTM in burn: train on paired audio features and joint
//! quaternions, checkpoint crash-safely, generate dances for songs of any length, evaluate.
#![warn(missing_docs)]

pub mod config;
pub mod data;
pub mod error;
mod fsutil;
pub mod generate;
pub mod lstm;
pub mod metrics;
pub mod model;
pub mod normaliser;
pub mod report;
pub mod skeleton;
pub mod store;
pub mod train;

pub use config::{ChoreoConfig, ModelConfig, TrainingConfig, WindowConfig};
pub use data::Sequence;
pub use error::{ModelError, Result};
pub use generate::{Choreographer, Dance};
pub use model::DanceModel;
pub use normaliser::Normaliser;
pub use skeleton::SkeletonHeader;
pub use train::{TrainEvent, TrainOptions, TrainProgress, TrainSummary, TrainingData, train};

/// The default CPU device: Flex, or NdArray when only the `ndarray` feature is enabled.
pub fn default_device() -> burn::tensor::Device {
    #[cfg(feature = "flex")]
    {
        burn::tensor::Device::flex()
    }
    #[cfg(all(not(feature = "flex"), feature = "ndarray"))]
    {
        burn::tensor::Device::ndarray()
    }
    #[cfg(not(any(feature = "flex", feature = "ndarray")))]
    {
        burn::tensor::Device::default()
    }
}
