//! The Python wheel's build reuses the test build (issue 26, CI time): `maturin build` of
//! choreo-py alone must resolve every crate it shares with `cargo test --workspace` to the same
//! features, or cargo compiles burn and the rest a second time (20 minutes on a cold 2-core
//! machine). choreo-py's Cargo.toml lists the features the workspace's dev-dependencies add;
//! this test fails, naming the crate, when a dependency change makes the two drift apart.

use std::collections::{BTreeMap, BTreeSet};
use std::process::Command;

/// `cargo tree` with `args`: each package (`name version`) and the sets of features it is
/// built with (a package can be built twice, e.g. for a build script and for the library).
fn features(args: &[&str]) -> BTreeMap<String, BTreeSet<String>> {
    let cargo = std::env::var_os("CARGO").unwrap_or_else(|| "cargo".into());
    let output = Command::new(cargo)
        .arg("tree")
        .args(args)
        .args([
            "--prefix",
            "none",
            "--format",
            "{p}|{f}",
            "--offline",
            "--locked",
        ])
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .expect("cargo tree runs");
    assert!(
        output.status.success(),
        "cargo tree {args:?}: {}",
        String::from_utf8_lossy(&output.stderr)
    );
    let mut packages: BTreeMap<String, BTreeSet<String>> = BTreeMap::new();
    for line in String::from_utf8_lossy(&output.stdout).lines() {
        let Some((package, features)) = line.split_once('|') else {
            continue;
        };
        // `name vX.Y.Z (path)`: the name and version identify it; `(*)` marks a repeat.
        let id: Vec<&str> = package.split_whitespace().take(2).collect();
        let features = features.trim_end_matches(" (*)").trim().to_string();
        packages.entry(id.join(" ")).or_default().insert(features);
    }
    packages
}

#[test]
fn the_wheel_build_resolves_the_features_of_the_test_build() {
    let workspace = features(&["--workspace", "--edges", "normal,build,dev"]);
    let wheel = features(&["--package", "choreo-py", "--edges", "normal,build"]);
    // The comparison means something: the wheel shares burn and most of the workspace.
    assert!(wheel.len() > 100, "{} packages", wheel.len());
    assert!(wheel.keys().any(|p| p.starts_with("burn-flex ")));
    let differ: Vec<String> = wheel
        .iter()
        .filter(|(package, _)| !package.starts_with("choreo-py "))
        .filter(|(package, sets)| workspace.get(*package) != Some(sets))
        .map(|(package, sets)| {
            format!(
                "{package}: wheel {sets:?}, tests {:?}",
                workspace.get(package)
            )
        })
        .collect();
    assert!(
        differ.is_empty(),
        "list these features in crates/choreo-py/Cargo.toml's unification block:\n{}",
        differ.join("\n")
    );
}
