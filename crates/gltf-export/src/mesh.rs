//! The body mesh: the renderer's tapered capsules and head ([`render::BodyShape`]) as real
//! triangles in the bind pose, each vertex skinned to the joint that moves its bone.
//!
//! A capsule around the bone from point `A` (a joint) to point `B` moves with `A`'s transform,
//! as the bone does. Near either end the weight blends into the neighbouring joint, so a bent
//! elbow or knee folds the skin instead of tearing it: over one radius from `B` the weight
//! of `B` rises to one half, and over one radius from `A` that of `A`'s parent does (where
//! the bone into `A` is a limb too). The two capsules meeting at a joint then carry the same
//! 50/50 weights where they meet. That is three joints at most per vertex (glTF allows
//! four); the weights are normalised so that each set sums to 1.

use glam::Vec3;
use render::BodyShape;

/// Points around each ring of a capsule or the head.
const SEGMENTS: usize = 12;
/// Rings of each hemispherical cap, the pole included.
const CAP_RINGS: usize = 4;
/// Rings along a capsule's body, between its caps: enough to bend smoothly in the blends.
const BODY_RINGS: usize = 8;
/// Rings of the head from pole to pole.
const HEAD_RINGS: usize = 10;

/// Triangles with per-vertex normals and skin weights, in the bind pose.
#[derive(Debug, Clone, Default, PartialEq)]
pub(crate) struct BodyMesh {
    pub positions: Vec<[f32; 3]>,
    pub normals: Vec<[f32; 3]>,
    /// Up to four joints per vertex (unused slots are joint 0 with weight 0).
    pub joints: Vec<[u16; 4]>,
    pub weights: Vec<[f32; 4]>,
    /// Three indices per triangle, wound counter-clockwise seen from outside.
    pub indices: Vec<u32>,
}

/// What the mesh needs to know of the skeleton: the bind-pose points (the joints, then the
/// end sites, as in [`bvh::WorldPositions`]), the joint that moves each point, and the
/// joints' parents.
pub(crate) struct Bones<'a> {
    pub points: &'a [Vec3],
    /// For each point: itself for a joint, the joint that carries it for an end site.
    pub driver: Vec<usize>,
    pub parents: &'a [Option<usize>],
}

impl BodyMesh {
    /// The body of `shape` (radii in glTF units) around `bones`.
    pub fn build(shape: &BodyShape, bones: &Bones<'_>, radius_scale: f32) -> BodyMesh {
        let mut mesh = BodyMesh::default();
        // Which bones are limbs, by child point: the blend at a limb's start needs the limb
        // into its joint.
        let mut limb_into = vec![false; bones.points.len()];
        for limb in &shape.limbs {
            limb_into[limb.to] = true;
        }
        for limb in &shape.limbs {
            let from_joint = bones.driver[limb.from];
            let to_joint = (limb.to < bones.parents.len()).then_some(limb.to);
            let parent_joint = bones.parents[from_joint].filter(|_| limb_into[limb.from]);
            mesh.add_capsule(&Capsule {
                start: bones.points[limb.from],
                end: bones.points[limb.to],
                start_radius: limb.from_radius * radius_scale,
                end_radius: limb.to_radius * radius_scale,
                joint: from_joint,
                end_joint: to_joint,
                start_joint: parent_joint,
            });
        }
        if let Some(head) = shape.head {
            let base = bones.points[head.base];
            let centre = head
                .top
                .map_or(base, |top| (base + bones.points[top]) * 0.5);
            mesh.add_sphere(centre, head.radius * radius_scale, bones.driver[head.base]);
        }
        mesh
    }

    /// Appends a ring of [`SEGMENTS`] vertices.
    fn ring(&mut self, centre: Vec3, radius: f32, frame: [Vec3; 3], normal_tilt: f32, skin: Skin) {
        let [axis, u, v] = frame;
        for segment in 0..SEGMENTS {
            let angle = segment as f32 / SEGMENTS as f32 * std::f32::consts::TAU;
            let radial = u * angle.cos() + v * angle.sin();
            self.positions.push((centre + radial * radius).to_array());
            let normal = (radial + axis * normal_tilt).normalize_or(radial);
            self.normals.push(normal.to_array());
            self.joints.push(skin.joints);
            self.weights.push(skin.weights);
        }
    }

    /// Joins ring `first` to the next ring with triangles facing outwards (the frame is
    /// right-handed and the rings run along its axis).
    fn join_rings(&mut self, first: usize) {
        let next = first + SEGMENTS;
        for segment in 0..SEGMENTS {
            let (a, b) = (segment, (segment + 1) % SEGMENTS);
            let [p0, p1, q0, q1] = [first + a, first + b, next + a, next + b].map(|i| i as u32);
            self.indices.extend([p0, q1, q0, p0, p1, q1]);
        }
    }

