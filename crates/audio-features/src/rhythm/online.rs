//! Beats while the music plays: a tracker fed audio blocks of any size that says which beats it
//! has decided, the current tempo, how sure it is, and when the next beat will fall (what a
//! live dancer needs to time the next motion unit).
//!
//! It is the offline analysis ([`super::analyse_rhythm`]) run on a sliding window, its parts
//! shared rather than copied:
//! - [`FrameAnalyser`] turns the samples into frame features as they come; only the last
//!   [`HISTORY_S`] seconds of them are kept (the memory stays flat however long the input);
//! - every [`LEVEL_EVERY_S`] the window is analysed by [`super::analyse_frames`]: the beat
//!   level (which octave of the tempo a listener counts, judged with the bars as offline) and
//!   how clearly the music pulses. A level an octave away from the one followed must win
//!   [`OCTAVE_CONFIRMATIONS`] analyses in a row, and clearly, before the tracker switches to
//!   it; one in another relation (3:2, 4:3: often a rhythm's figure) [`OTHER_CONFIRMATIONS`];
//! - every [`REFINE_EVERY_S`] the period is refined within [`REFINE_SPAN`] of the level, on the
//!   autocorrelation of the last [`LOCAL_WINDOW_S`] seconds of the onset function, with small
//!   costs for moving and for leaving the level: so a change of tempo is followed in a few
//!   beats, not a window (a jump also re-times the frames since the change);
//! - at every frame, Ellis's dynamic programme ([`super::beats`]) runs over the last
//!   [`TRACK_WINDOW_S`] seconds with the period each frame had when it came, the beats already
//!   given out weighted up (the phase stays locked unless the music clearly moves it); the
//!   beats of its best path that lie [`DECISION_LAG_S`] or more in the past are decided and
//!   given out, once each. Through a quiet bar the programme keeps counting at the period.
//!
//! ```
//! use audio_features::rhythm::OnlineBeatTracker;
//! use audio_features::synthetic::{Groove, SongSpec, synthesize};
//! let song = synthesize(&SongSpec::steady(Groove::Backbeat, 120.0, 12.0), 22_050);
//! let mut tracker = OnlineBeatTracker::new(song.sample_rate);
//! let mut beats = Vec::new();
//! // A live input: blocks of 256 samples (11.6 ms).
//! for block in song.samples.chunks(256) {
//!     beats.extend(tracker.push(block));
//! }
//! assert!((tracker.tempo_bpm() - 120.0).abs() < 3.0);
//! // Every beat given out from 4 s on is within 70 ms of a true one.
//! let near_a_true_beat = |t: f64| song.beats.iter().any(|b| (b - t).abs() <= 0.07);
//! assert!(beats.iter().filter(|&&t| t >= 4.0).all(|&t| near_a_true_beat(t)));
//! // The next beat is predicted after the audio heard, within a period of it.
//! let next = tracker.next_beat().unwrap();
//! assert!(next > tracker.time_s() && next <= tracker.time_s() + 0.5 + 1e-9);
//! ```
//!
//! The constants were set on synthetic cases (backbeat, four-on-the-floor and waltz at 80 to
//! 160 bpm, their tempo-change and quiet-bar forms) and on the shared songs `DANCE_C_2`,
//! `DANCE_R_4` and `DANCE_W_1`; `tests/online_beats.rs` checks them on other tempi, grooves
//! and seeds, on the other shared songs and on real music that was not looked at before.

use super::analyse_frames;
use super::beats::{self, Tempogram};
use super::frames::{FrameAnalyser, FrameFeatures};
use std::collections::VecDeque;

