//! Animated GIF output.
//!
//! Frames are drawn anti-aliased in RGBA, then mapped to a small fixed palette (the background,
//! the grid, the shadow's darkening of both, and the shades each figure colour is drawn in)
//! through a lookup table, which is far faster than quantising each frame and looks nearly the
//! same: every pixel of the picture is close to a blend of those few colours. Frames are drawn and LZW-compressed on all cores; only the
//! writing is sequential.

use crate::atomic::write_file;
use crate::draw::{BACKGROUND, FrameRenderer, GRID, RenderOptions, Shades};
use crate::error::{RenderError, Result};
use crate::scene::{FIGURE_COLOURS, Scene, frame_times};
use std::path::Path;

/// The highest GIF frame rate: browsers show delays under 2/100 s as 1/10 s.
pub const GIF_MAX_FRAMES_PER_SECOND: f64 = 50.0;

/// Writes `scene` as a looping animated GIF at `path` (atomically).
///
/// The frame rate is `options.frames_per_second` or the scene's, divided by the smallest whole
/// number that brings it to at most [`GIF_MAX_FRAMES_PER_SECOND`] (60 fps becomes 30). GIF
/// delays are whole hundredths of a second, so frame `i` waits
/// `round((i + 1) * 100 / fps) - round(i * 100 / fps)` hundredths: the animation never drifts
/// from the motion's clock by more than half a hundredth.
///
/// ```no_run
/// # fn main() -> Result<(), Box<dyn std::error::Error>> {
/// use choreo_render::{Figure, RenderOptions, Scene, write_gif};
/// let bvh = bvh::Bvh::from_path("dance.bvh")?;
/// let figure = Figure::from_bvh(&bvh)?;
/// write_gif(Scene::from(&figure), &RenderOptions::default(), "dance.gif".as_ref())?;
/// # Ok(()) }
/// ```
pub fn write_gif(scene: Scene<'_>, options: &RenderOptions, path: &Path) -> Result<()> {
    let renderer = FrameRenderer::new(scene, options)?;
    let frames_per_second = gif_frame_rate(
        options
            .frames_per_second
            .unwrap_or(scene.frames_per_second()),
    )?;
    let times: Vec<f64> = frame_times(scene.duration(), frames_per_second).collect();
    let palette = Palette::new(scene.figures().len());
    let (width, height) = (options.width as u16, options.height as u16);
    let gif_error = |source| RenderError::Gif {
        path: path.to_path_buf(),
        source,
    };
    write_file(path, |file| {
        let mut encoder =
            gif::Encoder::new(file, width, height, &palette.rgb).map_err(gif_error)?;
        encoder
            .set_repeat(gif::Repeat::Infinite)
            .map_err(gif_error)?;
        let threads = parallel::default_threads();
        let mut written = 0;
        // Batches of consecutive frames per thread: bounded memory, all cores busy, and each
        // thread knows the frame before its own (it draws one extra at the start of a run).
        let frame_indices: Vec<usize> = (0..times.len()).collect();
        for batch in frame_indices.chunks(threads * FRAMES_PER_RUN) {
            let frames = encode_in_parallel(batch, threads, |run| {
                let mut pixmap = renderer.render(0.0);
                let mut indexed = |frame: usize| {
                    renderer.render_into(&mut pixmap, times[frame]);
                    palette.index_pixels(pixmap.data())
                };
                let mut previous = run
                    .first()
                    .filter(|&&first| first > 0)
                    .map(|first| indexed(first - 1));
                run.iter()
                    .map(|&frame| {
                        let current = indexed(frame);
                        let mut encoded =
                            changed_region(previous.as_deref(), &current, width, height);
                        encoded.make_lzw_pre_encoded();
                        previous = Some(current);
                        encoded
                    })
                    .collect()
            });
            for mut frame in frames {
                frame.delay = delay_hundredths(written, frames_per_second);
                encoder
                    .write_lzw_pre_encoded_frame(&frame)
                    .map_err(gif_error)?;
                written += 1;
            }
        }
        Ok(())
    })
}

/// Consecutive frames one thread encodes in a batch.
const FRAMES_PER_RUN: usize = 16;

