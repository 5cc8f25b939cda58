//! The fixed skeleton on the 23 points of the Dance-with-Melody data.
//!
//! The point topology, checked on the data (bone length statistics and plots of all 32
//! sequences), not only read off the authors' drawing code:
//!
//! | points | meaning |
//! |---|---|
//! | 0, 1 | head, right and left side (11 cm apart, level, across the face) |
//! | 2 | lower spine, 16 cm above the middle of the hips |
//! | 3, 4, 5, 6 | right shoulder, elbow, wrist, hand |
//! | 7, 8, 9 | right hip, knee, ankle |
//! | 10, 11 | right heel (12 cm from the ankle, little below it), right toe (18 cm, on the floor) |
//! | 12 - 15, 16 - 18, 19, 20 | the same on the left |
//! | 21, 22 | hand direction markers, near 14 (left wrist) and 6 (right hand) |
//!
//! Which side is right: the knees bend and the toes point the same way (forward), and in that
//! frame points 3 and 7 are on the right of a right-handed, Y-up world; the head (0 -> 1) turns
//! to the left as in a ballroom hold.
//!
//! The rest pose is a T-pose facing +Z with Y up (the person's left is +X), arms along X with
//! elbows bending forward, feet pointing forward and down to the toe.
//!
//! Why the elbows bend forward in the rest pose: an upper arm along X whose elbow plane is
//! turned 90 degrees about it from the rest one is at gimbal lock of ZXY channels (middle
//! angle +-90), so the rest elbow plane should be the one least often 90 degrees away. Measured
//! on all 32 sequences (rest elbow direction turned about X from +Z towards +Y), the share of
//! frames whose upper-arm middle angle exceeds 85 degrees is, for the right / left arm, 0.02 /
//! 0.08 % bending forward (+Z), 0.26 / 0.15 % at 45 degrees and 11 / 0.4 % bending up (+Y); a
//! full import bending up had 45 Euler steps over 90 degrees against 19 bending forward (before
//! twist easing and the rotation step limit below).

use bvh::from_positions::{JointSpec, PointRef, PointSkeleton, RootTranslation, TwistRef};
use bvh::rotations::{DVec3, EulerOrder};

/// Points per frame in `skeletons.json`.
pub const POINT_COUNT: usize = 23;

