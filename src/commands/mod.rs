//! One module per top-level subcommand.

pub mod audio;
#[cfg(feature = "audio-devices")]
pub mod audio_devices;
pub mod bvh;
pub mod dataset;
pub mod direct;
pub mod live;
pub mod live_page;
pub mod model;
pub mod render;
pub mod retarget;
pub mod staging;

use choreo_model::bvh::{Bvh, WriteOptions};
use choreo_model::gltf::{Format, GltfOptions};
use std::io::Write;
use std::path::{Path, PathBuf};

/// Where `-o -` writes: standard output, by the name the atomic write treats as a stream
/// (written into, never replaced).
const STANDARD_OUTPUT: &str = "/dev/stdout";

/// `-o FILE` of a command that writes one file: `-` is standard output.
pub fn output_path(text: &str) -> Result<PathBuf, String> {
    Ok(PathBuf::from(if text == "-" {
        STANDARD_OUTPUT
    } else {
        text
    }))
}

/// Prints a command's closing line (`wrote ...`): on standard output, unless the command's
/// result went there (`-o -`, `-o /dev/stdout`), where it would end up inside the file; then
/// on standard error. A closed stream is no error: the work is done.
pub fn say(output: &Path, line: &str) {
    let _ = if choreo_model::atomic_file::is_standard_output(output) {
        writeln!(std::io::stderr(), "{line}")
    } else {
        writeln!(std::io::stdout(), "{line}")
    };
}

/// Refuses an output path that names the input file itself (`choreo dance song.wav -o
/// song.wav` would replace the song by the dance): the same file after resolving links and
/// relative paths. An output that does not exist yet is never the input.
pub fn refuse_overwriting_input(input: &Path, output: &Path) -> anyhow::Result<()> {
    let same = match (std::fs::canonicalize(input), std::fs::canonicalize(output)) {
        (Ok(a), Ok(b)) => a == b,
        _ => false,
    };
    if same {
        anyhow::bail!(
            "{}: the output is the input file; choose another output path",
            output.display()
        );
    }
    Ok(())
}

/// The glTF options of a command that writes motion (`-o dance.glb` / `-o dance.gltf`).
#[derive(clap::Args, Debug, Clone, Copy)]
pub struct GltfArgs {
    /// With a .glb or .gltf output: the skeleton and its animation alone, without the skinned
    /// body mesh.
    #[arg(long)]
    no_mesh: bool,
    /// With a .glb or .gltf output: glTF units (metres) per BVH unit, e.g. 0.01 for a BVH in
    /// centimetres; 1 keeps the BVH's units. Default: guessed from the figure's height (0.01
    /// for choreo's skeleton, in centimetres), and the guess printed.
    #[arg(long, value_name = "SCALE")]
    gltf_scale: Option<f64>,
}

impl GltfArgs {
    /// The options for `bvh`: --gltf-scale, or the scale of the unit its figure's height
    /// suggests (said on standard error; 1 when the figure has no height to go by).
    fn options(self, bvh: &Bvh) -> GltfOptions {
        let scale = self.gltf_scale.unwrap_or_else(|| {
            match choreo_model::gltf::guess_unit(&bvh.skeleton) {
                Some(guess) => {
                    eprintln!("{guess}; --gltf-scale overrides");
                    guess.scale()
                }
                None => {
                    eprintln!(
                        "glTF scale 1: the figure has no height to tell its unit by; \
                         --gltf-scale sets it"
                    );
                    1.0
                }
            }
        });
        GltfOptions {
            mesh: !self.no_mesh,
            scale,
        }
    }
}

/// Writes motion to `output` in the format its extension names: glTF for `.glb` and `.gltf`
/// (the skinned figure, see `choreo_model::gltf`), BVH for anything else (standard output
/// included). The one place where a command's motion output picks its format.
pub fn write_motion(
    output: &Path,
    bvh: &Bvh,
    bvh_options: &WriteOptions,
    gltf: GltfArgs,
) -> anyhow::Result<()> {
    if Format::from_path(output).is_some() {
        choreo_model::gltf::write_gltf(output, bvh, &gltf.options(bvh))?;
    } else {
        // The BVH writer's errors name the file.
        bvh.save(output, bvh_options)?;
    }
    Ok(())
}
