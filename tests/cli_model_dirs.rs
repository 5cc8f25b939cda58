//! Model directories given to `choreo train`, `dance` and `eval` that hold nothing, are held
//! by another run, or are not folders; and `eval --generated` folders whose dances cannot be
//! read. Each is refused by name before any work, or reported per song; never a silent
//! success.

use std::path::Path;
use std::process::Output;

use test_support::cli::{Swing, assert_clean_error, run as run_choreo, write_swinging_motion};

const CHOREO: &str = env!("CARGO_BIN_EXE_choreo");

/// A tone (with clicks) of `seconds` at 16 kHz.
fn write_song(path: &Path, seconds: f32) {
    let samples: Vec<i16> = (0..(seconds * 16_000.0) as usize)
        .map(|n| {
            let t = n as f32 / 16_000.0;
            let click = if n % 8000 < 200 { 0.5 } else { 0.0 };
            ((0.3 * (2.0 * std::f32::consts::PI * 330.0 * t).sin() + click) * 20_000.0) as i16
        })
        .collect();
    test_support::write_wav_i16(path, 16_000, 1, &samples);
}

/// A data set of two pairs: `a` to train on, `b` to validate on.
fn write_data_set(root: &Path) -> std::path::PathBuf {
    let data = root.join("data");
    std::fs::create_dir_all(&data).unwrap();
    write_motion(&data.join("a.bvh"), 52);
    write_motion(&data.join("b.bvh"), 52);
    write_song(&data.join("a.wav"), 2.0);
    write_song(&data.join("b.wav"), 2.0);
    std::fs::write(
        data.join("dataset.toml"),
        "[[pair]]\nmotion = \"a.bvh\"\naudio = \"a.wav\"\nsplit = \"train\"\n\n\
         [[pair]]\nmotion = \"b.bvh\"\naudio = \"b.wav\"\nsplit = \"val\"\n",
    )
    .unwrap();
    data
}

#[test]
fn train_into_a_directory_another_run_holds_is_refused_by_name() {
    let dir = tempfile::tempdir().unwrap();
    let data = write_data_set(dir.path());
    let model = dir.path().join("model");
    std::fs::create_dir(&model).unwrap();
    // What a first `choreo train` into the same directory holds while it trains.
    let held = choreo_model::atomic_file::FolderLock::try_lock(&model).unwrap();
    let run = run_choreo(
        CHOREO,
        [
            "train".as_ref(),
            data.as_os_str(),
            "-o".as_ref(),
            model.as_os_str(),
        ],
    );
    assert_refused(&run, &[model.to_str().unwrap(), "another `choreo train`"]);
    assert_eq!(
        std::fs::read_dir(&model).unwrap().count(),
        0,
        "it wrote into the directory"
    );
    drop(held);
}

#[test]
fn train_into_a_file_is_refused_before_training() {
    let dir = tempfile::tempdir().unwrap();
    let song = dir.path().join("song.wav");
    write_song(&song, 1.0);
    let before = std::fs::read(&song).unwrap();
    // The data set does not exist: the output is refused before the data is even opened.
    let run = run_choreo(
        CHOREO,
        [
            "train".as_ref(),
            "no-such-data".as_ref(),
            "-o".as_ref(),
            song.as_os_str(),
        ],
    );
    assert_refused(&run, &[song.to_str().unwrap(), "not a folder"]);
    assert_eq!(std::fs::read(&song).unwrap(), before);
    // A failed run leaves no empty model directory behind.
    let fresh = dir.path().join("fresh");
    let run = run_choreo(
        CHOREO,
        [
            "train".as_ref(),
            "no-such-data".as_ref(),
            "-o".as_ref(),
            fresh.as_os_str(),
        ],
    );
    assert_eq!(run.status.code(), Some(1));
    assert!(!fresh.exists());
}

