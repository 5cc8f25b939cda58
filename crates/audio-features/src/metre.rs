//! Metre and downbeats from the music alone: how many beats make a bar (3, or 4 standing for
//! "not 3": 4 and 2 are not told apart), and which beats begin one.
//!
//! # What it measures
//! The signal is described once per beat (beat-synchronous features, one value or vector per
//! interval between consecutive beats, from a 4096-point STFT at the onset hop of 512):
//! - **timbre**: 24 log-spaced band energies (30 Hz to 8 kHz) in dB, averaged over the beat;
//! - **harmony**: a 12-bin chroma vector (65 Hz to 2.1 kHz, magnitudes folded onto pitch
//!   classes), averaged over the beat and normalised;
//! - **bass**: the log energy below 150 Hz over the first half of the beat;
//! - **onset**: the largest broadband spectral flux (mean positive rise of the band energies)
//!   within two frames of the beat;
//! - **bass onset**: the same for the energy below 150 Hz.
//!
//! Each sequence has its slow trend removed (a moving mean over 17 beats) and is z-scored per
//! dimension, so a crescendo or a new section does not count as periodicity.
//!
//! # Why it works
//! Music repeats by the bar: the bass note and the kick fall on the first beat, the
//! accompaniment fills the others ("oom-pah-pah" in a waltz, a bass on 1 and 3 in a rumba),
//! and chords change at bar lines. So beat `i` resembles beat `i + L` more than its neighbours
//! `i + L - 1` and `i + L + 1` when a bar spans `L` beats. For every feature the mean
//! correlation `s(k)` between beats `k` apart is measured and its **lag contrast**
//! `c(L) = s(L) - (s(L - 1) + s(L + 1)) / 2` (a peak, not merely a high value: `s` decays with
//! the lag anyway) is averaged over the five features. The tracker may tick at twice the
//! musical beat (a slow waltz tracked in eighth notes spans 6 ticks a bar, a rumba 8), so the
//! bar lengths 3 and 6 vote for triple metre, 4 and 8 for duple:
//! `triple = max(c(3), c(6))`, `duple = max(c(4), c(8))`; the metre is 3 when `triple` wins
//! (ties go to 4). The maximum rather than the sum matters: Latin rhythms at the eighth-note
//! level (the 3 + 3 + 2 tresillo) make `c(3)` positive, but their `c(8)` is larger still.
//!
//! The **phase** is where the accent falls: each beat's accent is the sum of its z-scored
//! bass onset, onset, bass energy and harmonic change (one minus the cosine between the
//! chroma before and after the beat), and the downbeat is the phase `p < L` (of the winning
//! bar length `L`) whose beats `p, p + L, ...` have the largest mean accent, reported modulo
//! the beats per bar. One phase is used for the whole song; a beat the tracker skips or
//! inserts shifts the true phase from there on.
//!
//! The **confidence** is `|triple - duple| / (|triple| + |duple| + 0.05)`, in `[0, 1)`: near 0
//! when the two metres explain the repetition equally well, higher as one dominates.
//!
//! The metre is counted in the beats it is given: when the tracker's tempo is not a whole
//! multiple of the musical beat (e.g. 4 ticks in a 3/4 bar), the bars repeat every 4 ticks and
//! the answer is 4.
//!
//! Fewer than 8 beats, or a signal that does not vary at the beats (silence), gives the
//! undetermined answer: 4 beats a bar, phase 0, confidence 0 and no downbeats.

use crate::beat::Beats;
use crate::onset::ONSET_HOP;
use crate::spectrum::StftPlan;

/// Bars and downbeats of a song, counted in the beats of a [`Beats`].
#[derive(Debug, Clone, PartialEq)]
pub struct Metre {
    /// Beats per bar: 3 for triple metre, 4 for everything else (4 and 2 are not told apart).
    pub beats_per_bar: usize,
    /// Index in the beats of the first downbeat, `< beats_per_bar`.
    pub downbeat_phase: usize,
    /// How clearly one metre wins, in `[0, 1)`; 0 when undetermined.
    pub confidence: f64,
    /// Downbeat times in seconds: the beats `downbeat_phase + k * beats_per_bar`.
    pub downbeats: Vec<f64>,
}

