//! `choreo dance --area / --key / --keys` (issue 24) through the CLI: the root stays inside
//! the area, a key pose is met at its time (from `--key` and from a `--keys` file), and every
//! bad staging input fails with a message naming the option, writing nothing.

use bvh::Bvh;
use std::path::Path;
use std::process::{Command, Output};

const CHOREO: &str = env!("CARGO_BIN_EXE_choreo");

/// A click track at 120 bpm, 22.05 kHz mono.
fn write_clicks(path: &Path, seconds: f64) {
    const RATE: u32 = 22_050;
    let samples: Vec<i16> = (0..(seconds * f64::from(RATE)) as usize)
        .map(|n| {
            let since = (n as f64 / f64::from(RATE)) % 0.5;
            let value = if since < 0.06 {
                (-since / 0.012).exp() * (std::f64::consts::TAU * 1500.0 * since).sin()
            } else {
                0.0
            };
            (value * 20_000.0) as i16
        })
        .collect();
    test_support::write_wav_i16(path, RATE, 1, &samples);
}

fn choreo(args: &[&str]) -> Output {
    Command::new(CHOREO).args(args).output().unwrap()
}

fn ok(args: &[&str]) {
    let out = choreo(args);
    assert!(
        out.status.success(),
        "choreo {args:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
}

fn root_xz(bvh: &Bvh) -> Vec<[f64; 2]> {
    let world = bvh.world_positions();
    (0..world.frame_count)
        .map(|f| {
            let p = world.position(f, 0);
            [p.x, p.z]
        })
        .collect()
}

/// The local rotation of joint `joint` (a rotating joint's index) in `frame`.
fn rotation(bvh: &Bvh, frame: usize, joint: usize) -> [f32; 4] {
    bvh.quaternions().get(frame, joint)
}

fn same_rotation(a: [f32; 4], b: [f32; 4]) -> bool {
    let dot: f32 = a.iter().zip(&b).map(|(x, y)| x * y).sum();
    dot.abs() > 0.9999
}

#[test]
fn the_area_holds_the_root_and_keys_are_met() {
    let dir = tempfile::tempdir().unwrap();
    let song = dir.path().join("clicks.wav");
    write_clicks(&song, 12.0);
    let s = |p: &Path| p.to_str().unwrap().to_string();
    let free = dir.path().join("free.bvh");
    ok(&["dance", &s(&song), "-o", &s(&free), "--seed", "1"]);
    let boxed = dir.path().join("boxed.bvh");
    ok(&[
        "dance",
        &s(&song),
        "-o",
        &s(&boxed),
        "--seed",
        "1",
        "--area",
        "1x1",
    ]);
    let free_path = root_xz(&Bvh::from_path(&free).unwrap());
    let spread = free_path
        .iter()
        .map(|p| {
            (p[0] - free_path[0][0])
                .abs()
                .max((p[1] - free_path[0][1]).abs())
        })
        .fold(0.0, f64::max);
    assert!(spread > 50.0, "the free dance stays within {spread} cm");
    let path = root_xz(&Bvh::from_path(&boxed).unwrap());
    for p in &path {
        assert!((p[0] - path[0][0]).abs() <= 50.0 && (p[1] - path[0][1]).abs() <= 50.0);
    }
    // Keys: frame 40 of the free dance at 4 s (--key), frame 100 at 8 s (--keys file).
    let keys_file = dir.path().join("keys.toml");
    std::fs::write(
        &keys_file,
        "[[key]]\ntime = 8.0\npose = \"free.bvh\"\nframe = 100\n",
    )
    .unwrap();
    let keyed = dir.path().join("keyed.bvh");
    let key = format!("4={}:40", s(&free));
    ok(&[
        "dance",
        &s(&song),
        "-o",
        &s(&keyed),
        "--key",
        &key,
        "--keys",
        &s(&keys_file),
    ]);
    let (keyed, free) = (
        Bvh::from_path(&keyed).unwrap(),
        Bvh::from_path(&free).unwrap(),
    );
    let joints = keyed.skeleton.rotating_joints().len();
    for (time, frame) in [(4.0, 40), (8.0, 100)] {
        let at = (time * 26.0f64).round() as usize;
        for joint in 1..joints {
            assert!(
                same_rotation(rotation(&keyed, at, joint), rotation(&free, frame, joint)),
                "joint {joint} at {time} s"
            );
        }
    }
}

#[test]
fn bad_staging_fails_naming_the_option_and_writes_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let song = dir.path().join("clicks.wav");
    write_clicks(&song, 6.0);
    let s = |p: &Path| p.to_str().unwrap().to_string();
    let pose = dir.path().join("pose.bvh");
    ok(&["dance", &s(&song), "-o", &s(&pose)]);
    let other = dir.path().join("other.bvh");
    std::fs::write(
        &other,
        "HIERARCHY\nROOT Hips\n{\n  OFFSET 0 0 0\n  CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation\n  End Site\n  {\n    OFFSET 0 10 0\n  }\n}\nMOTION\nFrames: 1\nFrame Time: 0.04\n0 0 0 0 0 0\n",
    )
    .unwrap();
    let bad_toml = dir.path().join("bad.toml");
    std::fs::write(&bad_toml, "[[key]]\ntime = \"soon\"\npose = \"pose.bvh\"\n").unwrap();
    let out = dir.path().join("out.bvh");
    let cases: Vec<(Vec<String>, &str)> = vec![
        (
            vec!["--area".into(), "0.1x0.1".into()],
            "--area 0.1x0.1: a side of 0.1 m is smaller than one step",
        ),
        (vec!["--area".into(), "3by2".into()], "--area"),
        (
            vec!["--key".into(), format!("60={}", s(&pose))],
            "--key / --keys: a key at 60.00 s is past the song's end",
        ),
        (
            vec![
                "--key".into(),
                format!("2={}", s(&pose)),
                "--key".into(),
                format!("2.1={}:3", s(&pose)),
            ],
            "closer than one beat",
        ),
        (
            vec!["--key".into(), format!("2={}:99999", s(&pose))],
            "frame 99999 is past the file's end",
        ),
        (
            vec!["--key".into(), format!("2={}", s(&other))],
            "a key pose of another skeleton",
        ),
        (vec!["--key".into(), "2".into()], "--key"),
        (vec!["--keys".into(), s(&bad_toml)], "--keys"),
    ];
    for (extra, expected) in cases {
        let mut args = vec!["dance".to_string(), s(&song), "-o".into(), s(&out)];
        args.extend(extra.iter().cloned());
        let refs: Vec<&str> = args.iter().map(String::as_str).collect();
        let result = choreo(&refs);
        let stderr = String::from_utf8_lossy(&result.stderr);
        assert!(!result.status.success(), "{extra:?} succeeded");
        assert!(stderr.contains(expected), "{extra:?}: {stderr}");
        assert!(!out.exists(), "{extra:?} wrote {}", out.display());
    }
}
