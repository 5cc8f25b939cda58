//! Synthesis: a path through the graph over the song's beats, chosen by beam search
//! (`search`), then every unit time-warped onto its beat interval, placed on the floor where
//! the previous one ended, and blended into its predecessor (`motion`); here the options, the
//! metre and beat level the song is danced at, and a direction's steps in order.

use bvh::Bvh;
use rotations::EulerOrder;
use serde::Serialize;

use crate::direction::Direction;
use crate::error::{ChoreographyError, Result};
use crate::library::Library;
use crate::matching::MatchKind;
use crate::motion::{lock_feet_of, render, smooth, to_bvh};
use crate::music::SongAnalysis;
use crate::search::search;

/// The Euler order of generated BVH files (the thesis's and the data set's).
pub const ROTATION_ORDER: EulerOrder = EulerOrder::ZXY;

/// How a dance is made.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct DanceOptions {
    /// The same seed and song give the same dance.
    pub seed: u64,
    /// Frames per second of the output.
    pub fps: f64,
    /// The music-to-motion match.
    pub matching: MatchKind,
    /// Paths kept by the beam search.
    pub beam_width: usize,
    /// Seconds over which a jump between units is blended away.
    pub blend_s: f64,
    /// Longest stretch, in bars, copied unchanged from one training dance.
    pub max_copy_bars: usize,
    /// A unit is not used again within this many bars.
    pub no_repeat_bars: usize,
    /// Weight of the music match.
    pub match_weight: f64,
    /// Weight of the transition distance (per graph threshold).
    pub transition_weight: f64,
    /// Weight of leaving the training floor area (per 50 cm, squared).
    pub floor_weight: f64,
    /// Weight of the seeded random variation.
    pub variation_weight: f64,
    /// Cost of jumping into a training dance already used within the last `revisit_bars`.
    pub revisit_weight: f64,
    /// How many bars back a jump into the same training dance counts as a revisit.
    pub revisit_bars: usize,
    /// Weight of a unit's ends lying on motion beats (per end): the dance settles on the
    /// song's beats. Measured on the validation songs (built-in library): 0.5 raises the beat
    /// alignment score from 0.141 to 0.197 (0.028 to 0.058 above a swapped song's; the real
    /// dancers' 0.107) and the songs whose motion period is a whole number of beats from 3 of 4
    /// to 4, at a jerk of 1.18x the real dancers' instead of 1.07x; 1.0 gives 0.255 at 1.27x.
    /// Not used by [`MatchKind::Random`].
    pub settle_weight: f64,
    /// Standard deviation, in seconds, of a Gaussian smoothing of the rendered motion (0: none):
    /// takes out the frame-to-frame noise of the captures (marker noise through inverse
    /// kinematics) and the corners of warps and joins. Measured on the validation songs, 0.025 s
    /// brings the jerk from 1.48x to 1.16x the real dancers' and the joint speed from 1.23x to
    /// 1.21x, skating from 1.44x to 1.48x; 0.05 s would make it smoother than the captures.
    pub smoothing_s: f64,
    /// Pin feet that are on the floor (two-bone IK on the legs), so that blends and time
    /// warps do not make them slide.
    pub lock_feet: bool,
    /// Weight of a unit's beat period differing from the song's (per 10 %, squared): a unit
    /// warped far from its own tempo moves unnaturally fast or slow. Not used by
    /// [`MatchKind::Random`], which ignores the music.
    pub tempo_weight: f64,
}

impl Default for DanceOptions {
    fn default() -> Self {
        DanceOptions {
            seed: 0,
            fps: 26.0,
            matching: MatchKind::default(),
            beam_width: 32,
            blend_s: 0.3,
            max_copy_bars: 4,
            no_repeat_bars: 4,
            match_weight: 1.0,
            transition_weight: 1.0,
            floor_weight: 1.0,
            variation_weight: 0.5,
            tempo_weight: 1.0,
            lock_feet: true,
            revisit_weight: 1.0,
            revisit_bars: 8,
            settle_weight: 0.5,
            smoothing_s: 0.025,
        }
    }
}

