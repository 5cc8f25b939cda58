//! `rhythm`: beats, tempo, metre and downbeats of a song file or a signal.

use std::path::PathBuf;

use choreo_model::audio_features::rhythm::{analyse_file, analyse_rhythm};
use choreo_model::audio_features::{DecodeOptions, check_sample_rate};
use pyo3::exceptions::{PyUserWarning, PyValueError};
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::arrays::{Axis, float32_array, new_array};
use crate::errors::{detached, detached_infallible, to_exception};

/// The rhythm of a song as a listener counts it: beats, tempo, metre and downbeats.
///
/// Works on any music (pop, EDM, rock, Latin, film, ballroom): several onset functions, the
/// beat level chosen among the tempogram's periodicities, the tempo followed when it drifts
/// or changes, the metre and the downbeats from the bars' repetition and accents.
///
/// Parameters
/// ----------
/// path_or_y : str, os.PathLike or np.ndarray [shape=(n,)]
///     A song file (WAV, MP3, FLAC or OGG/Vorbis; decoded and analysed as it streams), or a
///     mono signal.
/// sr : int
///     The signal's sample rate in Hz (default 22050; 4000 to 384000); ignored for a file.
///
/// Returns
/// -------
/// rhythm : dict
///     ``tempo_bpm`` (float, 0.0 without a beat), ``beats`` and ``downbeats`` (float64
///     seconds), ``beats_per_bar`` (2, 3 or 4), ``beat_division`` (2, or 3 in compound metre),
///     ``time_signature`` (``"4/4"``, ``"3/4"``, ``"2/4"`` or ``"6/8"``), ``metre_confidence``
///     (0 to 1) and ``warnings`` (what could not be told).
///
/// Raises
/// ------
/// ValueError
///     For an ``sr`` outside 4000 to 384000 Hz, a ``y`` that is not a 1-D real array, or a
///     ``y`` with a NaN or infinite sample (naming its index).
/// AudioFileNotFoundError, AudioError
///     For a file that is missing or cannot be decoded.
///
/// Warns
/// -----
/// UserWarning
///     For each of the analysis's warnings (no beat found, too few beats for a metre).
#[pyfunction]
#[pyo3(signature = (path_or_y, sr = 22_050))]
pub fn rhythm<'py>(
    py: Python<'py>,
    path_or_y: &Bound<'py, PyAny>,
    sr: u32,
) -> PyResult<Bound<'py, PyDict>> {
    let analysis = if let Ok(path) = path_or_y.extract::<PathBuf>() {
        detached(py, || analyse_file(&path, &DecodeOptions::default()))?.0
    } else {
        check_sample_rate("sr", sr).map_err(|error| to_exception(py, error))?;
        let samples = float32_array(path_or_y, "y", &[Axis::any("samples")])?;
        let samples = samples.as_slice()?;
        if let Some(index) = samples.iter().position(|s| !s.is_finite()) {
            return Err(PyValueError::new_err(format!(
                "y: sample {index} is {} (the signal must be finite)",
                samples[index]
            )));
        }
        detached_infallible(py, || analyse_rhythm(samples, sr))?
    };
    let rhythm = analysis.rhythm;
    for warning in &rhythm.warnings {
        PyErr::warn(
            py,
            &py.get_type::<PyUserWarning>(),
            &std::ffi::CString::new(warning.as_str()).unwrap_or_default(),
            1,
        )?;
    }
    let out = PyDict::new(py);
    out.set_item("tempo_bpm", rhythm.tempo_bpm)?;
    let beats = rhythm.beats.len();
    out.set_item("beats", new_array(py, rhythm.beats.clone(), &[beats])?)?;
    let downbeats = rhythm.downbeats.len();
    out.set_item(
        "downbeats",
        new_array(py, rhythm.downbeats.clone(), &[downbeats])?,
    )?;
    out.set_item("beats_per_bar", rhythm.beats_per_bar)?;
    out.set_item("beat_division", rhythm.division)?;
    out.set_item("time_signature", rhythm.time_signature())?;
    out.set_item("metre_confidence", rhythm.metre_confidence)?;
    out.set_item("warnings", rhythm.warnings)?;
    Ok(out)
}
