//! Songs with a known rhythm: drum grooves, bass lines and chords on a beat grid that the
//! generator knows exactly, for the tests, benchmarks and demos of the beat, downbeat and metre
//! analysis (and of everything that stands on it).
//!
//! A [`SongSpec`] names a [`Groove`] (four-on-the-floor, backbeat, half-time, shuffle, waltz,
//! 6/8, son clave), a tempo (steady, drifting or changing once), whether a bass line and chords
//! play, and a seed for the small human variations of timing and loudness. [`synthesize`] makes
//! the samples and returns them with the beat and downbeat times it placed.
//!
//! The grooves are written the way drummers play them, with what tells a listener where the bar
//! starts: a crash on the first beat of every fourth bar, the kick pattern of the bar, the
//! bass's root on the downbeat and the chord changing at the bar line. Without bass and chords
//! only the drums tell it.
//!
//! ```
//! use audio_features::synthetic::{Groove, SongSpec, synthesize};
//! let song = synthesize(&SongSpec::steady(Groove::Waltz, 90.0, 20.0), 22_050);
//! assert_eq!(song.beats_per_bar, 3);
//! // 90 bpm: a beat every 2/3 s, a downbeat every 2 s.
//! assert!((song.beats[1] - song.beats[0] - 2.0 / 3.0).abs() < 1e-9);
//! assert!((song.downbeats[1] - song.downbeats[0] - 2.0).abs() < 1e-9);
//! assert_eq!(song.samples.len(), 20 * 22_050);
//! ```

use std::f32::consts::TAU;

/// A drum groove and the metre it is counted in.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
#[non_exhaustive]
pub enum Groove {
    /// 4/4, a kick on every beat, a clap on 2 and 4, open hi-hats on the off-beats (house, EDM).
    FourOnTheFloor,
    /// 4/4 rock and pop: kick on 1 and 3 (and the "and" of 3 in every other bar), snare on 2
    /// and 4, closed hi-hats on the eighths.
    Backbeat,
    /// 4/4 counted at the hi-hat's quarters, the snare only on 3: a slow, heavy feel.
    HalfTime,
    /// 4/4 with a triplet (swung) feel: the hi-hat on the first and third triplet of every beat,
    /// the kick on 1, 3 and the last triplet of 2.
    Shuffle,
    /// 3/4: the bass and kick on 1, the chord on 2 and 3 ("oom-pah-pah").
    Waltz,
    /// 6/8 counted in two: two dotted-quarter beats a bar, each of three eighths; the kick on 1
    /// and the last eighth, the snare on the second beat.
    SixEight,
    /// 4/4 Latin: a 3-2 son clave over two bars, a cowbell on the beats (its low tone on 1), a
    /// tumbao bass that anticipates the bar (on the "and" of 2 and on 4).
    Clave,
}

impl Groove {
    /// Every groove, in the order of the enum.
    pub const ALL: [Groove; 7] = [
        Groove::FourOnTheFloor,
        Groove::Backbeat,
        Groove::HalfTime,
        Groove::Shuffle,
        Groove::Waltz,
        Groove::SixEight,
        Groove::Clave,
    ];

    /// Beats in a bar, as counted.
    pub fn beats_per_bar(self) -> usize {
        match self {
            Groove::Waltz => 3,
            Groove::SixEight => 2,
            _ => 4,
        }
    }

    /// Equal parts of a beat the groove plays in: 3 for 6/8 and the shuffle, else 2.
    pub fn division(self) -> usize {
        match self {
            Groove::SixEight | Groove::Shuffle => 3,
            _ => 2,
        }
    }

    /// A short lowercase name (`four-on-the-floor`, `backbeat`, ...).
    pub fn name(self) -> &'static str {
        match self {
            Groove::FourOnTheFloor => "four-on-the-floor",
            Groove::Backbeat => "backbeat",
            Groove::HalfTime => "half-time",
            Groove::Shuffle => "shuffle",
            Groove::Waltz => "waltz",
            Groove::SixEight => "six-eight",
            Groove::Clave => "clave",
        }
    }
}

