//! `choreo.Model`: a trained music-to-motion model (the built-in one or a model directory) and
//! the dance it generates for a song or for its audio features.

use std::path::PathBuf;

use choreo_model::{Choreographer, default_device};
use numpy::PyUntypedArrayMethods;
use pyo3::prelude::*;

use crate::arrays::{Axis, float32_array};
use crate::audio::as_path;
use crate::errors::{detached, model_input_error};
use crate::motion::Motion;

/// A trained music-to-motion model: the thesis LSTM with its feature normaliser and skeleton.
#[pyclass(module = "choreo", frozen)]
pub struct Model {
    pub(crate) choreographer: Choreographer,
    /// The model directory, `None` for the built-in model.
    path: Option<PathBuf>,
}

impl Model {
    /// The built-in model.
    pub(crate) fn builtin(py: Python<'_>) -> PyResult<Model> {
        let choreographer = detached(py, Choreographer::builtin)?;
        Ok(Model {
            choreographer,
            path: None,
        })
    }

    /// The model of the model directory `path`.
    pub(crate) fn from_dir(py: Python<'_>, path: PathBuf) -> PyResult<Model> {
        let choreographer = detached(py, || Choreographer::load(&path, &default_device()))?;
        Ok(Model {
            choreographer,
            path: Some(path),
        })
    }
}

#[pymethods]
impl Model {
    /// Load the model of a model directory (written by :func:`choreo.train` or
    /// ``choreo train``): the snapshot its ``MODEL`` file names, the best so far.
    ///
    /// Parameters
    /// ----------
    /// path : str or os.PathLike
    ///     The model directory.
    ///
    /// Returns
    /// -------
    /// model : Model
    ///
    /// Raises
    /// ------
    /// ModelFileNotFoundError
    ///     If the directory, or a file of its snapshot, does not exist.
    /// ModelError
    ///     If its files are malformed or do not belong together.
    #[staticmethod]
    fn load(py: Python<'_>, path: PathBuf) -> PyResult<Model> {
        Model::from_dir(py, path)
    }

    /// The built-in model: trained on the Dance-with-Melody training split, 17 joints, 26 fps,
    /// ``stft755`` features (see ``models/builtin/TRAINING.md``). Needs no files.
    ///
    /// Returns
    /// -------
    /// model : Model
    #[staticmethod]
    fn default(py: Python<'_>) -> PyResult<Model> {
        Model::builtin(py)
    }

    /// Frames per second of the features the model reads and of the motion it generates.
    #[getter]
    fn fps(&self) -> f64 {
        self.choreographer.config().fps
    }

    /// Columns of the audio features the model reads (755 for ``stft755``).
    #[getter]
    fn feature_dim(&self) -> usize {
        self.choreographer.config().model.input_dim
    }

    /// Names of the joints of the model's skeleton, in file order; one quaternion each.
    #[getter]
    fn joint_names(&self) -> Vec<String> {
        let skeleton = self.choreographer.skeleton();
        skeleton
            .joint_names()
            .into_iter()
            .map(String::from)
            .collect()
    }

    /// The configuration the model was trained with, as ``choreo.train`` takes it: keys
    /// ``fps``, ``model`` (sizes) and ``training`` (optimiser, epochs, windows).
    #[getter]
    fn config<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        crate::json::to_python(py, self.choreographer.config())
    }

    /// The model directory, or ``None`` for the built-in model.
    #[getter]
    fn path(&self) -> Option<PathBuf> {
        self.path.clone()
    }

    /// Generate a dance for a song, or for its audio features.
    ///
    /// The LSTM runs over the whole song (in chunks that carry its state, so memory stays
    /// bounded); each joint's output is normalised to a unit quaternion and made
    /// sign-continuous over time, and the motion gets the model's skeleton, Euler order ZXY,
    /// no root translation.
    ///
    /// Parameters
    /// ----------
    /// path_or_features : str, os.PathLike or np.ndarray [shape=(frames, feature_dim)]
    ///     A song (WAV, MP3, FLAC or OGG; its features are computed as
    ///     ``audio_features(path, fps=model.fps)``), or such features (any real dtype,
    ///     converted to float32).
    ///
    /// Returns
    /// -------
    /// motion : Motion
    ///     ``frames`` frames at ``model.fps`` (``ceil(n * fps / sr)`` for a song of ``n``
    ///     samples at ``sr`` Hz); ``motion.quaternions`` has shape
    ///     ``(frames, len(model.joint_names), 4)``.
    ///
    /// Raises
    /// ------
    /// ModelInputError
    ///     If the features have another dimension than ``model.feature_dim``.
    /// ValueError
    ///     If the features are not a 2-D real array.
    /// AudioFileNotFoundError, AudioError
    ///     For a missing or undecodable song.
    fn generate(&self, py: Python<'_>, path_or_features: &Bound<'_, PyAny>) -> PyResult<Motion> {
        let choreographer = &self.choreographer;
        if let Some(path) = as_path(path_or_features)? {
            return detached(py, || choreographer.dance(&path)).map(Motion::new);
        }
        let shape = [Axis::any("frames"), Axis::any("feature_dim")];
        let features = float32_array(path_or_features, "features", &shape)?;
        let columns = features.shape()[1];
        let dim = self.feature_dim();
        if columns != dim {
            return Err(model_input_error(
                py,
                format!(
                    "features: expected an array of shape (frames, feature_dim={dim}) for this \
                     model, got shape ({}, {columns})",
                    features.shape()[0]
                ),
            ));
        }
        let values = features.as_slice()?;
        detached(py, || choreographer.dance_to_features(values)).map(Motion::new)
    }

    fn __repr__(&self) -> String {
        let config = self.choreographer.config();
        let source = match &self.path {
            Some(path) => path.display().to_string(),
            None => "built-in".to_string(),
        };
        format!(
            "<choreo.Model {source}: {} features -> {} joints at {} fps>",
            config.model.input_dim, config.model.joints, config.fps
        )
    }
}