/// The frame that turns `previous` into `current` (palette indices of `width` x `height`
/// pictures): the smallest rectangle holding every changed pixel, drawn over what was shown
/// (disposal "keep"). Only the figure moves under a fixed camera, so this is a small part of
/// the picture and compresses in a fraction of the time (a camera that follows the dancer
/// moves the floor too, and most of each frame changes).
fn changed_region(
    previous: Option<&[u8]>,
    current: &[u8],
    width: u16,
    height: u16,
) -> gif::Frame<'static> {
    let row_length = width as usize;
    let Some(previous) = previous else {
        let mut frame = gif::Frame::from_indexed_pixels(width, height, current.to_vec(), None);
        frame.dispose = gif::DisposalMethod::Keep;
        return frame;
    };
    let rows = previous
        .chunks_exact(row_length)
        .zip(current.chunks_exact(row_length));
    let mut changed: Option<(usize, usize, usize, usize)> = None; // x0, y0, x1, y1 inclusive
    for (y, (before, after)) in rows.enumerate() {
        let differs = |x: &usize| before[*x] != after[*x];
        if let Some(first) = (0..row_length).find(differs) {
            let last = (0..row_length).rev().find(differs).unwrap_or(first);
            changed = Some(match changed {
                None => (first, y, last, y),
                Some((x0, y0, x1, _)) => (x0.min(first), y0, x1.max(last), y),
            });
        }
    }
    // Nothing changed: a one-pixel frame still carries the delay.
    let (x0, y0, x1, y1) = changed.unwrap_or((0, 0, 0, 0));
    let pixels: Vec<u8> = (y0..=y1)
        .flat_map(|y| &current[y * row_length + x0..=y * row_length + x1])
        .copied()
        .collect();
    let mut frame =
        gif::Frame::from_indexed_pixels((x1 - x0 + 1) as u16, (y1 - y0 + 1) as u16, pixels, None);
    frame.left = x0 as u16;
    frame.top = y0 as u16;
    frame.dispose = gif::DisposalMethod::Keep;
    frame
}

/// `requested` frames per second, divided by the smallest whole number that brings it to at
/// most [`GIF_MAX_FRAMES_PER_SECOND`].
pub fn gif_frame_rate(requested: f64) -> Result<f64> {
    if !(requested.is_finite() && requested > 0.0) {
        return Err(RenderError::FrameRate(requested));
    }
    Ok(requested / (requested / GIF_MAX_FRAMES_PER_SECOND).ceil().max(1.0))
}

/// Delay of frame `index` in hundredths of a second, so that frame `i` starts at
/// `round(i * 100 / fps)` hundredths.
pub fn delay_hundredths(index: usize, frames_per_second: f64) -> u16 {
    let start = |i: usize| (i as f64 * 100.0 / frames_per_second).round();
    (start(index + 1) - start(index)) as u16
}

/// Runs `encode` on up to `threads` consecutive runs of `frames` at once, keeping the order.
fn encode_in_parallel(
    frames: &[usize],
    threads: usize,
    encode: impl Fn(&[usize]) -> Vec<gif::Frame<'static>> + Sync,
) -> Vec<gif::Frame<'static>> {
    let per_thread = frames.len().div_ceil(threads.max(1)).max(1);
    let runs: Vec<&[usize]> = frames.chunks(per_thread).collect();
    parallel::parallel_map(&runs, threads, |run| encode(run))
        .into_iter()
        .flatten()
        .collect()
}

/// The fixed palette and a 15-bit RGB lookup table into it.
struct Palette {
    rgb: Vec<u8>,
    lookup: Vec<u8>,
}

