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

use audio_features::{beat_track, time_stretch};
use choreography::{DanceOptions, Direction, MatchKind, Step, TrainingPair};
use dataset::Split;
use metrics::PointMotion;
use metrics::style::StyleClassifier;
use metrics::table::{EvalInput, EvalRow, EvalSong, EvalTable, STRETCH_RATES, evaluate};
use serde::Serialize;

use crate::controls::{mean_pose_row, nearest_neighbour_row, random_motion_row};
use crate::error::EvalError;
use crate::generated::generated_dances;
use crate::text::split_heading;
use crate::{Dancer, Error, Generators};

/// What `choreo eval` scores.
pub struct EvalOptions<'a, D> {
    /// The songs danced and scored: `Val` (songs no generator trained on this data set saw),
    /// `Train` (the songs they learned from) or `Test`.
    pub split: Split,
    /// The choreography generator to score (the built-in one when `None`).
    pub choreography: Option<&'a D>,
    /// The thesis network to score (the built-in one when `None`).
    pub thesis: Option<&'a D>,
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
pub fn evaluate_dances<G: Generators>(
    generators: &G,
    data_dir: impl AsRef<Path>,
    options: &EvalOptions<G::Dancer>,
    mut on_progress: impl FnMut(&str),
) -> Result<DanceEvaluation, Error<G>> {
    let evaluation = evaluate_dances_with(generators, data_dir, options, |progress| {
        on_progress(progress.what);
        ControlFlow::Continue(())
    })?;
    Ok(evaluation.expect("a callback that never stops"))
}

/// [`evaluate_dances`] with counted progress reports: `on_progress` is called before each
/// piece of work (and once more, with `done == total`, at the end); returning
/// `ControlFlow::Break` stops the evaluation there, and `Ok(None)` is returned.
pub fn evaluate_dances_with<G: Generators>(
    generators: &G,
    data_dir: impl AsRef<Path>,
    options: &EvalOptions<G::Dancer>,
    mut on_progress: impl FnMut(&EvalProgress) -> ControlFlow<()>,
) -> Result<Option<DanceEvaluation>, Error<G>> {
    let data_dir = data_dir.as_ref();
    let mut progress = Progress {
        done: 0,
        total: 0,
        callback: &mut on_progress,
    };
    if !progress.start("loading the data set") {
        return Ok(None);
    }
    let training = generators.pairs(data_dir, Split::Train)?;
    let loaded;
    let evaluated: &[TrainingPair] = match options.split {
        Split::Train => &training,
        split => {
            loaded = generators.pairs(data_dir, split)?;
            &loaded
        }
    };
    if evaluated.is_empty() || training.is_empty() {
        return Err(EvalError::NoData(format!(
            "{}: the evaluation of the {} split needs pairs in both that split and the \
             training split",
            data_dir.display(),
            options.split.name()
        ))
        .into());
    }
    // Read before any dancing: a folder that gives nothing to score fails at once.
    let generated = options
        .generated
        .map(|folder| generated_dances(folder, evaluated))
        .transpose()?;
    let choreography = lent_or(options.choreography, || generators.builtin_choreography())?;
    let thesis = lent_or(options.thesis, || generators.builtin_thesis())?;
    let style_classifier = lent_or(options.style_classifier, || {
        generators.builtin_style_classifier()
    })?;
    crate::style::check_asked_styles(&style_classifier, options.styles)?;
    let songs = eval_songs(evaluated, &crate::style::pair_styles(data_dir)?);
    progress.total = 1
        + evaluated.len() * (MatchKind::ALL.len() + 1 + options.styles.len())
        + 2
        + usize::from(options.report.is_some());

    let Some(ChoreographyRows { mut rows, novelty }) =
        choreography_rows(&*choreography, evaluated, options, &mut progress)?
    else {
        return Ok(None);
    };
    let Some((thesis_row, _)) = generator_row(
        "thesis",
        &*thesis,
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
    rows.push(nearest_neighbour_row(thesis.thesis(), data_dir, evaluated)?);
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
    let reference = reference_motions(generators, data_dir, options.split, &training, evaluated)?;
    let input = EvalInput {
        songs: &songs,
        rows: &rows,
        reference: &reference,
        style: Some(&*style_classifier),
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
        write_report(
            dir,
            &*choreography,
            evaluated,
            options.seed,
            &evaluation,
            &input,
        )?;
    }
    progress.done = progress.total;
    if !progress.start("done") {
        return Ok(None);
    }
    Ok(Some(evaluation))
}

/// A generator or classifier the caller lent, or the built-in one loaded for this evaluation.
enum Lent<'a, T> {
    Borrowed(&'a T),
    Owned(T),
}

impl<T> std::ops::Deref for Lent<'_, T> {
    type Target = T;

    fn deref(&self) -> &T {
        match self {
            Lent::Borrowed(lent) => lent,
            Lent::Owned(own) => own,
        }
    }
}

