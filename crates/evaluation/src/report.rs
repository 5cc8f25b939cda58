//! The report folder of `choreo eval --report`: `report.md` (the plots, then the tables of
//! [`EvalTable::to_markdown`]), `table.json` and the PNG plots of the first song, drawn
//! through `render` (metrics itself only counts).

use std::fmt::Write as _;
use std::path::Path;

use metrics::signal::mean_speed;
use metrics::table::{EvalInput, EvalSong, EvalTable};
use metrics::{MetricsError, PointMotion};
use render::{LinePlot, MarkerStyle, Markers, Series};

const TRUTH_COLOUR: [u8; 3] = [31, 119, 180];
const ROW_COLOUR: [u8; 3] = [214, 39, 40];
const MUSIC_COLOUR: [u8; 3] = [60, 60, 60];
/// The span of the beat plot, seconds from the start.
const BEAT_PLOT_S: f64 = 12.0;

/// The mean joint speed curve `(t, cm/s)` of a motion, up to `until_s`; `pose_only` removes
/// the root's horizontal travel (as liveliness), else world positions (as kinematic beats).
fn speed_curve(motion: &PointMotion, pose_only: bool, until_s: f64) -> Vec<(f64, f64)> {
    let speed = if pose_only {
        mean_speed(&motion.pose_only())
    } else {
        mean_speed(motion)
    };
    speed
        .into_iter()
        .enumerate()
        .map(|(i, v)| (i as f64 / motion.fps, v))
        .take_while(|(t, _)| *t <= until_s)
        .collect()
}

fn within(xs: &[f64], until_s: f64) -> Vec<f64> {
    xs.iter()
        .copied()
        .filter(|t| (0.0..=until_s).contains(t))
        .collect()
}

fn kinematic_markers(name: &str, motion: &PointMotion, colour: [u8; 3], until_s: f64) -> Markers {
    let beats = metrics::beats::kinematic_beats(motion, &mut Vec::new()).unwrap_or_default();
    Markers::new(
        format!("kinematic beats, {name}"),
        within(&beats, until_s),
        colour,
        MarkerStyle::Dashed,
    )
}

/// Music beats (solid) and kinematic beats (dashed) of the ground truth and of `row` over
/// their joint speed, for the first [`BEAT_PLOT_S`] seconds of `song`.
fn beat_plot(song: &EvalSong, row: Option<(&str, &PointMotion)>) -> LinePlot {
    let until = BEAT_PLOT_S.min(song.real.duration());
    let mut plot = LinePlot::new(format!("Beats, {} (first {until:.0} s)", song.name))
        .x_label("time (s)")
        .y_label("mean joint speed (cm/s)")
        .x_range(0.0, until.max(1e-3))
        .series(Series::new(
            "ground truth",
            speed_curve(&song.real, false, until),
            TRUTH_COLOUR,
        ))
        .markers(Markers::new(
            "music beats",
            within(&song.music_beats, until),
            MUSIC_COLOUR,
            MarkerStyle::Solid,
        ))
        .markers(kinematic_markers(
            "ground truth",
            &song.real,
            TRUTH_COLOUR,
            until,
        ));
    if let Some((name, motion)) = row {
        plot = plot
            .series(Series::new(
                name,
                speed_curve(motion, false, until),
                ROW_COLOUR,
            ))
            .markers(kinematic_markers(name, motion, ROW_COLOUR, until));
    }
    plot
}

/// Joint speed (pose only) of `row` against the ground truth over the whole of `song`.
fn speed_plot(song: &EvalSong, row: Option<(&str, &PointMotion)>) -> LinePlot {
    let mut plot = LinePlot::new(format!("Joint speed, {}", song.name))
        .x_label("time (s)")
        .y_label("mean joint speed, pose only (cm/s)")
        .series(Series::new(
            "ground truth",
            speed_curve(&song.real, true, f64::INFINITY),
            TRUTH_COLOUR,
        ));
    if let Some((name, motion)) = row {
        plot = plot.series(Series::new(
            name,
            speed_curve(motion, true, f64::INFINITY),
            ROW_COLOUR,
        ));
    }
    plot
}

