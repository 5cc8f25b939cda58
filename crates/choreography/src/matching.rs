//! How well a unit's motion suits a beat of music: the match the synthesis maximises.
//!
//! Descriptors are standardised with the training units' mean and standard deviation. Four
//! matches, compared by ablation in `choreo eval`:
//! - [`MatchKind::Random`]: no music at all (every unit scores 0): a random walk on the graph.
//! - [`MatchKind::TempoEnergy`]: units from songs of the same local tempo whose motion is as
//!   energetic as the music is loud (standardised mean speed against standardised onset
//!   strength).
//! - [`MatchKind::MusicNeighbour`]: units whose own music sounds most like this beat (the
//!   pairs say which motion went with which music; nearest neighbour in descriptor space).
//! - [`MatchKind::Learned`]: a ridge regression fitted on the pairs predicts the motion
//!   descriptor from the music descriptor; a unit scores by how close its motion is to the
//!   prediction.
//!
//! The default is the one that wins the ablation of `choreo eval` on the shared data's
//! validation songs (built-in library): tempo and energy. Its dances align their kinematic beats
//! with the song's best (beat alignment 0.058 above a swapped song's, against 0.046 for the
//! learned match and 0.002 for the random walk) and are the smoothest and nearest to the real
//! dances (FID_k 21.9, the real dances' 22.7; jerk 1.18x the real dancers'), against 31.1 and
//! 1.33x for the learned match, 34.3 and 1.42x for the random walk and 237 and 2.80x for the
//! music neighbour, which strings one training dance's units together (its music is nearest to
//! everything). The learned match has the better tempo figure (motion period 0.057 from a whole
//! number of beats, against 0.090; both within 5 % on every song). The others stay selectable
//! for the ablation.

use serde::{Deserialize, Serialize};

use crate::music::{BANDS, MUSIC_DIM};
use crate::units::{MOTION_DIM, Unit};

/// Which music-to-motion match the synthesis uses.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize, Default)]
#[serde(rename_all = "kebab-case")]
pub enum MatchKind {
    /// No music: a random walk on the graph.
    Random,
    /// Tempo and energy only.
    #[default]
    TempoEnergy,
    /// The unit whose own music is nearest.
    MusicNeighbour,
    /// Ridge regression from music to motion.
    Learned,
}

impl MatchKind {
    /// Every kind, in ablation order.
    pub const ALL: [MatchKind; 4] = [
        MatchKind::Random,
        MatchKind::TempoEnergy,
        MatchKind::MusicNeighbour,
        MatchKind::Learned,
    ];

    /// Its name on the command line.
    pub fn name(self) -> &'static str {
        match self {
            MatchKind::Random => "random",
            MatchKind::TempoEnergy => "tempo-energy",
            MatchKind::MusicNeighbour => "music-neighbour",
            MatchKind::Learned => "learned",
        }
    }

    /// The kind of a name, if any.
    pub fn from_name(name: &str) -> Option<MatchKind> {
        MatchKind::ALL.into_iter().find(|k| k.name() == name)
    }
}

/// Per-dimension mean and standard deviation.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Standardiser {
    /// Means.
    pub mean: Vec<f32>,
    /// Standard deviations (at least 1e-6).
    pub std: Vec<f32>,
}

impl Standardiser {
    /// Fitted on `rows`.
    pub fn fit<const D: usize>(rows: impl Iterator<Item = [f32; D]> + Clone) -> Standardiser {
        let n = rows.clone().count().max(1) as f64;
        let mut mean = [0.0f64; D];
        for row in rows.clone() {
            for (m, v) in mean.iter_mut().zip(row) {
                *m += f64::from(v) / n;
            }
        }
        let mut var = [0.0f64; D];
        for row in rows {
            for ((s, v), m) in var.iter_mut().zip(row).zip(&mean) {
                *s += (f64::from(v) - m).powi(2) / n;
            }
        }
        Standardiser {
            mean: mean.iter().map(|&m| m as f32).collect(),
            std: var.iter().map(|&v| (v.sqrt() as f32).max(1e-6)).collect(),
        }
    }

    /// `row` standardised.
    pub fn apply<const D: usize>(&self, row: &[f32; D]) -> [f32; D] {
        std::array::from_fn(|d| (row[d] - self.mean[d]) / self.std[d])
    }
}

/// The fitted matches.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Matcher {
    /// Music descriptor standardisation (training units).
    pub music: Standardiser,
    /// Motion descriptor standardisation (training units).
    pub motion: Standardiser,
    /// Ridge weights `[(MUSIC_DIM + 1) x MOTION_DIM]`, row-major, last row the bias.
    pub ridge: Vec<f32>,
    /// The ridge penalty used.
    pub ridge_lambda: f32,
}

/// Ridge penalty on standardised descriptors.
pub const RIDGE_LAMBDA: f32 = 1.0;

