//! `choreo bvh` on hostile files and options, run under a 3 GB address-space limit and a
//! timeout: each ends in a one-line error and exit status 1 (a refused file) or 2 (a refused
//! option), never a kill, a panic (101) or a temporary file left beside the output. Files at
//! the bounds still convert under the same limit.

use std::ffi::OsStr;
use std::path::Path;
use std::process::{Command, Output};

use test_support::cli::assert_clean_error;
use test_support::entries;

const CHOREO: &str = env!("CARGO_BIN_EXE_choreo");

/// Runs `choreo args` under `prlimit --as=3000000000` and `timeout 60`: a run that tried to
/// allocate gigabytes dies of the limit, one that ran on for minutes is stopped, and either
/// shows as a status other than 1 or 2.
fn choreo_bounded<S: AsRef<OsStr>>(args: &[S]) -> Output {
    Command::new("prlimit")
        .args(["--as=3000000000", "--", "timeout", "60", CHOREO])
        .args(args)
        .output()
        .expect("prlimit (util-linux) and timeout (coreutils) run the binary")
}

/// A chain of `depth` joints, each inside the previous one with 3 rotation channels, an End
/// Site at the tip and `frames` frames of zeros at 10 fps. Joint `k` starts on line `2 + 4 k`.
fn chain(depth: usize, frames: usize) -> String {
    let mut text = String::from("HIERARCHY\n");
    for index in 0..depth {
        let keyword = if index == 0 { "ROOT" } else { "JOINT" };
        text.push_str(&format!(
            "{keyword} j{index}\n{{\nOFFSET 0 1 0\nCHANNELS 3 Zrotation Xrotation Yrotation\n"
        ));
    }
    text.push_str("End Site\n{\nOFFSET 0 1 0\n}\n");
    text.push_str(&"}\n".repeat(depth));
    text.push_str(&format!("MOTION\nFrames: {frames}\nFrame Time: 0.1\n"));
    for _ in 0..frames {
        text.push_str(&vec!["0"; 3 * depth].join(" "));
        text.push('\n');
    }
    text
}

/// One root with 3 position channels and `frames` frames; `Frame Time:` is on line 13.
fn one_joint(frames: usize, frame_time: &str) -> String {
    let mut text = format!(
        "HIERARCHY\nROOT Hips\n{{\nOFFSET 0 0 0\nCHANNELS 3 Xposition Yposition Zposition\n\
         End Site\n{{\nOFFSET 0 1 0\n}}\n}}\nMOTION\nFrames: {frames}\nFrame Time: {frame_time}\n"
    );
    for frame in 0..frames {
        text.push_str(&format!("{frame} 0 0\n"));
    }
    text
}

/// Runs `choreo bvh convert input out.bvh extra...` on `text` in a fresh folder and checks
/// that it fails cleanly with `code`, naming `needles`, and leaves only the input there.
fn refused_conversion(text: &str, extra: &[&str], code: i32, needles: &[&str]) -> String {
    let dir = tempfile::tempdir().unwrap();
    let input = dir.path().join("in.bvh");
    std::fs::write(&input, text).unwrap();
    let output = dir.path().join("out.bvh");
    let mut args = vec![
        "bvh".as_ref(),
        "convert".as_ref(),
        input.as_os_str(),
        output.as_os_str(),
    ];
    args.extend(extra.iter().map(OsStr::new));
    let run = choreo_bounded(&args);
    let mut needles = needles.to_vec();
    let input_name = input.display().to_string();
    // A refused file is named in the message; a refused option is named instead.
    if code == 1 {
        needles.push(&input_name);
    }
    let stderr = assert_clean_error(&run, code, &needles);
    assert_eq!(entries(dir.path()), ["in.bvh"], "{stderr}");
    stderr
}

#[test]
fn a_chain_of_100_000_joints_is_refused_by_info_and_convert() {
    let dir = tempfile::tempdir().unwrap();
    let input = dir.path().join("chain.bvh");
    std::fs::write(&input, chain(100_000, 0)).unwrap();
    let input_name = input.display().to_string();
    let at_line = format!("{input_name}:1026: ");
    let needles = [
        at_line.as_str(),
        "joint \"j256\" is nested 257 joints deep",
        "limit of 256",
    ];

    let info = choreo_bounded(&["bvh".as_ref(), "info".as_ref(), input.as_os_str()]);
    let stderr = assert_clean_error(&info, 1, &needles);
    assert_eq!(stderr.trim_end().lines().count(), 1, "{stderr}");
    assert!(info.stdout.is_empty());

    let output = dir.path().join("out.bvh");
    let convert = choreo_bounded(&[
        "bvh".as_ref(),
        "convert".as_ref(),
        input.as_os_str(),
        output.as_os_str(),
    ]);
    assert_clean_error(&convert, 1, &needles);
    assert_eq!(entries(dir.path()), ["chain.bvh"]);
}

