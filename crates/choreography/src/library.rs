//! The trained generator: the unit library (every training dance, its beats cut into units),
//! the transition graph and the music-to-motion match, with saving and loading.
//!
//! A library folder holds `library.json` (format, skeleton, units, graph, match, floor) and
//! the motion of every training dance as two NumPy files: `rotations.npy` (`int16`,
//! `[frames, joints, 3]`: the `x, y, z` of each unit quaternion times 32767, `w >= 0` implied;
//! about 0.004 degrees of error) and `root.npy` (`float32`, `[frames, 3]`, the root's world
//! position). Both load in numpy.

use std::path::{Path, PathBuf};

use bvh::Bvh;
use rotations::{DQuat, DVec3, make_hemisphere_continuous};
use serde::{Deserialize, Serialize};

use crate::clip::{Clip, heading, unwrap_angles};
use crate::error::{ChoreographyError, Result};
use crate::graph::{Graph, GraphOptions, GraphStats, build_graph};
use crate::matching::{Matcher, Standardiser};
use crate::music::{MUSIC_DIM, analyse_song};
use crate::npy;
use crate::units::{MOTION_DIM, Unit, cut_units};

/// The `format` of `library.json`.
pub const FORMAT: &str = "choreo-choreography";
/// The version of the folder layout.
pub const VERSION: u32 = 1;
const LIBRARY_FILE: &str = "library.json";
const ROTATIONS_FILE: &str = "rotations.npy";
const ROOT_FILE: &str = "root.npy";
const QUANTUM: f64 = 32767.0;

/// One training pair as the library learns from it.
#[derive(Debug, Clone)]
pub struct TrainingPair {
    /// Its name, e.g. `DANCE_W_3`.
    pub name: String,
    /// The dance with its root translation (not centred).
    pub motion: Bvh,
    /// The song, mono, from the moment of motion frame 0.
    pub samples: Vec<f32>,
    /// Its sample rate.
    pub sample_rate: u32,
    /// The dance's style (e.g. `waltz`, `cha-cha`), if known: kept with its clip.
    pub style: Option<String>,
}

impl TrainingPair {
    /// Its clip and the analysis of its song: all the library needs of it, without the
    /// samples (a minute of song is 5 MB; a data set's samples need not all be in memory).
    ///
    /// # Errors
    /// A motion that is no clip, or a song that cannot be analysed, named by the pair.
    pub fn analyse(&self) -> Result<AnalysedPair> {
        let clip = Clip::from_bvh(&self.name, &self.motion)?;
        let song = analyse_song(&self.samples, self.sample_rate, false)
            .map_err(|e| ChoreographyError::clip(&self.name, e.to_string()))?;
        Ok(AnalysedPair {
            name: self.name.clone(),
            motion: self.motion.clone(),
            style: self.style.clone(),
            clip,
            song,
        })
    }
}

/// A training pair after [`TrainingPair::analyse`]: its dance, its clip and its song's beats
/// and sound, without the song's samples.
#[derive(Debug, Clone)]
pub struct AnalysedPair {
    /// Its name, e.g. `DANCE_W_3`.
    pub name: String,
    /// The dance with its root translation (not centred).
    pub motion: Bvh,
    /// The dance's style, if known.
    pub style: Option<String>,
    /// The dance as a clip (poses, heading, root path).
    pub clip: Clip,
    /// The song's beats, metre and per-beat sound, from the moment of motion frame 0.
    pub song: crate::music::SongAnalysis,
}

/// The floor area the training dancers used: the bounding box of their roots' horizontal
/// positions.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Floor {
    /// Smallest `x` and `z`.
    #[serde(deserialize_with = "crate::exact_array::exactly")]
    pub min: [f64; 2],
    /// Largest `x` and `z`.
    #[serde(deserialize_with = "crate::exact_array::exactly")]
    pub max: [f64; 2],
}