impl Metre {
    /// The answer when nothing can be told: 4 beats a bar, phase 0, confidence 0, no downbeats.
    pub fn undetermined() -> Metre {
        Metre {
            beats_per_bar: 4,
            downbeat_phase: 0,
            confidence: 0.0,
            downbeats: Vec::new(),
        }
    }
}

/// FFT size of the metre analysis: 5.4 Hz bins at 22.05 kHz, enough to resolve the bass and
/// the pitch classes above 65 Hz.
const N_FFT: usize = 4096;
/// Log-spaced timbre bands between [`LOWEST_HZ`] and [`HIGHEST_HZ`].
const BANDS: usize = 24;
const LOWEST_HZ: f64 = 30.0;
const HIGHEST_HZ: f64 = 8000.0;
/// Upper edge of the bass band.
const BASS_HZ: f64 = 150.0;
/// Range of the chroma analysis (C2 to C7).
const CHROMA_HZ: (f64, f64) = (65.0, 2100.0);
/// Dynamic range kept below the loudest value, in dB.
const TOP_DB: f64 = 80.0;
/// Fewer beats than this give [`Metre::undetermined`].
const MIN_BEATS: usize = 8;
/// Half-width, in beats, of the moving mean removed from every feature.
const TREND_HALF: usize = 8;
/// Frames on each side of a beat searched for its onset.
const ONSET_REACH: usize = 2;
/// Candidate bar lengths in beats, and the beats per bar each stands for.
const BAR_LENGTHS: [(usize, usize); 4] = [(3, 3), (6, 3), (4, 4), (8, 4)];
/// Added to the denominator of the confidence, in units of a lag contrast (a correlation).
const CONFIDENCE_FLOOR: f64 = 0.05;

/// Estimates the metre and downbeats of `samples` (mono, `sample_rate` Hz) from the music
/// alone, counted in `beats` (e.g. from [`crate::beat_track`] on the same samples). See the
/// [module documentation](self) for the method.
///
/// # Example
/// ```
/// use audio_features::{beat_track, estimate_metre};
/// // Clicks at 120 BPM, every third one louder and lower: a waltz-like accent.
/// let sr = 22_050u32;
/// let beat = sr as usize / 2;
/// let mut signal = vec![0.0f32; beat * 60];
/// for (i, start) in (beat / 4..signal.len() - 2_000).step_by(beat).enumerate() {
///     let (gain, hz) = if i % 3 == 0 { (1.0, 110.0) } else { (0.3, 880.0) };
///     for n in 0..2_000 {
///         let t = n as f32 / sr as f32;
///         signal[start + n] += gain * (-t * 40.0).exp() * (std::f32::consts::TAU * hz * t).sin();
///     }
/// }
/// let beats = beat_track(&signal, sr);
/// let metre = estimate_metre(&signal, sr, &beats);
/// assert_eq!(metre.beats_per_bar, 3);
/// ```
pub fn estimate_metre(samples: &[f32], sample_rate: u32, beats: &Beats) -> Metre {
    if beats.times.len() < MIN_BEATS || sample_rate == 0 || samples.is_empty() {
        return Metre::undetermined();
    }
    let frames = FrameFeatures::new(samples, sample_rate);
    let frame_rate = f64::from(sample_rate) / ONSET_HOP as f64;
    let last_frame = frames.len() - 1;
    let beat_frames: Vec<usize> = beats
        .times
        .iter()
        .map(|&t| ((t.max(0.0) * frame_rate).round() as usize).min(last_frame))
        .collect();
    let features = BeatFeatures::new(&frames, &beat_frames);

    let sequences: Vec<Vec<Vec<f64>>> = [
        features.bands.clone(),
        features.chroma.clone(),
        scalar_rows(&features.bass),
        scalar_rows(&features.onset),
        scalar_rows(&features.bass_onset),
    ]
    .into_iter()
    .map(|rows| standardise(&detrend(&rows, TREND_HALF)))
    .collect();
    if sequences.iter().flatten().flatten().all(|&v| v == 0.0) {
        return Metre::undetermined();
    }

    let contrast = |bar: usize| {
        sequences
            .iter()
            .map(|rows| lag_contrast(rows, bar))
            .sum::<f64>()
            / sequences.len() as f64
    };
    let scored: Vec<(usize, usize, f64)> = BAR_LENGTHS
        .iter()
        .map(|&(bar, per_bar)| (bar, per_bar, contrast(bar)))
        .collect();
    let best_of = |per_bar: usize| {
        scored
            .iter()
            .filter(|s| s.1 == per_bar)
            .fold((0usize, f64::NEG_INFINITY), |best, s| {
                if s.2 > best.1 { (s.0, s.2) } else { best }
            })
    };
    let (triple_bar, triple) = best_of(3);
    let (duple_bar, duple) = best_of(4);
    let (beats_per_bar, bar) = if triple > duple {
        (3, triple_bar)
    } else {
        (4, duple_bar)
    };
    let confidence =
        ((triple - duple).abs() / (triple.abs() + duple.abs() + CONFIDENCE_FLOOR)).clamp(0.0, 1.0);

    let accent = features.accent();
    let downbeat_phase = strongest_phase(&accent, bar) % beats_per_bar;
    let downbeats = beats
        .times
        .iter()
        .skip(downbeat_phase)
        .step_by(beats_per_bar)
        .copied()
        .collect();
    Metre {
        beats_per_bar,
        downbeat_phase,
        confidence,
        downbeats,
    }
}

