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
            // One of the output's own temporary files (`.o.mp4.….tmp.mp3`): a kill leaves it
            // where the next write of the output removes it.
            let mut staged = AtomicFile::create_with_extension(path, clip.extension())
                .map_err(|source| RenderError::io(path, source))?;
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
        let status = match piped {
            Err(error) if status.success() => {
                format!("{status}, but it stopped reading the frames: {error}")
            }
            _ => status.to_string(),
        };
        return Err(RenderError::Ffmpeg {
            path: path.to_path_buf(),
            status,
            stderr: last_lines.into_iter().rev().collect::<Vec<_>>().join(" | "),
        });
    }
    drop(sound);
    // ffmpeg can exit 0 with a file cut short (a full disk while it moves the index to the
    // front): what it wrote must be a whole MP4 before it replaces anything.
    check_mp4(output.temp_path()).map_err(|reason| RenderError::IncompleteMp4 {
        path: path.to_path_buf(),
        reason,
    })?;
    output
        .commit()
        .map_err(|source| RenderError::io(path, source))
}

/// The file at `path` is a whole MP4: its top-level boxes tile it exactly, and it has its
/// header (`ftyp`), index (`moov`) and media (`mdat`).
fn check_mp4(path: &Path) -> std::result::Result<(), String> {
    use std::io::{Seek, SeekFrom};
    let mut file = std::fs::File::open(path).map_err(|e| e.to_string())?;
    let length = file.metadata().map_err(|e| e.to_string())?.len();
    let mut found = Vec::new();
    let mut at = 0u64;
    while at < length {
        let mut header = [0u8; 16];
        let short = length - at < 8;
        if short || file.read_exact(&mut header[..8]).is_err() {
            return Err(format!(
                "{length} bytes, cut inside a box header at byte {at}"
            ));
        }
        let kind = String::from_utf8_lossy(&header[4..8]).into_owned();
        let size = match u32::from_be_bytes([header[0], header[1], header[2], header[3]]) {
            // 64-bit size after the type.
            1 => {
                file.read_exact(&mut header[8..16])
                    .map_err(|_| format!("{length} bytes, cut inside the {kind:?} box header"))?;
                u64::from_be_bytes(header[8..16].try_into().expect("8 bytes"))
            }
            // To the end of the file.
            0 => length - at,
            size => u64::from(size),
        };
        if size < 8 || at + size > length {
            return Err(format!(
                "{length} bytes, the {kind:?} box at byte {at} claims {size}"
            ));
        }
        found.push(kind);
        at += size;
        file.seek(SeekFrom::Start(at)).map_err(|e| e.to_string())?;
    }
    for needed in ["ftyp", "moov", "mdat"] {
        if !found.iter().any(|kind| kind == needed) {
            return Err(format!("{length} bytes without a {needed:?} box"));
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Figure;

    /// An executable shell script `ffmpeg` in `dir` running `body` (`$last`: its output).
    #[cfg(unix)]
    fn fake_ffmpeg(dir: &Path, body: &str) -> std::path::PathBuf {
        use std::os::unix::fs::PermissionsExt;
        let program = dir.join("ffmpeg");
        std::fs::write(
            &program,
            format!("#!/bin/sh\nfor last; do :; done\n{body}\n"),
        )
        .unwrap();
        std::fs::set_permissions(&program, std::fs::Permissions::from_mode(0o755)).unwrap();
        program
    }

    /// Writes an MP4 of a one-point figure with `ffmpeg` into `folder/out.mp4`.
    fn mp4_with(ffmpeg: &Path, folder: &Path) -> Result<()> {
        let figure = Figure::new(10.0, vec!["p".into()], vec![None], vec![[0.0; 3]; 20]).unwrap();
        let options = RenderOptions {
            width: 64,
            height: 48,
            ..RenderOptions::default()
        };
        write_mp4_with(
            ffmpeg.as_os_str(),
            Scene::from(&figure),
            &options,
            None,
            &folder.join("out.mp4"),
        )
    }

    #[cfg(unix)]
    #[test]
    fn an_mp4_cut_short_is_an_error_even_when_ffmpeg_succeeds() {
        let tools = tempfile::tempdir().unwrap();
        // What a full disk left: 64 KiB and exit status 0.
        let ffmpeg = fake_ffmpeg(
            tools.path(),
            "cat > /dev/null\nhead -c 65536 /dev/zero > \"$last\"\nexit 0",
        );
        let folder = tempfile::tempdir().unwrap();
        std::fs::write(folder.path().join("out.mp4"), b"the old video").unwrap();
        let error = mp4_with(&ffmpeg, folder.path()).unwrap_err();
        assert!(
            matches!(error, RenderError::IncompleteMp4 { .. }),
            "{error:?}"
        );
        assert!(error.to_string().contains("out.mp4"), "{error}");
        assert_eq!(
            std::fs::read(folder.path().join("out.mp4")).unwrap(),
            b"the old video"
        );
        assert_eq!(std::fs::read_dir(folder.path()).unwrap().count(), 1);
    }

    #[cfg(unix)]
    #[test]
    fn an_ffmpeg_that_stops_reading_is_an_error_and_leaves_no_file() {
        let tools = tempfile::tempdir().unwrap();
        let ffmpeg = fake_ffmpeg(tools.path(), "echo 'No space left on device' >&2\nexit 0");
        let folder = tempfile::tempdir().unwrap();
        let error = mp4_with(&ffmpeg, folder.path()).unwrap_err();
        let message = error.to_string();
        assert!(
            matches!(error, RenderError::Ffmpeg { .. }) && message.contains("stopped reading"),
            "{message}"
        );
        assert!(message.contains("No space left on device"), "{message}");
        assert_eq!(std::fs::read_dir(folder.path()).unwrap().count(), 0);
    }

    #[test]
    fn only_a_whole_mp4_passes_the_check() {
        let folder = tempfile::tempdir().unwrap();
        let path = folder.path().join("v.mp4");
        let boxed = |kind: &[u8; 4], body: usize| {
            let mut bytes = ((8 + body) as u32).to_be_bytes().to_vec();
            bytes.extend(kind);
            bytes.extend(vec![0u8; body]);
            bytes
        };
        let whole = [boxed(b"ftyp", 8), boxed(b"moov", 100), boxed(b"mdat", 1000)].concat();
        std::fs::write(&path, &whole).unwrap();
        check_mp4(&path).unwrap();
        std::fs::write(&path, &whole[..whole.len() - 1]).unwrap();
        assert!(check_mp4(&path).unwrap_err().contains("claims"));
        let no_index = [boxed(b"ftyp", 8), boxed(b"mdat", 1000)].concat();
        std::fs::write(&path, no_index).unwrap();
        assert!(check_mp4(&path).unwrap_err().contains("moov"));
    }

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
