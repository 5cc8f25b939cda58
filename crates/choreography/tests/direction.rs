//! Directed dances (issue 24) on a library whose clips differ in a known way: figures that
//! walk forward and nod once per beat of a click track, with nods of different sizes (so their
//! units differ in speed) and clips labelled with styles of different metres.

use bvh::Bvh;
use choreography::{
    ChoreographyError, DanceOptions, Direction, GraphOptions, Library, SongAnalysis, TrainingPair,
    analyse_song, dance, dance_directed,
};
use test_support::walkers::{Click, SAMPLE_RATE as SR};

const PERIOD: f64 = 0.5;

/// Clicks (short decaying bursts) every `period` seconds for `seconds`.
fn clicks(period: f64, seconds: f64) -> Vec<f32> {
    test_support::walkers::clicks(period, seconds, Click::Sine)
}

/// A root walking along +Z at `walk` cm/s and a head nodding `nod` degrees once a beat.
fn nodding_walk(nod: f64, walk: f64, seconds: f64) -> Bvh {
    test_support::walkers::nodding_walk(PERIOD, seconds, nod, walk, |_| [0.0; 3])
}

fn pair(name: &str, nod: f64, walk: f64) -> TrainingPair {
    TrainingPair {
        name: name.into(),
        motion: nodding_walk(nod, walk, 30.0),
        samples: clicks(PERIOD, 30.0),
        sample_rate: SR,
        style: None,
    }
}

/// Three clips: calm (small nods, slow walk), middle and lively (large nods, fast walk).
fn library() -> Library {
    let pairs = [
        pair("calm", 10.0, 20.0),
        pair("middle", 30.0, 30.0),
        pair("lively", 60.0, 40.0),
    ];
    Library::train(&pairs, &GraphOptions::default(), 2, &mut |_, _| {}).unwrap()
}

/// The library with clip 0 a waltz (bars of three) and clips 1 and 2 rumbas (bars of four).
fn styled_library() -> Library {
    let mut library = library();
    for (clip, style) in library.clips.iter_mut().zip(["waltz", "rumba", "rumba"]) {
        clip.style = Some(style.into());
    }
    let mut index_in_clip = vec![0; library.clips.len()];
    for unit in &mut library.units {
        let metre = if unit.clip == 0 { 3 } else { 4 };
        unit.beats_per_bar = metre;
        unit.bar_position = index_in_clip[unit.clip] % metre;
        index_in_clip[unit.clip] += 1;
    }
    library
}

/// A click song heard clearly in `metre`.
fn song_in(metre: usize) -> SongAnalysis {
    let mut song = analyse_song(&clicks(PERIOD, 20.0), SR, true).unwrap();
    song.beats_per_bar = metre;
    song.downbeat_phase = 0;
    song.metre_confidence = 0.9;
    song
}

fn styled(style: &str, force: bool) -> Direction {
    Direction {
        style: Some(style.into()),
        force_style: force,
        ..Direction::default()
    }
}

fn clip_names(made: &choreography::Dance) -> Vec<String> {
    let mut names: Vec<String> = made.steps.iter().map(|s| s.clip.clone()).collect();
    names.sort();
    names.dedup();
    names
}

#[test]
fn a_style_dances_only_its_units_in_its_metre() {
    let library = styled_library();
    let song = song_in(4);
    let made = dance_directed(
        &library,
        &song,
        &DanceOptions::default(),
        &styled("rumba", false),
    )
    .unwrap();
    assert_eq!(made.beats_per_bar, 4);
    for step in &made.steps {
        // The step's unit index is the full library's.
        let unit = &library.units[step.unit];
        assert_eq!(library.clips[unit.clip].name, step.clip);
        assert_eq!(library.clips[unit.clip].style.as_deref(), Some("rumba"));
        assert_eq!(unit.beats_per_bar, 4);
    }
    assert!(
        made.notes
            .iter()
            .any(|n| n.contains("danced rumba (asked)"))
    );
    // The waltz on a song in three.
    let made = dance_directed(
        &library,
        &song_in(3),
        &DanceOptions::default(),
        &styled("waltz", false),
    )
    .unwrap();
    assert_eq!(clip_names(&made), vec!["calm".to_string()]);
    assert_eq!(made.beats_per_bar, 3);
}

#[test]
fn a_style_of_another_metre_is_refused_unless_forced() {
    let library = styled_library();
    let song = song_in(4);
    let options = DanceOptions::default();
    let error = dance_directed(&library, &song, &options, &styled("waltz", false)).unwrap_err();
    let message = error.to_string();
    assert!(matches!(error, ChoreographyError::StyleMetre { .. }));
    assert!(
        message.contains("waltz is danced in 3 beats a bar and the song is heard in 4")
            && message.contains("--force"),
        "{message}"
    );
    let forced = dance_directed(&library, &song, &options, &styled("waltz", true)).unwrap();
    assert_eq!(forced.beats_per_bar, 3);
    assert_eq!(clip_names(&forced), vec!["calm".to_string()]);
    // Bars of three from the song's first downbeat: every third step is a downbeat unit.
    for (k, step) in forced.steps.iter().enumerate() {
        assert_eq!(library.units[step.unit].bar_position, k % 3, "step {k}");
    }
    // A rumba (in four) on a song in three is refused the same way.
    let error = dance_directed(&library, &song_in(3), &options, &styled("rumba", false));
    assert!(error.unwrap_err().to_string().contains("heard in 3"));
    // A song in two fits a style in four.
    assert!(dance_directed(&library, &song_in(2), &options, &styled("rumba", false)).is_ok());
}

