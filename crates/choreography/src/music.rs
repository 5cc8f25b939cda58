//! What the generator hears: the beats, metre and downbeats of a song, and one music
//! descriptor per beat interval.

use audio_features::rhythm::frames::TIMBRE_BANDS;
use audio_features::rhythm::{FrameFeatures, RhythmAnalysis, analyse_rhythm};
use serde::{Deserialize, Serialize};

use crate::error::{ChoreographyError, Result};

/// Values of a music descriptor: [`BANDS`] log band energies, onset strength mean and peak,
/// and the local tempo.
pub const MUSIC_DIM: usize = BANDS + 3;

/// Log-spaced frequency bands of the descriptor, from 40 Hz to 8 kHz (the rhythm analysis's
/// timbre bands).
pub const BANDS: usize = TIMBRE_BANDS;

/// Beat intervals shorter or longer than this (seconds) are not a beat a dancer steps to.
pub const BEAT_PERIOD_RANGE: (f64, f64) = (0.25, 1.5);

/// The beats of a song and what each beat interval sounds like.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SongAnalysis {
    /// Length of the song, seconds.
    pub duration_s: f64,
    /// The beat tracker's global tempo.
    pub tempo_bpm: f64,
    /// Beat times in seconds, increasing; beat `i` to `i + 1` is interval `i`.
    pub beats: Vec<f64>,
    /// Beats per bar (2, 3 or 4), estimated from the music.
    pub beats_per_bar: usize,
    /// Index in `beats` of the first downbeat (`< beats_per_bar`).
    pub downbeat_phase: usize,
    /// How clearly the music showed its metre, in `[0, 1)` (0 when it could not tell).
    #[serde(default)]
    pub metre_confidence: f64,
    /// What the analysis could not tell, in words (no beat, too few beats).
    #[serde(default)]
    pub warnings: Vec<String>,
    /// One raw (not standardised) descriptor per beat interval, `beats.len() - 1` of them.
    pub descriptors: Vec<[f32; MUSIC_DIM]>,
}

impl SongAnalysis {
    /// The position of beat `index` within its bar, `0` on the downbeat.
    pub fn bar_position(&self, index: usize) -> usize {
        (index + self.beats_per_bar - self.downbeat_phase % self.beats_per_bar) % self.beats_per_bar
    }

    /// Number of beat intervals.
    pub fn intervals(&self) -> usize {
        self.beats.len().saturating_sub(1)
    }

    /// The median beat period, seconds (`None` without an interval).
    pub fn median_period(&self) -> Option<f64> {
        let mut periods: Vec<f64> = self.beats.windows(2).map(|w| w[1] - w[0]).collect();
        periods.sort_by(f64::total_cmp);
        periods.get(periods.len() / 2).copied()
    }

    /// The same song counted at twice the beat period: every other beat, keeping the
    /// downbeats (the beats at an even distance from the first downbeat). Each new interval's
    /// descriptor is the mean of its two halves', its tempo an octave lower.
    pub fn at_half_tempo(&self) -> SongAnalysis {
        let parity = self.downbeat_phase % 2;
        let kept: Vec<usize> = (parity..self.beats.len()).step_by(2).collect();
        let descriptors = kept
            .windows(2)
            .map(|w| {
                let (a, b) = (self.descriptors[w[0]], self.descriptors[w[0] + 1]);
                let mut merged: [f32; MUSIC_DIM] = std::array::from_fn(|d| (a[d] + b[d]) / 2.0);
                merged[BANDS + 1] = a[BANDS + 1].max(b[BANDS + 1]);
                merged[BANDS + 2] -= 1.0;
                merged
            })
            .collect();
        SongAnalysis {
            duration_s: self.duration_s,
            tempo_bpm: self.tempo_bpm / 2.0,
            beats: kept.iter().map(|&i| self.beats[i]).collect(),
            beats_per_bar: self.beats_per_bar,
            downbeat_phase: (self.downbeat_phase / 2) % self.beats_per_bar,
            metre_confidence: self.metre_confidence,
            warnings: self.warnings.clone(),
            descriptors,
        }
    }

