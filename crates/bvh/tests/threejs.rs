//! An independent reader agrees with our writer and our forward kinematics: three.js's
//! `BVHLoader` (run by Node, `tests/js/world_positions.mjs`) loads the files we write from each
//! input flavour, plays them with an `AnimationMixer`, and the world positions of its bones equal
//! [`Bvh::world_positions`] to 1e-3 file units.
//!
//! Needs `node` and `npm` (the test runs `npm ci` in `tests/js` when `node_modules` is missing);
//! without them it is skipped with a message, unless `CI=true`.

use test_support::bvh_files as shared_files;

use bvh::rotations::{DVec3, EulerOrder};
use bvh::{Bvh, WorldPositions, WriteOptions};
use std::path::{Path, PathBuf};

const TOLERANCE: f64 = 1e-3;

fn js_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/js")
}

/// Makes sure Node and the `three` package are there; `false` (after saying why) when they
/// cannot be, outside CI.
fn three_available() -> bool {
    test_support::node::available(&js_dir(), "three")
}

/// What three.js computed for some frames of a file.
struct ThreeJsPose {
    /// Per bone: its BVH name (`ENDSITE` for end sites), its parent bone and whether it is an
    /// end site.
    bones: Vec<(String, Option<usize>, bool)>,
    /// Per requested frame: the frame index and every bone's world position.
    frames: Vec<(usize, Vec<DVec3>)>,
}

fn run_three_js(file: &Path, frames: &[usize]) -> ThreeJsPose {
    let json = test_support::node::run_json(&js_dir().join("world_positions.mjs"), file, frames);
    let bones = json["bones"]
        .as_array()
        .expect("bones")
        .iter()
        .map(|bone| {
            (
                bone["name"].as_str().expect("bone name").to_string(),
                bone["parent"].as_u64().map(|parent| parent as usize),
                bone["endSite"].as_bool().expect("endSite"),
            )
        })
        .collect();
    let frames = json["frames"]
        .as_array()
        .expect("frames")
        .iter()
        .map(|frame| {
            let positions = frame["positions"]
                .as_array()
                .expect("positions")
                .iter()
                .map(|p| {
                    let axis = |n: usize| p[n].as_f64().expect("a coordinate");
                    DVec3::new(axis(0), axis(1), axis(2))
                })
                .collect();
            (frame["frame"].as_u64().expect("frame") as usize, positions)
        })
        .collect();
    ThreeJsPose { bones, frames }
}

/// For each three.js bone, our point index: joints by name, end sites through their joint.
fn match_points(
    bvh: &Bvh,
    world: &WorldPositions,
    bones: &[(String, Option<usize>, bool)],
) -> Vec<usize> {
    assert_eq!(bones.len(), world.point_count(), "joints and end sites");
    bones
        .iter()
        .map(|(name, parent, end_site)| {
            if *end_site {
                let owner = &bones[parent.expect("an end site has a parent")].0;
                let joint = bvh.skeleton.find(owner).expect("the end site's joint");
                world.end_site_of(joint).expect("our end site")
            } else {
                bvh.skeleton
                    .find(name)
                    .unwrap_or_else(|| panic!("joint {name}"))
            }
        })
        .collect()
}

/// Writes `bvh`, loads the file with three.js and compares positions at a few frames.
fn assert_three_js_agrees(bvh: &Bvh, label: &str) {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("threejs");
    std::fs::create_dir_all(&dir).expect("create the output folder");
    let file = dir.join(format!("{label}.bvh"));
    bvh.save(&file, &WriteOptions::default())
        .expect("write the file");

    let count = bvh.motion.frame_count();
    let frames = [0, 1, count / 3, count / 2, count - 1];
    let three = run_three_js(&file, &frames);
    let world = bvh.world_positions();
    let points = match_points(bvh, &world, &three.bones);
    let mut worst = 0.0_f64;
    for (frame, positions) in &three.frames {
        for (bone, position) in positions.iter().enumerate() {
            let ours = world.position(*frame, points[bone]);
            let distance = ours.distance(*position);
            worst = worst.max(distance);
            assert!(
                distance < TOLERANCE,
                "{label}: frame {frame}, {}: three.js {position}, ours {ours}",
                three.bones[bone].0
            );
        }
    }
    eprintln!(
        "{label}: three.js agrees to {worst:.2e} over {} points",
        world.point_count()
    );
}

fn load(path: &Path) -> Bvh {
    Bvh::from_path(path).unwrap_or_else(|error| panic!("{error}"))
}

#[test]
fn three_js_reads_what_we_write_from_every_flavour() {
    let Some(dir) = shared_files::bvh_dir() else {
        return;
    };
    if !three_available() {
        return;
    }
    for name in [
        "bandai-namco/dataset-1_dance-short_normal_001.bvh",
        "misc/cmu_01_01.bvh",
        "misc/AV_8Walk_Meredith_HVHA_Rep1.bvh",
        "misc/freebvh.bvh",
        "misc/mocapbank.bvh",
    ] {
        let bvh = load(&dir.join(name));
        let label = Path::new(name).file_stem().unwrap().to_string_lossy();
        assert_three_js_agrees(&bvh, &label);
    }
}

#[test]
fn three_js_reads_our_edited_motion() {
    let Some(dir) = shared_files::bvh_dir() else {
        return;
    };
    if !three_available() {
        return;
    }
    let cmu = load(&dir.join("misc/cmu_01_01.bvh"));
    let at_26 = cmu.resample(26.0).unwrap();
    assert_three_js_agrees(&at_26, "cmu_26fps");
    assert_three_js_agrees(&at_26.with_rotation_order(EulerOrder::YXZ), "cmu_26fps_yxz");
    let dance = load(&dir.join("bandai-namco/dataset-1_dance-short_normal_001.bvh"));
    assert_three_js_agrees(&dance.center(), "dance_centred");
    // The model's path: quaternion features back to a ZXY file.
    let features = at_26.quaternions();
    let generated =
        Bvh::from_quaternions(&at_26.skeleton, &features.values, 26.0, EulerOrder::ZXY).unwrap();
    assert_three_js_agrees(&generated, "cmu_from_quaternions");
    let upper_body = load(&dir.join("misc/freebvh.bvh"))
        .drop_joints(&["mixamorig:LeftUpLeg", "mixamorig:RightUpLeg"])
        .unwrap();
    assert_three_js_agrees(&upper_body, "freebvh_upper_body");
}
