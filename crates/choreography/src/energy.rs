//! Dancing with an asked energy (issue 24, `--energy`): calmer or livelier units, and shorter
//! or longer travel.
//!
//! Each unit's liveliness is its mean point speed (pose only, the first value of its motion
//! descriptor), on a log scale standardised over the units of its style in the library. The
//! search adds `ENERGY_GAIN * (2 * energy - 1)` times that score to every unit: 0.5 adds
//! nothing (the default dance), 0 favours the calmest units, 1 the liveliest. The root's
//! displacement is scaled by `TRAVEL_RANGE ^ (2 * energy - 1)`: a lively dance covers more
//! floor, a calm one less. Without an asked style, the dance keeps the style the song's
//! default dance takes ([`OTHER_STYLE_COST`]), so that an energy changes how that dance is
//! danced, not which dance it is. With the built-in library this changes little (energy 0.8 on
//! 8 training songs: 0.85-0.87 of the windows in the song's style without it, 0.87 with it),
//! but the liveliest units are mostly one style's: on a library rebuilt with each dance stood
//! on the floor (issue 23), a lively DANCE_C_2 turned from cha-cha into the one tango dance's
//! units (0 % of its windows recognised as cha-cha, jerk 1.96x the real dancer's).

use rotations::DQuat;

use crate::error::{ChoreographyError, Result};
use crate::library::Library;

/// The search score, per standard deviation of log unit speed, at energy 0 or 1 (0.6 of it
/// at 0.2 or 0.8). Chosen on 8 training songs (W_1, W_3, W_10, C_2, C_4, R_2, R_3, T_5;
/// choreo-model's `examples/directed.rs`), never on the validation ones: the speed rises
/// from 0.5 to 0.8 by 10 % at 1.0, 12 % at 2.0 and 14 % at 12.0 from the units alone (the
/// beam finds few lively units that join), so the gain stays moderate and
/// [`AMPLITUDE_RANGE`] does the rest.
pub const ENERGY_GAIN: f64 = 2.0;

/// The factor on the root's travel at energy 1 (its inverse at 0).
pub const TRAVEL_RANGE: f64 = 1.25;

/// The factor on every joint's movement about its slow course at energy 1 (its inverse at 0):
/// what units alone cannot give. The beam search only finds so many lively units that join
/// (fast ones end in fast poses, which few others start from), so past the default the
/// movement itself is enlarged: each joint's rotation away from its course over a bar
/// ([`COURSE_S`]) is scaled, the poses held and the course danced kept. 1.3 with the gain of
/// 2.0 raised the mean joint speed of the 8 training songs from 0.5 to 0.8 by 19 % (1.15:
/// 13 %, short of the 15 % asked), at a jerk of 0.92x the real dancers'. With only the swing
/// below [`SWING_S`] scaled and the default's style kept, the same songs gained 19-22 % at
/// 0.88-0.90x (seeds 0-2).
pub const AMPLITUDE_RANGE: f64 = 1.3;

/// The standard deviation, in seconds, of the Gaussian that gives a joint's slow course.
pub const COURSE_S: f64 = 0.5;

/// The standard deviation, in seconds, of the light Gaussian whose course is the swing that
/// [`enlarge`] scales: 0.05 s passes half of a 4 Hz movement (its response is
/// `exp(-(2 pi f sigma)^2 / 2)`), so the capture's jitter above it, which the third
/// difference of jerk weighs most, is not enlarged with the dance.
pub const SWING_S: f64 = 0.05;

/// The search cost of a unit of another style than the one the song's default dance takes,
/// when a dance of another energy keeps that style (no style asked): far above any music
/// match or energy score, so another style is danced only where none of the kept one joins.
pub const OTHER_STYLE_COST: f64 = 1000.0;

/// An energy is a number from 0 to 1.
pub(crate) fn check(energy: Option<f64>) -> Result<()> {
    match energy {
        Some(e) if !(e.is_finite() && (0.0..=1.0).contains(&e)) => Err(ChoreographyError::Option {
            name: "energy",
            value: e.to_string(),
            expected: "a number from 0 (calm) to 1 (lively); 0.5 is the default dance",
        }),
        _ => Ok(()),
    }
}

