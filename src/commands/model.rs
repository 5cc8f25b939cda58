//! `choreo train`, `choreo dance` and `choreo eval`: the model pipeline of `choreo-model`.

use anyhow::{Context, Result};
use choreo_model::dataset::Split;
use choreo_model::evaluation::thesis_scores::{EvalReport, Scores, evaluate_on_dataset};
use choreo_model::evaluation::{
    DanceEvaluation, EvalOptions, evaluate_dances_with, evaluation_text,
};
use choreo_model::thesis::{
    ChoreoConfig, TrainEvent, TrainOptions, TrainProgress, train_on_dataset,
};
use choreo_model::{Choreographer, DanceOptions, Method, ModelDir, train_choreography};
use clap::Args;
use clap::builder::{PossibleValuesParser, TypedValueParser};
use indicatif::{ProgressBar, ProgressStyle};
use std::path::{Path, PathBuf};
use std::time::Instant;

/// Arguments of `choreo train`.
#[derive(Args)]
pub struct TrainArgs {
    /// The data set folder (a dataset.toml, e.g. from `choreo dataset import`, or stem pairs).
    data: PathBuf,
    /// The model directory to write (created if missing; locked while training, so that a
    /// second run into it is refused).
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
    /// Replace the trained model of that method already in the output directory (without it,
    /// and without --resume, an existing model is never touched).
    #[arg(long)]
    overwrite: bool,
    /// Which generator to train: `choreography` (the default: a unit library, a graph and a
    /// music match, in MODEL_DIR/choreography) or `thesis` (the LSTM network). `--config`,
    /// `--epochs`, `--max-steps` and `--resume` are the network's and imply `thesis`.
    #[arg(long)]
    method: Option<Method>,
}

/// Arguments of `choreo dance`.
#[derive(Args)]
pub struct DanceArgs {
    /// The song (wav, mp3, flac or ogg).
    audio: PathBuf,
    /// The BVH file to write; `-` for standard output (a FIFO or a device is written into);
    /// a .glb or .gltf name writes glTF (a skinned figure).
    #[arg(short, long, value_parser = super::output_path)]
    output: PathBuf,
    #[command(flatten)]
    gltf: super::GltfArgs,
    /// A model directory from `choreo train`; the built-in model when absent.
    #[arg(long)]
    model: Option<PathBuf>,
    /// `choreography` (real motion re-composed on the song's beats; the default) or `thesis`
    /// (the thesis's LSTM network). With --model, the default is what the directory holds.
    #[arg(long)]
    method: Option<Method>,
    /// The same seed and song give the same dance; another seed, another dance.
    #[arg(long, default_value_t = 0)]
    seed: u64,
    /// Dance as this character: a BVH file whose skeleton (hierarchy, offsets, channel
    /// orders) the dance is retargeted onto; its frames are not used.
    #[arg(long, value_name = "RIG.bvh")]
    skeleton: Option<PathBuf>,
    /// With --skeleton: a TOML file of `"target joint" = "source joint"` pairs for joint names
    /// the built-in table does not know.
    #[arg(long, value_name = "MAP.toml", requires = "skeleton")]
    map: Option<PathBuf>,
    #[command(flatten)]
    direction: super::direct::DirectionArgs,
    #[command(flatten)]
    staging: super::staging::StagingArgs,
    /// Say how the song was heard (tempo, metre and how sure), what was chosen where the
    /// music left it open, and which style was danced and why.
    #[arg(long, short)]
    verbose: bool,
}

/// Which songs `choreo eval` dances and scores: those of one split (`val`: new to every
/// generator trained on this data set; `train`: the ones the generators learned from), or
/// `all` (one table per split, train first).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum EvalSplit {
    /// The songs of one split.
    One(Split),
    /// One table per split, train first.
    All,
}

/// `--split`: `val` or `train` (the dataset crate's names of the splits) or `all`.
fn eval_split_parser() -> impl TypedValueParser<Value = EvalSplit> {
    PossibleValuesParser::new([Split::Val.name(), Split::Train.name(), "all"])
        .map(|name| name.parse::<Split>().map_or(EvalSplit::All, EvalSplit::One))
}

