//! The file pipeline: the built-in model dances to a WAV file, and model directories that do
//! not belong together are refused.

use std::path::Path;

use audio_features::{DecodeOptions, features_from_file};
use bvh::{Bvh, WriteOptions};
use rotations::{DQuat, geodesic_angle};
use thesis_lstm::pipeline::feature_config;
use thesis_lstm::{FormatError, ThesisError, ThesisNetwork, WeightsError, default_device};

const SAMPLE_RATE: u32 = 16_000;

/// The repository's built-in model (the facade embeds these same files in the binary).
fn builtin() -> ThesisNetwork {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../models/builtin");
    ThesisNetwork::load(dir, &default_device()).unwrap()
}

/// A two-second tone with clicks, not a whole number of frames long.
fn write_song(path: &Path, samples: usize, pitch_hz: f32) {
    let samples: Vec<i16> = (0..samples)
        .map(|n| {
            let t = n as f32 / SAMPLE_RATE as f32;
            let click = if n % 8000 < 200 { 0.5 } else { 0.0 };
            let value = 0.3 * (2.0 * std::f32::consts::PI * pitch_hz * t).sin() + click;
            (value * 20_000.0) as i16
        })
        .collect();
    test_support::write_wav_i16(path, SAMPLE_RATE, 1, &samples);
}

#[test]
fn builtin_model_dances_to_a_wav_with_its_skeleton_and_frame_rate() {
    let dir = tempfile::tempdir().unwrap();
    let song = dir.path().join("tone.wav");
    let samples = 2 * SAMPLE_RATE as usize + 123;
    write_song(&song, samples, 440.0);

    let choreographer = builtin();
    let fps = choreographer.config().fps;
    assert_eq!(fps, 26.0);
    let motion = choreographer.dance(&song).unwrap();

    // ceil(32123 * 26 / 16000) = ceil(52.2) = 53 frames.
    assert_eq!(motion.motion.frame_count(), 53);
    assert!((motion.motion.frame_time - 1.0 / 26.0).abs() < 1e-12);
    let names: Vec<&str> = motion.skeleton.joint_names();
    assert_eq!(names, choreographer.skeleton().joint_names());

    // Written and read back, the BVH holds the rotations the network generated.
    let path = dir.path().join("dance.bvh");
    motion.save(&path, &WriteOptions::default()).unwrap();
    let reread = Bvh::from_path(&path).unwrap().quaternions();
    let (features, _) =
        features_from_file(&song, &feature_config(fps), &DecodeOptions::default()).unwrap();
    let dance = choreographer.generate(&features.data).unwrap();
    assert_eq!(reread.frame_count, dance.frames);
    let mut worst: f64 = 0.0;
    for frame in 0..dance.frames {
        for (joint, expected) in dance.frame(frame).iter().enumerate() {
            let [x, y, z, w] = reread.get(frame, joint).map(f64::from);
            let found = DQuat::from_xyzw(x, y, z, w);
            assert!((found.length() - 1.0).abs() < 1e-5);
            worst = worst.max(geodesic_angle(found, *expected).to_degrees());
        }
    }
    assert!(
        worst < 0.01,
        "round trip changed a rotation by {worst} degrees"
    );
}

#[test]
fn a_missing_song_is_an_error_naming_it() {
    let choreographer = builtin();
    let error = choreographer
        .dance(Path::new("/nonexistent/song.wav"))
        .unwrap_err();
    assert!(matches!(error, ThesisError::Audio(_)), "{error:?}");
    assert!(
        error.to_string().contains("/nonexistent/song.wav"),
        "{error}"
    );
}

/// Copies the built-in model into a directory, letting `edit` change one of its files.
fn edited_builtin(edit: impl FnOnce(&Path)) -> tempfile::TempDir {
    let source = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../models/builtin");
    let dir = tempfile::tempdir().unwrap();
    let snapshot = dir.path().join("snapshots/builtin");
    std::fs::create_dir_all(&snapshot).unwrap();
    for entry in std::fs::read_dir(source.join("snapshots/builtin")).unwrap() {
        let entry = entry.unwrap();
        std::fs::copy(entry.path(), snapshot.join(entry.file_name())).unwrap();
    }
    std::fs::copy(source.join("MODEL"), dir.path().join("MODEL")).unwrap();
    edit(&snapshot);
    dir
}

#[test]
fn a_skeleton_with_other_joints_is_refused() {
    let dir = edited_builtin(|snapshot| {
        let path = snapshot.join("skeleton.bvh");
        let text = std::fs::read_to_string(&path).unwrap();
        // Neck's rotation channels become position channels: the skeleton now has one
        // rotating joint fewer than the weights.
        let neck = text.find("JOINT Neck").unwrap();
        let channels = neck
            + text[neck..]
                .find("CHANNELS 3 Zrotation Xrotation Yrotation")
                .unwrap();
        let edited = format!(
            "{}CHANNELS 3 Xposition Yposition Zposition{}",
            &text[..channels],
            &text[channels + "CHANNELS 3 Zrotation Xrotation Yrotation".len()..]
        );
        assert_ne!(edited, text);
        std::fs::write(&path, edited).unwrap();
    });
    let error = ThesisNetwork::load(dir.path(), &default_device()).unwrap_err();
    assert!(matches!(error, ThesisError::Mismatch { .. }), "{error:?}");
    assert!(error.to_string().contains("skeleton.bvh"), "{error}");
}

