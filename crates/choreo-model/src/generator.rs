//! The generator choice: the default beat-synchronous choreography (crate `choreography`) or
//! the thesis network ([`ThesisNetwork`]), behind one type that dances to a song.

use std::ops::ControlFlow;
use std::path::Path;

use audio_features::{DecodeOptions, resample, stft_features};
use bvh::Bvh;
use choreography::live::LiveDance;
use choreography::{
    DanceOptions, Direction, GraphOptions, GraphStats, Library, Step, TrainingPair,
};
use dataset::Split;

use crate::error::{ModelError, Result};
use thesis_lstm::ThesisNetwork;

/// Sample rate the choreography generator analyses songs at.
pub const ANALYSIS_SAMPLE_RATE: u32 = audio_features::rhythm::ANALYSIS_SAMPLE_RATE;

/// Which generator dances.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub enum Method {
    /// Real motion re-composed on the song's beats (the default).
    #[default]
    Choreography,
    /// The thesis's LSTM network.
    Thesis,
}

impl Method {
    /// The generator a training makes: `asked`, or when none is asked the thesis network if
    /// any option of its own is given (`thesis_options`: their names as the caller spells
    /// them, e.g. `--epochs` or `max_steps`), else the choreography library. The choreography
    /// library asked for with thesis options is refused, naming them and `how_to_ask` (how the
    /// caller asks for the thesis network instead). The CLI's `train` and Python's `train`
    /// both decide here.
    pub fn to_train(
        asked: Option<Method>,
        thesis_options: &[&str],
        how_to_ask: &str,
    ) -> Result<Method> {
        match asked {
            None if thesis_options.is_empty() => Ok(Method::Choreography),
            None => Ok(Method::Thesis),
            Some(Method::Choreography) if !thesis_options.is_empty() => {
                Err(ModelError::InvalidConfig(format!(
                    "{} train the thesis network: {how_to_ask}, or leave them out",
                    thesis_options.join(", ")
                )))
            }
            Some(method) => Ok(method),
        }
    }

    /// Its name on the command line and in Python.
    pub fn name(self) -> &'static str {
        match self {
            Method::Choreography => "choreography",
            Method::Thesis => "thesis",
        }
    }
}

impl std::str::FromStr for Method {
    type Err = ModelError;
    fn from_str(name: &str) -> Result<Method> {
        match name {
            "choreography" => Ok(Method::Choreography),
            "thesis" => Ok(Method::Thesis),
            other => Err(ModelError::InvalidConfig(format!(
                "unknown method {other:?}: expected \"choreography\" or \"thesis\""
            ))),
        }
    }
}

impl std::fmt::Display for Method {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// A dance and, for the choreography generator, the training units it was made of.
#[derive(Debug, Clone)]
pub struct GeneratedDance {
    /// The motion.
    pub motion: Bvh,
    /// One step per beat (empty for the thesis network).
    pub steps: Vec<Step>,
    /// Beats per bar the steps were danced in (0 for the thesis network).
    pub beats_per_bar: usize,
    /// How the song was heard and what was chosen where it was unclear (`choreo dance
    /// --verbose`; empty for the thesis network).
    pub notes: Vec<String>,
    /// For a dance put on a character ([`Choreographer::dance_as`]): which of its joints
    /// follow which of the dance's.
    pub retargeted: Option<retarget::Report>,
}

/// A model that dances: the choreography library or the thesis network.
#[derive(Debug)]
pub enum Choreographer {
    /// The default generator.
    Choreography(Box<Library>),
    /// The thesis network.
    Thesis(Box<ThesisNetwork>),
}

impl Choreographer {
    /// The built-in model of `method`.
    pub fn builtin(method: Method) -> Result<Choreographer> {
        Ok(match method {
            Method::Choreography => {
                Choreographer::Choreography(Box::new(crate::builtin::library()?))
            }
            Method::Thesis => Choreographer::Thesis(Box::new(crate::builtin::thesis_network()?)),
        })
    }

    /// The model of `method` in the model directory `dir`; with `None`, the choreography
    /// library if the directory has one, else the thesis network ([`ModelDir::open`]: an
    /// error naming both when it has neither).
    ///
    /// [`ModelDir::open`]: crate::ModelDir::open
    pub fn load(dir: impl AsRef<Path>, method: Option<Method>) -> Result<Choreographer> {
        let dir = dir.as_ref();
        let library_dir = choreography::library_dir(dir);
        let method = match method {
            Some(method) => method,
            None => crate::ModelDir::open(dir)?.methods()[0],
        };
        Ok(match method {
            Method::Choreography => {
                if !Library::exists_in(&library_dir) {
                    return Err(ModelError::NoModel {
                        path: dir.to_path_buf(),
                        reason: "no choreography library (choreography/library.json); \
                                 train one with `choreo train DATA -o DIR`, or use --method thesis"
                            .into(),
                    });
                }
                Choreographer::Choreography(Box::new(Library::load(&library_dir)?))
            }
            Method::Thesis => Choreographer::Thesis(Box::new(ThesisNetwork::load(
                dir,
                &thesis_lstm::default_device(),
            )?)),
        })
    }

