//! Data sets that name the wrong things: devices, FIFOs, password files and oversize files in a
//! `dataset.toml`, and Dance-with-Melody folders with a bad song, `config.json` or
//! `skeletons.json`. Each is refused with an error that names the file, and nothing hangs:
//! every operation that could block runs on a thread with a timeout.

use dataset::dance_with_melody::{ImportOptions, import};
use dataset::{DataSet, LoadOptions, Manifest, ManifestPair};
use std::path::{Path, PathBuf};
use std::sync::mpsc;
use std::time::Duration;

/// Longer than any of these operations takes; a hang fails the test instead of blocking it.
const TIMEOUT: Duration = Duration::from_secs(30);

/// Runs `work` on its own thread and returns its result, failing the test if it does not
/// return within [`TIMEOUT`] (the thread is left blocked; the test binary exits anyway).
fn within_timeout<T: Send + 'static>(what: &str, work: impl FnOnce() -> T + Send + 'static) -> T {
    let (sender, receiver) = mpsc::channel();
    std::thread::spawn(move || {
        let _ = sender.send(std::panic::catch_unwind(std::panic::AssertUnwindSafe(work)));
    });
    match receiver.recv_timeout(TIMEOUT) {
        Ok(Ok(value)) => value,
        Ok(Err(panic)) => std::panic::resume_unwind(panic),
        Err(_) => panic!("{what} did not return within {TIMEOUT:?}: it hangs"),
    }
}

/// A mono 16 kHz WAV of `seconds` seconds of a 440 Hz tone. The decoder goes by the content,
/// not the extension, so it may be called `audio.mp3`.
fn write_tone(path: &Path, seconds: f64) {
    let samples: Vec<i16> = (0..(seconds * 16_000.0) as usize)
        .map(|n| {
            let t = n as f64 / 16_000.0;
            let value = (2.0 * std::f64::consts::PI * 440.0 * t).sin() * 0.5;
            (value * 32_000.0) as i16
        })
        .collect();
    test_support::write_wav_i16(path, 16_000, 1, &samples);
}

/// A one-joint BVH of `frames` frames at 25 fps.
fn write_motion(path: &Path, frames: usize) {
    let mut text = String::from(
        "HIERARCHY\nROOT Hips\n{\n  OFFSET 0 0 0\n  CHANNELS 6 Xposition Yposition Zposition \
         Zrotation Xrotation Yrotation\n  End Site\n  {\n    OFFSET 0 1 0\n  }\n}\nMOTION\n",
    );
    text.push_str(&format!("Frames: {frames}\nFrame Time: 0.04\n"));
    for f in 0..frames {
        text.push_str(&format!("{f} 90 0 0 0 {f}\n"));
    }
    std::fs::write(path, text).unwrap();
}

/// A data set folder whose `dataset.toml` names `motion` and `audio` (absolute, or relative
/// to the folder); `dance.bvh` and `song.wav` in it are valid.
fn manifest_set(motion: &Path, audio: &Path) -> tempfile::TempDir {
    let dir = tempfile::tempdir().unwrap();
    write_motion(&dir.path().join("dance.bvh"), 50);
    write_tone(&dir.path().join("song.wav"), 3.0);
    let manifest = Manifest {
        pairs: vec![ManifestPair {
            motion: motion.to_path_buf(),
            audio: audio.to_path_buf(),
            audio_offset_s: 0.0,
            split: None,
            style: None,
        }],
    };
    manifest.write(&dir.path().join("dataset.toml")).unwrap();
    dir
}

/// Opens and loads the data set at `root` on a thread with a timeout; the error's message.
fn load_error(root: &Path) -> String {
    let root = root.to_path_buf();
    within_timeout("opening and loading the data set", move || {
        let options = LoadOptions {
            cache_dir: Some(root.join("cache")),
            threads: 1,
            ..LoadOptions::default()
        };
        match DataSet::open(&root).and_then(|set| set.load(&options)) {
            Ok(_) => panic!("loading {} succeeded", root.display()),
            Err(error) => {
                eprintln!("{error}");
                error.to_string()
            }
        }
    })
}

