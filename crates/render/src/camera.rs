//! The camera: a perspective view looking at the dance from a fixed direction (or turning
//! around it), either placed once so that every frame fits in the picture, or sliding with a
//! dancer who travels ([`CameraPath`], [`Framing`]).
//!
//! The HTML player projects with the same numbers (`assets/player.js`, `project`): the camera
//! and its path are fitted here and handed to it, so both pictures frame the dance alike.

use crate::body::{self, Body};
use crate::scene::{Bounds, Scene};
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

/// How the camera frames a dance over time.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Framing {
    /// [`Framing::Follow`] when the dance travels so far that one fixed camera would show the
    /// figure at less than 1 / [`FOLLOW_WHEN_LARGER`] of the size a following camera shows it;
    /// otherwise [`Framing::Whole`] (a dance in place keeps a still background).
    #[default]
    Auto,
    /// One fixed camera that keeps every frame of the dance in the picture.
    Whole,
    /// A camera that keeps its direction and zoom and slides along with the dancer: it looks at
    /// the dancer's horizontal position smoothed over about 1.5 s ([`FOLLOW_SMOOTHING_SECONDS`]),
    /// from as far as needed for the figure of every frame to fit around that point.
    Follow,
}

impl FromStr for Framing {
    type Err = String;

    fn from_str(name: &str) -> Result<Framing, String> {
        match name {
            "auto" => Ok(Framing::Auto),
            "whole" => Ok(Framing::Whole),
            "follow" => Ok(Framing::Follow),
            other => Err(format!(
                "unknown framing `{other}`, expected auto, whole or follow"
            )),
        }
    }
}

/// [`Framing::Auto`] follows the dancer when that shows the figure this many times larger than
/// one camera fitted to the whole dance.
pub const FOLLOW_WHEN_LARGER: f32 = 1.5;
/// The standard deviation, in seconds, of the Gaussian that smooths the followed position
/// (centred: no lag at steady travel; about 1.5 s wide at half height).
pub const FOLLOW_SMOOTHING_SECONDS: f64 = 0.6;

/// The share of the shadow's radius a following camera keeps in the picture (the rest is its
/// faint rim).
const SHADOW_FRAMED: f32 = 0.6;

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

/// The camera over the whole picture: one [`Camera`] whose target moves (or not) along a path
/// sampled once per frame of the scene, linearly in between.
///
/// ```
/// use choreo_render::{CameraMode, CameraPath, Figure, Framing, Scene};
///
/// // A two-point figure that walks 10 units along X in 5 seconds.
/// let positions = (0..50)
///     .flat_map(|frame| {
///         let x = frame as f32 * 0.2;
///         [[x, 1.0, 0.0], [x, 2.0, 0.0]]
///     })
///     .collect();
/// let figure = Figure::new(10.0, vec!["hip".into(), "head".into()], vec![None, Some(0)], positions)?;
/// let path = CameraPath::fit(Scene::from(&figure), Framing::Auto, CameraMode::Front, 320, 240);
/// assert!(path.follows());
/// assert!(path.at(4.0).target[0] > path.at(1.0).target[0] + 2.0);
/// # Ok::<(), choreo_render::RenderError>(())
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct CameraPath {
    camera: Camera,
    targets: Vec<[f32; 3]>,
    frames_per_second: f64,
    follows: bool,
}

impl CameraPath {
    /// The camera path for `scene` seen from `mode` in a `width` x `height` picture, framed as
    /// `framing` says. Either way everything drawn of every frame (body thickness and shadow
    /// included) stays inside the picture.
    pub fn fit(
        scene: Scene<'_>,
        framing: Framing,
        mode: CameraMode,
        width: u32,
        height: u32,
    ) -> CameraPath {
        let bodies = body::bodies(&scene);
        let floors = body::floor_track(&scene, &bodies);
        CameraPath::fit_bodies(&scene, &bodies, &floors, framing, mode, width, height)
    }

