//! The controls of `choreo eval`: the music nearest-neighbour (the pose of the training frame
//! whose audio is nearest), the mean pose, and random real motion (training frames in their
//! order from a random place, never the song's own dance).

use std::path::Path;

use bvh::Bvh;
use choreography::TrainingPair;
use metrics::PointMotion;
use metrics::table::EvalRow;
use rotations::DQuat;
use thesis_lstm::ThesisNetwork;

use crate::error::{EvalError, Result};

/// The music nearest-neighbour control of the thesis evaluation, as a dance: for every frame
/// of a song, the pose of the training frame whose audio features (standardised as the thesis
/// network's) are nearest. Pose only, at the network's frame rate; on the training split it
/// finds each frame itself (the real dance, centred).
pub(crate) fn nearest_neighbour_row(
    thesis: Option<&ThesisNetwork>,
    data_dir: &Path,
    songs: &[TrainingPair],
) -> Result<EvalRow> {
    let Some(model) = thesis else {
        return Err(EvalError::InvalidConfig(
            "the nearest-neighbour control needs the thesis network's features".into(),
        ));
    };
    let config = model.config();
    let (input_dim, output_dim) = (config.model.input_dim, config.model.output_dim());
    let splits = thesis_lstm::pipeline::load_dataset(data_dir, config.fps)?;
    let standardise = |sequence: &thesis_lstm::data::Sequence| -> Result<Vec<f32>> {
        sequence.check_feature_dim(input_dim)?;
        let mut features = sequence.features.clone();
        model.normaliser().apply(&mut features);
        Ok(features)
    };
    let train = splits
        .train
        .iter()
        .map(|named| {
            named.sequence.check_target_dim(output_dim)?;
            let mut sequence = named.sequence.clone();
            sequence.features = standardise(&named.sequence)?;
            Ok(sequence)
        })
        .collect::<Result<Vec<_>>>()?;
    let neighbours = thesis_lstm::metrics::NearestNeighbour::new(
        &train,
        input_dim,
        output_dim,
        &thesis_lstm::default_device(),
    );
    drop(train);
    let motions = songs
        .iter()
        .map(|song| {
            let named = splits
                .train
                .iter()
                .chain(&splits.validation)
                .find(|n| n.name == song.name);
            match named {
                None => Ok(None),
                Some(named) => {
                    let raw = neighbours.predict(&standardise(&named.sequence)?);
                    Ok(Some(PointMotion::from_bvh(&model.raw_to_motion(&raw)?)))
                }
            }
        })
        .collect::<Result<_>>()?;
    Ok(EvalRow {
        name: "music nearest-neighbour".into(),
        motions,
        ..EvalRow::default()
    })
}

/// The training dances' mean pose (per joint, the normalised mean of its sign-aligned local
/// rotations), held still for each song's length.
pub(crate) fn mean_pose_row(training: &[TrainingPair], songs: &[TrainingPair]) -> Result<EvalRow> {
    let skeleton = &training[0].motion.skeleton;
    let joints = skeleton.rotating_joints().len();
    let mut sums = vec![DQuat::from_xyzw(0.0, 0.0, 0.0, 0.0); joints];
    for pair in training {
        let quaternions = pair.motion.quaternions();
        for frame in 0..pair.motion.motion.frame_count() {
            for (joint, sum) in sums.iter_mut().enumerate() {
                let [x, y, z, w] = quaternions.get(frame, joint).map(f64::from);
                let q = DQuat::from_xyzw(x, y, z, w);
                *sum += if sum.dot(q) < 0.0 { -q } else { q };
            }
        }
    }
    let pose: Vec<f32> = sums
        .iter()
        .flat_map(|q| {
            let q = q.normalize();
            [q.x as f32, q.y as f32, q.z as f32, q.w as f32]
        })
        .collect();
    let fps = training[0].motion.motion.fps();
    let motions = songs
        .iter()
        .map(|song| {
            let frames = song.motion.motion.frame_count().max(1);
            let still = Bvh::from_quaternions(
                skeleton,
                &pose.repeat(frames),
                fps,
                choreography::ROTATION_ORDER,
            )
            .map_err(|source| EvalError::BuildMotion {
                what: "the mean pose".into(),
                source,
            })?;
            Ok(Some(PointMotion::from_bvh(&still)))
        })
        .collect::<Result<_>>()?;
    Ok(EvalRow {
        name: "mean pose".into(),
        motions,
        ..EvalRow::default()
    })
}

