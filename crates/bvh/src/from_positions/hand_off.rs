//! Gimbal-lock avoidance by twist hand-off.
//!
//! A joint whose children (child joints and end site) all lie along one rest axis `a` can turn
//! about `a` by any angle δ, `local' = local · R_a(δ)`, without moving any point of the
//! skeleton; giving each child `local_child' = R_a(-δ) · local_child` keeps every descendant's
//! world rotation as well. For an upper arm along X in the rest pose, δ is its twist, and
//! ZXY channels are at gimbal lock (middle angle ±90 degrees) exactly when that twist turns the
//! arm's Y axis onto the parent's Z axis. So when a joint's middle angle comes within
//! [`PointSkeleton::gimbal_margin_deg`] of ±90 degrees, it is twisted just back to the margin
//! and the opposite twist is handed down the chain; a joint without children whose twist is not
//! observed (a hand) takes whatever it is handed.

use super::solve::SolveReport;
use super::spec::{PointSkeleton, TwistRef};
use rotations::{DQuat, DVec3, EulerOrder};
use std::f64::consts::{PI, TAU};

/// Tolerance for parallel rest directions, for a twist offset on the edge of a locked arc, and
/// for a middle angle on the margin.
const EPSILON: f64 = 1e-9;

/// The twist offsets of one solve, carried from frame to frame so that they change
/// continuously.
pub(super) struct TwistHandOff {
    order: EulerOrder,
    parents: Vec<Option<usize>>,
    /// Per joint: the unit rest axis it can turn about without moving a point, if any.
    axes: Vec<Option<DVec3>>,
    /// `cos(margin)`: the largest `|sin(middle angle)|` that is left alone (infinite when off).
    max_middle_sine: f64,
    /// The most an offset returns towards zero per frame, in radians: the twist easing speed
    /// scaled down by the Euler sensitivity on the margin.
    return_step: f64,
    /// Per joint: the twist offset δ of the previous frame, in radians.
    offsets: Vec<f64>,
}

impl TwistHandOff {
    /// No offsets yet, for the first frame of a solve with `spec`.
    pub(super) fn new(spec: &PointSkeleton) -> TwistHandOff {
        let joints = spec.joints.len();
        TwistHandOff {
            order: spec.order,
            parents: spec.joints.iter().map(|joint| joint.parent).collect(),
            axes: (0..joints)
                .map(|joint| free_twist_axis(spec, joint))
                .collect(),
            // A margin of 0 is off: no sine exceeds infinity, not even by rounding.
            max_middle_sine: if spec.gimbal_margin_deg > 0.0 {
                spec.gimbal_margin_deg.to_radians().cos()
            } else {
                f64::INFINITY
            },
            // On the margin the outer angles move 1 / sin(margin) times as fast as the joint:
            // returning this fast moves them by at most the twist easing speed.
            return_step: (spec.max_twist_speed_deg * spec.gimbal_margin_deg.to_radians().sin())
                .to_radians(),
            offsets: vec![0.0; joints],
        }
    }

    /// The local rotations (parents first) with twists handed off, so that no joint that can
    /// avoid it has a middle Euler angle within the margin of ±90 degrees; counts hand-offs
    /// and the joints left near gimbal lock in `report`.
    pub(super) fn apply(&mut self, locals: &[DQuat], report: &mut SolveReport) -> Vec<DQuat> {
        let mut adjusted = Vec::with_capacity(locals.len());
        for (joint, &local) in locals.iter().enumerate() {
            // The parent's offset for this frame is already chosen (parents come first).
            let handed = match self.parents[joint].and_then(|p| Some((p, self.axes[p]?))) {
                Some((parent, axis)) if self.offsets[parent] != 0.0 => {
                    (DQuat::from_axis_angle(axis, -self.offsets[parent]) * local).normalize()
                }
                _ => local,
            };
            let (offset, locked) = self.choose_offset(joint, handed);
            self.offsets[joint] = offset;
            report.gimbal_hand_offs[joint] += usize::from(offset != 0.0);
            report.gimbal_locked[joint] += usize::from(locked);
            adjusted.push(match self.axes[joint] {
                Some(axis) if offset != 0.0 => {
                    (handed * DQuat::from_axis_angle(axis, offset)).normalize()
                }
                _ => handed,
            });
        }
        adjusted
    }

