//! The set-level scores: music sensitivity (own song against swapped), the slow/fast test,
//! the distances between dances and their distribution.

use super::*;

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

pub(super) fn indicator(b: bool) -> f64 {
    if b { 1.0 } else { 0.0 }
}

/// One song's [`Scores`] from the motion's per-motion scores, the ground truth's, and the
/// music scores against the own and the swapped song.
pub(super) fn combine(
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
pub(super) fn ratio(
    name: &str,
    value: Option<f64>,
    truth: Option<f64>,
    w: &mut Vec<String>,
) -> Option<f64> {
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
pub(super) fn distribution(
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
pub(super) fn pair_distances(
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
pub(super) fn pose_distance(
    qa: &PointMotion,
    qb: &PointMotion,
    w: &mut Vec<String>,
) -> Option<f64> {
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
pub(super) fn music_sensitivity(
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

pub(super) fn mean_scores<'a>(songs: impl Iterator<Item = &'a SongScores>) -> Scores {
    let scores: Vec<&Scores> = songs.map(|s| &s.scores).collect();
    Scores::mean(&scores)
}

pub(super) fn per_style(songs: &[SongScores]) -> BTreeMap<String, Scores> {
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
pub(super) fn mean_some(values: impl IntoIterator<Item = Option<f64>>) -> Option<f64> {
    crate::signal::mean(values.into_iter().flatten().filter(|v| v.is_finite()))
}

pub(super) fn dedup(warnings: Vec<String>) -> Vec<String> {
    let mut out: Vec<String> = Vec::new();
    for w in warnings {
        if !out.contains(&w) {
            out.push(w);
        }
    }
    out
}
