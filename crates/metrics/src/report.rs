//! The evaluation table as markdown and text: the summary tables, a legend of every column,
//! the per-style and per-song tables and the warnings. The report folder with its plots is
//! `choreo-evaluation`'s (`choreo_evaluation::report`): metrics draws nothing.

use crate::table::{EvalTable, RowSummary, STRETCH_RATES, Scores, TOLERANCE};
use std::fmt::Write as _;

/// One column of a table: a header, a legend line, and where the value comes from.
struct Column<T> {
    header: &'static str,
    legend: &'static str,
    get: fn(&T) -> Option<f64>,
}

const fn col<T>(
    header: &'static str,
    legend: &'static str,
    get: fn(&T) -> Option<f64>,
) -> Column<T> {
    Column {
        header,
        legend,
        get,
    }
}

/// Liveliness and travel.
const LIVELINESS: [Column<Scores>; 8] = [
    col(
        "speed cm/s",
        "mean joint speed, root's horizontal travel removed: mean over frames and points of \\|Δq\\|·fps",
        |s| s.mean_joint_speed,
    ),
    col(
        "speed ×GT",
        "mean over songs of speed / the ground truth's speed of the same song (1 = as lively as the real dancer)",
        |s| s.speed_ratio,
    ),
    col(
        "spread cm",
        "mean distance of every point from its mean position (pose only)",
        |s| s.mean_pose_distance,
    ),
    col(
        "spread ×GT",
        "spread / the ground truth's, mean over songs",
        |s| s.spread_ratio,
    ),
    col("root cm/s", "mean horizontal speed of the root", |s| {
        s.root_speed
    }),
    col(
        "root ×GT",
        "root speed / the ground truth's, mean over songs",
        |s| s.root_speed_ratio,
    ),
    col(
        "turn °/min",
        "mean \\|Δ yaw\\| of the root, degrees a minute",
        |s| s.turning_rate,
    ),
    col(
        "turn ×GT",
        "turning rate / the ground truth's, mean over songs",
        |s| s.turning_ratio,
    ),
];

/// Music following, own song against swapped song.
const MUSIC: [Column<Scores>; 12] = [
    col(
        "BAS own",
        "Bailando's Beat Align Score against the own song's beats: mean over music beats of exp(-d²/(2·0.05²)), d (s) to the nearest kinematic beat (local minimum of the smoothed joint speed)",
        |s| s.bas_bailando.own,
    ),
    col(
        "BAS swap",
        "the same against the swapped song's beats (the next song in the list)",
        |s| s.bas_bailando.swapped,
    ),
    col(
        "BAS gap",
        "own − swapped, mean over songs: what shows that the dance listens (jitter raises BAS, not the gap)",
        |s| s.bas_bailando.gap,
    ),
    col(
        "FACT own",
        "FACT's beat alignment score: the same kernel, mean over kinematic beats of the distance to the nearest music beat",
        |s| s.bas_fact.own,
    ),
    col("FACT swap", "FACT's score against the swapped song", |s| {
        s.bas_fact.swapped
    }),
    col("FACT gap", "FACT own − swapped", |s| s.bas_fact.gap),
    col(
        "tempo ratio",
        "dominant period of the joint speed (autocorrelation peak in 0.3-4 s) / the music's beat period (median beat interval)",
        |s| s.tempo_ratio.own,
    ),
    col(
        "tempo dist",
        "\\|ratio − max(round(ratio), 1)\\| against the own song",
        |s| s.tempo_distance_to_whole.own,
    ),
    col(
        "tempo dist swap",
        "the same against the swapped song",
        |s| s.tempo_distance_to_whole.swapped,
    ),
    col(
        "tempo 5% own",
        "share of songs whose period is within 5 % of a whole number of beats (distance ≤ 0.05·max(round(ratio), 1))",
        |s| s.tempo_within_5pct.own,
    ),
    col(
        "tempo 5% swap",
        "the same share against the swapped song",
        |s| s.tempo_within_5pct.swapped,
    ),
    col(
        "slow/fast err",
        "slow/fast test: relative error \\|s − 1/r\\|·r of the time scale s from the dance of the song to the dance of the song stretched to rate r (0.8 and 1.25), mean over versions and songs",
        |s| s.slow_fast_error,
    ),
];

