//! Assembles the glTF document: nodes, skin, animation and mesh, with all their numbers in
//! one binary buffer.

use crate::error::{GltfError, Result};
use crate::mesh::{BodyMesh, Bones};
use crate::rig::Rig;
use crate::{Document, GltfOptions};
use gltf_json as json;
use json::accessor::{ComponentType, GenericComponentType, Type};
use json::animation::{Interpolation, Property};
use json::validation::{Checked::Valid, USize64};
use json::{Index, Root};
use std::collections::BTreeMap;

/// The body's colour: the renderer's first figure colour (sRGB 31, 78, 170), in the linear
/// RGB that glTF's `baseColorFactor` holds.
const BODY_COLOUR_SRGB: [u8; 3] = render::FIGURE_COLOURS[0];

/// The document of `bvh` (see [`crate::to_gltf`]).
pub(crate) fn build(bvh: &bvh::Bvh, options: &GltfOptions) -> Result<Document> {
    let rig = Rig::of(bvh, options.scale)?;
    if rig.joint_count() > usize::from(u16::MAX) {
        return Err(GltfError::TooLarge {
            what: "the number of joints".into(),
            value: rig.joint_count() as f64,
        });
    }
    let mut doc = Builder::default();
    doc.root.asset.generator = Some(format!("choreo {}", env!("CARGO_PKG_VERSION")));

    let joints = doc.add_nodes(&rig);
    let skin = doc.add_skin(&rig, &joints);
    doc.add_animation(&rig, &joints);
    let mut scene_nodes: Vec<Index<json::Node>> = (0..rig.joint_count())
        .filter(|&joint| rig.parents[joint].is_none())
        .map(|joint| joints[joint])
        .collect();
    if options.mesh {
        let mesh = body_mesh(bvh, &rig, options.scale)?;
        let mesh = doc.add_mesh(&mesh);
        scene_nodes.push(doc.root.push(json::Node {
            name: Some("body".into()),
            mesh: Some(mesh),
            skin: Some(skin),
            ..Default::default()
        }));
    }
    let scene = doc.root.push(json::Scene {
        extensions: None,
        extras: Default::default(),
        name: None,
        nodes: scene_nodes,
    });
    doc.root.scene = Some(scene);
    doc.finish()
}

/// The body mesh of `bvh` in the bind pose of `rig`.
fn body_mesh(bvh: &bvh::Bvh, rig: &Rig, scale: f64) -> Result<BodyMesh> {
    // The body is measured on the motion, as the renderer measures it, so that the glTF
    // figure and choreo's pictures have one shape.
    let shape = render::Figure::from_bvh(bvh)?.body_shape();
    let points = rig.bind_points();
    let driver = (0..rig.joint_count())
        .chain(rig.end_sites.iter().map(|&(joint, _)| joint))
        .collect();
    let bones = Bones {
        points: &points,
        driver,
        parents: &rig.parents,
    };
    Ok(BodyMesh::build(&shape, &bones, scale as f32))
}

#[derive(Default)]
struct Builder {
    root: Root,
    buffer: Vec<u8>,
}

impl Builder {
    /// One node per joint (the skin's joints), then one leaf node per end site.
    fn add_nodes(&mut self, rig: &Rig) -> Vec<Index<json::Node>> {
        let joints: Vec<Index<json::Node>> = (0..rig.joint_count())
            .map(|joint| {
                self.root.push(json::Node {
                    name: Some(rig.names[joint].clone()),
                    translation: Some(rig.rest_translations[joint].to_array()),
                    ..Default::default()
                })
            })
            .collect();
        let mut children: Vec<Vec<Index<json::Node>>> = vec![Vec::new(); rig.joint_count()];
        for (joint, parent) in rig.parents.iter().enumerate() {
            if let Some(parent) = *parent {
                children[parent].push(joints[joint]);
            }
        }
        for &(joint, offset) in &rig.end_sites {
            let end = self.root.push(json::Node {
                name: Some(format!("{} End", rig.names[joint])),
                translation: Some(offset.to_array()),
                ..Default::default()
            });
            children[joint].push(end);
        }
        for (joint, children) in children.into_iter().enumerate() {
            if !children.is_empty() {
                self.root.nodes[joints[joint].value()].children = Some(children);
            }
        }
        joints
    }