/// How the tempo moves over the song.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum TempoCurve {
    /// One tempo throughout.
    Steady,
    /// The tempo glides linearly from the spec's tempo to this one (bpm) over the song.
    Drift {
        /// Tempo at the end, beats per minute.
        to_bpm: f64,
    },
    /// The tempo jumps once, on the first downbeat at or after `at_s`.
    Change {
        /// Seconds into the song.
        at_s: f64,
        /// The new tempo, beats per minute.
        to_bpm: f64,
    },
}

/// What to synthesise.
#[derive(Debug, Clone, PartialEq)]
pub struct SongSpec {
    /// The groove and its metre.
    pub groove: Groove,
    /// Tempo at the start, counted beats per minute.
    pub bpm: f64,
    /// How the tempo moves.
    pub tempo: TempoCurve,
    /// Length, seconds.
    pub seconds: f64,
    /// A bass line on the chord roots.
    pub bass: bool,
    /// Chords that change every bar (a four-bar progression).
    pub chords: bool,
    /// Seed of the timing (±`jitter_s`) and loudness variations.
    pub seed: u64,
    /// Largest timing deviation of a hit from the grid, seconds.
    pub jitter_s: f64,
}

impl SongSpec {
    /// A steady groove with bass and chords, seed 1, 5 ms of timing jitter.
    pub fn steady(groove: Groove, bpm: f64, seconds: f64) -> SongSpec {
        SongSpec {
            groove,
            bpm,
            tempo: TempoCurve::Steady,
            seconds,
            bass: true,
            chords: true,
            seed: 1,
            jitter_s: 0.005,
        }
    }

    /// The same without bass and chords.
    pub fn drums_only(mut self) -> SongSpec {
        self.bass = false;
        self.chords = false;
        self
    }

    /// The same with another tempo curve.
    pub fn with_tempo(mut self, tempo: TempoCurve) -> SongSpec {
        self.tempo = tempo;
        self
    }

    /// The same with another seed.
    pub fn with_seed(mut self, seed: u64) -> SongSpec {
        self.seed = seed;
        self
    }

    /// A file-name-like name: `backbeat-100bpm`, `waltz-90bpm-drums`, `backbeat-96-104bpm-drift`.
    pub fn name(&self) -> String {
        let tempo = match self.tempo {
            TempoCurve::Steady => format!("{}bpm", self.bpm.round()),
            TempoCurve::Drift { to_bpm } => {
                format!("{}-{}bpm-drift", self.bpm.round(), to_bpm.round())
            }
            TempoCurve::Change { to_bpm, .. } => {
                format!("{}-{}bpm-change", self.bpm.round(), to_bpm.round())
            }
        };
        let parts = match (self.bass, self.chords) {
            (true, true) => "",
            (false, false) => "-drums",
            (true, false) => "-bass",
            (false, true) => "-chords",
        };
        format!("{}-{tempo}{parts}", self.groove.name())
    }
}

/// A synthesised song and its rhythm.
#[derive(Debug, Clone, PartialEq)]
pub struct SyntheticSong {
    /// What it was made from.
    pub spec: SongSpec,
    /// Mono samples in `[-1, 1]`.
    pub samples: Vec<f32>,
    /// Samples per second.
    pub sample_rate: u32,
    /// Every counted beat, seconds (the grid, before the timing jitter of the hits).
    pub beats: Vec<f64>,
    /// The first beat of every bar, seconds.
    pub downbeats: Vec<f64>,
    /// Beats per bar ([`Groove::beats_per_bar`]).
    pub beats_per_bar: usize,
}

impl SyntheticSong {
    /// The true tempo (bpm) at `t` seconds: 60 over the beat interval around it.
    pub fn tempo_at(&self, t: f64) -> f64 {
        let i = self
            .beats
            .partition_point(|&b| b <= t)
            .clamp(1, self.beats.len() - 1);
        60.0 / (self.beats[i] - self.beats[i - 1])
    }
}

