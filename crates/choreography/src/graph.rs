//! The transition graph between units: which unit may follow which.
//!
//! Unit `a` may be followed by unit `b` when both come from songs with the same number of
//! beats per bar, `b` sits on the next beat of the bar (`b.bar_position == a.bar_position + 1`
//! modulo the metre, so that bars stay bars), and the end of `a` is close to the start of `b`:
//! [`boundary_distance`](crate::units::boundary_distance) (mean point distance plus a quarter second of velocity difference, in
//! the heading frame) at most [`GraphOptions::max_distance`]. Of those, the
//! [`GraphOptions::max_edges`] nearest are kept. A unit's natural successor (the next beat of
//! its own dance) is always an edge, with distance 0. Units near `a` in its own dance (within
//! two bars) are not linked: such a jump would only repeat or skip a beat.

use serde::{Deserialize, Serialize};

use std::collections::HashMap;

use rotations::DVec3;

use crate::units::{Boundary, Unit, VELOCITY_HORIZON_S, boundary_distance_within};

/// How the graph is built.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct GraphOptions {
    /// Largest [`boundary_distance`](crate::units::boundary_distance) of an edge, in file units (cm for the data set).
    pub max_distance: f64,
    /// Most edges kept per unit, nearest first (besides the natural successor).
    pub max_edges: usize,
}

impl Default for GraphOptions {
    fn default() -> Self {
        GraphOptions {
            max_distance: 20.0,
            max_edges: 24,
        }
    }
}

/// An edge to unit `to` with its boundary distance.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Edge {
    /// The unit that may follow.
    pub to: usize,
    /// Its boundary distance (0 for the natural successor).
    pub distance: f32,
}

/// Edges per unit.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Graph {
    /// `edges[a]`: the units that may follow unit `a`, nearest first.
    pub edges: Vec<Vec<Edge>>,
}

/// Figures of a graph, as `choreo train` reports them.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct GraphStats {
    /// Units.
    pub units: usize,
    /// Edges, natural successors included.
    pub edges: usize,
    /// Edges that jump to another place or dance.
    pub jumps: usize,
    /// Share of units that some edge reaches.
    pub reachable: f64,
    /// Share of units that have an outgoing edge.
    pub can_continue: f64,
    /// Share of units in the largest strongly connected part (from which every other unit of
    /// it can be reached and back): where a dance of any length can wander.
    pub largest_component: f64,
}

/// Builds the graph of `units` whose end/start boundaries are `boundaries`; the units' edges
/// are searched on the machine's threads.
pub fn build_graph(
    units: &[Unit],
    boundaries: &[(Boundary, Boundary)],
    options: &GraphOptions,
) -> Graph {
    let search = EdgeSearch::new(units, boundaries, options);
    let indices: Vec<usize> = (0..units.len()).collect();
    let edges = parallel::parallel_map(&indices, parallel::default_threads(), |&a| {
        search.edges_of(a)
    });
    Graph { edges }
}

/// A distance is kept when, rounded to 2 decimals, it is at most the bound: anything beyond
/// the bound by this much is surely out.
const ROUNDING_MARGIN: f64 = 0.01;

/// What the search for every unit's edges shares: the units by metre and bar position, and
/// each boundary's centroids, from which a lower bound of [`boundary_distance`] is cheap.
///
/// [`boundary_distance`]: crate::units::boundary_distance
struct EdgeSearch<'a> {
    units: &'a [Unit],
    boundaries: &'a [(Boundary, Boundary)],
    options: &'a GraphOptions,
    /// Units of each `(beats_per_bar, bar_position)`, in increasing order.
    by_position: HashMap<(usize, usize), Vec<usize>>,
    /// Centroids of the start and of the end boundary of each unit (as `boundaries`).
    centroids: Vec<(Centroid, Centroid)>,
}

/// The mean position and the mean velocity of a boundary's points.
#[derive(Clone, Copy)]
struct Centroid {
    position: DVec3,
    velocity: DVec3,
}

impl Centroid {
    fn of(boundary: &Boundary) -> Centroid {
        let mean =
            |points: &[DVec3]| points.iter().copied().sum::<DVec3>() / points.len().max(1) as f64;
        Centroid {
            position: mean(&boundary.positions),
            velocity: mean(&boundary.velocities),
        }
    }

    /// At most the [`boundary_distance`] of the two boundaries: the distance of two means is
    /// at most the mean distance (the triangle inequality), for positions and velocities. It
    /// rules out most pairs of a library (84 % of the candidate pairs of the shared data)
    /// for the price of two square roots.
    ///
    /// [`boundary_distance`]: crate::units::boundary_distance
    fn lower_bound(&self, start: &Centroid) -> f64 {
        (self.position - start.position).length()
            + VELOCITY_HORIZON_S * (self.velocity - start.velocity).length()
    }
}

