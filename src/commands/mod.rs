//! One module per top-level subcommand.

pub mod audio;
pub mod bvh;
pub mod dataset;
pub mod model;
pub mod render;
pub mod retarget;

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
