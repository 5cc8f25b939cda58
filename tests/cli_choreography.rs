//! The new default generator through the CLI: `choreo dance` re-composes real motion on the
//! song's beats (the dancer travels, and moves with the clicks of a click track), seeds decide
//! the dance, `--method thesis` keeps the thesis network's dance in place; `choreo train`
//! builds a choreography library that `choreo dance --model` uses; `choreo eval` scores every
//! generator and control on the validation split (and, with `--split all`, one table per
//! split); three.js (and Blender, where installed) read
//! the new default's output with its root translation; `choreo render --framing` decides how
//! the camera frames a travelling dance.
//!
//! The tests on the real data import `$CHOREO_DATA/dance-with-melody` (default
//! `/work/shared/data`) first; without it they print "skipped", or fail under `CI=true`.

use bvh::Bvh;
use bvh::rotations::DVec3;
use std::ffi::OsStr;
use std::path::{Path, PathBuf};
use std::process::Command;
use std::sync::OnceLock;
use test_support::skip;

use test_support::cli::{Swing, run, run_ok, write_swinging_motion};

const CHOREO: &str = env!("CARGO_BIN_EXE_choreo");
/// Frames per second of every generated dance.
const FPS: f64 = 26.0;
/// The click track's tempo and length.
const BPM: f64 = 100.0;
const SONG_SECONDS: f64 = 12.0;

/// A click track: a short decaying 1.5 kHz burst (with a thump under it) on every beat at
/// `bpm`, silence between, 22.05 kHz mono.
fn write_clicks(path: &Path, bpm: f64, seconds: f64) {
    const RATE: u32 = 22_050;
    let beat = 60.0 / bpm;
    let samples: Vec<i16> = (0..(seconds * RATE as f64).round() as usize)
        .map(|n| {
            let t = n as f64 / RATE as f64;
            let since = t % beat;
            let value = if since < 0.06 {
                let decay = (-since / 0.012).exp();
                let tau = 2.0 * std::f64::consts::PI;
                decay * (0.6 * (tau * 1500.0 * since).sin() + 0.3 * (tau * 110.0 * since).sin())
            } else {
                0.0
            };
            (value * 30_000.0) as i16
        })
        .collect();
    test_support::write_wav_i16(path, RATE, 1, &samples);
}

/// `choreo dance SONG -o OUT EXTRA...`, read back.
fn dance(song: &Path, out: &Path, extra: &[&str]) -> Bvh {
    let mut args: Vec<&OsStr> = vec!["dance".as_ref(), song.as_ref(), "-o".as_ref(), out.as_ref()];
    args.extend(extra.iter().map(|a| OsStr::new(*a)));
    run_ok(CHOREO, args);
    Bvh::from_path(out).unwrap()
}

/// The click track (100 bpm, 12 s) in `dir`, danced to with the new default.
fn default_dance(dir: &Path) -> (PathBuf, Bvh) {
    let song = dir.join("clicks.wav");
    write_clicks(&song, BPM, SONG_SECONDS);
    let out = dir.join("dance.bvh");
    let bvh = dance(&song, &out, &[]);
    (out, bvh)
}

/// The root joint's world position in every frame.
fn root_path(bvh: &Bvh) -> Vec<DVec3> {
    let world = bvh.world_positions();
    let root = bvh
        .skeleton
        .joints
        .iter()
        .position(|j| j.parent.is_none())
        .unwrap();
    (0..bvh.motion.frame_count())
        .map(|frame| world.position(frame, root))
        .collect()
}

/// Length of the root's path on the floor (x, z), file units.
fn horizontal_path_length(path: &[DVec3]) -> f64 {
    path.windows(2)
        .map(|w| (w[1].x - w[0].x).hypot(w[1].z - w[0].z))
        .sum()
}

/// Whether the root joint has all three position channels.
fn root_has_position_channels(bvh: &Bvh) -> bool {
    let root = bvh
        .skeleton
        .joints
        .iter()
        .find(|j| j.parent.is_none())
        .unwrap();
    ["Xposition", "Yposition", "Zposition"]
        .iter()
        .all(|name| root.channels.iter().any(|c| c.name() == *name))
}

#[test]
fn the_default_dance_travels() {
    let dir = tempfile::tempdir().unwrap();
    let (_, bvh) = default_dance(dir.path());

    assert!(
        (bvh.motion.fps() - FPS).abs() < 1e-6,
        "{} fps",
        bvh.motion.fps()
    );
    let frames = (SONG_SECONDS * FPS).ceil() as usize;
    assert_eq!(bvh.motion.frame_count(), frames);

    // Not a pose-only dance: the root has position channels, and it moves across the floor.
    assert!(root_has_position_channels(&bvh));
    let path = root_path(&bvh);
    let travelled = horizontal_path_length(&path);
    eprintln!("the root travels {travelled:.0} cm in {SONG_SECONDS} s");
    assert!(travelled > 50.0, "the root travels {travelled:.1} cm");
}