    /// The same song counted at half the beat period: a beat inserted in the middle of every
    /// interval, both halves described like the whole, an octave higher.
    pub fn at_double_tempo(&self) -> SongAnalysis {
        let mut beats = Vec::with_capacity(self.beats.len() * 2);
        let mut descriptors = Vec::with_capacity(self.descriptors.len() * 2);
        for (w, descriptor) in self.beats.windows(2).zip(&self.descriptors) {
            beats.extend([w[0], (w[0] + w[1]) / 2.0]);
            let mut half = *descriptor;
            half[BANDS + 2] += 1.0;
            descriptors.extend([half, half]);
        }
        beats.extend(self.beats.last().copied());
        SongAnalysis {
            duration_s: self.duration_s,
            tempo_bpm: self.tempo_bpm * 2.0,
            beats,
            beats_per_bar: self.beats_per_bar,
            downbeat_phase: (self.downbeat_phase * 2) % self.beats_per_bar,
            metre_confidence: self.metre_confidence,
            warnings: self.warnings.clone(),
            descriptors,
        }
    }
}

/// Analyses a mono song: beats, metre and downbeats (`audio-features`' rhythm analysis), and
/// the descriptor of every beat interval.
///
/// With `cover_whole_song` the beat grid is extended before the first and after the last
/// tracked beat by the median beat period, so that its intervals cover `0..duration` (what a
/// generated dance needs); the extended intervals are described by the sound they cover, like
/// the others. Without it only tracked beats count (what training units need).
pub fn analyse_song(
    samples: &[f32],
    sample_rate: u32,
    cover_whole_song: bool,
) -> Result<SongAnalysis> {
    if sample_rate == 0 {
        return Err(ChoreographyError::Song("a sample rate of 0 Hz".into()));
    }
    if samples.iter().any(|s| !s.is_finite()) {
        return Err(ChoreographyError::Song("non-finite samples".into()));
    }
    Ok(song_from_rhythm(
        &analyse_rhythm(samples, sample_rate),
        cover_whole_song,
    ))
}

/// [`analyse_song`] from a rhythm analysis already made (e.g. while the song was decoded).
pub fn song_from_rhythm(analysis: &RhythmAnalysis, cover_whole_song: bool) -> SongAnalysis {
    let rhythm = &analysis.rhythm;
    let duration_s = rhythm.duration_s;
    let beats_per_bar = rhythm.beats_per_bar.clamp(2, 4);
    let mut beats: Vec<f64> = rhythm.beats.clone();
    let mut phase = rhythm.downbeat_phase();
    if cover_whole_song {
        let downbeat = beats.get(phase).copied();
        beats = fill_gaps(&beats);
        // The same first downbeat, at its index among the filled beats.
        if let Some(index) = downbeat.and_then(|t| beats.iter().position(|&b| b == t)) {
            phase = index % beats_per_bar;
        }
        let fallback = if rhythm.tempo_bpm > 0.0 {
            60.0 / rhythm.tempo_bpm
        } else {
            DEFAULT_BEAT_S
        };
        // Each end is extended at the tempo of the beats next to it (a song whose tempo
        // changes ends at its last tempo, not its average one).
        let edge = EDGE_BEATS.min(beats.len());
        let first_period = median_period(&beats[..edge]).unwrap_or(fallback);
        let last_period = median_period(&beats[beats.len() - edge..]).unwrap_or(fallback);
        if beats.is_empty() {
            beats.push(0.0);
        }
        let mut before = Vec::new();
        let mut t = beats[0];
        while t > 0.0 {
            t -= first_period;
            before.push(t);
        }
        before.reverse();
        phase = (phase + before.len()) % beats_per_bar;
        before.extend(beats);
        beats = before;
        while *beats.last().expect("not empty") < duration_s {
            let next = beats.last().expect("not empty") + last_period;
            beats.push(next);
        }
    }
    let descriptors = describe_intervals(&analysis.frames, &beats);
    SongAnalysis {
        duration_s,
        tempo_bpm: rhythm.tempo_bpm,
        beats,
        beats_per_bar,
        downbeat_phase: phase % beats_per_bar,
        metre_confidence: rhythm.metre_confidence,
        warnings: rhythm.warnings.clone(),
        descriptors,
    }
}

/// The beat a song without one is danced to, seconds (120 bpm).
const DEFAULT_BEAT_S: f64 = 0.5;

/// Beats each side of an interval whose median period says whether it is a gap.
const GAP_NEIGHBOURS: usize = 8;