impl Matcher {
    /// Fits standardisation and ridge regression on the training units.
    pub fn fit(units: &[Unit]) -> Matcher {
        let music = Standardiser::fit(units.iter().map(|u| u.music));
        let motion = Standardiser::fit(units.iter().map(|u| u.motion));
        let inputs = MUSIC_DIM + 1;
        // Normal equations (X^T X + lambda I) W = X^T Y on standardised descriptors.
        let mut xtx = vec![0.0f64; inputs * inputs];
        let mut xty = vec![0.0f64; inputs * MOTION_DIM];
        for unit in units {
            let x = with_bias(&music.apply(&unit.music));
            let y = motion.apply(&unit.motion);
            for i in 0..inputs {
                for j in 0..inputs {
                    xtx[i * inputs + j] += x[i] * x[j];
                }
                for (k, &target) in y.iter().enumerate() {
                    xty[i * MOTION_DIM + k] += x[i] * f64::from(target);
                }
            }
        }
        for i in 0..MUSIC_DIM {
            xtx[i * inputs + i] += f64::from(RIDGE_LAMBDA);
        }
        xtx[inputs * inputs - 1] += 1e-9;
        let ridge = solve_symmetric(&xtx, &xty, inputs, MOTION_DIM)
            .into_iter()
            .map(|v| v as f32)
            .collect();
        Matcher {
            music,
            motion,
            ridge,
            ridge_lambda: RIDGE_LAMBDA,
        }
    }

    /// The motion descriptor (standardised) the regression predicts for a music descriptor.
    pub fn predict(&self, music: &[f32; MUSIC_DIM]) -> [f32; MOTION_DIM] {
        let x = with_bias(&self.music.apply(music));
        std::array::from_fn(|k| {
            x.iter()
                .enumerate()
                .map(|(i, &xi)| xi * f64::from(self.ridge[i * MOTION_DIM + k]))
                .sum::<f64>() as f32
        })
    }

    /// A scorer of units for one beat of music (raw descriptor) under `kind`: higher is
    /// better, about 0 to -3 for typical units.
    pub fn scorer(&self, kind: MatchKind, music: &[f32; MUSIC_DIM]) -> BeatScorer {
        BeatScorer {
            kind,
            music: self.music.apply(music),
            predicted: self.predict(music),
        }
    }
}

/// Scores units for one beat (see [`Matcher::scorer`]).
pub struct BeatScorer {
    kind: MatchKind,
    music: [f32; MUSIC_DIM],
    predicted: [f32; MOTION_DIM],
}

impl BeatScorer {
    /// The score of a unit whose standardised descriptors are `music` and `motion`.
    pub fn score(&self, music: &[f32; MUSIC_DIM], motion: &[f32; MOTION_DIM]) -> f32 {
        let tempo = BANDS + 2;
        let loudness = BANDS;
        let neighbour = || mean_square(&self.music, music);
        match self.kind {
            MatchKind::Random => 0.0,
            MatchKind::TempoEnergy => {
                -((self.music[tempo] - music[tempo]).powi(2)
                    + (self.music[loudness] - motion[0]).powi(2))
                    / 2.0
            }
            MatchKind::MusicNeighbour => -neighbour(),
            MatchKind::Learned => -mean_square(&self.predicted, motion),
        }
    }
}

fn mean_square(a: &[f32], b: &[f32]) -> f32 {
    a.iter().zip(b).map(|(x, y)| (x - y).powi(2)).sum::<f32>() / a.len().max(1) as f32
}

fn with_bias(x: &[f32; MUSIC_DIM]) -> Vec<f64> {
    x.iter().map(|&v| f64::from(v)).chain([1.0]).collect()
}

/// Solves `A X = B` for a symmetric positive definite `A` (`n x n`) and `B` (`n x m`) by
/// Cholesky decomposition; small systems only (the ridge regression's 12 x 12).
fn solve_symmetric(a: &[f64], b: &[f64], n: usize, m: usize) -> Vec<f64> {
    let mut l = vec![0.0f64; n * n];
    for i in 0..n {
        for j in 0..=i {
            let mut sum = a[i * n + j];
            for k in 0..j {
                sum -= l[i * n + k] * l[j * n + k];
            }
            l[i * n + j] = if i == j {
                sum.max(1e-12).sqrt()
            } else {
                sum / l[j * n + j]
            };
        }
    }
    let mut x = b.to_vec();
    for col in 0..m {
        for i in 0..n {
            let mut sum = x[i * m + col];
            for k in 0..i {
                sum -= l[i * n + k] * x[k * m + col];
            }
            x[i * m + col] = sum / l[i * n + i];
        }
        for i in (0..n).rev() {
            let mut sum = x[i * m + col];
            for k in i + 1..n {
                sum -= l[k * n + i] * x[k * m + col];
            }
            x[i * m + col] = sum / l[i * n + i];
        }
    }
    x
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cholesky_solves_a_known_system() {
        // A = [[4, 2], [2, 3]], X = [[1, 2], [3, -1]] -> B = A X.
        let a = [4.0, 2.0, 2.0, 3.0];
        let b = [4.0 + 6.0, 8.0 - 2.0, 2.0 + 9.0, 4.0 - 3.0];
        let x = solve_symmetric(&a, &b, 2, 2);
        for (got, want) in x.iter().zip([1.0, 2.0, 3.0, -1.0]) {
            assert!((got - want).abs() < 1e-12, "{x:?}");
        }
    }
}
