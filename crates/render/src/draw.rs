//! Drawing one frame of a scene into an RGBA picture (anti-aliased, with tiny-skia).
//!
//! A figure is drawn with volume: each bone a tapered capsule shaded across its width (lit
//! from the upper left) with a dark outline, a shaded disc for the head, dots where limbs
//! meet, and a soft shadow on the floor under it. Limbs and heads of all figures are drawn
//! back to front (painter's order by depth), so near limbs cover far ones.
//!
//! [`FrameRenderer::plan`] works out every shape of a frame in pixels; painting is then plain
//! tiny-skia. `assets/player.js` makes the same plan from the same numbers (the HTML player's
//! data carries the radii, shades and camera path), step for step.

use crate::body::{self, Body};
use crate::camera::{Camera, CameraMode, CameraPath, Framing, View, ground_grid, travel_grid};
use crate::error::{RenderError, Result};
use crate::scene::{FIGURE_COLOURS, Scene};
use glam::Vec3;
use tiny_skia::{
    Color, FillRule, GradientStop, LineCap, LineJoin, LinearGradient, Paint, PathBuilder, Pixmap,
    Point, RadialGradient, Rect, SpreadMode, Stroke, Transform,
};

/// The picture's background (sRGB), a warm off-white.
pub const BACKGROUND: [u8; 3] = [250, 250, 246];
/// Colour of the floor grid (sRGB).
pub const GRID: [u8; 3] = [200, 200, 200];

/// How to draw: picture size, camera, its framing, and the frame rate of moving pictures.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RenderOptions {
    /// Picture width in pixels (16 to 8192).
    pub width: u32,
    /// Picture height in pixels (16 to 8192).
    pub height: u32,
    /// Where the camera looks from.
    pub camera: CameraMode,
    /// Frames per second of a GIF or video; `None`: the first figure's own rate (a GIF caps it,
    /// see [`crate::write_gif`]).
    pub frames_per_second: Option<f64>,
    /// How the camera frames the dance over time: a fixed camera for the whole dance, one
    /// that follows the dancer, or the choice between them by how far the dance travels.
    pub framing: Framing,
}

impl Default for RenderOptions {
    /// 640 x 480, front camera, the motion's own frame rate, [`Framing::Auto`].
    fn default() -> Self {
        RenderOptions {
            width: 640,
            height: 480,
            camera: CameraMode::Front,
            frames_per_second: None,
            framing: Framing::Auto,
        }
    }
}

impl RenderOptions {
    pub(crate) fn check_size(&self) -> Result<()> {
        let fits = |side: u32| (16..=8192).contains(&side);
        if fits(self.width) && fits(self.height) {
            Ok(())
        } else {
            Err(RenderError::ImageSize {
                width: self.width,
                height: self.height,
            })
        }
    }
}

/// The shades a figure colour is drawn in (sRGB).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) struct Shades {
    /// The lit side of limbs and head.
    pub light: [u8; 3],
    /// The colour itself, across the middle.
    pub base: [u8; 3],
    /// The side away from the light, and joint dots.
    pub dark: [u8; 3],
    /// Outlines.
    pub outline: [u8; 3],
}

impl Shades {
    pub fn of(base: [u8; 3]) -> Shades {
        Shades {
            light: mix(base, [255; 3], LIGHT),
            base,
            dark: mix(base, [0; 3], DARK),
            outline: mix(base, [0; 3], OUTLINE),
        }
    }
}

/// How far the lit side goes towards white.
const LIGHT: f32 = 0.45;
/// How far the shaded side goes towards black.
const DARK: f32 = 0.3;
/// How far outlines go towards black.
const OUTLINE: f32 = 0.55;
/// Where across a limb the colour is its own (0: lit edge, 1: shaded edge).
pub(crate) const LIMB_STOPS: [f32; 3] = [0.0, 0.4, 1.0];
/// Where from the highlight to the rim a head is its own colour.
pub(crate) const HEAD_STOPS: [f32; 3] = [0.0, 0.5, 1.0];
/// Opacity of the shadow at its centre, halfway out, and at its rim.
pub(crate) const SHADOW_ALPHA: [f32; 3] = [0.3, 0.17, 0.0];
/// Screen direction the light comes from (x right, y down): the upper left.
pub(crate) const TOWARDS_LIGHT: [f32; 2] = [-0.447_213_6, -0.894_427_2];
/// The highlight of the head sits this share of its radius towards the light.
pub(crate) const HEAD_HIGHLIGHT: f32 = 0.45;
/// A joint dot's radius as a share of the limb's radius there.
pub(crate) const JOINT_DOT: f32 = 0.35;

