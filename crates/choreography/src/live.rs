//! Dancing while the music plays (issue 25): the next motion unit is chosen when the current
//! one ends, by the offline dance's own beam search and scores (music match, tempo, settling
//! on beats, transitions, the training floor, no repeats) over the next
//! [`LOOK_AHEAD_BEATS`] beats, the music expected to sound as its last beat did; it is
//! time-warped onto the beat the tracker predicts, and re-timed in flight when the prediction
//! moves. The same library, transitions, placement on the floor and blends as the offline
//! dance; a causal smoothing in place of its centred one ([`SMOOTHING`]) and the foot lock
//! frame by frame ([`crate::FootLockAsItComes`]: on the validation songs it lowers the foot
//! contact score by 4-14 % and raises foot skating by 2-5 %). With
//! [`LiveSession::following_the_metre`] it counts in the metre the tracker hears. What the
//! offline dance has and this has not: the search over the whole song, and bars that start on
//! the music's downbeats (the dance counts its bars from where it starts).
//!
//! Before the look ahead, a chooser of its own (the natural successor half the time, else a
//! random near jump that fits the tempo) left the dance's beat alignment below a swapped
//! song's on two of three seeds of the validation songs; with it, it is above on all three.
//!
//! The caller owns the clock: after each block of audio it calls [`LiveDance::frames_until`]
//! with the time heard so far and the tracker's prediction of the next beat, and gets the
//! frames up to that time; [`LiveSession`] does that with its own tracker, block by block.
//!
//! ```no_run
//! use choreography::live::LiveDance;
//! # fn library() -> choreography::Library { unimplemented!() }
//! # fn run() -> choreography::Result<()> {
//! # let library = library();
//! let mut dance = LiveDance::new(&library, 4, 0, 26.0)?;
//! // 2 s heard, the tracker says 120 bpm and the next beat at 2.2 s:
//! let frames = dance.frames_until(2.0, Some(2.2), Some(0.5))?;
//! # Ok(()) }
//! ```

use audio_features::rhythm::{ANALYSIS_SAMPLE_RATE, OnlineBeatTracker};
use rotations::{DQuat, DVec3, slerp};
use std::borrow::Cow;

use crate::clip::yaw_rotation;
use crate::error::{ChoreographyError, Result};
use crate::feet::FootLockAsItComes;
use crate::library::Library;
use crate::motion::{Placement, fade_weight, frame_values};
use crate::music::{BANDS, MUSIC_DIM, SongAnalysis, describe_interval, tempo_descriptor};
use crate::search::{Standing, next_unit, open_clips, standing_at_start};
use crate::synth::{Dance, DanceOptions, Step, uniform};

/// Beats the dancer looks ahead when it chooses its next unit: the beam of the offline search
/// over one bar of 4 (the beats it expects at the tempo heard, the music as it sounds now).
pub const LOOK_AHEAD_BEATS: usize = 4;
/// How far each frame moves from the last one shown toward its pose (1: no smoothing). It
/// lags the motion by `(1 - SMOOTHING) / SMOOTHING` frames (1.5, 58 ms; see
/// [`LiveDance::smoothing_lag_s`]). Timing the units that much before the beats, to make it
/// up, made the validation dances worse (tried: speed 0.78x, spread 0.66x).
pub const SMOOTHING: f64 = 0.4;
/// A unit is re-timed only when the prediction of its end moved by this much, seconds: the
/// tracker's prediction wobbles by a frame or two from block to block, and following every
/// wobble changes the motion's speed every block (the dance shakes).
const RETIME_AT_LEAST_S: f64 = 0.04;
/// A predicted beat is the current unit's end when it lies within this share of a period of
/// it; farther, it is another beat.
const RETIME_REACH: f64 = 0.5;

/// Samples a live dance hears at a time, at [`ANALYSIS_SAMPLE_RATE`]: 23 ms, a sound card's
/// usual period (what `choreo live` feeds).
pub const BLOCK: usize = 512;