/// Motion quality.
const QUALITY: [Column<Scores>; 8] = [
    col(
        "jerk cm/s³",
        "mean \\|Δ³p\\|·fps³ over frames and points, world positions",
        |s| s.jerk,
    ),
    col(
        "jerk ×GT",
        "jerk / the ground truth's, mean over songs",
        |s| s.jerk_ratio,
    ),
    col(
        "PFC",
        "EDGE's Physical Foot Contact score (lower = fewer feet moving while the body accelerates)",
        |s| s.pfc,
    ),
    col(
        "PFC ×GT",
        "PFC / the ground truth's, mean over songs",
        |s| s.pfc_ratio,
    ),
    col(
        "skating",
        "share of frame steps where a foot at or below its contact height moves more than 2.5 cm horizontally",
        |s| s.foot_skating,
    ),
    col(
        "skating ×GT",
        "foot skating / the ground truth's, mean over songs",
        |s| s.foot_skating_ratio,
    ),
    col(
        "slow/fast 5%",
        "slow/fast test: share of songs with both stretched versions within 5 % of 1/rate",
        |s| s.slow_fast_within_5pct,
    ),
    col(
        "style",
        "share of the dance's 4 s windows that the style classifier (trained on real dances) recognises as the song's style, or as the asked style of a --style row; the ground truth's is the ceiling",
        |s| s.style_share,
    ),
];

/// Set-level scores of a row.
const DISTRIBUTION: [Column<RowSummary>; 5] = [
    col(
        "FID_k",
        "Fréchet distance of the kinetic features (AIST++, 5 s windows) of the row's dances to those of the reference set, both normalised by the reference's mean and deviation",
        |r| r.fid_k,
    ),
    col(
        "FID_g",
        "the same for the geometric (pose relation) features",
        |r| r.fid_g,
    ),
    col(
        "Div_k",
        "mean pairwise distance of the row's normalised kinetic feature windows",
        |r| r.div_k,
    ),
    col("Div_g", "the same for the geometric features", |r| r.div_g),
    col(
        "sensitivity",
        "mean over song pairs of mean joint distance(dance i, dance j) / the same for the real dances i, j (1 = the dances differ as much as the real ones)",
        |r| r.music_sensitivity,
    ),
];

/// The compact set of the per-style, per-song and text tables.
const KEY: [Column<Scores>; 11] = [
    col("speed ×GT", "", |s| s.speed_ratio),
    col("spread ×GT", "", |s| s.spread_ratio),
    col("BAS own", "", |s| s.bas_bailando.own),
    col("BAS gap", "", |s| s.bas_bailando.gap),
    col("tempo dist", "", |s| s.tempo_distance_to_whole.own),
    col("tempo 5% own", "", |s| s.tempo_within_5pct.own),
    col("jerk ×GT", "", |s| s.jerk_ratio),
    col("skating ×GT", "", |s| s.foot_skating_ratio),
    col("root ×GT", "", |s| s.root_speed_ratio),
    col("turn ×GT", "", |s| s.turning_ratio),
    col("style", "", |s| s.style_share),
];

/// A number with about three significant digits; `–` for a missing value.
fn number(v: Option<f64>) -> String {
    match v {
        None => "–".into(),
        Some(x) if x.abs() >= 1000.0 => format!("{x:.0}"),
        Some(x) if x.abs() >= 10.0 => format!("{x:.1}"),
        Some(x) => format!("{x:.3}"),
    }
}