#[test]
fn a_config_with_another_feature_dimension_is_refused() {
    let dir = edited_builtin(|snapshot| {
        let path = snapshot.join("config.toml");
        let text = std::fs::read_to_string(&path).unwrap();
        let edited = text.replace("input_dim = 755", "input_dim = 754");
        assert_ne!(edited, text);
        std::fs::write(&path, edited).unwrap();
    });
    let error = ThesisNetwork::load(dir.path(), &default_device()).unwrap_err();
    assert!(matches!(error, ThesisError::Mismatch { .. }), "{error:?}");
    assert!(error.to_string().contains("normaliser.json"), "{error}");
}

#[test]
fn dancing_to_features_equals_dancing_to_the_song() {
    let dir = tempfile::tempdir().unwrap();
    let song = dir.path().join("tone.wav");
    write_song(&song, 40_000, 330.0);
    let choreographer = builtin();
    let from_song = choreographer.dance(&song).unwrap();
    let (features, _) =
        features_from_file(&song, &feature_config(26.0), &DecodeOptions::default()).unwrap();
    let from_features = choreographer.dance_to_features(&features.data).unwrap();
    assert_eq!(
        from_song.motion.frame_count(),
        from_features.motion.frame_count()
    );
    assert_eq!(from_song.motion.values, from_features.motion.values);
}

/// FNV-1a 64, the fingerprint manifest.json records (written out here so that the edited
/// models below pass the fingerprint check and reach the check under test).
fn fnv1a(bytes: &[u8]) -> String {
    let mut hash: u64 = 0xcbf2_9ce4_8422_2325;
    for &b in bytes {
        hash ^= u64::from(b);
        hash = hash.wrapping_mul(0x0000_0100_0000_01b3);
    }
    format!("{hash:016x}")
}

/// Replaces `file` of the snapshot with `bytes` and records its new fingerprint.
fn replace_vouched(snapshot: &Path, file: &str, bytes: &[u8]) {
    let manifest = snapshot.join("manifest.json");
    let text = std::fs::read_to_string(&manifest).unwrap();
    let old = fnv1a(&std::fs::read(snapshot.join(file)).unwrap());
    assert!(text.contains(&old), "{text}");
    std::fs::write(snapshot.join(file), bytes).unwrap();
    std::fs::write(&manifest, text.replace(&old, &fnv1a(bytes))).unwrap();
}

/// Adds an entry for `name` to the manifest's files (or, with `instead_of`, renames that one).
fn manifest_naming(snapshot: &Path, name: &str, instead_of: Option<&str>) {
    let manifest = snapshot.join("manifest.json");
    let text = std::fs::read_to_string(&manifest).unwrap();
    let edited = match instead_of {
        Some(old) => text.replacen(&format!("{old:?}"), &format!("{name:?}"), 1),
        None => text.replacen(
            "\"files\": {",
            &format!("\"files\": {{ {name:?}: \"0\","),
            1,
        ),
    };
    assert_ne!(edited, text);
    std::fs::write(&manifest, edited).unwrap();
}

/// Runs `work` on a thread and fails if it does not return within 30 s (a FIFO opened for
/// reading blocks forever).
fn within_30_s<T: Send + 'static>(work: impl FnOnce() -> T + Send + 'static) -> T {
    let (send, receive) = std::sync::mpsc::channel();
    std::thread::spawn(move || send.send(work()).unwrap());
    receive
        .recv_timeout(std::time::Duration::from_secs(30))
        .expect("the load hung")
}

#[test]
fn a_manifest_may_name_only_the_snapshots_own_files() {
    for name in [
        "/etc/passwd",
        "../../../../dev/zero",
        "../MODEL",
        "notes.txt",
    ] {
        let dir = edited_builtin(|snapshot| manifest_naming(snapshot, name, None));
        let error = ThesisNetwork::load(dir.path(), &default_device()).unwrap_err();
        let text = error.to_string();
        assert!(
            matches!(error, ThesisError::Format { .. }),
            "{name}: {error:?}"
        );
        assert!(text.contains("manifest.json"), "{text}");
        assert!(text.contains("not one of a snapshot's files"), "{text}");
        assert!(!text.contains("root:"), "{text}");
    }
    // Leaving a loaded file out of the manifest is refused too.
    let dir =
        edited_builtin(|snapshot| manifest_naming(snapshot, "optimizer.bpk", Some("weights.bpk")));
    let error = ThesisNetwork::load(dir.path(), &default_device()).unwrap_err();
    assert!(
        error
            .to_string()
            .contains("lists no fingerprint for weights.bpk"),
        "{error}"
    );
}

