//! The floors of issue 24's `--area` and `--key` on a split of an imported data set, with the
//! built-in choreography library:
//!
//! ```sh
//! choreo dataset import dance-with-melody $CHOREO_DATA/dance-with-melody /tmp/dwm
//! cargo run --release -p choreo-model --example directed_floors -- /tmp/dwm val
//! ```
//!
//! Per area (1x1, 2x2, 3x2, 6x4 m) over the split's songs and seeds 0, 1, 2: the share of frames
//! whose root is inside the rectangle (centred on the dance's first frame), the turning rate
//! and foot skating against the real dancer of the song (and skating against the undirected
//! dance). For keys: three keys per song at 25, 50 and 75 % of it, poses taken from frames of
//! training dances (never the song's own), the mean joint distance (world positions, root
//! aligned: same root position and heading) to the key pose at the key's frame, and the jerk
//! within 1.5 s of the keys against the rest of the dance.

use std::path::PathBuf;

use choreo_model::audio_features::{DecodeOptions, rhythm::analyse_file};
use choreo_model::bvh::Bvh;
use choreo_model::choreography::{self, Library, SongAnalysis};
use choreo_model::dance_metrics::PointMotion;
use choreo_model::dance_metrics::quality::foot_skating;
use choreo_model::dance_metrics::travel::turning_rate;
use choreo_model::dataset::{DataSet, Split, read_motion};
use choreo_model::rotations::DVec3;
use choreo_model::{Area, Choreographer, DanceOptions, Direction, KeyPose, Method};

const SEEDS: [u64; 3] = [0, 1, 2];
const AREAS_M: [(f64, f64); 4] = [(1.0, 1.0), (2.0, 2.0), (3.0, 2.0), (6.0, 4.0)];
/// Training dances and frames the key poses are taken from (the split's own are never used).
const KEY_SOURCES: [(&str, usize); 3] =
    [("DANCE_W_3", 400), ("DANCE_C_2", 700), ("DANCE_R_3", 900)];

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let mut args = std::env::args().skip(1);
    let data = PathBuf::from(
        args.next()
            .ok_or("usage: directed_floors DATA [val|train]")?,
    );
    let split: Split = args.next().as_deref().unwrap_or("val").parse()?;
    let set = DataSet::open(&data)?;
    let Choreographer::Choreography(library) = Choreographer::builtin(Method::Choreography)? else {
        return Err("the built-in choreography library".into());
    };
    println!(
        "one step (median root travel per beat): {:.1} cm",
        choreography::step_length(&library)
    );
    let sources: Vec<(String, Bvh, usize)> = KEY_SOURCES
        .iter()
        .map(|(name, frame)| {
            let pair = set.pairs.iter().find(|p| p.name == *name).ok_or(*name)?;
            Ok::<_, Box<dyn std::error::Error>>((
                name.to_string(),
                read_motion(&pair.motion)?,
                *frame,
            ))
        })
        .collect::<Result<_, _>>()?;
    let mut area_rows: Vec<Vec<(f64, f64, f64, f64)>> = vec![Vec::new(); AREAS_M.len()];
    let mut key_rows: Vec<(f64, f64, f64)> = Vec::new();
    for pair in set.pairs.iter().filter(|p| p.split == Some(split)) {
        let real = PointMotion::from_bvh(&read_motion(&pair.motion)?);
        let mut warnings = Vec::new();
        let real_turn = turning_rate(&real, &mut warnings).ok_or("real turning")?;
        let real_skate = foot_skating(&real, &mut warnings)?.ok_or("real skating")?;
        let (rhythm, _) = analyse_file(&pair.audio, &DecodeOptions::default())?;
        let song = choreography::song_from_rhythm(&rhythm, true);
        for seed in SEEDS {
            let options = DanceOptions {
                seed,
                ..DanceOptions::default()
            };
            let plain = dance(&library, &song, &options, &Direction::default())?;
            let plain_skate = foot_skating(&plain, &mut warnings)?.ok_or("skating")?;
            let plain_turn = turning_rate(&plain, &mut warnings).ok_or("turning")? / real_turn;
            println!(
                "{} seed {seed} undirected: turning {plain_turn:.2}x real, skating {:.2}x real",
                pair.name,
                plain_skate / real_skate
            );
            for (row, &(w, d)) in AREAS_M.iter().enumerate() {
                let direction = Direction {
                    area: Some(Area {
                        width: w * 100.0,
                        depth: d * 100.0,
                    }),
                    ..Direction::default()
                };
                let motion = dance(&library, &song, &options, &direction)?;
                let inside = inside_share(&motion, w * 100.0, d * 100.0);
                let turn = turning_rate(&motion, &mut warnings).ok_or("turning")? / real_turn;
                let skate = foot_skating(&motion, &mut warnings)?.ok_or("skating")?;
                area_rows[row].push((inside, turn, skate / real_skate, skate / plain_skate));
                println!(
                    "{} seed {seed} area {w}x{d} m: inside {:.2} %, turning {turn:.2}x real, \
                     skating {:.2}x real ({:.2}x undirected)",
                    pair.name,
                    100.0 * inside,
                    skate / real_skate,
                    skate / plain_skate
                );
            }
            let keys: Vec<KeyPose> = sources
                .iter()
                .enumerate()
                .map(|(i, (_, motion, frame))| {
                    Ok::<_, choreography::ChoreographyError>(KeyPose {
                        time_s: song.duration_s * (i + 1) as f64 / 4.0,
                        rotations: choreography::pose_of_frame(&library, motion, *frame)?,
                        position: None,
                        heading: None,
                    })
                })
                .collect::<Result<_, _>>()?;
            let direction = Direction {
                keys: keys.clone(),
                ..Direction::default()
            };
            let motion = dance(&library, &song, &options, &direction)?;
            let fps = motion.fps;
            let frames: Vec<usize> = keys
                .iter()
                .map(|k| (k.time_s * fps).round() as usize)
                .collect();
            let distances: Vec<f64> = frames
                .iter()
                .zip(&sources)
                .map(|(&f, (_, source, frame))| {
                    pose_distance(&motion, f, &PointMotion::from_bvh(source), *frame)
                })
                .collect();
            let (near, rest) = jerk_near(&motion, &frames, 1.5);
            let (plain_near, plain_rest) = jerk_near(&plain, &frames, 1.5);
            println!(
                "{} seed {seed} keys: joint distance {} cm, jerk near keys {:.2}x the rest \
                 (undirected, same frames: {:.2}x)",
                pair.name,
                distances
                    .iter()
                    .map(|d| format!("{d:.2}"))
                    .collect::<Vec<_>>()
                    .join(" / "),
                near / rest,
                plain_near / plain_rest
            );
            key_rows.push((
                distances.iter().copied().fold(0.0, f64::max),
                near / rest,
                plain_near / plain_rest,
            ));
        }
    }
    println!("\nsummary over {split} songs x seeds {SEEDS:?}");
    for (row, &(w, d)) in AREAS_M.iter().enumerate() {
        let rows = &area_rows[row];
        let min =
            |f: fn(&(f64, f64, f64, f64)) -> f64| rows.iter().map(f).fold(f64::INFINITY, f64::min);
        let max = |f: fn(&(f64, f64, f64, f64)) -> f64| rows.iter().map(f).fold(0.0, f64::max);
        println!(
            "area {w}x{d} m: inside min {:.2} %; turning {:.2}-{:.2}x real; skating max {:.2}x \
             real, {:.2}x undirected",
            100.0 * min(|r| r.0),
            min(|r| r.1),
            max(|r| r.1),
            max(|r| r.2),
            max(|r| r.3)
        );
    }
    let above = key_rows.iter().filter(|r| r.1 > 1.3).count();
    println!(
        "keys: joint distance max {:.2} cm; jerk near keys max {:.2}x the rest, mean {:.2}x, \
         {above} of {} dances above 1.3x (undirected dance at the same frames: max {:.2}x, \
         mean {:.2}x)",
        key_rows.iter().map(|r| r.0).fold(0.0, f64::max),
        key_rows.iter().map(|r| r.1).fold(0.0, f64::max),
        key_rows.iter().map(|r| r.1).sum::<f64>() / key_rows.len() as f64,
        key_rows.len(),
        key_rows.iter().map(|r| r.2).fold(0.0, f64::max),
        key_rows.iter().map(|r| r.2).sum::<f64>() / key_rows.len() as f64,
    );
    Ok(())
}