/// The dance's kinematic rhythm follows the clicks: the dominant period of its joint speed is
/// a whole number of beats, for every seed. Measured over 30 s: over 12 s the dominant period
/// of a dance of 20 beats is too noisy a statistic (at 12 s it was a whole number of beats for
/// 3 of 6 seeds with the librosa beat tracker's library, 1 of 6 with this one; at 30 s for 2 of
/// 6 and 6 of 6).
#[test]
fn the_default_dance_moves_in_whole_beats_of_the_clicks() {
    let dir = tempfile::tempdir().unwrap();
    let song = dir.path().join("clicks.wav");
    write_clicks(&song, BPM, 30.0);
    for seed in ["0", "1", "2"] {
        let out = dir.path().join(format!("dance-{seed}.bvh"));
        let bvh = dance(&song, &out, &["--seed", seed]);
        let motion = metrics::PointMotion::from_bvh(&bvh);
        let mut warnings = Vec::new();
        let tempo = metrics::tempo::tempo_following(&motion, Some(60.0 / BPM), &mut warnings)
            .unwrap_or_else(|| panic!("seed {seed}: no dominant period: {warnings:?}"));
        eprintln!(
            "seed {seed}: dominant period {:.3} s = {:.3} beats (distance to whole {:.3})",
            tempo.period_s, tempo.ratio, tempo.distance_to_whole
        );
        assert!(
            tempo.distance_to_whole < 0.1,
            "seed {seed}: period {:.3} s is {:.3} beats of 0.6 s: {:.3} from a whole number ({warnings:?})",
            tempo.period_s,
            tempo.ratio,
            tempo.distance_to_whole
        );
    }
}

#[test]
fn a_seed_decides_the_dance() {
    let dir = tempfile::tempdir().unwrap();
    let song = dir.path().join("clicks.wav");
    write_clicks(&song, BPM, 8.0);
    let [one, again, two] = ["one.bvh", "again.bvh", "two.bvh"].map(|n| dir.path().join(n));
    dance(&song, &one, &["--seed", "1"]);
    dance(&song, &again, &["--seed", "1"]);
    dance(&song, &two, &["--seed", "2"]);
    let read = |path: &Path| std::fs::read(path).unwrap();
    assert!(
        read(&one) == read(&again),
        "--seed 1 twice gave different files"
    );
    assert!(
        read(&one) != read(&two),
        "--seed 1 and --seed 2 gave the same file"
    );
}

#[test]
fn dance_features_and_stretch_never_overwrite_their_input() {
    let dir = tempfile::tempdir().unwrap();
    let song = dir.path().join("song.wav");
    write_clicks(&song, BPM, 3.0);
    let before = std::fs::read(&song).unwrap();
    let same = dir.path().join(".").join("song.wav");
    for args in [
        vec!["dance", "SONG", "-o", "OUT"],
        vec!["features", "SONG", "-o", "OUT"],
        vec!["stretch", "SONG", "--rate", "1.2", "-o", "OUT"],
    ] {
        let args: Vec<&OsStr> = args
            .iter()
            .map(|a| match *a {
                "SONG" => song.as_os_str(),
                "OUT" => same.as_os_str(),
                other => other.as_ref(),
            })
            .collect();
        let output = run(CHOREO, &args);
        assert!(!output.status.success(), "{args:?}");
        let stderr = String::from_utf8_lossy(&output.stderr);
        assert!(stderr.contains("the output is the input file"), "{stderr}");
        assert_eq!(
            std::fs::read(&song).unwrap(),
            before,
            "{args:?} changed the song"
        );
    }
}

#[test]
fn method_thesis_dances_in_place() {
    let dir = tempfile::tempdir().unwrap();
    let song = dir.path().join("clicks.wav");
    write_clicks(&song, BPM, 6.0);
    let out = dir.path().join("thesis.bvh");
    let bvh = dance(&song, &out, &["--method", "thesis"]);
    assert_eq!(bvh.motion.frame_count(), (6.0 * FPS).ceil() as usize);
    let path = root_path(&bvh);
    let moved = path.iter().map(|p| p.distance(path[0])).fold(0.0, f64::max);
    assert!(moved < 1e-6, "the thesis dance's root moves {moved} units");
    // It does dance: the pose changes (the last point is at the end of a limb).
    let world = bvh.world_positions();
    let last = world.point_count() - 1;
    let reach = (1..bvh.motion.frame_count())
        .map(|f| world.position(f, last).distance(world.position(0, last)))
        .fold(0.0, f64::max);
    assert!(reach > 1e-3, "the thesis dance does not move at all");
}

#[test]
fn an_unknown_method_fails_with_one_line_naming_the_accepted_values() {
    let dir = tempfile::tempdir().unwrap();
    let song = dir.path().join("clicks.wav");
    write_clicks(&song, BPM, 2.0);
    let out = dir.path().join("x.bvh");
    let output = run(
        CHOREO,
        [
            "dance".as_ref(),
            song.as_os_str(),
            "-o".as_ref(),
            out.as_os_str(),
            "--method".as_ref(),
            "bogus".as_ref(),
        ],
    );
    assert!(!output.status.success());
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert!(
        stderr.starts_with("error: ")
            && stderr.contains("bogus")
            && stderr.contains("choreography")
            && stderr.contains("thesis"),
        "{stderr}"
    );
    // One line of error; clap adds its hint "For more information, try '--help'." to every
    // argument error (src/main.rs lets clap print them).
    let lines: Vec<&str> = stderr
        .lines()
        .filter(|l| !l.trim().is_empty() && !l.starts_with("For more information, try"))
        .collect();
    assert_eq!(lines.len(), 1, "{stderr}");
    assert!(!out.exists());
}

