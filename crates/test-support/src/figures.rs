//! Synthetic dancing figures in world positions (feature `figures`), for the metrics and
//! evaluation tests: the Dance-with-Melody skeleton, a figure that bounces on given beats, an
//! irregular one, a Bandai-Namco take of the shared data, and the reference Python of the
//! metrics (`tests/python/` of the package whose test runs it).

use metrics::PointMotion;
use metrics::rotations::DVec3;
use metrics::table::{EvalRow, EvalSong};
use std::path::Path;
use std::process::Command;

/// Runs `tests/python/<script>` (of the package under test) with the Python of `CHOREO_PYTHON` on `input` (written to a
/// temporary JSON file) and returns the JSON it writes; `None` (skipped) without the Python.
pub fn run_python(script: &str, input: &serde_json::Value) -> Option<serde_json::Value> {
    let Some(python) = std::env::var_os("CHOREO_PYTHON") else {
        crate::skip(
            "the reference Python",
            "CHOREO_PYTHON is not set (a python with numpy and scipy, see requirements-dev.txt)",
        );
        return None;
    };
    let dir = tempfile::tempdir().expect("a temporary folder");
    let input_path = dir.path().join("input.json");
    let output_path = dir.path().join("output.json");
    std::fs::write(&input_path, serde_json::to_vec(input).unwrap()).unwrap();
    // Cargo runs a test in its package's folder (see `workspace_root` for why not a path
    // baked in at compile time).
    let script = std::env::current_dir()
        .expect("a current directory")
        .join("tests/python")
        .join(script);
    let status = Command::new(&python)
        .arg(&script)
        .arg(&input_path)
        .arg(&output_path)
        .status()
        .expect("CHOREO_PYTHON runs");
    assert!(status.success(), "{} failed: {status}", script.display());
    let text = std::fs::read(&output_path).expect("the script wrote its output");
    Some(serde_json::from_slice(&text).expect("JSON output"))
}

/// A motion as the nested list `[frame][point][xyz]` for the Python scripts.
pub fn positions_json(motion: &PointMotion) -> serde_json::Value {
    (0..motion.frames)
        .map(|f| {
            motion
                .frame(f)
                .iter()
                .map(|p| vec![p.x, p.y, p.z])
                .collect::<Vec<_>>()
        })
        .collect::<Vec<_>>()
        .into()
}

/// A JSON array of numbers as `Vec<f64>`.
pub fn floats(value: &serde_json::Value) -> Vec<f64> {
    value
        .as_array()
        .expect("an array")
        .iter()
        .map(|v| v.as_f64().expect("a number"))
        .collect()
}

/// The points of the Dance-with-Melody skeleton (17 joints, then 5 end sites), their parents
/// and rest positions (cm, Y up, facing +Z, the figure's left at +X).
pub fn dwm_skeleton() -> (Vec<String>, Vec<Option<usize>>, Vec<DVec3>) {
    let rows: [(&str, Option<usize>, [f64; 3]); 22] = [
        ("Hips", None, [0.0, 95.0, 0.0]),
        ("Spine", Some(0), [0.0, 111.0, 0.0]),
        ("Neck", Some(1), [0.0, 148.0, 0.0]),
        ("RightShoulder", Some(1), [0.0, 148.0, 0.0]),
        ("RightArm", Some(3), [-18.0, 146.0, 0.0]),
        ("RightForeArm", Some(4), [-20.0, 118.0, 2.0]),
        ("RightHand", Some(5), [-22.0, 92.0, 6.0]),
        ("LeftShoulder", Some(1), [0.0, 148.0, 0.0]),
        ("LeftArm", Some(7), [18.0, 146.0, 0.0]),
        ("LeftForeArm", Some(8), [20.0, 118.0, 2.0]),
        ("LeftHand", Some(9), [22.0, 92.0, 6.0]),
        ("RightUpLeg", Some(0), [-9.0, 92.0, 0.0]),
        ("RightLeg", Some(11), [-9.0, 50.0, 1.0]),
        ("RightFoot", Some(12), [-9.0, 8.0, 0.0]),
        ("LeftUpLeg", Some(0), [9.0, 92.0, 0.0]),
        ("LeftLeg", Some(14), [9.0, 50.0, 1.0]),
        ("LeftFoot", Some(15), [9.0, 8.0, 0.0]),
        ("Neck_end", Some(2), [0.0, 170.0, 2.0]),
        ("RightHand_end", Some(6), [-22.0, 84.0, 8.0]),
        ("LeftHand_end", Some(10), [22.0, 84.0, 8.0]),
        ("RightFoot_end", Some(13), [-9.0, 1.0, 16.0]),
        ("LeftFoot_end", Some(16), [9.0, 1.0, 16.0]),
    ];
    (
        rows.iter().map(|r| r.0.to_string()).collect(),
        rows.iter().map(|r| r.1).collect(),
        rows.iter().map(|r| DVec3::from_array(r.2)).collect(),
    )
}

