//! The built-in library directed (issue 24) on a synthetic click track: the root stays inside
//! every floor area from 1x1 m to 6x4 m in every frame, and three key poses taken from another
//! dance are met at their times (mean joint distance, world positions with the root aligned,
//! under a centimetre; the floor asks 5 cm).

use choreo_model::dance_metrics::PointMotion;
use choreo_model::rotations::{DQuat, DVec3};
use choreo_model::{Area, Choreographer, DanceOptions, Direction, KeyPose, Method, choreography};

const SR: u32 = 22_050;

/// Clicks every `period` seconds for `seconds`.
fn clicks(period: f64, seconds: f64) -> Vec<f32> {
    (0..(seconds * f64::from(SR)) as usize)
        .map(|n| {
            let since = (n as f64 / f64::from(SR)) % period;
            if since < 0.05 {
                ((-since / 0.01).exp() * (std::f64::consts::TAU * 1500.0 * since).sin()) as f32
            } else {
                0.0
            }
        })
        .collect()
}

fn library(model: &Choreographer) -> &choreography::Library {
    match model {
        Choreographer::Choreography(library) => library,
        Choreographer::Thesis(_) => unreachable!("the choreography generator was asked"),
    }
}

#[test]
fn the_built_in_library_keeps_inside_every_area() {
    let model = Choreographer::builtin(Method::Choreography).unwrap();
    let song = clicks(0.5, 40.0);
    for (width, depth) in [(1.0, 1.0), (2.0, 2.0), (3.0, 2.0), (6.0, 4.0)] {
        for seed in [0, 1] {
            let direction = Direction {
                area: Some(Area {
                    width: width * 100.0,
                    depth: depth * 100.0,
                }),
                ..Direction::default()
            };
            let options = DanceOptions {
                seed,
                ..DanceOptions::default()
            };
            let dance = model
                .dance_to_samples_directed(&song, SR, &options, &direction)
                .unwrap();
            let points = PointMotion::from_bvh(&dance.motion);
            let root = points.root();
            let start = points.position(0, root);
            let outside = (0..points.frames)
                .filter(|&f| {
                    let p = points.position(f, root);
                    (p.x - start.x).abs() > width * 50.0 || (p.z - start.z).abs() > depth * 50.0
                })
                .count();
            assert_eq!(outside, 0, "{width}x{depth} m, seed {seed}");
        }
    }
}

/// The points of `motion`'s frame `frame` relative to its root, turned to face +Z.
fn local_pose(motion: &PointMotion, frame: usize) -> Vec<DVec3> {
    let root = motion.position(frame, motion.root());
    let turn = DQuat::from_rotation_y(-motion.root_yaw[frame]);
    motion
        .frame(frame)
        .iter()
        .map(|p| turn * (*p - root))
        .collect()
}

#[test]
fn key_poses_of_another_dance_are_met_at_their_times() {
    let model = Choreographer::builtin(Method::Choreography).unwrap();
    let song = clicks(0.5, 30.0);
    let other = model
        .dance_to_samples(
            &song,
            SR,
            &DanceOptions {
                seed: 7,
                ..DanceOptions::default()
            },
        )
        .unwrap();
    let frames = [100, 300, 500];
    let times = [6.0, 14.0, 22.0];
    let keys: Vec<KeyPose> = frames
        .iter()
        .zip(times)
        .map(|(&frame, time_s)| KeyPose {
            time_s,
            rotations: choreography::pose_of_frame(library(&model), &other.motion, frame).unwrap(),
            position: None,
            heading: None,
        })
        .collect();
    let direction = Direction {
        keys,
        ..Direction::default()
    };
    let dance = model
        .dance_to_samples_directed(&song, SR, &DanceOptions::default(), &direction)
        .unwrap();
    let (made, source) = (
        PointMotion::from_bvh(&dance.motion),
        PointMotion::from_bvh(&other.motion),
    );
    let plain = PointMotion::from_bvh(
        &model
            .dance_to_samples(&song, SR, &DanceOptions::default())
            .unwrap()
            .motion,
    );
    let mut undirected = Vec::new();
    for (&frame, time) in frames.iter().zip(times) {
        let at = (time * made.fps).round() as usize;
        let distance = |m: &PointMotion| {
            let (a, b) = (local_pose(m, at), local_pose(&source, frame));
            a.iter().zip(&b).map(|(x, y)| x.distance(*y)).sum::<f64>() / a.len() as f64
        };
        assert!(distance(&made) < 1.0, "at {time} s: {} cm", distance(&made));
        undirected.push(distance(&plain));
    }
    // Without the keys the dance is elsewhere (on a click track two seeds' dances can share a
    // unit, so one key's pose may happen to be near): the keys did the work.
    let mean = undirected.iter().sum::<f64>() / undirected.len() as f64;
    assert!(
        mean > 5.0,
        "the undirected dance is already near the keys: {undirected:?}"
    );
}