/// The shared Dance-with-Melody folder, or `None` after [`skip`].
fn shared_dance_with_melody(test: &str) -> Option<PathBuf> {
    test_support::shared_path(test, "dance-with-melody")
}

/// `choreo dataset import dance-with-melody SHARED DIR/data`: the imported data set.
fn import_data(test: &str, dir: &Path) -> Option<PathBuf> {
    let source = shared_dance_with_melody(test)?;
    let data = dir.join("data");
    run_ok(
        CHOREO,
        [
            "dataset".as_ref(),
            "import".as_ref(),
            "dance-with-melody".as_ref(),
            source.as_os_str(),
            data.as_os_str(),
        ],
    );
    assert!(data.join("dataset.toml").is_file());
    Some(data)
}

const LIBRARY_FILES: [&str; 3] = ["library.json", "rotations.npy", "root.npy"];

#[test]
fn train_builds_a_library_that_dance_uses() {
    let test = "train_builds_a_library_that_dance_uses";
    let dir = tempfile::tempdir().unwrap();
    let Some(data) = import_data(test, dir.path()) else {
        return;
    };
    let model = dir.path().join("model");
    let stdout = run_ok(
        CHOREO,
        [
            "train".as_ref(),
            data.as_os_str(),
            "-o".as_ref(),
            model.as_os_str(),
        ],
    );
    // A second run does not replace the library without --overwrite.
    let library = std::fs::read(model.join("choreography/library.json")).unwrap();
    let refused = run(
        CHOREO,
        [
            "train".as_ref(),
            data.as_os_str(),
            "-o".as_ref(),
            model.as_os_str(),
        ],
    );
    assert!(!refused.status.success());
    let stderr = String::from_utf8_lossy(&refused.stderr);
    assert!(
        stderr.contains("--overwrite") && stderr.contains("library.json"),
        "{stderr}"
    );
    assert_eq!(
        std::fs::read(model.join("choreography/library.json")).unwrap(),
        library
    );
    assert!(stdout.contains("units"), "{stdout}");
    for name in LIBRARY_FILES {
        let path = model.join("choreography").join(name);
        assert!(
            path.is_file() && path.metadata().unwrap().len() > 0,
            "{} is missing:\n{stdout}",
            path.display()
        );
    }
    // Only the choreography library: no thesis network was trained.
    assert!(!model.join("MODEL").exists());

    let song = dir.path().join("clicks.wav");
    write_clicks(&song, BPM, SONG_SECONDS);
    let ours = dir.path().join("ours.bvh");
    let builtin = dir.path().join("builtin.bvh");
    let bvh = dance(&song, &ours, &["--model", model.to_str().unwrap()]);
    dance(&song, &builtin, &[]);
    assert_eq!(
        bvh.motion.frame_count(),
        (SONG_SECONDS * FPS).ceil() as usize
    );
    assert!(root_has_position_channels(&bvh));
    let travelled = horizontal_path_length(&root_path(&bvh));
    assert!(travelled > 50.0, "the root travels {travelled:.1} cm");

    // The same song and seed give the same dance only from the same library:
    // models/builtin/choreography (embedded in the binary) was built from this data.
    let builtin_dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("models/builtin/choreography");
    let same_library = |model: &Path| {
        LIBRARY_FILES.iter().all(|name| {
            std::fs::read(model.join("choreography").join(name)).ok()
                == std::fs::read(builtin_dir.join(name)).ok()
        })
    };
    let read = |path: &Path| std::fs::read(path).unwrap();
    eprintln!(
        "the library trained on the whole data set is the built-in's: {}",
        same_library(&model)
    );
    assert_eq!(read(&ours) == read(&builtin), same_library(&model));

    // A library of four dances is not the built-in's, and `--model` dances with it.
    let subset = dir.path().join("four");
    run_ok(
        CHOREO,
        [
            "dataset".as_ref(),
            "subset".as_ref(),
            data.as_os_str(),
            "--pairs".as_ref(),
            "DANCE_C_2,DANCE_R_2,DANCE_T_5,DANCE_W_1".as_ref(),
            "--split".as_ref(),
            "train".as_ref(),
            "-o".as_ref(),
            subset.as_os_str(),
        ],
    );
    let small = dir.path().join("small-model");
    run_ok(
        CHOREO,
        [
            "train".as_ref(),
            subset.as_os_str(),
            "-o".as_ref(),
            small.as_os_str(),
        ],
    );
    assert!(!same_library(&small));
    let from_small = dir.path().join("small.bvh");
    let bvh = dance(&song, &from_small, &["--model", small.to_str().unwrap()]);
    assert_eq!(
        bvh.motion.frame_count(),
        (SONG_SECONDS * FPS).ceil() as usize
    );
    assert!(
        read(&from_small) != read(&builtin),
        "--model with another library gave the built-in's dance"
    );
}

