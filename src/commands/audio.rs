//! `choreo features`, `choreo stretch`, `choreo beats`: the music side (crate `audio-features`).

use anyhow::{Context, Result};
use choreo_model::audio_features::{
    Audio, DecodeOptions, DecodeReport, FeatureConfig, beat_track, features_from_file, load_mono,
    time_stretch,
};
use clap::Args;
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
    /// Where to write the features (a float32 .npy of shape (frames, dim)).
    #[arg(short, long)]
    output: PathBuf,
    /// Motion frames per second.
    #[arg(long, default_value_t = FeatureConfig::default().fps)]
    fps: u32,
    /// Sample rate the song is resampled to, in Hz.
    #[arg(long, default_value_t = FeatureConfig::default().sample_rate)]
    sr: u32,
    /// FFT size of each slice's STFT, in samples.
    #[arg(long, default_value_t = FeatureConfig::default().n_fft)]
    n_fft: usize,
    /// Hop of each slice's STFT, in samples.
    #[arg(long, default_value_t = FeatureConfig::default().hop_length)]
    hop_length: usize,
    #[command(flatten)]
    decode: DecodeArgs,
}

/// `choreo stretch AUDIO --rate 1.2 -o out.wav`: phase-vocoder time stretch.
#[derive(Args)]
pub struct StretchArgs {
    /// The song (WAV, MP3, FLAC or OGG/Vorbis).
    audio: PathBuf,
    /// Speed factor: > 1 is faster (shorter), < 1 slower.
    #[arg(long)]
    rate: f64,
    /// Where to write the stretched mono song (32-bit float WAV at the song's own rate).
    #[arg(short, long)]
    output: PathBuf,
    #[command(flatten)]
    decode: DecodeArgs,
}

/// `choreo beats AUDIO [--json]`: tempo and beat times.
#[derive(Args)]
pub struct BeatsArgs {
    /// The song (WAV, MP3, FLAC or OGG/Vorbis).
    audio: PathBuf,
    /// Print {"tempo_bpm": ..., "beat_times": [...]} instead of text.
    #[arg(long)]
    json: bool,
    #[command(flatten)]
    decode: DecodeArgs,
}

/// Sample rate of the beat tracker (librosa's default rate).
const BEAT_SAMPLE_RATE: u32 = 22_050;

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
    let audio = load(&args.audio, Some(BEAT_SAMPLE_RATE), &args.decode)?;
    let beats = beat_track(&audio.samples, audio.sample_rate);
    // Write errors (a closed pipe) become an error message, not a panic.
    let mut out = std::io::stdout().lock();
    if args.json {
        let json = serde_json::json!({ "tempo_bpm": beats.tempo_bpm, "beat_times": beats.times });
        writeln!(out, "{json}")?;
    } else {
        writeln!(
            out,
            "tempo {:.2} BPM, {} beats",
            beats.tempo_bpm,
            beats.times.len()
        )?;
        for time in &beats.times {
            writeln!(out, "{time:.3}")?;
        }
    }
    Ok(())
}
