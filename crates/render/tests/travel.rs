//! A dancer who travels: a real Dance-with-Melody waltz (DANCE_W_1, 57 s, crossing about 6.5 m
//! by 5 m of floor) with its recorded root translation. The camera follows it, the figure with
//! its volume stays inside every frame at a good size, and the camera moves smoothly without
//! turning.

use choreo_render::{
    CameraMode, CameraPath, ContactSheet, Figure, FrameRenderer, Framing, RenderOptions, Scene,
    write_gif,
};
use std::path::Path;
use test_support::drawing::{dance_with_melody, figure_box, picture_folder};
use test_support::shared_data;

const SEQUENCE: &str = "DANCE_W_1";
/// The least share of the picture's height the figure takes in any frame.
const LEAST_HEIGHT: f32 = 0.3;

fn travelling_dance(test: &str) -> Option<Figure> {
    let data = shared_data(test)?;
    Some(dance_with_melody(&data, SEQUENCE))
}

/// The horizontal (x, z) middle of the figure's points in every frame.
fn middles(figure: &Figure) -> Vec<[f32; 2]> {
    (0..figure.frame_count())
        .map(|frame| {
            let points = &figure.frame(frame)[..21];
            let low = points
                .iter()
                .fold([f32::MAX; 2], |l, p| [l[0].min(p[0]), l[1].min(p[2])]);
            let high = points
                .iter()
                .fold([f32::MIN; 2], |h, p| [h[0].max(p[0]), h[1].max(p[2])]);
            [(low[0] + high[0]) / 2.0, (low[1] + high[1]) / 2.0]
        })
        .collect()
}

/// `(x0, y0, x1, y1)` of the figure in a picture, checked to be inside it with a pixel to
/// spare and at least [`LEAST_HEIGHT`] of its height tall.
fn check_frame(width: u32, height: u32, rgba: &[u8], what: &str) -> (u32, u32, u32, u32) {
    let (x0, y0, x1, y1) =
        figure_box(width, rgba).unwrap_or_else(|| panic!("{what}: no figure in the picture"));
    assert!(
        x0 >= 1 && y0 >= 1 && x1 + 2 <= width && y1 + 2 <= height,
        "{what}: the figure at {:?} leaves the {width}x{height} picture",
        (x0, y0, x1, y1)
    );
    let tall = (y1 - y0 + 1) as f32 / height as f32;
    assert!(
        tall >= LEAST_HEIGHT,
        "{what}: the figure is {:.0} % of the picture's height",
        tall * 100.0
    );
    (x0, y0, x1, y1)
}

#[test]
fn a_travelling_dance_stays_inside_every_frame_at_a_good_size() {
    let test = "a_travelling_dance_stays_inside_every_frame_at_a_good_size";
    let Some(figure) = travelling_dance(test) else {
        return;
    };
    // It does travel: the middle of the body crosses metres of floor.
    let middles = middles(&figure);
    let span = |axis: usize| {
        let values = middles.iter().map(|m| m[axis]);
        values.clone().fold(f32::MIN, f32::max) - values.fold(f32::MAX, f32::min)
    };
    assert!(
        span(0).max(span(1)) > 400.0,
        "travels {} x {} cm",
        span(0),
        span(1)
    );

    let scene = Scene::from(&figure);
    let options = RenderOptions {
        width: 200,
        height: 150,
        ..RenderOptions::default()
    };
    let renderer = FrameRenderer::new(scene, &options).unwrap();
    assert!(
        renderer.camera_path().follows(),
        "the automatic framing follows this dance"
    );
    // One camera for the whole dance would show the figure far smaller.
    let whole = CameraPath::fit(scene, Framing::Whole, CameraMode::Front, 200, 150);
    assert!(whole.camera().distance > 2.0 * renderer.camera().distance);

    // Every frame of the motion, as PNG, MP4 and contact sheets draw it.
    let mut pixmap = renderer.render(0.0);
    let mut least = f32::MAX;
    for frame in 0..figure.frame_count() {
        let seconds = frame as f64 / figure.frames_per_second();
        renderer.render_into(&mut pixmap, seconds);
        let (_, y0, _, y1) = check_frame(200, 150, pixmap.data(), &format!("frame {frame}"));
        least = least.min((y1 - y0 + 1) as f32 / 150.0);
    }
    eprintln!(
        "smallest figure: {:.0} % of the picture's height",
        least * 100.0
    );

    // Every frame of the GIF (at 12.5 fps, every other motion frame), as decoded.
    let folder = tempfile::tempdir().unwrap();
    let gif_path = folder.path().join("travel.gif");
    let gif_options = RenderOptions {
        frames_per_second: Some(12.5),
        ..options
    };
    write_gif(scene, &gif_options, &gif_path).unwrap();
    let frames = each_gif_frame(&gif_path, |index, width, height, rgba| {
        check_frame(width, height, rgba, &format!("GIF frame {index}"));
    });
    assert_eq!(frames, 715);

    if let Some(pictures) = picture_folder() {
        let large = RenderOptions {
            width: 320,
            height: 240,
            ..RenderOptions::default()
        };
        let sheet = ContactSheet {
            frames: 12,
            columns: 4,
        };
        sheet
            .write(scene, &large, &pictures.join("travel-sheet.png"))
            .unwrap();
        let renderer = FrameRenderer::new(scene, &large).unwrap();
        for seconds in [0.0, 20.0, 40.0] {
            renderer
                .render(seconds)
                .save_png(pictures.join(format!("travel-{seconds:02}s.png")))
                .unwrap();
        }
        let (part, _) = figure.segment(20.0, Some(6.0)).unwrap();
        write_gif(Scene::from(&part), &large, &pictures.join("travel.gif")).unwrap();
    }
}

