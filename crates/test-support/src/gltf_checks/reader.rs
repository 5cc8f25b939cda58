//! An independent reading of a glTF file, for the tests: the `gltf` crate parses and
//! validates it, and the world position of every node at a time is computed here from the
//! nodes' own transforms and the animation's keyframes (glTF's linear interpolation, slerp
//! for rotations), without the BVH crate's forward kinematics.
//!
//! Shared by `crates/gltf-export/tests` and the CLI's `tests/cli_gltf.rs` (test-support's feature `gltf`).

use bvh::rotations::{DQuat, DVec3};

/// A parsed glTF file and the bytes of its one buffer.
pub struct Loaded {
    /// The glTF document.
    pub document: gltf::Document,
    /// The bytes of its one buffer.
    pub buffer: Vec<u8>,
}

/// Parses (and validates) a `.glb` or an embedded `.gltf`.
pub fn load(bytes: &[u8]) -> Loaded {
    let gltf = gltf::Gltf::from_slice(bytes).expect("a valid glTF file");
    let buffer = match gltf.blob.clone() {
        Some(blob) => blob,
        None => {
            let buffer = gltf.document.buffers().next().expect("a buffer");
            let gltf::buffer::Source::Uri(uri) = buffer.source() else {
                panic!("a buffer without a URI in a .gltf");
            };
            let encoded = uri
                .strip_prefix("data:application/octet-stream;base64,")
                .expect("an embedded buffer");
            use base64::Engine;
            base64::engine::general_purpose::STANDARD
                .decode(encoded)
                .expect("base64")
        }
    };
    assert_eq!(gltf.document.buffers().count(), 1, "one buffer");
    Loaded {
        document: gltf.document,
        buffer,
    }
}

/// One node's keyframes: times and values.
#[derive(Default, Clone)]
struct Tracks {
    translation: Option<(Vec<f32>, Vec<DVec3>)>,
    rotation: Option<(Vec<f32>, Vec<DQuat>)>,
}

impl Loaded {
    /// The parent of every node.
    pub fn parents(&self) -> Vec<Option<usize>> {
        let mut parents = vec![None; self.document.nodes().count()];
        for node in self.document.nodes() {
            for child in node.children() {
                assert!(parents[child.index()].is_none(), "a node with two parents");
                parents[child.index()] = Some(node.index());
            }
        }
        parents
    }

    /// Number of keyframes of each channel of the first animation.
    pub fn sample_counts(&self) -> Vec<usize> {
        let animation = self.document.animations().next().expect("an animation");
        animation
            .channels()
            .map(|channel| {
                let reader = channel.reader(|_| Some(&self.buffer[..]));
                let inputs = reader.read_inputs().expect("inputs").count();
                let outputs = match reader.read_outputs().expect("outputs") {
                    gltf::animation::util::ReadOutputs::Translations(v) => v.count(),
                    gltf::animation::util::ReadOutputs::Rotations(v) => v.into_f32().count(),
                    _ => panic!("only translations and rotations are written"),
                };
                assert_eq!(inputs, outputs);
                inputs
            })
            .collect()
    }

    /// The keyframe times of the first animation (every channel shares them).
    pub fn times(&self) -> Vec<f32> {
        let animation = self.document.animations().next().expect("an animation");
        let channel = animation.channels().next().expect("a channel");
        channel
            .reader(|_| Some(&self.buffer[..]))
            .read_inputs()
            .expect("inputs")
            .collect()
    }

    fn tracks(&self) -> Vec<Tracks> {
        let mut tracks = vec![Tracks::default(); self.document.nodes().count()];
        let Some(animation) = self.document.animations().next() else {
            return tracks;
        };
        for channel in animation.channels() {
            assert_eq!(
                channel.sampler().interpolation(),
                gltf::animation::Interpolation::Linear
            );
            let reader = channel.reader(|_| Some(&self.buffer[..]));
            let times: Vec<f32> = reader.read_inputs().expect("inputs").collect();
            let node = channel.target().node().index();
            match reader.read_outputs().expect("outputs") {
                gltf::animation::util::ReadOutputs::Translations(values) => {
                    let values = values.map(|v| DVec3::from(v.map(f64::from))).collect();
                    tracks[node].translation = Some((times, values));
                }
                gltf::animation::util::ReadOutputs::Rotations(values) => {
                    let values = values
                        .into_f32()
                        .map(|[x, y, z, w]| {
                            DQuat::from_xyzw(x.into(), y.into(), z.into(), w.into())
                        })
                        .collect();
                    tracks[node].rotation = Some((times, values));
                }
                _ => panic!("only translations and rotations are written"),
            }
        }
        tracks
    }

    /// The world position of every node at each of `times` (seconds).
    pub fn world_positions(&self, times: &[f32]) -> Vec<Vec<DVec3>> {
        self.world_transforms_with(&self.tracks(), times)
            .into_iter()
            .map(|frame| frame.into_iter().map(|(position, _)| position).collect())
            .collect()
    }

    /// The world transform (position, rotation) of every node at each of `times`.
    pub fn world_transforms(&self, times: &[f32]) -> Vec<Vec<(DVec3, DQuat)>> {
        self.world_transforms_with(&self.tracks(), times)
    }

