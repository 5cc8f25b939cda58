//! A picture of how a song's rhythm was heard (`choreo beats --plot`): three panels over the
//! same stretch of time, stacked in one PNG.
//!
//! 1. the onset function the beats were tracked on, with the tracked beats (solid) and
//!    downbeats (thick), and the reference beats and downbeats (dashed) when there are some;
//! 2. the local tempo of the tracked beats and of the reference's, beats per minute over time;
//! 3. the song's mean tempogram (its onset autocorrelation) over tempo, with the chosen tempo.

use std::path::Path;

use audio_features::rhythm::RhythmAnalysis;
use tiny_skia::{Pixmap, PixmapPaint, Transform};

use crate::error::{RenderError, Result};
use crate::plot::{LinePlot, MarkerStyle, Markers, Series};

/// Beats and downbeats from elsewhere (an annotation, another tracker), seconds.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct ReferenceBeats {
    /// Its name in the legend.
    pub name: String,
    /// Beat times.
    pub beats: Vec<f64>,
    /// Downbeat times.
    pub downbeats: Vec<f64>,
}

const TRACKED: [u8; 3] = [200, 40, 40];
const REFERENCE: [u8; 3] = [40, 110, 200];
const ONSET: [u8; 3] = [90, 90, 90];
const WIDTH: u32 = 1200;
const PANEL_HEIGHT: u32 = 300;

/// The three panels of `analysis` between `from_s` and `to_s` (clamped to the song), titled
/// `title`, with `reference` over them when given.
pub fn rhythm_plot(
    analysis: &RhythmAnalysis,
    reference: Option<&ReferenceBeats>,
    title: &str,
    (from_s, to_s): (f64, f64),
) -> Result<Pixmap> {
    let rhythm = &analysis.rhythm;
    let rate = analysis.frames.frame_rate;
    let end = rhythm.duration_s.max(1e-3);
    let (from, to) = (from_s.clamp(0.0, end), to_s.clamp(0.0, end));
    let (from, to) = if to > from { (from, to) } else { (0.0, end) };
    let inside = |times: &[f64]| -> Vec<f64> {
        times
            .iter()
            .copied()
            .filter(|t| (from..=to).contains(t))
            .collect()
    };

    let first = (from * rate) as usize;
    let last = ((to * rate) as usize).min(analysis.onset.len());
    let onset: Vec<(f64, f64)> = (first..last)
        .map(|t| (t as f64 / rate, f64::from(analysis.onset[t])))
        .collect();
    let mut panel = LinePlot::new(format!(
        "{title}: {:.1} bpm, {} (metre confidence {:.2})",
        rhythm.tempo_bpm,
        rhythm.time_signature(),
        rhythm.metre_confidence
    ))
    .x_label("time (s)")
    .y_label("onset strength")
    .size(WIDTH, PANEL_HEIGHT)
    .x_range(from, to)
    .series(Series::new("onset function", onset, ONSET))
    .markers(Markers::new(
        "beats",
        inside(&rhythm.beats),
        TRACKED,
        MarkerStyle::Solid,
    ))
    .markers(Markers::new(
        "downbeats",
        inside(&rhythm.downbeats),
        [120, 0, 0],
        MarkerStyle::Solid,
    ));
    if let Some(reference) = reference {
        panel = panel
            .markers(Markers::new(
                format!("{} beats", reference.name),
                inside(&reference.beats),
                REFERENCE,
                MarkerStyle::Dashed,
            ))
            .markers(Markers::new(
                format!("{} downbeats", reference.name),
                inside(&reference.downbeats),
                [0, 40, 140],
                MarkerStyle::Dashed,
            ));
    }

    // Both tempi the same way: 60 over the mean interval of 8 beats (the tracker's own local
    // period lies on a grid of 1 % steps).
    let tracked_tempo = local_tempo(&rhythm.beats, from, to);
    let reference_tempo = reference.map(|r| local_tempo(&r.beats, from, to));
    let all: Vec<f64> = tracked_tempo
        .iter()
        .chain(reference_tempo.iter().flatten())
        .map(|p| p.1)
        .collect();
    let (lo, hi) = all
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), &v| {
            (lo.min(v), hi.max(v))
        });
    let mut tempo = LinePlot::new("local tempo (8 beats)")
        .x_label("time (s)")
        .y_label("bpm")
        .size(WIDTH, PANEL_HEIGHT)
        .x_range(from, to)
        .series(Series::new("tracked", tracked_tempo, TRACKED));
    if lo.is_finite() && hi.is_finite() {
        // At least ±10 %, so that a steady tempo reads as steady.
        tempo = tempo.y_range((lo * 0.9).min(hi * 0.8), (hi * 1.1).max(lo * 1.2));
    }
    if let (Some(reference), Some(points)) = (reference, reference_tempo) {
        tempo = tempo.series(Series::new(reference.name.clone(), points, REFERENCE));
    }

    let autocorrelation: Vec<(f64, f64)> = analysis
        .track
        .autocorrelation
        .iter()
        .enumerate()
        .skip(1)
        .map(|(lag, &value)| (60.0 * rate / lag as f64, value))
        .filter(|(bpm, _)| (40.0..=240.0).contains(bpm))
        .collect();
    let mut chosen = vec![rhythm.tempo_bpm];
    chosen.retain(|bpm| *bpm > 0.0);
    let tempogram = LinePlot::new("mean tempogram (onset autocorrelation by tempo)")
        .x_label("tempo (bpm)")
        .y_label("autocorrelation")
        .size(WIDTH, PANEL_HEIGHT)
        .x_range(40.0, 240.0)
        .series(Series::new("autocorrelation", autocorrelation, ONSET))
        .markers(Markers::new(
            "tracked tempo",
            chosen,
            TRACKED,
            MarkerStyle::Solid,
        ));
    stack(&[panel, tempo, tempogram])
}