/// `beats` with every gap filled: an interval longer than 1.5 times the median of the
/// [`GAP_NEIGHBOURS`] intervals each side of it gets beats at the period of the intervals after
/// it, counted back from its end (an interval too short for a whole beat stays at its start).
/// The tracker leaves out weak beats at the ends of a part it tracks at one tempo; a dance
/// would hold one pose through the gap, and a part that starts a new tempo starts it at its
/// gap. Training songs keep their gaps: no unit is cut there.
fn fill_gaps(beats: &[f64]) -> Vec<f64> {
    let intervals: Vec<f64> = beats.windows(2).map(|w| w[1] - w[0]).collect();
    let median = |values: &[f64]| -> Option<f64> {
        let mut sorted = values.to_vec();
        sorted.sort_by(f64::total_cmp);
        sorted.get(sorted.len() / 2).copied()
    };
    let mut out = Vec::with_capacity(beats.len());
    for (i, w) in beats.windows(2).enumerate() {
        out.push(w[0]);
        let before = &intervals[i.saturating_sub(GAP_NEIGHBOURS)..i];
        let after = &intervals[i + 1..(i + 1 + GAP_NEIGHBOURS).min(intervals.len())];
        let around: Vec<f64> = before.iter().chain(after).copied().collect();
        let (Some(usual), Some(next)) = (median(&around), median(after).or(median(before))) else {
            continue;
        };
        if intervals[i] > 1.5 * usual {
            let missing = (intervals[i] / next - 0.5).floor().max(0.0) as usize;
            out.extend((1..=missing).rev().map(|k| w[1] - k as f64 * next));
        }
    }
    out.extend(beats.last());
    out
}

/// Beats at each end of a song whose median period extends its grid to the song's ends.
const EDGE_BEATS: usize = 9;

fn median_period(beats: &[f64]) -> Option<f64> {
    let mut periods: Vec<f64> = beats
        .windows(2)
        .map(|w| w[1] - w[0])
        .filter(|p| (BEAT_PERIOD_RANGE.0..=BEAT_PERIOD_RANGE.1).contains(p))
        .collect();
    if periods.is_empty() {
        return None;
    }
    periods.sort_by(f64::total_cmp);
    Some(periods[periods.len() / 2])
}

/// Descriptor of every interval of `beats`: see [`describe_interval`].
fn describe_intervals(frames: &FrameFeatures, beats: &[f64]) -> Vec<[f32; MUSIC_DIM]> {
    beats
        .windows(2)
        .map(|w| describe_interval(frames, 0.0, w[0], w[1]))
        .collect()
}

/// Descriptor of the music from `start_s` to `end_s` of song time, `frames` starting at
/// `frames_start_s`: mean log energy of [`BANDS`] bands, mean and peak onset strength,
/// `log2(local tempo / 120 bpm)` with the interval as the beat.
pub(crate) fn describe_interval(
    frames: &FrameFeatures,
    frames_start_s: f64,
    start_s: f64,
    end_s: f64,
) -> [f32; MUSIC_DIM] {
    let count = frames.len().max(1);
    let index = |t: f64| ((t - frames_start_s).max(0.0) * frames.frame_rate).round() as usize;
    let lo = index(start_s).min(count - 1);
    let hi = index(end_s).clamp(lo + 1, count);
    let mut descriptor = [0.0f32; MUSIC_DIM];
    if !frames.is_empty() {
        let span = (hi - lo) as f32;
        for frame in lo..hi {
            let frame = frame.min(frames.len() - 1);
            for (band, value) in frames.timbre[frame].iter().enumerate() {
                descriptor[band] += value / span;
            }
            let strength = frames.mean_db[frame];
            descriptor[BANDS] += strength / span;
            descriptor[BANDS + 1] = descriptor[BANDS + 1].max(strength);
        }
    }
    descriptor[BANDS + 2] = tempo_descriptor(end_s - start_s);
    descriptor
}

/// The tempo part of a descriptor: `log2(local tempo / 120 bpm)` for a beat of `period_s`.
pub(crate) fn tempo_descriptor(period_s: f64) -> f32 {
    (60.0 / period_s.max(1e-3) / 120.0).log2() as f32
}

#[cfg(test)]
mod tests {
    use super::*;

