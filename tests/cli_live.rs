//! `choreo live` end to end on a generated song fed as if it played (`--simulate`): the BVH
//! stream on standard output is a whole BVH file of the song's length, the same dance as the
//! file `-o` writes, and the inputs not built yet or missing are clear errors.

use std::process::Command;

use audio_features::synthetic::{Groove, SongSpec, synthesize};

const CHOREO: &str = env!("CARGO_BIN_EXE_choreo");

#[test]
fn a_simulated_song_streams_a_whole_bvh_that_is_the_written_file() {
    let dir = tempfile::tempdir().unwrap();
    let song = dir.path().join("backbeat.wav");
    let synthetic = synthesize(&SongSpec::steady(Groove::Backbeat, 116.0, 12.0), 22_050);
    test_support::write_wav_f32(&song, synthetic.sample_rate, 1, &synthetic.samples);
    let file = dir.path().join("live.bvh");
    let output = Command::new(CHOREO)
        .args(["live", "--simulate", "--bvh-stream", "-v", "-o"])
        .arg(&file)
        .arg(&song)
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert!(output.status.success(), "{stderr}");
    assert!(stderr.contains("99th percentile"), "{stderr}");
    let streamed = bvh::Bvh::parse(&String::from_utf8_lossy(&output.stdout)).unwrap();
    assert_eq!(
        streamed.motion.frame_count(),
        (12.0f64 * 26.0).floor() as usize + 1
    );
    let written = bvh::Bvh::from_path(&file).unwrap();
    assert_eq!(streamed, written);
    // It dances: the root travels and the joints turn.
    let first = written.motion.frames().next().unwrap().to_vec();
    let last = written.motion.frames().last().unwrap().to_vec();
    assert!(
        first
            .iter()
            .zip(&last)
            .filter(|(a, b)| (*a - *b).abs() > 5.0)
            .count()
            > 5
    );
}

#[test]
fn inputs_not_built_and_missing_songs_are_clear_errors() {
    let run = |args: &[&str]| {
        let output = Command::new(CHOREO).args(args).output().unwrap();
        assert_eq!(output.status.code(), Some(1), "{args:?}");
        String::from_utf8_lossy(&output.stderr).into_owned()
    };
    let dir = tempfile::tempdir().unwrap();
    let missing = dir.path().join("no-such-song.mp3");
    let missing = missing.to_str().unwrap();
    assert!(run(&["live", missing, "--bvh-stream"]).contains("--simulate"));
    assert!(run(&["live", missing, "--simulate"]).contains("--bvh-stream"));
    assert!(run(&["live", missing, "--simulate", "--bvh-stream"]).contains("no-such-song.mp3"));
}
