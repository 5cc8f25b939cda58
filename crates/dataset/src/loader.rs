//! Loading a data set: per pair, the motion at the model's frame rate, centred, its quaternion
//! features, and the `stft755` features of exactly the same moments of the song.

use crate::cache::{CachedFeatures, content_hash, entry_path, read_entry, write_entry};
use crate::source::{FileKind, check_file, check_if_present, read_motion};
use crate::{DatasetError, MANIFEST_FILE, Manifest, Split};
use audio_features::{DecodeOptions, FeatureConfig, Features, features_from, load_mono};
use bvh::{Bvh, Quaternions};
use parallel::{default_threads, parallel_map};
use std::path::{Path, PathBuf};

/// Audio extensions of the stem-pair layout, in order of preference.
const AUDIO_EXTENSIONS: [&str; 4] = ["wav", "flac", "ogg", "mp3"];

/// Motion and audio lengths that differ by more than this many seconds are reported.
pub const LENGTH_MISMATCH_S: f64 = 1.0;

/// One motion + audio pair of a data set, before loading.
#[derive(Debug, Clone, PartialEq)]
pub struct PairSource {
    /// The motion file's stem, e.g. `DANCE_W_3`.
    pub name: String,
    /// The BVH file.
    pub motion: PathBuf,
    /// The song.
    pub audio: PathBuf,
    /// Seconds into the song at which motion frame 0 is heard.
    pub audio_offset_s: f64,
    /// Its split, if the data set assigns one.
    pub split: Option<Split>,
    /// Its style: the manifest's, else the one its Dance-with-Melody name says
    /// ([`crate::style_from_name`]), else `None`.
    pub style: Option<String>,
}

impl PairSource {
    /// The split the pair belongs to: a pair the data set assigns none is a training pair
    /// (the one place that rule is written).
    pub fn split_or_train(&self) -> Split {
        self.split.unwrap_or(Split::Train)
    }
}

/// A data set folder: its pairs, from `dataset.toml` or from stem pairs.
#[derive(Debug, Clone, PartialEq)]
pub struct DataSet {
    /// The folder.
    pub root: PathBuf,
    /// The pairs, in manifest order or sorted by name.
    pub pairs: Vec<PairSource>,
}

impl DataSet {
    /// The pairs of `split` (a pair without one is a training pair), in the data set's order.
    pub fn pairs(&self, split: Split) -> impl Iterator<Item = &PairSource> {
        self.pairs
            .iter()
            .filter(move |p| p.split_or_train() == split)
    }

    /// Opens `root`: its `dataset.toml` if there is one, else every `name.bvh` that has a
    /// `name.{wav,flac,ogg,mp3}` beside it (offset 0).
    ///
    /// Every motion and song that exists must be a regular file within its size cap
    /// ([`crate::MAX_BVH_BYTES`], [`crate::MAX_AUDIO_BYTES`]): a manifest naming `/dev/zero`
    /// or a FIFO is an error here, before anything opens it. Missing files are reported when
    /// they are loaded.
    pub fn open(root: &Path) -> Result<DataSet, DatasetError> {
        let manifest_path = root.join(MANIFEST_FILE);
        let pairs = if manifest_path.is_file() {
            let manifest = Manifest::read(&manifest_path)?;
            manifest
                .pairs
                .into_iter()
                .map(|pair| {
                    let name = stem(&pair.motion);
                    PairSource {
                        style: pair
                            .style
                            .or_else(|| crate::style_from_name(&name).map(str::to_string)),
                        name,
                        motion: root.join(&pair.motion),
                        audio: root.join(&pair.audio),
                        audio_offset_s: pair.audio_offset_s,
                        split: pair.split,
                    }
                })
                .collect()
        } else {
            stem_pairs(root)?
        };
        if pairs.is_empty() {
            return Err(DatasetError::Empty(root.to_path_buf()));
        }
        for pair in &pairs {
            check_if_present(&pair.motion, FileKind::Motion)?;
            check_if_present(&pair.audio, FileKind::Audio)?;
        }
        Ok(DataSet {
            root: root.to_path_buf(),
            pairs,
        })
    }

    /// Loads every pair (in parallel); see [`load_pair`].
    pub fn load(&self, options: &LoadOptions) -> Result<Vec<LoadedPair>, DatasetError> {
        let cache_dir = options.cache_dir_for(&self.root);
        parallel_map(&self.pairs, options.threads, |pair| {
            load_pair_cached(pair, options, &cache_dir)
        })
        .into_iter()
        .collect()
    }
}

fn stem(path: &Path) -> String {
    path.file_stem()
        .map(|stem| stem.to_string_lossy().into_owned())
        .unwrap_or_default()
}

fn stem_pairs(root: &Path) -> Result<Vec<PairSource>, DatasetError> {
    let entries = std::fs::read_dir(root).map_err(|error| DatasetError::io(root, error))?;
    let mut pairs = Vec::new();
    for entry in entries {
        let motion = entry.map_err(|error| DatasetError::io(root, error))?.path();
        if motion
            .extension()
            .is_none_or(|ext| !ext.eq_ignore_ascii_case("bvh"))
        {
            continue;
        }
        let audio = AUDIO_EXTENSIONS
            .iter()
            .map(|ext| motion.with_extension(ext))
            .find(|candidate| candidate.is_file());
        if let Some(audio) = audio {
            let name = stem(&motion);
            pairs.push(PairSource {
                style: crate::style_from_name(&name).map(str::to_string),
                name,
                motion,
                audio,
                audio_offset_s: 0.0,
                split: None,
            });
        }
    }
    pairs.sort_by(|a, b| a.name.cmp(&b.name));
    Ok(pairs)
}

