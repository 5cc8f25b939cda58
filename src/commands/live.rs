//! `choreo live`: dance to music as it comes. The music is a file fed as if it played
//! (`--simulate`: block by block, as fast as the machine goes or at `--speed` times real
//! time) or raw PCM on standard input, through the online beat tracker and the live dancer; the frames go to standard
//! output as they are made (`--bvh-stream`), into a BVH file that is whole when the program
//! stops (at the song's end, and on Ctrl-C or SIGTERM with the frames made until then), and/or
//! to a page that draws them (`--serve`, [`super::live_page`]).

use anyhow::{Context, Result, bail};
use choreo_model::atomic_file::AtomicFile;
use choreo_model::audio_features::rhythm::ANALYSIS_SAMPLE_RATE;
use choreo_model::audio_features::{
    DecodeOptions, PcmFormat, PcmToMono, StreamResampler, load_mono,
};
use choreo_model::bvh::{Bvh, WriteOptions};
use choreo_model::choreography::live::{BLOCK, LiveSession};
use choreo_model::render::{Figure, RenderOptions, Scene, live_player_page};
use choreo_model::{Choreographer, Method};
use clap::Args;

use super::live_page::{FRAMES_PATH, PageServer};
use std::io::{Read, Seek, SeekFrom, Write};
use std::net::SocketAddr;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{Duration, Instant};

#[derive(Args)]
pub struct LiveArgs {
    /// The song (wav, mp3, flac or ogg), fed with --simulate; or --stdin or --mic instead.
    #[arg(required_unless_present_any = ["stdin", "mic"], conflicts_with_all = ["stdin", "mic"])]
    audio: Option<PathBuf>,
    /// Dance to the machine's audio input (a microphone, a line in) as it is heard; it ends
    /// with Ctrl-C, --seconds, or when the device goes away.
    #[arg(long, conflicts_with = "stdin")]
    mic: bool,
    /// Play the song to the speakers (the default audio output, or --device) and dance to it
    /// as it plays, in real time.
    #[arg(long, requires = "audio", conflicts_with_all = ["simulate", "speed"])]
    play: bool,
    /// With --mic, the input to listen to; with --play, the output to play on; by its name
    /// (the default device when absent).
    #[arg(long, value_name = "NAME")]
    device: Option<String>,
    /// Feed the song as if it played, block by block of 512 samples, as fast as the machine
    /// goes (or at --speed).
    #[arg(long, requires = "audio")]
    simulate: bool,
    /// With --simulate: feed the song at this many times real time (1 plays it in real time)
    /// instead of as fast as the machine goes.
    #[arg(long, value_name = "TIMES", requires = "simulate", value_parser = positive_speed)]
    speed: Option<f64>,
    /// Dance to raw PCM on standard input as it arrives (no header: interleaved little-endian
    /// samples, e.g. `ffmpeg -i song.mp3 -f s16le -ac 2 -ar 44100 - | choreo live --stdin
    /// --rate 44100 --channels 2 -o dance.bvh`); it ends when the input closes.
    #[arg(long, requires = "rate")]
    stdin: bool,
    /// With --stdin: the sample rate of the input, in Hz.
    #[arg(long, value_name = "HZ", requires = "stdin")]
    rate: Option<u32>,
    /// With --stdin: interleaved channels (mixed to mono).
    #[arg(long, default_value_t = 1, requires = "stdin", value_parser = clap::value_parser!(u16).range(1..=64))]
    channels: u16,
    /// With --stdin: the sample format, s16 (signed 16-bit) or f32 (32-bit float).
    #[arg(long, default_value = "s16", requires = "stdin")]
    format: PcmFormat,
    /// Dance this many seconds of the music at most (needed with --stdin --bvh-stream: a BVH
    /// stream's header carries its frame count).
    #[arg(long, value_name = "SECONDS", value_parser = positive_speed)]
    seconds: Option<f64>,
    /// Write the BVH to standard output as the frames are made: the header (its frame count
    /// is the song's, or that of --seconds), then one line per frame. Stopped early, the
    /// stream is cut short.
    #[arg(long)]
    bvh_stream: bool,
    /// Also write the dance into this BVH file: whole when the music ends, and when the
    /// program is stopped before by Ctrl-C or SIGTERM, with the frames made until then (an
    /// error or a kill leaves the file as it was). The frames go to a temporary file beside it
    /// as they are made, so memory stays flat however long the music plays.
    #[arg(short, long, value_name = "OUT.bvh")]
    output: Option<PathBuf>,
    /// A model directory from `choreo train`; the built-in model when absent.
    #[arg(long)]
    model: Option<PathBuf>,
    /// Another seed, another dance.
    #[arg(long, default_value_t = 0)]
    seed: u64,
    /// Beats a bar to dance in; without it the dance counts in 4 until the online tracker
    /// hears the music's metre clearly (some seconds), then in that.
    #[arg(long, value_parser = clap::value_parser!(u8).range(2..=4))]
    metre: Option<u8>,
    /// Serve a page (at http://127.0.0.1:8025/, or --listen) that draws the dancer as the
    /// frames are made. With --simulate the song then plays in real time, unless --speed
    /// says otherwise.
    #[arg(long)]
    serve: bool,
    /// With --serve: the address and port to listen on; loopback unless you say otherwise
    /// (0.0.0.0:8025 for every network of the machine; port 0 picks a free one).
    #[arg(long, value_name = "ADDR:PORT", default_value = "127.0.0.1:8025")]
    listen: SocketAddr,
    /// With --serve: the most pages that may watch at once.
    #[arg(long, default_value_t = 8, value_parser = clap::value_parser!(u16).range(1..=1024))]
    max_clients: u16,
    /// Say how long each block took, from its arrival to the frames that use it.
    #[arg(short, long)]
    verbose: bool,
}

