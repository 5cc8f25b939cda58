//! GIF output: frame count and delays follow the motion's clock, and the fitted camera keeps
//! every shared BVH file's figure inside the picture in every frame.

use choreo_render::{Figure, RenderOptions, Scene, write_gif};
use std::path::Path;
use test_support::drawing::{dancer, figure_box};
use test_support::shared_data;

/// Every frame of a GIF as the full RGBA picture shown (each frame drawn over the last, as
/// the frames ask), with its delay in hundredths.
fn read_gif(path: &Path) -> (u32, u32, Vec<(u16, Vec<u8>)>) {
    let mut options = gif::DecodeOptions::new();
    options.set_color_output(gif::ColorOutput::RGBA);
    let mut decoder = options
        .read_info(std::fs::File::open(path).unwrap())
        .unwrap();
    let (width, height) = (decoder.width() as u32, decoder.height() as u32);
    let mut shown = vec![0u8; (width * height * 4) as usize];
    let mut frames = Vec::new();
    while let Some(frame) = decoder.read_next_frame().unwrap() {
        assert_eq!(frame.dispose, gif::DisposalMethod::Keep);
        let (left, top, w) = (frame.left as u32, frame.top as u32, frame.width as u32);
        for (row, pixels) in frame.buffer.chunks_exact(w as usize * 4).enumerate() {
            let start = (((top + row as u32) * width + left) * 4) as usize;
            shown[start..start + pixels.len()].copy_from_slice(pixels);
        }
        frames.push((frame.delay, shown.clone()));
    }
    (width, height, frames)
}

fn small() -> RenderOptions {
    RenderOptions {
        width: 160,
        height: 120,
        ..RenderOptions::default()
    }
}

#[test]
fn frames_and_delays_follow_the_motion_clock() {
    let folder = tempfile::tempdir().unwrap();
    // (motion fps, seconds, chosen fps, expected frames, expected total hundredths)
    let cases = [
        (25.0, 2.0, None, 50, 200),
        (30.0, 2.0, None, 60, 200),
        (60.0, 1.0, None, 30, 100), // browsers need >= 2/100 s per frame: every other frame
        (30.0, 2.0, Some(10.0), 20, 200),
    ];
    for (motion_fps, seconds, chosen, frames, hundredths) in cases {
        let figure = dancer(motion_fps, seconds);
        let path = folder.path().join("dance.gif");
        let options = RenderOptions {
            frames_per_second: chosen,
            ..small()
        };
        write_gif(Scene::from(&figure), &options, &path).unwrap();
        let (_, _, decoded) = read_gif(&path);
        assert_eq!(decoded.len(), frames, "{motion_fps} fps, chosen {chosen:?}");
        let total: u32 = decoded.iter().map(|(delay, _)| *delay as u32).sum();
        assert_eq!(total, hundredths);
        let gif_fps = frames as f64 / seconds;
        let ideal = 100.0 / gif_fps;
        for (delay, _) in &decoded {
            assert!(
                *delay == ideal.floor() as u16 || *delay == ideal.ceil() as u16,
                "delay {delay} for {gif_fps} fps"
            );
        }
        // The dancer moves: consecutive frames differ.
        assert_ne!(decoded[0].1, decoded[decoded.len() / 2].1);
    }
}

#[test]
fn every_shared_bvh_stays_inside_the_picture_in_every_frame() {
    let Some(data) = shared_data("every_shared_bvh_stays_inside_the_picture_in_every_frame") else {
        return;
    };
    let mut files: Vec<_> = ["bvh/bandai-namco", "bvh/misc"]
        .iter()
        .flat_map(|folder| std::fs::read_dir(data.join(folder)).unwrap())
        .map(|entry| entry.unwrap().path())
        .filter(|path| {
            path.extension()
                .is_some_and(|e| e.eq_ignore_ascii_case("bvh"))
        })
        .collect();
    files.sort();
    assert!(
        files.len() >= 20,
        "expected the shared BVH files, found {}",
        files.len()
    );
    let folder = tempfile::tempdir().unwrap();
    let options = small();
    for file in &files {
        let figure = Figure::from_bvh(&bvh::Bvh::from_path(file).unwrap()).unwrap();
        let path = folder.path().join("check.gif");
        write_gif(Scene::from(&figure), &options, &path).unwrap();
        let (width, height, frames) = read_gif(&path);
        let mut tallest = 0;
        for (index, (_, rgba)) in frames.iter().enumerate() {
            let (x0, y0, x1, y1) = figure_box(width, rgba)
                .unwrap_or_else(|| panic!("{}: frame {index} shows no figure", file.display()));
            // Not touching the border: nothing was cut off.
            assert!(
                x0 >= 1 && y0 >= 1 && x1 + 2 <= width && y1 + 2 <= height,
                "{}: frame {index}: figure at {:?} leaves the {width}x{height} picture",
                file.display(),
                (x0, y0, x1, y1)
            );
            tallest = tallest.max(y1 - y0);
        }
        // ... and the camera is not needlessly far away.
        assert!(
            tallest as f32 > 0.3 * height as f32,
            "{}: the figure is at most {tallest} pixels tall",
            file.display()
        );
    }
}
