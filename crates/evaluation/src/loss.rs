//! The thesis network's loss curve, `loss_curve.png` beside its `loss_history.csv`: drawn here
//! (thesis-lstm draws nothing), handed to training as [`thesis_lstm::TrainOptions::loss_plot`]
//! ([`loss_plot`]) and redrawn from a model directory's history ([`redraw_loss_curve`]).

use std::path::Path;

use thesis_lstm::report::read_loss_history;
use thesis_lstm::store::HistoryRow;

use crate::error::{EvalError, Result};

const TRAIN_COLOUR: [u8; 3] = [31, 119, 180];
const VAL_COLOUR: [u8; 3] = [255, 127, 14];

/// Writes `dir/loss_curve.png` (atomically) from `dir/loss_history.csv`, e.g. to redraw the
/// curve of a model trained before the plot changed.
pub fn redraw_loss_curve(dir: impl AsRef<Path>) -> Result<()> {
    let dir = dir.as_ref();
    let history = read_loss_history(dir.join("loss_history.csv"))?;
    let path = dir.join("loss_curve.png");
    let png = loss_curve_png(&history).map_err(|source| EvalError::Plot {
        path: path.clone(),
        source,
    })?;
    atomic_file::write_atomic(&path, &png).map_err(|e| EvalError::io(&path, e))
}

/// [`loss_curve_png`] as training wants it ([`thesis_lstm::LossPlot`]): every caller that trains
/// the thesis network (the CLI, the Python package) passes it, so `loss_curve.png` is written
/// beside `loss_history.csv` at every checkpoint.
pub fn loss_plot(
    history: &[HistoryRow],
) -> std::result::Result<Vec<u8>, Box<dyn std::error::Error + Send + Sync>> {
    Ok(loss_curve_png(history)?)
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
        // What training is handed draws the same picture.
        assert_eq!(loss_plot(&history()).unwrap(), png);
    }

    #[test]
    fn the_builtin_curve_has_text_and_is_the_one_drawn_from_its_csv() {
        // The committed curve of the built-in model is the one this code draws from its CSV
        // (`cargo run --release -p choreo-evaluation --example redraw_loss_curve models/builtin`).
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