impl Palette {
    /// Background, grid and their shades under the shadow, and for each of the first
    /// `figures` figure colours: five shades over the background, the shading of limbs from
    /// lit to dark, and the outline (with its blends over the background).
    fn new(figures: usize) -> Palette {
        let blend = crate::draw::mix;
        let mut colours = vec![
            BACKGROUND,
            GRID,
            blend(BACKGROUND, GRID, 0.33),
            blend(BACKGROUND, GRID, 0.66),
        ];
        // The shadow darkens the floor by up to a third, in fine steps (a soft gradient).
        for step in 1..=16 {
            colours.push(blend(BACKGROUND, [0; 3], step as f32 * 0.02));
        }
        colours.extend([0.1, 0.2, 0.3].map(|t| blend(GRID, [0; 3], t)));
        for colour in FIGURE_COLOURS
            .iter()
            .take(figures.clamp(1, FIGURE_COLOURS.len()))
        {
            let shades = Shades::of(*colour);
            colours.extend([0.2, 0.4, 0.6, 0.8, 1.0].map(|t| blend(BACKGROUND, *colour, t)));
            colours.extend([1.0 / 3.0, 2.0 / 3.0, 1.0].map(|t| blend(*colour, shades.light, t)));
            colours.extend([0.5, 1.0].map(|t| blend(*colour, shades.dark, t)));
            colours.extend([0.5, 1.0].map(|t| blend(shades.dark, shades.outline, t)));
            colours.extend([0.33, 0.66].map(|t| blend(BACKGROUND, shades.outline, t)));
        }
        let lookup = (0..1 << 15)
            .map(|key: u32| {
                let centre = |shift: u32| (((key >> shift) & 31) * 8 + 4) as i32;
                let (r, g, b) = (centre(10), centre(5), centre(0));
                let distance = |c: &[u8; 3]| {
                    let d = [c[0] as i32 - r, c[1] as i32 - g, c[2] as i32 - b];
                    d[0] * d[0] + d[1] * d[1] + d[2] * d[2]
                };
                (0..colours.len())
                    .min_by_key(|&i| distance(&colours[i]))
                    .unwrap_or(0) as u8
            })
            .collect();
        Palette {
            rgb: colours.concat(),
            lookup,
        }
    }

    /// Palette indices of opaque RGBA pixels.
    fn index_pixels(&self, rgba: &[u8]) -> Vec<u8> {
        rgba.chunks_exact(4)
            .map(|pixel| {
                let key = ((pixel[0] as usize >> 3) << 10)
                    | ((pixel[1] as usize >> 3) << 5)
                    | (pixel[2] as usize >> 3);
                self.lookup[key]
            })
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn frame_rates_stay_at_or_below_fifty() {
        assert_eq!(gif_frame_rate(30.0).unwrap(), 30.0);
        assert_eq!(gif_frame_rate(60.0).unwrap(), 30.0);
        assert_eq!(gif_frame_rate(120.0).unwrap(), 40.0);
        assert_eq!(gif_frame_rate(50.0).unwrap(), 50.0);
        assert!(gif_frame_rate(0.0).is_err());
    }

    #[test]
    fn delays_add_up_to_the_motion_time() {
        // 30 fps: 3.33 hundredths per frame, as 3, 4, 3, 3, 4, 3, ...
        let delays: Vec<u16> = (0..30).map(|i| delay_hundredths(i, 30.0)).collect();
        assert_eq!(delays.iter().map(|&d| d as u32).sum::<u32>(), 100);
        assert!(delays.iter().all(|&d| d == 3 || d == 4));
        assert_eq!(delay_hundredths(7, 25.0), 4);
    }

    #[test]
    fn changed_region_is_the_box_around_the_changes() {
        let (width, height) = (8u16, 6u16);
        let before = vec![0u8; 48];
        let mut after = before.clone();
        after[2 * 8 + 3] = 5; // (3, 2)
        after[4 * 8 + 6] = 7; // (6, 4)
        let frame = changed_region(Some(&before), &after, width, height);
        assert_eq!(
            (frame.left, frame.top, frame.width, frame.height),
            (3, 2, 4, 3)
        );
        assert_eq!(frame.buffer[0], 5);
        assert_eq!(frame.buffer[2 * 4 + 3], 7);
        assert_eq!(frame.dispose, gif::DisposalMethod::Keep);
        let same = changed_region(Some(&before), &before, width, height);
        assert_eq!((same.width, same.height), (1, 1));
        let first = changed_region(None, &after, width, height);
        assert_eq!((first.width, first.height, first.buffer.len()), (8, 6, 48));
    }

    #[test]
    fn palette_maps_its_own_colours_to_themselves() {
        let palette = Palette::new(2);
        for (index, colour) in palette.rgb.chunks_exact(3).enumerate() {
            let pixel = [colour[0], colour[1], colour[2], 255];
            let found = palette.index_pixels(&pixel)[0] as usize;
            let back = &palette.rgb[found * 3..found * 3 + 3];
            // The 15-bit table is exact to within its 8-level cells.
            let error: i32 = (0..3)
                .map(|c| (back[c] as i32 - colour[c] as i32).abs())
                .max()
                .unwrap();
            assert!(
                error <= 8,
                "colour {index} {colour:?} came back as {back:?}"
            );
        }
    }
}
