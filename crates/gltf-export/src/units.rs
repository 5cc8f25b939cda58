//! The unit a BVH file's figure is written in, guessed from its height, so that the glTF (whose
//! unit is the metre) shows a person of a person's size: choreo's skeleton and most mocap are
//! in centimetres, and a 167 cm figure written at scale 1 opens in Blender 167 m tall.
//!
//! BVH has no unit field, so the height of the rest pose is all there is to go by: the unit
//! taken is the one of [`Unit::ALL`] that makes the figure closest to [`HUMAN_HEIGHT_M`]
//! (closest as a ratio, so that 0.85 m and 3.4 m are equally far from 1.7 m). A person from
//! 1.3 m to 2.2 m tall is taken in the right unit whichever of the six it is written in. The
//! bands meet where two units are equally plausible: a figure of 107 to 538 units is taken as
//! centimetres, 45 to 107 as inches (so a child of 1 m written in centimetres is read as
//! 2.5 m of inches), 22.6 to 45 as CMU's units, 5.4 to 22.6 as decimetres, under 5.4 as
//! metres, over 538 as millimetres. Bodies far from a person's size (a 20 m giant, a 30 cm
//! doll) are misread, which is why the guess is printed and `--gltf-scale` overrides it.

use bvh::Skeleton;
use bvh::rotations::DVec3;

/// The height of a person in metres, the figure the guess aims at.
pub const HUMAN_HEIGHT_M: f64 = 1.7;

/// A length unit BVH files are written in.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Unit {
    /// Metres (e.g. SMPL-derived files).
    Metre,
    /// Decimetres.
    Decimetre,
    /// Centimetres (choreo's skeleton, Mixamo, Bandai-Namco, most mocap).
    Centimetre,
    /// Millimetres.
    Millimetre,
    /// Inches.
    Inch,
    /// The unit of the CMU motion capture database's BVH conversions: its ASF files' `length
    /// 0.45`, 1/0.45 inch (5.644 cm), so that its figures are about 30 units tall.
    Cmu,
}

impl Unit {
    /// Every unit the guess chooses from.
    pub const ALL: [Unit; 6] = [
        Unit::Metre,
        Unit::Decimetre,
        Unit::Centimetre,
        Unit::Millimetre,
        Unit::Inch,
        Unit::Cmu,
    ];

    /// Metres per unit: the glTF scale of a file in this unit.
    pub fn metres(self) -> f64 {
        match self {
            Unit::Metre => 1.0,
            Unit::Decimetre => 0.1,
            Unit::Centimetre => 0.01,
            Unit::Millimetre => 0.001,
            Unit::Inch => 0.0254,
            Unit::Cmu => 0.0254 / 0.45,
        }
    }

    /// The unit's name, plural, as messages print it.
    pub fn name(self) -> &'static str {
        match self {
            Unit::Metre => "metres",
            Unit::Decimetre => "decimetres",
            Unit::Centimetre => "centimetres",
            Unit::Millimetre => "millimetres",
            Unit::Inch => "inches",
            Unit::Cmu => "CMU mocap units (1/0.45 inch)",
        }
    }
}

/// What [`guess_unit`] found.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct UnitGuess {
    /// The figure's height in file units: the largest extent of its rest pose along any axis.
    pub height: f64,
    /// The unit that makes it closest to a person's height.
    pub unit: Unit,
}

impl UnitGuess {
    /// The glTF scale: metres per file unit.
    pub fn scale(&self) -> f64 {
        self.unit.metres()
    }
}

impl std::fmt::Display for UnitGuess {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "glTF scale {}: the figure is {:.4} units tall, taken as {} ({:.2} m)",
            // Six decimals: CMU's 0.0564444... in full says nothing more.
            (self.scale() * 1e6).round() / 1e6,
            self.height,
            self.unit.name(),
            self.height * self.scale()
        )
    }
}

/// The unit of `skeleton`'s offsets, guessed from the height of its rest pose (every rotation
/// at identity; joints and end sites): the extent along whichever axis is largest, so that a
/// Z-up file is measured as well as a Y-up one. `None` when the skeleton has no extent (a
/// single joint, all offsets zero) or a non-finite one.
pub fn guess_unit(skeleton: &Skeleton) -> Option<UnitGuess> {
    let height = rest_height(skeleton);
    if !(height.is_finite() && height > 0.0) {
        return None;
    }
    let distance = |unit: &Unit| (height * unit.metres() / HUMAN_HEIGHT_M).ln().abs();
    let unit = Unit::ALL
        .into_iter()
        .min_by(|a, b| distance(a).total_cmp(&distance(b)))
        .expect("a unit");
    Some(UnitGuess { height, unit })
}

