//! Tempo following: the dominant period of the motion against the music's beat period, and the
//! time scale between two dances.

use crate::motion::PointMotion;
use crate::signal::{autocorrelation, finite, mean_speed};

/// Shortest period looked for, seconds.
pub const MIN_PERIOD_S: f64 = 0.3;
/// Longest period looked for, seconds.
pub const MAX_PERIOD_S: f64 = 4.0;
/// Longest lag compared by [`time_scale`], seconds.
pub const MAX_SCALE_LAG_S: f64 = 6.0;

/// The dominant period (seconds) of a speed curve sampled at `fps`: the lag of the highest
/// local maximum (`r[k] > r[k-1]`, `r[k] >= r[k+1]`) of its autocorrelation (the usual biased
/// estimate of [`autocorrelation`]) with lag in `[min_s, max_s]`, every peak's lag and height
/// refined by the parabola through it and its neighbours. `None` when there is no such peak (a still figure, a
/// curve too short).
pub fn dominant_period_of(speed: &[f64], fps: f64, min_s: f64, max_s: f64) -> Option<f64> {
    if !fps.is_finite() || fps <= 0.0 || speed.iter().any(|v| !v.is_finite()) {
        return None;
    }
    let lo = ((min_s * fps).ceil() as usize).max(1);
    let hi = (max_s * fps).floor() as usize;
    let r = autocorrelation(speed, hi + 1, false)?;
    // Each local maximum refined by the parabola through it and its neighbours; the highest
    // refined peak wins (comparing raw samples would favour whichever multiple of the period
    // happens to fall closest to a whole number of frames).
    let mut best: Option<(f64, f64)> = None;
    for k in lo..=hi.min(r.len().saturating_sub(2)) {
        if !(r[k] > r[k - 1] && r[k] >= r[k + 1]) {
            continue;
        }
        let (a, b, c) = (r[k - 1], r[k], r[k + 1]);
        let curvature = a - 2.0 * b + c;
        let (shift, height) = if curvature < 0.0 {
            let shift = (0.5 * (a - c) / curvature).clamp(-0.5, 0.5);
            (shift, b - 0.25 * (a - c) * shift)
        } else {
            (0.0, b)
        };
        if best.is_none_or(|(_, h)| height > h) {
            best = Some((k as f64 + shift, height));
        }
    }
    let (lag, _) = best?;
    Some(lag / fps)
}

/// The dominant period of a motion's mean joint speed, pose only ([`PointMotion::pose_only`]),
/// between 0.3 and 4 s ([`dominant_period_of`]). `None` and a warning when there is none.
pub fn dominant_period(motion: &PointMotion, warnings: &mut Vec<String>) -> Option<f64> {
    if !motion.check_frames("dominant period", 3, warnings) {
        return None;
    }
    let speed = mean_speed(&motion.pose_only());
    let period = dominant_period_of(&speed, motion.fps, MIN_PERIOD_S, MAX_PERIOD_S);
    if period.is_none() {
        warnings.push(format!(
            "dominant period: the joint speed has no autocorrelation peak between \
             {MIN_PERIOD_S} and {MAX_PERIOD_S} s"
        ));
    }
    period
}

/// How the motion's dominant period relates to the music's beat period.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct TempoFollowing {
    /// The dominant period of the motion, seconds ([`dominant_period`]).
    pub period_s: f64,
    /// `period_s / beat_period_s`: 1 = one movement cycle per beat, 4 = one per 4/4 bar.
    pub ratio: f64,
    /// `|ratio - max(round(ratio), 1)|`: 0 when the motion cycles over a whole number of
    /// beats.
    pub distance_to_whole: f64,
}

/// [`dominant_period`] against `beat_period_s` (e.g. [`crate::beats::beat_period`] of the
/// music beats). `None` and a warning when either is missing.
pub fn tempo_following(
    motion: &PointMotion,
    beat_period_s: Option<f64>,
    warnings: &mut Vec<String>,
) -> Option<TempoFollowing> {
    let period_s = dominant_period(motion, warnings)?;
    tempo_from_periods(period_s, beat_period_s, warnings)
}

/// [`TempoFollowing`] of a known motion period against `beat_period_s`; `None` and a warning
/// without a (positive, finite) beat period.
pub fn tempo_from_periods(
    period_s: f64,
    beat_period_s: Option<f64>,
    warnings: &mut Vec<String>,
) -> Option<TempoFollowing> {
    let Some(beat) = beat_period_s.filter(|b| b.is_finite() && *b > 0.0) else {
        warnings.push("tempo following: no beat period (fewer than 2 music beats)".into());
        return None;
    };
    let ratio = finite("tempo ratio", period_s / beat, warnings)?;
    Some(TempoFollowing {
        period_s,
        ratio,
        distance_to_whole: (ratio - ratio.round().max(1.0)).abs(),
    })
}