/// Seconds of frame features kept: the window of the level analysis.
pub const HISTORY_S: f64 = 8.0;
/// No tempo is read from less than this, seconds.
const MIN_HISTORY_S: f64 = 1.5;
/// Seconds between analyses of the beat level.
pub const LEVEL_EVERY_S: f64 = 1.0;
/// Seconds between analyses of the beat level while the window fills (the first
/// [`HISTORY_S`]): the first seconds decide when the tracker locks.
const WARM_UP_LEVEL_EVERY_S: f64 = 0.5;
/// Analyses in a row a level an octave (or more) away must win before the tracker counts it,
/// but for the first level read (one is enough then: in two seconds a slow song has only
/// three beats, and its double tempo is often read instead).
pub const OCTAVE_CONFIRMATIONS: usize = 2;
/// Analyses in a row that a level in another relation (3:2, 4:3) to the one followed must win.
pub const OTHER_CONFIRMATIONS: usize = 4;
/// A level an octave away from the one followed challenges it only when the window's analysis
/// scores it this much better (in the units of the offline level score).
const KEEP_MARGIN: f64 = 0.3;
/// Analyses in a row that find no beat before the tracker stops counting.
const MISSES_BEFORE_LOSING: usize = 3;
/// Level analyses before the tracker counts in any metre ...
pub const METRE_VOTES: usize = 4;
/// Each level analysis adds its metre confidence to its metre's evidence, and all evidence
/// fades by this factor an analysis (a half-life of 23 analyses). These three were chosen on
/// the shared data's training songs (the waltzes counted in three for 86 % of their time, the
/// songs in four in four for 99.9 %; a metre heard by 4 analyses in a row: 81 % and 100 %) ...
const METRE_MEMORY: f64 = 0.97;
/// ... and a metre is counted in when its evidence is this many times any other's.
const METRE_LEAD: f64 = 1.5;
/// The least evidence (summed metre confidences, each in `[0, 1)`) a metre is counted on.
const METRE_EVIDENCE: f64 = 1.5;
/// Seconds between refinements of the period.
pub const REFINE_EVERY_S: f64 = 0.25;
/// The refined period stays within this factor of the level.
pub const REFINE_SPAN: f64 = 1.3;
/// Seconds of onset function the period is refined on.
pub const LOCAL_WINDOW_S: f64 = 3.0;
/// Cost of moving the period at a refinement, per unit of |ln ratio|, in units of
/// autocorrelation (a 5 % move costs 0.03: a clearer periodicity wins it at once). It stops
/// growing at a [`JUMP`]: a change of tempo costs what a large drift costs, so that it is
/// followed as soon as the last seconds say so. On five training songs with their second part
/// at 0.8x and 1.25x the tempo, the live dance kept to the new beat after 1.6 bars on average,
/// against 1.9 with the cost growing on; the agreement with the offline beats on the shared
/// songs moved from a median F of 0.928 to 0.923 (worst 0.464 to 0.512).
const PERIOD_MOVE_COST: f64 = 1.5;
/// Cost of a period away from the level, per unit of |ln ratio|: the level analysis of the
/// whole window vouches for it, the last seconds alone can mislead (a rumba's 3 + 3 + 2 repeats
/// after 4/3 of a beat).
const LEVEL_PULL: f64 = 1.0;
/// A refined period this far from the last one is a change of tempo, not a drift ...
const JUMP: f64 = 1.08;
/// ... heard over this many seconds already, seconds.
const JUMP_HEARD_S: f64 = 2.0;
/// Frames whose onset is under this (against onset peaks of 1) are quiet.
const QUIET_ONSET: f32 = 0.02;
/// A quiet run longer than this many periods is a break: the period is not refined over it.
const QUIET_PERIODS: f64 = 1.5;
/// Steps of the refinement grid, as a ratio.
const GRID_STEP: f64 = 1.005;
/// Seconds of onset function the beats are tracked on.
pub const TRACK_WINDOW_S: f64 = 6.0;
/// How far behind the newest frame a beat must lie to be decided, seconds. The frame itself
/// comes 46 ms after its centre (half an FFT window), so a beat is given out about a quarter
/// of a second after it sounded; [`OnlineBeatTracker::next_beat`] is the look ahead.
pub const DECISION_LAG_S: f64 = 0.2;
/// Onset added at the frames of the beats already given out, against onset peaks of 1.
const ANCHOR: f32 = 0.5;

