//! `choreo bvh info` and `choreo bvh convert`.

use anyhow::{Context, Result};
use choreo_model::bvh::limits::{MAX_FPS, MAX_PRECISION, MIN_FPS};
use choreo_model::bvh::rotations::EulerOrder;
use choreo_model::bvh::{Bvh, Channel, WriteOptions};
use clap::Subcommand;
use serde::Serialize;
use std::path::{Path, PathBuf};

/// The `choreo bvh` subcommands.
#[derive(Subcommand)]
pub enum BvhCommand {
    /// Print joints, channels, frames, fps and duration of a BVH file.
    Info {
        /// The BVH file.
        file: PathBuf,
        /// Print JSON instead of text.
        #[arg(long)]
        json: bool,
    },
    /// Resample, re-order, centre or cut down a BVH file and write the result.
    Convert {
        /// The BVH file to read.
        input: PathBuf,
        /// The BVH file to write (written atomically; the input may be the same file); `-`
        /// for standard output; a .glb or .gltf name writes glTF (a skinned figure).
        #[arg(value_parser = super::output_path)]
        output: PathBuf,
        /// Resample to this many frames per second (slerp for rotations), 0.1 to 10000.
        #[arg(long, value_parser = parse_fps)]
        fps: Option<f64>,
        /// Rewrite every joint's rotation channels in this order (the pose stays the same).
        #[arg(long, value_name = "ORDER")]
        order: Option<EulerOrder>,
        /// Remove the root translation (the root stays at its rest offset).
        #[arg(long)]
        center: bool,
        /// Keep only these joints (comma separated) and their ancestors.
        #[arg(long, value_delimiter = ',', conflicts_with = "drop")]
        keep: Vec<String>,
        /// Drop these joints (comma separated) with their subtrees.
        #[arg(long, value_delimiter = ',')]
        drop: Vec<String>,
        /// Decimals written per value, 0 to 15.
        #[arg(long, default_value_t = WriteOptions::default().precision, value_parser = parse_precision)]
        precision: usize,
        #[command(flatten)]
        gltf: super::GltfArgs,
    },
}

/// `--fps`: a number of frames per second that `Bvh::resample` takes, checked before any file
/// is read. Clap prints the error after naming the option and the value.
pub(crate) fn parse_fps(text: &str) -> Result<f64, String> {
    let range = || format!("expected a number from {MIN_FPS} to {MAX_FPS} frames per second");
    let fps: f64 = text.trim().parse().map_err(|_| range())?;
    // NaN is in no range.
    if !(MIN_FPS..=MAX_FPS).contains(&fps) {
        return Err(range());
    }
    Ok(fps)
}

/// `--precision`: the decimals the BVH writer supports.
fn parse_precision(text: &str) -> Result<usize, String> {
    match text.trim().parse::<usize>() {
        Ok(precision) if precision <= MAX_PRECISION => Ok(precision),
        _ => Err(format!(
            "expected a whole number of decimals from 0 to {MAX_PRECISION}"
        )),
    }
}

/// Runs one `choreo bvh` subcommand.
pub fn run(command: BvhCommand) -> Result<()> {
    match command {
        BvhCommand::Info { file, json } => info(&file, json),
        BvhCommand::Convert {
            input,
            output,
            fps,
            order,
            center,
            keep,
            drop,
            precision,
            gltf,
        } => {
            let edits = Edits {
                fps,
                order,
                center,
                keep,
                drop,
            };
            convert(&input, &output, &edits, precision, gltf)
        }
    }
}

#[derive(Serialize)]
struct JointInfo {
    name: String,
    parent: Option<String>,
    channels: Vec<&'static str>,
    end_site: bool,
}

#[derive(Serialize)]
struct FileInfo {
    file: String,
    joints: Vec<JointInfo>,
    channels: usize,
    frames: usize,
    frame_time: f64,
    fps: f64,
    duration_s: f64,
}

