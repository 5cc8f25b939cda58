//! Floor areas and key poses (issue 24) on a synthetic library whose dancers walk straight
//! ahead at 30 cm/s nodding on the beats: left alone, a dance travels 30 cm a second, so an
//! area is only kept by the generator; a key pose (a head bent sideways, which no training
//! frame has) is only met if the residual is blended in.

use bvh::Bvh;
use choreography::{
    Area, ChoreographyError, DanceOptions, Direction, GraphOptions, KeyPose, Library, TrainingPair,
    analyse_song, dance, dance_directed, pose_of_frame,
};
use metrics::PointMotion;
use rotations::{DQuat, DVec3};
use test_support::walkers::{Click, SAMPLE_RATE as SR, nodding_walk};

fn clicks(period: f64, seconds: f64) -> Vec<f32> {
    test_support::walkers::clicks(period, seconds, Click::Alternating)
}

/// The walker of `synthetic.rs` with the head's rotation given per frame (degrees, Z X Y).
fn walker(period: f64, seconds: f64, head: impl Fn(f64) -> [f64; 3]) -> Bvh {
    nodding_walk(period, seconds, 40.0, 30.0, head)
}

fn library() -> Library {
    let pairs: Vec<TrainingPair> = [("slow", 0.6), ("fast", 0.5)]
        .iter()
        .map(|&(name, period)| TrainingPair {
            name: name.into(),
            motion: walker(period, 40.0, |_| [0.0; 3]),
            samples: clicks(period, 40.0),
            sample_rate: SR,
            style: None,
        })
        .collect();
    Library::train(&pairs, &GraphOptions::default(), 2, &mut |_, _| {}).unwrap()
}

fn roots(motion: &Bvh) -> Vec<[f64; 2]> {
    let points = PointMotion::from_bvh(motion);
    let root = points.root();
    (0..points.frames)
        .map(|f| {
            let p = points.position(f, root);
            [p.x, p.z]
        })
        .collect()
}

#[test]
fn the_root_stays_inside_the_area_in_every_frame_and_moves_smoothly() {
    let library = library();
    let song = analyse_song(&clicks(0.55, 30.0), SR, true).unwrap();
    let plain = roots(
        &dance(&library, &song, &DanceOptions::default())
            .unwrap()
            .motion,
    );
    let travel =
        (plain[plain.len() - 1][0] - plain[0][0]).hypot(plain[plain.len() - 1][1] - plain[0][1]);
    assert!(travel > 500.0, "the undirected dance travels {travel} cm");
    for (width, depth) in [(100.0, 100.0), (300.0, 200.0)] {
        let direction = Direction {
            area: Some(Area { width, depth }),
            ..Direction::default()
        };
        let made = dance_directed(&library, &song, &DanceOptions::default(), &direction).unwrap();
        let path = roots(&made.motion);
        let start = path[0];
        for (f, p) in path.iter().enumerate() {
            assert!(
                (p[0] - start[0]).abs() <= width / 2.0 && (p[1] - start[1]).abs() <= depth / 2.0,
                "{width}x{depth}: frame {f} at {p:?}, start {start:?}"
            );
        }
        // No jump: the root never moves faster than the undirected dance's fastest step.
        let fastest = |path: &[[f64; 2]]| {
            path.windows(2)
                .map(|w| (w[1][0] - w[0][0]).hypot(w[1][1] - w[0][1]))
                .fold(0.0, f64::max)
        };
        assert!(fastest(&path) <= fastest(&plain) + 1e-6);
    }
}

/// The head's local rotation in frame `frame` of `motion`.
fn head(motion: &Bvh, frame: usize) -> DQuat {
    let [x, y, z, w] = motion.quaternions().get(frame, 1);
    DQuat::from_xyzw(x.into(), y.into(), z.into(), w.into())
}

#[test]
fn a_key_pose_is_met_at_its_time_and_reached_smoothly() {
    let library = library();
    let song = analyse_song(&clicks(0.55, 20.0), SR, true).unwrap();
    // A pose no training frame has: the head bent 30 degrees sideways.
    let source = walker(0.5, 1.0, |_| [30.0, 0.0, 0.0]);
    let rotations = pose_of_frame(&library, &source, 3).unwrap();
    let key = |time_s| KeyPose {
        time_s,
        rotations: rotations.clone(),
        position: None,
        heading: None,
    };
    let direction = Direction {
        keys: vec![key(6.0), key(12.0)],
        ..Direction::default()
    };
    let made = dance_directed(&library, &song, &DanceOptions::default(), &direction).unwrap();
    let wanted = head(&source, 3);
    let fps = made.motion.motion.fps();
    for time in [6.0, 12.0] {
        let frame = (time * fps).round() as usize;
        let angle = head(&made.motion, frame).angle_between(wanted);
        assert!(
            angle < 1e-3,
            "at {time} s the head is {angle} rad off the key"
        );
        // Half a second before, the pose is on its way: bent sideways, but not yet all the way.
        let before = head(&made.motion, frame - (0.5 * fps) as usize);
        let bend = before.to_euler(glam::EulerRot::ZXY).0;
        assert!(
            bend.to_degrees() > 5.0 && bend.to_degrees() < 29.0,
            "{}",
            bend.to_degrees()
        );
        // Two seconds away, the key has no influence: the head is upright sideways.
        let far = head(&made.motion, frame + (2.0 * fps) as usize);
        assert!(far.to_euler(glam::EulerRot::ZXY).0.abs() < 0.02);
    }
}