#[test]
fn a_model_directory_that_is_missing_or_empty_is_refused_by_name() {
    let dir = tempfile::tempdir().unwrap();
    let missing = dir.path().join("does-not-exist");
    let empty = dir.path().join("empty");
    std::fs::create_dir(&empty).unwrap();
    let song = dir.path().join("song.wav");
    write_song(&song, 1.0);
    let out = dir.path().join("dance.bvh");
    // eval checks the model before the data set (which does not exist here either).
    let run = run_choreo(
        CHOREO,
        [
            "eval".as_ref(),
            "no-such-data".as_ref(),
            "--model".as_ref(),
            missing.as_os_str(),
        ],
    );
    assert_refused(&run, &[missing.to_str().unwrap(), "does not exist"]);
    for command in ["eval", "dance"] {
        let run = match command {
            "eval" => run_choreo(
                CHOREO,
                [
                    "eval".as_ref(),
                    "no-such-data".as_ref(),
                    "--model".as_ref(),
                    empty.as_os_str(),
                ],
            ),
            _ => run_choreo(
                CHOREO,
                [
                    "dance".as_ref(),
                    song.as_os_str(),
                    "-o".as_ref(),
                    out.as_os_str(),
                    "--model".as_ref(),
                    empty.as_os_str(),
                ],
            ),
        };
        let text = assert_refused(&run, &[empty.to_str().unwrap(), "library.json", "MODEL"]);
        assert!(!text.contains("no MODEL file"), "{command}: {text}");
    }
    assert!(!out.exists());
}

#[test]
fn a_generated_folder_that_gives_nothing_to_score_fails_naming_why() {
    let dir = tempfile::tempdir().unwrap();
    let data = write_data_set(dir.path());
    let eval = |generated: &Path| {
        run_choreo(
            CHOREO,
            [
                "eval".as_ref(),
                data.as_os_str(),
                "--no-stretch".as_ref(),
                "--generated".as_ref(),
                generated.as_os_str(),
            ],
        )
    };
    let missing = dir.path().join("no-folder");
    assert_refused(
        &eval(&missing),
        &[missing.to_str().unwrap(), "No such file"],
    );
    let file = dir.path().join("a-file");
    std::fs::write(&file, b"not a folder").unwrap();
    assert_refused(&eval(&file), &[file.to_str().unwrap(), "not a folder"]);
    // The validation song `b`: its dance missing, a dangling link, a link loop, a folder.
    let generated = dir.path().join("generated");
    std::fs::create_dir(&generated).unwrap();
    let dance = generated.join("b.bvh");
    assert_refused(
        &eval(&generated),
        &["no generated dance could be scored", "b: no such file"],
    );
    std::os::unix::fs::symlink("nowhere.bvh", &dance).unwrap();
    assert_refused(&eval(&generated), &["b: a dangling symbolic link"]);
    std::fs::remove_file(&dance).unwrap();
    std::os::unix::fs::symlink("b.bvh", &dance).unwrap();
    assert_refused(&eval(&generated), &["b: a symbolic link that loops"]);
    std::fs::remove_file(&dance).unwrap();
    std::fs::create_dir(&dance).unwrap();
    assert_refused(&eval(&generated), &["b: not a regular file"]);
}

/// A two-joint BVH of `frames` frames that swings its spine ([`write_swinging_motion`]).
fn write_motion(path: &Path, frames: usize) {
    write_swinging_motion(
        path,
        frames,
        Swing {
            frame_time: 1.0 / 26.0,
            walk: 0.0,
            sway: 0.0,
        },
    );
}

/// Asserts a clean failure (status 1, one `error:` line holding every needle).
fn assert_refused(output: &Output, needles: &[&str]) -> String {
    assert_clean_error(output, 1, needles)
}

#[test]
fn a_broken_file_in_a_model_directory_is_named_once_with_its_line() {
    let dir = tempfile::tempdir().unwrap();
    let broken = test_support::model_dirs::thesis_model_with_a_broken_skeleton(dir.path());
    let model = &broken.model;
    let song = dir.path().join("song.wav");
    write_song(&song, 1.0);
    let out = dir.path().join("dance.bvh");
    let run = run_choreo(
        CHOREO,
        [
            "dance".as_ref(),
            song.as_os_str(),
            "-o".as_ref(),
            out.as_os_str(),
            "--model".as_ref(),
            model.as_os_str(),
            "--method".as_ref(),
            "thesis".as_ref(),
        ],
    );
    let place = format!("{}:{}:", broken.skeleton.display(), broken.line);
    let text = assert_refused(&run, &[&place]);
    // The facade, the thesis network and the BVH reader each hold the error in turn; the
    // line says it once.
    assert_eq!(text.matches(&place).count(), 1, "{text}");
    assert_eq!(text.lines().count(), 1, "{text}");
    assert!(!out.exists());
}
