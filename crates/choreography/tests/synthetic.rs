//! The whole generator on dances whose relation to the music is known: a figure that walks
//! forward and nods once per beat of a click track. Trained on two such dances at 100 and 120
//! bpm, it must nod on the beats of a song at another tempo, travel, be deterministic per
//! seed, and dance the same after a save and load.

use bvh::Bvh;
use choreography::{DanceOptions, GraphOptions, Library, TrainingPair, analyse_song, dance};
use metrics::PointMotion;
use test_support::walkers::{Click, SAMPLE_RATE as SR};

/// The click track of these tests.
fn clicks(period: f64, seconds: f64) -> Vec<f32> {
    test_support::walkers::clicks(period, seconds, Click::Sine)
}

/// Clicks at `first` seconds a beat until `change_s`, then at `second`.
fn two_tempo_clicks(first: f64, second: f64, change_s: f64, seconds: f64) -> Vec<f32> {
    test_support::walkers::two_tempo_clicks(first, second, change_s, seconds, Click::Sine)
}

/// A root that walks along +Z at 30 cm/s and a head that nods 40 degrees forward and back
/// once per beat, upright (angle 0) exactly on the beats.
fn nodding_walk(period: f64, seconds: f64) -> Bvh {
    test_support::walkers::nodding_walk(period, seconds, 40.0, 30.0, |_| [0.0; 3])
}

/// A lean (radians) below which the nodding head counts as upright: the nod swings 40 degrees,
/// and the generator's light smoothing rounds the sharp turn at upright by a few degrees.
const UPRIGHT: f64 = 0.2;

fn pair(name: &str, period: f64, seconds: f64) -> TrainingPair {
    TrainingPair {
        name: name.into(),
        motion: nodding_walk(period, seconds),
        samples: clicks(period, seconds),
        sample_rate: SR,
        style: None,
    }
}

fn library() -> Library {
    let pairs = [pair("slow", 0.6, 40.0), pair("fast", 0.5, 40.0)];
    Library::train(&pairs, &GraphOptions::default(), 2, &mut |_, _| {}).unwrap()
}

#[test]
fn the_dance_nods_on_the_new_songs_beats_and_travels() {
    let library = library();
    let stats = library.stats();
    assert!(stats.units > 100 && stats.jumps > 0, "{stats:?}");
    let samples = clicks(0.55, 30.0);
    let song = analyse_song(&samples, SR, true).unwrap();
    let made = dance(&library, &song, &DanceOptions::default()).unwrap();
    let motion = &made.motion;
    assert_eq!(
        motion.motion.frame_count(),
        (30.0f64 * 26.0).ceil() as usize
    );
    assert!((motion.motion.fps() - 26.0).abs() < 1e-9);

    // The head is upright on the beats: kinematic beats (speed minima of the nod are at its
    // extremes, so look at the nod angle itself) sit on the song's beats.
    let world = motion.world_positions();
    let upright = upright_times(motion);
    let beats: Vec<f64> = song
        .beats
        .iter()
        .copied()
        .filter(|&b| b > 1.0 && b < 29.0)
        .collect();
    let near = beats
        .iter()
        .filter(|&&b| upright.iter().any(|&u| (u - b).abs() < 0.06))
        .count();
    assert!(
        near as f64 >= 0.9 * beats.len() as f64,
        "{near} of {} beats have the head upright within 60 ms",
        beats.len()
    );

    // The metrics crate agrees: one motion cycle per beat of the new song.
    let points = PointMotion::from_bvh(motion);
    let mut warnings = Vec::new();
    let tempo = metrics::tempo::tempo_following(&points, Some(0.55), &mut warnings).unwrap();
    assert!(tempo.distance_to_whole < 0.05, "{tempo:?} {warnings:?}");

    // It travels: the root covers at least half the training dancers' 30 cm/s on average.
    let start = world.position(0, 0);
    let end = world.position(world.frame_count - 1, 0);
    let walked: f64 = (1..world.frame_count)
        .map(|f| {
            let d = world.position(f, 0) - world.position(f - 1, 0);
            d.x.hypot(d.z)
        })
        .sum();
    assert!(
        walked / 30.0 > 15.0,
        "walked {walked} cm, from {start} to {end}"
    );
}

