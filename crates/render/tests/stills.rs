//! PNG stills: contact sheets and overlays of two figures in different colours.

use choreo_render::{ContactSheet, FIGURE_COLOURS, Figure, RenderOptions, Scene};
use test_support::drawing::{dancer, figure_box, read_png};

fn options() -> RenderOptions {
    RenderOptions {
        width: 200,
        height: 150,
        ..RenderOptions::default()
    }
}

#[test]
fn contact_sheet_has_one_moving_tile_per_frame() {
    let figure = dancer(30.0, 4.0);
    let folder = tempfile::tempdir().unwrap();
    let path = folder.path().join("sheet.png");
    let layout = ContactSheet {
        frames: 6,
        columns: 3,
    };
    layout
        .write(Scene::from(&figure), &options(), &path)
        .unwrap();
    let sheet = read_png(&path);
    // 3 x 2 tiles of 200 x 150 with 2-pixel gaps.
    assert_eq!(
        (sheet.width(), sheet.height()),
        (3 * 200 + 2 * 2, 2 * 150 + 2)
    );
    let tiles: Vec<Vec<u8>> = (0..6)
        .map(|k| {
            let (x0, y0) = ((k % 3) * 202, (k / 3) * 152);
            let mut tile = Vec::new();
            for y in y0..y0 + 150 {
                let row = (y * sheet.width() + x0) as usize * 4;
                tile.extend_from_slice(&sheet.data()[row..row + 200 * 4]);
            }
            tile
        })
        .collect();
    for (k, tile) in tiles.iter().enumerate() {
        assert!(figure_box(200, tile).is_some(), "tile {k} shows no figure");
    }
    for pair in tiles.windows(2) {
        assert_ne!(
            pair[0], pair[1],
            "consecutive tiles should show different moments"
        );
    }
}

#[test]
fn overlay_draws_each_figure_in_its_colour() {
    let skeleton = dancer(30.0, 1.0);
    // The second figure: the dancer's points alone (no bones), moved one unit to the side, as
    // the importer overlays source points on the fitted skeleton.
    let points = Figure::new(
        30.0,
        skeleton.names().to_vec(),
        vec![None; skeleton.point_count()],
        skeleton
            .positions()
            .iter()
            .map(|p| [p[0] + 1.0, p[1], p[2]])
            .collect(),
    )
    .unwrap();
    let figures = [skeleton, points];
    let scene = Scene::overlay(&figures).unwrap();
    let folder = tempfile::tempdir().unwrap();
    let path = folder.path().join("overlay.png");
    choreo_render::write_frame_png(scene, &options(), 0.5, &path).unwrap();
    let picture = read_png(&path);
    let near = |pixel: &[u8], colour: [u8; 3]| {
        (0..3).all(|c| (pixel[c] as i32 - colour[c] as i32).abs() < 12)
    };
    let count = |colour: [u8; 3]| {
        picture
            .data()
            .chunks_exact(4)
            .filter(|p| near(p, colour))
            .count()
    };
    let (blue, orange) = (count(FIGURE_COLOURS[0]), count(FIGURE_COLOURS[1]));
    assert!(blue > 100, "{blue} blue pixels");
    assert!(orange > 30, "{orange} orange pixels");
    // The orange points sit to the right of (+X, seen from the front) the blue skeleton.
    let mean_x = |colour: [u8; 3]| {
        let xs: Vec<f64> = picture
            .data()
            .chunks_exact(4)
            .enumerate()
            .filter(|(_, p)| near(p, colour))
            .map(|(i, _)| (i as u32 % picture.width()) as f64)
            .collect();
        xs.iter().sum::<f64>() / xs.len() as f64
    };
    assert!(mean_x(FIGURE_COLOURS[1]) > mean_x(FIGURE_COLOURS[0]) + 10.0);
}
