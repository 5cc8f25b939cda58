//! Dance to a song with the built-in model and write the dance as BVH: what `choreo dance`
//! does, through the facade a Rust user adds (`choreo-model`).
//!
//! ```sh
//! cargo run --release --example dance -- song.mp3 [dance.bvh] [SEED]
//! ```

use choreo_model::bvh::WriteOptions;
use choreo_model::{Choreographer, DanceOptions, Method};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let mut args = std::env::args().skip(1);
    let song = args.next().ok_or("usage: dance SONG [OUT.bvh] [SEED]")?;
    let out = args.next().unwrap_or_else(|| "dance.bvh".into());
    let seed: u64 = args.next().map_or(Ok(0), |s| s.parse())?;

    // The built-in choreography library is embedded in the binary: no files, no training.
    let choreographer = Choreographer::builtin(Method::Choreography)?;
    let options = DanceOptions {
        seed,
        ..DanceOptions::default()
    };
    let dance = choreographer.dance(&song, &options)?;

    // Written to a temporary file and renamed: an existing file is never left half-written.
    dance.motion.save(&out, &WriteOptions::default())?;
    println!(
        "{out}: {} frames at {:.0} fps ({:.1} s), {} beats a bar, {} steps",
        dance.motion.motion.frame_count(),
        1.0 / dance.motion.motion.frame_time,
        dance.motion.motion.duration(),
        dance.beats_per_bar,
        dance.steps.len()
    );
    Ok(())
}
