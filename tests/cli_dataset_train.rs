//! `choreo dataset subset` and `choreo train` end to end on a tiny data set of two generated
//! pairs: the subset loads the same pairs as its source, and a one-step training run numbers
//! its epoch from 1.

use dataset::{DataSet, LoadOptions, Split};
use std::path::Path;
use std::process::Command;

use test_support::cli::{Swing, write_swinging_motion};

const CHOREO: &str = env!("CARGO_BIN_EXE_choreo");
const FPS: f64 = 26.0;

/// A tone (with clicks) of `seconds` at 16 kHz.
fn write_song(path: &Path, seconds: f32, pitch_hz: f32) {
    let samples: Vec<i16> = (0..(seconds * 16_000.0) as usize)
        .map(|n| {
            let t = n as f32 / 16_000.0;
            let click = if n % 8000 < 200 { 0.5 } else { 0.0 };
            let value = 0.3 * (2.0 * std::f32::consts::PI * pitch_hz * t).sin() + click;
            (value * 20_000.0) as i16
        })
        .collect();
    test_support::write_wav_i16(path, 16_000, 1, &samples);
}

/// `all/` with a manifest of two pairs (`a` in train, `b` in val, `b` heard from 0.5 s).
fn write_data_set(root: &Path) -> std::path::PathBuf {
    let all = root.join("all");
    std::fs::create_dir_all(all.join("songs")).unwrap();
    write_motion(&all.join("a.bvh"), 52);
    write_motion(&all.join("b.bvh"), 40);
    write_song(&all.join("songs/a.wav"), 2.0, 330.0);
    write_song(&all.join("songs/b.wav"), 2.2, 440.0);
    std::fs::write(
        all.join("dataset.toml"),
        "[[pair]]\nmotion = \"a.bvh\"\naudio = \"songs/a.wav\"\nsplit = \"train\"\n\n\
         [[pair]]\nmotion = \"b.bvh\"\naudio = \"songs/b.wav\"\naudio_offset_s = 0.5\nsplit = \"val\"\n",
    )
    .unwrap();
    all
}

fn run(args: &[&std::ffi::OsStr], cwd: &Path) -> String {
    let output = Command::new(CHOREO)
        .args(args)
        .current_dir(cwd)
        .output()
        .unwrap();
    let stdout = String::from_utf8_lossy(&output.stdout).into_owned();
    assert!(
        output.status.success(),
        "{stdout}{}",
        String::from_utf8_lossy(&output.stderr)
    );
    stdout
}

#[test]
fn a_subset_loads_the_same_pairs_as_its_source() {
    let dir = tempfile::tempdir().unwrap();
    let all = write_data_set(dir.path());
    // Relative paths on the command line, from another working directory than the output's.
    let stdout = run(
        &[
            "dataset".as_ref(),
            "subset".as_ref(),
            "all".as_ref(),
            "--pairs".as_ref(),
            "b".as_ref(),
            "-o".as_ref(),
            "elsewhere/only-b".as_ref(),
        ],
        dir.path(),
    );
    assert!(stdout.contains("1 of the pairs"), "{stdout}");
    let subset_dir = dir.path().join("elsewhere/only-b");
    let subset = DataSet::open(&subset_dir).unwrap();
    let source = DataSet::open(&all).unwrap();
    assert_eq!(subset.pairs.len(), 1);
    let (found, expected) = (&subset.pairs[0], &source.pairs[1]);
    assert_eq!(found.name, "b");
    assert_eq!(
        found.motion.canonicalize().unwrap(),
        expected.motion.canonicalize().unwrap()
    );
    assert_eq!(
        found.audio.canonicalize().unwrap(),
        expected.audio.canonicalize().unwrap()
    );
    assert_eq!(found.audio_offset_s, 0.5);
    assert_eq!(found.split, Some(Split::Val));

    // Loaded, the subset's pair is the source's, frame for frame.
    let options = |cache: &str| LoadOptions {
        cache_dir: Some(dir.path().join(cache)),
        threads: 1,
        ..LoadOptions::default()
    };
    let loaded = subset.load(&options("cache-subset")).unwrap();
    let original = source.load(&options("cache-source")).unwrap();
    assert_eq!(loaded.len(), 1);
    assert_eq!(loaded[0], original[1]);

    // A moved working directory does not matter, and an unknown pair is an error naming it.
    let again = DataSet::open(&subset_dir.canonicalize().unwrap()).unwrap();
    assert_eq!(again.pairs, subset.pairs);
    let output = Command::new(CHOREO)
        .args(["dataset", "subset", "all", "--pairs", "a,zz", "-o", "x"])
        .current_dir(dir.path())
        .output()
        .unwrap();
    assert!(!output.status.success());
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert!(stderr.contains("zz") && stderr.contains("a, b"), "{stderr}");
    assert!(!dir.path().join("x").exists());
}

