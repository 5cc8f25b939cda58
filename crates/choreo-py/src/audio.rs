//! The audio functions: `load_audio`, `audio_features`, `time_stretch`, `beat_track`, named and
//! parameterised like their librosa counterparts.

use std::path::PathBuf;

use choreo_model::audio_features::{
    DecodeOptions, DecodeReport, FeatureConfig, check_signal, features_from_file, load_mono,
    sample_rate_argument, stft_features,
};
use pyo3::exceptions::{PyUserWarning, PyValueError};
use pyo3::prelude::*;

use crate::arrays::{Axis, float32_array, new_array};
use crate::errors::{detached, detached_infallible, to_exception};

const MONO: [Axis; 1] = [Axis::any("samples")];

/// Load an audio file as a mono floating-point time series.
///
/// Decodes WAV, MP3, FLAC or OGG/Vorbis, averages the channels and resamples to ``sr`` with a
/// band-limited resampler, like ``librosa.load(path, sr=sr)``.
///
/// Parameters
/// ----------
/// path : str or os.PathLike
///     The audio file.
/// sr : int or None
///     Target sample rate in Hz; ``None`` keeps the file's own rate.
///
/// Returns
/// -------
/// y : np.ndarray [shape=(n,), dtype=float32]
///     The mono signal, nominally in [-1, 1].
/// sr : int
///     Its sample rate in Hz.
///
/// Raises
/// ------
/// AudioFileNotFoundError
///     If ``path`` does not exist (a ``FileNotFoundError`` and an ``AudioError``).
/// AudioError
///     If the file cannot be decoded.
///
/// Warns
/// -----
/// UserWarning
///     For each corrupt packet that was skipped (the signal has a gap there).
#[pyfunction]
#[pyo3(signature = (path, sr = Some(16_000)), text_signature = "(path, sr=16000)")]
pub fn load_audio<'py>(
    py: Python<'py>,
    path: PathBuf,
    sr: Option<i64>,
) -> PyResult<(Bound<'py, PyAny>, u32)> {
    let sr = sr.map(|sr| sample_rate(py, sr)).transpose()?;
    let (audio, report) = detached(py, || load_mono(&path, sr, &DecodeOptions::default()))?;
    warn_skipped_packets(py, &report)?;
    let length = audio.samples.len();
    Ok((
        new_array(py, audio.samples, &[length])?.into_any(),
        audio.sample_rate,
    ))
}

/// Compute the thesis's ``stft755`` music features: one short STFT per motion frame.
///
/// Motion frame ``i`` takes the ``floor(sr / fps)`` samples starting at sample
/// ``floor(i * sr / fps)`` (zero-padded past the end); each slice gets a centred STFT
/// (periodic Hann window, ``n_fft // 2`` zeros at both ends) whose magnitudes are flattened
/// bin-major. Row ``i`` equals
/// ``np.abs(librosa.stft(slice_i, n_fft=n_fft, hop_length=hop_length)).reshape(-1)``.
///
/// Parameters
/// ----------
/// path_or_array : str, os.PathLike or np.ndarray [shape=(n,)]
///     An audio file (decoded, mixed to mono and resampled to ``sr``), or a mono signal
///     already sampled at ``sr`` (any real dtype; converted to float32).
/// sr : int
///     Sample rate in Hz of the analysed signal (default 16000).
/// fps : int
///     Motion frames per second (default 26).
/// n_fft : int
///     FFT size of each slice's STFT, in samples (default 300).
/// hop_length : int
///     Hop between STFT frames inside a slice, in samples (default 150).
///
/// Returns
/// -------
/// features : np.ndarray [shape=(frames, (n_fft // 2 + 1) * (1 + (sr // fps) // hop_length)), dtype=float32]
///     ``frames = ceil(n * fps / sr)``; 755 columns with the defaults (151 bins x 5 STFT
///     frames; bin ``k`` of STFT frame ``t`` at column ``k * 5 + t``).
///
/// Raises
/// ------
/// ValueError
///     For a parameter out of range, an array that is not 1-D or holds a NaN or an infinity,
///     or a dtype that is not real.
/// AudioFileNotFoundError, AudioError
///     For a missing or undecodable file.
///
/// Warns
/// -----
/// UserWarning
///     For each corrupt packet of the file that was skipped.
#[pyfunction]
#[pyo3(signature = (path_or_array, sr = 16_000, fps = 26, n_fft = 300, hop_length = 150))]
pub fn audio_features<'py>(
    py: Python<'py>,
    path_or_array: &Bound<'py, PyAny>,
    sr: i64,
    fps: u32,
    n_fft: usize,
    hop_length: usize,
) -> PyResult<Bound<'py, PyAny>> {
    let config = FeatureConfig {
        sample_rate: sample_rate(py, sr)?,
        fps,
        n_fft,
        hop_length,
    };
    let features = if let Some(path) = as_path(path_or_array)? {
        let (features, report) = detached(py, || {
            features_from_file(&path, &config, &DecodeOptions::default())
        })?;
        warn_skipped_packets(py, &report)?;
        features
    } else {
        let samples = float32_array(path_or_array, "path_or_array", &MONO)?;
        let samples = samples.as_slice()?;
        checked_signal(py, "path_or_array", samples)?;
        detached(py, || stft_features(samples, &config))?
    };
    let shape = [features.frames, features.dim];
    Ok(new_array(py, features.data, &shape)?.into_any())
}