/// The plots of the report, `(file name, caption)`, written into `dir`; none without songs.
fn write_plots(dir: &Path, input: &EvalInput) -> Result<Vec<(String, String)>, MetricsError> {
    let Some(song) = input.songs.first() else {
        return Ok(Vec::new());
    };
    let row = input.rows.first().and_then(|r| {
        r.motions
            .first()
            .and_then(Option::as_ref)
            .map(|m| (r.name.as_str(), m))
    });
    let plots = [
        (
            "beats.png",
            beat_plot(song, row),
            "Music beats (solid) and kinematic beats (dashed) over the mean joint speed (world positions, as the kinematic beats)",
        ),
        (
            "speed.png",
            speed_plot(song, row),
            "Mean joint speed (pose only) over the whole song",
        ),
    ];
    let mut out = Vec::new();
    for (file, plot, caption) in plots {
        let path = dir.join(file);
        plot.write_png(&path).map_err(|e| MetricsError::Plot {
            path: path.display().to_string(),
            message: e.to_string(),
        })?;
        out.push((file.to_string(), caption.to_string()));
    }
    Ok(out)
}

/// Writes `bytes` to `path` through a temporary file beside it, renamed over `path`.
fn write_atomic(path: &Path, bytes: &[u8]) -> Result<(), MetricsError> {
    atomic_file::write_atomic(path, bytes).map_err(|e| MetricsError::Io {
        path: path.display().to_string(),
        message: e.to_string(),
    })
}

fn report_markdown(
    table: &EvalTable,
    input: &EvalInput,
    heading: Option<&str>,
    plots: &[(String, String)],
    sections: &str,
) -> String {
    let mut out = String::from("# Evaluation report\n\n");
    if let Some(heading) = heading {
        writeln!(out, "{heading}\n").unwrap();
    }
    write!(
        out,
        "{} songs, {} rows, {} reference dances. Every value is a mean over songs unless \
         stated; the full numbers are in `table.json`.\n\n",
        table.songs.len(),
        table.rows.len(),
        input.reference.len()
    )
    .unwrap();
    if let Some(song) = input.songs.first() {
        let row = input
            .rows
            .first()
            .map_or("no generated row", |r| r.name.as_str());
        write!(out, "## Plots ({}: ground truth and {row})\n\n", song.name).unwrap();
        for (file, caption) in plots {
            write!(out, "![{caption}]({file})\n\n*{caption}.*\n\n").unwrap();
        }
    }
    out.push_str(sections);
    out + &table.to_markdown()
}

/// Writes the report folder `dir` (created if missing): `report.md` (the tables of
/// [`EvalTable::to_markdown`] under the plots), `table.json` (the whole table) and the plots
/// `beats.png` and `speed.png` of the first song (ground truth and the first given row).
/// `sections` (markdown, e.g. about more plots the caller wrote into `dir`) goes between the
/// plots and the tables. Every file is written to a temporary file and renamed into place.
pub fn write_report(
    dir: &Path,
    table: &EvalTable,
    input: &EvalInput,
    heading: Option<&str>,
    sections: &str,
) -> Result<(), MetricsError> {
    std::fs::create_dir_all(dir).map_err(|e| MetricsError::Io {
        path: dir.display().to_string(),
        message: e.to_string(),
    })?;
    let plots = write_plots(dir, input)?;
    let json = serde_json::to_vec_pretty(table).map_err(|e| MetricsError::Io {
        path: dir.join("table.json").display().to_string(),
        message: e.to_string(),
    })?;
    write_atomic(&dir.join("table.json"), &json)?;
    write_atomic(
        &dir.join("report.md"),
        report_markdown(table, input, heading, &plots, sections).as_bytes(),
    )
}