#[cfg(unix)]
#[test]
fn a_fifo_or_device_in_a_model_directory_is_refused_without_blocking() {
    for target in ["fifo", "/dev/zero"] {
        let dir = edited_builtin(|snapshot| {
            let weights = snapshot.join("weights.bpk");
            std::fs::remove_file(&weights).unwrap();
            if target == "fifo" {
                let status = std::process::Command::new("mkfifo").arg(&weights).status();
                assert!(status.unwrap().success());
            } else {
                std::os::unix::fs::symlink(target, &weights).unwrap();
            }
        });
        let path = dir.path().to_path_buf();
        let error = within_30_s(move || ThesisNetwork::load(&path, &default_device()).unwrap_err());
        let text = error.to_string();
        assert!(text.contains("weights.bpk"), "{text}");
        assert!(text.contains("not a regular file"), "{text}");
    }
}

#[test]
fn a_model_pointer_may_name_only_a_snapshot_of_its_directory() {
    for name in ["/etc", "../../elsewhere", "snapshots/../../x", ""] {
        let dir = edited_builtin(|_| {});
        std::fs::write(dir.path().join("MODEL"), format!("{name}\n")).unwrap();
        let error = ThesisNetwork::load(dir.path(), &default_device()).unwrap_err();
        let text = error.to_string();
        assert!(text.contains("MODEL"), "{text}");
        assert!(
            text.contains("not a snapshot of this directory"),
            "{name}: {text}"
        );
    }
}

#[test]
fn non_finite_weights_and_a_zero_deviation_are_refused_at_load() {
    // NaN bytes over the middle of the weights (all tensors are f32 arrays there).
    let dir = edited_builtin(|snapshot| {
        let mut bytes = std::fs::read(snapshot.join("weights.bpk")).unwrap();
        let middle = bytes.len() / 2;
        bytes[middle..middle + 4096].fill(0xff);
        replace_vouched(snapshot, "weights.bpk", &bytes);
    });
    let error = ThesisNetwork::load(dir.path(), &default_device()).unwrap_err();
    assert!(
        matches!(
            error,
            ThesisError::Weights {
                source: WeightsError::NotFinite,
                ..
            }
        ),
        "{error:?}"
    );
    assert!(error.to_string().contains("non-finite"), "{error}");

    let dir = edited_builtin(|snapshot| {
        let text = std::fs::read_to_string(snapshot.join("normaliser.json")).unwrap();
        let (head, tail) = text.split_at(text.find("\"std\":[").unwrap() + 7);
        let rest = &tail[tail.find([',', ']']).unwrap()..];
        replace_vouched(
            snapshot,
            "normaliser.json",
            format!("{head}0.0{rest}").as_bytes(),
        );
    });
    let error = ThesisNetwork::load(dir.path(), &default_device()).unwrap_err();
    let text = error.to_string();
    assert!(text.contains("normaliser.json"), "{text}");
    assert!(text.contains("standard deviation 0 is 0"), "{text}");
}

#[test]
fn a_manifest_contradicting_the_config_or_a_config_out_of_range_is_refused() {
    let dir = edited_builtin(|snapshot| {
        let manifest = snapshot.join("manifest.json");
        let text = std::fs::read_to_string(&manifest).unwrap();
        let edited = text.replace("\"joints\": 17", "\"joints\": 16");
        assert_ne!(edited, text);
        std::fs::write(&manifest, edited).unwrap();
    });
    let error = ThesisNetwork::load(dir.path(), &default_device()).unwrap_err();
    assert!(matches!(error, ThesisError::Mismatch { .. }), "{error:?}");
    assert!(
        error.to_string().contains("joints of manifest.json"),
        "{error}"
    );

    let dir = edited_builtin(|snapshot| {
        let text = std::fs::read_to_string(snapshot.join("config.toml")).unwrap();
        let edited = text.replace("fps = 26.0", "fps = 1e9");
        assert_ne!(edited, text);
        replace_vouched(snapshot, "config.toml", edited.as_bytes());
    });
    let error = ThesisNetwork::load(dir.path(), &default_device()).unwrap_err();
    let text = error.to_string();
    assert!(text.contains("config.toml"), "{text}");
    assert!(text.contains("fps must be in (0, 1000]"), "{text}");
}

#[test]
fn a_malformed_config_keeps_the_toml_parsers_error_and_line() {
    let dir = edited_builtin(|snapshot| {
        let text = std::fs::read_to_string(snapshot.join("config.toml")).unwrap();
        // Line 4 (`input_dim = 755`) loses its value.
        let mut lines: Vec<String> = text.lines().map(str::to_string).collect();
        assert!(lines[3].starts_with("input_dim"), "{text}");
        lines[3] = "input_dim = ".into();
        replace_vouched(snapshot, "config.toml", lines.join("\n").as_bytes());
    });
    let error = ThesisNetwork::load(dir.path(), &default_device()).unwrap_err();
    let ThesisError::Format {
        path,
        source: FormatError::Toml(toml),
    } = &error
    else {
        panic!("{error:?}");
    };
    assert!(path.ends_with("config.toml"), "{path:?}");
    // The parser's own error is the cause, with its place in the text.
    let cause = std::error::Error::source(&error).expect("a cause");
    assert!(cause.to_string().contains("line 4"), "{cause}");
    assert!(toml.span().is_some(), "{toml:?}");
}
