//! The style classifier on synthetic figures: two "styles" that differ only in the period of
//! their movement are told apart, the features do not see where the dancer stands or which way
//! it faces, a still figure is no style, and a saved classifier reads back (a broken file is an
//! error naming it).

use metrics::PointMotion;
use metrics::rotations::{DQuat, DVec3};
use metrics::style::{FORMAT, StyleClassifier, StyleConfig, window_features};

const FPS: f64 = 25.0;

/// Rest positions (cm) and parents of a 17-point figure with the SMPL joints the features need.
fn rest() -> (Vec<&'static str>, Vec<Option<usize>>, Vec<DVec3>) {
    let points: [(&str, Option<usize>, [f64; 3]); 17] = [
        ("Hips", None, [0.0, 100.0, 0.0]),
        ("LeftUpLeg", Some(0), [10.0, 95.0, 0.0]),
        ("LeftLeg", Some(1), [10.0, 52.0, 0.0]),
        ("LeftFoot", Some(2), [10.0, 8.0, 0.0]),
        ("RightUpLeg", Some(0), [-10.0, 95.0, 0.0]),
        ("RightLeg", Some(4), [-10.0, 52.0, 0.0]),
        ("RightFoot", Some(5), [-10.0, 8.0, 0.0]),
        ("Spine", Some(0), [0.0, 115.0, 0.0]),
        ("Neck", Some(7), [0.0, 150.0, 0.0]),
        ("Head", Some(8), [0.0, 165.0, 0.0]),
        ("LeftArm", Some(8), [18.0, 145.0, 0.0]),
        ("LeftForeArm", Some(10), [20.0, 118.0, 0.0]),
        ("LeftHand", Some(11), [22.0, 92.0, 0.0]),
        ("RightArm", Some(8), [-18.0, 145.0, 0.0]),
        ("RightForeArm", Some(13), [-20.0, 118.0, 0.0]),
        ("RightHand", Some(14), [-22.0, 92.0, 0.0]),
        ("LeftFoot_end", Some(3), [10.0, 2.0, 12.0]),
    ];
    (
        points.iter().map(|p| p.0).collect(),
        points.iter().map(|p| p.1).collect(),
        points.iter().map(|p| DVec3::from(p.2)).collect(),
    )
}

/// A figure that bounces, steps and swings its arms with `period` seconds for `seconds`,
/// starting at `phase` (radians), standing at (x, z) = `at` and facing `yaw` radians about +Y;
/// it also walks forward slowly along its own heading.
fn dancer(period: f64, phase: f64, seconds: f64, at: (f64, f64), yaw: f64) -> PointMotion {
    let (names, parents, rest) = rest();
    let frames = (seconds * FPS) as usize;
    let turn = DQuat::from_rotation_y(yaw);
    let mut positions = Vec::with_capacity(frames * rest.len());
    for f in 0..frames {
        let t = f as f64 / FPS;
        let beat = std::f64::consts::TAU * t / period + phase;
        let bar = beat / 2.0;
        let forward = 20.0 * t;
        for (p, name) in names.iter().enumerate() {
            let mut q = rest[p] + DVec3::new(0.0, 4.0 * beat.sin(), forward);
            if name.contains("Foot") || name.contains("Leg") && !name.contains("Up") {
                let sign = if name.starts_with("Left") { 1.0 } else { -1.0 };
                let lift = if name.contains("Foot") { 1.0 } else { 0.5 };
                q += DVec3::new(0.0, 0.0, sign * lift * 15.0 * beat.sin());
            }
            if name.contains("Hand") || name.contains("ForeArm") {
                let sign = if name.starts_with("Left") { 1.0 } else { -1.0 };
                let reach = if name.contains("Hand") { 1.0 } else { 0.5 };
                q += DVec3::new(
                    sign * reach * 10.0 * bar.cos(),
                    0.0,
                    reach * 20.0 * bar.sin(),
                );
            }
            let q = turn * q + DVec3::new(at.0, 0.0, at.1);
            positions.push(q);
        }
    }
    PointMotion {
        fps: FPS,
        names: names.iter().map(|n| n.to_string()).collect(),
        parents,
        frames,
        positions,
        root_yaw: vec![yaw; frames],
    }
}

