//! `choreo eval`: every generator and control dances the songs of one split (the validation
//! songs by default), and the `metrics` crate scores them against the real dances (design §6).
//!
//! On the validation split the songs are new to every generator; on the training split they
//! are the songs a model trained on this data set learned from (the table says which). The
//! FID reference is all real dances of both splits either way, and the random-real-motion
//! control never takes a song's own dance.
//!
//! Rows: the choreography generator with each music match (the ablation: random walk,
//! tempo/energy, music neighbour, learned), the thesis network, the music nearest-neighbour
//! control (the pose of the training frame whose audio is nearest), the mean pose, random real
//! motion (training frames in their order from a random place, ignoring the music), and
//! optionally the BVH files of a folder (`--generated`); `metrics` adds the ground truth and the
//! ground truth against a swapped song. Every metric is computed on world positions from the
//! forward kinematics of the BVH each row writes.

use std::ops::ControlFlow;
use std::path::Path;

use ::metrics::PointMotion;
use ::metrics::style::StyleClassifier;
use ::metrics::table::{EvalInput, EvalRow, EvalSong, EvalTable, STRETCH_RATES, evaluate};
use audio_features::{beat_track, time_stretch};
use bvh::Bvh;
use choreography::{DanceOptions, Direction, MatchKind, Step, TrainingPair};
use dataset::Split;
use rotations::DQuat;
use serde::Serialize;

use crate::error::{ModelError, Result};
use crate::generator::{Choreographer, Method, load_choreography_pairs};

/// What `choreo eval` scores.
pub struct EvalOptions<'a> {
    /// The songs danced and scored: `Val` (songs no generator trained on this data set saw),
    /// `Train` (the songs they learned from) or `Test`.
    pub split: Split,
    /// The choreography generator to score (the built-in one when `None`).
    pub choreography: Option<&'a Choreographer>,
    /// The thesis network to score (the built-in one when `None`).
    pub thesis: Option<&'a Choreographer>,
    /// A folder of BVH files named like the data set's pairs, scored as one more row.
    pub generated: Option<&'a Path>,
    /// Run the slow/fast test (each song stretched by 0.8 and 1.25).
    pub stretch_test: bool,
    /// Seed of the generators and of the random-motion control.
    pub seed: u64,
    /// Write `report.md` and its plots into this folder.
    pub report: Option<&'a Path>,
    /// Styles to ask the choreography generator for (`choreo eval --style`): one more row per
    /// style, "choreography --style STYLE", whose style column is the share recognised as it.
    pub styles: &'a [String],
    /// The style classifier of the style column (the built-in one when `None`).
    pub style_classifier: Option<&'a StyleClassifier>,
}

/// The table and what the choreography generator's dances were made of.
#[derive(Debug, Serialize)]
pub struct DanceEvaluation {
    /// The split whose songs were danced (`"train"`, `"val"` or `"test"` in JSON).
    pub split: Split,
    /// Every row scored on every song of the split.
    pub table: EvalTable,
    /// Per song, how the default generator's dance draws on the training dances.
    pub novelty: Vec<Novelty>,
    /// The songs whose dance in the `--generated` folder was not scored, and why (empty
    /// without one).
    pub not_scored: Vec<NotScored>,
}

/// A song of the split whose dance in the `--generated` folder could not be scored.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct NotScored {
    /// The song (pair) name.
    pub song: String,
    /// The file looked for, `<folder>/<song>.bvh`.
    pub file: String,
    /// Why it was not scored: missing, a dangling or looping link, not a regular file, or the
    /// reader's error.
    pub reason: String,
}

/// A progress report of [`evaluate_dances_with`].
#[derive(Debug, Clone, Copy)]
pub struct EvalProgress<'a> {
    /// Pieces of work done (one piece: one generator dancing one song with its stretched
    /// versions, the controls, the scoring, the report).
    pub done: usize,
    /// Pieces planned; 0 while the data set loads.
    pub total: usize,
    /// What starts now, e.g. `"choreography: DANCE_W_3"`.
    pub what: &'a str,
}

/// Counts the work and hands each report to the caller's callback, remembering a stop.
struct Progress<'f> {
    done: usize,
    total: usize,
    callback: &'f mut dyn FnMut(&EvalProgress) -> ControlFlow<()>,
}

