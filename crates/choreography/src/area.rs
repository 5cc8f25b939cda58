//! Keeping the dancer inside a floor rectangle (issue 24, `--area`).
//!
//! Two parts work together:
//! 1. the beam search steers: [`AreaGuide::cost`] replaces the training floor's cost with one
//!    that grows from a margin inside the rectangle's edges, so paths whose units carry the
//!    dancer towards an edge lose against paths that turn back or dance in place;
//! 2. a guarantee: [`AreaGuide::contain`] maps every frame's root into the rectangle by a
//!    smooth per-axis compression that is the identity inside the margin and approaches the
//!    edge asymptotically (`tanh`) beyond it, so the root never leaves it and never meets the
//!    edge with a corner (the mapping's slope is continuous; a clamp's is not, and would make
//!    the dancer stop dead and the feet skate).
//!
//! The rectangle is centred where the dance starts (the root's position on the floor in its
//! first frame), axis-aligned in the output's x (width) and z (depth).

use crate::direction::Area;
use crate::error::{ChoreographyError, Result};
use crate::library::Library;

/// Weight of the search's area cost, per (margin-overshoot / [`AREA_SCALE`])²: chosen on the
/// training songs so that the search alone keeps most frames inside (see the
/// `directed_floors` example of choreo-model).
pub const AREA_WEIGHT: f64 = 4.0;
/// Length over which the search's area cost grows by one weight unit, in library units.
pub const AREA_SCALE: f64 = 20.0;
/// Share of each half extent, from the edge inwards, over which the guarantee compresses
/// (and beyond which the search pays): at most [`MAX_MARGIN`].
pub const MARGIN_SHARE: f64 = 0.35;
/// Longest compression margin, library units (cm for the built-in library).
pub const MAX_MARGIN: f64 = 60.0;

/// One step of the library's dancers: the median root travel over one beat (the length of a
/// unit's displacement), library units. An area narrower than this cannot hold a step.
pub fn step_length(library: &Library) -> f64 {
    let mut travel: Vec<f64> = library
        .units
        .iter()
        .map(|u| u.displacement[0].hypot(u.displacement[1]))
        .filter(|d| d.is_finite())
        .collect();
    if travel.is_empty() {
        return 0.0;
    }
    travel.sort_by(f64::total_cmp);
    travel[travel.len() / 2]
}

/// The area as the generator uses it: the rectangle about a centre, with its margin.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AreaGuide {
    centre: [f64; 2],
    half: [f64; 2],
    margin: [f64; 2],
}

impl AreaGuide {
    /// The guide of `area` centred on `centre` (x, z), after checking the area: finite,
    /// positive, and no side shorter than one [`step_length`] of `library`.
    pub fn new(library: &Library, area: &Area, centre: [f64; 2]) -> Result<AreaGuide> {
        check(library, area)?;
        let half = [area.width / 2.0, area.depth / 2.0];
        Ok(AreaGuide {
            centre,
            half,
            margin: half.map(|h| (h * MARGIN_SHARE).min(MAX_MARGIN)),
        })
    }

    /// The same rectangle about another centre.
    pub fn centred(self, centre: [f64; 2]) -> AreaGuide {
        AreaGuide { centre, ..self }
    }

    /// The search's cost of a unit ending at `(x, z)`: 0 within the margin inside the edges,
    /// growing with the square of the overshoot beyond it (and so on outside).
    pub fn cost(&self, x: f64, z: f64) -> f64 {
        let over = |axis: usize, value: f64| {
            let inner = self.half[axis] - self.margin[axis];
            ((value - self.centre[axis]).abs() - inner).max(0.0)
        };
        let overshoot = over(0, x).hypot(over(1, z));
        AREA_WEIGHT * (overshoot / AREA_SCALE).powi(2)
    }

