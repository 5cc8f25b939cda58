//! The body drawn around a figure's bones: how thick each limb is, where the head is, which
//! points are joints, and the floor the figure stands on.
//!
//! Everything here is measured once per figure, in world units, so that the tiny-skia
//! renderer and the HTML player (which gets these numbers in its data) draw the same body.
//!
//! The thickness of a limb follows its distance from the root along the skeleton: thick at the
//! pelvis and the lower torso, thinner towards the hands, feet and neck. That rule needs no
//! joint names, so it fits every skeleton (BVH files of any naming, point clouds with bones).
//! Only the head is found by name: the first point whose name contains `head`.

use crate::figure::Figure;
use crate::scene::{Bounds, Scene};
use glam::Vec3;

/// Radius at the root, as a share of the figure's size (its typical height).
const THICKEST: f32 = 0.075;
/// How much thinner a limb gets per figure size of distance from the root.
const TAPER: f32 = 0.07;
/// The thinnest limb (hands, fingers, toes), as a share of the figure's size.
const THINNEST: f32 = 0.02;
/// The head's radius, as a share of the figure's size.
const HEAD: f32 = 0.068;
/// The neck (the bone ending at the head) is this much thinner than the rule gives.
const NECK: f32 = 0.6;
/// Radius of the torso (the bones between the hips and the shoulders), as a share of the
/// figure's size.
const TORSO: f32 = 0.09;
/// A chain of bones at least this long (share of the figure's size) is a limb: a point where
/// two limbs or more hang is where the torso branches (pelvis, chest), not a hand's fingers.
const LIMB_LENGTH: f32 = 0.25;
/// Radius of the dots of a figure without bones, as a share of its size.
const DOT: f32 = 0.022;
/// The shadow reaches this far (share of the figure's size) beyond the figure's points.
pub(crate) const SHADOW_MARGIN: f32 = 0.15;
/// The smallest shadow radius, as a share of the figure's size.
pub(crate) const SHADOW_LEAST: f32 = 0.2;

/// A bone drawn as a tapered capsule from `from` (the parent) to `to`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Limb {
    pub from: usize,
    pub to: usize,
    pub from_radius: f32,
    pub to_radius: f32,
}

/// The head: a disc at `base` (or halfway from `base` to `top`, the head's end site).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Head {
    pub base: usize,
    pub top: Option<usize>,
    pub radius: f32,
    /// The limb that ends at the head (the neck), drawn before the head whatever its depth.
    pub neck: Option<usize>,
}

/// The body of one figure.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Body {
    /// The figure's typical height: the median over frames of the height of its body points.
    pub size: f32,
    /// The limbs, one per bone that is not inside the head.
    pub limbs: Vec<Limb>,
    /// Points where two or more limbs meet, drawn as dots.
    pub joints: Vec<usize>,
    pub head: Option<Head>,
    /// The points the camera frames and the shadow lies under: the ends of limbs and the head,
    /// or every point of a figure without bones. Points no bone touches (a static ground
    /// marker, say) are not drawn.
    pub framed: Vec<usize>,
    /// For a figure without bones: its points are drawn as dots of this radius.
    pub dot_radius: Option<f32>,
    /// The largest radius of anything drawn around a point.
    pub reach: f32,
    /// The thickness drawn around each point (0 where nothing is drawn).
    pub radii: Vec<f32>,
}