/// `library` as a dance of `energy` draws on it: every unit's search bias set, the travel of
/// clips, units and the floor area scaled.
/// With `keep_style`, the units of every other style also get [`OTHER_STYLE_COST`].
pub(crate) fn energised(library: &Library, energy: f64, keep_style: Option<&str>) -> Library {
    let tilt = 2.0 * energy - 1.0;
    let mut out = library.clone();
    out.unit_bias = liveliness(library)
        .into_iter()
        .zip(&library.units)
        .map(|(z, unit)| {
            let style = library.clips[unit.clip].style.as_deref();
            let other = keep_style.is_some_and(|keep| style != Some(keep));
            ENERGY_GAIN * tilt * z - if other { OTHER_STYLE_COST } else { 0.0 }
        })
        .collect();
    let scale = TRAVEL_RANGE.powf(tilt);
    if scale != 1.0 {
        for clip in &mut out.clips {
            for p in &mut clip.root {
                p.x *= scale;
                p.z *= scale;
            }
        }
        for unit in &mut out.units {
            unit.displacement = unit.displacement.map(|d| d * scale);
        }
        out.floor.min = out.floor.min.map(|v| v * scale);
        out.floor.max = out.floor.max.map(|v| v * scale);
    }
    out
}

/// Per unit, its log mean point speed standardised over the units of its own style in
/// `library` (0 where they do not differ): a unit is lively or calm for its style (a tango
/// unit is livelier than most rumba ones), so that within a style, as [`energised`] keeps it,
/// the score spans that style's own range. Units of clips without a style (an older library)
/// are one group.
pub(crate) fn liveliness(library: &Library) -> Vec<f64> {
    let style_of = |unit: &crate::units::Unit| library.clips[unit.clip].style.as_deref();
    let speeds: Vec<f64> = library
        .units
        .iter()
        .map(|u| f64::from(u.motion[0]).max(1e-6).ln())
        .collect();
    let mut scores = vec![0.0; speeds.len()];
    let mut styles: Vec<Option<&str>> = library.units.iter().map(style_of).collect();
    styles.sort();
    styles.dedup();
    for style in styles {
        let members: Vec<usize> = (0..speeds.len())
            .filter(|&u| style_of(&library.units[u]) == style)
            .collect();
        let n = members.len() as f64;
        let mean = members.iter().map(|&u| speeds[u]).sum::<f64>() / n;
        let sd = (members
            .iter()
            .map(|&u| (speeds[u] - mean).powi(2))
            .sum::<f64>()
            / n)
            .sqrt();
        if sd.is_finite() && sd > 1e-9 {
            for u in members {
                scores[u] = (speeds[u] - mean) / sd;
            }
        }
    }
    scores
}

