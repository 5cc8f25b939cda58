//! The tempo checks of `choreo eval --report`: does the default generator's dance follow the
//! beat of a song outside the training styles, and a change of tempo?
//!
//! - **Drum loop**: a backbeat of [`audio_features::synthetic`], drums alone, at 140 bpm for
//!   30 s, a style none of
//!   the training songs has.
//! - **Tempo change**: the first validation song's first 20 s, then its next 30 s slowed down
//!   or sped up by one of the [`CHANGE_RATES`] (time-stretched, pitch kept): the beat jumps from one
//!   tempo to another.
//!
//! For each, the beat intervals the dance was cut to and the intervals between its kinematic
//! beats (the minima of its joint speed, as the beat alignment score finds them) are plotted
//! over time against the song's beat, and summarised: the beat danced before and after the
//! change, and how many bars after the change the dance keeps to the new beat.

use std::fmt::Write as _;
use std::path::Path;

use audio_features::time_stretch;
use choreography::{DanceOptions, Direction};
use metrics::PointMotion;
use render::{LinePlot, MarkerStyle, Markers, Series};

use crate::Dancer;
use crate::error::{EvalError, Result};

/// Sample rate of the drum loop.
const DRUM_SAMPLE_RATE: u32 = 22_050;
/// The drum loop's tempo.
pub const DRUM_BPM: f64 = 140.0;
/// The drum loop's length.
const DRUM_SECONDS: f64 = 30.0;
/// Where the tempo-change song changes, and how much of the song follows, before its stretch
/// (the tempo tracker takes a change for one after 12 s at the new tempo).
const CHANGE_S: f64 = 20.0;
const AFTER_CHANGE_S: f64 = 30.0;
/// The tempo of the second half against the first, one song each.
pub const CHANGE_RATES: [f64; 2] = [0.8, 1.25];
/// A danced beat interval within this share of the expected beat keeps to it.
const TOLERANCE: f64 = 0.05;

/// One song of the checks and how the dance followed its beat.
#[derive(Debug, Clone)]
pub struct TempoCheck {
    /// What the song is.
    pub title: String,
    /// The PNG file the plot is written to (in the report folder).
    pub file: &'static str,
    /// The song's beat period over time: `(time s, seconds a beat)`: the beat danced before
    /// the change, divided by the rate after it.
    pub song_beat: Vec<(f64, f64)>,
    /// Every danced beat: `(start s, interval s)`.
    pub danced: Vec<(f64, f64)>,
    /// Every interval between kinematic beats: `(start s, interval s)`.
    pub kinematic: Vec<(f64, f64)>,
    /// The time of the tempo change, if any.
    pub change_s: Option<f64>,
    /// The tempo after the change against before it (1 without a change).
    pub rate: f64,
    /// The median danced interval before the change (the whole song without one), seconds.
    pub before_s: f64,
    /// The median danced interval from two bars after the change on, seconds.
    pub after_s: Option<f64>,
    /// Bars of the new tempo after the change until the first bar whose beat (averaged over
    /// the bar) is within 5 % of `after_s` (`None`: none is).
    pub followed_after_bars: Option<f64>,
    /// Share of the bars from that one on whose beat is within 5 % of `after_s`.
    pub bars_kept: f64,
    /// Beats per bar the dance counted.
    pub beats_per_bar: usize,
}

/// A song to change the tempo of: its name, mono samples and sample rate.
pub type Song<'a> = (&'a str, &'a [f32], u32);

