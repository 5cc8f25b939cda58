//! Metre and downbeats from the beats: how many beats make a bar (2, 3 or 4), whether a beat
//! divides in two or three, and which beats begin a bar.
//!
//! # What it measures
//! Every beat interval is described once (beat-synchronous features from the frame pass): its
//! onsets in the low, mid and high registers, its chroma (harmony), its timbre (log band
//! powers) and its bass energy. Each sequence has its slow trend removed (a moving mean over
//! 17 beats) and is z-scored, so that a crescendo or a new section is no periodicity.
//!
//! # Why it works
//! Music repeats by the bar: the kick and the bass fall on the first beat, the accompaniment
//! fills the others ("oom-pah-pah" in a waltz, a snare on 2 and 4 in rock), and chords change
//! at bar lines. So beat `i` resembles beat `i + L` more than its neighbours `i + L ± 1` when a
//! bar spans `L` beats. For every feature the mean correlation `s(k)` of beats `k` apart gives
//! the **lag contrast** `c(L) = s(L) - (s(L - 1) + s(L + 1)) / 2` (a peak, not merely a high
//! value). Triple metre is `c(3)`; duple is the largest of `c(2)`, `c(4)` and `c(8)`: a
//! pattern that repeats every two beats (a backbeat, a four-on-the-floor with a clap on 2 and
//! 4) repeats every four too, and Latin rhythms in eighth notes (the 3 + 3 + 2 tresillo) make
//! `c(3)` positive but repeat by the bar of eight more. A lag of 6 does not count for triple:
//! it is a peak of every duple pattern too (the estimator this one replaces counted it, and
//! heard pop songs as waltzes); the beat level is chosen already, so a waltz's bar is 3 beats.
//!
//! Duple metre is 4 beats a bar, or 2 in compound time (6/8 counted in dotted quarters) when
//! three things agree: each beat divides in three (the onset function repeats more strongly at
//! a third of the beat than at its half), nothing repeats after four beats that does not after
//! two, and the beat is slow enough for a dotted quarter (100 bpm at most; above, a song in
//! triplets is a shuffle in 4). 2/4 and 4/4 are not told apart: 4 is the common one.
//!
//! The **downbeat** is where the accent falls. Each beat's accent sums its z-scored low onset
//! (the kick), a quarter of its bass energy, its harmonic change (one minus the cosine between
//! the chroma before and after the beat, counted as much as the chroma is tonal: a noise burst
//! changes the chroma too) and, at 0.7, the rise of its high bands over the whole beat (a crash
//! cymbal, a new section; not a syncopated kick), less 0.7 of its "snare" (mid and high onset
//! without a low one). A Viterbi path through the bar positions, which costs [`PHASE_JUMP`] to
//! restart the bar anywhere other than after its last beat, puts the downbeats where the
//! accents are, and follows a bar that the beat tracker shifted (a skipped or inserted beat).
//!
//! The **confidence** is `|triple - duple| / (|triple| + |duple| + 0.05)`, in `[0, 1)`.

use super::frames::FrameFeatures;

/// Fewer beats than this give [`Bars::undetermined`].
pub const MIN_BEATS: usize = 8;
/// Half-width, in beats, of the moving mean removed from every feature.
const TREND_HALF: usize = 8;
/// Frames on each side of a beat searched for its onset.
const ONSET_REACH: usize = 2;
/// Added to the denominator of the confidence.
const CONFIDENCE_FLOOR: f64 = 0.05;
/// How much more the onsets must repeat at a third of the beat than at its half for a beat
/// to divide in three (autocorrelation values, 1 at lag 0).
const DIVISION_MARGIN: f64 = 0.05;
/// Similarity of beats four apart over beats two apart (standardised features) below which a
/// duple bar in compound time is two beats long.
const BAR_OF_FOUR: f64 = 0.0;
/// The fastest beat, bpm, read as a dotted quarter of 6/8.
const COMPOUND_MAX_BPM: f64 = 100.0;
/// The timbre bands above 2 kHz, where a crash cymbal rises.
const HIGH_TIMBRE_BANDS: std::ops::Range<usize> = 5..8;
/// Cost of restarting the bar off its course, in units of a beat's z-scored accent.
const PHASE_JUMP: f64 = 6.0;