fn describe(file: &Path, bvh: &Bvh) -> FileInfo {
    let joints = &bvh.skeleton.joints;
    FileInfo {
        file: file.display().to_string(),
        joints: joints
            .iter()
            .map(|joint| JointInfo {
                name: joint.name.clone(),
                parent: joint.parent.map(|parent| joints[parent].name.clone()),
                channels: joint
                    .channels
                    .iter()
                    .map(|channel| channel.name())
                    .collect(),
                end_site: joint.end_site.is_some(),
            })
            .collect(),
        channels: bvh.skeleton.channel_count(),
        frames: bvh.motion.frame_count(),
        frame_time: bvh.motion.frame_time,
        fps: bvh.motion.fps(),
        duration_s: bvh.motion.duration(),
    }
}

fn info(file: &Path, json: bool) -> Result<()> {
    let bvh = Bvh::from_path(file)?;
    let info = describe(file, &bvh);
    if json {
        println!("{}", serde_json::to_string_pretty(&info)?);
        return Ok(());
    }
    println!("file:     {}", info.file);
    println!(
        "frames:   {} at {:.3} fps ({:.3} s)",
        info.frames, info.fps, info.duration_s
    );
    println!(
        "joints:   {} ({} channels per frame)",
        info.joints.len(),
        info.channels
    );
    // Parents come before their children, so one pass finds every depth (a root at 0).
    let mut depths: Vec<usize> = Vec::with_capacity(bvh.skeleton.joints.len());
    for joint in &bvh.skeleton.joints {
        depths.push(joint.parent.map_or(0, |parent| depths[parent] + 1));
    }
    for (index, joint) in bvh.skeleton.joints.iter().enumerate() {
        let rotations = joint
            .channels
            .iter()
            .filter(|channel| matches!(channel, Channel::Rotation(_)))
            .count();
        let kind = match (joint.channels.len() - rotations, rotations) {
            (0, 0) => "no channels".to_string(),
            (0, _) => format!("rotation {}", order_text(joint)),
            (_, 0) => "position".to_string(),
            _ => format!("position + rotation {}", order_text(joint)),
        };
        println!(
            "  {:indent$}{}  [{kind}]",
            "",
            joint.name,
            indent = 2 * depths[index]
        );
    }
    Ok(())
}

fn order_text(joint: &choreo_model::bvh::Joint) -> String {
    joint
        .rotation_order()
        .map(|order| order.to_string())
        .unwrap_or_else(|| "(irregular)".to_string())
}

/// The edits of `choreo bvh convert`, applied in a fixed order: joints, centring, resampling,
/// rotation order.
struct Edits {
    fps: Option<f64>,
    order: Option<EulerOrder>,
    center: bool,
    keep: Vec<String>,
    drop: Vec<String>,
}

fn apply(mut bvh: Bvh, edits: &Edits) -> Result<Bvh> {
    if !edits.keep.is_empty() {
        bvh = bvh.keep_joints(&as_strs(&edits.keep))?;
    }
    if !edits.drop.is_empty() {
        bvh = bvh.drop_joints(&as_strs(&edits.drop))?;
    }
    if edits.center {
        bvh = bvh.center();
    }
    if let Some(fps) = edits.fps {
        // `parse_fps` checked the range; `resample` refuses a result too large to hold.
        bvh = bvh.resample(fps)?;
    }
    if let Some(order) = edits.order {
        bvh = bvh.with_rotation_order(order);
    }
    Ok(bvh)
}

fn as_strs(list: &[String]) -> Vec<&str> {
    list.iter().map(String::as_str).collect()
}

fn convert(
    input: &Path,
    output: &Path,
    edits: &Edits,
    precision: usize,
    gltf: super::GltfArgs,
) -> Result<()> {
    let bvh = Bvh::from_path(input)?;
    let bvh = apply(bvh, edits).with_context(|| format!("{}", input.display()))?;
    super::write_motion(output, &bvh, &WriteOptions { precision }, gltf)?;
    eprintln!(
        "wrote {} ({} joints, {} frames at {:.3} fps)",
        output.display(),
        bvh.skeleton.joints.len(),
        bvh.motion.frame_count(),
        bvh.motion.fps()
    );
    Ok(())
}
