//! `choreo retarget` and `choreo dance --skeleton`: a real dance (the shared Bandai-Namco
//! dance) and a generated one put on the Mixamo rig of the shared `misc/freebvh.bvh`, a joint
//! map for names the table does not know, and bad input that fails with one line and writes
//! nothing.
//!
//! The shared data comes from `$CHOREO_DATA` (default `../shared/data`); without it the
//! tests print "skipped", or fail under `CI=true`.

use bvh::Bvh;
use std::ffi::OsStr;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

const CHOREO: &str = env!("CARGO_BIN_EXE_choreo");
const DANCE: &str = "bvh/bandai-namco/dataset-1_dance-short_normal_001.bvh";
const MIXAMO: &str = "bvh/misc/freebvh.bvh";

fn choreo<I, S>(args: I) -> Output
where
    I: IntoIterator<Item = S>,
    S: AsRef<OsStr>,
{
    Command::new(CHOREO).args(args).output().unwrap()
}

/// Runs `choreo ARGS`, asserts that it succeeds, and returns its standard output and error.
fn ok<I, S>(args: I) -> (String, String)
where
    I: IntoIterator<Item = S>,
    S: AsRef<OsStr>,
{
    let args: Vec<_> = args.into_iter().map(|a| a.as_ref().to_owned()).collect();
    let output = choreo(&args);
    let (stdout, stderr) = (
        String::from_utf8_lossy(&output.stdout).into_owned(),
        String::from_utf8_lossy(&output.stderr).into_owned(),
    );
    assert!(
        output.status.success(),
        "choreo {args:?} failed:\n{stdout}{stderr}"
    );
    (stdout, stderr)
}

/// Runs `choreo ARGS`, asserts that it fails with one line, and returns that line.
fn fails<I, S>(args: I) -> String
where
    I: IntoIterator<Item = S>,
    S: AsRef<OsStr>,
{
    let args: Vec<_> = args.into_iter().map(|a| a.as_ref().to_owned()).collect();
    let output = choreo(&args);
    let stderr = String::from_utf8_lossy(&output.stderr).into_owned();
    assert!(!output.status.success(), "choreo {args:?} succeeded");
    assert_eq!(stderr.lines().count(), 1, "one line: {stderr}");
    stderr.trim_end().to_string()
}

fn shared(test: &str, relative: &str) -> Option<PathBuf> {
    test_support::shared_path(test, relative)
}

fn parse(path: &Path) -> Bvh {
    Bvh::from_path(path).unwrap_or_else(|error| panic!("{error}"))
}

#[test]
fn retarget_puts_a_real_dance_on_a_mixamo_rig_and_reports_the_pairs() {
    let (Some(dance), Some(rig)) = (
        shared("cli_retarget", DANCE),
        shared("cli_retarget", MIXAMO),
    ) else {
        return;
    };
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("on_mixamo.bvh");
    let (stdout, stderr) = ok([
        OsStr::new("retarget"),
        dance.as_os_str(),
        "--onto".as_ref(),
        rig.as_os_str(),
        "-o".as_ref(),
        out.as_os_str(),
        "--verbose".as_ref(),
    ]);
    assert!(
        stdout.starts_with(&format!("wrote {} (1901 frames; ", out.display())),
        "{stdout}"
    );
    assert!(
        stderr.contains("mixamorig:LeftUpLeg <- UpperLeg_L (left upper leg)"),
        "{stderr}"
    );
    assert!(
        stderr.contains("mixamorig:LeftHandIndex1"),
        "fingers at rest: {stderr}"
    );
    let written = parse(&out);
    let source = parse(&dance);
    assert_eq!(
        written.skeleton.joint_names(),
        parse(&rig).skeleton.joint_names()
    );
    assert_eq!(written.motion.frame_count(), source.motion.frame_count());
    assert!((written.motion.frame_time - source.motion.frame_time).abs() < 1e-9);
    // The dance moves: the left thigh's channels change.
    let thigh = written.skeleton.find("mixamorig:LeftUpLeg").unwrap();
    let start = written.skeleton.channel_starts()[thigh];
    let first = written.motion.frame(0)[start..start + 3].to_vec();
    assert!(
        written
            .motion
            .frames()
            .any(|f| (f[start] - first[0]).abs() > 10.0)
    );

    // -o .glb writes the retargeted figure as glTF (a binary GLB).
    let glb = dir.path().join("on_mixamo.glb");
    ok([
        OsStr::new("retarget"),
        dance.as_os_str(),
        "--onto".as_ref(),
        rig.as_os_str(),
        "-o".as_ref(),
        glb.as_os_str(),
    ]);
    let bytes = std::fs::read(&glb).unwrap();
    assert_eq!(&bytes[..4], b"glTF", "a GLB file");
    let document = gltf::Gltf::from_slice(&bytes).expect("a valid glTF");
    let names: Vec<String> = document
        .nodes()
        .filter_map(|node| node.name().map(str::to_string))
        .collect();
    assert!(
        names.iter().any(|n| n == "mixamorig:LeftUpLeg"),
        "{names:?}"
    );
}

