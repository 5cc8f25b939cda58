//! Python values and Rust `serde` values through JSON: the model's configuration and reports
//! are small, and JSON maps them onto dicts, lists, floats and `None` without surprises.

use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use serde::Serialize;

/// `value` as Python objects (dicts, lists, numbers, strings, `None`).
pub fn to_python<'py>(py: Python<'py>, value: &impl Serialize) -> PyResult<Bound<'py, PyAny>> {
    let text = serde_json::to_string(value)
        .map_err(|error| PyValueError::new_err(format!("internal JSON error: {error}")))?;
    py.import("json")?.call_method1("loads", (text,))
}

/// A Python dict (of dicts, lists, numbers, strings, `None`) as a JSON value; `argument`
/// names it in errors.
pub fn from_python(value: &Bound<'_, PyAny>, argument: &str) -> PyResult<serde_json::Value> {
    let text: String = value
        .py()
        .import("json")?
        .call_method1("dumps", (value,))
        .map_err(|error| PyValueError::new_err(format!("{argument}: {error}")))?
        .extract()?;
    serde_json::from_str(&text)
        .map_err(|error| PyValueError::new_err(format!("{argument}: {error}")))
}
