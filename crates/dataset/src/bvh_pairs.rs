//! `choreo dataset import bvh`: a folder of `NAME.bvh` + `NAME.{wav,flac,ogg,mp3}` pairs of
//! any skeleton and frame rate, retargeted onto one target skeleton (the choreography
//! library's), resampled to one frame rate, and written with a `dataset.toml` as the
//! Dance-with-Melody importer writes its output.
//!
//! Beside a pair, an optional `NAME.toml` sets what the manifest and the split need:
//!
//! ```toml
//! style = "waltz"        # groups pairs for the validation split (default: one group)
//! audio_offset_s = 1.5   # seconds into the song where motion frame 0 is heard (default 0);
//!                        # `offset_s` is accepted as another name
//! split = "val"          # train, val or test (default: see below)
//! ```
//!
//! Unknown keys, a negative or non-finite offset, an empty style or an unknown split are
//! errors naming the file. Splits: when no `NAME.toml` names one, one pair in eight (rounded
//! down, the Dance-with-Melody importer's 4 of 32) is held out for validation by
//! [`crate::split_by_style`] over the styles; when any names one, the pairs that do not are
//! training pairs.
//!
//! Every pair is read, checked (the song decoded, the offset within it) and retargeted before
//! anything is written; the BVH files are written atomically and the manifest last.

use crate::source::{FileKind, check_file, read_motion, read_text, shortened};
use crate::{DatasetError, MANIFEST_FILE, Manifest, ManifestPair, Split, split_by_style};
use audio_features::{AudioError, DecodeOptions, decode_mono_chunks};
use bvh::{Bvh, Skeleton, WriteOptions};
use parallel::{default_threads, parallel_map};
use retarget::RetargetOptions;
use serde::Deserialize;
use std::path::{Path, PathBuf};

/// Song extensions of a pair, in the loader's order of preference (when a BVH has two songs
/// beside it, the first of these is taken).
pub const SONG_EXTENSIONS: [&str; 4] = ["wav", "flac", "ogg", "mp3"];

/// The frame rate the Dance-with-Melody importer writes, and so the default here.
pub const DEFAULT_FPS: f64 = crate::dance_with_melody::FPS;

/// One pair in eight is held out for validation when no `NAME.toml` names a split.
pub const VALIDATION_SHARE: usize = 8;

/// Options of [`import`].
#[derive(Debug, Clone, PartialEq)]
pub struct BvhImportOptions {
    /// The frame rate of the written motion (default [`DEFAULT_FPS`]).
    pub fps: f64,
    /// Worker threads (default: the machine's parallelism).
    pub threads: usize,
    /// Decimals of the BVH values (default 4).
    pub precision: usize,
    /// How to retarget (a joint map for names the table does not know).
    pub retarget: RetargetOptions,
}

impl Default for BvhImportOptions {
    fn default() -> BvhImportOptions {
        BvhImportOptions {
            fps: DEFAULT_FPS,
            threads: default_threads(),
            precision: 4,
            retarget: RetargetOptions::default(),
        }
    }
}

/// What a `NAME.toml` says (all optional).
#[derive(Debug, Clone, PartialEq, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PairSettings {
    /// The dance's style, grouping pairs for the split.
    #[serde(default)]
    pub style: Option<String>,
    /// Seconds into the song at which motion frame 0 is heard.
    #[serde(default, alias = "offset_s")]
    pub audio_offset_s: f64,
    /// The pair's split.
    #[serde(default)]
    pub split: Option<Split>,
}

impl PairSettings {
    /// Parses `NAME.toml` text; `path` names the file in errors.
    pub fn from_toml(text: &str, path: &Path) -> Result<PairSettings, DatasetError> {
        let error = |expected: String| DatasetError::Format {
            path: path.to_path_buf(),
            expected,
        };
        let settings: PairSettings = toml::from_str(text).map_err(|e| {
            let line = e
                .span()
                .map(|span| text[..span.start.min(text.len())].lines().count().max(1));
            let what = "a pair's settings (keys style, audio_offset_s or offset_s, split)";
            match line {
                Some(line) => error(format!("{what} (line {line}: {})", shortened(e.message()))),
                None => error(format!("{what} ({})", shortened(e.message()))),
            }
        })?;
        if !(settings.audio_offset_s.is_finite() && settings.audio_offset_s >= 0.0) {
            return Err(error(format!(
                "an audio_offset_s of 0 s or more, found {}",
                settings.audio_offset_s
            )));
        }
        if settings
            .style
            .as_ref()
            .is_some_and(|style| style.trim().is_empty())
        {
            return Err(error("a style that is not empty".into()));
        }
        Ok(settings)
    }
}

