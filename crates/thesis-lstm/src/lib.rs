//! The thesis music-to-motion LSTM in burn: train on paired audio features and joint
//! quaternions, checkpoint crash-safely, generate dances for songs of any length, evaluate.
//!
//! The network ([`DanceModel`]) is `Linear(755 -> 300)` -> 3 x LSTM(300) with dropout 0.4 ->
//! `Linear(300 -> 4J)`, trained with Adam (learning rate 0.006, epsilon 1e-7) on an MSE that
//! ignores padded frames. Its LSTM ([`lstm::KerasLstm`]) has Keras's layout, one bias per gate,
//! so the thesis model counts 2 420 500 parameters like the TensorFlow original (burn's
//! `nn::Lstm` would count 2 424 100 and runs several times slower on CPU).
//!
//! Everything works on in-memory arrays ([`Sequence`]: features `[T, D]`, targets `[T, 4J]`);
//! file formats belong to the `bvh`, `audio-features` and `dataset` crates. The backend is
//! chosen at run time by the device: [`default_device`] is Flex, or NdArray with the `ndarray`
//! feature only.
//!
//! ```
//! use thesis_lstm::*;
//!
//! // A toy pair: 2 feature dimensions, 1 joint turning about z with the "music".
//! let frames = 24;
//! let features: Vec<f32> = (0..frames).flat_map(|f| [(f as f32 * 0.3).sin(), 1.0]).collect();
//! let targets: Vec<f32> = (0..frames)
//!     .flat_map(|f| { let a = (f as f32 * 0.3).sin() * 0.2; [0.0, 0.0, a.sin(), a.cos()] })
//!     .collect();
//! let song = Sequence::new(features.clone(), targets, frames)?;
//! let data = TrainingData {
//!     train: vec![song.clone()],
//!     validation: vec![song],
//!     skeleton: SkeletonHeader::parse("HIERARCHY\nROOT Hips\n{\n  OFFSET 0 0 0\n  CHANNELS 3 Zrotation Xrotation Yrotation\n}\n").unwrap(),
//! };
//! let model = ModelConfig::new().with_input_dim(2).with_joints(1).with_hidden(8).with_lstm_layers(1);
//! let training = TrainingConfig::thesis().with_epochs(3);
//! let dir = std::env::temp_dir().join(format!("choreo-doc-{}", std::process::id()));
//! let summary = train(&dir, &data, &ChoreoConfig::new(model, training), &TrainOptions::default(), |p| {
//!     if p.event == TrainEvent::EpochEnd { println!("epoch {} val {:?}", p.epoch, p.val_loss) }
//!     std::ops::ControlFlow::Continue(()) // `Break` would stop training, checkpoint saved
//! })?;
//! assert_eq!(summary.epochs, 3);
//!
//! let network = ThesisNetwork::load(&dir, &default_device())?;
//! let dance = network.generate(&features)?;
//! assert_eq!((dance.frames, dance.joints), (frames, 1));
//! assert!((dance.frame(0)[0].length() - 1.0).abs() < 1e-9);
//! # std::fs::remove_dir_all(&dir).unwrap();
//! # Ok::<(), ThesisError>(())
//! ```
#![warn(missing_docs)]

pub mod allocator;
pub mod config;
pub mod data;
pub mod error;
mod fsutil;
pub mod generate;
pub mod lstm;
pub mod lstm_kernel;
pub mod lstm_op;
pub mod metrics;
pub mod model;
pub mod normaliser;
pub mod pipeline;
pub mod report;
pub mod skeleton;
pub mod store;
pub mod targets;
pub mod train;

pub use config::{ChoreoConfig, ModelConfig, TrainingConfig, WindowConfig};
pub use data::Sequence;
pub use error::{ConfigError, FileError, FormatError, Result, ThesisError, WeightsError};
pub use generate::{Dance, ThesisNetwork};
pub use model::DanceModel;
pub use normaliser::Normaliser;
pub use pipeline::{load_dataset, train_on_dataset};
pub use report::LossPlot;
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
