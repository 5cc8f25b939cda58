//! What can go wrong retargeting: each error names the skeleton (source or target), the joint
//! and the problem, in one line.

use std::fmt;

/// Which of the two skeletons an error is about.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Role {
    /// The skeleton the motion comes from.
    Source,
    /// The skeleton the motion is put on.
    Target,
}

impl fmt::Display for Role {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Role::Source => "source",
            Role::Target => "target",
        })
    }
}

/// Retargeting failed; nothing was produced.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum RetargetError {
    /// A skeleton is malformed: an empty or duplicate joint name, a NaN offset, a parent after
    /// its child, too many joints.
    #[error("the {role} skeleton {problem}")]
    Skeleton {
        /// Which skeleton.
        role: Role,
        /// What is wrong, naming the joint.
        problem: String,
    },
    /// A skeleton lacks parts that retargeting needs (hips, a spine, both legs).
    #[error(
        "the {role} skeleton has no joint for {missing} (the name table knows Mixamo, CMU, \
         Rigify, SMPL, Bandai-Namco and choreo names; name the joints with a map)"
    )]
    MissingParts {
        /// Which skeleton.
        role: Role,
        /// The missing parts, comma separated (`left foot, right foot`).
        missing: String,
    },
    /// The explicit joint map is unusable: it names a joint that does not exist, maps two
    /// target joints to one source joint, or reverses the hierarchy (a cycle).
    #[error("the joint map {problem}")]
    Map {
        /// What is wrong, naming the joints.
        problem: String,
    },
    /// The source motion cannot be retargeted: its values do not fit its skeleton, a value is
    /// not finite.
    #[error("the source motion {problem}")]
    Motion {
        /// What is wrong.
        problem: String,
    },
}
