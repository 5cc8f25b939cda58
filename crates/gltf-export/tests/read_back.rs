//! The files we write, read back by the `gltf` crate (which validates them) and evaluated by
//! an independent sampler (`common/reader.rs`): joints, hierarchy, skin, keyframe counts, and
//! every joint's world position at every frame time against the BVH's forward kinematics,
//! within 1e-3 of the figure's height, on real files of three flavours from the shared data
//! (Mixamo names, CMU's ZYX order at 120 fps, Bandai-Namco's six channels per joint).

use bvh::Bvh;
use bvh::rotations::DVec3;
use choreo_gltf::{Format, GltfOptions, to_gltf};
use compare::{SHARE_OF_HEIGHT, SHARED_FILES as FILES, height, max_error, point_names};
use reader::Loaded;
use test_support::gltf_checks::{compare, reader};

fn shared_bvh(test: &str, relative: &str) -> Option<Bvh> {
    let path = test_support::shared_path(test, relative)?;
    Some(Bvh::from_path(&path).unwrap_or_else(|e| panic!("{e}")))
}

fn written(bvh: &Bvh, options: &GltfOptions, format: Format) -> Loaded {
    let bytes = to_gltf(bvh, options).unwrap().to_bytes(format).unwrap();
    reader::load(&bytes)
}

/// Every frame's world positions through the glTF equal the BVH's; returns the largest
/// distance in file units.
fn check_positions(name: &str, bvh: &Bvh, loaded: &Loaded, scale: f64) -> f64 {
    let frames: Vec<usize> = (0..bvh.motion.frame_count()).collect();
    let times = loaded.times();
    assert_eq!(times.len(), frames.len());
    for (frame, &time) in times.iter().enumerate() {
        assert_eq!(time, (frame as f64 * bvh.motion.frame_time) as f32);
    }
    let found = loaded.world_positions(&times);
    let error = max_error(bvh, scale, &frames, &found);
    let height = height(bvh);
    println!(
        "{name}: max joint position error {error:.3e} file units = {:.3e} of the height \
         ({height:.1}), {} frames",
        error / height,
        frames.len()
    );
    assert!(
        error <= SHARE_OF_HEIGHT * height,
        "{name}: {error} > 1e-3 x {height}"
    );
    error
}

#[test]
fn shared_files_keep_their_joints_hierarchy_skin_and_motion() {
    for (relative, scale) in FILES {
        let Some(bvh) = shared_bvh("shared_files_keep_their_joints", relative) else {
            return;
        };
        let options = GltfOptions {
            scale,
            ..GltfOptions::default()
        };
        let loaded = written(&bvh, &options, Format::Binary);
        let joints = bvh.skeleton.joints.len();
        let names = point_names(&bvh);
        let points = names.len();

        // Nodes: the joints, the end sites, the body.
        let node_names = loaded.node_names();
        assert_eq!(node_names.len(), points + 1, "{relative}");
        assert_eq!(node_names[..points], names[..], "{relative}");
        assert_eq!(node_names[points], "body");
        let parents = loaded.parents();
        let world = bvh.world_positions();
        assert_eq!(parents[..points], world.parents[..], "{relative}");
        assert_eq!(parents[points], None);

        // The skin: every joint, each inverse bind matrix undoing the joint's rest position.
        let (skin_joints, inverse_bind) = loaded.skin();
        assert_eq!(skin_joints, (0..joints).collect::<Vec<_>>());
        let rest = loaded.rest_positions();
        for (joint, matrix) in inverse_bind.iter().enumerate() {
            let linear = [matrix[0], matrix[1], matrix[2]];
            assert_eq!(
                linear,
                [[1., 0., 0., 0.], [0., 1., 0., 0.], [0., 0., 1., 0.]]
            );
            let undone = rest[joint]
                + DVec3::from([matrix[3][0], matrix[3][1], matrix[3][2]].map(f64::from));
            assert!(
                undone.length() < 1e-4 * height(&bvh) * scale,
                "{relative}: joint {joint} {undone}"
            );
        }
        let body = loaded.document.nodes().nth(points).unwrap();
        assert_eq!(body.skin().map(|skin| skin.index()), Some(0));

        // One animation: a rotation per rotating joint, a translation per moving joint,
        // a key per frame each.
        let animation = loaded.document.animations().next().unwrap();
        let rotating = bvh.skeleton.rotating_joints().len();
        let moving = bvh
            .skeleton
            .joints
            .iter()
            .filter(|joint| {
                joint
                    .channels
                    .iter()
                    .any(|c| matches!(c, bvh::Channel::Position(_)))
            })
            .count();
        assert_eq!(
            animation.channels().count(),
            rotating + moving,
            "{relative}"
        );
        let counts = loaded.sample_counts();
        assert!(
            counts.iter().all(|&n| n == bvh.motion.frame_count()),
            "{relative}: {counts:?}"
        );

        check_positions(relative, &bvh, &loaded, scale);
    }
}

