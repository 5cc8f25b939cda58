//! A drawing of the data's points: the 23 points plus the neck and the head centre, joined by
//! the authors' lines as a tree (for contact sheets and players of the source points).

use super::POINT_COUNT;
use bvh::rotations::DVec3;

/// Points per frame of a drawing: the data's [`POINT_COUNT`], then the neck (23, the middle of
/// the shoulders 3 and 12) and the head centre (24, the middle of the head points 0 and 1).
pub const DRAWING_POINT_COUNT: usize = POINT_COUNT + 2;

/// Names of the drawing's points (the table of `skeleton.rs`). The renderer draws a head at
/// the first point whose name contains "head": here the head centre (24).
pub const DRAWING_NAMES: [&str; DRAWING_POINT_COUNT] = [
    "face right",
    "face left",
    "lower spine",
    "right shoulder",
    "right elbow",
    "right wrist",
    "right hand",
    "right hip",
    "right knee",
    "right ankle",
    "right heel",
    "right toe",
    "left shoulder",
    "left elbow",
    "left wrist",
    "left hand",
    "left hip",
    "left knee",
    "left ankle",
    "left heel",
    "left toe",
    "left hand marker",
    "right hand marker",
    "neck",
    "head",
];

/// Parent of each drawing point: the authors' lines, as a tree through the neck (23) and the
/// head centre (24), rooted at the lower spine (2). The line across the face runs from point 0
/// to point 1; the hand markers hang from the left wrist (14) and the right hand (6).
pub const DRAWING_PARENTS: [Option<usize>; DRAWING_POINT_COUNT] = [
    Some(24),
    Some(0),
    None,
    Some(23),
    Some(3),
    Some(4),
    Some(5),
    Some(2),
    Some(7),
    Some(8),
    Some(9),
    Some(9),
    Some(23),
    Some(12),
    Some(13),
    Some(14),
    Some(2),
    Some(16),
    Some(17),
    Some(18),
    Some(18),
    Some(14),
    Some(6),
    Some(2),
    Some(23),
];

/// The drawing points of one frame of the data's points: the frame, then the neck and the
/// head centre.
///
/// ```
/// use bvh::rotations::DVec3;
/// use dataset::dance_with_melody::{DRAWING_POINT_COUNT, POINT_COUNT, drawing_points};
///
/// let frame: Vec<DVec3> = (0..POINT_COUNT).map(|n| DVec3::splat(n as f64)).collect();
/// let drawn = drawing_points(frame.as_slice().try_into().unwrap());
/// assert_eq!(drawn.len(), DRAWING_POINT_COUNT);
/// assert_eq!(drawn[23], DVec3::splat(7.5)); // between the shoulders 3 and 12
/// assert_eq!(drawn[24], DVec3::splat(0.5)); // between the head points 0 and 1
/// ```
pub fn drawing_points(frame: &[DVec3; POINT_COUNT]) -> [DVec3; DRAWING_POINT_COUNT] {
    std::array::from_fn(|index| match index {
        23 => (frame[3] + frame[12]) / 2.0,
        24 => (frame[0] + frame[1]) / 2.0,
        point => frame[point],
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_drawing_is_a_tree_rooted_at_the_lower_spine() {
        for start in 0..DRAWING_POINT_COUNT {
            let mut point = start;
            for _ in 0..DRAWING_POINT_COUNT {
                match DRAWING_PARENTS[point] {
                    Some(parent) => point = parent,
                    None => break,
                }
            }
            assert_eq!(point, 2, "point {start} does not reach the lower spine");
        }
    }
}
