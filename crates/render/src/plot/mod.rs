//! Line plots with text: several series over a shared x axis, a linear or logarithmic y axis,
//! vertical marker lines (solid or dashed, e.g. music beats and kinematic beats), a legend, a
//! title, axis titles and tick labels.
//!
//! The text is set in DejaVu Sans, bundled with this crate (`assets/fonts/`, under the
//! Bitstream Vera licence beside it), and rasterised with `ab_glyph`, so a plot looks the same
//! on every machine and needs no system font.
//!
//! ```
//! use choreo_render::{LinePlot, MarkerStyle, Markers, Series};
//!
//! let speed: Vec<(f64, f64)> = (0..100).map(|i| (i as f64 / 25.0, (i as f64 / 4.0).sin().abs())).collect();
//! let plot = LinePlot::new("Joint speed")
//!     .x_label("time (s)")
//!     .y_label("speed (m/s)")
//!     .series(Series::new("hands", speed, [31, 119, 180]))
//!     .markers(Markers::new("music beats", vec![0.5, 1.0, 1.5], [200, 40, 40], MarkerStyle::Solid))
//!     .markers(Markers::new("kinematic beats", vec![0.55, 1.1], [40, 160, 40], MarkerStyle::Dashed));
//! let png = plot.encode_png()?;
//! assert_eq!(&png[1..4], b"PNG");
//! # Ok::<(), choreo_render::RenderError>(())
//! ```

mod axes;
mod legend;
mod strokes;
mod text;

use std::path::{Path, PathBuf};

use tiny_skia::{Color, Pixmap};

use crate::error::{RenderError, Result};
use axes::{Area, YAxis, linear_ticks};
use strokes::{dash, line, polyline};
use text::{TextMask, text_width};

const TITLE_PX: f32 = 18.0;
const LABEL_PX: f32 = 14.0;
const TICK_PX: f32 = 12.0;
const TEXT: [u8; 3] = [20, 20, 20];
const AXIS: [u8; 3] = [0, 0, 0];
const GRID: [u8; 3] = [225, 225, 225];

/// One line of a [`LinePlot`]: points joined in order, named in the legend.
#[derive(Clone, Debug, PartialEq)]
pub struct Series {
    /// The legend entry.
    pub name: String,
    /// `(x, y)` points; a non-finite one (or, on a log axis, one with `y <= 0`) breaks the line.
    pub points: Vec<(f64, f64)>,
    /// RGB colour.
    pub colour: [u8; 3],
}

impl Series {
    /// A series named `name`.
    pub fn new(name: impl Into<String>, points: Vec<(f64, f64)>, colour: [u8; 3]) -> Self {
        Self {
            name: name.into(),
            points,
            colour,
        }
    }
}

/// How the lines of a [`Markers`] set are drawn.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum MarkerStyle {
    /// A solid line.
    #[default]
    Solid,
    /// A dashed line.
    Dashed,
}

/// A set of vertical lines across the plot at given x positions, named in the legend.
#[derive(Clone, Debug, PartialEq)]
pub struct Markers {
    /// The legend entry.
    pub name: String,
    /// Where the lines are, on the x axis.
    pub xs: Vec<f64>,
    /// RGB colour.
    pub colour: [u8; 3],
    /// Solid or dashed.
    pub style: MarkerStyle,
}

impl Markers {
    /// A set of marker lines named `name`.
    pub fn new(name: impl Into<String>, xs: Vec<f64>, colour: [u8; 3], style: MarkerStyle) -> Self {
        Self {
            name: name.into(),
            xs,
            colour,
            style,
        }
    }
}

/// A line plot: build it with the methods, then [`LinePlot::render`], [`LinePlot::encode_png`]
/// or [`LinePlot::write_png`].
///
/// The axes fit the data (series points and marker positions) unless [`LinePlot::x_range`] or
/// [`LinePlot::y_range`] are set; a log y axis spans whole decades.
#[derive(Clone, Debug, PartialEq)]
pub struct LinePlot {
    /// The title above the plot (none when empty).
    pub title: String,
    /// The x axis title.
    pub x_label: String,
    /// The y axis title (drawn rotated, left of the tick labels).
    pub y_label: String,
    /// Whether the y axis is logarithmic (base 10).
    pub log_y: bool,
    /// Image width in pixels.
    pub width: u32,
    /// Image height in pixels.
    pub height: u32,
    /// The lines.
    pub series: Vec<Series>,
    /// The vertical marker lines.
    pub markers: Vec<Markers>,
    /// A fixed x range instead of the data's.
    pub x_range: Option<(f64, f64)>,
    /// A fixed y range instead of the data's (positive values on a log axis).
    pub y_range: Option<(f64, f64)>,
}

impl LinePlot {
    /// An empty 800 x 500 plot with a linear y axis.
    pub fn new(title: impl Into<String>) -> Self {
        Self {
            title: title.into(),
            x_label: String::new(),
            y_label: String::new(),
            log_y: false,
            width: 800,
            height: 500,
            series: Vec::new(),
            markers: Vec::new(),
            x_range: None,
            y_range: None,
        }
    }

