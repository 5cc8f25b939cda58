//! The bounds of `bvh::limits`: a value past a bound gives its own error (kind, message and
//! line), never a panic, a deep recursion or a huge allocation; a value at the bound still
//! works.

use std::path::PathBuf;

use bvh::limits::{
    MAX_DEPTH, MAX_FPS, MAX_FRAME_TIME, MAX_JOINTS, MAX_PRECISION, MAX_RESAMPLED_FRAMES,
    MAX_RESAMPLED_VALUES, MIN_FPS, MIN_FRAME_TIME,
};
use bvh::rotations::{Axis, DVec3};
use bvh::{Bvh, BvhErrorKind, Channel, EditError, Joint, Motion, Skeleton, WriteOptions};

/// A chain of `depth` joints, each inside the previous one with 3 rotation channels, an End
/// Site at the tip, and `frames` frames of zeros. Joint `k` (`"j{k}"`) starts on line
/// `2 + 4 k`.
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

/// One root with 3 position channels; frame `i` holds `i 0 0`. `Frame Time:` is on line 13.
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

fn joint(name: String, parent: Option<usize>, channels: Vec<Channel>) -> Joint {
    Joint {
        name,
        parent,
        offset: DVec3::new(0.0, 1.0, 0.0),
        channels,
        end_site: None,
    }
}

/// A skeleton built in code (not parsed), without channels and frames.
fn built(joints: Vec<Joint>) -> Bvh {
    Bvh {
        skeleton: Skeleton { joints },
        motion: Motion {
            frame_time: 0.1,
            channels: 0,
            values: Vec::new(),
        },
    }
}

