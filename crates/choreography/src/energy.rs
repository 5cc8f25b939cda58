//! Dancing with an asked energy (issue 24, `--energy`): calmer or livelier units, and shorter
//! or longer travel.
//!
//! Each unit's liveliness is its mean point speed (pose only, the first value of its motion
//! descriptor), on a log scale standardised over the units of the library danced from. The
//! search adds `ENERGY_GAIN * (2 * energy - 1)` times that score to every unit: 0.5 adds
//! nothing (the default dance), 0 favours the calmest units, 1 the liveliest. The root's
//! displacement is scaled by `TRAVEL_RANGE ^ (2 * energy - 1)`: a lively dance covers more
//! floor, a calm one less.

use crate::error::{ChoreographyError, Result};
use crate::library::Library;

/// The search score, per standard deviation of log unit speed, at energy 0 or 1 (half of it
/// at 0.2 or 0.8 is 0.6 of it). Chosen on the training songs (see the crate's
/// `examples/energy_sweep.rs`), never on the validation ones.
pub const ENERGY_GAIN: f64 = 2.0;

/// The factor on the root's travel at energy 1 (its inverse at 0).
pub const TRAVEL_RANGE: f64 = 1.25;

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
    if !(sd > 1e-9) {
        return vec![0.0; speeds.len()];
    }
    speeds.iter().map(|s| (s - mean) / sd).collect()
}
