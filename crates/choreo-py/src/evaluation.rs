//! `choreo.evaluate`: the dance-metric table of `choreo eval` (every generator and control
//! danced to the songs of a split and scored against the real dances), or, with `mse=True`,
//! the thesis network's frame-by-frame errors against two baselines.

use std::ops::ControlFlow;
use std::path::{Path, PathBuf};

use choreo_model::dataset::Split;
use choreo_model::evaluation::thesis_scores::evaluate_on_dataset;
use choreo_model::evaluation::{DanceEvaluation, EvalOptions, EvalProgress, evaluate_dances_with};
use choreo_model::{Choreographer, Method};
use pyo3::exceptions::{PyTypeError, PyValueError};
use pyo3::prelude::*;
use serde_json::Value;

use crate::audio::as_path;
use crate::errors::{detached, model_error, model_input_error};
use crate::json::to_python;
use crate::model::Model;

/// Score the generators' dances on a data set: liveliness, beats, tempo, motion quality, FID.
///
/// Every generator and control dances the songs of ``split``, and each dance is scored
/// against the real dance of the same song, as ``choreo eval DATA`` does on the command
/// line. Rows: ``'ground truth'``, ``'choreography'`` (the default generator) and its
/// ablations ``'choreography (random)'``, ``'choreography (music-neighbour)'``,
/// ``'choreography (learned)'``, ``'thesis'`` (the LSTM network), the controls ``'mean pose'``
/// and ``'random real motion'`` (training frames in order from a random place of another
/// song's dance, ignoring the music), and ``'ground truth against a swapped song'``.
///
/// With ``mse=True`` it returns instead the thesis's report: each pair's song goes through
/// the thesis network, and its raw output (quaternion components before normalisation, what
/// training minimises) is compared with the pair's motion frame by frame. Two baselines that
/// use no model are scored the same way: ``mean_pose``, the training split's mean frame
/// whatever the music, and ``nearest_neighbour``, the training frame whose standardised
/// audio features are nearest (on the training split it finds the frame itself, hence ~0).
/// These errors reward standing still; the dance table is the measure to judge a dance by.
///
/// Parameters
/// ----------
/// data_dir : str or os.PathLike
///     A data set folder (a ``dataset.toml`` or stem pairs, design §5) of the model's
///     skeleton; pairs without a split count as training, ``test`` pairs are left out. It
///     needs at least one training pair (the controls and baselines are fitted on it).
/// model : Model, str, os.PathLike or None
///     A ``Model``: its generator replaces the built-in one of its kind in the table (with
///     ``mse=True``, a thesis ``Model``). A model directory: its choreography library and/or
///     thesis network replace the built-in ones (with ``mse=True``, its thesis network).
///     ``None``: the built-in generators.
/// split : {'train', 'val'} or 'all'
///     Whose songs: ``'val'`` (songs no model trained on this data set saw), ``'train'``
///     (the songs it learned from), ``'all'`` (both). With ``mse=True``: report only the
///     pairs and the total of this split (``'all'`` or ``None``: both).
/// stretch_test : bool
///     Run the slow/fast test: each song time-stretched by 0.8 and 1.25 and danced again by
///     the default choreography generator and the thesis network (three times the work).
/// seed : int
///     Seed of the generators and of the random-motion control.
/// mse : bool
///     Return the thesis network's MSE report instead of the dance table.
/// progress : bool or callable
///     ``True``: a line of text on stderr, redrawn for each piece of work. ``False``:
///     nothing. A callable is called as ``progress(done, total, what)`` before each piece
///     (one generator dancing one song, the controls, the scoring) and once at the end,
///     with ``done`` pieces finished of ``total`` (0 while loading) and ``what`` a ``str``
///     such as ``'val: choreography: DANCE_W_3'``. An exception it raises, or Ctrl-C, stops
///     the evaluation at the next piece and is raised by ``evaluate``. The work runs
///     without the GIL: other Python threads go on meanwhile.
///
/// Returns
/// -------
/// report : dict
///     The dance table of one split: ``split`` (``'train'`` or ``'val'``), ``table`` and
///     ``novelty``; with ``split='all'``, ``{'train': ..., 'val': ...}`` of those. ``table``
///     has ``songs``, ``rows`` (each with ``name``, ``songs_available``, ``mean``,
///     ``per_style`` and ``per_song`` scores, ``fid_k``, ``fid_g``, ``div_k``, ``div_g``,
///     ``music_sensitivity``), ``fid_halves_k``/``fid_halves_g`` (two halves of the real
///     dances: the scale of "as good as real") and ``warnings``. Scores include
///     ``mean_joint_speed`` (cm/s) and ``speed_ratio`` (1.0 = as lively as the real dance),
///     ``mean_pose_distance`` (cm) and ``spread_ratio``, ``bas_bailando`` and ``bas_fact``
///     (``own``, ``swapped`` and ``gap``), ``tempo_ratio``, ``jerk``, ``pfc``,
///     ``foot_skating``; a value that is not defined is ``None``. ``novelty``: per song, how
///     the default generator's dance copies the training dances (``sequences_per_minute``,
///     ``longest_copy_bars``, ``median_copy_bars``).
///
///     With ``mse=True``: ``sequences``, one dict per pair, training split first, with
///     ``name``, ``split`` (``'train'`` or ``'val'``) and ``scores``; ``train`` and
///     ``validation``: the scores of all frames of that split together, or ``None`` without
///     such frames. Scores are ``{'frames': int, 'model': m, 'mean_pose': m,
///     'nearest_neighbour': m}``, each ``m`` ``{'mse': float, 'sse': float, 'angle_deg':
///     float}``: mean and sum of squared errors of the quaternion components
///     (dimensionless) and mean geodesic angle between predicted and true joint rotations,
///     in degrees, over frames and joints.
///
/// Raises
/// ------
/// DatasetFileNotFoundError
///     For a missing data set, or a file its ``dataset.toml`` lists.
/// DatasetError
///     For a data set that cannot be opened or read (a malformed ``dataset.toml``, ...).
/// ModelFileNotFoundError
///     For a missing model directory, or a file it names.
/// ModelInputError
///     If the data set's skeleton or features do not fit the model, or if ``mse=True`` and
///     ``model`` is the choreography generator.
/// ModelError
///     If the data set has no training pair (or no pair of ``split``), or the model cannot
///     be loaded.
/// ValueError
///     For an unknown ``split``.
#[pyfunction]
#[pyo3(
    signature = (data_dir, model = None, *, split = Some("val".to_string()), stretch_test = true, seed = 0, mse = false, progress = ProgressArg::Flag(true)),
    text_signature = "(data_dir, model=None, *, split='val', stretch_test=True, seed=0, mse=False, progress=True)"
)]
#[allow(clippy::too_many_arguments)]
pub fn evaluate<'py>(
    py: Python<'py>,
    data_dir: PathBuf,
    model: Option<&Bound<'py, PyAny>>,
    split: Option<String>,
    stretch_test: bool,
    seed: u64,
    mse: bool,
    progress: ProgressArg,
) -> PyResult<Bound<'py, PyAny>> {
    let split = match split.as_deref() {
        Some("all") | None => None,
        Some(name) => match name.parse::<Split>() {
            Ok(split @ (Split::Train | Split::Val)) => Some(split),
            _ => {
                return Err(PyValueError::new_err(format!(
                    "split: expected 'train', 'val' or 'all', got {name:?}"
                )));
            }
        },
    };
    if mse {
        return thesis_report(py, &data_dir, model, split);
    }
    let generators = Generators::resolve(py, model)?;
    let splits = match split {
        Some(split) => vec![split],
        None => vec![Split::Train, Split::Val],
    };
    let mut reporter = Reporter::new(progress);
    let mut evaluations: Vec<(Split, DanceEvaluation)> = Vec::new();
    for split in splits {
        let options = EvalOptions {
            split,
            choreography: generators.choreography(),
            thesis: generators.thesis(),
            generated: None,
            stretch_test,
            seed,
            report: None,
            styles: &[],
            style_classifier: None,
        };
        let result = detached(py, || {
            evaluate_dances_with(&data_dir, &options, |progress| {
                reporter.report(split, progress)
            })
        });
        let evaluation = match (result, reporter.stopped_by.take()) {
            (_, Some(error)) => {
                reporter.finish(py);
                return Err(error);
            }
            (Err(error), None) => {
                reporter.finish(py);
                return Err(error);
            }
            (Ok(evaluation), None) => evaluation,
        };
        match evaluation {
            Some(evaluation) => evaluations.push((split, evaluation)),
            None => {
                reporter.finish(py);
                return Err(model_error(py, "the evaluation stopped".to_string()));
            }
        }
    }
    reporter.finish(py);
    let value = match evaluations.as_slice() {
        [(_, evaluation)] if split.is_some() => to_value(evaluation)?,
        all => Value::Object(
            all.iter()
                .map(|(split, evaluation)| Ok((split.name().to_string(), to_value(evaluation)?)))
                .collect::<PyResult<_>>()?,
        ),
    };
    to_python(py, &value)
}

