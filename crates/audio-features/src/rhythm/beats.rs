//! Beats from the frame features: an onset function, its tempogram, the choice of the beat
//! level among the periodicities it shows, the local tempo over time, and a dynamic-programming
//! tracker that follows it.
//!
//! # Why this way
//! librosa's tracker (Ellis 2007, kept as [`crate::beat_track_librosa`]) takes the tempogram's
//! single best peak under a prior around 120 bpm and one broadband onset function. On the
//! beat test set ([`crate::synthetic`]) that fails three ways: a four-on-the-floor whose open
//! hi-hats sit on the off-beats is tracked on the off-beats (every beat 180° wrong); fast songs
//! (140-176 bpm) are tracked at half their tempo and slow ones (70 bpm) at double; a change of
//! tempo is missed. Its beats also come 46 ms (two frames) after the onsets (measured on the
//! test set and against madmom). So:
//! - the onset function weighs the three registers of the frame flux: the kick and bass (low)
//!   and the snare and chords (mid) mark the beat more than the hi-hats (high) do;
//! - the flux is of compressed, not logarithmic, power (see [`super::frames`]): in dB the faint
//!   low end of a hi-hat rises as much as a kick, and the off-beats won;
//! - the tempogram's strongest periodicities and their 2:1, 3:1 and 3:2 relatives are the
//!   candidate beat levels; each is tracked strictly at its period and scored in
//!   `level_score`: how much more onset its beats carry than the song does on average (an
//!   off-beat, 3:2 or double-time track has half its beats where the music has less), less how
//!   much of its beats' typical onset is found again half-way between them or at their thirds
//!   (a track at half the tempo, or at the bar, skips beats as strong as its own), under a
//!   broad prior around 120 bpm; the metre decides between octaves (see [`super::analyse_frames`]);
//! - the tempo is followed over time by a Viterbi path through the local tempograms, within a
//!   factor 1.45 of the chosen level, that costs little to drift and something to jump;
//! - the tracker's transition cost is measured against that local period, and against onset
//!   peaks scaled to 1, so that sparse drums and dense mixes bend the period alike.
//!
//! The weights were set on the even-numbered cases of the test set and checked on the odd
//! ones, on real music and on the shared ballroom songs (`tests/rhythm.rs`).

use realfft::RealFftPlanner;

use super::frames::FrameFeatures;

/// Beat periods considered, seconds (200 to 50 bpm).
pub const PERIOD_RANGE_S: (f64, f64) = (0.3, 1.2);
/// Centre of the beat-level prior, bpm, and its width in octaves.
const PRIOR_BPM: f64 = 120.0;
const PRIOR_OCTAVES: f64 = 1.2;
/// Weights of the low, mid and high registers in the onset function.
const REGISTER_WEIGHTS: [f32; 3] = [1.0, 1.0, 0.5];
/// Local tempogram windows, seconds.
const WINDOW_S: f64 = 8.0;
const WINDOW_HOP_S: f64 = 1.0;
/// The local tempo stays within this factor of the chosen beat level.
const LEVEL_SPAN: f64 = 1.45;
/// Steps of the local tempo grid, as a ratio.
const GRID_STEP: f64 = 1.01;
/// Cost of a change of local tempo, per unit of |ln ratio|, in units of tempogram value.
const TEMPO_CHANGE_COST: f64 = 4.0;
/// Tightness of the tracker: the cost of an interval `d` against the period `p` is
/// `TIGHTNESS * ln(d / p)^2`, against onset peaks of 1 (5 % off costs a quarter of a peak).
pub(crate) const TIGHTNESS: f64 = 100.0;
/// Tightness of the trial tracks that choose the beat level: stricter, so that a track at a
/// wrong period cannot bend onto the music's onsets.
const LEVEL_TIGHTNESS: f64 = 400.0;
/// Weight of the onsets between a trial track's beats against those at them.
const BETWEEN_WEIGHT: f64 = 0.5;
/// Weights of the low, mid and high registers in the choice of the beat level.
const LEVEL_WEIGHTS: [f64; 3] = [1.0, 1.0, 0.25];

