//! Input that cannot become glTF, and places it cannot be written to, give an error that
//! names the file and the problem, and leave nothing behind: no file, no temporary file, an
//! existing output unchanged.

use bvh::Bvh;
use choreo_gltf::{GltfError, GltfOptions, to_gltf, write_gltf};
use std::path::Path;

fn two_frames() -> Bvh {
    Bvh::parse(
        "HIERARCHY\nROOT Hips\n{\n\tOFFSET 0 0 0\n\tCHANNELS 6 Xposition Yposition Zposition \
         Zrotation Xrotation Yrotation\n\tJOINT Head\n\t{\n\t\tOFFSET 0 10 0\n\t\tCHANNELS 3 \
         Zrotation Xrotation Yrotation\n\t\tEnd Site\n\t\t{\n\t\t\tOFFSET 0 5 0\n\t\t}\n\t}\n}\n\
         MOTION\nFrames: 2\nFrame Time: 0.04\n0 0 0 0 0 0 0 0 0\n1 0 0 0 0 0 0 20 0\n",
    )
    .unwrap()
}

/// The names in `folder`, sorted.
fn listing(folder: &Path) -> Vec<String> {
    let mut names: Vec<String> = std::fs::read_dir(folder)
        .unwrap()
        .map(|entry| entry.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    names
}

/// Writing `bvh` to `folder/name` fails with a message that starts with the path and
/// contains `problem`; the folder holds what it held before.
fn refused(
    folder: &Path,
    name: &str,
    bvh: &Bvh,
    options: &GltfOptions,
    problem: &str,
) -> GltfError {
    let before = listing(folder);
    let path = folder.join(name);
    let error = write_gltf(&path, bvh, options).unwrap_err();
    let message = error.to_string();
    assert!(
        message.starts_with(&path.display().to_string()),
        "the error names the file: {message}"
    );
    assert!(
        message.contains(problem),
        "expected {problem:?} in: {message}"
    );
    assert_eq!(listing(folder), before, "nothing is left behind");
    error
}

#[test]
fn a_motion_without_frames_is_refused() {
    let folder = tempfile::tempdir().unwrap();
    let mut bvh = two_frames();
    bvh.motion.values.clear();
    let error = refused(
        folder.path(),
        "dance.glb",
        &bvh,
        &GltfOptions::default(),
        "no frames",
    );
    assert!(
        matches!(error, GltfError::File { error, .. } if matches!(*error, GltfError::NoFrames))
    );
}

#[test]
fn nan_values_and_offsets_are_named_by_frame_joint_and_channel() {
    let folder = tempfile::tempdir().unwrap();
    let mut bvh = two_frames();
    bvh.motion.values[7] = f64::NAN;
    refused(
        folder.path(),
        "dance.glb",
        &bvh,
        &GltfOptions::default(),
        "frame 0, joint \"Head\": channel Xrotation is NaN",
    );

    let mut bvh = two_frames();
    bvh.motion.values[9] = f64::INFINITY;
    refused(
        folder.path(),
        "dance.gltf",
        &bvh,
        &GltfOptions::default(),
        "frame 1, joint \"Hips\": channel Xposition is inf",
    );

    let mut bvh = two_frames();
    bvh.skeleton.joints[1].end_site = Some(bvh::rotations::DVec3::new(0.0, f64::NAN, 0.0));
    refused(
        folder.path(),
        "dance.glb",
        &bvh,
        &GltfOptions::default(),
        "joint \"Head\": End Site OFFSET is not finite",
    );

    let mut bvh = two_frames();
    bvh.motion.values[1] = 1e300;
    refused(
        folder.path(),
        "dance.glb",
        &bvh,
        &GltfOptions::default(),
        "too large for glTF's 32-bit numbers",
    );

    let scale = GltfOptions {
        scale: 0.0,
        ..GltfOptions::default()
    };
    refused(
        folder.path(),
        "dance.glb",
        &two_frames(),
        &scale,
        "the scale is 0",
    );
}

#[test]
fn an_existing_output_is_kept_when_the_export_fails() {
    let folder = tempfile::tempdir().unwrap();
    let path = folder.path().join("dance.glb");
    write_gltf(&path, &two_frames(), &GltfOptions::default()).unwrap();
    let before = std::fs::read(&path).unwrap();
    let mut bvh = two_frames();
    bvh.motion.values[0] = f64::NAN;
    refused(
        folder.path(),
        "dance.glb",
        &bvh,
        &GltfOptions::default(),
        "is NaN",
    );
    assert_eq!(std::fs::read(&path).unwrap(), before);
}

#[test]
fn a_missing_folder_an_unwritable_target_and_another_extension_are_refused() {
    let folder = tempfile::tempdir().unwrap();
    let bvh = two_frames();
    let options = GltfOptions::default();
    // A folder that does not exist: nothing is created, not even the folder.
    refused(
        folder.path(),
        "missing/dance.glb",
        &bvh,
        &options,
        "No such file or directory",
    );
    assert!(!folder.path().join("missing").exists());

    // A folder where the file should be: it stays a folder, empty.
    std::fs::create_dir(folder.path().join("taken.glb")).unwrap();
    refused(folder.path(), "taken.glb", &bvh, &options, "taken.glb");
    assert!(listing(&folder.path().join("taken.glb")).is_empty());

    refused(
        folder.path(),
        "dance.fbx",
        &bvh,
        &options,
        "expected a .glb or .gltf file name",
    );
    refused(
        folder.path(),
        "dance",
        &bvh,
        &options,
        "expected a .glb or .gltf file name",
    );

    // A file inside a file.
    std::fs::write(folder.path().join("plain"), "x").unwrap();
    refused(
        folder.path(),
        "plain/dance.glb",
        &bvh,
        &options,
        "plain/dance.glb",
    );
}

#[test]
fn a_skeleton_without_joints_is_refused() {
    let mut bvh = two_frames();
    bvh.skeleton.joints.clear();
    bvh.motion.channels = 0;
    let error = to_gltf(&bvh, &GltfOptions::default()).unwrap_err();
    assert_eq!(error.to_string(), "the skeleton has no joints");
}