/// The beat analysis test set: every groove at several tempi from 70 to 180 bpm, with and
/// without bass and chords, two drifting tempi and two tempo changes; 45 s each.
///
/// Cases with an even index are the ones the analysis was tuned on; the odd ones were held
/// out (they differ in tempo, seed and instrumentation).
pub fn beat_test_set() -> Vec<SongSpec> {
    let seconds = 45.0;
    let mut set = Vec::new();
    let tempi: [(Groove, &[f64]); 7] = [
        (
            Groove::FourOnTheFloor,
            &[118.0, 124.0, 128.0, 140.0, 150.0, 174.0],
        ),
        (
            Groove::Backbeat,
            &[70.0, 84.0, 96.0, 100.0, 104.0, 124.0, 160.0, 174.0],
        ),
        (Groove::HalfTime, &[70.0, 76.0, 86.0, 94.0]),
        (Groove::Shuffle, &[82.0, 96.0, 112.0, 126.0]),
        (Groove::Waltz, &[84.0, 90.0, 100.0, 120.0, 150.0, 176.0]),
        (Groove::SixEight, &[56.0, 64.0, 72.0, 80.0]),
        (Groove::Clave, &[92.0, 100.0, 112.0, 124.0]),
    ];
    for (groove, bpms) in tempi {
        for (i, &bpm) in bpms.iter().enumerate() {
            let spec = SongSpec::steady(groove, bpm, seconds).with_seed(i as u64 + 1);
            // Every third tempo of a groove is played by the drums alone.
            set.push(if i % 3 == 2 { spec.drums_only() } else { spec });
        }
    }
    set.push(
        SongSpec::steady(Groove::Backbeat, 96.0, seconds)
            .with_tempo(TempoCurve::Drift { to_bpm: 106.0 }),
    );
    set.push(
        SongSpec::steady(Groove::Waltz, 88.0, seconds)
            .with_tempo(TempoCurve::Drift { to_bpm: 80.0 })
            .with_seed(7),
    );
    set.push(
        SongSpec::steady(Groove::Backbeat, 120.0, seconds).with_tempo(TempoCurve::Change {
            at_s: 22.0,
            to_bpm: 96.0,
        }),
    );
    set.push(
        SongSpec::steady(Groove::FourOnTheFloor, 124.0, seconds)
            .with_tempo(TempoCurve::Change {
                at_s: 20.0,
                to_bpm: 140.0,
            })
            .with_seed(9),
    );
    set
}

/// One hit of an instrument.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Sound {
    Kick,
    Snare,
    Clap,
    ClosedHat,
    OpenHat,
    Crash,
    Cowbell {
        low: bool,
    },
    Clave,
    /// A bass note: the MIDI pitch and its length in seconds.
    Bass {
        pitch: i32,
        seconds: f64,
    },
    /// A chord: its root's MIDI pitch, minor or major, length in seconds, and whether it is a
    /// short stab rather than a held pad.
    Chord {
        root: i32,
        minor: bool,
        seconds: f64,
        stab: bool,
    },
}

/// The four-bar chord progression (I - V - vi - IV in A): root pitch and whether minor.
const PROGRESSION: [(i32, bool); 4] = [(57, false), (64, false), (66, true), (62, false)];

