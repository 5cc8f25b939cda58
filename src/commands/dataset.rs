//! `choreo dataset`: import third-party data into choreo's data-set layout, and take subsets.

use anyhow::{Context, Result};
use choreo_model::Character;
use choreo_model::bvh::Skeleton;
use choreo_model::bvh::rotations::DVec3;
use choreo_model::dataset::Split;
use choreo_model::dataset::bvh_pairs::{BvhImportOptions, import as import_pairs, list_pairs};
use choreo_model::dataset::dance_with_melody::{
    DRAWING_PARENTS, DRAWING_POINT_COUNT, FPS, ImportOptions, ImportedSequence, POINT_COUNT,
    SequenceQuality, drawing_points, import, list_sequences,
};
use choreo_model::render::{ContactSheet, Figure, RenderOptions, Scene};
use clap::builder::{PossibleValuesParser, TypedValueParser};
use clap::{Args, Subcommand, ValueEnum};
use indicatif::{ProgressBar, ProgressStyle};
use std::path::{Path, PathBuf};
use std::time::Instant;

/// Data-set commands.
#[derive(Subcommand)]
pub enum DatasetCommand {
    /// Convert a third-party data set into BVH files and a dataset.toml manifest.
    Import(ImportArgs),
    /// Write a data set of some pairs of another: DIR/dataset.toml naming DATA's files.
    Subset(SubsetArgs),
}

/// Arguments of `choreo dataset subset`.
#[derive(Args)]
pub struct SubsetArgs {
    /// The data set folder to take pairs from (a dataset.toml or stem pairs).
    data: PathBuf,
    /// The pairs to keep, by motion file stem, comma-separated (e.g. DANCE_W_5,DANCE_C_1).
    #[arg(long, value_delimiter = ',', required = true)]
    pairs: Vec<String>,
    /// The folder to write the subset's dataset.toml to (created if missing).
    #[arg(short, long)]
    output: PathBuf,
    /// Put every pair of the subset in this split (train: fits the model; val: held out to
    /// choose models and stop training; test: held out for the final evaluation) instead of
    /// keeping DATA's.
    #[arg(long, value_parser = split_parser())]
    split: Option<Split>,
}

/// A split on the command line, by its name in dataset.toml.
fn split_parser() -> impl TypedValueParser<Value = Split> {
    PossibleValuesParser::new(Split::ALL.map(Split::name)).try_map(|name| name.parse::<Split>())
}

/// The data sets `choreo dataset import` knows.
#[derive(Clone, Copy, ValueEnum)]
pub enum Source {
    /// Tang et al. 2018, "Dance with Melody": 23 point positions per frame at 25 fps.
    DanceWithMelody,
    /// A folder of NAME.bvh + NAME.{wav,flac,ogg,mp3} pairs of any skeleton and frame rate
    /// (optional NAME.toml: style, audio_offset_s, split), retargeted onto the library's
    /// skeleton (or --skeleton's) at 25 fps (or --fps).
    Bvh,
}

/// Arguments of `choreo dataset import`.
#[derive(Args)]
pub struct ImportArgs {
    /// Which data set SRC holds.
    #[arg(value_enum)]
    source: Source,
    /// The data set folder (e.g. ../shared/data/dance-with-melody).
    src: PathBuf,
    /// The folder to write the BVH files and dataset.toml to (created if missing).
    dst: PathBuf,
    /// Also write DST/<name>.png per sequence: 8 frames of source points and imported
    /// skeleton overlaid.
    #[arg(long)]
    contact_sheets: bool,
    /// bvh only: the frame rate to resample the motion to (default 25, the
    /// Dance-with-Melody import's and the built-in model's).
    #[arg(long, value_parser = super::bvh::parse_fps)]
    fps: Option<f64>,
    /// bvh only: a TOML file of `"target joint" = "source joint"` pairs for joint names the
    /// built-in table (Mixamo, CMU, Rigify, SMPL, Bandai-Namco, choreo) does not know, as
    /// `choreo retarget --map` takes; target joints are those of --skeleton (default the
    /// library's 17: Hips, Spine, Neck, LeftShoulder, LeftArm, LeftForeArm, LeftHand,
    /// LeftUpLeg, LeftLeg, LeftFoot and their Right twins).
    #[arg(long, value_name = "MAP.toml")]
    map: Option<PathBuf>,
    /// bvh only: the skeleton to retarget the pairs onto, a BVH file whose hierarchy the
    /// data set takes (its frames are not used); default the built-in model's, whose
    /// characters and skeleton a library trained on it shares.
    #[arg(long, value_name = "RIG.bvh")]
    skeleton: Option<PathBuf>,
}

