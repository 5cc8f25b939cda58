//! `choreo.Motion`: a BVH skeleton and its frames, with numpy views of its rotations and world
//! positions. Every edit returns a new `Motion`; a `Motion` never changes.

use std::collections::BTreeMap;
use std::path::PathBuf;

use choreo_model::bvh::rotations::EulerOrder;
use choreo_model::bvh::{Bvh, Skeleton, WriteOptions};
use choreo_model::retarget::{self, RetargetOptions};
use pyo3::exceptions::PyTypeError;
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;

use crate::arrays::{Axis, float32_array, new_array};
use crate::errors::{detached, detached_infallible};

/// A motion-capture clip: a skeleton (joint hierarchy with rest offsets) and its frames.
#[pyclass(module = "choreo", frozen)]
pub struct Motion {
    pub(crate) bvh: Bvh,
}

impl Motion {
    pub(crate) fn new(bvh: Bvh) -> Motion {
        Motion { bvh }
    }
}

fn parse_order(order: &str) -> PyResult<EulerOrder> {
    order.parse().map_err(
        |error: choreo_model::bvh::rotations::ParseEulerOrderError| {
            PyValueError::new_err(error.to_string())
        },
    )
}

fn write_options(precision: usize) -> WriteOptions {
    WriteOptions { precision }
}

#[pymethods]
impl Motion {
    /// Parses the text of a BVH file; see :func:`choreo.read_bvh`.
    #[staticmethod]
    fn from_bvh_string(py: Python<'_>, text: &str) -> PyResult<Motion> {
        detached(py, || Bvh::parse(text)).map(Motion::new)
    }

    /// Frames per second (``1 / frame_time``).
    #[getter]
    fn fps(&self) -> f64 {
        self.bvh.motion.fps()
    }

    /// Seconds between two frames (the file's ``Frame Time:``).
    #[getter]
    fn frame_time(&self) -> f64 {
        self.bvh.motion.frame_time
    }

    /// Number of frames.
    #[getter]
    fn frame_count(&self) -> usize {
        self.bvh.motion.frame_count()
    }

    fn __len__(&self) -> usize {
        self.bvh.motion.frame_count()
    }

    /// Duration in seconds, ``frame_count * frame_time``.
    #[getter]
    fn duration(&self) -> f64 {
        self.bvh.motion.duration()
    }

    /// Names of all joints, in file (depth-first) order.
    #[getter]
    fn joint_names(&self) -> Vec<String> {
        self.bvh
            .skeleton
            .joints
            .iter()
            .map(|joint| joint.name.clone())
            .collect()
    }

    /// For each joint, the index of its parent in ``joint_names``; ``-1`` for a root.
    #[getter]
    fn parents(&self) -> Vec<i64> {
        self.bvh
            .skeleton
            .joints
            .iter()
            .map(|joint| joint.parent.map_or(-1, |parent| parent as i64))
            .collect()
    }

    /// Names of the joints that have rotation channels: the joint axis of ``quaternions``.
    #[getter]
    fn rotating_joints(&self) -> Vec<String> {
        let skeleton = &self.bvh.skeleton;
        skeleton
            .rotating_joints()
            .into_iter()
            .map(|joint| skeleton.joints[joint].name.clone())
            .collect()
    }

    /// Channel names, ``"Joint.Xrotation"``: the column axis of ``channel_values``.
    #[getter]
    fn channel_names(&self) -> Vec<String> {
        self.bvh
            .skeleton
            .joints
            .iter()
            .flat_map(|joint| {
                joint
                    .channels
                    .iter()
                    .map(move |channel| format!("{}.{}", joint.name, channel.name()))
            })
            .collect()
    }