#[test]
fn the_same_seed_gives_the_same_dance_and_another_seed_another() {
    let library = library();
    let song = analyse_song(&clicks(0.55, 20.0), SR, true).unwrap();
    let options = |seed| DanceOptions {
        seed,
        ..DanceOptions::default()
    };
    let a = dance(&library, &song, &options(1)).unwrap();
    let b = dance(&library, &song, &options(1)).unwrap();
    let c = dance(&library, &song, &options(2)).unwrap();
    assert_eq!(a.motion, b.motion);
    let units = |d: &choreography::Dance| d.steps.iter().map(|s| s.unit).collect::<Vec<_>>();
    assert_ne!(units(&a), units(&c));
}

#[test]
fn a_saved_library_loads_back_and_dances_alike() {
    let library = library();
    let dir = tempfile::tempdir().unwrap();
    let folder = dir.path().join("choreography");
    library.save(&folder).unwrap();
    // Saving again replaces the folder whole.
    library.save(&folder).unwrap();
    let loaded = Library::load(&folder).unwrap();
    // JSON keeps every field; floats to within their last digit.
    assert_eq!(loaded.units.len(), library.units.len());
    for (a, b) in loaded.units.iter().zip(&library.units) {
        assert_eq!(
            (a.clip, a.bar_position, a.next),
            (b.clip, b.bar_position, b.next)
        );
        assert!((a.start_s - b.start_s).abs() < 1e-12 && (a.end_s - b.end_s).abs() < 1e-12);
    }
    assert_eq!(loaded.graph, library.graph);
    let song = analyse_song(&clicks(0.55, 10.0), SR, true).unwrap();
    let original = dance(&library, &song, &DanceOptions::default()).unwrap();
    let reloaded = dance(&loaded, &song, &DanceOptions::default()).unwrap();
    assert_eq!(
        original.steps.iter().map(|s| s.unit).collect::<Vec<_>>(),
        reloaded.steps.iter().map(|s| s.unit).collect::<Vec<_>>()
    );
    // 16-bit rotations: the same pose to a few hundredths of a degree.
    let (x, y) = (
        &original.motion.motion.values,
        &reloaded.motion.motion.values,
    );
    let worst = x
        .iter()
        .zip(y)
        .map(|(a, b)| (a - b).abs())
        .fold(0.0, f64::max);
    assert!(worst < 0.05, "largest channel difference {worst}");
    assert!(
        std::fs::read_dir(dir.path()).unwrap().count() == 1,
        "no temporary folder left"
    );
}

#[test]
fn a_damaged_library_is_refused_naming_the_file() {
    let library = library();
    let dir = tempfile::tempdir().unwrap();
    let folder = dir.path().join("choreography");
    library.save(&folder).unwrap();
    std::fs::write(folder.join("root.npy"), b"not numpy").unwrap();
    let error = Library::load(&folder).unwrap_err().to_string();
    assert!(error.contains("root.npy"), "{error}");
    library.save(&folder).unwrap();
    let json = std::fs::read_to_string(folder.join("library.json")).unwrap();
    std::fs::write(
        folder.join("library.json"),
        json.replace("\"clip\":1", "\"clip\":9"),
    )
    .unwrap();
    let error = Library::load(&folder).unwrap_err().to_string();
    assert!(
        error.contains("library.json") && error.contains("clip"),
        "{error}"
    );
}

#[test]
fn bad_options_and_songs_are_refused() {
    let library = library();
    let song = analyse_song(&clicks(0.5, 5.0), SR, true).unwrap();
    let bad = DanceOptions {
        fps: 0.0,
        ..DanceOptions::default()
    };
    assert!(
        dance(&library, &song, &bad)
            .unwrap_err()
            .to_string()
            .contains("fps")
    );
    assert!(analyse_song(&[f32::NAN; 100], SR, true).is_err());
    assert!(analyse_song(&[0.0; 100], 0, true).is_err());
}

/// Times at which the nodding head is upright (its lean has a local minimum near 0).
fn upright_times(motion: &Bvh) -> Vec<f64> {
    upright_times_below(motion, UPRIGHT)
}

