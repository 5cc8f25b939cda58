//! `choreo.live`: a dance made while the song plays, frame by frame, as a Python iterator
//! (the song fed block by block to the live dancer, `choreography::live::LiveSession`, as
//! `choreo live SONG --simulate` feeds it).

use std::collections::VecDeque;
use std::path::PathBuf;

use choreo_model::audio_features::rhythm::ANALYSIS_SAMPLE_RATE;
use choreo_model::audio_features::{DecodeOptions, load_mono};
use choreo_model::bvh::Bvh;
use choreo_model::choreography::live::LiveSession;
use choreo_model::{Method, ModelError};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;

use crate::arrays::new_array;
use crate::audio::as_path;
use crate::errors::{detached, model_input_error, to_exception};
use crate::model::Model;
use crate::motion::Motion;

/// Samples per block fed to the dancer: 23 ms at 22.05 kHz, as `choreo live` feeds them.
const BLOCK: usize = 512;

/// A dance made while a song plays: iterate over it for its frames, each made when the music
/// up to it has been heard. Made by :func:`choreo.live`.
#[pyclass(module = "choreo")]
pub struct LiveDance {
    session: LiveSession<'static>,
    skeleton: Bvh,
    /// The song, mono at the analysis rate, and how much of it was heard.
    samples: Vec<f32>,
    heard: usize,
    /// Frames made and not yet given out.
    made: VecDeque<Vec<f64>>,
}

#[pymethods]
impl LiveDance {
    fn __iter__(slf: PyRef<'_, Self>) -> PyRef<'_, Self> {
        slf
    }

    /// The next frame: a float64 array of shape ``(channels,)``, the BVH channel values in
    /// ``skeleton.channel_names`` order.
    fn __next__<'py>(&mut self, py: Python<'py>) -> PyResult<Option<Bound<'py, PyAny>>> {
        while self.made.is_empty() {
            if self.heard >= self.samples.len() {
                return Ok(None);
            }
            let end = (self.heard + BLOCK).min(self.samples.len());
            let frames = self
                .session
                .hear(&self.samples[self.heard..end])
                .map_err(|error| to_exception(py, ModelError::from(error)))?;
            self.heard = end;
            self.made.extend(frames);
        }
        let frame = self.made.pop_front().unwrap_or_default();
        let channels = frame.len();
        Ok(Some(new_array(py, frame, &[channels])?.into_any()))
    }

    /// The dance's skeleton as a :class:`Motion` without frames (its ``channel_names`` name
    /// each frame's values).
    #[getter]
    fn skeleton(&self) -> Motion {
        Motion::new(self.skeleton.clone())
    }

    /// Frames per second.
    #[getter]
    fn fps(&self) -> f64 {
        self.session.dance().fps()
    }

    /// Seconds of the song heard so far.
    #[getter]
    fn heard_s(&self) -> f64 {
        self.session.heard_s()
    }

    /// The tempo heard now, in beats per minute (0 before the beat tracker locks).
    #[getter]
    fn tempo_bpm(&self) -> f64 {
        self.session.tempo_bpm()
    }

    fn __repr__(&self) -> String {
        format!(
            "<choreo.LiveDance: {:.1} of {:.1} s heard, {} frames made>",
            self.session.heard_s(),
            self.samples.len() as f64 / f64::from(ANALYSIS_SAMPLE_RATE),
            self.session.dance().frame_count()
        )
    }
}

/// A dance made while the song at ``path`` plays, as :class:`LiveDance`: an iterator of its
/// frames, each made from the music heard up to it (the song is fed block by block of 512
/// samples, as ``choreo live SONG --simulate`` feeds it, as fast as the frames are taken).
///
/// Parameters
/// ----------
/// path : str or os.PathLike
///     A song (WAV, MP3, FLAC or OGG).
/// seed : int
///     The same seed and song give the same dance.
/// metre : int, optional
///     Beats a bar to dance in, 2 to 4; when ``None``, 4 until the live beat tracker hears
///     the music's metre clearly, then that (as ``choreo live`` without ``--metre``).
/// model : str or os.PathLike, optional
///     A model directory from ``choreo train`` with a choreography library; the built-in
///     model when ``None``.
///
/// Returns
/// -------
/// dance : LiveDance
///     Iterate for the frames: float64 arrays of shape ``(channels,)`` at 26 fps, the same
///     dance as ``choreo live SONG --simulate -o OUT.bvh`` writes.
///
/// Raises
/// ------
/// ValueError
///     For a metre outside 2 to 4.
/// AudioFileNotFoundError, AudioError
///     For a missing or undecodable song.
/// ModelFileNotFoundError, ModelError
///     If ``model`` holds no choreography library.
#[pyfunction]
#[pyo3(signature = (path, seed = 0, metre = None, model = None))]
pub fn live(
    py: Python<'_>,
    path: &Bound<'_, PyAny>,
    seed: u64,
    metre: Option<usize>,
    model: Option<PathBuf>,
) -> PyResult<LiveDance> {
    let Some(song) = as_path(path)? else {
        return Err(PyValueError::new_err(
            "path: expected a str or os.PathLike song file",
        ));
    };
    if let Some(metre) = metre.filter(|m| !(2..=4).contains(m)) {
        return Err(model_input_error(
            py,
            format!("metre = {metre}: beats a bar must be 2, 3 or 4"),
        ));
    }
    let model = match model {
        Some(dir) => Model::from_dir(py, dir, Some(Method::Choreography))?,
        None => Model::builtin(py, Method::Choreography)?,
    };
    let (audio, _) = detached(py, || {
        load_mono(&song, Some(ANALYSIS_SAMPLE_RATE), &DecodeOptions::default())
    })?;
    let dance = model
        .into_generator()
        .into_live(metre.unwrap_or(4), seed)
        .map_err(|error| to_exception(py, error))?;
    let skeleton = dance
        .skeleton()
        .map_err(|error| to_exception(py, ModelError::from(error)))?;
    Ok(LiveDance {
        session: match metre {
            Some(_) => LiveSession::new(dance, ANALYSIS_SAMPLE_RATE),
            None => LiveSession::following_the_metre(dance, ANALYSIS_SAMPLE_RATE),
        },
        skeleton,
        samples: audio.samples,
        heard: 0,
        made: VecDeque::new(),
    })
}