#[test]
fn the_following_camera_moves_smoothly_and_never_turns() {
    let test = "the_following_camera_moves_smoothly_and_never_turns";
    let Some(figure) = travelling_dance(test) else {
        return;
    };
    let scene = Scene::from(&figure);
    let options = RenderOptions::default();
    let renderer = FrameRenderer::with_framing(scene, &options, Framing::Follow).unwrap();
    let path = renderer.camera_path();
    assert_eq!(
        *path,
        CameraPath::fit(scene, Framing::Follow, CameraMode::Front, 640, 480)
    );
    let targets = path.targets();
    assert_eq!(targets.len(), figure.frame_count());
    let steps: Vec<f32> = targets
        .windows(2)
        .map(|pair| (pair[1][0] - pair[0][0]).hypot(pair[1][2] - pair[0][2]))
        .collect();
    let mean = steps.iter().sum::<f32>() / steps.len() as f32;
    let largest = steps.iter().copied().fold(0.0, f32::max);
    // The body's middle wobbles from frame to frame as the dancer turns and steps; the camera
    // takes the steady part only.
    let raw = middles(&figure);
    let wobble = |track: &[[f32; 2]]| {
        track
            .windows(3)
            .map(|w| {
                let a = [
                    w[2][0] - 2.0 * w[1][0] + w[0][0],
                    w[2][1] - 2.0 * w[1][1] + w[0][1],
                ];
                a[0].hypot(a[1])
            })
            .sum::<f32>()
            / (track.len() - 2) as f32
    };
    let camera_track: Vec<[f32; 2]> = targets.iter().map(|t| [t[0], t[2]]).collect();
    let (camera_wobble, body_wobble) = (wobble(&camera_track), wobble(&raw));
    eprintln!(
        "camera steps: mean {mean:.3} cm, largest {largest:.3} cm; frame-to-frame change of \
         velocity: camera {camera_wobble:.4} cm, body {body_wobble:.4} cm"
    );
    assert!(
        mean > 0.5,
        "the camera travels with the dancer ({mean} cm a frame)"
    );
    assert!(
        largest < 4.0 * mean,
        "largest step {largest} cm, mean {mean} cm"
    );
    assert!(
        camera_wobble < 0.1 * body_wobble,
        "camera {camera_wobble}, body {body_wobble}"
    );
    // It stays with the dancer: never more than a metre from the body's middle.
    let apart = raw
        .iter()
        .zip(&camera_track)
        .map(|(a, b)| (a[0] - b[0]).hypot(a[1] - b[1]))
        .fold(0.0, f32::max);
    assert!(apart < 100.0, "{apart} cm between camera and dancer");
    // It never turns or zooms, and keeps one height above the floor under the dancer (which
    // this recording lets drift up by some 40 cm over the minute, slowly).
    let first = path.view(0.0, 640, 480);
    let above = path.camera().target[1] - renderer.floor_at(0.0);
    let mut previous_height = path.camera().target[1];
    for frame in 0..figure.frame_count() {
        let seconds = frame as f64 / 25.0;
        let view = path.view(seconds, 640, 480);
        assert_eq!(
            (view.forward, view.right, view.up),
            (first.forward, first.right, first.up)
        );
        assert_eq!(path.at(seconds).distance, path.camera().distance);
        let height = path.at(seconds).target[1];
        assert!((height - renderer.floor_at(seconds) - above).abs() < 1e-3);
        assert!(
            (height - previous_height).abs() < 0.2 * mean,
            "frame {frame}"
        );
        previous_height = height;
    }
}