/// A beat tracker fed the audio as it plays; see the [module](self).
pub struct OnlineBeatTracker {
    analyser: FrameAnalyser,
    frame_rate: f64,
    sample_rate: u32,
    /// Samples pushed so far.
    samples_seen: u64,
    /// The last frames' features, at most [`HISTORY_S`] (and a second of slack) of them.
    recent: FrameFeatures,
    /// The period (frames) in force when each frame of `recent` came (0 before any).
    recent_period: VecDeque<f64>,
    /// The index, from the song's start, of `recent`'s first frame.
    first_frame: usize,
    /// The beat level followed, frames a beat.
    level: Option<f64>,
    /// Whether `level` is the first one read (since the start, or since the beat was lost).
    provisional: bool,
    /// The period followed, frames a beat (within [`REFINE_SPAN`] of `level`).
    period: Option<f64>,
    /// A level an octave away from `level` and the analyses in a row it has won.
    challenger: Option<(f64, usize)>,
    /// Level analyses in a row that found no beat.
    misses: usize,
    /// How clearly the window pulses at the level, in `[0, 1]`.
    confidence: f64,
    /// Level analyses so far, the fading evidence for 2, 3 and 4 beats a bar, and the metre
    /// counted in.
    metre_votes: usize,
    metre_evidence: [f64; 3],
    metre: Option<usize>,
    frames_to_level: usize,
    frames_to_refine: usize,
    /// Beats given out that are still in the window: `(frame, time s)`.
    given: VecDeque<(usize, f64)>,
    /// The newest beat of the tracker's best path (given out or not), frames.
    path_end: Option<usize>,
}

impl OnlineBeatTracker {
    /// A tracker for mono samples at `sample_rate` Hz (at least 1).
    pub fn new(sample_rate: u32) -> OnlineBeatTracker {
        let analyser = FrameAnalyser::new(sample_rate);
        let frame_rate = f64::from(analyser.sample_rate()) / analyser.hop() as f64;
        OnlineBeatTracker {
            frame_rate,
            sample_rate: analyser.sample_rate(),
            analyser,
            samples_seen: 0,
            recent: FrameFeatures {
                frame_rate,
                ..FrameFeatures::default()
            },
            recent_period: VecDeque::new(),
            first_frame: 0,
            level: None,
            provisional: true,
            period: None,
            challenger: None,
            misses: 0,
            confidence: 0.0,
            metre_votes: 0,
            metre_evidence: [0.0; 3],
            metre: None,
            frames_to_level: frames_in(MIN_HISTORY_S, frame_rate),
            frames_to_refine: 0,
            given: VecDeque::new(),
            path_end: None,
        }
    }

    /// Takes the next `samples` (any number, none included) and returns the beats decided on
    /// the way, seconds from the start of the input, increasing (and later than any given out
    /// before). Samples that are NaN or infinite count as silence. The beats of the first
    /// seconds come together, once the tempo is known.
    pub fn push(&mut self, samples: &[f32]) -> Vec<f64> {
        self.samples_seen += samples.len() as u64;
        if samples.iter().all(|s| s.is_finite()) {
            self.analyser.push(samples);
        } else {
            let cleaned: Vec<f32> = samples
                .iter()
                .map(|&s| if s.is_finite() { s } else { 0.0 })
                .collect();
            self.analyser.push(&cleaned);
        }
        let frames = self.analyser.take_frames();
        let mut decided = Vec::new();
        // Frame by frame, so that the beats do not depend on how the input was cut in blocks.
        for t in 0..frames.len() {
            self.recent.push_frame_of(&frames, t);
            self.recent_period.push_back(self.period.unwrap_or(0.0));
            self.forget_the_oldest();
            self.on_frame(&mut decided);
        }
        decided
    }

    /// The tempo followed, bpm; 0 while none is (at the start, in silence, in noise).
    pub fn tempo_bpm(&self) -> f64 {
        self.period.map_or(0.0, |p| 60.0 * self.frame_rate / p)
    }

    /// Beats a bar (2, 3 or 4) that the level analyses so far hear most clearly; `None` until
    /// one leads.
    pub fn beats_per_bar(&self) -> Option<usize> {
        self.metre
    }

    /// How clearly the last seconds pulse at the tempo followed, in `[0, 1]` (the pulse clarity
    /// of the offline analysis on the window); 0 while no tempo is followed.
    pub fn confidence(&self) -> f64 {
        if self.period.is_some() {
            self.confidence
        } else {
            0.0
        }
    }