impl Body {
    pub fn of(figure: &Figure) -> Body {
        let points = figure.point_count();
        let parents = figure.parents();
        let bones: Vec<(usize, usize)> = figure.bones().collect();
        let mut framed: Vec<usize> = if bones.is_empty() {
            (0..points).collect()
        } else {
            let mut touched = vec![false; points];
            for &(child, parent) in &bones {
                touched[child] = true;
                touched[parent] = true;
            }
            (0..points).filter(|&p| touched[p]).collect()
        };
        framed.sort_unstable();
        let size = typical_height(figure, &framed);
        if bones.is_empty() {
            let dot = (DOT * size).max(0.0);
            return Body {
                size,
                limbs: Vec::new(),
                joints: Vec::new(),
                head: None,
                framed,
                dot_radius: Some(dot),
                reach: dot,
                radii: vec![dot; points],
            };
        }

        let lengths = mean_bone_lengths(figure);
        let from_root = distances_from_root(parents, &lengths);
        let radius = |point: usize| {
            size * (THICKEST - TAPER * from_root[point] / size.max(1e-9)).max(THINNEST)
        };

        let head_base = figure
            .names()
            .iter()
            .position(|name| name.to_ascii_lowercase().contains("head"))
            .filter(|&point| framed.binary_search(&point).is_ok());
        // The head's own points: the base and everything below it.
        let in_head = |point: usize| {
            let Some(base) = head_base else { return false };
            let mut at = Some(point);
            for _ in 0..=points {
                match at {
                    Some(p) if p == base => return true,
                    Some(p) => at = parents[p],
                    None => return false,
                }
            }
            false
        };
        let head_top = head_base.and_then(|base| {
            // The farthest head-named point below the base, e.g. `Head End`, `HeadTop_End`.
            (0..points)
                .filter(|&p| p != base && in_head(p))
                .filter(|&p| figure.names()[p].to_ascii_lowercase().contains("head"))
                .max_by(|&a, &b| {
                    lengths_to(a, base, parents, &lengths)
                        .total_cmp(&lengths_to(b, base, parents, &lengths))
                })
        });

        let torso = torso_points(&bones, &lengths, points, LIMB_LENGTH * size);
        let mut limbs = Vec::new();
        let mut neck = None;
        for &(child, parent) in &bones {
            if in_head(parent) {
                continue;
            }
            let (from_radius, to_radius) = if Some(child) == head_base {
                neck = Some(limbs.len());
                (radius(parent) * NECK, radius(child) * NECK)
            } else if torso[child] {
                (TORSO * size, TORSO * size)
            } else {
                (radius(parent), radius(child))
            };
            limbs.push(Limb {
                from: parent,
                to: child,
                from_radius,
                to_radius,
            });
        }
        let mut degree = vec![0usize; points];
        for limb in &limbs {
            degree[limb.from] += 1;
            degree[limb.to] += 1;
        }
        let joints = (0..points).filter(|&p| degree[p] >= 2).collect();
        let head = head_base.map(|base| Head {
            base,
            top: head_top,
            radius: HEAD * size,
            neck,
        });
        // Points inside the head other than its base and top are not framed (the disc covers
        // them, and eyes or face markers should not widen the picture).
        framed.retain(|&p| !in_head(p) || Some(p) == head_base || Some(p) == head_top);
        let mut radii = vec![0.0f32; points];
        for limb in &limbs {
            radii[limb.from] = radii[limb.from].max(limb.from_radius);
            radii[limb.to] = radii[limb.to].max(limb.to_radius);
        }
        if let Some(head) = head {
            radii[head.base] = radii[head.base].max(head.radius);
            if let Some(top) = head.top {
                radii[top] = radii[top].max(head.radius);
            }
        }
        let reach = limbs
            .iter()
            .map(|limb| limb.from_radius.max(limb.to_radius))
            .fold(head.map_or(0.0, |head| head.radius), f32::max);
        Body {
            size,
            limbs,
            joints,
            head,
            framed,
            dot_radius: None,
            reach,
            radii,
        }
    }

    /// The centre of the head disc in a frame.
    pub fn head_centre(&self, positions: &[[f32; 3]]) -> Option<Vec3> {
        self.head.map(|head| {
            let base = Vec3::from_array(positions[head.base]);
            match head.top {
                Some(top) => (base + Vec3::from_array(positions[top])) * 0.5,
                None => base,
            }
        })
    }

    /// The shadow on the floor in a frame: its centre (x, z) and radius.
    pub fn shadow(&self, positions: &[[f32; 3]]) -> ([f32; 2], f32) {
        let (low, high) = self.horizontal_box(positions);
        let centre = [(low[0] + high[0]) * 0.5, (low[1] + high[1]) * 0.5];
        let half = ((high[0] - low[0]) * 0.5).max((high[1] - low[1]) * 0.5);
        let radius = (half + SHADOW_MARGIN * self.size).max(SHADOW_LEAST * self.size);
        (centre, radius)
    }

    /// The smallest (x, z) box around the framed points of a frame.
    pub fn horizontal_box(&self, positions: &[[f32; 3]]) -> ([f32; 2], [f32; 2]) {
        let mut low = [f32::INFINITY; 2];
        let mut high = [f32::NEG_INFINITY; 2];
        for &p in &self.framed {
            let [x, _, z] = positions[p];
            low = [low[0].min(x), low[1].min(z)];
            high = [high[0].max(x), high[1].max(z)];
        }
        (low, high)
    }

    /// How far beyond its points the figure's picture may reach horizontally: the body's
    /// thickness, or the shadow's margin.
    pub fn horizontal_reach(&self) -> f32 {
        self.reach.max(SHADOW_MARGIN * self.size)
    }
}

