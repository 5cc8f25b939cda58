//! The `choreo` binary end to end: dance to a generated WAV with the built-in model, then read
//! the result back with `choreo bvh info`.

use std::process::Command;

const CHOREO: &str = env!("CARGO_BIN_EXE_choreo");

fn write_tone(path: &std::path::Path, seconds: f32) {
    let samples: Vec<i16> = (0..(seconds * 16_000.0) as usize)
        .map(|n| {
            let t = n as f32 / 16_000.0;
            let value = 0.4 * (2.0 * std::f32::consts::PI * 330.0 * t).sin();
            (value * 20_000.0) as i16
        })
        .collect();
    test_support::write_wav_i16(path, 16_000, 1, &samples);
}

#[test]
fn dance_writes_a_bvh_that_bvh_info_reads() {
    let dir = tempfile::tempdir().unwrap();
    let song = dir.path().join("tone.wav");
    let dance = dir.path().join("dance.bvh");
    write_tone(&song, 3.0);

    let output = Command::new(CHOREO)
        .args([
            "dance",
            song.to_str().unwrap(),
            "-o",
            dance.to_str().unwrap(),
        ])
        .output()
        .unwrap();
    assert!(
        output.status.success(),
        "{}",
        String::from_utf8_lossy(&output.stderr)
    );

    let info = Command::new(CHOREO)
        .args(["bvh", "info", "--json", dance.to_str().unwrap()])
        .output()
        .unwrap();
    assert!(
        info.status.success(),
        "{}",
        String::from_utf8_lossy(&info.stderr)
    );
    let json: serde_json::Value = serde_json::from_slice(&info.stdout).unwrap();
    // 3 s at 26 fps is 78 frames.
    assert_eq!(json["frames"], 78, "{json}");
    assert!(
        (json["fps"].as_f64().unwrap() - 26.0).abs() < 1e-9,
        "{json}"
    );
}

#[test]
fn dance_to_a_missing_song_fails_with_one_line_naming_it() {
    let dir = tempfile::tempdir().unwrap();
    let output = Command::new(CHOREO)
        .args(["dance", "/nonexistent/song.mp3", "-o"])
        .arg(dir.path().join("x.bvh"))
        .output()
        .unwrap();
    assert!(!output.status.success());
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert!(
        stderr.starts_with("error: ") && stderr.contains("/nonexistent/song.mp3"),
        "{stderr}"
    );
    assert_eq!(stderr.trim_end().lines().count(), 1, "{stderr}");
}

/// Blender reads what `choreo dance` writes: scripts/blender/render_dance.py imports it as an
/// armature with every joint as a bone, every frame keyed at 26 fps, and renders two frames.
/// Runs only where `blender` is installed (.ci/run does not install it).
#[test]
fn blender_imports_a_dance_written_by_choreo_dance() {
    let installed = Command::new("blender")
        .arg("--version")
        .output()
        .is_ok_and(|output| output.status.success());
    if !installed {
        eprintln!("skipped: blender_imports_a_dance_written_by_choreo_dance: no `blender`");
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let song = dir.path().join("tone.wav");
    let dance = dir.path().join("dance.bvh");
    write_tone(&song, 3.0);
    let status = Command::new(CHOREO)
        .arg("dance")
        .arg(&song)
        .arg("-o")
        .arg(&dance)
        .status()
        .unwrap();
    assert!(status.success());
    let ours = bvh::Bvh::from_path(&dance).unwrap();

    let script = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/scripts/blender/render_dance.py"
    );
    let info_path = dir.path().join("info.json");
    let output = Command::new("blender")
        .args(["-b", "--factory-startup", "--python", script, "--"])
        .arg(&dance)
        .arg(dir.path().join("frame_####.png"))
        .args(["--frames", "2", "--size", "320x240", "--info"])
        .arg(&info_path)
        .output()
        .unwrap();
    let log = String::from_utf8_lossy(&output.stdout);
    assert!(output.status.success(), "blender failed:\n{log}");
    assert!(!log.contains("Traceback"), "the script raised:\n{log}");
    let info: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&info_path).unwrap()).unwrap();
    assert_eq!(
        info["bones"].as_u64(),
        Some(ours.skeleton.joints.len() as u64),
        "{info}"
    );
    assert_eq!(
        info["frames"].as_u64(),
        Some(ours.motion.frame_count() as u64),
        "{info}"
    );
    assert_eq!(info["keyed_frames"], info["frames"], "{info}");
    assert!(
        (info["fps"].as_f64().unwrap() - 26.0).abs() < 1e-3,
        "{info}"
    );
    for frame in ["frame_0001.png", "frame_0002.png"] {
        assert!(
            dir.path().join(frame).is_file(),
            "{frame} not rendered:\n{log}"
        );
    }
}