/// [`upright_times`] with another threshold of the lean, radians.
fn upright_times_below(motion: &Bvh, upright: f64) -> Vec<f64> {
    let world = motion.world_positions();
    let head_end = world.point_count() - 1;
    let lean: Vec<f64> = (0..world.frame_count)
        .map(|f| {
            let d = world.position(f, head_end) - world.position(f, 1);
            d.z.hypot(d.x).atan2(d.y)
        })
        .collect();
    (1..lean.len() - 1)
        .filter(|&f| lean[f] < lean[f - 1] && lean[f] <= lean[f + 1] && lean[f] < upright)
        .map(|f| f as f64 / motion.motion.fps())
        .collect()
}

#[test]
fn a_song_that_changes_tempo_is_followed_within_two_bars() {
    let library = library();
    let (first, second, change) = (0.6, 0.48, 20.0);
    let samples = two_tempo_clicks(first, second, change, 40.0);
    let song = analyse_song(&samples, SR, true).unwrap();
    let made = dance(&library, &song, &DanceOptions::default()).unwrap();
    let upright = upright_times(&made.motion);
    let median_step = |from: f64, to: f64| -> f64 {
        let mut steps: Vec<f64> = upright
            .windows(2)
            .filter(|w| w[0] >= from && w[1] <= to)
            .map(|w| w[1] - w[0])
            .collect();
        steps.sort_by(f64::total_cmp);
        steps[steps.len() / 2]
    };
    let bar = song.beats_per_bar as f64;
    let before = median_step(2.0, change);
    let after = median_step(change + 2.0 * bar * second, 39.0);
    assert!(
        (before - first).abs() / first < 0.05,
        "before the change: a nod every {before} s"
    );
    assert!(
        (after - second).abs() / second < 0.05,
        "two bars after it: a nod every {after} s"
    );
}

/// A drum loop at 140 bpm (a backbeat of `audio_features::synthetic`, drums alone): not a
/// style of the training data, danced with the built-in library.
#[test]
fn a_drum_loop_outside_the_training_styles_is_danced_on_its_beat() {
    let builtin = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../models/builtin/choreography"
    );
    let library = Library::load(builtin).unwrap();
    let beat = 60.0 / 140.0;
    let seconds = 30.0;
    let spec = audio_features::synthetic::SongSpec::steady(
        audio_features::synthetic::Groove::Backbeat,
        60.0 / beat,
        seconds,
    );
    let signal = audio_features::synthetic::synthesize(&spec.drums_only(), SR).samples;
    let song = analyse_song(&signal, SR, true).unwrap();
    let made = dance(&library, &song, &DanceOptions::default()).unwrap();
    let points = PointMotion::from_bvh(&made.motion);
    let mut warnings = Vec::new();
    let beats: Vec<f64> = made
        .steps
        .iter()
        .map(|s| s.song_s[1] - s.song_s[0])
        .collect();
    let mut sorted = beats.clone();
    sorted.sort_by(f64::total_cmp);
    let danced_beat = sorted[sorted.len() / 2];
    // The tracker hears the kick's half notes (70 bpm); the dance counts the loop's quarter
    // notes, at the pace of the library's 4/4 dances.
    assert!(
        (danced_beat - beat).abs() / beat < 0.05,
        "danced beat {danced_beat} s, tracked {} bpm",
        song.tempo_bpm
    );
    // Every beat, not only the median one: the first and last intervals (the grid extended
    // to the song's ends) included. (Whether the motion's dominant period is a whole number of
    // beats is not asserted on one song: on the validation songs it holds for one real dance
    // of four; `choreo eval` reports it over songs.)
    assert!(
        beats.iter().all(|b| (b - beat).abs() / beat < 0.05),
        "danced beats {beats:?}"
    );
    assert!(metrics::liveliness::mean_joint_speed(&points, &mut warnings).unwrap() > 20.0);
    let world = made.motion.world_positions();
    let walked: f64 = (1..world.frame_count)
        .map(|f| {
            let d = world.position(f, 0) - world.position(f - 1, 0);
            d.x.hypot(d.z)
        })
        .sum();
    assert!(walked > 300.0, "the dancer travels: {walked} cm in 30 s");
}