    /// The skin: every joint, with the inverse of its bind-pose world transform (a pure
    /// translation: the bind pose has no rotations).
    fn add_skin(&mut self, rig: &Rig, joints: &[Index<json::Node>]) -> Index<json::Skin> {
        let matrices: Vec<[f32; 16]> = rig
            .bind_positions
            .iter()
            .map(|&position| glam::Mat4::from_translation(-position).to_cols_array())
            .collect();
        let inverse_bind = self.accessor(&matrices, Type::Mat4, None);
        let skeleton = (0..rig.joint_count()).find(|&j| rig.parents[j].is_none());
        self.root.push(json::Skin {
            extensions: None,
            extras: Default::default(),
            inverse_bind_matrices: Some(inverse_bind),
            joints: joints.to_vec(),
            name: Some("skeleton".into()),
            skeleton: skeleton.map(|joint| joints[joint]),
        })
    }

    /// One animation: a rotation track per rotating joint and a translation track per joint
    /// with position channels, keyed at every frame time, linear (a viewer slerps rotations).
    fn add_animation(&mut self, rig: &Rig, joints: &[Index<json::Node>]) {
        let times = self.accessor(&rig.times, Type::Scalar, None);
        let (low, high) = (rig.times[0], rig.times[rig.times.len() - 1]);
        self.root.accessors[times.value()].min = Some(json::Value::from(vec![low]));
        self.root.accessors[times.value()].max = Some(json::Value::from(vec![high]));
        let mut channels = Vec::new();
        let mut samplers = Vec::new();
        let mut add = |joint: usize, output, property| {
            let sampler = Index::new(samplers.len() as u32);
            samplers.push(json::animation::Sampler {
                extensions: None,
                extras: Default::default(),
                input: times,
                interpolation: Valid(Interpolation::Linear),
                output,
            });
            channels.push(json::animation::Channel {
                sampler,
                target: json::animation::Target {
                    extensions: None,
                    extras: Default::default(),
                    node: joints[joint],
                    path: Valid(property),
                },
                extensions: None,
                extras: Default::default(),
            });
        };
        for (joint, track) in &rig.translations {
            let output = self.accessor(track, Type::Vec3, None);
            add(*joint, output, Property::Translation);
        }
        for (joint, track) in &rig.rotations {
            let output = self.accessor(track, Type::Vec4, None);
            add(*joint, output, Property::Rotation);
        }
        self.root.push(json::Animation {
            extensions: None,
            extras: Default::default(),
            channels,
            name: Some("motion".into()),
            samplers,
        });
    }

    fn add_mesh(&mut self, mesh: &BodyMesh) -> Index<json::Mesh> {
        use json::buffer::Target;
        use json::mesh::Semantic;
        let target = Some(Target::ArrayBuffer);
        let positions = self.accessor(&mesh.positions, Type::Vec3, target);
        let (low, high) = bounds(&mesh.positions);
        self.root.accessors[positions.value()].min = Some(json::Value::from(low.to_vec()));
        self.root.accessors[positions.value()].max = Some(json::Value::from(high.to_vec()));
        let normals = self.accessor(&mesh.normals, Type::Vec3, target);
        let joints = self.accessor(&mesh.joints, Type::Vec4, target);
        let weights = self.accessor(&mesh.weights, Type::Vec4, target);
        let indices = self.accessor(
            &mesh.indices,
            Type::Scalar,
            Some(Target::ElementArrayBuffer),
        );
        let material = self.root.push(body_material());
        let attributes = BTreeMap::from([
            (Valid(Semantic::Positions), positions),
            (Valid(Semantic::Normals), normals),
            (Valid(Semantic::Joints(0)), joints),
            (Valid(Semantic::Weights(0)), weights),
        ]);
        self.root.push(json::Mesh {
            extensions: None,
            extras: Default::default(),
            name: Some("body".into()),
            primitives: vec![json::mesh::Primitive {
                attributes,
                extensions: None,
                extras: Default::default(),
                indices: Some(indices),
                material: Some(material),
                mode: Valid(json::mesh::Mode::Triangles),
                targets: None,
            }],
            weights: None,
        })
    }