/// One limb of a [`BodyShape`]: a tapered capsule around the bone from point `from` (the
/// parent) to point `to`, with the radius at each end, in the figure's units.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LimbShape {
    /// The bone's parent point.
    pub from: usize,
    /// The bone's child point.
    pub to: usize,
    /// The radius at `from`.
    pub from_radius: f32,
    /// The radius at `to`.
    pub to_radius: f32,
}

/// The head of a [`BodyShape`]: a ball of `radius` centred on point `base`, or halfway from
/// `base` to `top` (the head's end) when there is one.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HeadShape {
    /// The head's point (the first point whose name contains `head`).
    pub base: usize,
    /// The farthest head-named point below the base, e.g. `Head End`.
    pub top: Option<usize>,
    /// The ball's radius.
    pub radius: f32,
}

/// The volume the renderer draws around a figure's bones, for whoever builds real geometry
/// from it (the glTF exporter's body mesh): the same limbs, radii and head as the pictures, so
/// that a glTF viewer and choreo's player show one body.
#[derive(Debug, Clone, PartialEq)]
pub struct BodyShape {
    /// The figure's typical height (the median over frames of its height), which every
    /// radius is a share of.
    pub size: f32,
    /// One capsule per drawn bone; bones inside the head have none.
    pub limbs: Vec<LimbShape>,
    /// The head, when a point is named like one.
    pub head: Option<HeadShape>,
}

impl Figure {
    /// The body drawn around this figure's bones: see [`BodyShape`].
    ///
    /// ```
    /// use choreo_render::Figure;
    ///
    /// let figure = Figure::new(
    ///     10.0,
    ///     vec!["hip".into(), "knee".into(), "head".into()],
    ///     vec![None, Some(0), Some(0)],
    ///     vec![[0.0, 1.0, 0.0], [0.0, 0.5, 0.0], [0.0, 1.7, 0.0]],
    /// )?;
    /// let body = figure.body_shape();
    /// assert_eq!(body.limbs.len(), 2);
    /// assert_eq!(body.head.map(|head| head.base), Some(2));
    /// # Ok::<(), choreo_render::RenderError>(())
    /// ```
    pub fn body_shape(&self) -> BodyShape {
        let body = Body::of(self);
        BodyShape {
            size: body.size,
            limbs: body
                .limbs
                .iter()
                .map(|limb| LimbShape {
                    from: limb.from,
                    to: limb.to,
                    from_radius: limb.from_radius,
                    to_radius: limb.to_radius,
                })
                .collect(),
            head: body.head.map(|head| HeadShape {
                base: head.base,
                top: head.top,
                radius: head.radius,
            }),
        }
    }
}

/// The bodies of a scene's figures.
pub(crate) fn bodies(scene: &Scene<'_>) -> Vec<Body> {
    scene.figures().iter().map(Body::of).collect()
}

/// Seconds either side of a frame over which the floor under it is the lowest surface: a jump
/// shorter than this keeps the floor where the dancer took off and lands.
const FLOOR_WINDOW_SECONDS: f64 = 2.0;

/// The floor under the dance at each frame time of the scene (Y up): the lowest surface of any
/// figure (its lowest point less the thickness drawn around it) within
/// [`FLOOR_WINDOW_SECONDS`], smoothed like the camera's path. On a level floor that is one
/// height; where a recording's floor drifts up or down over a long take (some motion capture
/// does, by tens of centimetres a minute) the shadow and grid stay under the feet.
pub(crate) fn floor_track(scene: &Scene<'_>, bodies: &[Body]) -> Vec<f32> {
    let fps = scene.frames_per_second();
    let lowest: Vec<f32> = crate::scene::frame_times(scene.duration(), fps)
        .map(|seconds| {
            let mut lowest = f32::INFINITY;
            for (figure, body) in scene.figures().iter().zip(bodies) {
                let positions = figure.frame_at(seconds);
                for &p in &body.framed {
                    lowest = lowest.min(positions[p][1] - body.radii[p]);
                }
            }
            lowest
        })
        .collect();
    let known = lowest.iter().copied().filter(|y| y.is_finite());
    if known.clone().next().is_none() {
        return vec![0.0; lowest.len()];
    }
    let reach = (FLOOR_WINDOW_SECONDS * fps).round() as usize;
    let windowed: Vec<[f32; 2]> = (0..lowest.len())
        .map(|i| {
            let window = &lowest[i.saturating_sub(reach)..(i + reach + 1).min(lowest.len())];
            [window.iter().copied().fold(f32::INFINITY, f32::min), 0.0]
        })
        .collect();
    let fallback = known.fold(f32::INFINITY, f32::min);
    let windowed: Vec<[f32; 2]> = windowed
        .into_iter()
        .map(|[y, z]| [if y.is_finite() { y } else { fallback }, z])
        .collect();
    crate::camera::smooth(&windowed, crate::camera::FOLLOW_SMOOTHING_SECONDS * fps)
        .into_iter()
        .map(|[y, _]| y)
        .collect()
}

