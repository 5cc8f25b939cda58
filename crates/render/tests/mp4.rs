//! MP4 output, checked with ffprobe: one video stream with one frame per motion frame, and the
//! song as one audio stream as long as the motion.

use choreo_render::{AudioClip, RenderOptions, Scene, write_mp4};
use std::path::Path;
use test_support::drawing::dancer;
use test_support::have_program;

/// `(codec_type, nb_read_frames, duration)` of each stream, from ffprobe.
fn streams(path: &Path) -> Vec<(String, Option<u64>, f64)> {
    let output = std::process::Command::new("ffprobe")
        .args(["-v", "error", "-count_frames", "-show_entries"])
        .args(["stream=codec_type,nb_read_frames,duration", "-of", "json"])
        .arg(path)
        .output()
        .unwrap();
    assert!(
        output.status.success(),
        "{}",
        String::from_utf8_lossy(&output.stderr)
    );
    let json: serde_json::Value = serde_json::from_slice(&output.stdout).unwrap();
    json["streams"]
        .as_array()
        .unwrap()
        .iter()
        .map(|stream| {
            let number = |key: &str| stream[key].as_str().and_then(|s| s.parse::<f64>().ok());
            (
                stream["codec_type"].as_str().unwrap().to_string(),
                number("nb_read_frames").map(|n| n as u64),
                number("duration").unwrap_or(f64::NAN),
            )
        })
        .collect()
}

fn options() -> RenderOptions {
    RenderOptions {
        width: 320,
        height: 240,
        ..RenderOptions::default()
    }
}

#[test]
fn video_has_one_frame_per_motion_frame() {
    if !have_program("ffmpeg", "video_has_one_frame_per_motion_frame") {
        return;
    }
    let figure = dancer(30.0, 3.0);
    let folder = tempfile::tempdir().unwrap();
    let path = folder.path().join("dance.mp4");
    write_mp4(Scene::from(&figure), &options(), None, &path).unwrap();
    let found = streams(&path);
    assert_eq!(found.len(), 1, "{found:?}");
    let (kind, frames, _) = &found[0];
    assert_eq!(kind, "video");
    assert!(
        frames.unwrap().abs_diff(90) <= 1,
        "{frames:?} frames, expected 90"
    );
    // Nothing but the finished file is left behind.
    assert_eq!(std::fs::read_dir(folder.path()).unwrap().count(), 1);
}

#[test]
fn song_is_muxed_from_its_offset_for_the_length_of_the_motion() {
    if !have_program(
        "ffmpeg",
        "song_is_muxed_from_its_offset_for_the_length_of_the_motion",
    ) {
        return;
    }
    let folder = tempfile::tempdir().unwrap();
    // A 6-second 440 Hz "song".
    let song_path = folder.path().join("song.wav");
    let samples: Vec<f32> = (0..6 * 44_100)
        .map(|i| (i as f32 * 440.0 * std::f32::consts::TAU / 44_100.0).sin() * 0.3)
        .collect();
    std::fs::write(
        &song_path,
        AudioClip::from_samples(&samples, 44_100).unwrap().bytes(),
    )
    .unwrap();
    let clip = AudioClip::from_file(&song_path, 1.5).unwrap();
    let figure = dancer(25.0, 2.4);
    let path = folder.path().join("dance.mp4");
    write_mp4(Scene::from(&figure), &options(), Some(&clip), &path).unwrap();
    let found = streams(&path);
    let videos: Vec<_> = found.iter().filter(|s| s.0 == "video").collect();
    let audios: Vec<_> = found.iter().filter(|s| s.0 == "audio").collect();
    assert_eq!((videos.len(), audios.len()), (1, 1), "{found:?}");
    assert!(videos[0].1.unwrap().abs_diff(60) <= 1, "{:?}", videos[0]);
    assert!(
        (audios[0].2 - 2.4).abs() < 0.1,
        "audio lasts {} s, expected 2.4",
        audios[0].2
    );
}
