//! How far a glTF file's joints are from the BVH's forward kinematics, for the tests.
//!
//! Node `n` of the file is point `n` of [`bvh::WorldPositions`] (the joints, then the end
//! sites), which the names check. The tolerance is a share of the figure's height: the
//! vertical extent of its points in frame 0, in the file's units.

use bvh::Bvh;
use bvh::rotations::DVec3;

/// The shared files of three flavours, under the data folder, with the scale they are
/// written at, metres per file unit (the unit each is known to be in, which the default
/// scale's guess must find): Mixamo names (centimetres), CMU's ZYX order at 120 fps (CMU's
/// 1/0.45 inch), Bandai-Namco's six channels per joint (centimetres).
pub const SHARED_FILES: [(&str, f64); 3] = [
    ("bvh/misc/freebvh.bvh", 0.01),
    ("bvh/misc/cmu_01_01.bvh", 0.0254 / 0.45),
    (
        "bvh/bandai-namco/dataset-1_dance-short_normal_001.bvh",
        0.01,
    ),
];

/// 1e-3 of the figure's height: the bar for an independent reader.
pub const SHARE_OF_HEIGHT: f64 = 1e-3;

/// The figure's height in file units: the vertical extent of its points in frame 0.
pub fn height(bvh: &Bvh) -> f64 {
    let world = bvh.world_positions();
    let (low, high) = world
        .frame(0)
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(low, high), p| {
            (low.min(p.y), high.max(p.y))
        });
    high - low
}

/// The names nodes `0..points` must have: the joints, then `"<joint> End"` per end site.
pub fn point_names(bvh: &Bvh) -> Vec<String> {
    let world = bvh.world_positions();
    let joints = bvh.skeleton.joint_names();
    joints
        .iter()
        .map(|name| name.to_string())
        .chain(
            world
                .end_site_joints
                .iter()
                .map(|&joint| format!("{} End", joints[joint])),
        )
        .collect()
}

/// The largest distance, in BVH file units, between `found[frame][point]` (in glTF units,
/// `scale` per file unit) and the BVH's forward kinematics at `frames`.
pub fn max_error(bvh: &Bvh, scale: f64, frames: &[usize], found: &[Vec<DVec3>]) -> f64 {
    let world = bvh.world_positions();
    let mut worst: f64 = 0.0;
    for (&frame, found) in frames.iter().zip(found) {
        for (point, expected) in world.frame(frame).iter().enumerate() {
            let distance = (found[point] / scale - *expected).length();
            assert!(
                distance.is_finite(),
                "frame {frame}, point {point}: {distance}"
            );
            worst = worst.max(distance);
        }
    }
    worst
}
