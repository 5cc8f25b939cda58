//! AIST++ motion features (google/aistplusplus_api, `aist_plusplus/features/kinetic.py`,
//! `manual.py` and `utils.py`) on fixed-length windows: the inputs of FID_k / FID_g and
//! Div_k / Div_g.

use crate::error::MetricsError;
use crate::joints::{Pattern, Side, find};
use crate::motion::PointMotion;
use glam::DVec3;
use std::ops::Range;

/// How motions are cut into feature windows.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct FeatureConfig {
    /// Window length, seconds.
    pub window_s: f64,
    /// Start-to-start step between windows, seconds.
    pub hop_s: f64,
}

impl Default for FeatureConfig {
    /// 5 s windows without overlap (EDGE scores 5 s clips; AIST++ papers use whole
    /// sequences of up to 20 s, which would leave too few samples for a covariance on a
    /// validation set of some 40 dances).
    fn default() -> Self {
        FeatureConfig {
            window_s: 5.0,
            hop_s: 5.0,
        }
    }
}

/// AIST++'s `sliding_window`: velocities and accelerations are averaged over frames
/// `i - 2 ..= i + 2`.
pub const SLIDING_WINDOW: i64 = 2;

/// The frame ranges of the windows of a motion of `frames` frames: full windows of
/// `round(window_s * fps)` frames every `round(hop_s * fps)` frames (a trailing partial window
/// is dropped). A motion shorter than one window gives one window of all its frames (and a
/// warning) if it has at least 3 frames, else none (and a warning).
pub fn windows(
    frames: usize,
    fps: f64,
    config: &FeatureConfig,
    warnings: &mut Vec<String>,
) -> Vec<Range<usize>> {
    let length = (config.window_s * fps).round();
    let hop = (config.hop_s * fps).round();
    if !(length >= 3.0 && hop >= 1.0 && length.is_finite() && hop.is_finite()) {
        warnings.push(format!(
            "features: window of {} s and hop {} s at {fps} fps are too short",
            config.window_s, config.hop_s
        ));
        return Vec::new();
    }
    let (length, hop) = (length as usize, hop as usize);
    if frames < length {
        if frames >= 3 {
            warnings.push(format!(
                "features: the motion ({frames} frames) is shorter than one window \
                 ({length} frames); using one window of all of it"
            ));
            return std::iter::once(0..frames).collect();
        }
        warnings.push(format!(
            "features: the motion has {frames} frames, fewer than the 3 a window needs"
        ));
        return Vec::new();
    }
    (0..=(frames - length) / hop)
        .map(|k| k * hop..k * hop + length)
        .collect()
}

/// Kinetic features of one window (AIST++ `extract_kinetic_features`): for every point `j`,
/// in point order, three values over frames `i = 1 .. T-1` of the window:
///
/// - horizontal kinetic energy `sum_i |v_xz(i)|^2 / (T - 1)` and vertical kinetic energy
///   `sum_i v_y(i)^2 / (T - 1)`, where `v(i) = sum_{k in K(i)} (p[k] - p[k-1]) / (|K(i)| dt)`,
///   `K(i) = {i+s : s in -2..=2, i+s-1 >= 0, i+s < T}` (`calc_average_velocity_*`, Y up);
/// - energy expenditure `sum_i |a(i)| / (T - 1)`, where `a(i) = mean_{k in A(i)} (p[k+1] - 2
///   p[k] + p[k-1]) / dt^2`, `A(i) = {i+s : s in -2..=2, i+s-1 >= 0, i+s+1 < T}`
///   (`calc_average_acceleration`).
///
/// `positions` is `T * points` frame-major. Adaptation: `dt = 1 / fps` of our motion (AIST++
/// passes `1/60`, its data's rate); positions in cm, not metres (the features are normalised
/// by the real set before any distance, which removes the unit). `None` for `T < 3` (where
/// AIST++ divides by zero).
pub fn kinetic_features(positions: &[DVec3], points: usize, fps: f64) -> Option<Vec<f64>> {
    if points == 0 || !positions.len().is_multiple_of(points) {
        return None;
    }
    let t = positions.len() / points;
    if t < 3 || fps.is_nan() || fps <= 0.0 {
        return None;
    }
    let dt = 1.0 / fps;
    let at = |f: i64, j: usize| positions[f as usize * points + j];
    let t = t as i64;
    let mut out = Vec::with_capacity(points * 3);
    for j in 0..points {
        let (mut horizontal, mut vertical, mut expenditure) = (0.0, 0.0, 0.0);
        for i in 1..t {
            let (mut v, mut nv) = (DVec3::ZERO, 0usize);
            let (mut a, mut na) = (DVec3::ZERO, 0usize);
            for s in -SLIDING_WINDOW..=SLIDING_WINDOW {
                let k = i + s;
                if k > 0 && k < t {
                    v += at(k, j) - at(k - 1, j);
                    nv += 1;
                }
                if k > 0 && k + 1 < t {
                    let v2 = (at(k + 1, j) - at(k, j)) / dt;
                    let v1 = (at(k, j) - at(k - 1, j)) / dt;
                    a += (v2 - v1) / dt;
                    na += 1;
                }
            }
            let v = v / (nv as f64 * dt);
            horizontal += v.x * v.x + v.z * v.z;
            vertical += v.y * v.y;
            expenditure += (a / na as f64).length();
        }
        let n = (t - 1) as f64;
        out.extend([horizontal / n, vertical / n, expenditure / n]);
    }
    Some(out)
}