/// The shared Mixamo rig with its left foot renamed to something no table knows.
fn renamed_rig(rig: &Path, dir: &Path) -> PathBuf {
    let text = std::fs::read_to_string(rig).unwrap();
    let renamed = text.replace("mixamorig:LeftFoot", "Custom_Pied_Gauche");
    assert_ne!(renamed, text);
    let path = dir.join("renamed.bvh");
    std::fs::write(&path, renamed).unwrap();
    path
}

#[test]
fn a_map_names_the_joints_the_table_does_not_know() {
    let (Some(dance), Some(rig)) = (
        shared("cli_retarget_map", DANCE),
        shared("cli_retarget_map", MIXAMO),
    ) else {
        return;
    };
    let dir = tempfile::tempdir().unwrap();
    let rig = renamed_rig(&rig, dir.path());
    let out = dir.path().join("out.bvh");
    let args = |extra: &[&OsStr]| {
        let mut args: Vec<&OsStr> = vec![
            "retarget".as_ref(),
            dance.as_os_str(),
            "--onto".as_ref(),
            rig.as_os_str(),
            "-o".as_ref(),
            out.as_os_str(),
        ];
        args.extend_from_slice(extra);
        args.into_iter().map(OsStr::to_owned).collect::<Vec<_>>()
    };
    let error = fails(args(&[]));
    assert!(
        error.starts_with(&format!(
            "error: retargeting {} onto {}: the target skeleton has no joint for left foot (",
            dance.display(),
            rig.display()
        )),
        "{error}"
    );
    assert!(!out.exists(), "nothing written");

    let map = dir.path().join("map.toml");
    std::fs::write(&map, "Custom_Pied_Gauche = \"Foot_L\"\n").unwrap();
    let (_, stderr) = ok(args(&["--map".as_ref(), map.as_os_str(), "-v".as_ref()]));
    assert!(
        stderr.contains("Custom_Pied_Gauche <- Foot_L (map)"),
        "{stderr}"
    );
    assert!(parse(&out).skeleton.find("Custom_Pied_Gauche").is_some());

    // A map naming a joint that does not exist: an error naming the map file, and the output
    // already there is left as it was.
    std::fs::write(&out, "keep").unwrap();
    std::fs::write(&map, "Custom_Pied_Gauche = \"Foot_Left\"\n").unwrap();
    let error = fails(args(&["--map".as_ref(), map.as_os_str()]));
    assert!(
        error.contains("the joint map names source joint \"Foot_Left\""),
        "{error}"
    );
    assert_eq!(std::fs::read_to_string(&out).unwrap(), "keep");
    std::fs::write(&map, "Custom_Pied_Gauche = [1]\n").unwrap();
    let error = fails(args(&["--map".as_ref(), map.as_os_str()]));
    assert!(
        error.starts_with(&format!("error: {}: the joint map maps", map.display())),
        "{error}"
    );
    assert_eq!(std::fs::read_to_string(&out).unwrap(), "keep");
}

#[test]
fn bad_skeletons_and_outputs_fail_with_one_line_and_write_nothing() {
    let Some(dance) = shared("cli_retarget_bad", DANCE) else {
        return;
    };
    let dir = tempfile::tempdir().unwrap();
    let legless = dir.path().join("legless.bvh");
    std::fs::write(
        &legless,
        "HIERARCHY\nROOT Hips\n{\n\tOFFSET 0 0 0\n\tCHANNELS 6 Xposition Yposition Zposition \
         Zrotation Xrotation Yrotation\n\tJOINT Spine\n\t{\n\t\tOFFSET 0 10 0\n\t\tCHANNELS 3 \
         Zrotation Xrotation Yrotation\n\t\tJOINT Head\n\t\t{\n\t\t\tOFFSET 0 40 0\n\t\t\t\
         CHANNELS 3 Zrotation Xrotation Yrotation\n\t\t\tEnd Site\n\t\t\t{\n\t\t\t\tOFFSET 0 10 \
         0\n\t\t\t}\n\t\t}\n\t}\n}\nMOTION\nFrames: 1\nFrame Time: 0.04\n0 0 0 0 0 0 0 0 0 0 0 0\n",
    )
    .unwrap();
    let out = dir.path().join("out.bvh");
    let error = fails([
        OsStr::new("retarget"),
        dance.as_os_str(),
        "--onto".as_ref(),
        legless.as_os_str(),
        "-o".as_ref(),
        out.as_os_str(),
    ]);
    assert!(
        error.ends_with(
            "the target skeleton has no joint for left upper leg, left lower leg, left foot, \
             right upper leg, right lower leg, right foot (the name table knows Mixamo, CMU, \
             Rigify, SMPL, Bandai-Namco and choreo names; name the joints with a map)"
        ),
        "{error}"
    );
    assert!(!out.exists());
    // A skeleton file that is not BVH names the file and line.
    let broken = dir.path().join("broken.bvh");
    std::fs::write(&broken, "HIERARCHY\nROOT Hips\n{\n\tCHANNELS 1 Xrot\n}\n").unwrap();
    let error = fails([
        OsStr::new("retarget"),
        dance.as_os_str(),
        "--onto".as_ref(),
        broken.as_os_str(),
        "-o".as_ref(),
        out.as_os_str(),
    ]);
    assert!(
        error.starts_with(&format!(
            "error: reading the skeleton {}: {}:4: ",
            broken.display(),
            broken.display()
        )),
        "{error}"
    );
    // The output may not be the dance or the rig.
    let error = fails([
        OsStr::new("retarget"),
        dance.as_os_str(),
        "--onto".as_ref(),
        legless.as_os_str(),
        "-o".as_ref(),
        legless.as_os_str(),
    ]);
    assert!(error.contains("the output is the input file"), "{error}");
    assert!(
        std::fs::read_to_string(&legless)
            .unwrap()
            .starts_with("HIERARCHY")
    );
}

