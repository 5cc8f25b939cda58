//! `Model.generate`'s staging arguments (issue 24): `area=(width, depth)` in metres and
//! `keys=[(seconds, motion_or_path, frame, position, heading), ...]` (the last three may be
//! left out) or dicts of a `--keys` TOML file's fields, turned into the facade's [`Direction`].
//! What needs the song (a key past its end, keys closer than a beat) is refused by the
//! generator, as a `ValueError` naming the option.

use choreo_model::choreography::{self, ChoreographyError};
use choreo_model::{Area, Choreographer, Direction, KeyPose};
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::audio::as_path;
use crate::errors::{model_input_error, to_exception};
use crate::motion::Motion;

/// Library units (centimetres: the built-in skeleton's) per metre of the arguments.
const UNITS_PER_METRE: f64 = 100.0;

/// A key as Python gives it: a tuple `(seconds, motion or path[, frame[, position,
/// heading]])`, or a dict with the fields of a `--keys` TOML file's `[[key]]`.
#[derive(FromPyObject)]
pub(crate) enum KeyArg<'py> {
    /// `(seconds, motion_or_path, frame, position, heading)`: position `(x, z)` in metres from
    /// where the dance starts, heading in degrees about the up axis (0 facing +z); either `None`.
    Placed(
        f64,
        Bound<'py, PyAny>,
        usize,
        Option<Bound<'py, PyAny>>,
        Option<Bound<'py, PyAny>>,
    ),
    /// `(seconds, motion_or_path, frame)`.
    Framed(f64, Bound<'py, PyAny>, usize),
    /// `(seconds, motion_or_path)`: frame 0.
    First(f64, Bound<'py, PyAny>),
    /// `{"time", "pose", "frame", "position", "heading"}`, the last three optional.
    Table(Bound<'py, PyDict>),
}

/// A key's fields, whichever way it was given; position in metres, heading in degrees.
struct KeyFields<'py> {
    time_s: f64,
    source: Bound<'py, PyAny>,
    frame: usize,
    position_m: Option<[f64; 2]>,
    heading_deg: Option<f64>,
}

/// The fields of key `i`: a `ModelInputError` naming `keys[i]` and the field for a value of
/// the wrong kind, a missing time or pose, an unknown field, a non-finite position or heading.
fn key_fields<'py>(py: Python<'py>, i: usize, key: KeyArg<'py>) -> PyResult<KeyFields<'py>> {
    let wrong = |field: &str, expected: &str| {
        model_input_error(py, format!("keys[{i}]: {field} must be {expected}"))
    };
    let position = |value: Option<Bound<'py, PyAny>>| -> PyResult<Option<[f64; 2]>> {
        let Some(value) = value.filter(|v| !v.is_none()) else {
            return Ok(None);
        };
        match value.extract::<Vec<f64>>() {
            Ok(p) if p.len() == 2 && p.iter().all(|v| v.is_finite()) => Ok(Some([p[0], p[1]])),
            _ => Err(wrong(
                "position",
                "(x, z): two finite numbers of metres from where the dance starts, or None",
            )),
        }
    };
    let heading = |value: Option<Bound<'py, PyAny>>| -> PyResult<Option<f64>> {
        let Some(value) = value.filter(|v| !v.is_none()) else {
            return Ok(None);
        };
        match value.extract::<f64>() {
            Ok(h) if h.is_finite() => Ok(Some(h)),
            _ => Err(wrong(
                "heading",
                "a finite number of degrees about the up axis (0 facing +z), or None",
            )),
        }
    };
    Ok(match key {
        KeyArg::Placed(time_s, source, frame, p, h) => KeyFields {
            time_s,
            source,
            frame,
            position_m: position(p)?,
            heading_deg: heading(h)?,
        },
        KeyArg::Framed(time_s, source, frame) => KeyFields {
            time_s,
            source,
            frame,
            position_m: None,
            heading_deg: None,
        },
        KeyArg::First(time_s, source) => KeyFields {
            time_s,
            source,
            frame: 0,
            position_m: None,
            heading_deg: None,
        },
        KeyArg::Table(table) => {
            const FIELDS: [&str; 5] = ["time", "pose", "frame", "position", "heading"];
            for name in table.keys() {
                let name = name
                    .extract::<String>()
                    .unwrap_or_else(|_| name.to_string());
                if !FIELDS.contains(&name.as_str()) {
                    return Err(model_input_error(
                        py,
                        format!(
                            "keys[{i}]: unknown field {name:?} (a key has {})",
                            FIELDS.join(", ")
                        ),
                    ));
                }
            }
            let time_s = table
                .get_item("time")?
                .ok_or_else(|| wrong("time", "given (seconds into the song)"))?
                .extract::<f64>()
                .map_err(|_| wrong("time", "a number of seconds"))?;
            let source = table
                .get_item("pose")?
                .ok_or_else(|| wrong("pose", "given (a choreo.Motion or a BVH path)"))?;
            let frame = match table.get_item("frame")?.filter(|v| !v.is_none()) {
                Some(frame) => frame
                    .extract::<usize>()
                    .map_err(|_| wrong("frame", "a frame number, 0 or more"))?,
                None => 0,
            };
            KeyFields {
                time_s,
                source,
                frame,
                position_m: position(table.get_item("position")?)?,
                heading_deg: heading(table.get_item("heading")?)?,
            }
        }
    })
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
            let KeyFields {
                time_s,
                source,
                frame,
                position_m,
                heading_deg,
            } = key_fields(py, i, key)?;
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
            // The library's units and radians, as `choreo dance --keys` converts its TOML.
            Ok(KeyPose {
                time_s,
                rotations,
                position: position_m.map(|p| p.map(|v| v * UNITS_PER_METRE)),
                heading: heading_deg.map(f64::to_radians),
            })
        })
        .collect::<PyResult<_>>()?;
    Ok(Direction {
        area,
        keys,
        ..Direction::default()
    })
}
