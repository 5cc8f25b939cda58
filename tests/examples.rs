//! The top-level examples (`examples/*.rs`, issue 26) run as a user runs them, and do what they
//! say: `dance` writes a dance as long as the song, `edit_bvh` cuts, resamples and centres it,
//! and `train_and_evaluate` retrains on a few shared pairs and prints the evaluation table.
//! `cargo test` builds the examples beside the test binaries; this runs them.

use std::path::{Path, PathBuf};
use std::process::Command;

use audio_features::synthetic::{Groove, SongSpec, synthesize};

/// The built example `name` (`target/<profile>/examples/name`), or `None` after a skip when
/// `cargo test` was asked for this test alone (cargo builds examples with the whole package).
fn example(name: &str) -> Option<PathBuf> {
    let test = std::env::current_exe().expect("the test binary");
    let profile = test
        .parent()
        .and_then(Path::parent)
        .expect("target/<profile>/deps");
    let path = profile
        .join("examples")
        .join(name)
        .with_extension(std::env::consts::EXE_EXTENSION);
    if path.is_file() {
        Some(path)
    } else {
        test_support::skip(
            name,
            &format!(
                "{} is not built (run `cargo test` for the package)",
                path.display()
            ),
        );
        None
    }
}

/// Runs `program` with `args`, asserting success; its standard output.
fn run(program: &Path, args: &[&Path]) -> String {
    let output = Command::new(program).args(args).output().unwrap();
    let stdout = String::from_utf8_lossy(&output.stdout).into_owned();
    assert!(
        output.status.success(),
        "{} {args:?}: {stdout}{}",
        program.display(),
        String::from_utf8_lossy(&output.stderr)
    );
    stdout
}

#[test]
fn the_dance_example_dances_a_song_and_edit_bvh_cuts_it() {
    let (Some(dance), Some(edit)) = (example("dance"), example("edit_bvh")) else {
        return;
    };
    let dir = tempfile::tempdir().unwrap();
    let song = dir.path().join("backbeat.wav");
    let synthetic = synthesize(&SongSpec::steady(Groove::Backbeat, 104.0, 12.0), 22_050);
    test_support::write_wav_f32(&song, synthetic.sample_rate, 1, &synthetic.samples);
    let danced = dir.path().join("dance.bvh");
    let said = run(&dance, &[&song, &danced]);
    assert!(said.contains("4 beats a bar"), "{said}");
    let bvh = bvh::Bvh::from_path(&danced).unwrap();
    assert!(
        (bvh.motion.duration() - 12.0).abs() < 0.2,
        "{} s",
        bvh.motion.duration()
    );
    // The root travels: the dance is not a pose.
    let first = bvh.motion.frames().next().unwrap()[..3].to_vec();
    let last = bvh.motion.frames().last().unwrap()[..3].to_vec();
    assert!(first.iter().zip(&last).any(|(a, b)| (a - b).abs() > 1.0));

    let cut = dir.path().join("cut.bvh");
    let said = run(&edit, &[&danced, &cut, Path::new("4"), Path::new("30")]);
    assert!(said.contains("120 frames at 30.0 fps"), "{said}");
    let edited = bvh::Bvh::from_path(&cut).unwrap();
    assert_eq!(edited.motion.frame_count(), 120);
    assert!((1.0 / edited.motion.frame_time - 30.0).abs() < 1e-6);
    // Centred: the root's position channels (the first three of choreo's skeleton) are 0.
    assert!(edited.motion.frames().all(|f| f[..3] == [0.0; 3]));
}

#[test]
fn the_train_and_evaluate_example_prints_the_table_of_its_model() {
    let Some(example) = example("train_and_evaluate") else {
        return;
    };
    let Some(source) = test_support::shared_path(
        "the_train_and_evaluate_example_prints_the_table_of_its_model",
        "dance-with-melody",
    ) else {
        return;
    };
    let dir = tempfile::tempdir().unwrap();
    let choreo = Path::new(env!("CARGO_BIN_EXE_choreo"));
    let all = dir.path().join("all");
    run(
        choreo,
        &[
            Path::new("dataset"),
            Path::new("import"),
            Path::new("dance-with-melody"),
            &source,
            &all,
        ],
    );
    // Four training dances (two waltzes, a cha-cha, a tango) and one validation song.
    let small = dir.path().join("small");
    run(
        choreo,
        &[
            Path::new("dataset"),
            Path::new("subset"),
            &all,
            Path::new("--pairs"),
            Path::new("DANCE_W_1,DANCE_W_3,DANCE_C_2,DANCE_T_5,DANCE_W_26"),
            Path::new("-o"),
            &small,
        ],
    );
    let model = dir.path().join("model");
    let table = run(&example, &[&small, &model]);
    assert!(model.join("choreography/library.json").is_file());
    assert!(table.contains("units"), "{table}");
    for row in [
        "ground truth",
        "choreography",
        "mean pose",
        "random real motion",
    ] {
        assert!(
            table.lines().any(|line| line.starts_with(row)),
            "no {row} row:\n{table}"
        );
    }
    assert!(table.contains("split val: 1 song"), "{table}");
}