    /// The twist offset of `joint` in this frame, given its local rotation after its parent's
    /// hand-off, and whether its middle angle is still within the margin.
    fn choose_offset(&self, joint: usize, handed: DQuat) -> (f64, bool) {
        let limit = self.max_middle_sine + EPSILON;
        let Some(axis) = self.axes[joint] else {
            return (0.0, middle_sine(self.order, handed).abs() > limit);
        };
        let curve = MiddleSine::of(self.order, handed, axis);
        let previous = self.offsets[joint];
        let offset = match locked_arcs(&curve, self.max_middle_sine) {
            Some(arcs) => next_offset(previous, &arcs, self.return_step),
            // No twist leaves the margin (the axis hardly moves the middle angle): keep the
            // offset, so as not to add a jump.
            None => previous,
        };
        (offset, curve.at(offset).abs() > limit)
    }
}

/// The rest axis about which `joint` can turn without moving any point: the common direction
/// of its children's rest offsets and of its end site. A joint without child joints also needs
/// an unobserved twist ([`TwistRef::LeastRotation`]): turning it would change a measured
/// orientation that no other joint carries on.
fn free_twist_axis(spec: &PointSkeleton, joint: usize) -> Option<DVec3> {
    let this = &spec.joints[joint];
    let mut directions: Vec<DVec3> = spec
        .joints
        .iter()
        .filter(|child| child.parent == Some(joint))
        .map(|child| child.rest_offset.normalize())
        .collect();
    if directions.is_empty() && this.twist != TwistRef::LeastRotation {
        return None;
    }
    if this.end_site {
        directions.push(this.rest_aim.normalize());
    }
    let axis = *directions.first()?;
    directions
        .iter()
        .all(|direction| direction.cross(axis).length() < EPSILON)
        .then_some(axis)
}

/// The sine of the middle Euler angle of `rotation` in `order`, up to its sign: row `i`, column
/// `k` of its matrix for channel axes `[i, j, k]`.
fn middle_sine(order: EulerOrder, rotation: DQuat) -> f64 {
    let [first, _, last] = order.axes().map(|axis| axis.unit());
    first.dot(rotation * last)
}

/// The sine of the middle Euler angle of `local · R_axis(δ)`, up to its sign, as a function of
/// δ: `constant + amplitude · cos(δ - phase)`.
///
/// In channel order `[i, j, k]` the sine is ± row `i`, column `k` of the matrix, `e_i · R e_k`,
/// and by Rodrigues' formula `R_a(δ) e_k = (e_k·a) a + cos δ (e_k - (e_k·a) a) + sin δ (a × e_k)`.
#[derive(Debug, Clone, Copy)]
struct MiddleSine {
    constant: f64,
    amplitude: f64,
    phase: f64,
}

impl MiddleSine {
    fn of(order: EulerOrder, local: DQuat, axis: DVec3) -> MiddleSine {
        let [first, _, last] = order.axes().map(|axis| axis.unit());
        let row = |v: DVec3| first.dot(local * v);
        let along = last.dot(axis);
        let cosine_part = row(last - along * axis);
        let sine_part = row(axis.cross(last));
        MiddleSine {
            constant: along * row(axis),
            amplitude: cosine_part.hypot(sine_part),
            phase: sine_part.atan2(cosine_part),
        }
    }

    fn at(&self, offset: f64) -> f64 {
        self.constant + self.amplitude * (offset - self.phase).cos()
    }
}

/// The open arc of offsets `(center - half_width, center + half_width)`.
#[derive(Debug, Clone, Copy)]
struct Arc {
    center: f64,
    half_width: f64,
}

impl Arc {
    /// `offset - center`, a whole number of turns removed.
    fn offset_from_center(&self, offset: f64) -> f64 {
        wrap(offset - self.center)
    }

    fn contains(&self, offset: f64) -> bool {
        self.offset_from_center(offset).abs() < self.half_width - EPSILON
    }

    /// The edge nearest to `offset` (inside the arc), as an offset near `offset`.
    fn nearest_edge(&self, offset: f64) -> f64 {
        let from_center = self.offset_from_center(offset);
        if from_center >= 0.0 {
            offset + self.half_width - from_center
        } else {
            offset - self.half_width - from_center
        }
    }

    /// How far `offset` (outside the arc) can move in `direction` (±1) before it enters.
    fn free_distance(&self, offset: f64, direction: f64) -> f64 {
        let edge = self.center - direction * self.half_width;
        let distance = (direction * (edge - offset)).rem_euclid(TAU);
        // On the edge already (rounding puts it a whole turn away).
        if distance > TAU - EPSILON {
            0.0
        } else {
            distance
        }
    }
}

