//! Rust errors become Python exceptions, and so does a Rust panic: nothing that happens inside
//! the core can take the interpreter down.
//!
//! Every crate's error converts into the facade's one `ModelError`, which wraps it and says what
//! it is about (`kind`) and which file is missing (`missing_path`): [`to_exception`] chooses the
//! class from those two alone, so that a new error of a crate needs no code here, and carries the
//! error's causes along.
//!
//! The exception classes live in `choreo/_errors.py` (Python is where multiple inheritance from
//! `FileNotFoundError` is natural); this module looks them up when it raises one.

use std::any::Any;
use std::panic::{AssertUnwindSafe, catch_unwind};
use std::path::Path;

use choreo_model::{ErrorKind, ModelError};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;

/// The exception classes of `choreo._errors`.
#[derive(Debug, Clone, Copy)]
enum Class {
    Choreo,
    Bvh,
    BvhFileNotFound,
    Audio,
    AudioFileNotFound,
    Dataset,
    DatasetFileNotFound,
    Model,
    ModelFileNotFound,
    ModelInput,
}

impl Class {
    fn name(self) -> &'static str {
        match self {
            Class::Choreo => "ChoreoError",
            Class::Bvh => "BvhError",
            Class::BvhFileNotFound => "BvhFileNotFoundError",
            Class::Audio => "AudioError",
            Class::AudioFileNotFound => "AudioFileNotFoundError",
            Class::Dataset => "DatasetError",
            Class::DatasetFileNotFound => "DatasetFileNotFoundError",
            Class::Model => "ModelError",
            Class::ModelFileNotFound => "ModelFileNotFoundError",
            Class::ModelInput => "ModelInputError",
        }
    }

    /// Whether the class is also a `FileNotFoundError`, whose arguments are
    /// `(errno, strerror, filename)`.
    fn is_file_not_found(self) -> bool {
        matches!(
            self,
            Class::BvhFileNotFound
                | Class::AudioFileNotFound
                | Class::DatasetFileNotFound
                | Class::ModelFileNotFound
        )
    }
}

/// Builds an exception of `class` with `message`; a `FileNotFoundError` subclass gets the
/// usual `(errno, strerror, filename)` arguments, so that `error.filename` works.
fn exception(py: Python<'_>, class: Class, message: String, path: Option<&Path>) -> PyErr {
    let build = || -> PyResult<PyErr> {
        let class_object = py.import("choreo._errors")?.getattr(class.name())?;
        let instance = match path {
            Some(path) if class.is_file_not_found() => {
                let enoent = py.import("errno")?.getattr("ENOENT")?;
                class_object.call1((enoent, message, path.display().to_string()))?
            }
            _ => class_object.call1((message,))?,
        };
        Ok(PyErr::from_value(instance))
    };
    // Only a broken installation (no `choreo._errors`) gets here.
    build().unwrap_or_else(|lookup_error| lookup_error)
}

