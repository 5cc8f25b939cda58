//! `choreo features`, `choreo stretch`, `choreo beats`: the music side (crate `audio-features`).

use anyhow::{Context, Result, bail};
use choreo_model::audio_features::rhythm::{
    ANALYSIS_SAMPLE_RATE, OnlineBeatTracker, analyse_file, analyse_rhythm,
};
use choreo_model::audio_features::scores::{f_measure, trimmed};
use choreo_model::audio_features::{
    Audio, DecodeOptions, DecodeReport, FeatureConfig, MAX_DURATION_SECONDS, MAX_HOP_LENGTH,
    MAX_N_FFT, MAX_SAMPLE_RATE, MAX_STRETCH_RATE, MIN_N_FFT, MIN_SAMPLE_RATE, MIN_STRETCH_RATE,
    check_sample_rate, features_from_file, load_mono, time_stretch,
};
use choreo_model::render;
use clap::Args;
use clap::builder::{RangedU64ValueParser, TypedValueParser, ValueParser};
use indicatif::{ProgressBar, ProgressStyle};
use std::io::Write;
use std::path::{Path, PathBuf};
use std::time::Duration;

/// Decoding options shared by the audio commands.
#[derive(Args)]
pub struct DecodeArgs {
    /// Fail on a corrupt packet instead of skipping it with a warning.
    #[arg(long)]
    strict: bool,
}

impl DecodeArgs {
    fn options(&self) -> DecodeOptions {
        DecodeOptions {
            strict: self.strict,
        }
    }
}

/// `choreo features AUDIO -o feats.npy`: the `stft755` features as a `(frames, dim)` .npy.
#[derive(Args)]
pub struct FeaturesArgs {
    /// The song (WAV, MP3, FLAC or OGG/Vorbis).
    audio: PathBuf,
    /// Where to write the features (a float32 .npy of shape (frames, dim)); `-` for
    /// standard output.
    #[arg(short, long, value_parser = super::output_path)]
    output: PathBuf,
    /// Motion frames per second.
    #[arg(long, default_value_t = FeatureConfig::default().fps)]
    fps: u32,
    /// Sample rate the song is resampled to, in Hz (4000 to 384000).
    #[arg(long, default_value_t = FeatureConfig::default().sample_rate, value_parser = ValueParser::new(parse_sample_rate))]
    sr: u32,
    /// FFT size of each slice's STFT, in samples (16 to 65536, any size).
    #[arg(long, default_value_t = FeatureConfig::default().n_fft, value_parser = usize_parser(MIN_N_FFT, MAX_N_FFT))]
    n_fft: usize,
    /// Hop of each slice's STFT, in samples (1 to 65536).
    #[arg(long, default_value_t = FeatureConfig::default().hop_length, value_parser = usize_parser(1, MAX_HOP_LENGTH))]
    hop_length: usize,
    #[command(flatten)]
    decode: DecodeArgs,
}

/// `choreo stretch AUDIO --rate 1.2 -o out.wav`: phase-vocoder time stretch.
#[derive(Args)]
pub struct StretchArgs {
    /// The song (WAV, MP3, FLAC or OGG/Vorbis).
    audio: PathBuf,
    /// Speed factor: > 1 is faster (shorter), < 1 slower (0.1 to 10).
    #[arg(long, value_parser = ValueParser::new(parse_stretch_rate))]
    rate: f64,
    /// Where to write the stretched mono song (32-bit float WAV at the song's own rate); `-`
    /// for standard output.
    #[arg(short, long, value_parser = super::output_path)]
    output: PathBuf,
    #[command(flatten)]
    decode: DecodeArgs,
}

