//! The comparisons against librosa 0.11 on three shared songs: (a) features of the
//! same 16 kHz signal, (b) the whole MP3 pipeline, (c) beats and tempo, (d) time stretch.
//! Reference values come from `scripts/librosa_reference.py` through `CHOREO_PYTHON`.

use audio_features::{
    DecodeOptions, FeatureConfig, beat_track_librosa, features_from_file, load_mono, stft,
    stft_features, time_stretch,
};
use test_support::songs::{SONGS, read_npy, relative_rms, song};

/// The librosa reference values, computed once into this test's temporary folder.
fn librosa_reference() -> Option<std::path::PathBuf> {
    test_support::songs::librosa_reference(std::path::Path::new(env!("CARGO_TARGET_TMPDIR")))
}

#[test]
fn a_features_of_the_same_signal_match_librosa_to_1e_4() {
    let Some(reference) = librosa_reference() else {
        return;
    };
    for name in SONGS {
        let (_, y16) = read_npy(&reference.join(name).join("y16.npy"));
        let (shape, expected) = read_npy(&reference.join(name).join("stft755.npy"));
        let features = stft_features(&y16, &FeatureConfig::default()).unwrap();
        assert_eq!(
            [features.frames as u64, features.dim as u64],
            shape[..],
            "{name}"
        );
        let max_value = expected.iter().fold(0.0f32, |m, &v| m.max(v.abs()));
        let max_error = features
            .data
            .iter()
            .zip(&expected)
            .fold(0.0f32, |m, (&a, &b)| m.max((a - b).abs()));
        eprintln!("{name}: max abs error {max_error:e} of max {max_value}");
        assert!(
            max_error <= 1e-4 * max_value,
            "{name}: {max_error} > 1e-4 x {max_value}"
        );
    }
}

#[test]
fn b_mp3_pipeline_matches_librosa_load_to_1e_2() {
    let Some(reference) = librosa_reference() else {
        return;
    };
    for name in SONGS {
        let path = song(name).unwrap();
        let (features, report) =
            features_from_file(&path, &FeatureConfig::default(), &DecodeOptions::default())
                .unwrap();
        assert!(report.warnings.is_empty(), "{name}: {:?}", report.warnings);
        let (shape, expected) = read_npy(&reference.join(name).join("stft755.npy"));
        assert_eq!(
            [features.frames as u64, features.dim as u64],
            shape[..],
            "{name}"
        );
        let error = relative_rms(&features.data, &expected);
        eprintln!("{name}: relative Frobenius error of the features {error:e}");
        assert!(error <= 1e-2, "{name}: relative Frobenius error {error}");
    }
}

#[test]
fn b_decoded_and_resampled_signal_is_close_to_librosa_load() {
    let Some(reference) = librosa_reference() else {
        return;
    };
    for name in SONGS {
        let (audio, _) = load_mono(
            &song(name).unwrap(),
            Some(16_000),
            &DecodeOptions::default(),
        )
        .unwrap();
        let (_, y16) = read_npy(&reference.join(name).join("y16.npy"));
        assert_eq!(audio.samples.len(), y16.len(), "{name}: sample count");
        let error = relative_rms(&audio.samples, &y16);
        eprintln!("{name}: relative RMS of the 16 kHz signal vs librosa.load {error:e}");
        assert!(error <= 1e-2, "{name}: relative RMS {error}");
    }
}

/// Beats within +-70 ms of a reference beat, each reference beat used once.
fn f_measure(estimated: &[f64], reference: &[f64], tolerance: f64) -> f64 {
    let mut used = vec![false; reference.len()];
    let mut hits = 0usize;
    for &beat in estimated {
        let nearest = reference
            .iter()
            .enumerate()
            .filter(|&(i, &r)| !used[i] && (r - beat).abs() <= tolerance)
            .min_by(|a, b| (a.1 - beat).abs().total_cmp(&(b.1 - beat).abs()));
        if let Some((i, _)) = nearest {
            used[i] = true;
            hits += 1;
        }
    }
    let precision = hits as f64 / estimated.len().max(1) as f64;
    let recall = hits as f64 / reference.len().max(1) as f64;
    if hits == 0 {
        0.0
    } else {
        2.0 * precision * recall / (precision + recall)
    }
}

#[test]
fn c_beats_and_tempo_match_librosa_beat_track() {
    let Some(reference) = librosa_reference() else {
        return;
    };
    for name in SONGS {
        let text = std::fs::read_to_string(reference.join(name).join("beats.json")).unwrap();
        let expected: serde_json::Value = serde_json::from_str(&text).unwrap();
        let expected_tempo = expected["tempo"].as_f64().unwrap();
        let expected_times: Vec<f64> = expected["times"]
            .as_array()
            .unwrap()
            .iter()
            .map(|t| t.as_f64().unwrap())
            .collect();
        let (audio, _) = load_mono(
            &song(name).unwrap(),
            Some(22_050),
            &DecodeOptions::default(),
        )
        .unwrap();
        let beats = beat_track_librosa(&audio.samples, audio.sample_rate);
        let f = f_measure(&beats.times, &expected_times, 0.070);
        eprintln!(
            "{name}: tempo {:.2} vs {expected_tempo:.2} BPM, {} vs {} beats, F {f:.3}",
            beats.tempo_bpm,
            beats.times.len(),
            expected_times.len()
        );
        assert!(
            (beats.tempo_bpm - expected_tempo).abs() <= 0.02 * expected_tempo,
            "{name}: tempo {} vs {expected_tempo}",
            beats.tempo_bpm
        );
        assert!(f >= 0.9, "{name}: F-measure {f}");
    }
}

fn magnitudes(signal: &[f32]) -> Vec<f32> {
    stft(signal, 2048, 512)
        .data
        .iter()
        .map(|c| c.norm())
        .collect()
}

#[test]
fn d_time_stretch_matches_librosa_within_5_percent() {
    let Some(reference) = librosa_reference() else {
        return;
    };
    for name in SONGS {
        let (_, y16) = read_npy(&reference.join(name).join("y16.npy"));
        for rate in [0.8, 1.2] {
            let (_, expected) = read_npy(&reference.join(name).join(format!("stretch_{rate}.npy")));
            let stretched = time_stretch(&y16, rate).unwrap();
            assert!(
                stretched.len().abs_diff(expected.len()) <= 512,
                "{name} x{rate}: {} vs {} samples",
                stretched.len(),
                expected.len()
            );
            let error = relative_rms(&magnitudes(&stretched), &magnitudes(&expected));
            eprintln!("{name} x{rate}: relative STFT magnitude error {error:e}");
            assert!(error <= 0.05, "{name} x{rate}: {error}");
        }
    }
}
