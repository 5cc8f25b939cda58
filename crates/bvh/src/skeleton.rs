//! The joint hierarchy of a BVH file.

use rotations::{Axis, DVec3, EulerOrder};

/// One channel of a joint, as named in a `CHANNELS` line.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Channel {
    /// `Xposition`, `Yposition` or `Zposition`: a translation in file units.
    Position(Axis),
    /// `Xrotation`, `Yrotation` or `Zrotation`: an angle in degrees.
    Rotation(Axis),
}

impl Channel {
    /// The name as written in a BVH file, e.g. `"Zrotation"`.
    pub fn name(self) -> &'static str {
        match self {
            Channel::Position(Axis::X) => "Xposition",
            Channel::Position(Axis::Y) => "Yposition",
            Channel::Position(Axis::Z) => "Zposition",
            Channel::Rotation(Axis::X) => "Xrotation",
            Channel::Rotation(Axis::Y) => "Yrotation",
            Channel::Rotation(Axis::Z) => "Zrotation",
        }
    }

    /// Parses a channel name (case-insensitive, as real files vary).
    pub fn from_name(name: &str) -> Option<Channel> {
        let lower = name.to_ascii_lowercase();
        let axis = match lower.as_bytes().first()? {
            b'x' => Axis::X,
            b'y' => Axis::Y,
            b'z' => Axis::Z,
            _ => return None,
        };
        match &lower[1..] {
            "position" => Some(Channel::Position(axis)),
            "rotation" => Some(Channel::Rotation(axis)),
            _ => None,
        }
    }
}

/// A joint: `ROOT` or `JOINT` in the file.
#[derive(Debug, Clone, PartialEq)]
pub struct Joint {
    /// The joint's name, unique within its skeleton (`mixamorig:Hips` is a valid name).
    pub name: String,
    /// Index of the parent joint in [`Skeleton::joints`]; `None` for a root.
    pub parent: Option<usize>,
    /// Translation from the parent joint in the rest pose, in file units.
    pub offset: DVec3,
    /// The joint's channels in file order.
    pub channels: Vec<Channel>,
    /// The `End Site` offset, for a joint that ends a chain.
    pub end_site: Option<DVec3>,
}

impl Joint {
    /// The Euler order of this joint's rotation channels, `None` when it has no (or not exactly
    /// three distinct) rotation channels.
    pub fn rotation_order(&self) -> Option<EulerOrder> {
        let axes: Vec<Axis> = self
            .channels
            .iter()
            .filter_map(|channel| match channel {
                Channel::Rotation(axis) => Some(*axis),
                Channel::Position(_) => None,
            })
            .collect();
        EulerOrder::from_axes(axes.try_into().ok()?)
    }

    /// Whether the joint has rotation channels (and so a quaternion feature).
    pub fn has_rotation(&self) -> bool {
        self.channels
            .iter()
            .any(|channel| matches!(channel, Channel::Rotation(_)))
    }
}

/// The joint hierarchy: joints in depth-first file order, so a parent always comes before its
/// children.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Skeleton {
    /// All joints, in file order.
    pub joints: Vec<Joint>,
}

impl Skeleton {
    /// Number of values one frame of motion has for this skeleton.
    pub fn channel_count(&self) -> usize {
        self.joints.iter().map(|joint| joint.channels.len()).sum()
    }

    /// Index of the first channel of each joint within a frame.
    pub fn channel_starts(&self) -> Vec<usize> {
        let mut start = 0;
        self.joints
            .iter()
            .map(|joint| {
                let this = start;
                start += joint.channels.len();
                this
            })
            .collect()
    }

    /// Index of the joint called `name`.
    pub fn find(&self, name: &str) -> Option<usize> {
        self.joints.iter().position(|joint| joint.name == name)
    }

    /// Names of all joints, in file order.
    pub fn joint_names(&self) -> Vec<&str> {
        self.joints
            .iter()
            .map(|joint| joint.name.as_str())
            .collect()
    }

    /// Indices of the direct children of `joint`.
    pub fn children(&self, joint: usize) -> impl Iterator<Item = usize> + '_ {
        self.joints
            .iter()
            .enumerate()
            .filter(move |(_, candidate)| candidate.parent == Some(joint))
            .map(|(index, _)| index)
    }
}
