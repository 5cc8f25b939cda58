//! Rotation math for motion capture, on top of [`glam`]'s `f64` types.
//!
//! BVH files store each joint's rotation as three Euler angles whose channel order names the
//! composition: channels `Zrotation Xrotation Yrotation` mean `R = Rz(a) · Rx(b) · Ry(c)` acting
//! on column vectors, with the angles given in channel order. [`EulerOrder`] names the six
//! orders that way. This crate converts between those angles, quaternions and rotation matrices,
//! recovers Euler angles that stay continuous from frame to frame (also at gimbal lock), keeps
//! quaternion sequences in one hemisphere and interpolates with slerp.
//!
//! ```
//! use rotations::{EulerOrder, euler_degrees_to_quat, quat_to_euler_degrees_near};
//!
//! let q = euler_degrees_to_quat(EulerOrder::ZXY, [30.0, -45.0, 170.0]);
//! // The previous frame was at 179 degrees around Y: the answer continues from there
//! // instead of jumping to the equivalent -190 or wrapping to a different solution.
//! let angles = quat_to_euler_degrees_near(EulerOrder::ZXY, q, [30.0, -45.0, 179.0]);
//! assert!((angles[0] - 30.0).abs() < 1e-9);
//! assert!((angles[1] + 45.0).abs() < 1e-9);
//! assert!((angles[2] - 170.0).abs() < 1e-9);
//! ```
#![warn(missing_docs)]

mod euler;
mod sequence;

pub use euler::{
    Axis, EulerOrder, ParseEulerOrderError, axis_rotation, euler_degrees_to_quat, euler_to_matrix,
    euler_to_quat, matrix_to_euler, matrix_to_euler_near, quat_to_euler,
    quat_to_euler_degrees_near, quat_to_euler_near,
};
pub use glam::{DMat3, DQuat, DVec3};
pub use sequence::{geodesic_angle, make_hemisphere_continuous, slerp};