/// Which way the root faces in frame `frame` of `motion` (radians about the up axis, 0
/// facing +z, as a key's `heading`), from the root's rotation channels: where its +z goes.
fn facing(motion: &Bvh, frame: usize) -> f64 {
    let [x, y, z, w] = motion.quaternions().get(frame, 0);
    let forward = DQuat::from_xyzw(x.into(), y.into(), z.into(), w.into()) * DVec3::Z;
    forward.x.atan2(forward.z)
}

/// The largest distance any point of `motion` moves from one frame to the next.
fn largest_step(motion: &Bvh) -> f64 {
    let points = PointMotion::from_bvh(motion);
    (1..points.frames)
        .flat_map(|f| {
            let points = &points;
            (0..points.point_count())
                .map(move |p| points.position(f, p).distance(points.position(f - 1, p)))
        })
        .fold(0.0, f64::max)
}

#[test]
fn a_key_position_and_heading_are_met_at_its_time_and_reached_smoothly() {
    let library = library();
    let song = analyse_song(&clicks(0.55, 20.0), SR, true).unwrap();
    let rotations = pose_of_frame(&library, &walker(0.5, 1.0, |_| [0.0; 3]), 3).unwrap();
    let keyed = |position, heading| {
        let direction = Direction {
            keys: vec![KeyPose {
                time_s: 8.0,
                rotations: rotations.clone(),
                position,
                heading,
            }],
            ..Direction::default()
        };
        dance_directed(&library, &song, &DanceOptions::default(), &direction)
            .unwrap()
            .motion
    };
    // The same key without position and heading: the same units (the search weighs only the
    // pose), so what differs below is what position and heading do.
    let posed = keyed(None, None);
    let fps = posed.motion.fps();
    let frame = (8.0 * fps).round() as usize;
    let from_start =
        |path: &[[f64; 2]], f: usize| [path[f][0] - path[0][0], path[f][1] - path[0][1]];
    let there = from_start(&roots(&posed), frame);
    // Somewhere the walker would not be (beside and behind its path), facing 60 degrees left.
    let asked = [there[0] + OFFSET_CM[0], there[1] + OFFSET_CM[1]];
    let heading = 60.0f64.to_radians();
    assert!(facing(&posed, frame).abs() < 0.05, "the walker faces +z");
    let made = keyed(Some(asked), Some(heading));
    let path = roots(&made);
    let got = from_start(&path, frame);
    let miss = (got[0] - asked[0]).hypot(got[1] - asked[1]);
    assert!(
        miss < 2.0,
        "at 8 s the root is at {got:?}, {miss} cm off {asked:?}"
    );
    let turn = facing(&made, frame) - heading;
    assert!(
        turn.abs() < 2.0f64.to_radians(),
        "at 8 s the root faces {} degrees off the key's heading",
        turn.to_degrees()
    );
    // Two seconds away the key has no influence: the pose-only dance's root and facing.
    let plain = roots(&posed);
    for far in [frame - (2.0 * fps) as usize, frame + (2.0 * fps) as usize] {
        let apart = (path[far][0] - plain[far][0]).hypot(path[far][1] - plain[far][1]);
        assert!(
            apart < 1e-6,
            "frame {far}: {apart} cm from the pose-only dance"
        );
        assert!((facing(&made, far) - facing(&posed, far)).abs() < 1e-6);
    }
    // Reached and left smoothly. The root: the offset comes in with a raised cosine over a
    // second each side, whose steepest slope moves it pi/2 * offset per second, so no frame
    // adds more than that to the dance's own fastest root step (a jump would add the whole
    // offset at once).
    let jump = OFFSET_CM[0].hypot(OFFSET_CM[1]);
    let root_step = |path: &[[f64; 2]]| {
        (1..path.len())
            .map(|f| (path[f][0] - path[f - 1][0]).hypot(path[f][1] - path[f - 1][1]))
            .fold(0.0, f64::max)
    };
    let blend_step = std::f64::consts::FRAC_PI_2 * jump / fps;
    let (own_root, made_root) = (root_step(&plain), root_step(&path));
    assert!(
        made_root <= own_root + blend_step + 1e-6,
        "the root moves {made_root} cm in a frame, the dance's own at most {own_root} + {blend_step}"
    );
    // Every point: nothing jumps (a jump to the key would move the root the offset's length,
    // and a hand by more, at once).
    let own = largest_step(&posed);
    assert!(own < jump, "{own}");
    let largest = largest_step(&made);
    assert!(
        largest < own + 0.25 * jump,
        "{largest} cm in a frame, the dance's own at most {own}"
    );
    // The heading turns a little each frame, not at once.
    let fastest_turn = (1..path.len())
        .map(|f| (facing(&made, f) - facing(&made, f - 1)).abs())
        .fold(0.0, f64::max);
    assert!(
        fastest_turn < heading / 10.0,
        "{} degrees in a frame",
        fastest_turn.to_degrees()
    );
}

