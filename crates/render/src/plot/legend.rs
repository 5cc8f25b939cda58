//! The legend: a framed box in the plot's top-right corner, a sample line or pair of marker
//! lines and the name of each named series and marker set.

use tiny_skia::{Paint, PathBuilder, Pixmap, Rect, Stroke, Transform};

use super::axes::Area;
use super::strokes::{dash, line};
use super::text::TextMask;
use super::{LinePlot, MarkerStyle, TEXT, TICK_PX};

impl LinePlot {
    pub(super) fn draw_legend(&self, pixmap: &mut Pixmap, area: &Area) {
        enum Sample {
            Line([u8; 3]),
            Marker([u8; 3], MarkerStyle),
        }
        let entries: Vec<(&str, Sample)> = self
            .series
            .iter()
            .filter(|s| !s.name.is_empty())
            .map(|s| (s.name.as_str(), Sample::Line(s.colour)))
            .chain(
                self.markers
                    .iter()
                    .filter(|m| !m.name.is_empty())
                    .map(|m| (m.name.as_str(), Sample::Marker(m.colour, m.style))),
            )
            .collect();
        if entries.is_empty() {
            return;
        }
        let texts: Vec<TextMask> = entries
            .iter()
            .map(|e| TextMask::new(e.0, TICK_PX))
            .collect();
        let row = TICK_PX + 8.0;
        let sample = 26.0;
        let text_width = texts.iter().map(|t| t.width as f32).fold(0.0, f32::max);
        let width = 8.0 + sample + 6.0 + text_width + 8.0;
        let height = 6.0 + row * entries.len() as f32;
        let x = area.right - width - 8.0;
        let y = area.top + 8.0;
        if let Some(rect) = Rect::from_xywh(x, y, width, height) {
            let mut paint = Paint::default();
            paint.set_color_rgba8(255, 255, 255, 230);
            pixmap.fill_rect(rect, &paint, Transform::identity(), None);
            let mut outline = PathBuilder::new();
            outline.push_rect(rect);
            if let Some(path) = outline.finish() {
                paint.set_color_rgba8(160, 160, 160, 255);
                let stroke = Stroke {
                    width: 1.0,
                    ..Stroke::default()
                };
                pixmap.stroke_path(&path, &paint, &stroke, Transform::identity(), None);
            }
        }
        for (i, ((_, kind), text)) in entries.iter().zip(&texts).enumerate() {
            let middle = y + 3.0 + row * (i as f32 + 0.5);
            let sx = x + 8.0;
            match kind {
                Sample::Line(colour) => {
                    line(
                        pixmap,
                        (sx, middle),
                        (sx + sample, middle),
                        *colour,
                        2.0,
                        None,
                    );
                }
                Sample::Marker(colour, style) => {
                    for dx in [sample * 0.3, sample * 0.7] {
                        let top = middle - row * 0.4;
                        let bottom = middle + row * 0.4;
                        let dashes = dash(*style).map(|_| vec![3.0, 2.0]);
                        line(
                            pixmap,
                            (sx + dx, top),
                            (sx + dx, bottom),
                            *colour,
                            1.2,
                            dashes,
                        );
                    }
                }
            }
            text.draw(
                pixmap,
                sx + sample + 6.0,
                middle - text.height as f32 / 2.0,
                TEXT,
                false,
            );
        }
    }
}