/// Arguments of `choreo eval`.
#[derive(Args)]
#[command(
    after_long_help = "JSON (--json): {\"dance\": D, \"mse\": M} with one split, \
{\"dance\": {\"train\": D, \"val\": D}, \"mse\": M} with --split all. Each D has \
\"split\" (\"train\" or \"val\"), \"table\" (the rows, each with its mean, per style and per \
song scores, and style_confusion: per target style the shares of its windows recognised as \
each style) and \"novelty\"; M is the --mse report or null. A metric without a defined \
value is null."
)]
pub struct EvalArgs {
    /// The data set folder (the songs of --split are danced to; its training split is what
    /// the generators and controls learned from).
    data: PathBuf,
    /// Which songs to dance and score: `val` (songs no generator trained on this data set
    /// saw), `train` (the songs they learned from; the random-motion control then takes
    /// another training dance than the song's own) or `all` (one table per split, train
    /// first; JSON `{"dance": {"train": ..., "val": ...}}`, --report writes DIR/train and
    /// DIR/val). The FID reference is all real dances either way.
    #[arg(long, default_value = "val", value_parser = eval_split_parser())]
    split: EvalSplit,
    /// A model directory: its choreography library and/or thesis network replace the
    /// built-in ones in the table (a directory that holds neither is refused).
    #[arg(long)]
    model: Option<PathBuf>,
    /// A folder of BVH files named like the data set's pairs (`DANCE_W_3.bvh`), scored as
    /// one more row: any generator's dances, ours or another's. A song whose file is missing
    /// or unreadable is listed with the reason; when no file can be scored, eval fails.
    #[arg(long)]
    generated: Option<PathBuf>,
    /// Write `report.md` with the tables and plots into this folder (with --split all, one
    /// report per split in DIR/train and DIR/val).
    #[arg(long)]
    report: Option<PathBuf>,
    /// Seed of the generators and of the random-motion control.
    #[arg(long, default_value_t = 0)]
    seed: u64,
    /// Skip the slow/fast test (each song time-stretched by 0.8 and 1.25 and danced again).
    #[arg(long)]
    no_stretch: bool,
    /// Also report the thesis's MSE and joint-angle error of the thesis network against the
    /// mean-pose and nearest-neighbour baselines (they reward standing still).
    #[arg(long)]
    mse: bool,
    /// Print the report as JSON instead of a table (its shape is below, in `--help`).
    #[arg(long)]
    json: bool,
    /// Also ask the choreography generator for this style (repeatable): one more row,
    /// "choreography --style STYLE", whose style column is the share of its windows
    /// recognised as STYLE (a style the style classifier knows: cha-cha, rumba, tango, waltz
    /// for the built-in one).
    #[arg(long, value_name = "STYLE")]
    style: Vec<String>,
}

/// Runs `choreo train`.
pub fn train(args: TrainArgs) -> Result<()> {
    let thesis_options: Vec<&str> = [
        ("--config", args.config.is_some()),
        ("--epochs", args.epochs.is_some()),
        ("--max-steps", args.max_steps.is_some()),
        ("--resume", args.resume),
    ]
    .into_iter()
    .filter_map(|(name, given)| given.then_some(name))
    .collect();
    let method = Method::to_train(args.method, &thesis_options, "add --method thesis")?;
    if args.epochs == Some(0) || args.max_steps == Some(0) {
        anyhow::bail!(
            "--epochs and --max-steps must be at least 1: 0 would publish an untrained model"
        );
    }
    // Taken before anything is trained and held until the model is written: a second run
    // into the same directory is refused, instead of replacing the first one's model.
    let lock = ModelDirLock::take(&args.output)?;
    let result = train_locked(&args, method);
    lock.release(result.is_ok());
    result
}