/// Two "styles" of the same figure that differ only in timing: a beat of 0.5 s and one of
/// 0.75 s.
fn training_set() -> Vec<(&'static str, PointMotion)> {
    let mut set = Vec::new();
    for (k, phase) in [0.0, 1.0, 2.5].into_iter().enumerate() {
        let at = (50.0 * k as f64, -30.0 * k as f64);
        set.push(("quick", dancer(0.5, phase, 20.0, at, 0.3 * k as f64)));
        set.push(("slow", dancer(0.75, phase, 20.0, at, -0.4 * k as f64)));
    }
    set
}

fn train() -> StyleClassifier {
    let set = training_set();
    let examples: Vec<(&str, &PointMotion)> = set.iter().map(|(s, m)| (*s, m)).collect();
    StyleClassifier::train(&examples, &StyleConfig::default()).unwrap()
}

#[test]
fn two_tempi_of_one_figure_are_told_apart() {
    let classifier = train();
    assert_eq!(classifier.styles, ["quick", "slow"]);
    // New dances: other phases, places and headings than any training one.
    for (style, period) in [("quick", 0.5), ("slow", 0.75)] {
        let motion = dancer(period, 4.0, 15.0, (-400.0, 250.0), 2.2);
        let shares = classifier.shares(&motion).unwrap().unwrap();
        let index = classifier.style_index(style).unwrap();
        assert_eq!(shares.windows, 12, "15 s in 4 s windows every second");
        assert_eq!(shares.shares[index], 1.0, "{style}: {shares:?}");
        assert_eq!(shares.still, 0.0);
    }
}

#[test]
fn the_features_do_not_see_where_the_dancer_stands_or_faces() {
    let config = StyleConfig::default();
    let here = window_features(&dancer(0.6, 0.7, 9.0, (0.0, 0.0), 0.0), &config).unwrap();
    let there = window_features(&dancer(0.6, 0.7, 9.0, (730.0, -410.0), 2.4), &config).unwrap();
    assert_eq!(here.len(), 6);
    assert_eq!(here.len(), there.len());
    for (a, b) in here.iter().zip(&there) {
        assert_eq!(a.len(), metrics::style::feature_count());
        for (k, (x, y)) in a.iter().zip(b).enumerate() {
            assert!(
                (x - y).abs() <= 1e-9 * (1.0 + x.abs()),
                "feature {k}: {x} vs {y}"
            );
        }
    }
    // ... while the tempo changes them.
    let other = window_features(&dancer(0.9, 0.7, 9.0, (0.0, 0.0), 0.0), &config).unwrap();
    assert!(
        here[0]
            .iter()
            .zip(&other[0])
            .any(|(x, y)| (x - y).abs() > 0.1)
    );
}

#[test]
fn a_still_figure_is_no_style() {
    let classifier = train();
    let mut still = dancer(0.5, 0.0, 10.0, (0.0, 0.0), 0.0);
    let first: Vec<DVec3> = still.frame(0).to_vec();
    still.positions = first.repeat(still.frames);
    let shares = classifier.shares(&still).unwrap().unwrap();
    assert_eq!(shares.still, 1.0);
    assert!(shares.shares.iter().all(|&s| s == 0.0));
    // Too short for a window of the needed frames: no shares at all.
    let mut tiny = still.clone();
    tiny.frames = 2;
    tiny.positions.truncate(2 * tiny.point_count());
    tiny.root_yaw.truncate(2);
    assert!(classifier.shares(&tiny).unwrap().is_none());
}

