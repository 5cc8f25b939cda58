//! What choreo's tests share (a dev-dependency only, never published): finding the shared data
//! folder, skipping a test that needs something missing (and failing instead under `CI=true`,
//! where nothing may be skipped), and writing WAV files.
//!
//! The shared data folder is `CHOREO_DATA`, else `shared/data` beside the checkout
//! (`<workspace>/../shared/data`).
//!
//! ```
//! let dir = tempfile::tempdir().unwrap();
//! let path = dir.path().join("tone.wav");
//! let samples: Vec<i16> = (0..800).map(|n| ((n as f32 / 10.0).sin() * 10_000.0) as i16).collect();
//! test_support::write_wav_i16(&path, 8000, 1, &samples);
//! assert_eq!(hound::WavReader::open(&path).unwrap().duration(), 800);
//! ```
#![warn(missing_docs)]

pub mod bvh_files;
pub mod cli;
#[cfg(feature = "drawing")]
pub mod drawing;
#[cfg(feature = "figures")]
pub mod figures;
#[cfg(feature = "gltf")]
pub mod gltf_checks;
pub mod layers;
pub mod model_dirs;
pub mod node;
#[cfg(feature = "skeletons")]
pub mod skeletons;
#[cfg(feature = "songs")]
pub mod songs;
#[cfg(feature = "thesis")]
pub mod thesis;
#[cfg(feature = "walkers")]
pub mod walkers;

use std::path::{Path, PathBuf};

/// Whether this is a CI run (`CI=true`), where nothing may be skipped.
pub fn in_ci() -> bool {
    std::env::var("CI").is_ok_and(|value| value == "true")
}

/// Prints "skipped: TEST: WHY", or fails under `CI=true`. `test` names what is skipped (the
/// test, or the check a helper makes for several).
///
/// # Panics
/// Under `CI=true`.
pub fn skip(test: &str, why: &str) {
    assert!(!in_ci(), "{test}: {why}, and CI=true");
    eprintln!("skipped: {test}: {why}");
}

/// The workspace's root folder, found at run time from the current directory (cargo runs a
/// test in its package's folder).
///
/// Not from this crate's `CARGO_MANIFEST_DIR` at compile time: cargo reuses a compiled
/// workspace member after the checkout moves (a clone of the same commit elsewhere, with the
/// same target folder), and the baked-in path would then name the old checkout.
///
/// # Panics
/// When no folder above the current one holds this crate.
pub fn workspace_root() -> PathBuf {
    let here = std::env::current_dir().expect("a current directory");
    here.ancestors()
        .find(|dir| dir.join("crates/test-support/Cargo.toml").is_file())
        .unwrap_or_else(|| panic!("no choreo workspace above {}", here.display()))
        .to_path_buf()
}

/// Where the shared data folder is meant to be: `CHOREO_DATA`, else `<workspace>/../shared/data`.
/// It may be missing; [`shared_data`] checks.
pub fn shared_data_path() -> PathBuf {
    std::env::var_os("CHOREO_DATA")
        .map(PathBuf::from)
        .unwrap_or_else(|| workspace_root().join("../shared/data"))
}

/// The shared data folder, or `None` after [`skip`] ("no shared data at DIR (set
/// CHOREO_DATA)") when it is missing.
///
/// # Panics
/// When it is missing and `CI=true`.
pub fn shared_data(test: &str) -> Option<PathBuf> {
    let folder = shared_data_path();
    let found = folder.is_dir();
    found_or_skip(test, folder, found, |folder| {
        format!("no shared data at {} (set CHOREO_DATA)", folder.display())
    })
}

/// `relative` (a file or a folder) in the shared data folder, or `None` after [`skip`]
/// ("PATH is missing (set CHOREO_DATA)") when it or the folder is missing.
///
/// # Panics
/// When it is missing and `CI=true`.
pub fn shared_path(test: &str, relative: impl AsRef<Path>) -> Option<PathBuf> {
    let path = shared_data(test)?.join(relative);
    let found = path.exists();
    found_or_skip(test, path, found, |path| {
        format!("{} is missing (set CHOREO_DATA)", path.display())
    })
}

/// `Some(path)` when `found`, else `None` after [`skip`] saying `why(path)`.
fn found_or_skip(
    test: &str,
    path: PathBuf,
    found: bool,
    why: impl FnOnce(&Path) -> String,
) -> Option<PathBuf> {
    if found {
        return Some(path);
    }
    skip(test, &why(&path));
    None
}

