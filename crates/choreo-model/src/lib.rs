//! choreo's facade: dance to a song with the built-in model, load or train a model, and score
//! dances with the field's metrics. A song becomes a BVH dance in three lines:
//!
//! ```no_run
//! let choreographer = choreo_model::Choreographer::builtin(choreo_model::Method::Choreography)?;
//! let dance = choreographer.dance("song.mp3", &choreo_model::DanceOptions::default())?;
//! dance.motion.save("dance.bvh", &choreo_model::bvh::WriteOptions::default())?;
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```
//!
//! Two generators stand behind [`Choreographer`] ([`Method`]):
//! - **choreography** (the default, crate [`choreography`]): real motion cut at its beats and
//!   re-composed on the new song's beats;
//! - **thesis** (crate [`thesis`]): the thesis's music-to-motion LSTM, a baseline.
//!
//! Training: [`train_choreography`] builds the default generator's model from a data set;
//! [`thesis::train_on_dataset`] trains the network (with [`evaluation::loss::loss_plot`] as
//! its `loss_plot`, for `loss_curve.png`). Evaluation: [`evaluation`] makes the dance metrics
//! table of `choreo eval` (crate `choreo-evaluation`, re-exported with the facade's generators
//! plugged in; [`tempo_checks`] are its tempo checks). Retargeting: [`Choreographer::dance_as`] dances as a
//! [`Character`] (any skeleton, crate [`retarget`]); [`import_bvh_pairs`] turns dances of any
//! skeleton into a data set on [`library_skeleton`]. The building blocks are re-exported:
//! [`bvh`], [`rotations`], [`audio_features`], [`dataset`], [`render`], [`gltf`] (glTF
//! export), [`retarget`], [`dance_metrics`].
#![warn(missing_docs)]

mod builtin;
mod character;
pub mod error;
pub mod evaluation;
mod generator;
mod model_dir;
pub mod style;

pub use ::metrics as dance_metrics;
pub use atomic_file;
pub use audio_features;
pub use bvh;
pub use choreo_evaluation::tempo_checks;
pub use choreography;
pub use dataset;
pub use gltf_export as gltf;
pub use render;
pub use retarget;
pub use rotations;
pub use thesis_lstm as thesis;

pub use builtin::{
    import_bvh_pairs, library_skeleton, style_classifier as builtin_style_classifier,
};
pub use character::Character;
pub use choreography::{Area, DanceOptions, Direction, KeyPose};
pub use error::{ErrorKind, ModelError, Result};
pub use generator::{
    ANALYSIS_SAMPLE_RATE, Choreographer, GeneratedDance, Method, load_choreography_pairs,
    train_choreography,
};
pub use model_dir::{ModelDir, methods_in};