impl Progress<'_> {
    /// Reports that `what` starts; `false` when the callback asked to stop.
    fn start(&mut self, what: &str) -> bool {
        let report = EvalProgress {
            done: self.done,
            total: self.total,
            what,
        };
        (self.callback)(&report).is_continue()
    }

    /// Reports that `what` starts after the previous piece finished.
    fn next(&mut self, what: &str) -> bool {
        self.done += 1;
        self.start(what)
    }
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

/// Scores every generator and control on the songs of `options.split` of the data set in
/// `data_dir`, calling `on_progress(what)` before each piece of work.
pub fn evaluate_dances(
    data_dir: impl AsRef<Path>,
    options: &EvalOptions,
    mut on_progress: impl FnMut(&str),
) -> Result<DanceEvaluation> {
    let evaluation = evaluate_dances_with(data_dir, options, |progress| {
        on_progress(progress.what);
        ControlFlow::Continue(())
    })?;
    Ok(evaluation.expect("a callback that never stops"))
}

/// [`evaluate_dances`] with counted progress reports: `on_progress` is called before each
/// piece of work (and once more, with `done == total`, at the end); returning
/// `ControlFlow::Break` stops the evaluation there, and `Ok(None)` is returned.
pub fn evaluate_dances_with(
    data_dir: impl AsRef<Path>,
    options: &EvalOptions,
    mut on_progress: impl FnMut(&EvalProgress) -> ControlFlow<()>,
) -> Result<Option<DanceEvaluation>> {
    let data_dir = data_dir.as_ref();
    let mut progress = Progress {
        done: 0,
        total: 0,
        callback: &mut on_progress,
    };
    if !progress.start("loading the data set") {
        return Ok(None);
    }
    let training = load_choreography_pairs(data_dir, Split::Train)?;
    let loaded;
    let evaluated: &[TrainingPair] = match options.split {
        Split::Train => &training,
        split => {
            loaded = load_choreography_pairs(data_dir, split)?;
            &loaded
        }
    };
    let split_name = options.split.name();
    if evaluated.is_empty() || training.is_empty() {
        return Err(ModelError::NoData(format!(
            "{}: the evaluation of the {split_name} split needs pairs in both that split and \
             the training split",
            data_dir.display()
        )));
    }
    // Read before any dancing: a folder that gives nothing to score fails at once.
    let generated = options
        .generated
        .map(|folder| generated_dances(folder, evaluated))
        .transpose()?;
    let builtin_choreography;
    let choreography = match options.choreography {
        Some(generator) => generator,
        None => {
            builtin_choreography = Choreographer::builtin(Method::Choreography)?;
            &builtin_choreography
        }
    };
    let builtin_thesis;
    let thesis = match options.thesis {
        Some(generator) => generator,
        None => {
            builtin_thesis = Choreographer::builtin(Method::Thesis)?;
            &builtin_thesis
        }
    };
    let builtin_style;
    let style_classifier = match options.style_classifier {
        Some(classifier) => classifier,
        None => {
            builtin_style = crate::builtin::style_classifier()?;
            &builtin_style
        }
    };
    crate::style::check_asked_styles(style_classifier, options.styles)?;
    let song_styles = crate::style::pair_styles(data_dir)?;
    progress.total = 1
        + evaluated.len() * (MatchKind::ALL.len() + 1 + options.styles.len())
        + 2
        + usize::from(options.report.is_some());

    let songs: Vec<EvalSong> = evaluated
        .iter()
        .map(|pair| {
            Ok(EvalSong {
                name: pair.name.clone(),
                style: song_styles
                    .get(&pair.name)
                    .cloned()
                    .unwrap_or_else(|| style_of(&pair.name)),
                music_beats: beat_track(&pair.samples, pair.sample_rate).times,
                real: PointMotion::from_bvh(&pair.motion),
            })
        })
        .collect::<Result<_>>()?;

    let mut rows = Vec::new();
    let mut novelty = Vec::new();
    // The default first (the report plots the first row), then the ablation's other matches.
    let kinds = std::iter::once(MatchKind::default()).chain(
        MatchKind::ALL
            .into_iter()
            .filter(|&k| k != MatchKind::default()),
    );
    for kind in kinds {
        let label = if kind == MatchKind::default() {
            "choreography".to_string()
        } else {
            format!("choreography ({})", kind.name())
        };
        let dance_options = DanceOptions {
            seed: options.seed,
            matching: kind,
            ..DanceOptions::default()
        };
        let stretch = options.stretch_test && kind == MatchKind::default();
        let Some((row, steps)) = generator_row(
            &label,
            choreography,
            evaluated,
            &dance_options,
            &Direction::default(),
            stretch,
            &mut progress,
        )?
        else {
            return Ok(None);
        };
        if kind == MatchKind::default() {
            novelty = evaluated
                .iter()
                .zip(&steps)
                .map(|(pair, (steps, bar))| {
                    novelty_of(&pair.name, steps, *bar, pair.motion.motion.duration())
                })
                .collect();
        }
        rows.push(row);
    }
    for style in options.styles {
        let direction = Direction {
            style: Some(style.clone()),
            ..Direction::default()
        };
        let dance_options = DanceOptions {
            seed: options.seed,
            ..DanceOptions::default()
        };
        let label = format!("choreography --style {style}");
        let Some((mut row, _)) = generator_row(
            &label,
            choreography,
            evaluated,
            &dance_options,
            &direction,
            false,
            &mut progress,
        )?
        else {
            return Ok(None);
        };
        row.asked_style = Some(style.clone());
        rows.push(row);
    }
    let Some((thesis_row, _)) = generator_row(
        "thesis",
        thesis,
        evaluated,
        &DanceOptions::default(),
        &Direction::default(),
        options.stretch_test,
        &mut progress,
    )?
    else {
        return Ok(None);
    };
    rows.push(thesis_row);
    if !progress.next("controls") {
        return Ok(None);
    }
    rows.push(nearest_neighbour_row(thesis, data_dir, evaluated)?);
    rows.push(mean_pose_row(&training, evaluated)?);
    rows.push(random_motion_row(&training, evaluated, options.seed));
    let not_scored = match generated {
        Some((row, not_scored)) => {
            rows.push(row);
            not_scored
        }
        None => Vec::new(),
    };
    if !progress.next("scoring") {
        return Ok(None);
    }
    // The FID reference: all real dances, the training and validation ones (and the test
    // ones when they are the songs).
    let validation = match options.split {
        Split::Val => Vec::new(),
        _ => load_choreography_pairs(data_dir, Split::Val)?,
    };
    let reference: Vec<PointMotion> = training
        .iter()
        .chain(&validation)
        .chain(if options.split == Split::Train {
            &[][..]
        } else {
            evaluated
        })
        .map(|p| PointMotion::from_bvh(&p.motion))
        .collect();
    drop(validation);
    let input = EvalInput {
        songs: &songs,
        rows: &rows,
        reference: &reference,
        style: Some(style_classifier),
    };
    let evaluation = DanceEvaluation {
        split: options.split,
        table: evaluate(&input),
        novelty,
        not_scored,
    };
    if let Some(dir) = options.report {
        if !progress.next("writing the report") {
            return Ok(None);
        }
        let heading = split_heading(&evaluation);
        std::fs::create_dir_all(dir).map_err(|e| ModelError::io(dir, e))?;
        let checks = crate::tempo_checks::tempo_checks(
            choreography,
            evaluated
                .first()
                .map(|pair| (pair.name.as_str(), &pair.samples[..], pair.sample_rate)),
            &DanceOptions {
                seed: options.seed,
                ..DanceOptions::default()
            },
        )?;
        let sections = crate::tempo_checks::write_tempo_checks(dir, &checks)?;
        ::metrics::report::write_report(dir, &evaluation.table, &input, Some(&heading), &sections)?;
    }
    progress.done = progress.total;
    if !progress.start("done") {
        return Ok(None);
    }
    Ok(Some(evaluation))
}