/// The beat analysis of one song.
#[derive(Debug, Clone, PartialEq)]
pub struct BeatTrack {
    /// Beat times, seconds, increasing.
    pub times: Vec<f64>,
    /// The global tempo: 60 over the typical beat interval ([`typical_interval`]), bpm (0
    /// without beats).
    pub tempo_bpm: f64,
    /// The local beat period the tracker followed, per local window: `(centre s, period s)`.
    pub local_period: Vec<(f64, f64)>,
    /// The candidate beat levels and their scores `(period s, score)`, best first.
    pub candidates: Vec<(f64, f64)>,
    /// The mean tempogram of the onset function: its autocorrelation by lag in frames.
    pub autocorrelation: Vec<f64>,
    /// How clearly the onsets repeat at the chosen beat: the largest value of the mean
    /// tempogram at one to four of its periods (1 for a perfectly periodic onset function,
    /// about 0 for noise; a half-time groove repeats by the bar more than by the beat).
    pub pulse_clarity: f64,
}

/// The onset function the beats are tracked on: the register fluxes, each scaled to unit
/// standard deviation, weighted by [`REGISTER_WEIGHTS`], the result scaled so that its peaks
/// (the mean of its top 5 % of frames) are 1: the tracker's cost of bending its period is
/// then measured against a typical onset, whether the music is sparse drums or dense.
pub fn onset_function(frames: &FrameFeatures) -> Vec<f32> {
    let registers = [&frames.low, &frames.mid, &frames.high];
    let scales: Vec<f32> = registers
        .iter()
        .map(|r| 1.0 / std_dev(r).max(1e-6))
        .collect();
    let mut onset: Vec<f32> = (0..frames.len())
        .map(|t| {
            registers
                .iter()
                .zip(&scales)
                .zip(REGISTER_WEIGHTS)
                .map(|((r, &s), w)| r[t] * s * w)
                .sum()
        })
        .collect();
    let scale = 1.0 / peak_level(&onset).max(1e-6);
    onset.iter_mut().for_each(|v| *v *= scale);
    onset
}

/// The mean of the top 5 % of `values` (0 for none).
fn peak_level(values: &[f32]) -> f32 {
    let mut sorted = values.to_vec();
    sorted.sort_by(|a, b| b.total_cmp(a));
    let top = (sorted.len() / 20).max(1).min(sorted.len());
    sorted[..top].iter().sum::<f32>() / top.max(1) as f32
}

fn std_dev(values: &[f32]) -> f32 {
    let n = values.len().max(1) as f64;
    let mean = values.iter().map(|&v| f64::from(v)).sum::<f64>() / n;
    let var = values
        .iter()
        .map(|&v| (f64::from(v) - mean).powi(2))
        .sum::<f64>()
        / n;
    var.sqrt() as f32
}

/// Normalised autocorrelations of Hann-windowed [`WINDOW_S`] windows of `onset`, every
/// [`WINDOW_HOP_S`]: one row of `max_lag + 1` values per window (value 1 at lag 0), and the
/// centre frame of each window. A song shorter than a window gives one row over all of it.
pub struct Tempogram {
    /// Autocorrelation rows.
    pub rows: Vec<Vec<f64>>,
    /// Centre frame of each row's window.
    pub centres: Vec<usize>,
    /// Frames per second.
    pub frame_rate: f64,
}