impl Floor {
    /// How far `(x, z)` lies outside the area (0 inside).
    pub fn outside(&self, x: f64, z: f64) -> f64 {
        let dx = (self.min[0] - x).max(x - self.max[0]).max(0.0);
        let dz = (self.min[1] - z).max(z - self.max[1]).max(0.0);
        dx.hypot(dz)
    }

    /// The centre of the area.
    pub fn centre(&self) -> [f64; 2] {
        [
            (self.min[0] + self.max[0]) / 2.0,
            (self.min[1] + self.max[1]) / 2.0,
        ]
    }
}

/// Progress of [`Library::train`]: `(pairs analysed, pairs)`.
pub type TrainProgress<'a> = &'a mut dyn FnMut(usize, usize);

/// The trained generator.
#[derive(Debug, Clone)]
pub struct Library {
    /// The skeleton every clip is on (no frames).
    pub skeleton: Bvh,
    /// The training dances.
    pub clips: Vec<Clip>,
    /// Their beats.
    pub units: Vec<Unit>,
    /// Which unit may follow which.
    pub graph: Graph,
    /// The music-to-motion match.
    pub matcher: Matcher,
    /// The training floor area.
    pub floor: Floor,
    /// The graph's options when it was built.
    pub graph_options: GraphOptions,
    /// Standardised music descriptor per unit (derived, not stored).
    pub(crate) unit_music: Vec<[f32; MUSIC_DIM]>,
    /// Standardised motion descriptor per unit (derived, not stored).
    pub(crate) unit_motion: Vec<[f32; MOTION_DIM]>,
    /// A score added to each unit by the search (derived, not stored; empty: none): how a
    /// direction such as an energy favours some units ([`crate::energy`]).
    pub(crate) unit_bias: Vec<f64>,
}

#[derive(Serialize, Deserialize)]
struct LibraryFile {
    format: String,
    version: u32,
    skeleton: String,
    fps: f64,
    clips: Vec<ClipEntry>,
    units: Vec<Unit>,
    graph: Graph,
    graph_options: GraphOptions,
    matcher: Matcher,
    floor: Floor,
    stats: GraphStats,
}

#[derive(Serialize, Deserialize)]
struct ClipEntry {
    name: String,
    frames: usize,
    /// Absent in libraries built before clips had styles (they load, styleless).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    style: Option<String>,
}

impl Library {
    /// Learns a library from training pairs: every dance cut at its beats, the graph, the
    /// match. Pairs are analysed on up to `threads` threads; `on_progress(done, total)`.
    pub fn train(
        pairs: &[TrainingPair],
        graph_options: &GraphOptions,
        threads: usize,
        on_progress: TrainProgress,
    ) -> Result<Library> {
        let first = pairs
            .first()
            .ok_or_else(|| ChoreographyError::NoData("no training pairs".into()))?;
        check_skeletons(pairs.iter().map(|p| (&p.name, &p.motion)), &first.name)?;
        let analysed = analyse_pairs(pairs, threads.max(1), on_progress)?;
        Library::learn(&analysed, graph_options)
    }

    /// [`Library::train`] on pairs already analysed (see [`TrainingPair::analyse`], which a
    /// caller can run as each song is decoded, so that no two songs' samples need be in
    /// memory at once).
    pub fn learn(pairs: &[AnalysedPair], graph_options: &GraphOptions) -> Result<Library> {
        let first = pairs
            .first()
            .ok_or_else(|| ChoreographyError::NoData("no training pairs".into()))?;
        check_skeletons(pairs.iter().map(|p| (&p.name, &p.motion)), &first.name)?;
        let skeleton = Bvh {
            skeleton: first.motion.skeleton.clone(),
            motion: bvh::Motion {
                frame_time: first.motion.motion.frame_time,
                channels: first.motion.motion.channels,
                values: Vec::new(),
            },
        };
        let mut clips = Vec::new();
        let mut units = Vec::new();
        let mut boundaries = Vec::new();
        for (index, pair) in pairs.iter().enumerate() {
            let mut clip = pair.clip.clone();
            clip.style = pair.style.clone();
            let cut = cut_units(index, &clip, &pair.motion, &pair.song, units.len());
            units.extend(cut.units);
            boundaries.extend(cut.boundaries);
            clips.push(clip);
        }
        if units.is_empty() {
            return Err(ChoreographyError::NoData(
                "no beat of any training dance could be used".into(),
            ));
        }
        let graph = build_graph(&units, &boundaries, graph_options);
        let matcher = Matcher::fit(&units);
        let floor = floor_of(&clips);
        Ok(Library::assemble(
            skeleton,
            clips,
            units,
            graph,
            matcher,
            floor,
            *graph_options,
        ))
    }

