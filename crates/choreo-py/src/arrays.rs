//! Array-likes in, `numpy.ndarray` out.
//!
//! An input is anything `numpy.asarray` takes (lists, arrays of any real dtype, strided views);
//! it becomes a C-contiguous `float32` array, copied only when it is not one already. Its shape
//! is checked here so that a wrong one is a `ValueError` that says what was expected, not a
//! failure deep in the core.

use numpy::{PyArrayDyn, PyArrayMethods, PyReadonlyArrayDyn};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;

/// One axis of an expected shape: its name in messages and its length, if fixed.
#[derive(Debug, Clone, Copy)]
pub struct Axis {
    /// How a message names the axis (`"frames"`).
    pub name: &'static str,
    /// The required length, `None` for any.
    pub len: Option<usize>,
}

impl Axis {
    /// An axis of any length.
    pub const fn any(name: &'static str) -> Axis {
        Axis { name, len: None }
    }

    /// An axis of exactly `len` entries.
    pub const fn exactly(name: &'static str, len: usize) -> Axis {
        Axis {
            name,
            len: Some(len),
        }
    }
}

/// numpy dtype kinds that convert to `float32` without surprises: floats, signed and unsigned
/// integers. Complex (the imaginary part would be dropped), bool, strings and objects are
/// refused.
const REAL_KINDS: [&str; 3] = ["f", "i", "u"];

/// `value` as a C-contiguous `float32` array whose shape matches `shape`; `argument` names it
/// in error messages.
///
/// # Errors
/// `ValueError` for a dtype that is not real numbers or for a wrong number of axes or axis
/// length (and numpy's own error for what is not an array at all).
pub fn float32_array<'py>(
    value: &Bound<'py, PyAny>,
    argument: &str,
    shape: &[Axis],
) -> PyResult<PyReadonlyArrayDyn<'py, f32>> {
    let numpy = value.py().import("numpy")?;
    let array = numpy.call_method1("asarray", (value,))?;
    let dtype = array.getattr("dtype")?;
    let kind: String = dtype.getattr("kind")?.extract()?;
    if !REAL_KINDS.contains(&kind.as_str()) {
        return Err(PyValueError::new_err(format!(
            "{argument}: expected real numbers (a float or integer array), got dtype {}",
            dtype.str()?
        )));
    }
    // Checked before the conversion: `ascontiguousarray` turns a 0-d array into a 1-d one.
    let found: Vec<usize> = array.getattr("shape")?.extract()?;
    check_shape(argument, &found, shape)?;
    let contiguous = numpy.call_method1("ascontiguousarray", (array, "float32"))?;
    Ok(contiguous.cast_into::<PyArrayDyn<f32>>()?.readonly())
}

fn check_shape(argument: &str, found: &[usize], expected: &[Axis]) -> PyResult<()> {
    let matches = found.len() == expected.len()
        && found
            .iter()
            .zip(expected)
            .all(|(&len, axis)| axis.len.is_none_or(|wanted| wanted == len));
    if matches {
        return Ok(());
    }
    let wanted: Vec<String> = expected
        .iter()
        .map(|axis| match axis.len {
            Some(len) if axis.name.is_empty() => len.to_string(),
            Some(len) => format!("{}={len}", axis.name),
            None => axis.name.to_string(),
        })
        .collect();
    Err(PyValueError::new_err(format!(
        "{argument}: expected an array of shape ({}), got shape {}",
        wanted.join(", ") + if expected.len() == 1 { "," } else { "" },
        shape_text(found)
    )))
}

/// `(3, 4)`, `(5,)`, `()` like numpy prints shapes.
fn shape_text(shape: &[usize]) -> String {
    let parts: Vec<String> = shape.iter().map(usize::to_string).collect();
    match parts.len() {
        1 => format!("({},)", parts[0]),
        _ => format!("({})", parts.join(", ")),
    }
}

/// A new array of `shape` holding `values` (row-major).
pub fn new_array<'py, T: numpy::Element>(
    py: Python<'py>,
    values: Vec<T>,
    shape: &[usize],
) -> PyResult<Bound<'py, PyArrayDyn<T>>> {
    use numpy::{IntoPyArray, ndarray::ArrayD, ndarray::IxDyn};
    let array = ArrayD::from_shape_vec(IxDyn(shape), values)
        .map_err(|error| PyValueError::new_err(format!("internal shape error: {error}")))?;
    Ok(array.into_pyarray(py))
}