fn dance(
    library: &Library,
    song: &SongAnalysis,
    options: &DanceOptions,
    direction: &Direction,
) -> Result<PointMotion, choreography::ChoreographyError> {
    let made = choreography::dance_directed(library, song, options, direction)?;
    Ok(PointMotion::from_bvh(&made.motion))
}

/// Share of frames whose root lies in the `width x depth` rectangle about frame 0's root.
fn inside_share(motion: &PointMotion, width: f64, depth: f64) -> f64 {
    let root = motion.root();
    let start = motion.position(0, root);
    let inside = (0..motion.frames)
        .filter(|&f| {
            let p = motion.position(f, root);
            (p.x - start.x).abs() <= width / 2.0 && (p.z - start.z).abs() <= depth / 2.0
        })
        .count();
    inside as f64 / motion.frames as f64
}

/// Mean distance of the points of `a`'s frame `fa` and `b`'s frame `fb`, each relative to its
/// root and turned to face +Z (the root's heading taken out).
fn pose_distance(a: &PointMotion, fa: usize, b: &PointMotion, fb: usize) -> f64 {
    let local = |m: &PointMotion, f: usize| -> Vec<DVec3> {
        let root = m.position(f, m.root());
        let turn = choreo_model::rotations::DQuat::from_rotation_y(-m.root_yaw[f]);
        m.frame(f).iter().map(|p| turn * (*p - root)).collect()
    };
    let (pa, pb) = (local(a, fa), local(b, fb));
    pa.iter().zip(&pb).map(|(x, y)| x.distance(*y)).sum::<f64>() / pa.len() as f64
}

/// Mean jerk (cm/s³, as `metrics::jerk`) over the frame windows within `reach_s` of a key
/// frame, and over the others.
fn jerk_near(motion: &PointMotion, keys: &[usize], reach_s: f64) -> (f64, f64) {
    let reach = (reach_s * motion.fps).round() as usize;
    let fps3 = motion.fps.powi(3);
    let (mut near, mut rest) = ((0.0, 0usize), (0.0, 0usize));
    for f in 0..motion.frames.saturating_sub(3) {
        let value = (0..motion.point_count())
            .map(|p| {
                let x = |k: usize| motion.position(f + k, p);
                (x(3) - 3.0 * x(2) + 3.0 * x(1) - x(0)).length() * fps3
            })
            .sum::<f64>()
            / motion.point_count() as f64;
        let centre = f + 1;
        let bucket = if keys.iter().any(|&k| centre.abs_diff(k) <= reach) {
            &mut near
        } else {
            &mut rest
        };
        bucket.0 += value;
        bucket.1 += 1;
    }
    (near.0 / near.1.max(1) as f64, rest.0 / rest.1.max(1) as f64)
}
