//! Beat alignment: against an independent Python implementation, and on synthetic motions
//! with known kinematic beats.

use metrics::PointMotion;
use metrics::beats::{bas_bailando, bas_fact, clip_beats, kinematic_beats, kinematic_beats_fact};
use metrics::rotations::DVec3;
use metrics::signal::{gaussian_filter1d, mean_speed};
use test_support::figures::{floats, irregular_figure, positions_json, random, run_python};

/// Both scores, the speed curve, its smoothing and the kinematic beats equal numpy + scipy
/// (`gaussian_filter1d`, `argrelextrema`) on an irregular motion at 26 fps and jittered
/// music beats; the filter also on signals shorter than its kernel (reflect mode repeats).
#[test]
fn bas_matches_independent_python() {
    let fps = 26.0;
    let motion = irregular_figure(fps, 520, 7);
    let mut state = 99u64;
    let music: Vec<f64> = (0..40)
        .map(|k| 0.5 * k as f64 + 0.1 * (random(&mut state) - 0.5))
        .collect();
    let music = clip_beats(&music, motion.duration());
    let short = vec![vec![3.0], vec![1.0, 4.0], vec![5.0, -1.0, 2.0, 8.0, 0.5]];
    let input = serde_json::json!({
        "fps": fps,
        "positions": positions_json(&motion),
        "music_beats": music,
        "signals": short,
    });
    let Some(reference) = run_python("bas_reference.py", &input) else {
        return;
    };
    let speed = mean_speed(&motion);
    let reference_speed = floats(&reference["speed"]);
    assert_eq!(speed.len(), reference_speed.len());
    for (a, b) in speed.iter().zip(&reference_speed) {
        assert!((a - b).abs() <= 1e-9 * b.abs().max(1.0), "speed {a} vs {b}");
    }
    let smoothed = gaussian_filter1d(&speed, 5.0 * fps / 60.0);
    for (a, b) in smoothed.iter().zip(floats(&reference["smoothed"])) {
        assert!(
            (a - b).abs() <= 1e-9 * b.abs().max(1.0),
            "smoothed {a} vs {b}"
        );
    }
    for (signal, expected) in short.iter().zip(reference["signals"].as_array().unwrap()) {
        let ours = gaussian_filter1d(signal, 5.0 * fps / 60.0);
        for (a, b) in ours.iter().zip(floats(expected)) {
            assert!((a - b).abs() < 1e-12, "short signal {signal:?}: {a} vs {b}");
        }
    }
    let mut warnings = Vec::new();
    let beats = kinematic_beats(&motion, &mut warnings).unwrap();
    let reference_beats = floats(&reference["kinematic_beats"]);
    assert!(beats.len() > 10, "an irregular motion has many beats");
    assert_eq!(beats.len(), reference_beats.len());
    for (a, b) in beats.iter().zip(&reference_beats) {
        assert!((a - b).abs() < 1e-12);
    }
    let bailando = bas_bailando(&beats, &music, &mut warnings).unwrap();
    let fact = bas_fact(&beats, &music, &mut warnings).unwrap();
    let (rb, rf) = (
        reference["bas_bailando"].as_f64().unwrap(),
        reference["bas_fact"].as_f64().unwrap(),
    );
    assert!((bailando - rb).abs() < 1e-6, "Bailando {bailando} vs {rb}");
    assert!((fact - rf).abs() < 1e-6, "FACT {fact} vs {rf}");
    assert!(
        bailando > 0.01 && bailando < 0.99,
        "a non-trivial score: {bailando}"
    );
    assert!(warnings.is_empty(), "{warnings:?}");
}

/// A point going round a 10 cm circle (Y-Z plane) at angle `2 pi phase - sin(2 pi phase)`,
/// `phase = (f - 0.5) / period`: its speed `~ 1 - cos(2 pi phase)` has one smooth minimum per
/// period, and the curve is symmetric about `k * period + 0.5`, so the step from frame
/// `k * period` to the next is the slowest, a minimum at time `k * period / fps`.
fn pulsing_point(fps: f64, period: usize, beats: usize) -> PointMotion {
    use std::f64::consts::TAU;
    let frames = period * beats + 1;
    let positions = (0..frames)
        .map(|f| {
            let phase = (f as f64 - 0.5) / period as f64;
            let angle = TAU * phase - (TAU * phase).sin();
            DVec3::new(0.0, 100.0 + 10.0 * angle.cos(), 10.0 * angle.sin())
        })
        .collect();
    PointMotion {
        fps,
        names: vec!["Hips".into()],
        parents: vec![None],
        frames,
        positions,
        root_yaw: vec![0.0; frames],
    }
}

