//! `choreo.evaluate`: a model against the ground truth of a data set, with the thesis's
//! metrics and two baselines.

use std::path::PathBuf;

use choreo_model::{Method, evaluate_on_dataset};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use serde_json::Value;

use crate::audio::as_path;
use crate::errors::{detached, model_error, model_input_error};
use crate::json::to_python;
use crate::model::Model;

/// Evaluate the thesis network on a data set against its ground-truth motion.
///
/// The choreography generator (the default ``Model``) is scored by ``choreo eval DATA`` on
/// the command line instead: its dances re-compose real motion, so a frame-by-frame error
/// against the ground truth says little about them.
///
/// Each pair's song goes through the model; its raw output (quaternion components before
/// normalisation, what training minimises) is compared with the pair's motion. Two baselines
/// that use no model are scored the same way: ``mean_pose``, the training split's mean frame
/// whatever the music, and ``nearest_neighbour``, the training frame whose standardised audio
/// features are nearest (on the training split it finds the frame itself, hence ~0).
///
/// Parameters
/// ----------
/// data_dir : str or os.PathLike
///     A data set folder (a ``dataset.toml`` or stem pairs, design §5) of the model's
///     skeleton; pairs without a split count as training, ``test`` pairs are left out. It
///     needs at least one training pair (the baselines are fitted on the training split).
/// model : Model, str, os.PathLike or None
///     A thesis ``Model`` (``method='thesis'``), or a model directory (its thesis network);
///     ``None`` for the built-in thesis network.
/// split : {'train', 'val'} or None
///     Report only the pairs and the total of this split; ``None`` for both.
///
/// Returns
/// -------
/// report : dict
///     ``sequences``: one dict per pair, training split first, with ``name``, ``split``
///     (``'train'`` or ``'val'``) and ``scores``; ``train`` and ``validation``: the scores of
///     all frames of that split together, or ``None`` without such frames. Scores are
///     ``{'frames': int, 'model': m, 'mean_pose': m, 'nearest_neighbour': m}``, each ``m``
///     ``{'mse': float, 'sse': float, 'angle_deg': float}``: mean and sum of squared errors of
///     the quaternion components (dimensionless) and mean geodesic angle between predicted and
///     true joint rotations, in degrees, over frames and joints.
///
/// Raises
/// ------
/// ModelFileNotFoundError
///     For a missing data set or model directory, or a file they name.
/// ModelInputError
///     If the data set's skeleton or features do not fit the model, or if ``model`` is the
///     choreography generator.
/// ModelError
///     If the data set has no training pair, or the model cannot be loaded.
#[pyfunction]
#[pyo3(signature = (data_dir, model = None, split = None))]
pub fn evaluate<'py>(
    py: Python<'py>,
    data_dir: PathBuf,
    model: Option<&Bound<'py, PyAny>>,
    split: Option<&str>,
) -> PyResult<Bound<'py, PyAny>> {
    if let Some(split) = split
        && split != "train"
        && split != "val"
    {
        return Err(PyValueError::new_err(format!(
            "split: expected 'train', 'val' or None, got {split:?}"
        )));
    }
    let model = resolve_model(py, model)?;
    let Some(choreographer) = model.get().thesis() else {
        return Err(model_input_error(
            py,
            "model: choreo.evaluate scores the thesis network (its quaternion errors against \
             the ground truth); this is the choreography generator, which copies no pose \
             frame by frame. Pass choreo.Model.default(method=\"thesis\") or \
             choreo.Model.load(dir, method=\"thesis\"), or score the choreography generator's \
             dances (liveliness, beats, tempo, travel, FID) with `choreo eval DATA` on the \
             command line"
                .to_string(),
        ));
    };
    check_has_training_pairs(py, &data_dir)?;
    let report = detached(py, || evaluate_on_dataset(choreographer, &data_dir))?;
    let mut report = serde_json::to_value(&report)
        .map_err(|error| PyValueError::new_err(format!("internal JSON error: {error}")))?;
    if let Some(split) = split {
        keep_split(&mut report, split);
    }
    to_python(py, &report)
}

/// A `Model` as given, the thesis network of a model directory, or the built-in one.
fn resolve_model(py: Python<'_>, model: Option<&Bound<'_, PyAny>>) -> PyResult<Py<Model>> {
    match model {
        None => Py::new(py, Model::builtin(py, Method::Thesis)?),
        Some(model) => {
            if let Ok(model) = model.cast::<Model>() {
                return Ok(model.clone().unbind());
            }
            match as_path(model)? {
                Some(path) => Py::new(py, Model::from_dir(py, path, Some(Method::Thesis))?),
                None => Err(pyo3::exceptions::PyTypeError::new_err(format!(
                    "model: expected a choreo.Model, a model directory or None, got {}",
                    model.get_type().name()?
                ))),
            }
        }
    }
}

/// The baselines are fitted on the training split: without one there is nothing to compare.
fn check_has_training_pairs(py: Python<'_>, data_dir: &std::path::Path) -> PyResult<()> {
    let set = detached(py, || dataset::DataSet::open(data_dir))?;
    let has_training = set
        .pairs
        .iter()
        .any(|pair| matches!(pair.split, None | Some(dataset::Split::Train)));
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

/// Removes the sequences and the total of the other split from `report`.
fn keep_split(report: &mut Value, split: &str) {
    if let Some(Value::Array(sequences)) = report.get_mut("sequences") {
        sequences.retain(|sequence| sequence.get("split").and_then(Value::as_str) == Some(split));
    }
    let other = if split == "train" {
        "validation"
    } else {
        "train"
    };
    if let Some(total) = report.get_mut(other) {
        *total = Value::Null;
    }
}
