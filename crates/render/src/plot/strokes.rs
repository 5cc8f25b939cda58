//! The strokes of a plot: straight lines (solid or dashed) and the series' polylines, clipped
//! to the plotting area.

use tiny_skia::{FillRule, Paint, PathBuilder, Pixmap, Rect, Stroke, StrokeDash, Transform};

use super::MarkerStyle;
use super::axes::Area;

pub(super) fn dash(style: MarkerStyle) -> Option<Vec<f32>> {
    match style {
        MarkerStyle::Solid => None,
        MarkerStyle::Dashed => Some(vec![6.0, 4.0]),
    }
}

fn paint(colour: [u8; 3]) -> Paint<'static> {
    let mut paint = Paint::default();
    paint.set_color_rgba8(colour[0], colour[1], colour[2], 255);
    paint.anti_alias = true;
    paint
}

pub(super) fn line(
    pixmap: &mut Pixmap,
    from: (f32, f32),
    to: (f32, f32),
    colour: [u8; 3],
    width: f32,
    dashes: Option<Vec<f32>>,
) {
    let mut path = PathBuilder::new();
    path.move_to(from.0, from.1);
    path.line_to(to.0, to.1);
    if let Some(path) = path.finish() {
        let stroke = Stroke {
            width,
            dash: dashes.and_then(|d| StrokeDash::new(d, 0.0)),
            ..Stroke::default()
        };
        pixmap.stroke_path(&path, &paint(colour), &stroke, Transform::identity(), None);
    }
}

/// Joins `points` with a 1.5 px line clipped to the plotting area; a lone point is a dot.
pub(super) fn polyline(pixmap: &mut Pixmap, points: &[(f32, f32)], colour: [u8; 3], area: &Area) {
    let clip = Rect::from_ltrb(
        area.left,
        area.top - 1.0,
        area.right + 1.0,
        area.bottom + 1.0,
    )
    .and_then(|rect| {
        let mut mask = tiny_skia::Mask::new(pixmap.width(), pixmap.height())?;
        mask.fill_path(
            &PathBuilder::from_rect(rect),
            FillRule::Winding,
            false,
            Transform::identity(),
        );
        Some(mask)
    });
    let mut path = PathBuilder::new();
    match points {
        [] => return,
        [(x, y)] => path.push_circle(*x, *y, 2.0),
        [first, rest @ ..] => {
            path.move_to(first.0, first.1);
            for p in rest {
                path.line_to(p.0, p.1);
            }
        }
    }
    let Some(path) = path.finish() else {
        return;
    };
    if points.len() == 1 {
        pixmap.fill_path(
            &path,
            &paint(colour),
            FillRule::Winding,
            Transform::identity(),
            clip.as_ref(),
        );
    } else {
        let stroke = Stroke {
            width: 1.5,
            line_join: tiny_skia::LineJoin::Round,
            ..Stroke::default()
        };
        pixmap.stroke_path(
            &path,
            &paint(colour),
            &stroke,
            Transform::identity(),
            clip.as_ref(),
        );
    }
}
