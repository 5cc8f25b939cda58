//! The HTML player in headless Chromium (driven by tests/js/player.mjs through playwright-core):
//! it draws the figure, moves it with the time slider and while playing, logs no errors,
//! fetches nothing, and plays the embedded song segment.

use choreo_render::{AudioClip, RenderOptions, Scene, write_html_player};
use std::path::Path;
use std::process::Command;
use test_support::drawing::{dancer, figure_box, read_png};
use test_support::have_program;
use test_support::in_ci;

const SCRIPTS: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/js");

/// Runs the browser script over `page`; `None` (after printing why) where node, chromium or
/// the script's packages (`npm ci` in tests/js) are missing outside CI.
fn open_in_chromium(page: &Path, out: &Path, test: &str) -> Option<serde_json::Value> {
    if !have_program("node", test) || !have_program("chromium", test) {
        return None;
    }
    if !Path::new(SCRIPTS)
        .join("node_modules/playwright-core")
        .is_dir()
    {
        assert!(!in_ci(), "{test}: run `npm ci` in {SCRIPTS}");
        eprintln!("skipped: {test}: playwright-core is not installed (run `npm ci` in {SCRIPTS})");
        return None;
    }
    let output = Command::new("node")
        .arg(Path::new(SCRIPTS).join("player.mjs"))
        .arg(page)
        .arg(out)
        .output()
        .unwrap();
    assert!(
        output.status.success(),
        "player.mjs failed: {}",
        String::from_utf8_lossy(&output.stderr)
    );
    Some(serde_json::from_slice(&output.stdout).unwrap())
}

#[test]
fn player_draws_animates_and_plays_the_song() {
    let test = "player_draws_animates_and_plays_the_song";
    let figure = dancer(30.0, 4.0);
    // A 4-second segment at 22050 Hz, as `choreo render --audio` embeds.
    let samples: Vec<f32> = (0..4 * 22_050)
        .map(|i| ((i as f32) * 0.06).sin() * 0.2)
        .collect();
    let clip = AudioClip::from_samples(&samples, 22_050).unwrap();
    let folder = tempfile::tempdir().unwrap();
    let page = folder.path().join("dance.html");
    let options = RenderOptions {
        width: 480,
        height: 360,
        ..RenderOptions::default()
    };
    write_html_player(Scene::from(&figure), Some(&clip), &options, &page).unwrap();
    let Some(report) = open_in_chromium(&page, folder.path(), test) else {
        return;
    };

    assert_eq!(report["errors"], serde_json::json!([]), "console errors");
    assert_eq!(
        report["requests"],
        serde_json::json!([]),
        "network requests"
    );
    assert_eq!(report["lastFrame"], 119);
    assert_eq!(report["startCounter"], "frame 1 / 120 \u{b7} 0.00 s");
    assert_eq!(report["laterCounter"], "frame 72 / 120 \u{b7} 2.37 s");

    let start = read_png(&folder.path().join("start.png"));
    let later = read_png(&folder.path().join("later.png"));
    assert_eq!((start.width(), start.height()), (480, 360));
    let a = figure_box(start.width(), start.data()).expect("figure drawn at the start");
    let b = figure_box(later.width(), later.data()).expect("figure drawn later");
    let (x0, y0, x1, y1) = (a.0.min(b.0), a.1.min(b.1), a.2.max(b.2), a.3.max(b.3));
    let mut differing = 0;
    for y in y0..=y1 {
        for x in x0..=x1 {
            let i = ((y * start.width() + x) * 4) as usize;
            if start.data()[i..i + 3] != later.data()[i..i + 3] {
                differing += 1;
            }
        }
    }
    assert!(
        differing > 200,
        "only {differing} pixels changed inside the figure's box"
    );

    let audio = &report["audio"];
    assert!(audio["error"].is_null(), "{audio}");
    assert!(!audio["canPlay"].as_str().unwrap().is_empty(), "{audio}");
    let duration = audio["duration"].as_f64().unwrap();
    assert!((duration - 4.0).abs() < 0.01, "audio lasts {duration} s");
    // Pressing Play runs the clock: the slider and the song moved on.
    assert_eq!(report["buttonWhilePlaying"], "Pause");
    assert!(report["playingSlider"].as_f64().unwrap() >= 5.0, "{report}");
    assert!(
        report["audioTimeWhilePlaying"].as_f64().unwrap() > 0.2,
        "{report}"
    );
}

#[test]
fn player_follows_a_travelling_dance_as_the_gif_does() {
    let test = "player_follows_a_travelling_dance_as_the_gif_does";
    let Some(data) = test_support::shared_data(test) else {
        return;
    };
    let figure = test_support::drawing::dance_with_melody(&data, "DANCE_W_1");
    let scene = Scene::from(&figure);
    let options = RenderOptions {
        width: 480,
        height: 360,
        ..RenderOptions::default()
    };
    let folder = tempfile::tempdir().unwrap();
    let page = folder.path().join("travel.html");
    write_html_player(scene, None, &options, &page).unwrap();
    let Some(report) = open_in_chromium(&page, folder.path(), test) else {
        return;
    };
    assert_eq!(report["errors"], serde_json::json!([]), "console errors");
    let last = report["lastFrame"].as_u64().unwrap();
    assert_eq!(last as usize, figure.frame_count() - 1);
    let renderer = choreo_render::FrameRenderer::new(scene, &options).unwrap();
    assert!(renderer.camera_path().follows());
    // The page's two pictures: as it opens, and with the slider at 60 % of the dance (far
    // across the floor from the start).
    let later_frame = (last as f64 * 0.6).round();
    for (name, seconds) in [("start", 0.0), ("later", later_frame / 25.0)] {
        let shot = read_png(&folder.path().join(format!("{name}.png")));
        let (width, height) = (shot.width(), shot.height());
        let in_page = figure_box(width, shot.data()).expect("the page draws the figure");
        let drawn = renderer.render(seconds);
        let in_png = figure_box(width, drawn.data()).unwrap();
        let (x0, y0, x1, y1) = in_page;
        assert!(
            x0 >= 1 && y0 >= 1 && x1 + 2 <= width && y1 + 2 <= height,
            "{name}: the figure at {in_page:?} leaves the picture"
        );
        assert!(
            (y1 - y0) as f32 >= 0.3 * height as f32,
            "{name}: {in_page:?}"
        );
        // The same camera and the same body: the figure lands on the same pixels.
        let apart = [
            in_page.0.abs_diff(in_png.0),
            in_page.1.abs_diff(in_png.1),
            in_page.2.abs_diff(in_png.2),
            in_page.3.abs_diff(in_png.3),
        ];
        assert!(
            apart.iter().all(|&d| d <= 3),
            "{name}: page {in_page:?}, PNG {in_png:?}"
        );
        if let Some(pictures) = test_support::drawing::picture_folder() {
            std::fs::copy(
                folder.path().join(format!("{name}.png")),
                pictures.join(format!("player-{name}.png")),
            )
            .unwrap();
            drawn
                .save_png(pictures.join(format!("png-{name}.png")))
                .unwrap();
        }
    }
    if let Some(pictures) = test_support::drawing::picture_folder() {
        std::fs::copy(&page, pictures.join("travel.html")).unwrap();
    }
}
