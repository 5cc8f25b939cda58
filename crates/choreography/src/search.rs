//! The beam search of a dance: one unit per beat interval of the song, each scored by how well
//! it matches the music, its tempo and its place in the bar, how smoothly it joins the last
//! one, where it takes the dancer on the floor, and what a direction asks (energy, area, keys).
//!
//! The sums below are written in one fixed order: a dance is a pure function of its inputs,
//! bit for bit, and reordering a sum of floats would change which unit wins a close call.

use rotations::DVec3;

use crate::area::AreaGuide;
use crate::clip::yaw_rotation;
use crate::graph::Edge;
use crate::keys::KeyGuide;
use crate::library::Library;
use crate::matching::MatchKind;
use crate::music::SongAnalysis;
use crate::synth::{DanceOptions, uniform};

/// A path of the beam: the unit danced on the latest beat and where it left the dancer.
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

/// The beam search: one unit per beat interval; an `area` (centred on the dance's start here)
/// replaces the training floor's cost, `keys` add theirs.
pub(crate) fn search(
    library: &Library,
    song: &SongAnalysis,
    metre: usize,
    options: &DanceOptions,
    area: Option<AreaGuide>,
    keys: Option<&KeyGuide>,
) -> Vec<usize> {
    let scores = Scores::new(library, song, metre, options, keys);
    let intervals = song.intervals();
    let (first, area) = start(&scores, area);
    // Only the last beat's states are kept whole; of the earlier ones, what the path is read back
    // from (a two-hour song has 14 000 beats of 32 states, each carrying its recent units).
    let mut layers: Vec<Vec<(usize, usize)>> = Vec::with_capacity(intervals);
    layers.push(first.iter().map(|s| (s.unit, s.parent)).collect());
    let mut frontier = first;
    for k in 1..intervals {
        frontier = best(extend(&scores, &frontier, k, area), options.beam_width);
        layers.push(frontier.iter().map(|s| (s.unit, s.parent)).collect());
    }
    read_back(&layers)
}

/// Where a live dance stands when it chooses its next unit: the unit danced now, where it
/// leaves the dancer, and what the dance remembers (as a path of the beam does).
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Standing {
    pub unit: usize,
    /// World position (x, z) and heading at the end of `unit`.
    pub x: f64,
    pub z: f64,
    pub heading: f64,
    /// Natural-successor steps in a row so far.
    pub run: usize,
    /// The units danced lately, oldest first (what the no-repeat and revisit rules read).
    pub recent: Vec<usize>,
}

/// Where a dance that starts with `unit` stands after it (where its training dance had it).
pub(crate) fn standing_at_start(library: &Library, unit: usize) -> Standing {
    let u = &library.units[unit];
    let start = library.clips[u.clip].sample(u.start_s);
    let (x, z, heading) = place(library, unit, start.root.x, start.root.z, start.yaw);
    Standing {
        unit,
        x,
        z,
        heading,
        run: 0,
        recent: vec![unit],
    }
}

/// The unit to dance after `standing`, on the first beat interval of `ahead` (the beats the
/// dancer expects next, with what the music sounds like now), and where it leaves the dancer:
/// the first step of the best path over all of `ahead`'s beats, by the same beam and scores as
/// a whole song's. `steps` (the units danced so far) moves the seed's variation on, so that a
/// live dance varies from step to step. `None` when `ahead` has no interval.
pub(crate) fn next_unit(
    library: &Library,
    ahead: &SongAnalysis,
    metre: usize,
    options: &DanceOptions,
    standing: &Standing,
    steps: u64,
) -> Option<Standing> {
    let mut scores = Scores::new(library, ahead, metre, options, None);
    scores.first_beat = steps;
    let start = State {
        unit: standing.unit,
        x: standing.x,
        z: standing.z,
        heading: standing.heading,
        run: standing.run,
        score: 0.0,
        parent: 0,
        recent: standing.recent.clone(),
    };
    // Each state's `parent` is rewritten to the index of the first step its path took.
    let mut frontier = vec![start];
    let mut firsts: Vec<State> = Vec::new();
    for k in 0..ahead.intervals() {
        let mut next = best(extend(&scores, &frontier, k, None), options.beam_width);
        for (index, state) in next.iter_mut().enumerate() {
            state.parent = if k == 0 {
                index
            } else {
                frontier[state.parent].parent
            };
        }
        if k == 0 {
            firsts = next.clone();
        }
        frontier = next;
    }
    let first = firsts.get(frontier.first()?.parent)?;
    Some(Standing {
        unit: first.unit,
        x: first.x,
        z: first.z,
        heading: first.heading,
        run: first.run,
        recent: first.recent.clone(),
    })
}