fn mkfifo(path: &Path) {
    let status = std::process::Command::new("mkfifo")
        .arg(path)
        .status()
        .expect("mkfifo runs");
    assert!(status.success(), "mkfifo {}", path.display());
}

#[test]
fn the_valid_manifest_set_loads() {
    let set = manifest_set(Path::new("dance.bvh"), Path::new("song.wav"));
    let options = LoadOptions {
        cache_dir: Some(set.path().join("cache")),
        threads: 1,
        ..LoadOptions::default()
    };
    let loaded = DataSet::open(set.path()).unwrap().load(&options).unwrap();
    assert_eq!(loaded[0].frames, 52, "2 s at 26 fps");
}

#[test]
fn a_manifest_naming_dev_zero_as_motion_is_refused() {
    let set = manifest_set(Path::new("/dev/zero"), Path::new("song.wav"));
    let error = load_error(set.path());
    assert!(error.starts_with("/dev/zero: "), "{error}");
    assert!(error.contains("found a character device"), "{error}");
}

#[test]
fn a_manifest_naming_dev_urandom_as_audio_is_refused() {
    let set = manifest_set(Path::new("dance.bvh"), Path::new("/dev/urandom"));
    let error = load_error(set.path());
    assert!(error.starts_with("/dev/urandom: "), "{error}");
    assert!(error.contains("found a character device"), "{error}");
}

#[test]
fn a_manifest_naming_a_fifo_is_refused_without_opening_it() {
    for (motion, audio) in [("pipe.bvh", "song.wav"), ("dance.bvh", "pipe.wav")] {
        let set = manifest_set(Path::new(motion), Path::new(audio));
        let fifo_name = if motion == "pipe.bvh" { motion } else { audio };
        let fifo = set.path().join(fifo_name);
        mkfifo(&fifo);
        let error = load_error(set.path());
        assert!(error.contains(&*fifo.to_string_lossy()), "{error}");
        assert!(error.contains("found a named pipe (FIFO)"), "{error}");
    }
}

#[test]
fn a_fifo_in_the_stem_pair_layout_is_refused() {
    let dir = tempfile::tempdir().unwrap();
    mkfifo(&dir.path().join("dance.bvh"));
    write_tone(&dir.path().join("dance.wav"), 3.0);
    let error = load_error(dir.path());
    assert!(error.contains("dance.bvh"), "{error}");
    assert!(error.contains("found a named pipe (FIFO)"), "{error}");
}

#[test]
fn a_password_file_as_motion_is_not_quoted() {
    let passwd = Path::new("/etc/passwd");
    if !passwd.is_file() {
        eprintln!("skipped: no /etc/passwd");
        return;
    }
    let set = manifest_set(passwd, Path::new("song.wav"));
    let error = load_error(set.path());
    assert!(error.starts_with("/etc/passwd: "), "{error}");
    assert!(
        error.contains("a BVH file starting with HIERARCHY"),
        "{error}"
    );
    assert!(!error.contains("root:"), "quotes the file: {error}");
    assert!(!error.contains("/bin/"), "quotes the file: {error}");
    // The same for a copy in the data set whose first line has no spaces, like /etc/shadow.
    std::fs::write(
        set.path().join("dance.bvh"),
        "root:*:20228:0:99999:7:::\ndaemon:*:20228:0:99999:7:::\n",
    )
    .unwrap();
    Manifest {
        pairs: vec![ManifestPair {
            motion: "dance.bvh".into(),
            audio: "song.wav".into(),
            audio_offset_s: 0.0,
            split: None,
            style: None,
        }],
    }
    .write(&set.path().join("dataset.toml"))
    .unwrap();
    let error = load_error(set.path());
    assert!(error.contains("dance.bvh: "), "{error}");
    assert!(
        !error.contains("root:") && !error.contains("20228"),
        "{error}"
    );
}

