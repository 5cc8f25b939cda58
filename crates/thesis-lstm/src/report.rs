//! The loss history of a model directory: `loss_history.csv` and `loss_curve.png`.

use std::fmt::Write as _;
use std::path::Path;

use crate::error::{Result, ThesisError};
use crate::fsutil::write_atomic;
use crate::store::HistoryRow;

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
    let png = loss_curve_png(history).map_err(|source| ThesisError::Plot {
        path: path.clone(),
        source,
    })?;
    write_atomic(&path, &png)
}

/// Reads a `loss_history.csv` (as [`write_loss_history`] writes it: `step,epoch,train_loss,
/// val_loss` with an empty validation loss on most rows).
pub fn read_loss_history(path: impl AsRef<Path>) -> Result<Vec<HistoryRow>> {
    let path = path.as_ref();
    let text = crate::fsutil::read_text(path)?;
    let bad = |line: usize, why: &str| ThesisError::invalid(path, format!("line {line}: {why}"));
    let mut rows = Vec::new();
    for (n, line) in text.lines().enumerate().skip(1) {
        if line.trim().is_empty() {
            continue;
        }
        let fields: Vec<&str> = line.split(',').map(str::trim).collect();
        let [step, epoch, train, val] = fields[..] else {
            return Err(bad(n + 1, "expected step,epoch,train_loss,val_loss"));
        };
        let number = |field: &str| field.parse::<f64>().map_err(|_| bad(n + 1, "not a number"));
        let count = |field: &str| {
            field
                .parse::<usize>()
                .map_err(|_| bad(n + 1, "not a count"))
        };
        rows.push(HistoryRow {
            step: count(step)?,
            epoch: count(epoch)?,
            train_loss: number(train)?,
            val_loss: if val.is_empty() {
                None
            } else {
                Some(number(val)?)
            },
        });
    }
    Ok(rows)
}

/// Writes `dir/loss_curve.png` (atomically) from `dir/loss_history.csv`, e.g. to redraw the
/// curve of a model trained before the plot changed.
pub fn redraw_loss_curve(dir: impl AsRef<Path>) -> Result<()> {
    let dir = dir.as_ref();
    let history = read_loss_history(dir.join("loss_history.csv"))?;
    let path = dir.join("loss_curve.png");
    let png = loss_curve_png(&history).map_err(|source| ThesisError::Plot {
        path: path.clone(),
        source,
    })?;
    write_atomic(&path, &png)
}

/// The loss curve like the thesis's Fig 5.1: step on x, loss on a log10 y axis; training loss
/// in blue, validation loss (one point per epoch, joined) in orange, with a title, axis titles,
/// tick labels and a legend (see [`render::LinePlot`]).
pub fn loss_curve_png(history: &[HistoryRow]) -> std::result::Result<Vec<u8>, render::RenderError> {
    loss_curve_plot(history).encode_png()
}

/// The plot [`loss_curve_png`] draws, to change or draw elsewhere.
pub fn loss_curve_plot(history: &[HistoryRow]) -> render::LinePlot {
    let train: Vec<(f64, f64)> = history
        .iter()
        .map(|r| (r.step as f64, r.train_loss))
        .collect();
    let val: Vec<(f64, f64)> = history
        .iter()
        .filter_map(|r| Some((r.step as f64, r.val_loss?)))
        .collect();
    let last_step = history.last().map_or(1, |r| r.step.max(1));
    let mut plot = render::LinePlot::new("Training loss")
        .x_label("optimizer step")
        .y_label("loss (masked MSE, log scale)")
        .log_y(true)
        .x_range(0.0, last_step as f64)
        .series(render::Series::new("training loss", train, TRAIN_COLOUR));
    if !val.is_empty() {
        plot = plot.series(render::Series::new("validation loss", val, VAL_COLOUR));
    }
    plot
}

#[cfg(test)]
mod tests {
    use super::*;

    fn history() -> Vec<HistoryRow> {
        (1..=130)
            .map(|step| HistoryRow {
                step,
                epoch: (step - 1) / 10,
                train_loss: 0.25 * (-(step as f64) / 30.0).exp() + 0.002,
                val_loss: (step % 10 == 0).then(|| 0.3 * (-(step as f64) / 40.0).exp() + 0.004),
            })
            .collect()
    }

    /// Dark pixels (text or lines) in a rectangle of an RGB(A) image.
    fn dark_pixels(image: &[u8], width: u32, channels: usize, rect: [u32; 4]) -> usize {
        let [x0, y0, x1, y1] = rect;
        (y0..y1)
            .flat_map(|y| (x0..x1).map(move |x| (x, y)))
            .filter(|&(x, y)| {
                let i = (y * width + x) as usize * channels;
                image[i..i + 3].iter().all(|&c| c < 110)
            })
            .count()
    }

    #[test]
    fn the_loss_curve_has_text_in_its_margins() {
        let plot = loss_curve_plot(&history());
        let pixmap = plot.render().unwrap();
        let (width, height) = (pixmap.width(), pixmap.height());
        let image = pixmap.data();
        // The old curve (drawn without text) had its axes 40 px from the left and bottom
        // edges and nothing outside them: these bands were white.
        // The left band: the rotated y axis title.
        let left = dark_pixels(image, width, 4, [0, 40, 36, height - 60]);
        // The bottom band, below the tick marks: tick numbers and the x axis title.
        let bottom = dark_pixels(image, width, 4, [100, height - 35, width - 40, height]);
        // The title band above the plot area.
        let title = dark_pixels(image, width, 4, [200, 0, width - 200, 30]);
        // Tick labels of the y axis, left of the axis.
        let ticks = dark_pixels(image, width, 4, [36, 40, 70, height - 60]);
        assert!(ticks > 40, "{ticks} dark pixels where the y tick labels go");
        assert!(left > 150, "{left} dark pixels in the left margin");
        assert!(bottom > 150, "{bottom} dark pixels in the bottom margin");
        assert!(title > 60, "{title} dark pixels in the title band");
        // The bytes written are that picture.
        let png = loss_curve_png(&history()).unwrap();
        assert_eq!(&png[1..4], b"PNG");
    }

    #[test]
    fn the_csv_reads_back_and_the_builtin_curve_has_text() {
        let dir = std::env::temp_dir().join(format!("choreo-report-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        write_loss_history(&dir, &history()).unwrap();
        let read = read_loss_history(dir.join("loss_history.csv")).unwrap();
        assert_eq!(read, history());
        std::fs::remove_dir_all(&dir).unwrap();

        // The committed curve of the built-in model is the one this code draws from its CSV
        // (`cargo run --release -p choreo-thesis-lstm --example redraw_loss_curve models/builtin`).
        let builtin = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../models/builtin");
        let committed = std::fs::read(builtin.join("loss_curve.png")).unwrap();
        let pixmap = render::tiny_skia::Pixmap::decode_png(&committed).unwrap();
        let (width, height) = (pixmap.width(), pixmap.height());
        let image = pixmap.data();
        assert!(dark_pixels(image, width, 4, [0, 40, 36, height - 60]) > 150);
        assert!(dark_pixels(image, width, 4, [100, height - 35, width - 40, height]) > 150);
        assert!(dark_pixels(image, width, 4, [200, 0, width - 200, 30]) > 60);
        let history = read_loss_history(builtin.join("loss_history.csv")).unwrap();
        assert_eq!(committed, loss_curve_png(&history).unwrap());
    }
}