/// The style of a Dance-with-Melody pair name (`DANCE_W_3` is a waltz), else "other".
fn style_of(name: &str) -> String {
    dataset::style_from_name(name)
        .unwrap_or("other")
        .to_string()
}

/// The steps of one dance and the beats per bar they were danced in.
type DanceSteps = (Vec<Step>, usize);

/// A generator's dances of every song (and of its stretched versions); `None` when the
/// progress callback asked to stop.
fn generator_row(
    name: &str,
    generator: &Choreographer,
    songs: &[TrainingPair],
    options: &DanceOptions,
    direction: &Direction,
    stretch_test: bool,
    progress: &mut Progress,
) -> Result<Option<(EvalRow, Vec<DanceSteps>)>> {
    let mut row = EvalRow {
        name: name.to_string(),
        ..EvalRow::default()
    };
    let mut steps = Vec::new();
    for song in songs {
        if !progress.next(&format!("{name}: {}", song.name)) {
            return Ok(None);
        }
        let dance = match generator.dance_to_samples_directed(
            &song.samples,
            song.sample_rate,
            options,
            direction,
        ) {
            // An asked style is danced only on the songs whose metre it fits (a waltz on the
            // songs in three): the others are not scored in its row.
            Err(ModelError::Choreography(choreography::ChoreographyError::StyleMetre {
                ..
            })) => {
                row.motions.push(None);
                steps.push((Vec::new(), 0));
                if stretch_test {
                    row.stretched.push(None);
                }
                continue;
            }
            result => result?,
        };
        row.motions.push(Some(PointMotion::from_bvh(&dance.motion)));
        steps.push((dance.steps, dance.beats_per_bar));
        if stretch_test {
            let mut versions = Vec::new();
            for rate in STRETCH_RATES {
                let stretched = time_stretch(&song.samples, rate)?;
                let dance = generator.dance_to_samples_directed(
                    &stretched,
                    song.sample_rate,
                    options,
                    direction,
                )?;
                versions.push(PointMotion::from_bvh(&dance.motion));
            }
            let fast = versions.pop();
            let slow = versions.pop();
            row.stretched.push(slow.zip(fast));
        }
    }
    Ok(Some((row, steps)))
}