#[test]
fn an_oversize_motion_or_song_is_refused_by_its_size() {
    let set = manifest_set(Path::new("big.bvh"), Path::new("song.wav"));
    let big = set.path().join("big.bvh");
    // Sparse: no disk space is used.
    std::fs::File::create(&big)
        .unwrap()
        .set_len(dataset::MAX_BVH_BYTES + 1)
        .unwrap();
    let error = load_error(set.path());
    assert!(error.contains(&*big.to_string_lossy()), "{error}");
    assert!(error.contains("of at most 512.0 MiB"), "{error}");

    let set = manifest_set(Path::new("dance.bvh"), Path::new("big.wav"));
    let big = set.path().join("big.wav");
    std::fs::File::create(&big)
        .unwrap()
        .set_len(dataset::MAX_AUDIO_BYTES + 1)
        .unwrap();
    let error = load_error(set.path());
    assert!(error.contains(&*big.to_string_lossy()), "{error}");
    assert!(error.contains("of at most 1024.0 MiB"), "{error}");
}

#[test]
fn a_directory_as_motion_is_refused() {
    let set = manifest_set(Path::new("folder.bvh"), Path::new("song.wav"));
    std::fs::create_dir(set.path().join("folder.bvh")).unwrap();
    let error = load_error(set.path());
    assert!(error.contains("folder.bvh: "), "{error}");
    assert!(error.contains("found a directory"), "{error}");
}

// ---- Dance-with-Melody imports ----

/// Motion frames of the tiny sequence: 2 s at 25 fps.
const FRAMES: usize = 50;
/// Its `start_position`: 1 s into the 4 s song.
const START: u64 = 25;
const SONG_SECONDS: f64 = 4.0;

/// The 23 points of a T-pose facing +Z with Y up (the person's left is +X), in cm, following
/// the topology of `dataset::dance_with_melody::point_skeleton`.
fn rest_pose() -> [[f64; 3]; 23] {
    let mut points = [[0.0; 3]; 23];
    let right = [
        (0, [-5.5, 165.0, 0.0]),   // head, right side
        (3, [-18.0, 145.0, 0.0]),  // shoulder
        (4, [-45.0, 145.0, 3.0]),  // elbow, bending forward
        (5, [-70.0, 145.0, 0.0]),  // wrist
        (6, [-78.0, 145.0, 0.0]),  // hand
        (7, [-10.0, 94.0, 0.0]),   // hip
        (8, [-10.0, 52.0, 2.0]),   // knee
        (9, [-10.0, 10.0, 0.0]),   // ankle
        (10, [-10.0, 6.0, -11.0]), // heel
        (11, [-10.0, 0.0, 15.0]),  // toe
    ];
    let left_index = [1, 12, 13, 14, 15, 16, 17, 18, 19, 20];
    for ((index, [x, y, z]), left) in right.into_iter().zip(left_index) {
        points[index] = [x, y, z];
        points[left] = [-x, y, z];
    }
    points[2] = [0.0, 110.0, 0.0]; // lower spine
    points[21] = [72.0, 147.0, 2.0]; // marker near the left wrist
    points[22] = [-80.0, 147.0, 2.0]; // marker near the right hand
    points
}

/// `skeletons.json` text: the rest pose with the arms waving, centred by a walking `center`.
fn skeletons_json(frames: usize) -> String {
    let mut skeletons = Vec::new();
    let mut center = Vec::new();
    for f in 0..frames {
        let wave = (f as f64 * 0.3).sin() * 8.0;
        let mut pose = rest_pose();
        for point in [4, 5, 6, 13, 14, 15, 21, 22] {
            pose[point][1] += wave;
        }
        pose[8][2] += wave.abs() * 0.5;
        pose[17][2] += wave.abs() * 0.5;
        skeletons.push(pose.to_vec());
        center.push([f as f64 * 0.5, 0.0, 20.0]);
    }
    serde_json::json!({ "length": frames, "center": center, "skeletons": skeletons }).to_string()
}

