//! One module per top-level subcommand.

pub mod audio;
pub mod bvh;
pub mod dataset;
pub mod model;
pub mod render;

use std::path::Path;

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
