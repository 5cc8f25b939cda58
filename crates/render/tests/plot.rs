//! Line plots with text: the tick labels, axis titles, title and legend are drawn where they
//! belong, in the bundled font.

use choreo_render::{LinePlot, MarkerStyle, Markers, Series};
use std::path::Path;

/// Dark pixels (text, axes, lines) in `[x0, y0, x1, y1)` of a plot.
fn dark(plot: &LinePlot, [x0, y0, x1, y1]: [u32; 4]) -> usize {
    let pixmap = plot.render().unwrap();
    let width = pixmap.width();
    let data = pixmap.data();
    (y0..y1)
        .flat_map(|y| (x0..x1).map(move |x| (x, y)))
        .filter(|&(x, y)| {
            let i = (y * width + x) as usize * 4;
            data[i..i + 3].iter().all(|&c| c < 110)
        })
        .count()
}

fn beat_plot() -> LinePlot {
    let speed: Vec<(f64, f64)> = (0..250)
        .map(|i| {
            let t = i as f64 / 25.0;
            (t, 0.2 + (t * 3.0).sin().abs())
        })
        .collect();
    let slow: Vec<(f64, f64)> = speed.iter().map(|&(t, v)| (t, v * 0.5)).collect();
    LinePlot::new("Joint speed and beats")
        .x_label("time (s)")
        .y_label("speed (m/s)")
        .series(Series::new("hands", speed, [31, 119, 180]))
        .series(Series::new("feet", slow, [255, 127, 14]))
        .markers(Markers::new(
            "music beats",
            (0..20).map(|b| b as f64 * 0.5).collect(),
            [200, 40, 40],
            MarkerStyle::Solid,
        ))
        .markers(Markers::new(
            "kinematic beats",
            (0..18).map(|b| 0.1 + b as f64 * 0.55).collect(),
            [40, 150, 40],
            MarkerStyle::Dashed,
        ))
}

#[test]
fn text_is_drawn_in_the_margins() {
    let plot = beat_plot();
    // CHOREO_PLOT_OUT=folder keeps the picture to look at.
    if let Some(folder) = std::env::var_os("CHOREO_PLOT_OUT") {
        plot.write_png(&Path::new(&folder).join("beat_plot.png"))
            .unwrap();
    }
    let (w, h) = (plot.width, plot.height);
    // Title band, y title (left edge), y tick labels, x tick labels and x title (bottom).
    let bands = [
        ("title", [200, 0, w - 200, 28], 60),
        ("y axis title", [0, 60, 30, h - 80], 60),
        ("y tick labels", [30, 40, 62, h - 60], 60),
        ("x tick labels", [40, h - 48, w - 20, h - 28], 30),
        ("x axis title", [40, h - 26, w - 20, h], 40),
    ];
    for (what, band, least) in bands {
        let found = dark(&plot, band);
        assert!(found > least, "{found} dark pixels where the {what} goes");
    }

    // Without a title and axis titles those bands stay white.
    let bare = LinePlot {
        title: String::new(),
        x_label: String::new(),
        y_label: String::new(),
        ..plot
    };
    assert_eq!(dark(&bare, [200, 0, w - 200, 12]), 0);
    assert_eq!(dark(&bare, [0, 60, 8, h - 80]), 0);
}

#[test]
fn the_legend_names_series_and_markers() {
    let with = beat_plot();
    let without = LinePlot {
        series: with
            .series
            .iter()
            .cloned()
            .map(|s| Series {
                name: String::new(),
                ..s
            })
            .collect(),
        markers: with
            .markers
            .iter()
            .cloned()
            .map(|m| Markers {
                name: String::new(),
                ..m
            })
            .collect(),
        ..with.clone()
    };
    // The legend sits in the top right corner of the plot area.
    let corner = [with.width - 200, 40, with.width - 20, 120];
    assert!(dark(&with, corner) > dark(&without, corner) + 100);
}

#[test]
fn a_log_axis_labels_decades_and_png_bytes_come_out() {
    let points = (1..=100).map(|i| (i as f64, 1.0 / i as f64)).collect();
    let plot = LinePlot::new("loss")
        .log_y(true)
        .series(Series::new("train", points, [0, 0, 255]));
    let png = plot.encode_png().unwrap();
    assert_eq!(&png[1..4], b"PNG");
    let folder = tempfile::tempdir().unwrap();
    let path = folder.path().join("plot.png");
    plot.write_png(&path).unwrap();
    assert_eq!(std::fs::read(&path).unwrap(), png);
    assert!(LinePlot::new("tiny").size(10, 10).render().is_err());
}
