//! A dance-style classifier trained on real motion (issue 24): which style (waltz, rumba, ...)
//! a motion looks like, window by window.
//!
//! A motion is cut into windows of [`StyleConfig::window_s`] every [`StyleConfig::hop_s`]
//! ([`crate::features::windows`]); each window gives one feature vector ([`window_features`])
//! that does not change when the dancer stands elsewhere or faces another way (only velocities,
//! heights, relations between joints and differences of the heading enter it). A multinomial
//! logistic regression on standardised features with an L2 penalty ([`StyleClassifier::train`])
//! names a style per window. Windows in which the figure hardly moves (slower than half the
//! slowest window of the training dances) are recognised as no style at all: a still figure is
//! not dancing anything, and without the rule a held pose would land on whichever style the
//! regression's far extrapolation favours.
//!
//! Labels are passed in (this crate knows no data set); training is deterministic (full-batch
//! accelerated gradient descent from zero weights, a fixed number of steps).

use crate::error::MetricsError;
use crate::features::{FeatureConfig, SmplJoints, geometric_features, kinetic_features, windows};
use crate::motion::PointMotion;
use crate::signal::autocorrelation;
use glam::DVec3;
use serde::{Deserialize, Serialize};
use std::path::Path;

/// The `format` field of a saved classifier.
pub const FORMAT: &str = "choreo-style-classifier";
/// The version of the saved format this code reads and writes.
pub const VERSION: u32 = 1;

/// Lags of the speed autocorrelation features, seconds: 0.2 to 2.0 in steps of 0.1. They span
/// one beat to a bar and more at ballroom tempi, so a waltz's three-beat cycle and the four-beat
/// dances' two- and four-beat cycles show as peaks at different lags.
pub const AUTOCORRELATION_LAGS_S: (f64, f64, usize) = (0.2, 0.1, 19);

/// How windows are cut and the model is fitted.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct StyleConfig {
    /// Window length, seconds (4 s: more than a bar of any ballroom dance at its tempo).
    pub window_s: f64,
    /// Start-to-start step between windows, seconds.
    pub hop_s: f64,
    /// L2 penalty on the weights (standardised features), per training window.
    pub l2: f64,
    /// Gradient steps of the fit.
    pub iterations: usize,
}

impl Default for StyleConfig {
    /// 4 s windows every second; L2 0.01 and 300 steps, chosen before any accuracy was
    /// measured (the fit is convex; the penalty only keeps separable classes from unbounded
    /// weights).
    fn default() -> Self {
        StyleConfig {
            window_s: 4.0,
            hop_s: 1.0,
            l2: 0.01,
            iterations: 300,
        }
    }
}

/// Number of values in one window's feature vector.
pub fn feature_count() -> usize {
    18 * 3 + crate::features::GEOMETRIC_FEATURES + 3 + 3 + AUTOCORRELATION_LAGS_S.2
}