/// A whole recording danced live: resampled to [`ANALYSIS_SAMPLE_RATE`] and fed to a
/// [`LiveSession`] block by block, as `choreo live --simulate` feeds it. The frames become one
/// motion and the units danced its steps, so that the live dance can be scored as an offline
/// one is (its steps are where each unit finally landed).
///
/// # Errors
/// As [`LiveDance::new`]; a sample rate of 0 or samples that are not finite.
pub fn dance_recording(
    library: &Library,
    samples: &[f32],
    sample_rate: u32,
    metre: usize,
    seed: u64,
) -> Result<Dance> {
    if samples.iter().any(|s| !s.is_finite()) {
        return Err(ChoreographyError::Song("non-finite samples".into()));
    }
    let resampled;
    let samples = if sample_rate == ANALYSIS_SAMPLE_RATE {
        samples
    } else {
        resampled = audio_features::resample(samples, sample_rate, ANALYSIS_SAMPLE_RATE)?;
        &resampled
    };
    let dance = LiveDance::new(library, metre, seed, DanceOptions::default().fps)?;
    let mut motion = dance.skeleton()?;
    let mut session = LiveSession::new(dance, ANALYSIS_SAMPLE_RATE);
    let mut steps: Vec<Step> = Vec::new();
    for block in samples.chunks(BLOCK) {
        for frame in session.hear(block)? {
            motion.motion.values.extend(frame);
        }
        if let Some(step) = session.dance().current_step() {
            // The same unit re-timed replaces its last record; a new one follows it.
            match steps.last_mut() {
                Some(last) if last.song_s[0] == step.song_s[0] => *last = step,
                _ => steps.push(step),
            }
        }
    }
    Ok(Dance {
        motion,
        steps,
        beats_per_bar: metre,
        notes: vec![format!("danced live in {metre} beats a bar")],
    })
}

/// A live dance listening through its own beat tracker: each block of the music in (mono, as
/// it is heard), the frames made up to its end out. The one loop of `choreo live` and of
/// Python's `choreo.live`.
pub struct LiveSession<'a> {
    dance: LiveDance<'a>,
    tracker: OnlineBeatTracker,
    /// Whether the dance takes its metre from the music (the tracker's bars).
    metre_from_music: bool,
}