/// Where the position key of the test above asks the root to be against where the pose-only
/// key has it at that time, cm.
const OFFSET_CM: [f64; 2] = [8.0, -8.0];

fn message(error: ChoreographyError) -> String {
    error.to_string()
}

#[test]
fn bad_areas_and_keys_are_refused_naming_the_option() {
    let library = library();
    let song = analyse_song(&clicks(0.55, 10.0), SR, true).unwrap();
    let options = DanceOptions::default();
    let refused = |direction: Direction| {
        message(dance_directed(&library, &song, &options, &direction).unwrap_err())
    };
    // One step of these walkers: 30 cm/s over a beat of 0.5-0.6 s.
    let step = choreography::step_length(&library);
    assert!((14.0..19.0).contains(&step), "{step}");
    let area = |width, depth| Direction {
        area: Some(Area { width, depth }),
        ..Direction::default()
    };
    let small = refused(area(10.0, 100.0));
    assert!(
        small.contains("`area`") && small.contains("one step"),
        "{small}"
    );
    assert!(refused(area(f64::NAN, 100.0)).contains("`area`"));
    let rotations = pose_of_frame(&library, &walker(0.5, 1.0, |_| [0.0; 3]), 0).unwrap();
    let keys = |times: &[f64]| Direction {
        keys: times
            .iter()
            .map(|&time_s| KeyPose {
                time_s,
                rotations: rotations.clone(),
                position: None,
                heading: None,
            })
            .collect(),
        ..Direction::default()
    };
    let past = refused(keys(&[3.0, 12.0]));
    assert!(
        past.contains("`keys`") && past.contains("past the song's end"),
        "{past}"
    );
    let close = refused(keys(&[3.0, 3.2]));
    assert!(
        close.contains("`keys`") && close.contains("closer than one beat"),
        "{close}"
    );
    let mut short = keys(&[3.0]);
    short.keys[0].rotations.pop();
    assert!(refused(short).contains("another skeleton"));
    // A BVH of other joints, and a frame past the file's end.
    let other = Bvh::parse(
        "HIERARCHY\nROOT Hips\n{\n  OFFSET 0 0 0\n  CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation\n  JOINT Neck\n  {\n    OFFSET 0 50 0\n    CHANNELS 3 Zrotation Xrotation Yrotation\n    End Site\n    {\n      OFFSET 0 20 0\n    }\n  }\n}\nMOTION\nFrames: 1\nFrame Time: 0.04\n0 0 0 0 0 0 0 0 0\n",
    )
    .unwrap();
    let skeleton = message(pose_of_frame(&library, &other, 0).unwrap_err());
    assert!(skeleton.contains("a key pose of another skeleton") && skeleton.contains("Neck"));
    let frame = message(pose_of_frame(&library, &walker(0.5, 1.0, |_| [0.0; 3]), 25).unwrap_err());
    assert!(
        frame.contains("frame 25 is past the file's end (25 frames"),
        "{frame}"
    );
}

#[test]
fn a_default_direction_dances_todays_dance() {
    let library = library();
    let song = analyse_song(&clicks(0.55, 12.0), SR, true).unwrap();
    let options = DanceOptions {
        seed: 3,
        ..DanceOptions::default()
    };
    let today = dance(&library, &song, &options).unwrap();
    let directed = dance_directed(&library, &song, &options, &Direction::default()).unwrap();
    assert_eq!(today.motion, directed.motion);
    assert_eq!(today.steps, directed.steps);
    // An area as large as the whole dance changes nothing but what it must (nothing here).
    let roomy = Direction {
        area: Some(Area {
            width: 1e6,
            depth: 1e6,
        }),
        ..Direction::default()
    };
    let wide = dance_directed(&library, &song, &options, &roomy).unwrap();
    assert_eq!(roots(&wide.motion), roots(&today.motion));
}
