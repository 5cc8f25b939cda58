//! When the source's feet are planted: per frame, how strongly each target ankle is pulled to
//! where the (scaled) source ankle is.
//!
//! The thresholds are the choreography crate's foot lock (`choreography::feet`: 4 cm above
//! the lowest height, slower than 40 cm/s, 4 frames at least, faded over 6 frames) expressed
//! in leg lengths (a 90 cm leg), so that they hold for a skeleton in metres or inches as well.

use rotations::DVec3;

/// Height above the foot's low height below which it may be planted, in leg lengths.
pub const CONTACT_HEIGHT: f64 = 4.0 / 90.0;
/// Horizontal speed below which a foot may be planted, in leg lengths per second.
pub const CONTACT_SPEED: f64 = 40.0 / 90.0;
/// Shortest contact that is held, in frames.
pub const MIN_CONTACT_FRAMES: usize = 4;
/// Frames over which the pull fades in and out.
pub const FADE_FRAMES: usize = 6;

/// The pull (0 to 1) of every frame of one ankle track (world positions), with `up` the
/// world's up direction, `leg` the leg length and `fps` the frame rate. The low height is the
/// track's 10th percentile.
pub fn contact_weights(track: &[DVec3], up: DVec3, leg: f64, fps: f64) -> Vec<f64> {
    let frames = track.len();
    let mut weights = vec![0.0; frames];
    if frames < MIN_CONTACT_FRAMES {
        return weights;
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
            for (g, weight) in weights.iter_mut().enumerate().take(f).skip(start) {
                let fade = ((g - start + 1) as f64).min((f - g) as f64) / (FADE_FRAMES + 1) as f64;
                *weight = fade.min(1.0);
            }
        }
    }
    weights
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
        let weights = contact_weights(&track, DVec3::Y, 0.9, fps);
        assert_eq!(weights[15], 1.0);
        assert!(weights[0] > 0.0 && weights[0] < 1.0, "faded in");
        assert!(weights[40..].iter().all(|&w| w == 0.0));
    }
}