#[test]
fn train_with_epochs_and_no_method_trains_the_thesis_network() {
    // A tiny data set (two generated pairs) and a tiny network, as tests/cli_dataset_train.rs.
    let dir = tempfile::tempdir().unwrap();
    let all = dir.path().join("all");
    std::fs::create_dir_all(all.join("songs")).unwrap();
    write_motion(&all.join("a.bvh"), 52);
    write_motion(&all.join("b.bvh"), 40);
    write_clicks(&all.join("songs/a.wav"), 120.0, 2.0);
    write_clicks(&all.join("songs/b.wav"), 90.0, 1.6);
    std::fs::write(
        all.join("dataset.toml"),
        "[[pair]]\nmotion = \"a.bvh\"\naudio = \"songs/a.wav\"\nsplit = \"train\"\n\n\
         [[pair]]\nmotion = \"b.bvh\"\naudio = \"songs/b.wav\"\nsplit = \"val\"\n",
    )
    .unwrap();
    let config = dir.path().join("config.toml");
    std::fs::write(
        &config,
        "fps = 26.0\n[model]\ninput_dim = 755\njoints = 2\nhidden = 8\nlstm_layers = 1\n\
         dropout = 0.0\n[training]\nlearning_rate = 0.01\nadam_epsilon = 0.0000001\nepochs = 5\n\
         early_stopping_patience = 0\nearly_stopping_min_delta = 0.0\ngradient_clip_norm = 1.0\n\
         checkpoint_every_steps = 0\nseed = 1\n[training.windows]\nlength = 0\nstride = 16\n\
         batch_size = 1\n",
    )
    .unwrap();
    let model = dir.path().join("model");
    let stdout = run_ok(
        CHOREO,
        [
            "train".as_ref(),
            all.as_os_str(),
            "-o".as_ref(),
            model.as_os_str(),
            "--config".as_ref(),
            config.as_os_str(),
            "--epochs".as_ref(),
            "1".as_ref(),
        ],
    );
    // The network trained for the one epoch asked for (the config says 5), and no library.
    let epochs: Vec<&str> = stdout.lines().filter(|l| l.starts_with("epoch")).collect();
    assert_eq!(epochs.len(), 1, "{stdout}");
    assert!(stdout.contains(", 1 epoch in "), "{stdout}");
    assert!(model.join("MODEL").is_file(), "{stdout}");
    assert!(!model.join("choreography").exists(), "{stdout}");

    // Training again into the trained model neither resumes nor replaces it by surprise.
    let pointer = std::fs::read(model.join("MODEL")).unwrap();
    let again = |extra: &[&str]| {
        let mut args: Vec<&OsStr> = vec![
            "train".as_ref(),
            all.as_os_str(),
            "-o".as_ref(),
            model.as_os_str(),
            "--config".as_ref(),
            config.as_os_str(),
        ];
        args.extend(extra.iter().map(|a| OsStr::new(*a)));
        run(CHOREO, args)
    };
    let refused = again(&["--epochs", "1"]);
    assert!(!refused.status.success());
    let stderr = String::from_utf8_lossy(&refused.stderr);
    assert!(
        stderr.contains("--overwrite") && stderr.contains("--resume") && stderr.contains("MODEL"),
        "{stderr}"
    );
    assert_eq!(std::fs::read(model.join("MODEL")).unwrap(), pointer);
    assert!(again(&["--epochs", "1", "--overwrite"]).status.success());
    // Zero steps or epochs would publish an untrained model.
    for zero in [["--max-steps", "0"], ["--epochs", "0"]] {
        let output = again(&[zero[0], zero[1], "--overwrite"]);
        assert!(!output.status.success());
        let stderr = String::from_utf8_lossy(&output.stderr);
        assert!(stderr.contains("at least 1"), "{stderr}");
    }

    // The network's options with --method choreography are a mistake, said in one line.
    let output = run(
        CHOREO,
        [
            "train".as_ref(),
            all.as_os_str(),
            "-o".as_ref(),
            dir.path().join("other").as_os_str(),
            "--epochs".as_ref(),
            "1".as_ref(),
            "--method".as_ref(),
            "choreography".as_ref(),
        ],
    );
    assert!(!output.status.success());
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert!(stderr.contains("--method thesis"), "{stderr}");
    assert_eq!(stderr.trim_end().lines().count(), 1, "{stderr}");
}