/// The feature vector of every window of `motion` ([`feature_count`] values each, in order):
///
/// - AIST++ kinetic features ([`kinetic_features`]) of the 18 SMPL joints
///   ([`SmplJoints`]), each as `ln(1 + x)` (energies span orders of magnitude);
/// - the 32 AIST++ geometric features ([`geometric_features`]);
/// - of the mean speed of the SMPL joints with the root's travel removed, per frame step:
///   `ln(1 + mean)`, `ln(1 + standard deviation)`, `ln(1 + 90th percentile)`;
/// - `ln(1 + root horizontal speed)` (cm/s), `ln(1 + |turning|)` (radians/s) and the standard
///   deviation of the root's height (cm);
/// - the autocorrelation of that mean speed (its mean removed, unbiased,
///   [`autocorrelation`]) at the lags of [`AUTOCORRELATION_LAGS_S`], linearly interpolated
///   between frames; 0 at lags the window is too short for, and for a still window.
///
/// Kinetic features see world velocities, whose lengths and vertical parts do not change with
/// the dancer's place or heading; everything else is relative already. An error when a SMPL
/// joint is missing; no windows for a motion with non-finite positions or fewer than 3 frames.
pub fn window_features(
    motion: &PointMotion,
    config: &StyleConfig,
) -> Result<Vec<Vec<f64>>, MetricsError> {
    let joints = SmplJoints::find(motion)?;
    let mut warnings = Vec::new();
    if !motion.check("style", &mut warnings) {
        return Ok(Vec::new());
    }
    let n = motion.point_count();
    let fps = motion.fps;
    let root = motion.root();
    let smpl: Vec<DVec3> = (0..motion.frames)
        .flat_map(|f| {
            let frame = motion.frame(f);
            joints.sources.iter().map(move |s| s.at(frame))
        })
        .collect();
    let m = joints.sources.len();
    let cut = FeatureConfig {
        window_s: config.window_s,
        hop_s: config.hop_s,
    };
    let mut out = Vec::new();
    for range in windows(motion.frames, fps, &cut, &mut warnings) {
        let (Some(kinetic), Some(geometric)) = (
            kinetic_features(&smpl[range.start * m..range.end * m], m, fps),
            geometric_features(
                &motion.positions[range.start * n..range.end * n],
                n,
                fps,
                &joints,
            ),
        ) else {
            continue;
        };
        let mut features: Vec<f64> = kinetic.iter().map(|x| x.max(0.0).ln_1p()).collect();
        features.extend(geometric);
        // Mean pose-only speed of the SMPL joints per frame step.
        let speed: Vec<f64> = (range.start..range.end - 1)
            .map(|f| {
                let (a, b) = (&smpl[f * m..(f + 1) * m], &smpl[(f + 1) * m..(f + 2) * m]);
                let travel = horizontal(motion.position(f + 1, root) - motion.position(f, root));
                a.iter()
                    .zip(b)
                    .map(|(a, b)| (*b - *a - travel).length())
                    .sum::<f64>()
                    / m as f64
                    * fps
            })
            .collect();
        let (mean, std) = mean_std(&speed);
        features.extend([mean.ln_1p(), std.ln_1p(), percentile(&speed, 0.9).ln_1p()]);
        let steps = (range.len() - 1) as f64;
        let root_speed = (range.start..range.end - 1)
            .map(|f| horizontal(motion.position(f + 1, root) - motion.position(f, root)).length())
            .sum::<f64>()
            / steps
            * fps;
        let turning = (range.start..range.end - 1)
            .map(|f| (motion.root_yaw[f + 1] - motion.root_yaw[f]).abs())
            .sum::<f64>()
            / steps
            * fps;
        let heights: Vec<f64> = range.clone().map(|f| motion.position(f, root).y).collect();
        features.extend([root_speed.ln_1p(), turning.ln_1p(), mean_std(&heights).1]);
        let (first, step, count) = AUTOCORRELATION_LAGS_S;
        let max_lag = ((first + step * (count - 1) as f64) * fps).ceil() as usize + 1;
        let r = autocorrelation(&speed, max_lag, true);
        for k in 0..count {
            let lag = (first + step * k as f64) * fps;
            let value = match &r {
                Some(r) => {
                    let i = lag.floor() as usize;
                    if i + 1 < r.len() {
                        let t = lag - i as f64;
                        (1.0 - t) * r[i] + t * r[i + 1]
                    } else {
                        0.0
                    }
                }
                None => 0.0,
            };
            features.push(value);
        }
        out.push(features);
    }
    Ok(out)
}

/// The horizontal (x, z) part of a vector.
fn horizontal(v: DVec3) -> DVec3 {
    DVec3::new(v.x, 0.0, v.z)
}

/// Mean and (population) standard deviation; zeros for an empty slice.
fn mean_std(x: &[f64]) -> (f64, f64) {
    if x.is_empty() {
        return (0.0, 0.0);
    }
    let mean = x.iter().sum::<f64>() / x.len() as f64;
    let var = x.iter().map(|v| (v - mean) * (v - mean)).sum::<f64>() / x.len() as f64;
    (mean, var.sqrt())
}

/// The `q` quantile by the nearest rank of the sorted values; 0 for an empty slice.
fn percentile(x: &[f64], q: f64) -> f64 {
    if x.is_empty() {
        return 0.0;
    }
    let mut sorted = x.to_vec();
    sorted.sort_by(f64::total_cmp);
    sorted[((q * (sorted.len() - 1) as f64).round() as usize).min(sorted.len() - 1)]
}

/// The index of the window speed feature ([`window_features`]: `ln(1 + mean speed)`).
fn speed_index() -> usize {
    18 * 3 + crate::features::GEOMETRIC_FEATURES
}

