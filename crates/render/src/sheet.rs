//! Still pictures as PNG: one frame, or a contact sheet of frames side by side.

use crate::atomic::write_file;
use crate::draw::{FrameRenderer, RenderOptions};
use crate::error::{RenderError, Result};
use crate::scene::Scene;
use std::io::Write;
use std::path::Path;
use tiny_skia::{Color, Pixmap, PixmapPaint, Transform};

/// The most pixels a contact sheet may have: 8192 x 8192 (256 MiB of RGBA, and the largest
/// single picture [`RenderOptions`] allows); 100 000 frames of 640x480 would ask for 124 GB.
pub const MAX_SHEET_PIXELS: u64 = 8192 * 8192;

/// Pixels of grey between the pictures of a sheet.
const GAP: u64 = 2;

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

    /// The sheet's width and height in pixels for pictures of `width` x `height`, checked
    /// against [`MAX_SHEET_PIXELS`] before anything is drawn.
    pub fn size(&self, width: u32, height: u32) -> Result<(u32, u32)> {
        let frames = self.frames.max(1) as u64;
        let columns = (self.columns.max(1) as u64).min(frames);
        let rows = frames.div_ceil(columns);
        // In u64: 100 000 frames of 640x480 overflow u32.
        let side = |count: u64, tile: u32| {
            count
                .saturating_mul(u64::from(tile))
                .saturating_add((count - 1).saturating_mul(GAP))
        };
        let (sheet_width, sheet_height) = (side(columns, width), side(rows, height));
        let pixels = sheet_width.saturating_mul(sheet_height);
        match (u32::try_from(sheet_width), u32::try_from(sheet_height)) {
            (Ok(w), Ok(h)) if pixels <= MAX_SHEET_PIXELS => Ok((w, h)),
            _ => Err(RenderError::SheetSize {
                frames: self.frames,
                columns: columns as usize,
                tile_width: width,
                tile_height: height,
                width: sheet_width,
                height: sheet_height,
                max_pixels: MAX_SHEET_PIXELS,
            }),
        }
    }

    /// Draws the sheet: every picture through the same camera, with a 2-pixel grey gap
    /// between pictures.
    pub fn render(&self, scene: Scene<'_>, options: &RenderOptions) -> Result<Pixmap> {
        let (width, height) = self.size(options.width, options.height)?;
        let renderer = FrameRenderer::new(scene, options)?;
        let frames = self.frames.max(1) as u32;
        let columns = (self.columns.max(1) as u32).min(frames);
        let mut sheet =
            Pixmap::new(width, height).ok_or(RenderError::ImageSize { width, height })?;
        sheet.fill(Color::from_rgba8(160, 160, 160, 255));
        let mut tile = renderer.render(0.0);
        for (index, seconds) in self.times(scene.duration()).enumerate() {
            renderer.render_into(&mut tile, seconds);
            let (column, row) = (index as u32 % columns, index as u32 / columns);
            sheet.draw_pixmap(
                (column * (options.width + GAP as u32)) as i32,
                (row * (options.height + GAP as u32)) as i32,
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

/// `pixmap` written as a PNG at `path` (atomically).
pub(crate) fn write_png(pixmap: &Pixmap, path: &Path) -> Result<()> {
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
    fn a_sheet_is_bounded_by_pixels_before_it_is_drawn() {
        let sheet = |frames| ContactSheet { frames, columns: 8 };
        assert_eq!(sheet(8).size(640, 480).unwrap(), (5134, 480));
        assert_eq!(sheet(9).size(640, 480).unwrap(), (5134, 962));
        let error = sheet(100_000).size(640, 480).unwrap_err();
        assert!(
            matches!(
                error,
                RenderError::SheetSize {
                    height: 6_024_998,
                    ..
                }
            ),
            "{error:?}"
        );
        let message = error.to_string();
        assert!(
            message.contains("100000 frames") && message.contains("67108864"),
            "{message}"
        );
        // Sides beyond u32 do not wrap around into a small sheet.
        assert!(sheet(usize::MAX).size(8192, 8192).is_err());
    }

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
