//! `choreo.dance`: a dance for a song with either generator, the default one (choreography)
//! unless asked otherwise.

use std::path::PathBuf;

use choreo_model::{DanceOptions, Generator, Method};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;

use crate::audio::as_path;
use crate::errors::detached;
use crate::motion::Motion;

/// A dance for the song at ``path``.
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
    let method: Method = method
        .parse()
        .map_err(|e: choreo_model::ModelError| PyValueError::new_err(e.to_string()))?;
    let Some(song) = as_path(path)? else {
        return Err(PyValueError::new_err(
            "path: expected a str or os.PathLike song file",
        ));
    };
    let options = DanceOptions {
        seed,
        ..DanceOptions::default()
    };
    detached(py, move || {
        let generator = match &model {
            Some(dir) => Generator::load(dir, Some(method))?,
            None => Generator::builtin(method)?,
        };
        generator.dance(&song, &options).map(|d| d.motion)
    })
    .map(Motion::new)
}
