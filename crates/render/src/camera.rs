//! The camera: a perspective view looking at the dance from a fixed direction (or turning
//! around it), placed once so that every frame fits in the picture.
//!
//! The HTML player projects with the same numbers (`assets/player.js`, `project`): the camera
//! is fitted here and handed to it, so both pictures frame the dance alike.

use crate::scene::Bounds;
use glam::Vec3;
use serde::Serialize;
use std::f32::consts::PI;
use std::str::FromStr;

/// Where the camera looks from.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum CameraMode {
    /// From +Z towards -Z, the direction BVH figures usually face.
    #[default]
    Front,
    /// From +X towards -X.
    Side,
    /// Starts at the front and circles the dance, one turn every
    /// [`ORBIT_SECONDS_PER_TURN`] seconds.
    Orbit,
}

impl FromStr for CameraMode {
    type Err = String;

    fn from_str(name: &str) -> Result<CameraMode, String> {
        match name {
            "front" => Ok(CameraMode::Front),
            "side" => Ok(CameraMode::Side),
            "orbit" => Ok(CameraMode::Orbit),
            other => Err(format!(
                "unknown camera `{other}`, expected front, side or orbit"
            )),
        }
    }
}

/// Seconds the orbiting camera takes for one turn around the dance.
pub const ORBIT_SECONDS_PER_TURN: f32 = 12.0;
/// How far the camera looks down, in radians (10 degrees): enough to see the floor as a plane.
const PITCH: f32 = 10.0 * PI / 180.0;
/// Vertical field of view in radians (35 degrees, a mild telephoto that flattens little).
const VERTICAL_FIELD_OF_VIEW: f32 = 35.0 * PI / 180.0;
/// Fraction of the half-width and half-height the dance may use: the rest is margin for line
/// widths and joint dots.
const FILL: f32 = 0.9;

/// A fitted camera: it looks at `target` from `distance` away, from the direction given by
/// `yaw` (about +Y, 0 = from +Z) and `pitch` (looking down).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
#[serde(rename_all = "camelCase")]
pub struct Camera {
    /// The point looked at, in world units.
    pub target: [f32; 3],
    /// Direction the camera looks from, radians about +Y at time 0.
    pub yaw: f32,
    /// How far the camera looks down, radians.
    pub pitch: f32,
    /// Distance from the target, world units.
    pub distance: f32,
    /// Vertical field of view, radians.
    pub vertical_field_of_view: f32,
    /// Seconds per turn for an orbiting camera; 0 for a fixed one.
    pub seconds_per_turn: f32,
}

impl Camera {
    /// The camera for `mode` that keeps everything inside `bounds` within a `width` x `height`
    /// picture at every time.
    ///
    /// The distance is the smallest that puts all 8 corners of the box inside the picture:
    /// since the projection of a box lies within the hull of its projected corners, every point
    /// of every frame then fits too. An orbiting camera fits the upright cylinder around the
    /// box, which looks the same from every direction.
    pub fn fit(bounds: &Bounds, mode: CameraMode, width: u32, height: u32) -> Camera {
        let bounds = at_least_a_little(bounds);
        let target = bounds.centre();
        let (yaw, seconds_per_turn) = match mode {
            CameraMode::Front => (0.0, 0.0),
            CameraMode::Side => (PI / 2.0, 0.0),
            CameraMode::Orbit => (0.0, ORBIT_SECONDS_PER_TURN),
        };
        let half = (bounds.max - bounds.min) * 0.5;
        let mut camera = Camera {
            target: target.to_array(),
            yaw,
            pitch: PITCH,
            distance: 1.0,
            vertical_field_of_view: VERTICAL_FIELD_OF_VIEW,
            seconds_per_turn,
        };
        let view = camera.view(0.0, width, height);
        let corners: Vec<Vec3> = if mode == CameraMode::Orbit {
            // The square around the cylinder, in the camera's own horizontal axes.
            let radius = half.x.hypot(half.z);
            let across = view.right * radius;
            let along = Vec3::new(view.forward.x, 0.0, view.forward.z).normalize() * radius;
            signs()
                .map(|[a, b, c]| across * a + along * b + Vec3::Y * half.y * c)
                .collect()
        } else {
            signs().map(|[a, b, c]| half * Vec3::new(a, b, c)).collect()
        };
        let tan_y = (VERTICAL_FIELD_OF_VIEW / 2.0).tan() * FILL;
        let tan_x = (VERTICAL_FIELD_OF_VIEW / 2.0).tan() * aspect(width, height) * FILL;
        let nearest = bounds.diagonal() * 0.05;
        // A corner at offset q from the target lies at depth q·forward + distance; it fits when
        // |q·right| <= tan_x * depth and |q·up| <= tan_y * depth.
        camera.distance = corners
            .iter()
            .map(|q| {
                let depth_offset = q.dot(view.forward);
                (q.dot(view.right).abs() / tan_x)
                    .max(q.dot(view.up).abs() / tan_y)
                    .max(nearest)
                    - depth_offset
            })
            .fold(0.0, f32::max);
        camera
    }

