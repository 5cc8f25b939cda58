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

use crate::beats::{bas_bailando, bas_fact, beat_period, clip_beats, kinematic_beats};
use crate::features::{FeatureConfig, motion_features};
use crate::fid::{FeatureSet, diversity, fid, fid_halves, normalise};
use crate::motion::PointMotion;
use crate::scores::MotionScores;
use crate::style::StyleClassifier;
use crate::style_eval::{StyleConfusion, share_as, window_styles};
use crate::tempo::{tempo_from_periods, time_scale};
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

/// Kinetic and geometric feature windows of a set of motions, in motion order.
#[derive(Debug, Clone, Default)]
struct Features {
    kinetic: FeatureSet,
    geometric: FeatureSet,
}

impl Features {
    fn of<'a>(
        motions: impl Iterator<Item = &'a PointMotion>,
        config: &FeatureConfig,
        warnings: &mut Vec<String>,
    ) -> Features {
        let mut out = Features::default();
        for motion in motions {
            match motion_features(motion, config, warnings) {
                Ok(f) => {
                    out.kinetic.extend(f.kinetic);
                    out.geometric.extend(f.geometric);
                }
                Err(e) => warnings.push(format!("features: {e}")),
            }
        }
        out
    }
}

/// What every row is scored against: the songs, the ground truth's scores, the reference
/// features and the distances between the real dances.
struct Context<'a> {
    songs: &'a [EvalSong],
    truth: Vec<MotionScores>,
    config: FeatureConfig,
    reference: Features,
    real_distances: BTreeMap<(usize, usize), Option<f64>>,
    style: Option<&'a StyleClassifier>,
}

impl<'a> Context<'a> {
    fn new(input: &EvalInput<'a>, warnings: &mut Vec<String>) -> Context<'a> {
        let config = FeatureConfig::default();
        let songs = input.songs;
        let mut scratch = Vec::new();
        Context {
            songs,
            truth: songs
                .iter()
                .map(|s| MotionScores::compute(&s.real, &s.music_beats))
                .collect(),
            config,
            reference: Features::of(input.reference.iter(), &config, warnings),
            real_distances: pair_distances(
                &songs.iter().map(|s| Some(&s.real)).collect::<Vec<_>>(),
                &mut scratch,
            ),
            style: input.style,
        }
    }

    /// The song whose beats a row with music offset `shift` uses for song `i`; `None` for a
    /// nonzero offset that comes round to song `i` itself (one song; or, with two songs, the
    /// swapped ground-truth row's "swapped" column), where a swapped score would be the own.
    fn music(&self, i: usize, shift: usize) -> Option<&'a EvalSong> {
        let n = self.songs.len();
        if n == 0 || (shift > 0 && shift.is_multiple_of(n)) {
            return None;
        }
        Some(&self.songs[(i + shift) % n])
    }

    fn score_row(
        &self,
        name: &str,
        motions: &[Option<&PointMotion>],
        stretched: &[Option<(PointMotion, PointMotion)>],
        shift: usize,
        asked_style: Option<&str>,
    ) -> RowSummary {
        let mut warnings = Vec::new();
        check_length(
            name,
            "motions",
            motions.len(),
            self.songs.len(),
            &mut warnings,
        );
        if !stretched.is_empty() {
            check_length(
                name,
                "stretched",
                stretched.len(),
                self.songs.len(),
                &mut warnings,
            );
        }
        let mut per_song: Vec<SongScores> = (0..self.songs.len())
            .map(|i| {
                let motion = motions.get(i).copied().flatten();
                let pair = stretched.get(i).and_then(Option::as_ref);
                self.score_song(i, motion, pair, shift)
            })
            .collect();
        let style_confusion = self
            .style
            .map(|classifier| style_scores(classifier, motions, asked_style, &mut per_song));
        let songs_available = per_song.iter().filter(|s| s.available).count();
        if songs_available < self.songs.len() {
            warnings.push(format!(
                "{} of {} songs have no dance",
                self.songs.len() - songs_available,
                self.songs.len()
            ));
        }
        let present: Vec<&PointMotion> = (0..self.songs.len())
            .filter_map(|i| motions.get(i).copied().flatten())
            .collect();
        let features = Features::of(present.iter().copied(), &self.config, &mut warnings);
        let (fid_k, div_k) = distribution(
            "kinetic",
            &self.reference.kinetic,
            &features.kinetic,
            &mut warnings,
        );
        let (fid_g, div_g) = distribution(
            "geometric",
            &self.reference.geometric,
            &features.geometric,
            &mut warnings,
        );
        let padded: Vec<Option<&PointMotion>> = (0..self.songs.len())
            .map(|i| motions.get(i).copied().flatten())
            .collect();
        RowSummary {
            name: name.to_string(),
            songs_available,
            mean: mean_scores(per_song.iter().filter(|s| s.available)),
            per_style: per_style(&per_song),
            fid_k,
            fid_g,
            div_k,
            div_g,
            feature_windows: features.kinetic.len(),
            music_sensitivity: music_sensitivity(&padded, &self.real_distances, &mut warnings),
            per_song,
            asked_style: asked_style.map(str::to_string),
            style_confusion,
            warnings: dedup(warnings),
        }
    }

