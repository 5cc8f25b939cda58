//! Where `choreo` writes: standard output (`-o -`, `-o /dev/stdout | head`), FIFOs and device
//! nodes written into and never replaced, folders and sockets refused by name; renders that
//! ffmpeg fails, a contact sheet too large to draw, and the temporary file a killed render
//! leaves behind. Every failure is one `error:` line and leaves no temporary file.

use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};

use test_support::cli::{Swing, assert_clean_error, run as run_choreo, write_swinging_motion};
use test_support::entries;

const CHOREO: &str = env!("CARGO_BIN_EXE_choreo");

fn stderr(output: &Output) -> String {
    String::from_utf8_lossy(&output.stderr).into_owned()
}

/// A 330 Hz tone of `seconds` at 16 kHz.
fn write_tone(path: &Path, seconds: f32) {
    let samples: Vec<i16> = (0..(seconds * 16_000.0) as usize)
        .map(|n| {
            let t = n as f32 / 16_000.0;
            (0.4 * (2.0 * std::f32::consts::PI * 330.0 * t).sin() * 20_000.0) as i16
        })
        .collect();
    test_support::write_wav_i16(path, 16_000, 1, &samples);
}

/// A FIFO made with `mkfifo`.
fn fifo(path: &Path) -> PathBuf {
    assert!(Command::new("mkfifo").arg(path).status().unwrap().success());
    path.to_path_buf()
}

fn is_fifo(path: &Path) -> bool {
    use std::os::unix::fs::FileTypeExt;
    std::fs::symlink_metadata(path)
        .unwrap()
        .file_type()
        .is_fifo()
}

/// Reads the FIFO `path` to its end on a thread of its own (it waits for a writer).
fn read_fifo(path: &Path) -> std::thread::JoinHandle<Vec<u8>> {
    let path = path.to_path_buf();
    std::thread::spawn(move || std::fs::read(path).unwrap())
}

#[test]
fn dance_to_standard_output_prints_the_bvh_and_says_so_on_stderr() {
    let dir = tempfile::tempdir().unwrap();
    let song = dir.path().join("song.wav");
    write_tone(&song, 3.0);
    for output in ["/dev/stdout", "-"] {
        let run = run_choreo(
            CHOREO,
            [
                "dance".as_ref(),
                song.as_os_str(),
                "-o".as_ref(),
                output.as_ref(),
            ],
        );
        assert!(run.status.success(), "{output}: {}", stderr(&run));
        let bvh = String::from_utf8_lossy(&run.stdout).into_owned();
        assert!(bvh.starts_with("HIERARCHY\n"), "{output}: {bvh:.80}");
        assert!(
            !bvh.contains("wrote"),
            "{output}: the closing line went into the BVH"
        );
        assert!(stderr(&run).contains("wrote"), "{output}: {}", stderr(&run));
        // It parses whole.
        bvh::Bvh::parse(&bvh).unwrap();
    }
    assert_eq!(entries(dir.path()), ["song.wav"]);
}

#[test]
fn dance_into_a_pipe_that_closes_early_prints_the_start_of_the_bvh() {
    let dir = tempfile::tempdir().unwrap();
    let song = dir.path().join("song.wav");
    write_tone(&song, 3.0);
    let run = Command::new("sh")
        .arg("-c")
        .arg(format!(
            "\"{CHOREO}\" dance \"{}\" -o /dev/stdout | head -c 100",
            song.display()
        ))
        .output()
        .unwrap();
    assert!(run.status.success(), "{}", stderr(&run));
    assert_eq!(run.stdout.len(), 100);
    assert!(
        run.stdout.starts_with(b"HIERARCHY\nROOT "),
        "{:?}",
        run.stdout
    );
}

#[test]
fn dance_and_bvh_convert_stream_into_a_fifo() {
    let dir = tempfile::tempdir().unwrap();
    let song = dir.path().join("song.wav");
    write_tone(&song, 3.0);
    let pipe = fifo(&dir.path().join("dance.bvh"));
    let reader = read_fifo(&pipe);
    let run = run_choreo(
        CHOREO,
        [
            "dance".as_ref(),
            song.as_os_str(),
            "-o".as_ref(),
            pipe.as_os_str(),
        ],
    );
    assert!(run.status.success(), "{}", stderr(&run));
    assert!(is_fifo(&pipe), "the FIFO was replaced by a file");
    let bvh = reader.join().unwrap();
    assert!(bvh.starts_with(b"HIERARCHY\n"));

    let motion = dir.path().join("in.bvh");
    write_motion(&motion, 10);
    let reader = read_fifo(&pipe);
    let run = run_choreo(
        CHOREO,
        [
            "bvh".as_ref(),
            "convert".as_ref(),
            motion.as_os_str(),
            pipe.as_os_str(),
        ],
    );
    assert!(run.status.success(), "{}", stderr(&run));
    assert!(is_fifo(&pipe));
    assert!(reader.join().unwrap().starts_with(b"HIERARCHY\n"));
    // `-` is standard output for bvh convert too.
    let run = run_choreo(
        CHOREO,
        [
            "bvh".as_ref(),
            "convert".as_ref(),
            motion.as_os_str(),
            "-".as_ref(),
        ],
    );
    assert!(run.status.success(), "{}", stderr(&run));
    assert!(run.stdout.starts_with(b"HIERARCHY\n"));
    assert_eq!(entries(dir.path()), ["dance.bvh", "in.bvh", "song.wav"]);
}

