//! A path of units made into motion: each unit time-warped onto its beat interval, placed on
//! the floor where the previous one ended and blended into it, smoothed, its feet locked, and
//! written as BVH in the library's skeleton.

use bvh::{Bvh, Channel};
use rotations::{DQuat, DVec3, slerp};

use crate::clip::{Pose, yaw_rotation};
use crate::error::Result;
use crate::library::Library;
use crate::music::SongAnalysis;
use crate::synth::{DanceOptions, ROTATION_ORDER};

/// Where a unit is placed on the floor: its rotation about +Y and its start.
#[derive(Clone, Copy)]
pub(crate) struct Placement {
    pub(crate) align: DQuat,
    pub(crate) source_start: DVec3,
    pub(crate) world_start: DVec3,
}

impl Placement {
    pub(crate) fn apply(&self, pose: &Pose) -> (Vec<DQuat>, DVec3) {
        let mut rotations = pose.rotations.clone();
        rotations[0] = self.align * rotations[0];
        let offset = self.align
            * DVec3::new(
                pose.root.x - self.source_start.x,
                0.0,
                pose.root.z - self.source_start.z,
            );
        let root = DVec3::new(
            self.world_start.x + offset.x,
            pose.root.y,
            self.world_start.z + offset.z,
        );
        (rotations, root)
    }
}

/// Every output frame's rotations and root position: each unit time-warped onto its beat
/// interval and placed where the previous one ended; at a jump, the difference between the
/// previous unit's last pose and the new unit's first is added to the new unit and faded out
/// over `blend_s` (so the motion is continuous and then exactly the new unit's).
pub(crate) fn render(
    library: &Library,
    song: &SongAnalysis,
    path: &[usize],
    options: &DanceOptions,
) -> (Vec<Vec<DQuat>>, Vec<DVec3>) {
    let frames = ((song.duration_s * options.fps).ceil() as usize).max(1);
    let joints = library.clips[0].joints;
    let mut rotations = Vec::with_capacity(frames);
    let mut roots = Vec::with_capacity(frames);

    // The placement of every step.
    let mut placements = Vec::with_capacity(path.len());
    let mut world = None::<(DVec3, f64)>;
    for &unit in path {
        let u = &library.units[unit];
        let clip = &library.clips[u.clip];
        let start = clip.sample(u.start_s);
        let (world_start, heading) = world.unwrap_or((start.root, start.yaw));
        let placement = Placement {
            align: yaw_rotation(heading - start.yaw),
            source_start: start.root,
            world_start,
        };
        let end = clip.sample(u.end_s);
        let (_, end_root) = placement.apply(&end);
        world = Some((end_root, heading + (end.yaw - start.yaw)));
        placements.push(placement);
    }

    let mut offsets = vec![DQuat::IDENTITY; joints];
    let mut height_offset = 0.0;
    let mut blend_start = f64::NEG_INFINITY;
    let mut k = 0;
    let mut previous_k = usize::MAX;
    for frame in 0..frames {
        let t = frame as f64 / options.fps;
        while k + 1 < path.len() && t >= song.beats[k + 1] {
            k += 1;
        }
        let unit = &library.units[path[k]];
        let clip = &library.clips[unit.clip];
        if k != previous_k && previous_k != usize::MAX {
            let continues = library.units[path[previous_k]].next == Some(path[k]);
            if !continues {
                // The previous unit's pose at its end, as it was shown (with its own fading
                // offset), against the new unit's first pose.
                let before = &library.units[path[previous_k]];
                let end = library.clips[before.clip].sample(before.end_s);
                let (end_rotations, end_root) = placements[previous_k].apply(&end);
                let fade = fade_weight(song.beats[k] - blend_start, options.blend_s);
                let shown: Vec<DQuat> = end_rotations
                    .iter()
                    .zip(&offsets)
                    .map(|(q, o)| slerp(DQuat::IDENTITY, *o, fade) * *q)
                    .collect();
                let shown_height = end_root.y + height_offset * fade;
                let start = clip.sample(unit.start_s);
                let (start_rotations, start_root) = placements[k].apply(&start);
                offsets = shown
                    .iter()
                    .zip(&start_rotations)
                    .map(|(a, b)| (*a * b.inverse()).normalize())
                    .collect();
                height_offset = shown_height - start_root.y;
                blend_start = song.beats[k];
            }
        }
        previous_k = k;
        let (beat_start, beat_end) = (song.beats[k], song.beats[k + 1]);
        let phase = ((t - beat_start) / (beat_end - beat_start)).clamp(0.0, 1.0);
        let source_time = unit.start_s + phase * (unit.end_s - unit.start_s);
        let (mut pose, mut root) = placements[k].apply(&clip.sample(source_time));
        let fade = fade_weight(t - blend_start, options.blend_s);
        if fade > 0.0 {
            for (q, o) in pose.iter_mut().zip(&offsets) {
                *q = slerp(DQuat::IDENTITY, *o, fade) * *q;
            }
            root.y += height_offset * fade;
        }
        rotations.push(pose);
        roots.push(root);
    }
    (rotations, roots)
}

