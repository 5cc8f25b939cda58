//! The evaluation as text: the split's heading, the table, the style confusion, the novelty
//! figures and the dances not scored.

use dataset::Split;

use crate::dances::DanceEvaluation;
use crate::style::confusion_text;

/// The table as text, with the novelty figures below it.
pub fn evaluation_text(evaluation: &DanceEvaluation) -> String {
    let mut text = format!("{}\n", split_heading(evaluation));
    text.push_str(&evaluation.table.to_text());
    text.push_str(&confusion_text(&evaluation.table));
    text.push_str("\nnovelty of the default generator (choreography):\n");
    for n in &evaluation.novelty {
        text.push_str(&format!(
            "  {:<12} {:>5.1} training dances a minute, unchanged stretches: median {:.1} bars, longest {:.1} bars\n",
            n.song, n.sequences_per_minute, n.median_copy_bars, n.longest_copy_bars
        ));
    }
    if !evaluation.not_scored.is_empty() {
        text.push_str("\ngenerated dances not scored:\n");
        for n in &evaluation.not_scored {
            text.push_str(&format!("  {:<12} {}: {}\n", n.song, n.file, n.reason));
        }
    }
    text
}

/// The line above a split's table: which songs were danced, and what they mean.
pub fn split_heading(evaluation: &DanceEvaluation) -> String {
    let songs = evaluation.table.songs.len();
    let what = match evaluation.split {
        Split::Train => "the songs a model trained on this data set learned from, not new music",
        Split::Val => "songs that no model trained on this data set saw",
        Split::Test => "held-out test songs",
    };
    format!(
        "== split {}: {songs} song{} ({what}); FID against all real dances ==",
        evaluation.split.name(),
        if songs == 1 { "" } else { "s" }
    )
}