/// A Dance-with-Melody source folder with one valid sequence `DANCE_W_1` (song, config and
/// skeletons); returns the folder and the sequence's folder.
fn dance_with_melody_source() -> (tempfile::TempDir, PathBuf) {
    let dir = tempfile::tempdir().unwrap();
    let folder = dir.path().join("DANCE_W_1");
    std::fs::create_dir(&folder).unwrap();
    write_tone(&folder.join("audio.mp3"), SONG_SECONDS);
    write_config(&folder, START, START + FRAMES as u64);
    std::fs::write(folder.join("skeletons.json"), skeletons_json(FRAMES)).unwrap();
    (dir, folder)
}

fn write_config(folder: &Path, start: u64, end: u64) {
    std::fs::write(
        folder.join("config.json"),
        format!(r#"{{"start_position": {start}, "end_position": {end}}}"#),
    )
    .unwrap();
}

/// Imports `source` into a fresh folder on a thread with a timeout; the error's message.
fn import_error(source: &Path) -> String {
    let source = source.to_path_buf();
    within_timeout("importing", move || {
        let destination = tempfile::tempdir().unwrap();
        let options = ImportOptions {
            threads: 1,
            ..ImportOptions::default()
        };
        match import(&source, &destination.path().join("out"), &options, |_| {}) {
            Ok(_) => panic!("importing {} succeeded", source.display()),
            Err(error) => {
                eprintln!("{error}");
                error.to_string()
            }
        }
    })
}

/// Replaces the sequence's `skeletons.json` by `edit` of its parsed JSON.
fn edit_skeletons(folder: &Path, edit: impl FnOnce(&mut serde_json::Value)) {
    let path = folder.join("skeletons.json");
    let mut json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&path).unwrap()).unwrap();
    edit(&mut json);
    std::fs::write(&path, json.to_string()).unwrap();
}

#[test]
fn the_valid_tiny_sequence_imports_and_loads() {
    let (source, _) = dance_with_melody_source();
    let destination = tempfile::tempdir().unwrap();
    let options = ImportOptions {
        threads: 1,
        ..ImportOptions::default()
    };
    let qualities = import(source.path(), destination.path(), &options, |_| {}).unwrap();
    assert_eq!(qualities.len(), 1);
    assert_eq!(qualities[0].frames, FRAMES);
    let set = DataSet::open(destination.path()).unwrap();
    assert!((set.pairs[0].audio_offset_s - 1.0).abs() < 1e-12);
    let load = LoadOptions {
        cache_dir: Some(destination.path().join("cache")),
        threads: 1,
        ..LoadOptions::default()
    };
    let loaded = set.load(&load).unwrap();
    assert_eq!(loaded[0].frames, 52, "2 s at 26 fps");
}

#[test]
fn a_missing_song_is_refused_at_import() {
    let (source, folder) = dance_with_melody_source();
    std::fs::remove_file(folder.join("audio.mp3")).unwrap();
    let error = import_error(source.path());
    assert!(error.contains("DANCE_W_1/audio.mp3: "), "{error}");
    assert!(error.contains("No such file"), "{error}");
}

#[test]
fn an_empty_song_is_refused_at_import() {
    let (source, folder) = dance_with_melody_source();
    std::fs::write(folder.join("audio.mp3"), b"").unwrap();
    let error = import_error(source.path());
    assert!(error.contains("DANCE_W_1/audio.mp3: "), "{error}");
    assert!(error.contains("found an empty file (0 bytes)"), "{error}");
}