/// `from` moved the share `t` of the way to `to`.
pub(crate) fn mix(from: [u8; 3], to: [u8; 3], t: f32) -> [u8; 3] {
    std::array::from_fn(|c| (from[c] as f32 + (to[c] as f32 - from[c] as f32) * t).round() as u8)
}

/// One shape of a frame, in pixels.
#[derive(Debug, Clone, PartialEq)]
pub enum Shape {
    /// A limb: a closed outline, shaded along `light` (lit end, shaded end), with dots at the
    /// joints of its ends.
    Limb {
        /// Index of the figure in the scene.
        figure: usize,
        /// The outline's corners, in order.
        outline: Vec<[f32; 2]>,
        /// Where the shading runs from (lit) and to (shaded).
        light: [[f32; 2]; 2],
        /// Joint dots: centre and radius.
        joints: Vec<([f32; 2], f32)>,
    },
    /// A head: a disc shaded from a highlight towards its rim.
    Head {
        /// Index of the figure in the scene.
        figure: usize,
        /// The disc's centre.
        centre: [f32; 2],
        /// The disc's radius.
        radius: f32,
    },
    /// A point of a figure without bones.
    Dot {
        /// Index of the figure in the scene.
        figure: usize,
        /// The dot's centre.
        centre: [f32; 2],
        /// The dot's radius.
        radius: f32,
    },
}

impl Shape {
    /// The figure the shape belongs to.
    pub fn figure(&self) -> usize {
        match self {
            Shape::Limb { figure, .. } | Shape::Head { figure, .. } | Shape::Dot { figure, .. } => {
                *figure
            }
        }
    }
}

/// A figure's shadow on the floor: an ellipse in pixels, darkest at its centre.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Shadow {
    /// Centre of the ellipse.
    pub centre: [f32; 2],
    /// Half-width and half-height of the ellipse.
    pub radii: [f32; 2],
}

/// Everything drawn in one frame, in pixels: shadows first, then the shapes in the order they
/// are painted (far to near).
#[derive(Debug, Clone, PartialEq)]
pub struct FramePlan {
    /// The camera's view at this moment.
    pub view: View,
    /// One shadow per figure whose shadow is in front of the camera.
    pub shadows: Vec<Shadow>,
    /// Limbs, heads and dots, far to near.
    pub shapes: Vec<Shape>,
}

/// Draws frames of one scene, all through one camera path (fitted to the whole scene).
///
/// ```
/// use choreo_render::{Figure, FrameRenderer, RenderOptions, Scene};
///
/// let figure = Figure::new(1.0, vec!["a".into(), "b".into()], vec![None, Some(0)],
///     vec![[0.0, 0.0, 0.0], [0.0, 1.0, 0.0]])?;
/// let renderer = FrameRenderer::new(Scene::from(&figure), &RenderOptions::default())?;
/// let picture = renderer.render(0.0);
/// assert_eq!((picture.width(), picture.height()), (640, 480));
/// # Ok::<(), choreo_render::RenderError>(())
/// ```
#[derive(Debug, Clone)]
pub struct FrameRenderer<'a> {
    scene: Scene<'a>,
    path: CameraPath,
    grid: Vec<[Vec3; 2]>,
    width: u32,
    height: u32,
    line_width: f32,
    bodies: Vec<Body>,
    /// The floor's height at each frame time of the scene.
    floors: Vec<f32>,
}