/// The bars of a song, counted in its beats.
#[derive(Debug, Clone, PartialEq)]
pub struct Bars {
    /// Beats per bar: 2, 3 or 4.
    pub beats_per_bar: usize,
    /// Parts of a beat: 2 (simple metre) or 3 (compound: 6/8, a shuffle).
    pub division: usize,
    /// Indices of the downbeats in the beats.
    pub downbeats: Vec<usize>,
    /// How clearly the metre won, in `[0, 1)`; 0 when undetermined.
    pub confidence: f64,
    /// The lag contrasts behind the choice: `[c(2), c(3), c(4)]`.
    pub contrasts: [f64; 3],
}

impl Bars {
    /// Nothing to tell: 4 beats a bar, divided in two, the first beat a downbeat and every
    /// fourth after it, confidence 0.
    pub fn undetermined(beats: usize) -> Bars {
        Bars {
            beats_per_bar: 4,
            division: 2,
            downbeats: (0..beats).step_by(4).collect(),
            confidence: 0.0,
            contrasts: [0.0; 3],
        }
    }

    /// The index of the first downbeat (`< beats_per_bar`), 0 without beats.
    pub fn phase(&self) -> usize {
        self.downbeats.first().copied().unwrap_or(0) % self.beats_per_bar.max(1)
    }
}

/// The metre and downbeats of the beats `beats` (seconds) of a song with frame features
/// `frames`. See the [module documentation](self).
pub fn bars(frames: &FrameFeatures, beats: &[f64], autocorrelation: &[f64]) -> Bars {
    if beats.len() < MIN_BEATS || frames.is_empty() {
        return Bars::undetermined(beats.len());
    }
    let features = BeatFeatures::new(frames, beats);
    let sequences: Vec<Vec<Vec<f64>>> = [
        scalar_rows(&features.low),
        scalar_rows(&features.mid),
        scalar_rows(&features.high),
        features.chroma.clone(),
        features.timbre.clone(),
        scalar_rows(&features.bass),
    ]
    .into_iter()
    .map(|rows| standardise(&detrend(&rows, TREND_HALF)))
    .collect();
    if sequences.iter().flatten().flatten().all(|&v| v == 0.0) {
        return Bars::undetermined(beats.len());
    }
    let contrast = |bar: usize| {
        sequences
            .iter()
            .map(|rows| lag_contrast(rows, bar))
            .sum::<f64>()
            / sequences.len() as f64
    };
    let contrasts = [contrast(2), contrast(3), contrast(4)];
    let triple = contrasts[1];
    // A bar of eight beats counts as duple too: Latin rhythms in eighth notes (the 3 + 3 + 2
    // tresillo) make c(3) positive, but they repeat by the bar of eight more.
    let duple = contrasts[0].max(contrasts[2]).max(contrast(8));
    let similarity = |lag: usize| {
        sequences
            .iter()
            .map(|rows| lag_similarity(rows, lag))
            .sum::<f64>()
            / sequences.len() as f64
    };
    // What repeats after four beats that does not after two: the bar of four's own shape.
    let four_over_two = similarity(4) - similarity(2);
    let tempo_bpm = super::beats::typical_interval(beats).map_or(0.0, |p| 60.0 / p);
    let division = division(autocorrelation, beats, frames.frame_rate);
    // Compound duple (6/8) when the beats divide in three, nothing repeats by four beats that
    // does not by two, and the beat is slow enough for dotted quarters; a shuffle (12/8)
    // repeats by its bar of four, and a song above 100 bpm in triplets is a shuffle.
    let beats_per_bar = if triple > duple {
        3
    } else if division == 3 && four_over_two < BAR_OF_FOUR && tempo_bpm <= COMPOUND_MAX_BPM {
        2
    } else {
        4
    };
    let confidence =
        ((triple - duple).abs() / (triple.abs() + duple.abs() + CONFIDENCE_FLOOR)).clamp(0.0, 1.0);
    let downbeats = downbeat_path(&features.accent(), beats_per_bar);
    Bars {
        beats_per_bar,
        division,
        downbeats,
        confidence,
        contrasts,
    }
}

