//! The direction arguments of `Model.generate` (`style`, `energy`, `force`), as the
//! generator's [`Direction`]: the same names and levels as `choreo dance`'s options.

use choreo_model::Direction;
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;

/// `energy`: a number from 0 to 1, or `"low"`, `"normal"`, `"high"` (0.2, 0.5, 0.8). The
/// range itself is the generator's check (its error names the option).
fn energy_of(energy: &Bound<'_, PyAny>) -> PyResult<f64> {
    if let Ok(name) = energy.extract::<String>() {
        return match name.as_str() {
            "low" => Ok(0.2),
            "normal" => Ok(0.5),
            "high" => Ok(0.8),
            other => Err(PyValueError::new_err(format!(
                "energy: {other:?} is neither a number from 0 to 1 nor 'low', 'normal' or 'high'"
            ))),
        };
    }
    energy.extract::<f64>().map_err(|_| {
        PyValueError::new_err(format!(
            "energy: expected a number from 0 to 1 or 'low', 'normal', 'high', got {}",
            energy
                .get_type()
                .name()
                .map_or_else(|_| "?".to_string(), |n| n.to_string())
        ))
    })
}

/// The direction of `style` (`None` or `"auto"`: the generator's own choice), `energy` and
/// `force`.
pub(crate) fn direction(
    style: Option<String>,
    energy: Option<&Bound<'_, PyAny>>,
    force: bool,
) -> PyResult<Direction> {
    if force && style.as_deref().is_none_or(|s| s == "auto") {
        return Err(PyValueError::new_err(
            "force: needs a style (force dances an asked style of another metre than the song's)",
        ));
    }
    Ok(Direction {
        style: style.filter(|s| s != "auto"),
        force_style: force,
        energy: energy.map(energy_of).transpose()?,
        ..Direction::default()
    })
}
