//! A glTF viewer shows the body: the `.glb` of a shared file, loaded by three.js's
//! `GLTFLoader` in a page in headless Chromium (`tests/js/screenshot.mjs`, WebGL through
//! SwiftShader), plays to 40 % of its animation with one skinned mesh, and the picture is
//! mostly background with a figure of the body's colour in its middle. The README's picture
//! (`docs/gltf-dance.png`) is made by the same script.

use choreo_gltf::{GltfOptions, write_gltf};
use render::tiny_skia::Pixmap;
use std::process::Command;
use test_support::gltf_checks::threejs;

fn chromium_available(test: &str) -> bool {
    let runs = |program: &str| {
        Command::new(program)
            .arg("--version")
            .output()
            .is_ok_and(|output| output.status.success())
    };
    if !runs("chromium") {
        test_support::skip(test, "chromium not found");
        return false;
    }
    threejs::available()
}

#[test]
fn headless_chromium_shows_the_skinned_body() {
    let test = "headless_chromium_shows_the_skinned_body";
    let Some(input) = test_support::shared_path(test, "bvh/misc/freebvh.bvh") else {
        return;
    };
    if !chromium_available(test) {
        return;
    }
    let folder = tempfile::tempdir().unwrap();
    let glb = folder.path().join("figure.glb");
    let png = folder.path().join("figure.png");
    let bvh = bvh::Bvh::from_path(&input).unwrap();
    let options = GltfOptions {
        scale: 0.01,
        ..GltfOptions::default()
    };
    write_gltf(&glb, &bvh, &options).unwrap();
    let script = test_support::workspace_root().join("crates/gltf-export/tests/js/screenshot.mjs");
    let output = Command::new("node")
        .arg(script)
        .args([glb.as_os_str(), png.as_os_str()])
        .args(["0.4", "320", "360"])
        .output()
        .unwrap();
    assert!(
        output.status.success(),
        "screenshot.mjs: {}",
        String::from_utf8_lossy(&output.stderr)
    );
    let report: serde_json::Value = serde_json::from_slice(&output.stdout).unwrap();
    assert_eq!(report["errors"], serde_json::json!([]), "{report}");
    assert_eq!(report["skinnedMeshes"], 1, "{report}");
    assert_eq!(report["bones"], bvh.skeleton.joints.len(), "{report}");

    let picture = Pixmap::load_png(&png).unwrap();
    assert_eq!((picture.width(), picture.height()), (320, 360));
    let (width, height) = (picture.width() as usize, picture.height() as usize);
    // The body's blue (the renderer's first figure colour, shaded): blue well above red.
    let body: Vec<(usize, usize)> = picture
        .pixels()
        .iter()
        .enumerate()
        .filter(|(_, p)| u16::from(p.blue()) > u16::from(p.red()) + 60)
        .map(|(i, _)| (i % width, i / width))
        .collect();
    let share = body.len() as f64 / (width * height) as f64;
    println!("body pixels: {:.1} % of the picture", share * 100.0);
    assert!(
        (0.03..0.6).contains(&share),
        "the body covers {share} of the picture"
    );
    // A figure in the middle, taller than wide, not a smear over the whole picture.
    let (low_x, high_x) = body
        .iter()
        .fold((width, 0), |(l, h), &(x, _)| (l.min(x), h.max(x)));
    let (low_y, high_y) = body
        .iter()
        .fold((height, 0), |(l, h), &(_, y)| (l.min(y), h.max(y)));
    assert!(
        high_y - low_y > height / 2,
        "a figure of {} rows",
        high_y - low_y
    );
    assert!(high_x - low_x < high_y - low_y, "standing, not lying");
    assert!(
        low_x > 0 && high_x < width - 1 && low_y > 0 && high_y < height - 1,
        "in view"
    );
}
