//! Key poses (issue 24, `--key`): the dance passes through given poses at given times, the
//! generator filling in between (EDGE's in-betweening).
//!
//! Two parts:
//! 1. the beam search is biased: on the beat interval holding a key, a unit costs
//!    [`KEY_WEIGHT`] per radian of mean joint-rotation difference between its pose at the
//!    key's moment and the key pose ([`KeyGuide::cost`]), so the dance arrives near the pose
//!    by itself and what is left to correct is small;
//! 2. the residual is blended in ([`KeyGuide::apply`]): per joint, the rotation that takes the
//!    dance's pose at the key's frame onto the key pose is added with a raised-cosine weight
//!    over [`WINDOW_S`] either side (1 at the key's frame, 0 with zero slope at the window's
//!    ends), so the pose is met exactly at the key and reached and left smoothly. A window
//!    is shortened to the distance to the neighbouring key, so keys never disturb each other.
//!
//! A key's root rotation is taken as a pose (lean, tilt), not a direction: the dancer keeps
//! facing where the dance faces at that moment, unless the key asks a `heading`. A `position`
//! is on the floor relative to where the dance starts (its first frame's root), as the area's
//! centre is.

use bvh::Bvh;
use rotations::{DQuat, DVec3, slerp};

use crate::clip::{heading, yaw_rotation};
use crate::direction::KeyPose;
use crate::error::{ChoreographyError, Result};
use crate::library::Library;
use crate::music::SongAnalysis;

/// Score the search takes off per radian of mean joint-rotation difference to a key pose on
/// the beat interval that holds the key. Tuned on the training songs (3 keys a song, seeds
/// 0-2, `directed_floors` example): the jerk within 1.5 s of the keys against the rest of
/// the dance is 1.11x on average at 0 and at 4, 1.18x at 8, 1.25x at 16 (a strong pull
/// makes the search jump into a unit for its pose, and the jump's blend adds jerk); 4 has the
/// lowest worst case (1.65x against 1.88x at 0).
pub const KEY_WEIGHT: f64 = 4.0;
/// Seconds either side of a key over which its residual is blended in and out: 1.5 s gave
/// more jerk near the keys on the training songs than 1 s (1.21x against 1.18x at weight 8).
pub const WINDOW_S: f64 = 1.0;

/// A key as the generator uses it.
#[derive(Debug, Clone)]
struct Key {
    frame: usize,
    /// The beat interval holding the key and the key's phase in it.
    interval: usize,
    phase: f64,
    rotations: Vec<DQuat>,
    position: Option<[f64; 2]>,
    heading: Option<f64>,
    /// Half width of the blend window, seconds.
    window_s: f64,
}

/// The keys of a dance, checked, in time order.
#[derive(Debug, Clone)]
pub struct KeyGuide {
    keys: Vec<Key>,
    fps: f64,
}

fn refuse<T>(message: String) -> Result<T> {
    Err(ChoreographyError::Direction {
        option: "keys",
        message,
    })
}

impl KeyGuide {
    /// The guide of `keys` for a dance of `library` to `song` (counted at the beats it is
    /// danced on) at `fps`. Refused: a key before 0 or past the song's end, two keys closer
    /// than one beat (the song's median beat period), a pose of another joint count, a
    /// non-finite number.
    pub fn new(
        library: &Library,
        song: &SongAnalysis,
        keys: &[KeyPose],
        fps: f64,
    ) -> Result<KeyGuide> {
        let joints = library.clips.first().map_or(0, |c| c.joints);
        let beat = song.median_period().unwrap_or(0.5);
        let mut order: Vec<&KeyPose> = keys.iter().collect();
        for key in &order {
            if !key.time_s.is_finite() || key.time_s < 0.0 {
                return refuse(format!(
                    "a key at {} s: the time must be 0 or more",
                    key.time_s
                ));
            }
            if key.time_s > song.duration_s {
                return refuse(format!(
                    "a key at {:.2} s is past the song's end ({:.2} s)",
                    key.time_s, song.duration_s
                ));
            }
            if key.rotations.len() != joints {
                return refuse(format!(
                    "the key at {:.2} s has {} joint rotations, the library's skeleton {joints}: \
                     a key pose of another skeleton",
                    key.time_s,
                    key.rotations.len()
                ));
            }
            let finite = key.rotations.iter().flatten().all(|v| v.is_finite())
                && key.position.is_none_or(|p| p.iter().all(|v| v.is_finite()))
                && key.heading.is_none_or(f64::is_finite);
            if !finite || key.rotations.iter().any(|q| quaternion(q).is_none()) {
                return refuse(format!(
                    "the key at {:.2} s holds a non-finite or zero rotation, position or heading",
                    key.time_s
                ));
            }
        }
        order.sort_by(|a, b| a.time_s.total_cmp(&b.time_s));
        for pair in order.windows(2) {
            if pair[1].time_s - pair[0].time_s < beat {
                return refuse(format!(
                    "keys at {:.2} s and {:.2} s are closer than one beat ({beat:.2} s): give \
                     the dance at least a beat between keys",
                    pair[0].time_s, pair[1].time_s
                ));
            }
        }
        let last_frame = ((song.duration_s * fps).ceil() as usize).max(1) - 1;
        let frames: Vec<usize> = order
            .iter()
            .map(|k| ((k.time_s * fps).round() as usize).min(last_frame))
            .collect();
        let keys = order
            .iter()
            .enumerate()
            .map(|(i, key)| {
                let time = frames[i] as f64 / fps;
                let gap = |other: Option<&usize>| {
                    other.map_or(f64::INFINITY, |&f| {
                        (f as f64 - frames[i] as f64).abs() / fps
                    })
                };
                let window_s = WINDOW_S
                    .min(gap(i.checked_sub(1).and_then(|p| frames.get(p))))
                    .min(gap(frames.get(i + 1)));
                let interval = song
                    .beats
                    .windows(2)
                    .position(|w| time < w[1])
                    .unwrap_or(song.intervals().saturating_sub(1));
                let (start, end) = (song.beats[interval], song.beats[interval + 1]);
                Key {
                    frame: frames[i],
                    interval,
                    phase: ((time - start) / (end - start).max(1e-6)).clamp(0.0, 1.0),
                    rotations: key.rotations.iter().filter_map(quaternion).collect(),
                    position: key.position,
                    heading: key.heading,
                    window_s,
                }
            })
            .collect();
        Ok(KeyGuide { keys, fps })
    }

