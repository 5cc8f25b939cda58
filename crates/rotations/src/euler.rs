//! Euler angles in BVH's convention and their conversion to quaternions and matrices.

use glam::{DMat3, DQuat, DVec3};
use std::f64::consts::{PI, TAU};
use std::fmt;
use std::str::FromStr;

/// A coordinate axis.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Axis {
    /// The x axis.
    X,
    /// The y axis.
    Y,
    /// The z axis.
    Z,
}

impl Axis {
    /// 0, 1 or 2 for X, Y or Z.
    pub fn index(self) -> usize {
        match self {
            Axis::X => 0,
            Axis::Y => 1,
            Axis::Z => 2,
        }
    }

    /// The unit vector along this axis.
    pub fn unit(self) -> DVec3 {
        match self {
            Axis::X => DVec3::X,
            Axis::Y => DVec3::Y,
            Axis::Z => DVec3::Z,
        }
    }

    /// The axis letter, `'X'`, `'Y'` or `'Z'`.
    pub fn letter(self) -> char {
        match self {
            Axis::X => 'X',
            Axis::Y => 'Y',
            Axis::Z => 'Z',
        }
    }
}

/// One of the six Tait-Bryan orders, named by the order of the rotation channels in a file.
///
/// `ZXY` means the angles `[a, b, c]` describe `R = Rz(a) · Rx(b) · Ry(c)` on column vectors
/// (intrinsic Z, then the new X, then the new Y), which is how BVH readers such as Blender's and
/// three.js's interpret `Zrotation Xrotation Yrotation`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
#[allow(clippy::upper_case_acronyms)]
pub enum EulerOrder {
    /// `Rx · Ry · Rz`.
    XYZ,
    /// `Rx · Rz · Ry`.
    XZY,
    /// `Ry · Rx · Rz`.
    YXZ,
    /// `Ry · Rz · Rx`.
    YZX,
    /// `Rz · Rx · Ry` (the default of choreo's output files).
    ZXY,
    /// `Rz · Ry · Rx`.
    ZYX,
}

impl EulerOrder {
    /// All six orders.
    pub const ALL: [EulerOrder; 6] = [
        EulerOrder::XYZ,
        EulerOrder::XZY,
        EulerOrder::YXZ,
        EulerOrder::YZX,
        EulerOrder::ZXY,
        EulerOrder::ZYX,
    ];

    /// The three axes in channel (composition) order.
    pub fn axes(self) -> [Axis; 3] {
        use Axis::*;
        match self {
            EulerOrder::XYZ => [X, Y, Z],
            EulerOrder::XZY => [X, Z, Y],
            EulerOrder::YXZ => [Y, X, Z],
            EulerOrder::YZX => [Y, Z, X],
            EulerOrder::ZXY => [Z, X, Y],
            EulerOrder::ZYX => [Z, Y, X],
        }
    }

    /// The order whose channels follow `axes`, or `None` when an axis repeats.
    pub fn from_axes(axes: [Axis; 3]) -> Option<EulerOrder> {
        EulerOrder::ALL
            .into_iter()
            .find(|order| order.axes() == axes)
    }

    /// `+1` for the cyclic orders (XYZ, YZX, ZXY), `-1` for the others.
    fn parity_sign(self) -> f64 {
        match self {
            EulerOrder::XYZ | EulerOrder::YZX | EulerOrder::ZXY => 1.0,
            _ => -1.0,
        }
    }
}

impl fmt::Display for EulerOrder {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let [a, b, c] = self.axes();
        write!(f, "{}{}{}", a.letter(), b.letter(), c.letter())
    }
}

/// The error of parsing an [`EulerOrder`] from text other than the six names.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct ParseEulerOrderError(pub String);

impl fmt::Display for ParseEulerOrderError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "unknown rotation order {:?}: expected one of XYZ, XZY, YXZ, YZX, ZXY, ZYX",
            self.0
        )
    }
}

impl std::error::Error for ParseEulerOrderError {}

impl FromStr for EulerOrder {
    type Err = ParseEulerOrderError;