impl Tempogram {
    /// The tempogram of `onset` at `frame_rate` frames a second, up to lags of `max_lag_s`.
    pub fn new(onset: &[f32], frame_rate: f64, max_lag_s: f64) -> Tempogram {
        let window = ((WINDOW_S * frame_rate) as usize).clamp(2, onset.len().max(2));
        let hop = ((WINDOW_HOP_S * frame_rate) as usize).max(1);
        let max_lag = ((max_lag_s * frame_rate) as usize).min(window - 1);
        let fft_len = (2 * window).next_power_of_two();
        let mut planner = RealFftPlanner::<f64>::new();
        let forward = planner.plan_fft_forward(fft_len);
        let inverse = planner.plan_fft_inverse(fft_len);
        let mut input = forward.make_input_vec();
        let mut spectrum = forward.make_output_vec();
        let mut output = inverse.make_output_vec();
        let hann: Vec<f64> = crate::spectrum::hann_periodic(window)
            .iter()
            .map(|&w| f64::from(w))
            .collect();
        let mut rows = Vec::new();
        let mut centres = Vec::new();
        let last_start = onset.len().saturating_sub(window);
        let mut start = 0;
        loop {
            input.fill(0.0);
            let part = &onset[start..(start + window).min(onset.len())];
            let mean = part.iter().map(|&v| f64::from(v)).sum::<f64>() / part.len().max(1) as f64;
            for ((slot, &v), &w) in input.iter_mut().zip(part).zip(&hann) {
                *slot = (f64::from(v) - mean) * w;
            }
            forward
                .process(&mut input, &mut spectrum)
                .expect("buffers made by the plan itself");
            for bin in spectrum.iter_mut() {
                *bin = bin.norm_sqr().into();
            }
            inverse
                .process(&mut spectrum, &mut output)
                .expect("buffers made by the plan itself");
            let zero = output[0];
            let row: Vec<f64> = if zero > 1e-12 {
                output[..=max_lag].iter().map(|&v| v / zero).collect()
            } else {
                vec![0.0; max_lag + 1]
            };
            rows.push(row);
            centres.push(start + part.len() / 2);
            if start >= last_start {
                break;
            }
            start = (start + hop).min(last_start);
        }
        Tempogram {
            rows,
            centres,
            frame_rate,
        }
    }

    /// The mean of all rows.
    pub fn mean(&self) -> Vec<f64> {
        let len = self.rows.first().map_or(0, Vec::len);
        let mut mean = vec![0.0; len];
        for row in &self.rows {
            mean.iter_mut().zip(row).for_each(|(m, v)| *m += v);
        }
        mean.iter_mut()
            .for_each(|m| *m /= self.rows.len().max(1) as f64);
        mean
    }
}

/// `row` at a fractional lag (linear interpolation; 0 beyond its end).
fn at_lag(row: &[f64], lag: f64) -> f64 {
    let i = lag.floor() as usize;
    if lag < 0.0 || i + 1 >= row.len() {
        return 0.0;
    }
    let f = lag - i as f64;
    row[i] * (1.0 - f) + row[i + 1] * f
}

/// The largest value of `row` within half a frame of `lag` (the true period falls between
/// frames).
pub(crate) fn peak_near(row: &[f64], lag: f64) -> f64 {
    at_lag(row, lag - 0.5)
        .max(at_lag(row, lag))
        .max(at_lag(row, lag + 0.5))
}

/// How strongly a row says "the beat repeats every `lag` frames": the autocorrelation at the
/// lag and, less, at twice the lag (a beat also repeats two beats on).
pub(crate) fn periodicity(row: &[f64], lag: f64) -> f64 {
    peak_near(row, lag) + 0.5 * peak_near(row, 2.0 * lag)
}

/// The beat levels a song could be counted at, and what tracking needs of it.
pub struct Levels {
    /// The onset function the beats are tracked on.
    pub onset: Vec<f32>,
    tempogram: Tempogram,
    mean: Vec<f64>,
    /// Candidate periods (frames) and their [`level_score`]s, best first.
    pub scored: Vec<(f64, f64)>,
    frame_rate: f64,
}

impl Levels {
    /// The candidate levels of the song with frame features `frames` (none for a song too
    /// short or silent).
    pub fn new(frames: &FrameFeatures) -> Levels {
        let rate = frames.frame_rate;
        let onset = onset_function(frames);
        let tempogram = Tempogram::new(&onset, rate, 2.0 * PERIOD_RANGE_S.1 + 0.1);
        let mean = tempogram.mean();
        let mut scored: Vec<(f64, f64)> = Vec::new();
        if onset.len() >= 4 && onset.iter().any(|&v| v > 0.0) {
            let registers = unit_registers(frames);
            scored = candidate_periods(&mean, rate)
                .iter()
                .map(|&lag| {
                    let beats = dynamic_programme(&onset, &vec![lag; onset.len()], LEVEL_TIGHTNESS);
                    (lag, level_score(&registers, &beats, lag, rate))
                })
                .collect();
            scored.sort_by(|a, b| b.1.total_cmp(&a.1));
        }
        Levels {
            onset,
            tempogram,
            mean,
            scored,
            frame_rate: rate,
        }
    }

