//! Features, Fréchet distance and diversity: against a Python port of AIST++, and the
//! properties a distance must have.

use metrics::features::{
    FeatureConfig, SmplJoints, geometric_features, kinetic_features, motion_features,
};
use metrics::fid::{Gaussian, diversity, fid, fid_halves, normalise};
use metrics::linalg::{matmul, sqrtm_symmetric, symmetric_eigen};
use test_support::figures::{irregular_figure, positions_json, random, run_python};

/// Kinetic and geometric features of a 3 s window equal the Python port of AIST++'s
/// `kinetic.py` / `manual.py` (with our frame time and cm body sizes) to 1e-5 (relative for
/// the kinetic energies, absolute for the shares of frames).
#[test]
fn features_match_python_port_of_aist() {
    let fps = 26.0;
    let motion = irregular_figure(fps, 78, 3);
    let n = motion.point_count();
    let joints = SmplJoints::find(&motion).unwrap();
    let smpl: Vec<Vec<Vec<f64>>> = (0..motion.frames)
        .map(|f| {
            joints
                .sources
                .iter()
                .map(|s| s.at(motion.frame(f)).to_array().to_vec())
                .collect()
        })
        .collect();
    let input = serde_json::json!({
        "frame_time": 1.0 / fps,
        "positions": positions_json(&motion),
        "smpl": smpl,
        "scale": 100.0,
    });
    let Some(reference) = run_python("aist_features_reference.py", &input) else {
        return;
    };
    let kinetic = kinetic_features(&motion.positions, n, fps).unwrap();
    let expected = test_support::figures::floats(&reference["kinetic"]);
    assert_eq!(kinetic.len(), 3 * n);
    assert_eq!(kinetic.len(), expected.len());
    for (i, (a, b)) in kinetic.iter().zip(&expected).enumerate() {
        assert!(
            (a - b).abs() <= 1e-5 * b.abs().max(1.0),
            "kinetic {i}: {a} vs {b}"
        );
    }
    let geometric = geometric_features(&motion.positions, n, fps, &joints).unwrap();
    let expected = test_support::figures::floats(&reference["geometric"]);
    assert_eq!(geometric.len(), 32);
    assert_eq!(expected.len(), 32);
    for (i, (a, b)) in geometric.iter().zip(&expected).enumerate() {
        assert!((a - b).abs() < 1e-5, "geometric {i}: {a} vs {b}");
    }
    // Not all trivially 0 or 1: the irregular figure crosses thresholds.
    assert!(
        geometric.iter().any(|v| *v > 0.0 && *v < 1.0),
        "{geometric:?}"
    );
}

/// A realistic feature set: the windows of irregular figures.
fn feature_sets() -> (Vec<Vec<f64>>, Vec<Vec<f64>>) {
    let mut kinetic = Vec::new();
    let mut geometric = Vec::new();
    let config = FeatureConfig {
        window_s: 2.0,
        hop_s: 1.0,
    };
    for seed in 1..=12 {
        let mut warnings = Vec::new();
        let features = motion_features(
            &irregular_figure(26.0, 26 * 20, seed),
            &config,
            &mut warnings,
        )
        .unwrap();
        assert!(warnings.is_empty(), "{warnings:?}");
        kinetic.extend(features.kinetic);
        geometric.extend(features.geometric);
    }
    (kinetic, geometric)
}

/// FID of a set against itself is 0 to rounding, and grows strictly with a shift of the
/// generated set and with its scaling about the mean.
#[test]
fn fid_is_zero_on_itself_and_grows_with_shift_and_scale() {
    let (kinetic, geometric) = feature_sets();
    assert!(
        kinetic.len() > 3 * kinetic[0].len(),
        "{} windows",
        kinetic.len()
    );
    for set in [&kinetic, &geometric] {
        let mut warnings = Vec::new();
        let zero = fid(set, set, &mut warnings).unwrap().unwrap();
        assert!(zero.abs() < 1e-8, "FID with itself: {zero}");
        let d = set[0].len();
        let mean: Vec<f64> = (0..d)
            .map(|i| set.iter().map(|x| x[i]).sum::<f64>() / set.len() as f64)
            .collect();
        let mut last = zero;
        for step in 1..=5 {
            let shift = 0.05 * step as f64;
            let moved: Vec<Vec<f64>> = set
                .iter()
                .map(|x| {
                    x.iter()
                        .zip(&mean)
                        .map(|(v, m)| v + shift * m.abs().max(1e-3))
                        .collect()
                })
                .collect();
            let value = fid(set, &moved, &mut warnings).unwrap().unwrap();
            assert!(value > last, "shift {shift}: {value} <= {last}");
            last = value;
        }
        let mut last = zero;
        for step in 1..=5 {
            let scale = 1.0 + 0.2 * step as f64;
            let scaled: Vec<Vec<f64>> = set
                .iter()
                .map(|x| {
                    x.iter()
                        .zip(&mean)
                        .map(|(v, m)| m + scale * (v - m))
                        .collect()
                })
                .collect();
            let value = fid(set, &scaled, &mut warnings).unwrap().unwrap();
            assert!(value > last, "scale {scale}: {value} <= {last}");
            last = value;
        }
    }
}

