//! Fréchet distance between feature sets (FID_k, FID_g) and diversity (Div_k, Div_g), as
//! Bailando's `utils/metrics_new.py` (`quantized_metrics`, `normalize`, `calc_fid`,
//! `calculate_avg_distance`).

use crate::error::MetricsError;
use crate::linalg::{matmul, sqrtm_symmetric};

/// A set of feature vectors of one length.
pub type FeatureSet = Vec<Vec<f64>>;

/// Mean and (sample, `n - 1`) covariance of a set of vectors, as `np.mean(axis=0)` and
/// `np.cov(rowvar=False)`.
#[derive(Debug, Clone, PartialEq)]
pub struct Gaussian {
    /// The mean vector.
    pub mean: Vec<f64>,
    /// The covariance, `dim * dim` row-major.
    pub cov: Vec<f64>,
}

impl Gaussian {
    /// Dimension of the vectors.
    pub fn dim(&self) -> usize {
        self.mean.len()
    }

    /// The Gaussian fit of `set` (at least 2 vectors of one length).
    pub fn fit(set: &[Vec<f64>]) -> Result<Option<Gaussian>, MetricsError> {
        let d = check_dims(set)?;
        let n = set.len();
        if n < 2 {
            return Ok(None);
        }
        let mut mean = vec![0.0; d];
        for x in set {
            for (m, v) in mean.iter_mut().zip(x) {
                *m += v;
            }
        }
        for m in &mut mean {
            *m /= n as f64;
        }
        let mut cov = vec![0.0; d * d];
        for x in set {
            for i in 0..d {
                let di = x[i] - mean[i];
                for j in i..d {
                    cov[i * d + j] += di * (x[j] - mean[j]);
                }
            }
        }
        for i in 0..d {
            for j in i..d {
                cov[i * d + j] /= (n - 1) as f64;
                cov[j * d + i] = cov[i * d + j];
            }
        }
        Ok(Some(Gaussian { mean, cov }))
    }
}

fn check_dims(set: &[Vec<f64>]) -> Result<usize, MetricsError> {
    let d = set.first().map_or(0, Vec::len);
    for x in set {
        if x.len() != d {
            return Err(MetricsError::DimensionMismatch {
                left: d,
                right: x.len(),
            });
        }
    }
    Ok(d)
}

/// Two feature sets standardised with the real set's statistics ([`normalise`]).
#[derive(Debug, Clone, PartialEq)]
pub struct Normalised {
    /// The real set, standardised.
    pub real: FeatureSet,
    /// The generated set, standardised with the real set's mean and deviation.
    pub generated: FeatureSet,
    /// The dimensions left out because they are constant over the real set.
    pub dropped: Vec<usize>,
}

/// Bailando's `normalize(real, generated)`: both sets standardised with the real set's
/// per-dimension mean and population standard deviation, `(x - mean) / (std + 1e-10)`.
///
/// Adaptation: a dimension that is constant over the real set (standard deviation at most
/// `1e-9 * max(1, |mean|)`, e.g. a pose relation that never holds in the real dances) is left
/// out (listed in [`Normalised::dropped`]): Bailando would divide the generated set's
/// deviation there by `1e-10`, and that one dimension would swamp every distance.
pub fn normalise(real: &[Vec<f64>], generated: &[Vec<f64>]) -> Result<Normalised, MetricsError> {
    let d = check_dims(real)?;
    let dg = check_dims(generated)?;
    if !real.is_empty() && !generated.is_empty() && d != dg {
        return Err(MetricsError::DimensionMismatch { left: d, right: dg });
    }
    let n = real.len().max(1) as f64;
    let mean: Vec<f64> = (0..d)
        .map(|i| real.iter().map(|x| x[i]).sum::<f64>() / n)
        .collect();
    let std: Vec<f64> = (0..d)
        .map(|i| (real.iter().map(|x| (x[i] - mean[i]).powi(2)).sum::<f64>() / n).sqrt())
        .collect();
    let (kept, dropped): (Vec<usize>, Vec<usize>) =
        (0..d).partition(|&i| std[i] > 1e-9 * mean[i].abs().max(1.0));
    let apply = |set: &[Vec<f64>]| -> FeatureSet {
        set.iter()
            .map(|x| {
                kept.iter()
                    .map(|&i| (x[i] - mean[i]) / (std[i] + 1e-10))
                    .collect()
            })
            .collect()
    };
    Ok(Normalised {
        real: apply(real),
        generated: apply(generated),
        dropped,
    })
}

fn warn_dropped(metric: &str, dropped: &[usize], warnings: &mut Vec<String>) {
    if !dropped.is_empty() {
        warnings.push(format!(
            "{metric}: feature dimensions {dropped:?} are constant over the real set and left out"
        ));
    }
}

