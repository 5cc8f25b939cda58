//! The built-in table of body parts and the joint names that the common naming schemes give
//! them, and the labelling of a skeleton's joints with those parts.
//!
//! A name is normalised before it is looked up: everything up to the last `:` or `|` (a
//! namespace such as `mixamorig:`) goes, the rest is lower-cased and split at every character
//! that is not a letter or digit, leading tool prefixes (`Bip01`, `DEF`, `ORG`, `MCH`,
//! `joint`, ...) are dropped and the words joined again: `mixamorig:LeftUpLeg`,
//! `Bip01 L Thigh`, `DEF-thigh.L` and `L_Hip` become `leftupleg`, `lthigh`, `thighl` and
//! `lhip`. A side is a leading or trailing `left`/`right`/`l`/`r`.
//!
//! Where a word means different parts in different schemes, the joints of one side are taken
//! in file order (a parent before its children) and each gets the first of its word's parts
//! that is still free: `shoulder` is the clavicle in Mixamo and CMU (`LeftShoulder` then
//! `LeftArm`) but the upper arm in SMPL and in the shared `mocapbank.bvh` (after
//! `left_collar`/`LeftCollar`); `foot` is the foot in Mixamo but the toe in SMPL (after
//! `left_ankle`); `hand` is SMPL's extra joint beyond `left_wrist` and stays unmapped there.

use bvh::Skeleton;
use std::fmt;

/// A side of the body.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Side {
    /// The character's left.
    Left,
    /// The character's right.
    Right,
}

/// The parts of one side: arm and leg, from the body outwards.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Limb {
    /// Clavicle (Mixamo's `LeftShoulder`, SMPL's `left_collar`).
    Clavicle,
    /// Upper arm (`LeftArm`, `upper_arm.L`, SMPL's `left_shoulder`).
    UpperArm,
    /// Forearm (`LeftForeArm`, `forearm.L`, SMPL's `left_elbow`).
    Forearm,
    /// Hand (`LeftHand`, `hand.L`, SMPL's `left_wrist`).
    Hand,
    /// Upper leg (`LeftUpLeg`, `thigh.L`, SMPL's `left_hip`).
    UpperLeg,
    /// Lower leg (`LeftLeg`, `shin.L`, SMPL's `left_knee`).
    LowerLeg,
    /// Foot (`LeftFoot`, `foot.L`, SMPL's `left_ankle`).
    Foot,
    /// Toe (`LeftToeBase`, `toe.L`, SMPL's `left_foot`).
    Toe,
}

/// A canonical body part.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Part {
    /// The hips (pelvis): the root of the body.
    Hips,
    /// The lowest joint of the spine chain.
    Spine,
    /// The highest joint of the spine chain, below the neck (only when the chain has two or
    /// more joints).
    Chest,
    /// The lowest neck joint.
    Neck,
    /// The head.
    Head,
    /// A part of an arm or a leg.
    Sided(Side, Limb),
}

impl fmt::Display for Part {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let sided = |side: &Side| match side {
            Side::Left => "left",
            Side::Right => "right",
        };
        match self {
            Part::Hips => write!(f, "hips"),
            Part::Spine => write!(f, "spine"),
            Part::Chest => write!(f, "chest"),
            Part::Neck => write!(f, "neck"),
            Part::Head => write!(f, "head"),
            Part::Sided(side, limb) => {
                let limb = match limb {
                    Limb::Clavicle => "clavicle",
                    Limb::UpperArm => "upper arm",
                    Limb::Forearm => "forearm",
                    Limb::Hand => "hand",
                    Limb::UpperLeg => "upper leg",
                    Limb::LowerLeg => "lower leg",
                    Limb::Foot => "foot",
                    Limb::Toe => "toe",
                };
                write!(f, "{} {limb}", sided(side))
            }
        }
    }
}

/// Tool prefixes dropped from the front of a name (as whole words).
const PREFIXES: &[&str] = &[
    "bip01", "bip001", "bip", "def", "org", "mch", "joint", "jnt",
];

/// Words of the trunk: what they name.
enum Trunk {
    Hips,
    Spine,
    Neck,
    Head,
}

/// The trunk word `normalised` is, if any.
fn trunk(normalised: &str) -> Option<Trunk> {
    let numbered = |stem: &str| {
        normalised
            .strip_prefix(stem)
            .is_some_and(|rest| rest.bytes().all(|b| b.is_ascii_digit()))
    };
    match normalised {
        "hips" | "hip" | "pelvis" => Some(Trunk::Hips),
        "head" => Some(Trunk::Head),
        "lowerback" | "upperback" | "upperchest" | "torso" | "abdomen" | "abdomenlower"
        | "abdomenupper" | "waist" => Some(Trunk::Spine),
        "lowerneck" | "upperneck" => Some(Trunk::Neck),
        _ if numbered("spine") || numbered("chest") => Some(Trunk::Spine),
        _ if numbered("neck") => Some(Trunk::Neck),
        _ => None,
    }
}

/// The limb parts a side-less word may name, in the order they are given out.
fn limb(word: &str) -> &'static [Limb] {
    use Limb::*;
    match word {
        "shoulder" => &[Clavicle, UpperArm],
        "clavicle" | "collar" | "collarbone" => &[Clavicle],
        "arm" | "upperarm" | "uparm" | "humerus" => &[UpperArm],
        "forearm" | "lowerarm" | "lowarm" | "elbow" => &[Forearm],
        "hand" | "wrist" => &[Hand],
        "upleg" | "upperleg" | "thigh" | "hip" | "femur" => &[UpperLeg],
        "leg" | "lowerleg" | "lowleg" | "shin" | "calf" | "knee" | "tibia" => &[LowerLeg],
        "foot" => &[Foot, Toe],
        "ankle" => &[Foot],
        "toe" | "toes" | "toebase" | "ball" => &[Toe],
        _ => &[],
    }
}

