//! Errors between two arrays of joint rotations, as the thesis scores its network: MSE and SSE
//! of the quaternion features (`(x, y, z, w)` per joint per frame, flat) and the mean geodesic
//! joint-angle error.

use rotations::{DQuat, geodesic_angle};

/// Sum of squared differences.
pub fn sse(prediction: &[f32], target: &[f32]) -> f64 {
    prediction
        .iter()
        .zip(target)
        .map(|(&p, &t)| (f64::from(p) - f64::from(t)).powi(2))
        .sum()
}

/// Mean squared difference per value.
pub fn mse(prediction: &[f32], target: &[f32]) -> f64 {
    sse(prediction, target) / prediction.len().max(1) as f64
}

/// Mean, over frames and joints, of the angle in degrees between predicted and target
/// rotations (`(x, y, z, w)` quaternions; both are normalised first, signs do not matter).
pub fn mean_angle_error_degrees(prediction: &[f32], target: &[f32]) -> f64 {
    let quat = |c: &[f32]| DQuat::from_xyzw(c[0].into(), c[1].into(), c[2].into(), c[3].into());
    let (total, count) = prediction
        .chunks_exact(4)
        .zip(target.chunks_exact(4))
        .fold((0.0, 0usize), |(sum, n), (p, t)| {
            (sum + geodesic_angle(quat(p), quat(t)).to_degrees(), n + 1)
        });
    total / count.max(1) as f64
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn squared_errors_and_angles_of_known_rotations() {
        assert_eq!(sse(&[1.0, 2.0], &[0.0, 0.0]), 5.0);
        assert_eq!(mse(&[1.0, 2.0], &[0.0, 0.0]), 2.5);
        assert_eq!(mse(&[], &[]), 0.0);
        // A quarter turn about z against the identity, and q against -q (the same rotation).
        let h = std::f32::consts::FRAC_1_SQRT_2;
        let angle = mean_angle_error_degrees(&[0.0, 0.0, h, h], &[0.0, 0.0, 0.0, 1.0]);
        assert!((angle - 90.0).abs() < 1e-4, "{angle}");
        assert!(mean_angle_error_degrees(&[0.0, 0.0, 0.0, -1.0], &[0.0, 0.0, 0.0, 1.0]) < 1e-6);
    }
}