/// Every part of a unit's score on a beat, and where it takes the dancer.
struct Scores<'a> {
    library: &'a Library,
    song: &'a SongAnalysis,
    metre: usize,
    options: &'a DanceOptions,
    keys: Option<&'a KeyGuide>,
    /// Random matching ignores the music, so also its tempo and its settling on beats.
    tempo_weight: f64,
    settle_weight: f64,
    /// The graph's largest join distance: transitions are scored as a share of it.
    threshold: f64,
    /// The dance's beat index of the song's first interval, for the seed's variation (0 for a
    /// whole song; a live dance's steps so far).
    first_beat: u64,
}

impl<'a> Scores<'a> {
    fn new(
        library: &'a Library,
        song: &'a SongAnalysis,
        metre: usize,
        options: &'a DanceOptions,
        keys: Option<&'a KeyGuide>,
    ) -> Self {
        let random = options.matching == MatchKind::Random;
        Scores {
            library,
            song,
            metre,
            options,
            keys,
            tempo_weight: if random { 0.0 } else { options.tempo_weight },
            settle_weight: if random { 0.0 } else { options.settle_weight },
            threshold: library.graph_options.max_distance.max(1e-6),
            first_beat: 0,
        }
    }

    /// How far `unit`'s own length is from beat interval `k`'s, on a log scale.
    fn tempo_cost(&self, k: usize, unit: usize) -> f64 {
        let u = &self.library.units[unit];
        let beat = (self.song.beats[k + 1] - self.song.beats[k]).max(1e-3);
        let ratio = (u.end_s - u.start_s) / beat;
        self.tempo_weight * (ratio.ln() / 0.1).powi(2)
    }

    /// A unit whose ends settle on the dancer's own motion beats lands the dance on the music.
    fn settles(&self, unit: usize) -> f64 {
        self.settle_weight * f64::from(self.library.units[unit].settled_ends)
    }

    /// What a direction adds to each unit (an energy's liveliness); nothing by default.
    fn bias(&self, unit: usize) -> f64 {
        self.library.unit_bias.get(unit).copied().unwrap_or(0.0)
    }

    /// The music match of `unit` on beat `k`, with its tempo, settling and bias.
    fn match_score(&self, k: usize, unit: usize) -> f64 {
        let library = self.library;
        let scorer = library
            .matcher
            .scorer(self.options.matching, &self.song.descriptors[k]);
        self.options.match_weight
            * f64::from(scorer.score(&library.unit_music[unit], &library.unit_motion[unit]))
            - self.tempo_cost(k, unit)
            + self.settles(unit)
            + self.bias(unit)
    }

    /// The seed's say: a small random preference, fixed per (beat, unit).
    fn variation(&self, k: usize, unit: usize) -> f64 {
        uniform(self.options.seed, self.first_beat + k as u64, unit as u64)
            * self.options.variation_weight
    }

    /// Leaving the asked area, or the floor the training dancers used.
    fn floor_cost(&self, area: Option<AreaGuide>, x: f64, z: f64) -> f64 {
        let weight = self.options.floor_weight;
        match area {
            Some(area) => weight * area.cost(x, z),
            None => weight * (self.library.floor.outside(x, z) / 50.0).powi(2),
        }
    }

    /// How far `unit` on beat `k` is from a key pose asked there.
    fn key_cost(&self, k: usize, unit: usize) -> f64 {
        self.keys
            .map_or(0.0, |keys| keys.cost(self.library, k, unit))
    }

    /// The place in the bar of beat interval `k`.
    fn bar_position(&self, k: usize) -> usize {
        bar_position(self.song, self.metre, k)
    }

    /// The units that may be danced on beat `k` after a dead end: on its place in the bar, and
    /// with somewhere to go next.
    fn restarts(&self, k: usize) -> Vec<usize> {
        let position = self.bar_position(k);
        let library = self.library;
        (0..library.units.len())
            .filter(|&u| {
                let unit = &library.units[u];
                unit.beats_per_bar == self.metre
                    && unit.bar_position == position
                    && !library.graph.edges[u].is_empty()
            })
            .collect()
    }