/// Stretch a signal in time without changing its pitch (phase vocoder).
///
/// Same as ``librosa.effects.time_stretch(y, rate=rate)``: STFT with ``n_fft=2048``,
/// ``hop_length=512``, frames read at ``0, rate, 2 rate, ...`` with accumulated phase.
///
/// Parameters
/// ----------
/// y : np.ndarray [shape=(n,)]
///     Mono signal (any sample rate; any real dtype, converted to float32).
/// rate : float
///     Speed factor: ``rate > 1`` is faster (shorter), ``rate < 1`` slower.
///
/// Returns
/// -------
/// y_stretch : np.ndarray [shape=(round(n / rate),), dtype=float32]
///
/// Raises
/// ------
/// ValueError
///     If ``rate`` is not a finite number > 0, or ``y`` is not a 1-D real array of finite
///     numbers.
#[pyfunction]
#[pyo3(signature = (y, rate))]
pub fn time_stretch<'py>(
    py: Python<'py>,
    y: &Bound<'py, PyAny>,
    rate: f64,
) -> PyResult<Bound<'py, PyAny>> {
    let samples = float32_array(y, "y", &MONO)?;
    let samples = samples.as_slice()?;
    checked_signal(py, "y", samples)?;
    let stretched = detached(py, || {
        choreo_model::audio_features::time_stretch(samples, rate)
    })?;
    let length = stretched.len();
    Ok(new_array(py, stretched, &[length])?.into_any())
}

/// Estimate the tempo and the beat positions of a signal.
///
/// The beats of :func:`rhythm` (which also gives the metre and the downbeats), in the shape of
/// ``librosa.beat.beat_track(y=y, sr=sr)``'s answer. Unlike librosa's tracker (Ellis 2007),
/// it chooses among the tempogram's periodicities the level whose beats carry the music's
/// kicks and snares, follows a tempo that drifts or changes, and finds no beat in silence or
/// noise.
///
/// Parameters
/// ----------
/// y : np.ndarray [shape=(n,)]
///     Mono signal.
/// sr : int
///     Its sample rate in Hz (default 22050; 4000 to 384000).
/// units : {'frames', 'time'}
///     Beat positions as analysis frames (one per 512 samples at 22050 Hz, the hop scaled with
///     ``sr``) or in seconds.
///
/// Returns
/// -------
/// tempo : float
///     Global tempo in beats per minute (0.0 for a signal without a steady beat).
/// beats : np.ndarray [shape=(m,)]
///     Beat positions: int64 frame indices, or float64 seconds with ``units='time'`` (placed
///     between the frames, on the onsets: within half a frame of the frame index).
///
/// Raises
/// ------
/// ValueError
///     For an ``sr`` outside 4000 to 384000 Hz, an unknown ``units``, or a ``y`` that is not
///     a 1-D real array or holds a NaN or an infinity.
#[pyfunction]
#[pyo3(signature = (y, sr = 22_050, units = "frames"))]
pub fn beat_track<'py>(
    py: Python<'py>,
    y: &Bound<'py, PyAny>,
    sr: i64,
    units: &str,
) -> PyResult<(f64, Bound<'py, PyAny>)> {
    if units != "frames" && units != "time" {
        return Err(PyValueError::new_err(format!(
            "units: expected 'frames' or 'time', got {units:?}"
        )));
    }
    let sr = sample_rate(py, sr)?;
    let samples = float32_array(y, "y", &MONO)?;
    let samples = samples.as_slice()?;
    // A NaN would give `(0.0, [])`, as if the signal had no beat: refused, as
    // `audio_features` refuses it.
    checked_signal(py, "y", samples)?;
    let beats = detached_infallible(py, || choreo_model::audio_features::beat_track(samples, sr))?;
    let count = beats.frames.len();
    let positions = if units == "time" {
        new_array(py, beats.times, &[count])?.into_any()
    } else {
        let frames = beats.frames.iter().map(|&frame| frame as i64).collect();
        new_array(py, frames, &[count])?.into_any()
    };
    Ok((beats.tempo_bpm, positions))
}

/// The sample rate `sr=` as a `u32`, or a `ValueError` naming `sr` (a Python `int` can be
/// negative or huge: pyo3's own conversion would raise `OverflowError`).
fn sample_rate(py: Python<'_>, sr: i64) -> PyResult<u32> {
    sample_rate_argument("sr", sr).map_err(|error| to_exception(py, error))
}

/// The signal `samples` (the argument `name`) is finite, or a `ValueError` naming it.
fn checked_signal(py: Python<'_>, name: &'static str, samples: &[f32]) -> PyResult<()> {
    check_signal(name, samples).map_err(|error| to_exception(py, error))
}

/// A `UserWarning` for each corrupt packet that lenient decoding skipped: the signal has a gap
/// there, which the caller should hear about.
fn warn_skipped_packets(py: Python<'_>, report: &DecodeReport) -> PyResult<()> {
    for skipped in &report.warnings {
        let message = format!(
            "{}: skipped a corrupt packet at {:.3} s: {}",
            report.path.display(),
            skipped.seconds,
            skipped.message
        );
        let message = std::ffi::CString::new(message.replace('\0', " "))?;
        PyErr::warn(py, &py.get_type::<PyUserWarning>(), &message, 1)?;
    }
    Ok(())
}

/// `Some(path)` for a `str` or `os.PathLike`, `None` for anything else (an array-like).
pub(crate) fn as_path(value: &Bound<'_, PyAny>) -> PyResult<Option<PathBuf>> {
    let os = value.py().import("os")?;
    let path_like = os.getattr("PathLike")?;
    if value.is_instance_of::<pyo3::types::PyString>() || value.is_instance(&path_like)? {
        Ok(Some(value.extract()?))
    } else {
        Ok(None)
    }
}