/// The rendered frames of a dance of `energy` (rotating joints per frame, joint 0 the root):
/// every joint's slow swing, the root's rotation too, moved `AMPLITUDE_RANGE ^ (2 * energy - 1)`
/// times as far from its course (a Gaussian of [`COURSE_S`] over the frames at `fps`), and
/// what is faster than the swing (the frame's difference to a Gaussian of [`SWING_S`]: the
/// capture's jitter) kept as it was. Nothing changes at 0.5.
pub(crate) fn enlarge(rotations: &mut [Vec<DQuat>], energy: f64, fps: f64) {
    let factor = AMPLITUDE_RANGE.powf(2.0 * energy - 1.0);
    if factor == 1.0 || rotations.len() < 3 {
        return;
    }
    let mut roots = vec![rotations::DVec3::ZERO; rotations.len()];
    let mut course = rotations.to_vec();
    crate::motion::smooth(&mut course, &mut roots, COURSE_S * fps);
    let mut swing = rotations.to_vec();
    crate::motion::smooth(&mut swing, &mut roots, SWING_S * fps);
    for (frame, (slow, swung)) in rotations.iter_mut().zip(course.iter().zip(&swing)) {
        for (q, (base, smooth)) in frame.iter_mut().zip(slow.iter().zip(swung)) {
            let away = base.inverse() * *smooth;
            let away = if away.w < 0.0 { -away } else { away };
            let (axis, angle) = away.to_axis_angle();
            let jitter = smooth.inverse() * *q;
            *q = (*base * DQuat::from_axis_angle(axis, angle * factor) * jitter).normalize();
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const FPS: f64 = 26.0;

    /// A joint swinging 0.3 rad about a held bend of 0.5 rad once a second, plus `jitter` rad
    /// alternating in sign every frame (13 Hz, a capture's noise), at 26 fps.
    fn swinging(jitter: f64) -> Vec<Vec<DQuat>> {
        (0..260)
            .map(|f| {
                let t = f as f64 / FPS;
                let noise = if f % 2 == 0 { jitter } else { -jitter };
                let angle = 0.5 + 0.3 * (2.0 * std::f64::consts::PI * t).sin() + noise;
                vec![DQuat::IDENTITY, DQuat::from_rotation_x(angle)]
            })
            .collect()
    }

    /// The joint's angle in each frame away from the reflected ends, where the course bends.
    fn angles(frames: &[Vec<DQuat>]) -> Vec<f64> {
        frames[60..200]
            .iter()
            .map(|f| 2.0 * f[1].x.atan2(f[1].w))
            .collect()
    }

    /// Half the range of `angles` and its middle.
    fn swing_of(angles: &[f64]) -> (f64, f64) {
        let max = angles.iter().copied().fold(f64::MIN, f64::max);
        let min = angles.iter().copied().fold(f64::MAX, f64::min);
        ((max - min) / 2.0, (max + min) / 2.0)
    }

    /// The share of a movement at `hz` that the Gaussian of [`SWING_S`] passes, the part
    /// [`enlarge`] scales (the course of [`COURSE_S`] passes none of 1 Hz).
    fn passed(hz: f64) -> f64 {
        (-0.5 * (2.0 * std::f64::consts::PI * hz * SWING_S).powi(2)).exp()
    }

    #[test]
    fn energy_scales_the_swing_about_the_held_pose() {
        for (energy, factor) in [(1.0, AMPLITUDE_RANGE), (0.0, 1.0 / AMPLITUDE_RANGE)] {
            let mut frames = swinging(0.0);
            enlarge(&mut frames, energy, FPS);
            let (swing, centre) = swing_of(&angles(&frames));
            let expected = 0.3 * (1.0 + (factor - 1.0) * passed(1.0));
            assert!((swing - expected).abs() < 0.005, "{energy}: {swing}");
            assert!((centre - 0.5).abs() < 0.01, "{energy}: {centre}");
        }
        // The scaled swing is most of it: at energy 1, over 1.25x (1.3x asked).
        let mut lively = swinging(0.0);
        enlarge(&mut lively, 1.0, FPS);
        assert!(swing_of(&angles(&lively)).0 > 0.3 * 1.25);
        let mut default = swinging(0.02);
        enlarge(&mut default, 0.5, FPS);
        assert_eq!(default, swinging(0.02));
    }

    #[test]
    fn energy_does_not_enlarge_the_jitter() {
        // The same swing with and without 0.02 rad of frame-to-frame jitter, both enlarged:
        // their difference is the jitter, which stays 0.02 rad (scaled with the swing it
        // would be 0.026).
        let (mut clean, mut noisy) = (swinging(0.0), swinging(0.02));
        enlarge(&mut clean, 1.0, FPS);
        enlarge(&mut noisy, 1.0, FPS);
        let jitter: Vec<f64> = angles(&noisy)
            .iter()
            .zip(angles(&clean))
            .map(|(n, c)| (n - c).abs())
            .collect();
        let (low, high) = jitter
            .iter()
            .fold((f64::MAX, f64::MIN), |(lo, hi), &j| (lo.min(j), hi.max(j)));
        assert!(low > 0.019 && high < 0.021, "jitter {low}..{high} rad");
    }

    #[test]
    fn an_energy_is_a_number_from_zero_to_one() {
        assert!(check(Some(0.0)).is_ok() && check(Some(1.0)).is_ok() && check(None).is_ok());
        assert!(check(Some(1.01)).is_err() && check(Some(f64::NAN)).is_err());
    }
}