    /// Parses `"ZXY"` (any letter case).
    fn from_str(text: &str) -> Result<Self, Self::Err> {
        EulerOrder::ALL
            .into_iter()
            .find(|order| order.to_string().eq_ignore_ascii_case(text.trim()))
            .ok_or_else(|| ParseEulerOrderError(text.to_string()))
    }
}

/// The rotation by `angle` radians about `axis` (right-handed).
pub fn axis_rotation(axis: Axis, angle: f64) -> DQuat {
    DQuat::from_axis_angle(axis.unit(), angle)
}

/// The rotation described by `angles` (radians, in channel order) in `order`.
pub fn euler_to_quat(order: EulerOrder, angles: [f64; 3]) -> DQuat {
    let [a, b, c] = order.axes();
    axis_rotation(a, angles[0]) * axis_rotation(b, angles[1]) * axis_rotation(c, angles[2])
}

/// [`euler_to_quat`] for angles in degrees, as BVH files store them.
pub fn euler_degrees_to_quat(order: EulerOrder, degrees: [f64; 3]) -> DQuat {
    euler_to_quat(order, degrees.map(f64::to_radians))
}

/// The rotation matrix (acting on column vectors) described by `angles` in radians.
pub fn euler_to_matrix(order: EulerOrder, angles: [f64; 3]) -> DMat3 {
    DMat3::from_quat(euler_to_quat(order, angles))
}

/// Euler angles (radians, channel order) of `q`: the middle angle in `[-π/2, π/2]`, the outer
/// two in `(-π, π]`.
pub fn quat_to_euler(order: EulerOrder, q: DQuat) -> [f64; 3] {
    matrix_to_euler(order, DMat3::from_quat(q.normalize()))
}

/// Euler angles of `q` closest to `previous` (radians): of the two equivalent solutions, each
/// angle shifted by whole turns, the one nearest to the previous frame's angles. At gimbal lock,
/// where only a sum or difference of the outer angles is determined, the first angle is kept at
/// its previous value.
pub fn quat_to_euler_near(order: EulerOrder, q: DQuat, previous: [f64; 3]) -> [f64; 3] {
    matrix_to_euler_near(order, DMat3::from_quat(q.normalize()), previous)
}

/// [`quat_to_euler_near`] with angles in degrees.
pub fn quat_to_euler_degrees_near(order: EulerOrder, q: DQuat, previous: [f64; 3]) -> [f64; 3] {
    quat_to_euler_near(order, q, previous.map(f64::to_radians)).map(f64::to_degrees)
}

/// Row `row`, column `col` of a (column-major) glam matrix.
fn element(m: &DMat3, row: usize, col: usize) -> f64 {
    m.col(col)[row]
}

/// Below this cosine of the middle angle the outer two angles are treated as coupled.
const GIMBAL_LOCK_COSINE: f64 = 1e-9;

/// Euler angles (radians) of a rotation matrix, as [`quat_to_euler`] describes them.
pub fn matrix_to_euler(order: EulerOrder, m: DMat3) -> [f64; 3] {
    let (middle, cos_middle) = middle_angle(order, &m);
    if cos_middle < GIMBAL_LOCK_COSINE {
        return locked_solution(order, &m, 0.0, middle);
    }
    let [i, j, k] = order.axes().map(Axis::index);
    let s = order.parity_sign();
    let first = (-s * element(&m, j, k)).atan2(element(&m, k, k));
    let last = (-s * element(&m, i, j)).atan2(element(&m, i, i));
    [first, middle, last]
}

/// Euler angles (radians) of a rotation matrix closest to `previous`; see [`quat_to_euler_near`].
pub fn matrix_to_euler_near(order: EulerOrder, m: DMat3, previous: [f64; 3]) -> [f64; 3] {
    let (middle, cos_middle) = middle_angle(order, &m);
    if cos_middle < GIMBAL_LOCK_COSINE {
        let candidate = locked_solution(order, &m, previous[0], middle);
        return candidate_near(candidate, previous);
    }
    let [a, b, c] = matrix_to_euler(order, m);
    // Every rotation has exactly two Tait-Bryan solutions away from gimbal lock.
    let flipped = [a + PI, PI - b, c + PI];
    let first = candidate_near([a, b, c], previous);
    let second = candidate_near(flipped, previous);
    if distance_squared(first, previous) <= distance_squared(second, previous) {
        first
    } else {
        second
    }
}

