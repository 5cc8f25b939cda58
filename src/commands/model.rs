//! `choreo train`, `choreo dance` and `choreo eval`: the model pipeline of `choreo-model`.

use anyhow::{Context, Result};
use choreo_model::pipeline::{EvalReport, Scores};
use choreo_model::{
    ChoreoConfig, Choreographer, ModelConfig, TrainEvent, TrainOptions, TrainingConfig,
    default_device, evaluate_on_dataset, train_on_dataset,
};
use clap::Args;
use indicatif::{ProgressBar, ProgressStyle};
use std::path::{Path, PathBuf};
use std::time::Instant;

/// Frames per second of the features and motion when no config says otherwise (the thesis's).
const DEFAULT_FPS: f64 = 26.0;

/// Arguments of `choreo train`.
#[derive(Args)]
pub struct TrainArgs {
    /// The data set folder (a dataset.toml, e.g. from `choreo dataset import`, or stem pairs).
    data: PathBuf,
    /// The model directory to write (created if missing).
    #[arg(short, long)]
    output: PathBuf,
    /// A TOML file with the model's `ChoreoConfig` (`fps`, `[model]`, `[training]`); the
    /// thesis's settings at 26 fps when absent.
    #[arg(long)]
    config: Option<PathBuf>,
    /// Override the maximum number of epochs.
    #[arg(long)]
    epochs: Option<usize>,
    /// Stop after this many optimizer steps in total.
    #[arg(long)]
    max_steps: Option<usize>,
    /// Continue from the model directory's checkpoint.
    #[arg(long)]
    resume: bool,
}

/// Arguments of `choreo dance`.
#[derive(Args)]
pub struct DanceArgs {
    /// The song (wav, mp3, flac or ogg).
    audio: PathBuf,
    /// The BVH file to write.
    #[arg(short, long)]
    output: PathBuf,
    /// A model directory from `choreo train`; the built-in model when absent.
    #[arg(long)]
    model: Option<PathBuf>,
}

/// Arguments of `choreo eval`.
#[derive(Args)]
pub struct EvalArgs {
    /// The data set folder.
    data: PathBuf,
    /// The model directory.
    #[arg(long)]
    model: PathBuf,
    /// Print the report as JSON instead of a table.
    #[arg(long)]
    json: bool,
}

/// Runs `choreo train`.
pub fn train(args: TrainArgs) -> Result<()> {
    let mut config = match &args.config {
        Some(path) => {
            let text = std::fs::read_to_string(path)
                .with_context(|| format!("reading {}", path.display()))?;
            toml::from_str::<ChoreoConfig>(&text)
                .with_context(|| format!("{}: not a choreo model config", path.display()))?
        }
        None => ChoreoConfig::new(ModelConfig::new(), TrainingConfig::new()).with_fps(DEFAULT_FPS),
    };
    if let Some(epochs) = args.epochs {
        config.training.epochs = epochs;
    }
    let options = TrainOptions {
        resume: args.resume,
        max_steps: args.max_steps,
        ..TrainOptions::default()
    };
    let started = Instant::now();
    println!("loading {} ...", args.data.display());
    let bar = ProgressBar::new(0).with_style(
        ProgressStyle::with_template(
            "{bar:30} step {pos}/{len} epoch {prefix} {msg} [{elapsed_precise}, eta {eta}]",
        )
        .expect("a valid template"),
    );
    let summary = train_on_dataset(&args.data, &args.output, &config, &options, |p| {
        bar.set_length((p.epochs * p.batches_per_epoch) as u64);
        bar.set_position(p.step as u64);
        bar.set_prefix(format!("{}/{}", p.epoch + 1, p.epochs));
        bar.set_message(format!(
            "loss {} val {}",
            optional(p.train_loss),
            optional(p.val_loss)
        ));
        if p.event == TrainEvent::EpochEnd {
            let line = format!(
                "epoch {:>3}: train loss {} val loss {} ({:.0} s)",
                p.epoch + 1,
                optional(p.train_loss),
                optional(p.val_loss),
                p.elapsed.as_secs_f64()
            );
            // A hidden bar (output not a terminal, e.g. a log file) prints nothing itself.
            if bar.is_hidden() {
                println!("{line}");
            } else {
                bar.println(line);
            }
        }
        std::ops::ControlFlow::Continue(())
    })
    .with_context(|| format!("training on {}", args.data.display()))?;
    bar.finish_and_clear();
    println!(
        "trained {} steps, {} epochs{} in {:.1} s: final train loss {}, best val loss {}; model in {}",
        summary.steps,
        summary.epochs,
        if summary.stopped_early {
            " (stopped early)"
        } else {
            ""
        },
        started.elapsed().as_secs_f64(),
        optional(summary.final_train_loss),
        optional(summary.best_val_loss),
        args.output.display()
    );
    Ok(())
}