    /// The best level and the candidates twice and half as fast (2:1 within 4 %) that score
    /// within `margin` of it: `(period in frames, score)`, the best first.
    pub fn best_and_octaves(&self, margin: f64) -> Vec<(f64, f64)> {
        let Some(&best) = self.scored.first() else {
            return Vec::new();
        };
        let mut out = vec![best];
        for &(lag, score) in &self.scored[1..] {
            let ratio = (lag / best.0).ln().abs();
            if (ratio - 2f64.ln()).abs() < 0.04 && score >= best.1 - margin {
                out.push((lag, score));
            }
        }
        out
    }

    /// The beats at the level of period `level` (frames): the local tempo followed within
    /// [`LEVEL_SPAN`] of it.
    pub fn track(&self, level: f64) -> BeatTrack {
        let rate = self.frame_rate;
        let local = local_periods(&self.tempogram, level);
        let per_frame = per_frame_period(&self.tempogram.centres, &local, self.onset.len());
        let beat_frames = dynamic_programme(&self.onset, &per_frame, TIGHTNESS);
        let times = off_the_frame_grid(&beat_frames, rate);
        let tempo_bpm = typical_interval(&times).map_or(0.0, |p| 60.0 / p);
        BeatTrack {
            times,
            tempo_bpm,
            local_period: self
                .tempogram
                .centres
                .iter()
                .zip(&local)
                .map(|(&c, &p)| (c as f64 / rate, p / rate))
                .collect(),
            candidates: self.scored.iter().map(|&(l, s)| (l / rate, s)).collect(),
            pulse_clarity: (1..=4)
                .map(|k| peak_near(&self.mean, k as f64 * level))
                .fold(f64::NEG_INFINITY, f64::max),
            autocorrelation: self.mean.clone(),
        }
    }
}

/// The beats of a song from its frame features, at its best-scoring level (no beats for a
/// song too short or silent).
pub fn track(frames: &FrameFeatures) -> BeatTrack {
    let levels = Levels::new(frames);
    match levels.scored.first() {
        Some(&(level, _)) => levels.track(level),
        None => BeatTrack {
            times: Vec::new(),
            tempo_bpm: 0.0,
            local_period: Vec::new(),
            candidates: Vec::new(),
            autocorrelation: levels.mean,
            pulse_clarity: 0.0,
        },
    }
}

/// Beat times from beat frames, off the frame grid: each moved towards the mean of the five
/// beats around it, by at most half a frame. The tracker's beats lie on the analysis frames
/// (23 ms apart), so at 140 bpm the intervals alternate between 18 and 19 frames, 2.7 % apart,
/// and a dance warped onto them would change speed every beat; a steady or gliding tempo is
/// linear in the beat index, so the mean of five is exactly where the beat should be, and the
/// half-frame bound keeps a sudden change of tempo where the frames put it.
fn off_the_frame_grid(frames: &[usize], rate: f64) -> Vec<f64> {
    let times: Vec<f64> = frames.iter().map(|&f| f as f64 / rate).collect();
    let half_frame = 0.5 / rate;
    (0..times.len())
        .map(|i| {
            if i < 2 || i + 2 >= times.len() {
                return times[i];
            }
            let mean = times[i - 2..=i + 2].iter().sum::<f64>() / 5.0;
            times[i] + (mean - times[i]).clamp(-half_frame, half_frame)
        })
        .collect()
}

/// The mean of the intervals between `times` that lie within 15 % of their median: the beat
/// period, finer than the frame grid the beats are on (`None` with fewer than two times).
pub fn typical_interval(times: &[f64]) -> Option<f64> {
    let median = median_interval(times)?;
    let near: Vec<f64> = times
        .windows(2)
        .map(|w| w[1] - w[0])
        .filter(|d| (d / median - 1.0).abs() <= 0.15)
        .collect();
    Some(near.iter().sum::<f64>() / near.len().max(1) as f64)
}

