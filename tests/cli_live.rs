//! `choreo live` end to end on a generated song fed as if it played (`--simulate`): the BVH
//! stream on standard output is a whole BVH file of the song's length, the same dance as the
//! file `-o` writes; a signal leaves `-o` whole; `--speed` paces the feed; and the inputs not
//! built yet or missing are clear errors.

use std::process::Command;

use audio_features::synthetic::{Groove, SongSpec, synthesize};

const CHOREO: &str = env!("CARGO_BIN_EXE_choreo");

/// A backbeat at 116 bpm, `seconds` long, as a WAV in `dir`.
fn backbeat(dir: &std::path::Path, seconds: f64) -> std::path::PathBuf {
    let song = dir.join("backbeat.wav");
    let synthetic = synthesize(&SongSpec::steady(Groove::Backbeat, 116.0, seconds), 22_050);
    test_support::write_wav_f32(&song, synthetic.sample_rate, 1, &synthetic.samples);
    song
}

#[test]
fn a_simulated_song_streams_a_whole_bvh_that_is_the_written_file() {
    let dir = tempfile::tempdir().unwrap();
    let song = backbeat(dir.path(), 12.0);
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

/// Ctrl-C (SIGINT) or SIGTERM while a song plays leaves `-o` a whole BVH file of the frames
/// made until then: the first frames of the uninterrupted dance, exactly.
#[cfg(unix)]
#[test]
fn a_signal_leaves_a_whole_bvh_file_of_the_frames_made() {
    let dir = tempfile::tempdir().unwrap();
    let song = backbeat(dir.path(), 30.0);
    let whole = simulated_dance(&song, &dir.path().join("whole.bvh"));
    assert_eq!(whole.motion.frame_count(), 30 * 26 + 1);
    for signal in [libc::SIGINT, libc::SIGTERM] {
        let cut = dir.path().join(format!("cut-{signal}.bvh"));
        // Four times real time: 7.5 s for the song, stopped after about 2 s of it.
        let child = Command::new(CHOREO)
            .args(["live", "--simulate", "--speed", "4", "-o"])
            .arg(&cut)
            .arg(&song)
            .stdout(std::process::Stdio::piped())
            .stderr(std::process::Stdio::piped())
            .spawn()
            .unwrap();
        // Once its temporary output file is there, the signals are the program's; then about
        // 2 s of playing.
        let started = std::time::Instant::now();
        while !std::fs::read_dir(dir.path()).unwrap().any(|entry| {
            entry
                .unwrap()
                .file_name()
                .to_string_lossy()
                .contains(&format!("cut-{signal}"))
        }) {
            assert!(started.elapsed().as_secs() < 60, "no output file");
            std::thread::sleep(std::time::Duration::from_millis(20));
        }
        std::thread::sleep(std::time::Duration::from_millis(2000));
        // SAFETY: a signal to the child this test started and has not waited for yet.
        assert_eq!(unsafe { libc::kill(child.id() as libc::pid_t, signal) }, 0);
        let output = child.wait_with_output().unwrap();
        let stderr = String::from_utf8_lossy(&output.stderr);
        assert!(output.status.success(), "signal {signal}: {stderr}");
        assert!(stderr.contains("stopped by a signal"), "{stderr}");
        let cut = bvh::Bvh::from_path(&cut).unwrap();
        let frames = cut.motion.frame_count();
        assert!(
            frames > 26 && frames < whole.motion.frame_count(),
            "signal {signal}: {frames} frames"
        );
        let made: Vec<&[f64]> = whole.motion.frames().take(frames).collect();
        assert!(cut.motion.frames().eq(made), "signal {signal}");
        assert_eq!(cut.skeleton, whole.skeleton);
    }
}

/// `--speed` feeds the song at that many times real time; it needs `--simulate` and a speed
/// above zero.
#[test]
fn speed_paces_the_song_and_is_checked() {
    let dir = tempfile::tempdir().unwrap();
    let song = backbeat(dir.path(), 4.0);
    let out = dir.path().join("paced.bvh");
    let started = std::time::Instant::now();
    let output = Command::new(CHOREO)
        .args(["live", "--simulate", "--speed", "2", "-o"])
        .arg(&out)
        .arg(&song)
        .output()
        .unwrap();
    assert!(
        output.status.success(),
        "{}",
        String::from_utf8_lossy(&output.stderr)
    );
    // The last block arrives 2 s after the first: a lower bound, whatever the machine.
    assert!(
        started.elapsed().as_secs_f64() >= 1.95,
        "{:?}",
        started.elapsed()
    );
    assert_eq!(
        bvh::Bvh::from_path(&out).unwrap().motion.frame_count(),
        4 * 26 + 1
    );
    let refused = |args: &[&str]| {
        let output = Command::new(CHOREO).args(args).arg(&song).output().unwrap();
        assert_eq!(output.status.code(), Some(2), "{args:?}");
        String::from_utf8_lossy(&output.stderr).into_owned()
    };
    assert!(refused(&["live", "--simulate", "--speed", "0", "-o", "x.bvh"]).contains("above 0"));
    assert!(refused(&["live", "--speed", "2", "-o", "x.bvh"]).contains("--simulate"));
}

/// 30 s of silence mid-song: the tracker keeps the pulse a while, then loses the beat and the
/// dancer holds its pose (said on standard error); when the music is back it dances on from
/// where it stood, the missed beats not danced all at once (the root never jumps), and the
/// file is whole.
#[test]
fn thirty_seconds_of_silence_hold_the_dancer_and_the_dance_goes_on_after() {
    let dir = tempfile::tempdir().unwrap();
    let rate = 22_050;
    let part = synthesize(&SongSpec::steady(Groove::Backbeat, 116.0, 10.0), rate).samples;
    let mut samples = part.clone();
    samples.extend(std::iter::repeat_n(0.0f32, 30 * rate as usize));
    samples.extend(&part);
    let song = dir.path().join("silence.wav");
    test_support::write_wav_f32(&song, rate, 1, &samples);
    let out = dir.path().join("live.bvh");
    let output = Command::new(CHOREO)
        .args(["live", "--simulate", "-o"])
        .arg(&out)
        .arg(&song)
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert!(output.status.success(), "{stderr}");
    assert!(stderr.contains("no beat heard"), "{stderr}");
    assert!(stderr.contains("the beat is back"), "{stderr}");
    let dance = bvh::Bvh::from_path(&out).unwrap();
    let fps = 26.0;
    assert_eq!(
        dance.motion.frame_count(),
        (50.0f64 * fps).floor() as usize + 1
    );
    let frames: Vec<Vec<f64>> = dance.motion.frames().map(<[f64]>::to_vec).collect();
    assert!(frames.iter().flatten().all(|v| v.is_finite()));
    // The root's step over the floor per frame, and the joints' mean change (degrees).
    let root_step =
        |f: usize| (frames[f][0] - frames[f - 1][0]).hypot(frames[f][2] - frames[f - 1][2]);
    let joint_change = |f: usize| {
        let (a, b) = (&frames[f][3..], &frames[f - 1][3..]);
        a.iter().zip(b).map(|(x, y)| (x - y).abs()).sum::<f64>() / a.len() as f64
    };
    let fastest = (1..frames.len()).map(root_step).fold(0.0, f64::max);
    // Dancing the 30 s of missed beats at once would move it metres (it did: 57 cm in a frame
    // on a song with a silence); 20 cm a frame is 5 m/s, faster than any dancer.
    assert!(fastest < 20.0, "the root jumped {fastest} cm in a frame");
    let mean = |range: std::ops::Range<f64>| {
        let frames: Vec<usize> =
            ((range.start * fps) as usize..(range.end * fps) as usize).collect();
        frames.iter().map(|&f| joint_change(f)).sum::<f64>() / frames.len() as f64
    };
    // The tracker keeps the pulse for some seconds of quiet (10 s on this song), then lets go.
    let held = mean(24.0..38.0);
    let dancing_before = mean(4.0..10.0);
    let dancing_after = mean(44.0..50.0);
    assert!(
        held < 0.01,
        "the dancer moved {held} degrees a frame in the silence"
    );
    assert!(
        dancing_before > 0.3 && dancing_after > 0.3,
        "it danced {dancing_before} and {dancing_after} degrees a frame around the silence"
    );
}

/// `choreo live SONG --simulate -o OUT` (which must succeed), read back.
fn simulated_dance(song: &std::path::Path, out: &std::path::Path) -> bvh::Bvh {
    let output = Command::new(CHOREO)
        .args(["live", "--simulate", "-o"])
        .arg(out)
        .arg(song)
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert!(output.status.success(), "{stderr}");
    bvh::Bvh::from_path(out).unwrap()
}

/// Runs `choreo live ARGS` with `input` piped to its standard input.
fn live_with_stdin(args: &[&str], input: &[u8]) -> std::process::Output {
    use std::io::Write;
    let mut child = Command::new(CHOREO)
        .arg("live")
        .args(args)
        .stdin(std::process::Stdio::piped())
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    let mut stdin = child.stdin.take().unwrap();
    let input = input.to_vec();
    // Written from a thread: the child writes its output meanwhile.
    let writer = std::thread::spawn(move || {
        let _ = stdin.write_all(&input);
    });
    let output = child.wait_with_output().unwrap();
    writer.join().unwrap();
    output
}

/// Raw PCM piped to `--stdin` is the same music as the file it came from: the same dance,
/// frame for frame, at the analysis rate and after resampling a stereo 44.1 kHz stream.
#[test]
fn raw_pcm_on_standard_input_dances_as_the_file_does() {
    let dir = tempfile::tempdir().unwrap();
    let song = synthesize(&SongSpec::steady(Groove::Backbeat, 116.0, 12.0), 22_050);
    let wav = dir.path().join("song.wav");
    test_support::write_wav_f32(&wav, 22_050, 1, &song.samples);
    let from_file = simulated_dance(&wav, &dir.path().join("file.bvh"));

    let piped = dir.path().join("piped.bvh");
    let bytes: Vec<u8> = song.samples.iter().flat_map(|s| s.to_le_bytes()).collect();
    let output = live_with_stdin(
        &[
            "--stdin",
            "--rate",
            "22050",
            "--format",
            "f32",
            "-o",
            piped.to_str().unwrap(),
        ],
        &bytes,
    );
    assert!(
        output.status.success(),
        "{}",
        String::from_utf8_lossy(&output.stderr)
    );
    assert_eq!(bvh::Bvh::from_path(&piped).unwrap(), from_file);

    // Stereo 16-bit at 44.1 kHz, against the WAV of the same samples.
    let stereo: Vec<i16> = song
        .samples
        .iter()
        .flat_map(|&s| {
            let s = (s * 12_000.0) as i16;
            [s, s, s, s] // two frames of two channels per 22.05 kHz sample
        })
        .collect();
    let wav = dir.path().join("stereo.wav");
    test_support::write_wav_i16(&wav, 44_100, 2, &stereo);
    let from_file = simulated_dance(&wav, &dir.path().join("stereo-file.bvh"));
    let bytes: Vec<u8> = stereo.iter().flat_map(|s| s.to_le_bytes()).collect();
    let output = live_with_stdin(
        &[
            "--stdin",
            "--rate",
            "44100",
            "--channels",
            "2",
            "-o",
            piped.to_str().unwrap(),
        ],
        &bytes,
    );
    assert!(
        output.status.success(),
        "{}",
        String::from_utf8_lossy(&output.stderr)
    );
    assert_eq!(bvh::Bvh::from_path(&piped).unwrap(), from_file);
}

/// What standard input can do wrong: close at once, end inside a frame, carry a NaN; and a
/// stream of unknown length asked for a BVH stream without --seconds.
#[test]
fn standard_input_that_ends_early_or_carries_garbage_is_handled() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out.bvh");
    let out_arg = out.to_str().unwrap();
    // Closed at once: a valid (tiny) dance, no panic, with -v too.
    let output = live_with_stdin(&["--stdin", "--rate", "44100", "-v", "-o", out_arg], &[]);
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert!(output.status.success(), "{stderr}");
    assert!(stderr.contains("no music arrived"), "{stderr}");
    assert!(bvh::Bvh::from_path(&out).unwrap().motion.frame_count() <= 1);
    // Half a frame at the end: said, and the rest danced.
    let song = synthesize(&SongSpec::steady(Groove::Backbeat, 116.0, 3.0), 22_050);
    let mut bytes: Vec<u8> = song
        .samples
        .iter()
        .flat_map(|&s| ((s * 12_000.0) as i16).to_le_bytes())
        .collect();
    bytes.push(7);
    let output = live_with_stdin(&["--stdin", "--rate", "22050", "-o", out_arg], &bytes);
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert!(output.status.success(), "{stderr}");
    assert!(
        stderr.contains("ended inside a frame (1 bytes left over)"),
        "{stderr}"
    );
    assert_eq!(
        bvh::Bvh::from_path(&out).unwrap().motion.frame_count(),
        3 * 26 + 1
    );
    // A NaN: the stream and the sample named, exit 1, the old file left as it was.
    let before = std::fs::read(&out).unwrap();
    let mut floats: Vec<u8> = vec![0; 4 * 1000];
    floats.extend_from_slice(&f32::NAN.to_le_bytes());
    let output = live_with_stdin(
        &[
            "--stdin", "--rate", "22050", "--format", "f32", "-o", out_arg,
        ],
        &floats,
    );
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert_eq!(output.status.code(), Some(1), "{stderr}");
    assert!(
        stderr.contains("<standard input>") && stderr.contains("sample 1000"),
        "{stderr}"
    );
    assert_eq!(std::fs::read(&out).unwrap(), before);
    // A BVH stream of unknown length needs --seconds; with it, the header is right.
    let output = live_with_stdin(&["--stdin", "--rate", "22050", "--bvh-stream"], &bytes);
    assert_eq!(output.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&output.stderr).contains("--seconds"));
    let output = live_with_stdin(
        &[
            "--stdin",
            "--rate",
            "22050",
            "--bvh-stream",
            "--seconds",
            "2",
        ],
        &bytes,
    );
    assert!(
        output.status.success(),
        "{}",
        String::from_utf8_lossy(&output.stderr)
    );
    let streamed = bvh::Bvh::parse(&String::from_utf8_lossy(&output.stdout)).unwrap();
    assert_eq!(streamed.motion.frame_count(), 2 * 26 + 1);
}