    /// Sets the x axis title.
    pub fn x_label(mut self, label: impl Into<String>) -> Self {
        self.x_label = label.into();
        self
    }

    /// Sets the y axis title.
    pub fn y_label(mut self, label: impl Into<String>) -> Self {
        self.y_label = label.into();
        self
    }

    /// Makes the y axis logarithmic (or linear again).
    pub fn log_y(mut self, log: bool) -> Self {
        self.log_y = log;
        self
    }

    /// Sets the image size.
    pub fn size(mut self, width: u32, height: u32) -> Self {
        self.width = width;
        self.height = height;
        self
    }

    /// Adds a line.
    pub fn series(mut self, series: Series) -> Self {
        self.series.push(series);
        self
    }

    /// Adds a set of vertical marker lines.
    pub fn markers(mut self, markers: Markers) -> Self {
        self.markers.push(markers);
        self
    }

    /// Fixes the x range.
    pub fn x_range(mut self, from: f64, to: f64) -> Self {
        self.x_range = Some((from, to));
        self
    }

    /// Fixes the y range.
    pub fn y_range(mut self, from: f64, to: f64) -> Self {
        self.y_range = Some((from, to));
        self
    }

    /// Draws the plot.
    pub fn render(&self) -> Result<Pixmap> {
        let size_error = RenderError::ImageSize {
            width: self.width,
            height: self.height,
        };
        if !(160..=8192).contains(&self.width) || !(120..=8192).contains(&self.height) {
            return Err(size_error);
        }
        let mut pixmap = Pixmap::new(self.width, self.height).ok_or(RenderError::ImageSize {
            width: self.width,
            height: self.height,
        })?;
        pixmap.fill(Color::WHITE);
        let (x_lo, x_hi) = self.x_extent();
        let y_axis = self.y_axis();
        let area = self.plotting_area(&y_axis).ok_or(size_error)?;
        let frame = Frame {
            area,
            x_lo,
            x_hi,
            x_ticks: linear_ticks(x_lo, x_hi),
            y_axis,
        };
        // Grid lines at the ticks, then the marker lines, the series and the axes on top.
        frame.draw_grid(&mut pixmap);
        self.draw_markers(&mut pixmap, &frame);
        self.draw_series(&mut pixmap, &frame);
        frame.draw_axes(&mut pixmap);
        self.draw_titles(&mut pixmap, &frame.area);
        self.draw_legend(&mut pixmap, &frame.area);
        Ok(pixmap)
    }

    /// The plotting area inside the margins that the titles and the tick labels need; `None`
    /// when the image is too small to hold one.
    fn plotting_area(&self, y_axis: &YAxis) -> Option<Area> {
        let y_label_width = y_axis
            .ticks
            .iter()
            .map(|t| text_width(&t.1, TICK_PX))
            .fold(0.0, f32::max);
        let left =
            12.0 + if self.y_label.is_empty() {
                0.0
            } else {
                LABEL_PX + 10.0
            } + y_label_width
                + 8.0;
        let top = if self.title.is_empty() {
            16.0
        } else {
            TITLE_PX + 22.0
        };
        let bottom_margin = 10.0
            + TICK_PX
            + 8.0
            + if self.x_label.is_empty() {
                0.0
            } else {
                LABEL_PX + 10.0
            };
        let area = Area {
            left,
            top,
            right: self.width as f32 - 20.0,
            bottom: self.height as f32 - bottom_margin,
        };
        (area.right - area.left >= 20.0 && area.bottom - area.top >= 20.0).then_some(area)
    }

    /// The marker lines within the x range.
    fn draw_markers(&self, pixmap: &mut Pixmap, frame: &Frame) {
        for set in &self.markers {
            for &x in set
                .xs
                .iter()
                .filter(|x| (frame.x_lo..=frame.x_hi).contains(*x))
            {
                let px = frame.to_x(x);
                line(
                    pixmap,
                    (px, frame.area.top),
                    (px, frame.area.bottom),
                    set.colour,
                    1.2,
                    dash(set.style),
                );
            }
        }
    }

    /// Each series as polylines, broken where a point cannot be drawn.
    fn draw_series(&self, pixmap: &mut Pixmap, frame: &Frame) {
        for series in &self.series {
            let mut run: Vec<(f32, f32)> = Vec::new();
            let flush = |run: &mut Vec<(f32, f32)>, pixmap: &mut Pixmap| {
                polyline(pixmap, run, series.colour, &frame.area);
                run.clear();
            };
            for &(x, y) in &series.points {
                match frame.y_axis.value(y) {
                    Some(v) if x.is_finite() => run.push((frame.to_x(x), frame.to_y(v))),
                    _ => flush(&mut run, pixmap),
                }
            }
            flush(&mut run, pixmap);
        }
    }

