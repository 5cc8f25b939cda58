//! `choreo retarget`: put a BVH dance on another skeleton.

use anyhow::{Context, Result};
use choreo_model::Character;
use choreo_model::bvh::{Bvh, WriteOptions};
use choreo_model::retarget::{self, Report};
use clap::Args;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// Arguments of `choreo retarget`.
#[derive(Args)]
pub struct RetargetArgs {
    /// The dance to retarget (a BVH file of any skeleton).
    input: PathBuf,
    /// The skeleton to put it on: a BVH file whose hierarchy, offsets and channel orders the
    /// result takes (its frames are not used).
    #[arg(long, value_name = "RIG.bvh")]
    onto: PathBuf,
    /// The file to write: BVH, or glTF for `.glb`/`.gltf` (the skinned figure); `-` for BVH on
    /// standard output.
    #[arg(short, long, value_parser = super::output_path)]
    output: PathBuf,
    #[command(flatten)]
    gltf: super::GltfArgs,
    /// A TOML file of `"target joint" = "source joint"` pairs for names the built-in table
    /// (Mixamo, CMU, Rigify, SMPL, Bandai-Namco, choreo) does not know; they take precedence.
    #[arg(long, value_name = "MAP.toml")]
    map: Option<PathBuf>,
    /// Print which target joint follows which source joint, and which stay at rest.
    #[arg(long, short)]
    verbose: bool,
}

/// The character of `skeleton` (a BVH file), with the joint map of `map` if given.
pub fn read_character(skeleton: &Path, map: Option<&Path>) -> Result<Character> {
    let mut character = Character::from_bvh(skeleton)
        .with_context(|| format!("reading the skeleton {}", skeleton.display()))?;
    if let Some(map) = map {
        character.options.map = read_map(map)?;
    }
    Ok(character)
}

/// The joint map of `--map MAP.toml`: `"target joint" = "source joint"` pairs; errors name
/// the file.
pub fn read_map(map: &Path) -> Result<BTreeMap<String, String>> {
    let text = std::fs::read_to_string(map)
        .with_context(|| format!("{}: cannot read the joint map", map.display()))?;
    retarget::map_from_toml(&text).with_context(|| map.display().to_string())
}

/// Prints the report's pairs and joints at rest on standard error, one per line, each
/// prefixed with the target skeleton's file.
pub fn print_report(skeleton: &Path, report: &Report) {
    for line in report.to_string().lines() {
        eprintln!("{}: {line}", skeleton.display());
    }
}

/// Runs `choreo retarget`.
pub fn run(args: RetargetArgs) -> Result<()> {
    super::refuse_overwriting_input(&args.input, &args.output)?;
    super::refuse_overwriting_input(&args.onto, &args.output)?;
    let character = read_character(&args.onto, args.map.as_deref())?;
    let source = Bvh::from_path(&args.input)
        .with_context(|| format!("reading the dance {}", args.input.display()))?;
    let retargeted = retarget::retarget(&source, &character.skeleton, &character.options)
        .with_context(|| {
            format!(
                "retargeting {} onto {}",
                args.input.display(),
                args.onto.display()
            )
        })?;
    if args.verbose {
        print_report(&args.onto, &retargeted.report);
    }
    super::write_motion(
        &args.output,
        &retargeted.bvh,
        &WriteOptions::default(),
        args.gltf,
    )?;
    let report = &retargeted.report;
    super::say(
        &args.output,
        &format!(
            "wrote {} ({} frames; {} joints follow the dance, {} at rest; leg ratio {:.3})",
            args.output.display(),
            retargeted.bvh.motion.frame_count(),
            report.pairs.len(),
            report.at_rest.len(),
            report.leg_ratio
        ),
    );
    Ok(())
}