    fn score_song(
        &self,
        i: usize,
        motion: Option<&PointMotion>,
        stretched: Option<&(PointMotion, PointMotion)>,
        shift: usize,
    ) -> SongScores {
        let song = &self.songs[i];
        let (own, swapped) = (self.music(i, shift), self.music(i, shift + 1));
        let mut out = SongScores {
            song: song.name.clone(),
            style: song.style.clone(),
            own_music: own.map(|s| s.name.clone()),
            swapped_music: swapped.map(|s| s.name.clone()),
            ..SongScores::default()
        };
        let Some(motion) = motion else {
            return out;
        };
        out.available = true;
        let mut w = Vec::new();
        if own.is_none() {
            w.push("no song to score against".into());
        }
        if swapped.is_none() {
            w.push("only one song: no swapped song".into());
        }
        let scores = MotionScores::compute(motion, own.map_or(&[][..], |s| &s.music_beats));
        w.extend(scores.warnings.iter().cloned());
        let kinematic = kinematic_beats(motion, &mut Vec::new());
        let music = |song: Option<&EvalSong>, w: &mut Vec<String>| {
            song.map(|s| {
                music_scores(
                    kinematic.as_deref(),
                    scores.tempo_period_s,
                    motion.duration(),
                    &s.music_beats,
                    w,
                )
            })
            .unwrap_or_default()
        };
        let own_music = music(own, &mut Vec::new());
        let swapped_music = music(swapped, &mut w);
        out.scores = combine(&scores, &self.truth[i], &own_music, &swapped_music, &mut w);
        if let Some(pair) = stretched {
            let test = slow_fast(motion, pair, &mut w);
            out.scores.slow_fast_error = mean_some([test.error_slow, test.error_fast]);
            out.scores.slow_fast_within_5pct = test
                .error_slow
                .zip(test.error_fast)
                .map(|(a, b)| indicator(a.max(b) <= TOLERANCE));
            out.slow_fast = Some(test);
        }
        out.warnings = dedup(w);
        out
    }

    fn reference_halves(&self, warnings: &mut Vec<String>) -> (Option<f64>, Option<f64>) {
        let mut halves = |set: &[Vec<f64>]| {
            fid_halves(set, warnings).unwrap_or_else(|e| {
                warnings.push(format!("FID of halves: {e}"));
                None
            })
        };
        (
            halves(&self.reference.kinetic),
            halves(&self.reference.geometric),
        )
    }
}

/// Sets every available song's style share (recognised as `asked`, else as the song's style)
/// and gives the row's confusion of target against recognised style.
fn style_scores(
    classifier: &StyleClassifier,
    motions: &[Option<&PointMotion>],
    asked: Option<&str>,
    per_song: &mut [SongScores],
) -> StyleConfusion {
    let mut dances = Vec::new();
    for (song, motion) in per_song.iter_mut().zip(motions) {
        let Some(motion) = motion else { continue };
        let target = asked.unwrap_or(&song.style).to_string();
        if let Some(classes) = window_styles(classifier, motion, &mut song.warnings) {
            song.scores.style_share = share_as(classifier, &classes, &target, &mut song.warnings);
            dances.push((target, classes));
        }
    }
    StyleConfusion::of(
        classifier,
        dances.iter().map(|(s, c)| (s.as_str(), c.as_slice())),
    )
}

fn check_length(row: &str, what: &str, len: usize, songs: usize, warnings: &mut Vec<String>) {
    if len != songs {
        warnings.push(format!(
            "row {row:?}: {len} {what} for {songs} songs (missing ones count as not available, \
             extra ones are ignored)"
        ));
    }
}

/// The music-following scores of one motion against one song's beats.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct MusicScores {
    /// [`bas_bailando`].
    pub bas_bailando: Option<f64>,
    /// [`bas_fact`].
    pub bas_fact: Option<f64>,
    /// Motion period / beat period.
    pub tempo_ratio: Option<f64>,
    /// Distance of the ratio to a whole number (at least 1).
    pub tempo_distance_to_whole: Option<f64>,
    /// 1 within [`TOLERANCE`] of a whole number of beats, else 0.
    pub tempo_within_5pct: Option<f64>,
}