/// The middle angle and its cosine, computed with `atan2` so that it stays accurate near ±π/2.
fn middle_angle(order: EulerOrder, m: &DMat3) -> (f64, f64) {
    let [i, j, k] = order.axes().map(Axis::index);
    let s = order.parity_sign();
    let cos_middle = element(m, i, i).hypot(element(m, i, j));
    ((s * element(m, i, k)).atan2(cos_middle), cos_middle)
}

/// At gimbal lock: fix the first angle and the middle one, and solve the last from the rest.
fn locked_solution(order: EulerOrder, m: &DMat3, first: f64, middle: f64) -> [f64; 3] {
    let [a, b, c] = order.axes();
    let remaining =
        DMat3::from_quat(axis_rotation(a, first) * axis_rotation(b, middle)).transpose() * *m;
    // `remaining` is a rotation about axis c; read its angle off the plane it turns.
    let k = c.index();
    let (k1, k2) = ((k + 1) % 3, (k + 2) % 3);
    let last = element(&remaining, k2, k1).atan2(element(&remaining, k1, k1));
    [first, middle, last]
}

/// `angles`, each shifted by whole turns to lie within half a turn of `previous`.
fn candidate_near(angles: [f64; 3], previous: [f64; 3]) -> [f64; 3] {
    std::array::from_fn(|n| angles[n] + ((previous[n] - angles[n]) / TAU).round() * TAU)
}

