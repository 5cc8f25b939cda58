//! The rhythm analysis (beats, tempo, metre, downbeats) against rhythms known independently of
//! it: the synthetic beat test set (the generator places every beat), the 32 shared ballroom
//! songs (their style names the metre), real music from Debian's packages scored against
//! madmom's and essentia's trackers (`scripts/real-music.sh`, `scripts/beat_references.py`),
//! and input with no beat at all.

use audio_features::rhythm::analyse_rhythm;
use audio_features::scores::{f_measure, trimmed};
use audio_features::synthetic::{SyntheticSong, beat_test_set, synthesize};
use audio_features::{DecodeOptions, load_mono};
use std::path::{Path, PathBuf};

const SR: u32 = 22_050;
/// The F-measure window, seconds (mir_eval's default).
const WINDOW: f64 = 0.07;
/// mir_eval ignores the first 5 s of beats.
const SKIP_S: f64 = 5.0;

/// The share of the true beat intervals (from 5 s on) at which the found tempo, the mean
/// interval of up to 8 found beats around it, is within 4 % of the true one (half or double
/// time counting only above 160 bpm). Single intervals are not compared: the beats lie on the
/// analysis frames (23 ms), which alone makes single intervals differ by 4 % at 124 bpm.
fn local_tempo_share(truth: &[f64], found: &[f64]) -> f64 {
    let mut right = 0;
    let mut total = 0;
    for w in truth.windows(2).filter(|w| w[0] >= SKIP_S) {
        total += 1;
        let period = w[1] - w[0];
        let i = found.partition_point(|&b| b <= (w[0] + w[1]) / 2.0);
        if i == 0 || i >= found.len() {
            continue;
        }
        let (lo, hi) = (i.saturating_sub(4), (i + 4).min(found.len() - 1));
        let got = (found[hi] - found[lo]) / (hi - lo) as f64;
        let mut levels = vec![1.0];
        if 60.0 / period > 160.0 {
            levels.extend([2.0, 0.5]);
        }
        if levels
            .iter()
            .any(|l| (got / (period * l) - 1.0).abs() <= 0.04)
        {
            right += 1;
        }
    }
    right as f64 / total.max(1) as f64
}

struct Case {
    name: String,
    tuned: bool,
    tempo_right: bool,
    metre_right: bool,
    beat_f: f64,
    downbeat_f: f64,
}

fn score(song: &SyntheticSong, tuned: bool) -> Case {
    let rhythm = analyse_rhythm(&song.samples, song.sample_rate).rhythm;
    Case {
        name: song.spec.name(),
        tuned,
        tempo_right: local_tempo_share(&song.beats, &rhythm.beats) >= 0.9,
        metre_right: rhythm.beats_per_bar == song.beats_per_bar,
        beat_f: f_measure(
            &trimmed(&song.beats, SKIP_S),
            &trimmed(&rhythm.beats, SKIP_S),
            WINDOW,
        ),
        downbeat_f: f_measure(
            &trimmed(&song.downbeats, SKIP_S),
            &trimmed(&rhythm.downbeats, SKIP_S),
            WINDOW,
        ),
    }
}

fn summary(label: &str, cases: &[&Case]) -> (f64, f64, f64, f64) {
    let n = cases.len().max(1) as f64;
    let tempo = cases.iter().filter(|c| c.tempo_right).count() as f64 / n;
    let metre = cases.iter().filter(|c| c.metre_right).count() as f64 / n;
    let beat = cases.iter().map(|c| c.beat_f).sum::<f64>() / n;
    let downbeat = cases.iter().map(|c| c.downbeat_f).sum::<f64>() / n;
    eprintln!(
        "{label} ({} cases): tempo right {:.1} %, metre right {:.1} %, beat F {beat:.3}, downbeat F {downbeat:.3}",
        cases.len(),
        100.0 * tempo,
        100.0 * metre
    );
    (tempo, metre, beat, downbeat)
}