    fn assemble(
        skeleton: Bvh,
        clips: Vec<Clip>,
        units: Vec<Unit>,
        graph: Graph,
        matcher: Matcher,
        floor: Floor,
        graph_options: GraphOptions,
    ) -> Library {
        let unit_music = units
            .iter()
            .map(|u| matcher.music.apply(&u.music))
            .collect();
        let unit_motion = units
            .iter()
            .map(|u| matcher.motion.apply(&u.motion))
            .collect();
        Library {
            skeleton,
            clips,
            units,
            graph,
            matcher,
            floor,
            graph_options,
            unit_music,
            unit_motion,
            unit_bias: Vec::new(),
        }
    }

    /// Frames per second of the clips.
    pub fn fps(&self) -> f64 {
        self.clips.first().map_or(30.0, |c| c.fps)
    }

    /// The graph's figures.
    pub fn stats(&self) -> GraphStats {
        self.graph.stats(&self.units)
    }

    /// Saves the library into the folder `dir`, replacing it whole: the files are written into
    /// a new folder beside it that is renamed into place, so a crash leaves either the old
    /// library or the new one.
    pub fn save(&self, dir: impl AsRef<Path>) -> Result<()> {
        let dir = dir.as_ref();
        let files = self.to_files()?;
        let parent = dir
            .parent()
            .filter(|p| !p.as_os_str().is_empty())
            .unwrap_or(Path::new("."));
        std::fs::create_dir_all(parent).map_err(|e| ChoreographyError::io(parent, e))?;
        // Dropped uncommitted (an error), the temporary folder is removed.
        let folder =
            atomic_file::AtomicDir::create(dir).map_err(|e| ChoreographyError::io(dir, e))?;
        for (file, bytes) in &files {
            folder
                .write_file(file, bytes)
                .map_err(|e| ChoreographyError::io(&dir.join(file), e))?;
        }
        folder.commit().map_err(|e| ChoreographyError::io(dir, e))
    }

    /// The files of the library folder: name and bytes.
    pub fn to_files(&self) -> Result<Vec<(&'static str, Vec<u8>)>> {
        let skeleton = self
            .skeleton
            .to_bvh_string(&bvh::WriteOptions::default())
            .map_err(|e| ChoreographyError::format(Path::new(LIBRARY_FILE), e.to_string()))?;
        let file = LibraryFile {
            format: FORMAT.into(),
            version: VERSION,
            skeleton,
            fps: self.fps(),
            clips: self
                .clips
                .iter()
                .map(|c| ClipEntry {
                    name: c.name.clone(),
                    frames: c.frames,
                    style: c.style.clone(),
                })
                .collect(),
            units: self.units.clone(),
            graph: self.graph.clone(),
            graph_options: self.graph_options,
            matcher: self.matcher.clone(),
            floor: self.floor,
            stats: self.stats(),
        };
        let json = serde_json::to_vec(&file)
            .map_err(|e| ChoreographyError::format(Path::new(LIBRARY_FILE), e.to_string()))?;
        let joints = self.clips.first().map_or(0, |c| c.joints);
        let frames: usize = self.clips.iter().map(|c| c.frames).sum();
        let mut quantised = Vec::with_capacity(frames * joints * 3);
        let mut root = Vec::with_capacity(frames * 3);
        for clip in &self.clips {
            for q in &clip.rotations {
                let q = if q.w < 0.0 { -*q } else { *q };
                quantised.extend([q.x, q.y, q.z].map(|v| (v * QUANTUM).round() as i16));
            }
            root.extend(
                clip.root
                    .iter()
                    .flat_map(|p| [p.x as f32, p.y as f32, p.z as f32]),
            );
        }
        Ok(vec![
            (LIBRARY_FILE, json),
            (
                ROTATIONS_FILE,
                npy::write(&quantised, &[frames as u64, joints as u64, 3])?,
            ),
            (ROOT_FILE, npy::write(&root, &[frames as u64, 3])?),
        ])
    }

