//! A trained model loaded from its directory, and dance generation for songs of any length.

use std::path::Path;

use burn::tensor::{Device, Tensor, TensorData};
use rotations::{DQuat, make_hemisphere_continuous};

use crate::config::ChoreoConfig;
use crate::error::{Result, ThesisError};
use crate::model::DanceModel;
use crate::normaliser::Normaliser;
use crate::skeleton::SkeletonHeader;
use crate::store::{Pointer, load_snapshot};

/// Frames per forward pass when generating: the LSTM state carries over between chunks, so the
/// result equals one pass over the whole song while memory stays bounded.
pub const DEFAULT_CHUNK_FRAMES: usize = 1024;

/// Generated motion: one unit quaternion per joint and frame, signs continuous over time.
#[derive(Clone, Debug, PartialEq)]
pub struct Dance {
    /// Number of frames.
    pub frames: usize,
    /// Joints per frame, in skeleton order.
    pub joints: usize,
    /// Frames per second.
    pub fps: f64,
    /// Rotations `[frames, joints]`, row-major.
    pub rotations: Vec<DQuat>,
}

impl Dance {
    /// The rotations of frame `index`.
    pub fn frame(&self, index: usize) -> &[DQuat] {
        &self.rotations[index * self.joints..(index + 1) * self.joints]
    }

    /// The rotations as `(x, y, z, w)` components `[frames, joints, 4]`.
    pub fn to_xyzw(&self) -> Vec<f32> {
        self.rotations
            .iter()
            .flat_map(|q| [q.x as f32, q.y as f32, q.z as f32, q.w as f32])
            .collect()
    }
}

/// A trained model with its normaliser and skeleton, ready to dance.
#[derive(Debug)]
pub struct ThesisNetwork {
    config: ChoreoConfig,
    normaliser: Normaliser,
    skeleton: SkeletonHeader,
    model: DanceModel,
    device: Device,
}

impl ThesisNetwork {
    /// Loads the model of a model directory (the snapshot its `MODEL` file names), checking
    /// that config, weights, normaliser and skeleton belong together.
    pub fn load(dir: impl AsRef<Path>, device: &Device) -> Result<Self> {
        let dir = dir.as_ref();
        let snapshot = load_snapshot(dir, Pointer::Model, device)?;
        let weights = snapshot.path.join("weights.bpk");
        let network = Self {
            config: snapshot.config,
            normaliser: snapshot.normaliser,
            skeleton: snapshot.skeleton,
            model: snapshot.model,
            device: device.clone(),
        };
        // One frame of silence through the network: a NaN or infinity anywhere in the weights
        // reaches the output (every unit feeds every later one), and would otherwise give a
        // motionless dance with exit 0.
        let probe = network.predict(&vec![0.0; network.config.model.input_dim])?;
        if probe.iter().any(|v| !v.is_finite()) {
            return Err(ThesisError::Weights {
                path: weights,
                source: crate::error::WeightsError::NotFinite,
            });
        }
        Ok(network)
    }

    /// The configuration the model was trained with.
    pub fn config(&self) -> &ChoreoConfig {
        &self.config
    }

    /// The skeleton the model's joints belong to.
    pub fn skeleton(&self) -> &SkeletonHeader {
        &self.skeleton
    }

    /// The feature standardisation fitted on the training data.
    pub fn normaliser(&self) -> &Normaliser {
        &self.normaliser
    }

    /// The network.
    pub fn model(&self) -> &DanceModel {
        &self.model
    }

    /// Raw network outputs `[frames, 4 * joints]` for audio features `[frames, input_dim]`:
    /// what the training loss compares with the targets.
    pub fn predict(&self, features: &[f32]) -> Result<Vec<f32>> {
        self.predict_chunked(features, DEFAULT_CHUNK_FRAMES, |_, _| {})
    }

    /// [`predict`](Self::predict) in chunks of `chunk_frames`, calling `on_progress(done, total)`
    /// after each.
    pub fn predict_chunked(
        &self,
        features: &[f32],
        chunk_frames: usize,
        mut on_progress: impl FnMut(usize, usize),
    ) -> Result<Vec<f32>> {
        let dim = self.config.model.input_dim;
        if !features.len().is_multiple_of(dim) {
            return Err(ThesisError::shape(
                "audio features",
                format!("a multiple of the model's feature dimension {dim}"),
                format!("{} values", features.len()),
            ));
        }
        // Each chunk's tensors reuse the memory of the last one's (see `allocator`).
        crate::allocator::keep_freed_memory();
        let frames = features.len() / dim;
        let mut output = Vec::with_capacity(frames * self.config.model.output_dim());
        let mut states = None;
        for (index, chunk) in features.chunks(chunk_frames.max(1) * dim).enumerate() {
            let mut chunk = chunk.to_vec();
            self.normaliser.apply(&mut chunk);
            let rows = chunk.len() / dim;
            let input =
                Tensor::<3>::from_data(TensorData::new(chunk, [1, rows, dim]), &self.device);
            let (out, next) = self.model.forward_with_state(input, states);
            states = Some(next);
            let values = out.into_data().try_into_vec::<f32>().map_err(|e| {
                ThesisError::InvalidConfig(format!(
                    "the network's output is not f32 ({e:?}): was the backend's float \
                             type changed?"
                ))
            })?;
            output.extend_from_slice(&values);
            on_progress((index * chunk_frames.max(1) + rows).min(frames), frames);
        }
        Ok(output)
    }

    /// Generates a dance for audio features `[frames, input_dim]` (extracted like the training
    /// data's): per-joint quaternions, normalised and sign-continuous over time.
    pub fn generate(&self, features: &[f32]) -> Result<Dance> {
        let raw = self.predict(features)?;
        Ok(raw_to_dance(
            &raw,
            self.config.model.joints,
            self.config.fps,
        ))
    }
}

/// Normalises raw network outputs `[frames, 4 * joints]` into unit quaternions and makes each
/// joint's sequence hemisphere-continuous. A zero output becomes the identity.
pub fn raw_to_dance(raw: &[f32], joints: usize, fps: f64) -> Dance {
    let frames = raw.len() / (4 * joints).max(1);
    let mut rotations: Vec<DQuat> = raw
        .chunks_exact(4)
        .map(|c| {
            let q = DQuat::from_xyzw(c[0].into(), c[1].into(), c[2].into(), c[3].into());
            if q.length_squared() > 1e-12 {
                q.normalize()
            } else {
                DQuat::IDENTITY
            }
        })
        .collect();
    let mut track = Vec::with_capacity(frames);
    for joint in 0..joints {
        track.clear();
        track.extend((0..frames).map(|f| rotations[f * joints + joint]));
        make_hemisphere_continuous(&mut track);
        for (f, q) in track.iter().enumerate() {
            rotations[f * joints + joint] = *q;
        }
    }
    Dance {
        frames,
        joints,
        fps,
        rotations,
    }
}