#[test]
fn a_saved_classifier_reads_back_and_a_broken_one_is_an_error_naming_the_file() {
    let classifier = train();
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("style.json");
    classifier.save(&path).unwrap();
    let loaded = StyleClassifier::load(&path).unwrap();
    assert_eq!(loaded.styles, classifier.styles);
    assert_eq!(loaded.format, FORMAT);
    for (a, b) in loaded
        .weights
        .iter()
        .flatten()
        .zip(classifier.weights.iter().flatten())
    {
        assert!((a - b).abs() <= 1e-12 * (1.0 + a.abs()));
    }
    let motion = dancer(0.75, 5.0, 12.0, (10.0, 10.0), 1.0);
    assert_eq!(
        loaded.classify_windows(&motion).unwrap(),
        classifier.classify_windows(&motion).unwrap()
    );

    let text = std::fs::read_to_string(&path).unwrap();
    let cases = [
        ("not json", "{\"format\": "),
        ("format", &text.replace(FORMAT, "something-else")),
        ("version", &text.replace("\"version\":1", "\"version\":99")),
        ("sizes", &text.replacen("\"bias\":[", "\"bias\":[0.5,", 1)),
    ];
    for (what, broken) in cases {
        let bad = dir.path().join(format!("{what}.json"));
        std::fs::write(&bad, broken).unwrap();
        let error = StyleClassifier::load(&bad).unwrap_err().to_string();
        assert!(
            error.contains(&bad.display().to_string()),
            "{what}: {error}"
        );
        let expected = match what {
            "not json" => "not a style classifier",
            "format" => "something-else",
            "version" => "version 99",
            _ => "sizes do not match",
        };
        assert!(error.contains(expected), "{what}: {error}");
    }
    let missing = dir.path().join("missing.json");
    let error = StyleClassifier::load(&missing).unwrap_err().to_string();
    assert!(error.contains("missing.json"), "{error}");
}

#[test]
fn one_style_cannot_train_a_classifier() {
    let motion = dancer(0.5, 0.0, 10.0, (0.0, 0.0), 0.0);
    let error = StyleClassifier::train(&[("quick", &motion)], &StyleConfig::default())
        .unwrap_err()
        .to_string();
    assert!(error.contains("at least two styles"), "{error}");
}

#[test]
fn the_table_counts_windows_of_the_songs_style_or_of_the_asked_one() {
    use metrics::table::{EvalInput, EvalRow, EvalSong, GROUND_TRUTH, evaluate};
    let classifier = train();
    let songs: Vec<EvalSong> = [("a", "quick", 0.5), ("b", "slow", 0.75)]
        .into_iter()
        .map(|(name, style, period)| EvalSong {
            name: name.into(),
            style: style.into(),
            music_beats: (0..24).map(|k| k as f64 * period).collect(),
            real: dancer(period, 3.0, 12.0, (0.0, 0.0), 0.5),
        })
        .collect();
    // Every song danced slowly: right for song b, wrong for a; all of it what a "slow" row
    // asked for.
    let slow = || vec![Some(dancer(0.75, 1.5, 12.0, (5.0, 5.0), 1.0)); 2];
    let rows = [
        EvalRow {
            name: "slow".into(),
            motions: slow(),
            ..EvalRow::default()
        },
        EvalRow {
            name: "asked slow".into(),
            motions: slow(),
            asked_style: Some("slow".into()),
            ..EvalRow::default()
        },
    ];
    let reference: Vec<PointMotion> = songs.iter().map(|s| s.real.clone()).collect();
    let table = evaluate(&EvalInput {
        songs: &songs,
        rows: &rows,
        reference: &reference,
        style: Some(&classifier),
    });
    let share = |row: &str| table.row(row).unwrap().mean.style_share.unwrap();
    assert_eq!(share(GROUND_TRUTH), 1.0);
    assert_eq!(share("slow"), 0.5);
    let per_song: Vec<Option<f64>> = table
        .row("slow")
        .unwrap()
        .per_song
        .iter()
        .map(|s| s.scores.style_share)
        .collect();
    assert_eq!(per_song, [Some(0.0), Some(1.0)]);
    assert_eq!(share("asked slow"), 1.0);
    let confusion = table.row("slow").unwrap().style_confusion.as_ref().unwrap();
    assert_eq!(confusion.recognised, ["quick", "slow", "still"]);
    assert_eq!(confusion.shares["quick"], [0.0, 1.0, 0.0]);
    assert_eq!(confusion.windows["quick"], 9);
    let asked = table
        .row("asked slow")
        .unwrap()
        .style_confusion
        .as_ref()
        .unwrap();
    assert_eq!(asked.shares.keys().collect::<Vec<_>>(), ["slow"]);
    // Without a classifier, no style scores.
    let plain = evaluate(&EvalInput {
        songs: &songs,
        rows: &rows,
        reference: &reference,
        style: None,
    });
    assert!(
        plain
            .rows
            .iter()
            .all(|r| r.mean.style_share.is_none() && r.style_confusion.is_none())
    );
}