/// Writes `samples` (interleaved when `spec` has several channels) as a WAV file of `spec`.
///
/// # Panics
/// When the file cannot be written.
pub fn write_wav<S: hound::Sample + Copy>(path: &Path, spec: hound::WavSpec, samples: &[S]) {
    let mut writer = hound::WavWriter::create(path, spec)
        .unwrap_or_else(|error| panic!("{}: {error}", path.display()));
    for &sample in samples {
        writer.write_sample(sample).unwrap();
    }
    writer.finalize().unwrap();
}

/// Writes 16-bit integer `samples` (interleaved when `channels > 1`) at `sample_rate` Hz.
pub fn write_wav_i16(path: &Path, sample_rate: u32, channels: u16, samples: &[i16]) {
    let spec = wav_spec(sample_rate, channels, 16, hound::SampleFormat::Int);
    write_wav(path, spec, samples);
}

/// Writes 32-bit float `samples` (interleaved when `channels > 1`) at `sample_rate` Hz, as
/// they are: nothing is clipped or checked, so a test can write a broken file.
pub fn write_wav_f32(path: &Path, sample_rate: u32, channels: u16, samples: &[f32]) {
    let spec = wav_spec(sample_rate, channels, 32, hound::SampleFormat::Float);
    write_wav(path, spec, samples);
}

fn wav_spec(
    sample_rate: u32,
    channels: u16,
    bits_per_sample: u16,
    sample_format: hound::SampleFormat,
) -> hound::WavSpec {
    hound::WavSpec {
        channels,
        sample_rate,
        bits_per_sample,
        sample_format,
    }
}

/// Replays every saved input of the cargo-fuzz target `target` through `check` (the target's
/// own check, `fuzz/checks/<target>.rs`): the seeds in `fuzz/corpus/<target>/` and the crash
/// inputs saved in `fuzz/artifacts/<target>/`, so every input the fuzzer ever found to fail
/// keeps passing in every `cargo test`, without cargo-fuzz.
///
/// # Panics
/// When the corpus folder holds no seeds (a wrong path must not pass with nothing to replay),
/// or when `check` panics on any input (all failures are listed).
pub fn replay_fuzz_inputs(target: &str, check: impl Fn(&[u8]) + std::panic::RefUnwindSafe) {
    let fuzz = workspace_root().join("fuzz");
    let corpus = fuzz_inputs(&fuzz.join("corpus").join(target));
    assert!(
        !corpus.is_empty(),
        "no seeds in {}",
        fuzz.join("corpus").join(target).display()
    );
    let artifacts = fuzz_inputs(&fuzz.join("artifacts").join(target));
    let mut failures = Vec::new();
    for path in corpus.iter().chain(&artifacts) {
        let data =
            std::fs::read(path).unwrap_or_else(|error| panic!("{}: {error}", path.display()));
        if let Err(panic) = std::panic::catch_unwind(|| check(&data)) {
            let message = panic
                .downcast_ref::<String>()
                .map(String::as_str)
                .or_else(|| panic.downcast_ref::<&str>().copied())
                .unwrap_or("(no message)");
            failures.push(format!("{}: {message}", path.display()));
        }
    }
    assert!(
        failures.is_empty(),
        "{} of {} saved inputs fail the check of {target}:\n{}",
        failures.len(),
        corpus.len() + artifacts.len(),
        failures.join("\n")
    );
}

/// The files of `dir` (none when it does not exist), sorted, hidden files left out.
fn fuzz_inputs(dir: &Path) -> Vec<PathBuf> {
    let Ok(entries) = std::fs::read_dir(dir) else {
        return Vec::new();
    };
    let mut files: Vec<PathBuf> = entries
        .map(|entry| entry.expect("a readable folder").path())
        .filter(|path| path.is_file())
        .filter(|path| {
            path.file_name()
                .and_then(|name| name.to_str())
                .is_some_and(|name| !name.starts_with('.'))
        })
        .collect();
    files.sort();
    files
}

/// `true` when `program` runs (`program -version` or `--version`); otherwise prints
/// "skipped: ..." and returns `false`, or fails under CI=true.
pub fn have_program(program: &str, test: &str) -> bool {
    let runs = ["-version", "--version"].iter().any(|flag| {
        std::process::Command::new(program)
            .arg(flag)
            .stdout(std::process::Stdio::null())
            .stderr(std::process::Stdio::null())
            .status()
            .is_ok_and(|status| status.success())
    });
    if !runs {
        skip(test, &format!("`{program}` is not installed"));
    }
    runs
}

/// The names in `dir`, sorted: the check that no temporary file was left behind.
///
/// # Panics
/// When `dir` cannot be read.
pub fn entries(dir: &Path) -> Vec<String> {
    let mut names: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|entry| entry.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    names
}