/// The floors of the beat issue on the synthetic set: tempo within 4 % on at least 95 % of the
/// cases, the metre right on at least 95 %, a downbeat F-measure of at least 0.9; and beats
/// themselves at F 0.9 or more. Printed for the cases the analysis was tuned on and for the
/// held-out ones apart.
#[test]
fn the_synthetic_set_is_counted_as_it_was_made() {
    let specs = beat_test_set();
    let indexed: Vec<_> = specs.iter().enumerate().collect();
    let cases: Vec<Case> = in_two_threads(&indexed, |&(i, spec)| {
        score(&synthesize(spec, SR), i % 2 == 0)
    });
    eprintln!("case                                  tempo metre beat F downbeat F");
    for case in &cases {
        eprintln!(
            "{:38} {:5} {:5} {:6.2} {:10.2}{}",
            case.name,
            if case.tempo_right { "ok" } else { "WRONG" },
            if case.metre_right { "ok" } else { "WRONG" },
            case.beat_f,
            case.downbeat_f,
            if case.tuned { "" } else { "  (held out)" }
        );
    }
    summary(
        "tuned on",
        &cases.iter().filter(|c| c.tuned).collect::<Vec<_>>(),
    );
    summary(
        "held out",
        &cases.iter().filter(|c| !c.tuned).collect::<Vec<_>>(),
    );
    let (tempo, metre, beat, downbeat) = summary("all", &cases.iter().collect::<Vec<_>>());
    assert!(
        tempo >= 0.95,
        "tempo right on {:.1} % < 95 %",
        100.0 * tempo
    );
    assert!(
        metre >= 0.95,
        "metre right on {:.1} % < 95 %",
        100.0 * metre
    );
    assert!(beat >= 0.9, "beat F {beat:.3} < 0.9");
    assert!(downbeat >= 0.9, "downbeat F {downbeat:.3} < 0.9");
}

/// The shared ballroom songs: 3 beats a bar for every waltz (`DANCE_W_*`) and 4 for cha-cha,
/// rumba and tango, on at least 90 % of them (the whole song, not only its danced part).
#[test]
fn shared_songs_waltzes_are_triple_and_the_others_are_in_four() {
    let test = "shared_songs_waltzes_are_triple_and_the_others_are_in_four";
    let Some(songs) = test_support::songs::all_songs(test) else {
        return;
    };
    let rows = in_two_threads(&songs, |(name, path)| {
        let (audio, _) = load_mono(path, Some(SR), &DecodeOptions::default())
            .unwrap_or_else(|e| panic!("{name}: {e}"));
        (
            name.clone(),
            analyse_rhythm(&audio.samples, audio.sample_rate).rhythm,
        )
    });
    let mut right = 0;
    eprintln!("song         style    tempo  beats  metre  confidence");
    for (name, rhythm) in &rows {
        let waltz = name.starts_with("DANCE_W");
        let correct = if waltz {
            rhythm.beats_per_bar == 3
        } else {
            rhythm.beats_per_bar == 4
        };
        right += usize::from(correct);
        eprintln!(
            "{name:<12} {:<8} {:>6.1} {:>6} {:>6} {:>11.2}{}",
            if waltz { "waltz" } else { "in four" },
            rhythm.tempo_bpm,
            rhythm.beats.len(),
            rhythm.time_signature(),
            rhythm.metre_confidence,
            if correct { "" } else { "  WRONG" }
        );
    }
    let accuracy = right as f64 / rows.len() as f64;
    eprintln!("metre right on {right} of {} songs", rows.len());
    assert!(
        accuracy >= 0.9,
        "metre right on {:.1} % < 90 %",
        100.0 * accuracy
    );
}