/// `choreo beats AUDIO [--json] [--plot PNG]`: tempo, beats, metre and downbeats.
#[derive(Args)]
pub struct BeatsArgs {
    /// The song (WAV, MP3, FLAC or OGG/Vorbis).
    audio: PathBuf,
    /// Print {"tempo_bpm", "beat_times", "downbeat_times", "beats_per_bar", "beat_division",
    /// "time_signature", "metre_confidence", "warnings"} as JSON instead of text.
    #[arg(long)]
    json: bool,
    /// Draw the onset function with the beats and downbeats, the local tempo and the
    /// tempogram into this PNG.
    #[arg(long, value_name = "PNG")]
    plot: Option<PathBuf>,
    /// Beats to draw beside the tracked ones in --plot, and score them against (a JSON file
    /// with "beats" and "downbeats" arrays of seconds, e.g. another tracker's).
    #[arg(long, value_name = "JSON", requires = "plot")]
    reference: Option<PathBuf>,
    /// Where the plot starts, seconds.
    #[arg(long, default_value_t = 0.0, requires = "plot")]
    start: f64,
    /// How many seconds the plot shows (0: the whole song).
    #[arg(long, default_value_t = 20.0, requires = "plot")]
    duration: f64,
    /// Track the beats as a live input would give them: the song fed to the online tracker in
    /// blocks of 512 samples (at 22.05 kHz, faster than real time), each beat printed with
    /// the time it was decided at and the tempo then, and their agreement with the offline
    /// beats (F-measure, 70 ms, after the first 4 beats). With --json: {"beat_times",
    /// "decided_at", "tempo_bpm", "offline_beat_times", "agreement_f"}.
    #[arg(long, conflicts_with_all = ["plot", "reference"])]
    online: bool,
    #[command(flatten)]
    decode: DecodeArgs,
}

/// `--sr`: a whole number of Hz that the crate's sample-rate check accepts (clap names the
/// option and the value).
fn parse_sample_rate(text: &str) -> Result<u32, String> {
    let rate: u32 = text.trim().parse().map_err(|_| {
        format!("expected a sample rate between {MIN_SAMPLE_RATE} and {MAX_SAMPLE_RATE} Hz")
    })?;
    check_sample_rate("--sr", rate).map_err(|error| error.to_string())?;
    Ok(rate)
}

/// A `usize` option within `min..=max`.
fn usize_parser(min: usize, max: usize) -> impl TypedValueParser<Value = usize> {
    RangedU64ValueParser::<usize>::new().range(min as u64..=max as u64)
}

/// `--rate`: a number within the crate's stretch bounds.
fn parse_stretch_rate(text: &str) -> Result<f64, String> {
    let rate: f64 = text
        .parse()
        .map_err(|_| format!("{text:?} is not a number"))?;
    if (MIN_STRETCH_RATE..=MAX_STRETCH_RATE).contains(&rate) {
        Ok(rate)
    } else {
        Err(format!(
            "{text} is not a speed factor between {MIN_STRETCH_RATE} and {MAX_STRETCH_RATE}"
        ))
    }
}

/// Sample rate of the beat tracker (librosa's default rate).
fn spinner(message: String) -> ProgressBar {
    let bar = ProgressBar::new_spinner();
    bar.set_style(
        ProgressStyle::with_template("{spinner} {msg} {elapsed}").expect("valid template"),
    );
    bar.set_message(message);
    bar.enable_steady_tick(Duration::from_millis(100));
    bar
}

fn print_warnings(report: &DecodeReport) {
    for warning in &report.warnings {
        eprintln!(
            "warning: {}: at {:.3} s: {}",
            report.path.display(),
            warning.seconds,
            warning.message
        );
    }
}

/// Runs `choreo features`.
pub fn features(args: FeaturesArgs) -> Result<()> {
    super::refuse_overwriting_input(&args.audio, &args.output)?;
    let config = FeatureConfig {
        sample_rate: args.sr,
        fps: args.fps,
        n_fft: args.n_fft,
        hop_length: args.hop_length,
    };
    let bar = spinner(format!("features of {}", args.audio.display()));
    let result = features_from_file(&args.audio, &config, &args.decode.options());
    bar.finish_and_clear();
    let (features, report) = result?;
    print_warnings(&report);
    features.write_npy(&args.output)?;
    eprintln!(
        "{}: {} frames x {} features ({} fps, {} Hz) -> {}",
        args.audio.display(),
        features.frames,
        features.dim,
        config.fps,
        config.sample_rate,
        args.output.display()
    );
    Ok(())
}

fn load(path: &Path, sample_rate: Option<u32>, decode: &DecodeArgs) -> Result<Audio> {
    let bar = spinner(format!("decoding {}", path.display()));
    let result = load_mono(path, sample_rate, &decode.options());
    bar.finish_and_clear();
    let (audio, report) = result?;
    print_warnings(&report);
    Ok(audio)
}