/// For each song, real training motion as long as the song, from a seeded random place of a
/// seeded random training dance other than the song's own (continuing into the next dance if
/// it ends first); `None` for a song whose own dance is the only training dance.
pub(crate) fn random_motion_row(
    training: &[TrainingPair],
    songs: &[TrainingPair],
    seed: u64,
) -> EvalRow {
    let lengths: Vec<usize> = training
        .iter()
        .map(|pair| pair.motion.motion.frame_count())
        .collect();
    let requests: Vec<(Option<usize>, usize)> = songs
        .iter()
        .map(|song| {
            let own = training.iter().position(|pair| pair.name == song.name);
            (own, song.motion.motion.frame_count())
        })
        .collect();
    let motions = random_segments(&lengths, &requests, seed)
        .into_iter()
        .map(|segments| {
            let segments = segments?;
            let first = &training[segments.first()?.clip].motion;
            let mut values = Vec::new();
            for segment in &segments {
                let motion = &training[segment.clip].motion.motion;
                for frame in segment.start..segment.start + segment.frames {
                    values.extend_from_slice(motion.frame(frame));
                }
            }
            let motion = Bvh {
                skeleton: first.skeleton.clone(),
                motion: bvh::Motion {
                    frame_time: first.motion.frame_time,
                    channels: first.motion.channels,
                    values,
                },
            };
            Some(PointMotion::from_bvh(&motion))
        })
        .collect();
    EvalRow {
        name: "random real motion".into(),
        motions,
        ..EvalRow::default()
    }
}

/// Consecutive frames `start..start + frames` of training dance `clip`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
struct Segment {
    clip: usize,
    start: usize,
    frames: usize,
}

/// For each request `(own dance, frames wanted)`, the segments of the random real motion
/// over training dances of `lengths` frames: a seeded random start in a seeded random dance
/// other than `own`, continuing with the next such dance (in order, wrapping around) when one
/// ends. `None` where no other dance has a frame; an empty list for 0 frames wanted.
fn random_segments(
    lengths: &[usize],
    requests: &[(Option<usize>, usize)],
    seed: u64,
) -> Vec<Option<Vec<Segment>>> {
    let mut state = seed ^ 0x5DEE_CE66_D1CE_4E5B;
    let mut next = || {
        state = state
            .wrapping_mul(6_364_136_223_846_793_005)
            .wrapping_add(1_442_695_040_888_963_407);
        (state >> 33) as usize
    };
    requests
        .iter()
        .map(|&(own, wanted)| {
            let candidates: Vec<usize> = (0..lengths.len())
                .filter(|&clip| Some(clip) != own && lengths[clip] > 0)
                .collect();
            if candidates.is_empty() {
                return None;
            }
            let mut at = next() % candidates.len();
            let mut start = next() % lengths[candidates[at]];
            let mut segments = Vec::new();
            let mut left = wanted;
            while left > 0 {
                let clip = candidates[at];
                let frames = (lengths[clip] - start).min(left);
                segments.push(Segment {
                    clip,
                    start,
                    frames,
                });
                left -= frames;
                at = (at + 1) % candidates.len();
                start = 0;
            }
            Some(segments)
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn frames(segments: &[Segment]) -> usize {
        segments.iter().map(|s| s.frames).sum()
    }

    #[test]
    fn random_motion_never_takes_the_songs_own_dance() {
        let lengths = [50, 3, 80, 0, 20];
        for seed in 0..200 {
            let requests: Vec<(Option<usize>, usize)> =
                (0..lengths.len()).map(|own| (Some(own), 130)).collect();
            let picks = random_segments(&lengths, &requests, seed);
            for (own, segments) in picks.iter().enumerate() {
                let segments = segments.as_ref().expect("other dances exist");
                assert_eq!(frames(segments), 130);
                for segment in segments {
                    assert_ne!(segment.clip, own, "seed {seed}");
                    assert!(segment.start + segment.frames <= lengths[segment.clip]);
                    assert!(segment.frames > 0);
                }
            }
        }
    }

    #[test]
    fn random_motion_without_another_dance_is_missing() {
        let picks = random_segments(&[40, 0], &[(Some(0), 10), (None, 10), (Some(1), 0)], 3);
        assert_eq!(picks[0], None);
        assert_eq!(frames(picks[1].as_ref().unwrap()), 10);
        assert_eq!(picks[2], Some(Vec::new()));
    }

    #[test]
    fn random_motion_of_other_songs_is_unchanged_by_the_exclusion() {
        // The validation songs have no own training dance: the picks are those of a plain
        // random place in a random dance, the same for the same seed.
        let lengths = [50, 60, 70];
        let a = random_segments(&lengths, &[(None, 30), (None, 200)], 7);
        let b = random_segments(&lengths, &[(None, 30), (None, 200)], 7);
        assert_eq!(a, b);
        assert_eq!(frames(a[1].as_ref().unwrap()), 200);
    }
}