/// Where a SMPL joint of AIST++'s `manual.py` is on our skeleton.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Source {
    /// A point of the motion.
    Point(usize),
    /// The midpoint of two points.
    Mid(usize, usize),
}

impl Source {
    /// The position in one frame's points.
    pub fn at(self, frame: &[DVec3]) -> DVec3 {
        match self {
            Source::Point(p) => frame[p],
            Source::Mid(a, b) => 0.5 * (frame[a] + frame[b]),
        }
    }
}

/// The SMPL joints that the geometric features use, found on a skeleton by name.
///
/// | SMPL | our point (first name pattern that matches, case-insensitive) | Dance-with-Melody | Bandai-Namco |
/// |---|---|---|---|
/// | root | [`PointMotion::root`] ("hips"/"pelvis") | Hips | Hips |
/// | lhip, rhip | "upleg", "upperleg", "thigh", "hip" (not "hips") | LeftUpLeg | UpperLeg_L |
/// | lknee, rknee | "lowerleg", "knee", "shin", "calf", then "leg" (not "upleg"/"upperleg") | LeftLeg | LowerLeg_L |
/// | lankle, rankle | "foot", "ankle" (joints) | LeftFoot | Foot_L |
/// | ltoes, rtoes | "toe" (joints), then "foot"/"toe" end sites | LeftFoot_end | Toes_L |
/// | belly (spine1) | "spine" (first) | Spine | Spine |
/// | chest (spine3) | "chest", "spine2", "spine3"; else the midpoint of belly and neck | mid(Spine, Neck) | Chest |
/// | neck | "neck" (joints) | Neck | Neck |
/// | lshoulder, rshoulder (humerus head) | "upperarm", then "arm" (not "forearm"/"lowerarm"), then "shoulder" | LeftArm | UpperArm_L |
/// | lelbow, relbow | "forearm", "lowerarm", "elbow" | LeftForeArm | LowerArm_L |
/// | lwrist, rwrist | "hand", "wrist" (joints) | LeftHand | Hand_L |
#[derive(Debug, Clone, PartialEq)]
pub struct SmplJoints {
    /// Sources in the order of [`SMPL_NAMES`].
    pub sources: Vec<Source>,
}

/// The SMPL joint names that the geometric features use, in [`SmplJoints::sources`] order.
pub const SMPL_NAMES: [&str; 18] = [
    "root",
    "lhip",
    "rhip",
    "belly",
    "lknee",
    "rknee",
    "lankle",
    "rankle",
    "chest",
    "ltoes",
    "rtoes",
    "neck",
    "lshoulder",
    "rshoulder",
    "lelbow",
    "relbow",
    "lwrist",
    "rwrist",
];

const fn pat(any: &'static [&'static str], not: &'static [&'static str], ends: bool) -> Pattern {
    Pattern { any, not, ends }
}

