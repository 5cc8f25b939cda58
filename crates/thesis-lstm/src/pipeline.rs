//! The whole pipeline on files: train on a data-set folder, dance to a song file. The CLI and
//! the Python package are thin layers over these functions; the thesis's evaluation on a
//! data-set folder (the model against its two baselines) is `choreo_evaluation::thesis_scores`.

use std::ops::ControlFlow;
use std::path::Path;

use audio_features::{DecodeOptions, FeatureConfig, features_from_file};
use bvh::Bvh;
use dataset::{DataSet, LoadOptions, LoadedPair, Split};
use rotations::EulerOrder;

use crate::config::ChoreoConfig;
use crate::data::Sequence;
use crate::error::{Result, ThesisError};
use crate::generate::ThesisNetwork;
use crate::skeleton::SkeletonHeader;
use crate::targets::canonicalise_targets;
use crate::train::{TrainOptions, TrainProgress, TrainSummary, TrainingData, train};

/// The Euler order of generated BVH files (the thesis's and the data set's).
pub const DANCE_ROTATION_ORDER: EulerOrder = EulerOrder::ZXY;

/// A data set loaded for the model: sequences by split and the skeleton of the motions.
#[derive(Clone, Debug)]
pub struct DatasetSplits {
    /// The pairs of the training split (pairs without a split count as training).
    pub train: Vec<NamedSequence>,
    /// The pairs of the validation split.
    pub validation: Vec<NamedSequence>,
    /// The skeleton of the first motion (every motion of a data set shares it).
    pub skeleton: SkeletonHeader,
}

/// A sequence with the name of its data-set pair.
#[derive(Clone, Debug)]
pub struct NamedSequence {
    /// The pair's name, e.g. `DANCE_W_3`.
    pub name: String,
    /// Its features and quaternion targets.
    pub sequence: Sequence,
}

/// Loads a data-set folder (a `dataset.toml` or stem pairs) with features at `fps` frames per
/// second, split by the manifest's `split` (test pairs are left out).
pub fn load_dataset(data_dir: impl AsRef<Path>, fps: f64) -> Result<DatasetSplits> {
    let data_dir = data_dir.as_ref();
    let set = DataSet::open(data_dir)?;
    let options = LoadOptions {
        features: feature_config(fps),
        ..LoadOptions::default()
    };
    let pairs = set.load(&options)?;
    let first = pairs.first().ok_or_else(|| {
        ThesisError::NoData(format!("{}: the data set has no pairs", data_dir.display()))
    })?;
    let skeleton = SkeletonHeader::new(first.motion.skeleton.clone());
    let mut splits = DatasetSplits {
        train: Vec::new(),
        validation: Vec::new(),
        skeleton,
    };
    for pair in pairs {
        let split = pair.split.unwrap_or(Split::Train);
        let named = NamedSequence {
            name: pair.name.clone(),
            sequence: to_sequence(pair)?,
        };
        match split {
            Split::Train => splits.train.push(named),
            Split::Val => splits.validation.push(named),
            Split::Test => {}
        }
    }
    Ok(splits)
}

/// Trains a model into `model_dir` on the data set in `data_dir` (its training split; the
/// validation split drives early stopping).
///
/// The feature dimension, the number of joints and the frame rate are taken from the data:
/// `config`'s `input_dim`, `joints` are overridden, and its `fps` selects the feature rate.
/// `on_progress` can stop training by returning [`ControlFlow::Break`], as for [`train`].
pub fn train_on_dataset(
    data_dir: impl AsRef<Path>,
    model_dir: impl AsRef<Path>,
    config: &ChoreoConfig,
    options: &TrainOptions,
    on_progress: impl FnMut(&TrainProgress) -> ControlFlow<()>,
) -> Result<TrainSummary> {
    let (data_dir, model_dir) = (data_dir.as_ref(), model_dir.as_ref());
    let splits = load_dataset(data_dir, config.fps)?;
    let first = splits.train.first().ok_or_else(|| {
        ThesisError::NoData(format!(
            "{}: no pair in the training split",
            data_dir.display()
        ))
    })?;
    let frames = first.sequence.frames;
    let model = config
        .model
        .clone()
        .with_input_dim(first.sequence.features.len() / frames)
        .with_joints(first.sequence.targets.len() / frames / 4);
    let config = ChoreoConfig {
        model,
        ..config.clone()
    };
    let data = TrainingData {
        train: splits.train.into_iter().map(|n| n.sequence).collect(),
        validation: splits.validation.into_iter().map(|n| n.sequence).collect(),
        skeleton: splits.skeleton,
    };
    train(model_dir, &data, &config, options, on_progress)
}