/// ALSA's null device (part of every alsa-lib's configuration): as an input it "generates
/// zero samples", as an output it discards them.
#[cfg(all(feature = "audio-devices", target_os = "linux"))]
const NULL_DEVICE: &str = "Discard all samples (playback) or generate zero samples (capture)";

/// `--mic` on an input that is not there, or a machine without one: a clear message naming the
/// input and what to do, no panic, nothing written.
#[cfg(feature = "audio-devices")]
#[test]
fn a_missing_audio_input_is_a_clear_error() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("mic.bvh");
    let output = Command::new(CHOREO)
        .args(["live", "--mic", "--device", "no such input", "-o"])
        .arg(&out)
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert_eq!(output.status.code(), Some(1), "{stderr}");
    assert!(
        stderr.contains("no audio input named \"no such input\"; the audio inputs here:"),
        "{stderr}"
    );
    assert!(!out.exists());
    // The default input: a dance where there is one, else an error that says which input
    // failed and how (never a panic, exit 101).
    let output = Command::new(CHOREO)
        .args(["live", "--mic", "--seconds", "1", "-o"])
        .arg(&out)
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&output.stderr);
    match output.status.code() {
        Some(0) => assert!(out.exists(), "{stderr}"),
        Some(1) => {
            assert!(stderr.contains("audio input"), "{stderr}");
            assert!(!out.exists());
        }
        other => panic!("exit {other:?}: {stderr}"),
    }
}