/// One pair of the source folder.
#[derive(Debug, Clone, PartialEq)]
pub struct BvhPair {
    /// The stem, e.g. `salsa_01`.
    pub name: String,
    /// The BVH file.
    pub motion: PathBuf,
    /// The song.
    pub audio: PathBuf,
    /// Its `NAME.toml`, if any.
    pub settings_file: Option<PathBuf>,
}

/// One pair as imported, handed to the `on_pair` callback of [`import`] and returned.
#[derive(Debug, Clone, PartialEq)]
pub struct ImportedPair {
    /// The stem.
    pub name: String,
    /// The BVH written.
    pub path: PathBuf,
    /// Frames and frame rate of the source BVH.
    pub source_frames: usize,
    /// The source's frame rate.
    pub source_fps: f64,
    /// Frames written (at [`BvhImportOptions::fps`]).
    pub frames: usize,
    /// Target joints that follow a source joint.
    pub mapped_joints: usize,
    /// Target joints left at rest.
    pub joints_at_rest: usize,
    /// Target leg length over the source's.
    pub leg_ratio: f64,
    /// Its split in the manifest.
    pub split: Split,
    /// Its style (`NAME.toml`), if any.
    pub style: Option<String>,
}

/// The pairs of `source`: every `NAME.bvh` (extension in any case) with its song; sorted by
/// name.
///
/// # Errors
/// An unreadable folder; a BVH without a song beside it, or a `NAME.toml` without a BVH
/// (naming the file); [`DatasetError::Empty`] when there is no BVH at all.
pub fn list_pairs(source: &Path) -> Result<Vec<BvhPair>, DatasetError> {
    let entries = std::fs::read_dir(source).map_err(|error| DatasetError::io(source, error))?;
    let mut motions = Vec::new();
    let mut settings = Vec::new();
    for entry in entries {
        let path = entry
            .map_err(|error| DatasetError::io(source, error))?
            .path();
        let extension = path.extension().and_then(|e| e.to_str()).unwrap_or("");
        if extension.eq_ignore_ascii_case("bvh") {
            motions.push(path);
        } else if extension == "toml" && path.file_name().is_some_and(|name| name != MANIFEST_FILE)
        {
            settings.push(path);
        }
    }
    if motions.is_empty() {
        return Err(DatasetError::Empty(source.to_path_buf()));
    }
    for file in &settings {
        if !motions.iter().any(|m| m.file_stem() == file.file_stem()) {
            return Err(DatasetError::Format {
                path: file.clone(),
                expected: "a pair's settings beside its BVH of the same name (no such .bvh)".into(),
            });
        }
    }
    let mut pairs = Vec::with_capacity(motions.len());
    for motion in motions {
        let name = motion
            .file_stem()
            .map(|s| s.to_string_lossy().into_owned())
            .unwrap_or_default();
        let audio = SONG_EXTENSIONS
            .iter()
            .flat_map(|ext| [ext.to_string(), ext.to_uppercase()])
            .map(|ext| motion.with_extension(ext))
            .find(|candidate| candidate.exists())
            .ok_or_else(|| DatasetError::Format {
                path: motion.clone(),
                expected: format!(
                    "a song beside the BVH ({name}.wav, .flac, .ogg or .mp3), found none"
                ),
            })?;
        let settings_file = Some(motion.with_extension("toml")).filter(|p| p.exists());
        pairs.push(BvhPair {
            name,
            motion,
            audio,
            settings_file,
        });
    }
    pairs.sort_by(|a, b| a.name.cmp(&b.name));
    Ok(pairs)
}

/// A pair read, checked and retargeted, not yet written.
struct Prepared {
    settings: PairSettings,
    bvh: Bvh,
    imported: ImportedPair,
}

