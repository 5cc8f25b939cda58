//! `choreo.Model`: a model that dances, either generator: the default beat-synchronous
//! choreography (real motion re-composed on the song's beats) or the thesis network; the
//! built-in one or a model directory's.

use std::path::PathBuf;

use choreo_model::thesis::ThesisNetwork;
use choreo_model::{Choreographer, DanceOptions, Method};
use numpy::PyUntypedArrayMethods;
use pyo3::prelude::*;

use crate::arrays::{Axis, float32_array};
use crate::audio::as_path;
use crate::errors::{detached, model_input_error, to_exception};
use crate::motion::Motion;

/// A model that dances: the choreography generator or the thesis network, with its skeleton.
#[pyclass(module = "choreo", frozen)]
pub struct Model {
    generator: Choreographer,
    /// The model directory, `None` for the built-in model.
    path: Option<PathBuf>,
}

/// `name` as a generator method; an unknown name is a `ValueError`.
pub(crate) fn parse_method(py: Python<'_>, name: &str) -> PyResult<Method> {
    name.parse::<Method>()
        .map_err(|error| to_exception(py, error))
}

impl Model {
    /// The built-in model of `method`.
    pub(crate) fn builtin(py: Python<'_>, method: Method) -> PyResult<Model> {
        let generator = detached(py, || Choreographer::builtin(method))?;
        Ok(Model {
            generator,
            path: None,
        })
    }

    /// The model of `method` in the model directory `path`; with `None`, its choreography
    /// library if it has one, else its thesis network.
    pub(crate) fn from_dir(
        py: Python<'_>,
        path: PathBuf,
        method: Option<Method>,
    ) -> PyResult<Model> {
        let generator = detached(py, || Choreographer::load(&path, method))?;
        Ok(Model {
            generator,
            path: Some(path),
        })
    }

    /// The generator, taken out of the model.
    pub(crate) fn into_generator(self) -> Choreographer {
        self.generator
    }

    /// The generator.
    pub(crate) fn generator(&self) -> &Choreographer {
        &self.generator
    }

    /// The thesis network, `None` for the choreography generator.
    pub(crate) fn thesis(&self) -> Option<&ThesisNetwork> {
        match &self.generator {
            Choreographer::Thesis(choreographer) => Some(choreographer),
            Choreographer::Choreography(_) => None,
        }
    }
}

/// Dances to the song at `path` with `generator` and `seed`, without the GIL.
pub(crate) fn dance_to_song(
    py: Python<'_>,
    generator: &Choreographer,
    path: &std::path::Path,
    seed: u64,
    direction: &choreo_model::Direction,
) -> PyResult<Motion> {
    let options = DanceOptions {
        seed,
        ..DanceOptions::default()
    };
    detached(py, || {
        generator
            .dance_directed(path, &options, direction)
            .map(|dance| dance.motion)
    })
    .map(Motion::new)
}

#[pymethods]
impl Model {
    /// Load the model of a model directory (written by :func:`choreo.train` or
    /// ``choreo train``).
    ///
    /// A model directory may hold either generator or both: the choreography library (its
    /// ``choreography/`` folder, from ``choreo train``) and the thesis network (the snapshot
    /// its ``MODEL`` file names, the best so far).
    ///
    /// Parameters
    /// ----------
    /// path : str or os.PathLike
    ///     The model directory.
    /// method : {'choreography', 'thesis'} or None
    ///     Which generator to load; ``None``: the choreography library if the directory has
    ///     one, else its thesis network.
    ///
    /// Returns
    /// -------
    /// model : Model
    ///
    /// Raises
    /// ------
    /// ModelFileNotFoundError
    ///     If the directory, or a file of its snapshot, does not exist, or if
    ///     ``method='choreography'`` and it has no choreography library.
    /// ModelError
    ///     If its files are malformed or do not belong together.
    /// ValueError
    ///     For an unknown method.
    #[staticmethod]
    #[pyo3(signature = (path, method = None))]
    fn load(py: Python<'_>, path: PathBuf, method: Option<&str>) -> PyResult<Model> {
        let method = method.map(|name| parse_method(py, name)).transpose()?;
        Model::from_dir(py, path, method)
    }