impl SmplJoints {
    /// Finds every joint of [`SMPL_NAMES`] on `motion`'s skeleton (see the table above).
    pub fn find(motion: &PointMotion) -> Result<SmplJoints, MetricsError> {
        let hip = [pat(
            &["upleg", "upperleg", "thigh", "hip"],
            &["hips"],
            false,
        )];
        let knee = [
            pat(&["lowerleg", "knee", "shin", "calf"], &[], false),
            pat(&["leg"], &["upleg", "upperleg"], false),
        ];
        let ankle = [pat(&["foot", "ankle"], &[], false)];
        let toes = [pat(&["toe"], &[], false), pat(&["foot", "toe"], &[], true)];
        let shoulder = [
            pat(&["upperarm"], &[], false),
            pat(&["arm"], &["forearm", "lowerarm"], false),
            pat(&["shoulder"], &[], false),
        ];
        let elbow = [pat(&["forearm", "lowerarm", "elbow"], &[], false)];
        let wrist = [pat(&["hand", "wrist"], &[], false)];
        let sided = |what: &str, side: Side, patterns: &[Pattern]| {
            find(motion, &format!("SMPL {what}"), Some(side), patterns).map(Source::Point)
        };
        let belly = find(motion, "SMPL belly", None, &[pat(&["spine"], &[], false)])?;
        let neck = find(motion, "SMPL neck", None, &[pat(&["neck"], &[], false)])?;
        let chest = find(
            motion,
            "SMPL chest",
            None,
            &[pat(&["chest", "spine2", "spine3"], &[], false)],
        )
        .map(Source::Point)
        .unwrap_or(Source::Mid(belly, neck));
        let (l, r) = (Side::Left, Side::Right);
        Ok(SmplJoints {
            sources: vec![
                Source::Point(motion.root()),
                sided("lhip", l, &hip)?,
                sided("rhip", r, &hip)?,
                Source::Point(belly),
                sided("lknee", l, &knee)?,
                sided("rknee", r, &knee)?,
                sided("lankle", l, &ankle)?,
                sided("rankle", r, &ankle)?,
                chest,
                sided("ltoes", l, &toes)?,
                sided("rtoes", r, &toes)?,
                Source::Point(neck),
                sided("lshoulder", l, &shoulder)?,
                sided("rshoulder", r, &shoulder)?,
                sided("lelbow", l, &elbow)?,
                sided("relbow", r, &elbow)?,
                sided("lwrist", l, &wrist)?,
                sided("rwrist", r, &wrist)?,
            ],
        })
    }
}

// AIST++'s body sizes, measured on the SMPL rest pose in metres, here in cm.
const SMPL_LSHOULDER: DVec3 = DVec3::new(19.9113488, 23.6807942, -1.80702247);
const SMPL_LELBOW: DVec3 = DVec3::new(45.4445392, 22.1158922, -4.10167128);
const SMPL_RSHOULDER: DVec3 = DVec3::new(-19.1692337, 23.6928746, -1.23055102);
const SMPL_LHIP: DVec3 = DVec3::new(5.64076714, -32.3069185, 1.09197125);
const SMPL_RHIP: DVec3 = DVec3::new(-6.24834076, -33.1302464, 1.50412619);

/// A reference for one geometric feature: a SMPL joint (index into [`SMPL_NAMES`]) or one of
/// `manual.py`'s constant points.
#[derive(Clone, Copy)]
enum R {
    J(usize),
    Zero,
    YUnit,
    MinusYUnit,
    YMin,
}

#[derive(Clone, Copy)]
enum F {
    Move(R, R, R, R, f64),
    NMove(R, R, R, R, f64),
    Plane(R, R, R, R, f64),
    NPlane(R, R, R, R, f64),
    Angle(R, R, R, R, f64, f64),
    Fast(R, f64),
}