/// `progress=`: a flag (a text bar or nothing) or a callable.
#[derive(FromPyObject)]
pub enum ProgressArg {
    /// `True`: a text bar on stderr; `False`: nothing.
    Flag(bool),
    /// `progress(done, total, what)`.
    Callback(Py<PyAny>),
}

/// Hands progress reports to Python (taking the GIL back for each), remembering the first
/// exception (of the callback, or Ctrl-C) that stops the evaluation.
struct Reporter {
    progress: ProgressArg,
    /// The text bar has been drawn (and needs a newline at the end).
    drawn: bool,
    stopped_by: Option<PyErr>,
}

impl Reporter {
    fn new(progress: ProgressArg) -> Reporter {
        Reporter {
            progress,
            drawn: false,
            stopped_by: None,
        }
    }

    fn report(&mut self, split: Split, progress: &EvalProgress) -> ControlFlow<()> {
        if self.stopped_by.is_some() {
            return ControlFlow::Break(());
        }
        let what = format!("{}: {}", split.name(), progress.what);
        let result = Python::attach(|py| -> PyResult<()> {
            py.check_signals()?;
            match &self.progress {
                ProgressArg::Flag(false) => {}
                ProgressArg::Callback(callback) => {
                    callback.call1(py, (progress.done, progress.total, what))?;
                }
                ProgressArg::Flag(true) => {
                    const WIDTH: usize = 30;
                    let filled = (WIDTH * progress.done)
                        .checked_div(progress.total)
                        .unwrap_or(0)
                        .min(WIDTH);
                    let bar = "#".repeat(filled) + &".".repeat(WIDTH - filled);
                    let line = format!(
                        "\r[{bar}] {}/{} evaluate {what:<48.48}",
                        progress.done, progress.total
                    );
                    let stderr = py.import("sys")?.getattr("stderr")?;
                    stderr.call_method1("write", (line,))?;
                    stderr.call_method0("flush")?;
                    self.drawn = true;
                }
            }
            Ok(())
        });
        match result {
            Ok(()) => ControlFlow::Continue(()),
            Err(error) => {
                self.stopped_by = Some(error);
                ControlFlow::Break(())
            }
        }
    }

