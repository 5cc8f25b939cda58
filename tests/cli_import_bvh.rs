//! `choreo dataset import bvh`: a folder of BVH + song pairs of any skeleton becomes a data set
//! on the choreography library's skeleton, which `choreo train` learns from and `choreo dance
//! --model` dances with; bad input fails naming the file and writes nothing.
//!
//! The round trip on the real data imports four Dance-with-Melody sequences of
//! `$CHOREO_DATA/dance-with-melody` (default `/work/shared/data`), puts them on the Mixamo rig
//! of `$CHOREO_DATA/bvh/misc/freebvh.bvh` with `choreo retarget`, and imports them back;
//! without the data it prints "skipped", or fails under `CI=true`.

use bvh::Bvh;
use bvh::rotations::DVec3;
use dataset::{Manifest, Split};
use std::ffi::OsStr;
use std::path::{Path, PathBuf};
use std::process::Output;

use test_support::cli::{run as run_choreo, run_ok};

const CHOREO: &str = env!("CARGO_BIN_EXE_choreo");
const MIXAMO: &str = "bvh/misc/freebvh.bvh";
/// The four sequences of the round trip: one of each style, short ones.
const SEQUENCES: [&str; 4] = ["DANCE_C_2", "DANCE_R_2", "DANCE_T_5", "DANCE_W_1"];

/// `choreo dataset import bvh SRC DST`.
fn import(src: &Path, dst: &Path) -> Output {
    run_choreo(
        CHOREO,
        [
            "dataset".as_ref(),
            "import".as_ref(),
            "bvh".as_ref(),
            src.as_os_str(),
            dst.as_os_str(),
        ],
    )
}

/// The library's skeleton: the built-in model's (its snapshot's skeleton.bvh is the hierarchy
/// alone).
fn library_skeleton() -> bvh::Skeleton {
    let path =
        Path::new(env!("CARGO_MANIFEST_DIR")).join("models/builtin/snapshots/builtin/skeleton.bvh");
    let text = std::fs::read_to_string(path).unwrap();
    Bvh::parse(&format!("{text}MOTION\nFrames: 0\nFrame Time: 0.04\n"))
        .unwrap()
        .skeleton
}

/// A click track (100 bpm) of `seconds`, 22.05 kHz mono.
fn write_clicks(path: &Path, seconds: f64) {
    const RATE: u32 = 22_050;
    let samples: Vec<i16> = (0..(seconds * RATE as f64) as usize)
        .map(|n| {
            let since = (n as f64 / RATE as f64) % 0.6;
            if since < 0.05 {
                ((-since / 0.01).exp() * (since * 9000.0).sin() * 20_000.0) as i16
            } else {
                0
            }
        })
        .collect();
    test_support::write_wav_i16(path, RATE, 1, &samples);
}

/// A small body in another naming scheme (CMU-like, metres, 30 fps, XYZ order) that walks and
/// swings its legs: hips, spine, head, two legs.
fn write_body(path: &Path, frames: usize) {
    let mut text = String::from(
        "HIERARCHY\nROOT Hips\n{\n OFFSET 0 0 0\n CHANNELS 6 Xposition Yposition Zposition Xrotation Yrotation Zrotation\n JOINT Spine\n {\n  OFFSET 0 0.1 0\n  CHANNELS 3 Xrotation Yrotation Zrotation\n  JOINT Head\n  {\n   OFFSET 0 0.5 0\n   CHANNELS 3 Xrotation Yrotation Zrotation\n   End Site\n   {\n    OFFSET 0 0.2 0\n   }\n  }\n }\n",
    );
    for (side, x) in [("Left", 0.1), ("Right", -0.1)] {
        text.push_str(&format!(
            " JOINT {side}UpLeg\n {{\n  OFFSET {x} 0 0\n  CHANNELS 3 Xrotation Yrotation Zrotation\n  JOINT {side}Leg\n  {{\n   OFFSET 0 -0.45 0\n   CHANNELS 3 Xrotation Yrotation Zrotation\n   JOINT {side}Foot\n   {{\n    OFFSET 0 -0.45 0\n    CHANNELS 3 Xrotation Yrotation Zrotation\n    End Site\n    {{\n     OFFSET 0 -0.05 0.15\n    }}\n   }}\n  }}\n }}\n"
        ));
    }
    text.push_str(&format!(
        "}}\nMOTION\nFrames: {frames}\nFrame Time: {}\n",
        1.0 / 30.0
    ));
    for f in 0..frames {
        let swing = (f as f64 * 0.2).sin() * 25.0;
        text.push_str(&format!(
            "0 0.95 {:.4} 0 0 0 {:.3} 0 0 0 0 0 {:.3} 0 0 {:.3} 0 0 0 0 0 {:.3} 0 0 {:.3} 0 0 0 0 0\n",
            f as f64 * 0.01,
            swing * 0.1,
            swing,
            swing.abs() * 0.5,
            -swing,
            swing.abs() * 0.5,
        ));
    }
    std::fs::write(path, text).unwrap();
}