    /// `(x, z)` mapped inside the rectangle: unchanged within the margin of the edges,
    /// compressed smoothly towards the edge beyond it (reached only in the limit, or where
    /// the overshoot is so large that `tanh` rounds to 1).
    pub fn contain_point(&self, x: f64, z: f64) -> (f64, f64) {
        let squeeze = |axis: usize, value: f64| {
            let margin = self.margin[axis];
            let inner = self.half[axis] - margin;
            let offset = value - self.centre[axis];
            let distance = offset.abs();
            if distance <= inner || margin <= 0.0 {
                return value;
            }
            let squeezed = inner + margin * ((distance - inner) / margin).tanh();
            self.centre[axis] + squeezed.copysign(offset)
        };
        (squeeze(0, x), squeeze(1, z))
    }

    /// Every root position (x, z) in `roots` ([x, y, z]) mapped inside ([`contain_point`]);
    /// heights unchanged.
    ///
    /// [`contain_point`]: AreaGuide::contain_point
    pub fn contain(&self, roots: &mut [rotations::DVec3]) {
        for root in roots {
            let (x, z) = self.contain_point(root.x, root.z);
            root.x = x;
            root.z = z;
        }
    }

    /// Whether `(x, z)` lies inside the rectangle (edges included).
    pub fn inside(&self, x: f64, z: f64) -> bool {
        (x - self.centre[0]).abs() <= self.half[0] && (z - self.centre[1]).abs() <= self.half[1]
    }
}

/// The area's sides are finite and positive and at least one step long.
pub fn check(library: &Library, area: &Area) -> Result<()> {
    let step = step_length(library);
    let bad = |message: String| {
        Err(ChoreographyError::Direction {
            option: "area",
            message,
        })
    };
    if !(area.width.is_finite() && area.depth.is_finite() && area.width > 0.0 && area.depth > 0.0) {
        return bad(format!(
            "{} x {}: the sides must be positive numbers",
            area.width, area.depth
        ));
    }
    if area.width.min(area.depth) < step {
        return bad(format!(
            "{} x {} is smaller than one step of the dancers ({step:.0} units of the \
             skeleton, the median root travel over one beat): give each side at least that",
            area.width, area.depth
        ));
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn guide(width: f64, depth: f64) -> AreaGuide {
        let half = [width / 2.0, depth / 2.0];
        AreaGuide {
            centre: [10.0, -5.0],
            half,
            margin: half.map(|h| (h * MARGIN_SHARE).min(MAX_MARGIN)),
        }
    }

    #[test]
    fn containment_is_the_identity_inside_the_margin_and_never_reaches_the_edge() {
        let area = guide(100.0, 60.0);
        // Inside the inner rectangle nothing moves.
        assert_eq!(area.contain_point(20.0, 0.0), (20.0, 0.0));
        // Far outside, still inside (on the edge only in the limit, where tanh rounds to 1).
        for (x, z) in [(1e4, 3e3), (-500.0, 40.0), (60.0, -36.0), (10.0, 25.0)] {
            let (cx, cz) = area.contain_point(x, z);
            assert!(area.inside(cx, cz), "({x}, {z}) -> ({cx}, {cz})");
            assert!((cx - 10.0).abs() <= 50.0 && (cz + 5.0).abs() <= 30.0);
        }
        // Monotonic and continuous in slope at the knee: a step just across it moves about
        // as far as the input did.
        let knee = 10.0 + 50.0 - 50.0 * MARGIN_SHARE;
        let (a, _) = area.contain_point(knee - 0.01, 0.0);
        let (b, _) = area.contain_point(knee + 0.01, 0.0);
        assert!((b - a - 0.02).abs() < 1e-6, "{a} {b}");
        let xs: Vec<f64> = (0..400)
            .map(|i| area.contain_point(i as f64, 0.0).0)
            .collect();
        assert!(xs.windows(2).all(|w| w[1] >= w[0]));
    }

    #[test]
    fn the_search_cost_is_zero_inside_the_margin_and_grows_outside() {
        let area = guide(100.0, 60.0);
        assert_eq!(area.cost(10.0, -5.0), 0.0);
        assert_eq!(area.cost(40.0, 0.0), 0.0);
        let near = area.cost(55.0, -5.0);
        let far = area.cost(80.0, -5.0);
        assert!(near > 0.0 && far > near);
        // Square of the overshoot: 45 - 32.5 = 12.5 and 70 - 32.5 = 37.5.
        assert!((far / near - 9.0).abs() < 1e-9);
    }
}
