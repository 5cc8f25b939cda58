//! Paired training data in memory and how it is cut into padded, masked batches.

use burn::tensor::{Device, Tensor, TensorData};

use crate::config::WindowConfig;
use crate::error::{Result, ThesisError};

/// One song with its dance: `frames` rows of audio features and of quaternion targets, both
/// row-major.
#[derive(Clone, Debug, PartialEq)]
pub struct Sequence {
    /// Audio features `[frames, input_dim]`.
    pub features: Vec<f32>,
    /// Quaternion targets `[frames, 4 * joints]`, `(x, y, z, w)` per joint.
    pub targets: Vec<f32>,
    /// Number of frames.
    pub frames: usize,
}

impl Sequence {
    /// Pairs features and targets, checking that both have `frames` rows.
    pub fn new(features: Vec<f32>, targets: Vec<f32>, frames: usize) -> Result<Self> {
        if frames == 0
            || !features.len().is_multiple_of(frames)
            || !targets.len().is_multiple_of(frames)
        {
            return Err(ThesisError::shape(
                "sequence",
                format!("features and targets with {frames} rows each"),
                format!(
                    "{} feature values and {} target values",
                    features.len(),
                    targets.len()
                ),
            ));
        }
        Ok(Self {
            features,
            targets,
            frames,
        })
    }

    /// Fails unless the features have `dim` values per frame.
    pub fn check_feature_dim(&self, dim: usize) -> Result<()> {
        if self.features.len() != self.frames * dim {
            return Err(ThesisError::Mismatch {
                path: "training data".into(),
                what: "audio feature dimension".into(),
                expected: dim.to_string(),
                found: format!("{} values over {} frames", self.features.len(), self.frames),
            });
        }
        Ok(())
    }

    /// Fails unless the targets have `dim` values per frame.
    pub fn check_target_dim(&self, dim: usize) -> Result<()> {
        if self.targets.len() != self.frames * dim {
            return Err(ThesisError::Mismatch {
                path: "training data".into(),
                what: "quaternion target dimension (4 x joints)".into(),
                expected: dim.to_string(),
                found: format!("{} values over {} frames", self.targets.len(), self.frames),
            });
        }
        Ok(())
    }
}

/// A stretch of one sequence used as one batch row.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Window {
    /// Index of the sequence.
    pub sequence: usize,
    /// First frame.
    pub start: usize,
    /// Number of frames.
    pub len: usize,
}

/// Cuts every sequence into windows of `config.length` frames every `config.stride` frames;
/// the last window of a sequence ends at its last frame, so every frame is covered and no
/// window is shorter than `length` unless its sequence is. `length == 0` gives whole sequences.
pub fn plan_windows(frames_per_sequence: &[usize], config: &WindowConfig) -> Vec<Window> {
    let mut windows = Vec::new();
    for (sequence, &frames) in frames_per_sequence.iter().enumerate() {
        if config.length == 0 || frames <= config.length {
            windows.push(Window {
                sequence,
                start: 0,
                len: frames,
            });
            continue;
        }
        let mut start = 0;
        while start + config.length <= frames {
            windows.push(Window {
                sequence,
                start,
                len: config.length,
            });
            start += config.stride;
        }
        let last_end = windows.last().map_or(0, |w| w.start + w.len);
        if last_end < frames {
            windows.push(Window {
                sequence,
                start: frames - config.length,
                len: config.length,
            });
        }
    }
    windows
}

/// A padded batch on a device: features `[B, T, input]`, targets and mask `[B, T, output]`
/// (mask 1 on real frames, 0 on padding), and the number of real values.
#[derive(Clone, Debug)]
pub struct Batch {
    /// Standardised audio features.
    pub features: Tensor<3>,
    /// Quaternion targets.
    pub targets: Tensor<3>,
    /// 1 where a frame is real, 0 where it is padding.
    pub mask: Tensor<3>,
    /// Number of target values that count (real frames x output dimension).
    pub counted: usize,
}

/// Stacks `windows` of (already standardised) `sequences` into one zero-padded batch.
pub fn make_batch(
    sequences: &[Sequence],
    windows: &[Window],
    input_dim: usize,
    output_dim: usize,
    device: &Device,
) -> Batch {
    let batch = windows.len();
    let time = windows.iter().map(|w| w.len).max().unwrap_or(0);
    let mut features = vec![0.0f32; batch * time * input_dim];
    let mut targets = vec![0.0f32; batch * time * output_dim];
    let mut mask = vec![0.0f32; batch * time * output_dim];
    for (row, window) in windows.iter().enumerate() {
        let sequence = &sequences[window.sequence];
        let frames = window.start..window.start + window.len;
        let f_src = &sequence.features[frames.start * input_dim..frames.end * input_dim];
        let t_src = &sequence.targets[frames.start * output_dim..frames.end * output_dim];
        let f_dst = row * time * input_dim;
        let t_dst = row * time * output_dim;
        features[f_dst..f_dst + f_src.len()].copy_from_slice(f_src);
        targets[t_dst..t_dst + t_src.len()].copy_from_slice(t_src);
        mask[t_dst..t_dst + t_src.len()].fill(1.0);
    }
    let counted = windows.iter().map(|w| w.len).sum::<usize>() * output_dim;
    Batch {
        features: Tensor::from_data(TensorData::new(features, [batch, time, input_dim]), device),
        targets: Tensor::from_data(TensorData::new(targets, [batch, time, output_dim]), device),
        mask: Tensor::from_data(TensorData::new(mask, [batch, time, output_dim]), device),
        counted,
    }
}

/// Mean squared error over the real frames only: padding never counts.
pub fn masked_mse(prediction: Tensor<3>, batch: &Batch) -> Tensor<1> {
    let error = (prediction - batch.targets.clone()).square() * batch.mask.clone();
    error.sum().div_scalar(batch.counted.max(1) as f32)
}

/// A small, stable pseudo-random generator (SplitMix64) for shuffling: the same seed gives the
/// same order on every platform and every version of this crate, which resuming relies on.
#[derive(Clone, Debug)]
pub struct Shuffler(random::SplitMix64);

impl Shuffler {
    /// A generator for `seed` and `epoch`.
    pub fn new(seed: u64, epoch: u64) -> Self {
        Self(random::SplitMix64::new(
            seed ^ epoch.wrapping_mul(random::GOLDEN_GAMMA),
        ))
    }

    /// Fisher-Yates shuffle.
    pub fn shuffle<T>(&mut self, items: &mut [T]) {
        self.0.shuffle(items);
    }
}
