//! `choreo render`: draw a BVH dance as an HTML player, GIF or MP4 (with the song), and PNG
//! contact sheets.

use anyhow::{Context, Result, bail};
use choreo_model::render::{
    AudioClip, CameraMode, ContactSheet, Figure, Framing, RenderOptions, Scene,
};
use clap::Args;
use std::path::{Path, PathBuf};
use std::time::Instant;

/// Arguments of `choreo render`.
#[derive(Args)]
pub struct RenderArgs {
    /// The BVH file to draw.
    input: PathBuf,
    /// Output file; its extension picks the kind: .html (player), .gif or .mp4 (needs ffmpeg).
    #[arg(short, long)]
    output: Option<PathBuf>,
    /// A song to play with the dance (HTML and MP4).
    #[arg(long)]
    audio: Option<PathBuf>,
    /// Seconds into the song that play with the BVH file's first frame.
    #[arg(long, default_value_t = 0.0, requires = "audio")]
    audio_offset: f64,
    /// Picture size, WIDTHxHEIGHT in pixels.
    #[arg(long, default_value = "640x480", value_parser = parse_size)]
    size: (u32, u32),
    /// Where the camera looks from: front, side or orbit (circles the dancer).
    #[arg(long, default_value = "front")]
    camera: CameraMode,
    /// How the camera frames the dance: whole (one fixed camera that keeps every frame in
    /// view), follow (slides along with the dancer) or auto (follows a dancer who travels so
    /// far that one camera would show the figure small).
    #[arg(long, default_value = "auto")]
    framing: Framing,
    /// Seconds into the motion to start at.
    #[arg(long, default_value_t = 0.0)]
    start: f64,
    /// Seconds to draw (default: to the end).
    #[arg(long)]
    duration: Option<f64>,
    /// Frame rate of GIF and MP4 (default: the motion's; a GIF stays at 50 or below).
    #[arg(long)]
    fps: Option<f64>,
    /// Also write a PNG with frames side by side.
    #[arg(long, value_name = "SHEET.png")]
    contact_sheet: Option<PathBuf>,
    /// Number of frames on the contact sheet.
    #[arg(long, default_value_t = 8)]
    sheet_frames: usize,
}

/// The kinds of output, by file extension.
enum Output {
    Html,
    Gif,
    Mp4,
}

impl Output {
    fn of(path: &Path) -> Result<Output> {
        let extension = path
            .extension()
            .map(|e| e.to_string_lossy().to_ascii_lowercase());
        match extension.as_deref() {
            Some("html" | "htm") => Ok(Output::Html),
            Some("gif") => Ok(Output::Gif),
            Some("mp4") => Ok(Output::Mp4),
            _ => bail!(
                "{}: unknown output kind, expected a name ending in .html, .gif or .mp4",
                path.display()
            ),
        }
    }
}

pub fn run(args: RenderArgs) -> Result<()> {
    if args.output.is_none() && args.contact_sheet.is_none() {
        bail!("nothing to write: give -o OUT.html|.gif|.mp4 and/or --contact-sheet SHEET.png");
    }
    let output = args.output.as_deref().map(Output::of).transpose()?;
    let bvh = choreo_model::bvh::Bvh::from_path(&args.input)?;
    let whole = Figure::from_bvh(&bvh).with_context(|| format!("{}", args.input.display()))?;
    let (figure, first_frame_time) = whole.segment(args.start, args.duration)?;
    let scene = Scene::from(&figure);
    let options = RenderOptions {
        width: args.size.0,
        height: args.size.1,
        camera: args.camera,
        frames_per_second: args.fps,
        framing: args.framing,
    };
    // The song time that plays with the first frame drawn.
    let song_start = args.audio_offset + first_frame_time;
    let sheet = ContactSheet {
        frames: args.sheet_frames.max(1),
        columns: args.sheet_frames.clamp(1, 8),
    };
    if args.contact_sheet.is_some() {
        // Refused before anything is drawn, not after the video.
        sheet.size(options.width, options.height)?;
    }

    if let (Some(path), Some(kind)) = (&args.output, output) {
        let started = Instant::now();
        match kind {
            Output::Html => {
                // The render crate's one player page, the same as Python's `Motion.to_html`.
                choreo_model::render::write_player_page(
                    scene,
                    args.audio.as_deref(),
                    song_start,
                    &options,
                    path,
                )?;
            }
            Output::Gif => {
                if args.audio.is_some() {
                    eprintln!(
                        "note: a GIF has no sound; --audio is ignored for {}",
                        path.display()
                    );
                }
                choreo_model::render::write_gif(scene, &options, path)?;
            }
            Output::Mp4 => {
                let clip = match &args.audio {
                    Some(song) => Some(AudioClip::from_file(song, song_start)?),
                    None => None,
                };
                choreo_model::render::write_mp4(scene, &options, clip.as_ref(), path)?;
            }
        }
        let line = format!(
            "wrote {} ({} frames, {:.2} s of motion, {}x{}) in {:.2} s",
            path.display(),
            figure.frame_count(),
            figure.duration(),
            options.width,
            options.height,
            started.elapsed().as_secs_f64()
        );
        super::say(path, &line);
    }
    if let Some(sheet_path) = &args.contact_sheet {
        sheet.write(scene, &options, sheet_path)?;
        super::say(sheet_path, &format!("wrote {}", sheet_path.display()));
    }
    Ok(())
}

fn parse_size(text: &str) -> Result<(u32, u32), String> {
    let parsed = text
        .split_once(['x', 'X'])
        .and_then(|(w, h)| Some((w.trim().parse().ok()?, h.trim().parse().ok()?)));
    parsed.ok_or_else(|| format!("`{text}` is not a size, expected WIDTHxHEIGHT such as 640x480"))
}