/// Music-following scores of a motion (its kinematic beats and dominant period, computed
/// once) against `music_beats_s`, clipped to the motion's `duration_s` as
/// [`MotionScores::compute`] does, so that against the own song they equal its values.
pub fn music_scores(
    kinematic_beats_s: Option<&[f64]>,
    motion_period_s: Option<f64>,
    duration_s: f64,
    music_beats_s: &[f64],
    warnings: &mut Vec<String>,
) -> MusicScores {
    let music = clip_beats(music_beats_s, duration_s);
    let (bas_b, bas_f) = match kinematic_beats_s {
        Some(k) => (
            bas_bailando(k, &music, warnings),
            bas_fact(k, &music, warnings),
        ),
        None => (None, None),
    };
    let tempo = motion_period_s.and_then(|p| tempo_from_periods(p, beat_period(&music), warnings));
    MusicScores {
        bas_bailando: bas_b.filter(|v| v.is_finite()),
        bas_fact: bas_f.filter(|v| v.is_finite()),
        tempo_ratio: tempo.map(|t| t.ratio),
        tempo_distance_to_whole: tempo.map(|t| t.distance_to_whole),
        tempo_within_5pct: tempo.map(|t| indicator(within_whole(t.ratio, t.distance_to_whole))),
    }
}

/// Whether a tempo ratio is within [`TOLERANCE`] of its whole number of beats.
pub fn within_whole(ratio: f64, distance_to_whole: f64) -> bool {
    distance_to_whole <= TOLERANCE * ratio.round().max(1.0)
}

fn indicator(b: bool) -> f64 {
    if b { 1.0 } else { 0.0 }
}

/// One song's [`Scores`] from the motion's per-motion scores, the ground truth's, and the
/// music scores against the own and the swapped song.
fn combine(
    s: &MotionScores,
    truth: &MotionScores,
    own: &MusicScores,
    swapped: &MusicScores,
    w: &mut Vec<String>,
) -> Scores {
    let mut r = |name: &str, x: Option<f64>, t: Option<f64>| ratio(name, x, t, w);
    Scores {
        mean_joint_speed: s.mean_joint_speed,
        speed_ratio: r("speed", s.mean_joint_speed, truth.mean_joint_speed),
        mean_pose_distance: s.mean_pose_distance,
        spread_ratio: r("spread", s.mean_pose_distance, truth.mean_pose_distance),
        bas_bailando: Versus::new(own.bas_bailando, swapped.bas_bailando),
        bas_fact: Versus::new(own.bas_fact, swapped.bas_fact),
        tempo_ratio: Versus::new(own.tempo_ratio, swapped.tempo_ratio),
        tempo_distance_to_whole: Versus::new(
            own.tempo_distance_to_whole,
            swapped.tempo_distance_to_whole,
        ),
        tempo_within_5pct: Versus::new(own.tempo_within_5pct, swapped.tempo_within_5pct),
        jerk: s.jerk,
        jerk_ratio: r("jerk", s.jerk, truth.jerk),
        pfc: s.pfc,
        pfc_ratio: r("PFC", s.pfc, truth.pfc),
        foot_skating: s.foot_skating,
        foot_skating_ratio: r("foot skating", s.foot_skating, truth.foot_skating),
        root_speed: s.root_speed,
        root_speed_ratio: r("root speed", s.root_speed, truth.root_speed),
        turning_rate: s.turning_rate,
        turning_ratio: r("turning", s.turning_rate, truth.turning_rate),
        slow_fast_error: None,
        slow_fast_within_5pct: None,
        style_share: None,
    }
}

/// `value / truth`; `None` when either is missing, and a warning when the ground truth is 0.
fn ratio(name: &str, value: Option<f64>, truth: Option<f64>, w: &mut Vec<String>) -> Option<f64> {
    let (v, t) = value.zip(truth)?;
    if t == 0.0 {
        w.push(format!("{name} ratio: the ground truth's value is 0"));
        return None;
    }
    Some(v / t).filter(|x| x.is_finite())
}

/// The slow/fast test of one song ([`SlowFast`]).
pub fn slow_fast(
    original: &PointMotion,
    stretched: &(PointMotion, PointMotion),
    w: &mut Vec<String>,
) -> SlowFast {
    let test = |motion: &PointMotion, rate: f64, w: &mut Vec<String>| {
        let scale = time_scale(original, motion, w);
        let expected = 1.0 / rate;
        (scale, scale.map(|s| (s - expected).abs() / expected))
    };
    let (scale_slow, error_slow) = test(&stretched.0, STRETCH_RATES[0], w);
    let (scale_fast, error_fast) = test(&stretched.1, STRETCH_RATES[1], w);
    SlowFast {
        scale_slow,
        scale_fast,
        error_slow,
        error_fast,
    }
}