/// The joints of [`write_body`] under names no scheme of the retargeter's table uses (French
/// words), so that only a `--map` pairs them: (the body's name, the other name).
const FRENCH: [(&str, &str); 9] = [
    ("Hips", "bassin"),
    ("Spine", "dos"),
    ("Head", "tete"),
    ("LeftUpLeg", "cuisse_g"),
    ("LeftLeg", "jambe_g"),
    ("LeftFoot", "pied_g"),
    ("RightUpLeg", "cuisse_d"),
    ("RightLeg", "jambe_d"),
    ("RightFoot", "pied_d"),
];

/// [`write_body`] with its joints renamed by [`FRENCH`].
fn write_french_body(path: &Path, frames: usize) {
    write_body(path, frames);
    let mut text = std::fs::read_to_string(path).unwrap();
    for (name, french) in FRENCH {
        for keyword in ["ROOT", "JOINT"] {
            text = text.replace(
                &format!("{keyword} {name}\n"),
                &format!("{keyword} {french}\n"),
            );
        }
    }
    std::fs::write(path, text).unwrap();
}

/// A BVH of hips and a spine only: no legs for the retargeter.
fn write_legless(path: &Path) {
    std::fs::write(
        path,
        "HIERARCHY\nROOT Hips\n{\n OFFSET 0 0 0\n CHANNELS 6 Xposition Yposition Zposition \
         Zrotation Xrotation Yrotation\n JOINT Spine\n {\n  OFFSET 0 10 0\n  CHANNELS 3 \
         Zrotation Xrotation Yrotation\n  End Site\n  {\n   OFFSET 0 10 0\n  }\n }\n}\n\
         MOTION\nFrames: 2\nFrame Time: 0.04\n0 90 0 0 0 0 0 0 0\n0 90 1 0 5 0 0 5 0\n",
    )
    .unwrap();
}

/// Files in `dir` (none if it does not exist).
fn files_in(dir: &Path) -> Vec<PathBuf> {
    std::fs::read_dir(dir)
        .map(|entries| entries.map(|e| e.unwrap().path()).collect())
        .unwrap_or_default()
}

