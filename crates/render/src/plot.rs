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

use std::path::{Path, PathBuf};
use std::sync::OnceLock;

use ab_glyph::{Font, FontRef, PxScale, ScaleFont, point};
use tiny_skia::{Color, FillRule, Paint, PathBuilder, Pixmap, Rect, Stroke, StrokeDash, Transform};

use crate::error::{RenderError, Result};

/// The bundled font: DejaVu Sans 2.37 (Bitstream Vera licence, `assets/fonts/`).
const FONT_BYTES: &[u8] = include_bytes!("../assets/fonts/DejaVuSans.ttf");

const TITLE_PX: f32 = 18.0;
const LABEL_PX: f32 = 14.0;
const TICK_PX: f32 = 12.0;
const TEXT: [u8; 3] = [20, 20, 20];
const AXIS: [u8; 3] = [0, 0, 0];
const GRID: [u8; 3] = [225, 225, 225];

fn font() -> &'static FontRef<'static> {
    static FONT: OnceLock<FontRef<'static>> = OnceLock::new();
    FONT.get_or_init(|| FontRef::try_from_slice(FONT_BYTES).expect("the bundled font parses"))
}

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
        if !(160..=8192).contains(&self.width) || !(120..=8192).contains(&self.height) {
            return Err(RenderError::ImageSize {
                width: self.width,
                height: self.height,
            });
        }
        let mut pixmap = Pixmap::new(self.width, self.height).ok_or(RenderError::ImageSize {
            width: self.width,
            height: self.height,
        })?;
        pixmap.fill(Color::WHITE);

        let (x_lo, x_hi) = self.x_extent();
        let y_axis = self.y_axis();
        let x_ticks = linear_ticks(x_lo, x_hi);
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
        if area.right - area.left < 20.0 || area.bottom - area.top < 20.0 {
            return Err(RenderError::ImageSize {
                width: self.width,
                height: self.height,
            });
        }
        let to_x = |x: f64| area.left + ((x - x_lo) / (x_hi - x_lo)) as f32 * area.width();
        let to_y = |y: f64| {
            area.bottom - ((y - y_axis.lo) / (y_axis.hi - y_axis.lo)) as f32 * area.height()
        };

        // Grid lines at the ticks, then the marker lines, the series and the axes on top.
        for &(y, _) in &y_axis.ticks {
            line(
                &mut pixmap,
                (area.left, to_y(y)),
                (area.right, to_y(y)),
                GRID,
                1.0,
                None,
            );
        }
        for &(x, _) in &x_ticks {
            line(
                &mut pixmap,
                (to_x(x), area.top),
                (to_x(x), area.bottom),
                GRID,
                1.0,
                None,
            );
        }
        for set in &self.markers {
            for &x in set.xs.iter().filter(|x| (x_lo..=x_hi).contains(*x)) {
                let px = to_x(x);
                line(
                    &mut pixmap,
                    (px, area.top),
                    (px, area.bottom),
                    set.colour,
                    1.2,
                    dash(set.style),
                );
            }
        }
        for series in &self.series {
            let mut run: Vec<(f32, f32)> = Vec::new();
            let flush = |run: &mut Vec<(f32, f32)>, pixmap: &mut Pixmap| {
                polyline(pixmap, run, series.colour, &area);
                run.clear();
            };
            for &(x, y) in &series.points {
                match y_axis.value(y) {
                    Some(v) if x.is_finite() => run.push((to_x(x), to_y(v))),
                    _ => flush(&mut run, &mut pixmap),
                }
            }
            flush(&mut run, &mut pixmap);
        }
        line(
            &mut pixmap,
            (area.left, area.bottom),
            (area.right, area.bottom),
            AXIS,
            1.0,
            None,
        );
        line(
            &mut pixmap,
            (area.left, area.bottom),
            (area.left, area.top),
            AXIS,
            1.0,
            None,
        );

        // Ticks and their labels.
        for (y, label) in &y_axis.ticks {
            let py = to_y(*y);
            line(
                &mut pixmap,
                (area.left - 5.0, py),
                (area.left, py),
                AXIS,
                1.0,
                None,
            );
            let text = TextMask::new(label, TICK_PX);
            text.draw(
                &mut pixmap,
                area.left - 8.0 - text.width as f32,
                py - text.height as f32 / 2.0,
                TEXT,
                false,
            );
        }
        for (x, label) in &x_ticks {
            let px = to_x(*x);
            line(
                &mut pixmap,
                (px, area.bottom),
                (px, area.bottom + 5.0),
                AXIS,
                1.0,
                None,
            );
            let text = TextMask::new(label, TICK_PX);
            text.draw(
                &mut pixmap,
                px - text.width as f32 / 2.0,
                area.bottom + 8.0,
                TEXT,
                false,
            );
        }

        // Titles.
        if !self.title.is_empty() {
            let text = TextMask::new(&self.title, TITLE_PX);
            let x = (self.width as f32 - text.width as f32) / 2.0;
            text.draw(&mut pixmap, x, 8.0, TEXT, false);
        }
        if !self.x_label.is_empty() {
            let text = TextMask::new(&self.x_label, LABEL_PX);
            let x = area.left + (area.width() - text.width as f32) / 2.0;
            let y = self.height as f32 - 8.0 - text.height as f32;
            text.draw(&mut pixmap, x, y, TEXT, false);
        }
        if !self.y_label.is_empty() {
            let text = TextMask::new(&self.y_label, LABEL_PX);
            // Rotated a quarter turn anticlockwise: its width runs up the image.
            let y = area.top + (area.height() - text.width as f32) / 2.0;
            text.draw(&mut pixmap, 10.0, y, TEXT, true);
        }
        self.draw_legend(&mut pixmap, &area);
        Ok(pixmap)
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

    fn x_extent(&self) -> (f64, f64) {
        let (lo, hi) = self.x_range.unwrap_or_else(|| {
            let xs = self
                .series
                .iter()
                .flat_map(|s| s.points.iter().map(|p| p.0))
                .chain(self.markers.iter().flat_map(|m| m.xs.iter().copied()));
            extent(xs).unwrap_or((0.0, 1.0))
        });
        widen(lo, hi)
    }

    fn y_axis(&self) -> YAxis {
        if self.log_y {
            let (lo, hi) = self
                .y_range
                .filter(|r| r.0 > 0.0 && r.1 > 0.0)
                .map(|(a, b)| (a.log10(), b.log10()))
                .or_else(|| {
                    let ys = self
                        .series
                        .iter()
                        .flat_map(|s| s.points.iter())
                        .map(|p| p.1);
                    extent(ys.filter(|y| *y > 0.0).map(f64::log10))
                })
                .unwrap_or((0.0, 1.0));
            let (lo, hi) = (lo.floor(), hi.ceil().max(lo.floor() + 1.0));
            let decades = (hi - lo) as i32;
            let mut ticks = Vec::new();
            for decade in lo as i32..=hi as i32 {
                ticks.push((f64::from(decade), decade_label(decade, 1)));
                // With few decades, label 2 and 5 times each power of ten too.
                if decades <= 2 && decade < hi as i32 {
                    for m in [2, 5] {
                        let v = f64::from(decade) + f64::from(m).log10();
                        ticks.push((v, decade_label(decade, m)));
                    }
                }
            }
            YAxis {
                lo,
                hi,
                log: true,
                ticks,
            }
        } else {
            let (lo, hi) = self.y_range.unwrap_or_else(|| {
                let ys = self
                    .series
                    .iter()
                    .flat_map(|s| s.points.iter())
                    .map(|p| p.1);
                extent(ys).unwrap_or((0.0, 1.0))
            });
            let (lo, hi) = widen(lo, hi);
            let step = nice_step(lo, hi);
            let (lo, hi) = if self.y_range.is_some() {
                (lo, hi)
            } else {
                ((lo / step).floor() * step, (hi / step).ceil() * step)
            };
            YAxis {
                lo,
                hi,
                log: false,
                ticks: linear_ticks(lo, hi),
            }
        }
    }

    fn draw_legend(&self, pixmap: &mut Pixmap, area: &Area) {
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

/// The plotting area inside the margins, in pixels.
struct Area {
    left: f32,
    top: f32,
    right: f32,
    bottom: f32,
}

impl Area {
    fn width(&self) -> f32 {
        self.right - self.left
    }

    fn height(&self) -> f32 {
        self.bottom - self.top
    }
}

/// The y axis: its range (in log10 units on a log axis) and labelled ticks.
struct YAxis {
    lo: f64,
    hi: f64,
    log: bool,
    ticks: Vec<(f64, String)>,
}

impl YAxis {
    /// Where a data value goes on the axis, if it can be drawn.
    fn value(&self, y: f64) -> Option<f64> {
        match self.log {
            true if y > 0.0 && y.is_finite() => Some(y.log10()),
            false if y.is_finite() => Some(y),
            _ => None,
        }
    }
}

fn extent(values: impl Iterator<Item = f64>) -> Option<(f64, f64)> {
    values
        .filter(|v| v.is_finite())
        .fold(None, |range, v| match range {
            None => Some((v, v)),
            Some((lo, hi)) => Some((f64::min(lo, v), f64::max(hi, v))),
        })
}

/// A range that is not empty: a single value gets a unit around it.
fn widen(lo: f64, hi: f64) -> (f64, f64) {
    let (lo, hi) = if lo <= hi { (lo, hi) } else { (hi, lo) };
    if hi - lo > 1e-12 * hi.abs().max(1.0) {
        (lo, hi)
    } else {
        (lo - 0.5, hi + 0.5)
    }
}

/// A tick spacing of 1, 2 or 5 times a power of ten giving about six ticks over the range.
fn nice_step(lo: f64, hi: f64) -> f64 {
    let raw = (hi - lo) / 6.0;
    let power = 10f64.powf(raw.log10().floor());
    let fraction = raw / power;
    let nice = if fraction < 1.5 {
        1.0
    } else if fraction < 3.5 {
        2.0
    } else if fraction < 7.5 {
        5.0
    } else {
        10.0
    };
    nice * power
}

/// Ticks at multiples of a nice step within `[lo, hi]`, labelled with as many decimals as the
/// step needs.
fn linear_ticks(lo: f64, hi: f64) -> Vec<(f64, String)> {
    let step = nice_step(lo, hi);
    let decimals = (-step.log10().floor()).max(0.0) as usize;
    let first = (lo / step - 1e-9).ceil() as i64;
    let last = (hi / step + 1e-9).floor() as i64;
    (first..=last)
        .map(|k| {
            let value = k as f64 * step;
            let label = format!("{value:.decimals$}");
            // "-0" and "-0.0" read oddly.
            let label = if label.trim_start_matches(['-', '0', '.']).is_empty() {
                label.trim_start_matches('-').to_string()
            } else {
                label
            };
            (value, label)
        })
        .collect()
}

/// `m * 10^decade` as plain decimals between 0.001 and 10000, else as `me-5`.
fn decade_label(decade: i32, m: u32) -> String {
    if (-3..=4).contains(&decade) {
        let value = f64::from(m) * 10f64.powi(decade);
        format!("{value:.*}", (-decade).max(0) as usize)
    } else {
        format!("{m}e{decade}")
    }
}

fn dash(style: MarkerStyle) -> Option<Vec<f32>> {
    match style {
        MarkerStyle::Solid => None,
        MarkerStyle::Dashed => Some(vec![6.0, 4.0]),
    }
}

fn paint(colour: [u8; 3]) -> Paint<'static> {
    let mut paint = Paint::default();
    paint.set_color_rgba8(colour[0], colour[1], colour[2], 255);
    paint.anti_alias = true;
    paint
}