/// A trained style classifier (see the module documentation); saved as JSON.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct StyleClassifier {
    /// Always [`FORMAT`].
    pub format: String,
    /// [`VERSION`] when written by this code.
    pub version: u32,
    /// The styles, in the order of every per-style list (sorted names).
    pub styles: Vec<String>,
    /// How it was trained (and how motions are cut when classified).
    pub config: StyleConfig,
    /// Training windows per style, in [`StyleClassifier::styles`] order.
    pub training_windows: Vec<usize>,
    /// Per feature, the training windows' mean.
    pub mean: Vec<f64>,
    /// Per feature, the training windows' standard deviation (1 where it is 0).
    pub scale: Vec<f64>,
    /// Per style, one weight per standardised feature.
    pub weights: Vec<Vec<f64>>,
    /// Per style, the bias.
    pub bias: Vec<f64>,
    /// Windows whose mean pose-only speed (cm/s) is below this are recognised as no style.
    pub still_speed: f64,
}

/// How the windows of one motion were recognised.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct StyleShares {
    /// Windows classified.
    pub windows: usize,
    /// Per style (the classifier's order), the share of windows recognised as it.
    pub shares: Vec<f64>,
    /// Share of windows too still to be any style.
    pub still: f64,
}

impl StyleClassifier {
    /// Trains on real dances: `(style, motion)` pairs, every window of a motion labelled with
    /// its style. Every style counts the same (each window weighted by one over its style's
    /// windows), so that a style with more dances is not favoured.
    ///
    /// # Errors
    /// A motion lacking a SMPL joint ([`window_features`]); fewer than two styles with windows
    /// ([`MetricsError::Training`]).
    pub fn train(
        examples: &[(&str, &PointMotion)],
        config: &StyleConfig,
    ) -> Result<StyleClassifier, MetricsError> {
        let mut labelled = Vec::new();
        for (style, motion) in examples {
            labelled.push((style.to_string(), window_features(motion, config)?));
        }
        StyleClassifier::train_on_features(&labelled, config)
    }

    /// [`StyleClassifier::train`] on feature vectors already computed by [`window_features`]
    /// with the same `config`: `(style, windows)` per motion.
    pub fn train_on_features(
        labelled: &[(String, Vec<Vec<f64>>)],
        config: &StyleConfig,
    ) -> Result<StyleClassifier, MetricsError> {
        let mut styles: Vec<String> = labelled.iter().map(|(s, _)| s.clone()).collect();
        styles.sort();
        styles.dedup();
        let d = feature_count();
        let mut x = Vec::new();
        let mut y = Vec::new();
        for (style, windows) in labelled {
            let class = styles.binary_search(style).expect("listed");
            for w in windows {
                if w.len() != d {
                    return Err(MetricsError::DimensionMismatch {
                        left: w.len(),
                        right: d,
                    });
                }
                x.push(w.clone());
                y.push(class);
            }
        }
        let k = styles.len();
        let mut counts = vec![0usize; k];
        for &c in &y {
            counts[c] += 1;
        }
        if counts.iter().filter(|&&c| c > 0).count() < 2 {
            return Err(MetricsError::Training(format!(
                "a style classifier needs windows of at least two styles, got {} ({})",
                counts.iter().filter(|&&c| c > 0).count(),
                styles.join(", ")
            )));
        }
        let (mean, scale) = standardiser(&x, d);
        let z: Vec<Vec<f64>> = x
            .iter()
            .map(|row| standardise(row, &mean, &scale))
            .collect();
        let used = counts.iter().filter(|&&c| c > 0).count() as f64;
        let sample_weight: Vec<f64> = y.iter().map(|&c| 1.0 / (counts[c] as f64 * used)).collect();
        let (weights, bias) = fit_softmax(&z, &y, &sample_weight, k, config);
        let still_speed = 0.5
            * x.iter()
                .map(|row| row[speed_index()].exp_m1())
                .fold(f64::INFINITY, f64::min);
        Ok(StyleClassifier {
            format: FORMAT.into(),
            version: VERSION,
            styles,
            config: *config,
            training_windows: counts,
            mean,
            scale,
            weights,
            bias,
            still_speed,
        })
    }

    /// The index of `style` in [`StyleClassifier::styles`].
    pub fn style_index(&self, style: &str) -> Option<usize> {
        self.styles.iter().position(|s| s == style)
    }

