//! The transition graph between units: which unit may follow which.
//!
//! Unit `a` may be followed by unit `b` when both come from songs with the same number of
//! beats per bar, `b` sits on the next beat of the bar (`b.bar_position == a.bar_position + 1`
//! modulo the metre, so that bars stay bars), and the end of `a` is close to the start of `b`:
//! [`boundary_distance`] (mean point distance plus a quarter second of velocity difference, in
//! the heading frame) at most [`GraphOptions::max_distance`]. Of those, the
//! [`GraphOptions::max_edges`] nearest are kept. A unit's natural successor (the next beat of
//! its own dance) is always an edge, with distance 0. Units near `a` in its own dance (within
//! two bars) are not linked: such a jump would only repeat or skip a beat.

use serde::{Deserialize, Serialize};

use crate::units::{Boundary, Unit, boundary_distance};

/// How the graph is built.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct GraphOptions {
    /// Largest [`boundary_distance`] of an edge, in file units (cm for the data set).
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

/// Builds the graph of `units` whose end/start boundaries are `boundaries`.
pub fn build_graph(
    units: &[Unit],
    boundaries: &[(Boundary, Boundary)],
    options: &GraphOptions,
) -> Graph {
    let edges = (0..units.len())
        .map(|a| {
            let unit = &units[a];
            let want = (unit.bar_position + 1) % unit.beats_per_bar;
            let mut candidates: Vec<Edge> = units
                .iter()
                .enumerate()
                .filter(|(b, other)| {
                    *b != a
                        && Some(*b) != unit.next
                        && other.beats_per_bar == unit.beats_per_bar
                        && other.bar_position == want
                        && !(other.clip == unit.clip
                            && (other.start_s - unit.end_s).abs()
                                < 2.0 * unit.beats_per_bar as f64 * (unit.end_s - unit.start_s))
                })
                .map(|(b, _)| Edge {
                    to: b,
                    distance: crate::units::round_to(
                        boundary_distance(&boundaries[a].1, &boundaries[b].0),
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

    #[test]
    fn largest_component_of_a_cycle_and_a_tail() {
        // 0 -> 1 -> 2 -> 0 is a cycle; 3 -> 0 and 4 alone are not part of it.
        let g = graph(&[&[1], &[2], &[0], &[0], &[]]);
        assert_eq!(g.largest_component(), vec![0, 1, 2]);
    }
}