impl<'a> FrameRenderer<'a> {
    /// A renderer for `scene` at the size, camera and framing of `options` (by default
    /// [`Framing::Auto`]: the camera follows a dancer who travels far).
    pub fn new(scene: Scene<'a>, options: &RenderOptions) -> Result<FrameRenderer<'a>> {
        FrameRenderer::with_framing(scene, options, options.framing)
    }

    /// A renderer for `scene` at the size and camera of `options`, framed as `framing` says
    /// (in place of `options.framing`).
    pub fn with_framing(
        scene: Scene<'a>,
        options: &RenderOptions,
        framing: Framing,
    ) -> Result<FrameRenderer<'a>> {
        options.check_size()?;
        let bodies = body::bodies(&scene);
        let floors = body::floor_track(&scene, &bodies);
        let path = CameraPath::fit_bodies(
            &scene,
            &bodies,
            &floors,
            framing,
            options.camera,
            options.width,
            options.height,
        );
        // The grid is laid at height 0 and drawn at the floor's height of the moment.
        let lowest = floors.iter().copied().fold(f32::INFINITY, f32::min);
        let mut bounds = body::drawn_bounds(&scene, &bodies, lowest);
        bounds.max.y -= bounds.min.y;
        bounds.min.y = 0.0;
        let grid = if path.follows() {
            let size = bodies.iter().map(|b| b.size).fold(0.0, f32::max);
            let camera = path.camera();
            // Room for what the camera sees around the dancer, beyond and behind.
            let margin = camera.distance.max(2.0 * size);
            travel_grid(&bounds, size * 0.5, margin, 0.0)
        } else {
            ground_grid(&bounds)
        };
        Ok(FrameRenderer {
            scene,
            path,
            grid,
            width: options.width,
            height: options.height,
            line_width: (options.height as f32 / 160.0).max(1.5),
            bodies,
            floors,
        })
    }

    /// The fitted camera (at time 0, for a camera that follows the dancer).
    pub fn camera(&self) -> &Camera {
        self.path.camera()
    }

    /// The camera over time.
    pub fn camera_path(&self) -> &CameraPath {
        &self.path
    }

    /// The floor grid's lines in world units, at height 0: they are drawn at
    /// [`FrameRenderer::floor_at`].
    pub fn grid(&self) -> &[[Vec3; 2]] {
        &self.grid
    }

