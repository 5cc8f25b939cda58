//! The workspace's layers, written once, and the check that every arrow points down: a crate
//! may depend (a normal or build dependency) only on crates of lower layers. Dev-dependencies
//! are not checked: a test may use any crate (test-support, on top, is reached only by them).
//!
//! `tests/layers.rs` at the workspace root runs [`upward_arrows`] on `cargo metadata
//! --format-version 1 --no-deps`; the README's layout section draws the same table.

use serde_json::Value;

/// The layers from the bottom up: `(name, packages)`. A crate uses only crates of the layers
/// before its own; two crates of one layer never depend on each other.
pub const LAYERS: &[(&str, &[&str])] = &[
    (
        "foundations: base",
        &[
            "rotations",
            "choreo-atomic-file",
            "choreo-thesis-files",
            "choreo-parallel",
            "choreo-random",
        ],
    ),
    ("foundations: formats", &["choreo-bvh", "audio-features"]),
    (
        "analysis and drawing",
        &["choreo-metrics", "choreo-retarget", "choreo-render"],
    ),
    ("data sets and export", &["choreo-dataset", "choreo-gltf"]),
    ("generators", &["choreo-choreography", "choreo-thesis-lstm"]),
    ("evaluation", &["choreo-evaluation"]),
    ("facade", &["choreo-model"]),
    ("front ends", &["choreo", "choreo-py"]),
    ("test support", &["choreo-test-support"]),
];

/// The layer index of `package` in `layers`.
fn layer_of(layers: &[(&str, &[&str])], package: &str) -> Option<usize> {
    layers
        .iter()
        .position(|(_, members)| members.contains(&package))
}

/// Every broken rule of `metadata` (the JSON of `cargo metadata --format-version 1 --no-deps`)
/// against `layers`, one line each: a workspace crate in no layer, or a normal or build
/// dependency on a workspace crate of the same or a higher layer. Empty when all is well.
///
/// # Panics
/// When `metadata` is not shaped like cargo's (no `packages` array, a package without a name).
pub fn upward_arrows(metadata: &Value, layers: &[(&str, &[&str])]) -> Vec<String> {
    let packages = metadata["packages"]
        .as_array()
        .expect("cargo metadata has a packages array");
    let name = |package: &Value| {
        package["name"]
            .as_str()
            .expect("every package has a name")
            .to_string()
    };
    let workspace: Vec<String> = packages.iter().map(name).collect();
    let mut broken = Vec::new();
    for package in packages {
        let from = name(package);
        let Some(from_layer) = layer_of(layers, &from) else {
            broken.push(format!(
                "{from} is in no layer: add it to test_support::layers::LAYERS"
            ));
            continue;
        };
        let dependencies = package["dependencies"]
            .as_array()
            .map_or(&[][..], Vec::as_slice);
        for dependency in dependencies {
            let to = dependency["name"].as_str().unwrap_or_default();
            // Dev-dependencies may point anywhere; `kind` is null for a normal one.
            if dependency["kind"].as_str() == Some("dev") || !workspace.iter().any(|w| w == to) {
                continue;
            }
            match layer_of(layers, to) {
                Some(to_layer) if to_layer < from_layer => {}
                Some(to_layer) => broken.push(format!(
                    "{from} ({}) depends on {to} ({}): an arrow {}",
                    layers[from_layer].0,
                    layers[to_layer].0,
                    if to_layer == from_layer {
                        "sideways"
                    } else {
                        "up"
                    }
                )),
                // Reported once as a package of its own.
                None => {}
            }
        }
    }
    broken
}

#[cfg(test)]
mod tests {
    use super::*;
    use serde_json::json;

    const SMALL: &[(&str, &[&str])] =
        &[("bottom", &["a", "b"]), ("middle", &["c"]), ("top", &["d"])];

    /// A package's dependencies: `(name, kind)`, `kind` `None` for a normal one.
    type Dependencies<'a> = &'a [(&'a str, Option<&'a str>)];

    /// A metadata JSON of packages `(name, [(dependency, kind)])`.
    fn metadata(packages: &[(&str, Dependencies)]) -> Value {
        let packages: Vec<Value> = packages
            .iter()
            .map(|(name, deps)| {
                let deps: Vec<Value> = deps
                    .iter()
                    .map(|(to, kind)| json!({"name": to, "kind": kind, "rename": null}))
                    .collect();
                json!({"name": name, "dependencies": deps})
            })
            .collect();
        json!({ "packages": packages, "workspace_members": [] })
    }

    #[test]
    fn arrows_that_point_down_pass() {
        let clean = metadata(&[
            ("a", &[("serde", None)]),
            ("b", &[]),
            ("c", &[("a", None), ("b", Some("build"))]),
            ("d", &[("c", None), ("a", None)]),
        ]);
        assert_eq!(upward_arrows(&clean, SMALL), Vec::<String>::new());
    }

    #[test]
    fn a_planted_upward_or_sideways_arrow_fails_naming_both_ends() {
        let up = metadata(&[
            ("a", &[("d", None)]),
            ("b", &[]),
            ("c", &[("a", None)]),
            ("d", &[]),
        ]);
        assert_eq!(
            upward_arrows(&up, SMALL),
            ["a (bottom) depends on d (top): an arrow up"]
        );
        let sideways = metadata(&[("a", &[("b", None)]), ("b", &[]), ("c", &[]), ("d", &[])]);
        assert_eq!(
            upward_arrows(&sideways, SMALL),
            ["a (bottom) depends on b (bottom): an arrow sideways"]
        );
        // A build dependency counts like a normal one.
        let build = metadata(&[
            ("a", &[]),
            ("b", &[]),
            ("c", &[("d", Some("build"))]),
            ("d", &[]),
        ]);
        assert_eq!(upward_arrows(&build, SMALL).len(), 1);
    }

    #[test]
    fn dev_dependencies_may_point_anywhere_and_every_crate_needs_a_layer() {
        let dev = metadata(&[
            ("a", &[("d", Some("dev"))]),
            ("b", &[]),
            ("c", &[]),
            ("d", &[]),
        ]);
        assert!(upward_arrows(&dev, SMALL).is_empty());
        let stray = metadata(&[("a", &[]), ("e", &[("a", None)])]);
        assert_eq!(
            upward_arrows(&stray, SMALL),
            ["e is in no layer: add it to test_support::layers::LAYERS"]
        );
    }

    #[test]
    fn every_layer_names_distinct_crates() {
        let mut all: Vec<&str> = LAYERS.iter().flat_map(|(_, m)| m.iter().copied()).collect();
        let count = all.len();
        all.sort_unstable();
        all.dedup();
        assert_eq!(all.len(), count, "a crate in two layers");
    }
}