/// Beat phase at time `t` for increasing beat times: `k + (t - b_k) / (b_{k+1} - b_k)`,
/// extrapolated with the first / last interval outside.
pub fn beat_phase(beats: &[f64], t: f64) -> f64 {
    let k = beats.partition_point(|&b| b <= t).clamp(1, beats.len() - 1) - 1;
    k as f64 + (t - beats[k]) / (beats[k + 1] - beats[k])
}

/// A Dance-with-Melody figure that rolls once per beat: the upper body (spine and above, not
/// the hips, so that [`PointMotion::pose_only`] changes nothing) goes round a vertical circle
/// of 5 cm radius (in the Y-Z plane) at angle `2 pi phase - sin(2 pi phase)`, so its speed is
/// `(1 - cos(2 pi phase))` times a constant: smooth, with one minimum (0, on the beat) per
/// beat. The hands swing twice as far; hips, legs and feet stay.
pub fn bouncing_figure(fps: f64, frames: usize, beats: &[f64]) -> PointMotion {
    use std::f64::consts::TAU;
    let (names, parents, rest) = dwm_skeleton();
    let mut positions = Vec::with_capacity(frames * rest.len());
    for f in 0..frames {
        let t = f as f64 / fps;
        let phase = beat_phase(beats, t);
        let angle = TAU * phase - (TAU * phase).sin();
        let roll = DVec3::new(0.0, 5.0 * (1.0 - angle.cos()), 5.0 * angle.sin());
        for (name, p) in names.iter().zip(&rest) {
            let weight = if name.contains("Foot") || name.contains("Leg") || name == "Hips" {
                0.0
            } else if name.contains("Hand") {
                2.0
            } else {
                1.0
            };
            positions.push(*p + weight * roll);
        }
    }
    PointMotion {
        fps,
        names,
        parents,
        frames,
        positions,
        root_yaw: vec![0.0; frames],
    }
}

/// A deterministic pseudo-random number in `[0, 1)`: the workspace's one generator
/// (`random::SplitMix64`, whose state is `state`) stepped once.
pub fn random(state: &mut u64) -> f64 {
    *state = state.wrapping_add(random::GOLDEN_GAMMA);
    random::unit(random::mix(*state))
}

/// A Dance-with-Melody figure that moves irregularly: every point follows its rest position
/// plus a sum of three sines of random frequency (0.2-3 Hz), amplitude and phase per axis,
/// and the whole figure travels and turns slowly. Seeded, so every run is the same.
pub fn irregular_figure(fps: f64, frames: usize, seed: u64) -> PointMotion {
    let (names, parents, rest) = dwm_skeleton();
    let mut state = seed.max(1);
    let waves: Vec<[(f64, f64, f64); 9]> = rest
        .iter()
        .map(|_| {
            std::array::from_fn(|_| {
                let freq = 0.2 + 2.8 * random(&mut state);
                let amp = 1.0 + 8.0 * random(&mut state);
                let phase = std::f64::consts::TAU * random(&mut state);
                (freq, amp, phase)
            })
        })
        .collect();
    let mut positions = Vec::with_capacity(frames * rest.len());
    for f in 0..frames {
        let t = f as f64 / fps;
        let travel = DVec3::new(30.0 * (0.1 * t).sin(), 0.0, 20.0 * (0.07 * t).cos());
        for (p, w) in rest.iter().zip(&waves) {
            let axis = |a: usize| {
                (0..3)
                    .map(|k| {
                        let (freq, amp, phase) = w[3 * a + k];
                        amp * (std::f64::consts::TAU * freq * t + phase).sin()
                    })
                    .sum::<f64>()
            };
            positions.push(*p + travel + DVec3::new(axis(0), axis(1), axis(2)));
        }
    }
    PointMotion {
        fps,
        names,
        parents,
        frames,
        positions,
        root_yaw: (0..frames).map(|f| 0.3 * f as f64 / fps).collect(),
    }
}

