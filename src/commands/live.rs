//! `choreo live`: dance to music as it comes. Today the music is a file fed as if it played
//! (`--simulate`: block by block, as fast as the machine goes), through the online beat
//! tracker and the live dancer; the frames go to standard output as they are made
//! (`--bvh-stream`) and/or into a BVH file written when the song ends.

use anyhow::{Context, Result, bail};
use choreo_model::audio_features::rhythm::{ANALYSIS_SAMPLE_RATE, OnlineBeatTracker};
use choreo_model::audio_features::{DecodeOptions, load_mono};
use choreo_model::bvh::{Bvh, WriteOptions};
use choreo_model::choreography::live::LiveDance;
use choreo_model::{Choreographer, Method};
use clap::Args;
use std::io::Write;
use std::path::PathBuf;
use std::time::Instant;

/// Samples per block fed to the tracker: 23 ms at 22.05 kHz, a sound card's usual period.
const BLOCK: usize = 512;
/// Frames a second of the live dance (the built-in library's).
const FPS: f64 = 26.0;

#[derive(Args)]
pub struct LiveArgs {
    /// The song (wav, mp3, flac or ogg).
    audio: PathBuf,
    /// Feed the song as if it played, block by block of 512 samples, as fast as the machine
    /// goes (the only input so far: a microphone, a player and standard input are to come).
    #[arg(long)]
    simulate: bool,
    /// Write the BVH to standard output as the frames are made: the header (its frame count
    /// is the song's), then one line per frame.
    #[arg(long)]
    bvh_stream: bool,
    /// Also write the whole dance into this BVH file when the song ends.
    #[arg(short, long, value_name = "OUT.bvh")]
    output: Option<PathBuf>,
    /// A model directory from `choreo train`; the built-in model when absent.
    #[arg(long)]
    model: Option<PathBuf>,
    /// Another seed, another dance.
    #[arg(long, default_value_t = 0)]
    seed: u64,
    /// Beats a bar to dance in (the online tracker hears beats, not bars).
    #[arg(long, default_value_t = 4, value_parser = clap::value_parser!(u8).range(2..=4))]
    metre: u8,
    /// Say how long each block took, from its arrival to the frames that use it.
    #[arg(short, long)]
    verbose: bool,
}

/// Runs `choreo live`.
pub fn run(args: LiveArgs) -> Result<()> {
    if !args.simulate {
        bail!(
            "choreo live plays only files yet: add --simulate (a microphone, a player and \
             standard input are not built)"
        );
    }
    if !args.bvh_stream && args.output.is_none() {
        bail!("say where the dance goes: --bvh-stream, -o OUT.bvh, or both");
    }
    let generator = match &args.model {
        Some(dir) => Choreographer::load(dir, Some(Method::Choreography))
            .with_context(|| format!("loading the model in {}", dir.display()))?,
        None => {
            Choreographer::builtin(Method::Choreography).context("loading the built-in model")?
        }
    };
    let Choreographer::Choreography(library) = &generator else {
        bail!("live dancing needs a choreography library");
    };
    let (audio, _) = load_mono(
        &args.audio,
        Some(ANALYSIS_SAMPLE_RATE),
        &DecodeOptions::default(),
    )
    .with_context(|| format!("reading {}", args.audio.display()))?;
    let duration_s = audio.duration_seconds();
    let mut dance = LiveDance::new(library, usize::from(args.metre), args.seed, FPS)?;
    let mut tracker = OnlineBeatTracker::new(audio.sample_rate);
    let skeleton = dance.skeleton()?;
    // Frames are given out while the time heard is at most the song's length.
    let total_frames = (duration_s * FPS).floor() as usize + 1;
    let mut stdout = std::io::stdout().lock();
    if args.bvh_stream {
        stdout.write_all(stream_header(&skeleton, total_frames)?.as_bytes())?;
    }
    let mut all: Vec<f64> = Vec::new();
    let mut block_ms: Vec<f64> = Vec::new();
    let started = Instant::now();
    for block in audio.samples.chunks(BLOCK) {
        let arrived = Instant::now();
        tracker.push(block);
        let heard = tracker.time_s();
        let tempo = tracker.tempo_bpm();
        let period = (tempo > 0.0).then(|| 60.0 / tempo);
        let frames = dance.frames_until(heard, tracker.next_beat(), period)?;
        for frame in &frames {
            if args.bvh_stream {
                stdout.write_all(frame_line(&skeleton, frame)?.as_bytes())?;
            }
            if args.output.is_some() {
                all.extend_from_slice(frame);
            }
        }
        if args.bvh_stream {
            stdout.flush()?;
        }
        block_ms.push(arrived.elapsed().as_secs_f64() * 1000.0);
    }
    let busy_s = started.elapsed().as_secs_f64();
    if args.verbose {
        block_ms.sort_by(f64::total_cmp);
        let at = |q: f64| block_ms[((block_ms.len() - 1) as f64 * q).round() as usize];
        eprintln!(
            "{}: {} blocks of {BLOCK} samples, each from its arrival to its frames: median \
             {:.2} ms, 99th percentile {:.2} ms; {:.1} s of music in {:.2} s ({:.0}x real time, \
             {:.1} % of one core); {} units danced",
            args.audio.display(),
            block_ms.len(),
            at(0.5),
            at(0.99),
            duration_s,
            busy_s,
            duration_s / busy_s.max(1e-9),
            100.0 * busy_s / duration_s.max(1e-9),
            dance.units_danced()
        );
    }
    if let Some(path) = &args.output {
        let mut motion = skeleton.clone();
        motion.motion.values = all;
        motion
            .save(path, &WriteOptions::default())
            .with_context(|| format!("writing {}", path.display()))?;
        let line = format!(
            "wrote {} ({} frames at {FPS} fps, live)",
            path.display(),
            dance.frame_count()
        );
        if args.bvh_stream {
            eprintln!("{line}");
        } else {
            writeln!(stdout, "{line}")?;
        }
    }
    Ok(())
}

/// The BVH text up to the first frame, its frame count `frames`.
fn stream_header(skeleton: &Bvh, frames: usize) -> Result<String> {
    let text = skeleton.to_bvh_string(&WriteOptions::default())?;
    let (head, tail) = text
        .split_once("Frames: 0")
        .context("the BVH writer wrote no frame count")?;
    Ok(format!("{head}Frames: {frames}{tail}"))
}

/// One frame as the BVH writer writes it (its channel order, its decimals), with its newline.
fn frame_line(skeleton: &Bvh, frame: &[f64]) -> Result<String> {
    let mut one = Bvh {
        skeleton: skeleton.skeleton.clone(),
        motion: skeleton.motion.clone(),
    };
    one.motion.values = frame.to_vec();
    let text = one.to_bvh_string(&WriteOptions::default())?;
    let line = text.lines().last().unwrap_or_default();
    Ok(format!("{line}\n"))
}