/// The median interval between `times`, or `None` with fewer than two.
pub fn median_interval(times: &[f64]) -> Option<f64> {
    let mut intervals: Vec<f64> = times.windows(2).map(|w| w[1] - w[0]).collect();
    if intervals.is_empty() {
        return None;
    }
    intervals.sort_by(f64::total_cmp);
    Some(intervals[intervals.len() / 2])
}

/// Candidate beat periods (frames): the highest peaks of the mean tempogram within
/// [`PERIOD_RANGE_S`] and their 2:1, 1:2, 3:2 and 2:3 relatives in the range, without
/// near-duplicates (4 %).
fn candidate_periods(mean: &[f64], rate: f64) -> Vec<f64> {
    let (lo, hi) = (PERIOD_RANGE_S.0 * rate, PERIOD_RANGE_S.1 * rate);
    let mut peaks: Vec<(f64, f64)> = (1..mean.len().saturating_sub(1))
        .filter(|&l| mean[l] > mean[l - 1] && mean[l] >= mean[l + 1] && mean[l] > 0.0)
        .map(|l| {
            // Parabolic interpolation of the peak.
            let (a, b, c) = (mean[l - 1], mean[l], mean[l + 1]);
            let denominator = a - 2.0 * b + c;
            let shift = if denominator.abs() > 1e-12 {
                (0.5 * (a - c) / denominator).clamp(-0.5, 0.5)
            } else {
                0.0
            };
            (l as f64 + shift, b)
        })
        .filter(|&(lag, _)| lag >= lo / 3.0 && lag <= 3.0 * hi)
        .collect();
    peaks.sort_by(|a, b| b.1.total_cmp(&a.1));
    // Only periods in a metrical relation (2:1, 3:1, 4:1, 3:2 and their inverses) to the
    // strongest periodicity count: a song of eighth notes also repeats after five of them,
    // which is no beat.
    let strongest = peaks.first().map_or(0.0, |p| p.0);
    let metrical = |lag: f64| {
        [1.0, 2.0, 3.0, 4.0, 1.5, 6.0, 8.0]
            .iter()
            .flat_map(|&r| [r, 1.0 / r])
            .any(|r| (lag / (strongest * r)).ln().abs() < 0.03)
    };
    peaks.retain(|p| metrical(p.0));
    let mut out: Vec<f64> = Vec::new();
    let mut add = |lag: f64| {
        if (lo..=hi).contains(&lag) && out.iter().all(|&o| (lag / o).ln().abs() > 0.04) {
            out.push(lag);
        }
    };
    for &(lag, _) in peaks.iter().take(5) {
        for ratio in [1.0, 2.0, 0.5, 1.5, 2.0 / 3.0, 3.0, 1.0 / 3.0] {
            add(lag * ratio);
        }
    }
    out
}

