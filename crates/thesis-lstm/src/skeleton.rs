//! The skeleton a model was trained for: a parsed BVH hierarchy, stored in a model directory as
//! a valid BVH file without frames.

use bvh::{Bvh, BvhError, Motion, Skeleton, WriteOptions};

/// The hierarchy of the training data. The model predicts one quaternion per joint that has
/// rotation channels ([`Skeleton::rotating_joints`]), in file order.
#[derive(Clone, Debug, PartialEq)]
pub struct SkeletonHeader {
    skeleton: Skeleton,
}

impl SkeletonHeader {
    /// Wraps a parsed skeleton.
    pub fn new(skeleton: Skeleton) -> Self {
        Self { skeleton }
    }

    /// Parses BVH text: a whole file (its frames are ignored) or, as model directories before
    /// this version stored it, the `HIERARCHY` part alone.
    pub fn parse(text: &str) -> Result<Self, BvhError> {
        let bvh = if text.contains("\nMOTION") {
            Bvh::parse(text)?
        } else {
            Bvh::parse(&format!("{text}MOTION\nFrames: 0\nFrame Time: 0.04\n"))?
        };
        Ok(Self::new(bvh.skeleton))
    }

    /// The skeleton.
    pub fn skeleton(&self) -> &Skeleton {
        &self.skeleton
    }

    /// Number of joints the model predicts a rotation for.
    pub fn joint_count(&self) -> usize {
        self.skeleton.rotating_joints().len()
    }

    /// Names of the joints the model predicts a rotation for, in file order.
    pub fn joint_names(&self) -> Vec<&str> {
        self.skeleton
            .rotating_joints()
            .into_iter()
            .map(|joint| self.skeleton.joints[joint].name.as_str())
            .collect()
    }

    /// A valid BVH file of the skeleton with no frames, at `fps`.
    pub fn to_bvh_text(&self, fps: f64) -> Result<String, BvhError> {
        let bvh = Bvh {
            skeleton: self.skeleton.clone(),
            motion: Motion {
                frame_time: 1.0 / fps,
                channels: self.skeleton.channel_count(),
                values: Vec::new(),
            },
        };
        bvh.to_bvh_string(&WriteOptions::default())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const HIERARCHY: &str = "HIERARCHY\nROOT Hips\n{\n  OFFSET 0 0 0\n  CHANNELS 6 Xposition \
        Yposition Zposition Zrotation Xrotation Yrotation\n  JOINT Spine\n  {\n    OFFSET 0 1 0\n\
        \x20   CHANNELS 3 Zrotation Xrotation Yrotation\n    JOINT Head\n    {\n      OFFSET 0 1 0\n\
        \x20     CHANNELS 3 Xposition Yposition Zposition\n      End Site\n      {\n        \
        OFFSET 0 1 0\n      }\n    }\n  }\n}\n";

    #[test]
    fn counts_the_joints_with_rotation_channels() {
        let skeleton = SkeletonHeader::parse(HIERARCHY).unwrap();
        assert_eq!(skeleton.skeleton().joints.len(), 3);
        assert_eq!(skeleton.joint_count(), 2);
        assert_eq!(skeleton.joint_names(), ["Hips", "Spine"]);
    }

    #[test]
    fn writes_a_valid_bvh_that_reads_back_the_same_skeleton() {
        let skeleton = SkeletonHeader::parse(HIERARCHY).unwrap();
        let text = skeleton.to_bvh_text(26.0).unwrap();
        let bvh = Bvh::parse(&text).unwrap();
        assert_eq!(bvh.motion.frame_count(), 0);
        assert!((bvh.motion.frame_time - 1.0 / 26.0).abs() < 1e-6);
        assert_eq!(SkeletonHeader::parse(&text).unwrap(), skeleton);
    }

    #[test]
    fn a_broken_hierarchy_is_an_error_with_its_line() {
        let error = SkeletonHeader::parse("HIERARCHY\nROOT Hips\n{\n  OFFSET 0 0\n}\n")
            .unwrap_err()
            .to_string();
        assert!(
            error.starts_with("line 5: expected an OFFSET value"),
            "{error}"
        );
    }
}