    /// The scene being drawn.
    pub fn scene(&self) -> Scene<'a> {
        self.scene
    }

    /// A width in pixels that scales with the picture (the old stick figure's bones).
    pub fn line_width(&self) -> f32 {
        self.line_width
    }

    /// Width of the outlines of limbs and heads, in pixels.
    pub fn outline_width(&self) -> f32 {
        (self.height as f32 / 400.0).max(0.8)
    }

    /// Height of the floor (Y up) at `seconds`: the lowest surface of the dance around that
    /// moment (see the crate's notes on a drifting floor), linear between frames.
    pub fn floor_at(&self, seconds: f64) -> f32 {
        let last = self.floors.len().saturating_sub(1);
        let place = (seconds * self.scene.frames_per_second()).clamp(0.0, last as f64);
        let index = (place.floor() as usize).min(last);
        let next = (index + 1).min(last);
        let t = (place - index as f64) as f32;
        self.floors[index] + (self.floors[next] - self.floors[index]) * t
    }

    /// The floor's height at each frame time of the scene.
    pub fn floors(&self) -> &[f32] {
        &self.floors
    }

    pub(crate) fn bodies(&self) -> &[Body] {
        &self.bodies
    }

    /// Every shape of the frame at `seconds`, in pixels, in the order it is painted.
    pub fn plan(&self, seconds: f64) -> FramePlan {
        let view = self.path.view(seconds, self.width, self.height);
        let floor = self.floor_at(seconds);
        let mut shadows = Vec::new();
        // (depth, tie-break, shape): sorted far to near.
        let mut shapes: Vec<(f32, usize, Shape)> = Vec::new();
        let camera = |p: Vec3| view.camera_space(p);
        let pixels = |c: Vec3| view.pixels_of(c);
        let scale = |c: Vec3| view.focal / c.z;
        for (index, (figure, body)) in self.scene.figures().iter().zip(&self.bodies).enumerate() {
            let positions = figure.frame_at(seconds);
            let point = |p: usize| Vec3::from_array(positions[p]);
            if let Some(shadow) = shadow_of(&view, body, positions, floor) {
                shadows.push(shadow);
            }
            if let Some(radius) = body.dot_radius {
                for &p in &body.framed {
                    let c = camera(point(p));
                    if c.z < view.near {
                        continue;
                    }
                    let radius = (radius * scale(c)).max(1.2);
                    let order = shapes.len();
                    shapes.push((
                        c.z,
                        order,
                        Shape::Dot {
                            figure: index,
                            centre: pixels(c),
                            radius,
                        },
                    ));
                }
                continue;
            }
            let mut neck_depth = None;
            for (limb_index, limb) in body.limbs.iter().enumerate() {
                let (a, b) = (camera(point(limb.from)), camera(point(limb.to)));
                if a.z < view.near || b.z < view.near {
                    continue;
                }
                let (pa, pb) = (pixels(a), pixels(b));
                let ra = (limb.from_radius * scale(a)).max(0.75);
                let rb = (limb.to_radius * scale(b)).max(0.75);
                let outline = capsule_outline(pa, ra, pb, rb);
                let light = shading_axis(pa, ra, pb, rb);
                let joints = [(limb.from, pa, ra), (limb.to, pb, rb)]
                    .into_iter()
                    .filter(|(p, _, _)| body.joints.binary_search(p).is_ok())
                    .map(|(_, centre, r)| (centre, (r * JOINT_DOT).max(0.6)))
                    .collect();
                let depth = (a.z + b.z) * 0.5;
                if body.head.and_then(|h| h.neck) == Some(limb_index) {
                    neck_depth = Some(depth);
                }
                let order = shapes.len();
                shapes.push((
                    depth,
                    order,
                    Shape::Limb {
                        figure: index,
                        outline,
                        light,
                        joints,
                    },
                ));
            }
            if let (Some(head), Some(centre)) = (body.head, body.head_centre(positions)) {
                let c = camera(centre);
                if c.z >= view.near {
                    // The head covers the neck it sits on, whichever is nearer.
                    let depth =
                        neck_depth.map_or(c.z, |neck: f32| c.z.min(neck - 1e-4 * neck.abs()));
                    let order = shapes.len();
                    shapes.push((
                        depth,
                        order,
                        Shape::Head {
                            figure: index,
                            centre: pixels(c),
                            radius: (head.radius * scale(c)).max(1.0),
                        },
                    ));
                }
            }
        }
        shapes.sort_by(|a, b| b.0.total_cmp(&a.0).then(a.1.cmp(&b.1)));
        FramePlan {
            view,
            shadows,
            shapes: shapes.into_iter().map(|(_, _, shape)| shape).collect(),
        }
    }

    /// A new picture of the scene at `seconds`.
    pub fn render(&self, seconds: f64) -> Pixmap {
        // The size was checked in `new`, so the allocation only fails when memory runs out.
        let mut pixmap = Pixmap::new(self.width, self.height).expect("picture size was checked");
        self.render_into(&mut pixmap, seconds);
        pixmap
    }

    /// Draws the scene at `seconds` into `pixmap` (which should have the renderer's size),
    /// replacing what was there.
    pub fn render_into(&self, pixmap: &mut Pixmap, seconds: f64) {
        pixmap.fill(colour(BACKGROUND));
        let plan = self.plan(seconds);
        self.draw_grid(pixmap, &plan.view, self.floor_at(seconds));
        for shadow in &plan.shadows {
            paint_shadow(pixmap, shadow);
        }
        let shades: Vec<Shades> = (0..self.scene.figures().len())
            .map(|i| Shades::of(FIGURE_COLOURS[i % FIGURE_COLOURS.len()]))
            .collect();
        let outline = Stroke {
            width: self.outline_width(),
            line_cap: LineCap::Round,
            line_join: LineJoin::Round,
            ..Stroke::default()
        };
        for shape in &plan.shapes {
            let shade = shades[shape.figure()];
            match shape {
                Shape::Limb {
                    outline: corners,
                    light,
                    joints,
                    ..
                } => {
                    let Some(path) = polygon(corners) else {
                        continue;
                    };
                    let stops = [shade.light, shade.base, shade.dark];
                    let mut fill = paint(shade.base);
                    if let Some(shader) = LinearGradient::new(
                        point(light[0]),
                        point(light[1]),
                        gradient_stops(&LIMB_STOPS, &stops),
                        SpreadMode::Pad,
                        Transform::identity(),
                    ) {
                        fill.shader = shader;
                    }
                    fill_outlined(pixmap, &path, &fill, &paint(shade.outline), &outline);
                    let mut dots = PathBuilder::new();
                    for ([x, y], r) in joints {
                        dots.push_circle(*x, *y, *r);
                    }
                    if let Some(path) = dots.finish() {
                        pixmap.fill_path(
                            &path,
                            &paint(shade.dark),
                            FillRule::Winding,
                            Transform::identity(),
                            None,
                        );
                    }
                }
                Shape::Head { centre, radius, .. } => {
                    let Some(path) = PathBuilder::from_circle(centre[0], centre[1], *radius) else {
                        continue;
                    };
                    let highlight = [
                        centre[0] + TOWARDS_LIGHT[0] * HEAD_HIGHLIGHT * radius,
                        centre[1] + TOWARDS_LIGHT[1] * HEAD_HIGHLIGHT * radius,
                    ];
                    let mut fill = paint(shade.base);
                    if let Some(shader) = RadialGradient::new(
                        point(highlight),
                        0.0,
                        point(*centre),
                        *radius,
                        gradient_stops(&HEAD_STOPS, &[shade.light, shade.base, shade.dark]),
                        SpreadMode::Pad,
                        Transform::identity(),
                    ) {
                        fill.shader = shader;
                    }
                    fill_outlined(pixmap, &path, &fill, &paint(shade.outline), &outline);
                }
                Shape::Dot { centre, radius, .. } => {
                    if let Some(path) = PathBuilder::from_circle(centre[0], centre[1], *radius) {
                        pixmap.fill_path(
                            &path,
                            &paint(shade.base),
                            FillRule::Winding,
                            Transform::identity(),
                            None,
                        );
                    }
                }
            }
        }
    }

    fn draw_grid(&self, pixmap: &mut Pixmap, view: &View, floor: f32) {
        let mut lines = PathBuilder::new();
        let up = Vec3::new(0.0, floor, 0.0);
        for [a, b] in &self.grid {
            if let Some([a, b]) = view.project_segment(*a + up, *b + up) {
                lines.move_to(a[0], a[1]);
                lines.line_to(b[0], b[1]);
            }
        }
        if let Some(path) = lines.finish() {
            let stroke = Stroke {
                width: 1.0,
                ..Stroke::default()
            };
            pixmap.stroke_path(&path, &paint(GRID), &stroke, Transform::identity(), None);
        }
    }
}

