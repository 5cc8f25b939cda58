//! What a retargeting did: the joint pairs, the joints left at rest, the scale.

use crate::mapping::{Correspondence, Matched};
use bvh::Skeleton;
use rotations::DQuat;
use std::fmt;

/// One target joint and the source joint it follows.
#[derive(Debug, Clone, PartialEq)]
pub struct Pair {
    /// The target joint's name.
    pub target: String,
    /// The source joint's name.
    pub source: String,
    /// How the pair was found.
    pub matched: Matched,
}

/// Which target joints follow which source joints, and which were left at rest.
#[derive(Debug, Clone, PartialEq)]
pub struct Report {
    /// The driven target joints, in target order.
    pub pairs: Vec<Pair>,
    /// The target joints that keep their rest rotation (no source, or no three rotation
    /// channels to turn with), in target order.
    pub at_rest: Vec<String>,
    /// Target leg length over source leg length: the scale of the root's travel and height.
    pub leg_ratio: f64,
    /// The target joint whose position channels carry the travel; `None` when the hips and
    /// the joints above them have no position channels (the motion then stays in place).
    pub translation_joint: Option<String>,
    /// The rotation from the source's world axes to the target's (identity when both are Y
    /// up and face the same way): the source's world directions, turned by it, are the ones
    /// the target's bones follow.
    pub axes: DQuat,
}

impl Report {
    pub(crate) fn new(
        source: &Skeleton,
        target: &Skeleton,
        correspondence: &Correspondence,
        driven: &[bool],
        leg_ratio: f64,
        translation: Option<usize>,
        axes: DQuat,
    ) -> Report {
        let mut pairs = Vec::new();
        let mut at_rest = Vec::new();
        for (t, joint) in target.joints.iter().enumerate() {
            match correspondence.source_of[t] {
                Some((s, matched)) if driven[t] => pairs.push(Pair {
                    target: joint.name.clone(),
                    source: source.joints[s].name.clone(),
                    matched,
                }),
                _ => at_rest.push(joint.name.clone()),
            }
        }
        Report {
            pairs,
            at_rest,
            leg_ratio,
            translation_joint: translation.map(|j| target.joints[j].name.clone()),
            axes,
        }
    }

    /// The source joint that target joint `target` follows, if any.
    pub fn source_of(&self, target: &str) -> Option<&str> {
        self.pairs
            .iter()
            .find(|pair| pair.target == target)
            .map(|pair| pair.source.as_str())
    }
}

impl fmt::Display for Report {
    /// One line per pair (`target <- source (part)`), then the joints at rest and the scale.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        for pair in &self.pairs {
            let how = match pair.matched {
                Matched::Table(part) => part.to_string(),
                Matched::Map => "map".to_string(),
            };
            writeln!(f, "{} <- {} ({how})", pair.target, pair.source)?;
        }
        if self.at_rest.is_empty() {
            writeln!(f, "at rest: none")?;
        } else {
            writeln!(
                f,
                "at rest ({}): {}",
                self.at_rest.len(),
                self.at_rest.join(", ")
            )?;
        }
        match &self.translation_joint {
            Some(joint) => write!(
                f,
                "travel on {joint}, scaled by the leg ratio {:.4}",
                self.leg_ratio
            ),
            None => write!(
                f,
                "no position channels above the hips: the motion stays in place (leg ratio {:.4})",
                self.leg_ratio
            ),
        }
    }
}
