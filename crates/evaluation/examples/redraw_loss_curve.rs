//! Redraws `DIR/loss_curve.png` from `DIR/loss_history.csv` for each model directory given,
//! e.g. `cargo run --release -p choreo-evaluation --example redraw_loss_curve models/builtin`.

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let dirs: Vec<std::path::PathBuf> = std::env::args_os().skip(1).map(Into::into).collect();
    if dirs.is_empty() {
        return Err("usage: redraw_loss_curve MODEL_DIR...".into());
    }
    for dir in dirs {
        choreo_evaluation::loss::redraw_loss_curve(&dir)?;
        println!("wrote {}", dir.join("loss_curve.png").display());
    }
    Ok(())
}
