//! The quaternion targets the network learns, in a canonical form that music can predict.
//!
//! Two things in the raw quaternion features are not a function of the music, and a regressor
//! trained with mean squared error averages them into meaningless near-zero outputs:
//!
//! - **The sign.** `q` and `-q` are the same rotation. The features are sign-continuous over
//!   time, but a glitch or a turn through 180° leaves the rest of a sequence on the other
//!   hemisphere, so on the Dance-with-Melody data 10-80 % of the frames of the neck, the upper
//!   legs and the feet had `w < 0` although those joints never rotate 180° from the rest pose.
//!   Every target is therefore put on the rest pose's hemisphere (`w >= 0`), which is
//!   continuous for any rotation of less than 180°.
//! - **The heading.** Which way the dancer faces in the room (the root's rotation about the
//!   vertical) drifts through whole turns and says nothing about the music. The root's target
//!   is its rotation with the heading removed: the tilt of the hips, `q = heading(Y) * tilt`.
//!   Generated dances therefore face one way and do not turn on the spot.

use rotations::DQuat;

/// Puts quaternion targets `[frames, joints, 4]` (`x, y, z, w`) in canonical form in place:
/// every quaternion with `w >= 0` and, when `first_is_root` (joint 0 is the skeleton's root,
/// whose rotation is in world axes), the root's heading about +Y removed.
pub fn canonicalise_targets(targets: &mut [f32], joints: usize, first_is_root: bool) {
    for frame in targets.chunks_exact_mut(4 * joints) {
        for (joint, q) in frame.chunks_exact_mut(4).enumerate() {
            let mut rotation = DQuat::from_xyzw(q[0].into(), q[1].into(), q[2].into(), q[3].into());
            if joint == 0 && first_is_root {
                rotation = without_heading(rotation);
            }
            if rotation.w < 0.0 {
                rotation = -rotation;
            }
            q.copy_from_slice(&rotation.to_array().map(|v| v as f32));
        }
    }
}

/// The tilt `t` of a world rotation `q = h * t`, where `h` is a rotation about +Y (the
/// heading) and `t` has no component about +Y (swing-twist decomposition, twist about the
/// world vertical applied last).
pub fn without_heading(q: DQuat) -> DQuat {
    let twist_norm = (q.w * q.w + q.y * q.y).sqrt();
    if twist_norm < 1e-9 {
        // Upside down: the heading is undefined, and any choice is as good as another.
        return q;
    }
    let heading = DQuat::from_xyzw(0.0, q.y / twist_norm, 0.0, q.w / twist_norm);
    (heading.inverse() * q).normalize()
}

#[cfg(test)]
mod tests {
    use super::*;
    use rotations::geodesic_angle;

    #[test]
    fn heading_is_removed_and_tilt_kept() {
        let tilt = DQuat::from_rotation_x(0.3) * DQuat::from_rotation_z(-0.2);
        for heading in [-3.0, -1.0, 0.0, 0.5, 2.9] {
            let q = DQuat::from_rotation_y(heading) * tilt;
            let t = without_heading(q);
            // The tilt has no vertical component and recomposes q with a pure heading.
            assert!(t.y.abs() < 1e-12, "y = {}", t.y);
            let h = q * t.inverse();
            assert!(h.x.abs() < 1e-12 && h.z.abs() < 1e-12);
            // The tilt is the same whatever the heading was.
            let t0 = without_heading(tilt);
            assert!(geodesic_angle(t, t0) < 1e-9, "heading {heading}");
        }
    }

    #[test]
    fn canonical_targets_are_on_the_rest_hemisphere_and_same_rotations() {
        let root = DQuat::from_rotation_y(2.5) * DQuat::from_rotation_x(0.1);
        let neck = -DQuat::from_rotation_z(0.4); // the same rotation, other sign
        let mut targets: Vec<f32> = [root, neck]
            .iter()
            .flat_map(|q| q.to_array().map(|v| v as f32))
            .collect();
        canonicalise_targets(&mut targets, 2, true);
        let q = |i: usize| {
            DQuat::from_xyzw(
                targets[i].into(),
                targets[i + 1].into(),
                targets[i + 2].into(),
                targets[i + 3].into(),
            )
        };
        assert!(targets[3] >= 0.0 && targets[7] >= 0.0);
        assert!(geodesic_angle(q(0), DQuat::from_rotation_x(0.1)) < 1e-6);
        assert!(geodesic_angle(q(4), neck) < 1e-6);
    }
}