/// The offsets whose middle angle is within the margin of ±90 degrees (`|sin| > max_sine`):
/// at most one arc for each sign, or `None` when every offset is.
fn locked_arcs(curve: &MiddleSine, max_sine: f64) -> Option<Vec<Arc>> {
    let mut arcs = Vec::with_capacity(2);
    for (sign, center) in [(1.0, curve.phase), (-1.0, curve.phase + PI)] {
        // sign · sine > max_sine  <=>  amplitude · cos(δ - center) > threshold.
        let threshold = max_sine - sign * curve.constant;
        if threshold < -curve.amplitude {
            return None;
        }
        if threshold < curve.amplitude {
            let half_width = (threshold / curve.amplitude).acos();
            arcs.push(Arc { center, half_width });
        }
    }
    Some(arcs)
}

/// This frame's offset, from the previous one: out of a locked arc it has moved into by the
/// shortest way (onto the margin), else back towards zero by at most `return_step` without
/// entering a locked arc. The offset thus changes only as far as the pose moves the arcs, or
/// by `return_step`; it never jumps across a lock.
fn next_offset(previous: f64, arcs: &[Arc], return_step: f64) -> f64 {
    if let Some(arc) = arcs.iter().find(|arc| arc.contains(previous)) {
        return wrap(arc.nearest_edge(previous));
    }
    let direction = -previous.signum();
    let distance = arcs
        .iter()
        .map(|arc| arc.free_distance(previous, direction))
        .fold(previous.abs().min(return_step), f64::min);
    wrap(previous + direction * distance)
}

/// `angle` in `[-π, π]`.
fn wrap(angle: f64) -> f64 {
    angle - TAU * (angle / TAU).round()
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;
    use rotations::quat_to_euler;

    fn middle_sine_by_euler(order: EulerOrder, rotation: DQuat) -> f64 {
        quat_to_euler(order, rotation)[1].sin()
    }

    proptest! {
        /// The closed form against Euler angles of the turned rotation.
        #[test]
        fn middle_sine_matches_the_euler_angle(
            order in (0usize..6).prop_map(|n| EulerOrder::ALL[n]),
            w in -1.0..1.0f64, x in -1.0..1.0f64, y in -1.0..1.0f64, z in -1.0..1.0f64,
            ax in -1.0..1.0f64, ay in -1.0..1.0f64, az in -1.0..1.0f64,
            offset in -PI..PI,
        ) {
            let local = DQuat::from_xyzw(x, y, z, w);
            let axis = DVec3::new(ax, ay, az);
            prop_assume!(local.length() > 0.1 && axis.length() > 0.1);
            let (local, axis) = (local.normalize(), axis.normalize());
            let curve = MiddleSine::of(order, local, axis);
            let turned = local * DQuat::from_axis_angle(axis, offset);
            let expected = middle_sine_by_euler(order, turned);
            prop_assert!((curve.at(offset).abs() - expected.abs()).abs() < 1e-9);
        }
    }

    #[test]
    fn an_offset_inside_a_locked_arc_moves_to_its_nearest_edge() {
        let arcs = [Arc {
            center: 0.1,
            half_width: 0.3,
        }];
        assert!((next_offset(0.0, &arcs, 0.2) - -0.2).abs() < 1e-12);
        assert!((next_offset(0.3, &arcs, 0.2) - 0.4).abs() < 1e-12);
    }

    #[test]
    fn an_offset_returns_towards_zero_but_not_through_a_locked_arc() {
        let arcs = [Arc {
            center: 1.0,
            half_width: 0.3,
        }];
        // Free way back: at most the return step.
        assert!((next_offset(-0.5, &arcs, 0.2) - -0.3).abs() < 1e-12);
        assert!((next_offset(-0.1, &arcs, 0.2)).abs() < 1e-12);
        // The arc is between the offset and zero: it stops on the arc's edge.
        assert!((next_offset(1.35, &arcs, 0.2) - 1.3).abs() < 1e-12);
        assert!((next_offset(1.3, &arcs, 0.2) - 1.3).abs() < 1e-12);
        // Across ±π the short way back goes through the wrap.
        assert!((next_offset(-3.0, &arcs, 0.2) - -2.8).abs() < 1e-12);
    }

    #[test]
    fn a_twist_about_the_middle_axis_cannot_leave_the_lock() {
        // ZXY: the middle angle is X's; turning about Y (the last axis) never changes it.
        let curve = MiddleSine::of(EulerOrder::ZXY, DQuat::from_rotation_x(1.5), DVec3::Y);
        assert!(curve.amplitude < 1e-12);
        assert!(locked_arcs(&curve, 15f64.to_radians().cos()).is_none());
    }
}