impl<'a> EdgeSearch<'a> {
    fn new(
        units: &'a [Unit],
        boundaries: &'a [(Boundary, Boundary)],
        options: &'a GraphOptions,
    ) -> Self {
        let mut by_position: HashMap<(usize, usize), Vec<usize>> = HashMap::new();
        for (index, unit) in units.iter().enumerate() {
            by_position
                .entry((unit.beats_per_bar, unit.bar_position))
                .or_default()
                .push(index);
        }
        let centroids = boundaries
            .iter()
            .map(|(start, end)| (Centroid::of(start), Centroid::of(end)))
            .collect();
        EdgeSearch {
            units,
            boundaries,
            options,
            by_position,
            centroids,
        }
    }

    /// The edges out of unit `a`: its natural successor, then the nearest units that may
    /// follow it.
    fn edges_of(&self, a: usize) -> Vec<Edge> {
        let unit = &self.units[a];
        let want = (unit.bar_position + 1) % unit.beats_per_bar;
        let bound = self.options.max_distance + ROUNDING_MARGIN;
        let end = &self.boundaries[a].1;
        let end_centroid = &self.centroids[a].1;
        let followers = self
            .by_position
            .get(&(unit.beats_per_bar, want))
            .map_or(&[][..], Vec::as_slice);
        let mut candidates: Vec<Edge> = followers
            .iter()
            .copied()
            .filter(|&b| {
                let other = &self.units[b];
                b != a
                    && Some(b) != unit.next
                    && !(other.clip == unit.clip
                        && (other.start_s - unit.end_s).abs()
                            < 2.0 * unit.beats_per_bar as f64 * (unit.end_s - unit.start_s))
                    && end_centroid.lower_bound(&self.centroids[b].0) <= bound
            })
            .filter_map(|b| {
                let distance = boundary_distance_within(end, &self.boundaries[b].0, bound)?;
                Some(Edge {
                    to: b,
                    distance: crate::units::round_to(distance, 2) as f32,
                })
            })
            .filter(|e| f64::from(e.distance) <= self.options.max_distance)
            .collect();
        candidates.sort_by(|x, y| x.distance.total_cmp(&y.distance));
        candidates.truncate(self.options.max_edges);
        if let Some(next) = unit.next {
            candidates.insert(
                0,
                Edge {
                    to: next,
                    distance: 0.0,
                },
            );
        }
        candidates
    }
}

impl Graph {
    /// Its figures.
    pub fn stats(&self, units: &[Unit]) -> GraphStats {
        let n = self.edges.len();
        let mut reached = vec![false; n];
        let mut edges = 0;
        let mut jumps = 0;
        for (a, out) in self.edges.iter().enumerate() {
            for edge in out {
                reached[edge.to] = true;
                edges += 1;
                if Some(edge.to) != units[a].next {
                    jumps += 1;
                }
            }
        }
        let share = |count: usize| if n == 0 { 0.0 } else { count as f64 / n as f64 };
        GraphStats {
            units: n,
            edges,
            jumps,
            reachable: share(reached.iter().filter(|&&r| r).count()),
            can_continue: share(self.edges.iter().filter(|e| !e.is_empty()).count()),
            largest_component: share(self.largest_component().len()),
        }
    }

