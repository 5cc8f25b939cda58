//! Which target joint follows which source joint: the checks both skeletons must pass, the
//! built-in table's pairs, the explicit map that overrides them, and the joint each driven
//! bone aims at.

use crate::error::{RetargetError, Role};
use crate::names::{self, Part, REQUIRED};
use bvh::Skeleton;
use std::collections::{BTreeMap, HashMap};

/// The most joints a skeleton may have: the bvh crate's bound (real rigs have 20 to a few
/// hundred, a body with a full face rig about 1 000), which keeps the ancestor walks of the
/// map checks small.
pub const MAX_JOINTS: usize = bvh::limits::MAX_JOINTS;

/// How a target joint found its source joint.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Matched {
    /// Both joints have this part in the built-in name table.
    Table(Part),
    /// The explicit map names the pair.
    Map,
}

/// The correspondence of a target skeleton to a source skeleton.
#[derive(Debug, Clone)]
pub(crate) struct Correspondence {
    /// Per target joint: the source joint it follows and how that was found.
    pub source_of: Vec<Option<(usize, Matched)>>,
    /// The table's part of every target joint.
    pub target_parts: Vec<Option<Part>>,
    /// The table's part of every source joint.
    pub source_parts: Vec<Option<Part>>,
}

impl Correspondence {
    /// The target joint of `part`.
    pub fn target(&self, part: Part) -> Option<usize> {
        self.target_parts.iter().position(|p| *p == Some(part))
    }

    /// The source joint of `part`.
    pub fn source(&self, part: Part) -> Option<usize> {
        self.source_parts.iter().position(|p| *p == Some(part))
    }
}

/// Checks what every later step relies on: a bounded, non-empty joint list, each parent before
/// its child, names present and unique, finite offsets.
pub(crate) fn check_skeleton(skeleton: &Skeleton, role: Role) -> Result<(), RetargetError> {
    let problem = |problem: String| RetargetError::Skeleton { role, problem };
    let count = skeleton.joints.len();
    if count == 0 {
        return Err(problem("has no joints".into()));
    }
    if count > MAX_JOINTS {
        return Err(problem(format!(
            "has {count} joints, more than the {MAX_JOINTS} a skeleton may have"
        )));
    }
    let mut seen: HashMap<&str, usize> = HashMap::with_capacity(count);
    for (index, joint) in skeleton.joints.iter().enumerate() {
        if joint.name.trim().is_empty() {
            return Err(problem(format!(
                "has a joint without a name (joint {index})"
            )));
        }
        if let Some(first) = seen.insert(joint.name.as_str(), index) {
            return Err(problem(format!(
                "has two joints named \"{}\" (joints {first} and {index})",
                joint.name
            )));
        }
        if joint.parent.is_some_and(|parent| parent >= index) {
            return Err(problem(format!(
                "lists joint \"{}\" before its parent",
                joint.name
            )));
        }
        if !joint.offset.is_finite() || joint.end_site.is_some_and(|end| !end.is_finite()) {
            return Err(problem(format!(
                "has a non-finite offset at joint \"{}\"",
                joint.name
            )));
        }
    }
    Ok(())
}

/// Whether joint `joint` lies below `ancestor`.
pub(crate) fn is_below(skeleton: &Skeleton, joint: usize, ancestor: usize) -> bool {
    let mut at = skeleton.joints[joint].parent;
    while let Some(parent) = at {
        if parent == ancestor {
            return true;
        }
        at = skeleton.joints[parent].parent;
    }
    false
}

/// The parts of [`REQUIRED`] that `parts` lacks, as `"left foot, right foot"`.
fn missing(parts: &[Option<Part>]) -> Option<String> {
    let missing: Vec<String> = REQUIRED
        .iter()
        .filter(|part| !parts.contains(&Some(**part)))
        .map(ToString::to_string)
        .collect();
    (!missing.is_empty()).then(|| missing.join(", "))
}

/// Pairs the joints of `target` with those of `source`: the explicit `map` (target name ->
/// source name) first, then the table's parts for the joints it leaves. Refuses skeletons
/// without hips, a spine and legs (after the map) and maps that name unknown joints, give one
/// source joint to two target joints or turn the hierarchy upside down.
pub(crate) fn correspond(
    source: &Skeleton,
    target: &Skeleton,
    map: &BTreeMap<String, String>,
) -> Result<Correspondence, RetargetError> {
    let mut source_parts = names::body_parts(source);
    let mut target_parts = names::body_parts(target);
    let mut source_of: Vec<Option<(usize, Matched)>> = vec![None; target.joints.len()];
    let mut source_used = vec![false; source.joints.len()];

    let mut by_source: HashMap<usize, &str> = HashMap::new();
    for (target_name, source_name) in map {
        let t = target.find(target_name).ok_or_else(|| RetargetError::Map {
            problem: format!(
                "names target joint \"{target_name}\", which the target skeleton does not have"
            ),
        })?;
        let s = source.find(source_name).ok_or_else(|| RetargetError::Map {
            problem: format!("names source joint \"{source_name}\" (for \"{target_name}\"), which the source skeleton does not have"),
        })?;
        if let Some(other) = by_source.insert(s, target_name) {
            return Err(RetargetError::Map {
                problem: format!(
                    "maps both \"{other}\" and \"{target_name}\" to source joint \"{source_name}\""
                ),
            });
        }
        source_of[t] = Some((s, Matched::Map));
        source_used[s] = true;
        // A mapped pair takes on its counterpart's part, so that a map can name the hips or
        // feet of a skeleton the table does not know.
        match (target_parts[t], source_parts[s]) {
            (None, Some(part)) => {
                clear(&mut target_parts, part);
                target_parts[t] = Some(part);
            }
            (Some(part), None) => {
                clear(&mut source_parts, part);
                source_parts[s] = Some(part);
            }
            _ => {}
        }
    }
    check_order(source, target, &source_of)?;
    if let Some(missing) = missing(&target_parts) {
        return Err(RetargetError::MissingParts {
            role: Role::Target,
            missing,
        });
    }
    if let Some(missing) = missing(&source_parts) {
        return Err(RetargetError::MissingParts {
            role: Role::Source,
            missing,
        });
    }
    for t in 0..target.joints.len() {
        if source_of[t].is_some() {
            continue;
        }
        let Some(part) = target_parts[t] else {
            continue;
        };
        if let Some(s) = source_parts.iter().position(|p| *p == Some(part))
            && !source_used[s]
        {
            source_of[t] = Some((s, Matched::Table(part)));
            source_used[s] = true;
        }
    }
    Ok(Correspondence {
        source_of,
        target_parts,
        source_parts,
    })
}