    pub(crate) fn fit_bodies(
        scene: &Scene<'_>,
        bodies: &[Body],
        floors: &[f32],
        framing: Framing,
        mode: CameraMode,
        width: u32,
        height: u32,
    ) -> CameraPath {
        let whole = || {
            let lowest = floors.iter().copied().fold(f32::INFINITY, f32::min);
            let bounds = body::drawn_bounds(scene, bodies, lowest);
            CameraPath {
                camera: Camera::fit(&bounds, mode, width, height),
                targets: Vec::new(),
                frames_per_second: scene.frames_per_second(),
                follows: false,
            }
        };
        match framing {
            Framing::Whole => whole(),
            Framing::Follow => follow(scene, bodies, floors, mode, width, height),
            Framing::Auto => {
                let fixed = whole();
                let following = follow(scene, bodies, floors, mode, width, height);
                if fixed.camera.distance > FOLLOW_WHEN_LARGER * following.camera.distance {
                    following
                } else {
                    fixed
                }
            }
        }
    }

    /// Whether the camera moves with the dancer.
    pub fn follows(&self) -> bool {
        self.follows
    }

    /// The camera at time 0 (the only one, when it does not follow).
    pub fn camera(&self) -> &Camera {
        &self.camera
    }

    /// The targets of a following camera, one per frame of the scene (at
    /// [`CameraPath::frames_per_second`]); empty for a fixed camera.
    pub fn targets(&self) -> &[[f32; 3]] {
        &self.targets
    }

    /// The rate at which [`CameraPath::targets`] are sampled: the scene's.
    pub fn frames_per_second(&self) -> f64 {
        self.frames_per_second
    }

    /// The camera at `seconds`: the target moves linearly between frames, clamped to the
    /// first and last.
    pub fn at(&self, seconds: f64) -> Camera {
        let Some(last) = self.targets.len().checked_sub(1) else {
            return self.camera;
        };
        let place = (seconds * self.frames_per_second).clamp(0.0, last as f64);
        let index = (place.floor() as usize).min(last);
        let next = (index + 1).min(last);
        let t = (place - index as f64) as f32;
        let (a, b) = (self.targets[index], self.targets[next]);
        Camera {
            target: std::array::from_fn(|k| a[k] + (b[k] - a[k]) * t),
            ..self.camera
        }
    }

    /// The view at `seconds` for a `width` x `height` picture.
    pub fn view(&self, seconds: f64, width: u32, height: u32) -> View {
        self.at(seconds).view(seconds, width, height)
    }

    /// A path that stays at `camera` (sampled at `frames_per_second`, which a fixed camera
    /// does not use).
    pub fn fixed(camera: Camera, frames_per_second: f64) -> CameraPath {
        CameraPath {
            camera,
            targets: Vec::new(),
            frames_per_second,
            follows: false,
        }
    }
}

/// The horizontal (x, z) centre of the scene's framed points at each frame time of the scene.
fn centres(scene: &Scene<'_>, bodies: &[Body]) -> Vec<[f32; 2]> {
    let fps = scene.frames_per_second();
    crate::scene::frame_times(scene.duration(), fps)
        .map(|seconds| {
            let mut low = [f32::INFINITY; 2];
            let mut high = [f32::NEG_INFINITY; 2];
            for (figure, body) in scene.figures().iter().zip(bodies) {
                let (l, h) = body.horizontal_box(figure.frame_at(seconds));
                low = [low[0].min(l[0]), low[1].min(l[1])];
                high = [high[0].max(h[0]), high[1].max(h[1])];
            }
            if low[0].is_finite() {
                [(low[0] + high[0]) * 0.5, (low[1] + high[1]) * 0.5]
            } else {
                [0.0, 0.0]
            }
        })
        .collect()
}

