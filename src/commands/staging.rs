//! `choreo dance`'s staging options (issue 24): where on the floor (`--area`) and which poses
//! at which moments (`--key`, `--keys`). Parsed and checked here, before anything is danced,
//! into the facade's [`Area`] and [`KeyPose`]s; what needs the song (a key past its end, keys
//! closer than a beat) is checked by the generator and named here ([`name_the_option`]).

use std::path::{Path, PathBuf};

use anyhow::{Context, Result, anyhow, bail};
use choreo_model::choreography::{self, ChoreographyError, Library};
use choreo_model::{Area, Choreographer, KeyPose};
use clap::Args;
use serde::Deserialize;

/// Library units (centimetres: the built-in skeleton's) per metre of the options.
const UNITS_PER_METRE: f64 = 100.0;

/// `--area`, `--key`, `--keys`.
#[derive(Args, Debug, Clone, Default)]
pub struct StagingArgs {
    /// Keep the dancer's root inside a floor rectangle of WIDTHxDEPTH metres (x by z), centred
    /// where the dance starts, in every frame; each side at least one step (the library's
    /// median root travel over a beat).
    #[arg(long, value_name = "WIDTHxDEPTH", value_parser = parse_area)]
    area: Option<(f64, f64)>,
    /// Pass through a pose: SECONDS=POSE.bvh[:FRAME] (frame 0 by default), a BVH file of the
    /// model's skeleton; reached and left smoothly. Repeatable; keys at least a beat apart.
    #[arg(long = "key", value_name = "SECONDS=POSE.bvh[:FRAME]", value_parser = parse_key)]
    keys: Vec<KeySpec>,
    /// Key poses from a TOML file: `[[key]]` tables of `time` (seconds), `pose` (a BVH file,
    /// relative to the TOML file's folder), and optionally `frame` (0), `position` ([x, z]
    /// metres from where the dance starts) and `heading` (degrees about the up axis, 0 facing
    /// +z).
    #[arg(long = "keys", value_name = "KEYS.toml")]
    keys_file: Option<PathBuf>,
}

/// One `--key` as written.
#[derive(Debug, Clone, PartialEq)]
pub struct KeySpec {
    time_s: f64,
    pose: PathBuf,
    frame: usize,
    position_m: Option<[f64; 2]>,
    heading_deg: Option<f64>,
    /// How the user wrote it, for messages.
    written: String,
}

/// `WIDTHxDEPTH` in metres: two positive numbers.
fn parse_area(text: &str) -> Result<(f64, f64), String> {
    let bad = || format!("{text:?}: expected WIDTHxDEPTH in metres, e.g. 3x2 or 2.5x1.5");
    let (width, depth) = text.split_once(['x', 'X']).ok_or_else(bad)?;
    let number = |s: &str| {
        s.trim()
            .parse::<f64>()
            .ok()
            .filter(|v| v.is_finite() && *v > 0.0)
    };
    Ok((
        number(width).ok_or_else(bad)?,
        number(depth).ok_or_else(bad)?,
    ))
}

/// `SECONDS=POSE.bvh[:FRAME]`.
fn parse_key(text: &str) -> Result<KeySpec, String> {
    let bad = |why: &str| {
        format!("{text:?}: {why}; expected SECONDS=POSE.bvh[:FRAME], e.g. 12.5=pose.bvh:40")
    };
    let (time, rest) = text.split_once('=').ok_or_else(|| bad("no `=`"))?;
    let time_s = time
        .trim()
        .parse::<f64>()
        .ok()
        .filter(|t| t.is_finite() && *t >= 0.0)
        .ok_or_else(|| bad("the time is not a number of seconds, 0 or more"))?;
    // A trailing `:N` is the frame; a path with a colon elsewhere stays whole.
    let (pose, frame) = match rest.rsplit_once(':') {
        Some((pose, frame)) if !frame.is_empty() && frame.bytes().all(|b| b.is_ascii_digit()) => {
            let frame = frame
                .parse::<usize>()
                .map_err(|_| bad("the frame is too large"))?;
            (pose, frame)
        }
        _ => (rest, 0),
    };
    if pose.is_empty() {
        return Err(bad("no pose file"));
    }
    Ok(KeySpec {
        time_s,
        pose: PathBuf::from(pose),
        frame,
        position_m: None,
        heading_deg: None,
        written: format!("--key {text}"),
    })
}

