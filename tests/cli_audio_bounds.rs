//! The music commands on hostile inputs (issue 15): a WAV whose header says 1 Hz, absurd
//! `--rate`, `--n-fft` and `--sr`, float samples of 1e18 and 3e38. Each runs under a 3 GB
//! address-space limit and a 60 s timeout, and must end with an ordinary error exit (1, or 2
//! for an option clap refuses) — not a signal, not a panic (101), not a timeout — naming the
//! file or the option, and leave no output file behind.

use std::path::Path;
use std::process::{Command, Output};
use test_support::{write_wav_f32, write_wav_i16};

const CHOREO: &str = env!("CARGO_BIN_EXE_choreo");

/// `choreo ARGS` under `prlimit --as=3000000000 -- timeout 60`.
fn choreo_limited(args: &[&str]) -> Output {
    Command::new("prlimit")
        .args(["--as=3000000000", "--", "timeout", "60", CHOREO])
        .args(args)
        .output()
        .expect("prlimit and timeout (util-linux, coreutils) are installed")
}

/// An error exit of the CLI's own (1) or clap's (2): killed by a signal, a panic (101), a
/// timeout (124) or success all fail. Returns stderr.
fn assert_error_exit(output: &Output, what: &str) -> String {
    let stderr = String::from_utf8_lossy(&output.stderr).into_owned();
    match output.status.code() {
        Some(1 | 2) => {}
        other => panic!(
            "{what}: exit {other:?} (status {}), stderr:\n{stderr}",
            output.status
        ),
    }
    assert!(!stderr.contains("panicked"), "{what}: {stderr}");
    stderr
}

/// One second of a 440 Hz tone at 16 kHz, amplitude 0.5.
fn tone() -> Vec<f32> {
    (0..16_000)
        .map(|n| 0.5 * (2.0 * std::f32::consts::PI * 440.0 * n as f32 / 16_000.0).sin())
        .collect()
}

fn str(path: &Path) -> &str {
    path.to_str().unwrap()
}

#[test]
fn a_normal_song_still_works_under_the_same_limits() {
    // The control: the limits themselves do not make the commands fail.
    let dir = tempfile::tempdir().unwrap();
    let song = dir.path().join("tone.wav");
    write_wav_f32(&song, 16_000, 1, &tone());
    let npy = dir.path().join("feats.npy");
    let output = choreo_limited(&["features", str(&song), "-o", str(&npy)]);
    assert!(
        output.status.success(),
        "{}",
        String::from_utf8_lossy(&output.stderr)
    );
    assert!(npy.is_file());
    let stretched = dir.path().join("slow.wav");
    let output = choreo_limited(&[
        "stretch",
        str(&song),
        "--rate",
        "0.1",
        "-o",
        str(&stretched),
    ]);
    assert!(
        output.status.success(),
        "{}",
        String::from_utf8_lossy(&output.stderr)
    );
    assert_eq!(
        hound::WavReader::open(&stretched).unwrap().duration(),
        160_000
    );
}

#[test]
fn a_one_hertz_header_is_refused_by_features_and_beats() {
    let dir = tempfile::tempdir().unwrap();
    // 32 KB of samples that the header says last 4.4 hours.
    let song = dir.path().join("one-hertz.wav");
    write_wav_i16(&song, 1, 1, &vec![1_000i16; 16_000]);
    let npy = dir.path().join("feats.npy");
    let output = choreo_limited(&["features", str(&song), "-o", str(&npy)]);
    let stderr = assert_error_exit(&output, "features");
    assert!(stderr.contains(str(&song)), "{stderr}");
    assert!(stderr.contains("sample rate 1 Hz"), "{stderr}");
    assert!(!npy.exists());

    let output = choreo_limited(&["beats", str(&song), "--json"]);
    let stderr = assert_error_exit(&output, "beats");
    assert!(stderr.contains(str(&song)), "{stderr}");
    assert!(stderr.contains("sample rate 1 Hz"), "{stderr}");
    assert!(output.stdout.is_empty(), "beats printed something");
}