impl ThesisNetwork {
    /// Dances to the song at `audio_path`: its features, the model's quaternions, a BVH with
    /// the training skeleton in ZXY order at the model's frame rate.
    pub fn dance(&self, audio_path: impl AsRef<Path>) -> Result<Bvh> {
        let audio_path = audio_path.as_ref();
        self.dance_with_progress(audio_path, |_, _| {})
    }

    /// [`dance`](Self::dance), calling `on_progress(frames_done, frames)` while generating.
    pub fn dance_with_progress(
        &self,
        audio_path: &Path,
        on_progress: impl FnMut(usize, usize),
    ) -> Result<Bvh> {
        let fps = self.config().fps;
        let (features, _report) =
            features_from_file(audio_path, &feature_config(fps), &DecodeOptions::default())?;
        if features.frames == 0 {
            return Err(ThesisError::NoData(format!(
                "{}: the song is too short for one frame",
                audio_path.display()
            )));
        }
        let raw = self.predict_chunked(
            &features.data,
            crate::generate::DEFAULT_CHUNK_FRAMES,
            on_progress,
        )?;
        self.raw_to_motion(&raw).map_err(|e| match e {
            ThesisError::BuildMotion { source, .. } => ThesisError::BuildMotion {
                what: format!("the dance for {}", audio_path.display()),
                source,
            },
            other => other,
        })
    }

    /// The dance for audio features `[frames, input_dim]` (extracted like the training data's)
    /// as a BVH with the training skeleton in ZXY order at the model's frame rate: what
    /// [`dance`](Self::dance) does after computing a song's features.
    pub fn dance_to_features(&self, features: &[f32]) -> Result<Bvh> {
        let raw = self.predict(features)?;
        self.raw_to_motion(&raw)
    }

    /// Raw network outputs (or targets) `[frames, 4 * joints]` as a BVH of the model's skeleton.
    pub fn raw_to_motion(&self, raw: &[f32]) -> Result<Bvh> {
        let fps = self.config().fps;
        let dance = crate::generate::raw_to_dance(raw, self.config().model.joints, fps);
        Bvh::from_quaternions(
            self.skeleton().skeleton(),
            &dance.to_xyzw(),
            fps,
            DANCE_ROTATION_ORDER,
        )
        .map_err(|source| ThesisError::BuildMotion {
            what: "the dance".into(),
            source,
        })
    }
}

/// The `stft755` features at `fps` frames per second (the thesis's settings otherwise).
pub fn feature_config(fps: f64) -> FeatureConfig {
    FeatureConfig {
        fps: fps.round() as u32,
        ..FeatureConfig::default()
    }
}

fn to_sequence(pair: LoadedPair) -> Result<Sequence> {
    let frames = pair.frames;
    let mut features = pair.audio_features.data;
    features.truncate(frames * pair.audio_features.dim);
    let mut targets = pair.quaternions.values;
    // Joint 0 of the skeleton is its root; its rotation is in world axes.
    let first_is_root = pair.quaternions.joints.first() == Some(&0);
    canonicalise_targets(&mut targets, pair.quaternions.joints.len(), first_is_root);
    Sequence::new(features, targets, frames)
}