    /// The search's cost of dancing `unit` on beat interval `interval`: [`KEY_WEIGHT`] times the
    /// mean rotation difference (radians) of its pose at each key's moment to the key's pose
    /// (0 on an interval without a key).
    pub fn cost(&self, library: &Library, interval: usize, unit: usize) -> f64 {
        let u = &library.units[unit];
        let clip = &library.clips[u.clip];
        self.keys
            .iter()
            .filter(|k| k.interval == interval)
            .map(|k| {
                let pose = clip.sample(u.start_s + k.phase * (u.end_s - u.start_s));
                KEY_WEIGHT * pose_difference(&pose.rotations, &k.rotations)
            })
            .sum()
    }

    /// Moves the root towards every key's `position` (relative to `origin`, the dance's start
    /// on the floor) with the key's window: there at the key's frame, as the dance had it
    /// outside the window.
    pub fn apply_positions(&self, roots: &mut [DVec3], origin: [f64; 2]) {
        for key in &self.keys {
            let (Some([x, z]), Some(root)) = (key.position, roots.get(key.frame)) else {
                continue;
            };
            let shift = DVec3::new(origin[0] + x - root.x, 0.0, origin[1] + z - root.z);
            for (frame, weight) in self.window(key, roots.len()) {
                roots[frame] += shift * weight;
            }
        }
    }

    /// Blends every key's residual rotation into the frames (rotations of the rotating
    /// joints), key by key: at a key's frame the pose is the key's exactly, its root rotation
    /// turned to the dance's heading there (or to the key's `heading`).
    pub fn apply_poses(&self, rotations: &mut [Vec<DQuat>]) {
        for key in &self.keys {
            let Some(at) = rotations.get(key.frame) else {
                continue;
            };
            let mut target = key.rotations.clone();
            let facing = key.heading.unwrap_or_else(|| heading(at[0]));
            target[0] = (yaw_rotation(facing - heading(target[0])) * target[0]).normalize();
            // Each joint's offset in its parent's frame, which moves with the body; the root's
            // in its own frame (its parent, the world, does not turn with a spinning dancer, so
            // an offset there would wobble round the body as it turns).
            let offsets: Vec<DQuat> = target
                .iter()
                .zip(at)
                .enumerate()
                .map(|(j, (want, have))| {
                    let offset = if j == 0 {
                        have.inverse() * *want
                    } else {
                        *want * have.inverse()
                    }
                    .normalize();
                    if offset.w < 0.0 { -offset } else { offset }
                })
                .collect();
            for (frame, weight) in self.window(key, rotations.len()) {
                for (j, (q, offset)) in rotations[frame].iter_mut().zip(&offsets).enumerate() {
                    let part = slerp(DQuat::IDENTITY, *offset, weight);
                    *q = if j == 0 { *q * part } else { part * *q }.normalize();
                }
            }
            // Exactly the key's pose at its frame (the offsets were computed from it).
            rotations[key.frame].clone_from(&target);
        }
    }