    /// Bytes the tracker holds for its history (the frame features and periods of the last
    /// [`HISTORY_S`] and a second, the beats given out within it): bounded, however long the
    /// input.
    pub fn heap_bytes(&self) -> usize {
        self.recent.heap_bytes()
            + self.recent_period.len() * std::mem::size_of::<f64>()
            + self.given.len() * std::mem::size_of::<(usize, f64)>()
    }

    /// Seconds of input pushed so far.
    pub fn time_s(&self) -> f64 {
        self.samples_seen as f64 / f64::from(self.sample_rate)
    }

    /// The predicted time of the next beat after [`OnlineBeatTracker::time_s`], seconds: the
    /// newest beat of the tracker's path, a whole number of periods on. `None` while no tempo
    /// is followed.
    pub fn next_beat(&self) -> Option<f64> {
        let period = self.period? / self.frame_rate;
        let last = self.path_end? as f64 / self.frame_rate;
        let now = self.time_s();
        let periods = ((now - last) / period).floor().max(0.0) + 1.0;
        let mut next = last + periods * period;
        if next <= now {
            next += period;
        }
        Some(next)
    }

    /// The features of the last seconds heard (at most [`HISTORY_S`] and a second), and the
    /// song time of their first frame, seconds: what the music sounds like now.
    pub fn recent_frames(&self) -> (&FrameFeatures, f64) {
        (&self.recent, self.first_frame as f64 / self.frame_rate)
    }

    /// Frames seen so far (the index of the next one).
    fn frames_seen(&self) -> usize {
        self.first_frame + self.recent.len()
    }

    /// Whether the window is still filling.
    fn warming_up(&self) -> bool {
        self.frames_seen() < frames_in(HISTORY_S, self.frame_rate)
    }

    /// Keeps [`HISTORY_S`] of frames, dropping a second's worth at a time.
    fn forget_the_oldest(&mut self) {
        let keep = frames_in(HISTORY_S, self.frame_rate);
        let slack = frames_in(1.0, self.frame_rate);
        if self.recent.len() > keep + slack {
            let drop = self.recent.len() - keep;
            self.recent.drop_front(drop);
            self.recent_period.drain(..drop);
            self.first_frame += drop;
            while self
                .given
                .front()
                .is_some_and(|&(f, _)| f < self.first_frame)
            {
                self.given.pop_front();
            }
        }
    }

    fn on_frame(&mut self, decided: &mut Vec<f64>) {
        self.frames_to_level = self.frames_to_level.saturating_sub(1);
        if self.frames_to_level == 0 {
            let every = if self.warming_up() {
                WARM_UP_LEVEL_EVERY_S
            } else {
                LEVEL_EVERY_S
            };
            self.frames_to_level = frames_in(every, self.frame_rate);
            self.choose_level();
        }
        self.frames_to_refine = self.frames_to_refine.saturating_sub(1);
        if self.frames_to_refine == 0 && self.level.is_some() {
            self.frames_to_refine = frames_in(REFINE_EVERY_S, self.frame_rate);
            self.refine_period();
        }
        if self.period.is_some() {
            self.track(decided);
        }
    }