/// The Python exception of a Rust error: the one mapping of the bindings.
///
/// The class follows what the error is about and whether a file is missing; an argument out of
/// range is Python's own `ValueError`. An error about a BVH file (a data set's or a model
/// directory's too) keeps its file and line as the `path` and `line` attributes. The Rust
/// error's causes (its `source` chain, outermost first) are the `causes` attribute, a list of
/// their messages, and the exception's `__cause__` chain, one `ChoreoError` for each, so a
/// traceback shows them as Python shows its own chained exceptions.
pub fn to_exception(py: Python<'_>, error: impl Into<ModelError>) -> PyErr {
    let error = error.into();
    let missing = error.missing_path();
    let class = match (error.kind(), missing.is_some()) {
        (ErrorKind::InvalidArgument, _) => None,
        (ErrorKind::Bvh, false) => Some(Class::Bvh),
        (ErrorKind::Bvh, true) => Some(Class::BvhFileNotFound),
        (ErrorKind::Audio, false) => Some(Class::Audio),
        (ErrorKind::Audio, true) => Some(Class::AudioFileNotFound),
        (ErrorKind::Dataset, false) => Some(Class::Dataset),
        (ErrorKind::Dataset, true) => Some(Class::DatasetFileNotFound),
        (ErrorKind::Model, false) => Some(Class::Model),
        (ErrorKind::Model, true) => Some(Class::ModelFileNotFound),
        // Features or data that do not fit the model: also a ValueError.
        (ErrorKind::ModelInput, _) => Some(Class::ModelInput),
        // Drawing or encoding a picture has no class of its own, nor has a kind the facade
        // adds later (its enum is non-exhaustive): the base class still carries the message.
        _ => Some(Class::Choreo),
    };
    let exception = match class {
        Some(class) => exception(py, class, error.to_string(), missing),
        None => PyValueError::new_err(error.to_string()),
    };
    // `line` and `path` are attributes, so that an editor or a notebook can point at them.
    if let Some(bvh) = error.bvh_error() {
        let value = exception.value(py);
        let _ = value.setattr("line", bvh.line());
        let _ = value.setattr("path", bvh.path().map(|path| path.display().to_string()));
    }
    attach_causes(py, &exception, &error);
    exception
}

/// Gives `raised` the messages of `error`'s causes: as its `causes` list and as a chain of
/// `ChoreoError`s under its `__cause__`.
fn attach_causes(py: Python<'_>, raised: &PyErr, error: &ModelError) {
    let causes: Vec<String> =
        std::iter::successors(std::error::Error::source(error), |cause| cause.source())
            .map(ToString::to_string)
            .collect();
    let _ = raised.value(py).setattr("causes", causes.clone());
    // Built from the innermost cause outwards, each the `__cause__` of the one above it.
    let mut below: Option<PyErr> = None;
    for message in causes.into_iter().rev() {
        let cause = exception(py, Class::Choreo, message, None);
        cause.set_cause(py, below.take());
        below = Some(cause);
    }
    raised.set_cause(py, below);
}

/// A `ModelError` saying `message`, for a refusal of the bindings themselves.
pub fn model_error(py: Python<'_>, message: String) -> PyErr {
    exception(py, Class::Model, message, None)
}

/// A `ModelInputError` (a `ModelError` and a `ValueError`) saying `message`, for a refusal of
/// the bindings themselves.
pub fn model_input_error(py: Python<'_>, message: String) -> PyErr {
    exception(py, Class::ModelInput, message, None)
}

/// Runs `work` without the GIL (other Python threads go on meanwhile) and turns its error, or
/// its panic, into a Python exception.
///
/// Work that raises Python exceptions of its own (a progress callback's) keeps them aside and
/// raises them after this returns: the error here is always a Rust crate's.
pub fn detached<T, E>(py: Python<'_>, work: impl FnOnce() -> Result<T, E> + Send) -> PyResult<T>
where
    T: Send,
    E: Into<ModelError> + Send,
{
    detached_infallible(py, work)?.map_err(|error| to_exception(py, error))
}

/// Runs `work`, which cannot fail, without the GIL; only its panic becomes an exception.
pub fn detached_infallible<T: Send>(
    py: Python<'_>,
    work: impl FnOnce() -> T + Send,
) -> PyResult<T> {
    py.detach(|| catch_unwind(AssertUnwindSafe(work)))
        .map_err(|panic| panic_exception(py, panic))
}

/// A `ChoreoError` that reports a panic of the core: a bug, never the user's input.
fn panic_exception(py: Python<'_>, panic: Box<dyn Any + Send>) -> PyErr {
    let detail = panic
        .downcast_ref::<&str>()
        .map(|text| text.to_string())
        .or_else(|| panic.downcast_ref::<String>().cloned())
        .unwrap_or_else(|| "no message".to_string());
    let message = format!("internal error in choreo (please report it): {detail}");
    exception(py, Class::Choreo, message, None)
}
