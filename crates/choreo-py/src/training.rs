//! `choreo._choreo._train` and `choreo._choreo._train_choreography`, the cores of
//! `choreo.train` (whose method choice and progress display are Python, in
//! `choreo/_training.py`): the thesis network's configuration from a dict or a TOML file,
//! training without the GIL, a progress callback that takes the GIL back for each report, and
//! Ctrl-C.

use std::ops::ControlFlow;
use std::path::PathBuf;

use choreo_model::choreography::GraphStats;
use choreo_model::thesis::{
    ChoreoConfig, ThesisError, TrainEvent, TrainOptions, TrainProgress, train_on_dataset,
};
use choreo_model::{ModelError, train_choreography};
use pyo3::exceptions::{PyTypeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::audio::as_path;
use crate::errors::{detached, to_exception};
use crate::json::{from_python, to_python};

/// The generator `choreo.train` makes: `method` (a name, or `None`) with the thesis-only
/// arguments given (`thesis_options`, by their Python names), decided by the facade as for
/// the CLI; a `ValueError` for an unknown method or thesis options with `"choreography"`.
#[pyfunction]
pub fn _training_method(
    py: Python<'_>,
    method: Option<&str>,
    thesis_options: Vec<String>,
) -> PyResult<&'static str> {
    let asked = method
        .map(|name| crate::model::parse_method(py, name))
        .transpose()?;
    let names: Vec<&str> = thesis_options.iter().map(String::as_str).collect();
    choreo_model::Method::to_train(asked, &names, "pass method='thesis'")
        .map(choreo_model::Method::name)
        .map_err(|error| to_exception(py, error))
}

/// Trains a model into `out_dir` on the data set in `data_dir`; see `choreo.train`.
///
/// `on_progress(step, total, metrics)` is called for every report of training. A
/// `KeyboardInterrupt` (checked before each call) or an exception of `on_progress` stops
/// training at that step, with the step saved as the checkpoint, and is raised here.
#[pyfunction]
#[pyo3(signature = (data_dir, out_dir, config = None, on_progress = None, resume = false, max_steps = None))]
pub fn _train<'py>(
    py: Python<'py>,
    data_dir: PathBuf,
    out_dir: PathBuf,
    config: Option<&Bound<'py, PyAny>>,
    on_progress: Option<Py<PyAny>>,
    resume: bool,
    max_steps: Option<usize>,
) -> PyResult<Bound<'py, PyAny>> {
    let config = training_config(config)?;
    let options = TrainOptions {
        resume,
        max_steps,
        // The loss curve is drawn above the network (choreo-evaluation), beside its CSV.
        loss_plot: Some(choreo_model::evaluation::loss::loss_plot),
        ..TrainOptions::default()
    };
    let mut stopped_by: Option<PyErr> = None;
    let summary = detached(py, || {
        train_on_dataset(&data_dir, &out_dir, &config, &options, |progress| {
            if stopped_by.is_some() {
                return ControlFlow::Break(()); // the Finished report after a stop
            }
            Python::attach(
                |py| match report(py, on_progress.as_ref(), progress, max_steps) {
                    Ok(()) => ControlFlow::Continue(()),
                    Err(error) => {
                        stopped_by = Some(error);
                        ControlFlow::Break(())
                    }
                },
            )
        })
    })?;
    if let Some(error) = stopped_by {
        return Err(error);
    }
    let summary = serde_json::json!({
        "method": "thesis",
        "model_dir": out_dir,
        "steps": summary.steps,
        "epochs": summary.epochs,
        "best_val_loss": summary.best_val_loss,
        "final_train_loss": summary.final_train_loss,
        "stopped_early": summary.stopped_early,
        "history": summary.history,
    });
    to_python(py, &summary)
}