    /// Loads the library folder `dir`. Its files are read as any model directory's are
    /// ([`thesis_files::read_bytes`]): regular files only, opened without waiting (a FIFO
    /// planted there is refused, not waited on), of bounded size.
    pub fn load(dir: impl AsRef<Path>) -> Result<Library> {
        let dir = dir.as_ref();
        let read = |name: &str| -> Result<Vec<u8>> {
            let path = dir.join(name);
            thesis_files::read_bytes(&path).map_err(|error| match error {
                thesis_files::FileError::Io { path, source } => {
                    ChoreographyError::Io { path, source }
                }
                other => ChoreographyError::format(&path, other.to_string()),
            })
        };
        Library::from_files(
            dir,
            &read(LIBRARY_FILE)?,
            &read(ROTATIONS_FILE)?,
            &read(ROOT_FILE)?,
        )
    }

    /// Whether `dir` looks like a library folder (has its `library.json`).
    pub fn exists_in(dir: impl AsRef<Path>) -> bool {
        Library::file_in(dir).is_file()
    }

    /// The `library.json` of the library folder `dir`, the file that says a library is there.
    pub fn file_in(dir: impl AsRef<Path>) -> PathBuf {
        dir.as_ref().join(LIBRARY_FILE)
    }

    /// The library from the bytes of its three files (`dir` names them in errors).
    pub fn from_files(dir: &Path, json: &[u8], rotations: &[u8], root: &[u8]) -> Result<Library> {
        let json_path = dir.join(LIBRARY_FILE);
        let file: LibraryFile = serde_json::from_slice(json)
            .map_err(|e| ChoreographyError::format(&json_path, e.to_string()))?;
        if file.format != FORMAT || file.version != VERSION {
            return Err(ChoreographyError::format(
                &json_path,
                format!(
                    "format {:?} version {}, expected {FORMAT:?} version {VERSION}",
                    file.format, file.version
                ),
            ));
        }
        let skeleton = Bvh::parse(&file.skeleton)?;
        let rotating = skeleton.skeleton.rotating_joints();
        if rotating.first() != Some(&0) {
            return Err(ChoreographyError::format(
                &json_path,
                "the skeleton's root joint has no rotation channels",
            ));
        }
        let joints = rotating.len();
        check_library(&json_path, &file)?;
        // Bounded by check_library: every clip's frames, summed without overflow.
        let frames: usize = file.clips.iter().map(|c| c.frames).sum();
        let rotations_path = dir.join(ROTATIONS_FILE);
        let quantised: Vec<i16> = npy::read(
            &rotations_path,
            rotations,
            &[frames as u64, joints as u64, 3],
        )?;
        let root_path = dir.join(ROOT_FILE);
        let root: Vec<f32> = npy::read(&root_path, root, &[frames as u64, 3])?;
        if !root.iter().all(|v| v.is_finite()) {
            return Err(ChoreographyError::format(&root_path, "non-finite values"));
        }
        let mut clips = Vec::new();
        let mut offset = 0;
        for entry in &file.clips {
            let mut rotations = vec![DQuat::IDENTITY; entry.frames * joints];
            for joint in 0..joints {
                let mut track: Vec<DQuat> = (0..entry.frames)
                    .map(|f| {
                        let at = ((offset + f) * joints + joint) * 3;
                        let [x, y, z] = [0, 1, 2].map(|n| f64::from(quantised[at + n]) / QUANTUM);
                        let w = (1.0 - x * x - y * y - z * z).max(0.0).sqrt();
                        DQuat::from_xyzw(x, y, z, w).normalize()
                    })
                    .collect();
                make_hemisphere_continuous(&mut track);
                for (f, q) in track.into_iter().enumerate() {
                    rotations[f * joints + joint] = q;
                }
            }
            let root: Vec<DVec3> = (offset..offset + entry.frames)
                .map(|f| {
                    DVec3::new(
                        root[f * 3].into(),
                        root[f * 3 + 1].into(),
                        root[f * 3 + 2].into(),
                    )
                })
                .collect();
            let yaw = unwrap_angles((0..entry.frames).map(|f| heading(rotations[f * joints])));
            clips.push(Clip {
                name: entry.name.clone(),
                fps: file.fps,
                frames: entry.frames,
                joints,
                rotations,
                root,
                yaw,
                style: entry.style.clone(),
            });
            offset += entry.frames;
        }
        Ok(Library::assemble(
            skeleton,
            clips,
            file.units,
            file.graph,
            file.matcher,
            file.floor,
            file.graph_options,
        ))
    }
}

