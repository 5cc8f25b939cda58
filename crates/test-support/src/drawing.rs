//! The drawing tests' figures (feature `drawing`): a synthetic stick dancer, a
//! Dance-with-Melody sequence of the shared data, and reading back the pictures drawn.

use dataset::dance_with_melody::{DRAWING_NAMES, DRAWING_PARENTS, DRAWING_POINT_COUNT, FPS};
use render::Figure;
use render::tiny_skia::Pixmap;
use std::path::PathBuf;

/// A 15-point stick dancer, 1.7 units tall, that sways, waves its arms and walks a circle of
/// radius 1 over `seconds`.
pub fn dancer(frames_per_second: f64, seconds: f64) -> Figure {
    // (name, parent, rest position relative to the hip)
    let rest: [(&str, Option<usize>, [f32; 3]); 15] = [
        ("hip", None, [0.0, 0.0, 0.0]),
        ("chest", Some(0), [0.0, 0.45, 0.0]),
        ("head", Some(1), [0.0, 0.75, 0.0]),
        ("l_shoulder", Some(1), [0.2, 0.4, 0.0]),
        ("l_elbow", Some(3), [0.45, 0.4, 0.0]),
        ("l_hand", Some(4), [0.7, 0.4, 0.0]),
        ("r_shoulder", Some(1), [-0.2, 0.4, 0.0]),
        ("r_elbow", Some(6), [-0.45, 0.4, 0.0]),
        ("r_hand", Some(7), [-0.7, 0.4, 0.0]),
        ("l_knee", Some(0), [0.12, -0.45, 0.0]),
        ("l_foot", Some(9), [0.12, -0.9, 0.0]),
        ("r_knee", Some(0), [-0.12, -0.45, 0.0]),
        ("r_foot", Some(11), [-0.12, -0.9, 0.0]),
        ("l_toe", Some(10), [0.12, -0.9, 0.15]),
        ("r_toe", Some(12), [-0.12, -0.9, 0.15]),
    ];
    let frames = (seconds * frames_per_second).round() as usize;
    let mut positions = Vec::with_capacity(frames * rest.len());
    for frame in 0..frames {
        let t = frame as f32 / frames_per_second as f32;
        let walk = t * 0.5;
        let hip = [walk.cos(), 0.9 + 0.03 * (t * 6.0).sin(), walk.sin()];
        let wave = (t * 4.0).sin() * 0.35;
        for (index, (_, _, offset)) in rest.iter().enumerate() {
            let mut p = *offset;
            if (4..=8).contains(&index) && index != 6 {
                // elbows and hands go up and down with the beat
                let reach = if index == 5 || index == 8 { 2.0 } else { 1.0 };
                p[1] += wave * reach * if index < 6 { 1.0 } else { -1.0 };
            }
            positions.push([hip[0] + p[0], hip[1] + p[1], hip[2] + p[2]]);
        }
    }
    Figure::new(
        frames_per_second,
        rest.iter().map(|(name, _, _)| name.to_string()).collect(),
        rest.iter().map(|(_, parent, _)| *parent).collect(),
        positions,
    )
    .expect("the dancer is a valid figure")
}

/// Whether an RGB colour is a shade of the first figure colour (blue) over the light
/// background, rather than background or grey grid: blue clearly above red.
pub fn is_figure_blue(r: u8, _g: u8, b: u8) -> bool {
    b as i32 - r as i32 > 40
}

/// The smallest `(x0, y0, x1, y1)` box holding every figure-blue pixel, `None` when there is
/// none.
pub fn figure_box(width: u32, rgba: &[u8]) -> Option<(u32, u32, u32, u32)> {
    let mut found: Option<(u32, u32, u32, u32)> = None;
    for (index, pixel) in rgba.chunks_exact(4).enumerate() {
        if is_figure_blue(pixel[0], pixel[1], pixel[2]) {
            let (x, y) = (index as u32 % width, index as u32 / width);
            found = Some(match found {
                None => (x, y, x, y),
                Some((x0, y0, x1, y1)) => (x0.min(x), y0.min(y), x1.max(x), y1.max(y)),
            });
        }
    }
    found
}

/// Decodes a PNG file.
pub fn read_png(path: &std::path::Path) -> Pixmap {
    Pixmap::decode_png(&std::fs::read(path).expect("png file")).expect("valid png")
}

/// The parents of a Dance-with-Melody figure: the dataset crate's drawing of the points, except
/// that both head points hang from the head centre (not one from the other) and the two
/// hand-direction markers hang from nothing, so they are not drawn.
fn dance_with_melody_parents() -> Vec<Option<usize>> {
    let mut parents = DRAWING_PARENTS.to_vec();
    parents[1] = Some(24);
    parents[21] = None;
    parents[22] = None;
    parents
}

/// A Dance-with-Melody sequence of the shared data (`dance-with-melody/NAME/skeletons.json`)
/// as a figure in world positions: the data's per-frame centred points with the per-frame
/// `center` added back, so the dancer travels as recorded (centimetres, Y up, 25 fps).
pub fn dance_with_melody(data: &std::path::Path, name: &str) -> Figure {
    let path = data
        .join("dance-with-melody")
        .join(name)
        .join("skeletons.json");
    let text = std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let json: serde_json::Value = serde_json::from_str(&text).unwrap();
    let xyz = |value: &serde_json::Value| -> [f64; 3] {
        std::array::from_fn(|k| value[k].as_f64().expect("a number"))
    };
    let centres = json["center"].as_array().expect("center");
    let frames = json["skeletons"].as_array().expect("skeletons");
    assert_eq!(centres.len(), frames.len(), "{}", path.display());
    let mut positions = Vec::with_capacity(frames.len() * DRAWING_POINT_COUNT);
    for (centre, points) in centres.iter().zip(frames) {
        let centre = xyz(centre);
        let points: Vec<[f64; 3]> = points
            .as_array()
            .expect("points")
            .iter()
            .map(|p| {
                let p = xyz(p);
                std::array::from_fn(|k| p[k] + centre[k])
            })
            .collect();
        assert_eq!(points.len(), 23, "{}", path.display());
        let mean = |a: usize, b: usize| -> [f64; 3] {
            std::array::from_fn(|k| (points[a][k] + points[b][k]) / 2.0)
        };
        let all = points.iter().copied().chain([mean(3, 12), mean(0, 1)]);
        positions.extend(all.map(|p| p.map(|v| v as f32)));
    }
    Figure::new(
        FPS,
        DRAWING_NAMES.map(String::from).to_vec(),
        dance_with_melody_parents(),
        positions,
    )
    .expect("a valid figure")
}

/// Where pictures for a person to look at go: `CHOREO_RENDER_CHECK` when set.
pub fn picture_folder() -> Option<PathBuf> {
    let folder = PathBuf::from(std::env::var_os("CHOREO_RENDER_CHECK")?);
    std::fs::create_dir_all(&folder).unwrap();
    Some(folder)
}