    /// Where the dancer is after `unit`, danced from (x, z) facing `heading`.
    fn place(&self, unit: usize, x: f64, z: f64, heading: f64) -> (f64, f64, f64) {
        place(self.library, unit, x, z, heading)
    }
}

/// Where the dancer is after `unit` of `library`, danced from (x, z) facing `heading`.
fn place(library: &Library, unit: usize, x: f64, z: f64, heading: f64) -> (f64, f64, f64) {
    let u = &library.units[unit];
    let step = yaw_rotation(heading) * DVec3::new(u.displacement[0], 0.0, u.displacement[1]);
    (x + step.x, z + step.z, heading + u.turn)
}

/// The bar position of beat interval `k` of `song` in a metre of `metre` beats.
pub(crate) fn bar_position(song: &SongAnalysis, metre: usize, k: usize) -> usize {
    (k + metre - song.downbeat_phase % metre) % metre
}

/// The first beat's state, the one the seed picks among the best-matching units, and the
/// area centred where it starts.
fn start(scores: &Scores, area: Option<AreaGuide>) -> (Vec<State>, Option<AreaGuide>) {
    let library = scores.library;
    let options = scores.options;
    let first: Vec<State> = entry_units(scores)
        .into_iter()
        .map(|unit| {
            let u = &library.units[unit];
            let start = library.clips[u.clip].sample(u.start_s);
            let (x, z, heading) = scores.place(unit, start.root.x, start.root.z, start.yaw);
            State {
                unit,
                x,
                z,
                heading,
                run: 0,
                score: scores.match_score(0, unit) + scores.variation(0, unit)
                    - scores.key_cost(0, unit),
                parent: 0,
                recent: vec![unit],
            }
        })
        .collect();
    // The seed picks where the dance starts, among the best-matching units of the first
    // beat: without it a song without much variation in its music (a click track) would get
    // the same dance from nearly every seed.
    let mut first = best(first, options.beam_width);
    if first.is_empty() {
        return (first, area);
    }
    // Seed 0 starts with the best-scoring unit, seeds 1, 2, ... with the next ones, so that
    // nearby seeds never share a start: ranked as seed 0 ranks them, since each seed's own
    // variation reorders them (seeds 1 and 2 once took the same start).
    let rank = |unit: usize| {
        scores.match_score(0, unit) + uniform(0, 0, unit as u64) * options.variation_weight
    };
    first.sort_by(|a, b| {
        rank(b.unit)
            .total_cmp(&rank(a.unit))
            .then(a.unit.cmp(&b.unit))
    });
    let pick = (options.seed % first.len() as u64) as usize;
    let first = vec![first.swap_remove(pick)];
    let area = area.map(|a| a.centred(start_of(library, first[0].unit)));
    (first, area)
}

/// Where the dance may start: a unit on the first beat's place in the bar that can continue;
/// in a library where none can (every unit a dead end: a damaged or tampered graph), any unit
/// there, or any at all. Never none, so that every later beat has a path to extend.
fn entry_units(scores: &Scores) -> Vec<usize> {
    let library = scores.library;
    // A dance started in a training dance that no edge leaves (DANCE_T_5, the tango, is one:
    // its nearest join to another dance is over 20 cm) stays in it to the end; it starts
    // there only when nothing else can.
    let open = open_clips(library);
    let continuing: Vec<usize> = {
        let all = scores.restarts(0);
        let connected: Vec<usize> = all
            .iter()
            .copied()
            .filter(|&u| open[library.units[u].clip])
            .collect();
        if connected.is_empty() { all } else { connected }
    };
    let on_beat = |u: &usize| {
        let unit = &library.units[*u];
        unit.beats_per_bar == scores.metre && unit.bar_position == scores.bar_position(0)
    };
    let on_first_beat: Vec<usize> = (0..library.units.len()).filter(on_beat).collect();
    if !continuing.is_empty() {
        continuing
    } else if !on_first_beat.is_empty() {
        on_first_beat
    } else {
        (0..library.units.len()).collect()
    }
}