#[test]
fn a_dance_in_place_keeps_one_camera() {
    // The test dancer walks a circle of radius 1 (2 units across) while 1.7 tall: that fits
    // one camera comfortably.
    let figure = test_support::drawing::dancer(30.0, 4.0);
    let path = CameraPath::fit(
        Scene::from(&figure),
        Framing::Auto,
        CameraMode::Front,
        320,
        240,
    );
    assert!(!path.follows());
    assert!(path.targets().is_empty());
    assert_eq!(path.at(3.0), *path.camera());
}

/// Calls `check` with every frame of a GIF as shown (each drawn over the last); returns the
/// number of frames.
fn each_gif_frame(path: &Path, mut check: impl FnMut(usize, u32, u32, &[u8])) -> usize {
    let mut options = gif::DecodeOptions::new();
    options.set_color_output(gif::ColorOutput::RGBA);
    let mut decoder = options
        .read_info(std::fs::File::open(path).unwrap())
        .unwrap();
    let (width, height) = (decoder.width() as u32, decoder.height() as u32);
    let mut shown = vec![0u8; (width * height * 4) as usize];
    let mut count = 0;
    while let Some(frame) = decoder.read_next_frame().unwrap() {
        let (left, top, w) = (frame.left as u32, frame.top as u32, frame.width as u32);
        for (row, pixels) in frame.buffer.chunks_exact(w as usize * 4).enumerate() {
            let start = (((top + row as u32) * width + left) * 4) as usize;
            shown[start..start + pixels.len()].copy_from_slice(pixels);
        }
        check(count, width, height, &shown);
        count += 1;
    }
    count
}

#[test]
fn the_options_framing_decides_the_camera_of_every_output() {
    // The test dancer walks a circle 2 units across: Auto keeps one camera (see above), but
    // asked to follow, every output's camera follows.
    let figure = test_support::drawing::dancer(30.0, 4.0);
    let scene = Scene::from(&figure);
    let options = |framing| RenderOptions {
        width: 160,
        height: 120,
        frames_per_second: Some(10.0),
        framing,
        ..RenderOptions::default()
    };
    assert_eq!(RenderOptions::default().framing, Framing::Auto);
    for (framing, follows) in [
        (Framing::Auto, false),
        (Framing::Whole, false),
        (Framing::Follow, true),
    ] {
        let renderer = FrameRenderer::new(scene, &options(framing)).unwrap();
        assert_eq!(renderer.camera_path().follows(), follows, "{framing:?}");
        // An explicit framing still wins over the options'.
        let explicit = FrameRenderer::with_framing(scene, &options(framing), Framing::Follow);
        assert!(explicit.unwrap().camera_path().follows());
    }
    let folder = tempfile::tempdir().unwrap();
    let gif = |framing, name: &str| {
        let path = folder.path().join(name);
        write_gif(scene, &options(framing), &path).unwrap();
        std::fs::read(path).unwrap()
    };
    assert_eq!(
        gif(Framing::Auto, "auto.gif"),
        gif(Framing::Whole, "whole.gif")
    );
    assert_ne!(
        gif(Framing::Whole, "whole.gif"),
        gif(Framing::Follow, "follow.gif")
    );
    let page = |framing| choreo_render::html_player(scene, None, &options(framing)).unwrap();
    assert_ne!(page(Framing::Whole), page(Framing::Follow));
}
