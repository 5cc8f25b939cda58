//! Finding joints by name, so that metrics work on any skeleton.
//!
//! Names are compared lower-cased. A point's *base name* is its name without a trailing
//! `_end` (end sites are named `<joint>_end`). Its *side* is left when the base name contains
//! "left", starts with `l_` / `l.` or ends with `_l` / `.l` / `-l`, or is `L` followed by an
//! upper-case letter (`LThigh`); right likewise with "right" / `r`.

use crate::error::MetricsError;
use crate::motion::PointMotion;

/// Left or right side of the body.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Side {
    /// The figure's left.
    Left,
    /// The figure's right.
    Right,
}

/// The name without a trailing `_end`.
pub(crate) fn base_name(name: &str) -> &str {
    name.strip_suffix("_end").unwrap_or(name)
}

/// Whether `name` is an end site (`<joint>_end`).
pub(crate) fn is_end(name: &str) -> bool {
    name.ends_with("_end")
}

/// The side a point's name says, if any.
pub fn side_of(name: &str) -> Option<Side> {
    let base = base_name(name);
    let lower = base.to_lowercase();
    let chars: Vec<char> = base.chars().collect();
    let marked = |word: &str, letter: char| {
        let upper = letter.to_ascii_uppercase();
        lower.contains(word)
            || [format!("{letter}_"), format!("{letter}.")]
                .iter()
                .any(|p| lower.starts_with(p.as_str()))
            || [
                format!("_{letter}"),
                format!(".{letter}"),
                format!("-{letter}"),
            ]
            .iter()
            .any(|s| lower.ends_with(s.as_str()))
            || (chars.len() > 1 && chars[0] == upper && chars[1].is_uppercase())
    };
    let left = marked("left", 'l');
    let right = marked("right", 'r');
    match (left, right) {
        (true, false) => Some(Side::Left),
        (false, true) => Some(Side::Right),
        _ => None,
    }
}

/// The first point of `names` whose name contains "hips" or "pelvis", else the first point
/// without a parent.
pub(crate) fn find_root(names: &[String], parents: &[Option<usize>]) -> Option<usize> {
    names
        .iter()
        .position(|n| {
            let n = n.to_lowercase();
            !is_end(&n) && (n.contains("hips") || n.contains("pelvis"))
        })
        .or_else(|| parents.iter().position(Option::is_none))
}

/// A pattern for one joint: the base name must contain one of `any` and none of `not`.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Pattern {
    /// Substrings, one of which must occur.
    pub any: &'static [&'static str],
    /// Substrings none of which may occur.
    pub not: &'static [&'static str],
    /// Whether end sites count (else joints only).
    pub ends: bool,
}

impl Pattern {
    fn matches(&self, name: &str) -> bool {
        if is_end(name) && !self.ends {
            return false;
        }
        let lower = base_name(name).to_lowercase();
        self.any.iter().any(|w| lower.contains(w)) && !self.not.iter().any(|w| lower.contains(w))
    }

    fn describe(&self) -> String {
        let mut s = self
            .any
            .iter()
            .map(|w| format!("\"{w}\""))
            .collect::<Vec<_>>()
            .join(" or ");
        if !self.not.is_empty() {
            s += &format!(" but not {}", self.not.join("/"));
        }
        if self.ends {
            s += " (end sites too)";
        }
        s
    }
}

/// The first point matching the first pattern that matches anything, on `side` (or on no
/// side when `side` is `None`).
pub(crate) fn find(
    motion: &PointMotion,
    what: &str,
    side: Option<Side>,
    patterns: &[Pattern],
) -> Result<usize, MetricsError> {
    for pattern in patterns {
        let found = motion
            .names
            .iter()
            .position(|n| pattern.matches(n) && (side.is_none() || side_of(n) == side));
        if let Some(found) = found {
            return Ok(found);
        }
    }
    Err(MetricsError::MissingJoint {
        what: what.to_string(),
        patterns: patterns
            .iter()
            .map(Pattern::describe)
            .collect::<Vec<_>>()
            .join("; then "),
    })
}

/// All points on `side` whose base name contains "foot", "toe" or "ankle" (joints and end
/// sites): on the Dance-with-Melody skeleton `<Side>Foot` and `<Side>Foot_end` (the toe), on
/// the Bandai-Namco one `Foot_*`, `Toes_*` and `Toes_*_end`.
pub fn foot_points(motion: &PointMotion, side: Side) -> Result<Vec<usize>, MetricsError> {
    let pattern = Pattern {
        any: &["foot", "toe", "ankle"],
        not: &[],
        ends: true,
    };
    let found: Vec<usize> = (0..motion.point_count())
        .filter(|&p| pattern.matches(&motion.names[p]) && side_of(&motion.names[p]) == Some(side))
        .collect();
    if found.is_empty() {
        return Err(MetricsError::MissingJoint {
            what: format!("{side:?} foot").to_lowercase(),
            patterns: pattern.describe() + " with a side in the name",
        });
    }
    Ok(found)
}
