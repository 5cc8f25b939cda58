//! Per-dimension standardisation of the audio features, fitted on the training split.
//!
//! Raw STFT magnitudes span four orders of magnitude; the network sees `(x - mean) / std`.

use serde::{Deserialize, Serialize};

use crate::data::Sequence;
use crate::error::{Result, ThesisError};

/// Smallest standard deviation used; constant dimensions are only centred.
const MIN_STD: f64 = 1e-6;

/// Mean and standard deviation of each feature dimension.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Normaliser {
    /// Per-dimension mean.
    pub mean: Vec<f32>,
    /// Per-dimension standard deviation (at least 1e-6).
    pub std: Vec<f32>,
}

impl Normaliser {
    /// Fits mean and standard deviation over every frame of `sequences` (in f64, so long
    /// training sets do not lose precision).
    pub fn fit(sequences: &[Sequence], dim: usize) -> Result<Self> {
        let mut sum = vec![0.0f64; dim];
        let mut sum_sq = vec![0.0f64; dim];
        let mut frames = 0usize;
        for sequence in sequences {
            sequence.check_feature_dim(dim)?;
            for frame in sequence.features.chunks_exact(dim) {
                for ((s, q), &x) in sum.iter_mut().zip(&mut sum_sq).zip(frame) {
                    *s += f64::from(x);
                    *q += f64::from(x) * f64::from(x);
                }
            }
            frames += sequence.frames;
        }
        if frames == 0 {
            return Err(ThesisError::NoData(
                "cannot fit the feature normaliser on zero frames".into(),
            ));
        }
        let n = frames as f64;
        let mean: Vec<f64> = sum.iter().map(|s| s / n).collect();
        let std = sum_sq
            .iter()
            .zip(&mean)
            .map(|(q, m)| ((q / n - m * m).max(0.0).sqrt()).max(MIN_STD) as f32)
            .collect();
        Ok(Self {
            mean: mean.iter().map(|&m| m as f32).collect(),
            std,
        })
    }

    /// Checks values read from a file: as many means as deviations, all finite, every
    /// deviation positive (a zero would divide every frame of that feature by zero).
    pub fn validate(&self) -> std::result::Result<(), String> {
        if self.mean.len() != self.std.len() {
            return Err(format!(
                "{} means but {} standard deviations",
                self.mean.len(),
                self.std.len()
            ));
        }
        if let Some(i) = self.mean.iter().position(|m| !m.is_finite()) {
            return Err(format!("mean {i} is {} (not finite)", self.mean[i]));
        }
        if let Some(i) = self.std.iter().position(|s| !(s.is_finite() && *s > 0.0)) {
            return Err(format!(
                "standard deviation {i} is {} (must be positive and finite)",
                self.std[i]
            ));
        }
        Ok(())
    }

    /// The feature dimension this normaliser was fitted on.
    pub fn dim(&self) -> usize {
        self.mean.len()
    }

    /// Standardises row-major frames `[frames, dim]` in place.
    pub fn apply(&self, features: &mut [f32]) {
        for frame in features.chunks_exact_mut(self.dim()) {
            for ((x, m), s) in frame.iter_mut().zip(&self.mean).zip(&self.std) {
                *x = (*x - m) / s;
            }
        }
    }
}