/// Imports the pairs of `source` into `destination` (created if missing): `NAME.bvh` for each,
/// on `target` at `options.fps`, and `dataset.toml` naming the original songs (absolute paths)
/// with each `NAME.toml`'s offset and the splits described in the module's documentation.
///
/// Everything is checked before anything is written: every `NAME.toml`, every BVH parsed, every
/// song decoded (the offset within it), every motion retargeted and resampled. Each error names
/// the file at fault; a skeleton that retargeting refuses gives its message. `on_pair` is called
/// (from worker threads) as each pair is prepared. Returns the pairs, sorted by name.
///
/// # Errors
/// A frame rate `options.fps` that BVH cannot hold ([`DatasetError::Edit`] naming `source`);
/// those of [`list_pairs`], [`read_motion`], the song's decoding, [`DatasetError::Retarget`],
/// [`DatasetError::Edit`] (resampling), a destination that is the source folder, and writing.
pub fn import(
    source: &Path,
    destination: &Path,
    target: &Skeleton,
    options: &BvhImportOptions,
    on_pair: impl Fn(&ImportedPair) + Sync,
) -> Result<Vec<ImportedPair>, DatasetError> {
    check_fps(source, options.fps)?;
    let pairs = list_pairs(source)?;
    if let (Ok(from), Ok(to)) = (source.canonicalize(), destination.canonicalize())
        && from == to
    {
        return Err(DatasetError::Format {
            path: destination.to_path_buf(),
            expected: "a destination other than the source folder (its BVH files would be \
                       overwritten)"
                .into(),
        });
    }
    let settings = pairs
        .iter()
        .map(read_settings)
        .collect::<Result<Vec<_>, _>>()?;
    let splits = assign_splits(&pairs, &settings);
    let work: Vec<(&BvhPair, PairSettings, Split)> = pairs
        .iter()
        .zip(settings)
        .zip(splits)
        .map(|((pair, settings), split)| (pair, settings, split))
        .collect();
    let prepared: Vec<Prepared> =
        parallel_map(&work, options.threads, |(pair, settings, split)| {
            let done = prepare(pair, settings.clone(), *split, destination, target, options)?;
            on_pair(&done.imported);
            Ok::<_, DatasetError>(done)
        })
        .into_iter()
        .collect::<Result<_, _>>()?;
    std::fs::create_dir_all(destination).map_err(|error| DatasetError::io(destination, error))?;
    let write_options = WriteOptions {
        precision: options.precision,
    };
    parallel_map(&prepared, options.threads, |done| {
        done.bvh.save(&done.imported.path, &write_options)
    })
    .into_iter()
    .collect::<Result<Vec<()>, _>>()?;
    let manifest = Manifest {
        pairs: prepared
            .iter()
            .zip(&pairs)
            .map(|(done, pair)| ManifestPair {
                motion: PathBuf::from(format!("{}.bvh", done.imported.name)),
                audio: std::path::absolute(&pair.audio).unwrap_or_else(|_| pair.audio.clone()),
                audio_offset_s: done.settings.audio_offset_s,
                split: Some(done.imported.split),
                style: done.settings.style.clone(),
            })
            .collect(),
    };
    manifest.write(&destination.join(MANIFEST_FILE))?;
    Ok(prepared.into_iter().map(|done| done.imported).collect())
}

/// The frame rate to write, checked before any pair is read (the resampler's own check would
/// name the first pair, not the option): positive, finite and within the range a BVH frame
/// time can hold.
fn check_fps(source: &Path, fps: f64) -> Result<(), DatasetError> {
    use bvh::limits::{MAX_FPS, MIN_FPS};
    let problem = if !(fps.is_finite() && fps > 0.0) {
        Some(bvh::EditError::InvalidFrameRate { fps })
    } else if !(MIN_FPS..=MAX_FPS).contains(&fps) {
        Some(bvh::EditError::FrameRateOutOfRange {
            fps,
            min: MIN_FPS,
            max: MAX_FPS,
        })
    } else {
        None
    };
    problem.map_or(Ok(()), |source_error| {
        Err(DatasetError::Edit {
            path: source.to_path_buf(),
            source: source_error,
        })
    })
}

