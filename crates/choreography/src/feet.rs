//! Foot locking: a foot that is on the floor stays where it is. Units are real motion, but a
//! blended join or a time warp can make a planted foot slide; each contact is pinned to one
//! place on the floor and the leg reaches it by two-bone inverse kinematics (hip and knee turn,
//! the foot keeps its orientation in the world).
//!
//! Contact: the ankle is within [`CONTACT_HEIGHT`] of its lowest height nearby (the 10th
//! percentile within [`FLOOR_WINDOW_S`]) and moves slower than [`CONTACT_SPEED`] horizontally,
//! for at least [`MIN_CONTACT_FRAMES`] frames in a row. The pinned place is the ankle's mean
//! horizontal position over the contact; its height stays the motion's own. The correction is
//! faded in and out over [`FADE_FRAMES`] frames at both ends of a contact.
//!
//! Measured on the four validation songs of the shared data (first minute, default options):
//! the ankles' mean horizontal step per frame while planted (low, under 1.5 cm a frame) falls
//! from 0.70-0.80 cm to 0.50-0.60 cm, and the low-and-fast steps (over 2.5 cm a frame, what
//! the foot-skating metric counts) stay as they were (+0.2 to +1.2 %); with a 3-frame fade the
//! release of a lock added 2-7 % such steps. Ballroom dancers glide: most low-and-fast steps
//! are real gliding steps of the training dances, not an artefact to remove.

use bvh::Skeleton;
pub use bvh::two_bone;
use rotations::{DQuat, DVec3};
use std::collections::VecDeque;

/// Height above the nearby lowest ankle height below which an ankle may be in contact.
pub const CONTACT_HEIGHT: f64 = 4.0;
/// Horizontal ankle speed (units per second) below which it may be in contact.
pub const CONTACT_SPEED: f64 = 40.0;
/// Shortest contact that is locked, in frames.
pub const MIN_CONTACT_FRAMES: usize = 4;
/// Frames over which a lock fades in and out.
pub const FADE_FRAMES: usize = 6;
/// Seconds either side over which the lowest ankle height is taken.
pub const FLOOR_WINDOW_S: f64 = 2.0;

/// The three joints of a leg (as indices into the skeleton's joints).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Leg {
    /// The hip joint (`*UpLeg`, `*Thigh`).
    pub hip: usize,
    /// The knee joint (`*Leg`, `*Shin`, `*Calf`).
    pub knee: usize,
    /// The ankle joint (`*Foot`).
    pub ankle: usize,
}

/// The legs of `skeleton`: every joint named like a foot (`Foot`, `Ankle`, case-insensitive)
/// whose parent and grandparent are rotating joints; none when it has no such joints.
pub fn find_legs(skeleton: &Skeleton) -> Vec<Leg> {
    skeleton
        .joints
        .iter()
        .enumerate()
        .filter_map(|(ankle, joint)| {
            let name = joint.name.to_ascii_lowercase();
            if !(name.contains("foot") || name.contains("ankle")) || name.contains("toe") {
                return None;
            }
            let knee = joint.parent?;
            let hip = skeleton.joints[knee].parent?;
            let rotates = |j: usize| skeleton.joints[j].has_rotation();
            (rotates(hip) && rotates(knee) && rotates(ankle)).then_some(Leg { hip, knee, ankle })
        })
        .collect()
}

/// Forward kinematics of one frame: world rotation and position of every joint, from the
/// local rotations of every joint (identity where it has none) and the root's position.
fn forward(skeleton: &Skeleton, local: &[DQuat], root: DVec3) -> (Vec<DQuat>, Vec<DVec3>) {
    let n = skeleton.joints.len();
    let mut world = vec![DQuat::IDENTITY; n];
    let mut position = vec![DVec3::ZERO; n];
    for (j, joint) in skeleton.joints.iter().enumerate() {
        match joint.parent {
            None => {
                world[j] = local[j];
                position[j] = root;
            }
            Some(p) => {
                world[j] = world[p] * local[j];
                position[j] = position[p] + world[p] * joint.offset;
            }
        }
    }
    (world, position)
}