#[test]
fn a_folder_of_another_skeleton_imports_onto_the_library_skeleton_at_25_fps() {
    let dir = tempfile::tempdir().unwrap();
    let src = dir.path().join("pairs");
    std::fs::create_dir(&src).unwrap();
    write_body(&src.join("walk.bvh"), 90);
    write_clicks(&src.join("walk.wav"), 5.0);
    std::fs::write(
        src.join("walk.toml"),
        "style = \"walk\"\noffset_s = 1.5\nsplit = \"val\"\n",
    )
    .unwrap();
    write_body(&src.join("stroll.bvh"), 60);
    write_clicks(&src.join("stroll.wav"), 3.0);
    // Not into the source folder, whose BVH files it would replace.
    let before = std::fs::read(src.join("walk.bvh")).unwrap();
    let output = import(&src, &src.join("."));
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert!(!output.status.success());
    assert!(
        stderr.contains("a destination other than the source folder"),
        "{stderr}"
    );
    assert_eq!(std::fs::read(src.join("walk.bvh")).unwrap(), before);
    assert!(!src.join("dataset.toml").exists());

    let dst = dir.path().join("data");
    let output = import(&src, &dst);
    let stdout = String::from_utf8_lossy(&output.stdout);
    assert!(
        output.status.success(),
        "{stdout}{}",
        String::from_utf8_lossy(&output.stderr)
    );
    assert!(stdout.contains("imported 2 pairs"), "{stdout}");
    let manifest = Manifest::read(&dst.join("dataset.toml")).unwrap();
    let names: Vec<_> = manifest.pairs.iter().map(|p| p.motion.clone()).collect();
    assert_eq!(names, [PathBuf::from("stroll.bvh"), "walk.bvh".into()]);
    assert_eq!(manifest.pairs[1].audio_offset_s, 1.5);
    assert_eq!(manifest.pairs[1].split, Some(Split::Val));
    assert_eq!(manifest.pairs[0].split, Some(Split::Train));
    assert_eq!(manifest.pairs[0].audio_offset_s, 0.0);
    assert!(manifest.pairs[1].audio.is_absolute());
    let library = library_skeleton();
    let walk = Bvh::from_path(dst.join("walk.bvh")).unwrap();
    assert_eq!(walk.skeleton, library);
    // 90 frames at 30 fps are 3 s: 75 frames at 25 fps.
    assert_eq!(walk.motion.frame_count(), 75);
    assert!((walk.motion.frame_time - 0.04).abs() < 1e-9);
    // It walks forward: 0.89 m in metres is (scaled by the legs' ratio) tens of centimetres.
    let world = walk.world_positions();
    let travel = world.position(74, 0) - world.position(0, 0);
    assert!(travel.z > 30.0 && travel.x.abs() < 5.0, "{travel}");
}