/// The splits: the ones `NAME.toml` names; for the rest, training when any pair names one, else
/// one in [`VALIDATION_SHARE`] held out by style.
fn assign_splits(pairs: &[BvhPair], settings: &[PairSettings]) -> Vec<Split> {
    if settings.iter().any(|s| s.split.is_some()) {
        return settings
            .iter()
            .map(|s| s.split.unwrap_or(Split::Train))
            .collect();
    }
    let styles: Vec<(&str, &str)> = pairs
        .iter()
        .zip(settings)
        .map(|(pair, s)| (pair.name.as_str(), s.style.as_deref().unwrap_or("")))
        .collect();
    split_by_style(&styles, pairs.len() / VALIDATION_SHARE)
}

/// The pair's `NAME.toml`, or the defaults without one.
fn read_settings(pair: &BvhPair) -> Result<PairSettings, DatasetError> {
    match &pair.settings_file {
        Some(path) => PairSettings::from_toml(&read_text(path, FileKind::Manifest)?, path),
        None => Ok(PairSettings::default()),
    }
}

fn prepare(
    pair: &BvhPair,
    settings: PairSettings,
    split: Split,
    destination: &Path,
    target: &Skeleton,
    options: &BvhImportOptions,
) -> Result<Prepared, DatasetError> {
    let source = read_motion(&pair.motion)?;
    if source.motion.frame_count() == 0 {
        return Err(DatasetError::Format {
            path: pair.motion.clone(),
            expected: "a motion of at least 1 frame, found 0".into(),
        });
    }
    check_song(pair, &settings)?;
    let edit_error = |source| DatasetError::Edit {
        path: pair.motion.clone(),
        source,
    };
    let resampled = if (source.motion.fps() - options.fps).abs() < 1e-6 * options.fps {
        source.clone()
    } else {
        source.resample(options.fps).map_err(edit_error)?
    };
    let retargeted = retarget::retarget(&resampled, target, &options.retarget).map_err(|e| {
        DatasetError::Retarget {
            path: pair.motion.clone(),
            source: e,
        }
    })?;
    let mut bvh = retargeted.bvh;
    bvh.motion.frame_time = 1.0 / options.fps;
    let imported = ImportedPair {
        name: pair.name.clone(),
        path: destination.join(format!("{}.bvh", pair.name)),
        source_frames: source.motion.frame_count(),
        source_fps: source.motion.fps(),
        frames: bvh.motion.frame_count(),
        mapped_joints: retargeted.report.pairs.len(),
        joints_at_rest: retargeted.report.at_rest.len(),
        leg_ratio: retargeted.report.leg_ratio,
        split,
        style: settings.style.clone(),
    };
    Ok(Prepared {
        settings,
        bvh,
        imported,
    })
}

/// The song: a non-empty regular file that decodes, with the offset inside it.
fn check_song(pair: &BvhPair, settings: &PairSettings) -> Result<(), DatasetError> {
    check_file(&pair.audio, FileKind::Audio)?;
    let duration = song_duration(&pair.audio).map_err(|source| DatasetError::Audio {
        path: pair.audio.clone(),
        source,
    })?;
    if settings.audio_offset_s >= duration {
        return Err(DatasetError::Format {
            path: pair
                .settings_file
                .clone()
                .unwrap_or_else(|| pair.motion.clone()),
            expected: format!(
                "an audio_offset_s within the song {} ({duration:.2} s long), found {} s",
                pair.audio.display(),
                settings.audio_offset_s
            ),
        });
    }
    Ok(())
}

