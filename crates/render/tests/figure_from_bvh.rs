//! `Figure::from_bvh` on every shared BVH file: each bone keeps one length in every frame (a
//! rigid skeleton; the length of its `OFFSET` where the joint has no position channels), so the
//! pictures show the real body.

use choreo_render::Figure;
use test_support::shared_data;

#[test]
fn bones_keep_their_rest_lengths_in_every_frame() {
    let Some(data) = shared_data("bones_keep_their_rest_lengths_in_every_frame") else {
        return;
    };
    let mut bones_checked = 0;
    for folder in ["bvh/bandai-namco", "bvh/misc"] {
        for entry in std::fs::read_dir(data.join(folder)).unwrap() {
            let path = entry.unwrap().path();
            if !path
                .extension()
                .is_some_and(|e| e.eq_ignore_ascii_case("bvh"))
            {
                continue;
            }
            let bvh = bvh::Bvh::from_path(&path).unwrap();
            let figure = Figure::from_bvh(&bvh).unwrap();
            let joints = &bvh.skeleton.joints;
            // Rest length of the bone ending at each point: its joint's offset, or the end site.
            let mut rest: Vec<f64> = joints.iter().map(|joint| joint.offset.length()).collect();
            rest.extend(
                joints
                    .iter()
                    .filter_map(|joint| joint.end_site.map(|site| site.length())),
            );
            assert_eq!(rest.len(), figure.point_count(), "{}", path.display());
            for frame in 0..figure.frame_count() {
                let positions = figure.frame(frame);
                for (child, parent) in figure.bones() {
                    let length_in = |positions: &[[f32; 3]]| {
                        let (a, b) = (positions[child], positions[parent]);
                        ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2) + (a[2] - b[2]).powi(2))
                            .sqrt()
                    };
                    let length = length_in(positions);
                    bones_checked += 1;
                    // A joint with position channels sits at offset + position (three.js), so its
                    // bone keeps the length it has in the first frame instead.
                    let moves = child < joints.len() && joints[child].channels.len() > 3;
                    let expected = if moves {
                        length_in(figure.frame(0))
                    } else {
                        rest[child] as f32
                    };
                    assert!(
                        (length - expected).abs() <= 1e-3 * expected.max(1.0),
                        "{}: frame {frame}: bone {} -> {} is {length}, offset says {expected}",
                        path.display(),
                        figure.names()[parent],
                        figure.names()[child]
                    );
                }
            }
        }
    }
    assert!(
        bones_checked > 100_000,
        "only {bones_checked} bone lengths checked"
    );
}

#[test]
fn root_motion_carried_by_a_child_draws_no_bone_to_the_ground_marker() {
    let Some(data) =
        shared_data("root_motion_carried_by_a_child_draws_no_bone_to_the_ground_marker")
    else {
        return;
    };
    // Bandai-Namco: a static `joint_Root` on the floor, and `Hips` carrying the walk.
    let path = data.join("bvh/bandai-namco/dataset-1_walk_old_001.bvh");
    let figure = Figure::from_bvh(&bvh::Bvh::from_path(path).unwrap()).unwrap();
    let hips = figure
        .names()
        .iter()
        .position(|name| name == "Hips")
        .unwrap();
    assert_eq!(figure.parents()[hips], None);
    let spine = figure
        .names()
        .iter()
        .position(|name| name == "Spine")
        .unwrap();
    assert_eq!(figure.parents()[spine], Some(hips));
}