#[test]
fn fps_map_and_skeleton_options_choose_the_rate_the_names_and_the_target() {
    let dir = tempfile::tempdir().unwrap();
    let src = dir.path().join("pairs");
    std::fs::create_dir(&src).unwrap();
    write_french_body(&src.join("marche.bvh"), 90);
    write_clicks(&src.join("marche.wav"), 4.0);
    let rig = dir.path().join("rig.bvh");
    write_body(&rig, 1);
    let map = dir.path().join("map.toml");
    let pairs: String = FRENCH
        .iter()
        .map(|(name, french)| format!("{name} = \"{french}\"\n"))
        .collect();
    std::fs::write(&map, &pairs).unwrap();
    let run = |dst: &Path, extra: &[&OsStr]| {
        let mut args: Vec<&OsStr> = ["dataset", "import", "bvh"].map(OsStr::new).to_vec();
        args.extend([src.as_os_str(), dst.as_os_str()]);
        args.extend(extra);
        run_choreo(CHOREO, args)
    };
    let fps = ["--fps", "50"].map(OsStr::new);
    let onto = [OsStr::new("--skeleton"), rig.as_os_str()];
    let with_map = [OsStr::new("--map"), map.as_os_str()];

    // Without the map nothing names the legs.
    let dst = dir.path().join("unmapped");
    let output = run(&dst, &[&fps[..], &onto[..]].concat());
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert!(!output.status.success());
    assert!(stderr.contains("marche.bvh"), "{stderr}");
    assert!(stderr.contains("has no joint for"), "{stderr}");
    assert!(files_in(&dst).is_empty());

    let dst = dir.path().join("data");
    let output = run(&dst, &[&fps[..], &onto[..], &with_map[..]].concat());
    let stdout = String::from_utf8_lossy(&output.stdout);
    assert!(
        output.status.success(),
        "{stdout}{}",
        String::from_utf8_lossy(&output.stderr)
    );
    assert!(stdout.contains("at 50 fps"), "{stdout}");
    let source = Bvh::from_path(src.join("marche.bvh")).unwrap();
    let result = Bvh::from_path(dst.join("marche.bvh")).unwrap();
    assert_eq!(result.skeleton, Bvh::from_path(&rig).unwrap().skeleton);
    // 90 frames at 30 fps are 3 s: 150 frames at 50 fps.
    assert_eq!(result.motion.frame_count(), 150);
    assert!((result.motion.frame_time - 0.02).abs() < 1e-9);
    // Every mapped leg bone points where its source bone points, at the frame times the two
    // rates share (source frame 3k is result frame 5k).
    let (from, to) = (source.world_positions(), result.world_positions());
    for (a, b) in [("LeftUpLeg", "LeftLeg"), ("RightLeg", "RightFoot")] {
        let french = |name: &str| FRENCH.iter().find(|(n, _)| *n == name).unwrap().1;
        let [sa, sb] = [a, b].map(|j| source.skeleton.find(french(j)).unwrap());
        let [ta, tb] = [a, b].map(|j| result.skeleton.find(j).unwrap());
        for k in 0..30 {
            let angle = direction(&from, 3 * k, sa, sb)
                .angle_between(direction(&to, 5 * k, ta, tb))
                .to_degrees();
            assert!(
                angle < 2.0,
                "{a}-{b} at source frame {}: {angle:.2} deg",
                3 * k
            );
        }
    }

    // A map naming a joint the target (the rig) lacks, a missing skeleton file and the
    // bvh-only options with the other source fail naming what is wrong, and write nothing.
    std::fs::write(&map, format!("{pairs}Neck = \"cou\"\n")).unwrap();
    let dst = dir.path().join("bad-map");
    let output = run(&dst, &[&onto[..], &with_map[..]].concat());
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert!(!output.status.success());
    assert!(
        stderr.contains("names target joint \"Neck\", which the target skeleton does not have"),
        "{stderr}"
    );
    assert!(files_in(&dst).is_empty());
    let missing = dir.path().join("no-such-rig.bvh");
    let output = run(&dst, &[OsStr::new("--skeleton"), missing.as_os_str()]);
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert!(!output.status.success());
    assert!(stderr.contains("no-such-rig.bvh"), "{stderr}");
    assert!(files_in(&dst).is_empty());
    let output = run_choreo(
        CHOREO,
        [
            "dataset".as_ref(),
            "import".as_ref(),
            "dance-with-melody".as_ref(),
            src.as_os_str(),
            dst.as_os_str(),
            "--fps".as_ref(),
            "30".as_ref(),
        ],
    );
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert!(!output.status.success());
    assert!(
        stderr.contains("--fps is for `choreo dataset import bvh` only"),
        "{stderr}"
    );
    assert!(files_in(&dst).is_empty());
}

