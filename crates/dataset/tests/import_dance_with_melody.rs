//! Imports all shared Dance-with-Melody sequences once and checks the written files: forward
//! kinematics against the source points, Euler continuity and the manifest.

use bvh::Bvh;
use bvh::from_positions::{FitQuality, fit_quality};
use dataset::dance_with_melody::{
    ImportOptions, SequenceQuality, import, list_sequences, point_skeleton, read_sequence,
};
use dataset::{MANIFEST_FILE, Manifest, Split};
use std::path::PathBuf;
use std::sync::OnceLock;

struct Imported {
    source: PathBuf,
    destination: tempfile::TempDir,
    qualities: Vec<SequenceQuality>,
}

/// The import of the shared data, done once for all tests of this file; `None` when the data
/// is absent (outside CI).
fn imported() -> Option<&'static Imported> {
    static IMPORTED: OnceLock<Option<Imported>> = OnceLock::new();
    IMPORTED
        .get_or_init(|| {
            let source =
                test_support::shared_path("the Dance-with-Melody import", "dance-with-melody")?;
            let destination = tempfile::tempdir().unwrap();
            let qualities = import(
                &source,
                destination.path(),
                &ImportOptions::default(),
                |_| {},
            )
            .unwrap();
            Some(Imported {
                source,
                destination,
                qualities,
            })
        })
        .as_ref()
}

/// Forward kinematics of every written file against its source points.
fn written_fits(imported: &Imported) -> Vec<(String, FitQuality)> {
    let spec = point_skeleton();
    list_sequences(&imported.source)
        .unwrap()
        .iter()
        .map(|folder| {
            let sequence = read_sequence(folder).unwrap();
            let path = imported
                .destination
                .path()
                .join(format!("{}.bvh", sequence.name));
            let bvh = Bvh::from_path(&path).unwrap();
            let fit = fit_quality(&spec, &bvh, &sequence.points).unwrap();
            (sequence.name, fit)
        })
        .collect()
}

#[test]
fn every_written_file_reproduces_its_points() {
    let Some(imported) = imported() else { return };
    let fits = written_fits(imported);
    assert_eq!(fits.len(), 32);
    for ((name, fit), quality) in fits.iter().zip(&imported.qualities) {
        eprintln!(
            "{name:<11} {:>5} frames  bone angle mean {:.2} p95 {:.2} max {:.1} deg  position mean \
             {:.2} max {:.1} cm  max Euler step {:.1} deg  fallbacks twist {} jumps {} bone {}  \
             gimbal hand-offs {} locked {}",
            quality.frames,
            fit.mean_angle_deg,
            fit.p95_angle_deg,
            fit.max_angle_deg,
            fit.mean_position_error,
            fit.max_position_error,
            fit.max_euler_step_deg,
            quality.solve.twist_fallbacks.iter().sum::<usize>(),
            quality.solve.twist_jumps.iter().sum::<usize>(),
            quality.solve.bone_fallbacks.iter().sum::<usize>(),
            quality.solve.total_gimbal_hand_offs(),
            quality.solve.gimbal_locked.iter().sum::<usize>(),
        );
    }
    for (name, fit) in &fits {
        assert!(
            fit.mean_angle_deg <= 2.0,
            "{name}: mean angle {}",
            fit.mean_angle_deg
        );
        assert!(
            fit.p95_angle_deg <= 6.0,
            "{name}: p95 angle {}",
            fit.p95_angle_deg
        );
        assert!(
            fit.mean_position_error <= 4.0,
            "{name}: position {}",
            fit.mean_position_error
        );
        assert_eq!(fit.non_finite_values, 0, "{name}");
    }
}

#[test]
fn no_euler_channel_jumps_more_than_90_degrees() {
    let Some(imported) = imported() else { return };
    for (name, fit) in written_fits(imported) {
        assert!(
            fit.max_euler_step_deg <= 90.0,
            "{name}: joint {} steps {} degrees",
            point_skeleton().joints[fit.max_euler_step_joint].name,
            fit.max_euler_step_deg
        );
    }
}