    /// The style index of one feature vector, `None` when the window is too still.
    pub fn classify_features(&self, features: &[f64]) -> Option<usize> {
        if features[speed_index()].exp_m1() < self.still_speed {
            return None;
        }
        let z = standardise(features, &self.mean, &self.scale);
        let scores = logits(&self.weights, &self.bias, &z);
        (0..scores.len()).max_by(|&a, &b| scores[a].total_cmp(&scores[b]).then(b.cmp(&a)))
    }

    /// The recognised style of every window of `motion` (`None`: too still to be a dance).
    ///
    /// # Errors
    /// Those of [`window_features`].
    pub fn classify_windows(
        &self,
        motion: &PointMotion,
    ) -> Result<Vec<Option<usize>>, MetricsError> {
        Ok(window_features(motion, &self.config)?
            .iter()
            .map(|w| self.classify_features(w))
            .collect())
    }

    /// The share of `motion`'s windows recognised as each style; `None` when it has no window.
    ///
    /// # Errors
    /// Those of [`window_features`].
    pub fn shares(&self, motion: &PointMotion) -> Result<Option<StyleShares>, MetricsError> {
        Ok(self.shares_of(&self.classify_windows(motion)?))
    }

    /// Shares of recognised styles over classified windows; `None` for no window.
    pub fn shares_of(&self, classes: &[Option<usize>]) -> Option<StyleShares> {
        if classes.is_empty() {
            return None;
        }
        let n = classes.len() as f64;
        let mut counts = vec![0usize; self.styles.len() + 1];
        for c in classes {
            counts[c.unwrap_or(self.styles.len()).min(self.styles.len())] += 1;
        }
        let still = counts.pop().unwrap_or(0) as f64 / n;
        Some(StyleShares {
            windows: classes.len(),
            shares: counts.into_iter().map(|c| c as f64 / n).collect(),
            still,
        })
    }

    /// Writes the classifier as JSON to `path` (whole or not at all).
    pub fn save(&self, path: &Path) -> Result<(), MetricsError> {
        let text = serde_json::to_string(self).map_err(|e| MetricsError::StyleModel {
            path: path.display().to_string(),
            message: e.to_string(),
        })?;
        atomic_file::write_atomic(path, text.as_bytes()).map_err(|e| MetricsError::Io {
            path: path.display().to_string(),
            message: e.to_string(),
        })
    }

    /// Reads a classifier written by [`StyleClassifier::save`].
    pub fn load(path: &Path) -> Result<StyleClassifier, MetricsError> {
        let bytes = std::fs::read(path).map_err(|e| MetricsError::Io {
            path: path.display().to_string(),
            message: e.to_string(),
        })?;
        StyleClassifier::from_json(&bytes, path)
    }

    /// Parses and checks a saved classifier; `path` names it in errors.
    pub fn from_json(bytes: &[u8], path: &Path) -> Result<StyleClassifier, MetricsError> {
        let bad = |message: String| MetricsError::StyleModel {
            path: path.display().to_string(),
            message,
        };
        let model: StyleClassifier = serde_json::from_slice(bytes)
            .map_err(|e| bad(format!("not a style classifier: {e}")))?;
        if model.format != FORMAT {
            return Err(bad(format!(
                "format is \"{}\", expected \"{FORMAT}\"",
                model.format
            )));
        }
        if model.version != VERSION {
            return Err(bad(format!(
                "version {} is not the version {VERSION} this program reads",
                model.version
            )));
        }
        let (k, d) = (model.styles.len(), feature_count());
        let shapes_ok = k >= 2
            && model.bias.len() == k
            && model.training_windows.len() == k
            && model.weights.len() == k
            && model.weights.iter().all(|w| w.len() == d)
            && model.mean.len() == d
            && model.scale.len() == d;
        if !shapes_ok {
            return Err(bad(format!(
                "expected {d} features and at least two styles with one weight row and bias \
                 each; the sizes do not match"
            )));
        }
        let finite = model
            .weights
            .iter()
            .flatten()
            .chain(&model.bias)
            .chain(&model.mean)
            .chain(&model.scale)
            .all(|v| v.is_finite())
            && model.scale.iter().all(|&s| s > 0.0)
            && model.still_speed.is_finite()
            && model.config.window_s.is_finite()
            && model.config.window_s > 0.0
            && model.config.hop_s.is_finite()
            && model.config.hop_s > 0.0;
        if !finite {
            return Err(bad(
                "a weight, mean, scale or window length is not a finite (positive) number".into(),
            ));
        }
        Ok(model)
    }
}