    /// The thesis network, when this is one (for its own scores: MSE, joint-angle error).
    pub fn thesis(&self) -> Option<&ThesisNetwork> {
        match self {
            Choreographer::Thesis(network) => Some(network),
            Choreographer::Choreography(_) => None,
        }
    }

    /// The choreography library, when this is the default generator.
    pub fn library(&self) -> Option<&Library> {
        match self {
            Choreographer::Choreography(library) => Some(library),
            Choreographer::Thesis(_) => None,
        }
    }

    /// A dancer that dances while the music plays ([`choreography::live`]; feed it through a
    /// [`LiveSession`](choreography::live::LiveSession)), in `metre` beats a bar, at the frame
    /// rate of [`DanceOptions::default`].
    ///
    /// # Errors
    /// [`ModelError::InvalidConfig`] for the thesis network, which dances whole songs; the
    /// choreography crate's error for a library without units in `metre`.
    pub fn live(&self, metre: usize, seed: u64) -> Result<LiveDance<'_>> {
        let library = self.library().ok_or_else(not_live)?;
        Ok(LiveDance::new(
            library,
            metre,
            seed,
            DanceOptions::default().fps,
        )?)
    }

    /// [`Choreographer::live`] on a dancer that keeps the library, so that it can outlive this
    /// value's owner (a Python iterator).
    ///
    /// # Errors
    /// As [`Choreographer::live`].
    pub fn into_live(self, metre: usize, seed: u64) -> Result<LiveDance<'static>> {
        let Choreographer::Choreography(library) = self else {
            return Err(not_live());
        };
        Ok(LiveDance::owning(
            *library,
            metre,
            seed,
            DanceOptions::default().fps,
        )?)
    }

    /// Which generator this is.
    pub fn method(&self) -> Method {
        match self {
            Choreographer::Choreography(_) => Method::Choreography,
            Choreographer::Thesis(_) => Method::Thesis,
        }
    }

    /// Frames per second of its dances.
    pub fn fps(&self, options: &DanceOptions) -> f64 {
        match self {
            Choreographer::Choreography(_) => options.fps,
            Choreographer::Thesis(model) => model.config().fps,
        }
    }

    /// The thesis network dances the song alone: a style, energy, area or key pose asked of
    /// it is an error, never silently ignored.
    fn refuse_direction_for_thesis(&self, direction: &Direction) -> Result<()> {
        match self {
            Choreographer::Thesis(_) if !direction.is_default() => Err(ModelError::InvalidConfig(
                "the thesis network takes no direction (style, energy, area or key poses): \
                 use the choreography generator"
                    .into(),
            )),
            _ => Ok(()),
        }
    }

    /// Dances to the song file `audio` (WAV, MP3, FLAC or OGG).
    pub fn dance(&self, audio: impl AsRef<Path>, options: &DanceOptions) -> Result<GeneratedDance> {
        self.dance_directed(audio, options, &Direction::default())
    }

    /// Dances to the song file `audio` as `direction` asks (style, energy, floor area, key
    /// poses: the choreography generator only; the thesis network refuses any direction).
    pub fn dance_directed(
        &self,
        audio: impl AsRef<Path>,
        options: &DanceOptions,
        direction: &Direction,
    ) -> Result<GeneratedDance> {
        let audio = audio.as_ref();
        self.refuse_direction_for_thesis(direction)?;
        match self {
            Choreographer::Choreography(library) => {
                // The song is analysed as it is decoded: memory holds its frame features, not
                // its samples, so a two-hour mix dances in bounded memory.
                let (rhythm, _) =
                    audio_features::rhythm::analyse_file(audio, &DecodeOptions::default())?;
                if rhythm.rhythm.duration_s <= 0.0 {
                    return Err(ModelError::NoData(format!(
                        "{}: the song has no samples",
                        audio.display()
                    )));
                }
                let song = choreography::song_from_rhythm(&rhythm, true);
                drop(rhythm);
                let dance = choreography::dance_directed(library, &song, options, direction)
                    .map_err(|e| name_song(e.into(), audio))?;
                Ok(GeneratedDance {
                    motion: dance.motion,
                    steps: dance.steps,
                    beats_per_bar: dance.beats_per_bar,
                    notes: dance.notes,
                    retargeted: None,
                })
            }
            Choreographer::Thesis(model) => Ok(GeneratedDance {
                motion: model.dance(audio)?,
                steps: Vec::new(),
                beats_per_bar: 0,
                notes: Vec::new(),
                retargeted: None,
            }),
        }
    }

    /// Dances to a mono signal.
    pub fn dance_to_samples(
        &self,
        samples: &[f32],
        sample_rate: u32,
        options: &DanceOptions,
    ) -> Result<GeneratedDance> {
        self.dance_to_samples_directed(samples, sample_rate, options, &Direction::default())
    }

    /// Dances to a mono signal as `direction` asks ([`Choreographer::dance_directed`]).
    pub fn dance_to_samples_directed(
        &self,
        samples: &[f32],
        sample_rate: u32,
        options: &DanceOptions,
        direction: &Direction,
    ) -> Result<GeneratedDance> {
        self.refuse_direction_for_thesis(direction)?;
        if samples.is_empty() {
            return Err(ModelError::NoData("the song has no samples".into()));
        }
        match self {
            Choreographer::Choreography(library) => {
                let song = choreography::analyse_song(samples, sample_rate, true)?;
                let dance = choreography::dance_directed(library, &song, options, direction)?;
                Ok(GeneratedDance {
                    motion: dance.motion,
                    steps: dance.steps,
                    beats_per_bar: dance.beats_per_bar,
                    notes: dance.notes,
                    retargeted: None,
                })
            }
            Choreographer::Thesis(model) => {
                let config = thesis_lstm::pipeline::feature_config(model.config().fps);
                let signal = resample(samples, sample_rate, config.sample_rate)?;
                let features = stft_features(&signal, &config)?;
                Ok(GeneratedDance {
                    motion: model.dance_to_features(&features.data)?,
                    steps: Vec::new(),
                    beats_per_bar: 0,
                    notes: Vec::new(),
                    retargeted: None,
                })
            }
        }
    }
}