/// Options of [`DataSet::load`].
#[derive(Debug, Clone, PartialEq)]
pub struct LoadOptions {
    /// The audio features; their `fps` is also the motion's frame rate (thesis: 26).
    pub features: FeatureConfig,
    /// Where computed features are kept; `None`: `<data set>/.choreo-cache`.
    pub cache_dir: Option<PathBuf>,
    /// Worker threads (default: the machine's parallelism).
    pub threads: usize,
}

impl Default for LoadOptions {
    fn default() -> LoadOptions {
        LoadOptions {
            features: FeatureConfig::default(),
            cache_dir: None,
            threads: default_threads(),
        }
    }
}

impl LoadOptions {
    fn cache_dir_for(&self, root: &Path) -> PathBuf {
        self.cache_dir
            .clone()
            .unwrap_or_else(|| root.join(".choreo-cache"))
    }
}

/// One loaded pair: motion frames and audio feature rows that belong to the same moments.
#[derive(Debug, Clone, PartialEq)]
pub struct LoadedPair {
    /// The pair's name.
    pub name: String,
    /// Its split, if assigned.
    pub split: Option<Split>,
    /// The motion at `features.fps`, centred (no root translation), trimmed to `frames`.
    pub motion: Bvh,
    /// Its quaternion features, `frames` frames.
    pub quaternions: Quaternions,
    /// `stft755` rows: row `i` is the slice starting at sample
    /// `floor((audio_offset_s + i / fps) * sample_rate)`.
    pub audio_features: Features,
    /// Frames of both, the shorter of motion and audio.
    pub frames: usize,
    /// Duration of the motion before trimming, in seconds.
    pub motion_seconds: f64,
    /// Duration of the song after the offset, in seconds.
    pub audio_seconds: f64,
    /// Whether the audio features came from the cache (nothing was decoded).
    pub cache_hit: bool,
}

impl LoadedPair {
    /// `Some(motion - audio seconds)` when they differ by more than [`LENGTH_MISMATCH_S`].
    pub fn length_mismatch_s(&self) -> Option<f64> {
        let difference = self.motion_seconds - self.audio_seconds;
        (difference.abs() > LENGTH_MISMATCH_S).then_some(difference)
    }
}

/// Loads one pair, with the cache of `options` (see [`DataSet::load`]).
pub fn load_pair(
    pair: &PairSource,
    root: &Path,
    options: &LoadOptions,
) -> Result<LoadedPair, DatasetError> {
    load_pair_cached(pair, options, &options.cache_dir_for(root))
}

fn load_pair_cached(
    pair: &PairSource,
    options: &LoadOptions,
    cache_dir: &Path,
) -> Result<LoadedPair, DatasetError> {
    let config = &options.features;
    let fps = f64::from(config.fps);
    let motion = read_motion(&pair.motion)?
        .resample(fps)
        .map_err(|source| DatasetError::Edit {
            path: pair.motion.clone(),
            source,
        })?
        .center();
    let motion_frames = motion.motion.frame_count();
    let motion_seconds = motion_frames as f64 / fps;

    check_file(&pair.audio, FileKind::Audio)?;
    let entry = entry_path(
        cache_dir,
        &content_hash(&pair.audio)?,
        pair.audio_offset_s,
        motion_frames,
        config,
    );
    let (cached, cache_hit) = match read_entry(&entry) {
        Some(cached) => (cached, true),
        None => {
            let computed = compute_features(pair, motion_frames, config)?;
            write_entry(&entry, &computed)?;
            (computed, false)
        }
    };
    let frames = cached.features.frames.min(motion_frames);
    Ok(LoadedPair {
        name: pair.name.clone(),
        split: pair.split,
        quaternions: trimmed_quaternions(motion.quaternions(), frames),
        motion: trimmed_motion(motion, frames),
        audio_features: cached.features,
        frames,
        motion_seconds,
        audio_seconds: cached.audio_seconds,
        cache_hit,
    })
}

/// Decodes the song and computes the features of at most `motion_frames` frames from the
/// offset: fewer when the song ends first.
fn compute_features(
    pair: &PairSource,
    motion_frames: usize,
    config: &FeatureConfig,
) -> Result<CachedFeatures, DatasetError> {
    let audio_error = |source| DatasetError::Audio {
        path: pair.audio.clone(),
        source,
    };
    let (audio, _report) = load_mono(
        &pair.audio,
        Some(config.sample_rate),
        &DecodeOptions::default(),
    )
    .map_err(audio_error)?;
    let audio_seconds = (audio.duration_seconds() - pair.audio_offset_s).max(0.0);
    let audio_frames = (audio_seconds * f64::from(config.fps)).ceil() as usize;
    let frames = motion_frames.min(audio_frames);
    let features =
        features_from(&audio.samples, pair.audio_offset_s, frames, config).map_err(audio_error)?;
    Ok(CachedFeatures {
        features,
        audio_seconds,
    })
}

fn trimmed_motion(mut bvh: Bvh, frames: usize) -> Bvh {
    bvh.motion.values.truncate(frames * bvh.motion.channels);
    bvh
}

fn trimmed_quaternions(mut quaternions: Quaternions, frames: usize) -> Quaternions {
    quaternions
        .values
        .truncate(frames * quaternions.joints.len() * 4);
    quaternions.frame_count = frames;
    quaternions
}