#[test]
fn eval_scores_every_row_and_the_thesis_regresses_to_the_mean() {
    let test = "eval_scores_every_row_and_the_thesis_regresses_to_the_mean";
    let dir = tempfile::tempdir().unwrap();
    let Some(data) = import_data(test, dir.path()) else {
        return;
    };
    let report = dir.path().join("report");
    let stdout = run_ok(
        CHOREO,
        [
            "eval".as_ref(),
            data.as_os_str(),
            "--no-stretch".as_ref(),
            "--json".as_ref(),
            "--report".as_ref(),
            report.as_os_str(),
            "--style".as_ref(),
            "waltz".as_ref(),
        ],
    );
    assert!(!stdout.contains("NaN"), "{stdout}");
    let json: serde_json::Value = serde_json::from_str(&stdout).unwrap();
    let rows = json["dance"]["table"]["rows"].as_array().expect("rows");
    let names: Vec<&str> = rows.iter().filter_map(|r| r["name"].as_str()).collect();
    eprintln!("rows: {names:?}");
    let row = |name: &str| {
        rows.iter()
            .find(|r| r["name"] == name)
            .unwrap_or_else(|| panic!("no row {name:?} in {names:?}"))
    };
    let speed_ratio = |name: &str| {
        row(name)["mean"]["speed_ratio"]
            .as_f64()
            .unwrap_or_else(|| panic!("{name}: no speed ratio"))
    };
    for name in [
        "ground truth",
        "choreography",
        "thesis",
        "music nearest-neighbour",
        "mean pose",
        "random real motion",
        "ground truth against a swapped song",
    ] {
        assert!(
            row(name)["songs_available"].as_u64().unwrap() > 0,
            "{name}: no song"
        );
        eprintln!("{name}: speed ratio {:.3}", speed_ratio(name));
    }
    assert!((speed_ratio("ground truth") - 1.0).abs() < 1e-9);
    let choreography = speed_ratio("choreography");
    assert!(
        choreography > 0.5,
        "choreography speed ratio {choreography}"
    );
    let thesis = speed_ratio("thesis");
    assert!(thesis < 0.5, "thesis speed ratio {thesis}");
    // The nearest-neighbour control jumps from frame to frame of the training set: far more
    // joint speed than the real dancers (it is a control, not a dance).
    let neighbour = speed_ratio("music nearest-neighbour");
    assert!(neighbour > 1.0, "nearest-neighbour speed ratio {neighbour}");
    // The style column: the real dances are recognised as their songs' styles, a held pose as
    // none; the --style row counts its windows against the asked style.
    let style = |name: &str| row(name)["mean"]["style_share"].as_f64();
    assert!(
        style("ground truth").unwrap() > 0.9,
        "{:?}",
        style("ground truth")
    );
    assert_eq!(style("mean pose"), Some(0.0));
    let asked = row("choreography --style waltz");
    assert_eq!(asked["asked_style"], "waltz");
    // A waltz is danced only to the validation songs in three (two of the four): the songs in
    // four, where the generator refuses it, are left out of its row, not failed.
    assert_eq!(
        (
            asked["songs_available"].as_u64(),
            row("choreography")["songs_available"].as_u64()
        ),
        (Some(2), Some(4))
    );
    let targets: Vec<&String> = asked["style_confusion"]["shares"]
        .as_object()
        .unwrap()
        .keys()
        .collect();
    assert_eq!(targets, ["waltz"]);

    let markdown = std::fs::read_to_string(report.join("report.md")).unwrap();
    assert!(markdown.contains("choreography") && markdown.contains("thesis"));
    assert!(!markdown.contains("NaN"));
    let pictures: Vec<PathBuf> = std::fs::read_dir(&report)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "png"))
        .collect();
    assert!(!pictures.is_empty(), "no PNG in {}", report.display());
    for picture in &pictures {
        let bytes = std::fs::read(picture).unwrap();
        assert!(bytes.starts_with(b"\x89PNG"), "{}", picture.display());
        // The report shows it.
        let name = picture.file_name().unwrap().to_string_lossy();
        assert!(markdown.contains(&*name), "report.md does not show {name}");
    }
}

#[test]
fn eval_refuses_a_style_the_classifier_does_not_know_before_dancing() {
    let test = "eval_refuses_a_style_the_classifier_does_not_know_before_dancing";
    let dir = tempfile::tempdir().unwrap();
    let Some(data) = import_data(test, dir.path()) else {
        return;
    };
    let report = dir.path().join("report");
    let output = run(
        CHOREO,
        [
            "eval".as_ref(),
            data.as_os_str(),
            "--style".as_ref(),
            "foxtrot".as_ref(),
            "--report".as_ref(),
            report.as_os_str(),
        ],
    );
    assert!(!output.status.success());
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert!(
        stderr.contains("--style foxtrot") && stderr.contains("waltz"),
        "{stderr}"
    );
    assert!(!report.exists(), "a report was written");
}

