//! `Model.generate`'s staging arguments (issue 24): `area=(width, depth)` in metres and
//! `keys=[(seconds, motion_or_path, frame), ...]`, turned into the facade's [`Direction`].
//! What needs the song (a key past its end, keys closer than a beat) is refused by the
//! generator, as a `ValueError` naming the option.

use choreo_model::choreography::{self, ChoreographyError};
use choreo_model::{Area, Choreographer, Direction, KeyPose};
use pyo3::prelude::*;

use crate::audio::as_path;
use crate::errors::{model_input_error, to_exception};
use crate::motion::Motion;

/// Library units (centimetres: the built-in skeleton's) per metre of the arguments.
const UNITS_PER_METRE: f64 = 100.0;

/// A key as Python gives it: `(seconds, motion or path, frame)`; the frame may be left out.
#[derive(FromPyObject)]
pub(crate) enum KeyArg<'py> {
    /// `(seconds, motion_or_path, frame)`.
    Framed(f64, Bound<'py, PyAny>, usize),
    /// `(seconds, motion_or_path)`: frame 0.
    First(f64, Bound<'py, PyAny>),
}

/// The direction of `area` and `keys` for `generator` (a `ModelInputError` naming the
/// argument for an area smaller than a step, a pose of another skeleton or without the frame,
/// a `ModelError` for the thesis network, which takes no direction).
pub(crate) fn direction(
    py: Python<'_>,
    generator: &Choreographer,
    area: Option<(f64, f64)>,
    keys: Option<Vec<KeyArg<'_>>>,
) -> PyResult<Direction> {
    let keys = keys.unwrap_or_default();
    if area.is_none() && keys.is_empty() {
        return Ok(Direction::default());
    }
    let Choreographer::Choreography(library) = generator else {
        return Err(model_input_error(
            py,
            "area and keys need the choreography generator (the thesis network dances the song \
             alone)"
                .into(),
        ));
    };
    let message = |error: ChoreographyError| match error {
        ChoreographyError::Direction { message, .. } => message,
        other => other.to_string(),
    };
    let area = area
        .map(|(width, depth)| {
            let area = Area {
                width: width * UNITS_PER_METRE,
                depth: depth * UNITS_PER_METRE,
            };
            choreography::AreaGuide::new(library, &area, [0.0, 0.0])
                .map(|_| area)
                .map_err(|e| {
                    model_input_error(py, format!("area=({width}, {depth}): {}", message(e)))
                })
        })
        .transpose()?;
    let keys = keys
        .into_iter()
        .enumerate()
        .map(|(i, key)| {
            let (time_s, source, frame) = match key {
                KeyArg::Framed(t, source, frame) => (t, source, frame),
                KeyArg::First(t, source) => (t, source, 0),
            };
            let motion = match as_path(&source)? {
                Some(path) => {
                    choreo_model::dataset::read_motion(&path).map_err(|e| to_exception(py, e))?
                }
                None => source
                    .cast::<Motion>()
                    .map_err(|_| {
                        model_input_error(
                            py,
                            format!("keys[{i}]: the pose must be a choreo.Motion or a BVH path"),
                        )
                    })?
                    .get()
                    .bvh
                    .clone(),
            };
            let rotations = choreography::pose_of_frame(library, &motion, frame)
                .map_err(|e| model_input_error(py, format!("keys[{i}]: {}", message(e))))?;
            Ok(KeyPose {
                time_s,
                rotations,
                position: None,
                heading: None,
            })
        })
        .collect::<PyResult<_>>()?;
    Ok(Direction {
        area,
        keys,
        ..Direction::default()
    })
}