/// Real music (rock, metal, game soundtracks and tracker modules from Debian's packages, built
/// by `scripts/real-music.sh` into `CHOREO_REAL_MUSIC`) against madmom's RNN+DBN trackers run on
/// the same files (`scripts/beat_references.py`, cached beside them): beat F-measure at least
/// 0.8 in the median, and the metre equal to madmom's on at least 90 % of the songs.
#[test]
fn real_music_beats_and_metre_agree_with_madmom() {
    let test = "real_music_beats_and_metre_agree_with_madmom";
    let Some(folder) = std::env::var_os("CHOREO_REAL_MUSIC").map(PathBuf::from) else {
        test_support::skip(test, "CHOREO_REAL_MUSIC is not set (scripts/real-music.sh)");
        return;
    };
    let Some(references) = reference_folder(test, &folder) else {
        return;
    };
    let mut songs: Vec<(String, PathBuf)> = std::fs::read_dir(&folder)
        .unwrap_or_else(|e| panic!("{}: {e}", folder.display()))
        .filter_map(Result::ok)
        .map(|e| e.path())
        .filter(|p| p.extension().is_some_and(|e| e == "wav"))
        .map(|p| (p.file_stem().unwrap().to_string_lossy().into_owned(), p))
        .collect();
    songs.sort();
    assert!(
        songs.len() >= 10,
        "{} songs in {}",
        songs.len(),
        folder.display()
    );
    let rows = in_two_threads(&songs, |(name, path)| {
        let reference = read_reference(&references.join(format!("{name}.json")));
        let (audio, _) = load_mono(path, Some(SR), &DecodeOptions::default())
            .unwrap_or_else(|e| panic!("{name}: {e}"));
        let rhythm = analyse_rhythm(&audio.samples, audio.sample_rate).rhythm;
        let beat_f = f_measure(
            &trimmed(&reference.beats, SKIP_S),
            &trimmed(&rhythm.beats, SKIP_S),
            WINDOW,
        );
        (name.clone(), reference, rhythm, beat_f)
    });
    let mut scores = Vec::new();
    let mut same_metre = 0;
    // A song madmom finds no bar in (its downbeat tracker answers no downbeat) has no
    // reference metre: it counts for the beats, not for the metre.
    let with_metre = rows.iter().filter(|r| r.1.beats_per_bar > 0).count();
    eprintln!("song                               beat F  bpm (madmom, essentia)  metre (madmom)");
    for (name, reference, rhythm, beat_f) in &rows {
        let same = rhythm.beats_per_bar == reference.beats_per_bar || reference.beats_per_bar == 0;
        same_metre += usize::from(same && reference.beats_per_bar > 0);
        scores.push(*beat_f);
        eprintln!(
            "{name:34} {beat_f:6.2}  {:5.1} ({:5.1}, {:5.1})  {} ({}){}",
            rhythm.tempo_bpm,
            reference.madmom_bpm,
            reference.essentia_bpm,
            rhythm.beats_per_bar,
            reference.beats_per_bar,
            match (same, reference.beats_per_bar) {
                (_, 0) => "  (no reference metre)",
                (true, _) => "",
                (false, _) => "  different",
            }
        );
    }
    scores.sort_by(f64::total_cmp);
    let median = scores[scores.len() / 2];
    let metre_share = same_metre as f64 / with_metre.max(1) as f64;
    eprintln!(
        "{} songs: median beat F {median:.3}, metre as madmom's on {same_metre} of the \
         {with_metre} with one ({:.1} %)",
        rows.len(),
        100.0 * metre_share
    );
    assert!(median >= 0.8, "median beat F {median:.3} < 0.8");
    assert!(
        metre_share >= 0.9,
        "metre as madmom's on {:.1} % < 90 %",
        100.0 * metre_share
    );
}

/// What a reference tracker said of a song.
struct Reference {
    beats: Vec<f64>,
    beats_per_bar: usize,
    madmom_bpm: f64,
    essentia_bpm: f64,
}