/// `choreo train` once the model directory is locked.
fn train_locked(args: &TrainArgs, method: Method) -> Result<()> {
    let existing = ModelDir::trained_marker(&args.output, method);
    if existing.is_file() && !args.overwrite && !(method == Method::Thesis && args.resume) {
        anyhow::bail!(
            "{} already holds a trained {method} model ({}): pass --overwrite to replace it{}",
            args.output.display(),
            existing.display(),
            if method == Method::Thesis {
                ", or --resume to continue its training"
            } else {
                ""
            }
        );
    }
    if method == Method::Choreography {
        return train_choreography_cli(args);
    }
    let mut config = match &args.config {
        Some(path) => ChoreoConfig::from_toml_file(path)?,
        None => ChoreoConfig::default(),
    };
    if let Some(epochs) = args.epochs {
        config.training.epochs = epochs;
    }
    let options = TrainOptions {
        resume: args.resume,
        max_steps: args.max_steps,
        // The loss curve is drawn above the network (choreo-evaluation), beside its CSV.
        loss_plot: Some(choreo_model::evaluation::loss::loss_plot),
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
        bar.set_prefix(format!("{}/{}", epoch_number(p), p.epochs));
        bar.set_message(format!(
            "loss {} val {}",
            optional(p.train_loss),
            optional(p.val_loss)
        ));
        if p.event == TrainEvent::EpochEnd {
            let line = format!(
                "epoch {:>3}: train loss {} val loss {} ({:.0} s)",
                epoch_number(p),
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
        "trained {}, {}{} in {:.1} s: final train loss {}, best val loss {}; model in {}",
        counted(summary.steps, "step"),
        counted(summary.epochs, "epoch"),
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

/// The lock of a model directory that `choreo train` writes (created if missing).
struct ModelDirLock {
    dir: PathBuf,
    created: bool,
    _lock: choreo_model::atomic_file::FolderLock,
}

impl ModelDirLock {
    /// Creates `dir` if missing and locks it; refused, naming `dir`, when it is not a folder
    /// or another run holds its lock.
    fn take(dir: &Path) -> Result<ModelDirLock> {
        match std::fs::metadata(dir) {
            Ok(metadata) if !metadata.is_dir() => anyhow::bail!(
                "{}: exists and is not a folder; a model directory is one (choose another -o)",
                dir.display()
            ),
            _ => {}
        }
        let created = !dir.exists();
        std::fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
        let lock = choreo_model::atomic_file::FolderLock::try_lock(dir).map_err(|error| {
            if error.kind() == std::io::ErrorKind::WouldBlock {
                anyhow::anyhow!(
                    "{}: another `choreo train` is writing this model directory; wait for it \
                     to end, or choose another -o",
                    dir.display()
                )
            } else {
                anyhow::anyhow!("{}: cannot lock it: {error}", dir.display())
            }
        })?;
        Ok(ModelDirLock {
            dir: dir.to_path_buf(),
            created,
            _lock: lock,
        })
    }

    /// Unlocks; a directory this run created is removed again when nothing was written into
    /// it (a failed run leaves no empty model directory behind).
    fn release(self, succeeded: bool) {
        if self.created && !succeeded {
            // Only removes an empty folder.
            let _ = std::fs::remove_dir(&self.dir);
        }
    }
}

/// The epoch a progress report is about, numbered from 1: the one running, or at an epoch's
/// end (when `p.epoch` already counts it as done and no batch of the next has run) the one
/// just finished.
fn epoch_number(p: &TrainProgress) -> usize {
    if p.batch == 0 && p.epoch > 0 {
        p.epoch
    } else {
        p.epoch + 1
    }
}

/// "1 step", "2 steps".
fn counted(n: usize, noun: &str) -> String {
    if n == 1 {
        format!("1 {noun}")
    } else {
        format!("{n} {noun}s")
    }
}

/// Runs `choreo train --method choreography`: the unit library, graph and match.
fn train_choreography_cli(args: &TrainArgs) -> Result<()> {
    let started = Instant::now();
    let bar = ProgressBar::new(0).with_style(
        ProgressStyle::with_template("{bar:30} {pos}/{len} dances analysed [{elapsed_precise}]")
            .expect("a valid template"),
    );
    println!("loading {} ...", args.data.display());
    let stats = train_choreography(&args.data, &args.output, |done, total| {
        bar.set_length(total as u64);
        bar.set_position(done as u64);
        std::ops::ControlFlow::Continue(())
    })
    .with_context(|| format!("training on {}", args.data.display()))?
    .context("training stopped")?;
    bar.finish_and_clear();
    let classifier = choreo_model::style::style_classifier_path(&args.output);
    if classifier.is_file() {
        println!(
            "style classifier of the training dances in {}",
            classifier.display()
        );
    } else {
        println!("no style classifier: the training dances have fewer than two styles");
    }
    println!(
        "built a choreography library in {:.1} s: {} units, {} edges ({} jumps), \
         {:.1} % reachable, {:.1} % can continue, {:.1} % in the largest strongly connected part; \
         model in {}",
        started.elapsed().as_secs_f64(),
        stats.units,
        stats.edges,
        stats.jumps,
        100.0 * stats.reachable,
        100.0 * stats.can_continue,
        100.0 * stats.largest_component,
        args.output.display()
    );
    Ok(())
}

/// Runs `choreo dance`.
pub fn dance(args: DanceArgs) -> Result<()> {
    super::refuse_overwriting_input(&args.audio, &args.output)?;
    if let Some(skeleton) = &args.skeleton {
        super::refuse_overwriting_input(skeleton, &args.output)?;
    }
    let character = args
        .skeleton
        .as_deref()
        .map(|skeleton| super::retarget::read_character(skeleton, args.map.as_deref()))
        .transpose()?;
    let generator = load_generator(args.model.as_deref(), args.method)?;
    let options = DanceOptions {
        seed: args.seed,
        ..DanceOptions::default()
    };
    let (area, keys) = args.staging.resolve(&generator)?;
    let direction = choreo_model::Direction {
        area,
        keys,
        ..args.direction.direction()
    };
    let spinner = ProgressBar::new_spinner().with_message(format!(
        "dancing ({}) to {}",
        generator.method(),
        args.audio.display()
    ));
    spinner.enable_steady_tick(std::time::Duration::from_millis(120));
    let dance = generator
        .dance_directed(&args.audio, &options, &direction)
        .with_context(|| format!("dancing to {}", args.audio.display()))
        .map_err(|e| super::staging::name_the_option(e, &args.audio))?;
    spinner.finish_and_clear();
    let dance = match (&character, &args.skeleton) {
        (Some(character), Some(skeleton)) => {
            let dance = character
                .perform(dance)
                .with_context(|| format!("putting the dance on {}", skeleton.display()))?;
            if let (true, Some(report)) = (args.verbose, &dance.retargeted) {
                super::retarget::print_report(skeleton, report);
            }
            dance
        }
        _ => dance,
    };
    if args.verbose {
        for note in &dance.notes {
            eprintln!("{}: {note}", args.audio.display());
        }
        if !dance.steps.is_empty() {
            let mut clips: Vec<(&str, usize)> = Vec::new();
            for step in &dance.steps {
                match clips.iter_mut().find(|(clip, _)| *clip == step.clip) {
                    Some((_, count)) => *count += 1,
                    None => clips.push((&step.clip, 1)),
                }
            }
            clips.sort_by_key(|c| std::cmp::Reverse(c.1));
            let list: Vec<String> = clips.iter().map(|(c, n)| format!("{c} {n}")).collect();
            eprintln!(
                "{}: {} beats danced in {} beats a bar, units from {}",
                args.audio.display(),
                dance.steps.len(),
                dance.beats_per_bar,
                list.join(", ")
            );
        }
    }
    super::write_motion(
        &args.output,
        &dance.motion,
        &choreo_model::bvh::WriteOptions::default(),
        args.gltf,
    )?;
    let line = format!(
        "wrote {} ({} frames at {} fps, {})",
        args.output.display(),
        dance.motion.motion.frame_count(),
        generator.fps(&options),
        generator.method()
    );
    super::say(&args.output, &line);
    Ok(())
}

fn load_generator(dir: Option<&Path>, method: Option<Method>) -> Result<Choreographer> {
    match dir {
        Some(dir) => Choreographer::load(dir, method)
            .with_context(|| format!("loading the model in {}", dir.display())),
        None => {
            Choreographer::builtin(method.unwrap_or_default()).context("loading the built-in model")
        }
    }
}

/// Runs `choreo eval`.
pub fn eval(args: EvalArgs) -> Result<()> {
    // A --model that holds nothing is an error, never a silent fall-back on the built-in one.
    let model_dir = args.model.as_deref().map(ModelDir::open).transpose()?;
    let load = |method| -> Result<Option<Choreographer>> {
        match &model_dir {
            Some(dir) if dir.holds(method) => {
                Ok(Some(load_generator(Some(dir.path()), Some(method))?))
            }
            _ => Ok(None),
        }
    };
    let choreography = load(Method::Choreography)?;
    let thesis = load(Method::Thesis)?;
    // The model directory's own classifier (trained with its library), else the built-in one.
    let style_classifier = match &args.model {
        Some(dir) => choreo_model::style::load_style_classifier(dir)?,
        None => None,
    };
    let splits: &[Split] = match &args.split {
        EvalSplit::One(split) => std::slice::from_ref(split),
        EvalSplit::All => &[Split::Train, Split::Val],
    };
    // The dance metrics need songs of the split; a data set without a validation split
    // (e.g. the thesis reproduction's one song) can still be scored with --mse.
    let has_split = |split: Split| {
        choreo_model::dataset::DataSet::open(&args.data)
            .map(|set| set.pairs(split).next().is_some())
            .unwrap_or(true)
    };
    let bar = ProgressBar::new(0).with_style(
        ProgressStyle::with_template("{bar:30} {pos}/{len} evaluating {msg} [{elapsed_precise}]")
            .expect("a valid template"),
    );
    bar.enable_steady_tick(std::time::Duration::from_millis(120));
    let mut evaluations: Vec<(Split, Option<DanceEvaluation>)> = Vec::new();
    for &split in splits {
        if !has_split(split) && args.mse {
            evaluations.push((split, None));
            continue;
        }
        let report = match (&args.report, args.split) {
            (Some(dir), EvalSplit::All) => Some(dir.join(split.name())),
            (dir, _) => dir.clone(),
        };
        let options = EvalOptions {
            split,
            choreography: choreography.as_ref(),
            thesis: thesis.as_ref(),
            generated: args.generated.as_deref(),
            stretch_test: !args.no_stretch,
            seed: args.seed,
            report: report.as_deref(),
            styles: &args.style,
            style_classifier: style_classifier.as_ref(),
        };
        let evaluation = evaluate_dances_with(&args.data, &options, |progress| {
            bar.set_length(progress.total as u64);
            bar.set_position(progress.done as u64);
            bar.set_message(format!("({}): {}", split.name(), progress.what));
            std::ops::ControlFlow::Continue(())
        })
        .with_context(|| format!("evaluating on {}", args.data.display()))?;
        evaluations.push((split, evaluation));
    }
    let mse = if args.mse {
        bar.set_message("MSE of the thesis network");
        let thesis_dir = model_dir.as_ref().filter(|dir| dir.holds(Method::Thesis));
        let model = load_generator(thesis_dir.map(ModelDir::path), Some(Method::Thesis))?;
        let network = model.thesis().context("the thesis network")?;
        Some(
            evaluate_on_dataset(network, &args.data)
                .with_context(|| format!("evaluating on {}", args.data.display()))?,
        )
    } else {
        None
    };
    bar.finish_and_clear();
    if args.json {
        print_json(&args, &evaluations, mse.as_ref())
    } else {
        print_text(&args, &evaluations, mse.as_ref());
        Ok(())
    }
}

/// `choreo eval --json`: the dance tables (one per split with `--split all`) and the thesis
/// network's scores, on standard output.
fn print_json(
    args: &EvalArgs,
    evaluations: &[(Split, Option<DanceEvaluation>)],
    mse: Option<&EvalReport>,
) -> Result<()> {
    // The table goes to standard output as JSON; a person still hears what was skipped.
    for (_, evaluation) in evaluations {
        for skipped in evaluation.iter().flat_map(|e| &e.not_scored) {
            eprintln!(
                "warning: --generated: {} not scored: {}: {}",
                skipped.song, skipped.file, skipped.reason
            );
        }
    }
    let dance = match (args.split, evaluations) {
        (EvalSplit::All, evaluations) => serde_json::Value::Object(
            evaluations
                .iter()
                .map(|(split, evaluation)| {
                    Ok((split.name().to_string(), serde_json::to_value(evaluation)?))
                })
                .collect::<Result<_>>()?,
        ),
        (_, [(_, evaluation)]) => serde_json::to_value(evaluation)?,
        _ => serde_json::Value::Null,
    };
    let json = serde_json::json!({ "dance": dance, "mse": mse });
    println!("{}", serde_json::to_string_pretty(&json)?);
    Ok(())
}

/// `choreo eval`: the tables as text, and where the reports were written.
fn print_text(
    args: &EvalArgs,
    evaluations: &[(Split, Option<DanceEvaluation>)],
    mse: Option<&EvalReport>,
) {
    for (i, (split, evaluation)) in evaluations.iter().enumerate() {
        if i > 0 {
            println!();
        }
        match evaluation {
            Some(evaluation) => print!("{}", evaluation_text(evaluation)),
            None => println!(
                "no {} pairs in {}: the dance metrics need songs of that split",
                split.name(),
                args.data.display()
            ),
        }
    }
    if let Some(report) = mse {
        println!();
        print!("{}", eval_table(report));
    }
    if let Some(dir) = &args.report {
        for (split, evaluation) in evaluations {
            if evaluation.is_some() {
                let dir = match args.split {
                    EvalSplit::All => dir.join(split.name()),
                    _ => dir.clone(),
                };
                println!("report: {}", dir.join("report.md").display());
            }
        }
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
        row("ALL", Split::Train.name(), train);
    }
    if let Some(validation) = &report.validation {
        row("ALL", Split::Val.name(), validation);
    }
    table
}

fn optional(value: Option<f64>) -> String {
    value.map_or_else(|| "-".to_string(), |v| format!("{v:.5}"))
}
