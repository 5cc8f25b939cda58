//! No metric panics on degenerate input: each gives `None` (or a defined value) and a warning,
//! and the JSON of the scores has no NaN.

use metrics::PointMotion;
use metrics::beats::{bas_bailando, bas_fact, kinematic_beats};
use metrics::features::{FeatureConfig, motion_features};
use metrics::fid::{diversity, fid, fid_halves};
use metrics::quality::{foot_skating, jerk, pfc};
use metrics::rotations::DVec3;
use metrics::sensitivity::mean_joint_distance;
use metrics::tempo::time_scale;
use metrics::{MetricsError, MotionScores};
use test_support::figures::{bouncing_figure, dwm_skeleton, irregular_figure};

fn still_figure(frames: usize) -> PointMotion {
    let (names, parents, rest) = dwm_skeleton();
    PointMotion {
        fps: 26.0,
        names,
        parents,
        frames,
        positions: (0..frames).flat_map(|_| rest.clone()).collect(),
        root_yaw: vec![0.0; frames],
    }
}

fn assert_clean_json(scores: &MotionScores) -> String {
    let json = serde_json::to_string(scores).unwrap();
    assert!(!json.contains("NaN") && !json.contains("inf"), "{json}");
    json
}

/// 0, 1 and 2 frames: everything is null with warnings, no panic.
#[test]
fn very_short_motions() {
    for frames in [0, 1, 2] {
        let scores = MotionScores::compute(&still_figure(frames), &[0.0, 0.5, 1.0]);
        let json = assert_clean_json(&scores);
        assert!(scores.jerk.is_none() && scores.pfc.is_none(), "{json}");
        assert!(
            scores.tempo_ratio.is_none() && scores.bas_bailando.is_none(),
            "{json}"
        );
        assert!(!scores.warnings.is_empty());
        if frames == 0 {
            assert!(scores.mean_pose_distance.is_none());
        } else {
            assert_eq!(scores.mean_pose_distance, Some(0.0));
        }
        assert_eq!(scores.mean_joint_speed.is_some(), frames >= 2);
        let mut warnings = Vec::new();
        let features = motion_features(
            &still_figure(frames),
            &FeatureConfig::default(),
            &mut warnings,
        )
        .unwrap();
        assert!(features.kinetic.is_empty() && !warnings.is_empty());
    }
}

/// A still figure: speed 0, no kinematic beats, no tempo, no PFC (the root never
/// accelerates), no skating; every undefined value is null and explained.
#[test]
fn still_figure_is_defined() {
    let scores = MotionScores::compute(&still_figure(300), &[1.0, 1.5, 2.0, 2.5]);
    assert_clean_json(&scores);
    assert_eq!(scores.mean_joint_speed, Some(0.0));
    assert_eq!(scores.mean_pose_distance, Some(0.0));
    assert_eq!(scores.jerk, Some(0.0));
    assert_eq!(scores.foot_skating, Some(0.0));
    assert_eq!(scores.root_speed, Some(0.0));
    assert_eq!(scores.turning_rate, Some(0.0));
    assert_eq!(scores.kinematic_beats, Some(0));
    assert!(scores.bas_bailando.is_none() && scores.bas_fact.is_none());
    assert!(scores.pfc.is_none() && scores.tempo_ratio.is_none());
    for needle in ["local minimum", "never accelerates", "autocorrelation peak"] {
        assert!(
            scores.warnings.iter().any(|w| w.contains(needle)),
            "no warning with {needle:?}: {:?}",
            scores.warnings
        );
    }
    let mut warnings = Vec::new();
    assert!(time_scale(&still_figure(600), &still_figure(600), &mut warnings).is_none());
    assert!(!warnings.is_empty());
}

/// No music beats: the beat scores and tempo are null; the rest is computed.
#[test]
fn no_beats() {
    let motion = irregular_figure(26.0, 260, 4);
    let scores = MotionScores::compute(&motion, &[]);
    assert_clean_json(&scores);
    assert!(scores.bas_bailando.is_none() && scores.bas_fact.is_none());
    assert!(scores.tempo_ratio.is_none() && scores.tempo_period_s.is_some());
    assert!(scores.mean_joint_speed.is_some() && scores.jerk.is_some());
    assert_eq!(scores.music_beats, 0);
    let mut warnings = Vec::new();
    assert!(bas_bailando(&[], &[1.0], &mut warnings).is_none());
    assert!(bas_fact(&[1.0], &[], &mut warnings).is_none());
    assert_eq!(warnings.len(), 2);
    // Beats outside the motion are dropped.
    let outside = MotionScores::compute(&motion, &[-3.0, 50.0, 60.0]);
    assert_eq!(outside.music_beats, 0);
}