#[test]
fn an_embedded_gltf_and_a_skeleton_without_mesh_move_the_same() {
    let Some(bvh) = shared_bvh("an_embedded_gltf", FILES[1].0) else {
        return;
    };
    let embedded = written(&bvh, &GltfOptions::default(), Format::Embedded);
    check_positions("cmu_01_01.gltf (embedded)", &bvh, &embedded, 1.0);
    assert!(embedded.mesh().is_some());

    let bare = GltfOptions {
        mesh: false,
        ..GltfOptions::default()
    };
    let skeleton = written(&bvh, &bare, Format::Binary);
    assert!(skeleton.mesh().is_none());
    assert_eq!(skeleton.document.meshes().count(), 0);
    assert_eq!(skeleton.document.skins().count(), 1);
    assert_eq!(skeleton.node_names().len(), point_names(&bvh).len());
    check_positions("cmu_01_01.glb (no mesh)", &bvh, &skeleton, 1.0);
}

#[test]
fn the_body_mesh_is_weighted_to_its_bones_and_encloses_the_skeleton() {
    for (relative, scale) in FILES {
        let Some(bvh) = shared_bvh("the_body_mesh", relative) else {
            return;
        };
        let options = GltfOptions {
            scale,
            ..GltfOptions::default()
        };
        let loaded = written(&bvh, &options, Format::Binary);
        let mesh = loaded.mesh().expect("a mesh");
        let joints = bvh.skeleton.joints.len();
        let vertices = mesh.positions.len();
        assert!(vertices > 0 && mesh.has_normals, "{relative}");
        assert_eq!(mesh.joints.len(), vertices);
        assert_eq!(mesh.weights.len(), vertices);
        assert!(mesh.indices.len().is_multiple_of(3) && !mesh.indices.is_empty());
        assert!(mesh.indices.iter().all(|&i| (i as usize) < vertices));
        let mut weighted = vec![false; joints];
        for (set, weights) in mesh.joints.iter().zip(&mesh.weights) {
            let total: f32 = weights.iter().sum();
            assert!(
                (total - 1.0).abs() < 1e-6,
                "{relative}: weights {weights:?}"
            );
            assert!(weights.iter().all(|&w| (0.0..=1.0).contains(&w)));
            for (&joint, &weight) in set.iter().zip(weights) {
                assert!((joint as usize) < joints, "{relative}: joint {joint}");
                if weight > 0.0 {
                    weighted[joint as usize] = true;
                }
            }
        }
        // At rest the mesh's box holds every joint that moves part of the body, and is no
        // more than a body's thickness larger than the skeleton's.
        let rest = loaded.rest_positions();
        let (low, high) = bounds(&mesh.positions);
        let (skeleton_low, skeleton_high) = bounds(&rest[..point_names(&bvh).len()]);
        let height = height(&bvh) * scale;
        for joint in (0..joints).filter(|&joint| weighted[joint]) {
            let p = rest[joint];
            assert!(
                p.cmpge(low - 1e-6).all() && p.cmple(high + 1e-6).all(),
                "{relative}: joint {} at {p} is outside the mesh's box {low}..{high}",
                bvh.skeleton.joints[joint].name
            );
        }
        assert!(
            low.cmpge(skeleton_low - 0.2 * height).all(),
            "{relative}: {low}"
        );
        assert!(
            high.cmple(skeleton_high + 0.2 * height).all(),
            "{relative}: {high}"
        );
        let share = weighted.iter().filter(|&&w| w).count() as f64 / joints as f64;
        println!(
            "{relative}: {vertices} vertices, {} triangles, {:.0} % of the joints weighted",
            mesh.indices.len() / 3,
            share * 100.0
        );
        assert!(
            share > 0.5,
            "{relative}: only {share} of the joints move the body"
        );
    }
}