#[test]
fn a_character_device_is_written_into_never_replaced() {
    use std::os::unix::fs::FileTypeExt;
    let dir = tempfile::tempdir().unwrap();
    // A null device of our own (as /dev/null: character device 1, 3), which needs root.
    let device = dir.path().join("null");
    let made = Command::new("mknod")
        .arg(&device)
        .args(["c", "1", "3"])
        .stderr(Stdio::null())
        .status()
        .is_ok_and(|status| status.success());
    if !made {
        eprintln!("skipped: mknod needs root (run as root to test a device node)");
        return;
    }
    let song = dir.path().join("song.wav");
    write_tone(&song, 2.0);
    let run = run_choreo(
        CHOREO,
        [
            "dance".as_ref(),
            song.as_os_str(),
            "-o".as_ref(),
            device.as_os_str(),
        ],
    );
    assert!(run.status.success(), "{}", stderr(&run));
    let kind = std::fs::symlink_metadata(&device).unwrap().file_type();
    assert!(kind.is_char_device(), "the device became {kind:?}");
    assert_eq!(entries(dir.path()), ["null", "song.wav"]);
}

#[test]
fn a_folder_or_a_socket_as_output_is_refused_by_name() {
    let dir = tempfile::tempdir().unwrap();
    let song = dir.path().join("song.wav");
    write_tone(&song, 2.0);
    let folder = dir.path().join("out");
    std::fs::create_dir(&folder).unwrap();
    let run = run_choreo(
        CHOREO,
        [
            "dance".as_ref(),
            song.as_os_str(),
            "-o".as_ref(),
            folder.as_os_str(),
        ],
    );
    assert_refused(&run, &[folder.to_str().unwrap(), "a folder"]);
    let socket = dir.path().join("socket");
    let _listener = std::os::unix::net::UnixListener::bind(&socket).unwrap();
    let run = run_choreo(
        CHOREO,
        [
            "dance".as_ref(),
            song.as_os_str(),
            "-o".as_ref(),
            socket.as_os_str(),
        ],
    );
    assert_refused(&run, &[socket.to_str().unwrap(), "a socket"]);
    assert_eq!(entries(dir.path()), ["out", "socket", "song.wav"]);
    assert!(entries(&folder).is_empty());
}

#[test]
fn render_streams_a_gif_into_a_fifo() {
    let dir = tempfile::tempdir().unwrap();
    let motion = dir.path().join("in.bvh");
    write_motion(&motion, 15);
    let pipe = fifo(&dir.path().join("out.gif"));
    let reader = read_fifo(&pipe);
    let run = run_choreo(
        CHOREO,
        [
            "render".as_ref(),
            motion.as_os_str(),
            "-o".as_ref(),
            pipe.as_os_str(),
            "--size".as_ref(),
            "64x48".as_ref(),
        ],
    );
    assert!(run.status.success(), "{}", stderr(&run));
    assert!(is_fifo(&pipe));
    assert!(reader.join().unwrap().starts_with(b"GIF89a"));
    assert_eq!(entries(dir.path()), ["in.bvh", "out.gif"]);
}

#[test]
fn a_contact_sheet_too_large_to_draw_is_refused_before_drawing() {
    let dir = tempfile::tempdir().unwrap();
    let motion = dir.path().join("in.bvh");
    write_motion(&motion, 30);
    let sheet = dir.path().join("s.png");
    // Under a 3 GB address-space limit: an attempt to allocate the 124 GB sheet would abort.
    let run = Command::new("prlimit")
        .args(["--as=3000000000", "--", CHOREO, "render"])
        .arg(&motion)
        .arg("--contact-sheet")
        .arg(&sheet)
        .args(["--sheet-frames", "100000"])
        .output()
        .expect("prlimit (util-linux) runs the binary");
    assert_refused(&run, &["100000 frames", "5134x6024998", "fewer"]);
    assert_eq!(entries(dir.path()), ["in.bvh"]);
}

#[test]
fn a_negative_duration_is_named_plainly() {
    let dir = tempfile::tempdir().unwrap();
    let motion = dir.path().join("in.bvh");
    write_motion(&motion, 30);
    let out = dir.path().join("o.gif");
    let run = run_choreo(
        CHOREO,
        [
            "render".as_ref(),
            motion.as_os_str(),
            "-o".as_ref(),
            out.as_os_str(),
            "--duration=-5".as_ref(),
        ],
    );
    let text = assert_refused(
        &run,
        &["duration must be a positive number of seconds, got -5 s"],
    );
    assert!(!text.contains("Some("), "{text}");
}

