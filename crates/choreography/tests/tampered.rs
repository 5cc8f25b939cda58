//! Library folders that a careless or hostile user hands over: copies of the built-in library
//! with one file damaged. Each is refused with an error naming the file, or danced anyway, and
//! never aborts, panics or hangs the process.

use std::path::{Path, PathBuf};

use choreography::{DanceOptions, Library, analyse_song, dance};

const BUILTIN: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/../../models/builtin/choreography"
);

/// A copy of the built-in library in a temporary folder.
fn builtin_copy() -> (tempfile::TempDir, PathBuf) {
    let dir = tempfile::tempdir().unwrap();
    let library = dir.path().join("choreography");
    std::fs::create_dir(&library).unwrap();
    for name in ["library.json", "rotations.npy", "root.npy"] {
        std::fs::copy(Path::new(BUILTIN).join(name), library.join(name)).unwrap();
    }
    (dir, library)
}

/// `library.json` of `library` changed by `edit`.
fn edit_json(library: &Path, edit: impl FnOnce(&mut serde_json::Value)) {
    let path = library.join("library.json");
    let mut json: serde_json::Value =
        serde_json::from_slice(&std::fs::read(&path).unwrap()).unwrap();
    edit(&mut json);
    std::fs::write(&path, serde_json::to_vec(&json).unwrap()).unwrap();
}

fn load_error(library: &Path) -> String {
    Library::load(library).unwrap_err().to_string()
}

/// Eight seconds of clicks at 120 bpm, at 22 050 Hz.
fn click_song() -> choreography::SongAnalysis {
    let sr = 22_050;
    let mut samples = vec![0.0f32; 8 * sr as usize];
    for beat in 0..16 {
        let start = beat * sr as usize / 2;
        for (n, sample) in samples.iter_mut().skip(start).take(600).enumerate() {
            *sample = 0.8 * (n as f32 * 0.35).sin() * (-(n as f32) / 120.0).exp();
        }
    }
    analyse_song(&samples, sr, true).unwrap()
}

#[test]
fn a_library_whose_every_unit_is_a_dead_end_still_dances() {
    let (_dir, library) = builtin_copy();
    edit_json(&library, |json| {
        for edges in json["graph"]["edges"].as_array_mut().unwrap() {
            *edges = serde_json::json!([]);
        }
    });
    let loaded = Library::load(&library).unwrap();
    assert_eq!(loaded.stats().edges, 0);
    let song = click_song();
    let made = dance(&loaded, &song, &DanceOptions::default()).unwrap();
    assert_eq!(made.steps.len(), song.intervals());
    assert!(made.motion.motion.values.iter().all(|v| v.is_finite()));
}

#[test]
fn a_header_declaring_4_gib_is_refused_before_it_is_read() {
    let (_dir, library) = builtin_copy();
    // Version 3.0, a header length of 0xFFFFFFFF, and a few bytes of header.
    let mut bytes = b"\x93NUMPY\x03\x00\xff\xff\xff\xff".to_vec();
    bytes.extend(b"{'descr': '<i2', 'fortran_order': False, 'shape': (1, 1, 3), }\n");
    std::fs::write(library.join("rotations.npy"), bytes).unwrap();
    let error = load_error(&library);
    assert!(
        error.contains("rotations.npy") && error.contains("4294967295"),
        "{error}"
    );
}

#[test]
fn a_fortran_order_array_is_refused() {
    let (_dir, library) = builtin_copy();
    let path = library.join("rotations.npy");
    let bytes = std::fs::read(&path).unwrap();
    let header_end = 10 + usize::from(u16::from_le_bytes([bytes[8], bytes[9]]));
    let header = String::from_utf8(bytes[10..header_end].to_vec()).unwrap();
    // Same length: the data stays where it was, only its order is declared otherwise.
    let fortran = header.replace("'fortran_order': False", "'fortran_order': True ");
    assert_ne!(fortran, header, "{header}");
    let mut tampered = bytes[..10].to_vec();
    tampered.extend(fortran.as_bytes());
    tampered.extend(&bytes[header_end..]);
    std::fs::write(&path, tampered).unwrap();
    let error = load_error(&library);
    assert!(
        error.contains("rotations.npy") && error.contains("Fortran"),
        "{error}"
    );
}

#[test]
fn an_absurd_frame_rate_is_refused() {
    for fps in [1e-30, 0.0, -26.0, 1e9] {
        let (_dir, library) = builtin_copy();
        edit_json(&library, |json| json["fps"] = serde_json::json!(fps));
        let error = load_error(&library);
        assert!(
            error.contains("library.json") && error.contains("fps"),
            "{fps}: {error}"
        );
    }
}

#[cfg(unix)]
#[test]
fn a_fifo_or_a_device_in_the_library_is_refused_without_waiting() {
    let (_dir, library) = builtin_copy();
    let path = library.join("rotations.npy");
    std::fs::remove_file(&path).unwrap();
    let made = std::process::Command::new("mkfifo")
        .arg(&path)
        .status()
        .unwrap();
    assert!(made.success());
    let error = load_error(&library);
    assert!(
        error.contains("rotations.npy") && error.contains("not a regular file"),
        "{error}"
    );
    // A link to an endless device, which a plain read would fill memory with.
    std::fs::remove_file(&path).unwrap();
    std::os::unix::fs::symlink("/dev/zero", &path).unwrap();
    let error = load_error(&library);
    assert!(error.contains("not a regular file"), "{error}");
}

#[test]
fn an_array_of_the_wrong_length_is_named() {
    let (_dir, library) = builtin_copy();
    let mut length = 0;
    edit_json(&library, |json| {
        let music = json["units"][3]["music"].as_array_mut().unwrap();
        music.push(serde_json::json!(0.5));
        length = music.len();
    });
    let error = load_error(&library);
    assert!(
        error.contains("library.json")
            && error.contains(&format!(
                "an array of {length} values, expected {}",
                length - 1
            )),
        "{error}"
    );
}