#[test]
fn a_song_of_random_bytes_is_refused_at_import() {
    let (source, folder) = dance_with_melody_source();
    // A fixed seed: the same "random" file every run.
    let mut stream = random::SplitMix64::new(0x2545_f491_4f6c_dd1d);
    let bytes: Vec<u8> = (0..200_000)
        .map(|_| (stream.next_u64() >> 24) as u8)
        .collect();
    std::fs::write(folder.join("audio.mp3"), bytes).unwrap();
    let error = import_error(source.path());
    assert!(error.contains("DANCE_W_1/audio.mp3: "), "{error}");
    assert!(error.contains("not an audio file"), "{error}");
}

#[test]
fn a_directory_as_song_is_refused_at_import() {
    let (source, folder) = dance_with_melody_source();
    std::fs::remove_file(folder.join("audio.mp3")).unwrap();
    std::fs::create_dir(folder.join("audio.mp3")).unwrap();
    let error = import_error(source.path());
    assert!(error.contains("DANCE_W_1/audio.mp3: "), "{error}");
    assert!(error.contains("found a directory"), "{error}");
}

#[test]
fn a_fifo_as_song_or_skeletons_is_refused_at_import() {
    let (source, folder) = dance_with_melody_source();
    std::fs::remove_file(folder.join("audio.mp3")).unwrap();
    mkfifo(&folder.join("audio.mp3"));
    let error = import_error(source.path());
    assert!(error.contains("DANCE_W_1/audio.mp3: "), "{error}");
    assert!(error.contains("found a named pipe (FIFO)"), "{error}");

    let (source, folder) = dance_with_melody_source();
    std::fs::remove_file(folder.join("config.json")).unwrap();
    mkfifo(&folder.join("config.json"));
    let error = import_error(source.path());
    assert!(error.contains("DANCE_W_1/config.json: "), "{error}");
    assert!(error.contains("found a named pipe (FIFO)"), "{error}");
}

#[test]
fn an_oversize_skeletons_json_is_refused_at_import() {
    let (source, folder) = dance_with_melody_source();
    std::fs::File::create(folder.join("skeletons.json"))
        .unwrap()
        .set_len(dataset::MAX_JSON_BYTES + 1)
        .unwrap();
    let error = import_error(source.path());
    assert!(error.contains("DANCE_W_1/skeletons.json: "), "{error}");
    assert!(error.contains("of at most 64.0 MiB"), "{error}");
}

#[test]
fn a_start_after_the_end_is_refused_at_import() {
    let (source, folder) = dance_with_melody_source();
    write_config(&folder, 80, 30);
    let error = import_error(source.path());
    assert!(error.contains("DANCE_W_1/config.json: "), "{error}");
    assert!(
        error.contains("start_position before end_position, found 80 and 30"),
        "{error}"
    );
}

#[test]
fn a_start_beyond_the_song_is_refused_at_import() {
    let (source, folder) = dance_with_melody_source();
    // 200 / 25 = 8 s into a 4 s song.
    write_config(&folder, 200, 250);
    let error = import_error(source.path());
    assert!(error.contains("DANCE_W_1/config.json: "), "{error}");
    assert!(error.contains("start_position 200 (8.00 s)"), "{error}");
    assert!(error.contains("4.00 s long"), "{error}");
    assert!(error.contains("audio.mp3"), "{error}");
}

#[test]
fn an_end_far_beyond_the_song_is_refused_at_import() {
    let (source, folder) = dance_with_melody_source();
    // The motion would run from 1 s to 10 s of a 4 s song.
    write_config(&folder, START, 250);
    let error = import_error(source.path());
    assert!(error.contains("DANCE_W_1/config.json: "), "{error}");
    assert!(error.contains("end_position 250 (10.00 s)"), "{error}");
}