#[test]
fn stretch_rates_far_out_of_range_are_refused_naming_the_option() {
    let dir = tempfile::tempdir().unwrap();
    let song = dir.path().join("tone.wav");
    write_wav_f32(&song, 16_000, 1, &tone());
    for rate in ["1e-9", "1e9"] {
        let out = dir.path().join(format!("stretched-{rate}.wav"));
        let output = choreo_limited(&["stretch", str(&song), "--rate", rate, "-o", str(&out)]);
        let stderr = assert_error_exit(&output, rate);
        assert!(stderr.contains("--rate"), "{rate}: {stderr}");
        assert!(stderr.contains("between 0.1 and 10"), "{rate}: {stderr}");
        assert!(!out.exists(), "{rate}: an output was written");
    }
    assert_eq!(
        std::fs::read_dir(dir.path()).unwrap().count(),
        1,
        "only the song is left"
    );
}

#[test]
fn a_stretch_that_would_be_empty_is_an_error_not_an_empty_wav() {
    let dir = tempfile::tempdir().unwrap();
    // Four samples ten times faster: round(0.4) = 0 samples.
    let song = dir.path().join("four.wav");
    write_wav_f32(&song, 16_000, 1, &[0.1, 0.2, 0.3, 0.4]);
    let out = dir.path().join("empty.wav");
    let output = choreo_limited(&["stretch", str(&song), "--rate", "10", "-o", str(&out)]);
    let stderr = assert_error_exit(&output, "empty stretch");
    assert!(stderr.contains(str(&song)), "{stderr}");
    assert!(stderr.contains("not empty"), "{stderr}");
    assert!(!out.exists());
}

#[test]
fn absurd_fft_sizes_and_sample_rates_are_refused_naming_the_option() {
    let dir = tempfile::tempdir().unwrap();
    let song = dir.path().join("tone.wav");
    write_wav_f32(&song, 16_000, 1, &tone());
    let npy = dir.path().join("feats.npy");
    for (option, value) in [
        ("--n-fft", "100000000"),
        ("--n-fft", "8"),
        ("--sr", "4000000000"),
        ("--sr", "1"),
        ("--hop-length", "0"),
    ] {
        let output = choreo_limited(&["features", str(&song), "-o", str(&npy), option, value]);
        let stderr = assert_error_exit(&output, option);
        assert!(stderr.contains(option), "{option} {value}: {stderr}");
        assert!(stderr.contains(value), "{option} {value}: {stderr}");
        assert!(!npy.exists(), "{option} {value}: an output was written");
    }
}

#[test]
fn huge_float_samples_are_refused_by_features_and_dance() {
    let dir = tempfile::tempdir().unwrap();
    for (name, value) in [("1e18.wav", 1e18f32), ("3e38.wav", 3e38)] {
        let song = dir.path().join(name);
        let mut samples = tone();
        samples[8_000] = value;
        write_wav_f32(&song, 16_000, 1, &samples);

        let npy = dir.path().join("feats.npy");
        let output = choreo_limited(&["features", str(&song), "-o", str(&npy)]);
        let stderr = assert_error_exit(&output, name);
        assert!(stderr.contains(str(&song)), "{stderr}");
        assert!(stderr.contains("sample 8000"), "{stderr}");
        assert!(stderr.contains("out of range"), "{stderr}");
        assert!(!npy.exists());

        let bvh = dir.path().join("dance.bvh");
        let output = choreo_limited(&["dance", str(&song), "-o", str(&bvh)]);
        let stderr = assert_error_exit(&output, name);
        assert!(stderr.contains(str(&song)), "{stderr}");
        assert!(stderr.contains("out of range"), "{stderr}");
        assert!(!bvh.exists());
    }
}
