//! `choreo eval`: every generator and control dances the validation songs, and the `metrics`
//! crate scores them against the real dances (design §6).
//!
//! Rows: the choreography generator with each music match (the ablation: random walk,
//! tempo/energy, music neighbour, learned), the thesis network, the mean pose, random real
//! motion (training frames in their order from a random place, ignoring the music), and
//! optionally the BVH files of a folder (`--generated`); `metrics` adds the ground truth and the
//! ground truth against a swapped song. Every metric is computed on world positions from the
//! forward kinematics of the BVH each row writes.

use std::path::Path;

use ::metrics::PointMotion;
use ::metrics::table::{EvalInput, EvalRow, EvalSong, EvalTable, STRETCH_RATES, evaluate};
use audio_features::{beat_track, time_stretch};
use bvh::Bvh;
use choreography::{DanceOptions, MatchKind, Step, TrainingPair};
use dataset::Split;
use rotations::DQuat;
use serde::Serialize;

use crate::error::{ModelError, Result};
use crate::generator::{Generator, Method, load_choreography_pairs};

/// What `choreo eval` scores.
pub struct EvalOptions<'a> {
    /// The choreography generator to score (the built-in one when `None`).
    pub choreography: Option<&'a Generator>,
    /// The thesis network to score (the built-in one when `None`).
    pub thesis: Option<&'a Generator>,
    /// A folder of BVH files named like the data set's pairs, scored as one more row.
    pub generated: Option<&'a Path>,
    /// Run the slow/fast test (each song stretched by 0.8 and 1.25).
    pub stretch_test: bool,
    /// Seed of the generators and of the random-motion control.
    pub seed: u64,
    /// Write `report.md` and its plots into this folder.
    pub report: Option<&'a Path>,
}

/// The table and what the choreography generator's dances were made of.
#[derive(Debug, Serialize)]
pub struct DanceEvaluation {
    /// Every row scored on every validation song.
    pub table: EvalTable,
    /// Per validation song, how the default generator's dance draws on the training dances.
    pub novelty: Vec<Novelty>,
}

/// How much a generated dance copies: the units it strings together.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Novelty {
    /// The song.
    pub song: String,
    /// Different training dances used, per minute of the song.
    pub sequences_per_minute: f64,
    /// Longest stretch, in bars, taken unchanged from one training dance.
    pub longest_copy_bars: f64,
    /// Median length of the unchanged stretches, in bars.
    pub median_copy_bars: f64,
}

