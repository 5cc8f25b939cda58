//! The two baselines of the thesis's evaluation, one that ignores and one that only looks up
//! the music. The scores themselves (MSE and SSE of the quaternion features, the mean geodesic
//! joint-angle error) are the metrics crate's ([`::metrics::rotation_error`]), re-exported.

use burn::tensor::{Device, Tensor, TensorData};

pub use ::metrics::rotation_error::{mean_angle_error_degrees, mse, sse};

use crate::data::Sequence;

/// The mean target frame of the training set `[4 * joints]`: the baseline that ignores music.
pub fn mean_pose(train: &[Sequence], output_dim: usize) -> Vec<f32> {
    let mut sum = vec![0.0f64; output_dim];
    let mut frames = 0;
    for sequence in train {
        for frame in sequence.targets.chunks_exact(output_dim) {
            for (s, &x) in sum.iter_mut().zip(frame) {
                *s += f64::from(x);
            }
        }
        frames += sequence.frames;
    }
    sum.iter()
        .map(|s| (s / frames.max(1) as f64) as f32)
        .collect()
}

/// The music-nearest-neighbour baseline: for every query frame, the target frame of the
/// training frame whose (standardised) audio features are nearest in Euclidean distance.
///
/// Distances are computed as `|a|^2 - 2 a.b + |b|^2` with one matmul per block of query frames
/// on `device`.
pub struct NearestNeighbour {
    reference_features: Tensor<2>,
    reference_norms: Tensor<2>,
    reference_targets: Vec<f32>,
    input_dim: usize,
    output_dim: usize,
}

impl NearestNeighbour {
    /// Indexes every frame of `train` (features already standardised).
    pub fn new(train: &[Sequence], input_dim: usize, output_dim: usize, device: &Device) -> Self {
        let features: Vec<f32> = train
            .iter()
            .flat_map(|s| s.features.iter().copied())
            .collect();
        let targets: Vec<f32> = train
            .iter()
            .flat_map(|s| s.targets.iter().copied())
            .collect();
        let frames = features.len() / input_dim;
        let reference =
            Tensor::<2>::from_data(TensorData::new(features, [frames, input_dim]), device);
        let norms = reference.clone().square().sum_dim(1).reshape([1, frames]);
        Self {
            reference_features: reference.transpose(),
            reference_norms: norms,
            reference_targets: targets,
            input_dim,
            output_dim,
        }
    }

    /// Targets `[frames, output_dim]` of the nearest training frame of each query frame.
    pub fn predict(&self, features: &[f32]) -> Vec<f32> {
        const BLOCK: usize = 256;
        let device = self.reference_features.device();
        let mut out = Vec::with_capacity(features.len() / self.input_dim * self.output_dim);
        for block in features.chunks(BLOCK * self.input_dim) {
            let rows = block.len() / self.input_dim;
            let query = Tensor::<2>::from_data(
                TensorData::new(block.to_vec(), [rows, self.input_dim]),
                &device,
            );
            // |a|^2 is the same for every reference frame of a row, so it does not change the argmin.
            let distance = self.reference_norms.clone()
                - query
                    .matmul(self.reference_features.clone())
                    .mul_scalar(2.0);
            let nearest = distance
                .argmin(1)
                .into_data()
                .convert::<i64>()
                .try_into_vec::<i64>()
                .unwrap_or_default();
            for index in nearest {
                let i = index as usize * self.output_dim;
                out.extend_from_slice(&self.reference_targets[i..i + self.output_dim]);
            }
        }
        out
    }
}
