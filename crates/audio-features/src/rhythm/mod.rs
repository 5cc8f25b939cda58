//! The rhythm of a song as a listener counts it: beats, tempo, metre and downbeats, on any
//! music (pop, EDM, rock, Latin, film, ballroom), in one spectral pass that can run while the
//! song is decoded.
//!
//! 1. [`frames`]: per STFT frame, the spectral flux in three registers, chroma and band powers;
//! 2. [`beats`]: the beat level chosen among the tempogram's periodicities, the local tempo
//!    followed over time, beats placed by dynamic programming;
//! 3. [`bars`]: metre (2, 3 or 4 beats a bar, simple or compound) and downbeats from the
//!    beat-synchronous features.
//!
//! [`online`] runs the same parts on a sliding window, for live input: beats as they are
//! decided, the tempo, and the next beat predicted.
//!
//! ```
//! use audio_features::rhythm::analyse_rhythm;
//! use audio_features::synthetic::{Groove, SongSpec, synthesize};
//! let song = synthesize(&SongSpec::steady(Groove::Backbeat, 100.0, 30.0), 22_050);
//! let rhythm = analyse_rhythm(&song.samples, song.sample_rate).rhythm;
//! assert!((rhythm.tempo_bpm - 100.0).abs() < 4.0);
//! assert_eq!(rhythm.beats_per_bar, 4);
//! ```

pub mod bars;
pub mod beats;
pub mod frames;
pub mod online;

pub use bars::Bars;
pub use beats::BeatTrack;
pub use frames::{FrameAnalyser, FrameFeatures};
pub use online::OnlineBeatTracker;

/// Octave-related beat levels that score within this of the best one are tried with their
/// bars (see [`analyse_frames`]).
const OCTAVE_MARGIN: f64 = 0.5;
/// Weight of the metre's confidence against the beat level's score.
const METRE_WEIGHT: f64 = 1.0;

/// Fewer beats than this are no beat: a click or two, a fragment (three beats, two equal
/// intervals, are a pulse).
pub const MIN_BEATS: usize = 3;
/// Onsets that repeat at the beat less clearly than this (the song's mean tempogram at the
/// beat period) are no beat: noise, or sound without a pulse.
pub const MIN_PULSE_CLARITY: f64 = 0.1;

/// Beats, tempo, metre and downbeats.
#[derive(Debug, Clone, PartialEq)]
pub struct Rhythm {
    /// Length of the song, seconds.
    pub duration_s: f64,
    /// 60 over the median beat interval, bpm; 0 without beats.
    pub tempo_bpm: f64,
    /// Beat times, seconds, increasing.
    pub beats: Vec<f64>,
    /// Beats per bar: 2, 3 or 4.
    pub beats_per_bar: usize,
    /// Parts of a beat: 2, or 3 in compound metre (6/8) and shuffles.
    pub division: usize,
    /// Indices of the downbeats in `beats`.
    pub downbeat_indices: Vec<usize>,
    /// Downbeat times, seconds.
    pub downbeats: Vec<f64>,
    /// How clearly the metre won, in `[0, 1)`; 0 when undetermined.
    pub metre_confidence: f64,
    /// What could not be told, in words (no beat found, a metre left undetermined).
    pub warnings: Vec<String>,
}

impl Rhythm {
    /// The index in `beats` of the first downbeat (`< beats_per_bar`; 0 without beats).
    pub fn downbeat_phase(&self) -> usize {
        self.downbeat_indices.first().copied().unwrap_or(0) % self.beats_per_bar.max(1)
    }

    /// The metre as a time signature: `"4/4"`, `"3/4"`, `"2/4"`, or `"6/8"` for two beats
    /// divided in three.
    pub fn time_signature(&self) -> &'static str {
        match (self.beats_per_bar, self.division) {
            (2, 3) => "6/8",
            (2, _) => "2/4",
            (3, _) => "3/4",
            _ => "4/4",
        }
    }
}

/// The tempo and beats of mono `samples` at `sample_rate` Hz ([`analyse_rhythm`] without the
/// bars), in the [`crate::Beats`] form of the librosa baseline ([`crate::beat_track_librosa`]):
/// `frames` are frame indices at [`frames::hop_for`]`(sample_rate)` samples a frame.
///
/// ```
/// // A click every 0.5 s is 120 BPM.
/// let sr = 22_050;
/// let mut signal = vec![0.0f32; sr as usize * 20];
/// for click in (0..signal.len()).step_by(sr as usize / 2) { signal[click] = 1.0; }
/// let beats = audio_features::beat_track(&signal, sr);
/// assert!((beats.tempo_bpm - 120.0).abs() < 1.0);
/// assert!(beats.times.windows(2).all(|w| (w[1] - w[0] - 0.5).abs() < 0.03));
/// ```
pub fn beat_track(samples: &[f32], sample_rate: u32) -> crate::Beats {
    let analysis = analyse_rhythm(samples, sample_rate);
    let rate = analysis.frames.frame_rate;
    crate::Beats {
        tempo_bpm: analysis.rhythm.tempo_bpm,
        frames: analysis
            .rhythm
            .beats
            .iter()
            .map(|t| (t * rate).round() as usize)
            .collect(),
        times: analysis.rhythm.beats,
    }
}

