//! Synthesis: a path through the graph over the song's beats, chosen by beam search, then
//! every unit time-warped onto its beat interval, placed on the floor where the previous one
//! ended, and blended into its predecessor.

use bvh::{Bvh, Channel};
use rotations::{DQuat, DVec3, EulerOrder, slerp};
use serde::Serialize;

use crate::clip::{Pose, yaw_rotation};
use crate::direction::Direction;
use crate::error::{ChoreographyError, Result};
use crate::library::Library;
use crate::matching::MatchKind;
use crate::music::SongAnalysis;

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

#[derive(Clone)]
struct State {
    unit: usize,
    /// World position and heading at the end of `unit`.
    x: f64,
    z: f64,
    heading: f64,
    /// Natural-successor steps in a row so far.
    run: usize,
    score: f64,
    parent: usize,
    recent: Vec<usize>,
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
    // A library loaded from files has both (the loader checks it); one built in code may not.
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
    // Without an asked style, a calmer or livelier dance keeps the style the song's default
    // dance takes: the energy changes how that dance is danced, not which dance it is (the
    // liveliest units are mostly one style's; see the `energy` module).
    let kept_style = match direction.energy {
        Some(energy) if styled.is_none() && energy != 0.5 => {
            let plain = search(library, &counted, metre, options, None, None);
            crate::style::main_style(library, &plain).map(|(style, _)| style.to_string())
        }
        _ => None,
    };
    let energised = direction
        .energy
        .map(|energy| crate::energy::energised(library, energy, kept_style.as_deref()));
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
    let (mut rotations, mut roots) = render(library, song, &path, options);
    if let Some(energy) = direction.energy {
        crate::energy::enlarge(&mut rotations, energy, options.fps);
    }
    smooth(
        &mut rotations,
        &mut roots,
        options.smoothing_s * options.fps,
    );
    // Where the dance starts on the floor: the area's centre, the origin of key positions.
    let origin = [roots[0].x, roots[0].z];
    if let Some(keys) = &keys {
        keys.apply_positions(&mut roots, origin);
    }
    if let Some(area) = area {
        area.centred(origin).contain(&mut roots);
    }
    if options.lock_feet {
        lock_feet_of(library, &mut rotations, &roots, options.fps);
    }
    if let Some(keys) = &keys {
        keys.apply_poses(&mut rotations);
    }
    let motion = to_bvh(library, rotations, &roots, options.fps)?;
    let steps = path
        .iter()
        .enumerate()
        .map(|(k, &unit)| {
            let u = &library.units[unit];
            Step {
                unit: styled
                    .as_ref()
                    .map_or(unit, |styled| styled.original_units[unit]),
                clip: library.clips[u.clip].name.clone(),
                source_s: [u.start_s, u.end_s],
                song_s: [song.beats[k], song.beats[k + 1]],
                continues: k > 0 && library.units[path[k - 1]].next == Some(unit),
            }
        })
        .collect();
    Ok(Dance {
        motion,
        steps,
        beats_per_bar: metre,
        notes,
    })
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
fn chosen_metre(library: &Library, wanted: usize) -> usize {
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

/// The bar position of beat interval `k` of `song` in a metre of `metre` beats.
fn bar_position(song: &SongAnalysis, metre: usize, k: usize) -> usize {
    (k + metre - song.downbeat_phase % metre) % metre
}

/// Where `unit` starts on the floor (x, z): the start of a dance that begins with it.
fn start_of(library: &Library, unit: usize) -> [f64; 2] {
    let u = &library.units[unit];
    let root = library.clips[u.clip].sample(u.start_s).root;
    [root.x, root.z]
}

/// The beam search: one unit per beat interval; an `area` (centred on the dance's start here)
/// replaces the training floor's cost, `keys` add theirs.
fn search(
    library: &Library,
    song: &SongAnalysis,
    metre: usize,
    options: &DanceOptions,
    area: Option<crate::area::AreaGuide>,
    keys: Option<&crate::keys::KeyGuide>,
) -> Vec<usize> {
    let intervals = song.intervals();
    let max_run = options.max_copy_bars * metre;
    let no_repeat_len = options.no_repeat_bars * metre;
    let recent_len = options.no_repeat_bars.max(options.revisit_bars) * metre;
    let threshold = library.graph_options.max_distance.max(1e-6);
    let tempo_weight = if options.matching == MatchKind::Random {
        0.0
    } else {
        options.tempo_weight
    };
    let tempo_cost = |k: usize, unit: usize| -> f64 {
        let u = &library.units[unit];
        let ratio = (u.end_s - u.start_s) / (song.beats[k + 1] - song.beats[k]).max(1e-3);
        tempo_weight * (ratio.ln() / 0.1).powi(2)
    };
    let settle_weight = if options.matching == MatchKind::Random {
        0.0
    } else {
        options.settle_weight
    };
    let settles =
        |unit: usize| -> f64 { settle_weight * f64::from(library.units[unit].settled_ends) };
    // What a direction adds to each unit (an energy's liveliness); nothing by default.
    let bias = |unit: usize| -> f64 { library.unit_bias.get(unit).copied().unwrap_or(0.0) };
    let match_score = |k: usize, unit: usize| -> f64 {
        let scorer = library
            .matcher
            .scorer(options.matching, &song.descriptors[k]);
        options.match_weight
            * f64::from(scorer.score(&library.unit_music[unit], &library.unit_motion[unit]))
            - tempo_cost(k, unit)
            + settles(unit)
            + bias(unit)
    };
    let variation = |k: usize, unit: usize| -> f64 {
        uniform(options.seed, k as u64, unit as u64) * options.variation_weight
    };
    let mut area = area;
    let floor_cost = |area: Option<crate::area::AreaGuide>, x: f64, z: f64| -> f64 {
        match area {
            Some(area) => options.floor_weight * area.cost(x, z),
            None => options.floor_weight * (library.floor.outside(x, z) / 50.0).powi(2),
        }
    };
    let key_cost = |k: usize, unit: usize| keys.map_or(0.0, |keys| keys.cost(library, k, unit));
    let starts = |k: usize| -> Vec<usize> {
        let position = bar_position(song, metre, k);
        (0..library.units.len())
            .filter(|&u| {
                let unit = &library.units[u];
                unit.beats_per_bar == metre
                    && unit.bar_position == position
                    && !library.graph.edges[u].is_empty()
            })
            .collect()
    };
    let place = |unit: usize, x: f64, z: f64, heading: f64| -> (f64, f64, f64) {
        let u = &library.units[unit];
        let step = yaw_rotation(heading) * DVec3::new(u.displacement[0], 0.0, u.displacement[1]);
        (x + step.x, z + step.z, heading + u.turn)
    };

    // Where the dance starts: a unit on the first beat's place in the bar that can continue;
    // in a library where none can (every unit a dead end: a damaged or tampered graph), any
    // unit there, or any at all. Never none, so that every later beat has a path to extend.
    let entry = {
        // A dance started in a training dance that no edge leaves (DANCE_T_5, the tango, is
        // one: its nearest join to another dance is over 20 cm) stays in it to the end; it
        // starts there only when nothing else can.
        let open = open_clips(library);
        let continuing: Vec<usize> = {
            let all = starts(0);
            let connected: Vec<usize> = all
                .iter()
                .copied()
                .filter(|&u| open[library.units[u].clip])
                .collect();
            if connected.is_empty() { all } else { connected }
        };
        let on_beat = |u: &usize| {
            let unit = &library.units[*u];
            unit.beats_per_bar == metre && unit.bar_position == bar_position(song, metre, 0)
        };
        let on_first_beat: Vec<usize> = (0..library.units.len()).filter(on_beat).collect();
        if !continuing.is_empty() {
            continuing
        } else if !on_first_beat.is_empty() {
            on_first_beat
        } else {
            (0..library.units.len()).collect()
        }
    };
    let first: Vec<State> = entry
        .into_iter()
        .map(|unit| {
            let u = &library.units[unit];
            let clip = &library.clips[u.clip];
            let start = clip.sample(u.start_s);
            let (x, z, heading) = place(unit, start.root.x, start.root.z, start.yaw);
            State {
                unit,
                x,
                z,
                heading,
                run: 0,
                score: match_score(0, unit) + variation(0, unit) - key_cost(0, unit),
                parent: 0,
                recent: vec![unit],
            }
        })
        .collect();
    // The seed picks where the dance starts, among the best-matching units of the first
    // beat: without it a song without much variation in its music (a click track) would get
    // the same dance from nearly every seed.
    let mut first = best(first, options.beam_width);
    if !first.is_empty() {
        // Seed 0 starts with the best-scoring unit, seeds 1, 2, ... with the next ones, so
        // that nearby seeds never share a start: ranked as seed 0 ranks them, since each
        // seed's own variation reorders them (seeds 1 and 2 once took the same start).
        let rank = |unit: usize| {
            match_score(0, unit) + uniform(0, 0, unit as u64) * options.variation_weight
        };
        first.sort_by(|a, b| {
            rank(b.unit)
                .total_cmp(&rank(a.unit))
                .then(a.unit.cmp(&b.unit))
        });
        let pick = (options.seed % first.len() as u64) as usize;
        first = vec![first.swap_remove(pick)];
        area = area.map(|a| a.centred(start_of(library, first[0].unit)));
    }
    // Only the last beat's states are kept whole; of the earlier ones, what the path is read back
    // from (a two-hour song has 14 000 beats of 32 states, each carrying its recent units).
    let mut layers: Vec<Vec<(usize, usize)>> = Vec::with_capacity(intervals);
    layers.push(first.iter().map(|s| (s.unit, s.parent)).collect());
    let mut frontier = first;

    for k in 1..intervals {
        let scorer = library
            .matcher
            .scorer(options.matching, &song.descriptors[k]);
        let position = bar_position(song, metre, k);
        let previous = &frontier;
        let mut candidates = Vec::new();
        for (parent, state) in previous.iter().enumerate() {
            for edge in &library.graph.edges[state.unit] {
                let unit = edge.to;
                let natural = library.units[state.unit].next == Some(unit);
                if (natural && state.run + 1 > max_run)
                    || state
                        .recent
                        .iter()
                        .rev()
                        .take(no_repeat_len)
                        .any(|&u| u == unit)
                    || library.units[unit].bar_position != position
                {
                    continue;
                }
                let (x, z, heading) = place(unit, state.x, state.z, state.heading);
                // A jump into a dance used in the last few bars costs: variety comes from
                // drawing on many training dances, not from re-cutting one.
                let clip = library.units[unit].clip;
                let revisits =
                    !natural && state.recent.iter().any(|&u| library.units[u].clip == clip);
                let score = state.score
                    - if revisits {
                        options.revisit_weight
                    } else {
                        0.0
                    }
                    + options.match_weight
                        * f64::from(
                            scorer.score(&library.unit_music[unit], &library.unit_motion[unit]),
                        )
                    - tempo_cost(k, unit)
                    + settles(unit)
                    + bias(unit)
                    - options.transition_weight * f64::from(edge.distance) / threshold
                    - floor_cost(area, x, z)
                    - key_cost(k, unit)
                    + variation(k, unit);
                let mut recent = state.recent.clone();
                recent.push(unit);
                if recent.len() > recent_len.max(1) {
                    recent.remove(0);
                }
                candidates.push(State {
                    unit,
                    x,
                    z,
                    heading,
                    run: if natural { state.run + 1 } else { 0 },
                    score,
                    parent,
                    recent,
                });
            }
        }
        if candidates.is_empty() {
            // Every path reached a dead end: jump from the best one to any unit on this beat
            // of the bar, at the cost of the largest transition.
            let state = &previous[0];
            candidates = starts(k)
                .into_iter()
                .map(|unit| {
                    let (x, z, heading) = place(unit, state.x, state.z, state.heading);
                    State {
                        unit,
                        x,
                        z,
                        heading,
                        run: 0,
                        score: state.score - options.transition_weight * 2.0 + match_score(k, unit)
                            - key_cost(k, unit)
                            + variation(k, unit),
                        parent: 0,
                        recent: vec![unit],
                    }
                })
                .collect();
        }
        if candidates.is_empty() {
            // No unit at all sits on this beat of the bar (a library without this metre):
            // keep dancing the best path's next beat.
            let state = previous[0].clone();
            candidates.push(State { parent: 0, ..state });
        }
        frontier = best(candidates, options.beam_width);
        layers.push(frontier.iter().map(|s| (s.unit, s.parent)).collect());
    }

    let mut path = vec![0; intervals];
    let mut index = 0;
    for k in (0..intervals).rev() {
        let (unit, parent) = layers[k][index];
        path[k] = unit;
        index = parent;
    }
    path
}

/// Per clip of the library, whether an edge leads from one of its units into another clip.
fn open_clips(library: &Library) -> Vec<bool> {
    let mut open = vec![false; library.clips.len()];
    for (unit, edges) in library.graph.edges.iter().enumerate() {
        let clip = library.units[unit].clip;
        if edges.iter().any(|e| library.units[e.to].clip != clip) {
            open[clip] = true;
        }
    }
    open
}

/// The `width` best states, at most one per unit (the best), best first.
fn best(mut states: Vec<State>, width: usize) -> Vec<State> {
    states.sort_by(|a, b| b.score.total_cmp(&a.score).then(a.unit.cmp(&b.unit)));
    let mut seen = std::collections::HashSet::new();
    states.retain(|s| seen.insert(s.unit));
    states.truncate(width);
    states
}

/// A uniform number in `[0, 1)` from a seed and two indices (counter-based SplitMix64 of
/// their mix).
pub(crate) fn uniform(seed: u64, a: u64, b: u64) -> f64 {
    let x = seed ^ a.wrapping_mul(random::GOLDEN_GAMMA) ^ b.wrapping_mul(0xC2B2_AE3D_27D4_EB4F);
    random::unit(random::mix(x.wrapping_add(random::GOLDEN_GAMMA)))
}

/// Where a unit is placed on the floor: its rotation about +Y and its start.
#[derive(Clone, Copy)]
pub(crate) struct Placement {
    pub(crate) align: DQuat,
    pub(crate) source_start: DVec3,
    pub(crate) world_start: DVec3,
}

impl Placement {
    pub(crate) fn apply(&self, pose: &Pose) -> (Vec<DQuat>, DVec3) {
        let mut rotations = pose.rotations.clone();
        rotations[0] = self.align * rotations[0];
        let offset = self.align
            * DVec3::new(
                pose.root.x - self.source_start.x,
                0.0,
                pose.root.z - self.source_start.z,
            );
        let root = DVec3::new(
            self.world_start.x + offset.x,
            pose.root.y,
            self.world_start.z + offset.z,
        );
        (rotations, root)
    }
}

/// Every output frame's rotations and root position: each unit time-warped onto its beat
/// interval and placed where the previous one ended; at a jump, the difference between the
/// previous unit's last pose and the new unit's first is added to the new unit and faded out
/// over `blend_s` (so the motion is continuous and then exactly the new unit's).
fn render(
    library: &Library,
    song: &SongAnalysis,
    path: &[usize],
    options: &DanceOptions,
) -> (Vec<Vec<DQuat>>, Vec<DVec3>) {
    let frames = ((song.duration_s * options.fps).ceil() as usize).max(1);
    let joints = library.clips[0].joints;
    let mut rotations = Vec::with_capacity(frames);
    let mut roots = Vec::with_capacity(frames);

    // The placement of every step.
    let mut placements = Vec::with_capacity(path.len());
    let mut world = None::<(DVec3, f64)>;
    for &unit in path {
        let u = &library.units[unit];
        let clip = &library.clips[u.clip];
        let start = clip.sample(u.start_s);
        let (world_start, heading) = world.unwrap_or((start.root, start.yaw));
        let placement = Placement {
            align: yaw_rotation(heading - start.yaw),
            source_start: start.root,
            world_start,
        };
        let end = clip.sample(u.end_s);
        let (_, end_root) = placement.apply(&end);
        world = Some((end_root, heading + (end.yaw - start.yaw)));
        placements.push(placement);
    }

    let mut offsets = vec![DQuat::IDENTITY; joints];
    let mut height_offset = 0.0;
    let mut blend_start = f64::NEG_INFINITY;
    let mut k = 0;
    let mut previous_k = usize::MAX;
    for frame in 0..frames {
        let t = frame as f64 / options.fps;
        while k + 1 < path.len() && t >= song.beats[k + 1] {
            k += 1;
        }
        let unit = &library.units[path[k]];
        let clip = &library.clips[unit.clip];
        if k != previous_k && previous_k != usize::MAX {
            let continues = library.units[path[previous_k]].next == Some(path[k]);
            if !continues {
                // The previous unit's pose at its end, as it was shown (with its own fading
                // offset), against the new unit's first pose.
                let before = &library.units[path[previous_k]];
                let end = library.clips[before.clip].sample(before.end_s);
                let (end_rotations, end_root) = placements[previous_k].apply(&end);
                let fade = fade_weight(song.beats[k] - blend_start, options.blend_s);
                let shown: Vec<DQuat> = end_rotations
                    .iter()
                    .zip(&offsets)
                    .map(|(q, o)| slerp(DQuat::IDENTITY, *o, fade) * *q)
                    .collect();
                let shown_height = end_root.y + height_offset * fade;
                let start = clip.sample(unit.start_s);
                let (start_rotations, start_root) = placements[k].apply(&start);
                offsets = shown
                    .iter()
                    .zip(&start_rotations)
                    .map(|(a, b)| (*a * b.inverse()).normalize())
                    .collect();
                height_offset = shown_height - start_root.y;
                blend_start = song.beats[k];
            }
        }
        previous_k = k;
        let (beat_start, beat_end) = (song.beats[k], song.beats[k + 1]);
        let phase = ((t - beat_start) / (beat_end - beat_start)).clamp(0.0, 1.0);
        let source_time = unit.start_s + phase * (unit.end_s - unit.start_s);
        let (mut pose, mut root) = placements[k].apply(&clip.sample(source_time));
        let fade = fade_weight(t - blend_start, options.blend_s);
        if fade > 0.0 {
            for (q, o) in pose.iter_mut().zip(&offsets) {
                *q = slerp(DQuat::IDENTITY, *o, fade) * *q;
            }
            root.y += height_offset * fade;
        }
        rotations.push(pose);
        roots.push(root);
    }
    (rotations, roots)
}

/// Gaussian smoothing over frames with a standard deviation of `sigma` frames: rotations as
/// the normalised weighted mean of the sign-aligned neighbours (accurate for the small angles
/// between neighbouring frames), root positions as the weighted mean. The ends reflect.
pub(crate) fn smooth(rotations: &mut [Vec<DQuat>], roots: &mut [DVec3], sigma: f64) {
    if sigma <= 0.0 || rotations.len() < 3 {
        return;
    }
    let reach = (3.0 * sigma).ceil() as isize;
    let weights: Vec<f64> = (-reach..=reach)
        .map(|k| (-0.5 * (k as f64 / sigma).powi(2)).exp())
        .collect();
    let n = rotations.len() as isize;
    let at = |f: isize| -> usize {
        let reflected = if f < 0 {
            -f
        } else if f >= n {
            2 * (n - 1) - f
        } else {
            f
        };
        reflected.clamp(0, n - 1) as usize
    };
    // Frames are smoothed in place, in order: the originals of the `reach` frames behind the
    // current one are kept aside (a two-hour dance has 190 000 frames; a copy of all of them
    // would double the memory of the whole render).
    let source_roots = roots.to_vec();
    let mut behind: std::collections::VecDeque<Vec<DQuat>> = std::collections::VecDeque::new();
    for f in 0..n {
        let centre = rotations[f as usize].clone();
        let original = |other: usize, behind: &std::collections::VecDeque<Vec<DQuat>>| {
            if other < f as usize {
                behind[behind.len() - (f as usize - other)].clone()
            } else if other == f as usize {
                centre.clone()
            } else {
                rotations[other].clone()
            }
        };
        let mut root = DVec3::ZERO;
        let mut sums = vec![DQuat::from_xyzw(0.0, 0.0, 0.0, 0.0); centre.len()];
        let mut total = 0.0;
        for (k, &w) in (-reach..=reach).zip(&weights) {
            let other = at(f + k);
            root += source_roots[other] * w;
            let frame = original(other, &behind);
            for (sum, (q, c)) in sums.iter_mut().zip(frame.iter().zip(&centre)) {
                let aligned = if q.dot(*c) < 0.0 { -*q } else { *q };
                *sum += aligned * w;
            }
            total += w;
        }
        roots[f as usize] = root / total;
        for (q, sum) in rotations[f as usize].iter_mut().zip(sums) {
            *q = sum.normalize();
        }
        behind.push_back(centre);
        if behind.len() > reach as usize {
            behind.pop_front();
        }
    }
}

/// [`crate::feet::lock_feet`] on the rendered frames (local rotations of the rotating joints).
fn lock_feet_of(library: &Library, rotations: &mut [Vec<DQuat>], roots: &[DVec3], fps: f64) {
    let skeleton = &library.skeleton.skeleton;
    let rotating = skeleton.rotating_joints();
    let joints = skeleton.joints.len();
    let mut all = vec![DQuat::IDENTITY; rotations.len() * joints];
    for (f, frame) in rotations.iter().enumerate() {
        for (column, &joint) in rotating.iter().enumerate() {
            all[f * joints + joint] = frame[column];
        }
    }
    crate::feet::lock_feet(skeleton, &mut all, roots, fps);
    for (f, frame) in rotations.iter_mut().enumerate() {
        for (column, &joint) in rotating.iter().enumerate() {
            frame[column] = all[f * joints + joint];
        }
    }
}

/// How much of a join's offset remains `elapsed` seconds after it: 1 at the join, 0 after
/// `duration`, smooth (zero slope) at both ends.
pub(crate) fn fade_weight(elapsed: f64, duration: f64) -> f64 {
    if duration <= 0.0 || elapsed >= duration || !elapsed.is_finite() {
        return 0.0;
    }
    let x = (elapsed / duration).clamp(0.0, 1.0);
    1.0 - x * x * (3.0 - 2.0 * x)
}

/// One frame's BVH channel values (as [`to_bvh`] writes them): for a dance given out frame by
/// frame.
pub(crate) fn frame_values(
    library: &Library,
    rotations: Vec<DQuat>,
    root: DVec3,
    fps: f64,
) -> Result<Vec<f64>> {
    Ok(frame_bvh(library, rotations, root, fps)?.motion.values)
}

/// A BVH of one frame, as [`to_bvh`] writes a dance.
pub(crate) fn frame_bvh(
    library: &Library,
    rotations: Vec<DQuat>,
    root: DVec3,
    fps: f64,
) -> Result<Bvh> {
    to_bvh(library, vec![rotations], &[root], fps)
}

/// The BVH of the frames: the library's skeleton, rotations in [`ROTATION_ORDER`], the root's
/// position channels carrying its world position.
fn to_bvh(library: &Library, rotations: Vec<Vec<DQuat>>, roots: &[DVec3], fps: f64) -> Result<Bvh> {
    // Each frame's rotations are freed as they are converted.
    let values: Vec<f32> = rotations
        .into_iter()
        .flatten()
        .flat_map(|q| [q.x as f32, q.y as f32, q.z as f32, q.w as f32])
        .collect();
    let mut motion =
        Bvh::from_quaternions(&library.skeleton.skeleton, &values, fps, ROTATION_ORDER)?;
    let root = &motion.skeleton.joints[0];
    let offset = root.offset;
    let slots: Vec<(usize, usize)> = root
        .channels
        .iter()
        .enumerate()
        .filter_map(|(n, c)| match c {
            Channel::Position(axis) => Some((n, axis.index())),
            Channel::Rotation(_) => None,
        })
        .collect();
    let channels = motion.motion.channels;
    for (frame, root) in roots.iter().enumerate() {
        let values = &mut motion.motion.values[frame * channels..(frame + 1) * channels];
        let local = *root - offset;
        for &(slot, axis) in &slots {
            values[slot] = local.to_array()[axis];
        }
    }
    Ok(motion)
}

#[cfg(test)]
mod tests {
    use super::*;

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
