//! Dances to two songs and prints the mean angle between the two motions' joint rotations over
//! their common frames: near 0 would mean the model ignores the music.
//!
//! ```sh
//! cargo run --release -p choreo-thesis-lstm --example compare_dances -- SONG_A SONG_B [MODEL_DIR]
//! ```
//!
//! Without `MODEL_DIR` it uses the repository's built-in model (`models/builtin`).

use std::path::PathBuf;

use rotations::{DQuat, geodesic_angle};
use thesis_lstm::{ThesisError, ThesisNetwork, default_device};

fn main() -> Result<(), ThesisError> {
    let args: Vec<PathBuf> = std::env::args_os().skip(1).map(PathBuf::from).collect();
    if args.len() < 2 {
        eprintln!("usage: compare_dances SONG_A SONG_B [MODEL_DIR]");
        std::process::exit(2);
    }
    let builtin = PathBuf::from(concat!(env!("CARGO_MANIFEST_DIR"), "/../../models/builtin"));
    let network = ThesisNetwork::load(args.get(2).unwrap_or(&builtin), &default_device())?;
    let a = network.dance(&args[0])?.quaternions();
    let b = network.dance(&args[1])?.quaternions();
    let frames = a.frame_count.min(b.frame_count);
    let joints = a.joints.len();
    let quat = |q: [f32; 4]| DQuat::from_xyzw(q[0].into(), q[1].into(), q[2].into(), q[3].into());
    let mut total = 0.0;
    for frame in 0..frames {
        for joint in 0..joints {
            total +=
                geodesic_angle(quat(a.get(frame, joint)), quat(b.get(frame, joint))).to_degrees();
        }
    }
    let mean = total / (frames * joints).max(1) as f64;
    println!(
        "{frames} common frames, {joints} joints: mean angle between the dances {mean:.2} deg"
    );
    Ok(())
}