#[test]
fn the_manifest_points_at_the_songs_with_a_fixed_split() {
    let Some(imported) = imported() else { return };
    let manifest = Manifest::read(&imported.destination.path().join(MANIFEST_FILE)).unwrap();
    assert_eq!(manifest.pairs.len(), 32);
    let mut validation_styles = Vec::new();
    for pair in &manifest.pairs {
        let name = pair.motion.file_stem().unwrap().to_str().unwrap();
        let folder = imported.source.join(name);
        assert!(imported.destination.path().join(&pair.motion).is_file());
        assert_eq!(
            pair.audio,
            std::path::absolute(folder.join("audio.mp3")).unwrap()
        );
        // config.json read independently of the importer.
        let config: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(folder.join("config.json")).unwrap())
                .unwrap();
        let start = config["start_position"].as_f64().unwrap();
        assert!((pair.audio_offset_s - start / 25.0).abs() < 1e-12, "{name}");
        if pair.split == Some(Split::Val) {
            validation_styles.push(name.split('_').nth(1).unwrap().to_string());
        }
    }
    validation_styles.sort();
    assert_eq!(validation_styles, ["C", "R", "W", "W"]);
    for style in ["C", "R", "T", "W"] {
        assert!(manifest.pairs.iter().any(|pair| {
            pair.split == Some(Split::Train)
                && pair
                    .motion
                    .to_str()
                    .unwrap()
                    .contains(&format!("_{style}_"))
        }));
    }
}

/// three.js's `BVHLoader` (through the bvh crate's Node script) reads imported files with the
/// same joints and frames, and its world positions equal our forward kinematics.
#[test]
fn three_js_reads_the_imported_files_like_our_forward_kinematics() {
    let Some(imported) = imported() else { return };
    let script = PathBuf::from(concat!(env!("CARGO_MANIFEST_DIR"), "/../bvh/tests/js"));
    if !script.join("node_modules/three/package.json").is_file() {
        // The bvh crate's three.js test installs it too; whichever runs first does.
        let installed = std::process::Command::new("npm")
            .args(["ci", "--no-audit", "--no-fund"])
            .current_dir(&script)
            .status()
            .is_ok_and(|status| status.success());
        if !installed {
            assert!(
                std::env::var("CI").as_deref() != Ok("true"),
                "node and npm are needed for the three.js check"
            );
            eprintln!(
                "skipped: three.js could not be installed in {}",
                script.display()
            );
            return;
        }
    }
    for name in ["DANCE_C_2", "DANCE_T_5", "DANCE_W_3"] {
        let path = imported.destination.path().join(format!("{name}.bvh"));
        let bvh = Bvh::from_path(&path).unwrap();
        let frames = bvh.motion.frame_count();
        let picks = [0, frames / 2, frames - 1];
        let output = std::process::Command::new("node")
            .current_dir(&script)
            .arg("world_positions.mjs")
            .arg(&path)
            .args(picks.map(|f| f.to_string()))
            .output()
            .expect("node runs");
        assert!(
            output.status.success(),
            "{}",
            String::from_utf8_lossy(&output.stderr)
        );
        let json: serde_json::Value = serde_json::from_slice(&output.stdout).unwrap();
        assert_eq!(json["frameCount"].as_u64(), Some(frames as u64), "{name}");
        let world = bvh.world_positions();
        // BVHLoader's order: depth first, each end site right after its joint.
        let mut points = Vec::new();
        for joint in 0..bvh.skeleton.joints.len() {
            points.push(joint);
            points.extend(world.end_site_of(joint));
        }
        assert_eq!(
            json["bones"].as_array().unwrap().len(),
            points.len(),
            "{name}"
        );
        for (k, &frame) in picks.iter().enumerate() {
            let theirs = json["frames"][k]["positions"].as_array().unwrap();
            for (index, &point) in points.iter().enumerate() {
                let p: Vec<f64> = theirs[index]
                    .as_array()
                    .unwrap()
                    .iter()
                    .map(|v| v.as_f64().unwrap())
                    .collect();
                let ours = world.position(frame, point);
                let distance = (ours - bvh::rotations::DVec3::new(p[0], p[1], p[2])).length();
                assert!(
                    distance < 1e-2,
                    "{name} frame {frame} point {index}: {distance} cm"
                );
            }
        }
    }
}