/// Scores every generator and control on the validation split of the data set in `data_dir`,
/// calling `on_progress(what)` before each piece of work.
pub fn evaluate_dances(
    data_dir: impl AsRef<Path>,
    options: &EvalOptions,
    mut on_progress: impl FnMut(&str),
) -> Result<DanceEvaluation> {
    let data_dir = data_dir.as_ref();
    on_progress("loading the data set");
    let validation = load_choreography_pairs(data_dir, Split::Val)?;
    let training = load_choreography_pairs(data_dir, Split::Train)?;
    if validation.is_empty() || training.is_empty() {
        return Err(ModelError::NoData(format!(
            "{}: the evaluation needs pairs in both the training and the validation split",
            data_dir.display()
        )));
    }
    let builtin_choreography;
    let choreography = match options.choreography {
        Some(generator) => generator,
        None => {
            builtin_choreography = Generator::builtin(Method::Choreography)?;
            &builtin_choreography
        }
    };
    let builtin_thesis;
    let thesis = match options.thesis {
        Some(generator) => generator,
        None => {
            builtin_thesis = Generator::builtin(Method::Thesis)?;
            &builtin_thesis
        }
    };

    let songs: Vec<EvalSong> = validation
        .iter()
        .map(|pair| {
            Ok(EvalSong {
                name: pair.name.clone(),
                style: style_of(&pair.name),
                music_beats: beat_track(&pair.samples, pair.sample_rate).times,
                real: PointMotion::from_bvh(&pair.motion),
            })
        })
        .collect::<Result<_>>()?;

    let mut rows = Vec::new();
    let mut novelty = Vec::new();
    for kind in MatchKind::ALL {
        let label = if kind == MatchKind::default() {
            "choreography".to_string()
        } else {
            format!("choreography ({})", kind.name())
        };
        on_progress(&label);
        let dance_options = DanceOptions {
            seed: options.seed,
            matching: kind,
            ..DanceOptions::default()
        };
        let stretch = options.stretch_test && kind == MatchKind::default();
        let (row, steps) =
            generator_row(&label, choreography, &validation, &dance_options, stretch)?;
        if kind == MatchKind::default() {
            novelty = validation
                .iter()
                .zip(&steps)
                .map(|(pair, (steps, bar))| {
                    novelty_of(&pair.name, steps, *bar, pair.motion.motion.duration())
                })
                .collect();
        }
        rows.push(row);
    }
    on_progress("thesis");
    let (thesis_row, _) = generator_row(
        "thesis",
        thesis,
        &validation,
        &DanceOptions::default(),
        options.stretch_test,
    )?;
    rows.push(thesis_row);
    on_progress("controls");
    rows.push(mean_pose_row(&training, &validation)?);
    rows.push(random_motion_row(&training, &validation, options.seed));
    if let Some(folder) = options.generated {
        rows.push(folder_row(folder, &validation)?);
    }
    on_progress("scoring");
    let reference: Vec<PointMotion> = training
        .iter()
        .chain(&validation)
        .map(|p| PointMotion::from_bvh(&p.motion))
        .collect();
    let input = EvalInput {
        songs: &songs,
        rows: &rows,
        reference: &reference,
    };
    let table = evaluate(&input);
    if let Some(dir) = options.report {
        on_progress("writing the report");
        ::metrics::report::write_report(dir, &table, &input)?;
    }
    Ok(DanceEvaluation { table, novelty })
}

/// The style of a Dance-with-Melody pair name (`DANCE_W_3` is a waltz), else "other".
fn style_of(name: &str) -> String {
    match name.split('_').nth(1) {
        Some("C") => "cha-cha",
        Some("R") => "rumba",
        Some("T") => "tango",
        Some("W") => "waltz",
        _ => "other",
    }
    .to_string()
}

/// The steps of one dance and the beats per bar they were danced in.
type DanceSteps = (Vec<Step>, usize);

/// A generator's dances of every song (and of its stretched versions).
fn generator_row(
    name: &str,
    generator: &Generator,
    songs: &[TrainingPair],
    options: &DanceOptions,
    stretch_test: bool,
) -> Result<(EvalRow, Vec<DanceSteps>)> {
    let mut row = EvalRow {
        name: name.to_string(),
        ..EvalRow::default()
    };
    let mut steps = Vec::new();
    for song in songs {
        let dance = generator.dance_to_samples(&song.samples, song.sample_rate, options)?;
        row.motions.push(Some(PointMotion::from_bvh(&dance.motion)));
        steps.push((dance.steps, dance.beats_per_bar));
        if stretch_test {
            let mut versions = Vec::new();
            for rate in STRETCH_RATES {
                let stretched = time_stretch(&song.samples, rate)?;
                let dance = generator.dance_to_samples(&stretched, song.sample_rate, options)?;
                versions.push(PointMotion::from_bvh(&dance.motion));
            }
            let fast = versions.pop();
            let slow = versions.pop();
            row.stretched.push(slow.zip(fast));
        }
    }
    Ok((row, steps))
}

/// The training dances' mean pose (per joint, the normalised mean of its sign-aligned local
/// rotations), held still for each song's length.
fn mean_pose_row(training: &[TrainingPair], songs: &[TrainingPair]) -> Result<EvalRow> {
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
            .map_err(|e| ModelError::Motion {
                path: "the mean pose".into(),
                message: e.to_string(),
            })?;
            Ok(Some(PointMotion::from_bvh(&still)))
        })
        .collect::<Result<_>>()?;
    Ok(EvalRow {
        name: "mean pose".into(),
        motions,
        stretched: Vec::new(),
    })
}