/// Synthesises `spec` at `sample_rate` Hz.
pub fn synthesize(spec: &SongSpec, sample_rate: u32) -> SyntheticSong {
    let grid = BeatGrid::new(spec);
    // The variations and the noise.
    let mut random = random::SplitMix64::new(spec.seed ^ 0x5EED_5EED);
    let mut samples = vec![0.0f32; (spec.seconds * f64::from(sample_rate)) as usize];
    let groove = spec.groove;
    let per_bar = groove.beats_per_bar();
    let division = groove.division();
    for (bar, bar_beats) in grid.beats.chunks(per_bar).enumerate() {
        if bar_beats.len() < per_bar {
            break;
        }
        let bar_end = grid.next_beat(bar_beats[per_bar - 1]);
        let (root, minor) = PROGRESSION[bar % PROGRESSION.len()];
        let bar_seconds = bar_end - bar_beats[0];
        let mut hits: Vec<(f64, Sound, f32)> = Vec::new();
        for (beat_in_bar, &beat) in bar_beats.iter().enumerate() {
            let next = if beat_in_bar + 1 < per_bar {
                bar_beats[beat_in_bar + 1]
            } else {
                bar_end
            };
            let part = |k: usize| beat + (next - beat) * k as f64 / division as f64;
            let pattern = drum_hits(groove, bar, beat_in_bar);
            for (k, sound, gain) in pattern {
                hits.push((part(k), sound, gain));
            }
            if spec.bass {
                for (k, pitch, gain) in bass_hits(groove, beat_in_bar, root) {
                    let length = (next - beat) * 0.9 / division as f64 * 2.0;
                    hits.push((
                        part(k),
                        Sound::Bass {
                            pitch,
                            seconds: length,
                        },
                        gain,
                    ));
                }
            }
            if spec.chords {
                for (k, stab, gain) in chord_hits(groove, beat_in_bar) {
                    let seconds = if stab {
                        (next - beat) * 0.45
                    } else {
                        bar_seconds
                    };
                    hits.push((
                        part(k),
                        Sound::Chord {
                            root,
                            minor,
                            seconds,
                            stab,
                        },
                        gain,
                    ));
                }
            }
        }
        if bar % 4 == 0 {
            hits.push((bar_beats[0], Sound::Crash, 0.35));
        }
        for (at, sound, gain) in hits {
            let at = at + spec.jitter_s * (2.0 * random.next_unit() - 1.0);
            let gain = gain * (0.9 + 0.2 * random.next_unit() as f32);
            add_sound(
                &mut samples,
                sample_rate,
                at.max(0.0),
                sound,
                gain,
                &mut random,
            );
        }
    }
    let peak = samples.iter().fold(0.0f32, |m, s| m.max(s.abs()));
    if peak > 0.0 {
        samples.iter_mut().for_each(|s| *s *= 0.9 / peak);
    }
    let downbeats = grid
        .beats
        .iter()
        .step_by(per_bar)
        .copied()
        .filter(|&t| t < spec.seconds)
        .collect();
    SyntheticSong {
        spec: spec.clone(),
        samples,
        sample_rate,
        beats: grid
            .beats
            .iter()
            .copied()
            .filter(|&t| t < spec.seconds)
            .collect(),
        downbeats,
        beats_per_bar: per_bar,
    }
}