impl<'a> LiveSession<'a> {
    /// `dance`, hearing mono music at `sample_rate` Hz.
    pub fn new(dance: LiveDance<'a>, sample_rate: u32) -> LiveSession<'a> {
        LiveSession {
            dance,
            tracker: OnlineBeatTracker::new(sample_rate),
            metre_from_music: false,
        }
    }

    /// [`LiveSession::new`] whose dance counts in the metre the tracker hears, once it hears
    /// one clearly ([`OnlineBeatTracker::beats_per_bar`]), from the dance's own until then.
    pub fn following_the_metre(dance: LiveDance<'a>, sample_rate: u32) -> LiveSession<'a> {
        LiveSession {
            metre_from_music: true,
            ..LiveSession::new(dance, sample_rate)
        }
    }

    /// Hears the next `block` of the music and gives the frames of the dance up to its end
    /// (each the BVH channel values of one frame, as the skeleton's channels run).
    ///
    /// # Errors
    /// As [`LiveDance::frames_until`].
    pub fn hear(&mut self, block: &[f32]) -> Result<Vec<Vec<f64>>> {
        self.tracker.push(block);
        let tempo = self.tracker.tempo_bpm();
        let period = (tempo > 0.0).then(|| 60.0 / tempo);
        if let Some(metre) = self
            .tracker
            .beats_per_bar()
            .filter(|_| self.metre_from_music)
        {
            self.dance.set_metre(metre);
        }
        if let Some(period) = period {
            let (frames, frames_start_s) = self.tracker.recent_frames();
            self.dance
                .hear_music(frames, frames_start_s, self.tracker.time_s(), period);
        }
        self.dance
            .frames_until(self.tracker.time_s(), self.tracker.next_beat(), period)
    }

    /// Seconds of the music heard so far.
    pub fn heard_s(&self) -> f64 {
        self.tracker.time_s()
    }

    /// The tempo heard now, beats a minute (0 before the tracker locks).
    pub fn tempo_bpm(&self) -> f64 {
        self.tracker.tempo_bpm()
    }

    /// The dance itself: its skeleton, frame rate, what it danced.
    pub fn dance(&self) -> &LiveDance<'a> {
        &self.dance
    }
}

/// The unit being danced, and when.
struct Current {
    unit: usize,
    placement: Placement,
    /// World heading at its start, radians about +Y.
    heading: f64,
    /// Song time it started at.
    start_s: f64,
    /// Song time it ends at: the predicted beat.
    end_s: f64,
    /// Where it was last re-timed: from `(anchor_s, anchor_phase)` the phase runs linearly to
    /// 1 at `end_s`.
    anchor_s: f64,
    anchor_phase: f64,
    /// Whether it continues the previous unit's training dance unchanged.
    continues: bool,
}

impl Current {
    fn phase(&self, t: f64) -> f64 {
        let span = (self.end_s - self.anchor_s).max(1e-6);
        (self.anchor_phase + (1.0 - self.anchor_phase) * (t - self.anchor_s) / span).clamp(0.0, 1.0)
    }
}

/// A dance made as the music comes: see the module documentation.
pub struct LiveDance<'a> {
    /// Borrowed from the caller, or owned ([`LiveDance::owning`]) by a dance that must outlive
    /// its caller's frame (a Python iterator's).
    library: Cow<'a, Library>,
    metre: usize,
    /// The offline dance's options (its seed, weights and beam); the frame rate is `fps`.
    options: DanceOptions,
    fps: f64,
    /// Frames given out so far.
    frames: usize,
    current: Option<Current>,
    /// Steps danced so far (each unit is one).
    steps: u64,
    /// Where the search sees the dancer: the unit danced now, where it ends, what was danced
    /// lately.
    standing: Option<Standing>,
    /// What the music sounds like now (the descriptor of its last beat), once heard.
    music: Option<[f32; MUSIC_DIM]>,
    /// The blend of the last jump: per-joint offsets and the root height's, from `blend_start`.
    offsets: Vec<DQuat>,
    height_offset: f64,
    blend_start: f64,
    /// The median length of the library's units of the metre, seconds: the beat the dancers
    /// danced to.
    unit_period_s: f64,
    /// The median speed (motion descriptor 0) of the library's units of the metre: the dance
    /// starts on a unit at least this lively.
    median_speed: f32,
    /// The last frame given out, as rotations and root: what the next one is smoothed from.
    shown: Option<(Vec<DQuat>, DVec3)>,
    /// The foot lock, frame by frame, and the skeleton joints that the poses' rotations are of.
    feet: FootLockAsItComes,
    rotating: Vec<usize>,
    /// Song seconds a unit is danced in now (the heard beat times `beats_per_unit`).
    period_s: f64,
    /// Song beats per unit (½, 1 or 2): the octave of the heard beat nearest the units' own,
    /// as the offline dance counts a song at its dance tempo.
    beats_per_unit: f64,
}