/// The tempo of `beats` between `from` and `to`: 60 over the mean interval of 8 beats, at the
/// middle of each window of 8.
fn local_tempo(beats: &[f64], from: f64, to: f64) -> Vec<(f64, f64)> {
    beats
        .windows(9)
        .map(|w| ((w[0] + w[8]) / 2.0, 60.0 * 8.0 / (w[8] - w[0])))
        .filter(|(t, _)| (from..=to).contains(t))
        .collect()
}

/// The plots drawn one under the other.
fn stack(plots: &[LinePlot]) -> Result<Pixmap> {
    let panels: Vec<Pixmap> = plots.iter().map(LinePlot::render).collect::<Result<_>>()?;
    let width = panels.iter().map(Pixmap::width).max().unwrap_or(1);
    let height = panels.iter().map(Pixmap::height).sum::<u32>();
    let mut out = Pixmap::new(width, height).ok_or(RenderError::ImageSize { width, height })?;
    let mut top = 0;
    for panel in &panels {
        out.draw_pixmap(
            0,
            top as i32,
            panel.as_ref(),
            &PixmapPaint::default(),
            Transform::identity(),
            None,
        );
        top += panel.height();
    }
    Ok(out)
}

/// [`rhythm_plot`] written as a PNG at `path` (atomically).
pub fn write_rhythm_plot(
    path: &Path,
    analysis: &RhythmAnalysis,
    reference: Option<&ReferenceBeats>,
    title: &str,
    window: (f64, f64),
) -> Result<()> {
    crate::sheet::write_png(&rhythm_plot(analysis, reference, title, window)?, path)
}

#[cfg(test)]
mod tests {
    use super::*;
    use audio_features::rhythm::analyse_rhythm;
    use audio_features::synthetic::{Groove, SongSpec, synthesize};

    #[test]
    fn the_three_panels_stack_into_one_picture() {
        let song = synthesize(&SongSpec::steady(Groove::Waltz, 90.0, 20.0), 22_050);
        let analysis = analyse_rhythm(&song.samples, song.sample_rate);
        let reference = ReferenceBeats {
            name: "truth".into(),
            beats: song.beats.clone(),
            downbeats: song.downbeats.clone(),
        };
        let picture = rhythm_plot(&analysis, Some(&reference), "waltz", (5.0, 15.0)).unwrap();
        assert_eq!(
            (picture.width(), picture.height()),
            (WIDTH, 3 * PANEL_HEIGHT)
        );
        // Not blank: each panel drew lines in the tracked colour (the beats over the onset
        // function, the tracked tempo, the chosen tempo over the tempogram).
        let width = picture.width() as usize;
        let rows_per_panel = PANEL_HEIGHT as usize;
        let red_in_panel: Vec<usize> = (0..3)
            .map(|panel| {
                picture.pixels()
                    [panel * rows_per_panel * width..(panel + 1) * rows_per_panel * width]
                    .iter()
                    // Reddish: a thin line's edges are blended with the white behind it.
                    .filter(|p| {
                        let (r, g, b) = (
                            i32::from(p.red()),
                            i32::from(p.green()),
                            i32::from(p.blue()),
                        );
                        r > 120 && r - g > 60 && r - b > 60
                    })
                    .count()
            })
            .collect();
        assert!(
            red_in_panel.iter().all(|&red| red > 150),
            "red pixels per panel: {red_in_panel:?}"
        );
    }
}
