//! The music commands of the `choreo` binary end to end, on generated WAVs: `choreo features`
//! (a `.npy` that numpy would read, parsed here by hand), `choreo stretch`, `choreo beats
//! --json`, and the error for a missing file.

use std::path::Path;
use std::process::{Command, Output};

const CHOREO: &str = env!("CARGO_BIN_EXE_choreo");

/// Writes `channels` copies of `samples` (in [-1, 1]) as a 16-bit WAV.
fn write_wav(path: &Path, sample_rate: u32, channels: u16, samples: &[f32]) {
    let interleaved: Vec<i16> = samples
        .iter()
        .flat_map(|&value| std::iter::repeat_n((value * 32_767.0) as i16, channels.into()))
        .collect();
    test_support::write_wav_i16(path, sample_rate, channels, &interleaved);
}

fn tone(frequency: f64, sample_rate: u32, len: usize) -> Vec<f32> {
    (0..len)
        .map(|n| {
            let t = n as f64 / f64::from(sample_rate);
            (0.5 * (2.0 * std::f64::consts::PI * frequency * t).sin()) as f32
        })
        .collect()
}

fn choreo(args: &[&str]) -> Output {
    Command::new(CHOREO).args(args).output().unwrap()
}

fn assert_success(output: &Output) {
    assert!(
        output.status.success(),
        "{}",
        String::from_utf8_lossy(&output.stderr)
    );
}

/// A `.npy` file's dtype, shape and little-endian `float32` values, read by the format's
/// specification (magic, version, header length, a Python dict literal, the data).
fn read_npy(path: &Path) -> (String, Vec<usize>, Vec<f32>) {
    let bytes = std::fs::read(path).unwrap();
    assert_eq!(&bytes[..6], b"\x93NUMPY", "magic");
    let (header_len, header_start) = match bytes[6] {
        1 => (usize::from(u16::from_le_bytes([bytes[8], bytes[9]])), 10),
        2 | 3 => (
            u32::from_le_bytes([bytes[8], bytes[9], bytes[10], bytes[11]]) as usize,
            12,
        ),
        version => panic!("npy version {version}"),
    };
    let data_start = header_start + header_len;
    assert_eq!(data_start % 16, 0, "the data is 16-byte aligned");
    let header = std::str::from_utf8(&bytes[header_start..data_start]).unwrap();
    let field = |name: &str| {
        let start = header.find(&format!("'{name}': ")).unwrap() + name.len() + 4;
        header[start..].to_owned()
    };
    assert!(field("fortran_order").starts_with("False"), "{header}");
    let descr = field("descr");
    let descr = descr.split('\'').nth(1).unwrap().to_owned();
    let shape_text = field("shape");
    let shape: Vec<usize> = shape_text[1..shape_text.find(')').unwrap()]
        .split(',')
        .filter(|s| !s.trim().is_empty())
        .map(|s| s.trim().parse().unwrap())
        .collect();
    let values = bytes[data_start..]
        .chunks_exact(4)
        .map(|b| f32::from_le_bytes([b[0], b[1], b[2], b[3]]))
        .collect();
    (descr, shape, values)
}

#[test]
fn features_of_a_tone_have_the_frame_count_and_the_tone_in_its_bin() {
    let dir = tempfile::tempdir().unwrap();
    let song = dir.path().join("tone.wav");
    let npy = dir.path().join("feats.npy");
    // 2.5 s of 800 Hz, stereo at 44.1 kHz: resampled to 16 kHz it is 40 000 samples, and
    // 800 Hz is the centre of bin 800 / (16 000 / 300) = 15 of the 300-point FFT.
    let source_len = 110_250;
    write_wav(&song, 44_100, 2, &tone(800.0, 44_100, source_len));
    let output = choreo(&[
        "features",
        song.to_str().unwrap(),
        "-o",
        npy.to_str().unwrap(),
    ]);
    assert_success(&output);

    let (descr, shape, values) = read_npy(&npy);
    assert_eq!(descr, "<f4");
    let samples_16k = (source_len * 16_000usize).div_ceil(44_100);
    let frames = (samples_16k * 26).div_ceil(16_000); // ceil(n * fps / sr) = 65
    assert_eq!(shape, [frames, 755]);
    assert_eq!(values.len(), frames * 755);
    // Bin-major rows (bin k of STFT frame t at k * 5 + t): in the middle STFT frame of every
    // slice away from the ends, bin 15 holds the most energy.
    for frame in 2..frames - 2 {
        let row = &values[frame * 755..(frame + 1) * 755];
        let loudest = (0..151)
            .max_by(|&a, &b| row[a * 5 + 2].total_cmp(&row[b * 5 + 2]))
            .unwrap();
        assert_eq!(loudest, 15, "frame {frame}");
    }
}

