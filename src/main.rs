//! `choreo`: the command-line interface. Each subcommand lives in its own module under
//! `commands/`; this file only parses arguments and reports errors as one line.

mod commands;

use clap::{Parser, Subcommand};
use std::process::ExitCode;

#[derive(Parser)]
#[command(name = "choreo", version, about = "Turn music into dance", long_about = None)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Compute a song's stft755 features (design §3) into a .npy file.
    Features(commands::audio::FeaturesArgs),
    /// Time-stretch a song with a phase vocoder (rate > 1 is faster).
    Stretch(commands::audio::StretchArgs),
    /// Estimate a song's tempo and beat times.
    Beats(commands::audio::BeatsArgs),
    /// Inspect and convert BVH motion files.
    #[command(subcommand)]
    Bvh(commands::bvh::BvhCommand),
    /// Import third-party music + dance data as BVH files and a dataset.toml, or take a subset.
    #[command(subcommand)]
    Dataset(commands::dataset::DatasetCommand),
    /// Draw a BVH dance as an HTML player, GIF or MP4 (with the song), or a PNG contact sheet.
    Render(commands::render::RenderArgs),
    /// Train a music-to-motion model on a data set folder.
    Train(commands::model::TrainArgs),
    /// Dance to a song: write a BVH file (with the built-in model unless --model is given).
    Dance(commands::model::DanceArgs),
    /// Dance to music as it comes: the online beat tracker and the live dancer, frames given
    /// out as they are made (to a song played, --play, or fed as if it played, --simulate; to
    /// the microphone, --mic; or to raw PCM on standard input), as BVH and on a page in the
    /// browser (--serve).
    Live(commands::live::LiveArgs),
    /// Put a BVH dance on another skeleton (a Mixamo, CMU, Rigify, SMPL or any rig).
    Retarget(commands::retarget::RetargetArgs),
    /// Score both generators and the controls on a data set with the field's dance metrics
    /// (liveliness, beat alignment, FID, jerk, foot skating, tempo following, travel).
    Eval(commands::model::EvalArgs),
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    // `render` pipes frames into ffmpeg: when ffmpeg dies (a full disk), the write must fail
    // with an error that is reported and cleaned up after, not kill choreo silently.
    if !matches!(cli.command, Command::Render(_)) {
        restore_default_sigpipe();
    }
    let result = match cli.command {
        Command::Features(args) => commands::audio::features(args),
        Command::Stretch(args) => commands::audio::stretch(args),
        Command::Beats(args) => commands::audio::beats(args),
        Command::Bvh(command) => commands::bvh::run(command),
        Command::Render(args) => commands::render::run(args),
        Command::Dataset(command) => commands::dataset::run(command),
        Command::Train(args) => commands::model::train(args),
        Command::Dance(args) => commands::model::dance(args),
        Command::Live(args) => commands::live::run(args),
        Command::Retarget(args) => commands::retarget::run(args),
        Command::Eval(args) => commands::model::eval(args),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(error) => {
            // One line: the error and its causes, never a backtrace or a panic message.
            eprintln!("error: {}", one_line(error.as_ref()));
            ExitCode::FAILURE
        }
    }
}

/// `error` and its causes on one line, `: ` between them. Most errors name their cause in their
/// own message as well as returning it as their `source` (a wrapping error shows the wrapped
/// one's message, `path: cause` shows the cause), so a cause whose message is already in the
/// line is not repeated.
fn one_line(error: &(dyn std::error::Error + 'static)) -> String {
    let mut line = error.to_string();
    let mut cause = error.source();
    while let Some(error) = cause {
        let message = error.to_string();
        if !line.contains(&message) {
            line.push_str(": ");
            line.push_str(&message);
        }
        cause = error.source();
    }
    line
}

/// `choreo bvh info f.bvh | head` should end quietly, as other Unix tools do, instead of
/// panicking in `println!` when the reader goes away: Rust ignores SIGPIPE by default.
fn restore_default_sigpipe() {
    #[cfg(unix)]
    // SAFETY: called once at start-up, before any thread exists; SIG_DFL is a valid handler.
    unsafe {
        libc::signal(libc::SIGPIPE, libc::SIG_DFL);
    }
}