/// One value (or vector) per beat, over the frames from the beat to the next one.
struct BeatFeatures {
    low: Vec<f64>,
    mid: Vec<f64>,
    high: Vec<f64>,
    chroma: Vec<Vec<f64>>,
    timbre: Vec<Vec<f64>>,
    bass: Vec<f64>,
    /// How tonal the beat's chroma is: 1 minus its flatness (geometric over arithmetic mean).
    tonal: Vec<f64>,
}

impl BeatFeatures {
    fn new(frames: &FrameFeatures, beats: &[f64]) -> BeatFeatures {
        let n = frames.len();
        let typical = super::beats::median_interval(beats).unwrap_or(0.5);
        let onset = |register: &[f32], at: f64| -> f64 {
            let f = frames.frame_at(at);
            let lo = f.saturating_sub(ONSET_REACH);
            let hi = (f + ONSET_REACH + 1).min(n);
            register[lo..hi].iter().fold(0.0f32, |m, &v| m.max(v)) as f64
        };
        let mut features = BeatFeatures {
            low: Vec::new(),
            mid: Vec::new(),
            high: Vec::new(),
            chroma: Vec::new(),
            timbre: Vec::new(),
            bass: Vec::new(),
            tonal: Vec::new(),
        };
        for (i, &start) in beats.iter().enumerate() {
            let end = beats.get(i + 1).copied().unwrap_or(start + typical);
            let (from, to) = (
                frames.frame_at(start),
                frames.frame_at(end).max(frames.frame_at(start) + 1).min(n),
            );
            let from = from.min(to.saturating_sub(1));
            let span = (to - from).max(1) as f64;
            let mut chroma = vec![0.0; 12];
            let mut timbre = vec![0.0; frames.timbre[0].len()];
            for t in from..to {
                chroma
                    .iter_mut()
                    .zip(&frames.chroma[t])
                    .for_each(|(s, &v)| *s += f64::from(v));
                timbre
                    .iter_mut()
                    .zip(&frames.timbre[t])
                    .for_each(|(s, &v)| *s += f64::from(v) / span);
            }
            let mean = chroma.iter().sum::<f64>() / 12.0;
            let geometric = (chroma.iter().map(|v| (v + 1e-9).ln()).sum::<f64>() / 12.0).exp();
            features.tonal.push(if mean > 1e-9 {
                1.0 - geometric / mean
            } else {
                0.0
            });
            let norm = chroma.iter().map(|v| v * v).sum::<f64>().sqrt();
            if norm > 0.0 {
                chroma.iter_mut().for_each(|v| *v /= norm);
            }
            let half_end = (from + (to - from).div_ceil(2)).max(from + 1).min(n);
            let bass = frames.bass[from..half_end]
                .iter()
                .map(|&v| f64::from(v))
                .sum::<f64>()
                / (half_end - from).max(1) as f64;
            features.low.push(onset(&frames.low, start));
            features.mid.push(onset(&frames.mid, start));
            features.high.push(onset(&frames.high, start));
            features.chroma.push(chroma);
            features.timbre.push(timbre);
            features.bass.push(bass);
        }
        features
    }