/// The time scale `s` from motion `a` to motion `b`: the factor for which `b` looks most like
/// `a` slowed down by `s` (`b(t) ~ a(t / s)`; `s < 1`: `b` is faster). A dance of a song
/// stretched to rate `r` should have `s = 1 / r` against the dance of the original.
///
/// Formulation: `A`, `B` = autocorrelations of the pose-only mean joint speeds (unbiased, so
/// that long lags are not tapered differently for motions of different lengths). Over the lags
/// `L` of `b`'s frames in `[0.3 s, L_max]`, `L_max = min(6 s, duration_b / 2, duration_a / 4)`
/// (so that `a`'s lag `L / s` stays within half its length for every `s`), `s` maximises the
/// Pearson correlation of `B(L)` with `A(L / s)` (`A` linearly interpolated), over a grid of
/// 1401 log-spaced `s` in `[0.5, 2]` (steps of 0.1 %), refined by a parabola through the best
/// grid point. Comparing whole autocorrelations, not single peaks, keeps the estimate from
/// jumping between multiples of the beat.
///
/// `None` and a warning when a motion is too short (`L_max < 1 s`), still, or not finite.
pub fn time_scale(a: &PointMotion, b: &PointMotion, warnings: &mut Vec<String>) -> Option<f64> {
    if !a.check_frames("time scale", 3, warnings) || !b.check_frames("time scale", 3, warnings) {
        return None;
    }
    let max_lag_s = MAX_SCALE_LAG_S
        .min(0.5 * b.duration())
        .min(0.25 * a.duration());
    if max_lag_s < 1.0 {
        warnings.push(format!(
            "time scale: motions of {:.1} s and {:.1} s are too short (needs lags up to 1 s)",
            a.duration(),
            b.duration()
        ));
        return None;
    }
    let speed_a = mean_speed(&a.pose_only());
    let speed_b = mean_speed(&b.pose_only());
    let max_a = (max_lag_s / 0.5 * a.fps).ceil() as usize + 1;
    let (Some(acf_a), Some(acf_b)) = (
        autocorrelation(&speed_a, max_a, true),
        autocorrelation(&speed_b, (max_lag_s * b.fps).floor() as usize, true),
    ) else {
        warnings.push("time scale: a motion's joint speed is constant".into());
        return None;
    };
    let lags: Vec<usize> = ((MIN_PERIOD_S * b.fps).ceil() as usize..acf_b.len()).collect();
    let at_a = |lag_s: f64| -> Option<f64> {
        let x = lag_s * a.fps;
        let i = x.floor() as usize;
        (i + 1 < acf_a.len()).then(|| acf_a[i] + (x - i as f64) * (acf_a[i + 1] - acf_a[i]))
    };
    let score = |s: f64| -> f64 {
        let pairs: Vec<(f64, f64)> = lags
            .iter()
            .filter_map(|&k| at_a(k as f64 / b.fps / s).map(|y| (acf_b[k], y)))
            .collect();
        pearson(&pairs)
    };
    const STEPS: usize = 1400;
    let grid: Vec<f64> = (0..=STEPS)
        .map(|i| 0.5 * 4f64.powf(i as f64 / STEPS as f64))
        .collect();
    let scores: Vec<f64> = grid.iter().map(|&s| score(s)).collect();
    let (best, _) = scores
        .iter()
        .enumerate()
        .filter(|(_, v)| v.is_finite())
        .max_by(|x, y| x.1.total_cmp(y.1))?;
    let mut log_s = grid[best].ln();
    if best > 0 && best < STEPS {
        let (l, m, r) = (scores[best - 1], scores[best], scores[best + 1]);
        let curvature = l - 2.0 * m + r;
        if curvature < 0.0 {
            let step = (grid[1] / grid[0]).ln();
            log_s += (0.5 * (l - r) / curvature).clamp(-0.5, 0.5) * step;
        }
    }
    finite("time scale", log_s.exp(), warnings)
}

fn pearson(pairs: &[(f64, f64)]) -> f64 {
    let n = pairs.len() as f64;
    if pairs.len() < 3 {
        return f64::NAN;
    }
    let mx = pairs.iter().map(|p| p.0).sum::<f64>() / n;
    let my = pairs.iter().map(|p| p.1).sum::<f64>() / n;
    let (mut sxy, mut sxx, mut syy) = (0.0, 0.0, 0.0);
    for &(x, y) in pairs {
        sxy += (x - mx) * (y - my);
        sxx += (x - mx) * (x - mx);
        syy += (y - my) * (y - my);
    }
    sxy / (sxx * syy).sqrt()
}