/// The normalised form of a joint name (see the module's documentation).
pub fn normalise(name: &str) -> String {
    let local = name.rsplit([':', '|']).next().unwrap_or(name);
    let lower = local.to_ascii_lowercase();
    let mut words: Vec<&str> = lower
        .split(|c: char| !c.is_ascii_alphanumeric())
        .filter(|word| !word.is_empty())
        .collect();
    while words.len() > 1 && (PREFIXES.contains(&words[0]) || words[0].starts_with("mixamorig")) {
        words.remove(0);
    }
    words.concat()
}

/// The side and limb parts a normalised name gives, if it names a limb.
fn sided(normalised: &str) -> Option<(Side, &'static [Limb])> {
    let marks = [
        ("left", Side::Left),
        ("right", Side::Right),
        ("l", Side::Left),
        ("r", Side::Right),
    ];
    for (mark, side) in marks {
        for word in [normalised.strip_prefix(mark), normalised.strip_suffix(mark)]
            .into_iter()
            .flatten()
        {
            let parts = limb(word);
            if !parts.is_empty() {
                return Some((side, parts));
            }
        }
    }
    None
}

/// The part of every joint of `skeleton` the table places (`None` for the others), in joint
/// order.
///
/// The hips are the first hips word in file order, the neck the first neck word below them,
/// the head the first `head`; the spine chain is every spine word below the hips: its first
/// joint is [`Part::Spine`], its last (when there are two or more) [`Part::Chest`].
pub fn body_parts(skeleton: &Skeleton) -> Vec<Option<Part>> {
    let joints = &skeleton.joints;
    let mut parts: Vec<Option<Part>> = vec![None; joints.len()];
    let names: Vec<String> = joints.iter().map(|joint| normalise(&joint.name)).collect();
    let below = |joint: usize, ancestor: usize| {
        let mut at = joints[joint].parent;
        while let Some(parent) = at {
            if parent == ancestor {
                return true;
            }
            at = joints[parent].parent;
        }
        false
    };

    let Some(hips) = names
        .iter()
        .position(|name| matches!(trunk(name), Some(Trunk::Hips)))
    else {
        return parts;
    };
    parts[hips] = Some(Part::Hips);
    let spine: Vec<usize> = (0..joints.len())
        .filter(|&j| matches!(trunk(&names[j]), Some(Trunk::Spine)) && below(j, hips))
        .collect();
    if let Some(&first) = spine.first() {
        parts[first] = Some(Part::Spine);
    }
    if let [_, .., last] = spine[..] {
        parts[last] = Some(Part::Chest);
    }
    if let Some(neck) =
        (0..joints.len()).find(|&j| matches!(trunk(&names[j]), Some(Trunk::Neck)) && below(j, hips))
    {
        parts[neck] = Some(Part::Neck);
    }
    if let Some(head) =
        (0..joints.len()).find(|&j| matches!(trunk(&names[j]), Some(Trunk::Head)) && below(j, hips))
    {
        parts[head] = Some(Part::Head);
    }

    let mut taken: Vec<(Side, Limb)> = Vec::new();
    for j in 0..joints.len() {
        if parts[j].is_some() || !below(j, hips) {
            continue;
        }
        let Some((side, limbs)) = sided(&names[j]) else {
            continue;
        };
        if let Some(&limb) = limbs.iter().find(|&&limb| !taken.contains(&(side, limb))) {
            taken.push((side, limb));
            parts[j] = Some(Part::Sided(side, limb));
        }
    }
    parts
}

/// The parts a skeleton must have to be retargeted: hips, a spine and both legs down to the
/// feet.
pub const REQUIRED: [Part; 8] = [
    Part::Hips,
    Part::Spine,
    Part::Sided(Side::Left, Limb::UpperLeg),
    Part::Sided(Side::Left, Limb::LowerLeg),
    Part::Sided(Side::Left, Limb::Foot),
    Part::Sided(Side::Right, Limb::UpperLeg),
    Part::Sided(Side::Right, Limb::LowerLeg),
    Part::Sided(Side::Right, Limb::Foot),
];

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_are_normalised_case_separator_and_prefix_insensitively() {
        assert_eq!(normalise("mixamorig:LeftUpLeg"), "leftupleg");
        assert_eq!(normalise("mixamorig1:Hips"), "hips");
        assert_eq!(normalise("Bip01 L Thigh"), "lthigh");
        assert_eq!(normalise("DEF-thigh.L"), "thighl");
        assert_eq!(normalise("L_Hip"), "lhip");
        assert_eq!(normalise("joint_Root"), "root");
        assert_eq!(normalise("Armature|spine.001"), "spine001");
        assert_eq!(
            sided("thighl").map(|(s, l)| (s, l[0])),
            Some((Side::Left, Limb::UpperLeg))
        );
        assert_eq!(
            sided("rightforearm").map(|(s, l)| (s, l[0])),
            Some((Side::Right, Limb::Forearm))
        );
        assert_eq!(sided("lhipjoint"), None);
        assert_eq!(sided("lowerback"), None);
    }
}