impl<'a> LiveDance<'a> {
    /// A live dance in `metre` beats a bar (the library's units of that metre), `seed` for its
    /// choices, at `fps` frames a second.
    ///
    /// # Errors
    /// A library without units of that metre, or an `fps` that is not positive.
    pub fn new(library: &'a Library, metre: usize, seed: u64, fps: f64) -> Result<LiveDance<'a>> {
        LiveDance::with(Cow::Borrowed(library), metre, seed, fps)
    }

    fn with(library: Cow<'a, Library>, metre: usize, seed: u64, fps: f64) -> Result<LiveDance<'a>> {
        if !(fps.is_finite() && fps > 0.0) {
            return Err(ChoreographyError::Option {
                name: "fps",
                value: fps.to_string(),
                expected: "a positive number",
            });
        }
        if !library.units.iter().any(|u| u.beats_per_bar == metre)
            || library.graph.edges.len() != library.units.len()
        {
            return Err(ChoreographyError::NoData(format!(
                "the library has no units in {metre} beats a bar"
            )));
        }
        let (unit_period_s, median_speed) = metre_norms(&library, metre);
        let joints = library.clips[0].joints;
        let feet = FootLockAsItComes::new(&library.skeleton.skeleton, fps);
        Ok(LiveDance {
            feet,
            rotating: library.skeleton.skeleton.rotating_joints(),
            unit_period_s,
            median_speed,
            period_s: unit_period_s,
            shown: None,
            beats_per_unit: 1.0,
            library,
            metre,
            options: DanceOptions {
                seed,
                fps,
                ..DanceOptions::default()
            },
            fps,
            frames: 0,
            current: None,
            steps: 0,
            standing: None,
            music: None,
            offsets: vec![DQuat::IDENTITY; joints],
            height_offset: 0.0,
            blend_start: f64::NEG_INFINITY,
        })
    }

    /// [`LiveDance::new`] on a library of its own, so that the dance can be kept and driven
    /// where no caller's borrow reaches (a Python iterator).
    ///
    /// # Errors
    /// As [`LiveDance::new`].
    pub fn owning(
        library: Library,
        metre: usize,
        seed: u64,
        fps: f64,
    ) -> Result<LiveDance<'static>> {
        LiveDance::with(Cow::Owned(library), metre, seed, fps)
    }

    /// Frames per second.
    pub fn fps(&self) -> f64 {
        self.fps
    }

    /// Seconds the shown motion lags the computed one (the causal smoothing's delay).
    pub fn smoothing_lag_s(&self) -> f64 {
        (1.0 - SMOOTHING) / SMOOTHING / self.fps
    }

    /// The skeleton the frames are written for (the library's, rotations in
    /// [`crate::ROTATION_ORDER`]), with no frames: the header of a BVH stream.
    ///
    /// # Errors
    /// A library whose skeleton cannot carry its rotations.
    pub fn skeleton(&self) -> Result<bvh::Bvh> {
        let rest = vec![DQuat::IDENTITY; self.library.clips[0].joints];
        let mut bvh = crate::motion::frame_bvh(&self.library, rest, DVec3::ZERO, self.fps)?;
        bvh.motion.values.clear();
        Ok(bvh)
    }

    /// Units danced so far, the first included (0 before the first frame).
    pub fn units_danced(&self) -> u64 {
        self.steps + u64::from(self.current.is_some())
    }

    /// Frames given out so far.
    pub fn frame_count(&self) -> usize {
        self.frames
    }

    /// Beats a bar it dances in now.
    pub fn metre(&self) -> usize {
        self.metre
    }

    /// Dances in `beats_per_bar` from the next unit on, as the offline dance would (a metre
    /// the library has no units in is danced in one it has: 2 in 4): the next unit starts a
    /// bar of the new metre, a jump from the last one.
    pub fn set_metre(&mut self, beats_per_bar: usize) {
        let metre = crate::synth::chosen_metre(&self.library, beats_per_bar);
        if metre == self.metre || !self.library.units.iter().any(|u| u.beats_per_bar == metre) {
            return;
        }
        self.metre = metre;
        (self.unit_period_s, self.median_speed) = metre_norms(&self.library, metre);
    }

    /// The unit danced now, as a step of an offline dance: its song span runs to the beat it
    /// is timed to land on now (which a later prediction may still move). `None` before the
    /// first frame.
    pub fn current_step(&self) -> Option<Step> {
        let current = self.current.as_ref()?;
        let unit = &self.library.units[current.unit];
        Some(Step {
            unit: current.unit,
            clip: self.library.clips[unit.clip].name.clone(),
            source_s: [unit.start_s, unit.end_s],
            song_s: [current.start_s, current.end_s],
            continues: current.continues,
        })
    }

    /// The frames (BVH channel values of the library's skeleton, root position included) from
    /// the last one given out up to song time `heard_s`. `next_beat_s` and `period_s` are the
    /// tracker's prediction of the next beat and its beat period; without them (no tempo
    /// heard yet) the dancer holds its first pose.
    ///
    /// # Errors
    /// A pose that cannot be written as BVH channels (a library that does not fit its
    /// skeleton).
    pub fn frames_until(
        &mut self,
        heard_s: f64,
        next_beat_s: Option<f64>,
        period_s: Option<f64>,
    ) -> Result<Vec<Vec<f64>>> {
        let heard_period = period_s.filter(|p| p.is_finite() && *p > 0.05);
        if let Some(heard) = heard_period {
            self.beats_per_unit = octave(heard, self.unit_period_s, self.beats_per_unit);
        }
        // The grid the units land on: every beat, every other one, or every half.
        let period = heard_period.map(|p| p * self.beats_per_unit);
        if let Some(period) = period {
            self.period_s = period;
        }
        let next_beat = next_beat_s.filter(|b| b.is_finite());
        if let (Some(current), Some(beat), Some(period)) =
            (self.current.as_mut(), next_beat, period)
        {
            retime(current, heard_s, beat, period);
        }
        let mut out = Vec::new();
        while (self.frames as f64) / self.fps <= heard_s {
            let t = self.frames as f64 / self.fps;
            if self.current.is_none() {
                self.start(t, next_beat, period);
            }
            while let (Some(current), Some(period)) = (&self.current, period) {
                if t < current.end_s {
                    break;
                }
                // A unit that ended more than a beat ago (the beat was lost in a silence, and
                // the dancer held its last pose) is not caught up beat by beat, which would
                // dance all the missed units in one frame: the dance goes on from now.
                let start = if t - current.end_s > period {
                    t
                } else {
                    current.end_s
                };
                // The grid point a period on, where the tracker's prediction puts it.
                let end = next_beat
                    .map(|b| b + ((start + period - b) / period).round() * period)
                    .filter(|e| (e - (start + period)).abs() < RETIME_REACH * period)
                    .unwrap_or(start + period);
                self.step(start, end);
            }
            out.push(self.render(t)?);
            self.frames += 1;
        }
        Ok(out)
    }

    /// Starts the dance at `t` on a downbeat unit chosen by the seed: a lively one of a
    /// training dance that the graph leads out of, where there is one, else any unit of the
    /// metre (`new` checked there is one). A dance started in a dance no edge leaves (the one
    /// tango) would stay in it to the end, as the offline search knows.
    fn start(&mut self, t: f64, next_beat: Option<f64>, period: Option<f64>) {
        let of_metre = |u: &usize| self.library.units[*u].beats_per_bar == self.metre;
        let open = open_clips(&self.library);
        let mut candidates: Vec<usize> = (0..self.library.units.len())
            .filter(of_metre)
            .filter(|&u| {
                let unit = &self.library.units[u];
                unit.bar_position == 0
                    && unit.motion[0] >= self.median_speed
                    && open[unit.clip]
                    && self.library.graph.edges[u].len() > 1
            })
            .collect();
        if candidates.is_empty() {
            candidates = (0..self.library.units.len()).filter(of_metre).collect();
        }
        let pick = (uniform(self.options.seed, 0, 0) * candidates.len() as f64) as usize;
        let unit = candidates[pick.min(candidates.len() - 1)];
        let u = &self.library.units[unit];
        let clip = &self.library.clips[u.clip];
        let first = clip.sample(u.start_s);
        let placement = Placement {
            align: DQuat::IDENTITY,
            source_start: first.root,
            world_start: DVec3::new(first.root.x, 0.0, first.root.z),
        };
        // Until a tempo is heard the unit does not move on: its end lies far ahead.
        let end = match (next_beat, period) {
            (Some(beat), Some(period)) if beat > t + RETIME_REACH * period => beat,
            (_, Some(period)) => t + period,
            _ => f64::INFINITY,
        };
        self.current = Some(Current {
            unit,
            placement,
            heading: first.yaw,
            start_s: t,
            end_s: end,
            anchor_s: t,
            anchor_phase: 0.0,
            continues: false,
        });
        self.standing = Some(standing_at_start(&self.library, unit));
    }

    /// Moves on to the next unit, danced from `start` to `end`.
    fn step(&mut self, start: f64, end: f64) {
        let Some(current) = self.current.take() else {
            return;
        };
        let next = self.choose(start);
        let library: &Library = &self.library;
        let before = &library.units[current.unit];
        self.steps += 1;
        let unit = &library.units[next];
        let clip = &library.clips[unit.clip];
        // Placed where the previous unit ended, facing where it faced.
        let previous_end = library.clips[before.clip].sample(before.end_s);
        let (_, end_root) = current.placement.apply(&previous_end);
        let previous_start = library.clips[before.clip].sample(before.start_s);
        let heading = current.heading + (previous_end.yaw - previous_start.yaw);
        let first = clip.sample(unit.start_s);
        let placement = Placement {
            align: yaw_rotation(heading - first.yaw),
            source_start: first.root,
            world_start: end_root,
        };
        if before.next != Some(next) {
            // The jump: the previous unit's last pose as shown against the new first pose,
            // faded out over the blend (as the offline render does).
            let (end_rotations, end_root) = current.placement.apply(&previous_end);
            let fade = fade_weight(start - self.blend_start, self.options.blend_s);
            let shown: Vec<DQuat> = end_rotations
                .iter()
                .zip(&self.offsets)
                .map(|(q, o)| slerp(DQuat::IDENTITY, *o, fade) * *q)
                .collect();
            let shown_height = end_root.y + self.height_offset * fade;
            let (start_rotations, start_root) = placement.apply(&first);
            self.offsets = shown
                .iter()
                .zip(&start_rotations)
                .map(|(a, b)| (*a * b.inverse()).normalize())
                .collect();
            self.height_offset = shown_height - start_root.y;
            self.blend_start = start;
        }
        self.current = Some(Current {
            unit: next,
            placement,
            heading,
            start_s: start,
            end_s: end,
            anchor_s: start,
            anchor_phase: 0.0,
            continues: before.next == Some(next),
        });
    }

    /// The unit to dance from song time `start`: the offline search's choice over the next
    /// [`LOOK_AHEAD_BEATS`] beats of the grid danced now, the music expected to sound as its
    /// last beat did (a music of no character, the training mean, before any is heard).
    fn choose(&mut self, start: f64) -> usize {
        let standing = self.standing.take().expect("started before stepping");
        let library: &Library = &self.library;
        // The beat after the current unit's; the first of a bar when the metre changed.
        let now = &library.units[standing.unit];
        let position = if now.beats_per_bar == self.metre {
            (now.bar_position + 1) % self.metre
        } else {
            0
        };
        let mut music = self.music.unwrap_or_else(|| {
            std::array::from_fn(|d| library.matcher.music.mean.get(d).copied().unwrap_or(0.0))
        });
        music[BANDS + 2] = tempo_descriptor(self.period_s);
        let ahead = SongAnalysis {
            duration_s: start + self.period_s * LOOK_AHEAD_BEATS as f64,
            tempo_bpm: 60.0 / self.period_s,
            beats: (0..=LOOK_AHEAD_BEATS)
                .map(|k| start + self.period_s * k as f64)
                .collect(),
            beats_per_bar: self.metre,
            downbeat_phase: (self.metre - position) % self.metre,
            metre_confidence: 0.0,
            warnings: Vec::new(),
            descriptors: vec![music; LOOK_AHEAD_BEATS],
        };
        let next = next_unit(
            library,
            &ahead,
            self.metre,
            &self.options,
            &standing,
            self.steps,
        )
        .unwrap_or(standing);
        let unit = next.unit;
        self.standing = Some(next);
        unit
    }

    /// Hears what the music sounds like now: `frames` (from song time `frames_start_s`, as the
    /// tracker keeps them) over the last beat of `period_s` before `now`. The next units are
    /// chosen to suit it.
    pub fn hear_music(
        &mut self,
        frames: &audio_features::rhythm::FrameFeatures,
        frames_start_s: f64,
        now: f64,
        period_s: f64,
    ) {
        if frames.is_empty() || !(period_s.is_finite() && period_s > 0.0) {
            return;
        }
        self.music = Some(describe_interval(
            frames,
            frames_start_s,
            now - period_s,
            now,
        ));
    }

    /// The frame at song time `t`: the current unit at its phase, placed and blended.
    fn render(&mut self, t: f64) -> Result<Vec<f64>> {
        let current = self.current.as_ref().expect("started before rendering");
        let unit = &self.library.units[current.unit];
        let clip = &self.library.clips[unit.clip];
        let source_time = unit.start_s + current.phase(t) * (unit.end_s - unit.start_s);
        let (mut pose, mut root) = current.placement.apply(&clip.sample(source_time));
        let fade = fade_weight(t - self.blend_start, self.options.blend_s);
        if fade > 0.0 {
            for (q, o) in pose.iter_mut().zip(&self.offsets) {
                *q = slerp(DQuat::IDENTITY, *o, fade) * *q;
            }
            root.y += self.height_offset * fade;
        }
        // Smoothed causally (each frame a step of SMOOTHING from the last one shown toward the
        // new pose): the offline dance's Gaussian smoothing looks a frame ahead, which a live
        // dance cannot without a frame's latency.
        if let Some((last_pose, last_root)) = &self.shown {
            for (q, last) in pose.iter_mut().zip(last_pose) {
                *q = slerp(*last, *q, SMOOTHING);
            }
            root = *last_root + (root - *last_root) * SMOOTHING;
        }
        self.shown = Some((pose.clone(), root));
        // The feet locked on the shown frame (not fed back into the smoothing).
        let skeleton = &self.library.skeleton.skeleton;
        let rotating = &self.rotating;
        let mut local = vec![DQuat::IDENTITY; skeleton.joints.len()];
        for (column, &joint) in rotating.iter().enumerate() {
            local[joint] = pose[column];
        }
        self.feet.next_frame(skeleton, &mut local, root);
        for (column, &joint) in rotating.iter().enumerate() {
            pose[column] = local[joint];
        }
        frame_values(&self.library, pose, root, self.fps)
    }
}

/// The median length (seconds) and speed (motion descriptor 0) of `library`'s units in
/// `metre` beats a bar, which has some: the beat the dancers danced to, and how lively a unit
/// the dance starts on.
fn metre_norms(library: &Library, metre: usize) -> (f64, f32) {
    let of_metre = || library.units.iter().filter(|u| u.beats_per_bar == metre);
    let mut periods: Vec<f64> = of_metre().map(|u| u.end_s - u.start_s).collect();
    periods.sort_by(f64::total_cmp);
    let mut speeds: Vec<f32> = of_metre().map(|u| u.motion[0]).collect();
    speeds.sort_by(f32::total_cmp);
    (periods[periods.len() / 2], speeds[speeds.len() / 2])
}

/// Song beats per unit: of ½, 1 and 2, the one whose grid (`heard` seconds a beat times it)
/// is nearest the units' own period, `unit_period` (in ratio); the current choice `now` is
/// kept unless another is clearly nearer (a third of an octave), so that a tempo near the
/// middle does not flap between two.
fn octave(heard: f64, unit_period: f64, now: f64) -> f64 {
    let distance = |m: f64| (heard * m / unit_period).ln().abs();
    let best = [0.5, 1.0, 2.0]
        .into_iter()
        .min_by(|a, b| distance(*a).total_cmp(&distance(*b)))
        .expect("three choices");
    if distance(best) + std::f64::consts::LN_2 / 3.0 < distance(now) {
        best
    } else {
        now
    }
}

/// Moves the end of `current` to the point of the beat grid (the predicted `beat` plus whole
/// `period`s) nearest it, when that lies within [`RETIME_REACH`] of a period and still ahead of
/// `now`: the phase reached at `now` is kept, and the rest of the unit runs faster or slower to
/// land on the grid.
fn retime(current: &mut Current, now: f64, beat: f64, period: f64) {
    if !current.end_s.is_finite() {
        // The first unit, started before any tempo: from now on it keeps time.
        current.end_s = if beat > now { beat } else { now + period };
        current.anchor_s = now.max(current.start_s);
        return;
    }
    let beat = beat + ((current.end_s - beat) / period).round() * period;
    let moved = (beat - current.end_s).abs();
    if beat <= now || moved > RETIME_REACH * period || moved < RETIME_AT_LEAST_S {
        return;
    }
    let phase = current.phase(now.max(current.anchor_s));
    current.anchor_s = now.max(current.anchor_s);
    current.anchor_phase = phase;
    current.end_s = beat;
}