#[test]
fn eval_split_all_gives_one_table_per_split_and_random_motion_is_another_dance() {
    let test = "eval_split_all_gives_one_table_per_split_and_random_motion_is_another_dance";
    let dir = tempfile::tempdir().unwrap();
    let Some(data) = import_data(test, dir.path()) else {
        return;
    };
    let report = dir.path().join("report");
    let stdout = run_ok(
        CHOREO,
        [
            "eval".as_ref(),
            data.as_os_str(),
            "--split".as_ref(),
            "all".as_ref(),
            "--no-stretch".as_ref(),
            "--json".as_ref(),
            "--report".as_ref(),
            report.as_os_str(),
        ],
    );
    assert!(!stdout.contains("NaN"), "{stdout}");
    let json: serde_json::Value = serde_json::from_str(&stdout).unwrap();
    let dance = json["dance"].as_object().expect("a table per split");
    assert_eq!(
        dance.keys().map(String::as_str).collect::<Vec<_>>(),
        ["train", "val"]
    );
    let manifest = std::fs::read_to_string(data.join("dataset.toml")).unwrap();
    let val_pairs = manifest.matches("split = \"val\"").count();
    let pairs = manifest.matches("[[pair]]").count();
    for (split, songs) in [("train", pairs - val_pairs), ("val", val_pairs)] {
        let evaluation = &dance[split];
        assert_eq!(evaluation["split"], split);
        let table = &evaluation["table"];
        assert_eq!(table["songs"].as_array().unwrap().len(), songs, "{split}");
        let rows = table["rows"].as_array().expect("rows");
        let row = |name: &str| {
            rows.iter()
                .find(|r| r["name"] == name)
                .unwrap_or_else(|| panic!("{split}: no row {name:?}"))
        };
        let truth = row("ground truth");
        assert!((truth["mean"]["speed_ratio"].as_f64().unwrap() - 1.0).abs() < 1e-9);
        for name in ["choreography", "thesis", "mean pose", "random real motion"] {
            assert_eq!(
                row(name)["songs_available"].as_u64().unwrap() as usize,
                songs
            );
        }
        // The random real motion of a song is never that song's own dance: its speed and
        // spread differ from the real dance's.
        let random = row("random real motion")["per_song"].as_array().unwrap();
        let real = truth["per_song"].as_array().unwrap();
        for (random, real) in random.iter().zip(real) {
            assert_eq!(random["song"], real["song"]);
            let differs = |key: &str| {
                let (a, b) = (random[key].as_f64().unwrap(), real[key].as_f64().unwrap());
                (a - b).abs() > 1e-6 * b.abs()
            };
            assert!(
                differs("mean_joint_speed") && differs("mean_pose_distance"),
                "{split}: the random motion of {} looks like its own dance",
                real["song"]
            );
        }
        let markdown = std::fs::read_to_string(report.join(split).join("report.md")).unwrap();
        assert!(
            markdown.contains(&format!("split {split}")),
            "report.md of {split} does not say its split"
        );
    }
}

// ---- readers of the new default's output -------------------------------------------------

fn js_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("crates/bvh/tests/js")
}

/// Whether `program --version` runs.
fn runs(program: &str) -> bool {
    Command::new(program)
        .arg("--version")
        .output()
        .is_ok_and(|output| output.status.success())
}

/// Node and three.js (`npm ci` in crates/bvh/tests/js when missing, once per process).
fn three_available(test: &str) -> bool {
    static AVAILABLE: OnceLock<Result<(), String>> = OnceLock::new();
    let available = AVAILABLE.get_or_init(|| {
        if !runs("node") {
            return Err("`node` is not installed".into());
        }
        if js_dir().join("node_modules/three/package.json").is_file() {
            return Ok(());
        }
        if !runs("npm") {
            return Err("`npm` is not installed".into());
        }
        let status = Command::new("npm")
            .args(["ci", "--no-audit", "--no-fund"])
            .current_dir(js_dir())
            .status()
            .expect("run npm ci");
        assert!(status.success(), "npm ci in {} failed", js_dir().display());
        Ok(())
    });
    match available {
        Ok(()) => true,
        Err(why) => {
            skip(test, why);
            false
        }
    }
}