/// Per feature, mean and standard deviation (1 where the deviation is 0).
fn standardiser(x: &[Vec<f64>], d: usize) -> (Vec<f64>, Vec<f64>) {
    let n = x.len().max(1) as f64;
    let mut mean = vec![0.0; d];
    for row in x {
        for (m, v) in mean.iter_mut().zip(row) {
            *m += v / n;
        }
    }
    let mut var = vec![0.0; d];
    for row in x {
        for ((s, v), m) in var.iter_mut().zip(row).zip(&mean) {
            *s += (v - m) * (v - m) / n;
        }
    }
    let scale = var
        .into_iter()
        .map(|v| if v > 1e-12 { v.sqrt() } else { 1.0 })
        .collect();
    (mean, scale)
}

fn standardise(row: &[f64], mean: &[f64], scale: &[f64]) -> Vec<f64> {
    row.iter()
        .zip(mean)
        .zip(scale)
        .map(|((v, m), s)| (v - m) / s)
        .collect()
}

fn logits(weights: &[Vec<f64>], bias: &[f64], z: &[f64]) -> Vec<f64> {
    weights
        .iter()
        .zip(bias)
        .map(|(w, b)| b + w.iter().zip(z).map(|(w, z)| w * z).sum::<f64>())
        .collect()
}

/// Softmax regression: minimises `sum_i s_i CE(softmax(W z_i + b), y_i) + l2/2 |W|^2 / n` by
/// Nesterov-accelerated gradient descent from zero, step `1 / L` with `L` bounding the
/// loss's curvature (half the largest eigenvalue of the weighted second moment of `[z, 1]`,
/// found by power iteration, plus the penalty).
fn fit_softmax(
    z: &[Vec<f64>],
    y: &[usize],
    s: &[f64],
    k: usize,
    config: &StyleConfig,
) -> (Vec<Vec<f64>>, Vec<f64>) {
    let d = z.first().map_or(0, Vec::len);
    let l2 = config.l2 / z.len().max(1) as f64;
    // Power iteration for the largest eigenvalue of sum_i s_i [z_i,1][z_i,1]^T.
    let mut v = vec![1.0; d + 1];
    let mut eigen = 1.0;
    for _ in 0..30 {
        let mut next = vec![0.0; d + 1];
        for (row, &w) in z.iter().zip(s) {
            let dot = row.iter().zip(&v).map(|(a, b)| a * b).sum::<f64>() + v[d];
            for (n, a) in next.iter_mut().zip(row) {
                *n += w * dot * a;
            }
            next[d] += w * dot;
        }
        let norm = next.iter().map(|x| x * x).sum::<f64>().sqrt();
        if norm <= 0.0 {
            break;
        }
        eigen = norm / v.iter().map(|x| x * x).sum::<f64>().sqrt();
        v = next.iter().map(|x| x / norm).collect();
    }
    let step = 1.0 / (0.5 * eigen * 1.05 + l2);
    // Parameters as one k x (d + 1) row-major matrix, the bias last in each row.
    let width = d + 1;
    let mut theta = vec![0.0; k * width];
    let mut previous = theta.clone();
    let mut look = theta.clone();
    let mut grad = theta.clone();
    let mut p = vec![0.0; k];
    let mut t = 1.0f64;
    for _ in 0..config.iterations {
        let t_next = (1.0 + (1.0 + 4.0 * t * t).sqrt()) / 2.0;
        let momentum = (t - 1.0) / t_next;
        for ((l, a), b) in look.iter_mut().zip(&theta).zip(&previous) {
            *l = a + momentum * (a - b);
        }
        grad.iter_mut().for_each(|g| *g = 0.0);
        for ((row, &label), &w) in z.iter().zip(y).zip(s) {
            for (c, q) in p.iter_mut().enumerate() {
                let th = &look[c * width..(c + 1) * width];
                *q = th[d] + dot(&th[..d], row);
            }
            let max = p.iter().cloned().fold(f64::NEG_INFINITY, f64::max);
            let mut total = 0.0;
            for q in p.iter_mut() {
                *q = (*q - max).exp();
                total += *q;
            }
            for (c, q) in p.iter().enumerate() {
                let e = w * (q / total - if c == label { 1.0 } else { 0.0 });
                let g = &mut grad[c * width..(c + 1) * width];
                for (g, a) in g.iter_mut().zip(row) {
                    *g += e * a;
                }
                g[d] += e;
            }
        }
        std::mem::swap(&mut previous, &mut theta);
        for (j, ((next, l), g)) in theta.iter_mut().zip(&look).zip(&grad).enumerate() {
            let penalty = if j % width < d { l2 * l } else { 0.0 };
            *next = l - step * (g + penalty);
        }
        t = t_next;
    }
    let bias = (0..k).map(|c| theta[c * width + d]).collect();
    let weights = (0..k)
        .map(|c| theta[c * width..c * width + d].to_vec())
        .collect();
    (weights, bias)
}

