//! MP4 output: frames piped as raw RGBA into `ffmpeg` (H.264), the song muxed in.

use crate::audio::AudioClip;
use crate::draw::{FrameRenderer, RenderOptions};
use crate::error::{RenderError, Result};
use crate::scene::{Scene, frame_times};
use atomic_file::AtomicFile;
use std::ffi::OsStr;
use std::io::{Read, Write};
use std::path::Path;
use std::process::{Command, Stdio};

/// Writes `scene` as an H.264 MP4 at `path` (atomically) by running `ffmpeg` from `PATH`,
/// with `audio` muxed in as AAC when given: the clip's
/// [`start_seconds`](AudioClip::start_seconds) plays with the first frame, and the sound is cut
/// at the end of the motion.
///
/// The frame rate is `options.frames_per_second` or the scene's own. Fails with
/// [`RenderError::FfmpegMissing`] when ffmpeg is not installed.
pub fn write_mp4(
    scene: Scene<'_>,
    options: &RenderOptions,
    audio: Option<&AudioClip>,
    path: &Path,
) -> Result<()> {
    write_mp4_with(OsStr::new("ffmpeg"), scene, options, audio, path)
}

/// [`write_mp4`] with the ffmpeg program named.
fn write_mp4_with(
    ffmpeg: &OsStr,
    scene: Scene<'_>,
    options: &RenderOptions,
    audio: Option<&AudioClip>,
    path: &Path,
) -> Result<()> {
    let renderer = FrameRenderer::new(scene, options)?;
    let frames_per_second = options
        .frames_per_second
        .unwrap_or(scene.frames_per_second());
    if !(frames_per_second.is_finite() && frames_per_second > 0.0) {
        return Err(RenderError::FrameRate(frames_per_second));
    }
    let times: Vec<f64> = frame_times(scene.duration(), frames_per_second).collect();
    let duration = times.len() as f64 / frames_per_second;
    // ffmpeg writes the temporary file in place (`-y`); `-f mp4` names the format.
    let output = AtomicFile::create_keeping_extension(path)
        .map_err(|source| RenderError::io(path, source))?;
    // ffmpeg reads the sound from a file; the clip's own extension tells it the format. The
    // file is never committed: dropping it removes it.
    let sound = match audio {
        Some(clip) => {
            let sound_path = path.with_extension(format!("audio.{}", clip.extension()));
            let mut staged = AtomicFile::create_keeping_extension(&sound_path)
                .map_err(|source| RenderError::io(&sound_path, source))?;
            staged
                .write_all(clip.bytes())
                .and_then(|()| staged.flush())
                .map_err(|source| RenderError::io(staged.temp_path(), source))?;
            Some((staged, clip.start_seconds()))
        }
        None => None,
    };

    let mut command = Command::new(ffmpeg);
    command.args(["-hide_banner", "-loglevel", "error", "-nostdin", "-y"]);
    command.args(["-f", "rawvideo", "-pix_fmt", "rgba"]);
    command.args(["-s", &format!("{}x{}", options.width, options.height)]);
    command.args(["-framerate", &frames_per_second.to_string(), "-i", "-"]);
    if let Some((file, start)) = &sound {
        command.args(["-ss", &start.to_string(), "-t", &duration.to_string(), "-i"]);
        command.arg(file.temp_path());
        command.args([
            "-map", "0:v:0", "-map", "1:a:0", "-c:a", "aac", "-b:a", "160k",
        ]);
    }
    // H.264 in yuv420p (what every player plays) needs even sides.
    command.args(["-vf", "pad=ceil(iw/2)*2:ceil(ih/2)*2"]);
    command.args(["-c:v", "libx264", "-preset", "veryfast", "-crf", "20"]);
    command.args([
        "-pix_fmt",
        "yuv420p",
        "-movflags",
        "+faststart",
        "-f",
        "mp4",
    ]);
    command.arg(output.temp_path());
    command
        .stdin(Stdio::piped())
        .stdout(Stdio::null())
        .stderr(Stdio::piped());

    let mut child = command.spawn().map_err(|error| match error.kind() {
        std::io::ErrorKind::NotFound => RenderError::FfmpegMissing,
        _ => RenderError::io(path, error),
    })?;
    let mut stderr = child.stderr.take();
    let stderr_reader = std::thread::spawn(move || {
        let mut text = String::new();
        if let Some(stderr) = stderr.as_mut() {
            let _ = stderr.read_to_string(&mut text);
        }
        text
    });
    let mut piped = Ok(());
    if let Some(mut stdin) = child.stdin.take() {
        let mut pixmap = renderer.render(0.0);
        for &seconds in &times {
            renderer.render_into(&mut pixmap, seconds);
            // A failed write means ffmpeg stopped; its own message says why.
            if let Err(error) = stdin.write_all(pixmap.data()) {
                piped = Err(error);
                break;
            }
        }
    } // Dropping stdin ends the input.
    let status = child
        .wait()
        .map_err(|source| RenderError::io(path, source))?;
    let stderr = stderr_reader.join().unwrap_or_default();
    if !status.success() || piped.is_err() {
        let last_lines: Vec<&str> = stderr.lines().rev().take(5).collect();
        return Err(RenderError::Ffmpeg {
            path: path.to_path_buf(),
            status: status.to_string(),
            stderr: last_lines.into_iter().rev().collect::<Vec<_>>().join(" | "),
        });
    }
    drop(sound);
    output
        .commit()
        .map_err(|source| RenderError::io(path, source))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Figure;

    #[test]
    fn a_missing_ffmpeg_is_named_in_the_error() {
        let figure = Figure::new(10.0, vec!["p".into()], vec![None], vec![[0.0; 3]]).unwrap();
        let folder = tempfile::tempdir().unwrap();
        let error = write_mp4_with(
            OsStr::new("/nonexistent/ffmpeg"),
            Scene::from(&figure),
            &RenderOptions::default(),
            None,
            &folder.path().join("out.mp4"),
        )
        .unwrap_err();
        assert!(matches!(error, RenderError::FfmpegMissing));
        assert!(error.to_string().contains("ffmpeg"));
        assert_eq!(std::fs::read_dir(folder.path()).unwrap().count(), 0);
    }
}