impl ImportArgs {
    /// Refuses the bvh-only options with another source, naming the first one given.
    fn refuse_bvh_options(&self) -> Result<()> {
        let given = [
            ("--fps", self.fps.is_some()),
            ("--map", self.map.is_some()),
            ("--skeleton", self.skeleton.is_some()),
        ];
        if let Some((option, _)) = given.iter().find(|(_, given)| *given) {
            anyhow::bail!("{option} is for `choreo dataset import bvh` only");
        }
        Ok(())
    }

    /// The options and target skeleton of a bvh import: --fps, --map and --skeleton read and
    /// checked before any pair is.
    fn bvh_import(&self) -> Result<(BvhImportOptions, Skeleton)> {
        let mut options = BvhImportOptions::default();
        if let Some(fps) = self.fps {
            options.fps = fps;
        }
        if let Some(map) = &self.map {
            options.retarget.map = super::retarget::read_map(map)?;
        }
        let skeleton = match &self.skeleton {
            Some(path) => {
                Character::from_bvh(path)
                    .with_context(|| format!("reading the skeleton {}", path.display()))?
                    .skeleton
            }
            None => choreo_model::library_skeleton(),
        };
        Ok((options, skeleton))
    }
}

/// Runs a `choreo dataset` command.
pub fn run(command: DatasetCommand) -> Result<()> {
    match command {
        DatasetCommand::Import(args) => match args.source {
            Source::DanceWithMelody => {
                args.refuse_bvh_options()?;
                import_dance_with_melody(&args)
            }
            Source::Bvh => import_bvh(&args),
        },
        DatasetCommand::Subset(args) => subset(&args),
    }
}

fn subset(args: &SubsetArgs) -> Result<()> {
    let manifest =
        choreo_model::dataset::write_subset(&args.data, &args.pairs, args.split, &args.output)
            .with_context(|| format!("taking a subset of {}", args.data.display()))?;
    println!(
        "wrote {} with {} of the pairs of {}",
        args.output
            .join(choreo_model::dataset::MANIFEST_FILE)
            .display(),
        manifest.pairs.len(),
        args.data.display()
    );
    Ok(())
}

fn import_bvh(args: &ImportArgs) -> Result<()> {
    if args.contact_sheets {
        anyhow::bail!("--contact-sheets is for dance-with-melody only");
    }
    let (options, skeleton) = args.bvh_import()?;
    let started = Instant::now();
    let pairs = list_pairs(&args.src)
        .with_context(|| format!("importing {}", args.src.display()))?
        .len();
    let progress = ProgressBar::new(pairs as u64).with_style(
        ProgressStyle::with_template("{bar:40} {pos}/{len} pairs {msg}").expect("a valid template"),
    );
    let imported = import_pairs(&args.src, &args.dst, &skeleton, &options, |done| {
        progress.suspend(|| {
            println!(
                "{:<20} {:>6} frames at {:.1} fps -> {:>6} at {} fps  {} joints mapped, \
                     {} at rest  leg ratio {:.3}",
                done.name,
                done.source_frames,
                done.source_fps,
                done.frames,
                options.fps,
                done.mapped_joints,
                done.joints_at_rest,
                done.leg_ratio,
            )
        });
        progress.inc(1);
    })
    .with_context(|| format!("importing {}", args.src.display()))?;
    progress.finish_and_clear();
    let frames: usize = imported.iter().map(|p| p.frames).sum();
    let held_out = imported.iter().filter(|p| p.split != Split::Train).count();
    println!(
        "imported {} pairs ({} frames, {:.1} min; {} held out of training) into {} in {:.1} s",
        imported.len(),
        frames,
        frames as f64 / options.fps / 60.0,
        held_out,
        args.dst.display(),
        started.elapsed().as_secs_f64()
    );
    Ok(())
}