fn read_reference(path: &Path) -> Reference {
    let text = std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let json: serde_json::Value =
        serde_json::from_str(&text).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let number = |key: &str| json[key].as_f64().unwrap_or(f64::NAN);
    Reference {
        beats: json["beats"]
            .as_array()
            .map(|a| a.iter().filter_map(serde_json::Value::as_f64).collect())
            .unwrap_or_default(),
        beats_per_bar: json["beats_per_bar"].as_u64().unwrap_or(0) as usize,
        madmom_bpm: number("madmom_bpm"),
        essentia_bpm: number("essentia_bpm"),
    }
}

/// The folder of reference annotations of `folder`'s songs, made now by
/// `scripts/beat_references.py` with the Python of `CHOREO_PYTHON` where some are missing.
fn reference_folder(test: &str, folder: &Path) -> Option<PathBuf> {
    let references = folder.join("refs");
    let Some(python) = std::env::var_os("CHOREO_PYTHON") else {
        if references.is_dir() {
            return Some(references);
        }
        test_support::skip(test, "CHOREO_PYTHON is not set (the reference trackers)");
        return None;
    };
    let script = test_support::workspace_root().join("scripts/beat_references.py");
    let wavs: Vec<PathBuf> = std::fs::read_dir(folder)
        .ok()?
        .filter_map(Result::ok)
        .map(|e| e.path())
        .filter(|p| p.extension().is_some_and(|e| e == "wav"))
        .collect();
    let status = std::process::Command::new(python)
        .arg(&script)
        .arg(&references)
        .args(&wavs)
        .status()
        .expect("the reference script runs");
    assert!(status.success(), "{} failed: {status}", script.display());
    Some(references)
}

/// `items.map(work)` on both cores, results in item order (the workspace's one parallel map).
fn in_two_threads<T: Sync, R: Send>(items: &[T], work: impl Fn(&T) -> R + Sync) -> Vec<R> {
    parallel::parallel_map(items, 2, work)
}

/// Silence, one click, white noise, half a second of music: no beats (or the few there are)
/// and a warning, never a panic; and nothing non-finite.
#[test]
fn input_without_a_beat_gives_no_beats_and_says_so() {
    let silence = vec![0.0f32; SR as usize * 10];
    let mut click = silence.clone();
    click[SR as usize * 3] = 1.0;
    let mut stream = random::SplitMix64::new(0x2545_f491);
    let noise: Vec<f32> = (0..SR as usize * 20)
        .map(|_| (stream.next_unit() * 2.0 - 1.0) as f32)
        .collect();
    let song = synthesize(
        &audio_features::synthetic::SongSpec::steady(
            audio_features::synthetic::Groove::Backbeat,
            120.0,
            10.0,
        ),
        SR,
    );
    let fragment = song.samples[SR as usize * 2..SR as usize * 2 + SR as usize / 2].to_vec();
    for (name, samples) in [
        ("silence", &silence),
        ("one click", &click),
        ("white noise", &noise),
        ("half a second", &fragment),
        ("nothing", &Vec::new()),
    ] {
        let rhythm = analyse_rhythm(samples, SR).rhythm;
        eprintln!(
            "{name}: {} beats, warnings {:?}",
            rhythm.beats.len(),
            rhythm.warnings
        );
        assert!(
            rhythm.beats.is_empty(),
            "{name}: {} beats",
            rhythm.beats.len()
        );
        assert!(!rhythm.warnings.is_empty(), "{name}: no warning");
        assert_eq!(rhythm.tempo_bpm, 0.0, "{name}");
        assert!(rhythm.downbeats.is_empty());
    }
    // Non-finite samples are silence to the analysis, not NaN beats.
    let mut poisoned = song.samples.clone();
    poisoned[1000] = f32::NAN;
    poisoned[2000] = f32::INFINITY;
    let rhythm = analyse_rhythm(&poisoned, SR).rhythm;
    assert!(rhythm.beats.iter().all(|b| b.is_finite()));
    assert!(rhythm.tempo_bpm.is_finite() && rhythm.metre_confidence.is_finite());
}