/// Runs `choreo dance`.
pub fn dance(args: DanceArgs) -> Result<()> {
    let choreographer = load_model(args.model.as_deref())?;
    let bar = ProgressBar::new(0).with_style(
        ProgressStyle::with_template("{bar:30} {pos}/{len} frames [{elapsed_precise}]")
            .expect("a valid template"),
    );
    let motion = choreographer
        .dance_with_progress(&args.audio, |done, total| {
            bar.set_length(total as u64);
            bar.set_position(done as u64);
        })
        .with_context(|| format!("dancing to {}", args.audio.display()))?;
    bar.finish_and_clear();
    motion
        .save(&args.output, &bvh::WriteOptions::default())
        .with_context(|| format!("writing {}", args.output.display()))?;
    println!(
        "wrote {} ({} frames at {} fps)",
        args.output.display(),
        motion.motion.frame_count(),
        choreographer.config().fps
    );
    Ok(())
}

/// Runs `choreo eval`.
pub fn eval(args: EvalArgs) -> Result<()> {
    let choreographer = load_model(Some(&args.model))?;
    let report = evaluate_on_dataset(&choreographer, &args.data)
        .with_context(|| format!("evaluating on {}", args.data.display()))?;
    if args.json {
        println!("{}", serde_json::to_string_pretty(&report)?);
    } else {
        print!("{}", eval_table(&report));
    }
    Ok(())
}

fn load_model(dir: Option<&Path>) -> Result<Choreographer> {
    match dir {
        Some(dir) => Choreographer::load(dir, &default_device())
            .with_context(|| format!("loading the model in {}", dir.display())),
        None => Choreographer::builtin().context("loading the built-in model"),
    }
}

/// The report as a table: one line per sequence and split, model and both baselines.
fn eval_table(report: &EvalReport) -> String {
    let mut table = format!(
        "{:<14} {:<5} {:>6} | {:>9} {:>10} {:>7} | {:>9} {:>7} | {:>9} {:>7}\n",
        "sequence",
        "split",
        "frames",
        "model MSE",
        "model SSE",
        "deg",
        "mean MSE",
        "deg",
        "NN MSE",
        "deg"
    );
    let mut row = |name: &str, split: &str, s: &Scores| {
        table.push_str(&format!(
            "{:<14} {:<5} {:>6} | {:>9.5} {:>10.1} {:>7.2} | {:>9.5} {:>7.2} | {:>9.5} {:>7.2}\n",
            name,
            split,
            s.frames,
            s.model.mse,
            s.model.sse,
            s.model.angle_deg,
            s.mean_pose.mse,
            s.mean_pose.angle_deg,
            s.nearest_neighbour.mse,
            s.nearest_neighbour.angle_deg
        ));
    };
    for sequence in &report.sequences {
        row(&sequence.name, &sequence.split, &sequence.scores);
    }
    if let Some(train) = &report.train {
        row("ALL", "train", train);
    }
    if let Some(validation) = &report.validation {
        row("ALL", "val", validation);
    }
    table
}

fn optional(value: Option<f64>) -> String {
    value.map_or_else(|| "-".to_string(), |v| format!("{v:.5}"))
}