/// The music nearest-neighbour control of the thesis evaluation, as a dance: for every frame
/// of a song, the pose of the training frame whose audio features (standardised as the thesis
/// network's) are nearest. Pose only, at the network's frame rate; on the training split it
/// finds each frame itself (the real dance, centred).
fn nearest_neighbour_row(
    thesis: &Choreographer,
    data_dir: &Path,
    songs: &[TrainingPair],
) -> Result<EvalRow> {
    let Choreographer::Thesis(model) = thesis else {
        return Err(ModelError::InvalidConfig(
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
            .map_err(|source| ModelError::BuildMotion {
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
fn random_motion_row(training: &[TrainingPair], songs: &[TrainingPair], seed: u64) -> EvalRow {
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

/// The row of the BVH files `<pair name>.bvh` of `folder`, one per song, and the songs whose
/// file was not scored. An error naming `folder` when it is missing, not a folder, unreadable,
/// or gives no dance to score.
fn generated_dances(folder: &Path, songs: &[TrainingPair]) -> Result<(EvalRow, Vec<NotScored>)> {
    match std::fs::metadata(folder) {
        Ok(metadata) if !metadata.is_dir() => {
            return Err(ModelError::io(
                folder,
                std::io::Error::new(
                    std::io::ErrorKind::NotADirectory,
                    "not a folder of generated dances",
                ),
            ));
        }
        Ok(_) => {}
        Err(error) => return Err(ModelError::io(folder, error)),
    }
    std::fs::read_dir(folder).map_err(|error| ModelError::io(folder, error))?;
    let mut not_scored = Vec::new();
    let motions: Vec<Option<PointMotion>> = songs
        .iter()
        .map(|song| {
            let path = folder.join(format!("{}.bvh", song.name));
            match generated_dance(&path) {
                Ok(motion) => Some(PointMotion::from_bvh(&motion)),
                Err(reason) => {
                    not_scored.push(NotScored {
                        song: song.name.clone(),
                        file: path.display().to_string(),
                        reason,
                    });
                    None
                }
            }
        })
        .collect();
    if motions.iter().all(Option::is_none) {
        return Err(ModelError::NothingScored {
            path: folder.to_path_buf(),
            reasons: not_scored
                .iter()
                .take(3)
                .map(|n| format!("{}: {}", n.song, n.reason))
                .chain((not_scored.len() > 3).then(|| format!("{} more", not_scored.len() - 3)))
                .collect::<Vec<_>>()
                .join("; "),
        });
    }
    let row = EvalRow {
        name: format!("generated ({})", folder.display()),
        motions,
        ..EvalRow::default()
    };
    Ok((row, not_scored))
}

/// The dance in the file `path`, or why it cannot be scored.
fn generated_dance(path: &Path) -> std::result::Result<Bvh, String> {
    let link = match std::fs::symlink_metadata(path) {
        Ok(metadata) => metadata.file_type().is_symlink(),
        Err(error) if error.kind() == std::io::ErrorKind::NotFound => {
            return Err("no such file".into());
        }
        Err(error) => return Err(error.to_string()),
    };
    match std::fs::metadata(path) {
        Ok(metadata) if !metadata.is_file() => Err("not a regular file".into()),
        Ok(_) => Bvh::from_path(path).map_err(|error| error.to_string()),
        Err(error) if link && error.kind() == std::io::ErrorKind::NotFound => {
            Err("a dangling symbolic link".into())
        }
        #[cfg(unix)]
        Err(error) if link && error.raw_os_error() == Some(libc::ELOOP) => {
            Err("a symbolic link that loops".into())
        }
        Err(error) => Err(error.to_string()),
    }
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
    let mut text = format!("{}\n", split_heading(evaluation));
    text.push_str(&evaluation.table.to_text());
    text.push_str(&crate::style::confusion_text(&evaluation.table));
    text.push_str("\nnovelty of the default generator (choreography):\n");
    for n in &evaluation.novelty {
        text.push_str(&format!(
            "  {:<12} {:>5.1} training dances a minute, unchanged stretches: median {:.1} bars, longest {:.1} bars\n",
            n.song, n.sequences_per_minute, n.median_copy_bars, n.longest_copy_bars
        ));
    }
    if !evaluation.not_scored.is_empty() {
        text.push_str("\ngenerated dances not scored:\n");
        for n in &evaluation.not_scored {
            text.push_str(&format!("  {:<12} {}: {}\n", n.song, n.file, n.reason));
        }
    }
    text
}

/// The line above a split's table: which songs were danced, and what they mean.
pub fn split_heading(evaluation: &DanceEvaluation) -> String {
    let songs = evaluation.table.songs.len();
    let what = match evaluation.split {
        Split::Train => "the songs a model trained on this data set learned from, not new music",
        Split::Val => "songs that no model trained on this data set saw",
        Split::Test => "held-out test songs",
    };
    format!(
        "== split {}: {songs} song{} ({what}); FID against all real dances ==",
        evaluation.split.name(),
        if songs == 1 { "" } else { "s" }
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    fn frames(segments: &[Segment]) -> usize {
        segments.iter().map(|s| s.frames).sum()
    }

    /// A song of the split named `name` (its dance and samples do not matter here).
    fn song(name: &str) -> TrainingPair {
        let text = "HIERARCHY\nROOT a\n{\nOFFSET 0 0 0\nCHANNELS 3 Zrotation Xrotation \
                    Yrotation\nEnd Site\n{\nOFFSET 0 1 0\n}\n}\nMOTION\nFrames: 2\n\
                    Frame Time: 0.04\n0 0 0\n0 10 0\n";
        TrainingPair {
            name: name.into(),
            motion: Bvh::parse(text).unwrap(),
            samples: Vec::new(),
            sample_rate: 22_050,
            style: None,
        }
    }

    #[cfg(unix)]
    #[test]
    fn each_generated_dance_is_scored_or_reported_with_its_reason() {
        let folder = tempfile::tempdir().unwrap();
        let dir = folder.path();
        song("good")
            .motion
            .save(dir.join("good.bvh"), &Default::default())
            .unwrap();
        std::os::unix::fs::symlink("nowhere.bvh", dir.join("dangling.bvh")).unwrap();
        std::os::unix::fs::symlink("looping.bvh", dir.join("looping.bvh")).unwrap();
        std::fs::create_dir(dir.join("folder.bvh")).unwrap();
        std::fs::write(dir.join("broken.bvh"), "HIERARCHY\nROOT").unwrap();
        let names = ["good", "missing", "dangling", "looping", "folder", "broken"];
        let songs: Vec<TrainingPair> = names.iter().map(|name| song(name)).collect();
        let (row, not_scored) = generated_dances(dir, &songs).unwrap();
        let scored: Vec<bool> = row.motions.iter().map(Option::is_some).collect();
        assert_eq!(scored, [true, false, false, false, false, false]);
        let reasons: Vec<(&str, &str)> = not_scored
            .iter()
            .map(|n| (n.song.as_str(), n.reason.as_str()))
            .collect();
        assert_eq!(
            &reasons[..4],
            [
                ("missing", "no such file"),
                ("dangling", "a dangling symbolic link"),
                ("looping", "a symbolic link that loops"),
                ("folder", "not a regular file"),
            ]
        );
        assert_eq!(reasons[4].0, "broken");
        assert!(not_scored[4].file.ends_with("broken.bvh"));
        // Nothing to score at all: an error naming the folder and the first reasons.
        let error = generated_dances(dir, &songs[1..]).unwrap_err().to_string();
        assert!(
            error.contains("no generated dance could be scored")
                && error.contains("missing: no such file")
                && error.contains("2 more"),
            "{error}"
        );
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