    /// The beat level of the window, by the offline analysis; an octave jump only when it is
    /// confirmed, the tempo dropped after analyses that find no beat.
    fn choose_level(&mut self) {
        let duration = self.recent.len() as f64 / self.frame_rate;
        let analysis = analyse_frames(self.recent.clone(), duration);
        let track = &analysis.track;
        if analysis.rhythm.beats.is_empty() || track.tempo_bpm <= 0.0 {
            self.misses += 1;
            if self.misses >= MISSES_BEFORE_LOSING {
                self.level = None;
                self.period = None;
                self.challenger = None;
                self.confidence = 0.0;
            }
            return;
        }
        self.misses = 0;
        self.confidence = track.pulse_clarity.clamp(0.0, 1.0);
        self.vote_metre(&analysis.rhythm);
        let found = 60.0 * self.frame_rate / track.tempo_bpm;
        let Some(level) = self.level else {
            self.switch_to(found);
            return;
        };
        // A drift: the level follows at once. Anything more is measured against the level, not
        // the period: the period can wander, a few per cent at a time, onto a rhythm's figure
        // that the window's analysis then confirms.
        if (found / level).ln().abs() <= JUMP.ln() {
            self.level = Some(found);
            self.challenger = None;
            return;
        }
        // The level followed stays while the window's analysis scores it nearly as well as
        // the one it chose (a window of 8 s can tip either way where a song has two plausible
        // levels; the whole song would not).
        let score_near = |period_frames: f64| {
            track
                .candidates
                .iter()
                .filter(|c| (c.0 * self.frame_rate / period_frames).ln().abs() < 0.05)
                .map(|c| c.1)
                .fold(f64::NEG_INFINITY, f64::max)
        };
        if score_near(level) >= score_near(found) - KEEP_MARGIN {
            self.challenger = None;
            return;
        }
        let wins = match self.challenger {
            Some((challenger, wins)) if (found / challenger).ln().abs() < 0.05 => wins + 1,
            _ => 1,
        };
        // Octaves (2:1, 4:1) are the usual ambiguity of a beat level, settled by the bars; a
        // 3:2 or 4:3 reading is usually a rhythm's figure (a rumba's 3 + 3 + 2) and needs more,
        // and so does a change of tempo (the period follows it meanwhile).
        let octaves = (found / level).log2();
        let needed = if (octaves - octaves.round()).abs() < 0.07 {
            OCTAVE_CONFIRMATIONS
        } else {
            OTHER_CONFIRMATIONS
        };
        if wins >= needed || self.provisional {
            self.switch_to(found);
        } else {
            self.challenger = Some((found, wins));
        }
    }

    /// Adds the window's metre, weighted by its confidence, to the fading evidence, and counts
    /// in the metre whose evidence leads by [`METRE_LEAD`] (a window of 8 s tips either way
    /// more often than a whole song: one analysis decides nothing).
    fn vote_metre(&mut self, rhythm: &super::Rhythm) {
        for score in &mut self.metre_evidence {
            *score *= METRE_MEMORY;
        }
        if rhythm.beats.len() >= 8 && (2..=4).contains(&rhythm.beats_per_bar) {
            self.metre_evidence[rhythm.beats_per_bar - 2] += rhythm.metre_confidence;
        }
        self.metre_votes += 1;
        let best = (2..=4)
            .max_by(|&a, &b| self.metre_evidence[a - 2].total_cmp(&self.metre_evidence[b - 2]))
            .expect("three metres");
        let lead = self.metre_evidence[best - 2];
        let against = |m: usize| self.metre_evidence[m - 2];
        let decided = match self.metre {
            None => {
                self.metre_votes >= METRE_VOTES
                    && (2..=4).all(|m| m == best || lead >= METRE_LEAD * against(m))
            }
            Some(now) => best != now && lead >= METRE_LEAD * against(now),
        };
        if decided && lead >= METRE_EVIDENCE {
            self.metre = Some(best);
        }
    }

    /// Counts at `level` from now on: the frames in the window are tracked at it too (the
    /// previous level's period would pull the programme back to it).
    fn switch_to(&mut self, level: f64) {
        self.provisional = self.level.is_none();
        self.level = Some(level);
        self.period = Some(level);
        self.challenger = None;
        self.recent_period.iter_mut().for_each(|p| *p = level);
        self.frames_to_refine = 0;
    }