#[test]
fn an_unknown_style_lists_the_librarys_and_a_library_without_styles_says_so() {
    let options = DanceOptions::default();
    let error = dance_directed(
        &styled_library(),
        &song_in(4),
        &options,
        &styled("salsa", false),
    )
    .unwrap_err()
    .to_string();
    assert!(
        error.contains("\"salsa\"") && error.contains("rumba, waltz"),
        "{error}"
    );
    let error = dance_directed(&library(), &song_in(4), &options, &styled("rumba", false))
        .unwrap_err()
        .to_string();
    assert!(error.contains("no styles"), "{error}");
}

/// The mean of the units' pose speeds (the motion descriptor's first value) over a dance.
fn mean_unit_speed(library: &Library, made: &choreography::Dance) -> f64 {
    made.steps
        .iter()
        .map(|s| f64::from(library.units[s.unit].motion[0]))
        .sum::<f64>()
        / made.steps.len() as f64
}

/// How far the root travels over the dance, summed frame to frame.
fn travel(made: &choreography::Dance) -> f64 {
    let world = made.motion.world_positions();
    (1..world.frame_count)
        .map(|f| {
            let d = world.position(f, 0) - world.position(f - 1, 0);
            d.x.hypot(d.z)
        })
        .sum()
}

#[test]
fn energy_chooses_livelier_units_and_longer_travel() {
    let library = library();
    let song = analyse_song(&clicks(PERIOD, 20.0), SR, true).unwrap();
    let options = DanceOptions::default();
    let at = |energy: f64| {
        let direction = Direction {
            energy: Some(energy),
            ..Direction::default()
        };
        dance_directed(&library, &song, &options, &direction).unwrap()
    };
    let dances: Vec<_> = [0.0, 0.2, 0.5, 0.8, 1.0].into_iter().map(at).collect();
    let speeds: Vec<f64> = dances
        .iter()
        .map(|d| mean_unit_speed(&library, d))
        .collect();
    for pair in speeds.windows(2) {
        assert!(pair[0] <= pair[1], "{speeds:?}");
    }
    // (The default dance already keeps to the calm clip, the nearest to the click's music.)
    assert!(speeds[2] < speeds[3] && speeds[0] < speeds[4], "{speeds:?}");
    let travels: Vec<f64> = dances.iter().map(travel).collect();
    assert!(
        travels[0] < travels[2] && travels[2] < travels[4],
        "{travels:?}"
    );
    // 0.5 asks nothing: the default dance.
    assert_eq!(
        dances[2].motion,
        dance(&library, &song, &options).unwrap().motion
    );
}

#[test]
fn a_livelier_dance_keeps_the_style_of_the_default_dance() {
    let song = analyse_song(&clicks(PERIOD, 20.0), SR, true).unwrap();
    let options = DanceOptions::default();
    let lively = Direction {
        energy: Some(1.0),
        ..Direction::default()
    };
    // Without styles, energy 1 dances units of the lively clip.
    let plain = library();
    let made = dance_directed(&plain, &song, &options, &lively).unwrap();
    assert!(
        clip_names(&made).contains(&"lively".to_string()),
        "{:?}",
        clip_names(&made)
    );
    // The calm and middle clips rumbas, the lively one a tango, all in four: the default dance
    // is mostly a rumba (it keeps to the calm clip), and its lively version all rumba, from
    // livelier rumba units.
    let mut library = library();
    for (clip, style) in library.clips.iter_mut().zip(["rumba", "rumba", "tango"]) {
        clip.style = Some(style.into());
    }
    let steps_in = |dance: &choreography::Dance, clip: &str| {
        dance.steps.iter().filter(|s| s.clip == clip).count()
    };
    let default = dance(&library, &song, &options).unwrap();
    assert!(2 * steps_in(&default, "lively") < default.steps.len());
    let made = dance_directed(&library, &song, &options, &lively).unwrap();
    assert_eq!(steps_in(&made, "lively"), 0, "{:?}", clip_names(&made));
    assert!(mean_unit_speed(&library, &made) > mean_unit_speed(&library, &default));
    // An asked style is danced as asked: the kept style is only the automatic choice's.
    let tango = Direction {
        style: Some("tango".into()),
        ..lively.clone()
    };
    let made = dance_directed(&library, &song_in(4), &options, &tango).unwrap();
    assert_eq!(clip_names(&made), vec!["lively".to_string()]);
}

#[test]
fn an_energy_outside_zero_to_one_is_refused_naming_the_option() {
    let library = library();
    let song = song_in(4);
    for energy in [-0.1, 1.5, f64::NAN, f64::INFINITY] {
        let direction = Direction {
            energy: Some(energy),
            ..Direction::default()
        };
        let error =
            dance_directed(&library, &song, &DanceOptions::default(), &direction).unwrap_err();
        assert!(
            matches!(error, ChoreographyError::Option { name: "energy", .. }),
            "{error}"
        );
    }
}

#[test]
fn styles_are_saved_and_a_library_without_them_loads() {
    let dir = tempfile::tempdir().unwrap();
    let plain = library();
    let files = plain.to_files().unwrap();
    let json = String::from_utf8(files[0].1.clone()).unwrap();
    // Without styles the file is as before clips had them.
    assert!(!json.contains("\"style\""));
    plain.save(dir.path().join("plain")).unwrap();
    let loaded = Library::load(dir.path().join("plain")).unwrap();
    assert!(loaded.clips.iter().all(|c| c.style.is_none()));
    styled_library().save(dir.path().join("styled")).unwrap();
    let loaded = Library::load(dir.path().join("styled")).unwrap();
    let styles: Vec<Option<&str>> = loaded.clips.iter().map(|c| c.style.as_deref()).collect();
    assert_eq!(styles, vec![Some("waltz"), Some("rumba"), Some("rumba")]);
    assert_eq!(
        choreography::library_styles(&loaded),
        vec!["rumba".to_string(), "waltz".to_string()]
    );
}
