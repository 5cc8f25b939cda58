//! The `MOTION` section: frames of channel values.

/// Frames of channel values in file order: `values[frame * channels + channel]`.
///
/// Positions are in file units, rotations in degrees, exactly as the file stores them.
#[derive(Debug, Clone, PartialEq)]
pub struct Motion {
    /// Seconds between frames (`Frame Time:`), always positive.
    pub frame_time: f64,
    /// Values per frame; equals the skeleton's [`crate::Skeleton::channel_count`].
    pub channels: usize,
    /// `frames * channels` values, frame-major.
    pub values: Vec<f64>,
}

impl Motion {
    /// Number of frames.
    pub fn frame_count(&self) -> usize {
        self.values.len().checked_div(self.channels).unwrap_or(0)
    }

    /// Frames per second, `1 / frame_time`.
    pub fn fps(&self) -> f64 {
        1.0 / self.frame_time
    }

    /// Duration in seconds, `frames * frame_time` (the time one frame is shown counts).
    pub fn duration(&self) -> f64 {
        self.frame_count() as f64 * self.frame_time
    }

    /// The values of frame `index`.
    pub fn frame(&self, index: usize) -> &[f64] {
        &self.values[index * self.channels..(index + 1) * self.channels]
    }

    /// The values of frame `index`, mutably.
    pub fn frame_mut(&mut self, index: usize) -> &mut [f64] {
        &mut self.values[index * self.channels..(index + 1) * self.channels]
    }

    /// Iterates over frames.
    pub fn frames(&self) -> impl Iterator<Item = &[f64]> {
        self.values.chunks_exact(self.channels.max(1))
    }
}