/// A folder holding an executable `ffmpeg` that runs `body`, for `PATH`.
fn fake_ffmpeg(body: &str) -> tempfile::TempDir {
    use std::os::unix::fs::PermissionsExt;
    let tools = tempfile::tempdir().unwrap();
    let program = tools.path().join("ffmpeg");
    std::fs::write(
        &program,
        format!("#!/bin/sh\nfor last; do :; done\n{body}\n"),
    )
    .unwrap();
    std::fs::set_permissions(&program, std::fs::Permissions::from_mode(0o755)).unwrap();
    tools
}

fn render_mp4_with(tools: &Path, motion: &Path, out: &Path) -> Output {
    let path = format!(
        "{}:{}",
        tools.display(),
        std::env::var("PATH").unwrap_or_default()
    );
    Command::new(CHOREO)
        .env("PATH", path)
        .arg("render")
        .arg(motion)
        .arg("-o")
        .arg(out)
        .output()
        .unwrap()
}

#[test]
fn an_ffmpeg_that_dies_or_writes_a_cut_mp4_is_an_error_leaving_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let motion = dir.path().join("in.bvh");
    write_motion(&motion, 60);
    let out = dir.path().join("keep.mp4");
    std::fs::write(&out, b"the old video").unwrap();
    // A full disk: ffmpeg gives up at once, while choreo still sends frames (which killed
    // choreo with SIGPIPE, leaving its temporary file).
    let dying = fake_ffmpeg("echo 'No space left on device' >&2\nexit 1");
    let run = render_mp4_with(dying.path(), &motion, &out);
    assert_refused(
        &run,
        &["keep.mp4", "ffmpeg failed", "No space left on device"],
    );
    // Nearly full: ffmpeg reads everything and exits 0 with a file cut at 64 KiB.
    let cutting = fake_ffmpeg("cat > /dev/null\nhead -c 65536 /dev/zero > \"$last\"\nexit 0");
    let run = render_mp4_with(cutting.path(), &motion, &out);
    assert_refused(&run, &["keep.mp4", "no complete MP4"]);
    assert_eq!(std::fs::read(&out).unwrap(), b"the old video");
    assert_eq!(entries(dir.path()), ["in.bvh", "keep.mp4"]);
}

#[test]
fn the_temporary_file_of_a_killed_render_is_removed_by_the_next_render() {
    let dir = tempfile::tempdir().unwrap();
    let motion = dir.path().join("long.bvh");
    // Two minutes at 30 fps: a GIF that takes long enough to be killed while encoding.
    write_motion(&motion, 3600);
    let out = dir.path().join("o.gif");
    let mut render = Command::new(CHOREO)
        .arg("render")
        .arg(&motion)
        .arg("-o")
        .arg(&out)
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    let temporary = |dir: &Path| -> Vec<String> {
        entries(dir)
            .into_iter()
            .filter(|name| name.starts_with(".o.gif.") && name.ends_with(".tmp"))
            .collect()
    };
    // Wait for the render to create its temporary file (the condition, not a duration).
    let mut left = Vec::new();
    for _ in 0..6000 {
        left = temporary(dir.path());
        if !left.is_empty() || render.try_wait().unwrap().is_some() {
            break;
        }
        std::thread::sleep(std::time::Duration::from_millis(10));
    }
    render.kill().unwrap();
    render.wait().unwrap();
    assert_eq!(
        left.len(),
        1,
        "no temporary file seen: {:?}",
        entries(dir.path())
    );
    assert!(!out.exists(), "the render finished before it was killed");
    assert_eq!(
        temporary(dir.path()),
        left,
        "the kill left the temporary file"
    );

    let short = dir.path().join("short.bvh");
    write_motion(&short, 10);
    let run = run_choreo(
        CHOREO,
        [
            "render".as_ref(),
            short.as_os_str(),
            "-o".as_ref(),
            out.as_os_str(),
        ],
    );
    assert!(run.status.success(), "{}", stderr(&run));
    assert_eq!(entries(dir.path()), ["long.bvh", "o.gif", "short.bvh"]);
}

/// A two-joint BVH of `frames` frames that swings its spine ([`write_swinging_motion`]).
fn write_motion(path: &Path, frames: usize) {
    write_swinging_motion(
        path,
        frames,
        Swing {
            frame_time: 0.0333333,
            walk: 0.1,
            sway: 0.0,
        },
    );
}

/// Asserts a clean failure (status 1, one `error:` line holding every needle).
fn assert_refused(output: &Output, needles: &[&str]) -> String {
    assert_clean_error(output, 1, needles)
}