/// Learning from pairs analysed one by one (as `choreo train` does while it decodes) gives the
/// library that training on the pairs with their samples gives, file for file; progress is
/// reported once per pair.
#[test]
fn a_library_learnt_from_analysed_pairs_is_the_trained_library() {
    let pairs = [pair("slow", 0.6, 40.0), pair("fast", 0.5, 40.0)];
    let mut calls = Vec::new();
    let trained = Library::train(&pairs, &GraphOptions::default(), 2, &mut |done, total| {
        calls.push((done, total))
    })
    .unwrap();
    assert_eq!(calls, [(1, 2), (2, 2)]);
    let analysed: Vec<_> = pairs.iter().map(|p| p.analyse().unwrap()).collect();
    let learnt = Library::learn(&analysed, &GraphOptions::default()).unwrap();
    assert_eq!(learnt.to_files().unwrap(), trained.to_files().unwrap());
    assert!(Library::learn(&[], &GraphOptions::default()).is_err());
}

/// The live dancer fed a beat grid as a tracker would give it (after each 23-ms block, the
/// next beat and the period): it nods on the given beats, also after the tempo changes from
/// 0.55 to 0.45 s a beat, and a prediction that moves mid-beat is followed. Its frames are
/// whole BVH frames of its skeleton, one per 1/26 s heard.
#[test]
fn the_live_dance_nods_on_the_beats_it_is_given() {
    use choreography::live::LiveDance;
    let library = library();
    let metre = library.units[0].beats_per_bar;
    let mut live = LiveDance::new(&library, metre, 3, 26.0).unwrap();
    // Beats every 0.55 s until 15.4 s, then every 0.45 s; until 1 s no tempo is known.
    let mut beats = vec![0.0];
    while *beats.last().unwrap() < 30.0 {
        let last = *beats.last().unwrap();
        beats.push(last + if last < 15.3 { 0.55 } else { 0.45 });
    }
    let block = 512.0 / 22_050.0;
    let mut values = Vec::new();
    let mut heard: f64 = 0.0;
    while heard < 30.0 {
        heard += block;
        let next = beats.iter().copied().find(|&b| b > heard);
        let period = if heard < 15.4 { 0.55 } else { 0.45 };
        let known = heard >= 1.0;
        // Between 20 and 20.2 s the tracker wavers: its prediction is 60 ms late.
        let next = next.map(|b| {
            if (20.0..20.2).contains(&heard) {
                b + 0.06
            } else {
                b
            }
        });
        for frame in live
            .frames_until(heard, next.filter(|_| known), known.then_some(period))
            .unwrap()
        {
            values.extend(frame);
        }
    }
    let mut motion = live.skeleton().unwrap();
    assert_eq!(live.frame_count(), (heard * 26.0).floor() as usize + 1);
    motion.motion.values = values;
    assert_eq!(motion.motion.frame_count(), live.frame_count());
    assert!(motion.motion.values.iter().all(|v| v.is_finite()));
    // The shown motion lags the computed one by the smoothing's delay (documented, 58 ms),
    // and the smoothing rounds the nod's sharp turn at upright (a looser upright than the
    // offline dance's).
    let lag = live.smoothing_lag_s();
    assert!(lag > 0.0 && lag < 0.07, "{lag}");
    let upright: Vec<f64> = upright_times_below(&motion, 1.5 * UPRIGHT)
        .iter()
        .map(|u| u - lag)
        .collect();
    let scored: Vec<f64> = beats
        .iter()
        .copied()
        .filter(|&b| b > 2.0 && b < 29.5)
        .collect();
    let near = scored
        .iter()
        .filter(|&&b| upright.iter().any(|&u| (u - b).abs() < 0.06))
        .count();
    assert!(
        near as f64 >= 0.85 * scored.len() as f64,
        "{near} of {} beats have the head upright within 60 ms",
        scored.len()
    );
    // After the change too: the faster beats are nodded on within two bars.
    let after: Vec<f64> = scored
        .iter()
        .copied()
        .filter(|&b| b > 15.4 + 8.0 * 0.45)
        .collect();
    let near_after = after
        .iter()
        .filter(|&&b| upright.iter().any(|&u| (u - b).abs() < 0.06))
        .count();
    assert!(
        near_after as f64 >= 0.85 * after.len() as f64,
        "{near_after} of {}",
        after.len()
    );
    // It travels, as the walkers do.
    let world = motion.world_positions();
    let walked = (world.position(world.frame_count - 1, 0) - world.position(0, 0)).length();
    assert!(walked > 100.0, "walked {walked}");
}