/// Runs `choreo live`.
pub fn run(args: LiveArgs) -> Result<()> {
    if args.audio.is_some() && !args.simulate && !args.play {
        bail!(
            "say how the song plays: --play (to the speakers) or --simulate (fed as if it \
             played); or listen with --mic, or pipe raw PCM with --stdin"
        );
    }
    if args.device.is_some() && !args.mic && !args.play {
        bail!("--device names the input of --mic or the output of --play");
    }
    if !args.bvh_stream && args.output.is_none() && !args.serve {
        bail!("say where the dance goes: --bvh-stream, -o OUT.bvh, --serve, or several");
    }
    if (args.stdin || args.mic) && args.bvh_stream && args.seconds.is_none() {
        bail!(
            "{} --bvh-stream needs --seconds: a BVH stream's header carries its frame count",
            if args.mic { "--mic" } else { "--stdin" }
        );
    }
    let generator = match &args.model {
        Some(dir) => Choreographer::load(dir, Some(Method::Choreography))
            .with_context(|| format!("loading the model in {}", dir.display()))?,
        None => {
            Choreographer::builtin(Method::Choreography).context("loading the built-in model")?
        }
    };
    let mut music = Music::open(&args)?;
    let dance = generator.live(usize::from(args.metre.unwrap_or(4)), args.seed)?;
    let fps = dance.fps();
    let skeleton = dance.skeleton()?;
    let mut session = if args.metre.is_some() {
        LiveSession::new(dance, ANALYSIS_SAMPLE_RATE)
    } else {
        LiveSession::following_the_metre(dance, ANALYSIS_SAMPLE_RATE)
    };
    let server = args
        .serve
        .then(|| serve_page(&skeleton, &args))
        .transpose()?;
    // A song played, or a page watched, goes in real time.
    let speed = args
        .speed
        .or((args.play || (args.serve && args.simulate)).then_some(1.0));
    let mut speaker = args
        .play
        .then(|| Speaker::open(args.device.as_deref()))
        .transpose()?;
    if let Some(speaker) = &speaker {
        eprintln!("playing on {}", speaker.name());
    }
    let mut stdout = std::io::stdout().lock();
    if args.bvh_stream {
        // Frames are given out while the time heard is at most the music's length.
        let duration_s = music
            .duration_s()
            .context("a stream's length is --seconds")?;
        let total_frames = (duration_s * fps).floor() as usize + 1;
        stdout.write_all(stream_header(&skeleton, total_frames)?.as_bytes())?;
    }
    // Before the output file exists, so that a signal from then on finishes it.
    let stop = stop_on_signals();
    let mut file = args
        .output
        .as_deref()
        .map(|path| GrowingBvh::create(path, &skeleton))
        .transpose()?;
    let mut block_times = BlockTimes::default();
    let started = Instant::now();
    let cpu_at_start = cpu_time_s();
    let block_s = BLOCK as f64 / f64::from(ANALYSIS_SAMPLE_RATE);
    let mut stopped = false;
    let mut index = 0;
    let mut beat = BeatWatch::default();
    let mut metre = session.dance().metre();
    loop {
        if stop.load(Ordering::Relaxed) {
            stopped = true;
            break;
        }
        if let Some(speed) = speed {
            // The block arrives when it would have been heard at `speed` times real time.
            let due = Duration::from_secs_f64(index as f64 * block_s / speed);
            std::thread::sleep(due.saturating_sub(started.elapsed()));
        }
        let Some(block) = music.next_block()? else {
            break;
        };
        index += 1;
        if let Some(playing) = &mut speaker
            && let Err(error) = playing.play(&block)
        {
            // The dance goes on without its sound.
            eprintln!("{error:#}; the dance goes on without the sound");
            speaker = None;
        }
        let arrived = Instant::now();
        let frames = session.hear(&block)?;
        beat.note(session.heard_s(), session.tempo_bpm());
        if session.dance().metre() != metre {
            metre = session.dance().metre();
            eprintln!("{:.1} s: dancing in {metre} beats a bar", session.heard_s());
        }
        for frame in &frames {
            if args.bvh_stream {
                stdout.write_all(frame_line(&skeleton, frame)?.as_bytes())?;
            }
            if let Some(file) = &mut file {
                file.push(&skeleton, frame)?;
            }
            if let Some(server) = &server {
                server.send(&frame_points(&skeleton, frame)?);
            }
        }
        if args.bvh_stream {
            stdout.flush()?;
        }
        block_times.add(arrived.elapsed());
    }
    let heard_s = session.heard_s();
    if let Some(server) = server {
        server.finish();
    }
    if args.verbose {
        report_cost(
            &music.name(),
            &block_times,
            heard_s,
            started.elapsed(),
            cpu_time_s() - cpu_at_start,
            session.dance().units_danced(),
        );
    }
    if stopped {
        eprintln!("stopped by a signal after {heard_s:.1} s of the music");
    }
    if let Some(note) = music.cut_note() {
        eprintln!("{note}");
    }
    if let (Some(path), Some(file)) = (&args.output, file) {
        let frames = file.finish()?;
        let line = format!(
            "wrote {} ({frames} frames at {fps} fps, live)",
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

/// Says on standard error when the beat is lost (a silence, music without a pulse) and when
/// it is back: the dancer holds its pose meanwhile.
#[derive(Default)]
struct BeatWatch {
    heard_one: bool,
    following: bool,
}

impl BeatWatch {
    fn note(&mut self, heard_s: f64, tempo_bpm: f64) {
        let following = tempo_bpm > 0.0;
        if following == self.following {
            return;
        }
        if following && self.heard_one {
            eprintln!("{heard_s:.1} s: the beat is back, {tempo_bpm:.0} bpm");
        } else if !following {
            eprintln!("{heard_s:.1} s: no beat heard (silence?); the dancer holds its pose");
        }
        self.heard_one |= following;
        self.following = following;
    }
}

/// Each block's time from its arrival to its frames, as a histogram of
/// [`BlockTimes::BUCKET_US`]-wide buckets: memory that stays flat however long the music
/// plays (a list of every block's time grew by 1.2 MB an hour).
struct BlockTimes {
    counts: Vec<u64>,
    /// Blocks past the last bucket.
    over: u64,
    blocks: u64,
}

impl Default for BlockTimes {
    fn default() -> Self {
        BlockTimes {
            counts: vec![0; Self::BUCKETS],
            over: 0,
            blocks: 0,
        }
    }
}

impl BlockTimes {
    const BUCKET_US: u64 = 10;
    /// Up to a second.
    const BUCKETS: usize = 100_000;

    fn add(&mut self, time: Duration) {
        let bucket = (time.as_micros() / u128::from(Self::BUCKET_US)) as usize;
        match self.counts.get_mut(bucket) {
            Some(count) => *count += 1,
            None => self.over += 1,
        }
        self.blocks += 1;
    }

    /// The time, ms, that the share `q` of the blocks took at most (to the bucket's upper
    /// edge; infinite when it lies past the last bucket).
    fn quantile_ms(&self, q: f64) -> f64 {
        let rank = ((self.blocks.saturating_sub(1)) as f64 * q).round() as u64;
        let mut seen = 0;
        for (bucket, count) in self.counts.iter().enumerate() {
            seen += count;
            if seen > rank {
                return ((bucket as u64 + 1) * Self::BUCKET_US) as f64 / 1000.0;
            }
        }
        f64::INFINITY
    }
}

/// `-v`: each block's time from its arrival to its frames, and the share of a core the
/// process used for each second of music (its CPU time, not the wall time, which at `--speed
/// 1` is the music's own length).
fn report_cost(
    name: &str,
    times: &BlockTimes,
    heard_s: f64,
    wall: Duration,
    cpu_s: f64,
    units: u64,
) {
    if times.blocks == 0 {
        eprintln!("{name}: no music arrived");
        return;
    }
    let wall_s = wall.as_secs_f64();
    eprintln!(
        "{name}: {} blocks of {BLOCK} samples, each from its arrival to its frames: median \
         {:.2} ms, 99th percentile {:.2} ms; {heard_s:.1} s of music in {wall_s:.2} s ({:.0}x \
         real time), {cpu_s:.2} s of CPU ({:.1} % of one core at real time); {units} units \
         danced",
        times.blocks,
        times.quantile_ms(0.5),
        times.quantile_ms(0.99),
        heard_s / wall_s.max(1e-9),
        100.0 * cpu_s / heard_s.max(1e-9),
    );
}

/// Seconds of CPU the process has used (user and system, all threads).
fn cpu_time_s() -> f64 {
    // SAFETY: getrusage only writes the struct it is given.
    let mut usage: libc::rusage = unsafe { std::mem::zeroed() };
    if unsafe { libc::getrusage(libc::RUSAGE_SELF, &mut usage) } != 0 {
        return 0.0;
    }
    let seconds = |t: libc::timeval| t.tv_sec as f64 + t.tv_usec as f64 / 1e6;
    seconds(usage.ru_utime) + seconds(usage.ru_stime)
}

/// Where the music comes from: blocks of mono samples at the analysis rate, at most
/// `--seconds` of them.
struct Music {
    source: Source,
    /// Samples still to give (`--seconds`, or a file's length).
    left: Option<usize>,
}

enum Source {
    /// A decoded file, fed as if it played.
    File {
        path: PathBuf,
        samples: Vec<f32>,
        at: usize,
    },
    /// Raw PCM on standard input, resampled as it arrives.
    Stdin(Box<PipedPcm>),
    /// The machine's audio input.
    #[cfg(feature = "audio-devices")]
    Microphone(Box<super::audio_devices::microphone::Microphone>),
}

/// Raw PCM arriving on standard input, and the samples made of it not given out yet.
struct PipedPcm {
    input: std::io::Stdin,
    pcm: PcmToMono,
    /// `None` once the input closed and the filter's tail is out.
    resampler: Option<StreamResampler>,
    ready: Vec<f32>,
}

impl Music {
    fn open(args: &LiveArgs) -> Result<Music> {
        let limit = args
            .seconds
            .map(|s| (s * f64::from(ANALYSIS_SAMPLE_RATE)).round() as usize);
        if args.mic {
            return Ok(Music {
                source: open_microphone(args.device.as_deref())?,
                left: limit,
            });
        }
        let source = match (&args.audio, args.rate) {
            (Some(path), _) => {
                let (audio, _) =
                    load_mono(path, Some(ANALYSIS_SAMPLE_RATE), &DecodeOptions::default())
                        .with_context(|| format!("reading {}", path.display()))?;
                Source::File {
                    path: path.clone(),
                    samples: audio.samples,
                    at: 0,
                }
            }
            (None, Some(rate)) => {
                let name = "<standard input>";
                Source::Stdin(Box::new(PipedPcm {
                    input: std::io::stdin(),
                    pcm: PcmToMono::new(name, args.format, usize::from(args.channels))?,
                    resampler: Some(
                        StreamResampler::new(rate, ANALYSIS_SAMPLE_RATE)
                            .with_context(|| format!("--rate {rate}"))?,
                    ),
                    ready: Vec::new(),
                }))
            }
            (None, None) => bail!("no music: give a song with --simulate, or --stdin --rate HZ"),
        };
        let left = match &source {
            Source::File { samples, .. } => {
                Some(limit.map_or(samples.len(), |l| l.min(samples.len())))
            }
            _ => limit,
        };
        Ok(Music { source, left })
    }

    fn name(&self) -> String {
        match &self.source {
            Source::File { path, .. } => path.display().to_string(),
            Source::Stdin(_) => "<standard input>".to_string(),
            #[cfg(feature = "audio-devices")]
            Source::Microphone(microphone) => microphone.name().to_string(),
        }
    }

    /// The music's length when it is known ahead: a file's (up to --seconds), or --seconds.
    fn duration_s(&self) -> Option<f64> {
        self.left
            .map(|samples| samples as f64 / f64::from(ANALYSIS_SAMPLE_RATE))
    }

    /// The next block (the last one may be shorter); `None` at the end.
    fn next_block(&mut self) -> Result<Option<Vec<f32>>> {
        let want = self.left.map_or(BLOCK, |left| left.min(BLOCK));
        if want == 0 {
            return Ok(None);
        }
        let block = match &mut self.source {
            Source::File { samples, at, .. } => {
                let block = samples[*at..(*at + want).min(samples.len())].to_vec();
                *at += block.len();
                block
            }
            Source::Stdin(piped) => {
                let PipedPcm {
                    input,
                    pcm,
                    resampler,
                    ready,
                } = &mut **piped;
                let mut bytes = [0u8; 8192];
                while ready.len() < want && resampler.is_some() {
                    let read = input
                        .lock()
                        .read(&mut bytes)
                        .context("reading standard input")?;
                    let mut mono = Vec::new();
                    pcm.push(&bytes[..read], &mut mono)?;
                    let Some(stream) = resampler.as_mut() else {
                        break;
                    };
                    stream.push(&mono);
                    ready.extend(stream.take_output());
                    if read == 0 {
                        // The input closed: the filter's tail, then the end.
                        ready.extend(
                            resampler
                                .take()
                                .map(StreamResampler::finish)
                                .unwrap_or_default(),
                        );
                    }
                }
                let take = want.min(ready.len());
                ready.drain(..take).collect()
            }
            #[cfg(feature = "audio-devices")]
            Source::Microphone(microphone) => match microphone.next(want, stop_on_signals()) {
                Some(block) => block,
                None => return Ok(None),
            },
        };
        if let Some(left) = &mut self.left {
            *left -= block.len();
        }
        Ok((!block.is_empty()).then_some(block))
    }

    /// What was cut from the end of a stream: half a frame of PCM.
    fn cut_note(&self) -> Option<String> {
        match &self.source {
            Source::Stdin(piped) if piped.pcm.leftover() > 0 => Some(format!(
                "<standard input>: the input ended inside a frame ({} bytes left over)",
                piped.pcm.leftover()
            )),
            #[cfg(feature = "audio-devices")]
            Source::Microphone(microphone) => microphone.dropped_note(),
            _ => None,
        }
    }
}

#[cfg(feature = "audio-devices")]
use super::audio_devices::speaker::Speaker;

/// `--play` where the audio devices are not built: refused, saying why.
#[cfg(not(feature = "audio-devices"))]
struct Speaker;

#[cfg(not(feature = "audio-devices"))]
impl Speaker {
    fn open(_: Option<&str>) -> Result<Speaker> {
        bail!(
            "this choreo was built without its audio devices (the cargo feature \
             `audio-devices`, which needs ALSA's libasound2-dev on Linux): dance to the song \
             with --simulate --speed 1 instead"
        )
    }

    fn name(&self) -> &str {
        ""
    }

    fn play(&mut self, _: &[f32]) -> Result<()> {
        Ok(())
    }
}

/// `--mic`'s source.
#[cfg(feature = "audio-devices")]
fn open_microphone(device: Option<&str>) -> Result<Source> {
    let microphone = super::audio_devices::microphone::Microphone::open(device)?;
    eprintln!("listening to {}", microphone.name());
    Ok(Source::Microphone(Box::new(microphone)))
}

#[cfg(not(feature = "audio-devices"))]
fn open_microphone(_: Option<&str>) -> Result<Source> {
    bail!(
        "this choreo was built without its audio devices (the cargo feature `audio-devices`, \
         which needs ALSA's libasound2-dev on Linux): feed a file with --simulate, or pipe raw \
         PCM in with --stdin"
    )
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

/// Starts `--serve`'s page: the player's figure of `skeleton` (measured in its rest pose),
/// drawing the frames that [`PageServer::send`] gives it.
fn serve_page(skeleton: &Bvh, args: &LiveArgs) -> Result<PageServer> {
    let mut rest = skeleton.clone();
    rest.motion.values = vec![0.0; rest.motion.channels];
    let figure = Figure::from_bvh(&rest)?;
    let page = live_player_page(Scene::from(&figure), &RenderOptions::default(), FRAMES_PATH)?;
    let server = PageServer::start(args.listen, page, usize::from(args.max_clients))?;
    let address = server.address();
    if !address.ip().is_loopback() {
        eprintln!("note: listening on {address}: other machines can watch the dance");
    }
    eprintln!("serving the live dance at http://{address}/");
    Ok(server)
}

/// The points (joints and end sites) of one frame, as the page's figure has them.
fn frame_points(skeleton: &Bvh, frame: &[f64]) -> Result<Vec<[f32; 3]>> {
    let mut one = Bvh {
        skeleton: skeleton.skeleton.clone(),
        motion: skeleton.motion.clone(),
    };
    one.motion.values = frame.to_vec();
    Ok(Figure::from_bvh(&one)?.frame(0).to_vec())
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn block_time_quantiles_are_those_of_the_sorted_times_to_a_bucket() {
        // Times from 3 µs to about 40 ms, spread unevenly, against the sorted list's quantiles.
        let mut state = 0x2545_f491_4f6c_dd1d_u64;
        let mut times: Vec<Duration> = (0..5001)
            .map(|_| {
                state ^= state << 13;
                state ^= state >> 7;
                state ^= state << 17;
                let unit = (state >> 11) as f64 / (1u64 << 53) as f64;
                Duration::from_secs_f64(3e-6 + 0.04 * unit.powi(3))
            })
            .collect();
        let mut histogram = BlockTimes::default();
        times.iter().for_each(|&t| histogram.add(t));
        times.sort();
        for q in [0.0, 0.5, 0.9, 0.99, 1.0] {
            let exact = times[((times.len() - 1) as f64 * q).round() as usize];
            let exact_ms = exact.as_secs_f64() * 1000.0;
            let got = histogram.quantile_ms(q);
            assert!(
                got >= exact_ms && got - exact_ms <= 0.010 + 1e-9,
                "q {q}: {got} vs {exact_ms}"
            );
        }
        // Past the last bucket, the quantile says so rather than a wrong time.
        histogram.add(Duration::from_secs(2));
        assert_eq!(histogram.quantile_ms(1.0), f64::INFINITY);
    }
}
