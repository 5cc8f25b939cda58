//! The tempo checks of `choreo eval --report` (a drum loop at 140 bpm; the first validation
//! song with its second part 0.8x and 1.25x the tempo) on the live dance, beside the offline
//! dance: each plot and the report's section, into a folder (issue 25).
//!
//! ```sh
//! choreo dataset import dance-with-melody $CHOREO_DATA/dance-with-melody /tmp/dwm
//! cargo run --release -p choreo-model --example live_tempo_checks -- /tmp/dwm OUT [SEED [PAIR]]
//! ```
//!
//! `OUT/live` gets the live dance's plots and `report.md`, `OUT/offline` the offline dance's.
//! `PAIR` names another pair of the data set (a training song) for the tempo changes: the
//! tracker's settings are judged on training songs, the validation song is kept for the check.

use choreo_model::dataset::Split;
use choreo_model::evaluation::LiveDancer;
use choreo_model::tempo_checks::{TempoCheck, tempo_checks, write_tempo_checks};
use choreo_model::{Choreographer, DanceOptions, Method, load_choreography_pairs};
use std::path::Path;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let [data, out, rest @ ..] = &args[..] else {
        return Err("usage: live_tempo_checks DATA_SET_DIR OUT_DIR [SEED [PAIR]]".into());
    };
    let seed: u64 = rest.first().map_or(Ok(0), |s| s.parse())?;
    let pairs = match rest.get(1) {
        None => load_choreography_pairs(data, Split::Val)?,
        Some(name) => load_choreography_pairs(data, Split::Train)?
            .into_iter()
            .filter(|p| &p.name == name)
            .collect(),
    };
    let pair = pairs
        .first()
        .ok_or("no such pair (or no validation pair)")?;
    let song = Some((pair.name.as_str(), &pair.samples[..], pair.sample_rate));
    let options = DanceOptions {
        seed,
        ..DanceOptions::default()
    };
    let generator = Choreographer::builtin(Method::Choreography)?;
    let live = LiveDancer {
        library: generator.library().ok_or("no choreography library")?,
        metre: 4,
    };
    let offline = tempo_checks(&generator, song, &options)?;
    report(&Path::new(out).join("offline"), "offline", &offline)?;
    let live = tempo_checks(&live, song, &options)?;
    report(&Path::new(out).join("live"), "live", &live)?;
    Ok(())
}

/// Writes the plots and the section, and prints each check's figures.
fn report(dir: &Path, name: &str, checks: &[TempoCheck]) -> Result<(), Box<dyn std::error::Error>> {
    std::fs::create_dir_all(dir)?;
    let section = write_tempo_checks(dir, checks)?;
    std::fs::write(dir.join("report.md"), section)?;
    for check in checks {
        println!(
            "{name:<8} {:<60} beat before {:.3} s, after {}, followed after {} bars, {:.0} % of \
             the bars kept",
            check.title.chars().take(60).collect::<String>(),
            check.before_s,
            check.after_s.map_or("-".into(), |a| format!("{a:.3} s")),
            check
                .followed_after_bars
                .map_or("-".into(), |b| format!("{b:.1}")),
            100.0 * check.bars_kept,
        );
    }
    Ok(())
}
