//! The Dance-with-Melody data (Tang, Jia, Mao, ACM MM 2018): folders `DANCE_<style>_<n>/` with
//! `audio.mp3`, `config.json` and `skeletons.json` (23 points per frame at 25 fps, centimetres,
//! Y up, centred per frame by `center`).

mod drawing;
mod import;
mod skeleton;

pub use drawing::{DRAWING_NAMES, DRAWING_PARENTS, DRAWING_POINT_COUNT, drawing_points};
pub use import::{END_SLACK_S, ImportOptions, ImportedSequence, SequenceQuality, import};
pub use skeleton::{POINT_COUNT, point_skeleton};

use crate::DatasetError;
use crate::source::{FileKind, read_text, shortened};
use bvh::rotations::DVec3;
use serde::Deserialize;
use std::path::{Path, PathBuf};

/// Frames per second of the motion and of `start_position`.
pub const FPS: f64 = 25.0;

/// The largest coordinate accepted in `skeletons.json` (points and `center`), in cm: 1 km.
/// The data's coordinates are within a few metres of the origin; a dance floor is far smaller
/// than a kilometre, and anything larger (such as `1e308`) is a broken file whose sums would
/// overflow to infinity and NaN in the solver.
pub const MAX_COORDINATE_CM: f64 = 100_000.0;

/// The shortest mean bone length accepted, in cm. The shortest bone of the data averages
/// 10.0 cm over its sequence (measured over all 32); a bone of 0 means points that coincide, as
/// in an all-zero or constant skeleton, and gives the solver no direction.
pub const MIN_BONE_CM: f64 = 1.0;

/// One sequence as stored: points in world coordinates (the centred points plus `center`).
#[derive(Debug, Clone, PartialEq)]
pub struct Sequence {
    /// The folder name, e.g. `DANCE_W_3`.
    pub name: String,
    /// The style letter: `C` cha-cha, `R` rumba, `T` tango, `W` waltz.
    pub style: String,
    /// The song.
    pub audio: PathBuf,
    /// The song frame (25 fps) at which motion frame 0 is heard.
    pub start_position: u64,
    /// The song frame (25 fps) at which the motion ends, if `config.json` gives it.
    pub end_position: Option<u64>,
    /// `frames * POINT_COUNT` world positions in cm, frame-major.
    pub points: Vec<DVec3>,
}

impl Sequence {
    /// Number of motion frames.
    pub fn frame_count(&self) -> usize {
        self.points.len() / POINT_COUNT
    }

    /// Seconds into the song at which motion frame 0 is heard.
    pub fn audio_offset_s(&self) -> f64 {
        self.start_position as f64 / FPS
    }
}

#[derive(Deserialize)]
struct ConfigJson {
    start_position: u64,
    #[serde(default)]
    end_position: Option<u64>,
}

#[derive(Deserialize)]
struct SkeletonsJson {
    length: usize,
    center: Vec<[f64; 3]>,
    skeletons: Vec<Vec<[f64; 3]>>,
}

/// The sequence folders (`DANCE_*` with a `skeletons.json`) in `source`, sorted by style and
/// number (`DANCE_W_3` before `DANCE_W_10`).
pub fn list_sequences(source: &Path) -> Result<Vec<PathBuf>, DatasetError> {
    let entries = std::fs::read_dir(source).map_err(|error| DatasetError::io(source, error))?;
    let mut folders = Vec::new();
    for entry in entries {
        let path = entry
            .map_err(|error| DatasetError::io(source, error))?
            .path();
        let is_sequence = path
            .file_name()
            .and_then(|name| name.to_str())
            .is_some_and(|name| name.starts_with("DANCE_"));
        if is_sequence && path.join("skeletons.json").is_file() {
            folders.push(path);
        }
    }
    folders.sort_by_key(|path| sort_key(&folder_name(path)));
    if folders.is_empty() {
        return Err(DatasetError::Empty(source.to_path_buf()));
    }
    Ok(folders)
}

/// `(style, number, name)`, so that numbers sort numerically.
fn sort_key(name: &str) -> (String, u64, String) {
    let (style, number) = parse_name(name).unwrap_or_default();
    (style, number, name.to_string())
}

