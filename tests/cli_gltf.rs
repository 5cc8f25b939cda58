//! `-o dance.glb` / `-o dance.gltf` through the CLI: `choreo dance` and `choreo bvh convert`
//! write glTF by the output's extension, and the figure in the file moves as the BVH the same
//! command writes: every joint within 1e-3 of the figure's height at every frame, read by our
//! independent sampler (`crates/test-support/src/gltf_checks/reader.rs`) and by three.js's
//! `GLTFLoader` (when Node is there; required under `CI=true`).

use bvh::Bvh;
use compare::{SHARE_OF_HEIGHT, height, max_error, point_names};
use std::ffi::OsStr;
use std::path::Path;
use test_support::gltf_checks::{compare, reader, threejs};

use test_support::cli::{run, run_ok};

const CHOREO: &str = env!("CARGO_BIN_EXE_choreo");

/// A 100 bpm click track of 10 s, 22.05 kHz mono.
fn write_clicks(path: &Path) {
    const RATE: u32 = 22_050;
    let samples: Vec<i16> = (0..10 * RATE as usize)
        .map(|n| {
            let since = (n as f64 / f64::from(RATE)) % 0.6;
            let burst = (-since / 0.012).exp() * (std::f64::consts::TAU * 1500.0 * since).sin();
            if since < 0.06 {
                (burst * 25_000.0) as i16
            } else {
                0
            }
        })
        .collect();
    test_support::write_wav_i16(path, RATE, 1, &samples);
}

/// The glTF at `file` against `bvh` (written at `scale` glTF units per BVH unit), by our
/// sampler at every frame and by three.js at some; returns the two largest errors in BVH
/// units.
fn compare(name: &str, bvh: &Bvh, file: &Path, scale: f64) -> (f64, Option<f64>) {
    let loaded = reader::load(&std::fs::read(file).unwrap());
    let points = point_names(bvh);
    assert_eq!(loaded.node_names()[..points.len()], points[..], "{name}");
    let frames: Vec<usize> = (0..bvh.motion.frame_count()).collect();
    let times = loaded.times();
    assert_eq!(times.len(), frames.len(), "{name}: one key per frame");
    let ours = max_error(bvh, scale, &frames, &loaded.world_positions(&times));
    let height = height(bvh);
    println!(
        "{name}: our reader, max error {ours:.3e} units = {:.3e} of the height ({height:.1})",
        ours / height
    );
    assert!(ours <= SHARE_OF_HEIGHT * height, "{name}: {ours}");
    if !threejs::available() {
        return (ours, None);
    }
    let some: Vec<usize> = frames
        .iter()
        .copied()
        .step_by((frames.len() / 30).max(1))
        .collect();
    let three = threejs::load(file, &some);
    let found: Vec<Vec<_>> = three
        .positions
        .iter()
        .map(|p| p[..points.len()].to_vec())
        .collect();
    let theirs = max_error(bvh, scale, &some, &found);
    println!(
        "{name}: three.js, max error {theirs:.3e} units = {:.3e} of the height",
        theirs / height
    );
    assert!(
        theirs <= SHARE_OF_HEIGHT * height,
        "{name}: three.js {theirs}"
    );
    (ours, Some(theirs))
}

#[test]
fn a_dance_written_as_glb_moves_as_the_same_dance_written_as_bvh() {
    let dir = tempfile::tempdir().unwrap();
    let song = dir.path().join("clicks.wav");
    write_clicks(&song);
    let bvh_path = dir.path().join("dance.bvh");
    let glb = dir.path().join("dance.glb");
    let gltf = dir.path().join("bare.gltf");
    run_ok(
        CHOREO,
        [
            OsStr::new("dance"),
            song.as_os_str(),
            "-o".as_ref(),
            bvh_path.as_os_str(),
        ],
    );
    let output = run(
        CHOREO,
        [
            OsStr::new("dance"),
            song.as_os_str(),
            "-o".as_ref(),
            glb.as_os_str(),
        ],
    );
    assert!(output.status.success());
    // Without --gltf-scale, the unit of choreo's skeleton (centimetres) is guessed and said.
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert!(
        stderr.contains("glTF scale 0.01: the figure is") && stderr.contains("centimetres"),
        "{stderr}"
    );
    run_ok(
        CHOREO,
        [
            OsStr::new("dance"),
            song.as_os_str(),
            "-o".as_ref(),
            gltf.as_os_str(),
            "--no-mesh".as_ref(),
        ],
    );
    let bvh = Bvh::from_path(&bvh_path).unwrap();
    assert!(bvh.motion.frame_count() > 100);
    compare("choreo dance -o dance.glb", &bvh, &glb, 0.01);
    let loaded = reader::load(&std::fs::read(&glb).unwrap());
    assert!(loaded.mesh().is_some_and(|mesh| !mesh.positions.is_empty()));

    let bare = std::fs::read(&gltf).unwrap();
    assert_eq!(bare[0], b'{', "a .gltf is JSON");
    assert!(
        reader::load(&bare).mesh().is_none(),
        "--no-mesh writes no mesh"
    );
}

#[test]
fn bvh_convert_writes_glb_after_its_edits() {
    let Some(input) = test_support::shared_path("bvh_convert_writes_glb", "bvh/misc/freebvh.bvh")
    else {
        return;
    };
    let dir = tempfile::tempdir().unwrap();
    let converted = dir.path().join("converted.bvh");
    let glb = dir.path().join("converted.glb");
    let edits = ["--fps", "26", "--order", "XYZ"];
    run_ok(
        CHOREO,
        [
            OsStr::new("bvh"),
            "convert".as_ref(),
            input.as_os_str(),
            converted.as_os_str(),
        ]
        .into_iter()
        .chain(edits.map(OsStr::new)),
    );
    run_ok(
        CHOREO,
        [
            OsStr::new("bvh"),
            "convert".as_ref(),
            input.as_os_str(),
            glb.as_os_str(),
            "--gltf-scale".as_ref(),
            "0.01".as_ref(),
        ]
        .into_iter()
        .chain(edits.map(OsStr::new)),
    );
    let bvh = Bvh::from_path(&converted).unwrap();
    compare(
        "choreo bvh convert freebvh.bvh converted.glb",
        &bvh,
        &glb,
        0.01,
    );
}

#[test]
fn a_glb_that_cannot_be_written_is_an_error_naming_it_and_nothing_is_left() {
    let Some(input) =
        test_support::shared_path("a_glb_that_cannot_be_written", "bvh/misc/cmu_01_01.bvh")
    else {
        return;
    };
    let dir = tempfile::tempdir().unwrap();
    let missing = dir.path().join("missing/out.glb");
    let output = run(
        CHOREO,
        [
            OsStr::new("bvh"),
            "convert".as_ref(),
            input.as_os_str(),
            missing.as_os_str(),
        ],
    );
    assert!(!output.status.success());
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert!(stderr.contains(&missing.display().to_string()), "{stderr}");
    assert!(stderr.contains("No such file or directory"), "{stderr}");
    assert_eq!(
        stderr.matches("No such file").count(),
        1,
        "the cause once: {stderr}"
    );

    let out = dir.path().join("out.glb");
    let output = run(
        CHOREO,
        [
            OsStr::new("bvh"),
            "convert".as_ref(),
            input.as_os_str(),
            out.as_os_str(),
            "--gltf-scale".as_ref(),
            "0".as_ref(),
        ],
    );
    assert!(!output.status.success());
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert!(stderr.contains("out.glb: the scale is 0"), "{stderr}");
    assert_eq!(
        std::fs::read_dir(dir.path()).unwrap().count(),
        0,
        "nothing is left behind"
    );
}