#[test]
fn stretch_by_1_25_shortens_the_song_to_len_over_1_25() {
    let dir = tempfile::tempdir().unwrap();
    let song = dir.path().join("tone.wav");
    let stretched = dir.path().join("fast.wav");
    let len = 22_050 * 3;
    write_wav(&song, 22_050, 1, &tone(440.0, 22_050, len));
    let output = choreo(&[
        "stretch",
        song.to_str().unwrap(),
        "--rate",
        "1.25",
        "-o",
        stretched.to_str().unwrap(),
    ]);
    assert_success(&output);

    let reader = hound::WavReader::open(&stretched).unwrap();
    assert_eq!(reader.spec().sample_rate, 22_050);
    assert_eq!(reader.spec().channels, 1);
    let expected = len as f64 / 1.25;
    let hop = 512.0;
    assert!(
        (f64::from(reader.duration()) - expected).abs() <= hop,
        "{} samples, expected {expected} within one hop",
        reader.duration()
    );
}

#[test]
fn beats_of_a_click_track_give_its_tempo_and_clicks() {
    let dir = tempfile::tempdir().unwrap();
    let song = dir.path().join("clicks.wav");
    // A click every 24 onset hops (24 * 512 samples at 22 050 Hz, 0.557 s): 107.67 BPM,
    // a tempo the tracker's lag grid holds exactly.
    let sample_rate = 22_050u32;
    let period = 24.0 * 512.0 / f64::from(sample_rate);
    let bpm = 60.0 / period;
    let mut signal = vec![0.0f32; sample_rate as usize * 30];
    let clicks: Vec<f64> = (0..)
        .map(|k| k as f64 * period)
        .take_while(|&t| ((t * f64::from(sample_rate)) as usize) + 200 < signal.len())
        .collect();
    for &click in &clicks {
        let start = (click * f64::from(sample_rate)) as usize;
        // A short decaying burst: broadband like a drum hit.
        for n in 0..200 {
            signal[start + n] = 0.8 * (n as f32 * 1.7).sin() * (-(n as f32) / 40.0).exp();
        }
    }
    write_wav(&song, sample_rate, 1, &signal);
    let output = choreo(&["beats", song.to_str().unwrap(), "--json"]);
    assert_success(&output);

    let json: serde_json::Value = serde_json::from_slice(&output.stdout).unwrap();
    let tempo = json["tempo_bpm"].as_f64().unwrap();
    assert!(
        (tempo - bpm).abs() <= 0.02 * bpm,
        "tempo {tempo}, expected {bpm}"
    );
    let beats: Vec<f64> = json["beat_times"]
        .as_array()
        .unwrap()
        .iter()
        .map(|t| t.as_f64().unwrap())
        .collect();
    assert!(
        beats.len() >= clicks.len() * 8 / 10,
        "{} beats",
        beats.len()
    );
    for &beat in &beats {
        let nearest = clicks
            .iter()
            .map(|&c| (c - beat).abs())
            .fold(f64::MAX, f64::min);
        assert!(
            nearest < 0.05,
            "beat at {beat} s is {nearest} s from a click"
        );
    }
}

/// `choreo beats --online`: a synthetic backbeat whose tempo is known, fed block by block. The
/// beats are the song's (70 ms), agree with the offline ones, and none is given out before it
/// sounded (a live tracker cannot hear ahead).
#[test]
fn online_beats_of_a_backbeat_are_its_beats_decided_after_they_sound() {
    use audio_features::synthetic::{Groove, SongSpec, synthesize};
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("backbeat.wav");
    let song = synthesize(&SongSpec::steady(Groove::Backbeat, 112.0, 20.0), 22_050);
    write_wav(&path, song.sample_rate, 1, &song.samples);
    let output = choreo(&["beats", path.to_str().unwrap(), "--online", "--json"]);
    assert_success(&output);
    let json: serde_json::Value = serde_json::from_slice(&output.stdout).unwrap();
    let times = |key: &str| -> Vec<f64> {
        json[key]
            .as_array()
            .unwrap()
            .iter()
            .map(|t| t.as_f64().unwrap())
            .collect()
    };
    let (beats, decided_at) = (times("beat_times"), times("decided_at"));
    assert_eq!(beats.len(), decided_at.len());
    assert!(beats.len() >= 30, "{} beats", beats.len());
    for (beat, at) in beats.iter().zip(&decided_at) {
        assert!(at >= beat, "the beat at {beat} s was given out at {at} s");
    }
    let from_fifth = &beats[4..];
    let true_beats = &song.beats;
    for beat in from_fifth {
        let nearest = true_beats
            .iter()
            .map(|t| (t - beat).abs())
            .fold(f64::MAX, f64::min);
        assert!(
            nearest <= 0.07,
            "beat at {beat} s is {nearest} s from a true one"
        );
    }
    let tempo = json["tempo_bpm"].as_f64().unwrap();
    assert!((tempo - 112.0).abs() < 4.0, "tempo {tempo}");
    assert!(json["agreement_f"].as_f64().unwrap() >= 0.8, "{json}");
}

