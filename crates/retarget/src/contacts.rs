//! When the source's feet are planted, and how strongly a held foot is pulled to its place
//! at each frame of a contact.
//!
//! The thresholds are the choreography crate's foot lock (`choreography::feet`: 4 cm above
//! the lowest height, slower than 40 cm/s, 4 frames at least, faded over 6 frames) expressed
//! in leg lengths (a 90 cm leg), so that they hold for a skeleton in metres or inches as well.

use rotations::DVec3;
use std::ops::Range;

/// Height above the foot's low height below which it may be planted, in leg lengths.
pub const CONTACT_HEIGHT: f64 = 4.0 / 90.0;
/// Horizontal speed below which a foot may be planted, in leg lengths per second.
pub const CONTACT_SPEED: f64 = 40.0 / 90.0;
/// Shortest contact that is held, in frames.
pub const MIN_CONTACT_FRAMES: usize = 4;
/// Frames over which the pull fades in and out.
pub const FADE_FRAMES: usize = 6;

/// The contacts of one ankle track (world positions): `first frame..frame after the last`,
/// with `up` the world's up direction, `leg` the leg length and `fps` the frame rate. The
/// low height is the track's 10th percentile.
pub fn contacts(track: &[DVec3], up: DVec3, leg: f64, fps: f64) -> Vec<Range<usize>> {
    let frames = track.len();
    if frames < MIN_CONTACT_FRAMES {
        return Vec::new();
    }
    let mut heights: Vec<f64> = track.iter().map(|p| p.dot(up)).collect();
    heights.sort_by(f64::total_cmp);
    let low = heights[frames / 10];
    let planted: Vec<bool> = (0..frames)
        .map(|f| {
            let (before, after) = (f.saturating_sub(1), (f + 1).min(frames - 1));
            let step = track[after] - track[before];
            let horizontal = step - up * step.dot(up);
            let speed = horizontal.length() * fps / (after - before).max(1) as f64;
            track[f].dot(up) <= low + CONTACT_HEIGHT * leg && speed < CONTACT_SPEED * leg
        })
        .collect();
    let mut found = Vec::new();
    let mut f = 0;
    while f < frames {
        if !planted[f] {
            f += 1;
            continue;
        }
        let start = f;
        while f < frames && planted[f] {
            f += 1;
        }
        if f - start >= MIN_CONTACT_FRAMES {
            found.push(start..f);
        }
    }
    found
}

/// How strongly the foot is held at frame `frame` of `contact` (0 to 1): faded in over the
/// first [`FADE_FRAMES`] frames and out over the last.
pub fn hold(contact: &Range<usize>, frame: usize) -> f64 {
    let from_start = (frame - contact.start + 1) as f64;
    let to_end = (contact.end - frame) as f64;
    (from_start.min(to_end) / (FADE_FRAMES + 1) as f64).min(1.0)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_foot_resting_between_steps_is_planted_and_a_swinging_one_is_not() {
        let fps = 30.0;
        // 30 frames still on the floor, 30 frames moving fast above it.
        let track: Vec<DVec3> = (0..60)
            .map(|f| {
                if f < 30 {
                    DVec3::new(0.0, 0.0, 0.0)
                } else {
                    DVec3::new((f - 30) as f64 * 0.1, 0.3, 0.0)
                }
            })
            .collect();
        let found = contacts(&track, DVec3::Y, 0.9, fps);
        assert_eq!(found, vec![std::ops::Range { start: 0, end: 30 }]);
        assert_eq!(hold(&found[0], 15), 1.0);
        assert!(
            hold(&found[0], 0) > 0.0 && hold(&found[0], 0) < 1.0,
            "faded in"
        );
        assert!(hold(&found[0], 29) < 1.0, "faded out");
    }
}