#[test]
fn one_training_step_is_epoch_1() {
    let dir = tempfile::tempdir().unwrap();
    let all = write_data_set(dir.path());
    let subset = dir.path().join("only-a");
    run(
        &[
            "dataset".as_ref(),
            "subset".as_ref(),
            all.as_os_str(),
            "--pairs".as_ref(),
            "a".as_ref(),
            "--split".as_ref(),
            "train".as_ref(),
            "-o".as_ref(),
            subset.as_os_str(),
        ],
        dir.path(),
    );
    // A small network, the whole sequence per step: one batch per epoch.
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
    let stdout = run(
        &[
            "train".as_ref(),
            subset.as_os_str(),
            "-o".as_ref(),
            model.as_os_str(),
            "--config".as_ref(),
            config.as_os_str(),
            "--max-steps".as_ref(),
            "1".as_ref(),
        ],
        dir.path(),
    );
    let epoch_lines: Vec<&str> = stdout.lines().filter(|l| l.starts_with("epoch")).collect();
    assert_eq!(epoch_lines.len(), 1, "{stdout}");
    assert!(epoch_lines[0].starts_with("epoch   1:"), "{stdout}");
    assert!(!stdout.contains("epoch   2"), "{stdout}");
    assert!(stdout.contains("trained 1 step, 1 epoch in "), "{stdout}");
    assert!(model.join("loss_curve.png").is_file());
}

/// A partial `--config` keeps the defaults for every key it leaves out (the model directory
/// records the thesis's 26 fps and learning rate), and a misspelt key is refused with its name
/// and line, before anything is written.
#[test]
fn a_partial_config_trains_and_a_misspelt_key_is_refused_with_its_line() {
    let dir = tempfile::tempdir().unwrap();
    let all = write_data_set(dir.path());
    let partial = dir.path().join("partial.toml");
    std::fs::write(
        &partial,
        "[model]\nhidden = 8\nlstm_layers = 1\n[training]\nepochs = 1\n\
         [training.windows]\nlength = 0\nbatch_size = 1\n",
    )
    .unwrap();
    let model = dir.path().join("model");
    run(
        &[
            "train".as_ref(),
            all.as_os_str(),
            "-o".as_ref(),
            model.as_os_str(),
            "--config".as_ref(),
            partial.as_os_str(),
            "--max-steps".as_ref(),
            "1".as_ref(),
        ],
        dir.path(),
    );
    let pointer = std::fs::read_to_string(model.join("MODEL")).unwrap();
    let recorded = std::fs::read_to_string(
        model
            .join("snapshots")
            .join(pointer.trim())
            .join("config.toml"),
    )
    .unwrap();
    let recorded: toml::Table = toml::from_str(&recorded).unwrap();
    assert_eq!(recorded["fps"].as_float(), Some(26.0), "{recorded}");
    assert_eq!(recorded["model"]["hidden"].as_integer(), Some(8));
    assert_eq!(recorded["model"]["dropout"].as_float(), Some(0.4));
    assert_eq!(
        recorded["training"]["learning_rate"].as_float(),
        Some(0.006)
    );

    for (text, key, line) in [
        ("fpz = 3\n", "fpz", 1),
        ("[training]\nepochs = 1\nbogus = 1\n", "training.bogus", 3),
    ] {
        std::fs::write(&partial, text).unwrap();
        let refused = dir.path().join("refused");
        let output = Command::new(CHOREO)
            .args(["train".as_ref(), all.as_os_str(), "-o".as_ref()])
            .arg(&refused)
            .arg("--config")
            .arg(&partial)
            .output()
            .unwrap();
        let stderr = String::from_utf8_lossy(&output.stderr);
        assert_eq!(output.status.code(), Some(1), "{stderr}");
        assert!(
            stderr.contains(&format!("unknown key \"{key}\"")),
            "{stderr}"
        );
        assert!(stderr.contains(&format!("line {line}")), "{stderr}");
        assert!(stderr.contains("partial.toml"), "{stderr}");
        assert!(!refused.exists(), "{stderr}");
    }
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
