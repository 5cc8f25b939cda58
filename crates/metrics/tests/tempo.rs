//! Tempo following and the slow/fast time scale on figures that follow a click track.

use metrics::beats::beat_period;
use metrics::tempo::{dominant_period, tempo_following, time_scale};
use test_support::figures::bouncing_figure;

/// The beats of a click track at `bpm` for `seconds`, time-stretched to `rate` (rate 1.25 =
/// 25 % faster, beats `1/1.25` as far apart), as the beat tracker would report them.
fn click_beats(bpm: f64, rate: f64, seconds: f64) -> Vec<f64> {
    let step = 60.0 / bpm / rate;
    (0..)
        .map(|k| k as f64 * step)
        .take_while(|t| *t <= seconds)
        .collect()
}

/// One bounce per beat of a 100 bpm click gives a ratio within 2 % of 1 (at the model's
/// 26 fps, where 0.6 s is not a whole number of frames); following the click stretched by
/// 1.25 gives a period within 5 % of 0.48 s; the time scale between them is 1/1.25 within 5 %,
/// and 1.25 the other way round.
#[test]
fn tempo_follows_a_click_track_and_its_stretch() {
    let fps = 26.0;
    let frames = (40.0 * fps) as usize;
    let beats = click_beats(100.0, 1.0, 45.0);
    let original = bouncing_figure(fps, frames, &beats);
    let mut warnings = Vec::new();
    let tempo = tempo_following(&original, beat_period(&beats), &mut warnings).unwrap();
    assert!((tempo.ratio - 1.0).abs() < 0.02, "ratio {}", tempo.ratio);
    assert!(tempo.distance_to_whole < 0.02);

    let fast_beats = click_beats(100.0, 1.25, 45.0);
    let fast = bouncing_figure(fps, frames, &fast_beats);
    let period = dominant_period(&fast, &mut warnings).unwrap();
    assert!((period / 0.48 - 1.0).abs() < 0.05, "period {period}");

    let scale = time_scale(&original, &fast, &mut warnings).unwrap();
    assert!((scale * 1.25 - 1.0).abs() < 0.05, "scale {scale}");
    let back = time_scale(&fast, &original, &mut warnings).unwrap();
    assert!((back / 1.25 - 1.0).abs() < 0.05, "scale back {back}");
    // Slowed down to 0.8: the dance slows by 1/0.8.
    let slow = bouncing_figure(fps, frames, &click_beats(100.0, 0.8, 45.0));
    let slow_scale = time_scale(&original, &slow, &mut warnings).unwrap();
    assert!(
        (slow_scale * 0.8 - 1.0).abs() < 0.05,
        "slow scale {slow_scale}"
    );
    eprintln!(
        "ratio {:.4}, stretched period {period:.4} s, scales {scale:.4} / {back:.4} / {slow_scale:.4}",
        tempo.ratio
    );
    assert!(warnings.is_empty(), "{warnings:?}");
}

/// A figure that bounces once every two beats (a half-time dance) has ratio 2 and distance 0;
/// one that moves at 1.5 beats is 0.5 from a whole number.
#[test]
fn tempo_ratio_counts_beats_per_cycle() {
    let fps = 26.0;
    let frames = (40.0 * fps) as usize;
    let beats = click_beats(120.0, 1.0, 45.0);
    let mut warnings = Vec::new();
    for (cycle_beats, ratio, distance) in [(2.0, 2.0, 0.0), (1.5, 1.5, 0.5)] {
        let cycles = click_beats(120.0 / cycle_beats, 1.0, 45.0);
        let motion = bouncing_figure(fps, frames, &cycles);
        let tempo = tempo_following(&motion, beat_period(&beats), &mut warnings).unwrap();
        assert!(
            (tempo.ratio - ratio).abs() < 0.04,
            "ratio {} vs {ratio}",
            tempo.ratio
        );
        assert!((tempo.distance_to_whole - distance).abs() < 0.04);
    }
}