impl DanceOptions {
    fn validate(&self) -> Result<()> {
        let bad = |name: &'static str, value: String, expected: &'static str| {
            Err(ChoreographyError::Option {
                name,
                value,
                expected,
            })
        };
        if !(self.fps.is_finite() && (1.0..=240.0).contains(&self.fps)) {
            return bad("fps", self.fps.to_string(), "between 1 and 240");
        }
        if !(1..=4096).contains(&self.beam_width) {
            return bad(
                "beam_width",
                self.beam_width.to_string(),
                "between 1 and 4096",
            );
        }
        if !(self.smoothing_s.is_finite() && (0.0..=1.0).contains(&self.smoothing_s)) {
            return bad(
                "smoothing_s",
                self.smoothing_s.to_string(),
                "between 0 and 1 second",
            );
        }
        if !(self.blend_s.is_finite() && (0.0..=2.0).contains(&self.blend_s)) {
            return bad(
                "blend_s",
                self.blend_s.to_string(),
                "between 0 and 2 seconds",
            );
        }
        if self.max_copy_bars == 0 {
            return bad("max_copy_bars", "0".into(), "at least 1");
        }
        let weights = [
            self.match_weight,
            self.transition_weight,
            self.floor_weight,
            self.variation_weight,
            self.tempo_weight,
            self.revisit_weight,
            self.settle_weight,
        ];
        if weights.iter().any(|w| !(w.is_finite() && *w >= 0.0)) {
            return bad("weights", format!("{weights:?}"), "finite and not negative");
        }
        Ok(())
    }
}

/// One beat of a generated dance: which unit danced it, and when.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Step {
    /// The unit's index in the library.
    pub unit: usize,
    /// The training dance it comes from.
    pub clip: String,
    /// Its time span in that dance, seconds.
    pub source_s: [f64; 2],
    /// The beat interval of the song it was warped onto, seconds.
    pub song_s: [f64; 2],
    /// Whether it continues the previous step's dance unchanged.
    pub continues: bool,
}

/// A generated dance and how it was made.
#[derive(Debug, Clone)]
pub struct Dance {
    /// The motion, with root translation, in ZXY order.
    pub motion: Bvh,
    /// The units, one per beat interval of the song.
    pub steps: Vec<Step>,
    /// Beats per bar it danced in.
    pub beats_per_bar: usize,
    /// How the song was heard and what was chosen where it was unclear, in words: its tempo
    /// and metre, a metre chosen by the priors, the analysis's warnings.
    pub notes: Vec<String>,
}

/// Dances `library`'s units to `song` (analysed with its beats covering the whole song).
pub fn dance(library: &Library, song: &SongAnalysis, options: &DanceOptions) -> Result<Dance> {
    dance_directed(library, song, options, &Direction::default())
}

/// Dances `library`'s units to `song` as `direction` asks (style, energy, floor area, key
/// poses); [`dance`] with a default direction.
pub fn dance_directed(
    library: &Library,
    song: &SongAnalysis,
    options: &DanceOptions,
    direction: &Direction,
) -> Result<Dance> {
    options.validate()?;
    crate::energy::check(direction.energy)?;
    // The area is checked before anything is danced (centred on the dance's start later).
    let area = direction
        .area
        .map(|a| crate::area::AreaGuide::new(library, &a, [0.0, 0.0]))
        .transpose()?;
    check_danceable(library, song)?;
    let mut notes = vec![format!(
        "heard {:.1} bpm, {} beats a bar (metre confidence {:.2})",
        song.tempo_bpm, song.beats_per_bar, song.metre_confidence
    )];
    notes.extend(song.warnings.iter().cloned());
    // An asked style narrows the library and counts the song for it; else the song's metre
    // and tempo choose among all units.
    let styled = match &direction.style {
        Some(style) => Some(crate::style::in_style(
            library,
            song,
            style,
            direction.force_style,
            &mut notes,
        )?),
        None => None,
    };
    let (library, counted, metre) = match &styled {
        Some(styled) => (&styled.library, styled.song.clone(), styled.metre),
        None => {
            let metre = auto_metre(library, song, &mut notes);
            (library, at_dance_tempo(library, song, metre), metre)
        }
    };
    let energised = direction.energy.map(|energy| {
        let kept = kept_style(library, &counted, metre, options, energy, styled.is_some());
        crate::energy::energised(library, energy, kept.as_deref())
    });
    let library = energised.as_ref().unwrap_or(library);
    if let Some(energy) = direction.energy {
        notes.push(format!("energy {energy:.2}"));
    }
    let song = &counted;
    let keys = (!direction.keys.is_empty())
        .then(|| crate::keys::KeyGuide::new(library, song, &direction.keys, options.fps))
        .transpose()?;
    let path = search(library, song, metre, options, area, keys.as_ref());
    if styled.is_none() {
        notes.extend(crate::style::chosen_style_note(library, &path, metre));
    }
    let staging = Staging {
        energy: direction.energy,
        area,
        keys: keys.as_ref(),
    };
    let motion = motion_of(library, song, &path, options, &staging)?;
    let original_units = styled.as_ref().map(|styled| &styled.original_units[..]);
    Ok(Dance {
        motion,
        steps: steps_of(library, song, &path, original_units),
        beats_per_bar: metre,
        notes,
    })
}