/// A Bandai-Namco take of the shared data (`$CHOREO_DATA/bvh/bandai-namco/NAME`), or `None`
/// (skipped; a failure in CI) without the data.
///
/// Every joint of these files has position channels that repeat its offset: Blender's
/// reading (channels replace the offset) gives a 170 cm figure, three.js's (offset plus
/// channels, what `world_positions` does) one twice as large. Zeroing those offsets makes the
/// two agree.
pub fn bandai_namco(name: &str) -> Option<metrics::PointMotion> {
    let path = crate::shared_path(
        &format!("the Bandai-Namco take {name}"),
        Path::new("bvh/bandai-namco").join(name),
    )?;
    let mut bvh = bvh::Bvh::from_path(&path).expect("a readable BVH file");
    for joint in &mut bvh.skeleton.joints {
        if joint
            .channels
            .iter()
            .any(|c| matches!(c, bvh::Channel::Position(_)))
        {
            joint.offset = metrics::rotations::DVec3::ZERO;
        }
    }
    Some(metrics::PointMotion::from_bvh(&bvh))
}

/// The frame rate of the evaluation table's synthetic songs ([`songs`]).
pub const FPS: f64 = 25.0;

/// Beats at a constant `bpm` from 0 over `seconds`.
pub fn click(bpm: f64, seconds: f64) -> Vec<f64> {
    let period = 60.0 / bpm;
    (0..)
        .map(|k| k as f64 * period)
        .take_while(|t| *t <= seconds)
        .collect()
}

/// Three 20 s songs of two styles: two bouncing figures that follow their own beats, and an
/// irregular one.
pub fn songs() -> Vec<EvalSong> {
    let frames = 500;
    let seconds = frames as f64 / FPS;
    let song = |name: &str, style: &str, bpm: f64, real: Option<PointMotion>| {
        let beats = click(bpm, seconds);
        let real = real.unwrap_or_else(|| bouncing_figure(FPS, frames, &beats));
        EvalSong {
            name: name.into(),
            style: style.into(),
            music_beats: beats,
            real,
        }
    };
    vec![
        song("waltz 1", "waltz", 86.0, None),
        song("cha-cha 1", "cha-cha", 123.0, None),
        song(
            "cha-cha 2",
            "cha-cha",
            110.0,
            Some(irregular_figure(FPS, frames, 7)),
        ),
    ]
}

/// The reference set: the songs' real dances and three more irregular dances.
pub fn reference(songs: &[EvalSong]) -> Vec<PointMotion> {
    songs
        .iter()
        .map(|s| s.real.clone())
        .chain((11..14).map(|seed| irregular_figure(FPS, 500, seed)))
        .collect()
}

/// A still figure: the first frame of `motion` held for all its frames.
pub fn still(motion: &PointMotion) -> PointMotion {
    let first = motion.frame(0).to_vec();
    PointMotion {
        positions: first.repeat(motion.frames),
        root_yaw: vec![0.0; motion.frames],
        ..motion.clone()
    }
}

/// A row of the evaluation table named `name` with one motion per song.
pub fn row(name: &str, motions: Vec<Option<PointMotion>>) -> EvalRow {
    EvalRow {
        name: name.into(),
        motions,
        ..EvalRow::default()
    }
}
