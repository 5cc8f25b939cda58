//! Beat alignment: kinematic beats (local minima of the smoothed joint speed) against music
//! beats.

use crate::motion::PointMotion;
use crate::signal::{argrelmin, finite, gaussian_filter1d, mean_speed};

/// The kernel width of both beat alignment scores, seconds: 3 frames at 60 fps (Bailando's
/// `exp(-d^2 / 2 / 9)` on 60 fps frame indices; FACT's `sigma=3`).
pub const BEAT_SIGMA_S: f64 = 0.05;

/// Bailando's smoothing of the speed curve: `sigma = 5` frames at 60 fps, i.e. `5 * fps / 60`
/// frames at the motion's `fps`.
pub fn bailando_sigma_frames(fps: f64) -> f64 {
    5.0 * fps / 60.0
}

/// Kinematic beats of a mean speed curve, seconds: Bailando's `calc_db`,
/// `argrelextrema(gaussian_filter(v, sigma), np.less)` with `sigma = 5 * fps / 60` frames.
/// Index `i` of the speed curve (the step from frame `i` to `i + 1`) is at time `i / fps`, as
/// Bailando uses the index of its velocity array as the frame.
pub fn kinematic_beats_from_speed(speed: &[f64], fps: f64) -> Vec<f64> {
    let smooth = gaussian_filter1d(speed, bailando_sigma_frames(fps));
    argrelmin(&smooth, 1)
        .into_iter()
        .map(|i| i as f64 / fps)
        .collect()
}

/// Kinematic beats of a motion, seconds ([`kinematic_beats_from_speed`] of the mean joint
/// speed of the world positions, root travel included, as Bailando's keypoints).
///
/// `None` and a warning for non-finite input or fewer than 2 frames; a warning (and an empty
/// list) when the speed has no local minimum, e.g. a still figure.
pub fn kinematic_beats(motion: &PointMotion, warnings: &mut Vec<String>) -> Option<Vec<f64>> {
    if !motion.check_frames("kinematic beats", 2, warnings) {
        return None;
    }
    let beats = kinematic_beats_from_speed(&mean_speed(motion), motion.fps);
    if beats.is_empty() {
        warnings.push("kinematic beats: the joint speed has no local minimum".into());
    }
    Some(beats)
}

/// FACT's kinematic beats (`motion_peak_onehot` in google-research/mint
/// `tools/calculate_beat_scores.py`): local minima of the *unsmoothed* summed joint speed
/// with `argrelextrema(..., np.less, order=10)` at 60 fps, here `order = round(10 * fps / 60)`
/// (at least 1). Frame `f` (velocity `p[f] - p[f-1]`, zero at frame 0) is at time `f / fps`.
pub fn kinematic_beats_fact(motion: &PointMotion, warnings: &mut Vec<String>) -> Option<Vec<f64>> {
    if !motion.check_frames("FACT kinematic beats", 2, warnings) {
        return None;
    }
    let mut envelope = vec![0.0];
    envelope.extend(mean_speed(motion));
    let order = ((10.0 * motion.fps / 60.0).round() as usize).max(1);
    Some(
        argrelmin(&envelope, order)
            .into_iter()
            .map(|i| i as f64 / motion.fps)
            .collect(),
    )
}

/// The beats within `[0, duration]`, in order, non-finite ones dropped.
pub fn clip_beats(beats: &[f64], duration: f64) -> Vec<f64> {
    let mut kept: Vec<f64> = beats
        .iter()
        .copied()
        .filter(|b| b.is_finite() && *b >= 0.0 && *b <= duration)
        .collect();
    kept.sort_by(f64::total_cmp);
    kept
}

fn nearest_distance(t: f64, to: &[f64]) -> f64 {
    to.iter()
        .map(|b| (b - t).abs())
        .fold(f64::INFINITY, f64::min)
}

fn kernel(d: f64) -> f64 {
    (-d * d / (2.0 * BEAT_SIGMA_S * BEAT_SIGMA_S)).exp()
}

/// Bailando's Beat Align Score (CVPR 2022; `BA` in `utils/beat_align_score.py` of
/// lisiyao21/Bailando): `mean over music beats m of exp(-min_k (k - m)^2 / (2 * 0.05^2))`, `k`
/// the kinematic beats, times in seconds.
///
/// `None` and a warning when there is no music beat or no kinematic beat (Bailando would
/// divide by zero or take the minimum of nothing).
pub fn bas_bailando(
    kinematic_beats_s: &[f64],
    music_beats_s: &[f64],
    warnings: &mut Vec<String>,
) -> Option<f64> {
    score("BAS (Bailando)", music_beats_s, kinematic_beats_s, warnings)
}

/// FACT's beat alignment score (`alignment_score` in google-research/mint
/// `tools/calculate_beat_scores.py`): `mean over kinematic beats k of
/// exp(-min_m (m - k)^2 / (2 * 0.05^2))`, the same kernel averaged the other way round.
///
/// `None` and a warning when there is no music beat or no kinematic beat (FACT returns 0 for
/// no kinematic beat).
pub fn bas_fact(
    kinematic_beats_s: &[f64],
    music_beats_s: &[f64],
    warnings: &mut Vec<String>,
) -> Option<f64> {
    score("BAS (FACT)", kinematic_beats_s, music_beats_s, warnings)
}

fn score(metric: &str, over: &[f64], to: &[f64], warnings: &mut Vec<String>) -> Option<f64> {
    let over: Vec<f64> = over.iter().copied().filter(|t| t.is_finite()).collect();
    let to: Vec<f64> = to.iter().copied().filter(|t| t.is_finite()).collect();
    if over.is_empty() || to.is_empty() {
        warnings.push(format!(
            "{metric}: needs music and kinematic beats ({} and {} given)",
            if metric.contains("FACT") {
                to.len()
            } else {
                over.len()
            },
            if metric.contains("FACT") {
                over.len()
            } else {
                to.len()
            },
        ));
        return None;
    }
    let total: f64 = over.iter().map(|&t| kernel(nearest_distance(t, &to))).sum();
    finite(metric, total / over.len() as f64, warnings)
}

/// The median interval between consecutive beats, seconds; `None` for fewer than 2 beats.
pub fn beat_period(beats_s: &[f64]) -> Option<f64> {
    let beats = clip_beats(beats_s, f64::INFINITY);
    let mut steps: Vec<f64> = beats
        .windows(2)
        .map(|w| w[1] - w[0])
        .filter(|d| *d > 0.0)
        .collect();
    if steps.is_empty() {
        return None;
    }
    steps.sort_by(f64::total_cmp);
    let m = steps.len();
    Some(if m % 2 == 1 {
        steps[m / 2]
    } else {
        0.5 * (steps[m / 2 - 1] + steps[m / 2])
    })
}