/// Dances the songs with `generator` (the drum loop always; the tempo changes when `song`, a
/// validation song, is longer than 20 s).
pub fn tempo_checks<D: Dancer>(
    generator: &D,
    song: Option<Song>,
    options: &DanceOptions,
) -> std::result::Result<Vec<TempoCheck>, D::Error> {
    let beat = 60.0 / DRUM_BPM;
    let drums = drum_loop(60.0 / beat, DRUM_SECONDS, DRUM_SAMPLE_RATE);
    let mut checks = vec![check(
        generator,
        &drums,
        DRUM_SAMPLE_RATE,
        None,
        format!("A drum loop at {DRUM_BPM} bpm (a style the training data does not have)"),
        "drum-loop.png",
        options,
    )?];
    for (rate, file) in CHANGE_RATES
        .into_iter()
        .zip(["tempo-slower.png", "tempo-faster.png"])
    {
        let Some((name, song, sample_rate)) = song else {
            break;
        };
        let change = (CHANGE_S * f64::from(sample_rate)) as usize;
        let end = (((CHANGE_S + AFTER_CHANGE_S) * f64::from(sample_rate)) as usize).min(song.len());
        if end <= change {
            break;
        }
        let mut samples = song[..change].to_vec();
        samples.extend(time_stretch(&song[change..end], rate).map_err(EvalError::from)?);
        checks.push(check(
            generator,
            &samples,
            sample_rate,
            Some((CHANGE_S, rate)),
            format!(
                "{name}: its first {CHANGE_S} s, then the next {AFTER_CHANGE_S} s at {rate}x the \
                 tempo"
            ),
            file,
            options,
        )?);
    }
    Ok(checks)
}

/// A backbeat played by the drums alone (kick on 1 and 3, snare on 2 and 4, hi-hat eighths).
pub fn drum_loop(bpm: f64, seconds: f64, sample_rate: u32) -> Vec<f32> {
    use audio_features::synthetic::{Groove, SongSpec, synthesize};
    synthesize(
        &SongSpec::steady(Groove::Backbeat, bpm, seconds).drums_only(),
        sample_rate,
    )
    .samples
}

/// Dances one song and measures how its beat was followed. `change`: when the tempo changes
/// and by which rate (the song's beat is drawn from the beat danced before it).
fn check<D: Dancer>(
    generator: &D,
    samples: &[f32],
    sample_rate: u32,
    change: Option<(f64, f64)>,
    title: String,
    file: &'static str,
    options: &DanceOptions,
) -> std::result::Result<TempoCheck, D::Error> {
    let dance = generator.dance_samples(samples, sample_rate, options, &Direction::default())?;
    let duration = samples.len() as f64 / f64::from(sample_rate);
    let danced: Vec<(f64, f64)> = dance
        .steps
        .iter()
        .map(|s| (s.song_s[0], s.song_s[1] - s.song_s[0]))
        .filter(|(t, _)| (0.0..duration).contains(t))
        .collect();
    let mut warnings = Vec::new();
    let kinematic =
        metrics::beats::kinematic_beats(&PointMotion::from_bvh(&dance.motion), &mut warnings)
            .unwrap_or_default();
    let kinematic: Vec<(f64, f64)> = kinematic.windows(2).map(|w| (w[0], w[1] - w[0])).collect();
    let change_s = change.map(|c| c.0);
    let rate = change.map_or(1.0, |c| c.1);
    let before_s = median(
        danced
            .iter()
            .filter(|(t, _)| *t < change_s.unwrap_or(duration))
            .map(|d| d.1),
    )
    .ok_or_else(|| EvalError::NoData(format!("{title}: no beat was danced")))?;
    let bar = dance.beats_per_bar.max(1) as f64;
    let (after_s, followed_after_bars, bars_kept) = match change_s {
        None => (None, None, 1.0),
        Some(change) => {
            let after = median(
                danced
                    .iter()
                    .filter(|(t, _)| *t >= change + 2.0 * bar * before_s / rate)
                    .map(|d| d.1),
            );
            let followed = after.map(|after| {
                // The beat averaged over each bar that starts after the change (the tracker's
                // beats jitter on stretched audio): when the first bar keeps to the new beat,
                // and how many of the later ones do.
                let bpb = dance.beats_per_bar.max(1);
                let late: Vec<f64> = danced
                    .iter()
                    .filter(|(t, _)| *t >= change)
                    .map(|d| d.0)
                    .collect();
                let bars: Vec<(f64, f64)> = late
                    .windows(bpb + 1)
                    .map(|w| (w[0], (w[bpb] - w[0]) / bpb as f64))
                    .collect();
                let keeps = |b: &&(f64, f64)| (b.1 - after).abs() <= TOLERANCE * after;
                let first = bars.iter().position(|b| keeps(&b));
                let reached = first.map(|i| ((bars[i].0 - change) / (bar * after)).max(0.0));
                let kept = first.map_or(0.0, |i| {
                    bars[i..].iter().filter(keeps).count() as f64 / (bars.len() - i) as f64
                });
                (reached, kept)
            });
            let (followed, kept) = followed.unzip();
            let kept = kept.unwrap_or(0.0);
            (after, followed.flatten(), kept)
        }
    };
    Ok(TempoCheck {
        title,
        file,
        song_beat: match change_s {
            None => vec![(0.0, before_s), (duration, before_s)],
            Some(change) => vec![
                (0.0, before_s),
                (change, before_s),
                (change, before_s / rate),
                (duration, before_s / rate),
            ],
        },
        danced,
        kinematic,
        change_s,
        rate,
        before_s,
        after_s,
        followed_after_bars,
        bars_kept,
        beats_per_bar: dance.beats_per_bar,
    })
}

