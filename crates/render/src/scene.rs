//! [`Scene`]: one figure, or several overlaid in different colours, on a shared clock.

use crate::error::{RenderError, Result};
use crate::figure::Figure;
use glam::Vec3;

/// Colours of the figures of a scene, in order (sRGB): blue, orange, green, purple.
pub const FIGURE_COLOURS: [[u8; 3]; 4] =
    [[31, 78, 170], [232, 113, 10], [30, 140, 60], [140, 50, 160]];

/// What one picture shows: figures drawn over each other, figure `i` in
/// [`FIGURE_COLOURS`]`[i % 4]`. All figures start at time 0; the scene lasts as long as the
/// longest.
#[derive(Debug, Clone, Copy)]
pub struct Scene<'a> {
    figures: &'a [Figure],
}

impl<'a> Scene<'a> {
    /// A scene of the given figures (at least one), e.g. source points and the skeleton fitted
    /// to them.
    pub fn overlay(figures: &'a [Figure]) -> Result<Scene<'a>> {
        if figures.is_empty() {
            return Err(RenderError::NoFigure);
        }
        Ok(Scene { figures })
    }

    /// The figures.
    pub fn figures(&self) -> &'a [Figure] {
        self.figures
    }

    /// Seconds until the last frame of the longest figure has been shown.
    pub fn duration(&self) -> f64 {
        self.figures
            .iter()
            .map(Figure::duration)
            .fold(0.0, f64::max)
    }

    /// Frame rate of the first figure, the default rate of moving pictures of the scene.
    pub fn frames_per_second(&self) -> f64 {
        self.figures[0].frames_per_second()
    }

    /// The smallest axis-aligned box holding every point of every frame of every figure.
    pub fn bounds(&self) -> Bounds {
        let mut bounds = Bounds {
            min: Vec3::splat(f32::INFINITY),
            max: Vec3::splat(f32::NEG_INFINITY),
        };
        for position in self.figures.iter().flat_map(|figure| figure.positions()) {
            let position = Vec3::from_array(*position);
            bounds.min = bounds.min.min(position);
            bounds.max = bounds.max.max(position);
        }
        bounds
    }
}

impl<'a> From<&'a Figure> for Scene<'a> {
    fn from(figure: &'a Figure) -> Scene<'a> {
        Scene {
            figures: std::slice::from_ref(figure),
        }
    }
}

/// An axis-aligned box in world units.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Bounds {
    /// Smallest x, y and z.
    pub min: Vec3,
    /// Largest x, y and z.
    pub max: Vec3,
}

impl Bounds {
    /// The centre of the box.
    pub fn centre(&self) -> Vec3 {
        (self.min + self.max) * 0.5
    }

    /// The length of the box's diagonal.
    pub fn diagonal(&self) -> f32 {
        (self.max - self.min).length()
    }
}

/// The times, in seconds from the start, of the frames of a `duration`-second picture at
/// `frames_per_second`: `round(duration * fps)` frames (at least one), frame `i` at `i / fps`.
pub fn frame_times(duration: f64, frames_per_second: f64) -> impl ExactSizeIterator<Item = f64> {
    let count = ((duration * frames_per_second).round() as usize).max(1);
    (0..count).map(move |i| i as f64 / frames_per_second)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bounds_cover_all_frames_of_all_figures() {
        let a = Figure::new(
            10.0,
            vec!["p".into()],
            vec![None],
            vec![[0.0, 0.0, 0.0], [1.0, 2.0, -3.0]],
        )
        .unwrap();
        let b = Figure::new(5.0, vec!["p".into()], vec![None], vec![[-1.0, 0.5, 4.0]]).unwrap();
        let figures = [a, b];
        let scene = Scene::overlay(&figures).unwrap();
        assert_eq!(scene.bounds().min, Vec3::new(-1.0, 0.0, -3.0));
        assert_eq!(scene.bounds().max, Vec3::new(1.0, 2.0, 4.0));
        assert_eq!(scene.duration(), 0.2);
        assert!(Scene::overlay(&[]).is_err());
    }

    #[test]
    fn frame_times_step_by_one_frame() {
        let times: Vec<f64> = frame_times(0.5, 10.0).collect();
        assert_eq!(times.len(), 5);
        assert_eq!(times[4], 0.4);
        assert_eq!(frame_times(0.0, 30.0).len(), 1);
    }
}