/// Locks the feet of a motion given as, per frame, the local rotation of every skeleton joint
/// (`frames * joints`, identity where a joint has no rotation) and the root's world position.
/// Changes the hip, knee and ankle rotations of the legs in place; returns the number of
/// contacts locked.
pub fn lock_feet(skeleton: &Skeleton, local: &mut [DQuat], roots: &[DVec3], fps: f64) -> usize {
    let joints = skeleton.joints.len();
    let frames = roots.len();
    let legs = find_legs(skeleton);
    if legs.is_empty() || frames < MIN_CONTACT_FRAMES || joints == 0 {
        return 0;
    }
    let ankles: Vec<Vec<DVec3>> = {
        let mut per_leg = vec![Vec::with_capacity(frames); legs.len()];
        for f in 0..frames {
            let (_, position) = forward(skeleton, &local[f * joints..(f + 1) * joints], roots[f]);
            for (l, leg) in legs.iter().enumerate() {
                per_leg[l].push(position[leg.ankle]);
            }
        }
        per_leg
    };
    let mut locked = 0;
    for (leg, track) in legs.iter().zip(&ankles) {
        for (start, end) in contacts(track, fps) {
            let count = (end - start) as f64;
            let mean = track[start..end].iter().fold(DVec3::ZERO, |a, p| a + *p) / count;
            for f in start..end {
                let fade = (((f - start + 1) as f64) / (FADE_FRAMES + 1) as f64)
                    .min(((end - f) as f64) / (FADE_FRAMES + 1) as f64)
                    .min(1.0);
                let target = DVec3::new(mean.x, track[f].y, mean.z).lerp(track[f], 1.0 - fade);
                pin_leg(
                    skeleton,
                    &mut local[f * joints..(f + 1) * joints],
                    roots[f],
                    *leg,
                    target,
                );
            }
            locked += 1;
        }
    }
    locked
}

/// [`lock_feet`] for frames that come one at a time (a live dance), with only the frames
/// before to go by: the same contact test on the last [`FLOOR_WINDOW_S`] and the last frame's
/// speed; a contact is pinned where the ankle is when it has lasted [`MIN_CONTACT_FRAMES`],
/// the lock fades in over [`FADE_FRAMES`] from then and out over as many once the contact
/// ends (the whole-motion lock pins the contact's mean place and fades out before its end,
/// which a live dance cannot know).
#[derive(Debug, Clone)]
pub struct FootLockAsItComes {
    legs: Vec<Leg>,
    fps: f64,
    tracks: Vec<AnkleTrack>,
}

/// What the lock of one leg remembers.
#[derive(Debug, Clone, Default)]
struct AnkleTrack {
    /// The ankle's heights over the last [`FLOOR_WINDOW_S`], newest last.
    heights: VecDeque<f64>,
    /// The ankle's position in the last frame (before the lock).
    last: Option<DVec3>,
    /// Frames in contact in a row.
    contact_frames: usize,
    /// Where the ankle is pinned, and how far the lock has faded in (0 to 1).
    pin: Option<DVec3>,
    weight: f64,
}

impl FootLockAsItComes {
    /// A lock for the legs of `skeleton` ([`find_legs`]; none: frames are left as they are), at
    /// `fps` frames a second.
    pub fn new(skeleton: &Skeleton, fps: f64) -> FootLockAsItComes {
        let legs = find_legs(skeleton);
        FootLockAsItComes {
            tracks: vec![AnkleTrack::default(); legs.len()],
            legs,
            fps,
        }
    }

