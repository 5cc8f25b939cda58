//! Running the `choreo` binary in the CLI tests (`tests/cli_*.rs` at the workspace root, which
//! pass `env!("CARGO_BIN_EXE_choreo")`), reading what it left, and the small BVH files they
//! train and dance on.

use std::ffi::OsStr;
use std::path::Path;
use std::process::{Command, Output};

/// Runs `binary ARGS` and returns what it did.
///
/// # Panics
/// When the binary cannot be started.
pub fn run<I, S>(binary: &str, args: I) -> Output
where
    I: IntoIterator<Item = S>,
    S: AsRef<OsStr>,
{
    Command::new(binary).args(args).output().unwrap()
}

/// Runs `binary ARGS`, asserts that it succeeds, and returns its standard output.
///
/// # Panics
/// When it fails, with its output.
pub fn run_ok<I, S>(binary: &str, args: I) -> String
where
    I: IntoIterator<Item = S>,
    S: AsRef<OsStr>,
{
    let args: Vec<_> = args.into_iter().map(|a| a.as_ref().to_owned()).collect();
    let output = run(binary, &args);
    let stdout = String::from_utf8_lossy(&output.stdout).into_owned();
    assert!(
        output.status.success(),
        "choreo {args:?} failed:\n{stdout}{}",
        String::from_utf8_lossy(&output.stderr)
    );
    stdout
}

/// Asserts that `output` is a clean failure with exit status `code` whose stderr is an
/// `error: ` line holding every one of `needles`; returns stderr.
///
/// # Panics
/// When it is not.
pub fn assert_clean_error(output: &Output, code: i32, needles: &[&str]) -> String {
    let stderr = String::from_utf8_lossy(&output.stderr).into_owned();
    assert_eq!(
        output.status.code(),
        Some(code),
        "status {:?}, stderr: {stderr}",
        output.status
    );
    assert!(stderr.starts_with("error: "), "{stderr}");
    assert!(!stderr.contains("panicked"), "{stderr}");
    for needle in needles {
        assert!(stderr.contains(needle), "{needle:?} not in: {stderr}");
    }
    stderr
}

/// How the two-joint figure of [`write_swinging_motion`] moves besides its spine's swing.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Swing {
    /// Seconds a frame.
    pub frame_time: f64,
    /// Root travel along X per frame, cm.
    pub walk: f64,
    /// The root's Z rotation as a share of the spine's.
    pub sway: f64,
}

/// Writes a two-joint BVH (`Hips`, `Spine`) of `frames` frames whose spine swings
/// `20 sin(0.3 f)` degrees about Z (and half that about X), moving as `swing` says.
///
/// # Panics
/// When the file cannot be written.
pub fn write_swinging_motion(path: &Path, frames: usize, swing: Swing) {
    let mut text = String::from(
        "HIERARCHY\nROOT Hips\n{\n  OFFSET 0 0 0\n  CHANNELS 6 Xposition Yposition Zposition \
         Zrotation Xrotation Yrotation\n  JOINT Spine\n  {\n    OFFSET 0 10 0\n    CHANNELS 3 \
         Zrotation Xrotation Yrotation\n    End Site\n    {\n      OFFSET 0 10 0\n    }\n  }\n}\n",
    );
    text.push_str(&format!(
        "MOTION\nFrames: {frames}\nFrame Time: {}\n",
        swing.frame_time
    ));
    for f in 0..frames {
        let a = (f as f64 * 0.3).sin() * 20.0;
        // `+ 0.0` writes a zero as "0.000", never "-0.000".
        text.push_str(&format!(
            "{:.3} 90 0 {:.3} 0 0 {a:.3} {:.3} 0\n",
            f as f64 * swing.walk + 0.0,
            a * swing.sway + 0.0,
            a * 0.5
        ));
    }
    std::fs::write(path, text).unwrap();
}