/// How well a beat track at period `lag` (frames) stands for the music's beat, judged in each
/// register of the frame flux (`registers`: low, mid, high, each at unit std), the registers
/// weighted by [`LEVEL_WEIGHTS`] (hi-hats mark subdivisions more than beats):
/// - **salience**: the mean onset at its beats over the register's mean: a track on the
///   off-beats, at 3:2 or at double time has half its beats or more where the music has less;
/// - **nothing skipped**: how much of the typical (median) onset at its beats is also found,
///   typically, half-way between them or at their thirds: a track at half the tempo, or at
///   the bar, has the other beats' kicks and snares there every time, while a syncopated kick
///   now and then leaves the median at zero and hi-hats between beats weigh little;
/// - plus the log prior of its tempo.
fn level_score(registers: &[Vec<f32>; 3], beats: &[usize], lag: f64, rate: f64) -> f64 {
    if beats.len() < 4 {
        return f64::NEG_INFINITY;
    }
    let near = |r: &[f32], f: f64| -> f32 {
        let f = f.round().max(0.0) as usize;
        let lo = f.saturating_sub(1);
        let hi = (f + 2).min(r.len());
        r[lo.min(hi)..hi].iter().fold(0.0f32, |m, &v| m.max(v))
    };
    let median =
        |mut values: Vec<f32>| f64::from(crate::median::median(&mut values).unwrap_or(0.0));
    let (first, last) = (beats[0], beats[beats.len() - 1]);
    let total_weight: f64 = LEVEL_WEIGHTS.iter().sum();
    let mut salience = 0.0;
    let (mut shared_halves, mut shared_thirds, mut typical) = (0.0, 0.0, 0.0);
    for (register, weight) in registers.iter().zip(LEVEL_WEIGHTS) {
        let span = &register[first..=last];
        let overall = span.iter().map(|&v| f64::from(v)).sum::<f64>() / span.len() as f64;
        let at: Vec<f32> = beats.iter().map(|&b| near(register, b as f64)).collect();
        let on = at.iter().map(|&v| f64::from(v)).sum::<f64>() / at.len() as f64;
        salience += weight * (on.max(1e-9) / overall.max(1e-9)).ln() / total_weight;
        let typical_on = median(at);
        let between = |parts: &[f64]| -> f64 {
            median(
                beats
                    .windows(2)
                    .map(|w| {
                        let (a, b) = (w[0] as f64, w[1] as f64);
                        parts
                            .iter()
                            .map(|p| near(register, a + p * (b - a)))
                            .fold(0.0, f32::max)
                    })
                    .collect(),
            )
        };
        shared_halves += weight * between(&[0.5]).min(typical_on);
        shared_thirds += weight * between(&[1.0 / 3.0, 2.0 / 3.0]).min(typical_on);
        typical += weight * typical_on;
    }
    let skipped = if typical > 1e-9 {
        shared_halves.max(shared_thirds) / typical
    } else {
        0.0
    };
    let bpm = 60.0 * rate / lag;
    let prior = -0.5 * ((bpm / PRIOR_BPM).log2() / PRIOR_OCTAVES).powi(2);
    salience - BETWEEN_WEIGHT * skipped + prior
}

/// The register fluxes at unit standard deviation: low, mid, high.
fn unit_registers(frames: &FrameFeatures) -> [Vec<f32>; 3] {
    [&frames.low, &frames.mid, &frames.high].map(|r| {
        let scale = 1.0 / std_dev(r).max(1e-6);
        r.iter().map(|&v| v * scale).collect()
    })
}

/// The local beat period (frames) of every tempogram row: a Viterbi path over a log grid of
/// periods within [`LEVEL_SPAN`] of `level`, each row scored by its [`periodicity`], changes
/// costing [`TEMPO_CHANGE_COST`] per unit of |ln ratio|.
fn local_periods(tempogram: &Tempogram, level: f64) -> Vec<f64> {
    let steps = (LEVEL_SPAN.ln() / GRID_STEP.ln()).round() as i64;
    let grid: Vec<f64> = (-steps..=steps)
        .map(|k| level * GRID_STEP.powi(k as i32))
        .collect();
    let n = grid.len();
    let step_cost = TEMPO_CHANGE_COST * GRID_STEP.ln();
    // The centre of the grid is the level the whole song chose: a small pull towards it keeps
    // rows without a clear beat there.
    let centre = steps as usize;
    let emission = |row: &[f64], k: usize| -> f64 {
        periodicity(row, grid[k]) - 0.02 * (k as f64 - centre as f64).abs() * GRID_STEP.ln()
    };
    let mut score: Vec<f64> = (0..n).map(|k| emission(&tempogram.rows[0], k)).collect();
    let mut back: Vec<Vec<u16>> = Vec::with_capacity(tempogram.rows.len());
    back.push(vec![0; n]);
    for row in &tempogram.rows[1..] {
        // With a cost linear in the grid distance, the best predecessor of every state is
        // found by two sweeps (a distance transform).
        let mut best = score.clone();
        let mut from: Vec<u16> = (0..n as u16).collect();
        for k in 1..n {
            if best[k - 1] - step_cost > best[k] {
                best[k] = best[k - 1] - step_cost;
                from[k] = from[k - 1];
            }
        }
        for k in (0..n - 1).rev() {
            if best[k + 1] - step_cost > best[k] {
                best[k] = best[k + 1] - step_cost;
                from[k] = from[k + 1];
            }
        }
        score = (0..n).map(|k| best[k] + emission(row, k)).collect();
        back.push(from);
    }
    let mut k = (0..n)
        .max_by(|&a, &b| score[a].total_cmp(&score[b]))
        .unwrap_or(centre);
    let mut path = vec![0.0; tempogram.rows.len()];
    for w in (0..tempogram.rows.len()).rev() {
        path[w] = grid[k];
        k = back[w][k] as usize;
    }
    path
}