    /// Locks the feet of the next frame: `local`, the local rotation of every skeleton joint
    /// (identity where a joint has none), and the root's world position. Changes the hip, knee
    /// and ankle rotations of the legs in place.
    pub fn next_frame(&mut self, skeleton: &Skeleton, local: &mut [DQuat], root: DVec3) {
        if self.legs.is_empty() || local.len() != skeleton.joints.len() {
            return;
        }
        let (_, position) = forward(skeleton, local, root);
        let reach = (FLOOR_WINDOW_S * self.fps).round().max(1.0) as usize;
        let step = 1.0 / (FADE_FRAMES + 1) as f64;
        for (leg, track) in self.legs.iter().zip(&mut self.tracks) {
            let ankle = position[leg.ankle];
            track.heights.push_back(ankle.y);
            if track.heights.len() > reach + 1 {
                track.heights.pop_front();
            }
            let mut heights: Vec<f64> = track.heights.iter().copied().collect();
            heights.sort_by(f64::total_cmp);
            let low = heights[heights.len() / 10];
            let speed = track
                .last
                .map_or(0.0, |p| (ankle.x - p.x).hypot(ankle.z - p.z) * self.fps);
            track.last = Some(ankle);
            let in_contact = ankle.y <= low + CONTACT_HEIGHT && speed < CONTACT_SPEED;
            track.contact_frames = if in_contact {
                track.contact_frames + 1
            } else {
                0
            };
            if track.contact_frames == MIN_CONTACT_FRAMES {
                track.pin = Some(ankle);
            }
            track.weight = if track.contact_frames >= MIN_CONTACT_FRAMES {
                (track.weight + step).min(1.0)
            } else {
                (track.weight - step).max(0.0)
            };
            let Some(pin) = track.pin else {
                continue;
            };
            if track.weight <= 0.0 {
                track.pin = None;
                continue;
            }
            let target = ankle.lerp(DVec3::new(pin.x, ankle.y, pin.z), track.weight);
            pin_leg(skeleton, local, root, *leg, target);
        }
    }
}

/// The contacts of one ankle track: `(first frame, frame after the last)`.
fn contacts(track: &[DVec3], fps: f64) -> Vec<(usize, usize)> {
    let frames = track.len();
    let reach = (FLOOR_WINDOW_S * fps).round() as usize;
    let in_contact: Vec<bool> = (0..frames)
        .map(|f| {
            let window = &track[f.saturating_sub(reach)..(f + reach + 1).min(frames)];
            let mut heights: Vec<f64> = window.iter().map(|p| p.y).collect();
            heights.sort_by(f64::total_cmp);
            let low = heights[heights.len() / 10];
            let next = track[(f + 1).min(frames - 1)];
            let previous = track[f.saturating_sub(1)];
            let span = ((f + 1).min(frames - 1) - f.saturating_sub(1)).max(1) as f64 / fps;
            let speed = (next.x - previous.x).hypot(next.z - previous.z) / span;
            track[f].y <= low + CONTACT_HEIGHT && speed < CONTACT_SPEED
        })
        .collect();
    let mut out = Vec::new();
    let mut f = 0;
    while f < frames {
        if !in_contact[f] {
            f += 1;
            continue;
        }
        let start = f;
        while f < frames && in_contact[f] {
            f += 1;
        }
        if f - start >= MIN_CONTACT_FRAMES {
            out.push((start, f));
        }
    }
    out
}

/// Turns the hip and knee of `leg` in one frame so that its ankle reaches `target`, the foot
/// keeping its world orientation.
fn pin_leg(skeleton: &Skeleton, local: &mut [DQuat], root: DVec3, leg: Leg, target: DVec3) {
    let (world, position) = forward(skeleton, local, root);
    let (at_hip, at_knee) = two_bone(
        position[leg.hip],
        position[leg.knee],
        position[leg.ankle],
        target,
    );
    let parent_of_hip = skeleton.joints[leg.hip]
        .parent
        .map_or(DQuat::IDENTITY, |p| world[p]);
    let hip_world = at_hip * world[leg.hip];
    let knee_world = at_knee * at_hip * world[leg.knee];
    local[leg.hip] = (parent_of_hip.inverse() * hip_world).normalize();
    local[leg.knee] = (hip_world.inverse() * knee_world).normalize();
    local[leg.ankle] = (knee_world.inverse() * world[leg.ankle]).normalize();
}

#[cfg(test)]
mod tests {
    use super::*;