/// Per STFT frame (hop [`ONSET_HOP`], centred): log band energies, chroma and log bass energy.
struct FrameFeatures {
    /// `BANDS` values per frame, dB below the loudest band value (floored at -`TOP_DB`).
    bands: Vec<[f64; BANDS]>,
    /// Pitch-class magnitudes per frame.
    chroma: Vec<[f64; 12]>,
    /// Bass energy per frame, dB below its loudest frame (floored at -`TOP_DB`).
    bass: Vec<f64>,
}

impl FrameFeatures {
    fn new(samples: &[f32], sample_rate: u32) -> FrameFeatures {
        let bin_hz = f64::from(sample_rate) / N_FFT as f64;
        let bins = N_FFT / 2 + 1;
        let bin_of = |hz: f64| ((hz / bin_hz).round() as usize).min(bins - 1);
        let edges: Vec<usize> = (0..=BANDS)
            .map(|b| bin_of(LOWEST_HZ * (HIGHEST_HZ / LOWEST_HZ).powf(b as f64 / BANDS as f64)))
            .collect();
        let (bass_from, bass_to) = (
            bin_of(LOWEST_HZ),
            bin_of(BASS_HZ).max(bin_of(LOWEST_HZ) + 1),
        );
        let pitch_class: Vec<Option<usize>> = (0..bins)
            .map(|k| {
                let hz = k as f64 * bin_hz;
                (CHROMA_HZ.0..=CHROMA_HZ.1).contains(&hz).then(|| {
                    // MIDI pitch 69 is A4 = 440 Hz; pitch class 0 is C.
                    let midi = (69.0 + 12.0 * (hz / 440.0).log2()).round() as i64;
                    midi.rem_euclid(12) as usize
                })
            })
            .collect();

        // Centred frames as in `stft`: frame t covers samples t * hop - n_fft / 2 ..
        let frames = 1 + samples.len() / ONSET_HOP;
        let mut plan = StftPlan::new(N_FFT);
        let mut window = vec![0.0f32; N_FFT];
        let mut power = vec![0.0f64; bins];
        let mut bands = Vec::with_capacity(frames);
        let mut chroma = Vec::with_capacity(frames);
        let mut bass = Vec::with_capacity(frames);
        for t in 0..frames {
            let start = (t * ONSET_HOP) as isize - (N_FFT / 2) as isize;
            for (n, slot) in window.iter_mut().enumerate() {
                let index = start + n as isize;
                *slot = if index >= 0 && (index as usize) < samples.len() {
                    samples[index as usize]
                } else {
                    0.0
                };
            }
            for (p, bin) in power.iter_mut().zip(plan.spectrum(&window)) {
                *p = f64::from(bin.norm_sqr());
            }
            let mut band = [0.0f64; BANDS];
            for (b, energy) in band.iter_mut().enumerate() {
                let to = edges[b + 1].max(edges[b] + 1);
                *energy = power[edges[b]..to].iter().sum();
            }
            let mut pitches = [0.0f64; 12];
            for (p, class) in power.iter().zip(&pitch_class) {
                if let Some(class) = class {
                    pitches[*class] += p.sqrt();
                }
            }
            bands.push(band);
            chroma.push(pitches);
            bass.push(power[bass_from..bass_to].iter().sum());
        }

        let loudest_band = bands.iter().flatten().copied().fold(0.0f64, f64::max);
        let bands = bands
            .iter()
            .map(|band| band.map(|e| to_db(e, loudest_band)))
            .collect();
        let loudest_bass = bass.iter().copied().fold(0.0f64, f64::max);
        let bass = bass.iter().map(|&e| to_db(e, loudest_bass)).collect();
        FrameFeatures {
            bands,
            chroma,
            bass,
        }
    }