/// A library loaded from files has units, clips and an edge list for each (the loader checks
/// it); one built in code may not. A song needs a beat interval to be danced to.
fn check_danceable(library: &Library, song: &SongAnalysis) -> Result<()> {
    if library.units.is_empty()
        || library.clips.is_empty()
        || library.graph.edges.len() != library.units.len()
    {
        return Err(ChoreographyError::NoData(
            "the library has no units, or no edge list for each".into(),
        ));
    }
    if song.intervals() == 0 || song.duration_s <= 0.0 {
        return Err(ChoreographyError::Song("no beat interval to dance".into()));
    }
    Ok(())
}

/// Without an asked style, a calmer or livelier dance keeps the style the song's default dance
/// takes: the energy changes how that dance is danced, not which dance it is (the liveliest
/// units are mostly one style's; see the `energy` module). `None` when a style was asked or
/// the energy is the default's.
fn kept_style(
    library: &Library,
    song: &SongAnalysis,
    metre: usize,
    options: &DanceOptions,
    energy: f64,
    style_asked: bool,
) -> Option<String> {
    if style_asked || energy == 0.5 {
        return None;
    }
    let plain = search(library, song, metre, options, None, None);
    crate::style::main_style(library, &plain).map(|(style, _)| style.to_string())
}

/// What a direction does to the motion once its units are chosen.
struct Staging<'a> {
    energy: Option<f64>,
    area: Option<crate::area::AreaGuide>,
    keys: Option<&'a crate::keys::KeyGuide>,
}

/// The motion of `path`: its units rendered on the beats, enlarged for an energy, smoothed,
/// moved to the keys' positions and into the area, its feet locked, the key poses met.
fn motion_of(
    library: &Library,
    song: &SongAnalysis,
    path: &[usize],
    options: &DanceOptions,
    staging: &Staging,
) -> Result<Bvh> {
    let (mut rotations, mut roots) = render(library, song, path, options);
    if let Some(energy) = staging.energy {
        crate::energy::enlarge(&mut rotations, energy, options.fps);
    }
    smooth(
        &mut rotations,
        &mut roots,
        options.smoothing_s * options.fps,
    );
    // Where the dance starts on the floor: the area's centre, the origin of key positions.
    let origin = [roots[0].x, roots[0].z];
    if let Some(keys) = staging.keys {
        keys.apply_positions(&mut roots, origin);
    }
    if let Some(area) = staging.area {
        area.centred(origin).contain(&mut roots);
    }
    if options.lock_feet {
        lock_feet_of(library, &mut rotations, &roots, options.fps);
    }
    if let Some(keys) = staging.keys {
        keys.apply_poses(&mut rotations);
    }
    to_bvh(library, rotations, &roots, options.fps)
}

/// One step per beat of `path`, naming each unit as the caller's library numbers it
/// (`original_units` maps a style's narrowed library back).
fn steps_of(
    library: &Library,
    song: &SongAnalysis,
    path: &[usize],
    original_units: Option<&[usize]>,
) -> Vec<Step> {
    path.iter()
        .enumerate()
        .map(|(k, &unit)| {
            let u = &library.units[unit];
            Step {
                unit: original_units.map_or(unit, |original| original[unit]),
                clip: library.clips[u.clip].name.clone(),
                source_s: [u.start_s, u.end_s],
                song_s: [song.beats[k], song.beats[k + 1]],
                continues: k > 0 && library.units[path[k - 1]].next == Some(unit),
            }
        })
        .collect()
}