/// A markdown table: one line per `(label, item)`, one column per [`Column`].
fn markdown_table<T>(first: &str, items: &[(String, &T)], columns: &[Column<T>]) -> String {
    let mut out = format!("| {first} |");
    for c in columns {
        write!(out, " {} |", c.header).unwrap();
    }
    out.push_str("\n|---|");
    out.push_str(&"---:|".repeat(columns.len()));
    out.push('\n');
    for (label, item) in items {
        write!(out, "| {} |", label.replace('|', "\\|")).unwrap();
        for c in columns {
            write!(out, " {} |", number((c.get)(item))).unwrap();
        }
        out.push('\n');
    }
    out
}

/// The legend of `columns` as a markdown list.
fn legend<T>(columns: &[Column<T>]) -> String {
    columns
        .iter()
        .map(|c| format!("- **{}**: {}.\n", c.header, c.legend))
        .collect()
}

fn row_means(table: &EvalTable) -> Vec<(String, &Scores)> {
    table
        .rows
        .iter()
        .map(|r| (r.name.clone(), &r.mean))
        .collect()
}

fn summary_markdown(table: &EvalTable) -> String {
    let means = row_means(table);
    let rows: Vec<(String, &RowSummary)> = table.rows.iter().map(|r| (r.name.clone(), r)).collect();
    let mut out = String::from("## Summary (means over songs)\n\n### Liveliness and travel\n\n");
    out += &markdown_table("row", &means, &LIVELINESS);
    out += "\n### Music following (own song against a swapped song)\n\n";
    out += &markdown_table("row", &means, &MUSIC);
    out += "\n### Quality\n\n";
    out += &markdown_table("row", &means, &QUALITY);
    out += "\n### Distribution and music sensitivity\n\n";
    out += &markdown_table("row", &rows, &DISTRIBUTION);
    write!(
        out,
        "\nFID between the two halves of the reference set ({} windows of {} s), the scale of \
         \"as good as real\": FID_k {}, FID_g {}.\n",
        table.reference_windows,
        table.features.window_s,
        number(table.fid_halves_k),
        number(table.fid_halves_g)
    )
    .unwrap();
    out
}

fn legend_markdown() -> String {
    let mut out = String::from("### Legend\n\n");
    out += &legend(&LIVELINESS);
    out += &legend(&MUSIC);
    out += &legend(&QUALITY);
    out += &legend(&DISTRIBUTION);
    write!(
        out,
        "\nRows: *ground truth* = the songs' real dances; *{}* = the real dance of each song \
         scored against the next song's beats (cyclically). \"Swapped\" for any row = the song \
         after the row's own music. A mean over songs leaves out songs where a value is \
         undefined (–); ratios are per song, then averaged. Within 5 % = {TOLERANCE} relative; \
         stretch rates {STRETCH_RATES:?}.\n",
        crate::table::SWAPPED_GROUND_TRUTH
    )
    .unwrap();
    out
}

fn per_style_markdown(table: &EvalTable) -> String {
    let styles: std::collections::BTreeSet<&String> =
        table.rows.iter().flat_map(|r| r.per_style.keys()).collect();
    let mut out = String::from("## Per style\n\n");
    for style in styles {
        let items: Vec<(String, &Scores)> = table
            .rows
            .iter()
            .filter_map(|r| r.per_style.get(style).map(|s| (r.name.clone(), s)))
            .collect();
        let n = table.songs.iter().filter(|s| &s.style == style).count();
        write!(out, "### {style} ({n} songs)\n\n").unwrap();
        out += &markdown_table("row", &items, &KEY);
        out.push('\n');
    }
    out
}

fn per_song_markdown(table: &EvalTable) -> String {
    let mut out = String::from("## Per song\n\n");
    for (i, song) in table.songs.iter().enumerate() {
        let items: Vec<(String, &Scores)> = table
            .rows
            .iter()
            .filter_map(|r| r.per_song.get(i))
            .zip(&table.rows)
            .filter(|(s, _)| s.available)
            .map(|(s, r)| (r.name.clone(), &s.scores))
            .collect();
        write!(out, "### {} ({})\n\n", song.name, song.style).unwrap();
        out += &markdown_table("row", &items, &KEY);
        out.push('\n');
    }
    out
}