    /// Appends `items` to the buffer (4-byte aligned, as every component type here allows)
    /// in a view of their own, and an accessor over them.
    fn accessor<T: Element>(
        &mut self,
        items: &[T],
        kind: Type,
        target: Option<json::buffer::Target>,
    ) -> Index<json::Accessor> {
        while !self.buffer.len().is_multiple_of(4) {
            self.buffer.push(0);
        }
        let offset = self.buffer.len();
        for item in items {
            item.append_to(&mut self.buffer);
        }
        let view = self.root.push(json::buffer::View {
            buffer: Index::new(0),
            byte_length: USize64::from(self.buffer.len() - offset),
            byte_offset: Some(USize64::from(offset)),
            byte_stride: None,
            name: None,
            target: target.map(Valid),
            extensions: None,
            extras: Default::default(),
        });
        self.root.push(json::Accessor {
            buffer_view: Some(view),
            byte_offset: None,
            count: USize64::from(items.len()),
            component_type: Valid(GenericComponentType(T::COMPONENT)),
            extensions: None,
            extras: Default::default(),
            type_: Valid(kind),
            min: None,
            max: None,
            name: None,
            normalized: false,
            sparse: None,
        })
    }

    fn finish(mut self) -> Result<Document> {
        while !self.buffer.len().is_multiple_of(4) {
            self.buffer.push(0);
        }
        if self.buffer.len() as u64 > u64::from(u32::MAX) - (1 << 20) {
            return Err(GltfError::BufferTooLarge {
                bytes: self.buffer.len() as u64,
            });
        }
        self.root.push(json::Buffer {
            byte_length: USize64::from(self.buffer.len()),
            name: None,
            uri: None,
            extensions: None,
            extras: Default::default(),
        });
        Ok(Document {
            root: self.root,
            buffer: self.buffer,
        })
    }
}

/// A plain, slightly rough, non-metallic body of the renderer's colour, lit on both sides
/// (a viewer's camera may sit inside a limb).
fn body_material() -> json::Material {
    let linear = BODY_COLOUR_SRGB.map(|channel| srgb_to_linear(f32::from(channel) / 255.0));
    json::Material {
        name: Some("body".into()),
        double_sided: true,
        pbr_metallic_roughness: json::material::PbrMetallicRoughness {
            base_color_factor: json::material::PbrBaseColorFactor([
                linear[0], linear[1], linear[2], 1.0,
            ]),
            metallic_factor: json::material::StrengthFactor(0.0),
            roughness_factor: json::material::StrengthFactor(0.6),
            ..Default::default()
        },
        ..Default::default()
    }
}

/// The sRGB transfer function's inverse.
fn srgb_to_linear(value: f32) -> f32 {
    if value <= 0.04045 {
        value / 12.92
    } else {
        ((value + 0.055) / 1.055).powf(2.4)
    }
}

fn bounds(points: &[[f32; 3]]) -> ([f32; 3], [f32; 3]) {
    let mut low = [f32::INFINITY; 3];
    let mut high = [f32::NEG_INFINITY; 3];
    for point in points {
        for axis in 0..3 {
            low[axis] = low[axis].min(point[axis]);
            high[axis] = high[axis].max(point[axis]);
        }
    }
    (low, high)
}

/// A value of an accessor: its component type and its little-endian bytes.
trait Element {
    const COMPONENT: ComponentType;
    fn append_to(&self, buffer: &mut Vec<u8>);
}

impl Element for f32 {
    const COMPONENT: ComponentType = ComponentType::F32;
    fn append_to(&self, buffer: &mut Vec<u8>) {
        buffer.extend_from_slice(&self.to_le_bytes());
    }
}

impl Element for u32 {
    const COMPONENT: ComponentType = ComponentType::U32;
    fn append_to(&self, buffer: &mut Vec<u8>) {
        buffer.extend_from_slice(&self.to_le_bytes());
    }
}

impl Element for u16 {
    const COMPONENT: ComponentType = ComponentType::U16;
    fn append_to(&self, buffer: &mut Vec<u8>) {
        buffer.extend_from_slice(&self.to_le_bytes());
    }
}

impl<T: Element, const N: usize> Element for [T; N] {
    const COMPONENT: ComponentType = T::COMPONENT;
    fn append_to(&self, buffer: &mut Vec<u8>) {
        for item in self {
            item.append_to(buffer);
        }
    }
}
