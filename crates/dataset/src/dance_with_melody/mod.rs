//! The Dance-with-Melody data (Tang, Jia, Mao, ACM MM 2018): folders `DANCE_<style>_<n>/` with
//! `audio.mp3`, `config.json` and `skeletons.json` (23 points per frame at 25 fps, centimetres,
//! Y up, centred per frame by `center`).

mod import;
mod skeleton;

pub use import::{ImportOptions, ImportedSequence, SequenceQuality, import};
pub use skeleton::{POINT_COUNT, point_skeleton};

use crate::DatasetError;
use bvh::rotations::DVec3;
use serde::Deserialize;
use std::path::{Path, PathBuf};

/// Frames per second of the motion and of `start_position`.
pub const FPS: f64 = 25.0;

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

/// Reads one sequence folder.
pub fn read_sequence(folder: &Path) -> Result<Sequence, DatasetError> {
    let name = folder_name(folder);
    let (style, _) = parse_name(&name).ok_or_else(|| DatasetError::Format {
        path: folder.to_path_buf(),
        expected: "a folder named DANCE_<style>_<number>".into(),
    })?;
    let config_path = folder.join("config.json");
    let config: ConfigJson = read_json(&config_path)?;
    let skeletons_path = folder.join("skeletons.json");
    let data: SkeletonsJson = read_json(&skeletons_path)?;
    let format_error = |expected: String| DatasetError::Format {
        path: skeletons_path.clone(),
        expected,
    };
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
        let center = DVec3::from_array(*center);
        points.extend(
            skeleton
                .iter()
                .map(|point| DVec3::from_array(*point) + center),
        );
    }
    Ok(Sequence {
        name,
        style,
        audio: folder.join("audio.mp3"),
        start_position: config.start_position,
        points,
    })
}

fn read_json<T: serde::de::DeserializeOwned>(path: &Path) -> Result<T, DatasetError> {
    let text = std::fs::read_to_string(path).map_err(|error| DatasetError::io(path, error))?;
    serde_json::from_str(&text).map_err(|error| DatasetError::Format {
        path: path.to_path_buf(),
        expected: format!("valid JSON of the Dance-with-Melody layout ({error})"),
    })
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