/// A [`Rhythm`] and what it was read from, for plots and for the music descriptors of the
/// choreography generator.
#[derive(Debug, Clone)]
pub struct RhythmAnalysis {
    /// The answer.
    pub rhythm: Rhythm,
    /// The frame features.
    pub frames: FrameFeatures,
    /// The onset function the beats were tracked on (one value per frame).
    pub onset: Vec<f32>,
    /// The beat tracker's local periods and candidate levels.
    pub track: BeatTrack,
    /// The bar analysis.
    pub bars: Bars,
}

/// Analyses mono `samples` at `sample_rate` Hz. Silence, noise without a pulse or a song
/// too short for a few beats give no beats and a warning; never an error.
pub fn analyse_rhythm(samples: &[f32], sample_rate: u32) -> RhythmAnalysis {
    let mut analyser = FrameAnalyser::new(sample_rate);
    // Non-finite samples would poison every frame after them: they count as silence here
    // (the decoders refuse them before this point).
    if samples.iter().all(|s| s.is_finite()) {
        analyser.push(samples);
    } else {
        let cleaned: Vec<f32> = samples
            .iter()
            .map(|&s| if s.is_finite() { s } else { 0.0 })
            .collect();
        analyser.push(&cleaned);
    }
    analyse_frames(
        analyser.finish(),
        samples.len() as f64 / f64::from(sample_rate.max(1)),
    )
}

/// The rhythm of a song from its frame features (e.g. from a [`FrameAnalyser`] fed while the
/// song was decoded), `duration_s` long.
pub fn analyse_frames(frames: FrameFeatures, duration_s: f64) -> RhythmAnalysis {
    let mut warnings = Vec::new();
    // The beat level and the metre are chosen together: a slow waltz whose accompaniment runs
    // in eighth notes can score as well at twice its tempo, where its bars no longer fit; the
    // reading whose bars the music shows more clearly wins.
    let levels = beats::Levels::new(&frames);
    let mut best: Option<(f64, BeatTrack, Bars)> = None;
    for (level, score) in levels.best_and_octaves(OCTAVE_MARGIN) {
        let track = levels.track(level);
        let bars = bars::bars(&frames, &track.times, &track.autocorrelation);
        let total = score + METRE_WEIGHT * bars.confidence;
        if best.as_ref().is_none_or(|b| total > b.0) {
            best = Some((total, track, bars));
        }
    }
    let onset = levels.onset.clone();
    let (mut track, mut bars) = match best {
        Some((_, track, bars)) => (track, bars),
        None => (beats::track(&frames), Bars::undetermined(0)),
    };
    if track.times.len() < MIN_BEATS || track.pulse_clarity < MIN_PULSE_CLARITY {
        warnings.push(format!(
            "no steady beat found in {duration_s:.1} s of audio (silence, noise or too short)"
        ));
        track.times.clear();
        track.tempo_bpm = 0.0;
        bars = Bars::undetermined(0);
    }
    if !track.times.is_empty() && track.times.len() < bars::MIN_BEATS {
        warnings.push(format!(
            "only {} beats: too few to tell the metre (4/4 assumed)",
            track.times.len()
        ));
    }
    let downbeats = bars.downbeats.iter().map(|&i| track.times[i]).collect();
    let rhythm = Rhythm {
        duration_s,
        tempo_bpm: track.tempo_bpm,
        beats: track.times.clone(),
        beats_per_bar: bars.beats_per_bar,
        division: bars.division,
        downbeat_indices: bars.downbeats.clone(),
        downbeats,
        metre_confidence: bars.confidence,
        warnings,
    };
    RhythmAnalysis {
        rhythm,
        frames,
        onset,
        track,
        bars,
    }
}

/// Decodes the song at `path` and analyses its rhythm as it is decoded, in memory bounded by
/// the frame features (about 100 bytes for every 23 ms: 35 MB for two hours), never the
/// samples: decoding on its own thread, the resampling to [`ANALYSIS_SAMPLE_RATE`] and the
/// spectral pass on the calling one.
///
/// # Errors
/// The errors of [`crate::load_mono`].
pub fn analyse_file(
    path: &std::path::Path,
    options: &crate::DecodeOptions,
) -> Result<(RhythmAnalysis, crate::DecodeReport), crate::AudioError> {
    let mut analyser = FrameAnalyser::new(ANALYSIS_SAMPLE_RATE);
    let mut samples = 0usize;
    let (report, _) =
        crate::load::stream_resampled(path, Some(ANALYSIS_SAMPLE_RATE), options, None, |chunk| {
            samples += chunk.len();
            analyser.push(chunk);
        })?;
    let duration_s = samples as f64 / f64::from(ANALYSIS_SAMPLE_RATE);
    Ok((analyse_frames(analyser.finish(), duration_s), report))
}

/// The sample rate [`analyse_file`] analyses at, Hz.
pub const ANALYSIS_SAMPLE_RATE: u32 = 22_050;
