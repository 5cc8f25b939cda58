//! The built-in thesis network is unpacked into the user's own cache folder, and nothing found
//! there is trusted: a planted model (other weights, a `MODEL` pointer elsewhere) is replaced by
//! the embedded files, and a cache folder that others may write to is refused.

use std::path::Path;
use std::process::{Command, Output};

const CHOREO: &str = env!("CARGO_BIN_EXE_choreo");

/// Two seconds of a tone with clicks, 16 kHz mono.
fn write_song(path: &Path) {
    let samples: Vec<i16> = (0..32_000)
        .map(|n| {
            let t = n as f32 / 16_000.0;
            let click = if n % 8000 < 200 { 0.5 } else { 0.0 };
            let value = 0.3 * (2.0 * std::f32::consts::PI * 440.0 * t).sin() + click;
            (value * 20_000.0) as i16
        })
        .collect();
    test_support::write_wav_i16(path, 16_000, 1, &samples);
}

/// `choreo dance --method thesis SONG -o OUT` with the cache under `cache`.
fn dance(cache: &Path, song: &Path, out: &Path) -> Output {
    Command::new(CHOREO)
        .args(["dance", "--method", "thesis"])
        .arg(song)
        .arg("-o")
        .arg(out)
        .env("XDG_CACHE_HOME", cache)
        .output()
        .unwrap()
}

/// FNV-1a 64, the fingerprint a model's manifest.json records for each file (written out here
/// so that the planted model below passes the ordinary loader's checks).
fn fnv1a(bytes: &[u8]) -> String {
    let mut hash: u64 = 0xcbf2_9ce4_8422_2325;
    for &b in bytes {
        hash ^= u64::from(b);
        hash = hash.wrapping_mul(0x0000_0100_0000_01b3);
    }
    format!("{hash:016x}")
}

/// The one unpacked model folder under `cache/choreo`.
fn unpacked_dir(cache: &Path) -> std::path::PathBuf {
    let dirs: Vec<_> = std::fs::read_dir(cache.join("choreo"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| {
            p.file_name()
                .unwrap()
                .to_string_lossy()
                .starts_with("builtin-")
        })
        .collect();
    assert_eq!(dirs.len(), 1, "{dirs:?}");
    dirs[0].clone()
}

#[test]
fn a_planted_model_in_the_cache_is_replaced_by_the_embedded_one() {
    let dir = tempfile::tempdir().unwrap();
    let cache = dir.path().join("cache");
    let song = dir.path().join("song.wav");
    write_song(&song);

    let first = dir.path().join("first.bvh");
    let output = dance(&cache, &song, &first);
    assert!(output.status.success(), "{output:?}");
    let model = unpacked_dir(&cache);
    #[cfg(unix)]
    {
        use std::os::unix::fs::PermissionsExt;
        let mode = std::fs::metadata(cache.join("choreo"))
            .unwrap()
            .permissions()
            .mode();
        assert_eq!(mode & 0o777, 0o700, "cache folder mode {mode:o}");
    }

    // Plant another model that the ordinary loader accepts: a normaliser whose first mean is
    // shifted (so the dance changes), with the manifest's fingerprint updated to match.
    let normaliser = model.join("snapshots/builtin/normaliser.json");
    let text = std::fs::read_to_string(&normaliser).unwrap();
    let first_mean = text.split(['[', ',']).nth(1).unwrap().to_string();
    let planted = text.replacen(&first_mean, "1000.0", 1);
    assert_ne!(
        planted,
        text,
        "the normaliser's layout changed: {}",
        &text[..80]
    );
    let manifest = model.join("snapshots/builtin/manifest.json");
    let manifest_text = std::fs::read_to_string(&manifest).unwrap();
    let old_fingerprint = fnv1a(text.as_bytes());
    assert!(manifest_text.contains(&old_fingerprint), "{manifest_text}");
    std::fs::write(&normaliser, &planted).unwrap();
    std::fs::write(
        &manifest,
        manifest_text.replace(&old_fingerprint, &fnv1a(planted.as_bytes())),
    )
    .unwrap();
    // The plant works as a model of its own: it dances differently.
    let planted_dance = dir.path().join("planted.bvh");
    let output = Command::new(CHOREO)
        .args(["dance", "--method", "thesis", "--model"])
        .arg(&model)
        .arg(&song)
        .arg("-o")
        .arg(&planted_dance)
        .output()
        .unwrap();
    assert!(output.status.success(), "{output:?}");
    assert_ne!(
        std::fs::read(&first).unwrap(),
        std::fs::read(&planted_dance).unwrap()
    );

    let second = dir.path().join("second.bvh");
    let output = dance(&cache, &song, &second);
    assert!(output.status.success(), "{output:?}");
    assert_eq!(
        std::fs::read(&first).unwrap(),
        std::fs::read(&second).unwrap(),
        "the planted model changed the dance"
    );
    assert_eq!(std::fs::read_to_string(&normaliser).unwrap(), text);
    assert_eq!(std::fs::read_to_string(&manifest).unwrap(), manifest_text);
}

#[cfg(unix)]
#[test]
fn a_cache_folder_others_may_write_to_is_refused() {
    use std::os::unix::fs::PermissionsExt;
    let dir = tempfile::tempdir().unwrap();
    let cache = dir.path().join("cache");
    std::fs::create_dir_all(cache.join("choreo")).unwrap();
    std::fs::set_permissions(cache.join("choreo"), std::fs::Permissions::from_mode(0o777)).unwrap();
    let song = dir.path().join("song.wav");
    write_song(&song);
    let out = dir.path().join("dance.bvh");
    let output = dance(&cache, &song, &out);
    assert_eq!(output.status.code(), Some(1), "{output:?}");
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert!(stderr.contains("others may write"), "{stderr}");
    assert!(
        stderr.contains(&cache.join("choreo").display().to_string()),
        "{stderr}"
    );
    assert!(!out.exists());
}