/// Takes `part` away from whichever joint has it.
fn clear(parts: &mut [Option<Part>], part: Part) {
    for slot in parts.iter_mut().filter(|slot| **slot == Some(part)) {
        *slot = None;
    }
}

/// Refuses a correspondence that turns the hierarchy upside down: a target joint above
/// another whose source lies below the other's source (following such a map would chase its
/// own tail: a cycle).
fn check_order(
    source: &Skeleton,
    target: &Skeleton,
    source_of: &[Option<(usize, Matched)>],
) -> Result<(), RetargetError> {
    for (lower, pair) in source_of.iter().enumerate() {
        let Some((lower_source, _)) = *pair else {
            continue;
        };
        let mut at = target.joints[lower].parent;
        while let Some(upper) = at {
            if let Some((upper_source, _)) = source_of[upper]
                && (upper_source == lower_source || is_below(source, upper_source, lower_source))
            {
                return Err(RetargetError::Map {
                    problem: format!(
                        "makes a cycle: target \"{}\" is above \"{}\" but its source \"{}\" is not above \"{}\"",
                        target.joints[upper].name,
                        target.joints[lower].name,
                        source.joints[upper_source].name,
                        source.joints[lower_source].name,
                    ),
                });
            }
            at = target.joints[upper].parent;
        }
    }
    Ok(())
}

/// The joint each driven target joint aims at: its one driven descendant with no driven joint
/// between, or (where there are several, at the hips and the chest) the one up the spine.
/// `None` where there is none or its source does not lie below the joint's source; such a
/// joint takes its source's rotation without a direction to follow.
pub(crate) fn aims(
    source: &Skeleton,
    target: &Skeleton,
    correspondence: &Correspondence,
    driven: &[bool],
) -> Vec<Option<usize>> {
    let joints = &target.joints;
    let mut nearest_driven: Vec<Option<usize>> = vec![None; joints.len()];
    let mut candidates: Vec<Vec<usize>> = vec![Vec::new(); joints.len()];
    for (j, joint) in joints.iter().enumerate() {
        let Some(parent) = joint.parent else {
            continue;
        };
        nearest_driven[j] = if driven[parent] {
            Some(parent)
        } else {
            nearest_driven[parent]
        };
        if driven[j]
            && let Some(above) = nearest_driven[j]
        {
            candidates[above].push(j);
        }
    }
    let up_the_spine = [Part::Spine, Part::Chest, Part::Neck, Part::Head];
    (0..joints.len())
        .map(|t| {
            let (s, _) = correspondence.source_of[t]?;
            let chosen = match candidates[t][..] {
                [only] => only,
                [] => return None,
                _ => *up_the_spine.iter().find_map(|part| {
                    candidates[t]
                        .iter()
                        .find(|&&c| correspondence.target_parts[c] == Some(*part))
                })?,
            };
            let (aim_source, _) = correspondence.source_of[chosen]?;
            is_below(source, aim_source, s).then_some(chosen)
        })
        .collect()
}

/// Reads a joint map: a TOML table of `"target joint" = "source joint"` pairs.
///
/// ```
/// let map = retarget::map_from_toml("\"mixamorig:Hips\" = \"Hips\"\nspine_01 = \"Spine\"\n")?;
/// assert_eq!(map["spine_01"], "Spine");
/// # Ok::<(), retarget::RetargetError>(())
/// ```
pub fn map_from_toml(text: &str) -> Result<BTreeMap<String, String>, RetargetError> {
    let table: toml::Table = text
        .parse()
        .map_err(|error: toml::de::Error| RetargetError::Map {
            problem: format!("is not valid TOML: {}", error.message()),
        })?;
    table
        .into_iter()
        .map(|(target, source)| match source {
            toml::Value::String(source) if !source.is_empty() && !target.is_empty() => {
                Ok((target, source))
            }
            other => Err(RetargetError::Map {
                problem: format!(
                    "maps \"{target}\" to {other}, expected a non-empty source joint name in quotes"
                ),
            }),
        })
        .collect()
}