fn line(
    pixmap: &mut Pixmap,
    from: (f32, f32),
    to: (f32, f32),
    colour: [u8; 3],
    width: f32,
    dashes: Option<Vec<f32>>,
) {
    let mut path = PathBuilder::new();
    path.move_to(from.0, from.1);
    path.line_to(to.0, to.1);
    if let Some(path) = path.finish() {
        let stroke = Stroke {
            width,
            dash: dashes.and_then(|d| StrokeDash::new(d, 0.0)),
            ..Stroke::default()
        };
        pixmap.stroke_path(&path, &paint(colour), &stroke, Transform::identity(), None);
    }
}

/// Joins `points` with a 1.5 px line clipped to the plotting area; a lone point is a dot.
fn polyline(pixmap: &mut Pixmap, points: &[(f32, f32)], colour: [u8; 3], area: &Area) {
    let clip = Rect::from_ltrb(
        area.left,
        area.top - 1.0,
        area.right + 1.0,
        area.bottom + 1.0,
    )
    .and_then(|rect| {
        let mut mask = tiny_skia::Mask::new(pixmap.width(), pixmap.height())?;
        mask.fill_path(
            &PathBuilder::from_rect(rect),
            FillRule::Winding,
            false,
            Transform::identity(),
        );
        Some(mask)
    });
    let mut path = PathBuilder::new();
    match points {
        [] => return,
        [(x, y)] => path.push_circle(*x, *y, 2.0),
        [first, rest @ ..] => {
            path.move_to(first.0, first.1);
            for p in rest {
                path.line_to(p.0, p.1);
            }
        }
    }
    let Some(path) = path.finish() else {
        return;
    };
    if points.len() == 1 {
        pixmap.fill_path(
            &path,
            &paint(colour),
            FillRule::Winding,
            Transform::identity(),
            clip.as_ref(),
        );
    } else {
        let stroke = Stroke {
            width: 1.5,
            line_join: tiny_skia::LineJoin::Round,
            ..Stroke::default()
        };
        pixmap.stroke_path(
            &path,
            &paint(colour),
            &stroke,
            Transform::identity(),
            clip.as_ref(),
        );
    }
}

/// The width in pixels of `text` set at `px`.
fn text_width(text: &str, px: f32) -> f32 {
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
struct TextMask {
    width: usize,
    height: usize,
    coverage: Vec<f32>,
}

impl TextMask {
    fn new(text: &str, px: f32) -> Self {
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
    fn draw(&self, pixmap: &mut Pixmap, x: f32, y: f32, colour: [u8; 3], rotated: bool) {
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

#[cfg(test)]
mod tests {
    use super::*;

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