    /// The units of the largest strongly connected component (Kosaraju, iterative).
    pub fn largest_component(&self) -> Vec<usize> {
        let n = self.edges.len();
        let mut order = Vec::with_capacity(n);
        let mut seen = vec![false; n];
        for start in 0..n {
            if seen[start] {
                continue;
            }
            seen[start] = true;
            let mut stack = vec![(start, 0usize)];
            while let Some(&mut (node, ref mut next)) = stack.last_mut() {
                if let Some(edge) = self.edges[node].get(*next) {
                    *next += 1;
                    if !seen[edge.to] {
                        seen[edge.to] = true;
                        stack.push((edge.to, 0));
                    }
                } else {
                    order.push(node);
                    stack.pop();
                }
            }
        }
        let mut reverse = vec![Vec::new(); n];
        for (a, out) in self.edges.iter().enumerate() {
            for edge in out {
                reverse[edge.to].push(a);
            }
        }
        let mut component = vec![usize::MAX; n];
        let mut best: Vec<usize> = Vec::new();
        for &start in order.iter().rev() {
            if component[start] != usize::MAX {
                continue;
            }
            let mut members = vec![start];
            component[start] = start;
            let mut index = 0;
            while index < members.len() {
                let node = members[index];
                index += 1;
                for &from in &reverse[node] {
                    if component[from] == usize::MAX {
                        component[from] = start;
                        members.push(from);
                    }
                }
            }
            if members.len() > best.len() {
                best = members;
            }
        }
        best.sort_unstable();
        best
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn graph(edges: &[&[usize]]) -> Graph {
        Graph {
            edges: edges
                .iter()
                .map(|out| out.iter().map(|&to| Edge { to, distance: 1.0 }).collect())
                .collect(),
        }
    }

    /// The graph as first written: every pair compared in full, on one thread.
    fn all_pairs_graph(
        units: &[Unit],
        boundaries: &[(Boundary, Boundary)],
        options: &GraphOptions,
    ) -> Graph {
        let edges = (0..units.len())
            .map(|a| {
                let unit = &units[a];
                let want = (unit.bar_position + 1) % unit.beats_per_bar;
                let mut candidates: Vec<Edge> = (0..units.len())
                    .filter(|&b| {
                        let other = &units[b];
                        b != a
                            && Some(b) != unit.next
                            && other.beats_per_bar == unit.beats_per_bar
                            && other.bar_position == want
                            && !(other.clip == unit.clip
                                && (other.start_s - unit.end_s).abs()
                                    < 2.0 * unit.beats_per_bar as f64 * (unit.end_s - unit.start_s))
                    })
                    .map(|b| Edge {
                        to: b,
                        distance: crate::units::round_to(
                            crate::units::boundary_distance(&boundaries[a].1, &boundaries[b].0),
                            2,
                        ) as f32,
                    })
                    .filter(|e| f64::from(e.distance) <= options.max_distance)
                    .collect();
                candidates.sort_by(|x, y| x.distance.total_cmp(&y.distance));
                candidates.truncate(options.max_edges);
                if let Some(next) = unit.next {
                    candidates.insert(
                        0,
                        Edge {
                            to: next,
                            distance: 0.0,
                        },
                    );
                }
                candidates
            })
            .collect();
        Graph { edges }
    }

    /// Units of three clips in 3 and 4 beats a bar, with boundaries of 6 points scattered so
    /// that some pairs are near (within the bound) and most are not.
    fn random_units(count: usize) -> (Vec<Unit>, Vec<(Boundary, Boundary)>) {
        let mut stream = random::SplitMix64::new(0x1234_5678_9abc_def0);
        let mut next = move || stream.next_unit();
        // Poses in eight clusters 15 units apart: near within a cluster, far across.
        let mut boundary = |cluster: usize| Boundary {
            positions: (0..6)
                .map(|_| {
                    DVec3::new(
                        cluster as f64 * 15.0 + next() * 8.0,
                        next() * 8.0,
                        next() * 8.0,
                    )
                })
                .collect(),
            velocities: (0..6)
                .map(|_| DVec3::new(next() * 8.0, next() * 8.0, next() * 8.0))
                .collect(),
        };
        let units: Vec<Unit> = (0..count)
            .map(|i| {
                let beats_per_bar = if i % 5 == 0 { 3 } else { 4 };
                Unit {
                    clip: i % 3,
                    start_s: i as f64 * 0.5,
                    end_s: i as f64 * 0.5 + 0.5,
                    beats_per_bar,
                    bar_position: (i / 3) % beats_per_bar,
                    next: (i % 7 != 0 && i + 1 < count).then_some(i + 1),
                    music: [0.0; crate::music::MUSIC_DIM],
                    motion: [0.0; crate::units::MOTION_DIM],
                    displacement: [0.0; 2],
                    turn: 0.0,
                    settled_ends: 0,
                }
            })
            .collect();
        let boundaries = (0..count)
            .map(|i| (boundary(i * 7 % 8), boundary(i * 3 % 8)))
            .collect();
        (units, boundaries)
    }

    #[test]
    fn the_pruned_parallel_search_finds_the_edges_of_the_all_pairs_search() {
        let (units, boundaries) = random_units(400);
        for options in [
            GraphOptions::default(),
            GraphOptions {
                max_distance: 12.0,
                max_edges: 3,
            },
        ] {
            let reference = all_pairs_graph(&units, &boundaries, &options);
            // The case must test something: some units have jumps, some candidates are out.
            let jumps: usize = reference.edges.iter().map(|e| e.len()).sum();
            assert!(jumps > units.len(), "{jumps} edges");
            assert!(reference.edges.iter().any(|e| e.len() < options.max_edges));
            assert_eq!(build_graph(&units, &boundaries, &options), reference);
        }
    }

    #[test]
    fn the_centroid_bound_never_exceeds_the_distance() {
        let (_, boundaries) = random_units(200);
        for (a, (_, end)) in boundaries.iter().enumerate() {
            for (start, _) in &boundaries[a..(a + 20).min(boundaries.len())] {
                let distance = crate::units::boundary_distance(end, start);
                let bound = Centroid::of(end).lower_bound(&Centroid::of(start));
                assert!(bound <= distance + 1e-9, "{bound} > {distance}");
                // And the early exit answers as the full sum does (away from the bound, where
                // the two orders of summation may round differently).
                for limit in [distance * 0.9, distance * 1.1] {
                    let within = boundary_distance_within(end, start, limit);
                    assert_eq!(within, (distance <= limit).then_some(distance), "{limit}");
                }
            }
        }
    }

    #[test]
    fn largest_component_of_a_cycle_and_a_tail() {
        // 0 -> 1 -> 2 -> 0 is a cycle; 3 -> 0 and 4 alone are not part of it.
        let g = graph(&[&[1], &[2], &[0], &[0], &[]]);
        assert_eq!(g.largest_component(), vec![0, 1, 2]);
    }
}