    fn add_capsule(&mut self, capsule: &Capsule) {
        let span = capsule.end - capsule.start;
        let length = span.length();
        let axis = if length > 1e-6 * (capsule.start_radius + capsule.end_radius).max(1e-12) {
            span / length
        } else {
            Vec3::Y
        };
        let frame = right_handed_frame(axis);
        // The taper tilts the side's normal towards the thinner end.
        let tilt = if length > 0.0 {
            (capsule.start_radius - capsule.end_radius) / length
        } else {
            0.0
        };
        let first = self.positions.len();
        let mut rings = 0;
        let quarter = std::f32::consts::FRAC_PI_2;
        // The cap at the start, from its pole to its equator.
        for ring in 0..CAP_RINGS {
            let polar = ring as f32 / CAP_RINGS as f32 * quarter;
            let centre = capsule.start - axis * capsule.start_radius * polar.cos();
            let skin = capsule.skin(0.0, length);
            let radius = capsule.start_radius * polar.sin();
            self.ring(
                centre,
                radius,
                frame,
                -polar.cos() / polar.sin().max(1e-6),
                skin,
            );
            rings += 1;
        }
        for ring in 0..=BODY_RINGS {
            let t = ring as f32 / BODY_RINGS as f32;
            let centre = capsule.start + span * t;
            let radius = capsule.start_radius + (capsule.end_radius - capsule.start_radius) * t;
            self.ring(centre, radius, frame, tilt, capsule.skin(t, length));
            rings += 1;
        }
        // The cap at the end, from its equator (exclusive) to its pole.
        for ring in (0..CAP_RINGS).rev() {
            let polar = ring as f32 / CAP_RINGS as f32 * quarter;
            let centre = capsule.end + axis * capsule.end_radius * polar.cos();
            let radius = capsule.end_radius * polar.sin();
            let skin = capsule.skin(1.0, length);
            self.ring(
                centre,
                radius,
                frame,
                polar.cos() / polar.sin().max(1e-6),
                skin,
            );
            rings += 1;
        }
        for ring in 0..rings - 1 {
            self.join_rings(first + ring * SEGMENTS);
        }
    }

    /// A ball of `radius` around `centre`, moved by `joint` alone.
    fn add_sphere(&mut self, centre: Vec3, radius: f32, joint: usize) {
        let frame = right_handed_frame(Vec3::Y);
        let first = self.positions.len();
        let skin = Skin::single(joint);
        for ring in 0..=HEAD_RINGS {
            // From the bottom pole (-Y) to the top (+Y).
            let polar = ring as f32 / HEAD_RINGS as f32 * std::f32::consts::PI;
            let height = -polar.cos();
            let ring_radius = polar.sin();
            self.ring(
                centre + Vec3::Y * radius * height,
                radius * ring_radius,
                frame,
                height / ring_radius.max(1e-6),
                skin,
            );
        }
        for ring in 0..HEAD_RINGS {
            self.join_rings(first + ring * SEGMENTS);
        }
    }
}

/// A unit `axis` with two unit vectors `u`, `v` such that `(u, v, axis)` is right-handed.
fn right_handed_frame(axis: Vec3) -> [Vec3; 3] {
    let (u, v) = axis.any_orthonormal_pair();
    if u.cross(v).dot(axis) >= 0.0 {
        [axis, u, v]
    } else {
        [axis, v, u]
    }
}

/// One limb's capsule and the joints its skin follows.
struct Capsule {
    start: Vec3,
    end: Vec3,
    start_radius: f32,
    end_radius: f32,
    /// The joint that moves the bone (the start point's).
    joint: usize,
    /// The joint at the end point, blended in near it (none for an end site).
    end_joint: Option<usize>,
    /// The parent of `joint`, blended in near the start (where the bone into it is a limb).
    start_joint: Option<usize>,
}

impl Capsule {
    /// The weights at `t` (0 at the start, 1 at the end) of a capsule `length` long.
    fn skin(&self, t: f32, length: f32) -> Skin {
        let along = t * length;
        let blend = |distance: f32, zone: f32| {
            if zone <= 0.0 {
                return 0.0;
            }
            0.5 * smoothstep(1.0 - (distance / zone).clamp(0.0, 1.0))
        };
        let half = 0.5 * length;
        let end_share = self
            .end_joint
            .map_or(0.0, |_| blend(length - along, self.end_radius.min(half)));
        let start_share = self
            .start_joint
            .map_or(0.0, |_| blend(along, self.start_radius.min(half)));
        let mut skin = Skin::single(self.joint);
        let mut slot = 1;
        for (joint, share) in [(self.end_joint, end_share), (self.start_joint, start_share)] {
            if let Some(joint) = joint
                && share > 0.0
            {
                skin.joints[slot] = joint as u16;
                skin.weights[slot] = share;
                skin.weights[0] -= share;
                slot += 1;
            }
        }
        skin.normalised()
    }
}