    /// The view at `seconds` for a `width` x `height` picture.
    pub fn view(&self, seconds: f64, width: u32, height: u32) -> View {
        let yaw = if self.seconds_per_turn > 0.0 {
            self.yaw + 2.0 * PI * (seconds as f32 / self.seconds_per_turn)
        } else {
            self.yaw
        };
        let towards_eye = Vec3::new(
            yaw.sin() * self.pitch.cos(),
            self.pitch.sin(),
            yaw.cos() * self.pitch.cos(),
        );
        let forward = -towards_eye;
        let right = forward.cross(Vec3::Y).normalize();
        let up = right.cross(forward);
        View {
            eye: Vec3::from_array(self.target) + towards_eye * self.distance,
            right,
            up,
            forward,
            focal: height as f32 / 2.0 / (self.vertical_field_of_view / 2.0).tan(),
            centre: [width as f32 / 2.0, height as f32 / 2.0],
            near: self.distance * 1e-3,
        }
    }
}

/// A camera at one moment: turns world points into pixel coordinates (x right, y down).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct View {
    /// Camera position.
    pub eye: Vec3,
    /// Unit vector to the right of the picture.
    pub right: Vec3,
    /// Unit vector to the top of the picture.
    pub up: Vec3,
    /// Unit vector the camera looks along.
    pub forward: Vec3,
    /// Focal length in pixels.
    pub focal: f32,
    /// Pixel the camera looks at (the picture's centre).
    pub centre: [f32; 2],
    /// Depth below which points count as behind the camera.
    pub near: f32,
}

impl View {
    /// `(right, up, depth)` coordinates of a world point relative to the camera.
    fn camera_space(&self, point: Vec3) -> Vec3 {
        let offset = point - self.eye;
        Vec3::new(
            offset.dot(self.right),
            offset.dot(self.up),
            offset.dot(self.forward),
        )
    }

    fn pixels_of(&self, camera: Vec3) -> [f32; 2] {
        [
            self.centre[0] + self.focal * camera.x / camera.z,
            self.centre[1] - self.focal * camera.y / camera.z,
        ]
    }

    /// Pixel coordinates of a world point, `None` when it is behind the camera.
    pub fn project(&self, point: Vec3) -> Option<[f32; 2]> {
        let camera = self.camera_space(point);
        (camera.z >= self.near).then(|| self.pixels_of(camera))
    }

    /// Pixel coordinates of a world segment's ends, cut where it passes behind the camera;
    /// `None` when all of it is behind.
    pub fn project_segment(&self, a: Vec3, b: Vec3) -> Option<[[f32; 2]; 2]> {
        let (mut a, mut b) = (self.camera_space(a), self.camera_space(b));
        if a.z < self.near && b.z < self.near {
            return None;
        }
        let cut = |behind: Vec3, front: Vec3| {
            let t = (self.near - behind.z) / (front.z - behind.z);
            behind + (front - behind) * t
        };
        if a.z < self.near {
            a = cut(a, b);
        } else if b.z < self.near {
            b = cut(b, a);
        }
        Some([self.pixels_of(a), self.pixels_of(b)])
    }
}

fn aspect(width: u32, height: u32) -> f32 {
    width as f32 / height as f32
}

/// The eight sign combinations of a box's corners.
fn signs() -> impl Iterator<Item = [f32; 3]> {
    (0..8).map(|bits| {
        let sign = |bit: i32| if bits & (1 << bit) == 0 { -1.0 } else { 1.0 };
        [sign(0), sign(1), sign(2)]
    })
}

/// `bounds`, grown around its centre where it is (nearly) flat, so that a single point or a
/// figure that never moves still gets a sensible camera.
fn at_least_a_little(bounds: &Bounds) -> Bounds {
    let size = (bounds.max - bounds.min).max_element().max(1e-3);
    let half = ((bounds.max - bounds.min) * 0.5).max(Vec3::splat(size * 0.05));
    Bounds {
        min: bounds.centre() - half,
        max: bounds.centre() + half,
    }
}