fn distance_squared(a: [f64; 3], b: [f64; 3]) -> f64 {
    (0..3).map(|n| (a[n] - b[n]).powi(2)).sum()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geodesic_angle;
    use proptest::prelude::*;
    use std::f64::consts::FRAC_PI_2;

    fn order_strategy() -> impl Strategy<Value = EulerOrder> {
        (0usize..6).prop_map(|n| EulerOrder::ALL[n])
    }

    fn max_abs_difference(a: DMat3, b: DMat3) -> f64 {
        (a - b)
            .to_cols_array()
            .iter()
            .fold(0.0_f64, |acc, v| acc.max(v.abs()))
    }

    /// The rotation built by multiplying explicit axis matrices, independent of glam's quaternions.
    fn reference_matrix(order: EulerOrder, angles: [f64; 3]) -> DMat3 {
        let axis_matrix = |axis: Axis, angle: f64| match axis {
            Axis::X => DMat3::from_rotation_x(angle),
            Axis::Y => DMat3::from_rotation_y(angle),
            Axis::Z => DMat3::from_rotation_z(angle),
        };
        let [a, b, c] = order.axes();
        axis_matrix(a, angles[0]) * axis_matrix(b, angles[1]) * axis_matrix(c, angles[2])
    }

    #[test]
    fn zxy_means_rz_times_rx_times_ry_on_column_vectors() {
        // Rz(90) · Rx(90) · Ry(0) maps +Y first to +Z (by Rx) and then leaves it (Rz about Z).
        let r = euler_degrees_to_quat(EulerOrder::ZXY, [90.0, 90.0, 0.0]);
        assert!((r * DVec3::Y - DVec3::Z).length() < 1e-12);
        // ... and maps +X to +Y (Rx leaves X, Rz turns it to Y).
        assert!((r * DVec3::X - DVec3::Y).length() < 1e-12);
    }

    #[test]
    fn order_names_parse_and_print() {
        for order in EulerOrder::ALL {
            assert_eq!(order.to_string().parse::<EulerOrder>(), Ok(order));
            assert_eq!(
                order.to_string().to_lowercase().parse::<EulerOrder>(),
                Ok(order)
            );
        }
        assert!("XXY".parse::<EulerOrder>().is_err());
        assert_eq!(EulerOrder::from_axes([Axis::X, Axis::X, Axis::Y]), None);
    }

    #[test]
    fn exact_gimbal_lock_round_trips_and_keeps_first_angle() {
        for order in EulerOrder::ALL {
            for middle in [FRAC_PI_2, -FRAC_PI_2] {
                let angles = [0.7, middle, -0.4];
                let q = euler_to_quat(order, angles);
                let back = quat_to_euler_near(order, q, [0.7, middle, 0.0]);
                assert!((back[0] - 0.7).abs() < 1e-9, "{order}: {back:?}");
                assert!(geodesic_angle(euler_to_quat(order, back), q) < 1e-7);
            }
        }
    }

    #[test]
    fn no_wrap_jump_across_180_degrees() {
        let mut previous = [0.0, 0.0, 0.0];
        for step in 0..400 {
            let yaw = step as f64; // degrees, far past 360
            let q = euler_degrees_to_quat(EulerOrder::ZXY, [10.0, 20.0, yaw]);
            let angles = quat_to_euler_degrees_near(EulerOrder::ZXY, q, previous);
            for n in 0..3 {
                assert!(
                    (angles[n] - previous[n]).abs() < 5.0 || step == 0,
                    "{angles:?} {previous:?}"
                );
            }
            previous = angles;
        }
        assert!((previous[2] - 399.0).abs() < 1e-6);
    }

    proptest! {
        #[test]
        fn quaternion_matches_reference_matrix(order in order_strategy(),
            a in -PI..PI, b in -PI..PI, c in -PI..PI) {
            let from_quat = DMat3::from_quat(euler_to_quat(order, [a, b, c]));
            prop_assert!(max_abs_difference(from_quat, reference_matrix(order, [a, b, c])) < 1e-12);
            prop_assert!(max_abs_difference(euler_to_matrix(order, [a, b, c]), from_quat) < 1e-12);
        }

        #[test]
        fn euler_quaternion_euler_round_trip(order in order_strategy(),
            a in -3.1..3.1f64, b in -1.5..1.5f64, c in -3.1..3.1f64) {
            let back = quat_to_euler(order, euler_to_quat(order, [a, b, c]));
            prop_assert!((back[0] - a).abs() < 1e-9 && (back[1] - b).abs() < 1e-9
                && (back[2] - c).abs() < 1e-9, "{order}: {back:?} vs {:?}", [a, b, c]);
        }

        #[test]
        fn matrix_euler_round_trip_reproduces_rotation(order in order_strategy(),
            a in -PI..PI, b in -PI..PI, c in -PI..PI) {
            let m = reference_matrix(order, [a, b, c]);
            let back = matrix_to_euler(order, m);
            prop_assert!(max_abs_difference(reference_matrix(order, back), m) < 1e-9);
        }

        #[test]
        fn near_gimbal_lock_still_reproduces_rotation(order in order_strategy(),
            a in -PI..PI, c in -PI..PI, offset in -1e-4..1e-4f64, sign in prop::bool::ANY) {
            let middle = if sign { FRAC_PI_2 } else { -FRAC_PI_2 } + offset;
            let q = euler_to_quat(order, [a, middle, c]);
            let plain = quat_to_euler(order, q);
            let near = quat_to_euler_near(order, q, [a, middle, c]);
            prop_assert!(geodesic_angle(euler_to_quat(order, plain), q) < 1e-7);
            prop_assert!(geodesic_angle(euler_to_quat(order, near), q) < 1e-7);
            // Given the true angles as the previous frame, the near solution is the true one
            // (up to the coupling of the outer angles at gimbal lock).
            prop_assert!((near[1] - middle).abs() < 1e-6, "{order}: {near:?}");
        }

        #[test]
        fn near_solution_is_closest_to_previous(order in order_strategy(),
            a in -3.0..3.0f64, b in -1.4..1.4f64, c in -3.0..3.0f64,
            turns in -2i32..3, da in -0.2..0.2f64, db in -0.2..0.2f64, dc in -0.2..0.2f64) {
            let truth = [a + turns as f64 * TAU, b, c - turns as f64 * TAU];
            let previous = [truth[0] + da, truth[1] + db, truth[2] + dc];
            let near = quat_to_euler_near(order, euler_to_quat(order, truth), previous);
            for n in 0..3 {
                prop_assert!((near[n] - truth[n]).abs() < 1e-8, "{order}: {near:?} vs {truth:?}");
            }
        }
    }
}