/// FID against the reference and diversity of a row's features (normalised by the
/// reference), `(fid, div)`.
fn distribution(
    kind: &str,
    reference: &[Vec<f64>],
    row: &[Vec<f64>],
    w: &mut Vec<String>,
) -> (Option<f64>, Option<f64>) {
    let mut local = Vec::new();
    let fid = fid(reference, row, &mut local).unwrap_or_else(|e| {
        local.push(format!("FID: {e}"));
        None
    });
    let div = if reference.is_empty() || row.is_empty() {
        local.push("diversity: no reference or no row features".into());
        None
    } else {
        match normalise(reference, row) {
            Ok(n) => diversity(&n.generated, &mut local).unwrap_or(None),
            Err(e) => {
                local.push(format!("diversity: {e}"));
                None
            }
        }
    };
    w.extend(local.into_iter().map(|m| format!("{kind} {m}")));
    (fid, div)
}

/// [`crate::sensitivity::mean_joint_distance`] for every pair `i < j` of available motions.
/// Each motion's pose-only positions are computed once (`mean_joint_distance` would redo that
/// for every pair: 3.4 s a row for 43 songs of 3 minutes); [`pose_distance`] is the same
/// formula, summed in the same order.
fn pair_distances(
    motions: &[Option<&PointMotion>],
    w: &mut Vec<String>,
) -> BTreeMap<(usize, usize), Option<f64>> {
    let poses: Vec<Option<PointMotion>> = motions
        .iter()
        .map(|m| {
            m.filter(|m| m.check_frames("mean joint distance", 1, w))
                .map(PointMotion::pose_only)
        })
        .collect();
    let mut out = BTreeMap::new();
    for i in 0..motions.len() {
        for j in i + 1..motions.len() {
            if motions[i].is_none() || motions[j].is_none() {
                continue;
            }
            let d = match (&poses[i], &poses[j]) {
                (Some(a), Some(b)) => pose_distance(a, b, w),
                _ => None,
            };
            out.insert((i, j), d);
        }
    }
    out
}

/// `mean_joint_distance` of two pose-only, checked motions: `mean over f < min(frames) and
/// points p of |qa[f][p] - qb[f][p]|`; `None` and a warning when the skeletons differ.
fn pose_distance(qa: &PointMotion, qb: &PointMotion, w: &mut Vec<String>) -> Option<f64> {
    if qa.point_count() != qb.point_count() {
        w.push(format!(
            "mean joint distance: {}",
            crate::MetricsError::SkeletonMismatch {
                left: qa.point_count(),
                right: qb.point_count(),
            }
        ));
        return None;
    }
    if (qa.fps - qb.fps).abs() > 1e-6 * qa.fps {
        w.push(format!(
            "mean joint distance: the motions have different rates ({} and {} fps)",
            qa.fps, qb.fps
        ));
    }
    let frames = qa.frames.min(qb.frames);
    let d = crate::signal::mean((0..frames).flat_map(|f| {
        qa.frame(f)
            .iter()
            .zip(qb.frame(f))
            .map(|(x, y)| (*x - *y).length())
    }));
    d.filter(|d| d.is_finite())
}

/// Music sensitivity: the mean over pairs of the row's pair distance over the real one.
fn music_sensitivity(
    motions: &[Option<&PointMotion>],
    real: &BTreeMap<(usize, usize), Option<f64>>,
    w: &mut Vec<String>,
) -> Option<f64> {
    if motions.len() < 2 {
        w.push("music sensitivity: needs at least 2 songs".into());
        return None;
    }
    let row = pair_distances(motions, w);
    let ratios = row.iter().filter_map(|(pair, d)| {
        let t = real.get(pair).copied().flatten().filter(|t| *t > 0.0)?;
        Some(d.as_ref()? / t)
    });
    let sensitivity = mean_some(ratios.map(Some));
    if sensitivity.is_none() {
        w.push("music sensitivity: no pair of songs with both dances".into());
    }
    sensitivity.filter(|v| v.is_finite())
}

fn mean_scores<'a>(songs: impl Iterator<Item = &'a SongScores>) -> Scores {
    let scores: Vec<&Scores> = songs.map(|s| &s.scores).collect();
    Scores::mean(&scores)
}

fn per_style(songs: &[SongScores]) -> BTreeMap<String, Scores> {
    let mut styles: BTreeMap<String, Vec<&SongScores>> = BTreeMap::new();
    for s in songs.iter().filter(|s| s.available) {
        styles.entry(s.style.clone()).or_default().push(s);
    }
    styles
        .into_iter()
        .map(|(style, songs)| (style, mean_scores(songs.into_iter())))
        .collect()
}

/// The mean of the defined, finite values; `None` when there is none.
fn mean_some(values: impl IntoIterator<Item = Option<f64>>) -> Option<f64> {
    crate::signal::mean(values.into_iter().flatten().filter(|v| v.is_finite()))
}

fn dedup(warnings: Vec<String>) -> Vec<String> {
    let mut out: Vec<String> = Vec::new();
    for w in warnings {
        if !out.contains(&w) {
            out.push(w);
        }
    }
    out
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