fn warnings_markdown(table: &EvalTable) -> String {
    let mut out = String::from("## Warnings\n\n");
    for w in &table.warnings {
        writeln!(out, "- {w}").unwrap();
    }
    for row in &table.rows {
        let song_warnings = row
            .per_song
            .iter()
            .flat_map(|s| s.warnings.iter().map(move |w| format!("{}: {w}", s.song)));
        let all: Vec<String> = row.warnings.iter().cloned().chain(song_warnings).collect();
        if all.is_empty() {
            continue;
        }
        writeln!(out, "- **{}** ({} warnings)", row.name, all.len()).unwrap();
        for w in all.iter().take(12) {
            writeln!(out, "  - {w}").unwrap();
        }
        if all.len() > 12 {
            writeln!(out, "  - … {} more in table.json", all.len() - 12).unwrap();
        }
    }
    out
}

impl EvalTable {
    /// The table as markdown: the summary tables (means over songs), the legend of every
    /// column, a per-style and a per-song table, and the warnings.
    pub fn to_markdown(&self) -> String {
        [
            summary_markdown(self),
            legend_markdown(),
            per_style_markdown(self),
            per_song_markdown(self),
            warnings_markdown(self),
        ]
        .join("\n")
    }

    /// A compact terminal table: one line per row, the key ratios and scores.
    pub fn to_text(&self) -> String {
        let headers: Vec<&str> = std::iter::once("row")
            .chain(KEY.iter().map(|c| c.header))
            .chain(DISTRIBUTION.iter().map(|c| c.header))
            .collect();
        let lines: Vec<Vec<String>> = self
            .rows
            .iter()
            .map(|r| {
                std::iter::once(r.name.clone())
                    .chain(KEY.iter().map(|c| number((c.get)(&r.mean))))
                    .chain(DISTRIBUTION.iter().map(|c| number((c.get)(r))))
                    .collect()
            })
            .collect();
        let width = |k: usize| {
            lines
                .iter()
                .map(|l| l[k].chars().count())
                .chain([headers[k].chars().count()])
                .max()
                .unwrap_or(0)
        };
        let widths: Vec<usize> = (0..headers.len()).map(width).collect();
        let format_line = |cells: &[String]| -> String {
            let parts: Vec<String> = cells
                .iter()
                .zip(&widths)
                .enumerate()
                .map(|(k, (c, w))| {
                    if k == 0 {
                        format!("{c:<w$}")
                    } else {
                        format!("{c:>w$}")
                    }
                })
                .collect();
            parts.join("  ").trim_end().to_string()
        };
        let mut out = format_line(&headers.iter().map(|h| h.to_string()).collect::<Vec<_>>());
        out.push('\n');
        for l in &lines {
            out += &format_line(l);
            out.push('\n');
        }
        writeln!(
            out,
            "FID of reference halves: FID_k {}, FID_g {} ({} songs)",
            number(self.fid_halves_k),
            number(self.fid_halves_g),
            self.songs.len()
        )
        .unwrap();
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn numbers_have_three_significant_digits_and_a_dash_for_none() {
        assert_eq!(number(None), "–");
        assert_eq!(number(Some(0.12345)), "0.123");
        assert_eq!(number(Some(12.345)), "12.3");
        assert_eq!(number(Some(12345.6)), "12346");
    }

    #[test]
    fn a_markdown_table_has_a_header_a_rule_and_a_line_per_item() {
        let scores = Scores {
            speed_ratio: Some(1.0),
            ..Scores::default()
        };
        let text = markdown_table("row", &[("a|b".into(), &scores)], &KEY[..2]);
        let lines: Vec<&str> = text.lines().collect();
        assert_eq!(lines[0], "| row | speed ×GT | spread ×GT |");
        assert_eq!(lines[1], "|---|---:|---:|");
        assert_eq!(lines[2], "| a\\|b | 1.000 | – |");
    }
}
