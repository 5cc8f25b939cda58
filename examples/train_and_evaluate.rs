//! Retrain the default generator on a data set and score it against the real dancers and the
//! controls: what `choreo train DATA -o MODEL` and `choreo eval DATA --model MODEL` do, through
//! the facade.
//!
//! ```sh
//! choreo dataset import dance-with-melody ../shared/data/dance-with-melody dwm
//! cargo run --release --example train_and_evaluate -- dwm my-model [val|train]
//! ```

use choreo_model::dataset::Split;
use choreo_model::evaluation::{EvalOptions, evaluate_dances, evaluation_text};
use choreo_model::{Choreographer, Method, train_choreography};
use std::ops::ControlFlow;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let mut args = std::env::args().skip(1);
    let (Some(data), Some(model)) = (args.next(), args.next()) else {
        return Err("usage: train_and_evaluate DATA MODEL_DIR [val|train]".into());
    };
    let split: Split = args.next().map_or(Ok(Split::Val), |s| s.parse())?;

    // The library: every training dance cut at its beats, the transition graph, the music
    // match. The model folder is replaced whole, or left as it was on an error.
    let stats = train_choreography(&data, &model, |done, total| {
        eprint!("\ranalysed {done}/{total} songs");
        ControlFlow::Continue(())
    })?
    .ok_or("training stopped")?;
    eprintln!();
    println!(
        "{model}: {} units, {} edges ({:.1} % of the units in the largest connected part)",
        stats.units,
        stats.edges,
        100.0 * stats.largest_component
    );

    // Scored on the split's songs, beside the built-in thesis network and the controls (the
    // real dancers, the mean pose, random real motion).
    let trained = Choreographer::load(&model, Some(Method::Choreography))?;
    let options = EvalOptions {
        split,
        choreography: Some(&trained),
        thesis: None,
        generated: None,
        stretch_test: false,
        seed: 0,
        report: None,
        styles: &[],
        style_classifier: None,
    };
    let evaluation = evaluate_dances(&data, &options, |what| eprintln!("{what}"))?;
    print!("{}", evaluation_text(&evaluation));
    Ok(())
}