/// The box holding everything drawn of the scene in every frame: the framed points grown by
/// the body's reach (the shadow's horizontally), down to the lowest floor.
pub(crate) fn drawn_bounds(scene: &Scene<'_>, bodies: &[Body], floor: f32) -> Bounds {
    let mut bounds = Bounds {
        min: Vec3::splat(f32::INFINITY),
        max: Vec3::splat(f32::NEG_INFINITY),
    };
    for (figure, body) in scene.figures().iter().zip(bodies) {
        let grow = Vec3::new(body.horizontal_reach(), body.reach, body.horizontal_reach());
        for frame in 0..figure.frame_count() {
            let positions = figure.frame(frame);
            for &p in &body.framed {
                let point = Vec3::from_array(positions[p]);
                bounds.min = bounds.min.min(point - grow);
                bounds.max = bounds.max.max(point + grow);
            }
        }
    }
    if !bounds.min.is_finite() {
        return scene.bounds();
    }
    bounds.min.y = floor.min(bounds.max.y);
    bounds.max.y = bounds.max.y.max(bounds.min.y);
    bounds
}

/// The median over frames of the height of the given points, or half the median diagonal of
/// their box where that is larger (a figure lying down); 0 for a single still point.
fn typical_height(figure: &Figure, points: &[usize]) -> f32 {
    let frames = figure.frame_count();
    // A few hundred evenly spread frames tell the median as well as all of them.
    let step = frames.div_ceil(400).max(1);
    let (mut heights, mut diagonals): (Vec<f32>, Vec<f32>) = (0..frames)
        .step_by(step)
        .map(|frame| {
            let positions = figure.frame(frame);
            let mut low = Vec3::splat(f32::INFINITY);
            let mut high = Vec3::splat(f32::NEG_INFINITY);
            for &p in points {
                let point = Vec3::from_array(positions[p]);
                low = low.min(point);
                high = high.max(point);
            }
            if low.is_finite() {
                (high.y - low.y, (high - low).length())
            } else {
                (0.0, 0.0)
            }
        })
        .unzip();
    let median = |values: &mut Vec<f32>| {
        values.sort_by(f32::total_cmp);
        values.get(values.len() / 2).copied().unwrap_or(0.0)
    };
    median(&mut heights).max(0.5 * median(&mut diagonals))
}

/// Which points end a torso bone: the point, or one below it, is where two limbs of at least
/// `limb` length branch off.
fn torso_points(bones: &[(usize, usize)], lengths: &[f32], points: usize, limb: f32) -> Vec<bool> {
    let mut children = vec![Vec::new(); points];
    for &(child, parent) in bones {
        children[parent].push(child);
    }
    // Longest chain below each point, and whether a branching point is at or below it, by
    // depth-first order from the leaves (a loop, which no skeleton has, stops the walk).
    fn walk(
        point: usize,
        children: &[Vec<usize>],
        lengths: &[f32],
        limb: f32,
        seen: &mut [bool],
        chain: &mut [f32],
        branching_below: &mut [bool],
    ) {
        if seen[point] {
            return;
        }
        seen[point] = true;
        let mut long = 0;
        for &child in &children[point] {
            walk(child, children, lengths, limb, seen, chain, branching_below);
            let reach = lengths[child] + chain[child];
            chain[point] = chain[point].max(reach);
            if reach >= limb {
                long += 1;
            }
            branching_below[point] |= branching_below[child];
        }
        branching_below[point] |= long >= 2;
    }
    let mut seen = vec![false; points];
    let mut chain = vec![0.0; points];
    let mut branching_below = vec![false; points];
    for point in 0..points {
        walk(
            point,
            &children,
            lengths,
            limb,
            &mut seen,
            &mut chain,
            &mut branching_below,
        );
    }
    branching_below
}

/// Mean length of the bone ending at each point over (a sample of) the frames; 0 for roots.
fn mean_bone_lengths(figure: &Figure) -> Vec<f32> {
    let frames = figure.frame_count();
    let step = frames.div_ceil(200).max(1);
    let mut sums = vec![0.0f32; figure.point_count()];
    let mut count = 0;
    for frame in (0..frames).step_by(step) {
        let positions = figure.frame(frame);
        for (child, parent) in figure.bones() {
            sums[child] +=
                (Vec3::from_array(positions[child]) - Vec3::from_array(positions[parent])).length();
        }
        count += 1;
    }
    sums.iter().map(|sum| sum / count.max(1) as f32).collect()
}

