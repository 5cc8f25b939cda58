//! Motion units: a training dance cut at its beats, one unit per beat interval, each with what
//! its motion does (a motion descriptor), what its music sounds like, where it sits in the bar,
//! and the pose and velocity at its two ends (for the transition graph). A cut falls on the
//! music beat, or on the motion's own beat where one lies close to it ([`snap_to_motion_beats`]).

use bvh::Bvh;
use rotations::DVec3;
use serde::{Deserialize, Serialize};

use crate::clip::{Clip, yaw_rotation};
use crate::music::{BEAT_PERIOD_RANGE, MUSIC_DIM, SongAnalysis};

/// Values of a motion descriptor: mean point speed (pose only), of the upper body, of the
/// lower body, the root's horizontal speed, its turn rate, and its height range.
pub const MOTION_DIM: usize = 6;

/// One beat of a training dance.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Unit {
    /// Index of its clip in the library.
    pub clip: usize,
    /// Start and end in seconds of the clip: two consecutive beats of its song.
    pub start_s: f64,
    /// See `start_s`.
    pub end_s: f64,
    /// Beats per bar of its song.
    pub beats_per_bar: usize,
    /// Its position in the bar (`0` = the downbeat).
    pub bar_position: usize,
    /// The unit of the next beat of the same dance, if it was kept.
    pub next: Option<usize>,
    /// The raw music descriptor of its beat interval.
    #[serde(deserialize_with = "crate::exact_array::exactly")]
    pub music: [f32; MUSIC_DIM],
    /// The raw motion descriptor.
    #[serde(deserialize_with = "crate::exact_array::exactly")]
    pub motion: [f32; MOTION_DIM],
    /// The root's horizontal displacement over the unit, in the unit's starting heading frame
    /// (`x` sideways, `y` forward), file units.
    #[serde(deserialize_with = "crate::exact_array::exactly")]
    pub displacement: [f64; 2],
    /// The change of heading over the unit, radians.
    pub turn: f64,
    /// How many of its two ends lie on a motion beat (see [`snap_to_motion_beats`]): a unit
    /// with both settles on both of the new song's beats it is warped onto.
    #[serde(default)]
    pub settled_ends: u8,
}

/// Pose and velocity of every point at one end of a unit, in that frame's heading frame with
/// the root's horizontal position at the origin: what "the end of a and the start of b are
/// close in pose and velocity" compares.
#[derive(Debug, Clone, PartialEq)]
pub struct Boundary {
    /// Positions of all points (joints and end sites).
    pub positions: Vec<DVec3>,
    /// Their velocities, units per second.
    pub velocities: Vec<DVec3>,
}

/// The units of one clip and their boundaries (start, end).
pub struct ClipUnits {
    /// The units, in beat order.
    pub units: Vec<Unit>,
    /// For each unit, the boundary at its start and at its end.
    pub boundaries: Vec<(Boundary, Boundary)>,
}

/// Cuts `clip` (whose BVH is `motion`, whose song analysed without extension is `song`, beat
/// 0 of `song` being heard at clip time 0) at its beats. `clip_index` and `first_unit` (the
/// library index the first unit will get) link the units together.
pub fn cut_units(
    clip_index: usize,
    clip: &Clip,
    motion: &Bvh,
    song: &SongAnalysis,
    first_unit: usize,
) -> ClipUnits {
    let world = motion.world_positions();
    let points = world.point_count();
    let upper: Vec<bool> = {
        // At rest (offsets only), which points are above the root: the upper body.
        let rest = Bvh {
            skeleton: motion.skeleton.clone(),
            motion: bvh::Motion {
                frame_time: motion.motion.frame_time,
                channels: motion.motion.channels,
                values: vec![0.0; motion.motion.channels],
            },
        }
        .world_positions();
        (0..points)
            .map(|p| rest.position(0, p).y > rest.position(0, 0).y)
            .collect()
    };
    let pose_only = |frame: usize| -> Vec<DVec3> {
        let root = clip.root[frame];
        world
            .frame(frame)
            .iter()
            .map(|&p| p - DVec3::new(root.x, 0.0, root.z))
            .collect()
    };
    let heading_frame = |frame: usize, of: usize| -> Vec<DVec3> {
        let root = clip.root[frame];
        let turn = yaw_rotation(-clip.yaw[frame]);
        world
            .frame(of)
            .iter()
            .map(|&p| turn * (p - DVec3::new(root.x, 0.0, root.z)))
            .collect()
    };
    let boundary = |frame: usize| -> Boundary {
        let before = frame.saturating_sub(1);
        let after = (frame + 1).min(clip.frames - 1);
        let span = (after - before).max(1) as f64 / clip.fps;
        let (a, b) = (heading_frame(frame, before), heading_frame(frame, after));
        Boundary {
            positions: heading_frame(frame, frame),
            velocities: a.iter().zip(&b).map(|(a, b)| (*b - *a) / span).collect(),
        }
    };

    let mut out = ClipUnits {
        units: Vec::new(),
        boundaries: Vec::new(),
    };
    let last_time = clip.duration();
    let cuts = snap_to_motion_beats(&song.beats, &motion_beats(motion));
    let mut previous_kept: Option<usize> = None;
    for interval in 0..song.intervals() {
        let (start_s, end_s) = (cuts[interval], cuts[interval + 1]);
        let settled_ends =
            u8::from(start_s != song.beats[interval]) + u8::from(end_s != song.beats[interval + 1]);
        let period = end_s - start_s;
        let usable = start_s >= 0.0
            && end_s <= last_time
            && (BEAT_PERIOD_RANGE.0..=BEAT_PERIOD_RANGE.1).contains(&period);
        if !usable {
            previous_kept = None;
            continue;
        }
        let first = (start_s * clip.fps).round() as usize;
        let last = ((end_s * clip.fps).round() as usize).min(clip.frames - 1);
        let index = first_unit + out.units.len();
        if let Some(previous) = previous_kept {
            out.units[previous - first_unit].next = Some(index);
        }
        previous_kept = Some(index);
        let descriptor = motion_descriptor(clip, first, last, &upper, &pose_only);
        let start_root = clip.root[first];
        let step = yaw_rotation(-clip.yaw[first]) * (clip.root[last] - start_root);
        // Rounded to what matters (10 µs, 0.1 mm, 1e-5 rad, 4 decimals of a descriptor): the
        // library's JSON is part of the built-in model's size.
        out.units.push(Unit {
            clip: clip_index,
            start_s: round_to(start_s, 5),
            end_s: round_to(end_s, 5),
            beats_per_bar: song.beats_per_bar,
            bar_position: song.bar_position(interval),
            next: None,
            music: song.descriptors[interval].map(|v| round_to(v.into(), 4) as f32),
            motion: descriptor.map(|v| round_to(v.into(), 4) as f32),
            displacement: [round_to(step.x, 3), round_to(step.z, 3)],
            turn: round_to(clip.yaw[last] - clip.yaw[first], 5),
            settled_ends,
        });
        out.boundaries.push((boundary(first), boundary(last)));
    }
    out
}

