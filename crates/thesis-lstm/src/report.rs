//! The loss history of a model directory: `loss_history.csv`, and `loss_curve.png` when the
//! caller hands training a [`LossPlot`] (this crate draws nothing: the curve is drawn by
//! `choreo_evaluation::loss`, above the generators).

use std::fmt::Write as _;
use std::path::Path;

use crate::error::{Result, ThesisError};
use crate::fsutil::write_atomic;
use crate::store::HistoryRow;

/// Draws the loss curve of a history as PNG bytes (e.g. `choreo_evaluation::loss::loss_plot`),
/// for [`crate::TrainOptions::loss_plot`].
pub type LossPlot =
    fn(&[HistoryRow]) -> std::result::Result<Vec<u8>, Box<dyn std::error::Error + Send + Sync>>;

/// Writes the CSV of `history` into `dir` and, with `plot`, the picture it draws as
/// `loss_curve.png`, both atomically.
pub(crate) fn write_loss_history(
    dir: &Path,
    history: &[HistoryRow],
    plot: Option<LossPlot>,
) -> Result<()> {
    let mut csv = String::from("step,epoch,train_loss,val_loss\n");
    for row in history {
        let val = row.val_loss.map(|v| v.to_string()).unwrap_or_default();
        let _ = writeln!(csv, "{},{},{},{}", row.step, row.epoch, row.train_loss, val);
    }
    write_atomic(&dir.join("loss_history.csv"), csv.as_bytes())?;
    let Some(plot) = plot else {
        return Ok(());
    };
    let path = dir.join("loss_curve.png");
    let png = plot(history).map_err(|source| ThesisError::Plot {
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

#[cfg(test)]
mod tests {
    use super::*;

    fn history() -> Vec<HistoryRow> {
        let row = |step, train_loss, val_loss| HistoryRow {
            step,
            epoch: step / 2,
            train_loss,
            val_loss,
        };
        vec![
            row(1, 0.25, None),
            row(2, 0.125, Some(0.3)),
            row(3, 0.0625, None),
        ]
    }

    #[test]
    fn the_csv_reads_back_and_the_plot_is_the_callers() {
        let dir = std::env::temp_dir().join(format!("choreo-report-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        write_loss_history(&dir, &history(), None).unwrap();
        let read = read_loss_history(dir.join("loss_history.csv")).unwrap();
        assert_eq!(read, history());
        // Without a plot no picture; with one, the bytes it draws from the whole history.
        assert!(!dir.join("loss_curve.png").exists());
        let rows: LossPlot = |h| Ok(format!("{} rows", h.len()).into_bytes());
        write_loss_history(&dir, &history(), Some(rows)).unwrap();
        assert_eq!(
            std::fs::read(dir.join("loss_curve.png")).unwrap(),
            b"3 rows"
        );
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