/// Length along the skeleton from each point up to its root (a point without a parent).
/// A loop of parents, which no skeleton has, counts as ending where it closes.
fn distances_from_root(parents: &[Option<usize>], lengths: &[f32]) -> Vec<f32> {
    (0..parents.len())
        .map(|point| {
            let mut total = 0.0;
            let mut at = point;
            for _ in 0..parents.len() {
                match parents[at] {
                    Some(parent) => {
                        total += lengths[at];
                        at = parent;
                    }
                    None => break,
                }
            }
            total
        })
        .collect()
}

/// Length along the skeleton from `point` up to its ancestor `ancestor`.
fn lengths_to(point: usize, ancestor: usize, parents: &[Option<usize>], lengths: &[f32]) -> f32 {
    let mut total = 0.0;
    let mut at = point;
    for _ in 0..parents.len() {
        if at == ancestor {
            break;
        }
        total += lengths[at];
        match parents[at] {
            Some(parent) => at = parent,
            None => break,
        }
    }
    total
}

#[cfg(test)]
mod tests {
    use super::*;

    /// hip - chest - neck - head - head end, and a hand on the chest; one frame, 1.8 tall.
    fn figure() -> Figure {
        Figure::new(
            1.0,
            ["hip", "chest", "neck", "Head", "Head End", "hand", "marker"]
                .map(String::from)
                .to_vec(),
            vec![None, Some(0), Some(1), Some(2), Some(3), Some(1), None],
            vec![
                [0.0, 0.9, 0.0],
                [0.0, 1.3, 0.0],
                [0.0, 1.5, 0.0],
                [0.0, 1.6, 0.0],
                [0.0, 1.8, 0.0],
                [0.7, 1.3, 0.0],
                [5.0, 0.0, 0.0],
            ],
        )
        .unwrap()
    }

    #[test]
    fn limbs_thin_out_away_from_the_root_and_the_head_is_a_disc() {
        let body = Body::of(&figure());
        // The marker is touched by no bone: neither drawn nor framed.
        assert_eq!(body.framed, [0, 1, 2, 3, 4, 5]);
        assert!((body.size - 0.9).abs() < 1e-6, "{}", body.size);
        // head -> head end is inside the head disc: no limb.
        assert_eq!(body.limbs.len(), 4);
        let chest = body.limbs.iter().find(|l| l.to == 1).unwrap();
        let hand = body.limbs.iter().find(|l| l.to == 5).unwrap();
        // hip -> chest leads to where the neck and the arm branch: torso, thickest.
        assert_eq!(chest.from_radius, TORSO * body.size);
        assert!(hand.from_radius > hand.to_radius);
        assert!(hand.to_radius < chest.to_radius);
        assert!(hand.to_radius >= THINNEST * body.size - 1e-6);
        let head = body.head.unwrap();
        assert_eq!((head.base, head.top), (3, Some(4)));
        assert_eq!(body.limbs[head.neck.unwrap()].to, 3);
        let centre = body.head_centre(figure().frame(0)).unwrap();
        assert!((centre.y - 1.7).abs() < 1e-6);
        assert_eq!(body.joints, [1, 2]);
    }

    #[test]
    fn the_floor_is_under_the_lowest_surface_and_follows_a_drift() {
        let figure = figure();
        let scene = Scene::from(&figure);
        let found = bodies(&scene);
        let floor = floor_track(&scene, &found)[0];
        assert!(floor < 0.9 && floor > 0.8, "{floor}");
        let bounds = drawn_bounds(&scene, &found, floor);
        assert_eq!(bounds.min.y, floor);
        assert!(bounds.max.x < 1.0, "the marker at x = 5 is not framed");

        // A floor that rises by 1 over 20 seconds: the floor follows, within a few percent.
        let positions = (0..500)
            .flat_map(|frame| {
                let y = frame as f32 / 500.0;
                [[0.0, y, 0.0], [0.0, y + 1.0, 0.0]]
            })
            .collect();
        let rising = Figure::new(
            25.0,
            vec!["a".into(), "b".into()],
            vec![None, Some(0)],
            positions,
        )
        .unwrap();
        let scene = Scene::from(&rising);
        let track = floor_track(&scene, &bodies(&scene));
        let radius = Body::of(&rising).radii[0];
        for (frame, floor) in track.iter().enumerate().step_by(50) {
            let under = frame as f32 / 500.0 - radius;
            assert!(
                *floor <= under + 0.01 && *floor > under - 0.12,
                "{frame}: {floor}"
            );
        }
    }
}
