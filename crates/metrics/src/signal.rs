//! One-dimensional signal tools with the exact semantics of the scipy functions that the
//! reference implementations call, and the speed curve every timing metric reads.

use crate::motion::PointMotion;

/// `scipy.ndimage.gaussian_filter1d(x, sigma)` with its defaults: `mode='reflect'`
/// (`d c b a | a b c d | d c b a`, repeated for lines shorter than the kernel),
/// `truncate=4.0`, so the kernel radius is `int(4 * sigma + 0.5)` and its weights are
/// `exp(-x^2 / (2 sigma^2))` normalised to sum 1. A `sigma` that is not positive returns `x`.
pub fn gaussian_filter1d(x: &[f64], sigma: f64) -> Vec<f64> {
    let n = x.len();
    if n == 0 || sigma.is_nan() || sigma <= 0.0 || !sigma.is_finite() {
        return x.to_vec();
    }
    let radius = (4.0 * sigma + 0.5) as usize;
    let mut weights: Vec<f64> = (0..=2 * radius)
        .map(|k| {
            let d = k as f64 - radius as f64;
            (-0.5 / (sigma * sigma) * d * d).exp()
        })
        .collect();
    let total: f64 = weights.iter().sum();
    for w in &mut weights {
        *w /= total;
    }
    let period = 2 * n as i64;
    let reflect = |i: i64| -> usize {
        let m = i.rem_euclid(period);
        (if m >= n as i64 { period - 1 - m } else { m }) as usize
    };
    (0..n as i64)
        .map(|i| {
            weights
                .iter()
                .enumerate()
                .map(|(k, w)| w * x[reflect(i + k as i64 - radius as i64)])
                .sum()
        })
        .collect()
}

/// `scipy.signal.argrelextrema(x, np.less, order=order)[0]`: the indices `i` with
/// `x[i] < x[j]` for every `j` within `order` of `i`, where out-of-range `j` is clipped to the
/// ends (`mode='clip'`), so the first and last samples are never minima. NaN is never less.
pub fn argrelmin(x: &[f64], order: usize) -> Vec<usize> {
    let n = x.len();
    if n == 0 {
        return Vec::new();
    }
    let order = order.max(1);
    (0..n)
        .filter(|&i| {
            (1..=order).all(|s| {
                let plus = (i + s).min(n - 1);
                let minus = i.saturating_sub(s);
                x[i] < x[plus] && x[i] < x[minus]
            })
        })
        .collect()
}

/// Mean speed of the points between frames (cm/s): `v[f] = mean_p |p[f+1] - p[f]| * fps`,
/// `frames - 1` values (none for fewer than 2 frames).
pub fn mean_speed(motion: &PointMotion) -> Vec<f64> {
    let n = motion.point_count();
    if motion.frames < 2 || n == 0 || motion.positions.len() != motion.frames * n {
        return Vec::new();
    }
    (0..motion.frames - 1)
        .map(|f| {
            let a = motion.frame(f);
            let b = motion.frame(f + 1);
            a.iter()
                .zip(b)
                .map(|(a, b)| (*b - *a).length())
                .sum::<f64>()
                / n as f64
                * motion.fps
        })
        .collect()
}

/// Autocorrelation of `x` minus its mean, normalised by the lag-0 value, for lags
/// `0..=max_lag` (clipped to `len - 1`).
///
/// `unbiased = false`: `r[k] = sum_i x[i] x[i+k] / sum_i x[i]^2` (the usual estimate, which
/// tapers towards long lags); `unbiased = true`: each sum is divided by its number of terms
/// first, `r[k] = (sum_i x[i] x[i+k] / (n - k)) / (sum_i x[i]^2 / n)`. `None` when `x` is
/// constant or shorter than 2.
pub fn autocorrelation(x: &[f64], max_lag: usize, unbiased: bool) -> Option<Vec<f64>> {
    let n = x.len();
    if n < 2 {
        return None;
    }
    let mean = x.iter().sum::<f64>() / n as f64;
    let c: Vec<f64> = x.iter().map(|v| v - mean).collect();
    let energy: f64 = c.iter().map(|v| v * v).sum();
    if !energy.is_finite() || energy <= 1e-12 * n as f64 * (1.0 + mean * mean) {
        return None;
    }
    let max_lag = max_lag.min(n - 1);
    Some(
        (0..=max_lag)
            .map(|k| {
                let s: f64 = c[..n - k].iter().zip(&c[k..]).map(|(a, b)| a * b).sum();
                if unbiased {
                    (s / (n - k) as f64) / (energy / n as f64)
                } else {
                    s / energy
                }
            })
            .collect(),
    )
}

/// The arithmetic mean, `None` for an empty slice.
pub(crate) fn mean(x: impl IntoIterator<Item = f64>) -> Option<f64> {
    let (mut sum, mut count) = (0.0, 0usize);
    for v in x {
        sum += v;
        count += 1;
    }
    (count > 0).then(|| sum / count as f64)
}

/// `Some(x)` when `x` is finite, else `None` and a warning.
pub(crate) fn finite(metric: &str, x: f64, warnings: &mut Vec<String>) -> Option<f64> {
    if x.is_finite() {
        Some(x)
    } else {
        warnings.push(format!("{metric}: the result is not finite ({x})"));
        None
    }
}
