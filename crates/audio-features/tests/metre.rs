//! Metre and downbeat estimation: synthetic click tracks with a known accent, degenerate input,
//! and the 32 shared songs of Dance-with-Melody (3 for every waltz, 4 or 2 for the others).

use audio_features::{Beats, DecodeOptions, Metre, beat_track, estimate_metre, load_mono};
use std::path::PathBuf;

const SR: u32 = 22_050;

/// How the accented beat differs from the others.
#[derive(Clone, Copy, Debug)]
enum Accent {
    /// A click three times as loud.
    Louder,
    /// The same click with a decaying 80 Hz tone added.
    LowTone,
}

/// A click every 0.5 s (120 BPM) for `beats` beats, the click `i` accented when
/// `i % per_bar == first_accent`; returns the signal and the accented click times.
fn click_track(
    beats: usize,
    per_bar: usize,
    first_accent: usize,
    accent: Accent,
) -> (Vec<f32>, Vec<f64>) {
    let period = SR as usize / 2;
    let offset = period / 2;
    let mut signal = vec![0.0f32; offset + beats * period + period];
    let mut accented = Vec::new();
    let mut noise = 0x1234_5678u32;
    for i in 0..beats {
        let start = offset + i * period;
        let strong = i % per_bar == first_accent;
        if strong {
            accented.push(start as f64 / f64::from(SR));
        }
        let gain = if strong && matches!(accent, Accent::Louder) {
            0.9
        } else {
            0.3
        };
        for n in 0..1_000 {
            // A 45 ms burst of decaying white noise (a fixed linear congruential sequence).
            noise = noise.wrapping_mul(1_664_525).wrapping_add(1_013_904_223);
            let white = (noise >> 8) as f32 / (1u32 << 24) as f32 * 2.0 - 1.0;
            let t = n as f32 / SR as f32;
            signal[start + n] += gain * white * (-t * 100.0).exp();
        }
        if strong && matches!(accent, Accent::LowTone) {
            for n in 0..SR as usize / 4 {
                let t = n as f32 / SR as f32;
                signal[start + n] +=
                    0.6 * (-t * 12.0).exp() * (std::f32::consts::TAU * 80.0 * t).sin();
            }
        }
    }
    (signal, accented)
}

/// Checks the metre of a click track with an accent every `per_bar` beats.
fn check_click_track(per_bar: usize, first_accent: usize, accent: Accent, allowed: &[usize]) {
    let (signal, accented) = click_track(64, per_bar, first_accent, accent);
    let beats = beat_track(&signal, SR);
    assert!(
        beats.times.len() >= 56,
        "{} beats tracked",
        beats.times.len()
    );
    let metre = estimate_metre(&signal, SR, &beats);
    eprintln!("{per_bar} beats a bar, {accent:?}: {metre:?}");
    assert!(
        allowed.contains(&metre.beats_per_bar),
        "{accent:?} every {per_bar}: {} beats a bar",
        metre.beats_per_bar
    );
    assert!(metre.downbeat_phase < metre.beats_per_bar);
    assert!(metre.confidence > 0.2, "confidence {}", metre.confidence);
    let is_accented = |t: f64| accented.iter().any(|&a| (a - t).abs() < 0.05);
    // The phase names the first tracked beat that is accented ...
    let first = beats
        .times
        .iter()
        .position(|&t| is_accented(t))
        .expect("an accented beat is tracked");
    assert_eq!(
        metre.downbeat_phase,
        first % metre.beats_per_bar,
        "{metre:?}"
    );
    // ... and every downbeat is an accented click (when 4 beats a bar are found for a bar of 4).
    if metre.beats_per_bar == per_bar {
        assert!(
            metre.downbeats.iter().all(|&t| is_accented(t)),
            "downbeats {:?} vs accents {:?}",
            metre.downbeats,
            accented
        );
    }
    let expected: Vec<f64> = beats
        .times
        .iter()
        .skip(metre.downbeat_phase)
        .step_by(metre.beats_per_bar)
        .copied()
        .collect();
    assert_eq!(metre.downbeats, expected);
}

#[test]
fn a_louder_click_every_third_beat_is_triple_metre() {
    check_click_track(3, 1, Accent::Louder, &[3]);
}

#[test]
fn a_low_tone_every_third_beat_is_triple_metre() {
    check_click_track(3, 2, Accent::LowTone, &[3]);
}

#[test]
fn a_louder_click_every_fourth_beat_is_duple_metre() {
    check_click_track(4, 2, Accent::Louder, &[4, 2]);
}

#[test]
fn a_low_tone_every_fourth_beat_is_duple_metre() {
    check_click_track(4, 3, Accent::LowTone, &[4, 2]);
}