    /// Per beat: how much it sounds like the first beat of a bar.
    fn accent(&self) -> Vec<f64> {
        let n = self.low.len();
        // Harmonic change counts as much as the chroma on both sides is tonal (a noise burst
        // changes the chroma too, without a chord change).
        let change: Vec<f64> = (0..n)
            .map(|i| {
                if i == 0 {
                    return 0.0;
                }
                let dot: f64 = self.chroma[i - 1]
                    .iter()
                    .zip(&self.chroma[i])
                    .map(|(a, b)| a * b)
                    .sum();
                (1.0 - dot) * self.tonal[i - 1].min(self.tonal[i])
            })
            .collect();
        // A rise of the high bands that lasts through the beat (a crash cymbal, a new
        // section), not of a low onset (a syncopated kick).
        let rise: Vec<f64> = (0..n)
            .map(|i| {
                if i == 0 {
                    return 0.0;
                }
                let high = HIGH_TIMBRE_BANDS;
                self.timbre[i][high.clone()]
                    .iter()
                    .zip(&self.timbre[i - 1][high])
                    .map(|(a, b)| (a - b).max(0.0))
                    .sum()
            })
            .collect();
        let snare: Vec<f64> = (0..n)
            .map(|i| self.mid[i] + self.high[i] - 2.0 * self.low[i])
            .collect();
        let z = |values: &[f64]| -> Vec<f64> {
            standardise(&detrend(&scalar_rows(values), TREND_HALF))
                .into_iter()
                .map(|r| r[0])
                .collect()
        };
        let parts = [
            (z(&self.low), 1.0),
            (z(&self.bass), 0.25),
            (z(&change), 1.0),
            (z(&rise), 0.7),
            (z(&snare), -0.7),
        ];
        (0..n)
            .map(|i| {
                parts
                    .iter()
                    .map(|(values, weight)| weight * values[i])
                    .sum()
            })
            .collect()
    }
}

/// The downbeats (indices) of a Viterbi path through the bar positions `0..per_bar`: position
/// 0 scores the beat's accent, a beat continues the bar for free and restarts it anywhere else
/// for [`PHASE_JUMP`].
fn downbeat_path(accent: &[f64], per_bar: usize) -> Vec<usize> {
    let n = accent.len();
    let m = per_bar.max(1);
    // The mean accent is removed, so that a position-0 beat has to earn its place.
    let mean = accent.iter().sum::<f64>() / n.max(1) as f64;
    let emission = |i: usize, p: usize| if p == 0 { accent[i] - mean } else { 0.0 };
    let mut score: Vec<f64> = (0..m).map(|p| emission(0, p)).collect();
    let mut back = vec![vec![0usize; m]; n];
    for (i, links) in back.iter_mut().enumerate().skip(1) {
        let (best_p, best) =
            score.iter().enumerate().fold(
                (0, f64::NEG_INFINITY),
                |b, (p, &s)| if s > b.1 { (p, s) } else { b },
            );
        let mut next = vec![0.0; m];
        for p in 0..m {
            let along = (p + m - 1) % m;
            let (from, value) = if score[along] >= best - PHASE_JUMP {
                (along, score[along])
            } else {
                (best_p, best - PHASE_JUMP)
            };
            next[p] = value + emission(i, p);
            links[p] = from;
        }
        score = next;
    }
    let mut p = (0..m)
        .max_by(|&a, &b| score[a].total_cmp(&score[b]))
        .unwrap_or(0);
    let mut positions = vec![0; n];
    for i in (0..n).rev() {
        positions[i] = p;
        p = back[i][p];
    }
    (0..n).filter(|&i| positions[i] == 0).collect()
}

/// 3 when the onset function repeats more strongly at a third (or two thirds) of the beat
/// than at its half, else 2 (`autocorrelation`: the song's mean tempogram, by lag in frames).
fn division(autocorrelation: &[f64], beats: &[f64], frame_rate: f64) -> usize {
    let Some(period) = super::beats::median_interval(beats) else {
        return 2;
    };
    let lag = period * frame_rate;
    let at = |l: f64| super::beats::peak_near(autocorrelation, l);
    let halves = at(lag / 2.0);
    let thirds = at(lag / 3.0).max(at(2.0 * lag / 3.0));
    if thirds > halves + DIVISION_MARGIN {
        3
    } else {
        2
    }
}

fn scalar_rows(values: &[f64]) -> Vec<Vec<f64>> {
    values.iter().map(|&v| vec![v]).collect()
}

/// Subtracts from every row the mean of the rows within `half` of it.
fn detrend(rows: &[Vec<f64>], half: usize) -> Vec<Vec<f64>> {
    let n = rows.len();
    let dim = rows.first().map_or(0, Vec::len);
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