/// The drum hits of beat `beat` of bar `bar`: `(part of the beat, sound, gain)`, the part
/// counted in [`Groove::division`]s of the beat.
fn drum_hits(groove: Groove, bar: usize, beat: usize) -> Vec<(usize, Sound, f32)> {
    use Sound::*;
    let mut hits = Vec::new();
    match groove {
        Groove::FourOnTheFloor => {
            hits.push((0, Kick, 1.0));
            hits.push((1, OpenHat, 0.35));
            hits.push((0, ClosedHat, 0.15));
            if beat % 2 == 1 {
                hits.push((0, Clap, 0.6));
            }
        }
        Groove::Backbeat => {
            hits.push((0, ClosedHat, 0.3));
            hits.push((1, ClosedHat, 0.2));
            match beat {
                0 => hits.push((0, Kick, 1.0)),
                2 => {
                    hits.push((0, Kick, 0.85));
                    if bar % 2 == 1 {
                        hits.push((1, Kick, 0.7));
                    }
                }
                _ => hits.push((0, Snare, 0.8)),
            }
        }
        Groove::HalfTime => {
            hits.push((0, ClosedHat, 0.3));
            hits.push((1, ClosedHat, 0.15));
            match beat {
                0 => hits.push((0, Kick, 1.0)),
                1 => hits.push((1, Kick, 0.6)),
                2 => hits.push((0, Snare, 0.9)),
                _ => {}
            }
        }
        Groove::Shuffle => {
            hits.push((0, ClosedHat, 0.3));
            hits.push((2, ClosedHat, 0.2));
            match beat {
                0 | 2 => hits.push((0, Kick, if beat == 0 { 1.0 } else { 0.8 })),
                _ => hits.push((0, Snare, 0.8)),
            }
            // The kick's pick-up into 3 ("1, 2-a, 3"): the bar has its own shape.
            if beat == 1 {
                hits.push((2, Kick, 0.6));
            }
        }
        Groove::Waltz => {
            if beat == 0 {
                hits.push((0, Kick, 0.9));
            } else {
                hits.push((0, Snare, 0.35));
            }
            hits.push((0, ClosedHat, 0.15));
        }
        Groove::SixEight => {
            // Three eighths a beat; the kick on 1, the snare on the second beat.
            hits.push((0, ClosedHat, 0.3));
            hits.push((1, ClosedHat, 0.15));
            hits.push((2, ClosedHat, 0.2));
            if beat == 0 {
                hits.push((0, Kick, 1.0));
            } else {
                hits.push((0, Snare, 0.8));
                // The kick's pick-up on the last eighth, into the next bar.
                hits.push((2, Kick, 0.6));
            }
        }
        Groove::Clave => {
            hits.push((0, Cowbell { low: beat == 0 }, 0.4));
            hits.push((1, ClosedHat, 0.1));
            // The 3-2 son clave in eighths: bar 1 on 0, 3, 6; bar 2 on 2, 4.
            let eighth = 2 * beat;
            let clave: &[usize] = if bar.is_multiple_of(2) {
                &[0, 3, 6]
            } else {
                &[2, 4]
            };
            for &e in clave {
                if e == eighth || e == eighth + 1 {
                    hits.push((e - eighth, Clave, 0.5));
                }
            }
            if beat == 0 {
                hits.push((0, Kick, 0.7));
            }
        }
    }
    hits
}

/// The bass notes of a beat: `(part, MIDI pitch, gain)`; the root two octaves down.
fn bass_hits(groove: Groove, beat: usize, root: i32) -> Vec<(usize, i32, f32)> {
    let low = root - 24;
    match groove {
        // Off-beat bass, the root first on the downbeat.
        Groove::FourOnTheFloor => {
            let mut notes = vec![(1, low, 0.6)];
            if beat == 0 {
                notes.push((0, low, 0.8));
            }
            notes
        }
        Groove::Backbeat | Groove::Shuffle => match beat {
            0 => vec![(0, low, 0.9)],
            2 => vec![(0, low + 7, 0.6)],
            _ => vec![],
        },
        Groove::HalfTime => match beat {
            0 => vec![(0, low, 0.9)],
            _ => vec![],
        },
        Groove::Waltz => match beat {
            0 => vec![(0, low, 0.9)],
            _ => vec![],
        },
        Groove::SixEight => match beat {
            0 => vec![(0, low, 0.9)],
            _ => vec![(0, low + 7, 0.5)],
        },
        // The tumbao: the fifth on the "and" of 2, the root (of the next chord) on 4.
        Groove::Clave => match beat {
            1 => vec![(1, low + 7, 0.7)],
            3 => vec![(0, low, 0.7)],
            _ => vec![],
        },
    }
}

/// The chord hits of a beat: `(part, stab, gain)`.
fn chord_hits(groove: Groove, beat: usize) -> Vec<(usize, bool, f32)> {
    match groove {
        Groove::Waltz => match beat {
            0 => vec![(0, false, 0.15)],
            _ => vec![(0, true, 0.35)],
        },
        Groove::Clave => vec![(0, true, 0.2), (1, true, 0.15)],
        _ => match beat {
            0 => vec![(0, false, 0.3)],
            _ => vec![],
        },
    }
}