fn song_duration(path: &Path) -> Result<f64, AudioError> {
    let report = decode_mono_chunks(path, &DecodeOptions::default(), |_| {}, |_| {})?;
    if report.source_frames == 0 {
        return Err(AudioError::NoSamples {
            path: path.to_path_buf(),
        });
    }
    Ok(report.source_frames as f64 / f64::from(report.source_sample_rate))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn settings_parse_and_refuse_unknown_keys_and_bad_values() {
        let path = Path::new("set/a.toml");
        let s =
            PairSettings::from_toml("style = \"waltz\"\noffset_s = 1.5\nsplit = \"val\"\n", path)
                .unwrap();
        assert_eq!(s.style.as_deref(), Some("waltz"));
        assert_eq!(s.audio_offset_s, 1.5);
        assert_eq!(s.split, Some(Split::Val));
        assert_eq!(
            PairSettings::from_toml("audio_offset_s = 2.0", path)
                .unwrap()
                .audio_offset_s,
            2.0
        );
        for (text, want) in [
            ("tempo = 120", "unknown field `tempo`"),
            ("offset_s = -1.0", "0 s or more, found -1"),
            ("offset_s = nan", "found NaN"),
            ("split = \"dev\"", "line 1"),
            ("style = \" \"", "a style that is not empty"),
            ("offset_s = \"soon\"", "line 1"),
        ] {
            let error = PairSettings::from_toml(text, path).unwrap_err().to_string();
            assert!(error.starts_with("set/a.toml: "), "{error}");
            assert!(error.contains(want), "{text}: {error}");
        }
    }

    #[test]
    fn one_pair_in_eight_is_held_out_unless_a_pair_names_its_split() {
        let pairs: Vec<BvhPair> = (0..16)
            .map(|n| BvhPair {
                name: format!("p{n:02}"),
                motion: format!("p{n:02}.bvh").into(),
                audio: format!("p{n:02}.wav").into(),
                settings_file: None,
            })
            .collect();
        let mut settings = vec![PairSettings::default(); 16];
        let splits = assign_splits(&pairs, &settings);
        assert_eq!(splits.iter().filter(|s| **s == Split::Val).count(), 2);
        assert_eq!(&splits[14..], [Split::Val, Split::Val]);
        assert!(
            assign_splits(&pairs[..7], &settings[..7])
                .iter()
                .all(|s| *s == Split::Train)
        );
        settings[3].split = Some(Split::Test);
        let splits = assign_splits(&pairs, &settings);
        assert_eq!(splits[3], Split::Test);
        assert_eq!(splits.iter().filter(|s| **s != Split::Train).count(), 1);
    }

    #[test]
    fn a_frame_rate_bvh_cannot_hold_is_refused_naming_the_folder_before_any_pair_is_read() {
        let dir = tempfile::tempdir().unwrap();
        let destination = dir.path().join("out");
        for (fps, want) in [
            (0.0, "invalid frame rate 0"),
            (f64::NAN, "invalid frame rate NaN"),
            (1e9, "is out of range"),
        ] {
            let options = BvhImportOptions {
                fps,
                ..BvhImportOptions::default()
            };
            // The folder is empty: a check after listing the pairs would say so instead.
            let error = import(
                dir.path(),
                &destination,
                &Skeleton::default(),
                &options,
                |_| {},
            )
            .unwrap_err()
            .to_string();
            assert!(
                error.starts_with(&dir.path().display().to_string()),
                "{error}"
            );
            assert!(error.contains(want), "{fps}: {error}");
        }
        assert!(!destination.exists());
    }

    #[test]
    fn a_bvh_without_a_song_and_an_empty_folder_are_named() {
        let dir = tempfile::tempdir().unwrap();
        let error = list_pairs(dir.path()).unwrap_err().to_string();
        assert!(error.contains("no sequences or pairs found"), "{error}");
        std::fs::write(dir.path().join("a.bvh"), "HIERARCHY").unwrap();
        std::fs::write(dir.path().join("a.mp3"), "x").unwrap();
        std::fs::write(dir.path().join("b.bvh"), "HIERARCHY").unwrap();
        let error = list_pairs(dir.path()).unwrap_err().to_string();
        assert!(
            error.contains("b.bvh: expected a song beside the BVH"),
            "{error}"
        );
        std::fs::write(dir.path().join("b.WAV"), "x").unwrap();
        std::fs::write(dir.path().join("c.toml"), "").unwrap();
        let error = list_pairs(dir.path()).unwrap_err().to_string();
        assert!(error.contains("c.toml: expected"), "{error}");
        std::fs::remove_file(dir.path().join("c.toml")).unwrap();
        std::fs::write(dir.path().join("a.toml"), "").unwrap();
        let pairs = list_pairs(dir.path()).unwrap();
        assert_eq!(pairs.len(), 2);
        assert_eq!(pairs[0].settings_file, Some(dir.path().join("a.toml")));
        assert_eq!(pairs[1].audio, dir.path().join("b.WAV"));
    }
}