/// Every state that beat `k` can reach from `previous` (the beam of beat `k - 1`); never none.
fn extend(scores: &Scores, previous: &[State], k: usize, area: Option<AreaGuide>) -> Vec<State> {
    let library = scores.library;
    let scorer = library
        .matcher
        .scorer(scores.options.matching, &scores.song.descriptors[k]);
    let position = scores.bar_position(k);
    let mut candidates = Vec::new();
    for (parent, state) in previous.iter().enumerate() {
        for edge in &library.graph.edges[state.unit] {
            if !allowed(scores, state, edge.to, position) {
                continue;
            }
            let unit = edge.to;
            let natural = library.units[state.unit].next == Some(unit);
            let (x, z, heading) = scores.place(unit, state.x, state.z, state.heading);
            let music =
                f64::from(scorer.score(&library.unit_music[unit], &library.unit_motion[unit]));
            let score = state.score - revisit_cost(scores, state, unit, natural)
                + scores.options.match_weight * music
                - scores.tempo_cost(k, unit)
                + scores.settles(unit)
                + scores.bias(unit)
                - transition_cost(scores, edge)
                - scores.floor_cost(area, x, z)
                - scores.key_cost(k, unit)
                + scores.variation(k, unit);
            candidates.push(State {
                unit,
                x,
                z,
                heading,
                run: if natural { state.run + 1 } else { 0 },
                score,
                parent,
                recent: remembered(scores, &state.recent, unit),
            });
        }
    }
    if candidates.is_empty() {
        candidates = restart(scores, &previous[0], k);
    }
    if candidates.is_empty() {
        // No unit at all sits on this beat of the bar (a library without this metre): keep
        // dancing the best path's next beat.
        let state = previous[0].clone();
        candidates.push(State { parent: 0, ..state });
    }
    candidates
}

/// Whether `unit` may follow `state` on a beat at bar position `position`: not a copy of the
/// training dance longer than `max_copy_bars`, not a unit danced in the last `no_repeat_bars`,
/// and on its place in the bar of the metre danced (a live dance whose metre changed jumps).
fn allowed(scores: &Scores, state: &State, unit: usize, position: usize) -> bool {
    let library = scores.library;
    let options = scores.options;
    let natural = library.units[state.unit].next == Some(unit);
    let max_run = options.max_copy_bars * scores.metre;
    let no_repeat_len = options.no_repeat_bars * scores.metre;
    !((natural && state.run + 1 > max_run)
        || state
            .recent
            .iter()
            .rev()
            .take(no_repeat_len)
            .any(|&u| u == unit)
        || library.units[unit].bar_position != position
        || library.units[unit].beats_per_bar != scores.metre)
}

/// A jump into a dance used in the last few bars costs: variety comes from drawing on many
/// training dances, not from re-cutting one.
fn revisit_cost(scores: &Scores, state: &State, unit: usize, natural: bool) -> f64 {
    let library = scores.library;
    let clip = library.units[unit].clip;
    let revisits = !natural && state.recent.iter().any(|&u| library.units[u].clip == clip);
    if revisits {
        scores.options.revisit_weight
    } else {
        0.0
    }
}

/// A join's pose and velocity distance, as a share of the largest the graph allows.
fn transition_cost(scores: &Scores, edge: &Edge) -> f64 {
    scores.options.transition_weight * f64::from(edge.distance) / scores.threshold
}

/// The units a path remembers after dancing `unit`: enough bars for the no-repeat and
/// revisit rules.
fn remembered(scores: &Scores, recent: &[usize], unit: usize) -> Vec<usize> {
    let options = scores.options;
    let recent_len = options.no_repeat_bars.max(options.revisit_bars) * scores.metre;
    let mut recent = recent.to_vec();
    recent.push(unit);
    if recent.len() > recent_len.max(1) {
        recent.remove(0);
    }
    recent
}

/// Every path reached a dead end: jump from the best one to any unit on beat `k`'s place in
/// the bar, at the cost of the largest transition.
fn restart(scores: &Scores, best_state: &State, k: usize) -> Vec<State> {
    let options = scores.options;
    scores
        .restarts(k)
        .into_iter()
        .map(|unit| {
            let (x, z, heading) =
                scores.place(unit, best_state.x, best_state.z, best_state.heading);
            State {
                unit,
                x,
                z,
                heading,
                run: 0,
                score: best_state.score - options.transition_weight * 2.0
                    + scores.match_score(k, unit)
                    - scores.key_cost(k, unit)
                    + scores.variation(k, unit),
                parent: 0,
                recent: vec![unit],
            }
        })
        .collect()
}