    /// The built-in model. Needs no files.
    ///
    /// ``'choreography'`` (the default) re-composes real motion of the Dance-with-Melody
    /// training split on the song's beats: the dancer travels and turns. ``'thesis'`` is the
    /// thesis's LSTM network trained on the same split, 17 joints, 26 fps, ``stft755``
    /// features (see ``models/builtin/TRAINING.md``).
    ///
    /// Parameters
    /// ----------
    /// method : {'choreography', 'thesis'}
    ///     Which generator.
    ///
    /// Returns
    /// -------
    /// model : Model
    ///
    /// Raises
    /// ------
    /// ValueError
    ///     For an unknown method.
    #[staticmethod]
    #[pyo3(signature = (method = "choreography"))]
    fn default(py: Python<'_>, method: &str) -> PyResult<Model> {
        let method = parse_method(py, method)?;
        Model::builtin(py, method)
    }

    /// Which generator dances: ``'choreography'`` or ``'thesis'``.
    #[getter]
    fn method(&self) -> &'static str {
        self.generator.method().name()
    }

    /// Frames per second of the motion the model generates (and, for the thesis network, of
    /// the features it reads).
    #[getter]
    fn fps(&self) -> f64 {
        self.generator.fps(&DanceOptions::default())
    }

    /// Columns of the audio features the thesis network reads (755 for ``stft755``);
    /// ``None`` for the choreography generator, which reads no features.
    #[getter]
    fn feature_dim(&self) -> Option<usize> {
        self.thesis()
            .map(|choreographer| choreographer.config().model.input_dim)
    }

    /// Names of the joints of the model's skeleton, in file order; one quaternion each.
    #[getter]
    fn joint_names(&self) -> Vec<String> {
        match &self.generator {
            Choreographer::Thesis(choreographer) => choreographer
                .skeleton()
                .joint_names()
                .into_iter()
                .map(String::from)
                .collect(),
            Choreographer::Choreography(library) => {
                let skeleton = &library.skeleton.skeleton;
                skeleton
                    .rotating_joints()
                    .into_iter()
                    .map(|joint| skeleton.joints[joint].name.clone())
                    .collect()
            }
        }
    }

    /// The configuration the thesis network was trained with, as ``choreo.train`` takes it:
    /// keys ``fps``, ``model`` (sizes) and ``training`` (optimiser, epochs, windows);
    /// ``None`` for the choreography generator.
    #[getter]
    fn config<'py>(&self, py: Python<'py>) -> PyResult<Option<Bound<'py, PyAny>>> {
        self.thesis()
            .map(|choreographer| crate::json::to_python(py, choreographer.config()))
            .transpose()
    }

    /// The model directory, or ``None`` for the built-in model.
    #[getter]
    fn path(&self) -> Option<PathBuf> {
        self.path.clone()
    }

    /// Generate a dance for a song, or (thesis network only) for its audio features.
    ///
    /// The choreography generator finds the song's beats and bars, chooses a path of real
    /// motion units through its transition graph that matches the music, time-warps every
    /// unit onto the song's beat intervals and integrates the root's trajectory: the motion
    /// has root translation, and the ``seed`` picks among equally good dances.
    ///
    /// The thesis network runs its LSTM over the whole song (in chunks that carry its state,
    /// so memory stays bounded); each joint's output is normalised to a unit quaternion and
    /// made sign-continuous over time, and the motion gets the model's skeleton, Euler order
    /// ZXY, no root translation. It ignores ``seed``.
    ///
    /// Parameters
    /// ----------
    /// path_or_features : str, os.PathLike or np.ndarray [shape=(frames, feature_dim)]
    ///     A song (WAV, MP3, FLAC or OGG), or, for the thesis network, its features as
    ///     ``audio_features(path, fps=model.fps)`` computes them (any real dtype, converted
    ///     to float32).
    /// seed : int
    ///     The same seed and song give the same dance (choreography generator).
    /// style : str or None
    ///     The style to dance (choreography generator): one of the model's (the built-in
    ///     model's are ``'cha-cha'``, ``'rumba'``, ``'tango'``, ``'waltz'``); ``None`` or
    ///     ``'auto'``: the one the song's metre and tempo choose. A style whose metre does not
    ///     fit the song's (a waltz on a song in four) raises ``ValueError`` unless ``force``.
    /// energy : float, {'low', 'normal', 'high'} or None
    ///     How lively, 0 (calm) to 1 (lively); the names are 0.2, 0.5, 0.8; ``None``: the
    ///     default dance (0.5 dances the same).
    /// force : bool
    ///     With ``style``: dance it even where its metre does not fit the song's, on bars of
    ///     the style's own metre.
    /// area : (float, float) or None
    ///     A floor rectangle (width along x, depth along z, metres) the dancer's root stays
    ///     inside in every frame, centred where the dance starts; each side at least one step
    ///     (choreography generator).
    /// keys : list of tuple or dict, or None
    ///     Key poses ``(seconds, pose, frame)``: at that time the dance passes through frame
    ///     ``frame`` (0 if left out) of the pose, a motion of the model's skeleton or a BVH
    ///     file; at least a beat apart, within the song (choreography generator).
    ///     ``(seconds, pose, frame, position, heading)`` also puts the root at ``position``
    ///     (``(x, z)`` metres from where the dance starts) and turns the dancer to face
    ///     ``heading`` (degrees about the up axis, 0 facing +z) there; either may be ``None``.
    ///     A dict ``{"time", "pose", "frame", "position", "heading"}`` (``frame``,
    ///     ``position`` and ``heading`` optional) is the same key, as a ``[[key]]`` of a
    ///     ``choreo dance --keys`` TOML file writes it.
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
    ///     If the features have another dimension than ``model.feature_dim``, or if features
    ///     are given to the choreography generator (it dances to a song file); an area smaller
    ///     than a step, a key pose of another skeleton or a frame past its end, a key's position
    ///     or heading that is not finite numbers, a key dict without a time or pose or with
    ///     an unknown field.
    /// ValueError
    ///     If the features are not a 2-D real array; for an unknown style (the message lists
    ///     the model's), a style of another metre without ``force``, an energy outside 0 to 1,
    ///     or any of them given to the thesis network; a key past the song's end, or keys
    ///     closer than a beat.
    /// AudioFileNotFoundError, AudioError
    ///     For a missing or undecodable song.
    #[pyo3(signature = (
        path_or_features, seed = 0, style = None, energy = None, force = false, area = None,
        keys = None
    ))]
    // Python's keyword arguments, one per direction of the dance: no struct to gather them in.
    #[allow(clippy::too_many_arguments)]
    fn generate(
        &self,
        py: Python<'_>,
        path_or_features: &Bound<'_, PyAny>,
        seed: u64,
        style: Option<String>,
        energy: Option<&Bound<'_, PyAny>>,
        force: bool,
        area: Option<(f64, f64)>,
        keys: Option<Vec<crate::staging::KeyArg<'_>>>,
    ) -> PyResult<Motion> {
        let (area, keys) = {
            let staged = crate::staging::direction(py, &self.generator, area, keys)?;
            (staged.area, staged.keys)
        };
        let direction = choreo_model::Direction {
            area,
            keys,
            ..crate::direction::direction(style, energy, force)?
        };
        if let Some(path) = as_path(path_or_features)? {
            return dance_to_song(py, &self.generator, &path, seed, &direction);
        }
        if !direction.is_default() {
            return Err(pyo3::exceptions::PyValueError::new_err(
                "style, energy, force, area and keys direct the choreography generator, which \
                 dances to a song file; features take none",
            ));
        }
        let Some(choreographer) = self.thesis() else {
            return Err(model_input_error(
                py,
                format!(
                    "path_or_features: the choreography generator dances to a song, not to \
                     audio features: pass the path of a song file (WAV, MP3, FLAC or OGG), or \
                     use choreo.Model.default(method=\"thesis\") for features (got {})",
                    path_or_features.get_type().name()?
                ),
            ));
        };
        let shape = [Axis::any("frames"), Axis::any("feature_dim")];
        let features = float32_array(path_or_features, "features", &shape)?;
        let columns = features.shape()[1];
        let dim = choreographer.config().model.input_dim;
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
        let source = match &self.path {
            Some(path) => path.display().to_string(),
            None => "built-in".to_string(),
        };
        match &self.generator {
            Choreographer::Thesis(choreographer) => {
                let config = choreographer.config();
                format!(
                    "<choreo.Model {source} thesis: {} features -> {} joints at {} fps>",
                    config.model.input_dim, config.model.joints, config.fps
                )
            }
            Choreographer::Choreography(library) => format!(
                "<choreo.Model {source} choreography: {} motion units -> {} joints at {} fps>",
                library.units.len(),
                self.joint_names().len(),
                self.fps()
            ),
        }
    }
}