/// A real input stream (ALSA's null device, which gives silence as fast as it is read): the
/// dance of `--seconds` of it is written whole.
#[cfg(all(feature = "audio-devices", target_os = "linux"))]
#[test]
fn an_audio_input_dances_its_seconds() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("mic.bvh");
    let output = Command::new(CHOREO)
        .args([
            "live",
            "--mic",
            "--device",
            NULL_DEVICE,
            "--seconds",
            "2",
            "-o",
        ])
        .arg(&out)
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&output.stderr);
    if !output.status.success() && stderr.contains("no audio input named") {
        // An alsa-lib without its usual configuration.
        assert!(!test_support::in_ci(), "{stderr}");
        eprintln!("skipped: no ALSA null input here: {stderr}");
        return;
    }
    assert!(output.status.success(), "{stderr}");
    assert!(
        stderr.contains(&format!("listening to {NULL_DEVICE}")),
        "{stderr}"
    );
    let dance = bvh::Bvh::from_path(&out).unwrap();
    assert_eq!(dance.motion.frame_count(), 2 * 26 + 1);
}

/// `--play` on an output that is not there: a clear message naming it, nothing written.
#[cfg(feature = "audio-devices")]
#[test]
fn a_missing_audio_output_is_a_clear_error() {
    let dir = tempfile::tempdir().unwrap();
    let song = backbeat(dir.path(), 3.0);
    let out = dir.path().join("played.bvh");
    let output = Command::new(CHOREO)
        .args(["live", "--play", "--device", "no such output", "-o"])
        .arg(&out)
        .arg(&song)
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert_eq!(output.status.code(), Some(1), "{stderr}");
    assert!(
        stderr.contains("no audio output named \"no such output\"; the audio outputs here:"),
        "{stderr}"
    );
    assert!(!out.exists());
}