    /// The frames of `key`'s window (of `frames`) with their weights, all above 0.
    fn window(&self, key: &Key, frames: usize) -> Vec<(usize, f64)> {
        let reach = (key.window_s * self.fps).ceil() as usize;
        let first = key.frame.saturating_sub(reach);
        let last = (key.frame + reach).min(frames.saturating_sub(1));
        (first..=last)
            .map(|f| {
                let offset = (f as f64 - key.frame as f64) / self.fps;
                (f, raised_cosine(offset, key.window_s))
            })
            .filter(|(_, w)| *w > 0.0)
            .collect()
    }
}

/// The raised-cosine window: 1 at 0, 0 from `half_width` on, smooth (zero slope) at both.
pub fn raised_cosine(offset_s: f64, half_width: f64) -> f64 {
    if half_width <= 0.0 || offset_s.abs() >= half_width {
        return if offset_s == 0.0 { 1.0 } else { 0.0 };
    }
    0.5 * (1.0 + (std::f64::consts::PI * offset_s / half_width).cos())
}

/// The mean angle (radians) between two poses' joint rotations; the roots compared without
/// their headings (which way the dancer faces is not part of a pose).
fn pose_difference(pose: &[DQuat], key: &[DQuat]) -> f64 {
    let level = |q: DQuat| yaw_rotation(-heading(q)) * q;
    let mut total = 0.0;
    for (j, (a, b)) in pose.iter().zip(key).enumerate() {
        total += if j == 0 {
            level(*a).angle_between(level(*b))
        } else {
            a.angle_between(*b)
        };
    }
    total / pose.len().max(1) as f64
}

/// `[w, x, y, z]` as a unit quaternion; `None` when it has no direction.
fn quaternion(q: &[f64; 4]) -> Option<DQuat> {
    let [w, x, y, z] = *q;
    let q = DQuat::from_xyzw(x, y, z, w);
    let length = q.length();
    (length.is_finite() && length > 1e-9).then(|| q / length)
}

/// The rotations (`[w, x, y, z]` per rotating joint, as [`KeyPose::rotations`]) of frame
/// `frame` of `motion`, a BVH file of the library's skeleton: the same joints, by name, with
/// the same parents and rotation channels. Errors (option `keys`): another skeleton, a frame
/// past the file's end.
pub fn pose_of_frame(library: &Library, motion: &Bvh, frame: usize) -> Result<Vec<[f64; 4]>> {
    let ours = &library.skeleton.skeleton.joints;
    let theirs = &motion.skeleton.joints;
    let same = ours.len() == theirs.len()
        && ours.iter().zip(theirs).all(|(a, b)| {
            a.name == b.name && a.parent == b.parent && a.has_rotation() == b.has_rotation()
        });
    if !same {
        let ours: Vec<&str> = ours.iter().map(|j| j.name.as_str()).collect();
        let first_difference = theirs
            .iter()
            .zip(&ours)
            .position(|(t, o)| t.name != *o)
            .map_or_else(
                || format!("{} joints, the library's {}", theirs.len(), ours.len()),
                |i| {
                    format!(
                        "joint {i} is {:?}, the library's {:?}",
                        theirs[i].name, ours[i]
                    )
                },
            );
        return refuse(format!(
            "a key pose of another skeleton ({first_difference}; a key pose needs the \
             library's joints and hierarchy)"
        ));
    }
    let frames = motion.motion.frame_count();
    if frame >= frames {
        return refuse(format!(
            "frame {frame} is past the file's end ({frames} frames, numbered from 0)"
        ));
    }
    let quaternions = motion.quaternions();
    let joints = motion.skeleton.rotating_joints().len();
    Ok((0..joints)
        .map(|j| {
            let [x, y, z, w] = quaternions.get(frame, j);
            [w, x, y, z].map(f64::from)
        })
        .collect())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_window_is_one_at_the_key_and_zero_at_its_ends() {
        assert_eq!(raised_cosine(0.0, 1.0), 1.0);
        assert!(raised_cosine(1.0, 1.0).abs() < 1e-12);
        assert_eq!(raised_cosine(1.5, 1.0), 0.0);
        assert!((raised_cosine(0.5, 1.0) - 0.5).abs() < 1e-12);
        assert!((raised_cosine(-0.25, 1.0) - raised_cosine(0.25, 1.0)).abs() < 1e-12);
    }

    #[test]
    fn the_pose_difference_ignores_the_heading_and_measures_joint_angles() {
        let pose = [DQuat::from_rotation_x(0.2), DQuat::from_rotation_z(0.5)];
        let turned = [
            yaw_rotation(1.3) * DQuat::from_rotation_x(0.2),
            DQuat::from_rotation_z(0.5),
        ];
        assert!(pose_difference(&pose, &turned) < 1e-6);
        let bent = [DQuat::from_rotation_x(0.2), DQuat::from_rotation_z(0.1)];
        assert!((pose_difference(&pose, &bent) - 0.2).abs() < 1e-6);
    }
}