    fn len(&self) -> usize {
        self.bass.len()
    }

    /// Broadband spectral flux into frame `t`: the mean positive rise of the band energies.
    fn flux(&self, t: usize) -> f64 {
        if t == 0 {
            return 0.0;
        }
        let rise: f64 = self.bands[t]
            .iter()
            .zip(&self.bands[t - 1])
            .map(|(now, before)| (now - before).max(0.0))
            .sum();
        rise / BANDS as f64
    }

    /// Rise of the bass energy into frame `t`.
    fn bass_flux(&self, t: usize) -> f64 {
        if t == 0 {
            0.0
        } else {
            (self.bass[t] - self.bass[t - 1]).max(0.0)
        }
    }
}

/// `10 log10(energy / reference)`, floored at -`TOP_DB` (0 for a silent reference).
fn to_db(energy: f64, reference: f64) -> f64 {
    if reference <= 0.0 {
        return -TOP_DB;
    }
    (10.0 * (energy / reference).log10()).max(-TOP_DB)
}

/// One value (or vector) per beat, over the frames from the beat to the next one.
struct BeatFeatures {
    bands: Vec<Vec<f64>>,
    chroma: Vec<Vec<f64>>,
    bass: Vec<f64>,
    onset: Vec<f64>,
    bass_onset: Vec<f64>,
}

impl BeatFeatures {
    fn new(frames: &FrameFeatures, beat_frames: &[usize]) -> BeatFeatures {
        let n = beat_frames.len();
        let mut intervals: Vec<usize> = beat_frames
            .windows(2)
            .map(|w| w[1].saturating_sub(w[0]))
            .collect();
        intervals.sort_unstable();
        let typical = intervals.get(intervals.len() / 2).copied().unwrap_or(1);
        let mut features = BeatFeatures {
            bands: Vec::with_capacity(n),
            chroma: Vec::with_capacity(n),
            bass: Vec::with_capacity(n),
            onset: Vec::with_capacity(n),
            bass_onset: Vec::with_capacity(n),
        };
        for (i, &from) in beat_frames.iter().enumerate() {
            let next = beat_frames.get(i + 1).copied().unwrap_or(from + typical);
            let to = next.min(frames.len()).max(from + 1).min(frames.len());
            let from = from.min(to - 1);
            let span = (to - from) as f64;

            let mut bands = vec![0.0; BANDS];
            let mut chroma = vec![0.0; 12];
            for t in from..to {
                bands
                    .iter_mut()
                    .zip(&frames.bands[t])
                    .for_each(|(s, v)| *s += v);
                chroma
                    .iter_mut()
                    .zip(&frames.chroma[t])
                    .for_each(|(s, v)| *s += v);
            }
            bands.iter_mut().for_each(|v| *v /= span);
            let norm = chroma.iter().map(|v| v * v).sum::<f64>().sqrt();
            if norm > 0.0 {
                chroma.iter_mut().for_each(|v| *v /= norm);
            }
            let half = (from + (to - from).div_ceil(2)).max(from + 1);
            let bass = frames.bass[from..half].iter().sum::<f64>() / (half - from) as f64;

            let near = from.saturating_sub(ONSET_REACH)..(from + ONSET_REACH + 1).min(frames.len());
            let onset = near.clone().map(|t| frames.flux(t)).fold(0.0, f64::max);
            let bass_onset = near.map(|t| frames.bass_flux(t)).fold(0.0, f64::max);

            features.bands.push(bands);
            features.chroma.push(chroma);
            features.bass.push(bass);
            features.onset.push(onset);
            features.bass_onset.push(bass_onset);
        }
        features
    }