    /// One leg under a root: hip 10 cm to the side, thigh and shin 45 cm each.
    fn leg() -> Skeleton {
        let text = "HIERARCHY\nROOT Hips\n{\n OFFSET 0 0 0\n CHANNELS 6 Xposition Yposition \
                    Zposition Zrotation Xrotation Yrotation\n JOINT LeftUpLeg\n {\n  OFFSET 10 0 \
                    0\n  CHANNELS 3 Zrotation Xrotation Yrotation\n  JOINT LeftLeg\n  {\n   \
                    OFFSET 0 -45 0\n   CHANNELS 3 Zrotation Xrotation Yrotation\n   JOINT \
                    LeftFoot\n   {\n    OFFSET 0 -45 0\n    CHANNELS 3 Zrotation Xrotation \
                    Yrotation\n    End Site\n    {\n     OFFSET 0 0 10\n    }\n   }\n  }\n }\n}\n\
                    MOTION\nFrames: 0\nFrame Time: 0.04\n";
        bvh::Bvh::parse(text).unwrap().skeleton
    }

    /// A slightly bent leg whose root sways 5 cm either side along X at 0.5 Hz for 3 s (the
    /// ankle glides at under 16 cm/s, low: a contact), then rises 30 cm over 0.5 s and stays up.
    fn swaying(fps: f64) -> (Vec<DQuat>, Vec<DVec3>) {
        let pose = [
            DQuat::IDENTITY,
            DQuat::from_rotation_x(-0.2),
            DQuat::from_rotation_x(0.4),
            DQuat::from_rotation_x(-0.2),
        ];
        let frames = (5.0 * fps) as usize;
        let roots = (0..frames)
            .map(|f| {
                let t = f as f64 / fps;
                let sway = 5.0 * (std::f64::consts::PI * t).sin();
                let rise = 30.0 * ((t - 3.0) / 0.5).clamp(0.0, 1.0);
                DVec3::new(sway, 90.0 + rise, 0.0)
            })
            .collect();
        (pose.repeat(frames), roots)
    }

    fn ankles(skeleton: &Skeleton, local: &[DQuat], roots: &[DVec3]) -> Vec<DVec3> {
        let joints = skeleton.joints.len();
        roots
            .iter()
            .enumerate()
            .map(|(f, root)| forward(skeleton, &local[f * joints..(f + 1) * joints], *root).1[3])
            .collect()
    }

    /// The foot on the floor stays where it is, both in the whole-motion lock and frame by
    /// frame; once it is lifted, the leg is left as it was (after the lock's fade).
    #[test]
    fn a_gliding_planted_foot_is_pinned_and_a_lifted_one_left_alone() {
        let skeleton = leg();
        let fps = 25.0;
        let (local, roots) = swaying(fps);
        let free = ankles(&skeleton, &local, &roots);
        let spread = |track: &[DVec3]| {
            let xs = track.iter().map(|p| p.x);
            xs.clone().fold(f64::MIN, f64::max) - xs.fold(f64::MAX, f64::min)
        };
        // Planted: from a second in (the lock faded in) to 2.8 s.
        let planted = 25..70;
        assert!(
            spread(&free[planted.clone()]) > 8.0,
            "the free ankle glides"
        );
        let mut whole = local.clone();
        assert_eq!(lock_feet(&skeleton, &mut whole, &roots, fps), 1);
        let mut live = local.clone();
        let mut lock = FootLockAsItComes::new(&skeleton, fps);
        let joints = skeleton.joints.len();
        for (f, root) in roots.iter().enumerate() {
            lock.next_frame(&skeleton, &mut live[f * joints..(f + 1) * joints], *root);
        }
        for (name, locked) in [("whole motion", &whole), ("frame by frame", &live)] {
            let track = ankles(&skeleton, locked, &roots);
            assert!(
                spread(&track[planted.clone()]) < 0.5,
                "{name}: the planted ankle moved {} cm",
                spread(&track[planted.clone()])
            );
            // Up in the air (from 3.5 s on), the leg is the motion's own.
            for f in 90..roots.len() {
                assert!(
                    (track[f] - free[f]).length() < 1e-9,
                    "{name}: frame {f} changed in the air"
                );
            }
        }
    }
}
