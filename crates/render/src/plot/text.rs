//! Text in plots: the bundled DejaVu Sans, measured and rasterised with `ab_glyph`.

use std::sync::OnceLock;

use ab_glyph::{Font, FontRef, PxScale, ScaleFont, point};
use tiny_skia::Pixmap;

/// The bundled font: DejaVu Sans 2.37 (Bitstream Vera licence, `assets/fonts/`).
const FONT_BYTES: &[u8] = include_bytes!("../../assets/fonts/DejaVuSans.ttf");

fn font() -> &'static FontRef<'static> {
    static FONT: OnceLock<FontRef<'static>> = OnceLock::new();
    FONT.get_or_init(|| FontRef::try_from_slice(FONT_BYTES).expect("the bundled font parses"))
}

/// The width in pixels of `text` set at `px`.
pub(super) fn text_width(text: &str, px: f32) -> f32 {
    let font = font().as_scaled(PxScale::from(px));
    let mut width = 0.0;
    let mut previous = None;
    for c in text.chars() {
        let id = font.glyph_id(c);
        if let Some(p) = previous {
            width += font.kern(p, id);
        }
        width += font.h_advance(id);
        previous = Some(id);
    }
    width
}

/// A line of text rasterised to coverage values, one line high (ascent + descent).
pub(super) struct TextMask {
    pub(super) width: usize,
    pub(super) height: usize,
    pub(super) coverage: Vec<f32>,
}

impl TextMask {
    pub(super) fn new(text: &str, px: f32) -> Self {
        let scale = PxScale::from(px);
        let scaled = font().as_scaled(scale);
        let width = text_width(text, px).ceil() as usize + 2;
        let height = (scaled.ascent() - scaled.descent()).ceil() as usize + 1;
        let mut coverage = vec![0.0f32; width * height];
        let mut caret = 1.0;
        let mut previous = None;
        for c in text.chars() {
            let id = scaled.glyph_id(c);
            if let Some(p) = previous {
                caret += scaled.kern(p, id);
            }
            let glyph = id.with_scale_and_position(scale, point(caret, scaled.ascent()));
            caret += scaled.h_advance(id);
            previous = Some(id);
            let Some(outline) = font().outline_glyph(glyph) else {
                continue;
            };
            let bounds = outline.px_bounds();
            outline.draw(|gx, gy, c| {
                let x = bounds.min.x as i64 + i64::from(gx);
                let y = bounds.min.y as i64 + i64::from(gy);
                if (0..width as i64).contains(&x) && (0..height as i64).contains(&y) {
                    let cell = &mut coverage[y as usize * width + x as usize];
                    *cell = (*cell + c).min(1.0);
                }
            });
        }
        Self {
            width,
            height,
            coverage,
        }
    }

    /// Blends the text onto `pixmap` with its top-left corner at `(x, y)`; `rotated` turns it
    /// a quarter turn anticlockwise (reading upwards), its top-left then being the corner of
    /// the rotated box.
    pub(super) fn draw(&self, pixmap: &mut Pixmap, x: f32, y: f32, colour: [u8; 3], rotated: bool) {
        let (pw, ph) = (pixmap.width() as i64, pixmap.height() as i64);
        let (x0, y0) = (x.round() as i64, y.round() as i64);
        let data = pixmap.data_mut();
        for ty in 0..self.height {
            for tx in 0..self.width {
                let c = self.coverage[ty * self.width + tx];
                if c <= 0.0 {
                    continue;
                }
                let (px, py) = if rotated {
                    (x0 + ty as i64, y0 + (self.width - 1 - tx) as i64)
                } else {
                    (x0 + tx as i64, y0 + ty as i64)
                };
                if !(0..pw).contains(&px) || !(0..ph).contains(&py) {
                    continue;
                }
                // The background is opaque, so premultiplied and straight colour agree.
                let i = ((py * pw + px) * 4) as usize;
                for (channel, &value) in data[i..i + 3].iter_mut().zip(&colour) {
                    *channel =
                        (f32::from(value) * c + f32::from(*channel) * (1.0 - c)).round() as u8;
                }
            }
        }
    }
}