/// Beat times from the tempo curve.
struct BeatGrid {
    beats: Vec<f64>,
}

impl BeatGrid {
    fn new(spec: &SongSpec) -> BeatGrid {
        let start = 0.3;
        let per_bar = spec.groove.beats_per_bar();
        let mut beats = Vec::new();
        let mut t = start;
        let mut changed = false;
        // Beats a few seconds past the end, so that the last bar has its end.
        while t < spec.seconds + 8.0 {
            beats.push(t);
            let bpm = match spec.tempo {
                TempoCurve::Steady => spec.bpm,
                TempoCurve::Drift { to_bpm } => {
                    let share = (t / spec.seconds).clamp(0.0, 1.0);
                    spec.bpm * (to_bpm / spec.bpm).powf(share)
                }
                TempoCurve::Change { at_s, to_bpm } => {
                    if !changed && t >= at_s && (beats.len() - 1).is_multiple_of(per_bar) {
                        changed = true;
                    }
                    if changed { to_bpm } else { spec.bpm }
                }
            };
            t += 60.0 / bpm;
        }
        BeatGrid { beats }
    }

    fn next_beat(&self, beat: f64) -> f64 {
        let i = self.beats.partition_point(|&b| b <= beat);
        match self.beats.get(i) {
            Some(&next) => next,
            None => {
                let n = self.beats.len();
                beat + (self.beats[n - 1] - self.beats[n - 2])
            }
        }
    }
}

fn midi_hz(pitch: i32) -> f32 {
    440.0 * 2f32.powf((pitch - 69) as f32 / 12.0)
}

