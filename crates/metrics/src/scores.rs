//! Every per-motion score in one serialisable record.

use crate::beats::{bas_bailando, bas_fact, beat_period, clip_beats, kinematic_beats};
use crate::liveliness::{mean_joint_speed, mean_pose_distance};
use crate::motion::PointMotion;
use crate::quality::{foot_skating, jerk, pfc};
use crate::tempo::{dominant_period, tempo_from_periods};
use crate::travel::{root_speed, turning_rate};

/// The per-motion scores of issue 11. Every value is `Option` (JSON `null`, never NaN): a
/// metric that cannot be computed on this motion is `None`, with the reason in `warnings`.
#[derive(Debug, Clone, PartialEq, Default, serde::Serialize, serde::Deserialize)]
pub struct MotionScores {
    /// Number of frames.
    pub frames: usize,
    /// Frames per second.
    pub fps: f64,
    /// `frames / fps`, seconds.
    pub duration_s: f64,
    /// [`mean_joint_speed`], cm/s.
    pub mean_joint_speed: Option<f64>,
    /// [`mean_pose_distance`], cm.
    pub mean_pose_distance: Option<f64>,
    /// Number of kinematic beats ([`kinematic_beats`]).
    pub kinematic_beats: Option<usize>,
    /// Number of music beats within the motion's time span.
    pub music_beats: usize,
    /// [`bas_bailando`].
    pub bas_bailando: Option<f64>,
    /// [`bas_fact`] (on the same kinematic beats).
    pub bas_fact: Option<f64>,
    /// [`jerk`], cm/s^3.
    pub jerk: Option<f64>,
    /// [`pfc`].
    pub pfc: Option<f64>,
    /// [`foot_skating`], share of frame steps.
    pub foot_skating: Option<f64>,
    /// The music's beat period ([`beat_period`]), seconds.
    pub beat_period_s: Option<f64>,
    /// The motion's dominant period ([`crate::tempo::dominant_period`]), seconds.
    pub tempo_period_s: Option<f64>,
    /// `tempo_period_s / beat_period_s`.
    pub tempo_ratio: Option<f64>,
    /// Distance of `tempo_ratio` to the nearest whole number (at least 1).
    pub tempo_distance_to_whole: Option<f64>,
    /// [`root_speed`], cm/s.
    pub root_speed: Option<f64>,
    /// [`turning_rate`], degrees per minute.
    pub turning_rate: Option<f64>,
    /// Why any value is missing, and other caveats.
    pub warnings: Vec<String>,
}

impl MotionScores {
    /// Every per-motion score of `motion` against the music beats `music_beats_s` (seconds
    /// from the motion's first frame; those outside `[0, duration]` are dropped).
    pub fn compute(motion: &PointMotion, music_beats_s: &[f64]) -> MotionScores {
        let mut w = Vec::new();
        let music = clip_beats(music_beats_s, motion.duration());
        let kinematic = kinematic_beats(motion, &mut w);
        let (bas_b, bas_f) = match &kinematic {
            Some(k) => (bas_bailando(k, &music, &mut w), bas_fact(k, &music, &mut w)),
            None => (None, None),
        };
        let period = beat_period(&music);
        let motion_period = dominant_period(motion, &mut w);
        let tempo = motion_period.and_then(|p| tempo_from_periods(p, period, &mut w));
        let pfc = pfc(motion, &mut w).unwrap_or_else(|e| {
            w.push(format!("PFC: {e}"));
            None
        });
        let skating = foot_skating(motion, &mut w).unwrap_or_else(|e| {
            w.push(format!("foot skating: {e}"));
            None
        });
        let finite = |x: Option<f64>| x.filter(|v| v.is_finite());
        let mut scores = MotionScores {
            frames: motion.frames,
            fps: if motion.fps.is_finite() {
                motion.fps
            } else {
                0.0
            },
            duration_s: finite(Some(motion.duration())).unwrap_or(0.0),
            mean_joint_speed: mean_joint_speed(motion, &mut w),
            mean_pose_distance: mean_pose_distance(motion, &mut w),
            kinematic_beats: kinematic.as_ref().map(Vec::len),
            music_beats: music.len(),
            bas_bailando: finite(bas_b),
            bas_fact: finite(bas_f),
            jerk: jerk(motion, &mut w),
            pfc: finite(pfc),
            foot_skating: finite(skating),
            beat_period_s: finite(period),
            tempo_period_s: finite(motion_period),
            tempo_ratio: tempo.map(|t| t.ratio),
            tempo_distance_to_whole: tempo.map(|t| t.distance_to_whole),
            root_speed: root_speed(motion, &mut w),
            turning_rate: turning_rate(motion, &mut w),
            warnings: Vec::new(),
        };
        // One motion's problem is reported by every metric it stops: say it once.
        for warning in w {
            if !scores.warnings.contains(&warning) {
                scores.warnings.push(warning);
            }
        }
        scores
    }
}