fn not_live() -> ModelError {
    ModelError::InvalidConfig(
        "live dancing needs a choreography library (the thesis network dances whole songs)".into(),
    )
}

fn name_song(error: ModelError, audio: &Path) -> ModelError {
    match error {
        ModelError::Choreography(source) => ModelError::Song {
            path: audio.to_path_buf(),
            source,
        },
        other => other,
    }
}

/// The pairs of a data set as the choreography generator learns from them
/// ([`choreography::load_pairs`]): each motion with its root translation, the song from the
/// moment of motion frame 0, mono at [`ANALYSIS_SAMPLE_RATE`]. Pairs of `split` only (pairs
/// without a split count as training).
pub fn load_choreography_pairs(
    data_dir: impl AsRef<Path>,
    split: Split,
) -> Result<Vec<TrainingPair>> {
    Ok(choreography::load_pairs(data_dir.as_ref(), split)?)
}

/// Trains the choreography generator on the training split of the data set in `data_dir`
/// and saves its library into `model_dir/choreography` (replacing it whole, atomically), and
/// beside it the style classifier of the training split's dances
/// ([`crate::style::STYLE_CLASSIFIER_FILE`]; removed when they have fewer than two styles).
/// `on_progress(done, total)` is called after each analysed pair; once it returns
/// [`ControlFlow::Break`] it is not called again, and nothing is written when the analysis
/// ends (it cannot stop midway): `Ok(None)`.
pub fn train_choreography(
    data_dir: impl AsRef<Path>,
    model_dir: impl AsRef<Path>,
    mut on_progress: impl FnMut(usize, usize) -> ControlFlow<()>,
) -> Result<Option<GraphStats>> {
    let mut go_on = true;
    let pairs =
        choreography::load_analysed_pairs(data_dir.as_ref(), Split::Train, |done, total| {
            go_on = go_on && on_progress(done, total).is_continue();
        })?;
    if pairs.is_empty() {
        return Err(ModelError::NoData(format!(
            "{}: no pair in the training split",
            data_dir.as_ref().display()
        )));
    }
    // Before anything is written, so that a data set it cannot read leaves the model
    // directory alone.
    let style_classifier = crate::style::train_style_classifier_if_styled(data_dir.as_ref())?;
    if !go_on {
        return Ok(None);
    }
    let library = Library::learn(&pairs, &GraphOptions::default())?;
    library.save(choreography::library_dir(model_dir.as_ref()))?;
    crate::style::write_style_classifier(model_dir.as_ref(), style_classifier.as_ref())?;
    Ok(Some(library.stats()))
}