/// The F-measure of `scores` equals `mir_eval.beat.f_measure` (the field's reference
/// implementation, through `CHOREO_PYTHON`) on pairs of beat sequences with jitter, misses,
/// extra beats and off-beats, and on the trimming of the first 5 s.
#[test]
fn the_f_measure_is_mir_evals() {
    let test = "the_f_measure_is_mir_evals";
    let Some(python) = std::env::var_os("CHOREO_PYTHON") else {
        test_support::skip(
            test,
            "CHOREO_PYTHON is not set (mir_eval, see requirements-dev.txt)",
        );
        return;
    };
    let mut stream = random::SplitMix64::new(0x9e37_79b9);
    let mut next = || stream.next_unit();
    let mut cases = Vec::new();
    for case in 0..40 {
        let period = 0.3 + 0.5 * next();
        let reference: Vec<f64> = (0..60).map(|i| 0.2 + period * f64::from(i)).collect();
        let mut estimated = Vec::new();
        for &t in &reference {
            if next() > 0.1 * f64::from(case % 4) {
                let shift = if case % 5 == 0 { period / 2.0 } else { 0.0 };
                estimated.push(t + (next() - 0.5) * 0.2 + shift);
            }
        }
        for _ in 0..case % 7 {
            estimated.push(next() * 20.0);
        }
        estimated.sort_by(f64::total_cmp);
        cases.push((reference, estimated));
    }
    let json = serde_json::to_string(&cases).unwrap();
    let script = "import json, sys\nimport numpy as np\nimport mir_eval\n\
        cases = json.load(sys.stdin)\n\
        print(json.dumps([mir_eval.beat.f_measure(mir_eval.beat.trim_beats(np.array(r)), \
        mir_eval.beat.trim_beats(np.array(e)), 0.07) for r, e in cases]))";
    let mut child = std::process::Command::new(python)
        .args(["-c", script])
        .stdin(std::process::Stdio::piped())
        .stdout(std::process::Stdio::piped())
        .spawn()
        .expect("CHOREO_PYTHON runs");
    use std::io::Write as _;
    child
        .stdin
        .take()
        .unwrap()
        .write_all(json.as_bytes())
        .unwrap();
    let output = child.wait_with_output().unwrap();
    assert!(output.status.success(), "mir_eval failed");
    let theirs: Vec<f64> = serde_json::from_slice(&output.stdout).unwrap();
    for ((reference, estimated), their) in cases.iter().zip(&theirs) {
        let ours = f_measure(
            &trimmed(reference, SKIP_S),
            &trimmed(estimated, SKIP_S),
            WINDOW,
        );
        assert!((ours - their).abs() < 1e-9, "ours {ours} mir_eval {their}");
    }
    eprintln!("{} cases equal to mir_eval's", theirs.len());
}

/// Eight hours of audio is a defined answer: the file is refused as longer than the two hours
/// the decoders allow (naming it and its length), before anything of that size is allocated;
/// here a WAV whose header declares eight hours at 8 kHz of which one second is there.
#[test]
fn eight_hours_of_audio_is_refused_naming_its_length() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("eight-hours.wav");
    let second: Vec<i16> = (0..8_000).map(|n| ((n % 80) as i16 - 40) * 500).collect();
    test_support::write_wav_i16(&path, 8_000, 1, &second);
    // The data chunk's size field (bytes 40..44 of a plain 44-byte header): 8 h of samples.
    let mut bytes = std::fs::read(&path).unwrap();
    assert_eq!(&bytes[36..40], b"data");
    let declared: u32 = 8 * 3600 * 8_000 * 2;
    bytes[40..44].copy_from_slice(&declared.to_le_bytes());
    std::fs::write(&path, &bytes).unwrap();
    let error = audio_features::rhythm::analyse_file(&path, &DecodeOptions::default())
        .expect_err("eight hours are refused");
    let message = error.to_string();
    eprintln!("{message}");
    assert!(message.contains("eight-hours.wav"), "{message}");
    assert!(message.contains("28800"), "{message}");
}
