//! Still pictures as PNG: one frame, or a contact sheet of frames side by side.

use crate::atomic::write_file;
use crate::draw::{FrameRenderer, RenderOptions};
use crate::error::{RenderError, Result};
use crate::scene::Scene;
use std::io::Write;
use std::path::Path;
use tiny_skia::{Color, Pixmap, PixmapPaint, Transform};

/// The layout of a contact sheet: `frames` pictures of the size in [`RenderOptions`], in rows
/// of `columns`, taken at the middles of `frames` equal parts of the scene's duration.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct ContactSheet {
    /// Number of pictures (at least 1).
    pub frames: usize,
    /// Pictures per row (at least 1).
    pub columns: usize,
}

impl Default for ContactSheet {
    /// Eight pictures in one row.
    fn default() -> Self {
        ContactSheet {
            frames: 8,
            columns: 8,
        }
    }
}

impl ContactSheet {
    /// The times of the pictures: the middles of `frames` equal parts of `duration` seconds.
    pub fn times(&self, duration: f64) -> impl Iterator<Item = f64> {
        let frames = self.frames.max(1);
        (0..frames).map(move |k| (k as f64 + 0.5) * duration / frames as f64)
    }

    /// Draws the sheet: every picture through the same camera, with a 2-pixel grey gap
    /// between pictures.
    pub fn render(&self, scene: Scene<'_>, options: &RenderOptions) -> Result<Pixmap> {
        const GAP: u32 = 2;
        let renderer = FrameRenderer::new(scene, options)?;
        let frames = self.frames.max(1) as u32;
        let columns = (self.columns.max(1) as u32).min(frames);
        let rows = frames.div_ceil(columns);
        let width = columns * options.width + (columns - 1) * GAP;
        let height = rows * options.height + (rows - 1) * GAP;
        let mut sheet =
            Pixmap::new(width, height).ok_or(RenderError::ImageSize { width, height })?;
        sheet.fill(Color::from_rgba8(160, 160, 160, 255));
        let mut tile = renderer.render(0.0);
        for (index, seconds) in self.times(scene.duration()).enumerate() {
            renderer.render_into(&mut tile, seconds);
            let (column, row) = (index as u32 % columns, index as u32 / columns);
            sheet.draw_pixmap(
                (column * (options.width + GAP)) as i32,
                (row * (options.height + GAP)) as i32,
                tile.as_ref(),
                &PixmapPaint::default(),
                Transform::identity(),
                None,
            );
        }
        Ok(sheet)
    }

    /// Writes the sheet as a PNG at `path` (atomically).
    pub fn write(&self, scene: Scene<'_>, options: &RenderOptions, path: &Path) -> Result<()> {
        write_png(&self.render(scene, options)?, path)
    }
}

/// Writes one picture of `scene` at `seconds` as a PNG at `path` (atomically).
pub fn write_frame_png(
    scene: Scene<'_>,
    options: &RenderOptions,
    seconds: f64,
    path: &Path,
) -> Result<()> {
    write_png(&FrameRenderer::new(scene, options)?.render(seconds), path)
}

fn write_png(pixmap: &Pixmap, path: &Path) -> Result<()> {
    let bytes = pixmap.encode_png().map_err(|error| RenderError::Png {
        path: path.to_path_buf(),
        message: error.to_string(),
    })?;
    write_file(path, |file| {
        file.write_all(&bytes)
            .map_err(|source| RenderError::io(path, source))
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn times_are_middles_of_equal_parts() {
        let sheet = ContactSheet {
            frames: 4,
            columns: 2,
        };
        let times: Vec<f64> = sheet.times(8.0).collect();
        assert_eq!(times, [1.0, 3.0, 5.0, 7.0]);
    }
}