/// Gaussian smoothing over frames with a standard deviation of `sigma` frames: rotations as
/// the normalised weighted mean of the sign-aligned neighbours (accurate for the small angles
/// between neighbouring frames), root positions as the weighted mean. The ends reflect.
pub(crate) fn smooth(rotations: &mut [Vec<DQuat>], roots: &mut [DVec3], sigma: f64) {
    if sigma <= 0.0 || rotations.len() < 3 {
        return;
    }
    let reach = (3.0 * sigma).ceil() as isize;
    let weights: Vec<f64> = (-reach..=reach)
        .map(|k| (-0.5 * (k as f64 / sigma).powi(2)).exp())
        .collect();
    let n = rotations.len() as isize;
    let at = |f: isize| -> usize {
        let reflected = if f < 0 {
            -f
        } else if f >= n {
            2 * (n - 1) - f
        } else {
            f
        };
        reflected.clamp(0, n - 1) as usize
    };
    // Frames are smoothed in place, in order: the originals of the `reach` frames behind the
    // current one are kept aside (a two-hour dance has 190 000 frames; a copy of all of them
    // would double the memory of the whole render).
    let source_roots = roots.to_vec();
    let mut behind: std::collections::VecDeque<Vec<DQuat>> = std::collections::VecDeque::new();
    for f in 0..n {
        let centre = rotations[f as usize].clone();
        let original = |other: usize, behind: &std::collections::VecDeque<Vec<DQuat>>| {
            if other < f as usize {
                behind[behind.len() - (f as usize - other)].clone()
            } else if other == f as usize {
                centre.clone()
            } else {
                rotations[other].clone()
            }
        };
        let mut root = DVec3::ZERO;
        let mut sums = vec![DQuat::from_xyzw(0.0, 0.0, 0.0, 0.0); centre.len()];
        let mut total = 0.0;
        for (k, &w) in (-reach..=reach).zip(&weights) {
            let other = at(f + k);
            root += source_roots[other] * w;
            let frame = original(other, &behind);
            for (sum, (q, c)) in sums.iter_mut().zip(frame.iter().zip(&centre)) {
                let aligned = if q.dot(*c) < 0.0 { -*q } else { *q };
                *sum += aligned * w;
            }
            total += w;
        }
        roots[f as usize] = root / total;
        for (q, sum) in rotations[f as usize].iter_mut().zip(sums) {
            *q = sum.normalize();
        }
        behind.push_back(centre);
        if behind.len() > reach as usize {
            behind.pop_front();
        }
    }
}

/// [`crate::feet::lock_feet`] on the rendered frames (local rotations of the rotating joints).
pub(crate) fn lock_feet_of(
    library: &Library,
    rotations: &mut [Vec<DQuat>],
    roots: &[DVec3],
    fps: f64,
) {
    let skeleton = &library.skeleton.skeleton;
    let rotating = skeleton.rotating_joints();
    let joints = skeleton.joints.len();
    let mut all = vec![DQuat::IDENTITY; rotations.len() * joints];
    for (f, frame) in rotations.iter().enumerate() {
        for (column, &joint) in rotating.iter().enumerate() {
            all[f * joints + joint] = frame[column];
        }
    }
    crate::feet::lock_feet(skeleton, &mut all, roots, fps);
    for (f, frame) in rotations.iter_mut().enumerate() {
        for (column, &joint) in rotating.iter().enumerate() {
            frame[column] = all[f * joints + joint];
        }
    }
}

/// How much of a join's offset remains `elapsed` seconds after it: 1 at the join, 0 after
/// `duration`, smooth (zero slope) at both ends.
pub(crate) fn fade_weight(elapsed: f64, duration: f64) -> f64 {
    if duration <= 0.0 || elapsed >= duration || !elapsed.is_finite() {
        return 0.0;
    }
    let x = (elapsed / duration).clamp(0.0, 1.0);
    1.0 - x * x * (3.0 - 2.0 * x)
}

/// One frame's BVH channel values (as [`to_bvh`] writes them): for a dance given out frame by
/// frame.
pub(crate) fn frame_values(
    library: &Library,
    rotations: Vec<DQuat>,
    root: DVec3,
    fps: f64,
) -> Result<Vec<f64>> {
    Ok(frame_bvh(library, rotations, root, fps)?.motion.values)
}

/// A BVH of one frame, as [`to_bvh`] writes a dance.
pub(crate) fn frame_bvh(
    library: &Library,
    rotations: Vec<DQuat>,
    root: DVec3,
    fps: f64,
) -> Result<Bvh> {
    to_bvh(library, vec![rotations], &[root], fps)
}

/// The BVH of the frames: the library's skeleton, rotations in [`ROTATION_ORDER`], the root's
/// position channels carrying its world position.
pub(crate) fn to_bvh(
    library: &Library,
    rotations: Vec<Vec<DQuat>>,
    roots: &[DVec3],
    fps: f64,
) -> Result<Bvh> {
    // Each frame's rotations are freed as they are converted.
    let values: Vec<f32> = rotations
        .into_iter()
        .flatten()
        .flat_map(|q| [q.x as f32, q.y as f32, q.z as f32, q.w as f32])
        .collect();
    let mut motion =
        Bvh::from_quaternions(&library.skeleton.skeleton, &values, fps, ROTATION_ORDER)?;
    let root = &motion.skeleton.joints[0];
    let offset = root.offset;
    let slots: Vec<(usize, usize)> = root
        .channels
        .iter()
        .enumerate()
        .filter_map(|(n, c)| match c {
            Channel::Position(axis) => Some((n, axis.index())),
            Channel::Rotation(_) => None,
        })
        .collect();
    let channels = motion.motion.channels;
    for (frame, root) in roots.iter().enumerate() {
        let values = &mut motion.motion.values[frame * channels..(frame + 1) * channels];
        let local = *root - offset;
        for &(slot, axis) in &slots {
            values[slot] = local.to_array()[axis];
        }
    }
    Ok(motion)
}
