//! Dancing in an asked style (issue 24, `--style`): the library narrowed to the units of that
//! style's clips, its metre checked against the song's, and the song counted at the beat level
//! those units were danced at.

use std::collections::BTreeMap;

use crate::error::{ChoreographyError, Result};
use crate::graph::Graph;
use crate::library::Library;
use crate::music::SongAnalysis;

/// A library narrowed to one style, with the song as that style dances it.
pub(crate) struct Styled {
    /// The units (and clips) of the style only, reindexed; its graph keeps the edges between
    /// them.
    pub library: Library,
    /// The song, its bars regrouped into the style's metre when forced.
    pub song: SongAnalysis,
    /// Beats per bar: the metre of the style's units.
    pub metre: usize,
    /// For each unit of `library`, its index in the full library.
    pub original_units: Vec<usize>,
}

/// The styles of `library`'s clips, sorted, each once.
pub fn library_styles(library: &Library) -> Vec<String> {
    let mut styles: Vec<String> = library
        .clips
        .iter()
        .filter_map(|c| c.style.clone())
        .collect();
    styles.sort();
    styles.dedup();
    styles
}

/// Whether a song heard in `song_metre` beats a bar can be danced in a style of `style_metre`:
/// the same metre, or two and four (a bar of two is half a bar of four, as the default
/// generator dances it).
pub fn metre_fits(song_metre: usize, style_metre: usize) -> bool {
    song_metre == style_metre
        || (song_metre.max(style_metre) == 4 && song_metre.min(style_metre) == 2)
}

/// `library` narrowed to `style`, and `song` as it will be danced in it. Errors: a library
/// without styles, an unknown style (listing the library's), and a style whose metre does not
/// fit the song's unless `force` (then the song's beats are regrouped into bars of the style's
/// metre from its first downbeat). A song whose metre is uncertain takes the style's. What was
/// decided and why goes into `notes`.
pub(crate) fn in_style(
    library: &Library,
    song: &SongAnalysis,
    style: &str,
    force: bool,
    notes: &mut Vec<String>,
) -> Result<Styled> {
    let styles = library_styles(library);
    let bad = |expected: String| {
        Err(ChoreographyError::Style(format!(
            "option `style` = {style:?}: {expected}"
        )))
    };
    if styles.is_empty() {
        return bad(
            "the library's clips have no styles (it was built before clips kept them): \
             rebuild it with `choreo train` on a data set whose pairs name their style"
                .into(),
        );
    }
    if !styles.iter().any(|s| s == style) {
        return bad(format!(
            "not a style of the library; its styles are {}",
            styles.join(", ")
        ));
    }
    let (library, original_units) = restrict(library, style);
    let metre = style_metre(&library);
    let heard = song.beats_per_bar;
    let uncertain = song.metre_confidence < crate::synth::UNCERTAIN_METRE;
    let mut song = song.clone();
    if !metre_fits(heard, metre) {
        if uncertain {
            notes.push(format!(
                "the song's metre is uncertain (heard {heard} beats a bar, confidence {:.2}): \
                 danced in {metre}, the metre of {style}",
                song.metre_confidence
            ));
        } else if force {
            notes.push(format!(
                "the song is in {heard} beats a bar, {style} in {metre}: forced, its beats \
                 regrouped into bars of {metre} from its first downbeat"
            ));
        } else {
            return Err(ChoreographyError::StyleMetre {
                style: style.to_string(),
                style_metre: metre,
                song_metre: heard,
                confidence: song.metre_confidence,
            });
        }
        song = regrouped(&song, metre);
    }
    let song = at_style_tempo(&library, &song, notes);
    notes.push(format!(
        "danced {style} (asked), {metre} beats a bar, {} of the library's units",
        library.units.len()
    ));
    Ok(Styled {
        library,
        song,
        metre,
        original_units,
    })
}

/// In words, the style the beats of `path` (units of `library`) were mostly danced in, when
/// none was asked: the one the song's metre and tempo chose. `None` for a library without
/// styles.
pub(crate) fn chosen_style_note(library: &Library, path: &[usize], metre: usize) -> Option<String> {
    let (style, beats) = main_style(library, path)?;
    Some(format!(
        "danced {style} ({:.0} % of the beats; style auto: chosen by the song's metre, {metre} \
         beats a bar, and tempo)",
        100.0 * beats as f64 / path.len().max(1) as f64
    ))
}

/// The style most beats of `path` (units of `library`) are danced in, and how many beats;
/// `None` for a library without styles or an empty path.
pub(crate) fn main_style<'a>(library: &'a Library, path: &[usize]) -> Option<(&'a str, usize)> {
    let mut counts: BTreeMap<&str, usize> = BTreeMap::new();
    for &unit in path {
        let style = library.clips[library.units[unit].clip].style.as_deref()?;
        *counts.entry(style).or_default() += 1;
    }
    counts
        .into_iter()
        .max_by(|a, b| a.1.cmp(&b.1).then(b.0.cmp(a.0)))
}