#[test]
fn bad_pairs_fail_naming_the_file_and_write_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let check = |name: &str, setup: &dyn Fn(&Path), want: &[&str]| {
        let src = dir.path().join(name);
        std::fs::create_dir(&src).unwrap();
        setup(&src);
        let dst = dir.path().join(format!("{name}-out"));
        let output = import(&src, &dst);
        let stderr = String::from_utf8_lossy(&output.stderr);
        assert!(!output.status.success(), "{name}: succeeded");
        for want in want {
            assert!(stderr.contains(want), "{name}: {stderr}");
        }
        assert!(
            files_in(&dst).is_empty(),
            "{name}: wrote {:?}",
            files_in(&dst)
        );
    };
    let good = |src: &Path| {
        write_body(&src.join("good.bvh"), 30);
        write_clicks(&src.join("good.wav"), 2.0);
    };
    check("empty", &|_| {}, &["no sequences or pairs found"]);
    check(
        "no-song",
        &|src| {
            good(src);
            write_body(&src.join("lonely.bvh"), 30);
        },
        &["lonely.bvh", "a song beside the BVH"],
    );
    check(
        "bad-song",
        &|src| {
            good(src);
            write_body(&src.join("noise.bvh"), 30);
            std::fs::write(src.join("noise.wav"), b"RIFF not really a wave file").unwrap();
        },
        &["noise.wav"],
    );
    check(
        "bad-bvh",
        &|src| {
            good(src);
            std::fs::write(
                src.join("broken.bvh"),
                "HIERARCHY\nROOT Hips\n{\n OFFSET 0 0\n",
            )
            .unwrap();
            write_clicks(&src.join("broken.wav"), 2.0);
        },
        &["broken.bvh"],
    );
    check(
        "legless",
        &|src| {
            good(src);
            write_legless(&src.join("legless.bvh"));
            write_clicks(&src.join("legless.wav"), 2.0);
        },
        &["legless.bvh", "the source skeleton has no joint for", "leg"],
    );
    check(
        "unknown-key",
        &|src| {
            good(src);
            std::fs::write(src.join("good.toml"), "style = \"waltz\"\ntempo = 120\n").unwrap();
        },
        &["good.toml", "unknown field `tempo`"],
    );
    check(
        "bad-offset",
        &|src| {
            good(src);
            std::fs::write(src.join("good.toml"), "offset_s = -2.0\n").unwrap();
        },
        &["good.toml", "0 s or more"],
    );
    check(
        "offset-past-the-song",
        &|src| {
            good(src);
            std::fs::write(src.join("good.toml"), "offset_s = 9.0\n").unwrap();
        },
        &["good.toml", "within the song"],
    );
    check(
        "bad-split",
        &|src| {
            good(src);
            std::fs::write(src.join("good.toml"), "split = \"dev\"\n").unwrap();
        },
        &["good.toml", "line 1"],
    );
}

/// The world direction of the bone from joint `a` to joint `b` of `bvh` in `frame`.
fn direction(world: &bvh::WorldPositions, frame: usize, a: usize, b: usize) -> DVec3 {
    (world.position(frame, b) - world.position(frame, a)).normalize()
}