/// A music beat moves to the nearest motion beat at most this share of the shorter of its two
/// beat intervals away.
pub const SNAP_FRACTION: f64 = 0.3;

/// The motion's own beats, seconds: the local minima of the smoothed mean speed of all points
/// (world positions, travel included), the moments where a dancer's motion settles or turns
/// back (Kim et al. 2003's motion beats; Bailando's kinematic beats, by which the beat
/// alignment score judges a dance).
pub fn motion_beats(motion: &Bvh) -> Vec<f64> {
    // A motion too short or without a minimum has none (the metric's warning is not needed).
    let mut warnings = Vec::new();
    metrics::beats::kinematic_beats(&metrics::PointMotion::from_bvh(motion), &mut warnings)
        .unwrap_or_default()
}

/// The cut points of a dance: every music beat moved to the nearest motion beat within
/// [`SNAP_FRACTION`] of its beat intervals, else kept. Units cut this way start and end where
/// the dancer's motion settles, so warped onto a new song's beats they settle on its beats;
/// the real dancers' motion beats fall anywhere in the beat (the music beat is where their
/// weight changes, not where they pause). The cuts stay in order: each moves less than half
/// of the intervals beside it.
pub fn snap_to_motion_beats(beats: &[f64], motion_beats: &[f64]) -> Vec<f64> {
    let mut cuts: Vec<f64> = Vec::with_capacity(beats.len());
    for (i, &beat) in beats.iter().enumerate() {
        let before = i.checked_sub(1).map(|j| beat - beats[j]);
        let after = beats.get(i + 1).map(|next| next - beat);
        let period = match (before, after) {
            (Some(a), Some(b)) => a.min(b),
            (Some(p), None) | (None, Some(p)) => p,
            (None, None) => 0.0,
        };
        let nearest = motion_beats
            .iter()
            .copied()
            .min_by(|a, b| (a - beat).abs().total_cmp(&(b - beat).abs()));
        let snapped = nearest
            .filter(|m| (m - beat).abs() <= SNAP_FRACTION * period)
            .unwrap_or(beat);
        cuts.push(snapped);
    }
    cuts
}

/// `value` rounded to `decimals` decimal places.
pub(crate) fn round_to(value: f64, decimals: i32) -> f64 {
    let scale = 10f64.powi(decimals);
    (value * scale).round() / scale
}