#[test]
fn no_beats_or_silence_is_undetermined() {
    let undetermined = Metre {
        beats_per_bar: 4,
        downbeat_phase: 0,
        confidence: 0.0,
        downbeats: Vec::new(),
    };
    assert_eq!(Metre::undetermined(), undetermined);
    // Silence: the tracker finds no beats.
    let silence = vec![0.0f32; SR as usize * 10];
    let beats = beat_track(&silence, SR);
    assert!(beats.times.is_empty());
    assert_eq!(estimate_metre(&silence, SR, &beats), undetermined);
    // Silence with beats from elsewhere: nothing varies at the beats.
    let times: Vec<f64> = (0..16).map(|i| 0.25 + 0.5 * f64::from(i)).collect();
    let frames = times
        .iter()
        .map(|t| (t * f64::from(SR) / 512.0) as usize)
        .collect();
    let given = Beats {
        tempo_bpm: 120.0,
        frames,
        times,
    };
    assert_eq!(estimate_metre(&silence, SR, &given), undetermined);
    // No samples at all, or a rate of 0.
    assert_eq!(estimate_metre(&[], SR, &given), undetermined);
    assert_eq!(estimate_metre(&silence, 0, &given), undetermined);
    // Too few beats to see a bar.
    let (clicks, _) = click_track(6, 3, 0, Accent::Louder);
    let beats = beat_track(&clicks, SR);
    assert!(beats.times.len() < 8);
    assert_eq!(estimate_metre(&clicks, SR, &beats), undetermined);
    // Beats past the end of the signal are clamped, not a panic.
    let (clicks, _) = click_track(12, 3, 0, Accent::Louder);
    let late = Beats {
        tempo_bpm: 120.0,
        frames: vec![0; 12],
        times: (0..12).map(|i| 100.0 + f64::from(i)).collect(),
    };
    let metre = estimate_metre(&clicks, SR, &late);
    assert!(metre.downbeat_phase < metre.beats_per_bar);
}

/// One row of the shared-song table.
struct Row {
    name: String,
    tempo: f64,
    beats: usize,
    metre: Metre,
}

/// The whole of every song of `dance-with-melody/` (not only the danced part): 3 beats a bar
/// for every waltz (`DANCE_W_*`), 4 or 2 for cha-cha, rumba and tango, on at least 90 %.
#[test]
fn shared_songs_waltzes_are_triple_and_the_others_are_not() {
    let test = "shared_songs_waltzes_are_triple_and_the_others_are_not";
    let Some(data) = test_support::shared_data(test) else {
        return;
    };
    let folder = data.join("dance-with-melody");
    let Ok(entries) = std::fs::read_dir(&folder) else {
        test_support::skip(test, &format!("no {}", folder.display()));
        return;
    };
    let mut songs: Vec<(String, PathBuf)> = entries
        .filter_map(Result::ok)
        .filter_map(|entry| {
            let name = entry.file_name().into_string().ok()?;
            let audio = entry.path().join("audio.mp3");
            (name.starts_with("DANCE_") && audio.is_file()).then_some((name, audio))
        })
        .collect();
    songs.sort();
    if songs.is_empty() {
        test_support::skip(test, &format!("no songs in {}", folder.display()));
        return;
    }

    // Decoding dominates: two threads, each taking every other song.
    let threads = 2;
    let mut rows: Vec<Row> = std::thread::scope(|scope| {
        let workers: Vec<_> = (0..threads)
            .map(|worker| {
                let songs = &songs;
                scope.spawn(move || {
                    songs
                        .iter()
                        .skip(worker)
                        .step_by(threads)
                        .map(|(name, path)| {
                            let (audio, _) = load_mono(path, Some(SR), &DecodeOptions::default())
                                .unwrap_or_else(|e| panic!("{name}: {e}"));
                            let beats = beat_track(&audio.samples, audio.sample_rate);
                            let metre = estimate_metre(&audio.samples, audio.sample_rate, &beats);
                            Row {
                                name: name.clone(),
                                tempo: beats.tempo_bpm,
                                beats: beats.times.len(),
                                metre,
                            }
                        })
                        .collect::<Vec<_>>()
                })
            })
            .collect();
        workers
            .into_iter()
            .flat_map(|worker| worker.join().expect("a worker thread"))
            .collect()
    });
    rows.sort_by(|a, b| a.name.cmp(&b.name));

    let mut right = 0;
    eprintln!("song         style    tempo  beats  metre  phase  confidence");
    for row in &rows {
        let style = match row.name.as_bytes().get(6) {
            Some(b'C') => "cha-cha",
            Some(b'R') => "rumba",
            Some(b'T') => "tango",
            Some(b'W') => "waltz",
            _ => "?",
        };
        let correct = (style == "waltz") == (row.metre.beats_per_bar == 3);
        right += usize::from(correct);
        eprintln!(
            "{:<12} {style:<8} {:>6.1} {:>6} {:>6} {:>6} {:>11.2}{}",
            row.name,
            row.tempo,
            row.beats,
            row.metre.beats_per_bar,
            row.metre.downbeat_phase,
            row.metre.confidence,
            if correct { "" } else { "  WRONG" }
        );
        assert!(row.metre.downbeat_phase < row.metre.beats_per_bar);
        assert!((0.0..=1.0).contains(&row.metre.confidence));
    }
    let accuracy = right as f64 / rows.len() as f64;
    eprintln!(
        "metre right on {right} of {} songs ({:.1} %)",
        rows.len(),
        100.0 * accuracy
    );
    assert!(accuracy >= 0.9, "accuracy {accuracy:.3} < 0.9");
}
