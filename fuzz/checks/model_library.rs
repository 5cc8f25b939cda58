//! The check of the `model_library` fuzz target, shared with the replay test
//! `crates/choreography/tests/fuzz_replay.rs` (both include this file).
//!
//! Any bytes as a choreography model directory's three files, one after the other: the input
//! is cut before each NumPy magic (`\x93NUMPY`) into `library.json`, `rotations.npy` and
//! `root.npy` (a missing one is empty). The seeds are small libraries laid out so
//! (`fuzz/make_seeds.py`). Loading ([`Library::from_files`], what `dance`, `eval` and Python's
//! `Model.load` reach) may refuse the files but never panic or abort, and:
//! - an error names one of the three files, or is about the library's skeleton;
//! - what is accepted dances to a short click track without panicking; when it dances, its
//!   steps follow each other beat by beat and its motion is the song's frames, all finite;
//! - and writes back ([`Library::to_files`]) as files that load again to the same units and
//!   graph.

use std::path::Path;
use std::sync::OnceLock;

use choreography::{DanceOptions, Library, SongAnalysis, analyse_song, dance};

const MAGIC: &[u8] = b"\x93NUMPY";

/// Runs the check on one input; panics (with the reason) when an invariant fails.
pub fn check(data: &[u8]) {
    let (json, rotations, root) = split(data);
    let dir = Path::new("model/choreography");
    let library = match Library::from_files(dir, json, rotations, root) {
        Ok(library) => library,
        Err(error) => {
            let message = error.to_string();
            let named = ["library.json", "rotations.npy", "root.npy", "skeleton"]
                .iter()
                .any(|name| message.contains(name));
            assert!(named, "an error that names no file: {message}");
            return;
        }
    };
    let song = click_track();
    let options = DanceOptions::default();
    if let Ok(made) = dance(&library, song, &options) {
        // One step per beat of the song as the library counts it (at half or double the
        // tracked tempo when its units are that much slower or faster), each where the last
        // ended; every frame of the song, finite.
        assert!(!made.steps.is_empty(), "a dance without steps");
        for pair in made.steps.windows(2) {
            assert_eq!(
                pair[0].song_s[1], pair[1].song_s[0],
                "steps that leave a gap"
            );
        }
        let frames = (song.duration_s * options.fps).ceil() as usize;
        assert_eq!(
            made.motion.motion.frame_count(),
            frames,
            "not the song's frames"
        );
        assert!(
            made.motion.motion.values.iter().all(|v| v.is_finite()),
            "a dance with non-finite values"
        );
    }
    let files = library
        .to_files()
        .unwrap_or_else(|error| panic!("an accepted library does not write back: {error}"));
    let [json, rotations, root] = [0, 1, 2].map(|n| files[n].1.as_slice());
    let reloaded = Library::from_files(dir, json, rotations, root)
        .unwrap_or_else(|error| panic!("a written library does not load again: {error}"));
    assert_eq!(reloaded.units.len(), library.units.len());
    assert_eq!(
        reloaded.graph, library.graph,
        "the graph changed on a round trip"
    );
}

/// `library.json`, `rotations.npy`, `root.npy`: the input cut before its first two NumPy
/// magics.
fn split(data: &[u8]) -> (&[u8], &[u8], &[u8]) {
    let find = |from: usize| {
        data[from..]
            .windows(MAGIC.len())
            .position(|w| w == MAGIC)
            .map_or(data.len(), |at| from + at)
    };
    let rotations = find(0);
    let root = if rotations < data.len() {
        find(rotations + MAGIC.len())
    } else {
        data.len()
    };
    (&data[..rotations], &data[rotations..root], &data[root..])
}

/// Six seconds of clicks at 120 bpm, analysed once.
fn click_track() -> &'static SongAnalysis {
    static SONG: OnceLock<SongAnalysis> = OnceLock::new();
    SONG.get_or_init(|| {
        let sr = 22_050;
        let mut samples = vec![0.0f32; 6 * sr as usize];
        for beat in 0..12 {
            let start = beat * sr as usize / 2;
            for (n, sample) in samples.iter_mut().skip(start).take(600).enumerate() {
                *sample = 0.8 * (n as f32 * 0.35).sin() * (-(n as f32) / 120.0).exp();
            }
        }
        analyse_song(&samples, sr, true).expect("a click track is a song")
    })
}
