//! Loads a data set twice and prints how long each load took, how many pairs came from the
//! feature cache and which pairs have motion and audio of different lengths.
//!
//! `cargo run --release -p choreo-dataset --example load_dataset -- DATASET_DIR [CACHE_DIR]`

use dataset::{DataSet, LoadOptions};
use std::path::PathBuf;
use std::time::Instant;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let mut args = std::env::args_os().skip(1);
    let root = PathBuf::from(
        args.next()
            .ok_or("usage: load_dataset DATASET_DIR [CACHE_DIR]")?,
    );
    let options = LoadOptions {
        cache_dir: args.next().map(PathBuf::from),
        ..LoadOptions::default()
    };
    let set = DataSet::open(&root)?;
    for attempt in ["first", "second"] {
        let started = Instant::now();
        let pairs = set.load(&options)?;
        let seconds = started.elapsed().as_secs_f64();
        let hits = pairs.iter().filter(|pair| pair.cache_hit).count();
        let frames: usize = pairs.iter().map(|pair| pair.frames).sum();
        println!(
            "{attempt} load: {} pairs, {frames} frames, {hits} from the cache, {seconds:.2} s",
            pairs.len()
        );
        if attempt == "first" {
            for pair in &pairs {
                if let Some(difference) = pair.length_mismatch_s() {
                    println!(
                        "  {}: motion {:.2} s, audio after the offset {:.2} s ({difference:+.2} s), \
                         trimmed to {} frames",
                        pair.name, pair.motion_seconds, pair.audio_seconds, pair.frames
                    );
                }
            }
        }
    }
    Ok(())
}