/// Runs `choreo stretch`.
pub fn stretch(args: StretchArgs) -> Result<()> {
    super::refuse_overwriting_input(&args.audio, &args.output)?;
    let audio = load(&args.audio, None, &args.decode)?;
    // The stretched song obeys the decoder's duration bound too (a slow rate multiplies the
    // length, and the phase vocoder's memory with it).
    let stretched_seconds = audio.duration_seconds() / args.rate;
    if stretched_seconds > MAX_DURATION_SECONDS as f64 {
        bail!(
            "{}: stretching {:.0} s by --rate {} would give {:.0} s of audio, more than the \
             {MAX_DURATION_SECONDS} s (2 hours) limit",
            args.audio.display(),
            audio.duration_seconds(),
            args.rate,
            stretched_seconds
        );
    }
    let stretched = Audio {
        samples: time_stretch(&audio.samples, args.rate)
            .with_context(|| format!("stretching {}", args.audio.display()))?,
        sample_rate: audio.sample_rate,
    };
    stretched.write_wav(&args.output)?;
    eprintln!(
        "{}: {:.2} s x{} -> {:.2} s in {}",
        args.audio.display(),
        audio.duration_seconds(),
        args.rate,
        stretched.duration_seconds(),
        args.output.display()
    );
    Ok(())
}

/// Runs `choreo beats`.
pub fn beats(args: BeatsArgs) -> Result<()> {
    if !(args.start.is_finite()
        && args.start >= 0.0
        && args.duration.is_finite()
        && args.duration >= 0.0)
    {
        bail!(
            "--start and --duration must be seconds of 0 or more (got {} and {})",
            args.start,
            args.duration
        );
    }
    if args.online {
        return online_beats(&args);
    }
    let reference = args.reference.as_deref().map(read_reference).transpose()?;
    let bar = spinner(format!("listening to {}", args.audio.display()));
    let result = analyse_file(&args.audio, &args.decode.options());
    bar.finish_and_clear();
    let (analysis, report) = result?;
    print_warnings(&report);
    let rhythm = &analysis.rhythm;
    for warning in &rhythm.warnings {
        eprintln!("warning: {}: {warning}", args.audio.display());
    }
    if let Some(path) = &args.plot {
        let end = if args.duration > 0.0 {
            args.start + args.duration
        } else {
            f64::INFINITY
        };
        let title = args.audio.file_name().map_or_else(
            || args.audio.display().to_string(),
            |n| n.to_string_lossy().into_owned(),
        );
        render::write_rhythm_plot(
            path,
            &analysis,
            reference.as_ref(),
            &title,
            (args.start, end),
        )
        .with_context(|| format!("drawing {}", path.display()))?;
        eprintln!("drew {}", path.display());
    }
    if let Some(reference) = &reference {
        let score = |truth: &[f64], found: &[f64]| {
            f_measure(&trimmed(truth, 5.0), &trimmed(found, 5.0), 0.07)
        };
        eprintln!(
            "against {}: beat F-measure {:.3}, downbeat F-measure {:.3} (70 ms, from 5 s)",
            reference.name,
            score(&reference.beats, &rhythm.beats),
            score(&reference.downbeats, &rhythm.downbeats)
        );
    }
    // Write errors (a closed pipe) become an error message, not a panic.
    let mut out = std::io::stdout().lock();
    if args.json {
        let json = serde_json::json!({
            "tempo_bpm": rhythm.tempo_bpm,
            "beat_times": rhythm.beats,
            "downbeat_times": rhythm.downbeats,
            "beats_per_bar": rhythm.beats_per_bar,
            "beat_division": rhythm.division,
            "time_signature": rhythm.time_signature(),
            "metre_confidence": rhythm.metre_confidence,
            "warnings": rhythm.warnings,
        });
        writeln!(out, "{json}")?;
    } else {
        writeln!(
            out,
            "tempo {:.2} BPM, {} beats, {} ({} beats a bar, metre confidence {:.2}), {} downbeats",
            rhythm.tempo_bpm,
            rhythm.beats.len(),
            rhythm.time_signature(),
            rhythm.beats_per_bar,
            rhythm.metre_confidence,
            rhythm.downbeats.len()
        )?;
        let mut downbeats = rhythm.downbeat_indices.iter().peekable();
        for (i, time) in rhythm.beats.iter().enumerate() {
            let is_downbeat = downbeats.next_if(|&&d| d == i).is_some();
            writeln!(
                out,
                "{time:.3}{}",
                if is_downbeat { " downbeat" } else { "" }
            )?;
        }
    }
    Ok(())
}