/// Speed minima exactly on the beats score 1; the music shifted by half a beat scores
/// `exp(-(T/2)^2 / (2 * 0.05^2))` with both forms, at three rates and beat periods.
#[test]
fn synthetic_beats_score_one_and_half_beat_shift_scores_the_kernel() {
    for (fps, period) in [(30.0, 18), (120.0, 18), (26.0, 13)] {
        let motion = pulsing_point(fps, period, 16);
        let beat = period as f64 / fps;
        let mut warnings = Vec::new();
        let kinematic = kinematic_beats(&motion, &mut warnings).unwrap();
        // Beats farther than the smoothing kernel's radius from both ends (the reflected ends
        // move the minima next to them) are found, at their exact times.
        let radius = (4.0 * 5.0 * fps / 60.0 + 0.5).floor() + 1.0;
        let interior: Vec<f64> = (1..16)
            .map(|k| k as f64 * beat)
            .filter(|t| t * fps >= radius && (16.0 * beat - t) * fps >= radius)
            .collect();
        assert!(
            interior.len() >= 10,
            "{fps} fps: {} interior beats",
            interior.len()
        );
        for t in &interior {
            assert!(
                kinematic.iter().any(|b| (b - t).abs() < 1e-9),
                "{fps} fps: no kinematic beat at {t} in {kinematic:?}"
            );
        }
        // ... and no other minimum away from the ends.
        for b in kinematic
            .iter()
            .filter(|b| **b * fps >= radius && (16.0 * beat - **b) * fps >= radius)
        {
            assert!(
                interior.iter().any(|t| (b - t).abs() < 1e-9),
                "{fps} fps: extra kinematic beat at {b}"
            );
        }
        let on = interior.clone();
        let score = bas_bailando(&kinematic, &on, &mut warnings).unwrap();
        assert!((score - 1.0).abs() < 1e-6, "{fps} fps on the beat: {score}");
        let shifted: Vec<f64> = on.iter().map(|t| t + beat / 2.0).collect();
        let expected = (-(beat / 2.0).powi(2) / (2.0 * 0.05f64.powi(2))).exp();
        let score = bas_bailando(&kinematic, &shifted, &mut warnings).unwrap();
        assert!(
            (score - expected).abs() < 1e-3,
            "{fps} fps shifted: {score} vs {expected}"
        );
        // FACT's form over the interior kinematic beats, against the shifted music and one
        // more shifted beat before the first, so every kinematic beat has one half a beat away.
        let mut shifted_all = shifted.clone();
        shifted_all.insert(0, on[0] - beat / 2.0);
        let fact = bas_fact(&interior, &shifted_all, &mut warnings).unwrap();
        assert!(
            (fact - expected).abs() < 1e-3,
            "{fps} fps FACT shifted: {fact}"
        );
        assert!(warnings.is_empty(), "{warnings:?}");
    }
    // The meaningful case: at 120 fps and 0.15 s beats the half-beat score is 0.32, not ~0.
    let expected = (-(0.075f64).powi(2) / 0.005).exp();
    assert!(expected > 0.3 && expected < 0.35);
}

/// Clipping keeps beats within [0, duration], sorted, without non-finite values.
#[test]
fn clip_beats_keeps_the_time_span() {
    let clipped = clip_beats(&[3.0, -0.1, 0.0, f64::NAN, 10.0, 10.5, 1.5], 10.0);
    assert_eq!(clipped, vec![0.0, 1.5, 3.0, 10.0]);
}

/// FACT's own kinematic beats (unsmoothed, `order = round(10 fps / 60)`, velocity of frame `f`
/// from `f - 1`) of the pulsing point are the frames right after the zero-speed steps.
#[test]
fn fact_kinematic_beats_of_a_pulsing_point() {
    let (fps, period) = (30.0, 18);
    let motion = pulsing_point(fps, period, 10);
    let mut warnings = Vec::new();
    let beats = kinematic_beats_fact(&motion, &mut warnings).unwrap();
    let expected: Vec<f64> = (1..10).map(|k| (k * period + 1) as f64 / fps).collect();
    assert_eq!(beats.len(), expected.len(), "{beats:?}");
    for (b, e) in beats.iter().zip(&expected) {
        assert!((b - e).abs() < 1e-12, "{beats:?}");
    }
}