fn motion_descriptor(
    clip: &Clip,
    first: usize,
    last: usize,
    upper: &[bool],
    pose_only: &dyn Fn(usize) -> Vec<DVec3>,
) -> [f32; MOTION_DIM] {
    let mut all = 0.0;
    let mut up = 0.0;
    let mut low = 0.0;
    let (mut n_up, mut n_low) = (0usize, 0usize);
    let mut previous = pose_only(first);
    for frame in first + 1..=last.max(first + 1).min(clip.frames - 1) {
        let current = pose_only(frame);
        for (p, (a, b)) in previous.iter().zip(&current).enumerate() {
            let speed = (*b - *a).length() * clip.fps;
            all += speed;
            if upper[p] {
                up += speed;
                n_up += 1;
            } else {
                low += speed;
                n_low += 1;
            }
        }
        previous = current;
    }
    let steps = (n_up + n_low).max(1) as f64;
    let seconds = ((last - first).max(1)) as f64 / clip.fps;
    let travel = {
        let a = clip.root[first];
        let b = clip.root[last];
        DVec3::new(b.x - a.x, 0.0, b.z - a.z).length() / seconds
    };
    let heights = clip.root[first..=last].iter().map(|p| p.y);
    let (low_y, high_y) = heights.fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), y| {
        (lo.min(y), hi.max(y))
    });
    [
        (all / steps) as f32,
        (up / n_up.max(1) as f64) as f32,
        (low / n_low.max(1) as f64) as f32,
        travel as f32,
        ((clip.yaw[last] - clip.yaw[first]).abs() / seconds) as f32,
        (high_y - low_y) as f32,
    ]
}

/// The distance between the end of one unit and the start of another, in file units: the mean
/// point distance plus a quarter second of the mean velocity difference (where the points
/// would be 0.25 s later if they kept their velocities).
pub fn boundary_distance(end: &Boundary, start: &Boundary) -> f64 {
    let points = end.positions.len().max(1) as f64;
    let pose: f64 = end
        .positions
        .iter()
        .zip(&start.positions)
        .map(|(a, b)| (*a - *b).length())
        .sum();
    let velocity: f64 = end
        .velocities
        .iter()
        .zip(&start.velocities)
        .map(|(a, b)| (*a - *b).length())
        .sum();
    (pose + VELOCITY_HORIZON_S * velocity) / points
}

/// [`boundary_distance`] when it may be at most `bound`; `None` as soon as the points summed
/// so far already exceed it (every point adds a non-negative term), which is most pairs of a
/// library: the transition search compares every end with every start.
pub fn boundary_distance_within(end: &Boundary, start: &Boundary, bound: f64) -> Option<f64> {
    let points = end.positions.len().max(1) as f64;
    let limit = bound * points;
    let mut sum = 0.0;
    let pairs = end.positions.iter().zip(&start.positions);
    for ((a, b), (va, vb)) in pairs.zip(end.velocities.iter().zip(&start.velocities)) {
        sum += (*a - *b).length() + VELOCITY_HORIZON_S * (*va - *vb).length();
        if sum > limit {
            return None;
        }
    }
    // Summed as `boundary_distance` sums, so that the edges' distances are its own.
    Some(boundary_distance(end, start))
}

/// Seconds of velocity difference counted by [`boundary_distance`].
pub const VELOCITY_HORIZON_S: f64 = 0.25;

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn beats_move_to_near_motion_beats_only() {
        // Beats a second apart: 0.2 s and 0.1 s away move (within 0.3 of the period), 0.4 s
        // away does not, nor does a beat whose nearest motion beat is another beat's.
        let cuts = snap_to_motion_beats(&[0.0, 1.0, 2.0, 3.0], &[0.2, 1.9, 2.6]);
        assert_eq!(cuts, vec![0.2, 1.0, 1.9, 3.0]);
        // A motion beat midway between two beats moves neither; the window is the shorter
        // neighbouring interval (0.3 * 0.5 s at the second beat).
        assert_eq!(
            snap_to_motion_beats(&[0.0, 1.0, 2.0], &[1.5]),
            vec![0.0, 1.0, 2.0]
        );
        assert_eq!(
            snap_to_motion_beats(&[0.0, 1.0, 1.5], &[1.2]),
            vec![0.0, 1.0, 1.5]
        );
        assert_eq!(
            snap_to_motion_beats(&[0.0, 1.0, 1.5], &[1.1]),
            vec![0.0, 1.1, 1.5]
        );
        assert!(snap_to_motion_beats(&[0.0, 1.0], &[]) == vec![0.0, 1.0]);
    }

    #[test]
    fn motion_beats_are_where_the_motion_turns_back() {
        // One joint swinging along x, x = sin(pi t) / pi at 50 fps: its speed |cos(pi t)| is
        // zero at t = 0.5, 1.5, ..., where it turns back, and nowhere else.
        let fps = 50.0;
        let frames: Vec<String> = (0..251)
            .map(|f| {
                let t = f as f64 / fps;
                format!(
                    "{:.6} 0 0",
                    (std::f64::consts::PI * t).sin() / std::f64::consts::PI
                )
            })
            .collect();
        let text = format!(
            "HIERARCHY\nROOT Hips\n{{\n  OFFSET 0 0 0\n  CHANNELS 3 Xposition Yposition \
             Zposition\n  End Site\n  {{\n    OFFSET 0 10 0\n  }}\n}}\nMOTION\nFrames: \
             {}\nFrame Time: 0.02\n{}\n",
            frames.len(),
            frames.join("\n")
        );
        let motion = Bvh::parse(&text).unwrap();
        let beats = motion_beats(&motion);
        assert_eq!(beats.len(), 5, "{beats:?}");
        for (beat, want) in beats.iter().zip([0.5, 1.5, 2.5, 3.5, 4.5]) {
            assert!((beat - want).abs() <= 1.0 / fps, "{beats:?}");
        }
    }
}