/// The metre the song is danced in when no style is asked: the song's, or the priors' where
/// it is uncertain, among the metres the library has units in.
fn auto_metre(library: &Library, song: &SongAnalysis, notes: &mut Vec<String>) -> usize {
    let wanted = match prior_metre(library, song) {
        Some((prior, why)) if prior != song.beats_per_bar => {
            notes.push(why);
            prior
        }
        _ => song.beats_per_bar,
    };
    let metre = chosen_metre(library, wanted);
    if metre != wanted {
        notes.push(format!(
            "the library has no units in {wanted} beats a bar: danced in {metre}"
        ));
    }
    metre
}

/// Below this metre confidence the music does not say whether it is in three or in four.
pub const UNCERTAIN_METRE: f64 = 0.25;

/// The metre the priors favour when the music leaves it uncertain, and why in words: of the
/// library's units whose beat lies within 10 % of the song's (the styles danced at that
/// tempo), the metre most of them are in; 4 when none is near (most music is in four).
/// `None` when the metre is clear.
fn prior_metre(library: &Library, song: &SongAnalysis) -> Option<(usize, String)> {
    if song.metre_confidence >= UNCERTAIN_METRE || song.intervals() == 0 {
        return None;
    }
    let period = song.median_period()?;
    let near = |metre: usize| {
        library
            .units
            .iter()
            .filter(|u| u.beats_per_bar == metre)
            .filter(|u| ((u.end_s - u.start_s) / period).ln().abs() < 1.1f64.ln())
            .count()
    };
    let (triple, duple) = (near(3), near(4));
    let metre = if triple > duple { 3 } else { 4 };
    Some((
        metre,
        format!(
            "the metre is uncertain (confidence {:.2} < {UNCERTAIN_METRE}): danced in {metre}, \
             the metre of {} of the {} training units at this tempo{}",
            song.metre_confidence,
            triple.max(duple),
            triple + duple,
            if triple + duple == 0 {
                " (none: four, the common metre)"
            } else {
                ""
            }
        ),
    ))
}

/// A unit's beat within this factor of the song's counts as one at the song's tempo.
pub const SAME_TEMPO: f64 = 1.1;

/// The song counted at the beat level the library dances at: a song can be counted at half,
/// whole or double beats (a slow waltz's eighth notes, a fast song's half notes), and its
/// units only fit one of them. Of the song's median beat period, half of it and twice it, the
/// one that most of the library's units in `metre` lie within [`SAME_TEMPO`] of wins (the
/// song's own count on a tie). The library's median period alone is no guide: its 4/4 units
/// gather round two tempi (cha-cha and tango near 0.48 s, rumba near 0.7 s).
fn at_dance_tempo(library: &Library, song: &SongAnalysis, metre: usize) -> SongAnalysis {
    let Some(period) = song.median_period() else {
        return song.clone();
    };
    let near = |beat: f64| {
        library
            .units
            .iter()
            .filter(|u| u.beats_per_bar == metre)
            .filter(|u| ((u.end_s - u.start_s) / beat).ln().abs() < SAME_TEMPO.ln())
            .count()
    };
    let (own, half_tempo, double_tempo) = (near(period), near(2.0 * period), near(period / 2.0));
    if half_tempo > own && half_tempo >= double_tempo && song.intervals() >= 4 {
        within_song(song.at_half_tempo())
    } else if double_tempo > own && double_tempo > half_tempo {
        within_song(song.at_double_tempo())
    } else {
        song.clone()
    }
}

/// `song` without the beat intervals that lie wholly before its start or after its end (a
/// grid extended to cover the song and then doubled has one), the bars kept: the same song
/// tracked an octave apart then counts its beats from the same first beat as at the
/// library's tempo.
pub(crate) fn within_song(mut song: SongAnalysis) -> SongAnalysis {
    let leading = song
        .beats
        .windows(2)
        .take_while(|w| w[1] <= 0.0)
        .count()
        .min(song.intervals().saturating_sub(1));
    if leading > 0 {
        song.beats.drain(..leading);
        song.descriptors.drain(..leading);
        let metre = song.beats_per_bar.max(1);
        song.downbeat_phase = (song.downbeat_phase + metre - leading % metre) % metre;
    }
    while song.intervals() > 1 && song.beats[song.beats.len() - 2] >= song.duration_s {
        song.beats.pop();
        song.descriptors.pop();
    }
    song
}