/// The 32 boolean pose relations of AIST++ `extract_manual_features`, in its order, with the
/// thresholds as multiples of humerus length `hl`, shoulder width `sw` and hip width `hw`.
fn feature_list(hl: f64, sw: f64, hw: f64) -> Vec<F> {
    use F::*;
    use R::*;
    let j = |name: &str| {
        J(SMPL_NAMES
            .iter()
            .position(|n| *n == name)
            .expect("a SMPL name"))
    };
    vec![
        NMove(j("neck"), j("rhip"), j("lhip"), j("rwrist"), 1.8 * hl),
        NMove(j("neck"), j("lhip"), j("rhip"), j("lwrist"), 1.8 * hl),
        NPlane(j("chest"), j("neck"), j("neck"), j("rwrist"), 0.2 * hl),
        NPlane(j("chest"), j("neck"), j("neck"), j("lwrist"), 0.2 * hl),
        Move(j("belly"), j("chest"), j("chest"), j("rwrist"), 1.8 * hl),
        Move(j("belly"), j("chest"), j("chest"), j("lwrist"), 1.8 * hl),
        Angle(
            j("relbow"),
            j("rshoulder"),
            j("relbow"),
            j("rwrist"),
            0.0,
            110.0,
        ),
        Angle(
            j("lelbow"),
            j("lshoulder"),
            j("lelbow"),
            j("lwrist"),
            0.0,
            110.0,
        ),
        NPlane(
            j("lshoulder"),
            j("rshoulder"),
            j("lwrist"),
            j("rwrist"),
            2.5 * sw,
        ),
        Move(j("lwrist"), j("rwrist"), j("rwrist"), j("lwrist"), 1.4 * hl),
        Move(j("rwrist"), j("root"), j("lwrist"), j("root"), 1.4 * hl),
        Move(j("lwrist"), j("root"), j("rwrist"), j("root"), 1.4 * hl),
        Fast(j("rwrist"), 2.5 * hl),
        Fast(j("lwrist"), 2.5 * hl),
        Plane(j("root"), j("lhip"), j("ltoes"), j("rankle"), 0.38 * hl),
        Plane(j("root"), j("rhip"), j("rtoes"), j("lankle"), 0.38 * hl),
        NPlane(Zero, YUnit, YMin, j("rankle"), 1.2 * hl),
        NPlane(Zero, YUnit, YMin, j("lankle"), 1.2 * hl),
        NPlane(j("lhip"), j("rhip"), j("lankle"), j("rankle"), 2.1 * hw),
        Angle(j("rknee"), j("rhip"), j("rknee"), j("rankle"), 0.0, 110.0),
        Angle(j("lknee"), j("lhip"), j("lknee"), j("lankle"), 0.0, 110.0),
        Fast(j("rankle"), 2.5 * hl),
        Fast(j("lankle"), 2.5 * hl),
        Angle(
            j("neck"),
            j("root"),
            j("rshoulder"),
            j("relbow"),
            25.0,
            180.0,
        ),
        Angle(
            j("neck"),
            j("root"),
            j("lshoulder"),
            j("lelbow"),
            25.0,
            180.0,
        ),
        Angle(j("neck"), j("root"), j("rhip"), j("rknee"), 50.0, 180.0),
        Angle(j("neck"), j("root"), j("lhip"), j("lknee"), 50.0, 180.0),
        Plane(j("rankle"), j("neck"), j("lankle"), j("root"), 0.5 * hl),
        Angle(j("neck"), j("root"), Zero, YUnit, 70.0, 110.0),
        NPlane(Zero, MinusYUnit, YMin, j("rwrist"), -1.2 * hl),
        NPlane(Zero, MinusYUnit, YMin, j("lwrist"), -1.2 * hl),
        Fast(j("root"), 2.3 * hl),
    ]
}

/// Number of geometric features.
pub const GEOMETRIC_FEATURES: usize = 32;