    /// Ends the text bar's line.
    fn finish(&mut self, py: Python<'_>) {
        if std::mem::take(&mut self.drawn)
            && let Ok(stderr) = py.import("sys").and_then(|sys| sys.getattr("stderr"))
        {
            let _ = stderr.call_method1("write", ("\n",));
            let _ = stderr.call_method0("flush");
        }
    }
}

/// The generators that replace the built-in ones: a `Model`'s, or a model directory's.
enum Generators {
    BuiltIn,
    Model(Py<Model>),
    Dir {
        choreography: Option<Choreographer>,
        thesis: Option<Choreographer>,
    },
}

impl Generators {
    fn resolve(py: Python<'_>, model: Option<&Bound<'_, PyAny>>) -> PyResult<Generators> {
        let Some(model) = model else {
            return Ok(Generators::BuiltIn);
        };
        if let Ok(model) = model.cast::<Model>() {
            return Ok(Generators::Model(model.clone().unbind()));
        }
        let Some(dir) = as_path(model)? else {
            return Err(PyTypeError::new_err(format!(
                "model: expected a choreo.Model, a model directory or None, got {}",
                model.get_type().name()?
            )));
        };
        detached(py, || {
            // Neither: the error names the directory and what it lacks.
            let model_dir = choreo_model::ModelDir::open(&dir)?;
            let load = |method| {
                model_dir
                    .holds(method)
                    .then(|| model_dir.load(Some(method)))
                    .transpose()
            };
            Ok::<_, choreo_model::ModelError>(Generators::Dir {
                choreography: load(Method::Choreography)?,
                thesis: load(Method::Thesis)?,
            })
        })
    }

