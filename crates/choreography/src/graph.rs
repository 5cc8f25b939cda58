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

use crate::units::{Boundary, Unit, VELOCITY_HORIZON_S};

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

/// What the search for every unit's edges shares: the units that may follow each bar
/// position, and each boundary's centroids, from which a lower bound of
/// [`boundary_distance`] is cheap.
///
/// [`boundary_distance`]: crate::units::boundary_distance
struct EdgeSearch<'a> {
    units: &'a [Unit],
    boundaries: &'a [(Boundary, Boundary)],
    options: &'a GraphOptions,
    /// The units of each `(beats_per_bar, bar_position)`.
    by_position: HashMap<(usize, usize), Followers>,
    /// Centroids of the start and of the end boundary of each unit (as `boundaries`).
    centroids: Vec<(Centroid, Centroid)>,
    /// The boundaries' points, those whose start positions vary most over the library first:
    /// the order in which a sum of their distances passes a limit soonest.
    point_order: Vec<usize>,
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

    /// The position and the velocity (times [`VELOCITY_HORIZON_S`]) as six coordinates: two
    /// centroids differ in any one of them by at most their [`Centroid::lower_bound`].
    fn coordinates(&self) -> [f64; 6] {
        let v = self.velocity * VELOCITY_HORIZON_S;
        [
            self.position.x,
            self.position.y,
            self.position.z,
            v.x,
            v.y,
            v.z,
        ]
    }
}

/// The units that may follow one bar position, sorted along the centroid coordinate in which
/// their start boundaries spread most: a sorted projection. The units whose start is within
/// `t` of an end lie within `t` of it along that coordinate, so a search outwards from the
/// end's own coordinate stops at the first unit farther than `t`.
struct Followers {
    /// Which of [`Centroid::coordinates`] the units are sorted by.
    axis: usize,
    /// `(coordinate, unit)`, by coordinate.
    sorted: Vec<(f64, usize)>,
}

impl Followers {
    fn new(units: Vec<usize>, centroids: &[(Centroid, Centroid)]) -> Followers {
        let coordinates: Vec<[f64; 6]> = units
            .iter()
            .map(|&u| centroids[u].0.coordinates())
            .collect();
        let spread = |axis: usize| {
            let mean = coordinates.iter().map(|c| c[axis]).sum::<f64>() / units.len() as f64;
            coordinates
                .iter()
                .map(|c| (c[axis] - mean).powi(2))
                .sum::<f64>()
        };
        let axis = (0..6)
            .max_by(|&x, &y| spread(x).total_cmp(&spread(y)))
            .unwrap_or(0);
        let mut sorted: Vec<(f64, usize)> = coordinates
            .iter()
            .zip(units)
            .map(|(c, u)| (c[axis], u))
            .collect();
        sorted.sort_by(|x, y| x.0.total_cmp(&y.0));
        Followers { axis, sorted }
    }

    /// The units in order of their distance along the axis from `end`'s coordinate, each
    /// with that distance (at most its [`Centroid::lower_bound`] to `end`).
    fn outwards_from(&self, end: &Centroid) -> impl Iterator<Item = (f64, usize)> + '_ {
        let here = end.coordinates()[self.axis];
        let split = self.sorted.partition_point(|&(c, _)| c < here);
        let (mut left, mut right) = (split, split);
        std::iter::from_fn(move || {
            let gap_left = left.checked_sub(1).map(|l| here - self.sorted[l].0);
            let gap_right = self.sorted.get(right).map(|&(c, _)| c - here);
            let take_left = match (gap_left, gap_right) {
                (Some(l), Some(r)) => l <= r,
                (Some(_), None) => true,
                (None, Some(_)) => false,
                (None, None) => return None,
            };
            if take_left {
                left -= 1;
                gap_left.map(|gap| (gap, self.sorted[left].1))
            } else {
                right += 1;
                gap_right.map(|gap| (gap, self.sorted[right - 1].1))
            }
        })
    }
}

/// The `capacity` nearest edges offered so far, by distance and then by unit (the order of
/// a stable sort of the units in index order).
struct Nearest {
    capacity: usize,
    edges: Vec<Edge>,
}