fn median(values: impl Iterator<Item = f64>) -> Option<f64> {
    let mut values: Vec<f64> = values.collect();
    values.sort_by(f64::total_cmp);
    values.get(values.len() / 2).copied()
}

/// Writes each check's plot into `dir` and returns the report's section about them.
pub fn write_tempo_checks(dir: &Path, checks: &[TempoCheck]) -> Result<String> {
    let mut out = String::from("## Following the beat: a drum loop and a change of tempo\n\n");
    out.push_str(
        "The default generator dances two songs made for the check. Black: the song's beat \
         (seconds a beat); blue: the beat intervals the dance was cut to; red: the intervals \
         between its kinematic beats (minima of the joint speed).\n\n",
    );
    for check in checks {
        let top = check
            .danced
            .iter()
            .chain(&check.kinematic)
            .map(|d| d.1)
            .fold(check.before_s * 2.0, f64::max)
            .min(3.0);
        let mut plot = LinePlot::new(check.title.as_str())
            .x_label("time (s)")
            .y_label("seconds per beat")
            .y_range(0.0, top)
            .series(Series::new(
                "the song's beat",
                check.song_beat.clone(),
                [40, 40, 40],
            ))
            .series(Series::new(
                "beats the dance is cut to",
                check.danced.clone(),
                [31, 119, 180],
            ))
            .series(Series::new(
                "intervals between kinematic beats",
                check.kinematic.clone(),
                [214, 39, 40],
            ));
        if let Some(change) = check.change_s {
            plot = plot.markers(Markers::new(
                "tempo change",
                vec![change],
                [120, 120, 120],
                MarkerStyle::Dashed,
            ));
        }
        let path = dir.join(check.file);
        plot.write_png(&path).map_err(|source| EvalError::Plot {
            path: path.clone(),
            source,
        })?;
        write!(out, "![{}]({})\n\n", check.title, check.file).unwrap();
        write!(
            out,
            "*{}*: danced at {:.3} s a beat ({:.0} bpm), {} beats a bar",
            check.title,
            check.before_s,
            60.0 / check.before_s,
            check.beats_per_bar
        )
        .unwrap();
        match (check.after_s, check.followed_after_bars) {
            (Some(after), Some(bars)) => write!(
                out,
                "; after the change {after:.3} s a beat ({:.3}x the beat before, the music's \
                 {:.3}x), reached (a bar's beat within 5 % of it) {bars:.1} bars after the change; \
                 {:.0} % of the bars from then on keep to it.\n\n",
                after / check.before_s,
                1.0 / check.rate,
                100.0 * check.bars_kept
            ),
            (Some(after), None) => write!(
                out,
                "; after the change {after:.3} s a beat, which no bar keeps to within 5 %.\n\n"
            ),
            _ => write!(out, ".\n\n"),
        }
        .unwrap();
    }
    Ok(out)
}