    fn clicks(bpm: f64, seconds: f64, sr: u32) -> Vec<f32> {
        let mut signal = vec![0.0f32; (seconds * f64::from(sr)) as usize];
        let period = 60.0 / bpm;
        let mut t = 0.25;
        while t < seconds {
            let start = (t * f64::from(sr)) as usize;
            for (n, sample) in signal.iter_mut().skip(start).take(400).enumerate() {
                *sample = (n as f32 * 0.3).sin() * (-(n as f32) / 80.0).exp();
            }
            t += period;
        }
        signal
    }

    #[test]
    fn a_gap_is_filled_at_the_tempo_after_it() {
        // Beats every 0.5 s, a 2 s gap, then every 0.4 s: the gap gets 0.4 s beats counted
        // back from its end (4 of them; the first interval after 2.0 is also 0.4 s).
        let mut beats = vec![0.0, 0.5, 1.0, 1.5, 2.0];
        beats.extend((0..10).map(|k| 4.0 + 0.4 * k as f64));
        let filled = fill_gaps(&beats);
        let inserted: Vec<f64> = filled[5..9].to_vec();
        for (got, want) in inserted.iter().zip([2.4, 2.8, 3.2, 3.6]) {
            assert!((got - want).abs() < 1e-9, "{filled:?}");
        }
        assert_eq!(filled.len(), beats.len() + 4);
        // A steady grid, and one with a small wobble, are unchanged.
        let steady: Vec<f64> = (0..20).map(|k| 0.5 * k as f64).collect();
        assert_eq!(fill_gaps(&steady), steady);
        let mut wobble = steady.clone();
        wobble[7] += 0.2;
        assert_eq!(fill_gaps(&wobble), wobble);
        assert!(fill_gaps(&[]).is_empty() && fill_gaps(&[1.0]) == vec![1.0]);
    }

    #[test]
    fn a_click_track_gives_its_beats_and_covers_the_song() {
        let sr = 22_050;
        let song = analyse_song(&clicks(100.0, 20.0, sr), sr, true).unwrap();
        assert!((song.tempo_bpm - 100.0).abs() < 3.0, "{}", song.tempo_bpm);
        assert!(song.beats[0] <= 0.0 && *song.beats.last().unwrap() >= 20.0);
        assert_eq!(song.descriptors.len(), song.intervals());
        let periods: Vec<f64> = song.beats.windows(2).map(|w| w[1] - w[0]).collect();
        assert!(
            periods.iter().all(|p| (p - 0.6).abs() < 0.05),
            "{periods:?}"
        );
    }

    #[test]
    fn counting_at_half_and_double_tempo_keeps_the_bars() {
        let sr = 22_050;
        let mut song = analyse_song(&clicks(150.0, 20.0, sr), sr, true).unwrap();
        song.beats_per_bar = 3;
        song.downbeat_phase = 1;
        let downbeats = |s: &SongAnalysis| -> Vec<f64> {
            (0..s.beats.len())
                .filter(|&i| s.bar_position(i) == 0)
                .map(|i| s.beats[i])
                .collect()
        };
        let half = song.at_half_tempo();
        // Tracked beats jitter by an onset frame (23 ms); their pairs by two.
        assert!((half.median_period().unwrap() - 2.0 * song.median_period().unwrap()).abs() < 0.05);
        assert_eq!(half.descriptors.len(), half.intervals());
        // Every downbeat of the slower count was a beat of the original (downbeat 1 is kept).
        assert!(half.beats.iter().all(|b| song.beats.contains(b)));
        assert_eq!(
            half.beats[half.downbeat_phase],
            song.beats[song.downbeat_phase]
        );
        let double = song.at_double_tempo();
        assert_eq!(double.intervals(), 2 * song.intervals());
        assert!(
            (double.median_period().unwrap() - song.median_period().unwrap() / 2.0).abs() < 1e-9
        );
        assert!(downbeats(&song).iter().all(|d| double.beats.contains(d)));
        assert!(
            (double.descriptors[0][BANDS + 2] - song.descriptors[0][BANDS + 2] - 1.0).abs() < 1e-6
        );
    }

    #[test]
    fn silence_is_a_defined_song() {
        let song = analyse_song(&vec![0.0; 22_050 * 3], 22_050, true).unwrap();
        assert!(song.intervals() >= 1);
        assert!(song.descriptors.iter().flatten().all(|v| v.is_finite()));
    }
}