/// Everything `library.json` says is usable: counts and indices point at what exists, numbers
/// are finite and in range, and the graph's edges lead to units. A tampered or damaged file is
/// refused here, naming what is wrong, rather than making synthesis panic or dance NaNs.
fn check_library(path: &Path, file: &LibraryFile) -> Result<()> {
    let bad = |what: String| ChoreographyError::format(path, what);
    let fps = file.fps;
    if !(fps.is_finite() && (bvh::limits::MIN_FPS..=bvh::limits::MAX_FPS).contains(&fps)) {
        return Err(bad(format!(
            "fps {fps:?}, expected {} to {} (the frame rates of BVH files)",
            bvh::limits::MIN_FPS,
            bvh::limits::MAX_FPS
        )));
    }
    check_clips(&file.clips).map_err(bad)?;
    check_units(file).map_err(bad)?;
    check_graph(&file.graph, file.units.len()).map_err(bad)?;
    check_matcher(&file.matcher).map_err(bad)?;
    let floor = [file.floor.min, file.floor.max].concat();
    if !floor.iter().all(|v| v.is_finite()) || !file.graph_options.max_distance.is_finite() {
        return Err(bad("non-finite floor or graph options".into()));
    }
    Ok(())
}

/// At least one clip, each of at least 2 frames, and a frame count that sums.
fn check_clips(clips: &[ClipEntry]) -> std::result::Result<(), String> {
    if clips.is_empty() {
        return Err("no clips".into());
    }
    if let Some(clip) = clips.iter().find(|c| c.frames < 2) {
        return Err(format!("clip {} has {} frames", clip.name, clip.frames));
    }
    clips
        .iter()
        .try_fold(0usize, |sum, c| sum.checked_add(c.frames))
        .map(|_| ())
        .ok_or_else(|| "the clips' frame counts overflow".to_string())
}