#[test]
fn an_all_zero_skeleton_is_refused_at_import() {
    let (source, folder) = dance_with_melody_source();
    let zero = vec![vec![[0.0; 3]; 23]; FRAMES];
    let json = serde_json::json!({
        "length": FRAMES, "center": vec![[0.0; 3]; FRAMES], "skeletons": zero,
    });
    std::fs::write(folder.join("skeletons.json"), json.to_string()).unwrap();
    let error = import_error(source.path());
    assert!(error.contains("DANCE_W_1/skeletons.json: "), "{error}");
    assert!(error.contains("all points at 0"), "{error}");
}

#[test]
fn a_constant_skeleton_is_refused_at_import() {
    // Every point of every frame at the same place: no bone has a length.
    let (source, folder) = dance_with_melody_source();
    edit_skeletons(&folder, |json| {
        for frame in json["skeletons"].as_array_mut().unwrap() {
            for point in frame.as_array_mut().unwrap() {
                *point = serde_json::json!([5.0, 5.0, 5.0]);
            }
        }
    });
    let error = import_error(source.path());
    assert!(error.contains("DANCE_W_1/skeletons.json: "), "{error}");
    assert!(error.contains("bones of at least"), "{error}");
}

#[test]
fn a_frozen_pose_is_refused_at_import() {
    // A real pose, the same in every frame and without moving.
    let (source, folder) = dance_with_melody_source();
    let pose = rest_pose().to_vec();
    let json = serde_json::json!({
        "length": FRAMES, "center": vec![[3.0, 0.0, 4.0]; FRAMES],
        "skeletons": vec![pose; FRAMES],
    });
    std::fs::write(folder.join("skeletons.json"), json.to_string()).unwrap();
    let error = import_error(source.path());
    assert!(error.contains("DANCE_W_1/skeletons.json: "), "{error}");
    assert!(
        error.contains("the same points in all 50 frames"),
        "{error}"
    );
}

#[test]
fn a_sequence_of_zero_frames_is_refused_at_import() {
    let (source, folder) = dance_with_melody_source();
    std::fs::write(
        folder.join("skeletons.json"),
        r#"{"length": 0, "center": [], "skeletons": []}"#,
    )
    .unwrap();
    let error = import_error(source.path());
    assert!(error.contains("DANCE_W_1/skeletons.json: "), "{error}");
    assert!(error.contains("at least 1 frame, found 0"), "{error}");
}

#[test]
fn a_huge_coordinate_is_reported_out_of_range_with_its_value() {
    let (source, folder) = dance_with_melody_source();
    edit_skeletons(&folder, |json| {
        json["skeletons"][3][5][0] = serde_json::json!(1e308);
    });
    let error = import_error(source.path());
    assert!(error.contains("DANCE_W_1/skeletons.json: "), "{error}");
    assert!(error.contains("frame 3 point 5"), "{error}");
    assert!(error.contains("1e308"), "{error}");
    assert!(error.contains("out of range"), "{error}");
    assert!(!error.contains("NaN"), "{error}");
}

#[test]
fn a_huge_centre_is_reported_out_of_range_with_its_value() {
    let (source, folder) = dance_with_melody_source();
    edit_skeletons(&folder, |json| {
        json["center"][7][1] = serde_json::json!(-1e308);
    });
    let error = import_error(source.path());
    assert!(error.contains("DANCE_W_1/skeletons.json: "), "{error}");
    assert!(error.contains("frame 7 \"center\""), "{error}");
    assert!(error.contains("-1e308"), "{error}");
    assert!(error.contains("out of range"), "{error}");
}

#[test]
fn a_long_value_in_config_json_is_quoted_only_in_part() {
    let (source, folder) = dance_with_melody_source();
    let long = "x".repeat(5000);
    std::fs::write(
        folder.join("config.json"),
        format!(r#"{{"start_position": "{long}"}}"#),
    )
    .unwrap();
    let error = import_error(source.path());
    assert!(error.contains("DANCE_W_1/config.json: "), "{error}");
    assert!(error.contains("at line 1 column"), "{error}");
    assert!(!error.contains(&"x".repeat(101)), "{error}");
}