/// `given`, or else what `builtin` loads.
fn lent_or<'a, T, E>(
    given: Option<&'a T>,
    builtin: impl FnOnce() -> Result<T, E>,
) -> Result<Lent<'a, T>, E> {
    Ok(match given {
        Some(lent) => Lent::Borrowed(lent),
        None => Lent::Owned(builtin()?),
    })
}

/// The songs of the split as the metrics score them: name, style (the data set's, else the
/// one its name says), the music's beats and the real dance.
fn eval_songs(
    evaluated: &[TrainingPair],
    song_styles: &std::collections::BTreeMap<String, String>,
) -> Vec<EvalSong> {
    evaluated
        .iter()
        .map(|pair| EvalSong {
            name: pair.name.clone(),
            style: song_styles
                .get(&pair.name)
                .cloned()
                .unwrap_or_else(|| style_of(&pair.name)),
            music_beats: beat_track(&pair.samples, pair.sample_rate).times,
            real: PointMotion::from_bvh(&pair.motion),
        })
        .collect()
}

/// The choreography generator's rows: the default match first (the report plots the first
/// row), then the ablation's other matches, then one row per asked style; with the default
/// dance's novelty per song. `None` when the callback stopped.
fn choreography_rows<D: Dancer>(
    choreography: &D,
    evaluated: &[TrainingPair],
    options: &EvalOptions<D>,
    progress: &mut Progress,
) -> Result<Option<ChoreographyRows>, D::Error> {
    let mut rows = Vec::new();
    let mut novelty = Vec::new();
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
            progress,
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
            progress,
        )?
        else {
            return Ok(None);
        };
        row.asked_style = Some(style.clone());
        rows.push(row);
    }
    Ok(Some(ChoreographyRows { rows, novelty }))
}

/// The choreography generator's rows and its default dance's novelty per song.
struct ChoreographyRows {
    rows: Vec<EvalRow>,
    novelty: Vec<Novelty>,
}

/// The FID reference: all real dances, the training and validation ones (and the test ones
/// when they are the songs).
fn reference_motions<G: Generators>(
    generators: &G,
    data_dir: &Path,
    split: Split,
    training: &[TrainingPair],
    evaluated: &[TrainingPair],
) -> Result<Vec<PointMotion>, Error<G>> {
    let validation = match split {
        Split::Val => Vec::new(),
        _ => generators.pairs(data_dir, Split::Val)?,
    };
    let songs = if split == Split::Train {
        &[][..]
    } else {
        evaluated
    };
    Ok(training
        .iter()
        .chain(&validation)
        .chain(songs)
        .map(|p| PointMotion::from_bvh(&p.motion))
        .collect())
}

/// `report.md` in `dir` with its plots and the tempo checks of the first song.
fn write_report<D: Dancer>(
    dir: &Path,
    choreography: &D,
    evaluated: &[TrainingPair],
    seed: u64,
    evaluation: &DanceEvaluation,
    input: &EvalInput,
) -> Result<(), D::Error> {
    let heading = split_heading(evaluation);
    std::fs::create_dir_all(dir).map_err(|e| EvalError::io(dir, e))?;
    let checks = crate::tempo_checks::tempo_checks(
        choreography,
        evaluated
            .first()
            .map(|pair| (pair.name.as_str(), &pair.samples[..], pair.sample_rate)),
        &DanceOptions {
            seed,
            ..DanceOptions::default()
        },
    )?;
    let sections = crate::tempo_checks::write_tempo_checks(dir, &checks)?;
    crate::report::write_report(dir, &evaluation.table, input, Some(&heading), &sections)
        .map_err(EvalError::from)?;
    Ok(())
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
fn generator_row<D: Dancer>(
    name: &str,
    generator: &D,
    songs: &[TrainingPair],
    options: &DanceOptions,
    direction: &Direction,
    stretch_test: bool,
    progress: &mut Progress,
) -> Result<Option<(EvalRow, Vec<DanceSteps>)>, D::Error> {
    let mut row = EvalRow {
        name: name.to_string(),
        ..EvalRow::default()
    };
    let mut steps = Vec::new();
    for song in songs {
        if !progress.next(&format!("{name}: {}", song.name)) {
            return Ok(None);
        }
        let dance =
            match generator.dance_samples(&song.samples, song.sample_rate, options, direction) {
                // An asked style is danced only on the songs whose metre it fits (a waltz on the
                // songs in three): the others are not scored in its row.
                Err(error) if D::is_style_metre(&error) => {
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
                let stretched = time_stretch(&song.samples, rate).map_err(EvalError::from)?;
                let dance =
                    generator.dance_samples(&stretched, song.sample_rate, options, direction)?;
                versions.push(PointMotion::from_bvh(&dance.motion));
            }
            let fast = versions.pop();
            let slow = versions.pop();
            row.stretched.push(slow.zip(fast));
        }
    }
    Ok(Some((row, steps)))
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
