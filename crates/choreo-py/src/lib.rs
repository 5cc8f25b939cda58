//! The compiled core of the Python package `choreo` (`choreo._choreo`): a thin binding that
//! converts numpy arrays and Python paths into the types of the Rust crates (`bvh`,
//! `audio_features`, `choreo_model`, `dataset`, `render`) and their errors into Python exceptions. No logic of its
//! own lives here; the pure-Python part of the package (`python/choreo`) re-exports it.
//!
//! Long calls release the GIL, and a panic in the core becomes a `choreo.ChoreoError`.
#![warn(missing_docs)]

mod arrays;
mod audio;
mod dance;
mod datasets;
mod direction;
mod errors;
mod evaluation;
mod json;
mod live;
mod model;
mod motion;
mod player;
mod rhythm;
mod staging;
mod training;

use pyo3::prelude::*;

/// Panics with `message`: lets the tests check that a panic in the core becomes an exception.
#[pyfunction]
fn _panic_for_tests(py: Python<'_>, message: String) -> PyResult<()> {
    errors::detached_infallible::<()>(py, move || panic!("{message}"))
}

/// The compiled core of `choreo`; import `choreo`, not this module.
#[pymodule]
fn _choreo(module: &Bound<'_, PyModule>) -> PyResult<()> {
    module.add("__version__", env!("CARGO_PKG_VERSION"))?;
    module.add_class::<motion::Motion>()?;
    module.add_function(wrap_pyfunction!(motion::read_bvh, module)?)?;
    module.add_function(wrap_pyfunction!(audio::load_audio, module)?)?;
    module.add_function(wrap_pyfunction!(audio::audio_features, module)?)?;
    module.add_function(wrap_pyfunction!(audio::time_stretch, module)?)?;
    module.add_function(wrap_pyfunction!(audio::beat_track, module)?)?;
    module.add_function(wrap_pyfunction!(rhythm::rhythm, module)?)?;
    module.add_class::<model::Model>()?;
    module.add_function(wrap_pyfunction!(dance::dance, module)?)?;
    module.add_class::<live::LiveDance>()?;
    module.add_function(wrap_pyfunction!(live::live, module)?)?;
    module.add_function(wrap_pyfunction!(training::_train, module)?)?;
    module.add_function(wrap_pyfunction!(training::_train_choreography, module)?)?;
    module.add_function(wrap_pyfunction!(training::_training_method, module)?)?;
    module.add_function(wrap_pyfunction!(evaluation::evaluate, module)?)?;
    module.add_function(wrap_pyfunction!(
        datasets::import_dance_with_melody,
        module
    )?)?;
    module.add_function(wrap_pyfunction!(datasets::import_bvh_pairs, module)?)?;
    module.add_function(wrap_pyfunction!(_panic_for_tests, module)?)?;
    Ok(())
}
