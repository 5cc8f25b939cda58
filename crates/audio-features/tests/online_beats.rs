//! The online beat tracker ([`OnlineBeatTracker`]) against the floors: it locks on a
//! steady song within 4 beats, follows a change of tempo within 2 bars, keeps the pulse through
//! a quiet bar, agrees with the offline tracker (F-measure 0.8 at a 70 ms window, after the
//! first 4 beats) on synthetic songs, the shared ballroom songs and real music, and answers bad
//! input (silence, NaN, one sample at a time, empty blocks) without a panic.
//!
//! Its constants were set on `backbeat-100bpm`, `four-on-the-floor-124bpm`, `waltz-90bpm` (and
//! their tempo-change and quiet-bar forms) and on the shared songs `DANCE_C_2` and `DANCE_W_1`;
//! the cases here are other tempi, grooves and seeds (the shared and real-music tests run on
//! every song, those two included, and print them apart).

use audio_features::rhythm::{OnlineBeatTracker, analyse_rhythm};
use audio_features::scores::f_measure;
use audio_features::synthetic::{Groove, SongSpec, SyntheticSong, TempoCurve, synthesize};
use audio_features::{DecodeOptions, load_mono};
use std::path::PathBuf;

const SR: u32 = 22_050;
/// The hit window, seconds (mir_eval's).
const WINDOW: f64 = 0.07;
/// Samples a block in the tests that do not vary it (23 ms, a usual audio callback).
const BLOCK: usize = 512;
/// The shared songs the constants were set on.
const TUNED_ON: [&str; 2] = ["DANCE_C_2", "DANCE_W_1"];

/// Every beat the tracker gives out for `samples` fed in blocks of `block`, and the tracker.
fn track(samples: &[f32], block: usize) -> (Vec<f64>, OnlineBeatTracker) {
    let (beats, _, tracker) = track_timed(samples, block);
    (beats, tracker)
}

/// [`track`], with the time of the input at which each beat was given out.
fn track_timed(samples: &[f32], block: usize) -> (Vec<f64>, Vec<f64>, OnlineBeatTracker) {
    let mut tracker = OnlineBeatTracker::new(SR);
    let (mut beats, mut given_at) = (Vec::new(), Vec::new());
    for chunk in samples.chunks(block.max(1)) {
        let decided = tracker.push(chunk);
        if let (Some(&last), Some(&first)) = (beats.last(), decided.first()) {
            assert!(first > last, "beats given out twice or out of order");
        }
        given_at.extend(decided.iter().map(|_| tracker.time_s()));
        beats.extend(decided);
    }
    (beats, given_at, tracker)
}

/// What went wrong from `from_s` on (and up to a second before the end, where the last beats
/// are not decided yet): the true beats with no given beat within the window, and the given
/// beats with no true one.
fn errors(truth: &[f64], found: &[f64], from_s: f64, until_s: f64) -> (Vec<f64>, Vec<f64>) {
    let near = |list: &[f64], t: f64| list.iter().any(|&b| (b - t).abs() <= WINDOW);
    let span = |t: &&f64| **t >= from_s - WINDOW / 2.0 && **t <= until_s;
    let missed = truth
        .iter()
        .filter(span)
        .filter(|&&t| !near(found, t))
        .copied()
        .collect();
    let extra = found
        .iter()
        .filter(span)
        .filter(|&&t| !near(truth, t))
        .copied()
        .collect();
    (missed, extra)
}

/// The time by which the tracker was locked: the first true beat from which on every true
/// beat is found and every given beat is true (seconds), and that beat's index; `None` if
/// never.
fn locked_from(song: &SyntheticSong, found: &[f64]) -> Option<(usize, f64)> {
    let until = song.spec.seconds - 1.0;
    (0..song.beats.len()).find_map(|i| {
        let (missed, extra) = errors(&song.beats, found, song.beats[i], until);
        (missed.is_empty() && extra.is_empty()).then_some((i, song.beats[i]))
    })
}

fn steady_cases() -> Vec<SongSpec> {
    vec![
        SongSpec::steady(Groove::Backbeat, 80.0, 30.0).with_seed(3),
        SongSpec::steady(Groove::Backbeat, 140.0, 30.0).with_seed(4),
        SongSpec::steady(Groove::Backbeat, 112.0, 30.0)
            .with_seed(5)
            .drums_only(),
        SongSpec::steady(Groove::FourOnTheFloor, 128.0, 30.0).with_seed(6),
        SongSpec::steady(Groove::FourOnTheFloor, 160.0, 30.0).with_seed(7),
        SongSpec::steady(Groove::Waltz, 84.0, 30.0).with_seed(8),
        SongSpec::steady(Groove::Waltz, 120.0, 30.0).with_seed(9),
    ]
}

/// Locks within 4 beats: from the fifth true beat on, every true beat has a given beat within
/// 70 ms and every given beat a true one.
#[test]
fn locks_on_a_steady_song_within_four_beats() {
    let mut late = Vec::new();
    for spec in steady_cases() {
        let song = synthesize(&spec, SR);
        let (beats, given_at, tracker) = track_timed(&song.samples, BLOCK);
        let locked = locked_from(&song, &beats);
        // Live: the beats given out within 0.3 s of their time (not in the first decision's
        // burst of the beats already heard).
        let live: Vec<f64> = beats
            .iter()
            .zip(&given_at)
            .filter(|(b, at)| *at - *b <= 0.3)
            .map(|(b, _)| *b)
            .collect();
        let live_lock = locked_from(&song, &live);
        eprintln!(
            "{:32} locked from beat {:?}, live from beat {:?}, tempo {:.1} bpm, confidence {:.2}",
            spec.name(),
            locked,
            live_lock.map(|l| l.0),
            tracker.tempo_bpm(),
            tracker.confidence()
        );
        if locked.is_none_or(|(i, _)| i > 4) {
            late.push(spec.name());
        }
    }
    assert!(late.is_empty(), "not locked within 4 beats: {late:?}");
}

#[test]
fn zz_debug() {
    for spec in [SongSpec::steady(Groove::Waltz, 84.0, 12.0).with_seed(8)] {
        let song = synthesize(&spec, SR);
        let mut tracker = OnlineBeatTracker::new(SR);
        for (i, chunk) in song.samples.chunks(SR as usize / 4).enumerate() {
            let d = tracker.push(chunk);
            eprintln!("{:5.2}s tempo {:6.1} next {:?} decided {:?}", (i + 1) as f64 * 0.25, tracker.tempo_bpm(), tracker.next_beat(), d);
        }
        eprintln!("truth {:?}", &song.beats[..12]);
    }
}
