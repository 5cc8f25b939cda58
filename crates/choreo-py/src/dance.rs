//! `choreo.dance`: a dance for a song with either generator, the default one (choreography)
//! unless asked otherwise.

use std::path::PathBuf;

use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;

use crate::audio::as_path;
use crate::model::{Model, dance_to_song, parse_method};
use crate::motion::Motion;

/// A dance for the song at ``path``: ``Model.default(method)`` (or ``Model.load(model,
/// method)``) and its ``generate(path, seed=seed)`` in one call.
///
/// Parameters
/// ----------
/// path : str or os.PathLike
///     A song (WAV, MP3, FLAC or OGG).
/// method : str
///     ``"choreography"`` (the default: real motion re-composed on the song's beats, the
///     dancer travels and turns) or ``"thesis"`` (the thesis's LSTM network).
/// seed : int
///     The same seed and song give the same dance.
/// model : str or os.PathLike, optional
///     A model directory from ``choreo train``; the built-in model when ``None``.
///
/// Returns
/// -------
/// motion : Motion
///     At 26 fps; with root translation for ``"choreography"``.
///
/// Raises
/// ------
/// ValueError
///     For an unknown method.
/// AudioFileNotFoundError, AudioError
///     For a missing or undecodable song.
/// ModelFileNotFoundError
///     If ``model`` has no model of that method.
#[pyfunction]
#[pyo3(signature = (path, method = "choreography", seed = 0, model = None))]
pub fn dance(
    py: Python<'_>,
    path: &Bound<'_, PyAny>,
    method: &str,
    seed: u64,
    model: Option<PathBuf>,
) -> PyResult<Motion> {
    let method = parse_method(py, method)?;
    let Some(song) = as_path(path)? else {
        return Err(PyValueError::new_err(
            "path: expected a str or os.PathLike song file",
        ));
    };
    let model = match model {
        Some(dir) => Model::from_dir(py, dir, Some(method))?,
        None => Model::builtin(py, method)?,
    };
    dance_to_song(
        py,
        model.generator(),
        &song,
        seed,
        &choreo_model::Direction::default(),
    )
}