    /// The world position of every node with its own transform alone (no animation): the
    /// bind pose.
    pub fn rest_positions(&self) -> Vec<DVec3> {
        let none = vec![Tracks::default(); self.document.nodes().count()];
        self.world_transforms_with(&none, &[0.0])
            .remove(0)
            .into_iter()
            .map(|(position, _)| position)
            .collect()
    }

    fn world_transforms_with(&self, tracks: &[Tracks], times: &[f32]) -> Vec<Vec<(DVec3, DQuat)>> {
        let parents = self.parents();
        let rest: Vec<(DVec3, DQuat)> = self
            .document
            .nodes()
            .map(|node| {
                let (translation, rotation, scale) = node.transform().decomposed();
                assert_eq!(scale, [1.0; 3], "node {:?} is scaled", node.name());
                let [x, y, z, w] = rotation.map(f64::from);
                (
                    DVec3::from(translation.map(f64::from)),
                    DQuat::from_xyzw(x, y, z, w),
                )
            })
            .collect();
        // Parents before children: walk down from the roots.
        let mut order: Vec<usize> = (0..parents.len())
            .filter(|&n| parents[n].is_none())
            .collect();
        let mut next = 0;
        while next < order.len() {
            let node = order[next];
            order.extend((0..parents.len()).filter(|&c| parents[c] == Some(node)));
            next += 1;
        }
        assert_eq!(order.len(), parents.len(), "every node is reached once");
        times
            .iter()
            .map(|&time| {
                let mut world = vec![(DVec3::ZERO, DQuat::IDENTITY); parents.len()];
                for &node in &order {
                    let (mut translation, mut rotation) = rest[node];
                    if let Some((keys, values)) = &tracks[node].translation {
                        translation = sample(
                            keys,
                            time,
                            |k, f| values[k].lerp(values[k + 1], f),
                            |k| values[k],
                        );
                    }
                    if let Some((keys, values)) = &tracks[node].rotation {
                        rotation = sample(
                            keys,
                            time,
                            |k, f| values[k].slerp(values[k + 1], f),
                            |k| values[k],
                        );
                    }
                    world[node] = match parents[node] {
                        Some(parent) => {
                            let (position, orientation) = world[parent];
                            (position + orientation * translation, orientation * rotation)
                        }
                        None => (translation, rotation),
                    };
                }
                world
            })
            .collect()
    }

    /// The node index of every node name.
    pub fn node_names(&self) -> Vec<String> {
        self.document
            .nodes()
            .map(|node| node.name().unwrap_or("").to_string())
            .collect()
    }
}

/// glTF's linear sampler at `time`: the value at a key, the interpolation between the two
/// keys around `time`, the first or last value outside them.
fn sample<T>(
    keys: &[f32],
    time: f32,
    between: impl Fn(usize, f64) -> T,
    at: impl Fn(usize) -> T,
) -> T {
    if time <= keys[0] {
        return at(0);
    }
    let last = keys.len() - 1;
    if time >= keys[last] {
        return at(last);
    }
    let k = keys.partition_point(|&key| key <= time) - 1;
    let factor = f64::from(time - keys[k]) / f64::from(keys[k + 1] - keys[k]);
    between(k, factor)
}

/// The body mesh of a loaded file: positions, joints, weights and triangle indices.
pub struct Mesh {
    /// The vertex positions.
    pub positions: Vec<DVec3>,
    /// The four joints of each vertex.
    pub joints: Vec<[u16; 4]>,
    /// The four weights of each vertex.
    pub weights: Vec<[f32; 4]>,
    /// The triangle indices.
    pub indices: Vec<u32>,
    /// Whether the mesh has normals.
    pub has_normals: bool,
}

impl Loaded {
    /// The first mesh's first primitive, if there is a mesh.
    pub fn mesh(&self) -> Option<Mesh> {
        let mesh = self.document.meshes().next()?;
        let primitive = mesh.primitives().next().expect("a primitive");
        let reader = primitive.reader(|_| Some(&self.buffer[..]));
        Some(Mesh {
            positions: reader
                .read_positions()
                .expect("positions")
                .map(|p| DVec3::from(p.map(f64::from)))
                .collect(),
            joints: reader.read_joints(0).expect("joints").into_u16().collect(),
            weights: reader
                .read_weights(0)
                .expect("weights")
                .into_f32()
                .collect(),
            indices: reader.read_indices().expect("indices").into_u32().collect(),
            has_normals: reader.read_normals().is_some(),
        })
    }

    /// The skin's joints (node indices) and inverse bind matrices (column-major).
    pub fn skin(&self) -> (Vec<usize>, Vec<[[f32; 4]; 4]>) {
        let skin = self.document.skins().next().expect("a skin");
        let joints = skin.joints().map(|node| node.index()).collect();
        let matrices = skin
            .reader(|_| Some(&self.buffer[..]))
            .read_inverse_bind_matrices()
            .expect("inverse bind matrices")
            .collect();
        (joints, matrices)
    }
}
