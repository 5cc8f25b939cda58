//! Drawing one frame of a scene into an RGBA picture (anti-aliased, with tiny-skia).

use crate::camera::{Camera, CameraMode, View, ground_grid};
use crate::error::{RenderError, Result};
use crate::scene::{FIGURE_COLOURS, Scene};
use glam::Vec3;
use tiny_skia::{
    Color, FillRule, LineCap, LineJoin, Paint, PathBuilder, Pixmap, Stroke, Transform,
};

/// The picture's background (sRGB), a warm off-white.
pub const BACKGROUND: [u8; 3] = [250, 250, 246];
/// Colour of the floor grid (sRGB).
pub const GRID: [u8; 3] = [200, 200, 200];

/// How to draw: picture size, camera, and the frame rate of moving pictures.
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
}

impl Default for RenderOptions {
    /// 640 x 480, front camera, the motion's own frame rate.
    fn default() -> Self {
        RenderOptions {
            width: 640,
            height: 480,
            camera: CameraMode::Front,
            frames_per_second: None,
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

/// Draws frames of one scene, all through the same camera (fitted to the whole scene).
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
    camera: Camera,
    grid: Vec<[Vec3; 2]>,
    width: u32,
    height: u32,
    line_width: f32,
}

impl<'a> FrameRenderer<'a> {
    /// A renderer for `scene` at the size and camera of `options`.
    pub fn new(scene: Scene<'a>, options: &RenderOptions) -> Result<FrameRenderer<'a>> {
        options.check_size()?;
        let bounds = scene.bounds();
        Ok(FrameRenderer {
            scene,
            camera: Camera::fit(&bounds, options.camera, options.width, options.height),
            grid: ground_grid(&bounds),
            width: options.width,
            height: options.height,
            line_width: (options.height as f32 / 160.0).max(1.5),
        })
    }

    /// The fitted camera.
    pub fn camera(&self) -> &Camera {
        &self.camera
    }

    /// The floor grid's lines in world units.
    pub fn grid(&self) -> &[[Vec3; 2]] {
        &self.grid
    }

    /// The scene being drawn.
    pub fn scene(&self) -> Scene<'a> {
        self.scene
    }

    /// Width of bones in pixels.
    pub fn line_width(&self) -> f32 {
        self.line_width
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
        let view = self.camera.view(seconds, self.width, self.height);
        self.draw_grid(pixmap, &view);
        for (index, figure) in self.scene.figures().iter().enumerate() {
            let positions = figure.frame_at(seconds);
            let point = |index: usize| Vec3::from_array(positions[index]);
            let mut bones = PathBuilder::new();
            for (child, parent) in figure.bones() {
                if let Some([a, b]) = view.project_segment(point(parent), point(child)) {
                    bones.move_to(a[0], a[1]);
                    bones.line_to(b[0], b[1]);
                }
            }
            let mut joints = PathBuilder::new();
            for position in positions {
                if let Some([x, y]) = view.project(Vec3::from_array(*position)) {
                    joints.push_circle(x, y, self.line_width * 0.9);
                }
            }
            let paint = paint(FIGURE_COLOURS[index % FIGURE_COLOURS.len()]);
            let stroke = Stroke {
                width: self.line_width,
                line_cap: LineCap::Round,
                line_join: LineJoin::Round,
                ..Stroke::default()
            };
            if let Some(path) = bones.finish() {
                pixmap.stroke_path(&path, &paint, &stroke, Transform::identity(), None);
            }
            if let Some(path) = joints.finish() {
                pixmap.fill_path(
                    &path,
                    &paint,
                    FillRule::Winding,
                    Transform::identity(),
                    None,
                );
            }
        }
    }

    fn draw_grid(&self, pixmap: &mut Pixmap, view: &View) {
        let mut lines = PathBuilder::new();
        for [a, b] in &self.grid {
            if let Some([a, b]) = view.project_segment(*a, *b) {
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

fn colour([r, g, b]: [u8; 3]) -> Color {
    Color::from_rgba8(r, g, b, 255)
}

fn paint(rgb: [u8; 3]) -> Paint<'static> {
    let mut paint = Paint::default();
    paint.set_color(colour(rgb));
    paint.anti_alias = true;
    paint
}