/// Geometric (pose-relation, "manual") features of one window: AIST++
/// `extract_manual_features`, the share of frames `1 .. T-1` in which each of its 32 boolean
/// relations holds (`utils.py`: `distance_from_plane`, `distance_from_plane_normal`,
/// `angle_within_range`, `velocity_direction_above_threshold[_normal]`,
/// `velocity_above_threshold`), on the SMPL joints mapped by [`SmplJoints`]. `y_min` is the
/// lowest point of the frame over all points.
///
/// Adaptations: lengths in cm, so the body sizes `hl` (humerus), `sw` (shoulder width), `hw`
/// (hip width) are AIST++'s SMPL values times 100 (`hl` = 25.6 cm); velocities use the
/// motion's real frame time `1 / fps` where `utils.py` hard-codes `1/120` (on 60 fps data,
/// doubling every velocity). Degenerate geometry (a zero-length direction) makes a relation
/// false, as NaN does in numpy. `None` for `T < 2`.
pub fn geometric_features(
    positions: &[DVec3],
    points: usize,
    fps: f64,
    joints: &SmplJoints,
) -> Option<Vec<f64>> {
    if points == 0 || !positions.len().is_multiple_of(points) || fps.is_nan() || fps <= 0.0 {
        return None;
    }
    let t = positions.len() / points;
    if t < 2 {
        return None;
    }
    let hl = SMPL_LSHOULDER.distance(SMPL_LELBOW);
    let sw = SMPL_LSHOULDER.distance(SMPL_RSHOULDER);
    let hw = SMPL_LHIP.distance(SMPL_RHIP);
    let list = feature_list(hl, sw, hw);
    let dt = 1.0 / fps;
    let mut counts = vec![0usize; list.len()];
    for f in 1..t {
        let cur = &positions[f * points..(f + 1) * points];
        let prev = &positions[(f - 1) * points..f * points];
        let y_min = cur.iter().map(|p| p.y).fold(f64::INFINITY, f64::min);
        let get = |r: R, frame: &[DVec3]| match r {
            R::J(i) => joints.sources[i].at(frame),
            R::Zero => DVec3::ZERO,
            R::YUnit => DVec3::Y,
            R::MinusYUnit => -DVec3::Y,
            R::YMin => DVec3::new(0.0, y_min, 0.0),
        };
        let c = |r: R| get(r, cur);
        let p = |r: R| get(r, prev);
        for (count, feature) in counts.iter_mut().zip(&list) {
            let holds = match *feature {
                F::Move(j1, j2, moving, _unused, th) => {
                    // manual.py's f_move calls velocity_direction_above_threshold(j1, j1_prev,
                    // j2, j2_prev, j3, j3_prev): the third joint moves, the fourth is unused.
                    let velocity = (c(moving) - c(j1)) - (p(moving) - p(j1));
                    let direction = c(j2) - c(j1);
                    velocity.dot(direction) / direction.length() / dt > th
                }
                F::NMove(j1, j2, j3, j4, th) => {
                    let velocity = (c(j4) - c(j1)) - (p(j4) - p(j1));
                    let direction = (c(j3) - c(j1)).cross(c(j2) - c(j1));
                    velocity.dot(direction) / direction.length() / dt > th
                }
                F::Plane(a, b, cc, pp, th) => {
                    let cross = (c(cc) - c(a)).cross(c(b) - c(a));
                    cross.dot(c(pp) - c(a)) / cross.length() > th
                }
                F::NPlane(n1, n2, a, pp, th) => {
                    let normal = c(n2) - c(n1);
                    normal.dot(c(pp) - c(a)) / normal.length() > th
                }
                F::Angle(j1, j2, k1, k2, lo, hi) => {
                    let j = c(j2) - c(j1);
                    let k = c(k2) - c(k1);
                    let angle = (j.dot(k) / (j.length() * k.length())).acos().to_degrees();
                    angle > lo && angle < hi
                }
                F::Fast(j1, th) => (c(j1) - p(j1)).length() / dt > th,
            };
            if holds {
                *count += 1;
            }
        }
    }
    Some(counts.iter().map(|&n| n as f64 / (t - 1) as f64).collect())
}

/// The kinetic and geometric feature vectors of every window of a motion.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct MotionFeatures {
    /// One kinetic vector (3 per point) per window.
    pub kinetic: Vec<Vec<f64>>,
    /// One geometric vector ([`GEOMETRIC_FEATURES`] values) per window.
    pub geometric: Vec<Vec<f64>>,
}

/// Features of every window ([`windows`]) of `motion`, on its world positions (root travel
/// included, as AIST++; Bailando only subtracts the first frame's root, a constant that no
/// feature sees).
///
/// An error when a joint that the geometric features need is missing; no windows (and a
/// warning) for non-finite input or too few frames.
pub fn motion_features(
    motion: &PointMotion,
    config: &FeatureConfig,
    warnings: &mut Vec<String>,
) -> Result<MotionFeatures, MetricsError> {
    let joints = SmplJoints::find(motion)?;
    if !motion.check("features", warnings) {
        return Ok(MotionFeatures::default());
    }
    let n = motion.point_count();
    let mut out = MotionFeatures::default();
    for range in windows(motion.frames, motion.fps, config, warnings) {
        let slice = &motion.positions[range.start * n..range.end * n];
        if let (Some(k), Some(g)) = (
            kinetic_features(slice, n, motion.fps),
            geometric_features(slice, n, motion.fps, &joints),
        ) {
            out.kinetic.push(k);
            out.geometric.push(g);
        }
    }
    Ok(out)
}