/// A click track at 100 bpm, 8 s, 22.05 kHz mono.
fn write_clicks(path: &Path) {
    const RATE: u32 = 22_050;
    let beat = 0.6;
    let samples: Vec<i16> = (0..(8.0 * RATE as f64) as usize)
        .map(|n| {
            let since = (n as f64 / RATE as f64) % beat;
            let value = if since < 0.06 {
                (-since / 0.012).exp() * (2.0 * std::f64::consts::PI * 1500.0 * since).sin()
            } else {
                0.0
            };
            (value * 20_000.0) as i16
        })
        .collect();
    test_support::write_wav_i16(path, RATE, 1, &samples);
}

#[test]
fn dance_skeleton_dances_as_the_mixamo_rig() {
    let Some(rig) = shared("cli_dance_skeleton", MIXAMO) else {
        return;
    };
    let dir = tempfile::tempdir().unwrap();
    let song = dir.path().join("clicks.wav");
    write_clicks(&song);
    let plain = dir.path().join("plain.bvh");
    let out = dir.path().join("dance.bvh");
    ok([
        OsStr::new("dance"),
        song.as_os_str(),
        "-o".as_ref(),
        plain.as_os_str(),
    ]);
    let (stdout, stderr) = ok([
        OsStr::new("dance"),
        song.as_os_str(),
        "--skeleton".as_ref(),
        rig.as_os_str(),
        "-o".as_ref(),
        out.as_os_str(),
        "--verbose".as_ref(),
    ]);
    assert!(
        stdout.starts_with(&format!("wrote {}", out.display())),
        "{stdout}"
    );
    assert!(
        stderr.contains("mixamorig:LeftForeArm <- LeftForeArm (left forearm)"),
        "{stderr}"
    );
    let (written, plain) = (parse(&out), parse(&plain));
    assert_eq!(
        written.skeleton.joint_names(),
        parse(&rig).skeleton.joint_names()
    );
    assert_eq!(written.motion.frame_count(), plain.motion.frame_count());
    // The character travels as the dancer does, scaled by the leg ratio (within 5 %).
    let (ws, wt) = (plain.world_positions(), written.world_positions());
    let last = ws.frame_count - 1;
    let travel = |w: &bvh::WorldPositions| {
        let d = w.position(last, 0) - w.position(0, 0);
        d.x.hypot(d.z)
    };
    let leg = |b: &Bvh, up: &str, knee: &str, foot: &str| {
        let [a, k, f] = [up, knee, foot].map(|n| b.skeleton.find(n).unwrap());
        let w = b.world_positions();
        w.position(0, a).distance(w.position(0, k)) + w.position(0, k).distance(w.position(0, f))
    };
    let ratio = leg(
        &written,
        "mixamorig:LeftUpLeg",
        "mixamorig:LeftLeg",
        "mixamorig:LeftFoot",
    ) / leg(&plain, "LeftUpLeg", "LeftLeg", "LeftFoot");
    assert!(travel(&ws) > 5.0, "the dance travels {}", travel(&ws));
    let scaled = travel(&wt) / (travel(&ws) * ratio);
    assert!(
        (scaled - 1.0).abs() < 0.05,
        "travel x{scaled} of the leg-scaled dance's"
    );
    // --map without --skeleton is refused by the argument parser.
    let output = choreo([
        OsStr::new("dance"),
        song.as_os_str(),
        "-o".as_ref(),
        out.as_os_str(),
        "--map".as_ref(),
        "m.toml".as_ref(),
    ]);
    assert!(!output.status.success());
}
