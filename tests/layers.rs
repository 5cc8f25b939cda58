//! The layer check (issue 26): every workspace crate depends only on crates of lower layers
//! (`test_support::layers::LAYERS`, drawn in the README's layout section), read from `cargo
//! metadata`; the README draws the same layers. The check itself fails on arrows planted into
//! this workspace's metadata (here) and into small made-up ones (test-support's unit tests).

use std::process::Command;

/// `cargo metadata --format-version 1 --no-deps` of this workspace (`CARGO`, the cargo that
/// runs the tests, else `cargo`).
fn workspace_metadata() -> serde_json::Value {
    let cargo = std::env::var_os("CARGO").unwrap_or_else(|| "cargo".into());
    let output = Command::new(cargo)
        .args([
            "metadata",
            "--format-version",
            "1",
            "--no-deps",
            "--offline",
        ])
        .output()
        .expect("cargo metadata runs");
    assert!(
        output.status.success(),
        "cargo metadata: {}",
        String::from_utf8_lossy(&output.stderr)
    );
    serde_json::from_slice(&output.stdout).expect("cargo metadata prints JSON")
}

#[test]
fn every_arrow_between_workspace_crates_points_down() {
    let metadata = workspace_metadata();
    let broken = test_support::layers::upward_arrows(&metadata, test_support::layers::LAYERS);
    assert!(
        broken.is_empty(),
        "arrows that do not point down:\n{}",
        broken.join("\n")
    );
    // The check saw the workspace: every layer's crates are there.
    let names: Vec<&str> = metadata["packages"]
        .as_array()
        .unwrap()
        .iter()
        .filter_map(|p| p["name"].as_str())
        .collect();
    for (layer, members) in test_support::layers::LAYERS {
        for member in *members {
            assert!(
                names.contains(member),
                "{member} ({layer}) is not a workspace crate"
            );
        }
    }
}

/// The README's layout section draws the same layers, top down, as `LAYERS` holds bottom up,
/// and names every crate of each layer on its row.
#[test]
fn the_readme_draws_the_layers_of_the_check() {
    let readme = std::fs::read_to_string(test_support::workspace_root().join("README.md")).unwrap();
    let section = readme
        .split_once("The crates stand in layers")
        .expect("the README's layout section draws the layers")
        .1;
    let drawing = section
        .split_once("```text\n")
        .and_then(|(_, rest)| rest.split_once("\n```"))
        .expect("a text block of the layers")
        .0;
    // A row starts at the left margin; a continued row is indented.
    let mut rows: Vec<(String, String)> = Vec::new();
    for line in drawing.lines() {
        if line.starts_with(' ') {
            rows.last_mut().expect("a row before its continuation").1 += line;
        } else {
            let (name, crates) = line.split_once("  ").expect("NAME  CRATES");
            rows.push((name.to_string(), crates.to_string()));
        }
    }
    let drawn: Vec<&str> = rows.iter().rev().map(|(name, _)| name.as_str()).collect();
    let checked: Vec<&str> = test_support::layers::LAYERS
        .iter()
        .map(|(name, _)| *name)
        .collect();
    assert_eq!(drawn, checked, "the README's layers, bottom up");
    for ((_, crates), (layer, members)) in rows.iter().rev().zip(test_support::layers::LAYERS) {
        for member in *members {
            // The drawing names crates by folder: choreo-metrics as metrics, choreo-gltf as
            // gltf-export.
            let short = match *member {
                "choreo-gltf" => "gltf-export",
                "choreo"
                | "choreo-py"
                | "choreo-model"
                | "choreo-evaluation"
                | "choreo-test-support" => member,
                other => other.strip_prefix("choreo-").unwrap_or(other),
            };
            assert!(
                crates.contains(short),
                "{member} ({layer}) is not drawn on its row: {crates}"
            );
        }
    }
}

/// The check on this workspace's own metadata with arrows planted into it: metrics on the
/// evaluation crate (up), choreography on thesis-lstm (sideways), and a crate in no layer.
#[test]
fn arrows_planted_into_the_workspace_fail_the_check() {
    let mut metadata = workspace_metadata();
    let packages = metadata["packages"].as_array_mut().unwrap();
    let plant = |packages: &mut Vec<serde_json::Value>, from: &str, to: &str| {
        let package = packages
            .iter_mut()
            .find(|p| p["name"] == from)
            .unwrap_or_else(|| panic!("{from} is a workspace crate"));
        package["dependencies"]
            .as_array_mut()
            .unwrap()
            .push(serde_json::json!({"name": to, "kind": null, "rename": null}));
    };
    plant(packages, "choreo-metrics", "choreo-evaluation");
    plant(packages, "choreo-choreography", "choreo-thesis-lstm");
    // A dev-dependency may point up: not reported.
    let dev = packages
        .iter_mut()
        .find(|p| p["name"] == "rotations")
        .unwrap();
    dev["dependencies"]
        .as_array_mut()
        .unwrap()
        .push(serde_json::json!({"name": "choreo-model", "kind": "dev", "rename": null}));
    packages.push(serde_json::json!({"name": "choreo-stray", "dependencies": []}));
    let mut broken = test_support::layers::upward_arrows(&metadata, test_support::layers::LAYERS);
    broken.sort();
    assert_eq!(
        broken,
        [
            "choreo-choreography (generators) depends on choreo-thesis-lstm (generators): an \
             arrow sideways",
            "choreo-metrics (analysis and drawing) depends on choreo-evaluation (evaluation): an \
             arrow up",
            "choreo-stray is in no layer: add it to test_support::layers::LAYERS",
        ]
    );
}