#[test]
fn fps_past_the_bounds_is_refused_before_the_file_is_read() {
    for fps in [
        "1e9", "1e6", "10000.5", "0.05", "0", "-30", "nan", "inf", "fast",
    ] {
        // `--fps=-30`: a value that starts with '-' must be joined to its option.
        let stderr = refused_conversion(
            &one_joint(10, "0.1"),
            &[&format!("--fps={fps}")],
            2,
            &[
                "--fps",
                "expected a number from 0.1 to 10000 frames per second",
            ],
        );
        assert!(stderr.contains(&format!("'{fps}'")), "{stderr}");
    }
}

#[test]
fn a_frame_time_of_1e308_is_refused_when_converting_to_30_fps() {
    refused_conversion(
        &one_joint(2, "1e308"),
        &["--fps", "30"],
        1,
        &[":13: frame time 1e308 s is out of range: expected 0.0001 to 10 seconds"],
    );
}

#[test]
fn a_frame_time_of_1e_minus_300_is_refused_by_convert_and_info() {
    let text = one_joint(2, "1e-300");
    refused_conversion(&text, &[], 1, &[":13: frame time 1e-300 s is out of range"]);

    let dir = tempfile::tempdir().unwrap();
    let input = dir.path().join("tiny.bvh");
    std::fs::write(&input, text).unwrap();
    let info = choreo_bounded(&["bvh".as_ref(), "info".as_ref(), input.as_os_str()]);
    let at_line = format!("{}:13: frame time 1e-300 s", input.display());
    assert_clean_error(&info, 1, &[&at_line]);
}

#[test]
fn precision_past_the_bound_is_refused_before_the_file_is_read() {
    for precision in ["65536", "16", "-1", "many"] {
        let stderr = refused_conversion(
            &one_joint(2, "0.1"),
            &[&format!("--precision={precision}")],
            2,
            &["--precision", "from 0 to 15"],
        );
        assert!(stderr.contains(&format!("'{precision}'")), "{stderr}");
    }
}

#[test]
fn a_resample_past_the_frame_limit_is_refused_without_writing() {
    // 101 frames of 10 s at 10 000 fps would be 10.1 million frames.
    refused_conversion(
        &one_joint(101, "10"),
        &["--fps", "10000"],
        1,
        &[
            "would make 10100000 frames of 3 channels",
            "10000000 frames",
        ],
    );
}

fn info_json(path: &Path) -> serde_json::Value {
    let info = choreo_bounded(&[
        "bvh".as_ref(),
        "info".as_ref(),
        "--json".as_ref(),
        path.as_os_str(),
    ]);
    assert!(
        info.status.success(),
        "{}",
        String::from_utf8_lossy(&info.stderr)
    );
    serde_json::from_slice(&info.stdout).unwrap()
}

#[test]
fn files_and_options_at_the_bounds_convert_under_the_same_limits() {
    let dir = tempfile::tempdir().unwrap();

    // The deepest chain allowed, written with the most decimals allowed.
    let deep = dir.path().join("deep.bvh");
    std::fs::write(&deep, chain(256, 2)).unwrap();
    let deep_out = dir.path().join("deep-out.bvh");
    let convert = choreo_bounded(&[
        "bvh".as_ref(),
        "convert".as_ref(),
        deep.as_os_str(),
        deep_out.as_os_str(),
        "--precision".as_ref(),
        "15".as_ref(),
    ]);
    assert!(
        convert.status.success(),
        "{}",
        String::from_utf8_lossy(&convert.stderr)
    );
    let json = info_json(&deep_out);
    assert_eq!(json["joints"].as_array().map(Vec::len), Some(256), "{json}");
    assert_eq!(json["joints"][255]["parent"], "j254", "{json}");
    assert_eq!(json["frames"], 2, "{json}");
    let text = std::fs::read_to_string(&deep_out).unwrap();
    assert!(
        text.contains("\nFrame Time: 0.1\n0.000000000000000 0.000000000000000 "),
        "{}",
        &text[text.len().saturating_sub(300)..]
    );

    // The highest frame rate allowed: 100 frames at 10 fps become 100 000 at 10 000 fps.
    let fast = dir.path().join("fast.bvh");
    std::fs::write(&fast, one_joint(100, "0.1")).unwrap();
    let fast_out = dir.path().join("fast-out.bvh");
    let convert = choreo_bounded(&[
        "bvh".as_ref(),
        "convert".as_ref(),
        fast.as_os_str(),
        fast_out.as_os_str(),
        "--fps".as_ref(),
        "10000".as_ref(),
    ]);
    assert!(
        convert.status.success(),
        "{}",
        String::from_utf8_lossy(&convert.stderr)
    );
    let json = info_json(&fast_out);
    assert_eq!(json["frames"], 100_000, "{json}");
    assert_eq!(json["frame_time"], 0.0001, "{json}");

    assert_eq!(
        entries(dir.path()),
        ["deep-out.bvh", "deep.bvh", "fast-out.bvh", "fast.bvh"]
    );
}