/// At least one unit, each inside its clip, in a bar of 2 to 4 beats, with finite numbers.
fn check_units(file: &LibraryFile) -> std::result::Result<(), String> {
    let units = file.units.len();
    if units == 0 {
        return Err("no units".into());
    }
    for (index, unit) in file.units.iter().enumerate() {
        let Some(clip) = file.clips.get(unit.clip) else {
            return Err(format!("unit {index} names clip {}", unit.clip));
        };
        let duration = (clip.frames - 1) as f64 / file.fps;
        let times_ok =
            unit.start_s >= 0.0 && unit.end_s > unit.start_s && unit.end_s <= duration + 1e-6;
        let bar_ok =
            (2..=4).contains(&unit.beats_per_bar) && unit.bar_position < unit.beats_per_bar;
        let finite = unit.music.iter().chain(&unit.motion).all(|v| v.is_finite())
            && unit.displacement.iter().all(|v| v.is_finite())
            && unit.turn.is_finite();
        if !times_ok || !bar_ok || !finite || unit.next.is_some_and(|n| n >= units) {
            return Err(format!("unit {index} is inconsistent"));
        }
    }
    Ok(())
}

/// One edge list per unit, every edge to a unit that exists, at a finite distance. A unit
/// without edges is a dead end, which synthesis jumps out of.
fn check_graph(graph: &Graph, units: usize) -> std::result::Result<(), String> {
    if graph.edges.len() != units {
        return Err(format!(
            "{} edge lists for {units} units",
            graph.edges.len()
        ));
    }
    for (from, edges) in graph.edges.iter().enumerate() {
        if let Some(edge) = edges.iter().find(|e| e.to >= units) {
            return Err(format!(
                "unit {from} has an edge to unit {}, which does not exist",
                edge.to
            ));
        }
        if edges
            .iter()
            .any(|e| !(e.distance.is_finite() && e.distance >= 0.0))
        {
            return Err(format!("unit {from} has an edge of no finite distance"));
        }
    }
    Ok(())
}

/// The match's dimensions, finite weights and positive deviations.
fn check_matcher(m: &Matcher) -> std::result::Result<(), String> {
    let ridge = (MUSIC_DIM + 1) * MOTION_DIM;
    let standardiser_ok = |s: &Standardiser, dim: usize| {
        s.mean.len() == dim
            && s.std.len() == dim
            && s.mean.iter().all(|v| v.is_finite())
            && s.std.iter().all(|v| v.is_finite() && *v > 0.0)
    };
    if m.ridge.len() != ridge
        || !standardiser_ok(&m.music, MUSIC_DIM)
        || !standardiser_ok(&m.motion, MOTION_DIM)
    {
        return Err("the match has the wrong dimensions or non-finite values".into());
    }
    if !m.ridge.iter().all(|v| v.is_finite()) || !m.ridge_lambda.is_finite() {
        return Err("the match has non-finite weights".into());
    }
    Ok(())
}

fn floor_of(clips: &[Clip]) -> Floor {
    let mut floor = Floor {
        min: [f64::INFINITY; 2],
        max: [f64::NEG_INFINITY; 2],
    };
    for p in clips.iter().flat_map(|c| &c.root) {
        floor.min = [floor.min[0].min(p.x), floor.min[1].min(p.z)];
        floor.max = [floor.max[0].max(p.x), floor.max[1].max(p.z)];
    }
    floor
}

/// Every pair's skeleton must be the first's (`first` names it in the error).
fn check_skeletons<'a>(
    mut pairs: impl Iterator<Item = (&'a String, &'a Bvh)>,
    first: &str,
) -> Result<()> {
    let Some((_, reference)) = pairs.next() else {
        return Ok(());
    };
    for (name, motion) in pairs {
        if motion.skeleton != reference.skeleton {
            return Err(ChoreographyError::clip(
                name,
                format!("its skeleton differs from that of {first}"),
            ));
        }
    }
    Ok(())
}

/// Per pair, its clip and the analysis of its song; in parallel.
fn analyse_pairs(
    pairs: &[TrainingPair],
    threads: usize,
    on_progress: TrainProgress,
) -> Result<Vec<AnalysedPair>> {
    parallel::parallel_map_with_progress(pairs, threads, TrainingPair::analyse, on_progress)
        .into_iter()
        .collect()
}

/// Where a model directory keeps its choreography library.
pub fn library_dir(model_dir: &Path) -> PathBuf {
    model_dir.join("choreography")
}
