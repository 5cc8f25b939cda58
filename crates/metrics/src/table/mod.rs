//! The evaluation table of issue 11: every metric of this crate for every row (ground truth,
//! generators, controls) over a set of songs, against the own song and against a swapped song.
//!
//! [`evaluate`] takes the motions (it generates nothing) and gives an [`EvalTable`]: per row
//! the means over songs, a per-style and a per-song breakdown, and the set-level scores (FID,
//! diversity, music sensitivity). Every value is `Option` (JSON `null`, never NaN), with the
//! reason in a `warnings` list. [`crate::report`] renders the table as markdown and text (the
//! report folder with its plots is `choreo-evaluation`'s).
//!
//! Rows: **ground truth** (the songs' real dances) first, then the given rows in order, then
//! **ground truth against a swapped song**: the real dance of song `i` scored with the beats of
//! song `i + 1` (cyclically). "Swapped" for every row means the song after the row's own music
//! (for the swapped row, song `i + 2`). With one song there is nothing to swap: the swapped
//! values are `null`, with a warning.

mod context;
mod music;

use crate::beats::{bas_bailando, bas_fact, beat_period, clip_beats, kinematic_beats};
use crate::features::{FeatureConfig, motion_features};
use crate::fid::{FeatureSet, diversity, fid, fid_halves, normalise};
use crate::motion::PointMotion;
use crate::scores::MotionScores;
use crate::style::StyleClassifier;
use crate::style_eval::{StyleConfusion, share_as, window_styles};
use crate::tempo::{tempo_from_periods, time_scale};
use context::*;
use music::*;
pub use music::{MusicScores, music_scores, slow_fast, within_whole};
use serde::Serialize;
use std::collections::BTreeMap;

/// Name of the row of the songs' real dances.
pub const GROUND_TRUTH: &str = "ground truth";
/// Name of the row of the real dances scored against the next song's beats.
pub const SWAPPED_GROUND_TRUTH: &str = "ground truth against a swapped song";
/// The rates of the slow/fast test, in the order of [`EvalRow::stretched`]: a song
/// time-stretched to rate `r` (0.8 = slower) should give a dance scaled by `1 / r`.
pub const STRETCH_RATES: [f64; 2] = [0.8, 1.25];
/// Relative tolerance of the "within 5 %" shares (tempo and slow/fast test).
pub const TOLERANCE: f64 = 0.05;

/// One song of the evaluation: its beats and its real dance.
#[derive(Debug, Clone, PartialEq)]
pub struct EvalSong {
    /// The song's name (e.g. the data set's sequence name).
    pub name: String,
    /// The dance style (e.g. "waltz"), for the per-style breakdown.
    pub style: String,
    /// Music beats, seconds from the motion's frame 0.
    pub music_beats: Vec<f64>,
    /// The ground-truth dance.
    pub real: PointMotion,
}

/// One row of the table: a generator's (or a control's) dance of every song.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct EvalRow {
    /// The row's name, e.g. "choreography", "thesis", "mean pose".
    pub name: String,
    /// One dance per song, in the order of [`EvalInput::songs`] (`None`: not available).
    pub motions: Vec<Option<PointMotion>>,
    /// Per song, the dances of the song time-stretched by [`STRETCH_RATES`] (0.8, then 1.25);
    /// empty: the slow/fast test was not run.
    pub stretched: Vec<Option<(PointMotion, PointMotion)>>,
    /// The style the row's generator was asked to dance (`choreo eval --style`): its style
    /// share counts the windows recognised as this style instead of the song's own.
    pub asked_style: Option<String>,
}

/// Everything [`evaluate`] scores.
#[derive(Debug, Clone, Copy)]
pub struct EvalInput<'a> {
    /// The songs, with their real dances.
    pub songs: &'a [EvalSong],
    /// The rows besides the ground truth, in table order.
    pub rows: &'a [EvalRow],
    /// Real dances for the FID statistics (all real dances of the data set), in a fixed order
    /// (the FID of halves splits it in the middle).
    pub reference: &'a [PointMotion],
    /// The style classifier of the style column and confusion ([`crate::style_eval`]);
    /// `None`: no style scores.
    pub style: Option<&'a StyleClassifier>,
}

