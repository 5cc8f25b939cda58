//! `choreo live`: dance to music as it comes. Today the music is a file fed as if it played
//! (`--simulate`: block by block, as fast as the machine goes or at `--speed` times real
//! time), through the online beat tracker and the live dancer; the frames go to standard
//! output as they are made (`--bvh-stream`) and/or into a BVH file that is whole when the
//! program stops: at the song's end, and on Ctrl-C or SIGTERM with the frames made until then.

use anyhow::{Context, Result, bail};
use choreo_model::atomic_file::AtomicFile;
use choreo_model::audio_features::rhythm::{ANALYSIS_SAMPLE_RATE, OnlineBeatTracker};
use choreo_model::audio_features::{DecodeOptions, load_mono};
use choreo_model::bvh::{Bvh, WriteOptions};
use choreo_model::choreography::live::LiveDance;
use choreo_model::{Choreographer, Method};
use clap::Args;
use std::io::{Seek, SeekFrom, Write};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{Duration, Instant};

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
    /// With --simulate: feed the song at this many times real time (1 plays it in real time)
    /// instead of as fast as the machine goes.
    #[arg(long, value_name = "TIMES", requires = "simulate", value_parser = positive_speed)]
    speed: Option<f64>,
    /// Write the BVH to standard output as the frames are made: the header (its frame count
    /// is the song's), then one line per frame.
    #[arg(long)]
    bvh_stream: bool,
    /// Also write the dance into this BVH file: whole when the song ends, and when the program
    /// is stopped before by Ctrl-C or SIGTERM, with the frames made until then (an error or a
    /// kill leaves the file as it was). The frames go to a temporary file beside it as they
    /// are made, so memory stays flat however long the music plays.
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
    // Before the output file exists, so that a signal from then on finishes it.
    let stop = stop_on_signals();
    let mut file = args
        .output
        .as_deref()
        .map(|path| GrowingBvh::create(path, &skeleton))
        .transpose()?;
    let mut block_ms: Vec<f64> = Vec::new();
    let started = Instant::now();
    let block_s = BLOCK as f64 / f64::from(audio.sample_rate);
    let mut stopped = false;
    for (index, block) in audio.samples.chunks(BLOCK).enumerate() {
        if stop.load(Ordering::Relaxed) {
            stopped = true;
            break;
        }
        if let Some(speed) = args.speed {
            // The block arrives when it would have been heard at `speed` times real time.
            let due = Duration::from_secs_f64(index as f64 * block_s / speed);
            std::thread::sleep(due.saturating_sub(started.elapsed()));
        }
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
            if let Some(file) = &mut file {
                file.push(&skeleton, frame)?;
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
    if stopped {
        eprintln!(
            "stopped by a signal after {:.1} s of the song",
            dance.frame_count() as f64 / FPS
        );
    }
    if let (Some(path), Some(file)) = (&args.output, file) {
        let frames = file.finish()?;
        let line = format!(
            "wrote {} ({frames} frames at {FPS} fps, live)",
            path.display()
        );
        if args.bvh_stream {
            eprintln!("{line}");
        } else {
            writeln!(stdout, "{line}")?;
        }
    }
    Ok(())
}

/// `--speed`: a finite number of times real time above zero.
fn positive_speed(text: &str) -> std::result::Result<f64, String> {
    match text.parse::<f64>() {
        Ok(speed) if speed.is_finite() && speed > 0.0 => Ok(speed),
        _ => Err(format!("{text:?} is not a speed above 0 (1 = real time)")),
    }
}

/// Set by SIGINT and SIGTERM once `choreo live` runs: the loop stops at the next block and
/// the output file is finished, so that Ctrl-C leaves a whole BVH file.
static STOP: AtomicBool = AtomicBool::new(false);

/// Makes SIGINT and SIGTERM set [`STOP`] instead of ending the process at once.
fn stop_on_signals() -> &'static AtomicBool {
    #[cfg(unix)]
    {
        extern "C" fn on_signal(_: libc::c_int) {
            // Only an atomic store: all a signal handler may safely do.
            STOP.store(true, Ordering::Relaxed);
        }
        let handler = on_signal as extern "C" fn(libc::c_int) as libc::sighandler_t;
        // SAFETY: the handler only stores to an atomic, which is async-signal-safe.
        unsafe {
            libc::signal(libc::SIGINT, handler);
            libc::signal(libc::SIGTERM, handler);
        }
    }
    &STOP
}

/// The `-o` file while the dance is made: the header with room for any frame count, then
/// frame lines appended as they come, in a temporary file beside the target; [`finish`]
/// writes the count and renames it into place. Stopped before (a kill), the target is left as
/// it was and the temporary file is removed by the next write there.
///
/// [`finish`]: GrowingBvh::finish
struct GrowingBvh {
    file: AtomicFile,
    path: PathBuf,
    /// Where the frame count's field starts, and how wide it is.
    count_at: u64,
    frames: usize,
}

/// Digits kept for the frame count: a day at 1000 fps.
const COUNT_WIDTH: usize = 10;

impl GrowingBvh {
    fn create(path: &Path, skeleton: &Bvh) -> Result<GrowingBvh> {
        let context = || format!("writing {}", path.display());
        // Keeping the extension stages a stream target (a FIFO) in a seekable file too.
        let mut file = AtomicFile::create_keeping_extension(path).with_context(context)?;
        let header = stream_header(skeleton, 0)?;
        let (before, after) = header
            .split_once("Frames: 0")
            .context("the BVH header has no frame count")?;
        let before = format!("{before}Frames: ");
        let writer = file.writer();
        writer
            .write_all(before.as_bytes())
            .and_then(|()| write!(writer, "{:<COUNT_WIDTH$}{after}", 0))
            .with_context(context)?;
        Ok(GrowingBvh {
            file,
            path: path.to_path_buf(),
            count_at: before.len() as u64,
            frames: 0,
        })
    }

    fn push(&mut self, skeleton: &Bvh, frame: &[f64]) -> Result<()> {
        self.file
            .writer()
            .write_all(frame_line(skeleton, frame)?.as_bytes())
            .with_context(|| format!("writing {}", self.path.display()))?;
        self.frames += 1;
        Ok(())
    }

    /// Writes the frame count into the header and puts the file in place; the frame count.
    fn finish(mut self) -> Result<usize> {
        let context = || format!("writing {}", self.path.display());
        let count = format!("{:<COUNT_WIDTH$}", self.frames);
        let writer = self.file.writer();
        writer.flush().with_context(context)?;
        let file = writer.get_mut();
        file.seek(SeekFrom::Start(self.count_at))
            .and_then(|_| file.write_all(count.as_bytes()))
            .and_then(|()| file.seek(SeekFrom::End(0)).map(drop))
            .with_context(context)?;
        self.file.commit().with_context(context)?;
        Ok(self.frames)
    }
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