/// The song's metre if the library has units in it; a bar of two (6/8 in dotted quarters,
/// 2/4) as a bar of four, two bars at a time, when it has those; else the library's most
/// common metre.
pub(crate) fn chosen_metre(library: &Library, wanted: usize) -> usize {
    let count = |m: usize| {
        library
            .units
            .iter()
            .filter(|u| u.beats_per_bar == m)
            .count()
    };
    if count(wanted) > 0 {
        wanted
    } else if wanted == 2 && count(4) > 0 {
        4
    } else {
        (2..=4).max_by_key(|&m| count(m)).unwrap_or(4)
    }
}

/// A uniform number in `[0, 1)` from a seed and two indices (counter-based SplitMix64 of
/// their mix).
pub(crate) fn uniform(seed: u64, a: u64, b: u64) -> f64 {
    let x = seed ^ a.wrapping_mul(random::GOLDEN_GAMMA) ^ b.wrapping_mul(0xC2B2_AE3D_27D4_EB4F);
    random::unit(random::mix(x.wrapping_add(random::GOLDEN_GAMMA)))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::motion::fade_weight;
    use rotations::{DQuat, DVec3};

    #[test]
    fn smoothing_keeps_a_steady_motion_and_damps_a_jitter() {
        // A joint turning steadily and a root moving steadily are unchanged (away from the
        // ends); a one-frame spike is spread out and lowered.
        let turn = |f: usize| DQuat::from_rotation_z(0.05 * f as f64);
        let mut rotations: Vec<Vec<DQuat>> = (0..40).map(|f| vec![turn(f)]).collect();
        let mut roots: Vec<DVec3> = (0..40).map(|f| DVec3::new(f as f64, 0.0, 0.0)).collect();
        roots[20].y = 10.0;
        smooth(&mut rotations, &mut roots, 1.0);
        for f in 5..35 {
            assert!(rotations[f][0].angle_between(turn(f)) < 1e-3, "frame {f}");
            assert!((roots[f].x - f as f64).abs() < 1e-9);
        }
        assert!(roots[20].y < 5.0 && roots[20].y > 0.0 && roots[21].y > 0.0);
    }

    #[test]
    fn beats_outside_the_song_are_dropped_and_the_bars_kept() {
        // A grid doubled after being extended before 0: its first interval ends before the
        // song starts, its last starts after it ends.
        let beats: Vec<f64> = (0..12).map(|i| -0.7 + 0.5 * i as f64).collect();
        let song = SongAnalysis {
            duration_s: 4.0,
            tempo_bpm: 120.0,
            beats: beats.clone(),
            beats_per_bar: 4,
            downbeat_phase: 3,
            metre_confidence: 0.9,
            warnings: Vec::new(),
            descriptors: (0..11)
                .map(|i| [i as f32; crate::music::MUSIC_DIM])
                .collect(),
        };
        let trimmed = within_song(song.clone());
        assert_eq!(trimmed.beats, beats[1..11].to_vec());
        assert_eq!(trimmed.descriptors, song.descriptors[1..10].to_vec());
        // The beat at 0.8 s is the downbeat before and after.
        assert_eq!(song.bar_position(3), 0);
        assert_eq!(trimmed.bar_position(2), 0);
        // In a longer song only the leading interval goes.
        let inside = SongAnalysis {
            duration_s: 10.0,
            ..song.clone()
        };
        assert_eq!(
            within_song(inside.clone()).beats,
            inside.beats[1..].to_vec()
        );
    }

    #[test]
    fn fade_is_one_at_the_join_and_zero_after() {
        assert_eq!(fade_weight(0.0, 0.3), 1.0);
        assert_eq!(fade_weight(0.3, 0.3), 0.0);
        assert!((fade_weight(0.15, 0.3) - 0.5).abs() < 1e-12);
        assert_eq!(fade_weight(f64::NEG_INFINITY, 0.3), 0.0);
    }

    #[test]
    fn uniform_is_deterministic_and_spread() {
        let values: Vec<f64> = (0..1000).map(|i| uniform(7, i, 3)).collect();
        assert_eq!(
            values,
            (0..1000).map(|i| uniform(7, i, 3)).collect::<Vec<_>>()
        );
        let mean = values.iter().sum::<f64>() / 1000.0;
        assert!((mean - 0.5).abs() < 0.05 && values.iter().all(|v| (0.0..1.0).contains(v)));
        assert_ne!(uniform(7, 1, 3), uniform(8, 1, 3));
    }
}
