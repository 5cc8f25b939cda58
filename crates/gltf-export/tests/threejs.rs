//! An independent reader agrees with our writer: three.js's `GLTFLoader` (run by Node,
//! `tests/js/world_positions.mjs`) loads the `.glb` (and an embedded `.gltf`) we write from each
//! shared file, plays its animation with an `AnimationMixer`, and the world position of every
//! joint and end site equals the BVH's forward kinematics within 1e-3 of the figure's height,
//! at the default scale (the unit guessed from the figure's height: metres per file unit),
//! the positions divided by it before the comparison.

use bvh::Bvh;
use choreo_gltf::{GltfOptions, guess_unit, write_gltf};
use compare::{SHARE_OF_HEIGHT, SHARED_FILES as FILES, height, max_error, point_names};
use test_support::gltf_checks::{compare, threejs};

/// About 40 frames spread over the motion, the first and the last among them.
fn some_frames(count: usize) -> Vec<usize> {
    let step = (count / 40).max(1);
    let mut frames: Vec<usize> = (0..count).step_by(step).collect();
    if frames.last() != Some(&(count - 1)) {
        frames.push(count - 1);
    }
    frames
}

fn check(name: &str, bvh: &Bvh, file: &std::path::Path, scale: f64) {
    let frames = some_frames(bvh.motion.frame_count());
    let three = threejs::load(file, &frames);
    let points = point_names(bvh).len();
    assert_eq!(three.times.len(), bvh.motion.frame_count(), "{name}");
    assert_eq!(
        three.skinned_meshes, 1,
        "{name}: the body is a skinned mesh"
    );
    let joints = bvh.skeleton.joints.len();
    assert!(
        three.nodes[..joints].iter().all(|(_, bone)| *bone),
        "{name}: joints are bones"
    );
    let found: Vec<Vec<_>> = three
        .positions
        .iter()
        .map(|frame| frame[..points].to_vec())
        .collect();
    let error = max_error(bvh, scale, &frames, &found);
    let height = height(bvh);
    println!(
        "three.js, {name}: max joint position error {error:.3e} file units = {:.3e} of the \
         height ({height:.1}), {} frames",
        error / height,
        frames.len()
    );
    assert!(
        error <= SHARE_OF_HEIGHT * height,
        "{name}: {error} > 1e-3 x {height}"
    );
}

#[test]
fn three_js_plays_every_joint_where_the_bvh_has_it() {
    if !threejs::available() {
        return;
    }
    let folder = tempfile::tempdir().unwrap();
    for (relative, scale) in FILES {
        let Some(path) = test_support::shared_path("three_js_plays_every_joint", relative) else {
            return;
        };
        let bvh = Bvh::from_path(&path).unwrap();
        // The scale `choreo` writes by default: the unit guessed from the figure's height,
        // which must be the unit the file is known to be in.
        let guess = guess_unit(&bvh.skeleton).unwrap();
        println!("{relative}: {guess}");
        assert_eq!(guess.scale(), scale, "{relative}: {guess}");
        let options = GltfOptions {
            scale: guess.scale(),
            ..GltfOptions::default()
        };
        let glb = folder.path().join("dance.glb");
        write_gltf(&glb, &bvh, &options).unwrap();
        check(relative, &bvh, &glb, scale);
        if relative.contains("cmu") {
            let gltf = folder.path().join("dance.gltf");
            write_gltf(&gltf, &bvh, &options).unwrap();
            check(&format!("{relative} (.gltf)"), &bvh, &gltf, scale);
        }
    }
}