/// glTF skinning, done here: each vertex is the weighted sum of its joints' world transforms
/// applied to the inverse bind matrix times the vertex. At every 50th frame, a vertex moved by
/// one joint alone keeps its distance to that joint (the body is rigid along a bone), and the
/// skinned body's box holds every joint that moves it.
#[test]
fn the_skinned_body_follows_its_bones() {
    for (relative, scale) in FILES {
        let Some(bvh) = shared_bvh("the_skinned_body_follows", relative) else {
            return;
        };
        let options = GltfOptions {
            scale,
            ..GltfOptions::default()
        };
        let loaded = written(&bvh, &options, Format::Binary);
        let mesh = loaded.mesh().unwrap();
        let (skin_joints, inverse_bind) = loaded.skin();
        let rest = loaded.rest_positions();
        let tolerance = SHARE_OF_HEIGHT * height(&bvh) * scale;
        let times: Vec<f32> = loaded.times().into_iter().step_by(50).collect();
        let bind = |joint: usize, v: DVec3| {
            let m = inverse_bind[joint].map(|column| column.map(f64::from));
            DVec3::new(m[0][0], m[0][1], m[0][2]) * v.x
                + DVec3::new(m[1][0], m[1][1], m[1][2]) * v.y
                + DVec3::new(m[2][0], m[2][1], m[2][2]) * v.z
                + DVec3::new(m[3][0], m[3][1], m[3][2])
        };
        let mut rigid = 0;
        let mut worst: f64 = 0.0;
        for world in loaded.world_transforms(&times) {
            let (mut low, mut high) =
                (DVec3::splat(f64::INFINITY), DVec3::splat(f64::NEG_INFINITY));
            for (vertex, (&v, (set, weights))) in mesh
                .positions
                .iter()
                .zip(mesh.joints.iter().zip(&mesh.weights))
                .enumerate()
            {
                let mut skinned = DVec3::ZERO;
                for (&joint, &weight) in set.iter().zip(weights) {
                    let node = skin_joints[joint as usize];
                    let (position, rotation) = world[node];
                    skinned += (position + rotation * bind(joint as usize, v)) * f64::from(weight);
                }
                low = low.min(skinned);
                high = high.max(skinned);
                if weights[0] == 1.0 {
                    let node = skin_joints[set[0] as usize];
                    let moved = (skinned - world[node].0).length();
                    let at_rest = (v - rest[node]).length();
                    worst = worst.max((moved - at_rest).abs());
                    assert!(
                        (moved - at_rest).abs() < tolerance,
                        "{relative}: vertex {vertex}"
                    );
                    rigid += 1;
                }
            }
            for &joint in set_joints(&mesh).iter() {
                let p = world[skin_joints[joint]].0;
                assert!(
                    p.cmpge(low - tolerance).all() && p.cmple(high + tolerance).all(),
                    "{relative}: joint {joint} at {p} outside the skinned body {low}..{high}"
                );
            }
        }
        println!(
            "{relative}: {rigid} rigid vertex positions, largest change of length {worst:.2e}"
        );
        assert!(rigid > 0);
    }
}

/// The joints some vertex has weight on.
fn set_joints(mesh: &reader::Mesh) -> Vec<usize> {
    let mut joints: Vec<usize> = mesh
        .joints
        .iter()
        .zip(&mesh.weights)
        .flat_map(|(set, weights)| {
            set.iter()
                .zip(weights)
                .filter(|(_, w)| **w > 0.0)
                .map(|(j, _)| *j as usize)
        })
        .collect();
    joints.sort_unstable();
    joints.dedup();
    joints
}

fn bounds(points: &[DVec3]) -> (DVec3, DVec3) {
    points.iter().fold(
        (DVec3::splat(f64::INFINITY), DVec3::splat(f64::NEG_INFINITY)),
        |(low, high), &p| (low.min(p), high.max(p)),
    )
}