/// The point skeleton of the Dance-with-Melody data: 17 joints, root `Hips`, ZXY rotations.
pub fn point_skeleton() -> PointSkeleton {
    let p = PointRef::Point;
    let neck = PointRef::Mean(vec![3, 12]);
    let towards = |from: PointRef, to: PointRef, rest: DVec3| TwistRef::Towards { from, to, rest };
    let foot_aim = DVec3::new(0.0, -1.0, 1.0).normalize();
    let mut joints = vec![
        joint(
            "Hips",
            None,
            PointRef::Mean(vec![7, 16]),
            DVec3::Y,
            p(2),
            DVec3::Y,
        )
        .twist(towards(p(7), p(16), DVec3::X)),
        joint("Spine", Some(0), p(2), DVec3::Y, neck.clone(), DVec3::Y).twist(towards(
            p(3),
            p(12),
            DVec3::X,
        )),
        joint(
            "Neck",
            Some(1),
            neck.clone(),
            DVec3::Y,
            PointRef::Mean(vec![0, 1]),
            DVec3::Y,
        )
        .twist(towards(p(0), p(1), DVec3::X))
        .end(),
    ];
    for side in [Side::Right, Side::Left] {
        let [shoulder, elbow, wrist, hand] = side.arm_points();
        let out = side.outwards();
        let shoulder_joint = joints.len();
        joints.extend([
            joint(
                &side.name("Shoulder"),
                Some(1),
                neck.clone(),
                DVec3::Y,
                p(shoulder),
                out,
            ),
            joint(
                &side.name("Arm"),
                Some(shoulder_joint),
                p(shoulder),
                out,
                p(elbow),
                out,
            )
            .twist(towards(p(elbow), p(wrist), DVec3::Z)),
            // The elbow is a hinge about the rest pose's Y axis (the upper arm's twist already
            // follows the elbow plane): a pure bend, stable folded or straight.
            joint(
                &side.name("ForeArm"),
                Some(shoulder_joint + 1),
                p(elbow),
                out,
                p(wrist),
                out,
            )
            .twist(TwistRef::ParentAxis { rest: DVec3::Y }),
            // The hand markers 21 / 22 do not give a usable twist: measured around the hand
            // against the elbow plane their direction spreads over +-107 (right) and +-160
            // (left) degrees between the 5th and 95th percentiles, i.e. mostly noise, and a
            // twist of 90 degrees about an X bone is gimbal lock for ZXY channels.
            joint(
                &side.name("Hand"),
                Some(shoulder_joint + 2),
                p(wrist),
                out,
                p(hand),
                out,
            )
            .end(),
        ]);
    }
    for side in [Side::Right, Side::Left] {
        let [hip, knee, ankle, heel, toe] = side.leg_points();
        let up_leg = joints.len();
        joints.extend([
            joint(
                &side.name("UpLeg"),
                Some(0),
                p(hip),
                side.outwards(),
                p(knee),
                -DVec3::Y,
            )
            .twist(towards(p(knee), p(ankle), -DVec3::Z)),
            // The knee is a hinge about the rest pose's X axis.
            joint(
                &side.name("Leg"),
                Some(up_leg),
                p(knee),
                -DVec3::Y,
                p(ankle),
                -DVec3::Y,
            )
            .twist(TwistRef::ParentAxis { rest: DVec3::X }),
            joint(
                &side.name("Foot"),
                Some(up_leg + 1),
                p(ankle),
                -DVec3::Y,
                p(toe),
                foot_aim,
            )
            .twist(towards(p(ankle), p(heel), -DVec3::Y))
            .end(),
        ]);
    }
    PointSkeleton {
        point_count: POINT_COUNT,
        joints,
        // Knees are within 10 degrees of straight in 15 % of the frames; there the marker
        // noise, not the leg, decides which way the knee plane faces.
        min_twist_angle_deg: 10.0,
        // 45 degrees in 40 ms is far faster than any limb turns.
        max_twist_step_deg: 45.0,
        // An elbow or knee bending again after being straight shows its plane tens of degrees
        // from the kept twist; turning there in one frame gave Euler steps over 90 degrees in 4
        // sequences. At 15 degrees per frame (10 and 20 did no better) it catches up in a few.
        max_twist_speed_deg: 15.0,
        // Glitches the twist checks cannot see: a wrist marker jumping towards the shoulder
        // (elbow 49 -> 169 degrees in one frame), a hand marker 5 cm from the wrist folding the
        // hand back through the opposite of its rest direction (its least rotation flips by
        // 147 degrees). 60 degrees in 40 ms is still far faster than a dancer turns; 36 of
        // 52632 frames are limited.
        max_rotation_step_deg: 60.0,
        // An upper arm or forearm (along X at rest) whose twist turns its Y axis close to the
        // parent's Z is near gimbal lock of ZXY channels; it hands twist down to the hand.
        // Within a margin m the Euler angles move at most 1 / sin(m) times as fast as the joint
        // (see the field's documentation). 30 degrees is the margin at which a channel step
        // over 90 degrees takes a turn over 90 * sin(30) = 45 degrees in one frame, the speed
        // above which `max_twist_step_deg` already calls a twist a marker glitch. (15 degrees
        // left 3 sequences with arms turning 22-40 degrees in a frame over 90-degree steps.)
        gimbal_margin_deg: 30.0,
        order: EulerOrder::ZXY,
        root_translation: RootTranslation::BestFit,
    }
}

#[derive(Debug, Clone, Copy)]
enum Side {
    Right,
    Left,
}

impl Side {
    fn name(self, part: &str) -> String {
        match self {
            Side::Right => format!("Right{part}"),
            Side::Left => format!("Left{part}"),
        }
    }

    /// The rest direction away from the body: the person's left is +X.
    fn outwards(self) -> DVec3 {
        match self {
            Side::Right => -DVec3::X,
            Side::Left => DVec3::X,
        }
    }

    /// Shoulder, elbow, wrist and hand.
    fn arm_points(self) -> [usize; 4] {
        match self {
            Side::Right => [3, 4, 5, 6],
            Side::Left => [12, 13, 14, 15],
        }
    }

    /// Hip, knee, ankle, heel, toe.
    fn leg_points(self) -> [usize; 5] {
        match self {
            Side::Right => [7, 8, 9, 10, 11],
            Side::Left => [16, 17, 18, 19, 20],
        }
    }
}

/// A joint with the least-rotation twist and no end site; see the builder methods.
fn joint(
    name: &str,
    parent: Option<usize>,
    at: PointRef,
    rest_offset: DVec3,
    aim: PointRef,
    rest_aim: DVec3,
) -> JointSpec {
    JointSpec {
        name: name.to_string(),
        parent,
        at,
        rest_offset,
        aim,
        rest_aim,
        twist: TwistRef::LeastRotation,
        end_site: false,
    }
}

trait JointBuilder {
    fn twist(self, twist: TwistRef) -> Self;
    fn end(self) -> Self;
}

impl JointBuilder for JointSpec {
    fn twist(mut self, twist: TwistRef) -> Self {
        self.twist = twist;
        self
    }

    fn end(mut self) -> Self {
        self.end_site = true;
        self
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_skeleton_is_valid_and_has_the_expected_joints() {
        let spec = point_skeleton();
        spec.validate().unwrap();
        assert_eq!(spec.joints.len(), 17);
        let leaves = spec.joints.iter().filter(|j| j.end_site).count();
        assert_eq!(leaves, 5, "head, two hands, two feet");
    }
}
