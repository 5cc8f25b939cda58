//! The whole generator on dances whose relation to the music is known: a figure that walks
//! forward and nods once per beat of a click track. Trained on two such dances at 100 and 120
//! bpm, it must nod on the beats of a song at another tempo, travel, be deterministic per
//! seed, and dance the same after a save and load.

use bvh::Bvh;
use choreography::{DanceOptions, GraphOptions, Library, TrainingPair, analyse_song, dance};
use metrics::PointMotion;

const SR: u32 = 22_050;
const FPS: f64 = 25.0;

/// Clicks (short decaying bursts) at `period`, `period * 2`, ... for `seconds`.
fn clicks(period: f64, seconds: f64) -> Vec<f32> {
    let mut signal = vec![0.0f32; (seconds * f64::from(SR)) as usize];
    let mut t = period;
    while t < seconds {
        let start = (t * f64::from(SR)) as usize;
        for (n, sample) in signal.iter_mut().skip(start).take(600).enumerate() {
            *sample = 0.8 * (n as f32 * 0.35).sin() * (-(n as f32) / 120.0).exp();
        }
        t += period;
    }
    signal
}

/// A root that walks along +Z at 30 cm/s and a head that nods forward and back once per
/// beat, upright (angle 0) exactly on the beats.
fn nodding_walk(period: f64, seconds: f64) -> Bvh {
    let frames = (seconds * FPS) as usize;
    let mut text = String::from(
        "HIERARCHY\nROOT Hips\n{\n  OFFSET 0 0 0\n  CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation\n  JOINT Head\n  {\n    OFFSET 0 50 0\n    CHANNELS 3 Zrotation Xrotation Yrotation\n    End Site\n    {\n      OFFSET 0 20 0\n    }\n  }\n}\nMOTION\n",
    );
    text.push_str(&format!("Frames: {frames}\nFrame Time: {}\n", 1.0 / FPS));
    for f in 0..frames {
        let t = f as f64 / FPS;
        let nod = 40.0 * (std::f64::consts::PI * t / period).sin().abs();
        text.push_str(&format!("0 90 {:.4} 0 0 0 0 {nod:.4} 0\n", 30.0 * t));
    }
    Bvh::parse(&text).unwrap()
}

fn pair(name: &str, period: f64, seconds: f64) -> TrainingPair {
    TrainingPair {
        name: name.into(),
        motion: nodding_walk(period, seconds),
        samples: clicks(period, seconds),
        sample_rate: SR,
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
    let head_end = world.point_count() - 1;
    let lean: Vec<f64> = (0..world.frame_count)
        .map(|f| {
            let d = world.position(f, head_end) - world.position(f, 1);
            d.z.hypot(d.x).atan2(d.y)
        })
        .collect();
    let upright: Vec<f64> = (1..lean.len() - 1)
        .filter(|&f| lean[f] < lean[f - 1] && lean[f] <= lean[f + 1] && lean[f] < 0.1)
        .map(|f| f as f64 / 26.0)
        .collect();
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
