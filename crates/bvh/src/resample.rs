//! Changing the frame rate: slerp for rotations, linear interpolation for positions.

use crate::kinematics::{JointSlots, RotationSlots};
use crate::limits::{MAX_FPS, MAX_RESAMPLED_FRAMES, MAX_RESAMPLED_VALUES, MIN_FPS};
use crate::{Bvh, EditError, Motion};
use rotations::{quat_to_euler_near, slerp};

/// Relative distance from a whole number below which a frame rate read from a file is taken to
/// be that whole number: files store `Frame Time: .0083333` for 120 fps.
const WHOLE_RATE_TOLERANCE: f64 = 1e-4;

/// A fractional frame position closer than this to a whole frame is that frame.
const SAME_FRAME_TOLERANCE: f64 = 1e-9;

impl Bvh {
    /// The motion at `fps` frames per second.
    ///
    /// Output frame `i` shows time `i / fps`; there are `round(duration * fps)` of them, the
    /// duration being `frames / source_rate`. A time that falls on a source frame copies it
    /// exactly; between two source frames each joint's rotation is slerped (through
    /// quaternions, written back in the joint's own order, continuous with the earlier source
    /// frame) and every other channel is interpolated linearly; times after the last source frame
    /// hold it. Joints whose rotation channels are not three distinct axes are interpolated
    /// linearly per angle.
    ///
    /// The source rate is `1 / frame_time`, rounded to a whole number when within 0.01 % of one,
    /// because files round the frame time (`.0083333` is 120 fps, and without rounding frame 13
    /// at 26 fps would fall 0.0002 frames past source frame 60).
    ///
    /// # Errors
    /// [`EditError::InvalidFrameRate`] for a rate that is not positive and finite,
    /// [`EditError::FrameRateOutOfRange`] for one outside [`MIN_FPS`] ..= [`MAX_FPS`] (its
    /// frame time would not read back), and, before anything is allocated,
    /// [`EditError::ResampleTooLarge`] when the result would have more than
    /// [`MAX_RESAMPLED_FRAMES`] frames or [`MAX_RESAMPLED_VALUES`] values.
    pub fn resample(&self, fps: f64) -> Result<Bvh, EditError> {
        if !(fps.is_finite() && fps > 0.0) {
            return Err(EditError::InvalidFrameRate { fps });
        }
        if !(MIN_FPS..=MAX_FPS).contains(&fps) {
            return Err(EditError::FrameRateOutOfRange {
                fps,
                min: MIN_FPS,
                max: MAX_FPS,
            });
        }
        let source_rate = nominal_rate(self.motion.fps());
        let source_frames = self.motion.frame_count();
        let channels = self.motion.channels;
        // Computed in f64 and checked before the cast: a long motion at a high rate must give
        // an error, not a huge (or saturated) allocation.
        let frames = (source_frames as f64 / source_rate * fps).round();
        if frames > MAX_RESAMPLED_FRAMES as f64
            || frames * channels as f64 > MAX_RESAMPLED_VALUES as f64
        {
            return Err(EditError::ResampleTooLarge {
                duration: self.motion.duration(),
                fps,
                frames: frames as u64,
                channels,
                max_frames: MAX_RESAMPLED_FRAMES,
                max_values: MAX_RESAMPLED_VALUES,
            });
        }
        let frame_count = frames as usize;
        let slots = JointSlots::of(&self.skeleton);
        let mut values = Vec::with_capacity(frame_count * channels);
        for frame in 0..frame_count {
            let position = frame as f64 * source_rate / fps;
            let lower = position.floor();
            let fraction = position - lower;
            let lower = lower as usize;
            if lower + 1 >= source_frames || fraction < SAME_FRAME_TOLERANCE {
                values.extend_from_slice(self.motion.frame(lower.min(source_frames - 1)));
            } else if 1.0 - fraction < SAME_FRAME_TOLERANCE {
                values.extend_from_slice(self.motion.frame(lower + 1));
            } else {
                let start = values.len();
                values.resize(start + channels, 0.0);
                interpolate(
                    &slots,
                    self.motion.frame(lower),
                    self.motion.frame(lower + 1),
                    fraction,
                    &mut values[start..],
                );
            }
        }
        Ok(Bvh {
            skeleton: self.skeleton.clone(),
            motion: Motion {
                frame_time: 1.0 / fps,
                channels,
                values,
            },
        })
    }
}

/// `rate`, or the whole number it is within [`WHOLE_RATE_TOLERANCE`] of.
fn nominal_rate(rate: f64) -> f64 {
    let whole = rate.round();
    if whole > 0.0 && (rate - whole).abs() <= WHOLE_RATE_TOLERANCE * whole {
        whole
    } else {
        rate
    }
}

/// The frame at `fraction` of the way from `from` to `to`, written into `output`.
fn interpolate(slots: &[JointSlots], from: &[f64], to: &[f64], fraction: f64, output: &mut [f64]) {
    for (value, (a, b)) in output.iter_mut().zip(from.iter().zip(to)) {
        *value = a + (b - a) * fraction;
    }
    for joint in slots {
        if let RotationSlots::Euler { order, slots } = joint.rotation {
            let q = slerp(joint.rotation(from), joint.rotation(to), fraction);
            let near = slots.map(|slot| from[slot].to_radians());
            let angles = quat_to_euler_near(order, q, near);
            for n in 0..3 {
                output[slots[n]] = angles[n].to_degrees();
            }
        }
    }
}
