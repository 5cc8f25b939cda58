//! Plausible values on a real capture: the Bandai-Namco "dance-short" take of the shared data
//! (`$CHOREO_DATA/bvh/bandai-namco/`, 30 fps, cm, Y up, position channels on every joint),
//! skipped without the data (failing in CI).

use metrics::MotionScores;
use metrics::features::{FeatureConfig, SmplJoints, motion_features};
use metrics::fid::{diversity, fid, normalise};
use metrics::sensitivity::mean_joint_distance;

use test_support::figures::bandai_namco as load;

/// The file is in cm (head to toe 150-200 cm), its joints map to SMPL and feet, and every
/// score lies in a range a human dancer can have.
#[test]
fn bandai_namco_dance_scores_are_plausible() {
    let Some(motion) = load("dataset-1_dance-short_normal_001.bvh") else {
        return;
    };
    assert!((motion.fps - 30.0).abs() < 0.01);
    let head = motion.names.iter().position(|n| n == "Head").unwrap();
    let toe = motion.names.iter().position(|n| n == "Toes_L").unwrap();
    let height = motion.position(0, head).y - motion.position(0, toe).y;
    assert!(
        (130.0..200.0).contains(&height),
        "head above toe: {height} cm"
    );
    assert_eq!(motion.names[motion.root()], "Hips");
    SmplJoints::find(&motion).expect("every SMPL joint maps");

    // Beats at a plausible 120 bpm; the real music is not in the shared data.
    let beats: Vec<f64> = (0..200).map(|k| 0.5 * k as f64).collect();
    let scores = MotionScores::compute(&motion, &beats);
    eprintln!("{}", serde_json::to_string_pretty(&scores).unwrap());
    let speed = scores.mean_joint_speed.unwrap();
    assert!((10.0..300.0).contains(&speed), "joint speed {speed} cm/s");
    let spread = scores.mean_pose_distance.unwrap();
    assert!((2.0..60.0).contains(&spread), "pose spread {spread} cm");
    let bas = scores.bas_bailando.unwrap();
    assert!((0.0..=1.0).contains(&bas));
    let beats_per_s = scores.kinematic_beats.unwrap() as f64 / scores.duration_s;
    assert!(
        (0.3..5.0).contains(&beats_per_s),
        "{beats_per_s} kinematic beats/s"
    );
    let jerk = scores.jerk.unwrap();
    assert!((100.0..1e6).contains(&jerk), "jerk {jerk} cm/s^3");
    let skating = scores.foot_skating.unwrap();
    assert!((0.0..0.5).contains(&skating), "skating share {skating}");
    let pfc = scores.pfc.unwrap();
    assert!((0.0..100.0).contains(&pfc), "PFC {pfc}");
    let period = scores.tempo_period_s.unwrap();
    assert!((0.3..=4.0).contains(&period));
    let root = scores.root_speed.unwrap();
    assert!((0.0..300.0).contains(&root), "root speed {root} cm/s");
    let turning = scores.turning_rate.unwrap();
    assert!(
        (0.0..20000.0).contains(&turning),
        "turning {turning} deg/min"
    );
    assert!(scores.warnings.is_empty(), "{:?}", scores.warnings);

    // Features of two takes: FID of one take against itself is 0, against another take is
    // positive, and both sets have a positive diversity.
    let Some(other) = load("dataset-1_kick_normal_001.bvh") else {
        return;
    };
    let mut warnings = Vec::new();
    let config = FeatureConfig {
        window_s: 2.0,
        hop_s: 1.0,
    };
    let a = motion_features(&motion, &config, &mut warnings).unwrap();
    let b = motion_features(&other, &config, &mut warnings).unwrap();
    let self_fid = fid(&a.geometric, &a.geometric, &mut warnings)
        .unwrap()
        .unwrap();
    assert!(self_fid < 1e-8, "{self_fid}");
    let cross = fid(&a.geometric, &b.geometric, &mut warnings)
        .unwrap()
        .unwrap();
    assert!(cross > 1.0, "dance vs kick FID_g {cross}");
    let normalised = normalise(&a.kinetic, &b.kinetic).unwrap();
    let (na, nb) = (normalised.real, normalised.generated);
    let (da, db) = (
        diversity(&na, &mut warnings).unwrap().unwrap(),
        diversity(&nb, &mut warnings).unwrap().unwrap(),
    );
    assert!(da > 0.0 && db > 0.0);
    let distance = mean_joint_distance(&motion, &other, &mut warnings)
        .unwrap()
        .unwrap();
    assert!(
        (5.0..150.0).contains(&distance),
        "dance vs kick {distance} cm"
    );
    eprintln!("FID_g dance/kick {cross:.2}, Div_k {da:.2} / {db:.2}, distance {distance:.1} cm");
}