    fn of_kind(&self, method: Method) -> Option<&Choreographer> {
        match self {
            Generators::BuiltIn => None,
            Generators::Model(model) => {
                let generator = model.get().generator();
                (generator.method() == method).then_some(generator)
            }
            Generators::Dir {
                choreography,
                thesis,
            } => match method {
                Method::Choreography => choreography.as_ref(),
                Method::Thesis => thesis.as_ref(),
            },
        }
    }

    fn choreography(&self) -> Option<&Choreographer> {
        self.of_kind(Method::Choreography)
    }

    fn thesis(&self) -> Option<&Choreographer> {
        self.of_kind(Method::Thesis)
    }
}

fn to_value(evaluation: &DanceEvaluation) -> PyResult<Value> {
    serde_json::to_value(evaluation)
        .map_err(|error| PyValueError::new_err(format!("internal JSON error: {error}")))
}

/// `mse=True`: the thesis network's report, of one split or (`None`) both.
fn thesis_report<'py>(
    py: Python<'py>,
    data_dir: &Path,
    model: Option<&Bound<'py, PyAny>>,
    split: Option<Split>,
) -> PyResult<Bound<'py, PyAny>> {
    let model = resolve_thesis(py, model)?;
    let Some(choreographer) = model.get().thesis() else {
        return Err(model_input_error(
            py,
            "model: choreo.evaluate(..., mse=True) scores the thesis network (its quaternion \
             errors against the ground truth); this is the choreography generator, which \
             copies no pose frame by frame. Pass choreo.Model.default(method=\"thesis\") or \
             choreo.Model.load(dir, method=\"thesis\"), or score the choreography generator's \
             dances (liveliness, beats, tempo, travel, FID) with choreo.evaluate(data_dir, \
             model) without mse=True, as `choreo eval DATA` does on the command line"
                .to_string(),
        ));
    };
    check_has_training_pairs(py, data_dir)?;
    let report = detached(py, || evaluate_on_dataset(choreographer, data_dir))?;
    let mut report = serde_json::to_value(&report)
        .map_err(|error| PyValueError::new_err(format!("internal JSON error: {error}")))?;
    if let Some(split) = split {
        keep_split(&mut report, split);
    }
    to_python(py, &report)
}

/// A `Model` as given, the thesis network of a model directory, or the built-in one.
fn resolve_thesis(py: Python<'_>, model: Option<&Bound<'_, PyAny>>) -> PyResult<Py<Model>> {
    match model {
        None => Py::new(py, Model::builtin(py, Method::Thesis)?),
        Some(model) => {
            if let Ok(model) = model.cast::<Model>() {
                return Ok(model.clone().unbind());
            }
            match as_path(model)? {
                Some(path) => Py::new(py, Model::from_dir(py, path, Some(Method::Thesis))?),
                None => Err(PyTypeError::new_err(format!(
                    "model: expected a choreo.Model, a model directory or None, got {}",
                    model.get_type().name()?
                ))),
            }
        }
    }
}

/// The baselines are fitted on the training split: without one there is nothing to compare.
fn check_has_training_pairs(py: Python<'_>, data_dir: &std::path::Path) -> PyResult<()> {
    let set = detached(py, || choreo_model::dataset::DataSet::open(data_dir))?;
    let has_training = set
        .pairs(choreo_model::dataset::Split::Train)
        .next()
        .is_some();
    if has_training {
        return Ok(());
    }
    let message = format!(
        "{}: no pair of the training split (the baselines are fitted on it; pairs without a \
         split count as training)",
        data_dir.display()
    );
    Err(model_error(py, message))
}

/// Removes the sequences and the total (the report's `train` or `validation`) of the other
/// split from `report`.
fn keep_split(report: &mut Value, split: Split) {
    if let Some(Value::Array(sequences)) = report.get_mut("sequences") {
        sequences
            .retain(|sequence| sequence.get("split").and_then(Value::as_str) == Some(split.name()));
    }
    let other = if split == Split::Train {
        "validation"
    } else {
        "train"
    };
    if let Some(total) = report.get_mut(other) {
        *total = Value::Null;
    }
}