/// The shadow of `body` on the floor: the circle around its points' horizontal box (grown by
/// a margin) at the floor's height, as the ellipse it projects to.
fn shadow_of(view: &View, body: &Body, positions: &[[f32; 3]], floor: f32) -> Option<Shadow> {
    if body.framed.is_empty() {
        return None;
    }
    let ([x, z], radius) = body.shadow(positions);
    let centre = Vec3::new(x, floor, z);
    let across = view.right * radius;
    let along = Vec3::new(view.forward.x, 0.0, view.forward.z).normalize_or_zero() * radius;
    let left = view.project(centre - across)?;
    let right = view.project(centre + across)?;
    let near = view.project(centre - along)?;
    let far = view.project(centre + along)?;
    let radii = [
        (right[0] - left[0]).abs() * 0.5,
        (near[1] - far[1]).abs() * 0.5,
    ];
    (radii[0] > 0.1 && radii[1] > 0.1).then_some(Shadow {
        centre: [(left[0] + right[0]) * 0.5, (near[1] + far[1]) * 0.5],
        radii: [radii[0], radii[1].max(0.5)],
    })
}

fn paint_shadow(pixmap: &mut Pixmap, shadow: &Shadow) {
    let [cx, cy] = shadow.centre;
    let [rx, ry] = shadow.radii;
    let Some(oval) = Rect::from_xywh(cx - rx, cy - ry, 2.0 * rx, 2.0 * ry) else {
        return;
    };
    let path = PathBuilder::from_oval(oval);
    let stops = [0.0, 0.5, 1.0]
        .into_iter()
        .zip(SHADOW_ALPHA)
        .map(|(at, alpha)| {
            GradientStop::new(
                at,
                Color::from_rgba(0.0, 0.0, 0.0, alpha).unwrap_or(Color::TRANSPARENT),
            )
        })
        .collect();
    // The unit circle's gradient, stretched onto the ellipse.
    let Some(shader) = RadialGradient::new(
        Point::from_xy(0.0, 0.0),
        0.0,
        Point::from_xy(0.0, 0.0),
        1.0,
        stops,
        SpreadMode::Pad,
        Transform::from_row(rx, 0.0, 0.0, ry, cx, cy),
    ) else {
        return;
    };
    let mut fill = Paint {
        shader,
        ..Paint::default()
    };
    fill.anti_alias = true;
    if let Some(path) = path {
        pixmap.fill_path(&path, &fill, FillRule::Winding, Transform::identity(), None);
    }
}