    /// Per beat: z-scored bass onset + onset + bass energy + harmonic change into the beat.
    fn accent(&self) -> Vec<f64> {
        let change: Vec<f64> = (0..self.chroma.len())
            .map(|i| {
                if i == 0 {
                    return 0.0;
                }
                let (a, b) = (&self.chroma[i - 1], &self.chroma[i]);
                let dot: f64 = a.iter().zip(b).map(|(x, y)| x * y).sum();
                let norms = a.iter().map(|v| v * v).sum::<f64>().sqrt()
                    * b.iter().map(|v| v * v).sum::<f64>().sqrt();
                if norms > 0.0 { 1.0 - dot / norms } else { 0.0 }
            })
            .collect();
        let parts: Vec<Vec<Vec<f64>>> = [&self.bass_onset, &self.onset, &self.bass, &change]
            .into_iter()
            .map(|values| standardise(&detrend(&scalar_rows(values), TREND_HALF)))
            .collect();
        (0..self.bass.len())
            .map(|i| parts.iter().map(|rows| rows[i][0]).sum())
            .collect()
    }
}

fn scalar_rows(values: &[f64]) -> Vec<Vec<f64>> {
    values.iter().map(|&v| vec![v]).collect()
}

/// Subtracts from every row the mean of the rows within `half` of it.
fn detrend(rows: &[Vec<f64>], half: usize) -> Vec<Vec<f64>> {
    let n = rows.len();
    let dim = rows.first().map_or(0, Vec::len);
    // Prefix sums per dimension.
    let mut prefix = vec![vec![0.0f64; dim]; n + 1];
    for (i, row) in rows.iter().enumerate() {
        for k in 0..dim {
            prefix[i + 1][k] = prefix[i][k] + row[k];
        }
    }
    rows.iter()
        .enumerate()
        .map(|(i, row)| {
            let (lo, hi) = (i.saturating_sub(half), (i + half + 1).min(n));
            (0..dim)
                .map(|k| row[k] - (prefix[hi][k] - prefix[lo][k]) / (hi - lo) as f64)
                .collect()
        })
        .collect()
}

/// Zero mean and unit variance per dimension; a constant dimension becomes all zeros.
fn standardise(rows: &[Vec<f64>]) -> Vec<Vec<f64>> {
    let n = rows.len() as f64;
    let dim = rows.first().map_or(0, Vec::len);
    let mut out = rows.to_vec();
    for k in 0..dim {
        let mean = rows.iter().map(|r| r[k]).sum::<f64>() / n;
        let deviation = (rows.iter().map(|r| (r[k] - mean).powi(2)).sum::<f64>() / n).sqrt();
        // Relative to the values' scale, so that rounding noise of a constant is no signal.
        let scale = rows.iter().map(|r| r[k].abs()).fold(0.0f64, f64::max);
        for row in out.iter_mut() {
            row[k] = if deviation > 1e-9 * scale.max(1e-12) {
                (row[k] - mean) / deviation
            } else {
                0.0
            };
        }
    }
    out
}

/// Mean correlation of standardised rows `lag` apart (0 when fewer than two pairs).
fn lag_similarity(rows: &[Vec<f64>], lag: usize) -> f64 {
    if rows.len() < lag + 2 {
        return 0.0;
    }
    let dim = rows[0].len().max(1) as f64;
    let pairs = rows.len() - lag;
    let total: f64 = (0..pairs)
        .map(|i| {
            rows[i]
                .iter()
                .zip(&rows[i + lag])
                .map(|(a, b)| a * b)
                .sum::<f64>()
        })
        .sum();
    total / (dim * pairs as f64)
}

/// How much more beats `bar` apart resemble each other than beats `bar - 1` and `bar + 1`
/// apart.
fn lag_contrast(rows: &[Vec<f64>], bar: usize) -> f64 {
    lag_similarity(rows, bar)
        - 0.5 * (lag_similarity(rows, bar - 1) + lag_similarity(rows, bar + 1))
}

/// The phase `p < bar` whose beats `p, p + bar, ...` have the largest mean accent (the
/// smallest such phase on ties).
fn strongest_phase(accent: &[f64], bar: usize) -> usize {
    let mut best = (0usize, f64::NEG_INFINITY);
    for phase in 0..bar.min(accent.len()) {
        let values: Vec<f64> = accent.iter().skip(phase).step_by(bar).copied().collect();
        let mean = values.iter().sum::<f64>() / values.len() as f64;
        if mean > best.1 + 1e-12 {
            best = (phase, mean);
        }
    }
    best.0
}