/// A music-following score against the own song, against a swapped song, and the gap.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize)]
pub struct Versus {
    /// Against the row's own music.
    pub own: Option<f64>,
    /// Against the swapped song's music.
    pub swapped: Option<f64>,
    /// `own - swapped` (in a mean over songs: the mean of the per-song gaps of the songs
    /// where both are defined).
    pub gap: Option<f64>,
}

impl Versus {
    /// Both values and their difference.
    pub fn new(own: Option<f64>, swapped: Option<f64>) -> Versus {
        Versus {
            own,
            swapped,
            gap: own.zip(swapped).map(|(a, b)| a - b),
        }
    }

    /// The mean of each part over `items` (`None` where no item has it).
    pub fn mean<'a>(items: impl Iterator<Item = &'a Versus> + Clone) -> Versus {
        Versus {
            own: mean_some(items.clone().map(|v| v.own)),
            swapped: mean_some(items.clone().map(|v| v.swapped)),
            gap: mean_some(items.map(|v| v.gap)),
        }
    }
}

/// The per-song scores of one row (and, averaged, of a style or of all songs). Ratios are to
/// the ground truth of the same song; a mean of ratios is the mean of the per-song ratios.
#[derive(Debug, Clone, PartialEq, Default, Serialize)]
pub struct Scores {
    /// Mean joint speed, pose only, cm/s ([`crate::liveliness::mean_joint_speed`]).
    pub mean_joint_speed: Option<f64>,
    /// `mean_joint_speed` / the ground truth's.
    pub speed_ratio: Option<f64>,
    /// Mean distance from the mean pose, pose only, cm
    /// ([`crate::liveliness::mean_pose_distance`]).
    pub mean_pose_distance: Option<f64>,
    /// `mean_pose_distance` / the ground truth's.
    pub spread_ratio: Option<f64>,
    /// Bailando's Beat Align Score ([`crate::beats::bas_bailando`]).
    pub bas_bailando: Versus,
    /// FACT's beat alignment score ([`crate::beats::bas_fact`]).
    pub bas_fact: Versus,
    /// Dominant motion period / the music's beat period ([`crate::tempo`]).
    pub tempo_ratio: Versus,
    /// `|ratio - max(round(ratio), 1)|`.
    pub tempo_distance_to_whole: Versus,
    /// 1 when `tempo_distance_to_whole / max(round(ratio), 1) <= 0.05` (the period is within
    /// 5 % of a whole number of beats), else 0; a mean is the share of songs.
    pub tempo_within_5pct: Versus,
    /// Jerk, cm/s^3 ([`crate::quality::jerk`]).
    pub jerk: Option<f64>,
    /// `jerk` / the ground truth's.
    pub jerk_ratio: Option<f64>,
    /// EDGE's Physical Foot Contact score ([`crate::quality::pfc`]).
    pub pfc: Option<f64>,
    /// `pfc` / the ground truth's.
    pub pfc_ratio: Option<f64>,
    /// Share of frame steps with a sliding foot ([`crate::quality::foot_skating`]).
    pub foot_skating: Option<f64>,
    /// `foot_skating` / the ground truth's.
    pub foot_skating_ratio: Option<f64>,
    /// Root horizontal speed, cm/s ([`crate::travel::root_speed`]).
    pub root_speed: Option<f64>,
    /// `root_speed` / the ground truth's.
    pub root_speed_ratio: Option<f64>,
    /// Turning rate, degrees a minute ([`crate::travel::turning_rate`]).
    pub turning_rate: Option<f64>,
    /// `turning_rate` / the ground truth's.
    pub turning_ratio: Option<f64>,
    /// Slow/fast test: mean over both stretched versions of `|scale - 1/rate| * rate`
    /// ([`SlowFast`]).
    pub slow_fast_error: Option<f64>,
    /// Slow/fast test: 1 when both versions are within 5 %, else 0; a mean is the share of
    /// songs.
    pub slow_fast_within_5pct: Option<f64>,
    /// Share of the dance's style windows recognised as the song's style (as the row's asked
    /// style for a `--style` row) by the style classifier ([`crate::style_eval`]).
    pub style_share: Option<f64>,
}

