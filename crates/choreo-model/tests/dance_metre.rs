//! The built-in model dances every song of the synthetic beat test set in the song's metre: a
//! 4/4 groove (four-on-the-floor, backbeat, half-time, shuffle, son clave, at 70-174 bpm, with
//! and without bass and chords, drifting and changing tempo) with cha-cha, rumba and tango units
//! only, never a waltz bar; a 3/4 one with waltz units only; a 6/8 one, two beats a bar, in
//! bars of four (two of its bars at a time), never as a waltz.
//!
//! The built-in library's clips are the Dance-with-Melody training dances, named for their
//! style (`DANCE_W_*` are the waltzes): the style of every step is read off its clip's name.
//! Every dance also draws on more than one of them.

use choreo_model::audio_features::synthetic::{beat_test_set, synthesize};
use choreo_model::{Choreographer, DanceOptions, Method};

const SR: u32 = 22_050;

#[test]
fn every_synthetic_song_is_danced_in_its_own_metre() {
    let model = Choreographer::builtin(Method::Choreography).unwrap();
    let options = DanceOptions::default();
    let specs = beat_test_set();
    let mut wrong = Vec::new();
    for spec in &specs {
        let song = synthesize(spec, SR);
        let dance = model
            .dance_to_samples(&song.samples, SR, &options)
            .unwrap_or_else(|e| panic!("{}: {e}", spec.name()));
        let waltz_steps = dance
            .steps
            .iter()
            .filter(|s| s.clip.starts_with("DANCE_W"))
            .count();
        let dances: std::collections::BTreeSet<&str> =
            dance.steps.iter().map(|s| s.clip.as_str()).collect();
        let triple = song.beats_per_bar == 3;
        let right = if triple {
            dance.beats_per_bar == 3 && waltz_steps == dance.steps.len()
        } else {
            dance.beats_per_bar == 4 && waltz_steps == 0
        };
        eprintln!(
            "{:38} {} beats a bar: danced in {}, {waltz_steps} of {} steps waltz, from {} \
             training dances{}",
            spec.name(),
            song.beats_per_bar,
            dance.beats_per_bar,
            dance.steps.len(),
            dances.len(),
            if right { "" } else { "  WRONG" }
        );
        // Not one training dance copied through (the tango of the library is an island of
        // its graph: a dance that started there would never leave it).
        assert!(
            dances.len() >= 2,
            "{}: danced from {dances:?} only",
            spec.name()
        );
        assert!(!dance.steps.is_empty(), "{}: no steps", spec.name());
        if !right {
            wrong.push(spec.name());
        }
    }
    assert!(wrong.is_empty(), "danced in the wrong metre: {wrong:?}");
}
