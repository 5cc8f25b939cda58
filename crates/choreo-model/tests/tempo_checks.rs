//! The tempo checks of `choreo eval --report` with the built-in choreography generator
//! (moved here from the facade's unit tests with the checks, which now live in
//! choreo-evaluation; the built-in model is the facade's).

use choreo_model::choreography::DanceOptions;
use choreo_model::evaluation::{Dancer, LiveDancer};
use choreo_model::tempo_checks::{
    CHANGE_RATES, DRUM_BPM, drum_loop, tempo_checks, write_tempo_checks,
};
use choreo_model::{Choreographer, Method};

#[test]
fn the_built_in_dance_follows_a_drum_loop_and_both_changes_of_tempo() {
    let generator = Choreographer::builtin(Method::Choreography).unwrap();
    follows_a_drum_loop_and_both_changes_of_tempo(&generator);
}

/// The same checks on the live dance, fed block by block as `choreo live --simulate` feeds it:
/// it hears the change as it comes and must follow it within two bars too.
#[test]
fn the_live_dance_follows_a_drum_loop_and_both_changes_of_tempo() {
    let generator = Choreographer::builtin(Method::Choreography).unwrap();
    let live = LiveDancer {
        library: generator.library().unwrap(),
        metre: 4,
    };
    follows_a_drum_loop_and_both_changes_of_tempo(&live);
}

fn follows_a_drum_loop_and_both_changes_of_tempo<D: Dancer>(generator: &D)
where
    D::Error: std::fmt::Debug,
{
    // A drum pattern at 100 bpm as "the song": its tempo is known, so each check's
    // figures have a reference outside the code under test.
    let rate = 22_050;
    let song = drum_loop(100.0, 55.0, rate);
    let checks = tempo_checks(
        generator,
        Some(("drums", &song, rate)),
        &DanceOptions::default(),
    )
    .unwrap();
    assert_eq!(checks.len(), 3);
    let loop_beat = 60.0 / DRUM_BPM;
    assert!(
        (checks[0].before_s - loop_beat).abs() < 0.05 * loop_beat,
        "{}",
        checks[0].before_s
    );
    for (check, rate) in checks[1..].iter().zip(CHANGE_RATES) {
        assert!((check.before_s - 0.6).abs() < 0.03, "{}", check.before_s);
        let after = check.after_s.unwrap();
        assert!(
            (after - 0.6 / rate).abs() < 0.05 * 0.6 / rate,
            "{rate}: {after} s a beat after the change"
        );
        let bars = check.followed_after_bars.unwrap();
        assert!(bars <= 2.0, "{rate}: followed after {bars} bars");
        assert!(check.bars_kept >= 0.8, "{rate}: {}", check.bars_kept);
    }
    let dir = tempfile::tempdir().unwrap();
    let markdown = write_tempo_checks(dir.path(), &checks).unwrap();
    for check in &checks {
        assert!(markdown.contains(check.file));
        let png = std::fs::read(dir.path().join(check.file)).unwrap();
        assert!(png.starts_with(b"\x89PNG"), "{}", check.file);
    }
}