/// Samples per block fed to the online tracker by `beats --online` (23 ms at 22.05 kHz, a
/// sound card's usual period).
const ONLINE_BLOCK: usize = 512;

/// `choreo beats --online`: the song through [`OnlineBeatTracker`] block by block, beside the
/// offline analysis of the same samples.
fn online_beats(args: &BeatsArgs) -> Result<()> {
    let bar = spinner(format!("listening to {}", args.audio.display()));
    let loaded = load_mono(
        &args.audio,
        Some(ANALYSIS_SAMPLE_RATE),
        &args.decode.options(),
    );
    bar.finish_and_clear();
    let (audio, report) = loaded?;
    print_warnings(&report);
    let mut tracker = OnlineBeatTracker::new(audio.sample_rate);
    let mut beats = Vec::new();
    let mut decided_at = Vec::new();
    let mut tempo_at = Vec::new();
    for block in audio.samples.chunks(ONLINE_BLOCK) {
        for beat in tracker.push(block) {
            beats.push(beat);
            decided_at.push(tracker.time_s());
            tempo_at.push(tracker.tempo_bpm());
        }
    }
    let offline = analyse_rhythm(&audio.samples, audio.sample_rate).rhythm;
    // The tracker needs a few beats to lock: those are not scored (issue 25's measure).
    let from_s = offline.beats.get(4).copied().unwrap_or(0.0);
    let agreement = f_measure(
        &trimmed(&offline.beats, from_s),
        &trimmed(&beats, from_s),
        0.07,
    );
    let mut out = std::io::stdout().lock();
    if args.json {
        let json = serde_json::json!({
            "beat_times": beats,
            "decided_at": decided_at,
            "tempo_bpm": tracker.tempo_bpm(),
            "offline_beat_times": offline.beats,
            "agreement_f": agreement,
        });
        writeln!(out, "{json}")?;
    } else {
        writeln!(
            out,
            "online: {} beats, tempo {:.2} BPM at the end; against the offline beats F {:.3} \
             (70 ms, from the 5th beat)",
            beats.len(),
            tracker.tempo_bpm(),
            agreement
        )?;
        for ((beat, at), tempo) in beats.iter().zip(&decided_at).zip(&tempo_at) {
            writeln!(out, "{beat:.3} (decided at {at:.3} s, {tempo:.1} BPM)")?;
        }
    }
    Ok(())
}

/// A `--reference` file: `{"beats": [...], "downbeats": [...]}` in seconds.
fn read_reference(path: &Path) -> Result<render::ReferenceBeats> {
    let text = std::fs::read_to_string(path)
        .with_context(|| format!("reading the reference beats {}", path.display()))?;
    let json: serde_json::Value =
        serde_json::from_str(&text).with_context(|| format!("{}: not JSON", path.display()))?;
    let times = |key: &str| -> Result<Vec<f64>> {
        let Some(values) = json.get(key) else {
            return Ok(Vec::new());
        };
        let values = values
            .as_array()
            .with_context(|| format!("{}: \"{key}\" is not an array", path.display()))?;
        let mut times = Vec::with_capacity(values.len());
        for value in values {
            match value.as_f64() {
                Some(t) if t.is_finite() => times.push(t),
                _ => bail!(
                    "{}: \"{key}\" holds {value}, not a time in seconds",
                    path.display()
                ),
            }
        }
        times.sort_by(f64::total_cmp);
        Ok(times)
    };
    let beats = times("beats")?;
    if beats.is_empty() {
        bail!("{}: no \"beats\" array of seconds", path.display());
    }
    Ok(render::ReferenceBeats {
        name: path
            .file_stem()
            .map_or_else(|| "reference".into(), |s| s.to_string_lossy().into_owned()),
        beats,
        downbeats: times("downbeats")?,
    })
}