/// A motion shorter than one window gives one window of all of it, with a warning; FID and
/// diversity of too-small sets are null with warnings.
#[test]
fn shorter_than_a_window_and_small_sets() {
    let motion = irregular_figure(26.0, 52, 5);
    let mut warnings = Vec::new();
    let features = motion_features(&motion, &FeatureConfig::default(), &mut warnings).unwrap();
    assert_eq!(features.kinetic.len(), 1);
    assert_eq!(features.geometric.len(), 1);
    assert!(
        warnings
            .iter()
            .any(|w| w.contains("shorter than one window"))
    );
    let one = features.kinetic.clone();
    let mut warnings = Vec::new();
    assert_eq!(fid(&one, &one, &mut warnings).unwrap(), None);
    assert_eq!(diversity(&one, &mut warnings).unwrap(), None);
    assert_eq!(fid_halves(&one, &mut warnings).unwrap(), None);
    assert_eq!(warnings.len(), 3);
    assert!(matches!(
        fid(&one, &[vec![1.0, 2.0], vec![3.0, 4.0]], &mut warnings),
        Err(MetricsError::DimensionMismatch { .. })
    ));
}

/// NaN positions: null with a warning naming the frame, from every metric.
#[test]
fn nan_positions() {
    let mut motion = bouncing_figure(26.0, 260, &[0.0, 0.6, 1.2, 1.8]);
    let n = motion.point_count();
    motion.positions[5 * n + 3] = DVec3::new(f64::NAN, 0.0, 0.0);
    let scores = MotionScores::compute(&motion, &[0.0, 0.6, 1.2, 1.8, 2.4]);
    let json = assert_clean_json(&scores);
    for value in [
        scores.mean_joint_speed,
        scores.mean_pose_distance,
        scores.bas_bailando,
        scores.jerk,
        scores.pfc,
        scores.foot_skating,
        scores.tempo_ratio,
        scores.root_speed,
    ] {
        assert!(value.is_none(), "{json}");
    }
    assert!(
        scores.warnings.iter().any(|w| w.contains("frame 5")),
        "{json}"
    );
    let mut warnings = Vec::new();
    assert!(kinematic_beats(&motion, &mut warnings).is_none());
    let features = motion_features(&motion, &FeatureConfig::default(), &mut warnings).unwrap();
    assert!(features.kinetic.is_empty());
    let other = bouncing_figure(26.0, 260, &[0.0, 0.6, 1.2]);
    assert_eq!(
        mean_joint_distance(&motion, &other, &mut warnings).unwrap(),
        None
    );
    // Broken shapes: positions of the wrong length, zero fps.
    let mut broken = other.clone();
    broken.positions.pop();
    assert_clean_json(&MotionScores::compute(&broken, &[1.0]));
    broken = other.clone();
    broken.fps = 0.0;
    assert_clean_json(&MotionScores::compute(&broken, &[1.0]));
}

/// A skeleton without feet: the foot metrics are errors that name what is missing, and
/// `MotionScores` turns them into null and a warning.
#[test]
fn missing_joints_are_named() {
    let motion = PointMotion {
        fps: 30.0,
        names: vec!["root".into(), "head".into()],
        parents: vec![None, Some(0)],
        frames: 3,
        positions: vec![DVec3::ZERO; 6],
        root_yaw: vec![0.0; 3],
    };
    let mut warnings = Vec::new();
    let error = pfc(&motion, &mut warnings).unwrap_err();
    assert!(error.to_string().contains("left foot"), "{error}");
    assert!(foot_skating(&motion, &mut warnings).is_err());
    assert!(motion_features(&motion, &FeatureConfig::default(), &mut warnings).is_err());
    assert_eq!(jerk(&motion, &mut warnings), None);
    let scores = MotionScores::compute(&motion, &[]);
    assert!(
        scores
            .warnings
            .iter()
            .any(|w| w.contains("PFC: no joint for left foot"))
    );
    let other = still_figure(3);
    assert!(matches!(
        mean_joint_distance(&motion, &other, &mut warnings),
        Err(MetricsError::SkeletonMismatch { .. })
    ));
}