impl Nearest {
    fn offer(&mut self, edge: Edge) {
        let key = |e: &Edge| (e.distance, e.to);
        let at = self.edges.partition_point(|e| key(e) < key(&edge));
        if at < self.capacity {
            self.edges.insert(at, edge);
            self.edges.truncate(self.capacity);
        }
    }

    /// The largest distance a unit may have and still be kept, given `bound`: once full, a
    /// unit farther than the last kept one (beyond rounding) cannot enter; with no room,
    /// none can.
    fn threshold(&self, bound: f64) -> f64 {
        match self
            .capacity
            .checked_sub(1)
            .map(|last| self.edges.get(last))
        {
            None => f64::NEG_INFINITY,
            Some(Some(last)) => bound.min(f64::from(last.distance) + ROUNDING_MARGIN),
            Some(None) => bound,
        }
    }
}

impl<'a> EdgeSearch<'a> {
    fn new(
        units: &'a [Unit],
        boundaries: &'a [(Boundary, Boundary)],
        options: &'a GraphOptions,
    ) -> Self {
        let centroids: Vec<(Centroid, Centroid)> = boundaries
            .iter()
            .map(|(start, end)| (Centroid::of(start), Centroid::of(end)))
            .collect();
        let mut by_unit_position: HashMap<(usize, usize), Vec<usize>> = HashMap::new();
        for (index, unit) in units.iter().enumerate() {
            by_unit_position
                .entry((unit.beats_per_bar, unit.bar_position))
                .or_default()
                .push(index);
        }
        let by_position = by_unit_position
            .into_iter()
            .map(|(position, members)| (position, Followers::new(members, &centroids)))
            .collect();
        EdgeSearch {
            units,
            boundaries,
            options,
            by_position,
            centroids,
            point_order: points_by_spread(boundaries),
        }
    }

    /// Whether the [`boundary_distance`] of `end` and `start` is surely more than `limit`:
    /// summed point by point, the points that vary most over the library first, and
    /// stopped as soon as the sum is past it. (Summed in another order than
    /// `boundary_distance` sums, it may differ in the last bits; the limits carry
    /// [`ROUNDING_MARGIN`], far more than that.)
    ///
    /// [`boundary_distance`]: crate::units::boundary_distance
    fn exceeds(&self, end: &Boundary, start: &Boundary, limit: f64) -> bool {
        let limit = limit * end.positions.len().max(1) as f64;
        let mut sum = 0.0;
        for &i in &self.point_order {
            sum += (end.positions[i] - start.positions[i]).length()
                + VELOCITY_HORIZON_S * (end.velocities[i] - start.velocities[i]).length();
            if sum > limit {
                return true;
            }
        }
        false
    }

    /// Whether `b` may follow `a` by a jump (its bar position aside): not `a` itself, nor its
    /// natural successor, nor a unit within two bars of it in its own dance.
    fn may_jump(&self, a: usize, b: usize) -> bool {
        let (unit, other) = (&self.units[a], &self.units[b]);
        b != a
            && Some(b) != unit.next
            && !(other.clip == unit.clip
                && (other.start_s - unit.end_s).abs()
                    < 2.0 * unit.beats_per_bar as f64 * (unit.end_s - unit.start_s))
    }

