//! Motion quality: jerk and foot skating.

use crate::error::MetricsError;
use crate::joints::{Side, foot_points};
use crate::motion::PointMotion;
use crate::signal::{finite, mean};

/// Mean jerk (cm/s^3): `mean over frames f and points p of
/// |p[f+3] - 3 p[f+2] + 3 p[f+1] - p[f]| * fps^3`, on world positions.
///
/// `None` and a warning for fewer than 4 frames or non-finite input.
pub fn jerk(motion: &PointMotion, warnings: &mut Vec<String>) -> Option<f64> {
    if !motion.check_frames("jerk", 4, warnings) {
        return None;
    }
    let fps3 = motion.fps.powi(3);
    let value = mean((0..motion.frames - 3).flat_map(|f| {
        (0..motion.point_count())
            .map(|p| {
                let x = |k: usize| motion.position(f + k, p);
                (x(3) - 3.0 * x(2) + 3.0 * x(1) - x(0)).length() * fps3
            })
            .collect::<Vec<_>>()
    }))?;
    finite("jerk", value, warnings)
}

/// EDGE's Physical Foot Contact score (Stanford-TML/EDGE `eval/eval_pfc.py`, for one motion;
/// EDGE reports the mean over motions):
///
/// `PFC = 10^4 * mean_k( min_{left feet} v_k * min_{right feet} v_k * a_k / max_k a_k )`,
/// where `a_k = |(a_x, max(a_y, 0), a_z)|` is the root's acceleration from frames `k .. k+2`
/// with the upward part clamped at 0, and `v_k` a foot point's horizontal displacement from
/// frame `k+1` to `k+2`.
///
/// Adaptations: Y is up (EDGE: Z); the root is [`PointMotion::root`] (EDGE: SMPL pelvis);
/// the feet are every foot point of [`foot_points`] per side (EDGE: ankle and toe); and,
/// since EDGE's positions are metres at 30 fps and `v` is per frame, `v` is taken in metres
/// per 1/30 s, `|Δp| / 100 * fps / 30`, so our figure means what EDGE's does. The
/// acceleration is divided by its maximum, so its units do not matter.
///
/// An error when a side has no foot point; `None` and a warning for fewer than 3 frames,
/// non-finite input, or a root that never accelerates (EDGE divides by zero).
pub fn pfc(motion: &PointMotion, warnings: &mut Vec<String>) -> Result<Option<f64>, MetricsError> {
    let left = foot_points(motion, Side::Left)?;
    let right = foot_points(motion, Side::Right)?;
    if !motion.check_frames("PFC", 3, warnings) {
        return Ok(None);
    }
    let root = motion.root();
    let fps = motion.fps;
    let steps = motion.frames - 2;
    let accel: Vec<f64> = (0..steps)
        .map(|k| {
            let p = |i: usize| motion.position(k + i, root);
            let mut a = ((p(2) - p(1)) - (p(1) - p(0))) * fps * fps;
            a.y = a.y.max(0.0);
            a.length()
        })
        .collect();
    let scale = accel.iter().copied().fold(0.0, f64::max);
    if scale.is_nan() || scale <= 0.0 {
        warnings.push("PFC: the root never accelerates; the score is undefined".into());
        return Ok(None);
    }
    let min_v = |points: &[usize], k: usize| {
        points
            .iter()
            .map(|&p| {
                let d = motion.position(k + 2, p) - motion.position(k + 1, p);
                d.x.hypot(d.z) / 100.0 * fps / 30.0
            })
            .fold(f64::INFINITY, f64::min)
    };
    let value = mean((0..steps).map(|k| min_v(&left, k) * min_v(&right, k) * accel[k] / scale));
    Ok(value.and_then(|v| finite("PFC", v * 1e4, warnings)))
}

/// Foot points count as touching the floor below this height above their own 20th
/// percentile height (within [`CONTACT_WINDOW_S`]), cm.
pub const CONTACT_MARGIN_CM: f64 = 2.0;
/// Seconds either side of a frame over which a foot point's 20th-percentile height is taken:
/// a local floor, because captures drift (one of the shared recordings rises 40 cm in a
/// minute), and a floor fixed over the whole motion would count only part of it as contact.
pub const CONTACT_WINDOW_S: f64 = 2.0;
/// A touching foot point that moves more than this horizontally in one frame skates, cm.
pub const SKATE_STEP_CM: f64 = 2.5;

/// Share of frame steps with foot skating, in `[0, 1]`: the steps `f -> f+1` in which some
/// foot point ([`foot_points`], both sides) is at or below its contact height in both frames
/// and moves more than 2.5 cm horizontally. A point's contact height at frame `f` is its
/// 20th-percentile height over the frames within 2 s of `f`, plus 2 cm (a per-point local
/// floor that needs neither the floor's height, nor the lowest frame of a noisy capture, nor a
/// level floor).
///
/// The threshold is per frame at the motion's rate (2.5 cm per frame is 65 cm/s at 26 fps);
/// compare motions at one rate. An error when a side has no foot point; `None` and a warning
/// for fewer than 2 frames or non-finite input.
pub fn foot_skating(
    motion: &PointMotion,
    warnings: &mut Vec<String>,
) -> Result<Option<f64>, MetricsError> {
    let mut feet = foot_points(motion, Side::Left)?;
    feet.extend(foot_points(motion, Side::Right)?);
    if !motion.check_frames("foot skating", 2, warnings) {
        return Ok(None);
    }
    let reach = (CONTACT_WINDOW_S * motion.fps).round().max(0.0) as usize;
    let contact: Vec<Vec<f64>> = feet
        .iter()
        .map(|&p| {
            let heights: Vec<f64> = (0..motion.frames)
                .map(|f| motion.position(f, p).y)
                .collect();
            (0..motion.frames)
                .map(|f| {
                    let mut window = heights
                        [f.saturating_sub(reach)..(f + reach + 1).min(motion.frames)]
                        .to_vec();
                    window.sort_by(f64::total_cmp);
                    percentile(&window, 0.2) + CONTACT_MARGIN_CM
                })
                .collect()
        })
        .collect();
    let skating = (0..motion.frames - 1)
        .filter(|&f| {
            feet.iter().zip(&contact).any(|(&p, h)| {
                let a = motion.position(f, p);
                let b = motion.position(f + 1, p);
                a.y <= h[f] && b.y <= h[f + 1] && (b.x - a.x).hypot(b.z - a.z) > SKATE_STEP_CM
            })
        })
        .count();
    Ok(Some(skating as f64 / (motion.frames - 1) as f64))
}

/// Linear-interpolation percentile of sorted values (numpy's default), `q` in `[0, 1]`.
fn percentile(sorted: &[f64], q: f64) -> f64 {
    let x = q * (sorted.len() - 1) as f64;
    let (i, t) = (x.floor() as usize, x - x.floor());
    if i + 1 < sorted.len() {
        sorted[i] * (1.0 - t) + sorted[i + 1] * t
    } else {
        sorted[i]
    }
}