#[test]
fn features_of_a_missing_file_exit_1_naming_the_file() {
    let dir = tempfile::tempdir().unwrap();
    let missing = dir.path().join("no-such-song.mp3");
    let npy = dir.path().join("feats.npy");
    let output = choreo(&[
        "features",
        missing.to_str().unwrap(),
        "-o",
        npy.to_str().unwrap(),
    ]);
    assert_eq!(output.status.code(), Some(1));
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert!(
        stderr.contains(missing.to_str().unwrap()) && stderr.contains("no such file"),
        "{stderr}"
    );
    assert!(!npy.exists(), "no output is written");
}

/// `choreo OUTPUT_COMMAND` run under `umask`, through the shell (umask is per process).
#[cfg(unix)]
fn choreo_under_umask(umask: &str, args: &[&str]) -> Output {
    let mut command = std::process::Command::new("sh");
    command
        .arg("-c")
        .arg(format!("umask {umask}; exec \"$0\" \"$@\""))
        .arg(CHOREO)
        .args(args);
    command.output().unwrap()
}

#[cfg(unix)]
fn mode_of(path: &Path) -> u32 {
    use std::os::unix::fs::PermissionsExt;
    std::fs::metadata(path).unwrap().permissions().mode() & 0o777
}

/// Issue 15 item 9: `.npy`, `.wav` and `.bvh` outputs follow the umask when new, keep the mode
/// of a file they replace, and leave no temporary file behind, also when the command fails.
#[cfg(unix)]
#[test]
fn outputs_follow_the_umask_keep_a_replaced_mode_and_leave_no_temporary_file() {
    use std::os::unix::fs::PermissionsExt;
    let dir = tempfile::tempdir().unwrap();
    let song = dir.path().join("tone.wav");
    write_wav(&song, 22_050, 1, &tone(440.0, 22_050, 22_050 * 2));
    let song = song.to_str().unwrap();
    let npy = dir.path().join("feats.npy");
    let wav = dir.path().join("fast.wav");
    let bvh = dir.path().join("dance.bvh");
    let runs: [(&Path, Vec<&str>); 3] = [
        (&npy, vec!["features", song, "-o", npy.to_str().unwrap()]),
        (
            &wav,
            vec![
                "stretch",
                song,
                "--rate",
                "1.25",
                "-o",
                wav.to_str().unwrap(),
            ],
        ),
        (&bvh, vec!["dance", song, "-o", bvh.to_str().unwrap()]),
    ];
    for (output, args) in &runs {
        assert_success(&choreo_under_umask("022", args));
        assert_eq!(mode_of(output), 0o644, "{}", output.display());
        std::fs::remove_file(output).unwrap();
        assert_success(&choreo_under_umask("077", args));
        assert_eq!(mode_of(output), 0o600, "{}", output.display());
        // Replacing a 0640 file keeps 0640 whatever the umask.
        std::fs::set_permissions(output, std::fs::Permissions::from_mode(0o640)).unwrap();
        assert_success(&choreo_under_umask("000", args));
        assert_eq!(mode_of(output), 0o640, "{}", output.display());
    }
    // A failing run (the song is not audio) leaves the outputs as they were and no temporary.
    let not_audio = dir.path().join("notes.wav");
    std::fs::write(&not_audio, b"these are not samples").unwrap();
    let before = std::fs::read(&npy).unwrap();
    let failed = choreo(&[
        "features",
        not_audio.to_str().unwrap(),
        "-o",
        npy.to_str().unwrap(),
    ]);
    assert_eq!(failed.status.code(), Some(1), "{failed:?}");
    assert_eq!(std::fs::read(&npy).unwrap(), before);
    let mut names: Vec<String> = std::fs::read_dir(dir.path())
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    assert_eq!(
        names,
        [
            "dance.bvh",
            "fast.wav",
            "feats.npy",
            "notes.wav",
            "tone.wav"
        ]
    );
}