/// The style and number of `DANCE_<style>_<n>`.
fn parse_name(name: &str) -> Option<(String, u64)> {
    let mut parts = name.strip_prefix("DANCE_")?.splitn(2, '_');
    let style = parts.next()?.to_string();
    let number = parts.next()?.parse().ok()?;
    Some((style, number))
}

fn folder_name(path: &Path) -> String {
    path.file_name()
        .map(|name| name.to_string_lossy().into_owned())
        .unwrap_or_default()
}

/// Reads one sequence folder and checks what can be checked without the song: in
/// `config.json` a `start_position` before its `end_position`; in `skeletons.json` at least one
/// frame, 23 points per frame, every coordinate finite and within [`MAX_COORDINATE_CM`], not
/// all points at 0, every bone of the point skeleton at least [`MIN_BONE_CM`] long on average,
/// and a pose that changes between frames. Each error names the file.
///
/// The song is checked by [`import`] (it has to be decoded).
pub fn read_sequence(folder: &Path) -> Result<Sequence, DatasetError> {
    let name = folder_name(folder);
    let (style, _) = parse_name(&name).ok_or_else(|| DatasetError::Format {
        path: folder.to_path_buf(),
        expected: "a folder named DANCE_<style>_<number>".into(),
    })?;
    let config_path = folder.join("config.json");
    let config: ConfigJson = read_json(&config_path)?;
    if let Some(end) = config.end_position
        && end <= config.start_position
    {
        return Err(DatasetError::Format {
            path: config_path,
            expected: format!(
                "start_position before end_position, found {} and {end}",
                config.start_position
            ),
        });
    }
    let skeletons_path = folder.join("skeletons.json");
    let data: SkeletonsJson = read_json(&skeletons_path)?;
    let format_error = |expected: String| DatasetError::Format {
        path: skeletons_path.clone(),
        expected,
    };
    if data.length == 0 {
        return Err(format_error(
            "a sequence of at least 1 frame, found 0 (\"length\": 0)".into(),
        ));
    }
    if data.skeletons.len() != data.length || data.center.len() != data.length {
        return Err(format_error(format!(
            "{} frames in \"skeletons\" and \"center\" (its \"length\"), found {} and {}",
            data.length,
            data.skeletons.len(),
            data.center.len()
        )));
    }
    let mut points = Vec::with_capacity(data.length * POINT_COUNT);
    for (frame, (skeleton, center)) in data.skeletons.iter().zip(&data.center).enumerate() {
        if skeleton.len() != POINT_COUNT {
            return Err(format_error(format!(
                "{POINT_COUNT} points in frame {frame}, found {}",
                skeleton.len()
            )));
        }
        if let Some(problem) = out_of_range(center) {
            return Err(format_error(format!(
                "coordinates within +-{MAX_COORDINATE_CM} cm, found frame {frame} \"center\" \
                 {problem}"
            )));
        }
        for (point, position) in skeleton.iter().enumerate() {
            if let Some(problem) = out_of_range(position) {
                return Err(format_error(format!(
                    "coordinates within +-{MAX_COORDINATE_CM} cm, found frame {frame} point \
                     {point} {problem}"
                )));
            }
        }
        let center = DVec3::from_array(*center);
        points.extend(
            skeleton
                .iter()
                .map(|point| DVec3::from_array(*point) + center),
        );
    }
    check_motion(&points, data.length).map_err(format_error)?;
    Ok(Sequence {
        name,
        style,
        audio: folder.join("audio.mp3"),
        start_position: config.start_position,
        end_position: config.end_position,
        points,
    })
}

/// `Some("x = 1e308 (out of range)")` for the first coordinate that is not finite or is
/// beyond [`MAX_COORDINATE_CM`]. Values are shown in scientific notation: `1e308`, not 309
/// digits. (JSON has no NaN or infinity, and numbers beyond `f64` fail to parse, so in practice
/// this is a huge finite number.)
fn out_of_range(position: &[f64; 3]) -> Option<String> {
    let (axis, value) = ["x", "y", "z"]
        .into_iter()
        .zip(*position)
        .find(|(_, value)| !value.is_finite() || value.abs() > MAX_COORDINATE_CM)?;
    let what = if value.is_finite() {
        "out of range"
    } else {
        "not finite"
    };
    Some(format!("{axis} = {value:e} ({what})"))
}