fn import_dance_with_melody(args: &ImportArgs) -> Result<()> {
    let started = Instant::now();
    let sequences = list_sequences(&args.src)
        .with_context(|| format!("importing {}", args.src.display()))?
        .len();
    let progress = ProgressBar::new(sequences as u64).with_style(
        ProgressStyle::with_template("{bar:40} {pos}/{len} sequences {msg}")
            .expect("a valid template"),
    );
    let sheet_errors = std::sync::Mutex::new(Vec::new());
    let qualities = import(&args.src, &args.dst, &ImportOptions::default(), |done| {
        progress.suspend(|| println!("{}", quality_line(done.quality)));
        if args.contact_sheets
            && let Err(error) = write_contact_sheet(done)
        {
            sheet_errors
                .lock()
                .unwrap_or_else(|e| e.into_inner())
                .push(error);
        }
        progress.inc(1);
    })
    .with_context(|| format!("importing {}", args.src.display()))?;
    progress.finish_and_clear();
    if let Some(error) = sheet_errors
        .into_inner()
        .unwrap_or_else(|e| e.into_inner())
        .pop()
    {
        return Err(error.context("writing a contact sheet"));
    }
    print_summary(&qualities, &args.dst, started.elapsed().as_secs_f64());
    Ok(())
}

fn quality_line(q: &SequenceQuality) -> String {
    let fit = &q.fit;
    format!(
        "{:<11} {:>5} frames  {:<5}  bone angle mean {:.2} p95 {:.2} deg  position mean {:.2} cm  \
         max Euler step {:.1} deg  fallbacks {}  gimbal hand-offs {}",
        q.name,
        q.frames,
        q.split,
        fit.mean_angle_deg,
        fit.p95_angle_deg,
        fit.mean_position_error,
        fit.max_euler_step_deg,
        q.solve.total_fallbacks(),
        q.solve.total_gimbal_hand_offs(),
    )
}

fn print_summary(qualities: &[SequenceQuality], destination: &Path, seconds: f64) {
    let frames: usize = qualities.iter().map(|q| q.frames).sum();
    let weighted = |value: fn(&SequenceQuality) -> f64| {
        qualities
            .iter()
            .map(|q| value(q) * q.frames as f64)
            .sum::<f64>()
            / frames.max(1) as f64
    };
    let worst =
        |value: fn(&SequenceQuality) -> f64| qualities.iter().map(value).fold(0.0, f64::max);
    println!(
        "imported {} sequences ({} frames, {:.1} min) into {} in {:.1} s",
        qualities.len(),
        frames,
        frames as f64 / FPS / 60.0,
        destination.display(),
        seconds
    );
    println!(
        "bone angle mean {:.2} deg (worst sequence {:.2}), p95 worst {:.2} deg; position mean {:.2} cm \
         (worst {:.2}); max Euler step {:.1} deg; fallbacks {}; gimbal hand-offs {}",
        weighted(|q| q.fit.mean_angle_deg),
        worst(|q| q.fit.mean_angle_deg),
        worst(|q| q.fit.p95_angle_deg),
        weighted(|q| q.fit.mean_position_error),
        worst(|q| q.fit.mean_position_error),
        worst(|q| q.fit.max_euler_step_deg),
        qualities
            .iter()
            .map(|q| q.solve.total_fallbacks())
            .sum::<usize>(),
        qualities
            .iter()
            .map(|q| q.solve.total_gimbal_hand_offs())
            .sum::<usize>(),
    );
}

/// The source points (the dataset crate's drawing of them), moved by the same per-frame vector
/// as the skeleton (minus the BVH's root translation), so that both stay in the middle of every
/// picture. The points are named by number: no name says "head", so the renderer draws no head
/// ball over the imported skeleton's.
fn source_figure(done: &ImportedSequence) -> Result<Figure> {
    let points = &done.sequence.points;
    let mut positions = Vec::with_capacity(done.sequence.frame_count() * DRAWING_POINT_COUNT);
    for (frame, values) in points
        .chunks_exact(POINT_COUNT)
        .zip(done.bvh.motion.frames())
    {
        let root = DVec3::new(values[0], values[1], values[2]);
        let frame = frame.try_into().expect("chunks of POINT_COUNT points");
        positions.extend(
            drawing_points(frame)
                .iter()
                .map(|&point| (point - root).as_vec3().to_array()),
        );
    }
    let names = (0..DRAWING_POINT_COUNT)
        .map(|n| format!("point {n}"))
        .collect();
    Ok(Figure::new(
        FPS,
        names,
        DRAWING_PARENTS.to_vec(),
        positions,
    )?)
}

fn write_contact_sheet(done: &ImportedSequence) -> Result<()> {
    let figures = [source_figure(done)?, Figure::from_bvh(&done.bvh.center())?];
    let options = RenderOptions {
        width: 240,
        height: 320,
        ..RenderOptions::default()
    };
    ContactSheet::default().write(
        Scene::overlay(&figures)?,
        &options,
        &done.path.with_extension("png"),
    )?;
    Ok(())
}