impl Scores {
    /// The mean of every score over `items` (each over the items where it is defined).
    pub fn mean(items: &[&Scores]) -> Scores {
        let m = |f: fn(&Scores) -> Option<f64>| mean_some(items.iter().map(|s| f(s)));
        let v = |f: fn(&Scores) -> &Versus| Versus::mean(items.iter().map(move |s| f(s)));
        Scores {
            mean_joint_speed: m(|s| s.mean_joint_speed),
            speed_ratio: m(|s| s.speed_ratio),
            mean_pose_distance: m(|s| s.mean_pose_distance),
            spread_ratio: m(|s| s.spread_ratio),
            bas_bailando: v(|s| &s.bas_bailando),
            bas_fact: v(|s| &s.bas_fact),
            tempo_ratio: v(|s| &s.tempo_ratio),
            tempo_distance_to_whole: v(|s| &s.tempo_distance_to_whole),
            tempo_within_5pct: v(|s| &s.tempo_within_5pct),
            jerk: m(|s| s.jerk),
            jerk_ratio: m(|s| s.jerk_ratio),
            pfc: m(|s| s.pfc),
            pfc_ratio: m(|s| s.pfc_ratio),
            foot_skating: m(|s| s.foot_skating),
            foot_skating_ratio: m(|s| s.foot_skating_ratio),
            root_speed: m(|s| s.root_speed),
            root_speed_ratio: m(|s| s.root_speed_ratio),
            turning_rate: m(|s| s.turning_rate),
            turning_ratio: m(|s| s.turning_ratio),
            slow_fast_error: m(|s| s.slow_fast_error),
            slow_fast_within_5pct: m(|s| s.slow_fast_within_5pct),
            style_share: m(|s| s.style_share),
        }
    }
}

/// The slow/fast test of one song: [`time_scale`] from the dance of the original song to the
/// dance of each stretched version, against the expected `1 / rate`.
#[derive(Debug, Clone, PartialEq, Default, Serialize)]
pub struct SlowFast {
    /// The measured scale of the 0.8 version (expected 1.25).
    pub scale_slow: Option<f64>,
    /// The measured scale of the 1.25 version (expected 0.8).
    pub scale_fast: Option<f64>,
    /// `|scale_slow - 1.25| / 1.25`.
    pub error_slow: Option<f64>,
    /// `|scale_fast - 0.8| / 0.8`.
    pub error_fast: Option<f64>,
}

/// One row's scores of one song.
#[derive(Debug, Clone, PartialEq, Default, Serialize)]
pub struct SongScores {
    /// The song's name.
    pub song: String,
    /// The song's style.
    pub style: String,
    /// Whether the row has a dance of this song (all scores `null` when not).
    pub available: bool,
    /// The song whose beats count as "own" (the song itself, or the next one in the swapped
    /// ground-truth row); `null` without one.
    pub own_music: Option<String>,
    /// The song whose beats count as "swapped"; `null` with one song.
    pub swapped_music: Option<String>,
    /// The scores.
    #[serde(flatten)]
    pub scores: Scores,
    /// The slow/fast test's details (`null` when not run).
    pub slow_fast: Option<SlowFast>,
    /// Why a value is missing, and other caveats.
    pub warnings: Vec<String>,
}

/// One row of the table.
#[derive(Debug, Clone, PartialEq, Default, Serialize)]
pub struct RowSummary {
    /// The row's name.
    pub name: String,
    /// Songs with a dance in this row.
    pub songs_available: usize,
    /// Means over the songs.
    pub mean: Scores,
    /// Means over the songs of each style.
    pub per_style: BTreeMap<String, Scores>,
    /// Every song.
    pub per_song: Vec<SongScores>,
    /// FID of the kinetic features against the reference ([`fid`]).
    pub fid_k: Option<f64>,
    /// FID of the geometric features against the reference.
    pub fid_g: Option<f64>,
    /// Diversity of the row's kinetic features, normalised by the reference ([`diversity`]).
    pub div_k: Option<f64>,
    /// Diversity of the row's geometric features.
    pub div_g: Option<f64>,
    /// Feature windows of the row's dances.
    pub feature_windows: usize,
    /// Mean over song pairs `i < j` of `mean_joint_distance(dance i, dance j) /
    /// mean_joint_distance(real i, real j)` ([`crate::sensitivity::mean_joint_distance`]).
    pub music_sensitivity: Option<f64>,
    /// The style the row was asked to dance (`--style` rows), else `null`.
    pub asked_style: Option<String>,
    /// Target style (the song's, or the asked one) x recognised style; `null` without a
    /// style classifier.
    pub style_confusion: Option<StyleConfusion>,
    /// Row-level warnings (FID, sensitivity, missing dances).
    pub warnings: Vec<String>,
}