/// Checks world points of `frames` frames: not all zero, bones with lengths, a pose that
/// moves. The error is what was expected and found.
fn check_motion(points: &[DVec3], frames: usize) -> Result<(), String> {
    if points.iter().all(|point| *point == DVec3::ZERO) {
        return Err(format!(
            "positions of a skeleton, found all points at 0 in all {frames} frames"
        ));
    }
    let spec = point_skeleton();
    let lengths = spec
        .measure(points)
        .map_err(|error| format!("points of the 23-point skeleton ({error})"))?;
    for (index, joint) in spec.joints.iter().enumerate() {
        let mut bones = Vec::new();
        if joint.parent.is_some() {
            bones.push(("", lengths.offset(index)));
        }
        if joint.end_site {
            bones.push((" to its end", lengths.end_site(index)));
        }
        for (to_end, length) in bones {
            if length.is_nan() || length < MIN_BONE_CM {
                return Err(format!(
                    "bones of at least {MIN_BONE_CM} cm on average, found bone {}{to_end} of \
                     {length:.3} cm (points that coincide: a constant skeleton?)",
                    joint.name
                ));
            }
        }
    }
    let (first, rest) = points.split_at(POINT_COUNT.min(points.len()));
    if frames > 1 && rest.chunks_exact(POINT_COUNT).all(|frame| frame == first) {
        return Err(format!(
            "a pose that moves, found the same points in all {frames} frames"
        ));
    }
    Ok(())
}

/// Reads a JSON file of the layout: a regular file of at most [`crate::MAX_JSON_BYTES`].
fn read_json<T: serde::de::DeserializeOwned>(path: &Path) -> Result<T, DatasetError> {
    let text = read_text(path, FileKind::Json)?;
    serde_json::from_str(&text).map_err(|error| DatasetError::Format {
        path: path.to_path_buf(),
        expected: format!(
            "valid JSON of the Dance-with-Melody layout ({})",
            shortened(&error.to_string())
        ),
    })
}

/// The style a Dance-with-Melody name says (`DANCE_W_3` is a `waltz`; `C` cha-cha, `R` rumba,
/// `T` tango), else `None`.
///
/// ```
/// assert_eq!(dataset::style_from_name("DANCE_W_3"), Some("waltz"));
/// assert_eq!(dataset::style_from_name("DANCE_C_12"), Some("cha-cha"));
/// assert_eq!(dataset::style_from_name("my_salsa"), None);
/// assert_eq!(dataset::style_from_name("DANCE_X_1"), None);
/// ```
pub fn style_from_name(name: &str) -> Option<&'static str> {
    let mut parts = name.split('_');
    if parts.next() != Some("DANCE") {
        return None;
    }
    match parts.next() {
        Some("C") => Some("cha-cha"),
        Some("R") => Some("rumba"),
        Some("T") => Some("tango"),
        Some("W") => Some("waltz"),
        _ => None,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_sort_by_style_then_number() {
        let mut names = vec!["DANCE_W_10", "DANCE_C_2", "DANCE_W_3"];
        names.sort_by_key(|name| sort_key(name));
        assert_eq!(names, ["DANCE_C_2", "DANCE_W_3", "DANCE_W_10"]);
        assert_eq!(parse_name("DANCE_T_5"), Some(("T".into(), 5)));
        assert_eq!(parse_name("dance"), None);
    }

    #[test]
    fn a_short_frame_is_an_error_naming_the_file() {
        let dir = tempfile::tempdir().unwrap();
        let folder = dir.path().join("DANCE_C_1");
        std::fs::create_dir(&folder).unwrap();
        std::fs::write(folder.join("config.json"), r#"{"start_position": 5}"#).unwrap();
        std::fs::write(
            folder.join("skeletons.json"),
            r#"{"length": 1, "center": [[0,0,0]], "skeletons": [[[0,0,0]]]}"#,
        )
        .unwrap();
        let error = read_sequence(&folder).unwrap_err().to_string();
        assert!(error.contains("skeletons.json"), "{error}");
        assert!(error.contains("23 points in frame 0, found 1"), "{error}");
    }
}
