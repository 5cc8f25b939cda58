//! The thesis's evaluation of its network on a data set (`choreo model eval`, the Python
//! package's `evaluate`): per sequence and per split, the network's MSE, SSE and mean joint-angle
//! error (the metrics crate's [`metrics::rotation_error`]) against two baselines, the training
//! split's mean pose and the music-nearest-neighbour frame.

use std::path::Path;

use dataset::Split;
use metrics::rotation_error::{mean_angle_error_degrees, mse, sse};
use serde::Serialize;
use thesis_lstm::metrics::{NearestNeighbour, mean_pose};
use thesis_lstm::{Sequence, ThesisNetwork, load_dataset};

use crate::error::{EvalError, Result};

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
        return Err(EvalError::NoData(format!(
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
        &thesis_lstm::default_device(),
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
