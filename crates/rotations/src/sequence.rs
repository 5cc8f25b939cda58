//! Operations on sequences of rotations: sign continuity, interpolation, distance.

use glam::DQuat;

/// Flips quaternion signs in place so that neighbours always have a non-negative dot product.
///
/// `q` and `-q` are the same rotation; a learned regressor sees the sign, so a sequence that
/// flips hemisphere from one frame to the next would teach it a jump that is not in the motion.
/// The first quaternion keeps its sign.
pub fn make_hemisphere_continuous(quaternions: &mut [DQuat]) {
    for i in 1..quaternions.len() {
        if quaternions[i].dot(quaternions[i - 1]) < 0.0 {
            quaternions[i] = -quaternions[i];
        }
    }
}

/// Spherical linear interpolation along the shorter arc: `t = 0` gives `a`, `t = 1` gives `b`
/// (or `-b`, the same rotation, when that is nearer to `a`).
pub fn slerp(a: DQuat, b: DQuat, t: f64) -> DQuat {
    let b = if a.dot(b) < 0.0 { -b } else { b };
    let cos_theta = a.dot(b).min(1.0);
    if cos_theta > 1.0 - 1e-12 {
        // The arc is too short for the sine formula; linear interpolation is exact to rounding.
        return (a * (1.0 - t) + b * t).normalize();
    }
    let theta = cos_theta.acos();
    let sin_theta = theta.sin();
    let wa = ((1.0 - t) * theta).sin() / sin_theta;
    let wb = (t * theta).sin() / sin_theta;
    (a * wa + b * wb).normalize()
}

/// The angle in radians, in `[0, π]`, of the rotation that takes `a` to `b`.
pub fn geodesic_angle(a: DQuat, b: DQuat) -> f64 {
    let dot = a.normalize().dot(b.normalize()).abs().min(1.0);
    2.0 * dot.acos()
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::DVec3;
    use std::f64::consts::PI;

    #[test]
    fn slerp_halfway_about_one_axis_is_half_the_angle() {
        let a = DQuat::IDENTITY;
        let b = DQuat::from_axis_angle(DVec3::Y, 1.2);
        let mid = slerp(a, b, 0.5);
        assert!(geodesic_angle(mid, DQuat::from_axis_angle(DVec3::Y, 0.6)) < 1e-12);
    }

    #[test]
    fn slerp_takes_the_short_way_when_signs_differ() {
        let a = DQuat::from_axis_angle(DVec3::Z, 0.1);
        let b = -DQuat::from_axis_angle(DVec3::Z, 0.3);
        let mid = slerp(a, b, 0.5);
        assert!(geodesic_angle(mid, DQuat::from_axis_angle(DVec3::Z, 0.2)) < 1e-12);
    }

    #[test]
    fn geodesic_angle_of_half_turn_is_pi() {
        let q = DQuat::from_axis_angle(DVec3::X, PI);
        assert!((geodesic_angle(DQuat::IDENTITY, q) - PI).abs() < 1e-9);
    }

    #[test]
    fn continuity_flips_only_what_is_needed() {
        let q = DQuat::from_axis_angle(DVec3::X, 0.5);
        let mut seq = vec![q, -q, -q, q];
        make_hemisphere_continuous(&mut seq);
        for pair in seq.windows(2) {
            assert!(pair[0].dot(pair[1]) > 0.99);
        }
        assert_eq!(seq[0], q);
    }
}