/// For each song, real training motion as long as the song, from a seeded random place of a
/// seeded random training dance (continuing into the next dance if it ends first).
fn random_motion_row(training: &[TrainingPair], songs: &[TrainingPair], seed: u64) -> EvalRow {
    let mut state = seed ^ 0x5DEE_CE66_D1CE_4E5B;
    let mut next = || {
        state = state
            .wrapping_mul(6_364_136_223_846_793_005)
            .wrapping_add(1_442_695_040_888_963_407);
        (state >> 33) as usize
    };
    let motions = songs
        .iter()
        .map(|song| {
            let wanted = song.motion.motion.frame_count();
            let mut clip = next() % training.len();
            let first = &training[clip].motion;
            let mut frame = next() % first.motion.frame_count().max(1);
            let mut values = Vec::with_capacity(wanted * first.motion.channels);
            while values.len() < wanted * first.motion.channels {
                let motion = &training[clip].motion.motion;
                if frame >= motion.frame_count() {
                    clip = (clip + 1) % training.len();
                    frame = 0;
                    continue;
                }
                values.extend_from_slice(motion.frame(frame));
                frame += 1;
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
        stretched: Vec::new(),
    }
}

/// The BVH files `<pair name>.bvh` of `folder`, one per song (missing ones are `None`).
fn folder_row(folder: &Path, songs: &[TrainingPair]) -> Result<EvalRow> {
    let motions = songs
        .iter()
        .map(|song| {
            let path = folder.join(format!("{}.bvh", song.name));
            if !path.is_file() {
                return Ok(None);
            }
            let motion = Bvh::from_path(&path).map_err(|e| ModelError::Motion {
                path: path.clone(),
                message: e.to_string(),
            })?;
            Ok(Some(PointMotion::from_bvh(&motion)))
        })
        .collect::<Result<_>>()?;
    Ok(EvalRow {
        name: format!("generated ({})", folder.display()),
        motions,
        stretched: Vec::new(),
    })
}

/// The copying figures of one dance's steps.
fn novelty_of(song: &str, steps: &[Step], beats_per_bar: usize, duration_s: f64) -> Novelty {
    let dances: std::collections::BTreeSet<&str> = steps.iter().map(|s| s.clip.as_str()).collect();
    // Stretches of steps that continue their predecessor unchanged, in beats.
    let mut runs = Vec::new();
    let mut run = 0usize;
    for step in steps {
        if step.continues {
            run += 1;
        } else {
            if run > 0 {
                runs.push(run);
            }
            run = 1;
        }
    }
    if run > 0 {
        runs.push(run);
    }
    runs.sort_unstable();
    let bars = |beats: usize| beats as f64 / beats_per_bar.max(1) as f64;
    Novelty {
        song: song.to_string(),
        sequences_per_minute: dances.len() as f64 / (duration_s / 60.0).max(1e-9),
        longest_copy_bars: runs.last().map_or(0.0, |&r| bars(r)),
        median_copy_bars: runs.get(runs.len() / 2).map_or(0.0, |&r| bars(r)),
    }
}

/// The table as text, with the novelty figures below it.
pub fn evaluation_text(evaluation: &DanceEvaluation) -> String {
    let mut text = evaluation.table.to_text();
    text.push_str("\nnovelty of the default generator (choreography):\n");
    for n in &evaluation.novelty {
        text.push_str(&format!(
            "  {:<12} {:>5.1} training dances a minute, unchanged stretches: median {:.1} bars, longest {:.1} bars\n",
            n.song, n.sequences_per_minute, n.median_copy_bars, n.longest_copy_bars
        ));
    }
    text
}
