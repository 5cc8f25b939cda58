//! Read a BVH file, edit it and write it back, with the `bvh` crate the facade re-exports:
//! the first seconds only, resampled to another frame rate, centred over the origin.
//!
//! ```sh
//! cargo run --release --example edit_bvh -- IN.bvh OUT.bvh [SECONDS] [FPS]
//! ```

use choreo_model::bvh::{Bvh, WriteOptions};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let mut args = std::env::args().skip(1);
    let (Some(input), Some(output)) = (args.next(), args.next()) else {
        return Err("usage: edit_bvh IN.bvh OUT.bvh [SECONDS] [FPS]".into());
    };
    let seconds: f64 = args.next().map_or(Ok(5.0), |s| s.parse())?;
    let fps: f64 = args.next().map_or(Ok(30.0), |s| s.parse())?;

    // Every parse error names the line and what was expected.
    let mut bvh = Bvh::from_path(&input)?;
    println!(
        "{input}: {} joints, {} frames at {:.1} fps",
        bvh.skeleton.joints.len(),
        bvh.motion.frame_count(),
        1.0 / bvh.motion.frame_time
    );
    // Keep the frames of the first `seconds` (a frame is `channels` values).
    let frames =
        ((seconds / bvh.motion.frame_time).round() as usize).clamp(1, bvh.motion.frame_count());
    bvh.motion.values.truncate(frames * bvh.motion.channels);
    let edited = bvh.resample(fps)?.center();
    edited.save(&output, &WriteOptions::default())?;
    println!(
        "{output}: {} frames at {fps:.1} fps ({:.2} s), centred",
        edited.motion.frame_count(),
        edited.motion.duration()
    );
    Ok(())
}
