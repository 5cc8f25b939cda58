//! `choreo.import_dance_with_melody` and `choreo.import_bvh_pairs`: the Dance-with-Melody
//! points, or a folder of BVH + song pairs of any skeleton, as a BVH data set.

use std::collections::BTreeMap;
use std::path::PathBuf;

use choreo_model::dataset::bvh_pairs::{self, BvhImportOptions};
use choreo_model::dataset::dance_with_melody::{ImportOptions, import};
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::errors::detached;
use crate::motion::skeleton_of;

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

/// Import a folder of ``NAME.bvh`` + ``NAME.{wav,flac,ogg,mp3}`` pairs of any skeleton and
/// frame rate as a BVH data set that :func:`train` learns from.
///
/// Each motion is resampled to ``fps`` and retargeted onto ``skeleton`` (default: the built-in
/// model's, whose characters a library trained on the data set shares), joints matched by the
/// built-in name table (Mixamo, CMU, Rigify, SMPL, Bandai-Namco, choreo) and ``map``;
/// ``dataset.toml`` pairs each with its song. An optional ``NAME.toml`` beside a pair sets
/// ``style``, ``audio_offset_s`` and ``split``. Everything is checked before anything is
/// written. The same as ``choreo dataset import bvh SOURCE DESTINATION [--fps F] [--map M]
/// [--skeleton S]``.
///
/// Parameters
/// ----------
/// source : str or os.PathLike
///     The folder of pairs.
/// destination : str or os.PathLike
///     The data set folder to write (created if missing; not ``source``).
/// fps : float, optional
///     The frame rate of the written motion (default 25).
/// map : dict of str to str, optional
///     Target joint name -> source joint name for names the table does not know; they take
///     precedence.
/// skeleton : Motion or str or os.PathLike, optional
///     The skeleton to retarget onto: a :class:`Motion` (its frames are not used) or a BVH
///     file.
///
/// Returns
/// -------
/// pairs : list of dict
///     One per pair, sorted by name: ``name``, ``frames`` (at ``fps``), ``source_frames``,
///     ``source_fps``, ``split``, ``style`` (or None), ``leg_ratio``, ``mapped_joints``.
///
/// Raises
/// ------
/// DatasetFileNotFoundError
///     If ``source`` or a file of a pair does not exist.
/// DatasetError
///     If a pair is malformed, its song missing or unreadable, its skeleton cannot be
///     retargeted, or ``fps`` is not a frame rate BVH can hold.
#[pyfunction]
#[pyo3(signature = (source, destination, fps = None, map = None, skeleton = None))]
pub fn import_bvh_pairs<'py>(
    py: Python<'py>,
    source: PathBuf,
    destination: PathBuf,
    fps: Option<f64>,
    map: Option<BTreeMap<String, String>>,
    skeleton: Option<&Bound<'py, PyAny>>,
) -> PyResult<Vec<Bound<'py, PyDict>>> {
    let target = match skeleton {
        Some(skeleton) => skeleton_of(py, skeleton)?,
        None => choreo_model::library_skeleton(),
    };
    let mut options = BvhImportOptions::default();
    if let Some(fps) = fps {
        options.fps = fps;
    }
    options.retarget.map = map.unwrap_or_default();
    let pairs = detached(py, || {
        bvh_pairs::import(&source, &destination, &target, &options, |_| {})
    })?;
    pairs
        .into_iter()
        .map(|pair| {
            let row = PyDict::new(py);
            row.set_item("name", pair.name)?;
            row.set_item("frames", pair.frames)?;
            row.set_item("source_frames", pair.source_frames)?;
            row.set_item("source_fps", pair.source_fps)?;
            row.set_item("split", pair.split.name())?;
            row.set_item("style", pair.style)?;
            row.set_item("leg_ratio", pair.leg_ratio)?;
            row.set_item("mapped_joints", pair.mapped_joints)?;
            Ok(row)
        })
        .collect()
}