    /// The title above, the x axis title below, the y axis title rotated on the left.
    fn draw_titles(&self, pixmap: &mut Pixmap, area: &Area) {
        if !self.title.is_empty() {
            let text = TextMask::new(&self.title, TITLE_PX);
            let x = (self.width as f32 - text.width as f32) / 2.0;
            text.draw(pixmap, x, 8.0, TEXT, false);
        }
        if !self.x_label.is_empty() {
            let text = TextMask::new(&self.x_label, LABEL_PX);
            let x = area.left + (area.width() - text.width as f32) / 2.0;
            let y = self.height as f32 - 8.0 - text.height as f32;
            text.draw(pixmap, x, y, TEXT, false);
        }
        if !self.y_label.is_empty() {
            let text = TextMask::new(&self.y_label, LABEL_PX);
            // Rotated a quarter turn anticlockwise: its width runs up the image.
            let y = area.top + (area.height() - text.width as f32) / 2.0;
            text.draw(pixmap, 10.0, y, TEXT, true);
        }
    }

    /// The plot as PNG bytes.
    pub fn encode_png(&self) -> Result<Vec<u8>> {
        self.render()?
            .encode_png()
            .map_err(|error| RenderError::Png {
                path: PathBuf::from("(plot in memory)"),
                message: error.to_string(),
            })
    }

    /// Writes the plot as a PNG at `path` (atomically).
    pub fn write_png(&self, path: &Path) -> Result<()> {
        crate::sheet::write_png(&self.render()?, path)
    }
}

/// The plotting area with its axes: where a data point lands in pixels.
struct Frame {
    area: Area,
    x_lo: f64,
    x_hi: f64,
    x_ticks: Vec<(f64, String)>,
    y_axis: YAxis,
}

impl Frame {
    fn to_x(&self, x: f64) -> f32 {
        let area = &self.area;
        area.left + ((x - self.x_lo) / (self.x_hi - self.x_lo)) as f32 * area.width()
    }

    fn to_y(&self, y: f64) -> f32 {
        let (area, axis) = (&self.area, &self.y_axis);
        area.bottom - ((y - axis.lo) / (axis.hi - axis.lo)) as f32 * area.height()
    }

    /// Light lines across the area at every tick.
    fn draw_grid(&self, pixmap: &mut Pixmap) {
        let area = &self.area;
        for &(y, _) in &self.y_axis.ticks {
            let py = self.to_y(y);
            line(pixmap, (area.left, py), (area.right, py), GRID, 1.0, None);
        }
        for &(x, _) in &self.x_ticks {
            let px = self.to_x(x);
            line(pixmap, (px, area.top), (px, area.bottom), GRID, 1.0, None);
        }
    }

    /// The two axis lines, their ticks and the tick labels.
    fn draw_axes(&self, pixmap: &mut Pixmap) {
        let area = &self.area;
        let (corner, top, right) = (
            (area.left, area.bottom),
            (area.left, area.top),
            (area.right, area.bottom),
        );
        line(pixmap, corner, right, AXIS, 1.0, None);
        line(pixmap, corner, top, AXIS, 1.0, None);
        for (y, label) in &self.y_axis.ticks {
            let py = self.to_y(*y);
            line(
                pixmap,
                (area.left - 5.0, py),
                (area.left, py),
                AXIS,
                1.0,
                None,
            );
            let text = TextMask::new(label, TICK_PX);
            let x = area.left - 8.0 - text.width as f32;
            text.draw(pixmap, x, py - text.height as f32 / 2.0, TEXT, false);
        }
        for (x, label) in &self.x_ticks {
            let px = self.to_x(*x);
            line(
                pixmap,
                (px, area.bottom),
                (px, area.bottom + 5.0),
                AXIS,
                1.0,
                None,
            );
            let text = TextMask::new(label, TICK_PX);
            let x = px - text.width as f32 / 2.0;
            text.draw(pixmap, x, area.bottom + 8.0, TEXT, false);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::axes::{decade_label, linear_ticks};
    use super::text::TextMask;

    #[test]
    fn linear_ticks_are_round_numbers() {
        let ticks = linear_ticks(0.0, 130.0);
        let labels: Vec<&str> = ticks.iter().map(|t| t.1.as_str()).collect();
        assert_eq!(labels, ["0", "20", "40", "60", "80", "100", "120"]);
        let ticks = linear_ticks(-0.3, 0.3);
        assert_eq!(ticks[0].1, "-0.3");
        assert!(ticks.iter().any(|t| t.1 == "0.0"), "{ticks:?}");
    }

    #[test]
    fn decades_are_labelled_plainly_or_in_e_notation() {
        assert_eq!(decade_label(-2, 1), "0.01");
        assert_eq!(decade_label(-3, 5), "0.005");
        assert_eq!(decade_label(2, 1), "100");
        assert_eq!(decade_label(-5, 1), "1e-5");
    }

    #[test]
    fn text_has_ink_and_a_width() {
        let mask = TextMask::new("loss 0.01", 14.0);
        assert!(
            mask.width > 40 && mask.height >= 14,
            "{}x{}",
            mask.width,
            mask.height
        );
        assert!(mask.coverage.iter().filter(|c| **c > 0.5).count() > 40);
    }
}