/// A `--keys` file.
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct KeysFile {
    #[serde(default)]
    key: Vec<KeyEntry>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct KeyEntry {
    time: f64,
    pose: PathBuf,
    #[serde(default)]
    frame: usize,
    position: Option<[f64; 2]>,
    heading: Option<f64>,
}

fn read_keys_file(path: &Path) -> Result<Vec<KeySpec>> {
    let text = std::fs::read_to_string(path)
        .with_context(|| format!("--keys {}: cannot read it", path.display()))?;
    let file: KeysFile =
        toml::from_str(&text).map_err(|e| anyhow!("--keys {}: {}", path.display(), e.message()))?;
    let folder = path.parent().unwrap_or(Path::new("."));
    file.key
        .into_iter()
        .enumerate()
        .map(|(i, entry)| {
            let written = format!("--keys {} (key {})", path.display(), i + 1);
            if !(entry.time.is_finite() && entry.time >= 0.0) {
                bail!(
                    "{written}: time {} is not a number of seconds, 0 or more",
                    entry.time
                );
            }
            if entry
                .position
                .is_some_and(|p| !p.iter().all(|v| v.is_finite()))
                || entry.heading.is_some_and(|h| !h.is_finite())
            {
                bail!("{written}: position and heading must be finite numbers");
            }
            Ok(KeySpec {
                time_s: entry.time,
                pose: folder.join(entry.pose),
                frame: entry.frame,
                position_m: entry.position,
                heading_deg: entry.heading,
                written,
            })
        })
        .collect()
}

impl StagingArgs {
    /// Whether any staging option is given.
    pub fn is_empty(&self) -> bool {
        self.area.is_none() && self.keys.is_empty() && self.keys_file.is_none()
    }

    /// The area and key poses asked, read and checked against `generator`'s library: an area
    /// smaller than a step, a pose file that cannot be read, of another skeleton, or without
    /// the frame asked are errors naming the option.
    pub fn resolve(&self, generator: &Choreographer) -> Result<(Option<Area>, Vec<KeyPose>)> {
        if self.is_empty() {
            return Ok((None, Vec::new()));
        }
        let Choreographer::Choreography(library) = generator else {
            bail!(
                "--area, --key and --keys need the choreography generator (the thesis network \
                 dances the song alone)"
            );
        };
        let area = self
            .area
            .map(|(width, depth)| {
                let area = Area {
                    width: width * UNITS_PER_METRE,
                    depth: depth * UNITS_PER_METRE,
                };
                let step = choreography::step_length(library) / UNITS_PER_METRE;
                if width.min(depth) < step {
                    bail!(
                        "--area {width}x{depth}: a side of {} m is smaller than one step of the                          dancers ({step:.2} m, their median root travel over a beat)",
                        width.min(depth)
                    );
                }
                choreography::AreaGuide::new(library, &area, [0.0, 0.0])
                    .map(|_| area)
                    .map_err(|e| anyhow!("--area {width}x{depth}: {}", without_option(&e)))
            })
            .transpose()?;
        let mut specs = self.keys.clone();
        if let Some(file) = &self.keys_file {
            specs.extend(read_keys_file(file)?);
        }
        let keys = specs
            .iter()
            .map(|spec| key_pose(library, spec))
            .collect::<Result<_>>()?;
        Ok((area, keys))
    }
}

/// The key pose of `spec`: its file read and its frame taken, on `library`'s skeleton.
fn key_pose(library: &Library, spec: &KeySpec) -> Result<KeyPose> {
    let motion = choreo_model::dataset::read_motion(&spec.pose)
        .map_err(|e| anyhow!("{}: {e}", spec.written))?;
    let rotations = choreography::pose_of_frame(library, &motion, spec.frame).map_err(|e| {
        anyhow!(
            "{}: {}: {}",
            spec.written,
            spec.pose.display(),
            without_option(&e)
        )
    })?;
    Ok(KeyPose {
        time_s: spec.time_s,
        rotations,
        position: spec.position_m.map(|p| p.map(|v| v * UNITS_PER_METRE)),
        heading: spec.heading_deg.map(f64::to_radians),
    })
}

/// The message of a direction error without the generator's option name (the CLI names its
/// own).
fn without_option(error: &ChoreographyError) -> String {
    match error {
        ChoreographyError::Direction { message, .. } => message.clone(),
        other => other.to_string(),
    }
}

/// `error` named by the command-line option it concerns, when the generator refused a key
/// (past the song's end, keys closer than a beat) or the area.
pub fn name_the_option(error: anyhow::Error, song: &Path) -> anyhow::Error {
    let refusal = error
        .chain()
        .find_map(|cause| match cause.downcast_ref::<ChoreographyError>() {
            Some(ChoreographyError::Direction { option, message }) => Some((*option, message)),
            _ => None,
        });
    let flag = match refusal {
        Some(("keys", _)) => "--key / --keys",
        Some(("area", _)) => "--area",
        _ => return error,
    };
    let message = refusal.map_or("", |(_, message)| message.as_str());
    anyhow!("{flag}: {message} (dancing to {})", song.display())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn areas_and_keys_parse_and_malformed_ones_are_refused() {
        assert_eq!(parse_area("3x2"), Ok((3.0, 2.0)));
        assert_eq!(parse_area("2.5X1.5"), Ok((2.5, 1.5)));
        for bad in ["3", "3x", "x2", "0x2", "-1x2", "axb", "infx2"] {
            assert!(
                parse_area(bad).unwrap_err().contains("WIDTHxDEPTH"),
                "{bad}"
            );
        }
        let key = parse_key("12.5=pose.bvh:40").unwrap();
        assert_eq!((key.time_s, key.frame), (12.5, 40));
        assert_eq!(key.pose, PathBuf::from("pose.bvh"));
        let key = parse_key("3=C:/poses/a.bvh").unwrap();
        assert_eq!((key.pose, key.frame), (PathBuf::from("C:/poses/a.bvh"), 0));
        for bad in ["12.5", "x=pose.bvh", "-1=pose.bvh", "3=", "3=:4"] {
            assert!(
                parse_key(bad).unwrap_err().contains("SECONDS=POSE"),
                "{bad}"
            );
        }
    }
}