/// The local period of every frame, interpolated between the tempogram rows' centres.
fn per_frame_period(centres: &[usize], periods: &[f64], frames: usize) -> Vec<f64> {
    (0..frames)
        .map(|t| {
            let i = centres.partition_point(|&c| c <= t);
            if i == 0 {
                periods[0]
            } else if i >= centres.len() {
                periods[centres.len() - 1]
            } else {
                let (a, b) = (centres[i - 1], centres[i]);
                let f = (t - a) as f64 / (b - a).max(1) as f64;
                periods[i - 1] * (1.0 - f) + periods[i] * f
            }
        })
        .collect()
}

/// Ellis's dynamic programme with a period per frame ([`best_path`]), weak beats at the ends
/// (under half the mean onset at beats) trimmed.
fn dynamic_programme(onset: &[f32], period: &[f64], tightness: f64) -> Vec<usize> {
    let mut beats = best_path(onset, period, tightness);
    trim_weak_ends(onset, &mut beats);
    beats
}

/// Ellis's dynamic programme with a period per frame: the best sequence of beats (frames,
/// increasing), each scoring its onset value, each interval `d` costing
/// `tightness * ln(d / period)^2`. Through a quiet stretch it keeps counting at the period
/// (the online tracker relies on it); nothing is trimmed. `period` has one value per frame of
/// `onset`.
pub(crate) fn best_path(onset: &[f32], period: &[f64], tightness: f64) -> Vec<usize> {
    let n = onset.len().min(period.len());
    if n == 0 {
        return Vec::new();
    }
    let mut cumulative = vec![0.0f64; n];
    let mut backlink = vec![usize::MAX; n];
    for t in 0..n {
        let p = period[t].max(1.0);
        // Predecessors from two periods to half a period back.
        let nearest = (0.5 * p).round().max(1.0) as usize;
        let farthest = (2.0 * p).round() as usize;
        let mut best = (0.0f64, usize::MAX);
        if t >= nearest {
            let from = t.saturating_sub(farthest);
            for (s, &score) in cumulative
                .iter()
                .enumerate()
                .take(t - nearest + 1)
                .skip(from)
            {
                let d = (t - s) as f64;
                let value = score - tightness * (d / p).ln().powi(2);
                if best.1 == usize::MAX || value > best.0 {
                    best = (value, s);
                }
            }
        }
        // A first beat needs no predecessor: starting fresh scores 0 before it.
        let (carried, link) = if best.1 != usize::MAX && best.0 > 0.0 {
            best
        } else {
            (0.0, usize::MAX)
        };
        cumulative[t] = f64::from(onset[t]) + carried;
        backlink[t] = link;
    }
    // The last beat: the best cumulative score among the frames within one period of the end
    // that are local maxima of it.
    let tail = (period[n - 1].round() as usize).clamp(1, n);
    let Some(mut t) = (n - tail..n).max_by(|&a, &b| cumulative[a].total_cmp(&cumulative[b])) else {
        return Vec::new();
    };
    let mut beats = vec![t];
    while backlink[t] != usize::MAX {
        t = backlink[t];
        beats.push(t);
    }
    beats.reverse();
    beats
}

/// Drops beats at either end whose onset is under half the mean onset at the beats (librosa
/// trims the same way: the tracker keeps counting through a fade).
fn trim_weak_ends(onset: &[f32], beats: &mut Vec<usize>) {
    if beats.is_empty() {
        return;
    }
    let mean = beats.iter().map(|&b| f64::from(onset[b])).sum::<f64>() / beats.len() as f64;
    let strong = |b: &usize| f64::from(onset[*b]) >= 0.5 * mean;
    let first = beats.iter().position(strong).unwrap_or(beats.len());
    let last = beats.iter().rposition(strong).map_or(0, |i| i + 1);
    if first >= last {
        beats.clear();
    } else {
        beats.truncate(last);
        beats.drain(..first);
    }
}