/// The path that ends in the best state of the last beat, read back through the parents.
fn read_back(layers: &[Vec<(usize, usize)>]) -> Vec<usize> {
    let mut path = vec![0; layers.len()];
    let mut index = 0;
    for k in (0..layers.len()).rev() {
        let (unit, parent) = layers[k][index];
        path[k] = unit;
        index = parent;
    }
    path
}

/// Where `unit` starts on the floor (x, z): the start of a dance that begins with it.
fn start_of(library: &Library, unit: usize) -> [f64; 2] {
    let u = &library.units[unit];
    let root = library.clips[u.clip].sample(u.start_s).root;
    [root.x, root.z]
}

/// Per clip of the library, whether an edge leads from one of its units into another clip.
pub(crate) fn open_clips(library: &Library) -> Vec<bool> {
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

#[cfg(test)]
mod tests {
    use super::*;
    use audio_features::synthetic::{Groove, SongSpec, synthesize};

    /// The built-in model's library.
    fn builtin() -> Library {
        let dir = concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/../../models/builtin/choreography"
        );
        Library::load(dir).unwrap()
    }

    /// The live dancer's chooser is the whole-song search's own: given the rest of the song as
    /// its look ahead, and standing where the song's dance stands after its first unit, it
    /// takes the unit the dance takes next. Checked on the built-in library and a pop song
    /// (backbeat, bass and chords), over 32 seeds (each starts elsewhere).
    #[test]
    fn the_live_choice_over_the_rest_of_a_song_is_the_song_dance_s_next_unit() {
        let library = builtin();
        let spec = SongSpec::steady(Groove::Backbeat, 124.0, 12.0);
        let signal = synthesize(&spec, 22_050).samples;
        let song = crate::music::analyse_song(&signal, 22_050, true).unwrap();
        let metre = 4;
        let (mut choices, mut jumps) = (0, 0);
        // The default options, and a seed's variation that outweighs the rest.
        for (seed, variation_weight) in (0..32).flat_map(|s| [(s, 0.5), (s, 4.0)]) {
            let options = DanceOptions {
                seed,
                variation_weight,
                ..DanceOptions::default()
            };
            let path = search(&library, &song, metre, &options, None, None);
            // The rest of the song after its first beat interval, counted from there.
            let rest = SongAnalysis {
                beats: song.beats[1..].to_vec(),
                descriptors: song.descriptors[1..].to_vec(),
                downbeat_phase: (song.downbeat_phase % metre + metre - 1) % metre,
                beats_per_bar: metre,
                ..song.clone()
            };
            assert_eq!(bar_position(&rest, metre, 0), bar_position(&song, metre, 1));
            let standing = standing_at_start(&library, path[0]);
            let next = next_unit(&library, &rest, metre, &options, &standing, 1).unwrap();
            assert_eq!(next.unit, path[1], "seed {seed}");
            if library.graph.edges[path[0]].len() > 1 {
                choices += 1;
                jumps += usize::from(library.units[path[0]].next != Some(path[1]));
            }
        }
        // A start with a choice is rare (seed 0 starts where only the natural successor
        // follows); the seeds give several, and some take a jump.
        assert!(
            choices >= 10 && jumps >= 2,
            "{choices} choices, {jumps} jumps"
        );
    }

    #[test]
    fn a_look_ahead_without_beats_chooses_nothing() {
        let library = builtin();
        let song = SongAnalysis {
            duration_s: 1.0,
            tempo_bpm: 120.0,
            beats: vec![0.0],
            beats_per_bar: 4,
            downbeat_phase: 0,
            metre_confidence: 0.0,
            warnings: Vec::new(),
            descriptors: Vec::new(),
        };
        let unit = library
            .units
            .iter()
            .position(|u| u.beats_per_bar == 4)
            .unwrap();
        let standing = standing_at_start(&library, unit);
        assert!(next_unit(&library, &song, 4, &DanceOptions::default(), &standing, 0).is_none());
    }
}