/// Adds one `sound` at `at` seconds.
fn add_sound(
    samples: &mut [f32],
    sample_rate: u32,
    at: f64,
    sound: Sound,
    gain: f32,
    random: &mut random::SplitMix64,
) {
    let sr = sample_rate as f32;
    let start = (at * f64::from(sample_rate)) as usize;
    if start >= samples.len() {
        return;
    }
    let (length_s, _) = match sound {
        Sound::Crash => (1.5, ()),
        Sound::Bass { seconds, .. } | Sound::Chord { seconds, .. } => (seconds as f32, ()),
        Sound::OpenHat => (0.3, ()),
        _ => (0.25, ()),
    };
    let length = ((length_s * sr) as usize).min(samples.len() - start);
    // High-passed noise: the difference of two successive white samples.
    let mut previous = 0.0f32;
    let mut noise = |random: &mut random::SplitMix64| -> f32 {
        let white = random.next_unit() as f32 * 2.0 - 1.0;
        let high = white - previous;
        previous = white;
        high
    };
    for n in 0..length {
        let t = n as f32 / sr;
        let value = match sound {
            Sound::Kick => {
                // A sine falling from 120 to 45 Hz: phase of f(t) = 45 + 75 e^{-t/0.03}.
                let phase = TAU * (45.0 * t + 75.0 * 0.03 * (1.0 - (-t / 0.03).exp()));
                phase.sin() * (-t / 0.18).exp()
            }
            Sound::Snare => {
                0.6 * noise(random) * (-t / 0.09).exp()
                    + 0.5 * (TAU * 185.0 * t).sin() * (-t / 0.05).exp()
            }
            Sound::Clap => {
                let burst = [0.0f32, 0.01, 0.02].iter().fold(0.0, |sum, &d| {
                    if t >= d {
                        sum + (-(t - d) / 0.012).exp()
                    } else {
                        sum
                    }
                });
                0.5 * noise(random) * (burst + 0.5 * (-t / 0.12).exp())
            }
            Sound::ClosedHat => 0.7 * noise(random) * (-t / 0.02).exp(),
            Sound::OpenHat => 0.6 * noise(random) * (-t / 0.12).exp(),
            Sound::Crash => 0.5 * noise(random) * (-t / 0.6).exp(),
            Sound::Cowbell { low } => {
                let hz = if low { 540.0 } else { 800.0 };
                ((TAU * hz * t).sin() + 0.6 * (TAU * hz * 1.48 * t).sin()) * (-t / 0.08).exp()
            }
            Sound::Clave => (TAU * 2500.0 * t).sin() * (-t / 0.025).exp(),
            Sound::Bass { pitch, seconds } => {
                let hz = midi_hz(pitch);
                let release = (((seconds as f32) - t) / 0.02).clamp(0.0, 1.0);
                let tone = (TAU * hz * t).sin() + 0.3 * (2.0 * TAU * hz * t).sin();
                tone * (-t / 0.4).exp().max(0.3) * release * (t / 0.005).min(1.0)
            }
            Sound::Chord {
                root,
                minor,
                seconds,
                stab,
            } => {
                let third = if minor { 3 } else { 4 };
                let pitches = [root, root + third, root + 7];
                let tone: f32 = pitches
                    .iter()
                    .map(|&p| {
                        let hz = midi_hz(p);
                        (TAU * hz * t).sin() + 0.25 * (2.0 * TAU * hz * t).sin()
                    })
                    .sum::<f32>()
                    / 3.0;
                let release = (((seconds as f32) - t) / 0.03).clamp(0.0, 1.0);
                let envelope = if stab {
                    (-t / 0.15).exp() * (t / 0.003).min(1.0)
                } else {
                    (t / 0.02).min(1.0) * (0.6 + 0.4 * (-t / 0.5).exp())
                };
                tone * envelope * release
            }
        };
        samples[start + n] += gain * value;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_grid_follows_the_tempo_curve() {
        let steady = synthesize(&SongSpec::steady(Groove::Backbeat, 120.0, 10.0), 8_000);
        assert_eq!(steady.beats_per_bar, 4);
        assert!(
            steady
                .beats
                .windows(2)
                .all(|w| (w[1] - w[0] - 0.5).abs() < 1e-9)
        );
        assert_eq!(steady.downbeats.len(), steady.beats.len().div_ceil(4));

        let change = synthesize(
            &SongSpec::steady(Groove::Backbeat, 120.0, 20.0).with_tempo(TempoCurve::Change {
                at_s: 8.0,
                to_bpm: 96.0,
            }),
            8_000,
        );
        assert!((change.tempo_at(2.0) - 120.0).abs() < 1e-6);
        assert!((change.tempo_at(15.0) - 96.0).abs() < 1e-6);
        // The change falls on a downbeat.
        let first_slow = change
            .beats
            .windows(2)
            .position(|w| (w[1] - w[0] - 0.625).abs() < 1e-9)
            .unwrap();
        assert_eq!(first_slow % 4, 0);

        let drift = synthesize(
            &SongSpec::steady(Groove::Waltz, 90.0, 30.0)
                .with_tempo(TempoCurve::Drift { to_bpm: 80.0 }),
            8_000,
        );
        assert!((drift.tempo_at(0.5) - 90.0).abs() < 1.0);
        assert!((drift.tempo_at(29.0) - 80.0).abs() < 1.0);
    }

    #[test]
    fn songs_are_loud_finite_and_repeatable() {
        for groove in Groove::ALL {
            let spec = SongSpec::steady(groove, 100.0, 6.0);
            let song = synthesize(&spec, 8_000);
            assert!(
                song.samples
                    .iter()
                    .all(|s| s.is_finite() && s.abs() <= 0.9 + 1e-6)
            );
            let peak = song.samples.iter().fold(0.0f32, |m, s| m.max(s.abs()));
            assert!(peak > 0.5, "{groove:?}");
            assert_eq!(synthesize(&spec, 8_000).samples, song.samples);
            assert_ne!(
                synthesize(&spec.clone().with_seed(2), 8_000).samples,
                song.samples
            );
        }
        let names: std::collections::HashSet<String> =
            beat_test_set().iter().map(SongSpec::name).collect();
        assert_eq!(names.len(), beat_test_set().len(), "names are unique");
    }
}