/// The largest extent, along x, y or z, of the rest pose's joints and end sites.
fn rest_height(skeleton: &Skeleton) -> f64 {
    let mut at: Vec<DVec3> = Vec::with_capacity(skeleton.joints.len());
    let (mut low, mut high) = (DVec3::INFINITY, DVec3::NEG_INFINITY);
    for joint in &skeleton.joints {
        let here = joint
            .parent
            .and_then(|parent| at.get(parent).copied())
            .unwrap_or(DVec3::ZERO)
            + joint.offset;
        at.push(here);
        for point in std::iter::once(here).chain(joint.end_site.map(|end| here + end)) {
            low = low.min(point);
            high = high.max(point);
        }
    }
    (high - low).max_element()
}

#[cfg(test)]
mod tests {
    use super::*;
    use bvh::Joint;

    /// A standing stick figure `height` units tall along `up`: a root and a chain of two
    /// joints, and an end site.
    fn stick(height: f64, up: DVec3) -> Skeleton {
        let joint = |name: &str, parent: Option<usize>, offset: DVec3| Joint {
            name: name.into(),
            parent,
            offset,
            channels: Vec::new(),
            end_site: None,
        };
        let mut joints = vec![
            joint("Hips", None, up * 10.0),
            joint("Spine", Some(0), up * (0.5 * height)),
            joint("Foot", Some(0), -up * (0.5 * height)),
        ];
        joints[1].end_site = Some(up * (0.3 * height));
        joints[2].end_site = Some(DVec3::X * 0.05 * height);
        Skeleton { joints }
    }

    #[test]
    fn the_height_is_the_rest_poses_extent_end_sites_included() {
        // Foot at -0.5 h, head end at +0.8 h around the root: 1.3 h.
        let skeleton = stick(100.0, DVec3::Y);
        assert!((rest_height(&skeleton) - 130.0).abs() < 1e-9);
        assert!((rest_height(&stick(100.0, DVec3::Z)) - 130.0).abs() < 1e-9);
    }

    #[test]
    fn a_person_in_any_unit_is_taken_in_that_unit() {
        for unit in Unit::ALL {
            for metres in [1.3, 1.5, 1.7, 1.9, 2.2] {
                let height = metres / unit.metres();
                // The stick's extent is 1.3 times its argument.
                let guess = guess_unit(&stick(height / 1.3, DVec3::Y)).unwrap();
                assert_eq!(guess.unit, unit, "{metres} m in {}", unit.name());
                assert!((guess.height - height).abs() < 1e-9 * height);
            }
        }
    }

    #[test]
    fn a_figure_without_extent_has_no_guess_and_the_message_names_the_unit() {
        // All joints at one point: no height to go by.
        assert_eq!(guess_unit(&stick(0.0, DVec3::Y)), None);
        // The bands' edges: 107 and 537 units are centimetres, 106 inches, 538 millimetres.
        for (height, unit) in [
            (22.5, Unit::Decimetre),
            (22.7, Unit::Cmu),
            (44.8, Unit::Cmu),
            (45.0, Unit::Inch),
            (106.0, Unit::Inch),
            (107.0, Unit::Centimetre),
            (537.0, Unit::Centimetre),
            (538.0, Unit::Millimetre),
            (5.3, Unit::Metre),
            (5.4, Unit::Decimetre),
        ] {
            assert_eq!(
                guess_unit(&stick(height / 1.3, DVec3::Y)).unwrap().unit,
                unit,
                "{height}"
            );
        }
        let guess = UnitGuess {
            height: 167.0,
            unit: Unit::Centimetre,
        };
        assert_eq!(
            guess.to_string(),
            "glTF scale 0.01: the figure is 167.0000 units tall, taken as centimetres (1.67 m)"
        );
        let cmu = UnitGuess {
            height: 30.0,
            unit: Unit::Cmu,
        };
        assert!(
            cmu.to_string().starts_with("glTF scale 0.056444: "),
            "{cmu}"
        );
    }
}