    /// The period within [`REFINE_SPAN`] of the level that the last [`LOCAL_WINDOW_S`] repeat
    /// at most clearly, less the cost of moving from the current one.
    fn refine_period(&mut self) {
        let (Some(level), Some(current)) = (self.level, self.period) else {
            return;
        };
        let window = frames_in(LOCAL_WINDOW_S, self.frame_rate);
        let onset = beats::onset_function(&self.recent.registers_tail(window));
        if onset.len() < 4 || onset.iter().all(|&v| v <= 0.0) {
            return;
        }
        // A stretch without onsets (a quiet bar, a break) says nothing of the period, and its
        // edges make the autocorrelation peak where no beat is: the period is kept.
        if longest_run(&onset, |v| v < QUIET_ONSET) as f64 > QUIET_PERIODS * current {
            return;
        }
        let max_lag_s = 2.0 * REFINE_SPAN * level / self.frame_rate + 0.1;
        let tempogram = Tempogram::new(&onset, self.frame_rate, max_lag_s);
        let Some(row) = tempogram.rows.last() else {
            return;
        };
        if row.iter().all(|&v| v == 0.0) {
            return;
        }
        let steps = (REFINE_SPAN.ln() / GRID_STEP.ln()).round() as i32;
        let score = |p: f64| {
            beats::periodicity(row, p)
                - PERIOD_MOVE_COST * (p / current).ln().abs().min(JUMP.ln())
                - LEVEL_PULL * (p / level).ln().abs()
        };
        let best = (-steps..=steps)
            .map(|k| level * GRID_STEP.powi(k))
            .max_by(|&a, &b| score(a).total_cmp(&score(b)))
            .unwrap_or(current);
        let jump = (best / current).ln().abs() > JUMP.ln();
        self.period = Some(best);
        // A jump (a change of tempo, not a drift) was heard over the last seconds already:
        // those frames are tracked at the new period too, so that the beats since the change
        // find their phase at once rather than bend to it over several beats.
        let since = if jump {
            frames_in(JUMP_HEARD_S, self.frame_rate)
        } else {
            1
        };
        let n = self.recent_period.len();
        self.recent_period
            .range_mut(n.saturating_sub(since)..)
            .for_each(|p| *p = best);
    }

    /// Runs the dynamic programme over the last [`TRACK_WINDOW_S`] and gives out the beats of
    /// its path that are old enough.
    fn track(&mut self, decided: &mut Vec<f64>) {
        let window = frames_in(TRACK_WINDOW_S, self.frame_rate).min(self.recent.len());
        let start = self.recent.len() - window;
        let offset = self.first_frame + start;
        let mut onset = beats::onset_function(&self.recent.registers_tail(window));
        for &(frame, _) in &self.given {
            if let Some(v) = frame.checked_sub(offset).and_then(|i| onset.get_mut(i)) {
                *v += ANCHOR;
            }
        }
        let periods: Vec<f64> = self
            .recent_period
            .range(start..)
            .map(|&p| {
                if p > 0.0 {
                    p
                } else {
                    self.period.unwrap_or(1.0)
                }
            })
            .collect();
        let path = beats::best_path(&onset, &periods, beats::TIGHTNESS);
        self.path_end = path.last().map(|&f| f + offset);
        let newest = self.frames_seen().saturating_sub(1);
        let lag = (DECISION_LAG_S * self.frame_rate).round() as usize;
        for &f in &path {
            let frame = f + offset;
            if frame + lag > newest {
                break;
            }
            let period = periods[f];
            if let Some(&(last, last_time)) = self.given.back() {
                if (frame as f64) <= last as f64 + 0.5 * period {
                    continue;
                }
                // Off the frame grid: towards a period after the last beat, by at most half a
                // frame (at 140 bpm the frames alone make intervals alternate by 2.7 %).
                let time = frame as f64 / self.frame_rate;
                let half_frame = 0.5 / self.frame_rate;
                let expected = last_time + period / self.frame_rate;
                let time = if (frame - last) as f64 <= 1.5 * period {
                    time + (expected - time).clamp(-half_frame, half_frame)
                } else {
                    time
                };
                self.given.push_back((frame, time));
                decided.push(time);
            } else {
                let time = frame as f64 / self.frame_rate;
                self.given.push_back((frame, time));
                decided.push(time);
            }
        }
    }
}

/// Frames in `seconds` at `frame_rate` (at least 1).
fn frames_in(seconds: f64, frame_rate: f64) -> usize {
    ((seconds * frame_rate).round() as usize).max(1)
}

/// The length of the longest run of consecutive `values` that are `quiet`.
fn longest_run(values: &[f32], quiet: impl Fn(f32) -> bool) -> usize {
    let (mut longest, mut run) = (0, 0);
    for &v in values {
        run = if quiet(v) { run + 1 } else { 0 };
        longest = longest.max(run);
    }
    longest
}