/// `3x² - 2x³`: 0 at 0, 1 at 1, flat at both.
fn smoothstep(x: f32) -> f32 {
    x * x * (3.0 - 2.0 * x)
}

/// The joints and weights of one vertex.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Skin {
    joints: [u16; 4],
    weights: [f32; 4],
}

impl Skin {
    fn single(joint: usize) -> Skin {
        Skin {
            joints: [joint as u16, 0, 0, 0],
            weights: [1.0, 0.0, 0.0, 0.0],
        }
    }

    /// Weights that sum to 1 in `f32` (the residual of the division goes to the largest).
    fn normalised(mut self) -> Skin {
        let total: f32 = self.weights.iter().sum();
        for weight in &mut self.weights {
            *weight /= total;
        }
        let residual = 1.0 - self.weights.iter().sum::<f32>();
        self.weights[0] += residual;
        self
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use render::{HeadShape, LimbShape};

    /// hip (0) - knee (1) - foot end (2, an end site of the knee), and a head (3) on the hip.
    fn leg() -> (BodyShape, Vec<Vec3>) {
        let shape = BodyShape {
            size: 1.0,
            limbs: vec![
                LimbShape {
                    from: 0,
                    to: 1,
                    from_radius: 0.1,
                    to_radius: 0.08,
                },
                LimbShape {
                    from: 1,
                    to: 3,
                    from_radius: 0.08,
                    to_radius: 0.05,
                },
            ],
            head: Some(HeadShape {
                base: 2,
                top: None,
                radius: 0.1,
            }),
        };
        let points = vec![
            Vec3::new(0.0, 1.0, 0.0),
            Vec3::new(0.0, 0.5, 0.0),
            Vec3::new(0.0, 1.6, 0.0),
            Vec3::new(0.0, 0.0, 0.0),
        ];
        (shape, points)
    }

    fn build() -> BodyMesh {
        let (shape, points) = leg();
        let parents = [None, Some(0), Some(0)];
        let bones = Bones {
            points: &points,
            driver: vec![0, 1, 2, 1],
            parents: &parents,
        };
        BodyMesh::build(&shape, &bones, 1.0)
    }

    #[test]
    fn triangles_face_outwards_like_their_normals() {
        let mesh = build();
        let point = |i: u32| Vec3::from_array(mesh.positions[i as usize]);
        let mut facing = 0;
        for triangle in mesh.indices.chunks_exact(3) {
            let [a, b, c] = [triangle[0], triangle[1], triangle[2]];
            let face = (point(b) - point(a)).cross(point(c) - point(a));
            if face.length() < 1e-9 {
                continue; // a triangle at a pole
            }
            let normal = Vec3::from_array(mesh.normals[a as usize])
                + Vec3::from_array(mesh.normals[b as usize])
                + Vec3::from_array(mesh.normals[c as usize]);
            assert!(
                face.dot(normal) > 0.0,
                "triangle {triangle:?} faces inwards"
            );
            facing += 1;
        }
        assert!(facing > mesh.indices.len() / 3 / 2);
    }

    #[test]
    fn the_knee_is_shared_half_and_half_and_the_foot_end_is_the_knee_alone() {
        let mesh = build();
        let at = |target: Vec3, radius: f32| {
            mesh.positions
                .iter()
                .zip(mesh.joints.iter().zip(&mesh.weights))
                .filter(move |(p, _)| {
                    let p = Vec3::from_array(**p);
                    (p.y - target.y).abs() < 1e-4 && ((p - target).length() - radius).abs() < 1e-4
                })
                .map(|(_, skin)| skin)
        };
        // The thigh's ring at the knee and the shin's ring at the knee: hip 0.5, knee 0.5.
        let knee: Vec<_> = at(Vec3::new(0.0, 0.5, 0.0), 0.08).collect();
        assert!(knee.len() >= 2 * SEGMENTS, "{}", knee.len());
        for (joints, weights) in knee {
            let share = |joint: u16| {
                joints
                    .iter()
                    .zip(weights)
                    .filter(|(j, _)| **j == joint)
                    .map(|(_, w)| w)
                    .sum::<f32>()
            };
            assert!((share(0) - 0.5).abs() < 1e-5 && (share(1) - 0.5).abs() < 1e-5);
        }
        // Every weight set sums to 1; the head is the head's joint alone.
        for weights in &mesh.weights {
            assert!((weights.iter().sum::<f32>() - 1.0).abs() < 1e-6);
        }
        let head = mesh.positions.iter().position(|p| p[1] > 1.65).unwrap();
        assert_eq!((mesh.joints[head][0], mesh.weights[head][0]), (2, 1.0));
    }
}
