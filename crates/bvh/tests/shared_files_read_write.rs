//! Every shared BVH file (`$CHOREO_DATA/bvh`) parses to what a naive reader sees in it, and
//! writing then parsing gives the same file back.

use test_support::bvh_files as shared_files;

use bvh::rotations::{Axis, EulerOrder};
use bvh::{Bvh, Channel, WriteOptions};
use std::path::Path;

/// What a deliberately naive reader (split lines into words, `str::parse` every number) finds
/// in a BVH file: an independent check of the real parser.
struct NaiveReading {
    names: Vec<String>,
    channels: usize,
    frames: usize,
    frame_time: f64,
    values: Vec<f64>,
}

fn read_naively(text: &str) -> NaiveReading {
    let mut lines = text.lines();
    let mut names = Vec::new();
    let mut channels = 0;
    for line in lines.by_ref() {
        let words: Vec<&str> = line.split_whitespace().collect();
        match words.first().copied() {
            Some("ROOT" | "JOINT") => names.push(words[1..].join(" ")),
            Some("CHANNELS") => channels += words[1].parse::<usize>().unwrap(),
            Some("MOTION") => break,
            _ => {}
        }
    }
    let frames_line = lines.next().unwrap();
    let frames = frames_line
        .split_whitespace()
        .nth(1)
        .unwrap()
        .parse()
        .unwrap();
    let time_line = lines.next().unwrap();
    let frame_time = time_line
        .split_whitespace()
        .nth(2)
        .unwrap()
        .parse()
        .unwrap();
    let values = lines
        .flat_map(str::split_whitespace)
        .map(|word| word.parse::<f64>().unwrap())
        .collect();
    NaiveReading {
        names,
        channels,
        frames,
        frame_time,
        values,
    }
}

fn file_name(path: &Path) -> &str {
    path.file_name().unwrap().to_str().unwrap()
}

#[test]
fn every_shared_file_parses_to_what_a_naive_reader_sees() {
    let files = shared_files::all_bvh_files();
    for path in &files {
        let bvh = Bvh::from_path(path).unwrap_or_else(|error| panic!("{error}"));
        let naive = read_naively(&std::fs::read_to_string(path).unwrap());
        let name = file_name(path);
        assert_eq!(bvh.skeleton.joint_names(), naive.names, "{name}");
        assert_eq!(bvh.skeleton.channel_count(), naive.channels, "{name}");
        assert_eq!(bvh.motion.channels, naive.channels, "{name}");
        assert_eq!(bvh.motion.frame_count(), naive.frames, "{name}");
        assert_eq!(bvh.motion.frame_time, naive.frame_time, "{name}");
        // Both are correctly rounded conversions of the same text: bit-identical.
        assert!(bvh.motion.values == naive.values, "{name}: values differ");
    }
    if !files.is_empty() {
        assert_eq!(files.len(), 21, "the shared data README lists 21 BVH files");
    }
}

/// The flavours the data README describes, checked one by one.
#[test]
fn shared_files_have_the_flavours_the_readme_describes() {
    let Some(dir) = shared_files::bvh_dir() else {
        return;
    };
    let read = |relative: &str| {
        Bvh::from_path(dir.join(relative)).unwrap_or_else(|error| panic!("{error}"))
    };
    let rotation_order = |bvh: &Bvh, joint: usize| bvh.skeleton.joints[joint].rotation_order();

    let dance = read("bandai-namco/dataset-1_dance-short_normal_001.bvh");
    assert_eq!(dance.motion.frame_count(), 1901);
    assert_eq!(dance.motion.frame_time, 0.0333333);
    let six_channels_zxy: Vec<Channel> = [Axis::X, Axis::Y, Axis::Z]
        .map(Channel::Position)
        .into_iter()
        .chain([Axis::Z, Axis::X, Axis::Y].map(Channel::Rotation))
        .collect();
    assert!(
        dance
            .skeleton
            .joints
            .iter()
            .all(|joint| joint.channels == six_channels_zxy)
    );

    let cmu = read("misc/cmu_01_01.bvh");
    assert_eq!(cmu.motion.frame_time, 0.0083333);
    assert!((cmu.motion.fps() - 120.0).abs() < 0.01);
    assert_eq!(rotation_order(&cmu, 0), Some(EulerOrder::ZYX));

    let walk = read("misc/AV_8Walk_Meredith_HVHA_Rep1.bvh");
    assert_eq!(rotation_order(&walk, 0), Some(EulerOrder::XYZ));
    assert_eq!(walk.skeleton.joints[1].channels.len(), 3);

    let free = read("misc/freebvh.bvh");
    assert_eq!(free.skeleton.joints[0].name, "mixamorig:Hips");
    assert_eq!(
        free.skeleton.joints[1].offset.to_array(),
        [0.0, 9.9235, -1.2273]
    );

    let mocapbank = read("misc/mocapbank.bvh");
    assert_eq!(mocapbank.motion.frame_count(), 455);
    assert_eq!(mocapbank.skeleton.joints[1].name, "Chest");
}

