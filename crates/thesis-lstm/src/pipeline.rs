//! The whole pipeline on files: train on a data-set folder, dance to a song file, evaluate on
//! a data-set folder. The CLI and the Python package are thin layers over these functions.

use std::ops::ControlFlow;
use std::path::Path;

use audio_features::{DecodeOptions, FeatureConfig, features_from_file};
use bvh::Bvh;
use dataset::{DataSet, LoadOptions, LoadedPair, Split};
use rotations::EulerOrder;
use serde::Serialize;

use crate::config::ChoreoConfig;
use crate::data::Sequence;
use crate::error::{Result, ThesisError};
use crate::generate::ThesisNetwork;
use crate::metrics::{NearestNeighbour, mean_angle_error_degrees, mean_pose, mse, sse};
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

/// The figures of one sequence (or of a whole split) for the model and both baselines.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Scores {
    /// Frames counted.
    pub frames: usize,
    /// The model's mean squared error of the quaternion features.
    pub model: Metric,
    /// The training set's mean pose, whatever the music.
    pub mean_pose: Metric,
    /// The training frame whose music is nearest (zero error on the training split itself).
    pub nearest_neighbour: Metric,
}

/// MSE, SSE and mean geodesic angle error of one predictor.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Metric {
    /// Mean squared error per quaternion component.
    pub mse: f64,
    /// Sum of squared errors.
    pub sse: f64,
    /// Mean angle between predicted and true joint rotations, in degrees.
    pub angle_deg: f64,
}

/// One row of an [`EvalReport`].
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct SequenceScores {
    /// The pair's name.
    pub name: String,
    /// `"train"` or `"val"` ([`Split::name`]).
    pub split: String,
    /// Its figures.
    pub scores: Scores,
}

/// The evaluation of a model on a data set, as the thesis reports it.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct EvalReport {
    /// Per sequence, training split first.
    pub sequences: Vec<SequenceScores>,
    /// All training frames together.
    pub train: Option<Scores>,
    /// All validation frames together.
    pub validation: Option<Scores>,
}

/// Evaluates `choreographer` on the data set in `data_dir`: per sequence and per split, the
/// model against the mean-pose and the music-nearest-neighbour baselines.
pub fn evaluate_on_dataset(
    network: &ThesisNetwork,
    data_dir: impl AsRef<Path>,
) -> Result<EvalReport> {
    let choreographer = network;
    let data_dir = data_dir.as_ref();
    let splits = load_dataset(data_dir, choreographer.config().fps)?;
    let output_dim = choreographer.config().model.output_dim();
    let input_dim = choreographer.config().model.input_dim;
    for named in splits.train.iter().chain(&splits.validation) {
        named.sequence.check_feature_dim(input_dim)?;
        named.sequence.check_target_dim(output_dim)?;
    }
    if splits.train.is_empty() {
        // Both baselines are made from the training split.
        return Err(ThesisError::NoData(format!(
            "{}: no pair in the training split, which the baselines need",
            data_dir.display()
        )));
    }
    let train: Vec<Sequence> = splits.train.iter().map(|n| n.sequence.clone()).collect();
    let pose = mean_pose(&train, output_dim);
    let standardised: Vec<Sequence> = train
        .into_iter()
        .map(|mut s| {
            choreographer.normaliser().apply(&mut s.features);
            s
        })
        .collect();
    let neighbours = NearestNeighbour::new(
        &standardised,
        input_dim,
        output_dim,
        &crate::default_device(),
    );
    drop(standardised);

    let mut report = EvalReport {
        sequences: Vec::new(),
        train: None,
        validation: None,
    };
    for (split, named_sequences) in [
        (Split::Train, &splits.train),
        (Split::Val, &splits.validation),
    ] {
        let mut all = Predictions::default();
        for named in named_sequences {
            let predictions = predict_all(choreographer, &neighbours, &pose, &named.sequence)?;
            report.sequences.push(SequenceScores {
                name: named.name.clone(),
                split: split.name().to_string(),
                scores: predictions.scores(),
            });
            all.extend(predictions);
        }
        let total = (all.frames > 0).then(|| all.scores());
        match split {
            Split::Train => report.train = total,
            _ => report.validation = total,
        }
    }
    Ok(report)
}

/// Predictions of the model and both baselines for the same frames.
#[derive(Default)]
struct Predictions {
    frames: usize,
    target: Vec<f32>,
    model: Vec<f32>,
    mean_pose: Vec<f32>,
    nearest_neighbour: Vec<f32>,
}

impl Predictions {
    fn extend(&mut self, other: Predictions) {
        self.frames += other.frames;
        self.target.extend(other.target);
        self.model.extend(other.model);
        self.mean_pose.extend(other.mean_pose);
        self.nearest_neighbour.extend(other.nearest_neighbour);
    }

    fn scores(&self) -> Scores {
        let metric = |prediction: &[f32]| Metric {
            mse: mse(prediction, &self.target),
            sse: sse(prediction, &self.target),
            angle_deg: mean_angle_error_degrees(prediction, &self.target),
        };
        Scores {
            frames: self.frames,
            model: metric(&self.model),
            mean_pose: metric(&self.mean_pose),
            nearest_neighbour: metric(&self.nearest_neighbour),
        }
    }
}

fn predict_all(
    choreographer: &ThesisNetwork,
    neighbours: &NearestNeighbour,
    pose: &[f32],
    sequence: &Sequence,
) -> Result<Predictions> {
    let mut standardised = sequence.features.clone();
    choreographer.normaliser().apply(&mut standardised);
    Ok(Predictions {
        frames: sequence.frames,
        target: sequence.targets.clone(),
        model: choreographer.predict(&sequence.features)?,
        mean_pose: pose.repeat(sequence.frames),
        nearest_neighbour: neighbours.predict(&standardised),
    })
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