/// `--play` on a real output stream (ALSA's null device, which discards what it is given):
/// the song plays in real time and the dance is the one of the same song simulated.
#[cfg(all(feature = "audio-devices", target_os = "linux"))]
#[test]
fn a_played_song_dances_in_real_time_as_the_simulated_one() {
    let dir = tempfile::tempdir().unwrap();
    let song = backbeat(dir.path(), 2.5);
    let played = dir.path().join("played.bvh");
    let started = std::time::Instant::now();
    let output = Command::new(CHOREO)
        .args(["live", "--play", "--device", NULL_DEVICE, "-o"])
        .arg(&played)
        .arg(&song)
        .output()
        .unwrap();
    let took = started.elapsed().as_secs_f64();
    let stderr = String::from_utf8_lossy(&output.stderr);
    if !output.status.success() && stderr.contains("no audio output named") {
        assert!(!test_support::in_ci(), "{stderr}");
        eprintln!("skipped: no ALSA null output here: {stderr}");
        return;
    }
    assert!(output.status.success(), "{stderr}");
    assert!(
        stderr.contains(&format!("playing on {NULL_DEVICE}")),
        "{stderr}"
    );
    // Paced by the song's own length, not as fast as the machine goes.
    assert!(took >= 2.3, "{took} s for a 2.5-s song");
    let simulated = simulated_dance(&song, &dir.path().join("simulated.bvh"));
    assert_eq!(bvh::Bvh::from_path(&played).unwrap(), simulated);
}