    /// The edges out of unit `a`: its natural successor, then the nearest units that may
    /// follow it. The search goes outwards from `a`'s end along the followers' sorted
    /// coordinate and stops where no unit left can be nearer than the last of those kept, so
    /// the edges are those of comparing every pair (the same distances, ties kept by unit
    /// order), for a fraction of the comparisons.
    fn edges_of(&self, a: usize) -> Vec<Edge> {
        let unit = &self.units[a];
        let want = (unit.bar_position + 1) % unit.beats_per_bar;
        let bound = self.options.max_distance + ROUNDING_MARGIN;
        let end = &self.boundaries[a].1;
        let end_centroid = &self.centroids[a].1;
        let mut nearest = Nearest {
            capacity: self.options.max_edges,
            edges: Vec::with_capacity(self.options.max_edges + 1),
        };
        let followers = self.by_position.get(&(unit.beats_per_bar, want));
        for (gap, b) in followers
            .into_iter()
            .flat_map(|f| f.outwards_from(end_centroid))
        {
            let threshold = nearest.threshold(bound);
            if gap > threshold {
                break;
            }
            if !self.may_jump(a, b) || end_centroid.lower_bound(&self.centroids[b].0) > threshold {
                continue;
            }
            let start = &self.boundaries[b].0;
            if self.exceeds(end, start, threshold) {
                continue;
            }
            let distance = crate::units::boundary_distance(end, start);
            let distance = crate::units::round_to(distance, 2) as f32;
            if f64::from(distance) <= self.options.max_distance {
                nearest.offer(Edge { to: b, distance });
            }
        }
        let mut edges = nearest.edges;
        if let Some(next) = unit.next {
            edges.insert(
                0,
                Edge {
                    to: next,
                    distance: 0.0,
                },
            );
        }
        edges
    }
}

/// The boundaries' points, by how far their start positions spread over the library (the
/// summed distance to their mean), most first.
fn points_by_spread(boundaries: &[(Boundary, Boundary)]) -> Vec<usize> {
    let points = boundaries
        .first()
        .map_or(0, |(start, _)| start.positions.len());
    let spread: Vec<f64> = (0..points)
        .map(|i| {
            let mean = boundaries
                .iter()
                .map(|(s, _)| s.positions[i])
                .sum::<DVec3>()
                / boundaries.len() as f64;
            boundaries
                .iter()
                .map(|(s, _)| (s.positions[i] - mean).length())
                .sum()
        })
        .collect();
    let mut order: Vec<usize> = (0..points).collect();
    order.sort_by(|&x, &y| spread[y].total_cmp(&spread[x]));
    order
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
            GraphOptions {
                max_distance: 12.0,
                max_edges: 1,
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
    fn ties_and_no_room_end_as_in_the_all_pairs_search() {
        // Twenty boundaries repeated over 300 units (a data set that lists its pairs several
        // times): many candidates at exactly the same distance, kept by unit order.
        let (units, mut boundaries) = random_units(300);
        for i in 20..boundaries.len() {
            boundaries[i] = boundaries[i % 20].clone();
        }
        for max_edges in [0, 2, 24] {
            let options = GraphOptions {
                max_distance: 20.0,
                max_edges,
            };
            let reference = all_pairs_graph(&units, &boundaries, &options);
            let tied = reference.edges.iter().any(|edges| {
                edges
                    .windows(2)
                    .any(|w| w[0].distance == w[1].distance && w[0].distance > 0.0)
            });
            assert_eq!(tied, max_edges > 1, "ties among the kept edges");
            assert_eq!(build_graph(&units, &boundaries, &options), reference);
        }
    }

    #[test]
    fn the_bounds_never_exceed_the_distance() {
        let (units, boundaries) = random_units(200);
        let options = GraphOptions::default();
        let search = EdgeSearch::new(&units, &boundaries, &options);
        for (a, (_, end)) in boundaries.iter().enumerate() {
            for (start, _) in &boundaries[a..(a + 20).min(boundaries.len())] {
                let distance = crate::units::boundary_distance(end, start);
                let bound = Centroid::of(end).lower_bound(&Centroid::of(start));
                assert!(bound <= distance + 1e-9, "{bound} > {distance}");
                // The sorted coordinates differ by no more than the bound.
                let (x, y) = (
                    Centroid::of(end).coordinates(),
                    Centroid::of(start).coordinates(),
                );
                for (x, y) in x.iter().zip(&y) {
                    assert!((x - y).abs() <= bound + 1e-9, "{x} - {y} > {bound}");
                }
                // And the early exit answers as the full sum does (away from the limit, where
                // the two orders of summation may round differently).
                for limit in [distance * 0.9, distance * 1.1] {
                    assert_eq!(
                        search.exceeds(end, start, limit),
                        distance > limit,
                        "{limit}"
                    );
                    let within = crate::units::boundary_distance_within(end, start, limit);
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
