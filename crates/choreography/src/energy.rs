//! Dancing with an asked energy (issue 24, `--energy`): calmer or livelier units, and shorter
//! or longer travel.
//!
//! Each unit's liveliness is its mean point speed (pose only, the first value of its motion
//! descriptor), on a log scale standardised over the units of the library danced from. The
//! search adds `ENERGY_GAIN * (2 * energy - 1)` times that score to every unit: 0.5 adds
//! nothing (the default dance), 0 favours the calmest units, 1 the liveliest. The root's
//! displacement is scaled by `TRAVEL_RANGE ^ (2 * energy - 1)`: a lively dance covers more
//! floor, a calm one less.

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
/// 13 %, short of the 15 % asked), at a jerk of 0.92x the real dancers'.
pub const AMPLITUDE_RANGE: f64 = 1.3;

/// The standard deviation, in seconds, of the Gaussian that gives a joint's slow course.
pub const COURSE_S: f64 = 0.5;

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
pub(crate) fn energised(library: &Library, energy: f64) -> Library {
    let tilt = 2.0 * energy - 1.0;
    let mut out = library.clone();
    out.unit_bias = liveliness(library)
        .into_iter()
        .map(|z| ENERGY_GAIN * tilt * z)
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

/// Per unit, its log mean point speed standardised over `library`'s units (0 for all when
/// they do not differ).
pub(crate) fn liveliness(library: &Library) -> Vec<f64> {
    let speeds: Vec<f64> = library
        .units
        .iter()
        .map(|u| f64::from(u.motion[0]).max(1e-6).ln())
        .collect();
    let n = speeds.len().max(1) as f64;
    let mean = speeds.iter().sum::<f64>() / n;
    let sd = (speeds.iter().map(|s| (s - mean).powi(2)).sum::<f64>() / n).sqrt();
    if sd.is_nan() || sd <= 1e-9 {
        return vec![0.0; speeds.len()];
    }
    speeds.iter().map(|s| (s - mean) / sd).collect()
}

/// The rendered frames of a dance of `energy` (rotating joints per frame, joint 0 the root):
/// every joint, the root's rotation too, moved `AMPLITUDE_RANGE ^ (2 * energy - 1)` times as far from its
/// slow course (a Gaussian of [`COURSE_S`] over the frames at `fps`). Nothing changes at 0.5.
pub(crate) fn enlarge(rotations: &mut [Vec<DQuat>], energy: f64, fps: f64) {
    let factor = AMPLITUDE_RANGE.powf(2.0 * energy - 1.0);
    if factor == 1.0 || rotations.len() < 3 {
        return;
    }
    let mut course = rotations.to_vec();
    let mut roots = vec![rotations::DVec3::ZERO; rotations.len()];
    crate::synth::smooth(&mut course, &mut roots, COURSE_S * fps);
    for (frame, slow) in rotations.iter_mut().zip(&course) {
        for (q, base) in frame.iter_mut().zip(slow) {
            let away = base.inverse() * *q;
            let away = if away.w < 0.0 { -away } else { away };
            let (axis, angle) = away.to_axis_angle();
            *q = (*base * DQuat::from_axis_angle(axis, angle * factor)).normalize();
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A joint swinging 0.3 rad about a held bend of 0.5 rad, twice a second, at 26 fps.
    fn swinging() -> Vec<Vec<DQuat>> {
        (0..260)
            .map(|f| {
                let t = f as f64 / 26.0;
                let angle = 0.5 + 0.3 * (2.0 * std::f64::consts::PI * 2.0 * t).sin();
                vec![DQuat::IDENTITY, DQuat::from_rotation_x(angle)]
            })
            .collect()
    }

    fn swing_of(frames: &[Vec<DQuat>]) -> (f64, f64) {
        // Away from the reflected ends, where the course bends.
        let angles: Vec<f64> = frames[60..200]
            .iter()
            .map(|f| 2.0 * f[1].x.atan2(f[1].w))
            .collect();
        let max = angles.iter().copied().fold(f64::MIN, f64::max);
        let min = angles.iter().copied().fold(f64::MAX, f64::min);
        ((max - min) / 2.0, (max + min) / 2.0)
    }

    #[test]
    fn energy_scales_the_swing_about_the_held_pose() {
        let mut lively = swinging();
        enlarge(&mut lively, 1.0, 26.0);
        let (swing, centre) = swing_of(&lively);
        assert!((swing - 0.3 * AMPLITUDE_RANGE).abs() < 0.01, "{swing}");
        assert!((centre - 0.5).abs() < 0.01, "{centre}");
        let mut calm = swinging();
        enlarge(&mut calm, 0.0, 26.0);
        let (swing, _) = swing_of(&calm);
        assert!((swing - 0.3 / AMPLITUDE_RANGE).abs() < 0.01, "{swing}");
        let mut default = swinging();
        enlarge(&mut default, 0.5, 26.0);
        assert_eq!(default, swinging());
    }

    #[test]
    fn an_energy_is_a_number_from_zero_to_one() {
        assert!(check(Some(0.0)).is_ok() && check(Some(1.0)).is_ok() && check(None).is_ok());
        assert!(check(Some(1.01)).is_err() && check(Some(f64::NAN)).is_err());
    }
}
