//! Directed dances (issue 24: `--style`, `--energy`) scored against the real dancers with the
//! metrics crate, per song and seed.
//!
//! ```sh
//! cargo run --release -p choreo-model --example directed -- DATA val 0,1,2 style=rumba \
//!     style=waltz,force energy=0.2 energy=0.5 energy=0.8 auto
//! ```
//!
//! Each configuration (`auto`; `style=S`, `,force`; `energy=E`; combined with `,`) dances
//! every song of the split with each seed; a song whose metre refuses the style is listed as
//! refused. Per row: mean joint speed (m/s... in the data's units per second), the ratios to
//! the real dancer of speed, spread (mean pose distance), jerk and foot skating, and the beat
//! alignment score against the own and a swapped song, and the share of windows the built-in
//! style classifier recognises as the asked style (the song's own without one).

use choreo_model::dance_metrics::PointMotion;
use choreo_model::dance_metrics::table::{EvalInput, EvalRow, EvalSong, evaluate};
use choreo_model::{Choreographer, DanceOptions, Direction, Method, load_choreography_pairs};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let [data, split, seeds, configs @ ..] = &args[..] else {
        return Err("usage: directed DATA train|val SEEDS(0,1,2) CONFIG...".into());
    };
    let split: choreo_model::dataset::Split = split.parse()?;
    let seeds: Vec<u64> = seeds.split(',').map(str::parse).collect::<Result<_, _>>()?;
    let only: Option<Vec<String>> = std::env::var("SONGS")
        .ok()
        .map(|s| s.split(',').map(String::from).collect());
    let pairs: Vec<_> = load_choreography_pairs(data, split)?
        .into_iter()
        .filter(|p| only.as_ref().is_none_or(|o| o.contains(&p.name)))
        .collect();
    let generator = Choreographer::builtin(Method::Choreography)?;
    let songs: Vec<EvalSong> = pairs
        .iter()
        .map(|p| EvalSong {
            name: p.name.clone(),
            style: p.style.clone().unwrap_or_default(),
            music_beats: choreo_model::audio_features::beat_track(&p.samples, p.sample_rate).times,
            real: PointMotion::from_bvh(&p.motion),
        })
        .collect();
    let mut rows = Vec::new();
    for config in configs {
        let direction = parse_direction(config)?;
        for &seed in &seeds {
            let options = DanceOptions {
                seed,
                ..DanceOptions::default()
            };
            let mut row = EvalRow {
                name: format!("{config} s{seed}"),
                asked_style: direction.style.clone(),
                ..EvalRow::default()
            };
            for pair in &pairs {
                match generator.dance_to_samples_directed(
                    &pair.samples,
                    pair.sample_rate,
                    &options,
                    &direction,
                ) {
                    Ok(dance) => {
                        if seed == seeds[0] {
                            let note = dance
                                .notes
                                .iter()
                                .filter(|n| n.starts_with("danced") || n.starts_with("counted"))
                                .cloned()
                                .collect::<Vec<_>>()
                                .join("; ");
                            eprintln!("{config} {}: {note}", pair.name);
                        }
                        row.motions.push(Some(PointMotion::from_bvh(&dance.motion)));
                    }
                    Err(error) => {
                        if seed == seeds[0] {
                            eprintln!("{config} {}: refused: {error}", pair.name);
                        }
                        row.motions.push(None);
                    }
                }
            }
            rows.push(row);
        }
    }
    let reference: Vec<PointMotion> = songs.iter().map(|s| s.real.clone()).collect();
    let classifier = choreo_model::builtin_style_classifier()?;
    let table = evaluate(&EvalInput {
        songs: &songs,
        rows: &rows,
        reference: &reference,
        style: Some(&classifier),
    });
    println!(
        "{:<28} {:<11} {:>7} {:>6} {:>6} {:>6} {:>6} {:>7} {:>7} {:>6}",
        "row", "song", "speed", "speedx", "spread", "jerkx", "skatex", "BASown", "BASswp", "style"
    );
    let show = |v: Option<f64>| v.map_or("-".to_string(), |v| format!("{v:.3}"));
    for row in &table.rows {
        for song in row.per_song.iter().filter(|s| s.available) {
            let s = &song.scores;
            println!(
                "{:<28} {:<11} {:>7} {:>6} {:>6} {:>6} {:>6} {:>7} {:>7} {:>6}",
                row.name,
                song.song,
                show(s.mean_joint_speed),
                show(s.speed_ratio),
                show(s.spread_ratio),
                show(s.jerk_ratio),
                show(s.foot_skating_ratio),
                show(s.bas_bailando.own),
                show(s.bas_bailando.swapped),
                show(s.style_share),
            );
        }
        let s = &row.mean;
        println!(
            "{:<28} {:<11} {:>7} {:>6} {:>6} {:>6} {:>6} {:>7} {:>7} {:>6}",
            row.name,
            "MEAN",
            show(s.mean_joint_speed),
            show(s.speed_ratio),
            show(s.spread_ratio),
            show(s.jerk_ratio),
            show(s.foot_skating_ratio),
            show(s.bas_bailando.own),
            show(s.bas_bailando.swapped),
            show(s.style_share),
        );
    }
    Ok(())
}

/// `auto`, or `style=S`, `force`, `energy=E` joined by `,`.
fn parse_direction(config: &str) -> Result<Direction, Box<dyn std::error::Error>> {
    let mut direction = Direction::default();
    for part in config.split(',') {
        match part.split_once('=') {
            Some(("style", style)) => direction.style = Some(style.into()),
            Some(("energy", energy)) => direction.energy = Some(energy.parse()?),
            None if part == "force" => direction.force_style = true,
            None if part == "auto" => {}
            _ => return Err(format!("{part}: not style=S, energy=E, force or auto").into()),
        }
    }
    Ok(direction)
}