/// An empty folder of its own under the system's temporary folder.
fn scratch_dir(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("bvh-bounds-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

#[test]
fn a_chain_at_the_depth_limit_parses_and_round_trips_with_linear_indentation() {
    let bvh = Bvh::parse(&chain(MAX_DEPTH, 2)).unwrap();
    let joints = &bvh.skeleton.joints;
    assert_eq!(joints.len(), MAX_DEPTH);
    // The tip is MAX_DEPTH joints from the root, the root included.
    let mut depth = 1;
    let mut index = MAX_DEPTH - 1;
    while let Some(parent) = joints[index].parent {
        depth += 1;
        index = parent;
    }
    assert_eq!(depth, MAX_DEPTH);

    let written = bvh.to_bvh_string(&WriteOptions::default()).unwrap();
    assert_eq!(Bvh::parse(&written).unwrap(), bvh);
    // The deepest line is the End Site's OFFSET inside the tip: MAX_DEPTH + 1 tabs.
    let tabs = |line: &str| line.bytes().take_while(|&b| b == b'\t').count();
    assert_eq!(written.lines().map(tabs).max(), Some(MAX_DEPTH + 1));
    let deepest = written.lines().find(|line| tabs(line) == MAX_DEPTH + 1);
    assert_eq!(
        deepest.map(str::trim),
        Some("OFFSET 0.000000 1.000000 0.000000")
    );
}

#[test]
fn one_joint_past_the_depth_limit_is_refused_at_its_line() {
    let error = Bvh::parse(&chain(MAX_DEPTH + 1, 0)).unwrap_err();
    assert!(
        matches!(error.kind(), BvhErrorKind::TooDeep { joint, depth, limit }
            if joint == "j256" && *depth == MAX_DEPTH + 1 && *limit == MAX_DEPTH),
        "{error}"
    );
    assert_eq!(error.line(), Some(2 + 4 * MAX_DEPTH));
    assert_eq!(
        error.to_string(),
        "line 1026: joint \"j256\" is nested 257 joints deep, deeper than the limit of 256 \
         (real skeletons are under 30 deep)"
    );
}

#[test]
fn a_chain_of_100_000_joints_is_refused_naming_the_file_and_line() {
    let dir = scratch_dir("chain");
    let path = dir.join("chain.bvh");
    std::fs::write(&path, chain(100_000, 0)).unwrap();
    let error = Bvh::from_path(&path).unwrap_err();
    assert!(
        matches!(error.kind(), BvhErrorKind::TooDeep { depth: 257, .. }),
        "{error}"
    );
    assert_eq!(error.path(), Some(path.as_path()));
    assert_eq!(error.line(), Some(1026));
    assert!(
        error
            .to_string()
            .starts_with(&format!("{}:1026: joint \"j256\"", path.display())),
        "{error}"
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn the_writer_refuses_a_built_skeleton_deeper_than_the_limit() {
    let joints = |count: usize| -> Vec<Joint> {
        (0..count)
            .map(|index| joint(format!("j{index}"), index.checked_sub(1), Vec::new()))
            .collect()
    };
    let mut out = Vec::new();
    let error = built(joints(MAX_DEPTH + 1))
        .write(&mut out, &WriteOptions::default())
        .unwrap_err();
    assert!(
        matches!(error.kind(), BvhErrorKind::TooDeep { joint, depth: 257, limit: 256 }
            if joint == "j256"),
        "{error}"
    );
    assert_eq!(error.line(), None);
    assert!(out.is_empty(), "nothing is written before the checks");

    let at_limit = built(joints(MAX_DEPTH));
    let text = at_limit.to_bvh_string(&WriteOptions::default()).unwrap();
    assert_eq!(Bvh::parse(&text).unwrap(), at_limit);
}

/// A root with `children` joints directly under it. Child `k` (from 1) starts on line
/// `5 + 4 (k - 1)`.
fn flat(children: usize) -> String {
    let mut text = String::from("HIERARCHY\nROOT r\n{\nOFFSET 0 0 0\n");
    for child in 1..=children {
        text.push_str(&format!("JOINT c{child}\n{{\nOFFSET 0 1 0\n}}\n"));
    }
    text.push_str("}\nMOTION\nFrames: 0\nFrame Time: 0.1\n");
    text
}

#[test]
fn joints_past_the_count_limit_are_refused_at_their_line() {
    let at_limit = Bvh::parse(&flat(MAX_JOINTS - 1)).unwrap();
    assert_eq!(at_limit.skeleton.joints.len(), MAX_JOINTS);
    let written = at_limit.to_bvh_string(&WriteOptions::default()).unwrap();
    assert_eq!(Bvh::parse(&written).unwrap(), at_limit);

    let error = Bvh::parse(&flat(MAX_JOINTS)).unwrap_err();
    assert!(
        matches!(error.kind(), BvhErrorKind::TooManyJoints { joint, count, limit }
            if joint == "c10000" && *count == MAX_JOINTS + 1 && *limit == MAX_JOINTS),
        "{error}"
    );
    assert_eq!(error.line(), Some(5 + 4 * (MAX_JOINTS - 1)));
    assert_eq!(
        error.to_string(),
        "line 40001: joint \"c10000\" is joint number 10001, more than the limit of 10000 \
         joints per skeleton"
    );

    let mut too_many = at_limit.clone();
    too_many
        .skeleton
        .joints
        .push(joint("extra".into(), Some(0), Vec::new()));
    let error = too_many
        .to_bvh_string(&WriteOptions::default())
        .unwrap_err();
    assert!(
        matches!(error.kind(), BvhErrorKind::TooManyJoints { joint, count: 10001, .. }
            if joint == "extra"),
        "{error}"
    );
}

#[test]
fn frame_times_out_of_range_are_refused_at_their_line() {
    for word in ["1e308", "1e-300", "10.000001", "0.0000999", "86400"] {
        let error = Bvh::parse(&one_joint(2, word)).unwrap_err();
        let expected: f64 = word.parse().unwrap();
        assert!(
            matches!(error.kind(), BvhErrorKind::FrameTimeOutOfRange { frame_time, min, max }
                if *frame_time == expected && *min == MIN_FRAME_TIME && *max == MAX_FRAME_TIME),
            "{word}: {error}"
        );
        assert_eq!(error.line(), Some(13), "{word}");
    }
    assert_eq!(
        Bvh::parse(&one_joint(2, "1e308")).unwrap_err().to_string(),
        "line 13: frame time 1e308 s is out of range: expected 0.0001 to 10 seconds \
         (0.1 to 10000 frames per second)"
    );
    assert!(
        Bvh::parse(&one_joint(2, "1e-300"))
            .unwrap_err()
            .to_string()
            .starts_with("line 13: frame time 1e-300 s is out of range"),
    );
    // Zero and negative keep their own error.
    let error = Bvh::parse(&one_joint(2, "0")).unwrap_err();
    assert!(
        matches!(error.kind(), BvhErrorKind::InvalidFrameTime { .. }),
        "{error}"
    );
}

#[test]
fn frame_times_at_the_bounds_parse_and_write_back() {
    for (word, frame_time) in [("0.0001", MIN_FRAME_TIME), ("10", MAX_FRAME_TIME)] {
        let bvh = Bvh::parse(&one_joint(3, word)).unwrap();
        assert_eq!(bvh.motion.frame_time, frame_time);
        let written = bvh.to_bvh_string(&WriteOptions::default()).unwrap();
        assert_eq!(Bvh::parse(&written).unwrap(), bvh);
    }
}

#[test]
fn the_writer_refuses_a_frame_time_out_of_range() {
    let mut bvh = Bvh::parse(&one_joint(2, "0.1")).unwrap();
    for frame_time in [1e-5, 10.5, 1e300] {
        bvh.motion.frame_time = frame_time;
        let mut out = Vec::new();
        let error = bvh.write(&mut out, &WriteOptions::default()).unwrap_err();
        assert!(
            matches!(error.kind(), BvhErrorKind::FrameTimeOutOfRange { frame_time: found, .. }
                if *found == frame_time),
            "{error}"
        );
        assert_eq!(error.line(), None);
        assert!(out.is_empty());
    }
    bvh.motion.frame_time = 1e-5;
    assert_eq!(
        bvh.to_bvh_string(&WriteOptions::default())
            .unwrap_err()
            .to_string(),
        "frame time 0.00001 s is out of range: expected 0.0001 to 10 seconds \
         (0.1 to 10000 frames per second)"
    );
}

#[test]
fn frame_rates_out_of_range_are_refused() {
    let bvh = Bvh::parse(&one_joint(10, "0.1")).unwrap();
    for fps in [1e9, 1e6, 10_000.5, 0.09, 1e-300] {
        assert_eq!(
            bvh.resample(fps).unwrap_err(),
            EditError::FrameRateOutOfRange {
                fps,
                min: MIN_FPS,
                max: MAX_FPS
            },
            "{fps}"
        );
    }
    assert_eq!(
        bvh.resample(1e9).unwrap_err().to_string(),
        "frame rate 1000000000 is out of range: expected 0.1 to 10000 frames per second"
    );
    assert_eq!(
        bvh.resample(1e300).unwrap_err().to_string(),
        "frame rate 1e300 is out of range: expected 0.1 to 10000 frames per second"
    );
    for fps in [0.0, -30.0, f64::INFINITY] {
        assert!(
            matches!(bvh.resample(fps), Err(EditError::InvalidFrameRate { .. })),
            "{fps}"
        );
    }
}

#[test]
fn frame_rates_at_the_bounds_resample_and_write_back() {
    // 100 frames at 10 fps: 10 s.
    let bvh = Bvh::parse(&one_joint(100, "0.1")).unwrap();

    let fast = bvh.resample(MAX_FPS).unwrap();
    assert_eq!(fast.motion.frame_time, MIN_FRAME_TIME);
    assert_eq!(fast.motion.frame_count(), 100_000);
    // Output frame j shows source frame j / 1000, whose X is that number.
    assert_eq!(fast.motion.frame(1500), [1.5, 0.0, 0.0]);
    assert_eq!(fast.motion.frame(2000), [2.0, 0.0, 0.0]);
    let read_back = Bvh::parse(&fast.to_bvh_string(&WriteOptions::default()).unwrap()).unwrap();
    assert_eq!(read_back.motion.frame_time, MIN_FRAME_TIME);
    assert_eq!(read_back.motion.frame_count(), 100_000);
    // Six decimals: within half a millionth.
    let largest_difference = read_back
        .motion
        .values
        .iter()
        .zip(&fast.motion.values)
        .map(|(read, value)| (read - value).abs())
        .fold(0.0, f64::max);
    assert!(largest_difference <= 5e-7, "{largest_difference}");

    let slow = bvh.resample(MIN_FPS).unwrap();
    assert_eq!(slow.motion.frame_time, MAX_FRAME_TIME);
    assert_eq!(slow.motion.frame_count(), 1);
    assert_eq!(slow.motion.frame(0), [0.0, 0.0, 0.0]);
    let read_back = Bvh::parse(&slow.to_bvh_string(&WriteOptions::default()).unwrap()).unwrap();
    assert_eq!(read_back, slow);
}

#[test]
fn a_resample_past_the_frame_limit_is_refused_before_allocating() {
    // 101 frames of 10 s: 1010 s, which at 10 000 fps is 10.1 million frames.
    let long = Bvh::parse(&one_joint(101, "10")).unwrap();
    let error = long.resample(MAX_FPS).unwrap_err();
    assert_eq!(
        error,
        EditError::ResampleTooLarge {
            duration: 1010.0,
            fps: MAX_FPS,
            frames: 10_100_000,
            channels: 3,
            max_frames: MAX_RESAMPLED_FRAMES,
            max_values: MAX_RESAMPLED_VALUES,
        }
    );
    assert_eq!(
        error.to_string(),
        "resampling 1010 s of motion to 10000 fps would make 10100000 frames of 3 channels, \
         more than the limit of 10000000 frames or 268435456 values"
    );

    // 100 frames of 10 s make exactly the most frames allowed.
    let at_limit = Bvh::parse(&one_joint(100, "10")).unwrap();
    let resampled = at_limit.resample(MAX_FPS).unwrap();
    assert_eq!(resampled.motion.frame_count(), MAX_RESAMPLED_FRAMES);
    // Output frame j shows source frame j / 100 000.
    assert_eq!(resampled.motion.frame(300_000), [3.0, 0.0, 0.0]);
    assert!((resampled.motion.frame(150_000)[0] - 1.5).abs() < 1e-9);
}

#[test]
fn a_resample_past_the_value_limit_is_refused_before_allocating() {
    // 90 frames of 10 s at 10 000 fps: 9 million frames (within the frame limit) of 30
    // channels, 270 million values (past 2^28).
    let channels = 30;
    let mut bvh = built(vec![joint(
        "root".into(),
        None,
        vec![Channel::Position(Axis::X); channels],
    )]);
    bvh.motion = Motion {
        frame_time: 10.0,
        channels,
        values: vec![0.0; 90 * channels],
    };
    assert!(9_000_000 <= MAX_RESAMPLED_FRAMES && 9_000_000 * channels > MAX_RESAMPLED_VALUES);
    assert!(matches!(
        bvh.resample(MAX_FPS),
        Err(EditError::ResampleTooLarge {
            frames: 9_000_000,
            channels: 30,
            ..
        })
    ));
}

#[test]
fn precision_above_the_limit_is_refused_not_panicking() {
    let bvh = Bvh::parse(&one_joint(2, "0.1")).unwrap();
    for precision in [MAX_PRECISION + 1, 65_536, usize::MAX] {
        let mut out = Vec::new();
        let error = bvh
            .write(&mut out, &WriteOptions { precision })
            .unwrap_err();
        assert!(
            matches!(error.kind(), BvhErrorKind::PrecisionTooLarge { precision: found, limit }
                if *found == precision && *limit == MAX_PRECISION),
            "{error}"
        );
        assert!(out.is_empty());
        assert!(bvh.to_bvh_string(&WriteOptions { precision }).is_err());
    }
    assert_eq!(
        bvh.to_bvh_string(&WriteOptions { precision: 65_536 })
            .unwrap_err()
            .to_string(),
        "cannot write: precision 65536 is more than the limit of 15 decimals"
    );

    // Saving names the file and leaves nothing behind, neither the file nor a temporary one.
    let dir = scratch_dir("precision");
    let path = dir.join("out.bvh");
    let error = bvh
        .save(&path, &WriteOptions { precision: 65_536 })
        .unwrap_err();
    assert_eq!(error.path(), Some(path.as_path()));
    assert!(matches!(
        error.kind(),
        BvhErrorKind::PrecisionTooLarge { .. }
    ));
    assert_eq!(test_support::entries(&dir), Vec::<String>::new());
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn precision_at_the_limit_writes_every_value_as_std_formats_it() {
    let values = [5.1072e-06, -452.225, 93.984, 1.0 / 3.0, 0.0, -1e-16];
    let mut bvh = built(vec![joint(
        "root".into(),
        None,
        vec![Channel::Rotation(Axis::X); values.len()],
    )]);
    bvh.motion = Motion {
        frame_time: 0.1,
        channels: values.len(),
        values: values.to_vec(),
    };
    let text = bvh
        .to_bvh_string(&WriteOptions {
            precision: MAX_PRECISION,
        })
        .unwrap();
    let frame_line = text.lines().last().unwrap();
    let expected: Vec<String> = values.iter().map(|value| format!("{value:.15}")).collect();
    assert_eq!(frame_line, expected.join(" "));
    assert!(frame_line.starts_with("0.000005107200000 -452.225000000000023 "));
    let read_back = Bvh::parse(&text).unwrap();
    for (read, value) in read_back.motion.values.iter().zip(values) {
        // Half a unit of the 15th decimal, plus the rounding of reading it.
        assert!(
            (read - value).abs() <= 0.5e-15 * (1.0 + 1e-9),
            "{read} vs {value}"
        );
    }
}