/// `sum_i a[i] b[i]` in four interleaved partial sums (which the compiler can vectorise; a
/// single running sum it cannot reorder).
fn dot(a: &[f64], b: &[f64]) -> f64 {
    let mut acc = [0.0; 4];
    let (a4, b4) = (a.chunks_exact(4), b.chunks_exact(4));
    let tail: f64 = a4
        .remainder()
        .iter()
        .zip(b4.remainder())
        .map(|(x, y)| x * y)
        .sum();
    for (x, y) in a4.zip(b4) {
        for k in 0..4 {
            acc[k] += x[k] * y[k];
        }
    }
    (acc[0] + acc[1]) + (acc[2] + acc[3]) + tail
}

/// Leave-one-motion-out evaluation: for each motion, a classifier trained on all the others
/// classifies its windows.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct LeaveOneOut {
    /// The styles, in the order of every per-style list.
    pub styles: Vec<String>,
    /// Per held-out motion: its style index and the recognised style of each window.
    pub motions: Vec<(usize, Vec<Option<usize>>)>,
}

impl LeaveOneOut {
    /// Runs it on `(style, windows)` per motion (features from [`window_features`]).
    pub fn run(
        labelled: &[(String, Vec<Vec<f64>>)],
        config: &StyleConfig,
    ) -> Result<LeaveOneOut, MetricsError> {
        let mut styles: Vec<String> = labelled.iter().map(|(s, _)| s.clone()).collect();
        styles.sort();
        styles.dedup();
        let fold = |held: usize| -> Result<(usize, Vec<Option<usize>>), MetricsError> {
            let rest: Vec<_> = labelled
                .iter()
                .enumerate()
                .filter(|&(i, _)| i != held)
                .map(|(_, l)| l.clone())
                .collect();
            let model = StyleClassifier::train_on_features(&rest, config)?;
            let (style, windows) = &labelled[held];
            let classes = windows
                .iter()
                .map(|w| {
                    model
                        .classify_features(w)
                        .and_then(|c| styles.binary_search(&model.styles[c]).ok())
                })
                .collect();
            Ok((styles.binary_search(style).expect("listed"), classes))
        };
        // The folds are independent: on every core, results in motion order.
        let held_out: Vec<usize> = (0..labelled.len()).collect();
        let motions =
            parallel::parallel_map(&held_out, parallel::default_threads(), |&held| fold(held))
                .into_iter()
                .collect::<Result<_, _>>()?;
        Ok(LeaveOneOut { styles, motions })
    }

    /// Share of all held-out windows recognised as their motion's style.
    pub fn accuracy(&self) -> f64 {
        let (right, all) = self.motions.iter().fold((0, 0), |(r, a), (s, c)| {
            (
                r + c.iter().filter(|&&x| x == Some(*s)).count(),
                a + c.len(),
            )
        });
        right as f64 / all.max(1) as f64
    }

    /// Rows: true style; columns: recognised style, then "still" (no style); shares of the
    /// true style's windows.
    pub fn confusion(&self) -> Vec<Vec<f64>> {
        let k = self.styles.len();
        let mut counts = vec![vec![0usize; k + 1]; k];
        for (s, classes) in &self.motions {
            for c in classes {
                counts[*s][c.unwrap_or(k)] += 1;
            }
        }
        counts
            .into_iter()
            .map(|row| {
                let total = row.iter().sum::<usize>().max(1) as f64;
                row.into_iter().map(|c| c as f64 / total).collect()
            })
            .collect()
    }
}
