//! The `choreo` binary end to end: dance to a generated WAV with the built-in model, then read
//! the result back with `choreo bvh info`.

use std::process::Command;

const CHOREO: &str = env!("CARGO_BIN_EXE_choreo");

fn write_tone(path: &std::path::Path, seconds: f32) {
    let spec = hound::WavSpec {
        channels: 1,
        sample_rate: 16_000,
        bits_per_sample: 16,
        sample_format: hound::SampleFormat::Int,
    };
    let mut writer = hound::WavWriter::create(path, spec).unwrap();
    for n in 0..(seconds * 16_000.0) as usize {
        let t = n as f32 / 16_000.0;
        let value = 0.4 * (2.0 * std::f32::consts::PI * 330.0 * t).sin();
        writer.write_sample((value * 20_000.0) as i16).unwrap();
    }
    writer.finalize().unwrap();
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