/// `values` smoothed by a centred Gaussian of `sigma` samples (cut at 3 sigma). Past the ends
/// the track is mirrored through its end point, which keeps a steady travel straight to the
/// last frame (no lag or bend at the ends).
pub(crate) fn smooth(values: &[[f32; 2]], sigma: f64) -> Vec<[f32; 2]> {
    let count = values.len();
    if count < 2 || sigma <= 0.0 {
        return values.to_vec();
    }
    let reach = (3.0 * sigma).ceil() as isize;
    let weights: Vec<f64> = (-reach..=reach)
        .map(|k| (-0.5 * (k as f64 / sigma).powi(2)).exp())
        .collect();
    let total: f64 = weights.iter().sum();
    let last = count as isize - 1;
    let at = |index: isize, axis: usize| -> f64 {
        // Odd reflection about the end points, repeated for very short tracks.
        let (mut index, mut sign, mut offset) = (index, 1.0, 0.0);
        for _ in 0..64 {
            if index < 0 {
                offset += sign * 2.0 * values[0][axis] as f64;
                sign = -sign;
                index = -index;
            } else if index > last {
                offset += sign * 2.0 * values[last as usize][axis] as f64;
                sign = -sign;
                index = 2 * last - index;
            } else {
                break;
            }
        }
        let index = index.clamp(0, last) as usize;
        offset + sign * values[index][axis] as f64
    };
    (0..count as isize)
        .map(|i| {
            std::array::from_fn(|axis| {
                let sum: f64 = weights
                    .iter()
                    .zip(-reach..=reach)
                    .map(|(w, k)| w * at(i + k, axis))
                    .sum();
                (sum / total) as f32
            })
        })
        .collect()
}

/// The following camera: its track is the smoothed horizontal centre at the floor's height,
/// and its zoom fits the box of everything drawn relative to the track, over all frames.
fn follow(
    scene: &Scene<'_>,
    bodies: &[Body],
    floors: &[f32],
    mode: CameraMode,
    width: u32,
    height: u32,
) -> CameraPath {
    let fps = scene.frames_per_second();
    let track = smooth(&centres(scene, bodies), FOLLOW_SMOOTHING_SECONDS * fps);
    let largest_step = track
        .windows(2)
        .map(|pair| (pair[1][0] - pair[0][0]).hypot(pair[1][1] - pair[0][1]))
        .fold(0.0f32, f32::max);
    // Between frames the camera moves by up to one step while the pose holds (and a figure
    // at another frame rate may change pose in between): room for two steps.
    let slack = 2.0 * largest_step;
    // Everything drawn, as spheres (centre relative to the track at the floor's height, and
    // radius): the body's points, the head, and the rim of the shadow.
    let mut spheres: Vec<(Vec3, f32)> = Vec::new();
    for (index, seconds) in crate::scene::frame_times(scene.duration(), fps).enumerate() {
        let [x, z] = track[index];
        let target = Vec3::new(x, floors[index], z);
        for (figure, body) in scene.figures().iter().zip(bodies) {
            let positions = figure.frame_at(seconds);
            for &p in &body.framed {
                let offset = Vec3::from_array(positions[p]) - target;
                spheres.push((offset, body.radii[p] + slack));
            }
            if let (Some(head), Some(centre)) = (body.head, body.head_centre(positions)) {
                spheres.push((centre - target, head.radius + slack));
            }
            if !body.framed.is_empty() {
                // The shadow's darker middle: its faint rim may touch the picture's edge.
                let ([sx, sz], radius) = body.shadow(positions);
                let radius = radius * SHADOW_FRAMED;
                for k in 0..8 {
                    let (sin, cos) = (k as f32 * PI / 4.0).sin_cos();
                    let rim = Vec3::new(sx + radius * cos, floors[index], sz + radius * sin);
                    spheres.push((rim - target, slack));
                }
            }
        }
    }
    if spheres.is_empty() {
        spheres.push((Vec3::ZERO, 0.0));
    }
    let camera = fit_spheres(&spheres, mode, width, height);
    let targets: Vec<[f32; 3]> = track
        .iter()
        .zip(floors)
        .map(|([x, z], y)| {
            [
                camera.target[0] + x,
                camera.target[1] + y,
                camera.target[2] + z,
            ]
        })
        .collect();
    CameraPath {
        camera: Camera {
            target: targets[0],
            ..camera
        },
        targets,
        frames_per_second: fps,
        follows: true,
    }
}

