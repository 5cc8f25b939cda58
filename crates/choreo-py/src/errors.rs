//! Rust errors become Python exceptions, and so does a Rust panic: nothing that happens inside
//! the core can take the interpreter down.
//!
//! The exception classes live in `choreo/_errors.py` (Python is where multiple inheritance from
//! `FileNotFoundError` is natural); this module looks them up when it raises one.

use std::any::Any;
use std::io::ErrorKind;
use std::panic::{AssertUnwindSafe, catch_unwind};
use std::path::Path;

use choreo_model::ModelError;
use choreo_model::audio_features::AudioError;
use choreo_model::bvh::{BvhError, BvhErrorKind, EditError};
use choreo_model::dataset::DatasetError;
use choreo_model::render::RenderError;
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
            Class::Model => "ModelError",
            Class::ModelFileNotFound => "ModelFileNotFoundError",
            Class::ModelInput => "ModelInputError",
        }
    }
}

/// Builds an exception of `class` with `message`; a `FileNotFoundError` subclass gets the
/// usual `(errno, strerror, filename)` arguments, so that `error.filename` works.
fn exception(py: Python<'_>, class: Class, message: String, path: Option<&Path>) -> PyErr {
    let build = || -> PyResult<PyErr> {
        let class_object = py.import("choreo._errors")?.getattr(class.name())?;
        let instance = match (class, path) {
            (
                Class::BvhFileNotFound | Class::AudioFileNotFound | Class::ModelFileNotFound,
                Some(path),
            ) => {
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

/// A Rust error that has a Python exception.
pub trait IntoPyException {
    /// The exception to raise.
    fn into_exception(self, py: Python<'_>) -> PyErr;
}

impl IntoPyException for PyErr {
    fn into_exception(self, _py: Python<'_>) -> PyErr {
        self
    }
}

impl IntoPyException for BvhError {
    fn into_exception(self, py: Python<'_>) -> PyErr {
        let missing =
            matches!(self.kind(), BvhErrorKind::Io(io) if io.kind() == ErrorKind::NotFound);
        let class = if missing && self.path().is_some() {
            Class::BvhFileNotFound
        } else {
            Class::Bvh
        };
        let error = exception(py, class, self.to_string(), self.path());
        // `line` and `path` are attributes, so that an editor or a notebook can point at them.
        let value = error.value(py);
        let _ = value.setattr("line", self.line());
        let _ = value.setattr("path", self.path().map(|path| path.display().to_string()));
        error
    }
}

impl IntoPyException for EditError {
    fn into_exception(self, _py: Python<'_>) -> PyErr {
        PyValueError::new_err(self.to_string())
    }
}

impl IntoPyException for AudioError {
    fn into_exception(self, py: Python<'_>) -> PyErr {
        match &self {
            AudioError::InvalidParameter { .. } => PyValueError::new_err(self.to_string()),
            AudioError::NotFound { path } => {
                exception(py, Class::AudioFileNotFound, self.to_string(), Some(path))
            }
            _ => exception(py, Class::Audio, self.to_string(), None),
        }
    }
}

impl IntoPyException for RenderError {
    fn into_exception(self, py: Python<'_>) -> PyErr {
        match self {
            RenderError::Decode(error) => error.into_exception(py),
            RenderError::Io {
                ref path,
                ref source,
            } if source.kind() == ErrorKind::NotFound => {
                exception(py, Class::AudioFileNotFound, self.to_string(), Some(path))
            }
            RenderError::Audio(_) | RenderError::Io { .. } => {
                exception(py, Class::Audio, self.to_string(), None)
            }
            RenderError::ImageSize { .. } | RenderError::FrameRate(_) => {
                PyValueError::new_err(self.to_string())
            }
            _ => exception(py, Class::Choreo, self.to_string(), None),
        }
    }
}

impl IntoPyException for ModelError {
    fn into_exception(self, py: Python<'_>) -> PyErr {
        let class = match &self {
            // The song's and the data set's own classes (AudioFileNotFoundError, BvhError, ...).
            ModelError::Audio(_) | ModelError::Dataset(_) => {
                return match self {
                    ModelError::Audio(error) => error.into_exception(py),
                    ModelError::Dataset(error) => error.into_exception(py),
                    _ => unreachable!("matched above"),
                };
            }
            ModelError::InvalidConfig(_) => return PyValueError::new_err(self.to_string()),
            // Features of another dimension than the model's, or data of another skeleton.
            ModelError::Shape { .. } | ModelError::Mismatch { .. } => Class::ModelInput,
            _ if self.missing_path().is_some() => Class::ModelFileNotFound,
            _ => Class::Model,
        };
        let error = exception(py, class, self.to_string(), self.missing_path());
        // A BVH file of a model directory keeps its file and line, as a BvhError does.
        if let Some(bvh) = self.bvh_error() {
            let value = error.value(py);
            let _ = value.setattr("line", bvh.line());
            let _ = value.setattr("path", bvh.path().map(|path| path.display().to_string()));
        }
        error
    }
}

impl IntoPyException for choreo_model::thesis::ThesisError {
    fn into_exception(self, py: Python<'_>) -> PyErr {
        ModelError::from(self).into_exception(py)
    }
}

impl IntoPyException for DatasetError {
    fn into_exception(self, py: Python<'_>) -> PyErr {
        match self {
            DatasetError::Bvh(error) => error.into_exception(py),
            DatasetError::Audio { source, .. } => source.into_exception(py),
            DatasetError::Io {
                ref path,
                ref source,
            } if source.kind() == ErrorKind::NotFound => {
                let path = path.clone();
                exception(py, Class::ModelFileNotFound, self.to_string(), Some(&path))
            }
            _ => exception(py, Class::Model, self.to_string(), None),
        }
    }
}

/// A `ModelError` saying `message`.
pub fn model_error(py: Python<'_>, message: String) -> PyErr {
    exception(py, Class::Model, message, None)
}

/// A `ModelInputError` (a `ModelError` and a `ValueError`) saying `message`.
pub fn model_input_error(py: Python<'_>, message: String) -> PyErr {
    exception(py, Class::ModelInput, message, None)
}

/// Runs `work` without the GIL (other Python threads go on meanwhile) and turns its error, or
/// its panic, into a Python exception.
pub fn detached<T, E>(py: Python<'_>, work: impl FnOnce() -> Result<T, E> + Send) -> PyResult<T>
where
    T: Send,
    E: IntoPyException + Send,
{
    match py.detach(|| catch_unwind(AssertUnwindSafe(work))) {
        Ok(Ok(value)) => Ok(value),
        Ok(Err(error)) => Err(error.into_exception(py)),
        Err(panic) => Err(panic_exception(py, panic)),
    }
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