/// The outline of a tapered capsule: the circles of radius `ra` at `a` and `rb` at `b` and the
/// two lines touching both, as a polygon (arcs cut into pieces of at most 3 pixels).
pub(crate) fn capsule_outline(a: [f32; 2], ra: f32, b: [f32; 2], rb: f32) -> Vec<[f32; 2]> {
    let (dx, dy) = (b[0] - a[0], b[1] - a[1]);
    let length = dx.hypot(dy);
    if length <= (ra - rb).abs() + 1e-3 {
        // One circle holds the other: the larger alone.
        let (centre, radius) = if ra >= rb { (a, ra) } else { (b, rb) };
        return arc(
            centre,
            radius,
            [1.0, 0.0],
            [0.0, 1.0],
            0.0,
            -2.0 * std::f32::consts::PI,
            false,
        );
    }
    let u = [dx / length, dy / length];
    let n = [-u[1], u[0]];
    // The touching lines' normals lean back from the thinner end by `lean`.
    let lean = ((ra - rb) / length).clamp(-1.0, 1.0).asin();
    let side = std::f32::consts::FRAC_PI_2 + lean;
    let mut corners = arc(b, rb, u, n, side, -side, true);
    corners.extend(arc(
        a,
        ra,
        u,
        n,
        -side,
        side - 2.0 * std::f32::consts::PI,
        true,
    ));
    corners
}

/// Points on the circle around `centre` at angles from `from` to `to` (radians from `u`
/// towards `n`), both ends included when `ends`, else the end left out (a closed circle).
fn arc(
    centre: [f32; 2],
    radius: f32,
    u: [f32; 2],
    n: [f32; 2],
    from: f32,
    to: f32,
    ends: bool,
) -> Vec<[f32; 2]> {
    let sweep = to - from;
    let pieces = ((sweep.abs() * radius / 3.0).ceil() as usize).clamp(4, 64);
    let count = if ends { pieces + 1 } else { pieces };
    (0..count)
        .map(|k| {
            let angle = from + sweep * k as f32 / pieces as f32;
            let (sin, cos) = angle.sin_cos();
            [
                centre[0] + radius * (cos * u[0] + sin * n[0]),
                centre[1] + radius * (cos * u[1] + sin * n[1]),
            ]
        })
        .collect()
}

/// The line a limb's shading runs along: across the limb at its middle, from its lit edge to
/// its shaded edge.
pub(crate) fn shading_axis(a: [f32; 2], ra: f32, b: [f32; 2], rb: f32) -> [[f32; 2]; 2] {
    let (dx, dy) = (b[0] - a[0], b[1] - a[1]);
    let length = dx.hypot(dy);
    let mut across = if length > 1e-3 {
        [-dy / length, dx / length]
    } else {
        TOWARDS_LIGHT
    };
    if across[0] * TOWARDS_LIGHT[0] + across[1] * TOWARDS_LIGHT[1] < 0.0 {
        across = [-across[0], -across[1]];
    }
    let middle = [(a[0] + b[0]) * 0.5, (a[1] + b[1]) * 0.5];
    let r = if length > (ra - rb).abs() {
        (ra + rb) * 0.5
    } else {
        ra.max(rb)
    };
    [
        [middle[0] + across[0] * r, middle[1] + across[1] * r],
        [middle[0] - across[0] * r, middle[1] - across[1] * r],
    ]
}

fn gradient_stops(at: &[f32; 3], colours: &[[u8; 3]; 3]) -> Vec<GradientStop> {
    at.iter()
        .zip(colours)
        .map(|(&at, &c)| GradientStop::new(at, colour(c)))
        .collect()
}

