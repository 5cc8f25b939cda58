//! The loss history of a model directory: `loss_history.csv` and `loss_curve.png`.

use std::fmt::Write as _;
use std::path::Path;

use crate::error::{ModelError, Result};
use crate::fsutil::write_atomic;
use crate::store::HistoryRow;

const WIDTH: usize = 800;
const HEIGHT: usize = 500;
const MARGIN: usize = 40;
const TRAIN_COLOUR: [u8; 3] = [31, 119, 180];
const VAL_COLOUR: [u8; 3] = [255, 127, 14];

/// Writes the CSV and the plot of `history` into `dir`, both atomically.
pub(crate) fn write_loss_history(dir: &Path, history: &[HistoryRow]) -> Result<()> {
    let mut csv = String::from("step,epoch,train_loss,val_loss\n");
    for row in history {
        let val = row.val_loss.map(|v| v.to_string()).unwrap_or_default();
        let _ = writeln!(csv, "{},{},{},{}", row.step, row.epoch, row.train_loss, val);
    }
    write_atomic(&dir.join("loss_history.csv"), csv.as_bytes())?;
    let path = dir.join("loss_curve.png");
    let png = loss_curve_png(history).map_err(|e| ModelError::Format {
        path: path.clone(),
        message: e.to_string(),
    })?;
    write_atomic(&path, &png)
}

/// The loss curve like the thesis's Fig 5.1: step on x, log10 loss on y; training loss in
/// blue, validation loss (one point per epoch, joined) in orange, light grid lines at powers
/// of ten.
pub fn loss_curve_png(history: &[HistoryRow]) -> std::result::Result<Vec<u8>, png::EncodingError> {
    let mut canvas = Canvas::new();
    let train: Vec<(f64, f64)> = history
        .iter()
        .filter(|r| r.train_loss > 0.0)
        .map(|r| (r.step as f64, r.train_loss.log10()))
        .collect();
    let val: Vec<(f64, f64)> = history
        .iter()
        .filter_map(|r| Some((r.step as f64, r.val_loss.filter(|v| *v > 0.0)?.log10())))
        .collect();
    let all = train.iter().chain(&val);
    let (x_max, y_min, y_max) = all.fold((1.0f64, f64::MAX, f64::MIN), |(x, lo, hi), p| {
        (x.max(p.0), lo.min(p.1), hi.max(p.1))
    });
    if y_min <= y_max {
        let (y_lo, y_hi) = (y_min.floor(), y_max.ceil().max(y_min.floor() + 1.0));
        let to_pixel = |(x, y): (f64, f64)| {
            let px = MARGIN as f64 + x / x_max * (WIDTH - 2 * MARGIN) as f64;
            let py = (HEIGHT - MARGIN) as f64
                - (y - y_lo) / (y_hi - y_lo) * (HEIGHT - 2 * MARGIN) as f64;
            (px, py)
        };
        let mut decade = y_lo;
        while decade <= y_hi {
            canvas.line(
                to_pixel((0.0, decade)),
                to_pixel((x_max, decade)),
                [220, 220, 220],
            );
            decade += 1.0;
        }
        canvas.polyline(
            &train.iter().map(|&p| to_pixel(p)).collect::<Vec<_>>(),
            TRAIN_COLOUR,
        );
        canvas.polyline(
            &val.iter().map(|&p| to_pixel(p)).collect::<Vec<_>>(),
            VAL_COLOUR,
        );
    }
    let axis = [0, 0, 0];
    let origin = (MARGIN as f64, (HEIGHT - MARGIN) as f64);
    canvas.line(origin, ((WIDTH - MARGIN) as f64, origin.1), axis);
    canvas.line(origin, (origin.0, MARGIN as f64), axis);
    canvas.encode()
}

struct Canvas {
    pixels: Vec<u8>,
}

impl Canvas {
    fn new() -> Self {
        Self {
            pixels: vec![255; WIDTH * HEIGHT * 3],
        }
    }

    fn plot(&mut self, x: f64, y: f64, colour: [u8; 3]) {
        if x >= 0.0 && y >= 0.0 && (x as usize) < WIDTH && (y as usize) < HEIGHT {
            let i = (y as usize * WIDTH + x as usize) * 3;
            self.pixels[i..i + 3].copy_from_slice(&colour);
        }
    }

    fn line(&mut self, from: (f64, f64), to: (f64, f64), colour: [u8; 3]) {
        let steps = (to.0 - from.0)
            .abs()
            .max((to.1 - from.1).abs())
            .ceil()
            .max(1.0) as usize;
        for i in 0..=steps {
            let t = i as f64 / steps as f64;
            self.plot(
                from.0 + t * (to.0 - from.0),
                from.1 + t * (to.1 - from.1),
                colour,
            );
        }
    }

    fn polyline(&mut self, points: &[(f64, f64)], colour: [u8; 3]) {
        for pair in points.windows(2) {
            self.line(pair[0], pair[1], colour);
        }
        if let [only] = points {
            self.plot(only.0, only.1, colour);
        }
    }

    fn encode(&self) -> std::result::Result<Vec<u8>, png::EncodingError> {
        let mut out = Vec::new();
        let mut encoder = png::Encoder::new(&mut out, WIDTH as u32, HEIGHT as u32);
        encoder.set_color(png::ColorType::Rgb);
        encoder.set_depth(png::BitDepth::Eight);
        let mut writer = encoder.write_header()?;
        writer.write_image_data(&self.pixels)?;
        writer.finish()?;
        Ok(out)
    }
}