#[test]
fn dances_put_on_a_mixamo_rig_import_back_train_a_library_and_dance() {
    let test = "dances_put_on_a_mixamo_rig_import_back_train_a_library_and_dance";
    let (Some(shared), Some(rig)) = (
        test_support::shared_path(test, "dance-with-melody"),
        test_support::shared_path(test, MIXAMO),
    ) else {
        return;
    };
    let dir = tempfile::tempdir().unwrap();
    // Four sequences imported as choreo's own data.
    let four = dir.path().join("four");
    std::fs::create_dir(&four).unwrap();
    for name in SEQUENCES {
        std::os::unix::fs::symlink(shared.join(name), four.join(name)).unwrap();
    }
    let original = dir.path().join("original");
    run_ok(
        CHOREO,
        [
            "dataset".as_ref(),
            "import".as_ref(),
            "dance-with-melody".as_ref(),
            four.as_os_str(),
            original.as_os_str(),
        ],
    );
    let manifest = Manifest::read(&original.join("dataset.toml")).unwrap();

    // Put on the Mixamo rig, written as NAME.bvh + NAME.mp3 + NAME.toml.
    let pairs = dir.path().join("mixamo");
    std::fs::create_dir(&pairs).unwrap();
    for pair in &manifest.pairs {
        let name = pair.motion.file_stem().unwrap().to_str().unwrap();
        run_ok(
            CHOREO,
            [
                "retarget".as_ref(),
                original.join(&pair.motion).as_os_str(),
                "--onto".as_ref(),
                rig.as_os_str(),
                "-o".as_ref(),
                pairs.join(format!("{name}.bvh")).as_os_str(),
            ],
        );
        std::os::unix::fs::symlink(&pair.audio, pairs.join(format!("{name}.mp3"))).unwrap();
        let split = if name == "DANCE_W_1" { "val" } else { "train" };
        std::fs::write(
            pairs.join(format!("{name}.toml")),
            format!(
                "style = \"{}\"\noffset_s = {}\nsplit = \"{split}\"\n",
                &name[6..7],
                pair.audio_offset_s
            ),
        )
        .unwrap();
    }
    assert!(
        Bvh::from_path(pairs.join("DANCE_C_2.bvh"))
            .unwrap()
            .skeleton
            .find("mixamorig:LeftUpLeg")
            .is_some()
    );

    let imported = dir.path().join("imported");
    let stdout = run_ok(
        CHOREO,
        [
            "dataset".as_ref(),
            "import".as_ref(),
            "bvh".as_ref(),
            pairs.as_os_str(),
            imported.as_os_str(),
        ],
    );
    assert!(stdout.contains("imported 4 pairs"), "{stdout}");
    let back = Manifest::read(&imported.join("dataset.toml")).unwrap();
    assert_eq!(back.pairs.len(), 4);
    let library = library_skeleton();
    let limbs = [
        ("LeftUpLeg", "LeftLeg"),
        ("LeftLeg", "LeftFoot"),
        ("RightUpLeg", "RightLeg"),
        ("RightLeg", "RightFoot"),
        ("LeftArm", "LeftForeArm"),
        ("LeftForeArm", "LeftHand"),
        ("RightArm", "RightForeArm"),
        ("RightForeArm", "RightHand"),
        ("Hips", "Spine"),
        ("Spine", "Neck"),
    ];
    for (pair, again) in manifest.pairs.iter().zip(&back.pairs) {
        assert_eq!(pair.motion, again.motion);
        // The manifest names the pair's song (here a link to the original).
        assert_eq!(
            again.audio.canonicalize().unwrap(),
            pair.audio.canonicalize().unwrap()
        );
        assert!(again.audio.is_absolute() && again.audio.starts_with(&pairs));
        assert!((pair.audio_offset_s - again.audio_offset_s).abs() < 1e-9);
        let name = pair.motion.to_str().unwrap();
        let want = if name == "DANCE_W_1.bvh" {
            Split::Val
        } else {
            Split::Train
        };
        assert_eq!(again.split, Some(want), "{name}");
        let source = Bvh::from_path(original.join(&pair.motion)).unwrap();
        let result = Bvh::from_path(imported.join(&again.motion)).unwrap();
        assert_eq!(result.skeleton, library, "{name}");
        // The four sequences' own skeleton (their mean bone lengths) is not the library's.
        assert_ne!(source.skeleton, library, "{name}");
        assert_eq!(
            result.motion.frame_count(),
            source.motion.frame_count(),
            "{name}"
        );
        let (from, to) = (source.world_positions(), result.world_positions());
        for (a, b) in limbs {
            let [sa, sb] = [a, b].map(|j| source.skeleton.find(j).unwrap());
            let [ta, tb] = [a, b].map(|j| result.skeleton.find(j).unwrap());
            let frames = source.motion.frame_count();
            let mean = (0..frames)
                .map(|f| {
                    direction(&from, f, sa, sb)
                        .angle_between(direction(&to, f, ta, tb))
                        .to_degrees()
                })
                .sum::<f64>()
                / frames as f64;
            eprintln!("{name} {a}-{b}: mean {mean:.2} deg");
            assert!(
                mean < 2.0,
                "{name} {a}-{b}: {mean:.2} degrees off on average"
            );
        }
    }

    // `choreo train` builds a library from the import, and `choreo dance --model` dances.
    let model = dir.path().join("model");
    let stdout = run_ok(
        CHOREO,
        [
            "train".as_ref(),
            imported.as_os_str(),
            "-o".as_ref(),
            model.as_os_str(),
        ],
    );
    assert!(stdout.contains("units"), "{stdout}");
    assert!(model.join("choreography/library.json").is_file());
    let song = dir.path().join("clicks.wav");
    write_clicks(&song, 8.0);
    let out = dir.path().join("dance.bvh");
    run_ok(
        CHOREO,
        [
            "dance".as_ref(),
            song.as_os_str(),
            "--model".as_ref(),
            model.as_os_str(),
            "-o".as_ref(),
            out.as_os_str(),
        ],
    );
    let dance = Bvh::from_path(&out).unwrap();
    assert_eq!(dance.skeleton.joint_names(), library.joint_names());
    assert!(dance.motion.frame_count() > 100);
}