/// Builds the choreography library of the data set in `data_dir` into
/// `out_dir/choreography` (what `choreo train` does by default); see `choreo.train`.
///
/// `on_progress(done, total)` is called after each analysed dance. A `KeyboardInterrupt`
/// (checked before each call) or an exception of `on_progress` is raised once the analysis
/// ends (it cannot stop midway), and then nothing is written.
#[pyfunction]
#[pyo3(signature = (data_dir, out_dir, on_progress = None))]
pub fn _train_choreography<'py>(
    py: Python<'py>,
    data_dir: PathBuf,
    out_dir: PathBuf,
    on_progress: Option<Py<PyAny>>,
) -> PyResult<Bound<'py, PyAny>> {
    let mut stopped_by: Option<PyErr> = None;
    let stats = detached(py, || {
        build_library(&data_dir, &out_dir, |done, total| {
            if stopped_by.is_some() {
                return false;
            }
            Python::attach(|py| -> PyResult<()> {
                py.check_signals()?;
                if let Some(callback) = &on_progress {
                    callback.call1(py, (done, total))?;
                }
                Ok(())
            })
            .map_err(|error| stopped_by = Some(error))
            .is_ok()
        })
    })?;
    if let Some(error) = stopped_by {
        return Err(error);
    }
    let Some(stats) = stats else {
        // Unreachable: the library is only left unwritten after a stop.
        return Err(PyValueError::new_err("training stopped"));
    };
    let summary = serde_json::json!({
        "method": "choreography",
        "model_dir": out_dir,
        "units": stats.units,
        "edges": stats.edges,
        "jumps": stats.jumps,
        "reachable": stats.reachable,
        "can_continue": stats.can_continue,
        "largest_component": stats.largest_component,
    });
    to_python(py, &summary)
}

/// `choreo_model::train_choreography` with a progress callback that says whether to go on
/// (`false`: stop; nothing is written).
fn build_library(
    data_dir: &std::path::Path,
    out_dir: &std::path::Path,
    mut on_progress: impl FnMut(usize, usize) -> bool,
) -> Result<Option<GraphStats>, ModelError> {
    train_choreography(data_dir, out_dir, |done, total| {
        if on_progress(done, total) {
            ControlFlow::Continue(())
        } else {
            ControlFlow::Break(())
        }
    })
}

/// Hands one progress report to Python: first a pending Ctrl-C (`KeyboardInterrupt`), then
/// `callback(step, total, metrics)`.
fn report(
    py: Python<'_>,
    callback: Option<&Py<PyAny>>,
    progress: &TrainProgress,
    max_steps: Option<usize>,
) -> PyResult<()> {
    py.check_signals()?;
    let Some(callback) = callback else {
        return Ok(());
    };
    let planned = progress.epochs * progress.batches_per_epoch;
    let total = max_steps.map_or(planned, |max| max.min(planned));
    let metrics = PyDict::new(py);
    metrics.set_item("event", event_name(progress.event))?;
    metrics.set_item("epoch", progress.epoch)?;
    metrics.set_item("epochs", progress.epochs)?;
    metrics.set_item("batch", progress.batch)?;
    metrics.set_item("batches_per_epoch", progress.batches_per_epoch)?;
    metrics.set_item("train_loss", progress.train_loss)?;
    metrics.set_item("val_loss", progress.val_loss)?;
    metrics.set_item("elapsed_s", progress.elapsed.as_secs_f64())?;
    metrics.set_item("eta_s", progress.eta.map(|eta| eta.as_secs_f64()))?;
    callback.call1(py, (progress.step, total, metrics))?;
    Ok(())
}

fn event_name(event: TrainEvent) -> &'static str {
    match event {
        TrainEvent::Step => "step",
        TrainEvent::EpochEnd => "epoch_end",
        TrainEvent::Checkpoint => "checkpoint",
        TrainEvent::Finished => "finished",
    }
}

/// The thesis's configuration at 26 fps, with the values of `config` (a dict, or the path of
/// a TOML file, of the same nesting) put over it.
fn training_config(config: Option<&Bound<'_, PyAny>>) -> PyResult<ChoreoConfig> {
    let Some(config) = config else {
        return Ok(ChoreoConfig::default());
    };
    if let Some(path) = as_path(config)? {
        return ChoreoConfig::from_toml_file(&path).map_err(|error| {
            let error = ModelError::from(ThesisError::from(error));
            // The file is the caller's argument, not a model directory's: a missing one stays
            // a FileNotFoundError, anything else wrong with it is a bad argument (ValueError),
            // as for a dict.
            let error = match error.missing_path() {
                Some(_) => error,
                None => ModelError::InvalidConfig(error.to_string()),
            };
            to_exception(config.py(), error)
        });
    }
    if !config.is_instance_of::<PyDict>() {
        return Err(PyTypeError::new_err(format!(
            "config: expected a dict, the path of a TOML file or None, got {}",
            config.get_type().name()?
        )));
    }
    ChoreoConfig::from_overrides(from_python(config, "config")?)
        .map_err(|error| to_exception(config.py(), ThesisError::from(error)))
}