/// The library of `style`'s clips and units only (every clip that is not of the style
/// dropped, indices renumbered, edges to dropped units removed), and for each kept unit its
/// index in `library`.
fn restrict(library: &Library, style: &str) -> (Library, Vec<usize>) {
    let clip_map: Vec<Option<usize>> = {
        let mut next = 0;
        library
            .clips
            .iter()
            .map(|c| {
                (c.style.as_deref() == Some(style)).then(|| {
                    next += 1;
                    next - 1
                })
            })
            .collect()
    };
    let original_units: Vec<usize> = (0..library.units.len())
        .filter(|&u| clip_map[library.units[u].clip].is_some())
        .collect();
    let mut unit_map = vec![None; library.units.len()];
    for (new, &old) in original_units.iter().enumerate() {
        unit_map[old] = Some(new);
    }
    let units = original_units
        .iter()
        .map(|&old| {
            let mut unit = library.units[old].clone();
            unit.clip = clip_map[unit.clip].unwrap_or_default();
            unit.next = unit.next.and_then(|n| unit_map[n]);
            unit
        })
        .collect();
    let edges = original_units
        .iter()
        .map(|&old| {
            library.graph.edges[old]
                .iter()
                .filter_map(|e| unit_map[e.to].map(|to| crate::graph::Edge { to, ..*e }))
                .collect()
        })
        .collect();
    let mut narrowed = library.clone();
    narrowed.clips = library
        .clips
        .iter()
        .zip(&clip_map)
        .filter(|(_, kept)| kept.is_some())
        .map(|(c, _)| c.clone())
        .collect();
    narrowed.units = units;
    narrowed.graph = Graph { edges };
    narrowed.unit_music = original_units
        .iter()
        .map(|&u| library.unit_music[u])
        .collect();
    narrowed.unit_motion = original_units
        .iter()
        .map(|&u| library.unit_motion[u])
        .collect();
    narrowed.unit_bias = Vec::new();
    (narrowed, original_units)
}

/// The metre most of `library`'s units are in (the fewest beats on a tie; 4 when it has none).
fn style_metre(library: &Library) -> usize {
    let mut counts = BTreeMap::new();
    for unit in &library.units {
        *counts.entry(unit.beats_per_bar).or_insert(0usize) += 1;
    }
    counts
        .into_iter()
        .max_by(|a, b| a.1.cmp(&b.1).then(b.0.cmp(&a.0)))
        .map_or(4, |(metre, _)| metre)
}

/// `song` with its beats grouped into bars of `metre`, the first downbeat kept: the beat grid
/// `--force` dances a style of another metre on.
pub(crate) fn regrouped(song: &SongAnalysis, metre: usize) -> SongAnalysis {
    let first_downbeat = song.downbeat_phase % song.beats_per_bar.max(1);
    SongAnalysis {
        beats_per_bar: metre,
        downbeat_phase: first_downbeat % metre,
        ..song.clone()
    }
}

/// The song counted at the beat level (its own, half or double) nearest the style's own beat:
/// the one whose median period is closest, on a log scale, to the median period of the
/// style's units. One style's units gather round one tempo (unlike the whole library's 4/4
/// units, which [`crate::synth`]'s choice counts instead), so their median is a fair guide.
fn at_style_tempo(library: &Library, song: &SongAnalysis, notes: &mut Vec<String>) -> SongAnalysis {
    let (Some(period), Some(style_period)) = (song.median_period(), median_unit_period(library))
    else {
        return song.clone();
    };
    let distance = |beat: f64| (style_period / beat).ln().abs();
    let (own, half, double) = (
        distance(period),
        distance(2.0 * period),
        distance(period / 2.0),
    );
    if half < own && half <= double && song.intervals() >= 4 {
        notes.push(format!(
            "counted at half tempo ({:.0} bpm): the style's beat is {:.2} s",
            30.0 / period,
            style_period
        ));
        crate::synth::within_song(song.at_half_tempo())
    } else if double < own && double < half {
        notes.push(format!(
            "counted at double tempo ({:.0} bpm): the style's beat is {:.2} s",
            120.0 / period,
            style_period
        ));
        crate::synth::within_song(song.at_double_tempo())
    } else {
        song.clone()
    }
}

/// The median beat period of `library`'s units, seconds.
fn median_unit_period(library: &Library) -> Option<f64> {
    let mut periods: Vec<f64> = library.units.iter().map(|u| u.end_s - u.start_s).collect();
    periods.sort_by(f64::total_cmp);
    periods.get(periods.len() / 2).copied()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn two_and_four_fit_three_fits_only_three() {
        assert!(metre_fits(4, 4) && metre_fits(3, 3) && metre_fits(2, 4) && metre_fits(4, 2));
        assert!(!metre_fits(3, 4) && !metre_fits(4, 3) && !metre_fits(2, 3));
    }

    #[test]
    fn regrouping_keeps_the_first_downbeat() {
        let song = SongAnalysis {
            duration_s: 6.0,
            tempo_bpm: 120.0,
            beats: (0..13).map(|i| 0.5 * i as f64).collect(),
            beats_per_bar: 4,
            downbeat_phase: 2,
            metre_confidence: 0.9,
            warnings: Vec::new(),
            descriptors: vec![[0.0; crate::music::MUSIC_DIM]; 12],
        };
        let three = regrouped(&song, 3);
        // Beat 2 was the first downbeat; in threes, 2, 5, 8 and 11 are.
        let downbeats: Vec<usize> = (0..12).filter(|&k| three.bar_position(k) == 0).collect();
        assert_eq!(downbeats, vec![2, 5, 8, 11]);
        assert_eq!(three.beats, song.beats);
    }
}
