//! Blender as an independent reader (the second): Blender's glTF importer reads the
//! `.glb` we write from each shared file (at the default scale, the unit guessed from the
//! figure's height), and its BVH importer reads the `.bvh` itself; sampled at the frame times,
//! every joint's world position (a bone's head) equals the BVH's forward kinematics within
//! 1e-3 of the figure's height, in both (the BVH only where both readings of position
//! channels agree, see [`position_channels_replace_nothing`]). Needs `bpy` or `blender` (see `common/blender.rs`);
//! skipped with a message without.

use bvh::Bvh;
use choreo_gltf::{GltfOptions, guess_unit, write_gltf};
use compare::{SHARE_OF_HEIGHT, SHARED_FILES as FILES, height};
use test_support::gltf_checks::{blender, compare};

/// About 30 frames spread over the motion, the first and the last among them.
fn some_frames(count: usize) -> Vec<usize> {
    let mut frames: Vec<usize> = (0..count).step_by((count / 30).max(1)).collect();
    if frames.last() != Some(&(count - 1)) {
        frames.push(count - 1);
    }
    frames
}

/// The largest distance, in file units, between Blender's bone heads (divided by `scale`) and
/// the BVH's forward kinematics of every joint at `frames`; every joint must be a bone.
fn max_error(name: &str, bvh: &Bvh, read: &blender::Blender, scale: f64, frames: &[usize]) -> f64 {
    let world = bvh.world_positions();
    let mut worst: f64 = 0.0;
    for (&frame, found) in frames.iter().zip(&read.positions) {
        for (j, joint) in bvh.skeleton.joints.iter().enumerate() {
            let at = found
                .get(&joint.name)
                .unwrap_or_else(|| panic!("{name}: no bone {} in {:?}", joint.name, read.bones));
            worst = worst.max((*at / scale - world.position(frame, j)).length());
        }
    }
    worst
}

/// Whether every joint with position channels has a zero offset: only there do Blender's BVH
/// importer (a position channel replaces the offset) and `Bvh::world_positions` (three.js's
/// reading: offset plus channel) agree. Bandai-Namco's files, with six channels on every joint,
/// are read differently by the two.
fn position_channels_replace_nothing(bvh: &Bvh) -> bool {
    bvh.skeleton.joints.iter().all(|joint| {
        joint.offset == bvh::rotations::DVec3::ZERO
            || !joint
                .channels
                .iter()
                .any(|c| matches!(c, bvh::Channel::Position(_)))
    })
}

#[test]
fn blender_imports_every_joint_where_the_bvh_has_it() {
    if !blender::available() {
        return;
    }
    let folder = tempfile::tempdir().unwrap();
    for (relative, scale) in FILES {
        let Some(path) = test_support::shared_path("blender_imports_every_joint", relative) else {
            return;
        };
        let bvh = Bvh::from_path(&path).unwrap();
        let guess = guess_unit(&bvh.skeleton).unwrap();
        assert_eq!(guess.scale(), scale, "{relative}: {guess}");
        let glb = folder.path().join("dance.glb");
        let options = GltfOptions {
            scale,
            ..GltfOptions::default()
        };
        write_gltf(&glb, &bvh, &options).unwrap();
        let frames = some_frames(bvh.motion.frame_count());
        let height = height(&bvh);
        let mut readings = vec![("glb", glb.as_path(), scale)];
        if position_channels_replace_nothing(&bvh) {
            readings.push(("bvh", path.as_path(), 1.0));
        } else {
            println!(
                "Blender, {relative} (bvh): not compared: Blender's BVH importer reads position \
                 channels as replacing the offset, ours (three.js's) as added to it, and this \
                 file has both on one joint"
            );
        }
        for (what, file, scale) in readings {
            let read = blender::load(file, bvh.motion.fps(), &frames);
            assert_eq!(read.positions.len(), frames.len(), "{relative} ({what})");
            let error = max_error(relative, &bvh, &read, scale, &frames);
            println!(
                "Blender, {relative} ({what}): max joint position error {error:.3e} file units \
                 = {:.3e} of the height ({height:.1}), {} frames",
                error / height,
                frames.len()
            );
            assert!(
                error <= SHARE_OF_HEIGHT * height,
                "{relative} ({what}): {error} > 1e-3 x {height}"
            );
        }
    }
}