/// Lines of a square grid on the floor (the lowest point of the dance), covering the area the
/// dance uses and a margin around it, about ten cells across.
pub fn ground_grid(bounds: &Bounds) -> Vec<[Vec3; 2]> {
    let centre = bounds.centre();
    let half = ((bounds.max.x - bounds.min.x).max(bounds.max.z - bounds.min.z) * 0.5)
        .max(bounds.max.y - bounds.min.y)
        .max(1e-3);
    let step = nice_step(half / 4.0);
    let cells = (half * 1.5 / step).ceil() as i32;
    let floor = bounds.min.y;
    let (x0, z0) = (
        (centre.x / step).round() * step,
        (centre.z / step).round() * step,
    );
    let reach = cells as f32 * step;
    (-cells..=cells)
        .flat_map(|i| {
            let offset = i as f32 * step;
            [
                [
                    Vec3::new(x0 + offset, floor, z0 - reach),
                    Vec3::new(x0 + offset, floor, z0 + reach),
                ],
                [
                    Vec3::new(x0 - reach, floor, z0 + offset),
                    Vec3::new(x0 + reach, floor, z0 + offset),
                ],
            ]
        })
        .collect()
}

/// The smallest of 1, 2 and 5 times a power of ten that is at least `rough`.
fn nice_step(rough: f32) -> f32 {
    let power = 10f32.powf(rough.log10().floor());
    [1.0, 2.0, 5.0, 10.0]
        .into_iter()
        .map(|m| m * power)
        .find(|&step| step >= rough)
        .unwrap_or(10.0 * power)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn unit_box() -> Bounds {
        Bounds {
            min: Vec3::new(-0.5, 0.0, -0.5),
            max: Vec3::new(0.5, 2.0, 0.5),
        }
    }

    #[test]
    fn front_view_looks_down_minus_z_with_x_to_the_right() {
        let camera = Camera::fit(&unit_box(), CameraMode::Front, 640, 480);
        let view = camera.view(0.0, 640, 480);
        assert!(view.eye.z > 0.5 && view.eye.y > 1.0);
        let left = view.project(Vec3::new(-0.5, 1.0, 0.0)).unwrap();
        let right = view.project(Vec3::new(0.5, 1.0, 0.0)).unwrap();
        let top = view.project(Vec3::new(0.0, 2.0, 0.0)).unwrap();
        assert!(left[0] < 320.0 && right[0] > 320.0);
        assert!(top[1] < 240.0);
    }

    #[test]
    fn fitted_camera_keeps_every_corner_inside_and_fills_the_picture() {
        for mode in [CameraMode::Front, CameraMode::Side, CameraMode::Orbit] {
            let bounds = unit_box();
            let camera = Camera::fit(&bounds, mode, 640, 480);
            for seconds in [0.0, 1.0, 3.0, 7.5] {
                let view = camera.view(seconds, 640, 480);
                let pixels: Vec<[f32; 2]> = signs()
                    .map(|[a, b, c]| {
                        let corner =
                            bounds.centre() + (bounds.max - bounds.min) * 0.5 * Vec3::new(a, b, c);
                        view.project(corner).unwrap()
                    })
                    .collect();
                for [x, y] in &pixels {
                    assert!(
                        (0.0..=640.0).contains(x) && (0.0..=480.0).contains(y),
                        "{mode:?}"
                    );
                }
                let top = pixels.iter().map(|p| p[1]).fold(f32::MAX, f32::min);
                let bottom = pixels.iter().map(|p| p[1]).fold(f32::MIN, f32::max);
                // A 2-unit-tall box is the tallest thing: it spans most of the height when the
                // camera is not orbiting (the orbiting camera fits a wider cylinder).
                if mode != CameraMode::Orbit {
                    assert!(bottom - top > 0.8 * 480.0, "{mode:?}: {top}..{bottom}");
                }
            }
        }
    }

    #[test]
    fn segments_are_cut_at_the_camera() {
        let camera = Camera::fit(&unit_box(), CameraMode::Front, 100, 100);
        let view = camera.view(0.0, 100, 100);
        let behind = view.eye - view.forward * 10.0;
        let ahead = view.eye + view.forward * 10.0;
        let [a, b] = view.project_segment(behind, ahead).unwrap();
        // The segment runs along the line of sight: both ends land on the centre pixel.
        assert!((a[0] - 50.0).abs() < 1e-2 && (b[1] - 50.0).abs() < 1e-2);
        assert!(
            view.project_segment(behind, behind - view.forward)
                .is_none()
        );
    }

    #[test]
    fn nice_steps() {
        assert_eq!(nice_step(0.3), 0.5);
        assert_eq!(nice_step(17.0), 20.0);
        assert_eq!(nice_step(4.0), 5.0);
        assert_eq!(nice_step(1.0), 1.0);
    }

    #[test]
    fn cameras_by_name() {
        assert_eq!("side".parse::<CameraMode>(), Ok(CameraMode::Side));
        assert!("top".parse::<CameraMode>().is_err());
    }
}