#[test]
fn three_js_reads_the_default_dance_with_its_root_translation() {
    let test = "three_js_reads_the_default_dance_with_its_root_translation";
    if !three_available(test) {
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let (file, bvh) = default_dance(dir.path());
    let count = bvh.motion.frame_count();
    let frames: Vec<usize> = (0..12).map(|i| i * (count - 1) / 11).collect();
    let output = Command::new("node")
        .arg(js_dir().join("world_positions.mjs"))
        .arg(&file)
        .args(frames.iter().map(usize::to_string))
        .output()
        .expect("run node");
    assert!(
        output.status.success() && output.stderr.is_empty(),
        "three.js on {}: {}",
        file.display(),
        String::from_utf8_lossy(&output.stderr)
    );
    let json: serde_json::Value = serde_json::from_slice(&output.stdout).unwrap();
    assert_eq!(json["frameCount"].as_u64(), Some(count as u64));
    assert!((json["frameTime"].as_f64().unwrap() - 1.0 / FPS).abs() < 1e-6);

    // three.js's bones, in its order, as our points: joints by name, end sites by their joint.
    let world = bvh.world_positions();
    let bones = json["bones"].as_array().unwrap();
    assert_eq!(bones.len(), world.point_count());
    let points: Vec<usize> = bones
        .iter()
        .map(|bone| {
            let name = bone["name"].as_str().unwrap();
            if bone["endSite"].as_bool().unwrap() {
                let owner = bones[bone["parent"].as_u64().unwrap() as usize]["name"]
                    .as_str()
                    .unwrap();
                world
                    .end_site_of(bvh.skeleton.find(owner).unwrap())
                    .unwrap()
            } else {
                bvh.skeleton.find(name).unwrap()
            }
        })
        .collect();
    let root = bones.iter().position(|b| b["parent"].is_null()).unwrap();
    let mut roots = Vec::new();
    let mut worst = 0.0_f64;
    for frame in json["frames"].as_array().unwrap() {
        let index = frame["frame"].as_u64().unwrap() as usize;
        for (bone, p) in frame["positions"].as_array().unwrap().iter().enumerate() {
            let theirs = DVec3::new(
                p[0].as_f64().unwrap(),
                p[1].as_f64().unwrap(),
                p[2].as_f64().unwrap(),
            );
            let ours = world.position(index, points[bone]);
            worst = worst.max(ours.distance(theirs));
            assert!(
                ours.distance(theirs) < 1e-3,
                "frame {index}, {}: three.js {theirs}, ours {ours}",
                bones[bone]["name"]
            );
            if bone == root {
                roots.push(theirs);
            }
        }
    }
    eprintln!(
        "three.js agrees to {worst:.2e} over {} points",
        points.len()
    );
    // three.js sees the root travel too.
    let spread = roots
        .iter()
        .map(|p| (p.x - roots[0].x).hypot(p.z - roots[0].z))
        .fold(0.0, f64::max);
    assert!(spread > 10.0, "three.js's root stays within {spread:.2} cm");
}

/// Imports a BVH file as scripts/blender/render_dance.py does and writes the world position
/// of every bone's head (file axes: Y up) at every frame, as JSON.
const BLENDER_POSITIONS: &str = r#"
import builtins, json, sys
import bpy
import io_anim_bvh.import_bvh as importer

bvh_path, out_path = sys.argv[sys.argv.index("--") + 1:][:2]
importer.open = lambda f, mode="r", *a, **k: builtins.open(f, mode.replace("U", ""), *a, **k)
bpy.ops.wm.read_factory_settings(use_empty=True)
before = set(bpy.data.objects)
bpy.ops.import_anim.bvh(filepath=bvh_path, rotate_mode="NATIVE", axis_forward="-Z",
                        axis_up="Y", update_scene_fps=True)
armature = next(o for o in bpy.data.objects if o not in before and o.type == "ARMATURE")
action = armature.animation_data.action
first, last = (int(round(v)) for v in action.frame_range)
scene = bpy.context.scene
frames = []
for frame in range(first, last + 1):
    scene.frame_set(frame)
    heads = {}
    for bone in armature.pose.bones:
        p = armature.matrix_world @ bone.head
        # Blender is Z up (-Y forward); the file is Y up.
        heads[bone.name] = [p.x, p.z, -p.y]
    frames.append(heads)
with open(out_path, "w") as file:
    json.dump({"fps": scene.render.fps / scene.render.fps_base, "frames": frames}, file)
"#;

#[test]
fn blender_reads_the_default_dance_with_its_root_translation() {
    let test = "blender_reads_the_default_dance_with_its_root_translation";
    // Blender is optional everywhere, CI included (.ci/run does not install it).
    if !runs("blender") {
        eprintln!("skipped: {test}: `blender` is not installed");
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let (file, bvh) = default_dance(dir.path());
    let script = dir.path().join("positions.py");
    std::fs::write(&script, BLENDER_POSITIONS).unwrap();
    let json_path = dir.path().join("positions.json");
    let output = Command::new("blender")
        .args(["-b", "--factory-startup", "--python"])
        .arg(&script)
        .arg("--")
        .arg(&file)
        .arg(&json_path)
        .output()
        .unwrap();
    let log = String::from_utf8_lossy(&output.stdout);
    assert!(output.status.success(), "blender failed:\n{log}");
    assert!(!log.contains("Traceback"), "the script raised:\n{log}");
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&json_path).unwrap()).unwrap();
    assert!(
        (json["fps"].as_f64().unwrap() - FPS).abs() < 1e-3,
        "{}",
        json["fps"]
    );
    let frames = json["frames"].as_array().unwrap();
    assert_eq!(frames.len(), bvh.motion.frame_count());
    let world = bvh.world_positions();
    let root = &bvh.skeleton.joints[0].name;
    let mut roots = Vec::new();
    for (index, heads) in frames.iter().enumerate() {
        for (joint, spec) in bvh.skeleton.joints.iter().enumerate() {
            let Some(p) = heads.get(&spec.name) else {
                panic!("Blender has no bone {}", spec.name);
            };
            let theirs = DVec3::new(
                p[0].as_f64().unwrap(),
                p[1].as_f64().unwrap(),
                p[2].as_f64().unwrap(),
            );
            let ours = world.position(index, joint);
            assert!(
                ours.distance(theirs) < 0.05,
                "frame {index}, {}: Blender {theirs}, ours {ours}",
                spec.name
            );
            if &spec.name == root {
                roots.push(theirs);
            }
        }
    }
    assert!(
        horizontal_path_length(&roots) > 50.0,
        "Blender's root does not travel"
    );
}

// ---- choreo render --framing -------------------------------------------------------------

