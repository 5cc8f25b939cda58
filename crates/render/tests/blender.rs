//! scripts/blender/render_dance.py in Blender: the imported armature has our skeleton's bones,
//! frames and frame rate, and two frames render to PNG with the body in view.
//!
//! Runs only where `blender` is installed; elsewhere (CI included: .ci/run does not install
//! Blender) it prints "skipped".

use std::path::Path;
use std::process::Command;
use test_support::drawing::{figure_box, read_png};
use test_support::shared_data;

const SCRIPT: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/../../scripts/blender/render_dance.py"
);

#[test]
fn blender_imports_our_bvh_and_renders_two_frames() {
    let test = "blender_imports_our_bvh_and_renders_two_frames";
    let installed = Command::new("blender")
        .arg("--version")
        .output()
        .is_ok_and(|output| output.status.success());
    if !installed {
        eprintln!("skipped: {test}: `blender` is not installed");
        return;
    }
    let Some(data) = shared_data(test) else {
        return;
    };
    // A file as `choreo dance` writes one: our writer, at the model's 26 fps.
    let source =
        bvh::Bvh::from_path(data.join("bvh/bandai-namco/dataset-2_run_normal_001.bvh")).unwrap();
    let ours = source.resample(26.0).unwrap();
    let folder = tempfile::tempdir().unwrap();
    let bvh_path = folder.path().join("dance.bvh");
    ours.save(&bvh_path, &bvh::WriteOptions::default()).unwrap();
    let info_path = folder.path().join("info.json");
    let pattern = folder.path().join("frame_####.png");

    let output = Command::new("blender")
        .args(["-b", "--factory-startup", "--python", SCRIPT, "--"])
        .arg(&bvh_path)
        .arg(&pattern)
        .args(["--frames", "2", "--size", "320x240", "--info"])
        .arg(&info_path)
        .output()
        .unwrap();
    let log = String::from_utf8_lossy(&output.stdout);
    assert!(
        output.status.success(),
        "blender failed:\n{log}\n{}",
        String::from_utf8_lossy(&output.stderr)
    );
    assert!(!log.contains("Traceback"), "the script raised:\n{log}");

    let info: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&info_path).unwrap()).unwrap();
    assert_eq!(
        info["bones"].as_u64().unwrap() as usize,
        ours.skeleton.joints.len(),
        "{info}"
    );
    assert_eq!(
        info["frames"].as_u64().unwrap() as usize,
        ours.motion.frame_count(),
        "{info}"
    );
    assert_eq!(info["keyed_frames"], info["frames"], "{info}");
    assert!(
        (info["fps"].as_f64().unwrap() - 26.0).abs() < 1e-3,
        "{info}"
    );

    for frame in ["frame_0001.png", "frame_0002.png"] {
        let path = folder.path().join(frame);
        assert!(
            Path::new(&path).is_file(),
            "{frame} was not rendered:\n{log}"
        );
        let picture = read_png(&path);
        assert_eq!((picture.width(), picture.height()), (320, 240));
        let (x0, y0, x1, y1) = figure_box(320, picture.data()).expect("the blue body is in view");
        assert!(
            x0 > 0 && y0 > 0 && x1 < 319 && y1 < 239,
            "body cut off: {:?}",
            (x0, y0, x1, y1)
        );
        assert!(y1 - y0 > 60, "body only {} pixels tall", y1 - y0);
    }
    assert!(
        !folder.path().join("frame_0003.png").exists(),
        "--frames 2 rendered more"
    );
}
