//! The audio tests' songs (feature `songs`): where the shared songs are, the Python that
//! computes librosa's reference values, and reading `.npy` files.

use std::path::{Path, PathBuf};
use std::process::Command;
use std::sync::OnceLock;

/// Songs the librosa comparisons run on (folders of `dance-with-melody/`).
pub const SONGS: [&str; 3] = ["DANCE_C_2", "DANCE_R_3", "DANCE_W_3"];

/// `dance-with-melody/<song>/audio.mp3`, or `None` (skipped) without the shared data.
pub fn song(name: &str) -> Option<PathBuf> {
    crate::shared_path(
        &format!("the song {name}"),
        Path::new("dance-with-melody").join(name).join("audio.mp3"),
    )
}

/// Every song of the shared Dance-with-Melody folder, `(DANCE_*, audio.mp3)` sorted by name,
/// or `None` (skipped, a failure under `CI=true`) without the shared data.
///
/// # Panics
/// When the folder is there but holds no song.
pub fn all_songs(test: &str) -> Option<Vec<(String, PathBuf)>> {
    let folder = crate::shared_path(test, "dance-with-melody")?;
    let entries =
        std::fs::read_dir(&folder).unwrap_or_else(|error| panic!("{}: {error}", folder.display()));
    let mut songs: Vec<(String, PathBuf)> = entries
        .filter_map(Result::ok)
        .filter_map(|entry| {
            let name = entry.file_name().into_string().ok()?;
            let audio = entry.path().join("audio.mp3");
            (name.starts_with("DANCE_") && audio.is_file()).then_some((name, audio))
        })
        .collect();
    songs.sort();
    assert!(!songs.is_empty(), "no songs in {}", folder.display());
    Some(songs)
}

/// The folder below `tmp` (the test's `CARGO_TARGET_TMPDIR`) where
/// `scripts/librosa_reference.py` wrote its values for [`SONGS`], running it once per test
/// process (and not again while the script and songs are unchanged).
pub fn librosa_reference(tmp: &Path) -> Option<PathBuf> {
    static REFERENCE: OnceLock<Option<PathBuf>> = OnceLock::new();
    REFERENCE.get_or_init(|| compute_reference(tmp)).clone()
}

fn compute_reference(tmp: &Path) -> Option<PathBuf> {
    let Some(python) = std::env::var_os("CHOREO_PYTHON") else {
        crate::skip(
            "the librosa comparison",
            "CHOREO_PYTHON is not set (a python with librosa, see requirements-dev.txt)",
        );
        return None;
    };
    let songs: Vec<PathBuf> = SONGS.iter().map(|name| song(name)).collect::<Option<_>>()?;
    let script = crate::workspace_root().join("scripts/librosa_reference.py");
    let out = tmp.join("librosa-reference");
    let script_text = std::fs::read(&script).expect("scripts/librosa_reference.py is readable");
    let stamp = out.join("script.py");
    let up_to_date = std::fs::read(&stamp).is_ok_and(|old| old == script_text)
        && SONGS
            .iter()
            .all(|name| out.join(name).join("beats.json").is_file());
    if !up_to_date {
        let status = Command::new(&python)
            .arg(&script)
            .arg(&out)
            .args(&songs)
            .status()
            .expect("CHOREO_PYTHON runs");
        assert!(status.success(), "librosa_reference.py failed: {status}");
        std::fs::write(&stamp, &script_text).expect("reference folder is writable");
    }
    Some(out)
}

/// A float32 `.npy` file: its shape and values.
pub fn read_npy(path: &Path) -> (Vec<u64>, Vec<f32>) {
    let bytes = std::fs::read(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let npy = npyz::NpyFile::new(&bytes[..]).expect("a valid .npy");
    let shape = npy.shape().to_vec();
    (shape, npy.into_vec::<f32>().expect("float32 data"))
}

/// `sqrt(sum (a - b)^2 / sum b^2)` over the common length.
pub fn relative_rms(a: &[f32], b: &[f32]) -> f64 {
    let (mut error, mut energy) = (0.0f64, 0.0f64);
    for (&x, &y) in a.iter().zip(b) {
        error += (f64::from(x) - f64::from(y)).powi(2);
        energy += f64::from(y).powi(2);
    }
    (error / energy).sqrt()
}
