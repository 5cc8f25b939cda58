//! `choreo.import_dance_with_melody`: the Dance-with-Melody points as a BVH data set.

use std::path::PathBuf;

use choreo_model::dataset::dance_with_melody::{ImportOptions, import};
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::errors::detached;

/// Import the Dance-with-Melody data (Tang et al. 2018) as a BVH data set.
///
/// Each sequence's 23 points per frame (25 fps, cm) become joint rotations of one shared
/// 17-joint skeleton (ZXY Euler order, bone lengths the means over all sequences) by inverse
/// kinematics, written as ``<name>.bvh``; ``dataset.toml`` pairs each with its original song
/// (``audio_offset_s = start_position / 25``) and a fixed split: one sequence of each style
/// with two or more goes to ``val``, four in all. The same as
/// ``choreo dataset import dance-with-melody SOURCE DESTINATION``.
///
/// Parameters
/// ----------
/// source : str or os.PathLike
///     The folder of ``DANCE_<style>_<n>/`` sequences (``audio.mp3``, ``config.json``,
///     ``skeletons.json``).
/// destination : str or os.PathLike
///     The data set folder to write (created if missing).
///
/// Returns
/// -------
/// sequences : list of dict
///     One per sequence, sorted by style and number: ``name``, ``style``, ``frames`` (at 25
///     fps) and ``split`` (``'train'`` or ``'val'``).
///
/// Raises
/// ------
/// DatasetFileNotFoundError
///     If ``source`` or a file of a sequence does not exist.
/// DatasetError
///     If a sequence is malformed.
#[pyfunction]
pub fn import_dance_with_melody<'py>(
    py: Python<'py>,
    source: PathBuf,
    destination: PathBuf,
) -> PyResult<Vec<Bound<'py, PyDict>>> {
    let qualities = detached(py, || {
        import(&source, &destination, &ImportOptions::default(), |_| {})
    })?;
    qualities
        .into_iter()
        .map(|quality| {
            let row = PyDict::new(py);
            row.set_item("name", quality.name)?;
            row.set_item("style", quality.style)?;
            row.set_item("frames", quality.frames)?;
            row.set_item("split", quality.split.name())?;
            Ok(row)
        })
        .collect()
}