/// `written` read back has the same hierarchy and every value within `tolerance`.
fn assert_same_file(original: &Bvh, written: &Bvh, tolerance: f64, name: &str) {
    let (a, b) = (&original.skeleton.joints, &written.skeleton.joints);
    assert_eq!(a.len(), b.len(), "{name}");
    for (a, b) in a.iter().zip(b) {
        assert_eq!(a.name, b.name, "{name}");
        assert_eq!(a.parent, b.parent, "{name}: {}", a.name);
        assert_eq!(a.channels, b.channels, "{name}: {}", a.name);
        assert!(
            a.offset.abs_diff_eq(b.offset, tolerance),
            "{name}: {}",
            a.name
        );
        match (a.end_site, b.end_site) {
            (None, None) => {}
            (Some(x), Some(y)) => assert!(x.abs_diff_eq(y, tolerance), "{name}: {}", a.name),
            _ => panic!("{name}: {} gained or lost its End Site", a.name),
        }
    }
    assert_eq!(
        original.motion.frame_time, written.motion.frame_time,
        "{name}"
    );
    assert_eq!(original.motion.channels, written.motion.channels, "{name}");
    assert_eq!(
        original.motion.values.len(),
        written.motion.values.len(),
        "{name}"
    );
    let worst = original
        .motion
        .values
        .iter()
        .zip(&written.motion.values)
        .map(|(a, b)| (a - b).abs())
        .fold(0.0, f64::max);
    assert!(worst <= tolerance, "{name}: a value moved by {worst}");
}

#[test]
fn writing_then_parsing_gives_every_shared_file_back() {
    for path in shared_files::all_bvh_files() {
        let original = Bvh::from_path(&path).unwrap();
        let text = original.to_bvh_string(&WriteOptions::default()).unwrap();
        assert!(text.starts_with("HIERARCHY\nROOT "));
        let written = Bvh::parse(&text).unwrap_or_else(|error| panic!("{error}"));
        // 6 decimals: at most half a unit in the 6th decimal, well inside the 1e-4 asked for.
        assert_same_file(&original, &written, 5.0000001e-7, file_name(&path));
    }
}

#[test]
fn precision_sets_the_decimals_written() {
    let Some(path) = shared_files::all_bvh_files().into_iter().next() else {
        return;
    };
    let original = Bvh::from_path(&path).unwrap();
    let text = original
        .to_bvh_string(&WriteOptions { precision: 2 })
        .unwrap();
    let first_frame = text.lines().find(|line| line.starts_with("Frame Time:"));
    assert!(first_frame.is_some());
    let motion_line = text.lines().last().unwrap();
    assert!(
        motion_line
            .split(' ')
            .all(|word| word.split_once('.').unwrap().1.len() == 2),
        "{motion_line}"
    );
    let written = Bvh::parse(&text).unwrap();
    assert_same_file(&original, &written, 0.0050000001, file_name(&path));
}

#[test]
fn save_replaces_the_file_and_leaves_no_temporary_file() {
    let files = shared_files::all_bvh_files();
    let Some(path) = files.iter().find(|path| file_name(path) == "mocapbank.bvh") else {
        return;
    };
    let original = Bvh::from_path(path).unwrap();
    let directory = std::env::temp_dir().join(format!("bvh-save-{}", std::process::id()));
    std::fs::create_dir_all(&directory).unwrap();
    let target = directory.join("out.bvh");
    std::fs::write(&target, "old contents").unwrap();
    original.save(&target, &WriteOptions::default()).unwrap();

    let saved = Bvh::from_path(&target).unwrap();
    assert_same_file(&original, &saved, 5.0000001e-7, "mocapbank.bvh saved");
    let left: Vec<_> = std::fs::read_dir(&directory)
        .unwrap()
        .map(|entry| entry.unwrap().file_name())
        .collect();
    assert_eq!(left, ["out.bvh"]);

    // Saving into a folder that does not exist fails and names the path.
    let nowhere = directory.join("missing").join("out.bvh");
    let error = original
        .save(&nowhere, &WriteOptions::default())
        .unwrap_err();
    assert_eq!(error.path(), Some(nowhere.as_path()));
    std::fs::remove_dir_all(&directory).unwrap();
}