/// The camera for `mode` that keeps every sphere `(centre, radius)` inside a `width` x
/// `height` picture, looking at the middle of their box: like [`Camera::fit`], but fitted to the
/// spheres themselves rather than the corners of their box, which is much closer for a body
/// that never fills its box's corners (arms out to the side and towards the camera at once).
/// An orbiting camera fits the box's upright cylinder as [`Camera::fit`] does.
fn fit_spheres(spheres: &[(Vec3, f32)], mode: CameraMode, width: u32, height: u32) -> Camera {
    let mut bounds = Bounds {
        min: Vec3::splat(f32::INFINITY),
        max: Vec3::splat(f32::NEG_INFINITY),
    };
    for (centre, radius) in spheres {
        bounds.min = bounds.min.min(*centre - Vec3::splat(*radius));
        bounds.max = bounds.max.max(*centre + Vec3::splat(*radius));
    }
    let mut camera = Camera::fit(&bounds, mode, width, height);
    if mode == CameraMode::Orbit {
        return camera;
    }
    let view = camera.view(0.0, width, height);
    let tan_y = (VERTICAL_FIELD_OF_VIEW / 2.0).tan() * FILL;
    let tan_x = (VERTICAL_FIELD_OF_VIEW / 2.0).tan() * aspect(width, height) * FILL;
    let nearest = at_least_a_little(&bounds).diagonal() * 0.05;
    // A sphere at offset q from the target lies at depth q·forward + distance; it fits when
    // |q·right| + r <= tan_x * depth and |q·up| + r <= tan_y * depth (its outline grows with
    // perspective by less than the margin FILL leaves).
    let distance = |target: Vec3| {
        spheres
            .iter()
            .map(|(centre, radius)| {
                let q = *centre - target;
                ((q.dot(view.right).abs() + radius) / tan_x)
                    .max((q.dot(view.up).abs() + radius) / tan_y)
                    .max(nearest + radius)
                    - q.dot(view.forward)
            })
            .fold(0.0, f32::max)
    };
    // Perspective and the downward look make the nearest floor the lowest in the picture: the
    // height looked at that needs the least distance is a little below the box's middle.
    let middle = Vec3::from_array(camera.target);
    let (target, best) = (0..=20)
        .map(|k| {
            let y = bounds.min.y + (bounds.max.y - bounds.min.y) * k as f32 / 20.0;
            let target = Vec3::new(middle.x, y, middle.z);
            (target, distance(target))
        })
        .min_by(|a, b| a.1.total_cmp(&b.1))
        .unwrap_or((middle, distance(middle)));
    camera.target = target.to_array();
    camera.distance = best;
    camera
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
    pub(crate) fn camera_space(&self, point: Vec3) -> Vec3 {
        let offset = point - self.eye;
        Vec3::new(
            offset.dot(self.right),
            offset.dot(self.up),
            offset.dot(self.forward),
        )
    }

    pub(crate) fn pixels_of(&self, camera: Vec3) -> [f32; 2] {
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

/// Lines of a square grid on the floor at `floor` with cells of about `cell` (rounded to 1, 2
/// or 5 times a power of ten), covering `area` (x and z) and `margin` around it: the floor a
/// following camera slides over. At most 200 lines each way (the cells grow to fit).
pub(crate) fn travel_grid(area: &Bounds, cell: f32, margin: f32, floor: f32) -> Vec<[Vec3; 2]> {
    let low = [area.min.x - margin, area.min.z - margin];
    let high = [area.max.x + margin, area.max.z + margin];
    let widest = (high[0] - low[0]).max(high[1] - low[1]).max(1e-3);
    let step = nice_step(cell.max(widest / 200.0).max(1e-4));
    let first = [(low[0] / step).floor(), (low[1] / step).floor()];
    let last = [(high[0] / step).ceil(), (high[1] / step).ceil()];
    let (x0, x1) = (first[0] * step, last[0] * step);
    let (z0, z1) = (first[1] * step, last[1] * step);
    let along_x = (first[1] as i64..=last[1] as i64).map(|k| {
        [
            Vec3::new(x0, floor, k as f32 * step),
            Vec3::new(x1, floor, k as f32 * step),
        ]
    });
    let along_z = (first[0] as i64..=last[0] as i64).map(|k| {
        [
            Vec3::new(k as f32 * step, floor, z0),
            Vec3::new(k as f32 * step, floor, z1),
        ]
    });
    along_z.chain(along_x).collect()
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