fn polygon(corners: &[[f32; 2]]) -> Option<tiny_skia::Path> {
    let (first, rest) = corners.split_first()?;
    let mut path = PathBuilder::new();
    path.move_to(first[0], first[1]);
    for corner in rest {
        path.line_to(corner[0], corner[1]);
    }
    path.close();
    path.finish()
}

fn point([x, y]: [f32; 2]) -> Point {
    Point::from_xy(x, y)
}

fn colour([r, g, b]: [u8; 3]) -> Color {
    Color::from_rgba8(r, g, b, 255)
}

fn paint(rgb: [u8; 3]) -> Paint<'static> {
    let mut paint = Paint::default();
    paint.set_color(colour(rgb));
    paint.anti_alias = true;
    paint
}

/// Fills `path` with `fill` and draws its outline over it.
fn fill_outlined(
    pixmap: &mut Pixmap,
    path: &tiny_skia::Path,
    fill: &Paint,
    outline: &Paint,
    stroke: &Stroke,
) {
    pixmap.fill_path(path, fill, FillRule::Winding, Transform::identity(), None);
    pixmap.stroke_path(path, outline, stroke, Transform::identity(), None);
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_capsule_outline_touches_both_circles_and_wraps_them() {
        let (a, ra, b, rb) = ([10.0, 10.0], 6.0, [40.0, 20.0], 2.0);
        let outline = capsule_outline(a, ra, b, rb);
        let distance = |p: [f32; 2], c: [f32; 2]| (p[0] - c[0]).hypot(p[1] - c[1]);
        // Every corner lies on one of the two circles.
        for corner in &outline {
            let on_a = (distance(*corner, a) - ra).abs() < 1e-3;
            let on_b = (distance(*corner, b) - rb).abs() < 1e-3;
            assert!(on_a || on_b, "{corner:?}");
        }
        // The polygon is convex and turns one way (the hull of the two circles).
        let turns: Vec<f32> = (0..outline.len())
            .map(|i| {
                let (p, q, r) = (
                    outline[i],
                    outline[(i + 1) % outline.len()],
                    outline[(i + 2) % outline.len()],
                );
                (q[0] - p[0]) * (r[1] - q[1]) - (q[1] - p[1]) * (r[0] - q[0])
            })
            .collect();
        assert!(turns.iter().all(|t| *t <= 1e-3) || turns.iter().all(|t| *t >= -1e-3));
        // A circle inside the other: the larger circle alone.
        let inside = capsule_outline([0.0, 0.0], 5.0, [1.0, 0.0], 1.0);
        assert!(inside.iter().all(|p| (p[0].hypot(p[1]) - 5.0).abs() < 1e-3));
    }

    #[test]
    fn shapes_are_painted_far_to_near_and_the_head_covers_the_neck() {
        // A figure seen from the front: an arm reaching towards the camera, one behind.
        let figure = crate::Figure::new(
            1.0,
            ["hip", "neck", "head", "near hand", "far hand"]
                .map(String::from)
                .to_vec(),
            vec![None, Some(0), Some(1), Some(1), Some(1)],
            vec![
                [0.0, 1.0, 0.0],
                [0.0, 1.5, 0.0],
                [0.0, 1.7, 0.0],
                [0.3, 1.4, 0.6],
                [-0.3, 1.4, -0.6],
            ],
        )
        .unwrap();
        let renderer = FrameRenderer::new(Scene::from(&figure), &RenderOptions::default()).unwrap();
        let plan = renderer.plan(0.0);
        assert_eq!(plan.shadows.len(), 1);
        let limbs: Vec<usize> = (0..plan.shapes.len())
            .filter(|&i| matches!(plan.shapes[i], Shape::Limb { .. }))
            .collect();
        assert_eq!(limbs.len(), 4);
        let head = plan
            .shapes
            .iter()
            .position(|shape| matches!(shape, Shape::Head { .. }))
            .unwrap();
        // Far arm first, near arm last; the head after the neck.
        let first = &plan.shapes[limbs[0]];
        let last = &plan.shapes[*limbs.last().unwrap()];
        let x_of = |shape: &Shape| match shape {
            Shape::Limb { outline, .. } => outline.iter().map(|p| p[0]).sum::<f32>(),
            _ => 0.0,
        };
        assert!(x_of(first) < x_of(last), "the far hand is on the left");
        assert!(head > limbs[1], "{head} {limbs:?}");
    }
}