/// Every frame of a GIF as shown (RGBA, each drawn over the last).
fn gif_frames(path: &Path) -> (u32, u32, Vec<Vec<u8>>) {
    let mut options = gif::DecodeOptions::new();
    options.set_color_output(gif::ColorOutput::RGBA);
    let mut decoder = options
        .read_info(std::fs::File::open(path).unwrap())
        .unwrap();
    let (width, height) = (decoder.width() as u32, decoder.height() as u32);
    let mut shown = vec![0u8; (width * height * 4) as usize];
    let mut frames = Vec::new();
    while let Some(frame) = decoder.read_next_frame().unwrap() {
        let (left, top, w) = (frame.left as u32, frame.top as u32, frame.width as u32);
        for (row, pixels) in frame.buffer.chunks_exact(w as usize * 4).enumerate() {
            let start = (((top + row as u32) * width + left) * 4) as usize;
            shown[start..start + pixels.len()].copy_from_slice(pixels);
        }
        frames.push(shown.clone());
    }
    (width, height, frames)
}

/// The middle column of the pixels that are clearly not background (the figure, its shadow),
/// or `None` for an empty picture.
fn figure_middle(width: u32, rgba: &[u8]) -> Option<f64> {
    let (mut low, mut high) = (u32::MAX, 0);
    for (index, pixel) in rgba.chunks_exact(4).enumerate() {
        // The figure is blue; background and grid are grey or off-white.
        let [r, g, b, _] = [pixel[0], pixel[1], pixel[2], pixel[3]].map(i32::from);
        if b - r > 60 && b - g > 20 {
            let x = index as u32 % width;
            low = low.min(x);
            high = high.max(x);
        }
    }
    (low <= high).then(|| (low + high) as f64 / 2.0)
}

#[test]
fn render_framing_whole_and_follow_frame_a_travelling_dance_differently() {
    let dir = tempfile::tempdir().unwrap();
    let (file, _) = default_dance(dir.path());
    let render = |framing: &str, name: &str| {
        let out = dir.path().join(name);
        run_ok(
            CHOREO,
            [
                "render".as_ref(),
                file.as_os_str(),
                "-o".as_ref(),
                out.as_os_str(),
                "--size".as_ref(),
                "160x120".as_ref(),
                "--fps".as_ref(),
                "4".as_ref(),
                "--framing".as_ref(),
                framing.as_ref(),
            ],
        );
        out
    };
    let whole = gif_frames(&render("whole", "whole.gif"));
    let follow = gif_frames(&render("follow", "follow.gif"));
    assert_eq!((whole.0, whole.1), (160, 120));
    assert_eq!(whole.2.len(), follow.2.len());
    let differing = whole
        .2
        .iter()
        .zip(&follow.2)
        .filter(|(a, b)| a != b)
        .count();
    assert!(
        differing * 2 > whole.2.len(),
        "only {differing} of {} frames differ",
        whole.2.len()
    );
    // The fixed camera sees the figure move across the picture; the following one keeps it
    // nearer the middle.
    let sway = |frames: &[Vec<u8>]| {
        let middles: Vec<f64> = frames
            .iter()
            .map(|f| figure_middle(160, f).expect("a figure in every frame"))
            .collect();
        let mean = middles.iter().sum::<f64>() / middles.len() as f64;
        middles.iter().map(|m| (m - mean).abs()).fold(0.0, f64::max)
    };
    let (whole_sway, follow_sway) = (sway(&whole.2), sway(&follow.2));
    eprintln!("figure's middle strays {whole_sway:.1} px (whole), {follow_sway:.1} px (follow)");
    assert!(
        2.0 * follow_sway < whole_sway,
        "the figure's middle strays {whole_sway:.1} px (whole), {follow_sway:.1} px (follow)"
    );

    // The HTML player and the contact sheet honour it too.
    let page = |framing: &str| std::fs::read(render(framing, &format!("{framing}.html"))).unwrap();
    assert!(
        page("whole") != page("follow"),
        "the HTML pages are the same"
    );
    let sheet = |framing: &str| {
        let out = dir.path().join(format!("{framing}.png"));
        run_ok(
            CHOREO,
            [
                "render".as_ref(),
                file.as_os_str(),
                "--contact-sheet".as_ref(),
                out.as_os_str(),
                "--size".as_ref(),
                "160x120".as_ref(),
                "--framing".as_ref(),
                framing.as_ref(),
            ],
        );
        std::fs::read(out).unwrap()
    };
    assert!(
        sheet("whole") != sheet("follow"),
        "the contact sheets are the same"
    );

    // An unknown framing is refused, naming the accepted ones.
    let output = run(
        CHOREO,
        [
            "render".as_ref(),
            file.as_os_str(),
            "-o".as_ref(),
            dir.path().join("x.gif").as_os_str(),
            "--framing".as_ref(),
            "sideways".as_ref(),
        ],
    );
    assert!(!output.status.success());
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert!(
        stderr.contains("sideways") && stderr.contains("auto, whole or follow"),
        "{stderr}"
    );
}

/// A two-joint BVH of `frames` frames that swings its spine ([`write_swinging_motion`]).
fn write_motion(path: &Path, frames: usize) {
    write_swinging_motion(
        path,
        frames,
        Swing {
            frame_time: 1.0 / FPS,
            walk: 0.0,
            sway: 0.2,
        },
    );
}