/// The Fréchet distance of two Gaussians with commuting covariances has the closed form
/// `|dmu|^2 + sum (sqrt(a_i) - sqrt(b_i))^2` on diagonal covariances.
#[test]
fn frechet_distance_matches_closed_form_on_diagonal_covariances() {
    let a = Gaussian {
        mean: vec![0.0, 1.0, 2.0],
        cov: vec![4.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 9.0],
    };
    let b = Gaussian {
        mean: vec![1.0, 1.0, 0.0],
        cov: vec![1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 16.0],
    };
    let expected = 1.0 + 4.0 + (2.0f64 - 1.0).powi(2) + 0.0 + (3.0f64 - 4.0).powi(2);
    let value = metrics::fid::frechet_distance(&a, &b).unwrap();
    assert!((value - expected).abs() < 1e-12, "{value} vs {expected}");
}

/// `sqrtm(A)^2 = A` on the covariances of the realistic feature sets (normalised, as FID uses
/// them) and on a random well-conditioned matrix; eigenvectors are orthonormal.
#[test]
fn sqrtm_squares_back_to_the_covariance() {
    let (kinetic, geometric) = feature_sets();
    let mut state = 5u64;
    let n = 40;
    let x: Vec<f64> = (0..n * n).map(|_| random(&mut state) - 0.5).collect();
    let mut random_spd = vec![0.0; n * n];
    for i in 0..n {
        for j in 0..n {
            random_spd[i * n + j] = (0..n).map(|k| x[i * n + k] * x[j * n + k]).sum::<f64>()
                + if i == j { 0.1 } else { 0.0 };
        }
    }
    let mut matrices = vec![(n, random_spd)];
    for set in [kinetic, geometric] {
        let normalised = normalise(&set, &[]).unwrap();
        let g = Gaussian::fit(&normalised.real).unwrap().unwrap();
        matrices.push((g.dim(), g.cov));
    }
    for (d, a) in matrices {
        let root = sqrtm_symmetric(&a, d);
        let square = matmul(&root, &root, d);
        let scale = a.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        let error = square
            .iter()
            .zip(&a)
            .fold(0.0f64, |m, (s, v)| m.max((s - v).abs()));
        assert!(
            error < 1e-10 * scale,
            "dim {d}: |sqrtm(A)^2 - A| = {error} (scale {scale})"
        );
        let (_, v) = symmetric_eigen(&a, d);
        let vtv = matmul(
            &(0..d * d)
                .map(|ij| v[(ij % d) * d + ij / d])
                .collect::<Vec<_>>(),
            &v,
            d,
        );
        for i in 0..d {
            for j in 0..d {
                let expected = if i == j { 1.0 } else { 0.0 };
                assert!((vtv[i * d + j] - expected).abs() < 1e-10);
            }
        }
    }
}

/// Diversity is the mean pairwise distance (3-4-5 triangle), and FID of halves is defined
/// and small for halves drawn alike, larger for halves that differ.
#[test]
fn diversity_and_halves() {
    let mut warnings = Vec::new();
    let set = vec![vec![0.0, 0.0], vec![3.0, 0.0], vec![0.0, 4.0]];
    let value = diversity(&set, &mut warnings).unwrap().unwrap();
    assert!((value - 4.0).abs() < 1e-12, "{value}");
    let (kinetic, _) = feature_sets();
    let alike = fid_halves(&kinetic, &mut warnings).unwrap().unwrap();
    let mut different = kinetic.clone();
    let half = different.len() / 2;
    for x in &mut different[half..] {
        for v in x.iter_mut() {
            *v *= 1.5;
        }
    }
    let apart = fid_halves(&different, &mut warnings).unwrap().unwrap();
    assert!(alike > 0.0 && apart > alike, "alike {alike}, apart {apart}");
}

/// A dimension constant over the real set is left out with a warning instead of swamping
/// FID (Bailando's `std + 1e-10` would make it 1e20).
#[test]
fn constant_real_dimension_is_left_out() {
    let (kinetic, _) = feature_sets();
    let with_constant = |set: &[Vec<f64>], value: f64| -> Vec<Vec<f64>> {
        set.iter()
            .map(|x| {
                let mut x = x.clone();
                x.push(value);
                x
            })
            .collect()
    };
    let real = with_constant(&kinetic[..100], 0.0);
    let generated = with_constant(&kinetic[100..], 1.0);
    let mut warnings = Vec::new();
    let value = fid(&real, &generated, &mut warnings).unwrap().unwrap();
    let plain = fid(&kinetic[..100], &kinetic[100..], &mut Vec::new())
        .unwrap()
        .unwrap();
    assert!((value - plain).abs() < 1e-9, "{value} vs {plain}");
    assert!(
        warnings.iter().any(|w| w.contains("constant")),
        "{warnings:?}"
    );
    let normalised = normalise(&real, &generated).unwrap();
    assert_eq!(normalised.dropped, [kinetic[0].len()]);
}
