//! The built-in library dances to a song whose tempo changes (a drum pattern at 100 bpm for
//! 20 s, then at 130 bpm: kick on 1 and 3, snare on 2 and 4, hi-hat on the eighths, a tone on
//! each downbeat), and plots
//! how the dance follows: the song's beat period over time, the
//! period of the beats the dance was cut to, and the intervals between the dance's kinematic
//! beats (minima of its mean joint speed, as the beat alignment score finds them).
//!
//! ```sh
//! cargo run --release -p choreo-choreography --example tempo_change -- docs/tempo-change.png
//! ```

use choreography::{DanceOptions, Library, analyse_song, dance};
use metrics::PointMotion;
use render::{LinePlot, MarkerStyle, Markers, Series};

#[path = "../tests/common/drums.rs"]
mod drums;

const SR: u32 = 22_050;
const CHANGE_S: f64 = 20.0;
const SECONDS: f64 = 40.0;
const BEFORE: f64 = 0.6;
const AFTER: f64 = 60.0 / 130.0;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let out = std::env::args()
        .nth(1)
        .unwrap_or_else(|| "tempo-change.png".into());
    let library = Library::load(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../models/builtin/choreography"
    ))?;
    let song = analyse_song(&clicks(), SR, true)?;
    let made = dance(&library, &song, &DanceOptions::default())?;
    let danced: Vec<(f64, f64)> = made
        .steps
        .iter()
        .map(|s| (s.song_s[0], s.song_s[1] - s.song_s[0]))
        .filter(|(t, _)| (0.0..SECONDS).contains(t))
        .collect();
    let mut warnings = Vec::new();
    let kinematic =
        metrics::beats::kinematic_beats(&PointMotion::from_bvh(&made.motion), &mut warnings)
            .unwrap_or_default();
    let intervals: Vec<(f64, f64)> = kinematic.windows(2).map(|w| (w[0], w[1] - w[0])).collect();
    let music = vec![
        (0.0, BEFORE),
        (CHANGE_S, BEFORE),
        (CHANGE_S, AFTER),
        (SECONDS, AFTER),
    ];
    LinePlot::new("A song that speeds up from 100 to 130 bpm at 20 s")
        .x_label("time (s)")
        .y_label("seconds per beat")
        .y_range(0.0, 1.6)
        .series(Series::new("the song's beat", music, [40, 40, 40]))
        .series(Series::new(
            "beats the dance is cut to",
            danced,
            [31, 119, 180],
        ))
        .series(Series::new(
            "intervals between kinematic beats",
            intervals,
            [214, 39, 40],
        ))
        .markers(Markers::new(
            "tempo change",
            vec![CHANGE_S],
            [120, 120, 120],
            MarkerStyle::Dashed,
        ))
        .write_png(out.as_ref())?;
    println!("wrote {out}");
    Ok(())
}

/// The drum pattern, 100 bpm until the change, then 130.
fn clicks() -> Vec<f32> {
    drums::drums(SECONDS, SR, |t| if t < CHANGE_S { BEFORE } else { AFTER })
}