/// The Fréchet distance between two Gaussians:
/// `|mu1 - mu2|^2 + tr(S1) + tr(S2) - 2 tr(sqrtm(S1 S2))`, with
/// `tr(sqrtm(S1 S2)) = tr(sqrtm(S1^(1/2) S2 S1^(1/2)))` (the same eigenvalues, on a symmetric
/// matrix, so no complex square root as in scipy's `sqrtm`). Clamped at 0 against rounding.
pub fn frechet_distance(a: &Gaussian, b: &Gaussian) -> Result<f64, MetricsError> {
    let d = a.dim();
    if b.dim() != d {
        return Err(MetricsError::DimensionMismatch {
            left: d,
            right: b.dim(),
        });
    }
    let diff: f64 = a
        .mean
        .iter()
        .zip(&b.mean)
        .map(|(x, y)| (x - y).powi(2))
        .sum();
    let trace = |m: &[f64]| (0..d).map(|i| m[i * d + i]).sum::<f64>();
    let root_a = sqrtm_symmetric(&a.cov, d);
    let middle = matmul(&matmul(&root_a, &b.cov, d), &root_a, d);
    let tr_covmean = trace(&sqrtm_symmetric(&middle, d));
    Ok((diff + trace(&a.cov) + trace(&b.cov) - 2.0 * tr_covmean).max(0.0))
}

/// FID between a real and a generated feature set, as Bailando's `quantized_metrics`: both
/// normalised with the real set's statistics ([`normalise`], which leaves out dimensions
/// constant over the real set, with a warning), then the Fréchet distance of
/// their Gaussian fits.
///
/// `None` and a warning when a set has fewer than 2 vectors, or a non-finite value; a warning
/// when a set has no more vectors than dimensions (its covariance is then singular, and the
/// distance is less stable).
pub fn fid(
    real: &[Vec<f64>],
    generated: &[Vec<f64>],
    warnings: &mut Vec<String>,
) -> Result<Option<f64>, MetricsError> {
    let (dr, dg) = (check_dims(real)?, check_dims(generated)?);
    if !real.is_empty() && !generated.is_empty() && dr != dg {
        return Err(MetricsError::DimensionMismatch {
            left: dr,
            right: dg,
        });
    }
    if real.len() < 2 || generated.len() < 2 {
        warnings.push(format!(
            "FID: needs at least 2 feature vectors per set ({} real, {} generated)",
            real.len(),
            generated.len()
        ));
        return Ok(None);
    }
    if real
        .iter()
        .chain(generated)
        .flatten()
        .any(|v| !v.is_finite())
    {
        warnings.push("FID: a feature is not finite".into());
        return Ok(None);
    }
    let Normalised {
        real,
        generated,
        dropped,
    } = normalise(real, generated)?;
    warn_dropped("FID", &dropped, warnings);
    let d = real[0].len();
    if d == 0 {
        warnings.push("FID: no feature varies over the real set".into());
        return Ok(None);
    }
    if real.len() <= d || generated.len() <= d {
        warnings.push(format!(
            "FID: {} real and {} generated vectors of {d} dimensions: the covariance is \
             singular",
            real.len(),
            generated.len()
        ));
    }
    let (Some(a), Some(b)) = (Gaussian::fit(&real)?, Gaussian::fit(&generated)?) else {
        return Ok(None);
    };
    let distance = frechet_distance(&a, &b)?;
    Ok(crate::signal::finite("FID", distance, warnings))
}

/// FID between the first and the second half of one set (in the given order; order it by
/// motion so that windows of one dance stay in one half), both normalised with the whole set's
/// statistics (constant dimensions left out, as [`normalise`]): the FID that two samples of real dance have, the scale of "as good as real".
/// An odd set leaves its last vector out.
pub fn fid_halves(
    set: &[Vec<f64>],
    warnings: &mut Vec<String>,
) -> Result<Option<f64>, MetricsError> {
    let half = set.len() / 2;
    if half < 2 {
        warnings.push(format!(
            "FID of halves: needs at least 4 feature vectors, {} given",
            set.len()
        ));
        return Ok(None);
    }
    if set.iter().flatten().any(|v| !v.is_finite()) {
        warnings.push("FID of halves: a feature is not finite".into());
        return Ok(None);
    }
    let Normalised {
        real: whole,
        dropped,
        ..
    } = normalise(set, &[])?;
    warn_dropped("FID of halves", &dropped, warnings);
    let (Some(a), Some(b)) = (
        Gaussian::fit(&whole[..half])?,
        Gaussian::fit(&whole[half..2 * half])?,
    ) else {
        return Ok(None);
    };
    Ok(crate::signal::finite(
        "FID of halves",
        frechet_distance(&a, &b)?,
        warnings,
    ))
}

/// Diversity of a set, Bailando's `calculate_avg_distance`: the mean Euclidean distance over
/// all pairs `i < j`. Call it on normalised features ([`normalise`]: [`Normalised::real`] for
/// Div of the real set, [`Normalised::generated`] for the generated one, as
/// `quantized_metrics`).
///
/// `None` and a warning for fewer than 2 vectors or a non-finite value.
pub fn diversity(
    set: &[Vec<f64>],
    warnings: &mut Vec<String>,
) -> Result<Option<f64>, MetricsError> {
    check_dims(set)?;
    let n = set.len();
    if n < 2 {
        warnings.push(format!(
            "diversity: needs at least 2 feature vectors, {n} given"
        ));
        return Ok(None);
    }
    let mut total = 0.0;
    for i in 0..n {
        for j in i + 1..n {
            total += set[i]
                .iter()
                .zip(&set[j])
                .map(|(a, b)| (a - b).powi(2))
                .sum::<f64>()
                .sqrt();
        }
    }
    let pairs = (n * (n - 1) / 2) as f64;
    Ok(crate::signal::finite("diversity", total / pairs, warnings))
}