/// The whole evaluation.
#[derive(Debug, Clone, PartialEq, Default, Serialize)]
pub struct EvalTable {
    /// The songs, in order.
    pub songs: Vec<SongInfo>,
    /// The feature windows of FID and diversity.
    pub features: FeatureConfig,
    /// Feature windows of the reference set.
    pub reference_windows: usize,
    /// FID_k between the two halves of the reference ([`fid_halves`]): "as good as real".
    pub fid_halves_k: Option<f64>,
    /// FID_g between the two halves of the reference.
    pub fid_halves_g: Option<f64>,
    /// The rows: ground truth, the given rows, ground truth against a swapped song.
    pub rows: Vec<RowSummary>,
    /// Table-level warnings (the reference set).
    pub warnings: Vec<String>,
}

impl EvalTable {
    /// The row of that name.
    pub fn row(&self, name: &str) -> Option<&RowSummary> {
        self.rows.iter().find(|r| r.name == name)
    }
}

/// A song's name and style.
#[derive(Debug, Clone, PartialEq, Default, Serialize)]
pub struct SongInfo {
    /// Name.
    pub name: String,
    /// Style.
    pub style: String,
}

/// Scores every row of `input` (see the module documentation).
pub fn evaluate(input: &EvalInput) -> EvalTable {
    let mut warnings = Vec::new();
    let context = Context::new(input, &mut warnings);
    let real: Vec<Option<&PointMotion>> = input.songs.iter().map(|s| Some(&s.real)).collect();
    let mut rows = vec![context.score_row(GROUND_TRUTH, &real, &[], 0, None)];
    for row in input.rows {
        let motions: Vec<Option<&PointMotion>> = row.motions.iter().map(Option::as_ref).collect();
        let asked = row.asked_style.as_deref();
        rows.push(context.score_row(&row.name, &motions, &row.stretched, 0, asked));
    }
    rows.push(context.score_row(SWAPPED_GROUND_TRUTH, &real, &[], 1, None));
    let (fid_halves_k, fid_halves_g) = context.reference_halves(&mut warnings);
    EvalTable {
        songs: input
            .songs
            .iter()
            .map(|s| SongInfo {
                name: s.name.clone(),
                style: s.style.clone(),
            })
            .collect(),
        features: context.config,
        reference_windows: context.reference.kinetic.len(),
        fid_halves_k,
        fid_halves_g,
        rows,
        warnings: dedup(warnings),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::DVec3;

    fn wave(frames: usize, phase: f64, fps: f64) -> PointMotion {
        let mut positions = Vec::new();
        for f in 0..frames {
            let t = f as f64 / fps + phase;
            positions.extend([
                DVec3::new(10.0 * t.sin(), 90.0, 3.0 * t),
                DVec3::new(5.0 * (2.0 * t).cos(), 150.0 + t.sin(), 1.0),
            ]);
        }
        PointMotion {
            fps,
            names: vec!["Hips".into(), "Head".into()],
            parents: vec![None, Some(0)],
            frames,
            positions,
            root_yaw: vec![0.0; frames],
        }
    }

    /// The table's pair distance is `mean_joint_distance`, bit for bit.
    #[test]
    fn pair_distances_equal_mean_joint_distance() {
        let (a, b, c) = (
            wave(120, 0.0, 25.0),
            wave(100, 0.7, 25.0),
            wave(90, 1.3, 25.0),
        );
        let pairs = pair_distances(&[Some(&a), None, Some(&b), Some(&c)], &mut Vec::new());
        assert_eq!(pairs.len(), 3);
        let direct = |x: &PointMotion, y: &PointMotion| {
            crate::sensitivity::mean_joint_distance(x, y, &mut Vec::new()).unwrap()
        };
        assert_eq!(pairs[&(0, 2)], direct(&a, &b));
        assert_eq!(pairs[&(0, 3)], direct(&a, &c));
        assert_eq!(pairs[&(2, 3)], direct(&b, &c));
    }
}