    /// The channel values as stored in the file, shape ``(frames, channels)``, float64:
    /// positions in file units, rotations in degrees.
    #[getter]
    fn channel_values<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let motion = &self.bvh.motion;
        let shape = [motion.frame_count(), motion.channels];
        let values = motion.values[..shape[0] * shape[1]].to_vec();
        Ok(new_array(py, values, &shape)?.into_any())
    }

    /// Local joint rotations as unit quaternions ``(x, y, z, w)``, shape
    /// ``(frames, len(rotating_joints), 4)``, float32.
    ///
    /// Each joint's sequence is hemisphere-continuous (``dot(q[t], q[t-1]) >= 0``), the first
    /// frame has ``w >= 0``: the model's target features.
    #[getter]
    fn quaternions<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let bvh = &self.bvh;
        let quaternions = detached_infallible(py, || bvh.quaternions())?;
        let shape = quaternions.shape();
        Ok(new_array(py, quaternions.values, &shape)?.into_any())
    }

    /// World positions of the joints by forward kinematics (three.js's BVH semantics), shape
    /// ``(frames, len(joint_names), 3)``, float32, in file units (Y up as in the file).
    fn positions<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let bvh = &self.bvh;
        let values = detached_infallible(py, || {
            let world = bvh.world_positions();
            let joints = world.joint_count;
            (0..world.frame_count)
                .flat_map(|frame| world.frame(frame)[..joints].iter())
                .flat_map(|position| position.as_vec3().to_array())
                .collect::<Vec<f32>>()
        })?;
        let shape = [
            self.bvh.motion.frame_count(),
            self.bvh.skeleton.joints.len(),
            3,
        ];
        Ok(new_array(py, values, &shape)?.into_any())
    }

    /// The motion at ``fps`` frames per second: rotations slerped, positions interpolated
    /// linearly; ``round(duration * fps)`` frames.
    fn resample(&self, py: Python<'_>, fps: f64) -> PyResult<Motion> {
        detached(py, || self.bvh.resample(fps)).map(Motion::new)
    }

    /// The motion without translation: every position channel 0, so each joint (the root
    /// included) stays at its rest offset and only rotations move.
    fn center(&self, py: Python<'_>) -> PyResult<Motion> {
        detached_infallible(py, || self.bvh.center()).map(Motion::new)
    }

    /// The same pose with every rotating joint's channels in Euler ``order`` (``"ZXY"``, any
    /// of the six, any letter case), converted exactly through quaternions.
    #[pyo3(signature = (order = "ZXY"))]
    fn reorder(&self, py: Python<'_>, order: &str) -> PyResult<Motion> {
        let order = parse_order(order)?;
        detached_infallible(py, || self.bvh.with_rotation_order(order)).map(Motion::new)
    }

    /// A motion of this skeleton from quaternions (a model's output).
    #[pyo3(signature = (quaternions, fps = None, order = "ZXY"))]
    fn with_quaternions(
        &self,
        py: Python<'_>,
        quaternions: &Bound<'_, PyAny>,
        fps: Option<f64>,
        order: &str,
    ) -> PyResult<Motion> {
        let joints = self.bvh.skeleton.rotating_joints().len();
        let shape = [
            Axis::any("frames"),
            Axis::exactly("joints", joints),
            Axis::exactly("", 4),
        ];
        let array = float32_array(quaternions, "quaternions", &shape)?;
        let values = array.as_slice()?;
        let order = parse_order(order)?;
        let fps = fps.unwrap_or_else(|| self.bvh.motion.fps());
        let skeleton = &self.bvh.skeleton;
        detached(py, || Bvh::from_quaternions(skeleton, values, fps, order)).map(Motion::new)
    }

    /// This motion on another skeleton: ``skeleton`` is a :class:`Motion` (its frames are not
    /// used) or the path of a BVH file. Joints are matched by the built-in name table (Mixamo,
    /// CMU, Rigify, SMPL, Bandai-Namco, choreo); ``map`` (target joint name -> source joint
    /// name) names any others and takes precedence. World bone directions are kept, the
    /// root's travel is scaled by the leg ratio and the feet stand on the target's floor; a
    /// skeleton without hips, spine or legs is a ``ValueError`` naming what is missing.
    #[pyo3(signature = (skeleton, map = None))]
    fn retarget(
        &self,
        py: Python<'_>,
        skeleton: &Bound<'_, PyAny>,
        map: Option<BTreeMap<String, String>>,
    ) -> PyResult<Motion> {
        let target = skeleton_of(py, skeleton)?;
        let options = RetargetOptions {
            map: map.unwrap_or_default(),
            ..RetargetOptions::default()
        };
        let source = &self.bvh;
        detached(py, || retarget::retarget(source, &target, &options))
            .map(|retargeted| Motion::new(retargeted.bvh))
    }

    /// Writes the motion to ``path`` as BVH text, atomically (a reader never sees half a file).
    /// A FIFO or a character device (``/dev/stdout``, ``/dev/null``) is written into as a
    /// stream, never replaced; a folder or a socket is refused.
    #[pyo3(signature = (path, precision = 6))]
    fn write_bvh(&self, py: Python<'_>, path: PathBuf, precision: usize) -> PyResult<()> {
        detached(py, || self.bvh.save(&path, &write_options(precision)))
    }

    /// Writes the motion to ``path`` as glTF 2.0, atomically: a ``.glb`` (binary) or a
    /// ``.gltf`` (JSON with the buffer embedded), by the extension. The file holds the skeleton
    /// as a skin, the motion as one animation and, with ``mesh``, a skinned body; positions
    /// are the BVH's units times ``scale`` (glTF's unit is the metre: 0.01 for centimetres).
    /// Without ``scale``, the unit is guessed from the figure's height (0.01 for choreo's
    /// skeleton, in centimetres; see :meth:`gltf_scale`).
    #[pyo3(signature = (path, mesh = true, scale = None))]
    fn write_gltf(
        &self,
        py: Python<'_>,
        path: PathBuf,
        mesh: bool,
        scale: Option<f64>,
    ) -> PyResult<()> {
        let scale = scale.unwrap_or_else(|| self.gltf_scale());
        let options = choreo_model::gltf::GltfOptions { mesh, scale };
        detached(py, || {
            choreo_model::gltf::write_gltf(&path, &self.bvh, &options)
        })
    }

    /// The glTF scale :meth:`write_gltf` uses without one: metres per BVH unit, of the unit
    /// (metres, decimetres, centimetres, millimetres, inches or CMU's 1/0.45 inch) that makes
    /// the figure's rest height closest to a person's 1.7 m; 1 when it has no height.
    fn gltf_scale(&self) -> f64 {
        choreo_model::gltf::guess_unit(&self.bvh.skeleton).map_or(1.0, |guess| guess.scale())
    }

    /// The motion as BVH text.
    #[pyo3(signature = (precision = 6))]
    fn to_bvh_string(&self, py: Python<'_>, precision: usize) -> PyResult<String> {
        detached(py, || self.bvh.to_bvh_string(&write_options(precision)))
    }

    /// The self-contained HTML page of the stick-figure player (see :meth:`show`): the page
    /// ``choreo render -o dance.html`` writes. With ``audio``, it holds the part of that song
    /// that plays with the motion (from second ``audio_offset``), as a 22.05 kHz mono WAV.
    #[pyo3(signature = (audio = None, audio_offset = 0.0, width = 640, height = 480))]
    fn to_html(
        &self,
        py: Python<'_>,
        audio: Option<PathBuf>,
        audio_offset: f64,
        width: u32,
        height: u32,
    ) -> PyResult<String> {
        detached(py, || {
            crate::player::html(&self.bvh, audio.as_deref(), audio_offset, width, height)
        })
    }

    /// Shows the player: inline in a Jupyter notebook (IPython), else in the web browser from
    /// a temporary file, whose path is returned.
    #[pyo3(signature = (audio = None, audio_offset = 0.0, width = 640, height = 480))]
    fn show<'py>(
        &self,
        py: Python<'py>,
        audio: Option<PathBuf>,
        audio_offset: f64,
        width: u32,
        height: u32,
    ) -> PyResult<Bound<'py, PyAny>> {
        let page = self.to_html(py, audio, audio_offset, width, height)?;
        py.import("choreo._display")?
            .call_method1("show_page", (page, width, height))
    }

    /// The player in an ``<iframe srcdoc>``, so that Jupyter shows the dance inline and its
    /// page keeps its style and script to itself.
    fn _repr_html_<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let (width, height) = (640, 480);
        let page = self.to_html(py, None, 0.0, width, height)?;
        py.import("choreo._display")?
            .call_method1("iframe", (page, width, height))
    }

    fn __repr__(&self) -> String {
        format!(
            "<choreo.Motion: {} frames at {} fps ({:.2} s), {} joints>",
            self.bvh.motion.frame_count(),
            self.bvh.motion.fps(),
            self.bvh.motion.duration(),
            self.bvh.skeleton.joints.len()
        )
    }
}

/// Reads the BVH file at ``path``.
#[pyfunction]
pub fn read_bvh(py: Python<'_>, path: PathBuf) -> PyResult<Motion> {
    detached(py, || Bvh::from_path(&path)).map(Motion::new)
}

/// The skeleton a `skeleton` argument names: a :class:`Motion`'s (its frames are not used) or
/// that of the BVH file at a path.
pub(crate) fn skeleton_of(py: Python<'_>, skeleton: &Bound<'_, PyAny>) -> PyResult<Skeleton> {
    if let Ok(motion) = skeleton.cast::<Motion>() {
        Ok(motion.get().bvh.skeleton.clone())
    } else if let Ok(path) = skeleton.extract::<PathBuf>() {
        Ok(detached(py, || Bvh::from_path(&path))?.skeleton)
    } else {
        Err(PyTypeError::new_err(
            "skeleton must be a choreo.Motion or the path of a BVH file",
        ))
    }
}
